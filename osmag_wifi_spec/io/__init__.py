"""File input and output: the only layer that touches files.

* :mod:`~osmag_wifi_spec.io.osm_reader` and :mod:`~osmag_wifi_spec.io.osm_xml`: lossless
  .osm XML (lxml), for read-modify-write;
* :mod:`~osmag_wifi_spec.io.pbf`: read-only PBF/O5M through pyosmium;
* :mod:`~osmag_wifi_spec.io.atomic`: atomic writes.
"""

from __future__ import annotations

from pathlib import Path

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.io.osm_xml import OsmDocument, OsmElement

#: File name endings read through pyosmium instead of lxml.
OSMIUM_SUFFIXES = (".pbf", ".o5m", ".opl")

__all__ = ["OsmDocument", "OsmElement", "read_map_document", "read_osm"]


def read_map_document(path: str | Path, *, keep_bytes: bool = True) -> OsmDocument:
    """Read a map: .osm XML losslessly, PBF/O5M/OPL read-only through pyosmium.

    ``keep_bytes=False``: hold no copy of an .osm file (see :func:`read_osm`).
    """
    p = Path(path)
    if p.name.lower().endswith(OSMIUM_SUFFIXES):
        # Imported here: pyosmium costs 4 MB and 10 ms that an .osm file never needs.
        from osmag_wifi_spec.io.pbf import read_osmium

        return read_osmium(p)
    return read_osm(p, keep_bytes=keep_bytes)
