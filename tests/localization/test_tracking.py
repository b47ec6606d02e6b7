"""The tracker on the sample building: motion along the map, fusion over scans, recovery, smoothing, odometry."""

from __future__ import annotations

import math

import numpy as np
import pytest

from osmag_wifi_spec.errors import OsmAgParameterError
from osmag_wifi_spec.localization.localizer import Localizer, Reading, Scan
from osmag_wifi_spec.localization.tracking import (
    MAX_STEPS,
    SHARED_ERROR,
    MotionModel,
    Odometry,
    OdometryTrack,
    TimedScans,
    Tracker,
    TrackFix,
    track_scans,
)
from osmag_wifi_spec.model.osmag import OsmAgMap

#: A corridor walk on level 1 of the sample (y 10 m), west to east, then back.
CORRIDOR = [(x, 10.0) for x in np.arange(5.0, 41.0, 1.4)]
#: A walk with turns on level 1: east along the corridor, north through the door of room R6, west in it,
#: and back the same way.
_THERE = ([(x, 10.0) for x in np.arange(5.0, 21.0, 1.4)] + [(21.0, y) for y in np.arange(10.0, 15.6, 1.4)]
          + [(x, 15.6) for x in np.arange(21.0, 15.0, -1.4)])
TURNING = _THERE + _THERE[-2::-1]


@pytest.fixture(scope="module")
def motion(localizer: Localizer) -> MotionModel:
    return MotionModel(localizer)


def _index(loc: Localizer, x: float, y: float, level: int) -> int:
    xy, lv = loc.candidate_xy, loc.candidate_level
    return int(np.argmin(np.hypot(xy[:, 0] - x, xy[:, 1] - y) + 1e6 * (lv != level)))


def _scan(loc: Localizer, x: float, y: float, level: int, rng: np.random.Generator, noise_db: float) -> Scan:
    """What the model predicts at the candidate nearest (x, y), plus noise, from each AP's first 5 GHz BSSID."""
    i = _index(loc, x, y, level)
    out = []
    for k, ap in enumerate(loc.aps):
        rssi = float(loc.predicted_rssi(k, "5G")[i]) - loc.model.rx_offset + rng.normal(0.0, noise_db)
        if rssi > -95:
            out.append(Reading(ap.bssids["5G"][0], min(rssi, -1.0), 5180.0))
    return Scan.of(out)


def _walk(loc: Localizer, seed: int, noise_db: float = 8.0,
          path: list[tuple[float, float]] = CORRIDOR) -> list[Scan]:
    rng = np.random.default_rng(seed)
    return [_scan(loc, x, y, 1, rng, noise_db) for x, y in path]


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_tracking_beats_single_scans_on_a_noisy_walk(localizer: Localizer, motion: MotionModel, seed: int) -> None:
    scans = _walk(localizer, seed)
    tracker = Tracker(localizer, motion=motion)
    causal = [tracker.update(s, 2.0 * k) for k, s in enumerate(scans)]
    single = [localizer.locate(s) for s in scans]

    def mean_error(fixes: list) -> float:  # type: ignore[type-arg]
        return float(np.mean([math.hypot(f.x - x, f.y - y) for f, (x, y) in zip(fixes, CORRIDOR, strict=True)]))

    assert mean_error(causal) < mean_error(single)
    assert mean_error(tracker.smooth()) < mean_error(single)
    assert sum(f.level == 1 for f in causal) >= sum(f.level == 1 for f in single)


def test_a_receiver_that_keeps_going_is_followed_not_trailed(localizer: Localizer, motion: MotionModel) -> None:
    # Eastward at 0.7 m/s: a prior that only spreads keeps the causal fixes behind (west of) the
    # receiver; moving it by the recent fixes' velocity first takes part of that lag away.
    lag = {}
    for gain in (0.0, 0.5):
        behind = []
        for seed in range(1, 7):
            tracker = Tracker(localizer, motion=motion, velocity_gain=gain)
            fixes = [tracker.update(s, 2.0 * k) for k, s in enumerate(_walk(localizer, seed))]
            behind += [x - f.x for f, (x, _) in zip(fixes[5:], CORRIDOR[5:], strict=True)]
        lag[gain] = float(np.mean(behind))
    assert lag[0.0] > 0.5, "without the velocity prior the track trails the receiver"
    assert lag[0.5] < 0.9 * lag[0.0]
    with pytest.raises(OsmAgParameterError, match="velocity_gain"):
        Tracker(localizer, motion=motion, velocity_gain=1.5)


def test_fixes_carry_their_time_and_the_fix_fields(localizer: Localizer, motion: MotionModel) -> None:
    scans = _walk(localizer, 4)[:5]
    tracker = Tracker(localizer, motion=motion)
    fixes = [tracker.update(s, 10.0 + 3 * k) for k, s in enumerate(scans)]
    assert [f.t for f in fixes] == [10.0, 13.0, 16.0, 19.0, 22.0]
    assert [f.t for f in tracker.smooth()] == [f.t for f in fixes]
    assert all(f.sigma_m > 0 and len(f.aps_used) > 0 for f in fixes)


def test_tracked_sigma_keeps_the_error_the_scans_share(localizer: Localizer, motion: MotionModel) -> None:
    # Fusing scans narrows the belief, but the errors its scans share do not average out: a tracked
    # fix is never surer than that share of the surest scan it fused, and no less often right than single scans.
    tracked, single = [], []
    for seed in range(1, 7):
        scans = _walk(localizer, seed)
        tracker = Tracker(localizer, motion=motion)
        surest = math.inf
        for k, (scan, (x, y)) in enumerate(zip(scans, CORRIDOR, strict=True)):
            f, alone = tracker.update(scan, 2.0 * k), localizer.locate(scan)
            surest = min(surest, alone.sigma_m)
            assert f.sigma_m >= math.sqrt(SHARED_ERROR) * surest * 0.999
            tracked.append(math.hypot(f.x - x, f.y - y) <= f.sigma_m)
            single.append(math.hypot(alone.x - x, alone.y - y) <= alone.sigma_m)
    assert np.mean(tracked) >= np.mean(single)


def test_one_vague_scan_does_not_make_a_steady_track_unsure(localizer: Localizer, motion: MotionModel) -> None:
    # A scan that hears only its strongest AP locates alone with a wide sigma; the track, fused over the
    # scans before it, hardly moves, and its sigma_m must not jump to the vague scan's.
    scans = _walk(localizer, 3, noise_db=4.0)
    tracker = Tracker(localizer, motion=motion)
    before = [tracker.update(scan, 2.0 * k) for k, scan in enumerate(scans[:15])]
    strongest = max(scans[15].readings, key=lambda r: r.rssi)
    vague = Scan.of([strongest])
    alone = localizer.locate(vague)
    after = tracker.update(vague, 30.0)
    assert alone.sigma_m > 2.0 * before[-1].sigma_m, "the vague scan alone is unsure"
    assert after.sigma_m < 1.5 * before[-1].sigma_m


def test_time_going_back_is_refused(localizer: Localizer, motion: MotionModel) -> None:
    tracker = Tracker(localizer, motion=motion)
    scans = _walk(localizer, 5)
    tracker.update(scans[0], 5.0)
    with pytest.raises(OsmAgParameterError, match="before the previous"):
        tracker.update(scans[1], 4.0)


def test_a_scan_without_a_known_ap_only_moves_the_track(localizer: Localizer, motion: MotionModel) -> None:
    tracker = Tracker(localizer, motion=motion)
    scans = _walk(localizer, 6)
    for k, s in enumerate(scans[:6]):
        before = tracker.update(s, 2.0 * k)
    blind = tracker.update(Scan.of([Reading("aa:bb:cc:dd:ee:ff", -50.0, 5180.0)]), 12.0)
    assert blind.aps_used == () and blind.unknown_bssids == 1
    assert math.hypot(blind.x - before.x, blind.y - before.y) < 3.0, "the prediction stays near the track"
    assert blind.sigma_m >= before.sigma_m * 0.9


def test_motion_does_not_cross_walls(localizer: Localizer, motion: MotionModel) -> None:
    # Room R1 (x 3-13, y 3-8.5) and room R2 (x 13-23) share a wall at x 13 with no door.
    i = _index(localizer, 12.0, 5.0, 1)
    b = np.zeros(motion.n, dtype=np.float32)
    b[i] = 1.0
    b = motion.p @ (motion.p @ b)
    xy = localizer.candidate_xy
    beyond = (xy[:, 0] > 13.0) & (xy[:, 1] < 8.5) & (localizer.candidate_level == 1)
    near = (np.abs(xy[:, 0] - 12.0) <= 1.0) & (np.abs(xy[:, 1] - 5.0) <= 1.0)
    assert b[beyond].sum() == 0.0
    assert b[near].sum() > 0.2, "the belief spreads within the room"


def test_levels_change_only_through_the_stairs(localizer: Localizer, motion: MotionModel) -> None:
    lv = localizer.candidate_level

    def upstairs_after(x: float, y: float, steps: int) -> float:
        b = np.zeros(motion.n, dtype=np.float32)
        b[_index(localizer, x, y, 1)] = 1.0
        for _ in range(steps):
            b = motion.p @ b
        return float(b[lv == 2].sum())

    assert upstairs_after(40.0, 14.0, 3) > 0.05, "the stairwell (x 37-43, y 11.5-17) leads up"
    assert upstairs_after(8.0, 5.0, 6) == 0.0, "a room far from the stairs does not"


def test_a_kidnapped_track_comes_back(localizer: Localizer, motion: MotionModel) -> None:
    rng = np.random.default_rng(7)
    tracker = Tracker(localizer, motion=motion)
    for k in range(10):
        tracker.update(_scan(localizer, 5.0 + k, 10.0, 1, rng, 3.0), 2.0 * k)
    # Teleported to room R6 on level 2.
    errors = []
    for k in range(8):
        f = tracker.update(_scan(localizer, 20.0, 14.0, 2, rng, 3.0), 20.0 + 2.0 * k)
        errors.append(math.hypot(f.x - 20.0, f.y - 14.0) if f.level == 2 else math.inf)
    assert min(errors[:5]) <= 3.0, errors


def test_smoothing_needs_the_history(localizer: Localizer, motion: MotionModel) -> None:
    tracker = Tracker(localizer, motion=motion, history=False)
    tracker.update(_walk(localizer, 8)[0], 0.0)
    with pytest.raises(OsmAgParameterError, match="no history"):
        tracker.smooth()


def _turned(k: int, heading: float, path: list[tuple[float, float]] = CORRIDOR) -> Odometry | None:
    """A walk's step to scan ``k`` as odometry sees it, in a frame the map turns by ``heading``."""
    if k == 0:
        return None
    dx, dy = path[k][0] - path[k - 1][0], path[k][1] - path[k - 1][1]
    c, s = math.cos(heading), math.sin(heading)
    return Odometry(c * dx + s * dy, -s * dx + c * dy)


def _errors(fixes: list, path: list[tuple[float, float]] = CORRIDOR) -> list[float]:  # type: ignore[type-arg]
    return [math.hypot(f.x - x, f.y - y) for f, (x, y) in zip(fixes, path, strict=True)]


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_the_odometry_heading_is_found_in_the_filter(localizer: Localizer, motion: MotionModel, seed: int) -> None:
    # Odometry in a frame turned by 77° (between the filter's first headings, 30° apart), never told:
    # the headings weighed by how well they predict the scans find it, and the track with the turned
    # odometry is about as good as with odometry in the map's own frame.
    heading = math.radians(77.0)
    scans = _walk(localizer, seed, noise_db=4.0, path=TURNING)
    turned, straight = Tracker(localizer, motion=motion), Tracker(localizer, motion=motion)
    fixes = [turned.update(s, 2.0 * k, _turned(k, heading, TURNING)) for k, s in enumerate(scans)]
    aligned = [straight.update(s, 2.0 * k, _turned(k, 0.0, TURNING)) for k, s in enumerate(scans)]
    assert turned.heading_offset is not None
    assert abs(math.remainder(turned.heading_offset - heading, 2 * math.pi)) < math.radians(10)
    kept = [a for a, _ in turned.heading_weights]
    assert kept, "the filter weighs headings"
    assert all(abs(math.remainder(a - heading, 2 * math.pi)) < math.radians(30) for a in kept), "the far ones dropped"
    assert np.mean(_errors(fixes, TURNING)[10:]) < np.mean(_errors(aligned, TURNING)[10:]) + 0.5
    assert (np.mean(_errors(turned.smooth(), TURNING)[10:])
            < np.mean(_errors(straight.smooth(), TURNING)[10:]) + 0.5)


def test_odometry_heading_fitted_to_the_scans_own_fixes_helps(localizer: Localizer, motion: MotionModel) -> None:
    # The default: the heading fitted to the scans' own fixes (heading_hypotheses=0), on noisier scans.
    scans = _walk(localizer, 9, noise_db=10.0)
    heading = math.radians(70.0)
    tracker = Tracker(localizer, motion=motion, heading_hypotheses=0)
    plain = Tracker(localizer, motion=motion)
    odo = [tracker.update(scan, 2.0 * k, _turned(k, heading)) for k, scan in enumerate(scans)]
    without = [plain.update(scan, 2.0 * k) for k, scan in enumerate(scans)]
    assert tracker.heading_offset is not None
    assert abs(math.remainder(tracker.heading_offset - heading, 2 * math.pi)) < math.radians(20)
    assert np.mean(_errors(odo)[10:]) < np.mean(_errors(without)[10:])
    with pytest.raises(OsmAgParameterError, match="heading_hypotheses"):
        Tracker(localizer, motion=motion, heading_hypotheses=-1)


def _blind_runs(localizer: Localizer, motion: MotionModel, scans: list[Scan], **options: int
                ) -> dict[bool, list[TrackFix]]:
    """With and without odometry of 1.4 m east a step: 15 scans, then 5 that hear no AP of the map."""
    blind = Scan.of([Reading("aa:bb:cc:dd:ee:ff", -50.0, 5180.0)])
    runs = {}
    for odometry in (True, False):
        tracker = Tracker(localizer, motion=motion, **options)
        for k in range(15):
            tracker.update(scans[k], 2.0 * k, Odometry(1.4, 0.0) if odometry and k else None)
        runs[odometry] = [tracker.update(blind, 30.0 + 2.0 * j, Odometry(1.4, 0.0) if odometry else None)
                          for j in range(5)]
    return runs


def test_odometry_carries_the_track_through_blind_scans(localizer: Localizer, motion: MotionModel) -> None:
    # Scans that hear no AP of the map, 1.4 m apart east: with odometry the prediction moves with the
    # receiver and stays about as sure as its drift allows; without, it only spreads where it was.
    # (The heading fitted to the scans' own fixes: the noisy corridor does not settle weighed headings.)
    runs = _blind_runs(localizer, motion, _walk(localizer, 9), heading_hypotheses=0)
    moved = runs[True][-1].x - runs[True][0].x
    assert 4.6 <= moved <= 6.6, "four steps of 1.4 m"
    assert runs[True][-1].sigma_m < runs[False][-1].sigma_m
    assert runs[True][-1].sigma_m - runs[True][0].sigma_m < 1.5


def test_weighed_headings_carry_the_track_through_blind_scans(localizer: Localizer, motion: MotionModel) -> None:
    # As above with the headings weighed in the filter (the default): along a straight corridor they stay a few
    # degrees apart (its walls take up a small turn), so the prediction spreads by that doubt too.
    runs = _blind_runs(localizer, motion, _walk(localizer, 9, noise_db=4.0))
    moved = runs[True][-1].x - runs[True][0].x
    assert 4.6 <= moved <= 6.6, "four steps of 1.4 m"
    assert runs[True][-1].sigma_m < runs[False][-1].sigma_m
    grown = {k: v[-1].sigma_m - v[0].sigma_m for k, v in runs.items()}
    assert grown[True] < 0.5 * grown[False], grown


def test_a_step_moves_the_belief_by_its_length_split_between_cells(localizer: Localizer) -> None:
    from osmag_wifi_spec.localization.tracking import _Cells, _Shift

    cells = _Cells(localizer)
    assert cells.place is not None, "the localizer's candidates sit on one grid"
    xy = localizer.candidate_xy
    start = _index(localizer, 20.0, 10.0, 1)
    b = np.zeros(len(xy), dtype=np.float32)
    b[start] = 1.0
    general = _Cells(localizer)
    general.place = None  # the per-candidate path, for maps whose candidates are not on one grid
    for d in (np.array([1.4, 0.0]), np.array([0.3, -0.6])):
        moved = _Shift.of(cells, d).forward(b)
        assert float(moved.sum()) == pytest.approx(1.0)
        assert moved @ xy == pytest.approx(xy[start] + d, abs=1e-4), "the mass's centre moves by the step"
        assert np.allclose(moved, _Shift.of(general, d).forward(b), atol=1e-6)


def test_timed_scans_are_sorted_and_merged() -> None:
    a, b, c = (Scan.of([Reading(f"aa:bb:cc:dd:ee:0{i}", -50.0)]) for i in range(3))
    timed = TimedScans.of([30, 10, 30], [a, b, c])
    assert timed.reordered and timed.merged == 1
    assert timed.time_ns.tolist() == [10, 30]
    assert timed.scans[1].samples == a.samples + c.samples


def test_odometry_that_misses_the_scans_names_both_spans(localizer: Localizer) -> None:
    odo = OdometryTrack(np.array([100, 200]) * 10**9, np.zeros((2, 2)))
    scans = TimedScans.of(np.array([300, 310]) * 10**9, _walk(localizer, 10)[:2])
    with pytest.raises(OsmAgParameterError, match=r"odometry \(100.000 to 200.000 s.*scans \(300.000 to 310.000 s"):
        track_scans(localizer, scans, max_gap_s=60.0, odometry=odo)


def test_a_gap_starts_a_new_track(localizer: Localizer) -> None:
    scans = _walk(localizer, 11)[:6]
    t = np.array([0, 2, 4, 100, 102, 104]) * 10**9
    tracks = track_scans(localizer, TimedScans.of(t, scans), max_gap_s=60.0, smooth=True)
    assert [len(tr.fixes) for tr in tracks] == [3, 3]
    assert tracks[1].fixes[0].t == 0.0


def test_real_map_kernel_is_sparse_and_the_real_walks_track(real_data, tmp_path) -> None:  # type: ignore[no-untyped-def]
    pytest.importorskip("scipy")
    from osmag_wifi_spec.io import read_map_document
    from osmag_wifi_spec.localization.evaluate import evaluate, evaluate_walks
    from osmag_wifi_spec.localization.walks import split_walks
    from osmag_wifi_spec.model.wifi import in_frame

    loc = Localizer(OsmAgMap.from_document(read_map_document(real_data / "AP_MAP.osm"), warn=False))
    mm = MotionModel(loc)
    assert mm.p.nnz < 40 * mm.n, "a sparse kernel, not all pairs"
    tests = in_frame(OsmAgMap.from_document(read_map_document(real_data / "FingerprintedAreas.osm"),
                                            warn=False).fingerprints, loc.frame)
    smoothed = evaluate_walks(loc, split_walks(tests), smooth=True).metrics()
    single = evaluate(loc, tests).metrics()
    assert smoothed["floor_accuracy"] == 1.0
    assert smoothed["mean_m"] < single["mean_m"]


test_real_map_kernel_is_sparse_and_the_real_walks_track = pytest.mark.realdata(
    pytest.mark.slow(test_real_map_kernel_is_sparse_and_the_real_walks_track))


def test_a_large_declared_odometry_error_spreads_evenly_and_does_not_pile_up(localizer: Localizer,
                                                                             motion: MotionModel) -> None:
    # An odometry declared far worse than one step's diffusion can spend: the surplus goes to the even
    # spread (as a long gap does), and a short step after it spreads no more than a short step should.
    tracker = Tracker(localizer, motion=motion, odometry_noise_m=20.0, heading_hypotheses=0)
    spent = [tracker._odometry_steps(Odometry(1.4, 0.0)) for _ in range(5)]
    assert all(m == MAX_STEPS and 0.0 < rest < 1.0 for m, rest in spent)
    assert spent[-1][1] == pytest.approx(spent[0][1], abs=0.01), "the surplus is not carried into the next step"
    quiet = Tracker(localizer, motion=motion, odometry_noise_m=0.1, heading_hypotheses=0)
    assert quiet._odometry_steps(Odometry(1.4, 0.0))[1] == 0.0
