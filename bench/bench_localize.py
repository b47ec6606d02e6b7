"""Speed of the robot localizer and of wall counting on the real ShanghaiTech map.

    python bench/bench_localize.py [--repeat 5] [--scans 1000] [--only two-band]

Prints, on a 48-AP two-band map with a fitted model (the paper's 48 APs, simulated
on both bands over base_map.osm, the model fitted to that survey): map load, the
first fix after a load with and without warm-up, the per-fix median, and one
``localize-scan`` call on 1,000 scans in a JSON-lines file, map load included.
Then, on the published AP map: map load, per-fix latency over the 66 test scans (first pass,
with predictions computed on first use, and warm), the time and accuracy of
calibrating on the other folds (``evaluate --cv``, several fold splits), wall counting for a
48-ray scan and for 100,000 rays, and the same counts done the published
code's way (shapely, one ray at a time) for the ratio.

It runs the checkout it lives in, not an installed copy.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))  # this checkout, not the installed package

import numpy as np  # noqa: E402
import shapely  # noqa: E402

from osmag_wifi_spec.io import read_map_document  # noqa: E402
from osmag_wifi_spec.localization.calibrate import cross_validate  # noqa: E402
from osmag_wifi_spec.localization.crossings import WallIndex  # noqa: E402
from osmag_wifi_spec.localization.evaluate import evaluate, scan_of  # noqa: E402
from osmag_wifi_spec.localization.localizer import Localizer  # noqa: E402
from osmag_wifi_spec.localization.sweep import SweepCounter  # noqa: E402
from osmag_wifi_spec.model.osmag import OsmAgMap  # noqa: E402
from osmag_wifi_spec.model.walls import build_walls  # noqa: E402

DATA = Path(__file__).resolve().parent.parent.parent / "shared" / "data" / "shanghaitech"
PUBLISHED_FIX_S = 0.52  # the published code, measured on the same files (issue notes)


def best_of(fn, repeat: int) -> float:  # type: ignore[no-untyped-def]
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def two_band_map(folder: Path, scans: int) -> tuple[Path, list[list[dict[str, object]]]]:
    """An AP map of the 48 APs on both bands with a fitted model, and the readings of ``scans`` simulated scans."""
    from osmag_wifi_spec.localization.fitting import fit_model
    from osmag_wifi_spec.localization.simulate import apply_survey, record_radios, simulate_survey
    from osmag_wifi_spec.model.osmag import read_map

    base, truth = read_map(DATA / "base_map.osm"), read_map(DATA / "AP_MAP.osm")
    survey = simulate_survey(base, truth.access_points, points=max(scans, 800), seed=1)
    record_radios(truth.access_points, survey)  # both bands on every AP node
    apply_survey(base, survey)
    fitted = fit_model(OsmAgMap.from_document(base.document), truth.access_points).model()
    root = truth.root
    assert root is not None
    for key, value in fitted.to_tags():
        root.set_tag(key, value)
    path = folder / "two_band_ap_map.osm"
    truth.document.write(path, overwrite=True)
    readings = [[{"bssid": b, "rssi": r, "freq": f} for b, r, f in fp.readings] for fp in survey.fingerprints]
    return path, readings[:scans]


def bench_two_band(args: argparse.Namespace) -> None:
    """The targets of the localizer on a 48-AP two-band map with a fitted model."""
    from osmag_wifi_spec import Localizer, Reading, Scan

    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        os.environ["OSMAG_WIFI_CACHE"] = str(folder / "cache")  # starts empty: the first warm load fills it
        ap_map, readings = two_band_map(folder, args.scans)
        scans = [Scan.of(Reading(str(r["bssid"]), float(r["rssi"]), float(r["freq"])) for r in rs)  # type: ignore[arg-type]
                 for rs in readings]
        per_scan = statistics.mean(len(rs) for rs in readings)
        print(f"48-AP two-band map with a fitted model; {len(scans)} simulated scans, {per_scan:.0f} readings each:")
        for warm, what in ((False, "no warm-up (predictions on first use)"),
                           (True, "warm-up, link geometry computed (empty cache)"),
                           (True, "warm-up, link geometry from the on-disk cache")):
            loads, firsts = [], []
            for _ in range(1 if "empty" in what else args.repeat):
                t = time.perf_counter()
                loc = Localizer.from_file(ap_map, warm=warm)
                t1 = time.perf_counter()
                loc.locate(scans[0])
                loads.append(t1 - t)
                firsts.append(time.perf_counter() - t1)
            print(f"  {what}: map load {min(loads):.3f} s (best of {len(loads)}, median "
                  f"{statistics.median(loads):.3f} s), first fix after it {min(firsts) * 1e3:.1f} ms (median "
                  f"{statistics.median(firsts) * 1e3:.1f} ms); {loc.candidates} candidates (targets: load 1 s, "
                  "first fix 100 ms)")
        times, heard = [], []
        for s in scans:
            t = time.perf_counter()
            heard.append(len(loc.locate(s).aps_used))
            times.append(time.perf_counter() - t)
        # The cold first fix grows with the APs a scan hears: time it for scans hearing 5, the median and 15.
        for k in sorted({5, int(statistics.median(heard)), 15}):
            if k not in heard:
                continue
            scan, firsts = scans[heard.index(k)], []
            for _ in range(args.repeat):
                cold = Localizer.from_file(ap_map, warm=False)
                t = time.perf_counter()
                cold.locate(scan)
                firsts.append(time.perf_counter() - t)
            print(f"  no warm-up, first fix of a scan hearing {k} APs: {min(firsts) * 1e3:.1f} ms (median "
                  f"{statistics.median(firsts) * 1e3:.1f} ms; the scans hear {statistics.median(heard):.0f} APs "
                  "in the median)")
        print(f"  per fix (warm): median {statistics.median(times) * 1e3:.2f} ms, p95 "
              f"{np.percentile(times, 95) * 1e3:.2f} ms over {len(scans)} scans (target 5 ms)")
        lines = folder / "scans.jsonl"
        lines.write_text("".join(json.dumps({"readings": rs}) + "\n" for rs in readings))
        env = {**os.environ, "PYTHONPATH": str(ROOT)}
        command = [sys.executable, "-m", "osmag_wifi_spec", "-q", "localize-scan", str(lines), "--map", str(ap_map),
                   "-f", "json"]
        for what, cache in (("geometry cache off", "off"), ("geometry cached", str(folder / "cache"))):
            walls = []
            for _ in range(max(1, args.repeat // 2)):
                t = time.perf_counter()
                done = subprocess.run(command, env={**env, "OSMAG_WIFI_CACHE": cache}, capture_output=True,
                                      text=True, check=False)
                walls.append(time.perf_counter() - t)
            fixes = sum("\"lat\"" in line for line in done.stdout.splitlines())
            print(f"  osmag-tool localize-scan on {len(scans)} scans (JSON lines), one call, {what}: "
                  f"{min(walls):.2f} s best, {statistics.median(walls):.2f} s median, start-up and map load "
                  f"included; {fixes} fixes (exit {done.returncode}; target 5 s)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--scans", type=int, default=1000, help="simulated scans for the two-band part")
    ap.add_argument("--only", choices=["two-band"], help="run only that part")
    args = ap.parse_args()
    if not (DATA / "AP_MAP.osm").is_file():
        raise SystemExit(f"needs the real data in {DATA}")
    bench_two_band(args)
    if args.only:
        return

    def load() -> Localizer:
        return Localizer(OsmAgMap.from_document(read_map_document(DATA / "AP_MAP.osm")))

    load_s = best_of(load, args.repeat)
    print(f"map load (read AP_MAP.osm, model, walls, candidate grid): {load_s:.3f} s")
    tests = OsmAgMap.from_document(read_map_document(DATA / "FingerprintedAreas.osm")).fingerprints
    scans = [scan_of(fp) for fp in tests]
    loc = load()
    first = []
    for s in scans:
        t = time.perf_counter()
        loc.locate(s)
        first.append(time.perf_counter() - t)
    warm = []
    for _ in range(args.repeat):
        for s in scans:
            t = time.perf_counter()
            loc.locate(s)
            warm.append(time.perf_counter() - t)
    med = statistics.median(warm)
    print(f"per fix, {len(scans)} test scans: first pass median {statistics.median(first) * 1e3:.2f} ms "
          f"(max {max(first) * 1e3:.1f} ms, predictions computed on first use); warm median {med * 1e3:.2f} ms, "
          f"p95 {np.percentile(warm, 95) * 1e3:.2f} ms -> {PUBLISHED_FIX_S / med:.0f}x faster than the published "
          f"code's {PUBLISHED_FIX_S:.2f} s")
    warm_loc = Localizer(loc.map, walls=loc.walls, warm=True)
    t = time.perf_counter()
    evaluate(warm_loc, tests)
    print(f"  (a localizer built with warm=True: {loc.candidates} candidates x {len(loc.aps)} APs predicted at "
          f"load; evaluate over the test set {time.perf_counter() - t:.3f} s)")

    plain = evaluate(warm_loc, tests).metrics()
    print(f"calibration on the other folds (evaluate --cv), against {plain['mean_m']:.2f} m mean, "
          f"{plain['p95_m']:.2f} m p95, {plain['within_sigma']:.0%} within sigma uncalibrated:")
    for folds, seed in ((6, 0), (6, 1), (6, 2), (3, 0), (None, 0)):
        t = time.perf_counter()
        cv, cals = cross_validate(warm_loc, tests, folds, seed=seed)
        cv_s, c = time.perf_counter() - t, cv.metrics()
        name = "leave-one-out" if folds is None else f"{folds} folds, seed {seed}"
        print(f"  {name}: {cv_s:.2f} s; mean {c['mean_m']:.2f} m ({c['mean_m'] / plain['mean_m'] - 1:+.0%}), "
              f"p95 {c['p95_m']:.2f} m, max {c['max_m']:.2f} m, within sigma {c['within_sigma']:.0%}, "
              f"floor {c['floor_accuracy']:.0%}; rx_offset {sorted({k.rx_offset for k in cals})}, "
              f"sigma_slope {sorted({k.sigma_slope for k in cals})}")

    m = loc.map
    walls = build_walls(m)
    level = max(walls.levels, key=lambda k: len(walls.levels[k].segments))
    seg = walls.levels[level].segments
    index = WallIndex(seg)
    rng = np.random.default_rng(0)
    lo, hi = seg[:, :2].min(axis=0), seg[:, :2].max(axis=0)
    aps = np.array([[a.x, a.y] for a in m.access_points])
    p48 = np.repeat(rng.uniform(lo, hi, (1, 2)), len(aps), axis=0)
    t48 = best_of(lambda: index.count(p48, aps), args.repeat * 10)
    print(f"wall counting, level {level} ({len(seg)} walls after merging and door cuts):")
    print(f"  one scan, {len(aps)} rays (robot to every AP): {t48 * 1e3:.3f} ms")
    p, q = rng.uniform(lo, hi, (100_000, 2)), rng.uniform(lo, hi, (100_000, 2))
    t100k = best_of(lambda: index.count(p, q), max(1, args.repeat // 2))
    lines = shapely.linestrings(seg.reshape(-1, 2, 2))
    n_slow = 300

    def per_ray() -> None:
        for a, b in zip(p[:n_slow], q[:n_slow], strict=True):
            ray = shapely.LineString([a, b])
            sum(1 for line in lines if ray.intersects(line))

    slow = best_of(per_ray, 1) / n_slow
    print(f"  100,000 random rays: {t100k:.3f} s ({t100k / 1e5 * 1e6:.1f} us per ray); shapely one ray and one "
          f"wall at a time: {slow * 1e3:.2f} ms per ray -> {slow * 1e5 / t100k:.0f}x")
    sweep = SweepCounter(aps, {level: seg})
    o = rng.integers(0, len(aps), 100_000)
    tq = best_of(lambda: sweep.count(o, np.full(100_000, level), p), args.repeat)
    print(f"  100,000 rays from the {len(aps)} APs by the angular sweep the localizer uses: {tq:.3f} s "
          f"({t100k / tq:.0f}x the ray index, {slow * 1e5 / tq:.0f}x shapely)")


if __name__ == "__main__":
    main()
