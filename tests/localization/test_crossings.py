"""Wall counting: agrees with shapely on random rays; degenerate rays follow the one rule; the sweep is exact."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import given
from hypothesis import strategies as st

from osmag_wifi_spec.localization.crossings import WallIndex
from osmag_wifi_spec.localization.sweep import SweepCounter


def _random_walls(rng: np.random.Generator, n: int = 300) -> np.ndarray:
    a = rng.uniform(0, 100, (n, 2))
    return np.hstack([a, a + rng.normal(0, 6, (n, 2))])


def test_counts_match_shapely_on_random_rays() -> None:
    rng = np.random.default_rng(7)
    walls = _random_walls(rng)
    p, q = rng.uniform(0, 100, (400, 2)), rng.uniform(0, 100, (400, 2))
    ours = WallIndex(walls).count(p, q)
    lines = shapely.linestrings(walls.reshape(-1, 2, 2))
    rays = shapely.linestrings(np.stack([p, q], axis=1))
    exact = np.array([int(shapely.crosses(r, lines).sum()) for r in rays])
    assert (ours == exact).all()
    assert exact.max() > 3, "the test rays do cross several walls"


W = WallIndex(np.array([
    [0, -5, 0, 0], [0, 0, 0, 5],        # a straight wall x=0 in two pieces, joint at (0, 0)
    [10, 0, 12, 2], [12, 2, 14, 0],     # a corner pointing up at (12, 2)
    [20, -1, 24, -1],                   # a wall along y=-1
    [30, -5, 30, -1], [30, 1, 30, 5],   # a wall x=30 with a door between y=-1 and y=1
], dtype=float))


@pytest.mark.parametrize(
    ("p", "q", "walls"),
    [
        ((-1, 0), (1, 0), 1),       # through the joint of a straight wall
        ((-1, -1), (1, 1), 1),      # through the joint, diagonally
        ((8, 2), (16, 2), 0),       # grazing the corner's tip
        ((10, -1), (14, 3), 1),     # across one leg of the corner, exactly through its tip
        ((18, -1), (26, -1), 0),    # along a wall
        ((0, 0), (-3, 1), 0),       # starting on a wall, leaving it
        ((28, 0), (32, 0), 0),      # through the door
        ((28, 1), (32, 1), 0),      # through the door, touching its jamb
        ((28, 3), (32, 3), 1),      # beside the door
    ],
)
def test_degenerate_rays(p: tuple[float, float], q: tuple[float, float], walls: int) -> None:
    assert int(W.count(np.array([p], float), np.array([q], float))[0]) == walls
    # The sweep follows the same rule, from either end of the ray, except for a ray
    # grazing a corner with both legs on its counter-clockwise side (module docstring).
    for a, b in ((p, q), (q, p)):
        if (a, b) in (((16, 2), (8, 2)), ((-3, 1), (0, 0))):
            continue
        sweep = SweepCounter(np.array([a], float), {1: W.segments})
        assert int(sweep.count(np.zeros(1, int), np.ones(1, int), np.array([b], float))[0]) == walls, (a, b)


@given(st.floats(0.05, 0.95), st.floats(0, 2 * np.pi), st.floats(0.01, 3.1), st.floats(-300, 300))
def test_a_ray_through_a_joint_crosses_once(s: float, turn: float, slant: float, shift: float) -> None:
    # A straight wall in two pieces, crossed exactly through the joint, at any angle and place.
    c, t = np.cos(turn), np.sin(turn)
    joint = np.array([shift, -shift / 3])
    along = np.array([c, t])
    walls = np.hstack([joint - 3 * along, joint, joint, joint + 4 * along])[None].reshape(2, 4)
    direction = np.array([np.cos(turn + slant), np.sin(turn + slant)])
    p = joint - s * 10 * direction
    q = p + 10 * direction
    assert WallIndex(walls).count(p[None], q[None]).tolist() == [1]


@given(st.floats(0, 2 * np.pi), st.floats(0.2, 2.9))
def test_a_ray_starting_on_a_wall_crosses_it_by_the_shift_rule(turn: float, slant: float) -> None:
    # Leaving a wall from a point inside it: shifted either way the ray misses
    # the wall on one side, so it counts 0; the far wall counts 1.
    along = np.array([np.cos(turn), np.sin(turn)])
    normal = np.array([-along[1], along[0]])
    walls = np.array([[*(-50 * along), *(50 * along)], [*(-50 * along + 3 * normal), *(50 * along + 3 * normal)]])
    direction = np.cos(slant) * along + np.sin(slant) * normal
    q = direction * 4 / np.sin(slant)
    assert WallIndex(walls).count(np.zeros((1, 2)), q[None]).tolist() == [1]


def test_walls_at_piece_boundaries_and_long_rays() -> None:
    # Rays are looked up in 12 m pieces: a wall exactly at a boundary counts once.
    walls = np.array([[12.0 * k, -1, 12.0 * k, 1] for k in range(1, 9)])
    assert WallIndex(walls).count(np.array([[0.0, 0]]), np.array([[100.0, 0]])).tolist() == [8]
    far = WallIndex(np.array([[0.0, -1, 0, 1]])).count(np.array([[-5e4, 0.0]] * 50), np.array([[5e4, 0.0]] * 50))
    assert far.tolist() == [1] * 50


def test_empty_and_zero_length() -> None:
    assert WallIndex(np.zeros((0, 4))).count(np.zeros((3, 2)), np.ones((3, 2))).tolist() == [0, 0, 0]
    assert W.count(np.array([[5.0, 5]]), np.array([[5.0, 5]])).tolist() == [0]


def test_sweep_equals_exact_counts() -> None:
    rng = np.random.default_rng(3)
    walls = _random_walls(rng, 200)
    origins = rng.uniform(20, 80, (5, 2))
    sweep = SweepCounter(origins, {1: walls})
    o = rng.integers(0, 5, 3000)
    xy = rng.uniform(0, 100, (3000, 2))
    counts = sweep.count(o, np.ones(3000, int), xy)
    exact = WallIndex(walls).count(origins[o], xy)
    assert (counts == exact).all() and exact.max() > 3
    # A stretch [lo, hi) of each ray counts as the exact count of that piece.
    v = xy - origins[o]
    u = v / np.hypot(v[:, 0], v[:, 1])[:, None]
    lo = rng.uniform(0, 20, 3000)
    hi = lo + rng.uniform(0, 40, 3000)
    piece = WallIndex(walls).count(origins[o] + lo[:, None] * u, origins[o] + hi[:, None] * u)
    assert (sweep.count(o, np.ones(3000, int), xy, lo, hi) == piece).all()


def test_a_fan_counts_what_count_counts() -> None:
    # The localizer's path (one origin, its rays sorted once, pairs settled by reach) against the
    # general one, stretch by stretch: the same counts, also for rays of zero length or stretch.
    rng = np.random.default_rng(11)
    walls = {1: _random_walls(rng, 250), 2: _random_walls(rng, 150)}
    origins = rng.uniform(20, 80, (3, 2))
    sweep = SweepCounter(origins, walls, weights={1: rng.uniform(1, 9, 250), 2: rng.uniform(1, 9, 150)})
    plain = SweepCounter(origins, walls)
    xy = np.vstack([rng.uniform(-20, 120, (4000, 2)), origins[1]])
    n = len(xy)
    f0 = {1: np.where(rng.random(n) < 0.5, 0.0, rng.uniform(0, 1, n)), 2: rng.uniform(0, 1, n)}
    f1 = {lv: np.where(rng.random(n) < 0.2, f0[lv], np.minimum(f0[lv] + rng.uniform(0, 1, n), 1.0)) for lv in f0}
    d = np.hypot(xy[:, 0] - origins[1, 0], xy[:, 1] - origins[1, 1])
    for counter in (plain, sweep):
        want = sum(counter.count(np.ones(n, int), np.full(n, lv), xy, f0[lv] * d, f1[lv] * d) for lv in (1, 2))
        got = counter.fan(1, xy, {lv: (f0[lv], f1[lv]) for lv in (1, 2)})
        np.testing.assert_allclose(got, want, rtol=1e-12)
        if counter is plain:
            assert (got == want).all() and want.max() > 5


def test_sweep_weights_levels_and_far_rays() -> None:
    walls = {1: np.array([[2.0, -1, 2, 1], [4, -1, 4, 1], [6, -1, 6, 1]]), 2: np.array([[3.0, -1, 3, 1]])}
    sweep = SweepCounter(np.zeros((1, 2)), walls, weights={1: np.array([1.0, 10, 100]), 2: np.array([5.0])})
    one = np.zeros(3, int)
    far = np.array([[10.0, 0], [5, 0], [1e6, 0]])
    assert sweep.count(one, np.array([1, 1, 2]), far).tolist() == [111.0, 11.0, 5.0]
    assert sweep.count(one, np.array([1, 7, 1]), far).tolist() == [111.0, 0.0, 111.0], "a level without walls"


def test_sweep_rays_through_a_joint_and_walls_at_the_origin() -> None:
    # Directions wrap round at 0 / 2 pi: a wall across the +x axis counts once.
    across = np.array([[5.0, -1, 5, 1], [0, 3, -3, 3]])
    ends = np.array([[10.0, 0], [10, 1e-12], [10, -1e-12], [-1, 5]])
    sweep = SweepCounter(np.zeros((1, 2)), {1: across})
    assert sweep.count(np.zeros(4, int), np.ones(4, int), ends).tolist() == [1.0, 1.0, 1.0, 1.0]
    # A straight wall in two pieces, crossed through the joint, counts once.
    joint = SweepCounter(np.zeros((1, 2)), {1: np.array([[5.0, -1, 5, 0], [5, 0, 5, 1]])})
    assert joint.count(np.zeros(1, int), np.ones(1, int), np.array([[9.0, 0]])).tolist() == [1.0]
    # Walls meeting at the AP (an AP mounted at a corner) block nothing, as for WallIndex.
    corner = np.array([[0.0, 0, 10, 10], [0, 0, -10, 10]])
    pts = np.array([[5.0, -5], [-5, -5], [0, -5], [5, 1]])
    got = SweepCounter(np.zeros((1, 2)), {1: corner}).count(np.zeros(4, int), np.ones(4, int), pts)
    assert got.tolist() == WallIndex(corner).count(np.zeros((4, 2)), pts).tolist() == [0, 0, 0, 0]


def test_the_documented_examples_hold() -> None:
    import doctest

    from osmag_wifi_spec.localization import crossings

    result = doctest.testmod(crossings)
    assert result.failed == 0 and result.attempted >= 2, result
