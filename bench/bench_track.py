"""Tracking against single-scan localization: real walks and simulated walks, accuracy and speed.

    python bench/bench_track.py [--seeds 0 1 2] [--walks 10] [--skip-real] [--skip-sim]

Prints, for the issue's targets:

* real data: the 66 FingerprintedAreas.osm scans tracked as the walks their
  ``time_start_ns`` give (gaps over 60 s), uncalibrated and calibrated on the
  other folds (6 folds), causal and smoothed, against each scan located alone;
* simulated walks through the real building: the survey simulator's readings
  along its robot path (0.7 m/s, a scan every 2 s, 40 scans a walk) from the
  48 APs of AP_MAP.osm, located on the AP map the pipeline makes from a
  simulated survey of 1,500 scans of the same world (``fit-model`` with no AP
  given, then ``localize-aps``), on several seeds and in a second world with
  other physics (8 dB shadowing); causal without and
  with odometry (``simulate --walks``'s: true steps with 3 % scale error and
  5 cm noise, rotated by an unknown heading), and smoothed without and with odometry; with
  odometry both with headings weighed in the filter (the default) and with the heading fitted to
  the scans' own fixes (``heading_hypotheses=0``);
* the median time of one update on the real AP map, the share of errors
  within sigma_m, and a kidnapping test (the receiver jumps mid-walk; scans
  until the track is back within 3 m).
"""

from __future__ import annotations

import argparse
import math
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from osmag_wifi_spec.io import read_map_document
from osmag_wifi_spec.localization import simulate
from osmag_wifi_spec.localization.calibrate import cross_validate
from osmag_wifi_spec.localization.evaluate import Evaluation, evaluate, evaluate_walks, evaluate_walks_cv
from osmag_wifi_spec.localization.localizer import Localizer, NoFixError, Reading, Scan
from osmag_wifi_spec.localization.tracking import HEADING_HYPOTHESES, MotionModel, Odometry, Tracker
from osmag_wifi_spec.localization.walks import split_walks
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.wifi import in_frame

DATA = Path(__file__).resolve().parent.parent.parent / "shared" / "data" / "shanghaitech"
SPEED = 0.7
PERIOD_S = 2.0
WALK = 40
SKIP = 5  # the simulated targets count errors after the first 5 scans of a walk
NAMES = ("single", "causal", "smoothed", "odometry", "odometry smoothed", "odo, fit heading", "odo, fit, smoothed")


def stats(e: list[float] | np.ndarray) -> str:
    a = np.asarray(e, dtype=float)
    return f"mean {a.mean():5.2f}  p95 {np.percentile(a, 95):5.2f}"


def row(name: str, ev: Evaluation) -> None:
    m = ev.metrics()
    print(f"  {name:<34} mean {m['mean_m']:5.2f}  p95 {m['p95_m']:5.2f}  level {m['floor_accuracy']:.1%}"
          f"  within sigma {m['within_sigma']:.0%}")


def real(ap_map: OsmAgMap) -> Localizer:
    loc = Localizer(ap_map)
    tests = in_frame(OsmAgMap.from_document(read_map_document(DATA / "FingerprintedAreas.osm")).fingerprints,
                     loc.frame)
    walks = split_walks(tests)
    print(f"real data: {len(tests)} scans, walks of {[len(w) for w in walks]}")
    row("single scan, uncalibrated", evaluate(loc, tests))
    row("track causal, uncalibrated", evaluate_walks(loc, walks))
    row("track smoothed, uncalibrated", evaluate_walks(loc, walks, smooth=True))
    row("single scan, 6-fold calibrated", cross_validate(loc, tests, 6)[0])
    row("track causal, 6-fold calibrated", evaluate_walks_cv(6, loc, tests, walks)[0])
    row("track smoothed, 6-fold calibrated", evaluate_walks_cv(6, loc, tests, walks, smooth=True)[0])
    return loc


@dataclass
class SimWalk:
    xy: np.ndarray
    level: np.ndarray
    scans: list[Scan]
    odometry: np.ndarray
    #: The odometry frame's rotation to the map (rad): what the tracker estimates.
    heading: float = 0.0


#: The worlds simulated: the simulator's own physics, and one with stronger walls, floors and shadowing.
WORLDS = {
    "simulator's physics, 6 dB": (None, 6.0),
    "other physics (n 2.8, walls 9 dB, floors 20 dB), 8 dB": (
        {"5G": simulate.TruthBand(-38.0, 2.8, 9.0, 20.0, simulate.TRUTH["5G"].channels),
         "2G4": simulate.TruthBand(-33.0, 2.6, 7.0, 17.0, simulate.TRUTH["2G4"].channels)}, 8.0),
}


def world_ap_map(seed: int, sigma: float, tmp: Path) -> OsmAgMap:
    """The AP map the pipeline places from a simulated survey of 1500 scans: fit-model (no AP given), localize-aps."""
    base = OsmAgMap.from_document(read_map_document(DATA / "base_map.osm"), warn=False)
    truth = OsmAgMap.from_document(read_map_document(DATA / "AP_MAP.osm"), warn=False).access_points
    survey = simulate.simulate_survey(base, truth, points=1500, sigma=sigma, seed=seed)
    simulate.apply_survey(base, survey)
    (tmp / "survey.osm").write_bytes(base.document.to_bytes())
    tool = [sys.executable, "-m", "osmag_wifi_spec", "-q"]
    subprocess.run([*tool, "fit-model", str(tmp / "survey.osm"), "-o", str(tmp / "fitted.osm"), "--overwrite"],
                   check=True, stdout=subprocess.DEVNULL)
    subprocess.run([*tool, "localize-aps", str(tmp / "fitted.osm"), "-o", str(tmp / "aps.osm"), "--overwrite"],
                   check=True, stdout=subprocess.DEVNULL)
    return OsmAgMap.from_document(read_map_document(tmp / "aps.osm"), warn=False)


def sim_walks(base: OsmAgMap, aps_map: OsmAgMap, seed: int, sigma: float, count: int) -> list[SimWalk]:
    """The walks ``simulate --walks`` writes (the survey's world, same seed), as scans, truth and odometry."""
    out = []
    for w in simulate.simulate_walks(base, aps_map.access_points, count, sigma=sigma, seed=seed):
        scans = [Scan.of(Reading(bs, rs, float(fr)) for bs, rs, fr in fp.readings) if fp is not None
                 else Scan.of([]) for fp in w.fingerprints]
        out.append(SimWalk(w.xy, w.level, scans, w.odometry, w.heading))
    return out


def track(loc: Localizer, motion: MotionModel, w: SimWalk, *, odometry: bool = False,
          headings: int = HEADING_HYPOTHESES) -> tuple[list, list]:
    """Causal and smoothed fixes of one simulated walk (with its odometry's steps, or without).

    ``headings``: odometry headings weighed in the filter (0: the heading fitted to the scans' own fixes).
    """
    tr = Tracker(loc, motion=motion, heading_hypotheses=headings)
    causal = []
    for k, scan in enumerate(w.scans):
        odo = Odometry(*(w.odometry[k] - w.odometry[k - 1]).tolist()) if odometry and k else None
        causal.append(tr.update(scan, k * PERIOD_S, odo))
    return causal, tr.smooth()


def errors(fixes: list, w: SimWalk, skip: int = SKIP) -> tuple[list[float], list[bool], list[bool]]:
    e = [math.hypot(f.x - x, f.y - y) for f, (x, y) in zip(fixes, w.xy, strict=True)][skip:]
    lv = [f.level == v for f, v in zip(fixes, w.level, strict=True)][skip:]
    within = [f.sigma_m >= x for f, x in zip(fixes[skip:], e, strict=True)]
    return e, lv, within


def located_alone(loc: Localizer, scans: list[Scan]) -> list:
    """Each scan located alone; a scan hearing no AP of the map keeps the previous fix (as a robot would)."""
    out: list = []
    for s in scans:
        try:
            out.append(loc.locate(s))
        except NoFixError:
            out.append(out[-1] if out else loc.locate(next(x for x in scans if loc.evidence(x).observations)))
    return out


def cached_ap_map(cache: Path | None, world: int, seed: int, sigma: float) -> OsmAgMap:
    """:func:`world_ap_map`, kept in ``cache`` (one directory a world and seed) when given."""
    if cache is None:
        with tempfile.TemporaryDirectory() as tmp:
            return world_ap_map(seed, sigma, Path(tmp))
    d = cache / f"w{world}-s{seed}"
    if not (d / "aps.osm").is_file():
        d.mkdir(parents=True, exist_ok=True)
        world_ap_map(seed, sigma, d)
    return OsmAgMap.from_document(read_map_document(d / "aps.osm"), warn=False)


def simulated(base: OsmAgMap, truth_map: OsmAgMap, seeds: list[int], walks: int,
              cache: Path | None = None) -> dict[str, Localizer]:
    """Print the table of each world; return the AP-map localizer of each world's first seed."""
    default = simulate.TRUTH
    first: dict[str, Localizer] = {}
    for k, (world, (physics, sigma)) in enumerate(WORLDS.items()):
        simulate.TRUTH = physics or default
        print(f"simulated walks, {world}: {walks} walks of {WALK} scans a seed, errors after the first {SKIP}:")
        for seed in seeds:
            loc = Localizer(cached_ap_map(cache, k, seed, sigma))
            first.setdefault(world, loc)
            motion = MotionModel(loc)
            ws = sim_walks(base, truth_map, seed, sigma, walks)
            res: dict[str, tuple[list[float], list[bool], list[bool]]] = {}
            for name in NAMES:
                res[name] = ([], [], [])
            for w in ws:
                single = located_alone(loc, w.scans)
                causal, smoothed = track(loc, motion, w)
                odo, odo_smoothed = track(loc, motion, w, odometry=True)
                fit, fit_smoothed = track(loc, motion, w, odometry=True, headings=0)
                for name, fixes in (("single", single), ("causal", causal), ("smoothed", smoothed),
                                    ("odometry", odo), ("odometry smoothed", odo_smoothed),
                                    ("odo, fit heading", fit), ("odo, fit, smoothed", fit_smoothed)):
                    e, lv, wi = errors(fixes, w)
                    for acc, v in zip(res[name], (e, lv, wi), strict=True):
                        acc.extend(v)  # type: ignore[arg-type]
            print(f"  seed {seed}:")
            for name, (e, lv, wi) in res.items():
                print(f"    {name:<23} {stats(e)}  level {np.mean(lv):6.1%}  within sigma {np.mean(wi):4.0%}")
    simulate.TRUTH = default
    return first


def speed(loc: Localizer, base: OsmAgMap, aps_map: OsmAgMap) -> None:
    """Median time of one update on the real AP map, scans of simulated walks every 2 s."""
    motion = MotionModel(loc)
    times = []
    for w in sim_walks(base, aps_map, 7, 6.0, 6):
        tr = Tracker(loc, motion=motion, history=False)
        for k, scan in enumerate(w.scans):
            t = time.perf_counter()
            tr.update(scan, k * PERIOD_S)
            times.append(time.perf_counter() - t)
    # With odometry the first updates once the path spreads 3 m move one belief per heading; later ones one to six.
    odo_times: list[list[float]] = []
    for w in sim_walks(base, aps_map, 7, 6.0, 6):
        tr = Tracker(loc, motion=motion, history=False, heading_hypotheses=HEADING_HYPOTHESES)
        odo_times.append([])
        for k, scan in enumerate(w.scans):
            odo = Odometry(*(w.odometry[k] - w.odometry[k - 1]).tolist()) if k else None
            t = time.perf_counter()
            tr.update(scan, k * PERIOD_S, odo)
            odo_times[-1].append(time.perf_counter() - t)
    single = []
    for w in sim_walks(base, aps_map, 7, 6.0, 2):
        for scan in w.scans:
            t = time.perf_counter()
            loc.evidence(scan)
            single.append(time.perf_counter() - t)
    print(f"motion kernel: {motion.p.nnz} entries ({motion.p.nnz / motion.n:.0f} a candidate), "
          f"{motion.step_ms:.2f} m² mean squared displacement per application")
    print(f"one update on the real AP map ({loc.candidates} candidates, a scan every {PERIOD_S:g} s): median "
          f"{statistics.median(times) * 1000:.2f} ms over {len(times)} updates; the scan's likelihood alone "
          f"{statistics.median(single) * 1000:.2f} ms")
    early = [v for ts in odo_times for v in ts[1:6]]
    late = [v for ts in odo_times for v in ts[10:]]
    every = [v for ts in odo_times for v in ts]
    print(f"one update with odometry, {HEADING_HYPOTHESES} headings weighed: median "
          f"{statistics.median(every) * 1000:.2f} ms (p95 {np.percentile(every, 95) * 1000:.1f}, "
          f"max {max(every) * 1000:.1f}); "
          f"scans 2-6 of a walk {statistics.median(early) * 1000:.2f} ms (max {max(early) * 1000:.1f}), "
          f"from the 11th {statistics.median(late) * 1000:.2f} ms")


def kidnap(name: str, loc: Localizer, base: OsmAgMap, aps_map: OsmAgMap, seed: int, pairs: int = 6) -> None:
    """The second half of one walk spliced onto the first half of another: scans until back within 3 m."""
    motion = MotionModel(loc)
    ws = sim_walks(base, aps_map, seed, 6.0, 2 * pairs)
    back = []
    half = WALK // 2
    for a, b in zip(ws[::2], ws[1::2], strict=False):
        spliced = SimWalk(np.vstack([a.xy[:half], b.xy[half:]]), np.concatenate([a.level[:half], b.level[half:]]),
                          a.scans[:half] + b.scans[half:], np.vstack([a.odometry[:half], b.odometry[half:]]))
        jump = float(np.hypot(*(b.xy[half] - a.xy[half - 1])))
        causal, _ = track(loc, motion, spliced)
        e = [math.hypot(f.x - x, f.y - y) for f, (x, y) in zip(causal, spliced.xy, strict=True)][half:]
        back.append(f"{next((k + 1 for k, v in enumerate(e) if v <= 3.0), None)} (jump {jump:.0f} m)")
    print(f"kidnapping, {name}: scans until within 3 m after the teleport: {', '.join(back)}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--walks", type=int, default=10, help="simulated walks per seed")
    ap.add_argument("--skip-real", action="store_true", help="leave out the real data's table")
    ap.add_argument("--skip-sim", action="store_true", help="leave out the simulated walks and kidnapping")
    ap.add_argument("--ap-map", type=Path, default=DATA / "AP_MAP.osm",
                    help="the AP map of the real data's table (e.g. one fit-model and localize-aps made)")
    ap.add_argument("--cache", type=Path,
                    help="keep the simulated AP maps here (they depend on the offline phase's code)")
    args = ap.parse_args()
    if not (DATA / "AP_MAP.osm").is_file():
        raise SystemExit(f"needs the real data in {DATA}")
    ap_map = OsmAgMap.from_document(read_map_document(DATA / "AP_MAP.osm"), warn=False)
    base = OsmAgMap.from_document(read_map_document(DATA / "base_map.osm"), warn=False)
    loc = Localizer(ap_map) if args.skip_real else real(
        OsmAgMap.from_document(read_map_document(args.ap_map), warn=False))
    if not args.skip_sim:
        worlds = simulated(base, ap_map, args.seeds, args.walks, args.cache)
        for name, world_loc in worlds.items():
            kidnap(name, world_loc, base, ap_map, args.seeds[0])
    speed(loc, base, ap_map)


if __name__ == "__main__":
    main()
