"""How fast ``osmag-tool import-fingerprints`` turns a robot's recording into a survey.

A robot drives the simulated survey paths of the real floor plan at 0.5 m/s,
logging a pose at 10 Hz and WiFi scans spread evenly over the drive (each
with the readings of the nearest simulated survey point).  The scans go to JSON lines, the poses to
CSV, and the command imports them onto base_map.osm.

    python bench/bench_import.py [--scans 20000]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from osmag_wifi_spec.io import read_map_document
from osmag_wifi_spec.localization.simulate import simulate_survey
from osmag_wifi_spec.model.osmag import OsmAgMap

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "shanghaitech"
T0_NS = 1_751_548_258_000_000_000
SPEED_MPS = 0.5


def recording(n_scans: int, out: Path) -> tuple[Path, Path, int]:
    """Write scans.jsonl and poses.csv of one drive; returns them and the number of readings."""
    base = OsmAgMap.from_document(read_map_document(DATA / "base_map.osm"))
    truth = OsmAgMap.from_document(read_map_document(DATA / "AP_MAP.osm")).access_points
    points = max(n_scans // 2, 10)  # about 1 m apart, 2 s each at 0.5 m/s
    fps = simulate_survey(base, truth, points=points, sigma=6.0, seed=0).fingerprints
    xy = np.array([[f.x, f.y] for f in fps])
    level = np.array([f.level for f in fps])
    step = np.r_[0.0, np.hypot(*np.diff(xy, axis=0).T)]
    s = np.cumsum(np.minimum(step, 2.0))  # a jump between paths is driven at walking pace too
    duration = s[-1] / SPEED_MPS
    t_pose = np.arange(0.0, duration, 0.1)
    px, py = np.interp(t_pose * SPEED_MPS, s, xy[:, 0]), np.interp(t_pose * SPEED_MPS, s, xy[:, 1])
    plevel = level[np.minimum(np.searchsorted(s, t_pose * SPEED_MPS), len(s) - 1)]
    poses = out / "poses.csv"
    with poses.open("w") as f:
        f.write("timestamp_ns,x,y,level\n")
        for t, x, y, lv in zip(t_pose, px, py, plevel, strict=True):
            f.write(f"{T0_NS + int(t * 1e9)},{x:.3f},{y:.3f},{lv}\n")
    t_scan = np.linspace(0.5, duration - 0.5, n_scans)
    nearest = np.minimum(np.searchsorted(s, t_scan * SPEED_MPS), len(fps) - 1)
    scans = out / "scans.jsonl"
    readings = 0
    with scans.open("w") as f:
        for t, i in zip(t_scan, nearest, strict=True):
            rs = [{"bssid": b, "rssi": r, "freq": q} for b, r, q in fps[int(i)].readings]
            readings += len(rs)
            f.write(json.dumps({"timestamp_ns": T0_NS + int(t * 1e9), "readings": rs}) + "\n")
    return scans, poses, readings


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scans", type=int, default=20000)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        scans, poses, readings = recording(args.scans, d)
        env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
        t = time.perf_counter()
        done = subprocess.run([sys.executable, "-m", "osmag_wifi_spec", "-q", "import-fingerprints",
                               str(DATA / "base_map.osm"), "--scans", str(scans), "--poses", str(poses),
                               "-o", str(d / "survey.osm"), "-f", "json"],
                              check=True, capture_output=True, text=True, env=env)
        wall = time.perf_counter() - t
        report = json.loads(done.stdout)
        size = (d / "survey.osm").stat().st_size
        print(f"import-fingerprints: {args.scans:,} scans ({scans.stat().st_size / 1e6:.0f} MB JSON lines, "
              f"{readings:,} readings) on {sum(1 for _ in poses.open()) - 1:,} poses (10 Hz)")
        print(f"  -> {report['fingerprints']:,} fingerprints (window {report['window_s']:g} s), "
              f"{size / 1e6:.0f} MB written: {wall:.1f} s with Python start-up "
              f"({report['seconds']:.1f} s in the command), {args.scans / wall:,.0f} scans/s")


if __name__ == "__main__":
    main()
