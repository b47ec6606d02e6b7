"""Survey helpers of the tests: a map without its fingerprints, onto which a recording is imported."""

from __future__ import annotations

from pathlib import Path

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.model.osmag import OsmAgMap


def strip_fingerprints(src: Path, dst: Path) -> Path:
    """``src`` without its fingerprint nodes."""
    doc = read_osm(src)
    for fp in OsmAgMap.from_document(doc).fingerprints:
        doc.remove(fp.element)
    doc.write(dst)
    return dst
