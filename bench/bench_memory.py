"""Peak memory and run time of validate, info, compact and evaluate as a survey grows.

    python bench/bench_memory.py [--sizes 25 50 100] [--commands validate info compact evaluate normalize]
                                 [--repeat 1] [--refs 1000000] [--tree PATH] [--against PATH]

Builds surveys of about 25, 50 and 100 MB as bench_validate.py does (the real
base map plus fingerprints of 50 readings), with the readings drawn from the
BSSIDs of the real AP map so that ``evaluate --map AP_MAP.osm --test SURVEY``
localizes every scan. Each command (normalize too, when asked) runs in a fresh
interpreter: ``python -m osmag_wifi_spec`` in --tree, by default this checkout;
--against runs a second one (a worktree of an older commit) in turn with it,
so that a busy minute on a shared machine hits both. Its peak resident memory
comes from the kernel (``os.wait4``'s ru_maxrss, through a small launcher).
Prints MB, the ratio to the file's size, seconds (best of --repeat), seconds
per MB and CPU seconds (user and system: evaluate's threads make its wall time
swing with whatever else the machine runs); the same commands on the sample building, which is what the interpreter
and its imports take whatever the file; and a map whose one way has --refs node
references (validate). Figures only: nothing here passes or fails.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))  # build the surveys with this checkout, not an installed copy

from bench_validate import REAL_BASE, synthesize  # noqa: E402

from osmag_wifi_spec.io import read_osm  # noqa: E402
from osmag_wifi_spec.model.osmag import OsmAgMap  # noqa: E402

AP_MAP = REAL_BASE.parent / "AP_MAP.osm"
SAMPLE = ROOT / "samples" / "building.osm"
READINGS = 50


# A process's peak RSS counts what its parent held when it was spawned (Linux carries the
# high-water mark across exec), so commands start from a small launcher, not from this
# script, which holds the surveys it builds.
_LAUNCHER = """
import os, sys, time
t = time.perf_counter()
pid = os.posix_spawn(sys.executable, [sys.executable, *sys.argv[2:]], os.environ,
                     file_actions=[(os.POSIX_SPAWN_OPEN, 2, os.devnull, os.O_WRONLY, 0)])
_, status, usage = os.wait4(pid, 0)
with open(sys.argv[1], "w") as f:
    f.write(f"{os.waitstatus_to_exitcode(status)} {time.perf_counter() - t} {usage.ru_maxrss} "
            f"{usage.ru_utime + usage.ru_stime}")
"""


Run = tuple[float, float, float, bytes]


def run(tree: Path, args: list[str]) -> Run:
    """Seconds, peak RSS (MB), CPU seconds and stdout of ``python -m osmag_wifi_spec ARGS`` run in ``tree``."""
    with tempfile.NamedTemporaryFile("r", suffix=".txt") as figures:
        out = subprocess.run(
            [sys.executable, "-S", "-c", _LAUNCHER, figures.name, "-m", "osmag_wifi_spec", *args],
            cwd=tree, env={**os.environ, "PYTHONPATH": str(tree)}, stdout=subprocess.PIPE, check=True,
        ).stdout
        code, seconds, kb, cpu = figures.read().split()
    if int(code) not in (0, 1):  # 1: validate found errors
        raise SystemExit(f"osmag-tool {' '.join(args)} exited with {code}")
    return float(seconds), int(kb) / 1024, float(cpu), out  # ru_maxrss is in kB on Linux


def command_args(command: str, survey: Path, tmp: Path) -> list[str]:
    return {
        "validate": ["validate", str(survey)],
        "info": ["info", str(survey)],
        "compact": ["compact", str(survey), "-o", str(tmp / "compact.osm"), "--overwrite"],
        "evaluate": ["evaluate", "--map", str(AP_MAP), "--test", str(survey)],
        "normalize": ["normalize", str(survey), "-o", str(tmp / "normalized.osm"), "--overwrite"],
    }[command]


def build_survey(path: Path, mb: float, bssids: list[str] | None) -> Path:
    """A survey of about ``mb`` MB: the bytes a fingerprint takes, measured on a small one first."""
    small = synthesize(path, 100, READINGS, bssids=bssids).stat().st_size
    base = synthesize(path, 0, READINGS, bssids=bssids).stat().st_size
    n = max(1, round((mb * 1e6 - base) / ((small - base) / 100)))
    return synthesize(path, n, READINGS, bssids=bssids)


def long_way_map(path: Path, n_refs: int) -> Path:
    """The base map plus one area whose ``n_refs`` references cycle over the map's nodes (it crosses itself)."""
    base = (REAL_BASE if REAL_BASE.is_file() else SAMPLE).read_bytes()
    ids = re.findall(rb"<node id='(-?[0-9]+)'", base)
    refs = [ids[i % len(ids)] for i in range(n_refs - 1)] + [ids[0]]
    way = (b"  <way id='-1' action='modify' visible='true'>\n"
           + b"".join(b"    <nd ref='" + r + b"' />\n" for r in refs)
           + b"    <tag k='level' v='1' />\n    <tag k='name' v='long' />\n"
             b"    <tag k='osmAG:areaType' v='room' />\n    <tag k='osmAG:type' v='area' />\n  </way>\n")
    end = base.rindex(b"</osm>")
    path.write_bytes(base[:end] + way + base[end:])
    return path


def measure(trees: list[Path], args: list[str], repeat: int) -> list[Run]:
    """Best seconds, largest peak MB, least CPU seconds and the first stdout per tree.

    Trees take turns, so that a busy minute hits all of them.
    """
    runs: list[list[Run]] = [[] for _ in trees]
    for _ in range(repeat):
        for i, tree in enumerate(trees):
            runs[i].append(run(tree, args))
    return [(min(r[0] for r in rs), max(r[1] for r in rs), min(r[2] for r in rs), rs[0][3]) for rs in runs]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", type=float, nargs="+", default=[25, 50, 100], help="survey sizes, MB")
    ap.add_argument("--commands", nargs="+", default=["validate", "info", "compact", "evaluate"],
                    choices=["validate", "info", "compact", "evaluate", "normalize"])
    ap.add_argument("--repeat", type=int, default=1, help="runs per command (time: best; memory: largest)")
    ap.add_argument("--refs", type=int, default=1_000_000, help="node references of the long way (0: skip)")
    ap.add_argument("--tree", type=Path, default=ROOT, help="checkout whose osmag_wifi_spec runs")
    ap.add_argument("--against", type=Path, help="a second checkout (an older commit), run in turn with --tree")
    args = ap.parse_args()
    trees = [args.tree.resolve(), *([args.against.resolve()] if args.against else [])]
    names = ["tree", "against"] if args.against else ["tree"]
    commands = [c for c in args.commands if c != "evaluate" or AP_MAP.is_file()]
    bssids = None
    if AP_MAP.is_file():
        aps = OsmAgMap.from_document(read_osm(AP_MAP), warn=False).access_points
        bssids = sorted({b for a in aps for b in a.all_bssids()})
    for name, tree in zip(names, trees, strict=True):
        print(f"{name}: osmag_wifi_spec from {tree}")
    print(f"surveys on the {'real base map' if REAL_BASE.is_file() else 'sample building'}, {READINGS} readings "
          "per fingerprint" + ("" if AP_MAP.is_file() else "; no AP map, so no evaluate"))
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        print(f"\n{'command':<10} {'':<8} {'file MB':>8} {'peak MB':>8} {'x file':>7} {'seconds':>8} {'s/MB':>6} "
              f"{'CPU s':>7}")
        for c in commands:
            if c in ("validate", "info", "compact"):
                for name, (_, peak, _, _) in zip(names, measure(trees, command_args(c, SAMPLE, tmp), 1),
                                                 strict=True):
                    print(f"{c:<10} {name:<8} {'sample':>8} {peak:>8.0f}   (the interpreter and its imports)")
        per_mb: dict[tuple[str, str], list[float]] = {}
        for size in args.sizes:
            survey = build_survey(tmp / f"survey-{size:g}.osm", size, bssids)
            mb = survey.stat().st_size / 1e6
            for c in commands:
                runs = measure(trees, command_args(c, survey, tmp), args.repeat)
                for name, (seconds, peak, cpu, _) in zip(names, runs, strict=True):
                    per_mb.setdefault((c, name), []).append(seconds / mb)
                    print(f"{c:<10} {name:<8} {mb:>8.1f} {peak:>8.0f} {peak / mb:>7.2f} {seconds:>8.2f} "
                          f"{seconds / mb:>6.3f} {cpu:>7.2f}")
            survey.unlink()
        if len(args.sizes) > 1:
            print("\nseconds per MB, largest survey over smallest (1.00: linear): "
                  + ", ".join(f"{c} ({name}) {v[-1] / v[0]:.2f}" for (c, name), v in per_mb.items()))
        if args.refs:
            path = long_way_map(tmp / "long-way.osm", args.refs)
            mb = path.stat().st_size / 1e6
            print(f"\none way of {args.refs:,} node references in a {mb:.1f} MB map, validate:")
            for name, (seconds, peak, cpu, out) in zip(
                names, measure(trees, ["validate", "--format", "json", str(path)], args.repeat), strict=True
            ):
                print(f"  {name:<8} {seconds:.2f} s ({cpu:.2f} s CPU), {peak:.0f} MB peak ({peak / mb:.1f}x the file); "
                      f"WAY_TOO_MANY_NODES {'reported' if b'WAY_TOO_MANY_NODES' in out else 'not reported'}")


if __name__ == "__main__":
    main()
