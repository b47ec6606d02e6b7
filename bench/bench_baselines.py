"""The AP map against fingerprinting baselines, on the real scans, under four cross-validation splits.

    python bench/bench_baselines.py [--data DIR] [--k 3] [--seeds 1 2 3]

The 66 scans of FingerprintedAreas.osm are both the test set and, for the
fingerprinting baselines, the database: each fold is located with the other
folds as the database (KNN in every style, the Horus-style likelihood) or as
the calibration scans (the AP map, AP_MAP.osm).  Splits: leave-one-out, 6
random folds (seed 0), one walk at a time (60 s gaps), 6 spatial blocks
(k-means on x, y, seed 0).  Every method sees the same folds.  Prints the
table (mean and p95 in metres, failures), the AP map's lead over the best
baseline per split, the KNN styles at k = 1, 3, 5 under walks, and the
paper's Table I for reference.

Then the fingerprinting baselines alone on simulated surveys of the same
floor plan heard from AP_MAP.osm's APs (``simulate``; 1,500 and 300 points,
sigma 6 dB, each seed): 6 random folds and 6 and 20 spatial blocks.  Those
surveys carry no times, so no walks; the truth is exact.
"""

from __future__ import annotations

import argparse
import logging
import time
from pathlib import Path

import numpy as np

from osmag_wifi_spec.defaults import DEFAULT_KNN_STYLE, KnnStyle
from osmag_wifi_spec.io import read_map_document
from osmag_wifi_spec.localization.baselines import CentroidLocator
from osmag_wifi_spec.localization.calibrate import cross_validate
from osmag_wifi_spec.localization.evaluate import Evaluation, evaluate
from osmag_wifi_spec.localization.horus import HorusLocator
from osmag_wifi_spec.localization.knn import KnnLocator
from osmag_wifi_spec.localization.localizer import Localizer
from osmag_wifi_spec.localization.radiomap import PrintMatcher
from osmag_wifi_spec.localization.simulate import apply_survey, simulate_survey
from osmag_wifi_spec.localization.splits import Split
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.wifi import Fingerprint, in_frame

DATA = Path(__file__).resolve().parent.parent.parent / "shared" / "data" / "shanghaitech"
SPLITS = (Split("loo"), Split("random", 6), Split("walks"), Split("blocks", 6))
SIM_SPLITS = (Split("random", 6), Split("blocks", 6), Split("blocks", 20))
SIM_POINTS = (1500, 300)
#: The paper's Table I (mean, std, RMSE, p95 in m).
PAPER = (("AP map, fingerprinted areas", 3.12, 1.35, 3.34, 4.65),
         ("KNN, fingerprinted areas", 3.42, 2.50, 4.24, 7.85),
         ("AP map, non-fingerprinted areas", 3.83, 0.78, 3.91, 4.72),
         ("KNN, non-fingerprinted areas", 20.21, 9.48, 22.32, 36.18))


def labels_of(split: Split, scans: list[Fingerprint]) -> dict[int, int]:
    """The fold of each scan, by node id, so that every method sees the same folds."""
    xy = np.array([(fp.x, fp.y) for fp in scans])
    return dict(zip((fp.id for fp in scans), split.labels(scans, xy).tolist(), strict=True))


def run_prints(locator: PrintMatcher, folds: dict[int, int]) -> Evaluation:
    return locator.cross_validate(np.array([folds[int(i)] for i in locator.radio.ids]))


def cell(e: Evaluation) -> str:
    m = e.metrics()
    failed = f" ({m['failed']} failed)" if m["failed"] else ""
    return f"{m['mean_m']:6.2f} / {m['p95_m']:6.2f} / {m['floor_accuracy']:4.0%}{failed}"


def load_real(data: Path) -> tuple[Localizer, OsmAgMap, list[Fingerprint]]:
    """The localizer of the real AP map, the real survey, and its scans in the localizer's frame."""
    # The paper style leaves out prints without 5 GHz readings, once per locator: not news here.
    logging.getLogger("osmag_wifi_spec.localization.radiomap").setLevel(logging.ERROR)
    if not (data / "AP_MAP.osm").is_file():
        raise SystemExit(f"needs the real data in {data}")
    localizer = Localizer(OsmAgMap.from_document(read_map_document(data / "AP_MAP.osm"), warn=False))
    survey = OsmAgMap.from_document(read_map_document(data / "FingerprintedAreas.osm"), warn=False)
    return localizer, survey, list(in_frame(survey.fingerprints, localizer.frame))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--data", type=Path, default=DATA)
    ap.add_argument("--k", type=int, default=3)
    ap.add_argument("--seeds", type=int, nargs="*", default=[1, 2, 3], help="simulated surveys (none: skip)")
    args = ap.parse_args()
    t0 = time.perf_counter()
    localizer, survey, tests = load_real(args.data)
    frame = survey.require_frame()
    folds = {s.name: labels_of(s, tests) for s in SPLITS}

    rows: dict[str, dict[str, Evaluation]] = {}
    rows["AP map, calibrated on the other folds"] = {
        s.name: cross_validate(localizer, tests, [folds[s.name][fp.id] for fp in tests])[0] for s in SPLITS}
    fixed = evaluate(localizer, tests)
    rows["AP map, paper's model uncalibrated (learns nothing)"] = dict.fromkeys(folds, fixed)
    rows["centroid of the 3 strongest APs (learns nothing)"] = dict.fromkeys(
        folds, evaluate(CentroidLocator(localizer), tests))
    baselines: list[str] = []
    for style in KnnStyle:
        knn = KnnLocator(survey.fingerprints, frame, k=args.k, style=style)
        name = f"KNN {style.value}, k={args.k}" + (" (default)" if style is DEFAULT_KNN_STYLE else "")
        rows[name] = {s.name: run_prints(knn, folds[s.name]) for s in SPLITS}
        baselines.append(name)
    # How much of the union's trouble is prints that share no BSSID with the scan.
    union = KnnLocator(survey.fingerprints, frame, k=args.k, style=KnnStyle.union)
    union.needs_shared_bssid = True
    name = f"KNN union, k={args.k}, neighbours share a BSSID"
    rows[name] = {s.name: run_prints(union, folds[s.name]) for s in SPLITS}
    baselines.append(name)
    horus = HorusLocator(survey.fingerprints, frame, k=args.k)
    name = f"Horus-style likelihood, k={args.k}"
    rows[name] = {s.name: run_prints(horus, folds[s.name]) for s in SPLITS}
    baselines.append(name)

    print("66 real scans, mean / p95 (m) / floor right; folds per split: "
          + ", ".join(f"{s.name} {len(set(folds[s.name].values()))}" for s in SPLITS))
    width = max(len(r) for r in rows)
    print(f"{'method':<{width}}  " + "  ".join(f"{s.name:<33}" for s in SPLITS))
    for r, per in rows.items():
        print(f"{r:<{width}}  " + "  ".join(f"{cell(per[s.name]):<33}" for s in SPLITS))

    print("\nThe AP map (calibrated on the other folds) against the best fingerprinting baseline, by mean:")
    for s in SPLITS:
        best = min(baselines, key=lambda b: rows[b][s.name].metrics()["mean_m"])
        a = rows["AP map, calibrated on the other folds"][s.name].metrics()
        b = rows[best][s.name].metrics()
        verdict = "AP map wins" if a["mean_m"] < b["mean_m"] else "fingerprinting wins"
        print(f"  {s.name:<20} AP {a['mean_m']:.2f} m (p95 {a['p95_m']:.2f}) vs {best} {b['mean_m']:.2f} m "
              f"(p95 {b['p95_m']:.2f}, {b['failed']} failed): {verdict} by {abs(b['mean_m'] - a['mean_m']):.2f} m, "
              f"ratio {b['mean_m'] / a['mean_m']:.2f}")

    walks = folds[Split("walks").name]
    print("\nKNN styles under leave-one-walk-out, mean / p95 (m) / floor right, by k:")
    for style in KnnStyle:
        cells = [cell(run_prints(KnnLocator(survey.fingerprints, frame, k=k, style=style), walks)) for k in (1, 3, 5)]
        print(f"  {style.value:<7} " + "  ".join(f"k={k}: {c:<31}" for k, c in zip((1, 3, 5), cells, strict=True)))
    cells = [cell(run_prints(HorusLocator(survey.fingerprints, frame, k=k), walks)) for k in (1, 3, 5)]
    print(f"  {'horus':<7} " + "  ".join(f"k={k}: {c:<31}" for k, c in zip((1, 3, 5), cells, strict=True)))

    print("\nThe paper's Table I (its 1,491-print survey; held-out scans not public): mean, std, RMSE, p95 (m)")
    for what, *v in PAPER:
        print(f"  {what:<34} " + "  ".join(f"{x:6.2f}" for x in v))
    if args.seeds:
        simulated(args.data, args.seeds, args.k)
    print(f"\n({time.perf_counter() - t0:.0f} s)")


def simulated(data: Path, seeds: list[int], k: int) -> None:
    """The fingerprinting baselines on simulated surveys: mean error (m) per split, averaged over seeds."""
    aps = OsmAgMap.from_document(read_map_document(data / "AP_MAP.osm"), warn=False).access_points
    names = [f"KNN {s.value}" + (" (default)" if s is DEFAULT_KNN_STYLE else "") for s in KnnStyle] + ["Horus"]
    for points in SIM_POINTS:
        means: dict[tuple[str, str], list[float]] = {}
        for seed in seeds:
            m = OsmAgMap.from_document(read_map_document(data / "base_map.osm"), warn=False)
            apply_survey(m, simulate_survey(m, aps, points=points, sigma=6.0, seed=seed))
            survey = OsmAgMap.from_document(m.document, warn=False)
            prints, frame = survey.fingerprints, survey.require_frame()
            locators: list[PrintMatcher] = [KnnLocator(prints, frame, k=k, style=s) for s in KnnStyle]
            locators.append(HorusLocator(prints, frame, k=k))
            for split in SIM_SPLITS:
                folds = labels_of(split, prints)
                for name, loc in zip(names, locators, strict=True):
                    means.setdefault((name, split.name), []).append(run_prints(loc, folds).metrics()["mean_m"])
        print(f"\nSimulated surveys, {points} points, sigma 6 dB, seeds {', '.join(map(str, seeds))}, k={k}: "
              "mean error (m), mean over seeds [range]")
        width = max(len(n) for n in names)
        print(f"  {'':<{width}}  " + "  ".join(f"{s.name:<24}" for s in SIM_SPLITS))
        for name in names:
            cells = [means[name, s.name] for s in SIM_SPLITS]
            print(f"  {name:<{width}}  " + "  ".join(
                f"{np.mean(c):6.2f} [{min(c):.2f}-{max(c):.2f}]".ljust(24) for c in cells))


if __name__ == "__main__":
    main()
