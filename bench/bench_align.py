"""Accuracy and time of ``import-fingerprints --align`` on the real test scans and on simulated drives.

    python bench/bench_align.py [--trials 8] [--seed 0]

Each trial moves a trajectory whose map position is known by a random rotation (any angle) and
shift (up to 200 m), aligns it back with :func:`~osmag_wifi_spec.model.alignment.align_trajectory`
and prints the rotation error, the largest distance of a point from where it belongs, the time,
and whether the answer was called ambiguous.  Trajectories: the 66 real test scans of
FingerprintedAreas.osm in time order (on the areas of that file, and of base_map.osm), and
stretches of 600 points of the simulator's survey path over base_map.osm (0.5 m apart along
each area's axis and to its doors; the path hops from one area's points to the next, so its
steps cross walls at the true position too, which makes it a harder case than a SLAM trajectory).

It runs the checkout it lives in, not an installed copy.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))  # this checkout, not the installed package

import numpy as np  # noqa: E402

from osmag_wifi_spec.localization.simulate import survey_path  # noqa: E402
from osmag_wifi_spec.model.alignment import LevelAreas, Transform2D, align_trajectory  # noqa: E402
from osmag_wifi_spec.model.osmag import read_map  # noqa: E402
from osmag_wifi_spec.model.recording import timed_fingerprints  # noqa: E402

DATA = ROOT.parent / "shared" / "data" / "shanghaitech"


def trial(m, areas, xy, level, move):  # type: ignore[no-untyped-def]
    t = time.perf_counter()
    a = align_trajectory(m, move.apply(xy), level, areas=areas)
    seconds = time.perf_counter() - t
    back = a.best.transform.apply(move.apply(xy))
    turn = abs((a.best.transform.yaw_deg + move.yaw_deg + 180.0) % 360.0 - 180.0)
    return turn, float(np.hypot(*(back - xy).T).max()), seconds, a.ambiguous


def report(name: str, rows: list[tuple[float, float, float, bool]]) -> None:
    turns, errs, secs, amb = zip(*rows, strict=True)
    good = sum(t <= 1.0 and e <= 0.5 for t, e in zip(turns, errs, strict=True))
    print(f"{name}: {len(rows)} trials; within 1° and 0.5 m: {good}/{len(rows)}; rotation error median "
          f"{statistics.median(turns):.3f}° (max {max(turns):.3f}°), largest point error median "
          f"{statistics.median(errs):.3f} m (max {max(errs):.3f} m); {statistics.median(secs):.1f} s median per "
          f"alignment (max {max(secs):.1f} s); ambiguous {sum(amb)}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--trials", type=int, default=8)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    if not (DATA / "base_map.osm").is_file():
        raise SystemExit(f"needs the real data in {DATA}")
    rng = np.random.default_rng(args.seed)
    moves = [Transform2D(float(rng.uniform(-200, 200)), float(rng.uniform(-200, 200)), float(rng.uniform(-180, 180)))
             for _ in range(args.trials)]
    base = read_map(DATA / "base_map.osm")
    areas = LevelAreas(base)
    scans_map = read_map(DATA / "FingerprintedAreas.osm")
    fps = timed_fingerprints(scans_map)
    xy = np.array([[fp.x, fp.y] for fp in fps])
    level = np.array([fp.level for fp in fps], dtype=np.int64)
    for name, m, a in (("FingerprintedAreas.osm", scans_map, LevelAreas(scans_map)), ("base_map.osm", base, areas)):
        report(f"real test scans ({len(xy)} points, 2 levels) on the areas of {name}",
               [trial(m, a, xy, level, mv) for mv in moves])
    path = survey_path(base, spacing=0.5)
    rows = []
    for mv in moves:
        start = int(rng.integers(0, len(path) - 600))
        stretch = path[start:start + 600]  # about 300 m of the drive
        p = np.array([s[:2] for s in stretch])
        lv = np.array([s[2] for s in stretch], dtype=np.int64)
        rows.append(trial(base, areas, p, lv, mv))
    report("simulated drives (600 poses each, 0.5 m apart)", rows)


if __name__ == "__main__":
    main()
