"""Kinds of wall: the building's outline against inner walls, a mapper's tag choosing, counts per kind."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.localization.links import LinkGeometry
from osmag_wifi_spec.localization.sweep import SweepCounter
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.walls import WALL_KINDS, build_walls, grid_points
from tests.mapkit import MapKit, two_rooms

INNER, OUTLINE = WALL_KINDS.index("inner"), WALL_KINDS.index("outline")


def _map(kit: MapKit, tmp_path: Path) -> OsmAgMap:
    return OsmAgMap.from_document(read_osm(kit.write(tmp_path / "m.osm")))


def _metres(m: OsmAgMap, level: int = 1) -> dict[str, float]:
    return {k: length for k, (_, length) in build_walls(m).kind_lengths()[level].items()}


def test_the_outer_walls_are_outline_and_the_wall_between_rooms_inner(tmp_path: Path) -> None:
    # 10 m x 5 m: 30 m of outer wall; the 5 m wall between A and B less its 1 m door.
    assert _metres(_map(two_rooms(), tmp_path)) == pytest.approx({"inner": 4.0, "outline": 30.0}, abs=1e-3)


def test_sample_building_outline(samples: Path) -> None:
    # The sample's outline is 108 m; the corridor walls and room dividers (213 m in all) are inner.
    walls = build_walls(OsmAgMap.from_document(read_osm(samples / "building.osm")))
    for level in (1, 2):
        _, metres = walls.kind_lengths()[level]["outline"]
        assert metres == pytest.approx(108.0, abs=1e-6)


def test_two_buildings_apart_have_outlines_of_their_own(tmp_path: Path) -> None:
    kit = MapKit()
    kit.area("W", [(0, 0), (10, 0), (10, 10), (0, 10)])
    kit.area("E", [(16, 0), (26, 0), (26, 10), (16, 10)])
    assert _metres(_map(kit, tmp_path)) == pytest.approx({"inner": 0.0, "outline": 80.0}, abs=1e-3)


def test_a_mapper_tag_chooses_the_kind_of_an_areas_walls(tmp_path: Path) -> None:
    kit = MapKit()
    # The container's walls are tagged inner (say, a light facade), room A's outline (a fire wall to B).
    kit.area("F", [(0, 0), (4, 0), (10, 0), (10, 5), (4, 5), (0, 5)], area_type="structure",
             extra=[("osmAG:WiFi:wall", "inner")])
    kit.area("A", [(0, 0), (4, 0), (4, 2), (4, 3), (4, 5), (0, 5)], parent="F",
             extra=[("osmAG:WiFi:wall", "outline")])
    kit.area("B", [(4, 0), (10, 0), (10, 5), (4, 5), (4, 3), (4, 2)], parent="F")
    kit.passage("D", (4, 2), (4, 3), "A", "B")
    # A's west wall and the wall it shares with B (less the door) are outline.  The south and north walls,
    # one straight wall each along A and B, take the kind of their middle, which lies on B's side: F's.
    assert _metres(_map(kit, tmp_path)) == pytest.approx({"inner": 25.0, "outline": 5.0 + 4.0}, abs=1e-3)


def test_a_tag_value_that_is_no_kind_changes_nothing(tmp_path: Path) -> None:
    kit = two_rooms()
    kit.area("C", [(20, 0), (25, 0), (25, 5), (20, 5)], extra=[("osmAG:WiFi:wall", "concrete")])
    assert _metres(_map(kit, tmp_path)) == pytest.approx({"inner": 4.0, "outline": 50.0}, abs=1e-3)


@pytest.mark.realdata
def test_real_map_outline_is_a_fraction_of_its_walls(real_base_map) -> None:  # type: ignore[no-untyped-def]
    for level, kinds in build_walls(real_base_map).kind_lengths().items():
        outline, inner = kinds["outline"][1], kinds["inner"][1]
        # About 700 m of outline a level against 1.4-1.8 km of inner walls (docs/results.md).
        assert 0.2 < outline / (outline + inner) < 0.45, level


def _random_walls(rng: np.random.Generator, n: int) -> np.ndarray:
    a = rng.uniform(0, 100, (n, 2))
    return np.hstack([a, a + rng.normal(0, 6, (n, 2))])


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(0.0, 1.0))
def test_counts_per_kind_are_the_counts_of_that_kinds_walls_alone(seed: int, share: float) -> None:
    rng = np.random.default_rng(seed)
    walls = {1: _random_walls(rng, 120), 2: _random_walls(rng, 60)}
    kinds = {lv: (rng.random(len(w)) < share).astype(np.int8) for lv, w in walls.items()}
    origins = rng.uniform(20, 80, (3, 2))
    by_kind = SweepCounter(origins, walls, kinds=kinds, n_kinds=2)
    n = 600
    o, lv, xy = rng.integers(0, 3, n), rng.integers(1, 3, n), rng.uniform(-10, 110, (n, 2))
    got = by_kind.count(o, lv, xy)
    assert got.shape == (n, 2)
    for k in (0, 1):
        alone = SweepCounter(origins, {level: w[kinds[level] == k] for level, w in walls.items()})
        assert (got[:, k] == alone.count(o, lv, xy)).all()
    # And the fan (the localizer's path) gives the same per kind.
    f0 = {1: np.zeros(n), 2: np.zeros(n)}
    f1 = {1: (lv == 1).astype(float), 2: (lv == 2).astype(float)}
    fan = by_kind.fan(0, xy, {level: (f0[level], f1[level]) for level in (1, 2)})
    np.testing.assert_array_equal(fan, by_kind.count(np.zeros(n, int), lv, xy))


def test_link_geometry_by_kind_sums_to_every_wall(tmp_path: Path) -> None:
    kit = MapKit()
    kit.area("W", [(0, 0), (10, 0), (10, 10), (0, 10)])
    kit.area("E", [(16, 0), (26, 0), (26, 10), (16, 10)])
    kit.area("E2", [(16, 10), (26, 10), (26, 20), (16, 20)])
    m = _map(kit, tmp_path)
    walls = build_walls(m)
    xy, level = grid_points(walls, 1.0)
    z = np.full(len(xy), 1.0)
    ap = (np.array([[5.0, 5.0]]), np.array([1]), np.array([3.0]))
    plain = LinkGeometry(m, walls, *ap).fan(0, xy, level, z)[2]
    kinds = LinkGeometry(m, walls, *ap, kinds=True).fan(0, xy, level, z)[2]
    np.testing.assert_array_equal(kinds.sum(axis=1), plain)
    # From W to E2 a ray leaves W and enters E2 through two outline walls, and crosses no inner one
    # unless it runs through E first (the wall E and E2 share).
    to_e2 = (xy[:, 0] > 17) & (xy[:, 1] > 11)
    assert (kinds[to_e2, OUTLINE] == 2).all()
    assert set(kinds[to_e2, INNER].tolist()) <= {0.0, 1.0} and kinds[to_e2, INNER].max() == 1.0


def test_validate_warns_of_a_wall_kind_that_is_none(tmp_path: Path) -> None:
    from osmag_wifi_spec.validators import validate_map

    kit = two_rooms()
    kit.area("C", [(20, 0), (25, 0), (25, 5), (20, 5)], extra=[("osmAG:WiFi:wall", "concrete")])
    kit.area("D", [(30, 0), (35, 0), (35, 5), (30, 5)], extra=[("osmAG:WiFi:wall", "outline")])
    findings = [f for f in validate_map(_map(kit, tmp_path)).findings if f.code == "WALL_KIND_UNKNOWN"]
    assert len(findings) == 1 and findings[0].severity == "warning"
    assert "osmAG:WiFi:wall='concrete' on area C" in findings[0].message
    assert "outline" in findings[0].hint
