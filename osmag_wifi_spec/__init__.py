"""osmag-wifi: WiFi tag specification, validator and localization for osmAG indoor maps."""

#: The package version; pyproject.toml reads it from here (setuptools dynamic version).
__version__ = "0.1.0"
