"""The osmAG WiFi tag specification: schemas, key table and bands, as data.

* :mod:`~osmag_wifi_spec.spec.keys`: canonical keys, aliases, deprecations;
* :mod:`~osmag_wifi_spec.spec.schemas`: JSON Schema documents per object;
* :mod:`~osmag_wifi_spec.spec.bands`: WiFi bands and channel frequencies;
* :mod:`~osmag_wifi_spec.spec.render`: the human-readable spec page.
"""

from typing import Any

from osmag_wifi_spec.spec.bands import BAND_TOKENS, band_of, channel_table, is_channel_centre
from osmag_wifi_spec.spec.keys import KeyStatus, key_table, spec_version

_SCHEMA_NAMES = ("SCHEMA_NAMES", "TagSchema", "load_schema", "tag_schema")


def __getattr__(name: str) -> Any:
    # The schemas import jsonschema, which commands that only read keys do not need.
    if name in _SCHEMA_NAMES:
        from osmag_wifi_spec.spec import schemas

        return getattr(schemas, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

__all__ = [
    "BAND_TOKENS",
    "SCHEMA_NAMES",
    "KeyStatus",
    "TagSchema",
    "band_of",
    "channel_table",
    "is_channel_centre",
    "key_table",
    "load_schema",
    "spec_version",
    "tag_schema",
]
