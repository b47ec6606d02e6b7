"""The map model: levels and heights, hierarchy, passages, WiFi nodes, real-file variants."""

from __future__ import annotations

from pathlib import Path

import pytest

from osmag_wifi_spec.io.osm_reader import parse_osm_bytes, read_osm
from osmag_wifi_spec.model.osmag import DEFAULT_STOREY_HEIGHT_M, OsmAgMap
from tests.mapkit import MapKit, two_rooms


def test_sample_levels_hierarchy_and_passages(samples: Path) -> None:
    m = OsmAgMap.from_document(read_osm(samples / "building.osm"))
    assert sorted(m.levels) == [1, 2]
    assert [m.levels[n].elevation_m for n in (1, 2)] == [0.0, 3.0]
    assert m.levels[2].height_tagged
    assert len(m.areas) == 20 and len(m.access_points) == 3 and len(m.fingerprints) == 34
    room = next(a for a in m.areas if a.name == "B-F1-R3")
    assert room.parent is not None and room.parent.name == "B-F1"
    assert room.polygon is not None and room.polygon.area == pytest.approx(55.0, rel=1e-6)
    stair = next(p for p in m.passages if p.name == "B-ST-1-up")
    assert {stair.from_area.level, stair.to_area.level} == {1, 2}  # type: ignore[union-attr]
    door = next(p for p in m.passages if p.name == "B-F2-D1")
    assert door.from_area.name == "B-F2-R1" and door.from_area.level == 2  # type: ignore[union-attr]


def test_root_defines_the_frame(samples: Path) -> None:
    m = OsmAgMap.from_document(read_osm(samples / "building.osm"))
    assert m.frame is not None
    root_xy = m.node_xy[m.node_index[m.root.id]]  # type: ignore[union-attr]
    assert root_xy.tolist() == [0.0, 0.0]
    corner = next(a for a in m.areas if a.name == "B-F1").xy.min(axis=0)
    assert corner == pytest.approx([3.0, 3.0], abs=1e-6)


def test_default_storey_height_and_gaps() -> None:
    kit = MapKit()
    two_rooms(kit, level=1)
    two_rooms(kit, level=3)
    m = OsmAgMap.from_document(parse_osm_bytes(kit.doc.to_bytes()))
    assert sorted(m.levels) == [1, 3]
    assert m.levels[3].elevation_m == pytest.approx(2 * DEFAULT_STOREY_HEIGHT_M)
    assert m.elevation(2) == pytest.approx(DEFAULT_STOREY_HEIGHT_M)


def test_tolerated_spelling_variants() -> None:
    kit = MapKit()
    kit.way([(0, 0), (4, 0), (4, 4), (0, 0)], [("level", "1"), ("name", "S"), ("osmAG:areatype", "stair"),
                                              ("osmAG:type", "area")])
    kit.node((1, 1), [("osmAG:node:type", "AP"), ("osmAG:WIFI:AP:level", "1"),
                      ("osmAG:WIFI:BSSID:2.4G:0", "AA:BB:CC:DD:EE:01"), ("osmAG:WiFi:BSSID:5.8G:0", "AA:BB:CC:DD:EE:02")],
             shared=False)
    m = OsmAgMap.from_document(parse_osm_bytes(kit.doc.to_bytes()))
    assert m.areas[0].area_type == "stairs"
    ap = m.access_points[0]
    assert ap.level == 1
    assert ap.bssids == {"2G4": ["aa:bb:cc:dd:ee:01"], "5G": ["aa:bb:cc:dd:ee:02"]}


def test_fingerprint_readings_are_arrays() -> None:
    kit = MapKit()
    kit.fingerprint((1, 1), 2, [("AA:BB:CC:DD:EE:01", "-50.5", "5180"), ("aa:bb:cc:dd:ee:02", "-70", "2412")])
    fp = OsmAgMap.from_document(parse_osm_bytes(kit.doc.to_bytes())).fingerprints[0]
    assert fp.level == 2
    assert fp.bssids == ["aa:bb:cc:dd:ee:01", "aa:bb:cc:dd:ee:02"]
    assert fp.rssi.tolist() == [-50.5, -70.0]
    assert fp.freq.tolist() == [5180.0, 2412.0]


def test_deleted_objects_are_not_in_the_model() -> None:
    kit = two_rooms()
    kit.doc.add("node", [("osmAG:node:type", "AP"), ("osmAG:WiFi:AP:level", "1")], lat=31.0, lon=121.0).delete()
    m = OsmAgMap.from_document(parse_osm_bytes(kit.doc.to_bytes()))
    assert m.access_points == []


@pytest.mark.realdata
def test_real_map_names_repeat_across_levels(real_data: Path) -> None:
    m = OsmAgMap.from_document(read_osm(real_data / "base_map.osm"))
    assert sorted(m.levels) == [1, 2, 3]
    assert all(lv.height_m == 3.2 for lv in m.levels.values())
    stairs = m.areas_by_name["E1-ST-09"]
    assert len({a.level for a in stairs}) == len(stairs) > 1
    # A passage on level 3 naming a stairwell resolves to the level-3 one.
    for p in m.passages:
        if p.to_area is not None and p.to_area.area_type == "stairs" and p.level is not None:
            assert p.to_area.level == p.level


def test_gap_levels_and_heights_stack_consistently() -> None:
    kit = MapKit()
    two_rooms(kit, level=1)
    two_rooms(kit, level=3)
    for w in kit.doc.elements("way"):
        if w.get("osmAG:areaType") == "structure":
            w.set_tag("height", "4" if w.get("level") == "1" else "inf")
    m = OsmAgMap.from_document(parse_osm_bytes(kit.doc.to_bytes()))
    assert m.levels[1].height_m == 4.0
    assert m.levels[3].height_m == DEFAULT_STOREY_HEIGHT_M, "an infinite height is ignored"
    assert m.elevation(2) == pytest.approx(4.0)
    assert m.levels[3].elevation_m == pytest.approx(4.0 + DEFAULT_STOREY_HEIGHT_M) == m.elevation(3)


def test_far_apart_level_numbers_do_not_hang() -> None:
    kit = MapKit()
    two_rooms(kit, level=-999)
    two_rooms(kit, level=1)
    two_rooms(kit, level=999)
    m = OsmAgMap.from_document(parse_osm_bytes(kit.doc.to_bytes()))
    assert sorted(m.levels) == [-999, 1, 999]
    assert m.elevation(999) == pytest.approx(1998 * DEFAULT_STOREY_HEIGHT_M)


@pytest.mark.parametrize("level", ["1000", "-1000", "300000000", "99999999999999999999", "9" * 250])
def test_a_level_beyond_999_is_no_level(level: str) -> None:
    kit = MapKit()
    two_rooms(kit, level=1)
    two_rooms(kit, level=level)
    kit.fingerprint((1, 1), 1, [("02:ab:00:00:00:01", "-50", "5180")])
    m = OsmAgMap.from_document(parse_osm_bytes(kit.doc.to_bytes()))
    assert sorted(m.levels) == [1] and sorted(a.level for a in m.areas if a.level is not None) == [1, 1, 1]


def test_parse_level_refuses_a_number_too_long_for_int() -> None:
    from osmag_wifi_spec.model.wifi import parse_level

    assert parse_level("9" * 5000) is None and parse_level(" -0007 ") == -7


def test_reading_indices_keep_their_spelling() -> None:
    kit = MapKit()
    kit.fingerprint((1, 1), 1, [("02:ab:00:00:00:01", "-50", "5180")],
                    extra=[("osmAG:WiFi:BSSID:01", "02:ab:00:00:00:02"), ("osmAG:WiFi:RSSI:01", "-60"),
                           ("osmAG:WiFi:Freq:01", "2412")])
    fp = OsmAgMap.from_document(parse_osm_bytes(kit.doc.to_bytes())).fingerprints[0]
    assert fp.index == ["01", "1"] and len(fp.bssids) == 2


def test_a_way_back_to_its_only_node_is_not_a_closed_area() -> None:
    from tests.mapkit import MapKit

    kit = MapKit()
    a = kit.node((1.0, 1.0))
    kit.doc.add("way", [("level", "1"), ("name", "A"), ("osmAG:areaType", "room"), ("osmAG:type", "area")],
                refs=[a.id, a.id])
    kit.area("B", [(0, 0), (4, 0), (4, 4)])
    from osmag_wifi_spec.model.osmag import OsmAgMap

    closed = {area.name: area.is_closed for area in OsmAgMap.from_document(kit.doc).areas}
    assert closed == {"A": False, "B": True}  # as JOSM counts it: a closed way has three nodes
