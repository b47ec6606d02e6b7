"""KNN distances beyond the styles offered: does any beat the default where it is weakest, the real walks?

    python bench/bench_knn_variants.py [--data DIR] [--k 3] [--seeds 1 2 3] [--miss 0.4]

The variants are the ``scan``, ``shared`` and ``powed`` styles of KnnLocator and,
from the paper ``powed`` comes from (Torres-Sospedra et al., 2015), its other
representations with the same Sørensen distance: ``positive`` (RSSI - min) and
``exponential`` (exp((RSSI - min) / 24)), with min = -104 dBm and 0 when not
heard; and ``powed`` over the scan's own BSSIDs only (what a print hears
beyond the scan is ignored, as in ``scan``).  Every parameter is the paper's;
none is fitted here.

Real: the 66 scans of FingerprintedAreas.osm under the four splits of
bench_baselines.py (mean / p95 m, failures), the mean per walk, and each
variant's paired difference to the default under walks and blocks, over the
scans both locate, with a bootstrap 95 % interval (10,000 resamples).

Detection: how often a scan hears a BSSID that another scan within 3 m on
its level heard, by that reading's RSSI, real and simulated.  Real scans miss
even strong BSSIDs; the simulation misses none above its cut-off.

Simulated: the surveys of bench_baselines.py (1,500 and 300 points, sigma 6
dB, each seed) under 6 folds, 6 and 20 blocks and one level held out at a
time (a real walk is a whole level), then the same surveys with each reading
missed at random with probability ``--miss`` (0: skip), as a real receiver
misses them.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time
from pathlib import Path

import numpy as np
from bench_baselines import DATA, SIM_POINTS, SIM_SPLITS, SPLITS, labels_of, load_real, run_prints

from osmag_wifi_spec.defaults import DEFAULT_KNN_STYLE, KnnStyle
from osmag_wifi_spec.io import read_map_document
from osmag_wifi_spec.localization.evaluate import Evaluation
from osmag_wifi_spec.localization.knn import POWED_MIN_DBM, KnnLocator, _sorensen
from osmag_wifi_spec.localization.radiomap import BoolArray, FloatArray, RadioMap, blocks
from osmag_wifi_spec.localization.simulate import apply_survey, simulate_survey
from osmag_wifi_spec.model.frame import LocalFrame
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.wifi import Fingerprint

#: Torres-Sospedra et al.'s alpha of the exponential representation (dB).
EXP_ALPHA_DB = 24.0
STYLES = (KnnStyle.scan, KnnStyle.shared, KnnStyle.powed)
VARIANTS = ("positive", "exponential", "powed, scan's BSSIDs")
NEAR_M = 3.0
RSSI_BINS = (-121, -85, -80, -75, -70, -65, -60, -50, -40, 1)


def represent(kind: str, values: FloatArray, heard: BoolArray) -> FloatArray:
    """Torres-Sospedra's representations, 0 when not heard."""
    positive = np.where(heard, np.maximum(values - POWED_MIN_DBM, 0.0), 0.0)
    if kind == "positive":
        return positive
    if kind == "exponential":
        out: FloatArray = np.where(heard, np.exp((positive + POWED_MIN_DBM) / EXP_ALPHA_DB), 0.0)
        return out
    powed: FloatArray = (positive / -POWED_MIN_DBM) ** math.e
    return powed


class Variant(KnnLocator):
    """A KNN whose distance is one of :data:`VARIANTS` (the rest as the powed style)."""

    def __init__(self, fingerprints: list[Fingerprint], frame: LocalFrame, *, k: int, variant: str) -> None:
        super().__init__(fingerprints, frame, k=k, style=KnnStyle.powed)
        self.variant = variant

    def _scores(self, values: FloatArray, heard: BoolArray, train: BoolArray | None) -> FloatArray:
        r = self.radio
        if self.variant == "powed, scan's BSSIDs":
            return _sorensen_over_scan(represent("powed", values, heard), represent("powed", r.mean, r.heard), heard)
        d = represent(self.variant, r.mean, r.heard)
        return _sorensen(represent(self.variant, values, heard), d, d.sum(axis=1))


def _sorensen_over_scan(q: FloatArray, d: FloatArray, heard: BoolArray) -> FloatArray:
    out = np.empty((len(q), len(d)))
    cols = np.flatnonzero(heard.any(axis=0))
    qc, dc, hc = q[:, cols], d[:, cols], heard[:, cols]
    for part in blocks(len(q), len(d), len(cols)):
        mask = hc[part, None, :]
        num = (np.abs(qc[part, None, :] - dc[None]) * mask).sum(axis=2)
        den = ((qc[part, None, :] + dc[None]) * mask).sum(axis=2)
        out[part] = np.divide(num, den, out=np.ones_like(num), where=den > 0)
    return out


def locators(prints: list[Fingerprint], frame: LocalFrame, k: int) -> dict[str, KnnLocator]:
    out: dict[str, KnnLocator] = {
        s.value + (" (default)" if s is DEFAULT_KNN_STYLE else ""): KnnLocator(prints, frame, k=k, style=s)
        for s in STYLES}
    out.update({v: Variant(prints, frame, k=k, variant=v) for v in VARIANTS})
    return out


def errors(e: Evaluation) -> FloatArray:
    return np.array([np.nan if p.error_m is None else p.error_m for p in e.points])


def paired(a: FloatArray, b: FloatArray, rng: np.random.Generator) -> str:
    """Mean of a - b over the points both locate, and a bootstrap 95 % interval."""
    d = (a - b)[~(np.isnan(a) | np.isnan(b))]
    means = rng.choice(d, (10_000, len(d))).mean(axis=1)
    lo, hi = np.percentile(means, [2.5, 97.5])
    return f"{d.mean():+6.2f} [{lo:+.2f}, {hi:+.2f}]"


def detection(radio: RadioMap) -> str:
    """Share of a print's BSSIDs that prints within NEAR_M on its level hear, by the first print's RSSI."""
    near = (np.hypot(*(radio.xy[:, None, :] - radio.xy[None, :, :]).transpose(2, 0, 1)) <= NEAR_M) \
        & (radio.levels[:, None] == radio.levels[None, :]) & ~np.eye(len(radio), dtype=bool)
    i, j = np.nonzero(near)
    heard = radio.heard[i]
    rssi, also = radio.mean[i][heard], radio.heard[j][heard]
    b = np.digitize(rssi, RSSI_BINS) - 1
    cells = [f"{RSSI_BINS[k]}..{RSSI_BINS[k + 1]}: {also[b == k].mean():4.0%}" for k in range(len(RSSI_BINS) - 1)
             if (b == k).sum() >= 5]
    return f"{len(i)} pairs; " + ", ".join(cells)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--data", type=Path, default=DATA)
    ap.add_argument("--k", type=int, default=3)
    ap.add_argument("--seeds", type=int, nargs="*", default=[1, 2, 3], help="simulated surveys (none: skip)")
    ap.add_argument("--miss", type=float, default=0.4, help="chance a simulated reading is missed (0: skip)")
    args = ap.parse_args()
    t0 = time.perf_counter()
    _, survey, tests = load_real(args.data)
    folds = {s.name: labels_of(s, tests) for s in SPLITS}
    locs = locators(survey.fingerprints, survey.require_frame(), args.k)
    runs = {(n, s): run_prints(loc, folds[s]) for n, loc in locs.items() for s in folds}

    print(f"66 real scans, k={args.k}, mean / p95 (m), failures")
    width = max(len(n) for n in locs)
    print(f"  {'':<{width}}  " + "  ".join(f"{s:<24}" for s in folds))
    for n in locs:
        cells = [runs[n, s].metrics() for s in folds]
        print(f"  {n:<{width}}  " + "  ".join(
            f"{m['mean_m']:6.2f} / {m['p95_m']:6.2f}" + (f" ({m['failed']})" if m["failed"] else "").ljust(8)
            for m in cells))

    walks = folds["leave-one-walk-out"]
    radio = next(iter(locs.values())).radio
    walk = np.array([walks[int(i)] for i in radio.ids])
    # A scan whose level no other walk has a print on can only be matched across the floor.
    alone = np.array([not np.any((walk != walk[i]) & (radio.levels == radio.levels[i])) for i in range(len(walk))])
    print("\nMean error (m) per walk held out (its scans, their levels), and over the scans whose level "
          "the other walks have prints on or not:")
    print(f"  {'':<{width}}  " + "  ".join(
        f"{int((walk == w).sum())} on {','.join(map(str, sorted(set(radio.levels[walk == w].tolist()))))}".ljust(9)
        for w in np.unique(walk)) + f"  {'level printed':>13}  {'level unprinted':>15}")
    for n in locs:
        e = errors(runs[n, "leave-one-walk-out"])
        print(f"  {n:<{width}}  " + "  ".join(f"{np.nanmean(e[walk == w]):9.2f}" for w in np.unique(walk))
              + f"  {np.nanmean(e[~alone]):13.2f}  {np.nanmean(e[alone]):15.2f}")

    default = next(n for n in locs if "(default)" in n)
    rng = np.random.default_rng(0)
    print(f"\nEach variant minus {default}, mean error over the scans both locate (m), bootstrap 95 %:")
    everyone = np.ones(len(walk), dtype=bool)
    for s, which, sel in (("leave-one-walk-out", "", everyone), ("leave-one-walk-out", ", level printed", ~alone),
                          ("6 spatial blocks", "", everyone)):
        print(f"  {s}{which}")
        for n in locs:
            if n != default:
                print(f"    {n:<{width}}  {paired(errors(runs[n, s])[sel], errors(runs[default, s])[sel], rng)}")

    print(f"\nDetection: share of a scan's BSSIDs (by its RSSI, dBm) heard by scans within {NEAR_M:g} m on its level")
    print(f"  real:      {detection(radio)}")
    if args.seeds:
        simulated(args.data, args.seeds, args.k, [0.0] + ([args.miss] if args.miss > 0 else []))
    print(f"\n({time.perf_counter() - t0:.0f} s)")


def simulated(data: Path, seeds: list[int], k: int, misses: list[float]) -> None:
    aps = OsmAgMap.from_document(read_map_document(data / "AP_MAP.osm"), warn=False).access_points
    split_names = [s.name for s in SIM_SPLITS] + ["levels"]
    for miss in misses:
        for points in SIM_POINTS:
            means: dict[tuple[str, str], list[float]] = {}
            for seed in seeds:
                m = OsmAgMap.from_document(read_map_document(data / "base_map.osm"), warn=False)
                sim = simulate_survey(m, aps, points=points, sigma=6.0, seed=seed)
                if miss > 0:
                    drop = np.random.default_rng([seed, 2])
                    kept = [dataclasses.replace(fp, readings=tuple(r for r in fp.readings if drop.random() >= miss))
                            for fp in sim.fingerprints]
                    sim = dataclasses.replace(sim, fingerprints=[fp for fp in kept if fp.readings])
                apply_survey(m, sim)
                s = OsmAgMap.from_document(m.document, warn=False)
                prints = s.fingerprints
                if seed == seeds[0] and points == SIM_POINTS[-1]:
                    print(f"  simulated, {points} points, seed {seed}, missed {miss:.0%}: "
                          f"{detection(RadioMap(prints, s.require_frame()))}")
                folds = {split.name: labels_of(split, prints) for split in SIM_SPLITS}
                folds["levels"] = {fp.id: int(fp.level) for fp in prints if fp.level is not None}
                for n, loc in locators(prints, s.require_frame(), k).items():
                    for name in split_names:
                        means.setdefault((n, name), []).append(run_prints(loc, folds[name]).metrics()["mean_m"])
            names = list(dict.fromkeys(n for n, _ in means))
            print(f"\nSimulated, {points} points, sigma 6 dB, {miss:.0%} of readings missed, seeds "
                  f"{', '.join(map(str, seeds))}, k={k}: mean error (m), mean over seeds [range]")
            width = max(len(n) for n in names)
            print(f"  {'':<{width}}  " + "  ".join(f"{s:<22}" for s in split_names))
            for n in names:
                print(f"  {n:<{width}}  " + "  ".join(
                    f"{np.mean(means[n, s]):6.2f} [{min(means[n, s]):.2f}-{max(means[n, s]):.2f}]".ljust(22)
                    for s in split_names))


if __name__ == "__main__":
    main()
