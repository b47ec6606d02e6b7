"""Read-only PBF access through pyosmium: the same objects as the XML, every attribute and member mapped."""

from __future__ import annotations

from pathlib import Path

import osmium
import pytest

from osmag_wifi_spec.io import read_map_document
from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.io.osm_xml import OsmDocument, OsmElement
from osmag_wifi_spec.model.osmag import OsmAgMap

# Objects in OPL, libosmium's one-line text format (as pyosmium's own tests write their data):
# a node with full metadata, one without any, a deleted one, a way closing on its first node,
# and a relation with a member of each type, one without a role and one whose role needs escaping.
OPL = """\
n1 v3 dV c12 t2024-05-06T07:08:09Z i42 umapper Tname=root x121.0000001 y31.1234567
n2 v1 dV c0 t i0 u T x121.0001 y31.0002
n3 v2 dD c13 t2024-05-06T07:08:10Z i42 umapper T x y
n-4 v0 dV c0 t i0 u Tosmag:node:type=AP,note=a%20%b%2c%c x121 y31
w10 v1 dV c12 t2024-05-06T07:08:09Z i42 umapper Tosmag:type=area,level=1 Nn1,n2,n-4,n1
r20 v1 dV c12 t2024-05-06T07:08:09Z i42 umapper Tosmag:type=structure Mw10@outer,n1@,r21@sub%20%rel
""".replace("osmag:", "osmAG:")

METADATA = {"version": "3", "changeset": "12", "timestamp": "2024-05-06T07:08:09Z", "uid": "42", "user": "mapper"}


def _to_pbf(src: Path | osmium.io.FileBuffer, dst: Path) -> Path:
    with osmium.SimpleWriter(str(dst)) as writer:
        for obj in osmium.FileProcessor(src if isinstance(src, osmium.io.FileBuffer) else str(src)):
            writer.add(obj)
    return dst


@pytest.fixture
def opl(tmp_path: Path) -> Path:
    path = tmp_path / "objects.opl"
    path.write_text(OPL, encoding="utf-8")
    return path


def _by_ref(doc: OsmDocument) -> dict[str, OsmElement]:
    return {f"{e.kind}/{e.id}": e for e in doc.elements()}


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


@pytest.mark.parametrize("form", ["opl", "pbf"])
def test_metadata_maps_to_the_xml_attributes_and_absent_metadata_to_none(opl: Path, tmp_path: Path,
                                                                        form: str) -> None:
    path = opl if form == "opl" else _to_pbf(opl, tmp_path / "objects.osm.pbf")
    objects = _by_ref(read_map_document(path))
    assert list(objects) == ["node/1", "node/2", "node/3", "node/-4", "way/10", "relation/20"]
    full = objects["node/1"]
    assert full.attrs == {"id": "1", **METADATA, "visible": "true", "lat": "31.1234567", "lon": "121.0000001"}
    assert full.tags == [("name", "root")]
    # Zero changeset and uid, an empty user and the epoch are libosmium's "none": no attribute.
    assert objects["node/2"].attrs == {"id": "2", "version": "1", "visible": "true", "lat": "31.0002",
                                       "lon": "121.0001"}
    assert objects["node/-4"].attrs == {"id": "-4", "visible": "true", "lat": "31.0", "lon": "121.0"}
    # OPL's %xx% escapes come back as the characters.
    assert objects["node/-4"].tags == [("osmAG:node:type", "AP"), ("note", "a b,c")]
    way = objects["way/10"]
    assert way.attrs == {"id": "10", **METADATA, "version": "1", "visible": "true"}
    assert way.refs == ["1", "2", "-4", "1"] and way.tags == [("osmAG:type", "area"), ("level", "1")]


@pytest.mark.parametrize("form", ["opl", "pbf"])
def test_relation_members_keep_type_ref_role_and_order(opl: Path, tmp_path: Path, form: str) -> None:
    path = opl if form == "opl" else _to_pbf(opl, tmp_path / "objects.osm.pbf")
    relation = _by_ref(read_map_document(path))["relation/20"]
    assert relation.members == [{"type": "way", "ref": "10", "role": "outer"},
                                {"type": "node", "ref": "1", "role": ""},
                                {"type": "relation", "ref": "21", "role": "sub rel"}]
    assert relation.tags == [("osmAG:type", "structure")] and relation.refs == []


def test_a_deleted_object_stays_deleted_and_has_no_position(opl: Path) -> None:
    deleted = _by_ref(read_map_document(opl))["node/3"]
    assert deleted.attrs["visible"] == "false"
    assert "lat" not in deleted.attrs and "lon" not in deleted.attrs


def test_members_read_from_pbf_equal_those_read_from_xml(samples: Path, tmp_path: Path) -> None:
    # The same relation, once as .osm XML and once through PBF: the members the map model sees agree.
    xml = tmp_path / "rel.osm"
    xml.write_text("<?xml version='1.0' encoding='UTF-8'?>\n<osm version='0.6' generator='test'>\n"
                   "  <node id='1' version='1' lat='31.0' lon='121.0'/>\n"
                   "  <way id='2' version='1'><nd ref='1'/><nd ref='1'/></way>\n"
                   "  <relation id='3' version='1'><member type='way' ref='2' role='outer'/>"
                   "<member type='node' ref='1' role=''/><tag k='type' v='multipolygon'/></relation>\n"
                   "</osm>\n", encoding="utf-8")
    from_pbf = _by_ref(read_map_document(_to_pbf(xml, tmp_path / "rel.osm.pbf")))["relation/3"]
    from_xml = _by_ref(read_osm(xml))["relation/3"]
    assert from_pbf.members == from_xml.members and from_pbf.tags == from_xml.tags


def test_a_pbf_built_from_an_opl_buffer_is_a_map(samples: Path, tmp_path: Path) -> None:
    # The sample's root node and one level-1 room, as OPL in memory, written to PBF and read as a map.
    buffer = osmium.io.FileBuffer(
        ("n-1 v1 Tname=root x121.0 y31.0\n"
         "n-2 v1 T x121.0001 y31.0001\nn-3 v1 T x121.0002 y31.0001\nn-5 v1 T x121.0002 y31.0002\n"
         "w-9 v1 Tosmag:type=area,osmag:areatype=room,level=1,name=R1 Nn-2,n-3,n-5,n-2\n").replace("osmag:", "osmAG:")
        .encode(), "opl")
    osm_map = OsmAgMap.from_document(read_map_document(_to_pbf(buffer, tmp_path / "room.osm.pbf")))
    assert [a.name for a in osm_map.areas] == ["R1"]
