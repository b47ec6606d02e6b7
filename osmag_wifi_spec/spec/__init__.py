"""The osmAG WiFi tag specification: schemas, key table and bands, as data.

* :mod:`~osmag_wifi_spec.spec.keys`: canonical keys, aliases, deprecations;
* :mod:`~osmag_wifi_spec.spec.schemas`: JSON Schema documents per object;
* :mod:`~osmag_wifi_spec.spec.bands`: WiFi bands and channel frequencies;
* :mod:`~osmag_wifi_spec.spec.render`: the human-readable spec page.
"""

from osmag_wifi_spec.spec.bands import BAND_TOKENS, band_of, channel_table, is_channel_centre
from osmag_wifi_spec.spec.keys import KeyStatus, key_table, spec_version
from osmag_wifi_spec.spec.schemas import SCHEMA_NAMES, TagSchema, load_schema, tag_schema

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
