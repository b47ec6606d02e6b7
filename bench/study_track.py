"""Variants of the tracker against its defaults, on the real walks and on simulated walks.

    python bench/study_track.py real [--variants base mode ...]
    python bench/study_track.py sim --world 0 --seeds 3 4 [--walks 6] [--every 5]

The variants (docs/results.md, "Tracking", "What did not help"):

* ``mode``: the fix is the mean of the belief's main mode (the candidates within 10 m of the most
  likely one on the level of most mass) instead of the whole level's mean;
* ``u1``, ``u3``: the uniform-speed spread with a top speed of 1 or 3 m/s instead of 2;
* ``diff4``, ``diff10``: a random walk at 1 m/s with a correlation time of 4 or 10 s
  (RMS ``sqrt(tau * dt)`` m), capped by the default spread;
* ``t085``: the causal filter's likelihood raised to the power 0.85 instead of 1;
* ``still``, ``vel1``: the belief moved by none (the tracker before its velocity prior) or all of
  the recent fixes' velocity before it spreads, instead of half;
* ``res05``, ``res1``: smoothing twice, the second pass moving the belief by half or all of the
  first pass's velocity instead of the filter's;
* ``t07``: the causal filter's likelihood raised to the power 0.7 (with ``--odometry``);
* ``odo005``: the odometry's declared noise 0.05 m a step instead of 0.1 (with ``--odometry``);
* ``odo_t1`` (with the fit): with odometry, the likelihood at power 1 instead of ``1 - SHARED_ERROR``;
* ``truehead``: an oracle, not a tracker: the odometry's true heading is given to the tracker (the
  fit's path, ``heading_hypotheses=0``) instead of estimated;
* ``whole``, ``wide``, ``odo_t1``, ``odo_levels``, ``robust``, ``respread``: with the fit (they were
  measured against it when it was the default);
* ``fit``: the heading fitted to the path of the scans' own fixes (2-D Procrustes, weighted
  1/sigma², once the odometry path spreads 3 m RMS; ``heading_hypotheses=0``) instead of 12
  headings weighed in the filter, each with its own belief, by the scans' marginal likelihood
  (the default, also named ``bank``); the variants below change one thing of the default
  (``bank8``, ``c09``, ``c0999``, ``noprune``, ``prune3``, ``prune2`` and ``pathspread`` of
  ``nowait``, the first version, against which they were measured):
* ``bank8``, ``bank16``, ``bank24``: 8, 16 or 24 headings at first instead of 12;
* ``c09``, ``c0999``: a heading (or two neighbouring ones) wins at a weight of 0.9 or 0.999
  instead of 0.99;
* ``fine6``: bins split until narrower than 6° instead of 2°;
* ``noprune``, ``prune3``, ``prune2``: headings are dropped below a weight of 0 (never), 1e-3 or
  1e-2 instead of 1e-4;
* ``nowait``: the headings are weighed from the first odometry step, not once the odometry path
  spreads 3 m RMS (the fit's wait, until which odometry moves nothing);
* ``pathspread``: a weighed heading's doubt within its bin (width² / 12) spreads the belief by
  the growth of the whole odometry path's length squared, not by each step's;
* ``nopair``: only a single winning heading is refined, not two neighbouring ones that carry the
  weight together;
* ``whole`` (with the fit): the odometry step moves the belief by whole grid cells, the remainder carried to the
  next step, instead of splitting it bilinearly between the four cells around each target;
* ``wide`` (with the fit): the spread after an odometry step of a first version, 15 % of the step and at least
  1.5 m, instead of the declared drift;
* ``odo_levels`` (with the fit): the odometry's discount applied to the level odds too, not only to the shape on
  each level;
* ``robust`` (with the fit): the heading's fit reweighted twice, fixes far off the turned path by their own sigma
  weighing less (Cauchy);
* ``respread`` (with the fit): a revised heading spreads the belief by the change times the odometry path's
  spread (what the old heading misplaced).

``--odometry`` gives the simulated walks' odometry to the tracker.  ``correlation`` prints the
correlation of single-scan position errors between scans ``lag`` apart in a walk, which
``tracking.SHARED_ERROR`` stands for:

    python bench/study_track.py correlation --seeds 3 4

``--every 5`` keeps every fifth scan of the simulated walks (scans 10 s and about 7 m apart, as
the real walks' median), errors after the first scan; otherwise errors after the first 5, as in
bench_track.py.  Seeds 3 and 4 are not the bench's (0-2).
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import numpy as np
from bench_track import DATA, WORLDS, SimWalk, cached_ap_map, errors, located_alone, sim_walks

import osmag_wifi_spec.localization.evaluate as evaluate_module
import osmag_wifi_spec.localization.tracking as tracking
from osmag_wifi_spec.io import read_map_document
from osmag_wifi_spec.localization import simulate
from osmag_wifi_spec.localization.evaluate import evaluate_walks, evaluate_walks_cv, scan_of
from osmag_wifi_spec.localization.localizer import Evidence, Fix, Localizer
from osmag_wifi_spec.localization.walks import split_walks
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.wifi import in_frame

Default = tracking.Tracker


def variant(mode_m: float | None = None, spread: Callable[[float, float], float] | None = None,
            temper: float = 1.0, velocity_gain: float = tracking.VELOCITY_GAIN,
            **options: float) -> type[tracking.Tracker]:
    class Variant(Default):  # type: ignore[misc, valid-type]
        def __init__(self, *args, **kw) -> None:  # type: ignore[no-untyped-def]
            kw.setdefault("temper", temper)
            kw.setdefault("velocity_gain", velocity_gain)
            for k, v in options.items():
                kw.setdefault(k, v)
            super().__init__(*args, **kw)

        def spread_rms(self, dt: float) -> float:
            return super().spread_rms(dt) if spread is None else spread(self.max_speed, dt)

        def fix_of(self, evidence: Evidence, log_posterior: np.ndarray) -> Fix:
            fix = super().fix_of(evidence, log_posterior)
            if mode_m is None:
                return fix
            xy, level = self.localizer.candidate_xy, self.localizer.candidate_level
            on = np.flatnonzero(level == fix.level)
            best = on[int(np.argmax(log_posterior[on]))]
            near = on[np.hypot(*(xy[on] - xy[best]).T) <= mode_m]
            masked = np.full_like(log_posterior, -np.inf)
            masked[near] = log_posterior[near]
            return replace(super().fix_of(evidence, masked), level_probability=fix.level_probability)

    return Variant


def resmooth(gain: float, half_window_s: float = 10.0) -> type[tracking.Tracker]:
    """Smooth twice: the second pass moves the belief by ``gain`` times the first pass's velocity."""
    class Resmooth(Default):  # type: ignore[misc, valid-type]
        def smooth(self):  # type: ignore[no-untyped-def]
            first = super().smooth()
            steps = self._steps
            saved = [st.shift for st in steps]
            t = np.array([f.t for f in first])
            xy = np.array([[f.x, f.y] for f in first])
            lv = np.array([f.level for f in first])
            for k in range(1, len(steps)):
                near = np.flatnonzero((np.abs(t - t[k]) <= half_window_s) & (lv == lv[k]))
                a, b = near[0], near[-1]
                if t[b] <= t[a] or lv[k - 1] != lv[k]:
                    steps[k].shift = None
                    continue
                d = gain * (t[k] - t[k - 1]) * (xy[b] - xy[a]) / (t[b] - t[a])
                steps[k].shift = self._shift_by(d)
            try:
                return super().smooth()
            finally:
                for st, sh in zip(steps, saved, strict=True):
                    st.shift = sh

    return Resmooth


def first_odometry() -> type[tracking.Tracker]:
    """The odometry spread of a first version: 15 % of the step, at least 1.5 m."""
    class First(Default):  # type: ignore[misc, valid-type]
        def __init__(self, *args, **kw) -> None:  # type: ignore[no-untyped-def]
            kw.setdefault("heading_hypotheses", 0)
            super().__init__(*args, **kw)

        def _odometry_steps(self, odo):  # type: ignore[no-untyped-def]
            return self.motion.steps(max(0.15 * math.hypot(odo.dx, odo.dy), 1.5))[0]

    return First


def diffusion(tau: float) -> Callable[[float, float], float]:
    return lambda top, dt: min(top * dt / math.sqrt(3.0), 1.0 * math.sqrt(tau * dt))


VARIANTS = {
    "base": variant(),
    "mode": variant(mode_m=10.0),
    "u1": variant(spread=lambda top, dt: 1.0 * dt / math.sqrt(3.0)),
    "u3": variant(spread=lambda top, dt: 3.0 * dt / math.sqrt(3.0)),
    "diff4": variant(spread=diffusion(4.0)),
    "diff10": variant(spread=diffusion(10.0)),
    "t085": variant(temper=0.85),
    "res05": resmooth(0.5),
    "res1": resmooth(1.0),
    "still": variant(velocity_gain=0.0),
    "vel1": variant(velocity_gain=1.0),
    "t07": variant(temper=0.7),
    "odo005": variant(odometry_noise_m=0.05),
    "odo_t1": variant(odometry_temper=1.0, heading_hypotheses=0),
    "truehead": variant(heading_hypotheses=0),
    "fit": variant(heading_hypotheses=0),
    "bank": variant(heading_hypotheses=tracking.HEADING_HYPOTHESES),
    "bank8": variant(heading_hypotheses=8),
    "bank16": variant(heading_hypotheses=16),
    "bank24": variant(heading_hypotheses=24),
    "c09": variant(heading_hypotheses=tracking.HEADING_HYPOTHESES),
    "c0999": variant(heading_hypotheses=tracking.HEADING_HYPOTHESES),
    "fine6": variant(heading_hypotheses=tracking.HEADING_HYPOTHESES),
    "noprune": variant(heading_hypotheses=tracking.HEADING_HYPOTHESES),
    "prune3": variant(heading_hypotheses=tracking.HEADING_HYPOTHESES),
    "prune2": variant(heading_hypotheses=tracking.HEADING_HYPOTHESES),
    "nopair": variant(heading_hypotheses=tracking.HEADING_HYPOTHESES),
    "pathspread": variant(heading_hypotheses=tracking.HEADING_HYPOTHESES),
    "nowait": variant(heading_hypotheses=tracking.HEADING_HYPOTHESES),
    "whole": variant(heading_hypotheses=0),
    "wide": first_odometry(),
    "odo_levels": variant(heading_hypotheses=0),
    "robust": variant(heading_hypotheses=0),
}
VARIANTS["c09"].heading_collapse = 0.9
VARIANTS["c0999"].heading_collapse = 0.999
VARIANTS["fine6"].heading_finest = math.radians(6.0)
VARIANTS["noprune"].heading_prune = 0.0
VARIANTS["prune3"].heading_prune = 1e-3
VARIANTS["prune2"].heading_prune = 1e-2
VARIANTS["nopair"].heading_pairs = False
VARIANTS["pathspread"].heading_spread_by_path = True
VARIANTS["nowait"].heading_bank_wait_m = 0.0
# Measured against the first version, which weighed the headings from the first odometry step.
for _name in ("bank8", "c09", "c0999", "noprune", "prune3", "prune2", "pathspread"):
    VARIANTS[_name].heading_bank_wait_m = 0.0
VARIANTS["robust"].robust_heading_rounds = 2
VARIANTS["respread"] = variant(heading_hypotheses=0)
VARIANTS["respread"].respread_on_heading_change = True
VARIANTS["odo_levels"].keep_level_odds = False
VARIANTS["whole"].whole_cells = True


def use(name: str) -> None:
    tracking.Tracker = evaluate_module.Tracker = VARIANTS[name]  # type: ignore[misc]


def real(names: list[str]) -> None:
    loc = Localizer(OsmAgMap.from_document(read_map_document(DATA / "AP_MAP.osm"), warn=False))
    tests = in_frame(OsmAgMap.from_document(read_map_document(DATA / "FingerprintedAreas.osm"),
                                            warn=False).fingerprints, loc.frame)
    walks = split_walks(tests)
    for name in names:
        use(name)
        out = []
        for label, ev in (("causal", evaluate_walks(loc, walks)), ("smoothed", evaluate_walks(loc, walks, smooth=True)),
                          ("causal cv6", evaluate_walks_cv(6, loc, tests, walks)[0]),
                          ("smoothed cv6", evaluate_walks_cv(6, loc, tests, walks, smooth=True)[0])):
            m = ev.metrics()
            out.append(f"{label} {m['mean_m']:.2f} / {m['p95_m']:.2f}")
        print(f"real {name:<7} " + "  ".join(out), flush=True)


def _aps(world: int, seed: int, sigma: float, cache: Path | None) -> OsmAgMap:
    return cached_ap_map(cache or Path("/tmp/study_track"), world, seed, sigma)


def _correlation(walk_errors: list[np.ndarray], lag: int) -> float:
    """Correlation of the error vectors of scans ``lag`` apart, over all walks."""
    pairs = [(e[:-lag], e[lag:]) for e in walk_errors if len(e) > lag]
    num = sum(float(np.sum(a * b)) for a, b in pairs)
    a2 = sum(float(np.sum(a * a)) for a, _ in pairs)
    b2 = sum(float(np.sum(b * b)) for _, b in pairs)
    return num / math.sqrt(a2 * b2) if a2 > 0 and b2 > 0 else math.nan


def correlation(seeds: list[int], walks: int, cache: Path | None) -> None:
    """Correlation of single-scan errors along walks: the real ones and simulated ones of both worlds."""
    lags = (1, 2, 3, 5, 8)
    loc = Localizer(OsmAgMap.from_document(read_map_document(DATA / "AP_MAP.osm"), warn=False))
    tests = in_frame(OsmAgMap.from_document(read_map_document(DATA / "FingerprintedAreas.osm"),
                                            warn=False).fingerprints, loc.frame)
    errs = []
    for w in split_walks(tests):
        fixes = [loc.locate(scan_of(fp)) for fp in w]
        errs.append(np.array([[f.x - fp.x, f.y - fp.y] for f, fp in zip(fixes, w, strict=True)]))
    print("real walks, AP_MAP.osm, lag " + "  ".join(f"{j}: {_correlation(errs, j):.2f}" for j in lags))
    base = OsmAgMap.from_document(read_map_document(DATA / "base_map.osm"), warn=False)
    truth = OsmAgMap.from_document(read_map_document(DATA / "AP_MAP.osm"), warn=False)
    default = simulate.TRUTH
    for world, (physics, sigma) in enumerate(WORLDS.values()):
        simulate.TRUTH = physics or default
        for seed in seeds:
            loc = Localizer(_aps(world, seed, sigma, cache))
            errs = []
            for w in sim_walks(base, truth, seed, sigma, walks):
                fixes = located_alone(loc, w.scans)
                errs.append(np.array([[f.x - x, f.y - y] for f, (x, y) in zip(fixes, w.xy, strict=True)]))
            print(f"world {world} seed {seed}, lag (2 s a scan) "
                  + "  ".join(f"{j}: {_correlation(errs, j):.2f}" for j in lags), flush=True)
    simulate.TRUTH = default


def sim(names: list[str], world: int, seeds: list[int], walks: int, every: int, cache: Path | None,
        odometry: bool = False) -> None:
    base = OsmAgMap.from_document(read_map_document(DATA / "base_map.osm"), warn=False)
    truth = OsmAgMap.from_document(read_map_document(DATA / "AP_MAP.osm"), warn=False)
    physics, sigma = list(WORLDS.values())[world]
    default = simulate.TRUTH
    simulate.TRUTH = physics or default
    period, skip = 2.0 * every, (1 if every > 1 else 5)
    for seed in seeds:
        loc = Localizer(_aps(world, seed, sigma, cache))
        motion = tracking.MotionModel(loc)
        ws = [SimWalk(w.xy[::every], w.level[::every], w.scans[::every], w.odometry[::every], w.heading)
              for w in sim_walks(base, truth, seed, sigma, walks)]
        for name in names:
            res: dict[str, list[float]] = {"causal": [], "smoothed": []}
            level: dict[str, list[bool]] = {"causal": [], "smoothed": []}
            within: dict[str, list[bool]] = {"causal": [], "smoothed": []}
            for w in ws:
                tr = VARIANTS[name](loc, motion=motion)
                if name == "truehead":
                    tr._heading, tr._learn_heading = w.heading, lambda *_: None
                causal = [tr.update(s, k * period, tracking.Odometry(*(w.odometry[k] - w.odometry[k - 1]).tolist())
                                    if odometry and k else None) for k, s in enumerate(w.scans)]
                for key, fixes in (("causal", causal), ("smoothed", tr.smooth())):
                    e, lv, wi = errors(fixes, w, skip)
                    res[key] += e
                    level[key] += lv
                    within[key] += wi
            print(f"world {world} seed {seed} every {every}{' odometry' if odometry else ''} {name:<8} "
                  + "  ".join(f"{k} {np.mean(v):5.2f} / {np.percentile(v, 95):5.2f} (level {np.mean(level[k]):.0%}, "
                              f"on it {np.mean(np.array(v)[level[k]]):.2f}, within sigma {np.mean(within[k]):.0%})"
                              for k, v in res.items()), flush=True)
    simulate.TRUTH = default


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("part", choices=["real", "sim", "correlation"])
    ap.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    ap.add_argument("--world", type=int, default=0, choices=[0, 1])
    ap.add_argument("--seeds", type=int, nargs="+", default=[3, 4])
    ap.add_argument("--walks", type=int, default=6)
    ap.add_argument("--every", type=int, default=1, help="keep every n-th scan of the simulated walks")
    ap.add_argument("--odometry", action="store_true", help="give the simulated walks' odometry to the tracker")
    ap.add_argument("--cache", type=Path, help="directory for the simulated AP maps (default /tmp/study_track)")
    args = ap.parse_args()
    if args.part == "real":
        real(args.variants)
    elif args.part == "correlation":
        correlation(args.seeds, args.walks, args.cache)
    else:
        sim(args.variants, args.world, args.seeds, args.walks, args.every, args.cache, args.odometry)


if __name__ == "__main__":
    main()
