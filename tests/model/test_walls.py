"""Walls of the map: shared edges count once, doors are openings, floors sit between levels."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.localization.crossings import WallIndex
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.walls import build_walls, cut_openings, merge_collinear

OFFSET = np.array([3.0, 3.0])  # building corner in the sample's local frame


@pytest.fixture(scope="module")
def sample_walls(samples: Path):  # type: ignore[no-untyped-def]
    return build_walls(OsmAgMap.from_document(read_osm(samples / "building.osm")))


def _count(walls, level: int, p: tuple[float, float], q: tuple[float, float]) -> int:  # type: ignore[no-untyped-def]
    idx = WallIndex(walls.levels[level].segments)
    return int(idx.count(np.array([p]) + OFFSET, np.array([q]) + OFFSET)[0])


def test_sample_walls_once_each(sample_walls) -> None:  # type: ignore[no-untyped-def]
    # outline 108 m + two corridor walls 80 m less 8 doors + six room dividers of 5.5 m
    for level in (1, 2):
        seg = sample_walls.levels[level].segments
        assert np.hypot(seg[:, 2] - seg[:, 0], seg[:, 3] - seg[:, 1]).sum() == pytest.approx(213.0, abs=1e-6)


def test_shared_wall_counts_once_and_doors_are_open(sample_walls) -> None:  # type: ignore[no-untyped-def]
    assert _count(sample_walls, 1, (5, 2.5), (15, 2.5)) == 1, "R1 to R2 through their shared wall"
    assert _count(sample_walls, 1, (5, 2.5), (5, 7)) == 0, "R1 to the corridor through its door"
    assert _count(sample_walls, 1, (2, 2.5), (2, 7)) == 1, "R1 to the corridor beside the door"
    assert _count(sample_walls, 1, (5, 2.5), (6, 11)) == 0, "R1 through both doors into R5"
    assert _count(sample_walls, 1, (5, 2.5), (45, 2.5)) == 4, "three dividers and the outline"


def test_floors_follow_level_heights(sample_walls) -> None:  # type: ignore[no-untyped-def]
    assert [sample_walls.levels[n].elevation_m for n in (1, 2)] == [0.0, 3.0]
    assert sample_walls.levels[1].footprint.area == pytest.approx(40 * 14)


def test_two_faces_of_a_wall_merge() -> None:
    faces = np.array([[0, 0, 10, 0], [0, 0.2, 4, 0.2], [4, 0.2, 10, 0.2]])
    merged = merge_collinear(faces)
    assert len(merged) == 1 and merged[0, 1] == pytest.approx(0.1, abs=0.05)
    assert merge_collinear(np.array([[0, 0, 10, 0], [0, 1.0, 10, 1.0]])).shape == (2, 4), "1 m apart: two walls"


@given(st.permutations(range(3)), st.floats(-500, 500), st.floats(0, 3.1))
def test_faces_merge_whatever_the_order_and_place(order: list[int], shift: float, angle: float) -> None:
    # The long face joins two short ones that do not overlap each other.
    faces = np.array([[0, 0.2, 4, 0.2], [0, 0, 10, 0], [5, 0.2, 10, 0.2]])[order]
    c, s = np.cos(angle), np.sin(angle)
    rot = np.array([[c, -s], [s, c]])
    moved = (faces.reshape(-1, 2) @ rot.T + shift).reshape(-1, 4)
    assert len(merge_collinear(moved)) == 1


@pytest.mark.realdata
def test_real_map_has_no_doubled_walls(real_base_map) -> None:  # type: ignore[no-untyped-def]
    walls = build_walls(real_base_map)
    for level in walls.levels.values():
        segs = level.segments
        segs = segs[np.hypot(segs[:, 2] - segs[:, 0], segs[:, 3] - segs[:, 1]) > 1.0]
        mid = (segs[:, :2] + segs[:, 2:]) / 2
        # A short probe across the middle of each wall crosses it once, not twice.
        d = segs[:, 2:] - segs[:, :2]
        n = np.column_stack([-d[:, 1], d[:, 0]]) / np.hypot(d[:, 0], d[:, 1])[:, None]
        crossed = WallIndex(level.segments).count(mid - 0.15 * n, mid + 0.15 * n)
        assert (crossed == 1).mean() > 0.99, f"level {level.level}: {np.bincount(crossed)}"


def test_openings_cut_only_their_wall() -> None:
    walls = np.array([[0, 0, 10, 0], [0, 5, 10, 5.0]])
    out = cut_openings(walls, np.array([[2, 0.1, 3, 0.1]]))
    assert sorted(map(tuple, np.round(out, 6).tolist())) == [(0, 0, 2, 0), (0, 5, 10, 5), (3, 0, 10, 0)]
