"""Files for the JOSM editor, generated from the tag specification so they cannot drift from it.

* tagging presets (``osmag-wifi.presets.xml``): forms for areas, passages,
  access points, fingerprints, fixes and the root node;
* a paint style (``osmag-wifi.mapcss``): areas by type, doors, APs and fingerprints;
* validator rules (``osmag-wifi.validator.mapcss``): the per-object rules of
  ``osmag-tool validate``, each finding carrying the Python rule's code.

The generated files ship in ``osmag_wifi_spec/josm/data/``;
``osmag-tool josm export DIR`` writes them where JOSM can load them.
"""

import importlib
from typing import Any

_GENERATE_NAMES = ("FILES", "export", "generated", "paint_style", "presets_xml", "shipped", "validator_rules")


def __getattr__(name: str) -> Any:
    # Lazy, so that ``python -m osmag_wifi_spec.josm.generate`` does not import the module twice.
    if name in _GENERATE_NAMES:
        return getattr(importlib.import_module("osmag_wifi_spec.josm.generate"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["FILES", "export", "generated", "paint_style", "presets_xml", "shipped", "validator_rules"]
