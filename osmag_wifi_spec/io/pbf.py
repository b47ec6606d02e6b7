"""Read-only access to PBF (and other libosmium formats) through pyosmium.

pyosmium is fast and reads PBF, but it is not lossless for JOSM files: it
drops ``action`` (deleted objects come back to life), rewrites ``upload``
and keeps coordinates to 1e-7 degrees only.  Documents read here are
therefore marked read-only: they can be validated and localized against,
never written back.
"""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING

import osmium

from osmag_wifi_spec.errors import OsmAgParseError
from osmag_wifi_spec.io.files import input_stat
from osmag_wifi_spec.io.osm_xml import Item, OsmDocument, OsmElement, XmlStyle, format_coordinate

if TYPE_CHECKING:
    from osmium.osm.types import OSMEntity

_EPOCH = datetime(1970, 1, 1, tzinfo=UTC)
#: pyosmium gives a member's type as one letter; OSM XML spells it out.
_MEMBER_TYPES = {"n": "node", "w": "way", "r": "relation"}


def read_osmium(path: str | Path) -> OsmDocument:
    """Read a PBF/O5M/OPL file into a read-only :class:`OsmDocument`."""
    p = Path(path)
    input_stat(p)
    items: list[Item] = []
    try:
        # Changesets (OPL, OSC) are no map data, and have no version or visibility to read.
        for obj in osmium.FileProcessor(str(p), osmium.osm.NODE | osmium.osm.WAY | osmium.osm.RELATION):
            items.append(_element(obj))
    except RuntimeError as exc:
        raise _unreadable(p, exc) from None
    return OsmDocument(
        osm_attrs={"version": "0.6", "generator": "osmium"},
        items=items, style=XmlStyle(), path=p, read_only=True,
    )


def _unreadable(path: Path, exc: RuntimeError) -> OsmAgParseError:
    # The name chose libosmium; a file JOSM saved and someone renamed is XML inside.
    try:
        with open(path, "rb") as fh:
            head = fh.read(512).lstrip(b"\xef\xbb\xbf \t\r\n")
    except OSError:
        head = b""
    if head.startswith((b"<?xml", b"<osm")):
        return OsmAgParseError(f"is .osm XML, not {path.suffix[1:].upper()}", path=path,
                               hint="rename it to end in .osm, so that it is read as XML")
    return OsmAgParseError(f"cannot read with libosmium: {exc}", path=path,
                           hint="check that the file is complete, or give the map as .osm XML")


def _element(obj: OSMEntity) -> OsmElement:
    if isinstance(obj, osmium.osm.Changeset | osmium.osm.Area):  # not asked for: see read_osmium
        raise TypeError(f"not a node, way or relation: {obj!r}")
    attrs = {"id": str(obj.id)}
    if obj.version > 0:
        attrs["version"] = str(obj.version)
    if obj.changeset > 0:
        attrs["changeset"] = str(obj.changeset)
    if obj.timestamp is not None and obj.timestamp > _EPOCH:
        attrs["timestamp"] = obj.timestamp.strftime("%Y-%m-%dT%H:%M:%SZ")
    if obj.uid > 0:
        attrs["uid"] = str(obj.uid)
    if obj.user:
        attrs["user"] = obj.user
    attrs["visible"] = "true" if obj.visible else "false"
    tags = [(t.k, t.v) for t in obj.tags]
    if isinstance(obj, osmium.osm.Node):
        loc = obj.location
        if loc.valid():
            attrs["lat"] = format_coordinate(loc.lat)
            attrs["lon"] = format_coordinate(loc.lon)
        return OsmElement("node", attrs, tags)
    if isinstance(obj, osmium.osm.Way):
        return OsmElement("way", attrs, tags, refs=[str(n.ref) for n in obj.nodes])
    members = [{"type": _MEMBER_TYPES[m.type], "ref": str(m.ref), "role": m.role} for m in obj.members]
    return OsmElement("relation", attrs, tags, members=members)
