"""osmag-wifi: WiFi tag specification, validator and localization for osmAG indoor maps.

The library's entry points, importable from here:

>>> from osmag_wifi_spec import Localizer, Reading, Scan, read_map  # doctest: +SKIP
>>> localizer = Localizer.from_file("AP_MAP.osm")  # doctest: +SKIP
>>> fix = localizer.locate(Scan.of([Reading("5c:c0:a0:c0:15:12", -57.0, 5180)]))  # doctest: +SKIP

They load on first use, so ``import osmag_wifi_spec`` (and ``osmag-tool --help``) stays fast.
"""

from __future__ import annotations

import importlib
from typing import Any

#: The package version; pyproject.toml reads it from here (setuptools dynamic version).
__version__ = "0.1.0"

#: Public name -> the module that defines it.
_EXPORTS = {
    "Localizer": "osmag_wifi_spec.localization.localizer",
    "Reading": "osmag_wifi_spec.localization.localizer",
    "Scan": "osmag_wifi_spec.localization.localizer",
    "Fix": "osmag_wifi_spec.localization.localizer",
    "NoFixError": "osmag_wifi_spec.errors",
    "OsmAgError": "osmag_wifi_spec.errors",
    "OsmAgMap": "osmag_wifi_spec.model.osmag",
    "read_map": "osmag_wifi_spec.model.osmag",
}

__all__ = ["__version__", *_EXPORTS]


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
