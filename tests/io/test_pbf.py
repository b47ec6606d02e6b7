"""Read-only PBF access through pyosmium."""

from __future__ import annotations

from pathlib import Path

import osmium
import pytest

from osmag_wifi_spec.io import read_map_document
from osmag_wifi_spec.io.osm_reader import read_osm


def _to_pbf(src: Path, dst: Path) -> Path:
    with osmium.SimpleWriter(str(dst)) as writer:
        for obj in osmium.FileProcessor(str(src)):
            writer.add(obj)
    return dst


def test_pbf_reads_the_same_objects_and_is_read_only(samples: Path, tmp_path: Path) -> None:
    pbf = _to_pbf(samples / "building.osm", tmp_path / "building.osm.pbf")
    doc = read_map_document(pbf)
    xml = read_osm(samples / "building.osm")
    assert doc.read_only
    assert [(e.kind, e.id, e.tags, e.refs) for e in doc.elements()] == [
        (e.kind, e.id, e.tags, e.refs) for e in xml.elements()
    ]
    # pyosmium keeps 1e-7 degrees: positions agree to about a centimetre.
    for e in xml.elements("node"):
        assert abs(float(doc.nodes[e.id].attrs["lat"]) - float(e.attrs["lat"])) < 1e-7
    with pytest.raises(TypeError, match="read-only"):
        doc.to_bytes()


def test_relations_keep_their_members_and_changesets_are_left_out(tmp_path: Path) -> None:
    opl = tmp_path / "map.opl"
    opl.write_text("c9 k0 s2020-01-01T00:00:00Z e2020-01-01T01:00:00Z d0 i0 uguest T x-1 y-1 X1 Y1\n"
                   "n1 v1 x1.0 y2.0\nn2 v1 x1.5 y2.0\nw2 v1 Tbuilding=yes Nn1,n2\n"
                   "r3 v1 Ttype=multipolygon Mn1@label,w2@outer,r4@\n", encoding="utf-8")
    doc = read_map_document(opl)
    assert [(e.kind, e.id) for e in doc.elements()] == [("node", 1), ("node", 2), ("way", 2), ("relation", 3)]
    (rel,) = doc.elements("relation")
    assert rel.members == [{"type": "node", "ref": "1", "role": "label"}, {"type": "way", "ref": "2", "role": "outer"},
                           {"type": "relation", "ref": "4", "role": ""}]
