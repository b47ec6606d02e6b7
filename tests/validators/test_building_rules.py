"""Rules a real building needs: places of findings, stairwells, furniture, APs off the floor plan."""

from __future__ import annotations

from pathlib import Path

from osmag_wifi_spec.validators import Finding, Severity, validate_path
from tests.mapkit import FRAME, MapKit, two_rooms

MAC = "02:ab:00:00:00:01"


def findings(kit: MapKit, tmp_path: Path) -> list[Finding]:
    return validate_path(kit.write(tmp_path / "m.osm")).findings


def test_every_finding_about_an_object_has_its_lat_lon(tmp_path: Path) -> None:
    kit = two_rooms()
    ap = kit.ap((30, 40), 1, {"5G": [MAC]})
    [f] = findings(kit, tmp_path)
    assert (f.code, f.element) == ("AP_OUTSIDE_AREAS", ap.ref)
    assert abs(f.lat - float(ap.attrs["lat"])) < 1e-8 and abs(f.lon - float(ap.attrs["lon"])) < 1e-8  # type: ignore[operator]
    assert f.to_json()["lat"] == f.lat


def test_a_way_is_placed_at_its_nodes_and_a_file_finding_nowhere(tmp_path: Path) -> None:
    kit = MapKit(root=False)
    kit.area("A1", [(0, 0), (4, 0), (4, 2), (0, 2)], area_type="office")
    found = {f.code: f for f in findings(kit, tmp_path)}
    lat, lon = FRAME.to_latlon(2.0, 1.0)
    assert abs(found["AREA_TYPE_UNKNOWN"].lat - float(lat)) < 1e-7  # type: ignore[operator]
    assert abs(found["AREA_TYPE_UNKNOWN"].lon - float(lon)) < 1e-7  # type: ignore[operator]
    assert found["ROOT_MISSING"].lat is None


def test_a_self_intersection_is_named_in_lat_lon_where_the_outline_crosses(tmp_path: Path) -> None:
    kit = two_rooms()
    kit.area("X1", [(0, 6), (4, 10), (4, 6), (0, 10)], parent="F1")  # a bow tie crossing at (2, 8)
    [f] = [f for f in findings(kit, tmp_path) if f.code == "AREA_SELF_INTERSECTS"]
    lat, lon = FRAME.to_latlon(2.0, 8.0)
    assert f"lat {float(lat):.7f}, lon {float(lon):.7f}" in f.message
    assert "[" not in f.message
    assert abs(f.lat - float(lat)) < 1e-7  # type: ignore[operator]


def test_two_areas_of_one_name_are_told_apart_by_id(tmp_path: Path) -> None:
    kit = two_rooms()
    first = kit.area("C1", [(1, 1), (3, 1), (3, 3), (1, 3)], parent="F1")
    second = kit.area("C1", [(2, 2), (4, 2), (4, 4), (2, 4)], parent="F1")
    by_code = {f.code: f.message for f in findings(kit, tmp_path)}
    assert f"C1 ({first.ref}) overlaps its sibling C1 ({second.ref})" in by_code["SIBLINGS_OVERLAP"]
    assert first.ref in by_code["AREA_NAME_AMBIGUOUS"] and second.ref in by_code["AREA_NAME_AMBIGUOUS"]


def test_an_ap_off_the_floor_plan_is_a_warning_one_on_a_wall_is_not(tmp_path: Path) -> None:
    kit = two_rooms()
    kit.ap((5.2, 2.5), 1, {"5G": ["02:00:00:00:00:01"]})  # on the wall between A1 and B1
    kit.ap((10.3, 2.5), 1, {"5G": ["02:00:00:00:00:02"]})  # on the outer wall
    assert findings(kit, tmp_path) == []
    off = kit.ap((10, 445), 1, {"5G": ["02:00:00:00:00:03"]})  # 440 m off the building
    [f] = findings(kit, tmp_path)
    assert (f.code, f.element, f.severity) == ("AP_OUTSIDE_AREAS", off.ref, Severity.WARNING)
    assert "440.0 m outside every area of level 1" in f.message


def test_a_stairwell_mapped_on_one_level_is_named_with_its_mislabelled_twin(tmp_path: Path) -> None:
    kit = MapKit()
    two_rooms(kit, level=1)
    two_rooms(kit, level=2)
    stairs = kit.area("ST", [(0, 6), (2, 6), (2, 8), (0, 8)], level=1, area_type="stairs")
    room = kit.area("ST", [(0, 6), (2, 6), (2, 8), (0, 8)], level=2, area_type="room")
    [f] = [f for f in findings(kit, tmp_path) if f.code == "VERTICAL_ONE_LEVEL"]
    assert f.element == stairs.ref
    assert f"{room.ref} of that name on level 2 is tagged osmAG:areaType=room" in f.message
    room.set_tag("osmAG:areaType", "stairs")
    assert [f for f in findings(kit, tmp_path) if f.code == "VERTICAL_ONE_LEVEL"] == []


def test_stairs_of_two_names_joined_by_a_passage_serve_two_levels(tmp_path: Path) -> None:
    kit = MapKit()
    two_rooms(kit, level=1)
    two_rooms(kit, level=2)
    kit.area("S1", [(0, 6), (2, 6), (2, 8), (0, 8)], level=1, area_type="stairs")
    kit.area("S2", [(0, 6), (2, 6), (2, 8), (0, 8)], level=2, area_type="stairs")
    assert [f.code for f in findings(kit, tmp_path)] == ["VERTICAL_ONE_LEVEL"] * 2
    kit.passage("up", (0.5, 7), (1.5, 7), "S1", "S2", level=2)
    assert findings(kit, tmp_path) == []


def test_furniture_is_checked_for_its_parent_not_reported_untyped(tmp_path: Path) -> None:
    kit = two_rooms()
    inside = kit.way([(1, 1), (2, 1), (2, 2), (1, 2), (1, 1)], [
        ("osmAG:furniture_name", "oven_1"), ("osmAG:furniture_type", "oven"), ("osmAG:parent", "A1"),
        ("osmAG:furniture_status", "closed")])
    assert findings(kit, tmp_path) == []
    out = kit.way([(4, 1), (7, 1), (7, 2), (4, 2), (4, 1)], [("osmAG:furniture_type", "table"), ("osmAG:parent", "A1")])
    lost = kit.way([(1, 3), (2, 3), (2, 4), (1, 4), (1, 3)], [("osmAG:furniture_type", "bed"), ("osmAG:parent", "Z9")])
    bare = kit.way([(6, 3), (7, 3)], [("osmAG:furniture_type", "shelf")])
    got = sorted((f.code, f.element) for f in findings(kit, tmp_path))
    assert got == sorted([("FURNITURE_OUTSIDE", out.ref), ("FURNITURE_PARENT_MISSING", lost.ref),
                          ("FURNITURE_PARENT_MISSING", bare.ref)])
    assert inside.ref not in {e for _, e in got}


def test_a_map_without_wifi_nodes_needs_no_root_node(tmp_path: Path) -> None:
    kit = MapKit(root=False)
    two_rooms(kit)
    [f] = findings(kit, tmp_path)
    assert (f.code, f.severity) == ("ROOT_MISSING", Severity.WARNING)
    kit.ap((3, 3), 1, {"5G": [MAC]})
    assert [(f.code, f.severity) for f in findings(kit, tmp_path) if f.code == "ROOT_MISSING"] == [
        ("ROOT_MISSING", Severity.ERROR)]


def test_an_alias_node_type_is_one_finding(tmp_path: Path) -> None:
    kit = two_rooms()
    kit.node((3, 3), [("osmAG:node:type", "ap"), ("osmAG:WiFi:AP:level", "1"), ("osmAG:WiFi:BSSID:5G:0", MAC)],
             shared=False)
    [f] = findings(kit, tmp_path)
    assert (f.code, f.message) == ("VALUE_ALIAS", "osmAG:node:type='ap' is spelled 'AP' canonically")


def test_the_osmag_standards_own_kind_of_file_validates(tmp_path: Path) -> None:
    # As the standard's example: no root, no WiFi, furniture in rooms, a passage of the standard's vocabulary.
    kit = MapKit(root=False)
    two_rooms(kit)
    kit.way([(1, 1), (2, 1), (2, 2), (1, 2), (1, 1)], [
        ("osmAG:furniture_name", "oven_1"), ("osmAG:furniture_type", "oven"), ("osmAG:parent", "A1"),
        ("osmAG:furniture_status", "closed")])
    door = next(el for el in kit.doc.elements("way") if el.get("name") == "D1")
    door.set_tag("osmAG:passage_type", "handle")
    door.set_tag("osmAG:passage_status", "closed")
    report = validate_path(kit.write(tmp_path / "m.osm"))
    assert [(f.code, f.severity) for f in report.findings] == [("ROOT_MISSING", Severity.WARNING)]
    assert report.errors == 0


def test_a_door_into_a_stairwell_named_on_every_level_is_no_level_mismatch(tmp_path: Path) -> None:
    # As on the real map: the stairwell has one name on both levels, its door is on the passage's level.
    kit = MapKit()
    two_rooms(kit, level=1)
    two_rooms(kit, level=2)
    for level in (1, 2):
        kit.area("ST", [(0, 5), (2, 5), (2, 7), (0, 7)], level=level, area_type="stairs")
        kit.passage(f"door{level}", (0.5, 5), (1.5, 5), f"A{level}", "ST", level=level)
    # The other tooling's vertical passage: the same stairwell twice, on the upper level.
    flight = kit.passage("flight", (0.5, 6), (1.5, 6), "ST", "ST", level=2)
    assert findings(kit, tmp_path) == []
    flight.set_tag("level", "3")  # on neither of the levels it joins
    [f] = findings(kit, tmp_path)
    assert (f.code, f.element) == ("PASSAGE_LEVEL_MISMATCH", flight.ref)
