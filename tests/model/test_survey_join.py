"""Joining scans with a trajectory: interpolation, drops, windows, averaging, levels."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from osmag_wifi_spec.errors import OsmAgModelError, OsmAgParseError
from osmag_wifi_spec.io.poses import PoseFormat, Poses
from osmag_wifi_spec.io.scans import NoRowsError, ScanFormat, ScanLog
from osmag_wifi_spec.model.frame import LocalFrame
from osmag_wifi_spec.model.survey_join import (
    JoinOptions,
    Track,
    join_survey,
    poses_on_map,
    track_from_poses,
    window_groups,
)

S = 10**9
T0 = 1_753_940_907 * S
A, B, C = "aa:00:00:00:00:01", "aa:00:00:00:00:02", "aa:00:00:00:00:03"
LEVELS = {1: 0.0, 2: 3.2, 3: 6.4}


def _log(*scans: tuple[float, list[tuple[str, float, float | None]]]) -> ScanLog:
    """Scans at T0 + seconds."""
    ids: dict[str, int] = {}
    rs, bs, rssi, freq = [], [], [], []
    for i, (_, readings) in enumerate(scans):
        for b, r, f in readings:
            rs.append(i)
            bs.append(ids.setdefault(b, len(ids)))
            rssi.append(r)
            freq.append(math.nan if f is None else f)
    return ScanLog(Path("scans.jsonl"), ScanFormat.jsonl,
                   time_ns=np.array([T0 + round(t * S) for t, _ in scans], dtype=np.int64),
                   line=np.arange(1, len(scans) + 1), reading_scan=np.array(rs, dtype=np.int64),
                   bssid_id=np.array(bs, dtype=np.int64), bssids=tuple(ids), rssi=np.array(rssi),
                   freq=np.array(freq))


def _track(times_s: list[float], xy: list[tuple[float, float]], **kw: object) -> Track:
    return Track.from_arrays([T0 + round(t * S) for t in times_s], xy, **kw)  # type: ignore[arg-type]


WALK = _track([0, 100], [(0.0, 0.0), (50.0, 0.0)], level=[1, 1])  # 0.5 m/s along x


def test_position_is_interpolated_at_the_scan_time() -> None:
    fps = join_survey(_log((10, [(A, -50, 5180)]), (30.5, [(A, -60, 5180)])), WALK, levels=LEVELS)
    assert fps.x.tolist() == pytest.approx([5.0, 15.25], abs=1e-9) and fps.y.tolist() == [0.0, 0.0]
    assert fps.time_start_ns.tolist() == [T0 + 10 * S, T0 + 30_500_000_000]


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(0, 100), min_size=1, max_size=20, unique=True))
def test_every_scan_in_the_span_lands_on_the_path(times: list[float]) -> None:
    track = _track([0, 40, 100], [(0.0, 0.0), (20.0, 0.0), (20.0, 30.0)], level=[1, 1, 1])
    fps = join_survey(_log(*((t, [(A, -50.0, None)]) for t in times)), track, levels=LEVELS,
                      options=JoinOptions(window_s=0))
    assert len(fps) == len(times) and fps.dropped["outside_trajectory"] == 0
    t_rel = (fps.time_start_ns - T0) / S
    assert np.allclose(fps.x, np.interp(t_rel, [0, 40, 100], [0, 20, 20]), atol=1e-6)
    assert np.allclose(fps.y, np.interp(t_rel, [0, 40, 100], [0, 0, 30]), atol=1e-6)


def test_scans_outside_the_trajectory_are_dropped_and_counted() -> None:
    fps = join_survey(_log((-1, [(A, -50, None)]), (50, [(A, -50, None)]), (100.001, [(A, -50, None)])),
                      WALK, levels=LEVELS)
    assert len(fps) == 1 and fps.dropped == {"outside_trajectory": 2, "too_fast": 0, "below_lowest_level": 0}
    assert fps.scans == 3 and fps.used == 1


def test_nothing_left_says_why() -> None:
    with pytest.raises(OsmAgModelError) as info:
        join_survey(_log((500, [(A, -50, None)])), WALK, levels=LEVELS)
    message = str(info.value)
    assert "none of the 1 scans can be used: 1 outside the trajectory" in message
    assert "2025-07-31 05:56:47 UTC" in message and "same clock" in message


def test_scans_taken_too_fast_are_dropped() -> None:
    # Rest, a 20 m dash in 4 s (5 m/s), rest.
    track = _track([0, 10, 14, 30], [(0.0, 0.0), (0.0, 0.0), (20.0, 0.0), (20.0, 0.0)], level=[1] * 4)
    log = _log((5, [(A, -50, None)]), (12, [(A, -55, None)]), (20, [(A, -60, None)]))
    fps = join_survey(log, track, levels=LEVELS)
    assert fps.dropped["too_fast"] == 1 and fps.x.tolist() == [0.0, 20.0]
    assert len(join_survey(log, track, levels=LEVELS, options=JoinOptions(max_speed=6))) == 3
    with pytest.raises(OsmAgModelError, match=r"taken faster than 1\.5 m/s"):
        join_survey(_log((12, [(A, -55, None)])), track, levels=LEVELS)


def test_a_window_averages_the_scans_at_one_spot() -> None:
    still = _track([0, 100], [(3.0, 4.0), (3.0, 4.0)], level=[2, 2])
    log = _log((10, [(A, -50, 5180), (B, -70, 2412)]),
               (11, [(A, -54, 5180)]),
               (12, [(C, -80, None), (A, -52, 5180), (B, -74, 2412)]),
               (13.9, [(A, -60, 5180)]),
               (14, [(A, -40, 5180)]))  # 4 s after the first: the next window
    fps = join_survey(log, still, levels=LEVELS)
    assert len(fps) == 2 and fps.samples.tolist() == [4, 1]
    # Per BSSID the mean over the scans that heard it; in the order first heard.
    assert fps.readings(0) == [(A, -54.0, 5180.0), (B, -72.0, 2412.0), (C, -80.0, None)]
    assert fps.readings(1) == [(A, -40.0, 5180.0)]
    assert fps.time_start_ns.tolist() == [T0 + 10 * S, T0 + 14 * S]
    assert fps.time_end_ns.tolist() == [T0 + 13_900_000_000, T0 + 14 * S]
    assert fps.level.tolist() == [2, 2] and (fps.x[0], fps.y[0]) == (3.0, 4.0)
    each = join_survey(log, still, levels=LEVELS, options=JoinOptions(window_s=0))
    assert len(each) == 5 and each.readings(1) == [(A, -54.0, 5180.0)]


def test_a_window_ends_when_the_robot_leaves_the_spot() -> None:
    # 0.4 m/s: scans 1 s apart, the third is 1.2 m (> 1 m) from the first.
    track = _track([0, 100], [(0.0, 0.0), (40.0, 0.0)], level=[1, 1])
    log = _log(*((10 + i, [(A, -50.0 - i, None)]) for i in range(4)))
    fps = join_survey(log, track, levels=LEVELS)
    assert fps.samples.tolist() == [3, 1]
    assert fps.x[0] == pytest.approx(4.4) and fps.readings(0)[0][1] == pytest.approx(-51.0)
    wide = join_survey(log, track, levels=LEVELS, options=JoinOptions(radius_m=2.0))
    assert wide.samples.tolist() == [4]


def _greedy(t: list[int], xy: list[tuple[float, float]], level: list[int], window_ns: int, radius: float) -> list[int]:
    out, g, first = [], -1, -1
    for i in range(len(t)):
        if first < 0 or t[i] - t[first] >= window_ns or level[i] != level[first] or \
                math.dist(xy[i], xy[first]) > radius:
            g, first = g + 1, i
        out.append(g)
    return out


@settings(max_examples=80, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 3 * S), st.floats(-3, 3), st.floats(-3, 3), st.integers(1, 2)),
                min_size=1, max_size=30), st.floats(0.5, 6), st.floats(0.1, 3))
def test_windows_match_the_greedy_rule(steps: list[tuple[int, float, float, int]], window: float,
                                       radius: float) -> None:
    t = np.cumsum([dt for dt, *_ in steps]).astype(np.int64)
    xy = np.cumsum([(x, y) for _, x, y, _ in steps], axis=0)
    level = np.array([lv for *_, lv in steps], dtype=np.int64)
    got = window_groups(t, xy, level, window_s=window, radius_m=radius)
    assert got.tolist() == _greedy(t.tolist(), [tuple(p) for p in xy.tolist()], level.tolist(),
                                   round(window * 1e9), radius)


def test_level_from_z_and_the_map_level_heights() -> None:
    track = _track([0, 10, 20, 30, 40], [(0.0, 0.0)] * 5, z=[0.9, 3.05, 2.8, 6.5, -1.0])
    log = _log(*((t, [(A, -50, None)]) for t in (0, 10, 20, 30, 40)))
    fps = join_survey(log, track, levels=LEVELS, options=JoinOptions(window_s=0))
    # 2.8 is within 0.5 m below level 2's floor (3.2): still level 2; -1.0 is below every floor.
    assert fps.level.tolist() == [1, 2, 2, 3]
    assert fps.dropped["below_lowest_level"] == 1
    forced = join_survey(log, track, levels=LEVELS, options=JoinOptions(window_s=0, level=3))
    assert forced.level.tolist() == [3] * 5


def test_level_column_takes_the_nearest_pose() -> None:
    track = _track([0, 10, 20], [(0.0, 0.0), (0.0, 5.0), (0.0, 10.0)], level=[1, 1, 2])
    fps = join_survey(_log((14, [(A, -50, None)]), (16, [(A, -50, None)])), track, levels=LEVELS,
                      options=JoinOptions(window_s=0))
    assert fps.level.tolist() == [1, 2]


def test_a_window_never_spans_two_levels() -> None:
    track = _track([0, 10, 20], [(0.0, 0.0)] * 3, level=[1, 1, 2])
    fps = join_survey(_log((14, [(A, -50, None)]), (16, [(A, -50, None)])), track, levels=LEVELS)
    assert fps.samples.tolist() == [1, 1] and fps.levels == [1, 2]


def test_without_any_level_the_join_refuses() -> None:
    with pytest.raises(OsmAgModelError, match="no level column and no z") as info:
        join_survey(_log((5, [(A, -50, None)])), _track([0, 10], [(0.0, 0.0)] * 2), levels=LEVELS)
    assert info.value.param == "level" and str(info.value).endswith("or pass level)"), "the CLI names its flag"
    with pytest.raises(OsmAgModelError, match="the map has no levels"):
        join_survey(_log((5, [(A, -50, None)])), _track([0, 10], [(0.0, 0.0)] * 2, z=[0, 0]), levels={})


def test_yaw_is_interpolated_and_averaged_on_the_circle() -> None:
    track = _track([0, 10], [(0.0, 0.0)] * 2, yaw=[3.1, -3.1], level=[1, 1])
    fps = join_survey(_log((4, [(A, -50, None)]), (6, [(A, -50, None)])), track, levels=LEVELS)
    assert len(fps) == 1 and abs(abs(fps.yaw[0]) - math.pi) < 1e-9, "not 0: the robot faced west"
    no_yaw = join_survey(_log((4, [(A, -50, None)])), WALK, levels=LEVELS)
    assert math.isnan(no_yaw.yaw[0])


def test_track_sorts_poses_and_keeps_the_first_of_equal_times() -> None:
    track = _track([10, 0, 10, 5], [(9.0, 9.0), (0.0, 0.0), (1.0, 1.0), (5.0, 5.0)])
    assert ((track.time_ns - T0) // S).tolist() == [0, 5, 10] and track.xy[:, 0].tolist() == [0.0, 5.0, 9.0]
    with pytest.raises(OsmAgModelError, match="needs at least two"):
        join_survey(_log((0, [(A, -50, None)])), _track([0], [(0.0, 0.0)], level=[1]), levels=LEVELS)


def test_lat_lon_poses_are_projected_to_the_local_frame() -> None:
    frame = LocalFrame(31.0, 121.0)
    lat, lon = frame.to_latlon([10.0, 20.0], [5.0, 5.0])
    poses = Poses(Path("p.csv"), PoseFormat.csv, time_ns=np.array([0, S]), line=np.array([2, 3]), xy=None,
                  latlon=np.column_stack([lat, lon]), level=np.array([1, 1]))
    track = track_from_poses(poses, frame)
    assert np.allclose(track.xy, [[10, 5], [20, 5]], atol=1e-6)


@pytest.mark.parametrize("kw", [{"window_s": -1.0}, {"radius_m": 0.0}, {"max_speed": 0.0},
                                {"window_s": float("nan")}])
def test_options_are_checked(kw: dict[str, float]) -> None:
    with pytest.raises(ValueError):
        JoinOptions(**kw)  # type: ignore[arg-type]


def _xy_poses(xy: list[tuple[float, float]], z: list[float] | None = None) -> Poses:
    n = len(xy)
    return Poses(Path("p.csv"), PoseFormat.csv, time_ns=np.arange(n, dtype=np.int64) * S,
                 line=np.arange(2, n + 2), xy=np.array(xy, dtype=float), latlon=None,
                 z=None if z is None else np.array(z, dtype=float), level=np.ones(n, dtype=np.int64))


def test_poses_off_the_map_become_bad_rows() -> None:
    poses = _xy_poses([(0.0, 0.0), (1e300, 10.0), (5.0, 0.0), (0.0, 2e5), (6.0, 0.0)], z=[0, 0, 0, 0, 1e9])
    kept = poses_on_map(poses, LocalFrame(31.0, 121.0))
    assert kept.xy is not None and kept.xy.tolist() == [[0.0, 0.0], [5.0, 0.0]]
    assert kept.line.tolist() == [2, 4] and kept.z is not None and kept.level is not None and len(kept.level) == 2
    assert [(r.line, r.message) for r in kept.bad_rows] == [
        (3, "x, y 1e+300, 10 m is more than 100 km from the map's root node"),
        (5, "x, y 0, 200000 m is more than 100 km from the map's root node"),
        (6, "z 1e+09 m is more than 100 km from the map's root node")]


def test_poses_past_the_pole_are_not_on_earth() -> None:
    poses = _xy_poses([(0.0, 0.0), (0.0, 50_000.0), (0.0, 1.0)])
    kept = poses_on_map(poses, LocalFrame(89.9, 0.0))  # 50 km north of 89.9 degrees is past the pole
    assert kept.line.tolist() == [2, 4]
    assert kept.bad_rows[0].line == 3 and kept.bad_rows[0].message.endswith("not on Earth")


def test_lat_lon_poses_far_from_the_map_are_bad_rows() -> None:
    poses = Poses(Path("p.csv"), PoseFormat.csv, time_ns=np.array([0, S]), line=np.array([2, 3]), xy=None,
                  latlon=np.array([[31.0, 121.0], [-31.0, -59.0]]))  # the map's root, and the antipode
    kept = poses_on_map(poses, LocalFrame(31.0, 121.0))
    assert kept.line.tolist() == [2] and kept.bad_rows[0].message.startswith("lat, lon -31, -59 is more than")


def test_poses_off_the_map_with_strict_or_all_of_them_are_errors() -> None:
    poses = _xy_poses([(0.0, 0.0), (1e300, 0.0)])
    with pytest.raises(OsmAgParseError, match="more than 100 km") as info:
        poses_on_map(poses, LocalFrame(31.0, 121.0), strict=True)
    assert str(info.value).startswith("p.csv:3: x, y 1e+300, 0 m")
    with pytest.raises(NoRowsError, match="no pose is on the map: 2 bad rows skipped, the first at line 2: ") as none:
        poses_on_map(_xy_poses([(1e300, 0.0), (0.0, -1e6)]), LocalFrame(31.0, 121.0))
    assert [r.line for r in none.value.bad_rows] == [2, 3]


def test_a_window_longer_than_any_survey_is_one_window() -> None:
    t = np.array([0, 1, 2], dtype=np.int64) * S
    xy = np.zeros((3, 2))
    for window in (1e308, 4.7e9, float(2**62)):  # round(1e308 * 1e9) overflowed
        assert window_groups(t, xy, np.ones(3, dtype=np.int64), window_s=window, radius_m=1).tolist() == [0, 0, 0]
