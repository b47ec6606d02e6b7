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
from typing import Any

import osmium

from osmag_wifi_spec.errors import OsmAgFileError, OsmAgParseError
from osmag_wifi_spec.io.osm_xml import Item, OsmDocument, OsmElement, XmlStyle, format_coordinate

#: File name endings read through pyosmium instead of lxml.
OSMIUM_SUFFIXES = (".pbf", ".o5m", ".opl")

_EPOCH = datetime(1970, 1, 1, tzinfo=UTC)


def read_osmium(path: str | Path) -> OsmDocument:
    """Read a PBF/O5M/OPL file into a read-only :class:`OsmDocument`."""
    p = Path(path)
    if p.is_dir():
        raise OsmAgFileError("is a folder, not a file", path=p)
    if not p.is_file():
        raise OsmAgFileError("no such file", path=p, hint="check the path")
    items: list[Item] = []
    try:
        for obj in osmium.FileProcessor(str(p)):
            items.append(_element(obj))
    except RuntimeError as exc:
        raise OsmAgParseError(f"cannot read with libosmium: {exc}", path=p) from None
    return OsmDocument(
        osm_attrs={"version": "0.6", "generator": "osmium"},
        items=items, style=XmlStyle(), path=p, read_only=True,
    )


def _element(obj: Any) -> OsmElement:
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
    if obj.is_node():
        loc = obj.location
        if loc.valid():
            attrs["lat"] = format_coordinate(loc.lat)
            attrs["lon"] = format_coordinate(loc.lon)
        return OsmElement("node", attrs, tags)
    if obj.is_way():
        return OsmElement("way", attrs, tags, refs=[str(n.ref) for n in obj.nodes])
    members = [{"type": m.type_name(), "ref": str(m.ref), "role": m.role} for m in obj.members]
    return OsmElement("relation", attrs, tags, members=members)
