"""Uncertainty from the survey: fit-model's held-out fix_sigma_scale and level_temperature, before and after.

    python bench/bench_uncertainty.py [--seeds 1 2] [--points 1500] [--tests 400] [--skip-real] [--only-real]
                                      [--study] [--walks 10] [--grid 2]

For each simulated world (bench_floors.py's two, and one more unlike the simulator's defaults) and
seed: a 1,500-position survey of the real building hearing the 48 APs of AP_MAP.osm, and two
pipelines on it:

* **known**: the model fitted with every AP known (``fit-model --aps``), the uncertainty learned on
  the survey located on those APs, the true AP map to locate on;
* **self**: the joint fit with no AP given (``fit-model``), the uncertainty learned on the survey
  held out (2 folds of spatial blocks, each on the APs placed again without it), then
  ``localize-aps`` with the fitted model for the AP map.

Separate test scans (the robot's paths through every area, seed + 100) are located with the fitted
model as it was before (fix_sigma_scale and level_temperature 1) and after (the held-out ones).
Printed per world, seed and pipeline: the share of test errors within sigma_m (target 53-73 %),
the level right and the mean level_probability for the scans with an AP of their own level within
20 m and for the others (an honest probability matches the share right; the split uses the truth,
the localizer never does), the settings learned, and the CPU time of the held-out step against
the fit's. Then the real data through the CLI: fit-model with and without --aps, localize-aps,
evaluate without calibration and with --cv 6. ``--study`` adds, per row, a correction that is not
shipped: a temperature and a bias against the likelihood's winning level, fitted on the same held-out
fixes, which can hand the level to the runner-up. Timings are CPU seconds of this process; the
machine's load makes wall times noisy.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # this checkout, not an installed copy

from bench_track import DATA, WORLDS, errors, sim_walks, track

from osmag_wifi_spec.io import read_map_document
from osmag_wifi_spec.localization import holdout, simulate
from osmag_wifi_spec.localization.evaluate import scan_of
from osmag_wifi_spec.localization.fitting import fit_model
from osmag_wifi_spec.localization.holdout import HeldOut, held_out
from osmag_wifi_spec.localization.localizer import Localizer
from osmag_wifi_spec.localization.offsets import place_aps
from osmag_wifi_spec.localization.propagation import PropagationModel
from osmag_wifi_spec.localization.selfcal import self_calibrate
from osmag_wifi_spec.localization.tracking import MotionModel
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.walls import build_walls
from osmag_wifi_spec.model.wifi import Fingerprint, in_frame
from osmag_wifi_spec.model.wifi_edit import merge_access_points, set_bssids

NEAR_M = 20.0
#: bench_floors.py's worlds, and the issue's radio (RSSI0 -38 dBm, n 3.0, 22 dB per floor) with 7 dB shadowing.
ALL_WORLDS = {
    **WORLDS,
    "issue's radio (-38 dBm, n 3.0, floors 22 dB), 7 dB": (
        {"5G": simulate.TruthBand(-38.0, 3.0, 6.0, 22.0, simulate.TRUTH["5G"].channels),
         "2G4": simulate.TruthBand(-33.0, 2.9, 4.5, 18.0, simulate.TRUTH["2G4"].channels)}, 7.0),
}


def load(name: str) -> OsmAgMap:
    return OsmAgMap.from_document(read_map_document(DATA / name), warn=False)


def located(loc: Localizer, scans: list[Fingerprint]) -> dict[str, np.ndarray]:
    """Per test scan: error / sigma_m (scale 1), the untempered level log-masses, the true level's column, near."""
    ap_xy = np.array([[a.x, a.y] for a in loc.aps])
    ap_level = np.array([a.level for a in loc.aps])
    ratio, masses, truth, near = [], [], [], []
    for fp in scans:
        evidence = loc.evidence(scan_of(fp))
        if not evidence.observations or fp.level not in loc.levels:
            continue
        fix = loc.fix_of(evidence, evidence.loglik)
        own = ap_level == fp.level
        d = float(np.hypot(*(ap_xy[own] - (fp.x, fp.y)).T).min()) if own.any() else math.inf
        ratio.append(math.hypot(fix.x - fp.x, fix.y - fp.y) / fix.sigma_m)
        masses.append(loc.level_log_mass(evidence.loglik))
        truth.append(int(np.searchsorted(loc.levels, fp.level)))
        near.append(d <= NEAR_M)
    return {"ratio": np.array(ratio), "log_mass": np.array(masses), "truth": np.array(truth),
            "near": np.array(near)}


def level_probabilities(log_mass: np.ndarray, temperature: float, bias: float = 0.0) -> np.ndarray:
    """Level probabilities: each level's log-mass over the temperature, the likelihood's winner shifted by ``bias``."""
    z = np.where(np.isfinite(log_mass), log_mass, -1e300) / temperature
    z = z - z.max(axis=1, keepdims=True)
    z[np.arange(len(z)), np.argmax(z, axis=1)] += bias
    p = np.exp(z - z.max(axis=1, keepdims=True))
    out: np.ndarray = p / p.sum(axis=1, keepdims=True)
    return out


def score(a: dict[str, np.ndarray], scale: float, temperature: float, bias: float = 0.0) -> dict[str, float]:
    """Within-sigma share, level right, and per near/far group the level right and mean level probability."""
    p = level_probabilities(a["log_mass"], temperature, bias)
    chosen = np.argmax(p, axis=1)
    right = chosen == a["truth"]
    prob = p[np.arange(len(p)), chosen]
    near = a["near"]
    out = {"within": float(np.mean(a["ratio"] <= scale)), "level": float(right.mean()),
           "n_near": float(near.sum()), "n_far": float((~near).sum())}
    for name, g in (("near", near), ("far", ~near)):
        out[f"{name}_right"] = float(right[g].mean()) if g.any() else math.nan
        out[f"{name}_prob"] = float(prob[g].mean()) if g.any() else math.nan
    return out


def bias_study(h: HeldOut) -> tuple[float, float]:
    """(temperature, winner bias) of least held-out log-loss: a study of a correction not shipped (it can
    change the level chosen)."""
    rows = [f for f in h.fixes if f.level_true in h.levels]
    lm = np.array([f.log_mass for f in rows])
    truth = np.searchsorted(h.levels, [f.level_true for f in rows])
    best = (math.inf, 1.0, 0.0)
    for t in np.geomspace(1.0, 30.0, 69):
        for b in np.linspace(-6.0, 0.0, 25):
            p = level_probabilities(lm, float(t), float(b))
            loss = float(-np.mean(np.log(np.maximum(p[np.arange(len(truth)), truth], 1e-300))))
            if loss < best[0] - 1e-9:
                best = (loss, float(t), float(b))
    return best[1], best[2]


def row(label: str, before: dict[str, float], after: dict[str, float], h: HeldOut, fit_s: float,
        held_s: float) -> str:
    def group(name: str) -> str:
        return (f"{before[f'{name}_right']:6.1%} / {before[f'{name}_prob']:.2f} -> {after[f'{name}_right']:6.1%} / "
                f"{after[f'{name}_prob']:.2f} ({int(after[f'n_{name}'])})")

    return (f"  {label:<42} {before['within']:6.1%} -> {after['within']:6.1%}  {before['level']:6.1%} -> "
            f"{after['level']:6.1%}  {group('near'):<34} {group('far'):<34} scale {h.fix_sigma_scale:5.3f} "
            f"T {h.level_temperature:6.3f} ({len(h.fixes)} held out; {held_s:4.1f} s CPU, the fit {fit_s:4.1f} s: "
            f"{held_s / fit_s:4.0%})")


def one(world: str, sigma: float, seed: int, points: int, tests: int, study: bool, walks: int) -> None:
    truth, base = load("AP_MAP.osm"), load("base_map.osm")
    sim = simulate.simulate_survey(base, truth.access_points, points=points, sigma=sigma, seed=seed)
    simulate.apply_survey(base, sim)
    survey = OsmAgMap.from_document(base.document, warn=False)
    for radio in sim.radios:  # the true AP map hears every radio the simulation gave
        set_bssids(truth.access_points[radio.ap].element, radio.band, radio.bssids)
    truth_map = OsmAgMap.from_document(truth.document, warn=False)
    walls = build_walls(survey)
    test_map = load("base_map.osm")
    simulate.apply_survey(test_map, simulate.simulate_survey(test_map, truth_map.access_points, points=tests,
                                                             sigma=sigma, seed=seed + 100))
    scans = in_frame(OsmAgMap.from_document(test_map.document, warn=False).fingerprints, survey.require_frame())

    def run(label: str, model: PropagationModel, fit_s: float, ap_map: OsmAgMap, **where: object) -> None:
        t = time.process_time()
        h = held_out(survey, model, walls=walls, **where)  # type: ignore[arg-type]
        held_s = time.process_time() - t
        # The settings change sigma_m by their scale and the level masses by their temperature, nothing else.
        a = located(Localizer(ap_map, model=model.with_uncertainty(1.0, 1.0), warm=True), scans)
        before = score(a, 1.0, 1.0)
        print(row(f"{world[:26]}, seed {seed}, {label}", before, score(a, h.fix_sigma_scale, h.level_temperature),
                  h, fit_s, held_s), flush=True)
        if walks and label == "self":
            tracked(Localizer(ap_map, model=model.with_uncertainty(1.0, 1.0), warm=True), h, seed, sigma, walks)
        if study:
            t_b, b = bias_study(h)
            print(row(f"  study: T {t_b:.2f}, winner bias {b:+.2f}", before, score(a, h.fix_sigma_scale, t_b, b), h,
                      fit_s, held_s), flush=True)

    t = time.process_time()
    known_model = fit_model(survey, truth_map.access_points, walls).model()
    run("known", known_model, time.process_time() - t, truth_map, known=truth_map.access_points)
    t = time.process_time()
    fit = self_calibrate(survey, walls=walls)
    fit_s = time.process_time() - t
    placed = place_aps(survey, fit.model, walls=walls).estimates  # localize-aps, with its transmit offsets
    ap_doc = OsmAgMap.from_document(survey.document, warn=False)
    merge_access_points(ap_doc, [e.to_record() for e in placed])
    run("self", fit.model, fit_s, OsmAgMap.from_document(ap_doc.document, warn=False), placed=fit.estimates)


def tracked(loc: Localizer, h: HeldOut, seed: int, sigma: float, walks: int) -> None:
    """bench_track.py's simulated walks of this world tracked before and after: level right, within sigma, error."""
    motion = MotionModel(loc)
    ws = sim_walks(load("base_map.osm"), load("AP_MAP.osm"), seed, sigma, walks)
    parts = []
    for name, located in (("before", loc), ("after", loc.tuned(loc.model.rx_offset, loc.model.default.sigma_slope,
                                                               h.fix_sigma_scale, h.level_temperature))):
        out: dict[str, list[float]] = {"causal": [], "smoothed": []}
        for w in ws:
            causal, smoothed = track(located, motion, w)
            for kind, fixes in (("causal", causal), ("smoothed", smoothed)):
                e, lv, wi = errors(fixes, w)
                out[kind] += [float(np.mean(e)), float(np.mean(lv)), float(np.mean(wi)), float(np.mean(
                    [f.level_probability for f in fixes[5:]]))]
        figures = {k: np.array(v).reshape(-1, 4).mean(axis=0) for k, v in out.items()}
        parts.append(f"{name}: " + ", ".join(f"{k} mean {f[0]:.2f} m, level {f[1]:.1%} (probability {f[3]:.2f}), "
                                            f"within sigma {f[2]:.0%}" for k, f in figures.items()))
    print(f"    tracked, {walks} walks of 40 scans: " + "; ".join(parts), flush=True)


def real() -> None:
    print("Real data: FingerprintedAreas.osm (66 scans) through the CLI")
    tool = [sys.executable, "-m", "osmag_wifi_spec", "-q"]
    fa, apm = str(DATA / "FingerprintedAreas.osm"), str(DATA / "AP_MAP.osm")
    with tempfile.TemporaryDirectory() as tmp:
        for label, extra, known in (("with --aps AP_MAP.osm", ["--aps", apm], ["--known", apm]),
                                    ("without --aps", [], [])):
            fitted, aps = f"{tmp}/fitted.osm", f"{tmp}/aps.osm"
            out = subprocess.run([*tool, "fit-model", fa, *extra, "-o", fitted, "--overwrite", "-f", "json"],
                                 capture_output=True, text=True, check=True)
            h = json.loads(out.stdout)["held_out"]
            subprocess.run([*tool, "localize-aps", fitted, *known, "-o", aps, "--overwrite"], check=True,
                           capture_output=True)
            figures = []
            for cv in ([], ["--cv", "6"]):
                ev = subprocess.run([*tool, "evaluate", "--map", aps, "--test", fa, *cv, "-f", "json"],
                                    capture_output=True, text=True, check=True)
                e = json.loads(ev.stdout)
                figures.append(f"{'--cv 6' if cv else 'stored settings'}: mean {e['mean_m']:.2f} m, level "
                               f"{e['floor_accuracy']:.1%}, within sigma {e['within_sigma']:.1%}")
            print(f"  fit-model {label}: held out {h['fixes']} fixes in {h['folds']} fold(s), within sigma "
                  f"{h['within_sigma_unscaled']:.1%} unscaled, fix_sigma_scale {h['fix_sigma_scale']}, level right "
                  f"{h['level_accuracy']:.1%}, level_temperature {h['level_temperature']}; then localize-aps, "
                  f"evaluate: " + "; ".join(figures), flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--points", type=int, default=1500, help="survey positions")
    ap.add_argument("--tests", type=int, default=400, help="test scan positions")
    ap.add_argument("--skip-real", action="store_true")
    ap.add_argument("--only-real", action="store_true")
    ap.add_argument("--grid", type=float, default=holdout.GRID_M, help="candidate spacing of the held-out "
                    "localizer (m; fit-model's is %(default)s): 1 is the robot's")
    ap.add_argument("--walks", type=int, default=0, help="also track this many of bench_track.py's simulated walks "
                    "per seed on the self-calibrated map, before and after")
    ap.add_argument("--study", action="store_true", help="also fit a temperature and a bias against the winning "
                    "level on the held-out fixes (not shipped: it can change the level chosen) and score it")
    args = ap.parse_args()
    holdout.GRID_M = args.grid
    if not args.skip_real:
        real()
    if args.only_real:
        return
    print("Simulated: within sigma before -> after; level right before -> after; near (own-level AP within 20 m) "
          "and far: right / mean level probability before -> after (scans)")
    default = simulate.TRUTH
    try:
        for world, (physics, sigma) in ALL_WORLDS.items():
            simulate.TRUTH = physics or default
            for seed in args.seeds:
                one(world, sigma, seed, args.points, args.tests, args.study, args.walks)
    finally:
        simulate.TRUTH = default


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
