"""Throughput of ``validate`` (read + model + every rule) on a survey the size of the paper's.

    python bench/bench_validate.py [--repeat 7] [--fingerprints 1500] [--readings 50]

The paper's survey (not public) is 11 MB for 1,491 fingerprints.  This script
builds one like it: the real ShanghaiTech base map (or the sample building when
../shared/data is absent) plus fingerprint nodes inside the mapped areas, each
with ~50 readings drawn from 825 BSSIDs on the real data's channels, written by
our own writer in JOSM's style.  It prints wall-clock times (best and median of
--repeat runs) and MB/s, and how the fast paths compare with the plain ones.
"""

from __future__ import annotations

import argparse
import random
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import jsonschema
import numpy as np
import shapely

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))  # measure this checkout, not an installed copy

from osmag_wifi_spec.io import osm_reader, read_map_document  # noqa: E402
from osmag_wifi_spec.model.osmag import OsmAgMap  # noqa: E402
from osmag_wifi_spec.spec import load_schema  # noqa: E402
from osmag_wifi_spec.validators import validate_path  # noqa: E402

REAL_BASE = ROOT.parent / "shared" / "data" / "shanghaitech" / "base_map.osm"
CHANNELS_MHZ = [2412, 2437, 2462, 5180, 5220, 5260, 5300, 5745, 5785]
TARGET_MB_S = 20.0


def synthesize(out: Path, n_fingerprints: int, n_readings: int, seed: int = 1,
               bssids: list[str] | None = None) -> Path:
    """Write a survey of ``n_fingerprints`` scans on the base map; readings from ``bssids`` (825 random ones)."""
    base = REAL_BASE if REAL_BASE.is_file() else ROOT / "samples" / "building.osm"
    doc = osm_reader.read_osm(base)
    m = OsmAgMap.from_document(doc)
    frame = m.require_frame()
    rng = random.Random(seed)
    if bssids is None:
        bssids = [":".join(f"{rng.randrange(256):02x}" for _ in range(6)) for _ in range(825)]
    rooms = [a for a in m.areas if a.polygon is not None and a.polygon.is_valid and a.area_type != "structure"]
    for n in range(n_fingerprints):
        room = rng.choice(rooms)
        x0, y0, x1, y1 = room.polygon.bounds  # type: ignore[union-attr]
        while True:
            x, y = rng.uniform(x0, x1), rng.uniform(y0, y1)
            if room.polygon.contains(shapely.Point(x, y)):  # type: ignore[union-attr]
                break
        lat, lon = frame.to_latlon(x, y)
        tags = []
        for i, b in enumerate(rng.sample(bssids, n_readings), 1):
            tags += [(f"osmAG:WiFi:BSSID:{i}", b), (f"osmAG:WiFi:Freq:{i}", str(rng.choice(CHANNELS_MHZ))),
                     (f"osmAG:WiFi:RSSI:{i}", f"{rng.uniform(-95, -35):.1f}")]
        tags.sort()
        tags += [("osmAG:WiFi:Fingerprint:Floor", str(room.level)), ("osmAG:WiFi:Yaw", f"{rng.uniform(-3, 3):.6f}"),
                 ("osmAG:node:type", "fingerprint"), ("time_start_ns", str(1_753_940_907_534_356_992 + n * 10**9))]
        doc.add("node", tags, lat=float(lat), lon=float(lon))
    doc.write(out, overwrite=True)
    return out


def timed(fn: Callable[[], object], repeat: int) -> tuple[float, float]:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times), statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--fingerprints", type=int, default=1500)
    ap.add_argument("--readings", type=int, default=50)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        path = synthesize(Path(tmp) / "survey.osm", args.fingerprints, args.readings)
        mb = path.stat().st_size / 1e6
        print(f"survey: {path.stat().st_size / 1e6:.1f} MB, {args.fingerprints} fingerprints x "
              f"{args.readings} readings ({'real base map' if REAL_BASE.is_file() else 'sample building'})")
        validate_path(path)  # warm caches (key table, schemas)
        best, med = timed(lambda: validate_path(path), args.repeat)
        report = validate_path(path)
        print(f"validate (read + model + rules): best {best:.3f} s, median {med:.3f} s  "
              f"-> {mb / best:.1f} MB/s best, {mb / med:.1f} MB/s median "
              f"(target {TARGET_MB_S:.0f} MB/s: {mb / best / TARGET_MB_S:.2f}x)")
        print(f"  findings: {report.errors} errors, {report.warnings} warnings")
        r_best, _ = timed(lambda: read_map_document(path), args.repeat)
        doc = read_map_document(path)
        m_best, _ = timed(lambda: OsmAgMap.from_document(doc), args.repeat)
        print(f"  read {r_best:.3f} s ({mb / r_best:.1f} MB/s), model {m_best:.3f} s, "
              f"rules ~{max(best - r_best - m_best, 0):.3f} s")

        # What the fast paths buy, against the plain way of doing the same work.
        data = path.read_bytes()
        plain, _ = timed(lambda: osm_reader.parse_osm_bytes(data, fast=False), args.repeat)
        fast, _ = timed(lambda: osm_reader.parse_osm_bytes(data), args.repeat)
        print(f"  parse from memory: {fast:.3f} s; lxml reading every <tag> instead: {plain:.3f} s "
              f"({plain / fast:.2f}x slower)")
        m = OsmAgMap.from_document(doc)
        ref = jsonschema.Draft202012Validator(load_schema("fingerprint-node"))
        sample = [{**fp.tags, **fp.reading_tags()} for fp in m.fingerprints[:100]]
        t = time.perf_counter()
        for tags in sample:
            ref.is_valid(tags)
        per_node = (time.perf_counter() - t) / len(sample)
        print(f"  jsonschema node by node would take {per_node * len(m.fingerprints):.2f} s for the schema check "
              f"alone ({per_node * 1e3:.2f} ms per fingerprint)")
        print(f"  numpy {np.__version__}, shapely {shapely.__version__}")


if __name__ == "__main__":
    main()
