"""osmag-wifi: WiFi tag specification, validator and localization for osmAG indoor maps."""

__version__ = "0.1.0"
