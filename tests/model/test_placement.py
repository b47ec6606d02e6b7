"""New WiFi nodes never share a position (to OSM's precision) with a node of the map."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import shapely

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.model import placement
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.placement import NUDGE_M, NodePlacer, osm_cell
from osmag_wifi_spec.model.wifi_edit import APRecord, write_access_points
from tests.mapkit import FRAME, MapKit, two_rooms

MAC = "02:ab:00:00:00:01"


def _map(tmp_path: Path) -> OsmAgMap:
    kit = two_rooms()
    return OsmAgMap.from_document(read_osm(kit.write(tmp_path / "m.osm")))


def _cells(m: OsmAgMap) -> dict[tuple[int, int], int]:
    out: dict[tuple[int, int], int] = {}
    for n in m.document.elements("node"):
        cell = osm_cell(n.attrs["lat"], n.attrs["lon"])
        assert cell is not None
        out[cell] = out.get(cell, 0) + 1
    return out


def _near(value: float) -> object:
    return pytest.approx(value, abs=1e-6)


def _xy(lat: float, lon: float) -> tuple[float, float]:
    x, y = FRAME.to_xy(lat, lon)
    return float(x), float(y)


def test_the_module_examples_hold() -> None:
    import doctest

    assert doctest.testmod(placement).failed == 0


def test_a_corner_of_a_room_is_left_5_cm_into_the_room(tmp_path: Path) -> None:
    m = _map(tmp_path)
    placer = NodePlacer.for_map(m)
    # (10, 5): the north-east corner of room B1 and of the floor, a node of both outlines.
    lat, lon = placer.place(10.0, 5.0, 1)
    x, y = _xy(lat, lon)
    assert math.hypot(x - 10.0, y - 5.0) == _near(NUDGE_M)
    room_b = next(a for a in m.areas if a.name == "B1").valid_polygon
    assert room_b is not None and room_b.contains(shapely.Point(x, y))
    assert osm_cell(lat, lon) not in _cells(m) and placer.nudged == 1
    # The same input gives the same position.
    assert NodePlacer.for_map(m).place(10.0, 5.0, 1) == (lat, lon)


def test_a_free_position_is_kept_exactly_and_then_taken(tmp_path: Path) -> None:
    m = _map(tmp_path)
    placer = NodePlacer.for_map(m)
    want = tuple(float(v) for v in FRAME.to_latlon(2.5, 2.5))
    assert placer.place(2.5, 2.5, 1) == want and placer.nudged == 0
    # A second new node at that spot: new nodes never share a position with each other either.
    second = placer.place(2.5, 2.5, 1)
    assert second != want and osm_cell(*second) != osm_cell(*want) and placer.nudged == 1


def test_within_a_centimetre_is_the_same_position_to_josm(tmp_path: Path) -> None:
    m = _map(tmp_path)
    corner = min(m.document.elements("node"),
                 key=lambda n: math.dist(_xy(float(n.attrs["lat"]), float(n.attrs["lon"])), (10.0, 5.0)))
    cell = osm_cell(corner.attrs["lat"], corner.attrs["lon"])
    assert cell is not None
    placer = NodePlacer(m.document, FRAME)
    # Positions that round to the corner's at 1e-7 degrees are taken; the next ones are free.
    assert not placer.is_free((cell[0] + 0.4) * 1e-7, (cell[1] - 0.4) * 1e-7)
    assert placer.is_free((cell[0] + 1) * 1e-7, cell[1] * 1e-7)
    assert placer.keep(corner.attrs["lat"], corner.attrs["lon"]) != (corner.attrs["lat"], corner.attrs["lon"])
    assert placer.keep("31.0003", "121.0003") == ("31.0003", "121.0003")  # free: kept as written


def test_off_a_corner_it_goes_into_the_areas_not_along_their_wall(tmp_path: Path) -> None:
    m = _map(tmp_path)
    corner = (0.0, 0.0)  # the root and the floor's south-west corner: two nodes there
    lat, lon = NodePlacer.for_map(m).place(*corner, 1)
    x, y = _xy(lat, lon)
    # Into the rooms (north-east of the corner), not east along the wall, which is on the outline.
    assert 0 < x < NUDGE_M and 0 < y < NUDGE_M and math.hypot(x, y) == _near(NUDGE_M)
    lat, lon = NodePlacer(m.document, FRAME).place(*corner)  # no areas known: east
    assert _xy(lat, lon) == (_near(NUDGE_M), _near(0.0))


def test_written_ap_nodes_never_sit_on_a_node_of_the_map(tmp_path: Path) -> None:
    kit = two_rooms()
    old = kit.ap((3, 3), 1, {"5G": ["02:ab:00:00:00:09"]})
    m = OsmAgMap.from_document(read_osm(kit.write(tmp_path / "m.osm")))
    existing = {ap.all_bssids()[0]: ap for ap in m.access_points}
    records = [APRecord(5.0, 2.0, 1, {"5G": [MAC]}),  # on the door's node
               APRecord(5.0, 2.0, 1, {"5G": ["02:ab:00:00:00:02"]}),  # there too
               APRecord(10.0, 0.0, 1, {"5G": ["02:ab:00:00:00:09"]}),  # moves the old AP onto a corner
               APRecord(7.0, 3.0, 1, {"5G": ["02:ab:00:00:00:03"]})]  # a free spot
    before = _cells(m)
    written = write_access_points(m.document, FRAME, records, existing, NodePlacer.for_map(m))
    assert (written.added, written.updated) == (3, 1)
    aps = OsmAgMap.from_document(m.document).access_points
    cells = [osm_cell(ap.element.attrs["lat"], ap.element.attrs["lon"]) for ap in aps]
    assert len(set(cells)) == 4 and not set(cells) & set(before) - {osm_cell(old.attrs["lat"], old.attrs["lon"])}
    by_bssid = {ap.all_bssids()[-1]: ap for ap in aps}
    for bssid, (x, y) in {MAC: (5, 2), "02:ab:00:00:00:02": (5, 2), "02:ab:00:00:00:09": (10, 0)}.items():
        ap = by_bssid[bssid]
        assert 0 < math.hypot(ap.x - x, ap.y - y) <= 2 * NUDGE_M + 1e-6, bssid
    assert (by_bssid["02:ab:00:00:00:03"].x, by_bssid["02:ab:00:00:00:03"].y) == (_near(7.0),
                                                                                  _near(3.0))


def test_an_ap_estimated_where_its_node_is_stays_there(tmp_path: Path) -> None:
    kit = MapKit()
    two_rooms(kit)
    node = kit.ap((3, 3), 1, {"5G": [MAC]})
    m = OsmAgMap.from_document(read_osm(kit.write(tmp_path / "m.osm")))
    where = (node.attrs["lat"], node.attrs["lon"])
    write_access_points(m.document, FRAME, [APRecord(3.0, 3.0, 1, {"5G": [MAC]})],
                        {MAC: m.access_points[0]}, NodePlacer.for_map(m))
    moved = m.document.nodes[node.id]
    assert (moved.attrs["lat"], moved.attrs["lon"]) == where  # its own position is no other node's
