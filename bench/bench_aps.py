"""AP localization on the real ShanghaiTech floor plan, with the 48 published APs as the truth.

    python bench/bench_aps.py [--seeds 3] [--repeat 5]

For each setting (sigma 6 dB with 1,500 survey points, sigma 8 dB, and 300
points) and each seed: simulate a survey, fit the model with 8 APs "placed by
hand" (4 per level, west to east), place all 48 APs as ``localize-aps`` does
(wall-aware with transmit offsets), by the wall-aware method alone, plain
trilateration and the paper's method, and compare with the truth.
Prints the errors per setting (mean over the seeds, and the worst seed), the
robot localizer on the placed APs against the true ones, the AP map's size,
and the time of the whole ``osmag-tool localize-aps`` command with its phases.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from osmag_wifi_spec.io import read_map_document
from osmag_wifi_spec.localization.aps import Method, localize_aps
from osmag_wifi_spec.localization.evaluate import compare_aps, evaluate
from osmag_wifi_spec.localization.fitting import fit_model
from osmag_wifi_spec.localization.localizer import Localizer
from osmag_wifi_spec.localization.offsets import place_aps
from osmag_wifi_spec.localization.propagation import PropagationModel
from osmag_wifi_spec.localization.simulate import apply_survey, hand_placed, simulate_survey
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.walls import build_walls
from osmag_wifi_spec.model.wifi_edit import merge_access_points, set_bssids, set_model

DATA = Path(__file__).resolve().parent.parent.parent / "shared" / "data" / "shanghaitech"
SETTINGS = [("sigma 6 dB, 1,500 points", 6.0, 1500), ("sigma 8 dB, 1,500 points", 8.0, 1500),
            ("sigma 6 dB, 300 points", 6.0, 300)]


def load(name: str) -> OsmAgMap:
    return OsmAgMap.from_document(read_map_document(DATA / name))


def survey(sigma: float, points: int, seed: int):  # type: ignore[no-untyped-def]
    """(survey map, simulation, truth map) for one setting."""
    truth = load("AP_MAP.osm")
    m = load("base_map.osm")
    simulated = simulate_survey(m, truth.access_points, points=points, sigma=sigma, seed=seed)
    apply_survey(m, simulated)
    return OsmAgMap.from_document(m.document), simulated, truth


#: The rows of the accuracy table: localize-aps's default (wall-aware with transmit offsets), then each method alone.
WITH_OFFSETS = "wall-aware + offsets"
ROWS = [WITH_OFFSETS, *(m.value for m in Method)]


def place(s: OsmAgMap, truth: OsmAgMap, model: PropagationModel) -> dict[str, dict[str, float]]:
    walls = build_walls(s)
    frame = s.require_frame()
    out = {method.value: compare_aps(localize_aps(s, model, method=method, walls=walls).estimates,
                                     truth.access_points, frame)[0].metrics() for method in Method}
    out[WITH_OFFSETS] = compare_aps(place_aps(s, model, walls=walls).estimates, truth.access_points,
                                    frame)[0].metrics()
    return out


def accuracy(seeds: int) -> None:
    print("AP error against the 48 published APs (2-D metres; mean over seeds, worst seed in brackets):")
    print(f"  {'setting':<26} {'method':<21} {'mean':>12} {'median':>7} {'p95':>6} {'level':>7}  vs plain")
    for label, sigma, points in SETTINGS:
        runs = []
        for seed in range(1, seeds + 1):
            s, _, truth = survey(sigma, points, seed)
            model = fit_model(s, hand_placed(truth.access_points)).model()
            runs.append(place(s, truth, model))
        for row in ROWS:
            mean = [r[row]["mean_m"] for r in runs]
            plain = [r[Method.plain.value]["mean_m"] for r in runs]
            gain = statistics.mean(1 - a / b for a, b in zip(mean, plain, strict=True))
            print(f"  {label:<26} {row:<21} {statistics.mean(mean):>5.2f} ({max(mean):>4.2f}) "
                  f"{statistics.mean(r[row]['median_m'] for r in runs):>7.2f} "
                  f"{statistics.mean(r[row]['p95_m'] for r in runs):>6.2f} "
                  f"{statistics.mean(r[row]['floor_accuracy'] for r in runs):>7.1%}  "
                  + ("" if row == Method.plain.value else f"{gain:+.0%}"))
            label = ""


def robot() -> None:
    s, simulated, truth = survey(6.0, 1500, 1)
    model = fit_model(s, hand_placed(truth.access_points)).model()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "survey.osm"
        s.document.write(path)
        maps = {}
        for name, result in (("placed APs", place_aps(s, model)), ("without offsets", localize_aps(s, model))):
            m = OsmAgMap.from_document(read_map_document(path))
            merge_access_points(m, [e.to_record() for e in result.estimates])
            maps[name] = OsmAgMap.from_document(m.document)
    for radio in simulated.radios:
        set_bssids(truth.access_points[radio.ap].element, radio.band, radio.bssids)
    truth = OsmAgMap.from_document(truth.document)
    base = load("base_map.osm")
    apply_survey(base, simulate_survey(base, truth.access_points, points=200, sigma=6.0, seed=2, levels={1, 2}))
    tests = OsmAgMap.from_document(base.document).fingerprints
    on_truth = evaluate(Localizer(truth, model=model), tests).metrics()
    line = (f"robot localizer, 200 separate simulated scans on levels 1-2: true APs mean {on_truth['mean_m']:.2f} m "
            f"(median {on_truth['median_m']:.2f})")
    for name, placed in maps.items():
        on = evaluate(Localizer(placed, model=model), tests).metrics()
        line += (f", {name} mean {on['mean_m']:.2f} m (median {on['median_m']:.2f}): "
                 f"{on['mean_m'] / on_truth['mean_m'] - 1:+.1%}")
    print(line)


def speed(repeat: int) -> None:
    s, _, truth = survey(6.0, 1500, 1)
    model = fit_model(s, hand_placed(truth.access_points)).model()
    assert s.root is not None
    set_model(s.document, s.root, model.to_tags())
    with tempfile.TemporaryDirectory() as tmp:
        path, out = Path(tmp) / "survey.osm", Path(tmp) / "apmap.osm"
        s.document.write(path)
        phases = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            m = OsmAgMap.from_document(read_map_document(path))
            t1 = time.perf_counter()
            walls = build_walls(m)
            t2 = time.perf_counter()
            result = place_aps(m, PropagationModel.for_map_root(m.root.tag_dict() if m.root else None), walls=walls)
            t3 = time.perf_counter()
            merge_access_points(m, [e.to_record() for e in result.estimates])
            m.document.write(out, overwrite=True)
            t4 = time.perf_counter()
            phases.append((t1 - t0, t2 - t1, t3 - t2, t4 - t3))
        best = [min(p[i] for p in phases) for i in range(4)]
        # As an installed copy runs: with bytecode cached (the first run writes it, uncounted).
        env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
        argv = [sys.executable, "-m", "osmag_wifi_spec", "-q", "localize-aps", str(path), "-o", str(out), "--overwrite"]
        subprocess.run(argv, check=True, capture_output=True, env=env)
        command = []
        for _ in range(repeat):
            t = time.perf_counter()
            subprocess.run(argv, check=True, capture_output=True, env=env)
            command.append(time.perf_counter() - t)
        size_mb = path.stat().st_size / 1e6
        doc = read_map_document(out)
        ap_nodes = [n for n in doc.elements("node") if n.get("osmAG:node:type") == "AP"]
        fps = [n for n in doc.elements("node") if n.get("osmAG:node:type") == "fingerprint"]
        ap_bytes = sum(doc.size_of(n) for n in ap_nodes)
        fp_bytes = sum(doc.size_of(n) for n in fps)
    print(f"osmag-tool localize-aps on the 1,500-point survey ({size_mb:.1f} MB): {min(command):.2f} s "
          f"(median {statistics.median(command):.2f} s of {repeat}, Python start-up included)")
    print(f"  read and model {best[0]:.2f} s, walls {best[1]:.2f} s, grouping and placing {best[2]:.2f} s, "
          f"writing {best[3]:.2f} s")
    links = int(np.sum([len(fp.bssids) for fp in OsmAgMap.from_document(doc).fingerprints]))
    print(f"  the published code's wall test (a shapely call per ray, 0.64 ms): {links * 0.64e-3:.0f} s per pass "
          f"over the survey's {links:,} readings")
    print(f"AP data: {len(ap_nodes)} nodes, {ap_bytes / 1000:.1f} kB ({ap_bytes / len(ap_nodes):.0f} B per AP); "
          f"the survey's fingerprints {fp_bytes / 1000:,.0f} kB: {fp_bytes / ap_bytes:.0f}x smaller")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    if not (DATA / "AP_MAP.osm").is_file():
        raise SystemExit(f"needs the real data in {DATA}")
    speed(args.repeat)
    robot()
    accuracy(args.seeds)


if __name__ == "__main__":
    main()
