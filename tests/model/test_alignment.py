"""Transforms, control-point fits and the alignment of a trajectory with a map's walkable areas."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from osmag_wifi_spec.errors import InsufficientDataError, OsmAgParameterError
from osmag_wifi_spec.model.alignment import Transform2D, align_trajectory, fit_control_points
from osmag_wifi_spec.model.osmag import OsmAgMap
from tests.mapkit import MapKit


def test_a_transform_parses_applies_and_is_stored_short() -> None:
    t = Transform2D.parse(" 1.5, -2, 90, 2")
    assert t.apply([[1.0, 0.0], [0.0, 1.0]]).round(12).tolist() == [[1.5, 0.0], [-0.5, -2.0]]
    assert t.to_tag() == "1.5,-2,90,2" and Transform2D.parse(t.to_tag()) == t
    for bad in ("1,2", "1,2,3,4,5", "a,b,c", "1,2,nan", "1,2,3,0", "1,2,3,-1"):
        with pytest.raises(OsmAgParameterError):
            Transform2D.parse(bad)


@pytest.mark.parametrize("similarity", [False, True])
def test_control_points_fit_rigidly_or_with_a_scale(similarity: bool) -> None:
    rng = np.random.default_rng(4)
    truth = Transform2D(30.0, -12.0, 123.0, 1.25 if similarity else 1.0)
    src = rng.uniform(-20, 20, (6, 2))
    dst = truth.apply(src) + rng.normal(0, 0.05, (6, 2))
    fit = fit_control_points(src, dst, similarity=similarity)
    assert abs(fit.transform.yaw_deg - 123.0) < 0.5 and abs(fit.transform.scale - truth.scale) < 0.01
    assert math.hypot(fit.transform.x - 30.0, fit.transform.y + 12.0) < 0.5
    assert 0.0 < fit.rms_m < 0.15 and fit.max_m >= fit.rms_m
    rigid = fit_control_points(src, truth.apply(src), similarity=False)
    assert (rigid.rms_m > 1.0) == similarity, "a scaled trajectory does not fit rigidly"


def test_too_few_control_points() -> None:
    with pytest.raises(InsufficientDataError, match="two or more"):
        fit_control_points([[0.0, 0.0]], [[1.0, 1.0]])
    with pytest.raises(InsufficientDataError, match="coincide"):
        fit_control_points([[0.0, 0.0], [0.0, 0.0]], [[1.0, 1.0], [2.0, 2.0]])


def _l_building() -> OsmAgMap:
    """An L of two corridors: no symmetry, one answer."""
    kit = MapKit()
    kit.area("A", [(0, 0), (40, 0), (40, 4), (0, 4)], area_type="corridor")
    kit.area("B", [(0, 4), (4, 4), (4, 30), (0, 30)], area_type="corridor")
    kit.passage("AB", (0.0, 4.0), (4.0, 4.0), "A", "B")
    return OsmAgMap.from_document(kit.doc)


def _path(points: list[tuple[float, float]], step: float = 0.25) -> np.ndarray:
    out = []
    for (ax, ay), (bx, by) in itertools.pairwise(points):
        n = max(int(math.hypot(bx - ax, by - ay) / step), 1)
        out += [(ax + (bx - ax) * k / n, ay + (by - ay) * k / n) for k in range(n)]
    return np.array([*out, points[-1]])


def test_a_moved_trajectory_is_aligned_back() -> None:
    m = _l_building()
    truth = _path([(38.0, 2.0), (2.0, 2.0), (2.0, 28.0)])
    move = Transform2D(-50.0, 80.0, 140.0)
    a = align_trajectory(m, move.apply(truth), np.ones(len(truth), dtype=np.int64))
    back = a.best.transform.apply(move.apply(truth))
    assert np.hypot(*(back - truth).T).max() < 0.3
    assert a.best.inside == 1.0 and a.best.crossings == 0 and not a.ambiguous


def test_a_symmetric_building_names_both_answers() -> None:
    kit = MapKit()
    kit.area("A", [(0, 0), (40, 0), (40, 4), (0, 4)], area_type="corridor")
    m = OsmAgMap.from_document(kit.doc)
    truth = _path([(1.0, 2.0), (39.0, 2.0)])
    a = align_trajectory(m, Transform2D(10.0, 10.0, 30.0).apply(truth), np.ones(len(truth), dtype=np.int64))
    assert a.ambiguous and a.second is not None
    turn = abs((a.best.transform.yaw_deg - a.second.transform.yaw_deg + 180) % 360 - 180)
    assert turn == pytest.approx(180.0, abs=2.0), "the corridor read either way"


def test_too_short_a_trajectory_is_not_aligned() -> None:
    with pytest.raises(InsufficientDataError, match="too few to align"):
        align_trajectory(_l_building(), np.zeros((5, 2)), np.ones(5, dtype=np.int64))
