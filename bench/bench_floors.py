"""Where the robot's level goes wrong: test scans near an AP of their own level, and the others.

    python bench/bench_floors.py [--seeds 1 2] [--points 1500] [--tests 400]

For each simulated world of bench_track.py (the simulator's physics, and other physics with 8 dB
shadowing) and seed: a survey of the real building hearing the 48 APs of AP_MAP.osm, the model
fitted to it with every AP known (``fit_model``), and separate test scans located on the true AP
map with that model. The scans are split by whether an AP of their own level lies within 20 m;
each group's share of right levels is printed beside its mean ``level_probability`` (an honest
probability would match the share). Figures only: nothing here passes or fails.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # this checkout, not an installed copy

from bench_track import DATA, WORLDS

from osmag_wifi_spec.io import read_map_document
from osmag_wifi_spec.localization import simulate
from osmag_wifi_spec.localization.evaluate import scan_of
from osmag_wifi_spec.localization.fitting import fit_model
from osmag_wifi_spec.localization.localizer import Localizer, NoFixError
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.wifi import in_frame
from osmag_wifi_spec.model.wifi_edit import set_bssids

NEAR_M = 20.0


def load(name: str) -> OsmAgMap:
    return OsmAgMap.from_document(read_map_document(DATA / name), warn=False)


def one(sigma: float, seed: int, points: int, tests: int) -> str:
    truth, base = load("AP_MAP.osm"), load("base_map.osm")
    survey = simulate.simulate_survey(base, truth.access_points, points=points, sigma=sigma, seed=seed)
    simulate.apply_survey(base, survey)
    model = fit_model(OsmAgMap.from_document(base.document, warn=False), truth.access_points).model()
    for radio in survey.radios:  # the true AP map hears every radio the simulation gave
        set_bssids(truth.access_points[radio.ap].element, radio.band, radio.bssids)
    loc = Localizer(OsmAgMap.from_document(truth.document, warn=False), model=model)
    test_map = load("base_map.osm")
    simulate.apply_survey(test_map, simulate.simulate_survey(test_map, loc.aps, points=tests, sigma=sigma,
                                                             seed=seed + 100))
    scans = in_frame(OsmAgMap.from_document(test_map.document, warn=False).fingerprints, loc.frame)
    ap_xy = np.array([[a.x, a.y] for a in loc.aps])
    ap_level = np.array([a.level for a in loc.aps])
    near, right, prob = [], [], []
    for fp in scans:
        try:
            fix = loc.locate(scan_of(fp))
        except NoFixError:
            continue
        own = ap_level == fp.level
        d = float(np.hypot(*(ap_xy[own] - (fp.x, fp.y)).T).min()) if own.any() else math.inf
        near.append(d <= NEAR_M)
        right.append(fix.level == fp.level)
        prob.append(fix.level_probability)
    n, r, p = np.array(near), np.array(right), np.array(prob)
    groups = [(f"own-level AP within {NEAR_M:.0f} m", n), ("the others", ~n)]
    return f"{len(r)} scans, level right {r.mean():.1%}; " + "; ".join(
        f"{name}: {int(g.sum())} scans, {r[g].mean():.1%} right, mean level probability {p[g].mean():.2f}"
        for name, g in groups if g.any())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--points", type=int, default=1500, help="survey positions")
    ap.add_argument("--tests", type=int, default=400, help="test scan positions")
    args = ap.parse_args()
    default = simulate.TRUTH
    try:
        for world, (physics, sigma) in WORLDS.items():
            simulate.TRUTH = physics or default
            for seed in args.seeds:
                print(f"{world}, seed {seed}: {one(sigma, seed, args.points, args.tests)}", flush=True)
    finally:
        simulate.TRUTH = default


if __name__ == "__main__":
    main()
