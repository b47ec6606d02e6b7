"""Self-calibration (``fit-model`` without ``--aps``) on the real ShanghaiTech floor plan: issue 15's targets.

    python bench/bench_selfcal.py [--seeds 3] [--tests 100] [--big 20000] [--only worlds|anchors|speed|real|bias ...]

Each world is simulated on the real building with the 48 published APs as the
truth, a corridors-only survey of 600 positions, sigma 6 dB, on seeds 1..N:

* **AP error** of the self-calibrated fit (no AP given) against the truth:
  mean, p95 (2-D metres), level right; and of ``localize-aps`` run afterwards
  with the stored model (what a user's next command gives), with its transmit
  offsets (the default) and without (``--no-tx-offsets``).
* **Model error**: the fitted 5 GHz RSSI0 and n against the simulated ones.
* **Robot**: the localizer on separate test scans (the robot's paths through
  every area, same world, another seed) with the self-calibrated model and the
  AP map ``localize-aps`` wrote (with offsets, and without), against the same
  pipeline given every AP as known (model fitted with all 48, the true
  positions as the AP map): mean error and their ratio.
* **8 anchors**, on the default (near the paper's) world and a full survey of
  1,500 positions: AP mean of the joint fit with 8 hand-placed APs held fixed,
  against today's way (fit on the 8, then ``localize-aps``).
* **Where RSSI0's error comes from** (``--only bias``): the issue's world with and
  without transmit offsets and per-wall spread, self-calibrated against fitted with
  every AP known (the censored fit), corridors-only, seeds 1..N.
* **Speed and memory** of the ``osmag-tool fit-model`` command (no --aps) on
  1,500 and ``--big`` fingerprints (the peak resident memory of the process).
* **Real data**: fit-model on FingerprintedAreas.osm's 66 scans without
  --aps, localize-aps, the distance of the placed APs to AP_MAP.osm's
  positions (the paper's estimates, not a truth), and ``evaluate --cv 6``.

Every figure printed comes from this run; the machine's load makes the times noisy.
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
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from osmag_wifi_spec.io import read_map_document
from osmag_wifi_spec.localization.aps import localize_aps
from osmag_wifi_spec.localization.evaluate import compare_aps, evaluate
from osmag_wifi_spec.localization.fitting import fit_model
from osmag_wifi_spec.localization.localizer import Localizer
from osmag_wifi_spec.localization.offsets import place_aps
from osmag_wifi_spec.localization.propagation import BandModel, PropagationModel
from osmag_wifi_spec.localization.selfcal import self_calibrate
from osmag_wifi_spec.localization.simulate import Physics, apply_survey, hand_placed, simulate_survey
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.walls import build_walls
from osmag_wifi_spec.model.wifi_edit import merge_access_points, set_bssids

DATA = Path(__file__).resolve().parent.parent.parent / "shared" / "data" / "shanghaitech"


@dataclass(frozen=True)
class World:
    label: str
    physics: Physics


WORLDS = [
    World("issue's: -38 dBm, n 3.0, floor 22, tx 3 dB", Physics.of(rssi0=-38, n=3.0, floor_loss=22,
                                                                    tx_offset_sd=3.0)),
    World("weak: -45 dBm, n 2.2, wall 9, floor 18, tx 4 dB", Physics.of(rssi0=-45, n=2.2, wall_loss=9,
                                                                         floor_loss=18, tx_offset_sd=4.0)),
    World("default: -36 dBm, n 2.4, wall 6, floor 16", Physics()),
]


def load(name: str) -> OsmAgMap:
    return OsmAgMap.from_document(read_map_document(DATA / name))


def simulated(physics: Physics, seed: int, points: int, *, corridors_only: bool) -> tuple[OsmAgMap, OsmAgMap]:
    """(survey, truth map with the simulated BSSIDs on its AP nodes)."""
    truth = load("AP_MAP.osm")
    m = load("base_map.osm")
    sim = simulate_survey(m, truth.access_points, points=points, sigma=6.0, seed=seed, physics=physics,
                          corridors_only=corridors_only)
    apply_survey(m, sim)
    for radio in sim.radios:
        set_bssids(truth.access_points[radio.ap].element, radio.band, radio.bssids)
    return OsmAgMap.from_document(m.document), OsmAgMap.from_document(truth.document)


def robot_error(survey: OsmAgMap, truth: OsmAgMap, physics: Physics, seed: int, tests: int,
                self_model, maps) -> tuple[list[float], float]:  # type: ignore[no-untyped-def]
    """Mean robot error (m) with each AP map of ``maps`` (lists of estimates), and with every AP known."""
    base = load("base_map.osm")
    apply_survey(base, simulate_survey(base, truth.access_points, points=tests, sigma=6.0, seed=1000 + seed,
                                       physics=physics))
    scans = OsmAgMap.from_document(base.document).fingerprints
    known_model = fit_model(survey, truth.access_points).model()
    on_truth = evaluate(Localizer(truth, model=known_model), scans).metrics()["mean_m"]
    out = []
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "survey.osm"
        survey.document.write(path)
        for estimates in maps:  # each into a fresh copy of the survey
            target = OsmAgMap.from_document(read_map_document(path))
            merge_access_points(target, [e.to_record() for e in estimates])
            placed = OsmAgMap.from_document(target.document)
            out.append(float(evaluate(Localizer(placed, model=self_model), scans).metrics()["mean_m"]))
    return out, float(on_truth)


def worlds(seeds: int, tests: int) -> None:
    print("Self-calibration, corridors-only survey of 600 positions, sigma 6 dB, no AP given "
          "(2-D metres; 5 GHz model errors):")
    head = (f"  {'world':<48} {'seed':>4} {'AP mean':>8} {'p95':>6} {'level':>6} {'then localize-aps':>17} "
            f"{'no tx':>6} {'dRSSI0':>7} {'dn':>6} {'robot self':>10} {'no tx':>6} {'all known':>9} {'ratio':>6} "
            f"{'time':>6}")
    print(head)
    for w in WORLDS:
        rows = []
        for seed in range(1, seeds + 1):
            s, truth = simulated(w.physics, seed, 600, corridors_only=True)
            frame = s.require_frame()
            walls = build_walls(s)
            t0 = time.perf_counter()
            r = self_calibrate(s, walls=walls)
            secs = time.perf_counter() - t0
            ap = compare_aps(r.estimates, truth.access_points, frame)[0].metrics()
            # What the user's next command gives with the stored model: with and without transmit offsets.
            placed = place_aps(s, r.model, walls=walls).estimates
            plain = localize_aps(s, r.model, walls=walls).estimates
            after, before = (compare_aps(e, truth.access_points, frame)[0].metrics() for e in (placed, plain))
            five = r.bands["5G"]
            d_r0, d_n = five.rssi0 - w.physics.bands["5G"].rssi0, five.n - w.physics.bands["5G"].n
            (on_self, no_tx), on_truth = robot_error(s, truth, w.physics, seed, tests, r.model, [placed, plain])
            rows.append((ap, after, d_r0, d_n, on_self, on_truth, secs, before, no_tx))
            print(f"  {w.label:<48} {seed:>4} {ap['mean_m']:>8.2f} {ap['p95_m']:>6.2f} {ap['floor_accuracy']:>6.1%} "
                  f"{after['mean_m']:>8.2f} / {after['floor_accuracy']:>6.1%} {before['mean_m']:>6.2f} "
                  f"{d_r0:>+7.2f} {d_n:>+6.3f} {on_self:>10.2f} {no_tx:>6.2f} {on_truth:>9.2f} "
                  f"{on_self / on_truth:>6.2f} {secs:>5.1f}s", flush=True)
        ap_means = [x[0]["mean_m"] for x in rows]
        print(f"  {'':<48} mean {statistics.mean(ap_means):>8.2f} "
              f"{statistics.mean(x[0]['p95_m'] for x in rows):>6.2f} "
              f"{statistics.mean(x[0]['floor_accuracy'] for x in rows):>6.1%} "
              f"{statistics.mean(x[1]['mean_m'] for x in rows):>8.2f} / "
              f"{statistics.mean(x[1]['floor_accuracy'] for x in rows):>6.1%} "
              f"{statistics.mean(x[7]['mean_m'] for x in rows):>6.2f} "
              f"{statistics.mean(abs(x[2]) for x in rows):>7.2f} {statistics.mean(abs(x[3]) for x in rows):>6.3f} "
              f"{statistics.mean(x[4] for x in rows):>10.2f} {statistics.mean(x[8] for x in rows):>6.2f} "
              f"{statistics.mean(x[5] for x in rows):>9.2f} "
              f"{statistics.mean(x[4] / x[5] for x in rows):>6.2f} (|dRSSI0|, |dn| and ratio: means)", flush=True)


def anchors(seeds: int) -> None:
    print("8 known APs as anchors, default world, full survey of 1,500 positions, sigma 6 dB (AP mean, m):")
    for seed in range(1, seeds + 1):
        s, truth = simulated(Physics(), seed, 1500, corridors_only=False)
        frame = s.require_frame()
        walls = build_walls(s)
        eight = hand_placed(truth.access_points)
        eight_bssids = {b for a in eight for b in a.all_bssids()}
        r = self_calibrate(s, eight, walls=walls)
        joint = compare_aps(r.estimates, truth.access_points, frame)[0].metrics()
        model = fit_model(s, eight, walls).model()
        today = compare_aps(place_aps(s, model, known_bssids=sorted(eight_bssids), walls=walls).estimates,
                            truth.access_points, frame)[0].metrics()
        no_tx = compare_aps(localize_aps(s, model, known_bssids=sorted(eight_bssids), walls=walls).estimates,
                            truth.access_points, frame)[0].metrics()
        # The simulated world's own model: how far placing alone gets (the fit is not the limit if this is no better).
        exact = compare_aps(place_aps(s, _truth_model(Physics()), known_bssids=sorted(eight_bssids),
                                      walls=walls).estimates, truth.access_points, frame)[0].metrics()
        print(f"  seed {seed}: joint fit {joint['mean_m']:.2f} (p95 {joint['p95_m']:.2f}, level "
              f"{joint['floor_accuracy']:.1%}); fit on the 8 then localize-aps {today['mean_m']:.2f} "
              f"(p95 {today['p95_m']:.2f}, level {today['floor_accuracy']:.1%}; without transmit offsets "
              f"{no_tx['mean_m']:.2f}); localize-aps with the simulated model {exact['mean_m']:.2f}; "
              f"{len(r.contradictions)} anchors flagged", flush=True)


def _truth_model(physics: Physics) -> PropagationModel:
    """The model a world was simulated with (sigma: the survey's 6 dB)."""
    bands = {b: BandModel(t.rssi0, t.n, t.wall_loss, t.floor_loss, 6.0) for b, t in physics.bands.items()}
    return PropagationModel(bands["5G"], bands, source="map")


def bias(seeds: int) -> None:
    print("5 GHz model error (fitted - simulated), corridors-only survey of 600 positions, sigma 6 dB:")
    print(f"  {'world':<44} {'seed':>4} {'self-calibrated: dRSSI0':>23} {'dn':>7} {'dW':>6} "
          f"{'every AP known: dRSSI0':>22} {'dn':>7} {'dW':>6}")
    variants = [("issue's, no offsets, no wall spread", Physics.of(rssi0=-38, n=3.0, floor_loss=22, wall_spread=0.0)),
                ("issue's, no offsets", Physics.of(rssi0=-38, n=3.0, floor_loss=22)),
                ("issue's (offsets 3 dB)", WORLDS[0].physics),
                ("default (no offsets)", WORLDS[2].physics)]
    for label, physics in variants:
        for seed in range(1, seeds + 1):
            s, truth = simulated(physics, seed, 600, corridors_only=True)
            t = physics.bands["5G"]
            own = self_calibrate(s).bands["5G"]
            known = fit_model(s, truth.access_points).model().bands["5G"]
            print(f"  {label:<44} {seed:>4} {own.rssi0 - t.rssi0:>+23.2f} {own.n - t.n:>+7.3f} "
                  f"{own.wall_loss - t.wall_loss:>+6.2f} {known.rssi0 - t.rssi0:>+22.2f} {known.n - t.n:>+7.3f} "
                  f"{known.wall_loss - t.wall_loss:>+6.2f}", flush=True)


def _run(argv: list[str]) -> tuple[float, float]:
    """Wall time (s) and peak resident memory (MB) of a command."""
    t = time.perf_counter()
    proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    secs = time.perf_counter() - t
    if status != 0:
        raise SystemExit(f"{' '.join(argv)} failed: {proc.stderr.read().decode() if proc.stderr else ''}")
    return secs, usage.ru_maxrss / 1024


def speed(big: int) -> None:
    print("osmag-tool fit-model without --aps (issue's world, full survey; Python start-up included):")
    with tempfile.TemporaryDirectory() as tmp:
        for points in (1500, big):
            s, _ = simulated(WORLDS[0].physics, 1, points, corridors_only=False)
            path = Path(tmp) / f"survey{points}.osm"
            s.document.write(path)
            argv = [sys.executable, "-m", "osmag_wifi_spec", "-q", "fit-model", str(path), "-o",
                    str(Path(tmp) / "out.osm"), "--overwrite"]
            secs, mb = _run(argv)
            print(f"  {len(s.fingerprints):,} fingerprints ({path.stat().st_size / 1e6:.0f} MB): {secs:.1f} s, "
                  f"peak memory {mb:,.0f} MB", flush=True)


def real() -> None:
    print("Real data: FingerprintedAreas.osm (66 scans), fit-model without --aps, then localize-aps:")
    with tempfile.TemporaryDirectory() as tmp:
        fitted, apmap = Path(tmp) / "fitted.osm", Path(tmp) / "apmap.osm"
        base = [sys.executable, "-m", "osmag_wifi_spec", "-q"]
        out = subprocess.run([*base, "fit-model", str(DATA / "FingerprintedAreas.osm"), "-o", str(fitted),
                              "-f", "json"], capture_output=True, text=True)
        if out.returncode != 0:
            print(f"  fit-model exits {out.returncode}: {out.stderr.strip()}")
            return
        doc = json.loads(out.stdout)
        for band, b in sorted(doc["joint"].items()):
            print(f"  {band}: RSSI0 {b['RSSI0']} n {b['n']} wall {b['wall_loss']} floor {b['floor_loss']} "
                  f"sigma {b['sigma']}")
        sc = doc["self_calibration"]
        print(f"  {sc['aps_placed']} APs placed in the fit (median 1-sigma {sc['median_sigma_m']} m), "
              f"{sc['rounds']} rounds, converged {sc['converged']}")
        got = subprocess.run([*base, "localize-aps", str(fitted), "-o", str(apmap), "--truth",
                              str(DATA / "AP_MAP.osm"), "-f", "json"], capture_output=True, text=True)
        rep = json.loads(got.stdout)
        cmp = rep.get("truth") or rep.get("comparison") or {}
        print("  localize-aps against AP_MAP.osm:", json.dumps(_summary(cmp))[:600])
        ev = subprocess.run([*base, "evaluate", "--map", str(apmap), "--test", str(DATA / "FingerprintedAreas.osm"),
                             "--cv", "6", "-f", "json"], capture_output=True, text=True)
        if ev.returncode != 0:
            print(f"  evaluate exits {ev.returncode}: {ev.stderr.strip()}")
            return
        e = json.loads(ev.stdout)
        print("  evaluate --cv 6 with that map:", json.dumps(_summary(e))[:600])
        ref = subprocess.run([*base, "evaluate", "--map", str(DATA / "AP_MAP.osm"), "--test",
                              str(DATA / "FingerprintedAreas.osm"), "--cv", "6", "-f", "json"],
                             capture_output=True, text=True)
        if ref.returncode == 0:
            print("  evaluate --cv 6 with AP_MAP.osm (the paper's APs, for reference):",
                  json.dumps(_summary(json.loads(ref.stdout)))[:600])


def _summary(doc: dict) -> dict:  # type: ignore[type-arg]
    keep = ("mean_m", "median_m", "p95_m", "max_m", "floor_accuracy", "within_sigma", "n", "failed")
    found: dict = {}  # type: ignore[type-arg]

    def walk(d: object, path: str) -> None:
        if isinstance(d, dict):
            if any(k in d for k in keep):
                found[path or "."] = {k: d[k] for k in keep if k in d}
            for k, v in d.items():
                if isinstance(v, dict):
                    walk(v, f"{path}/{k}")

    walk(doc, "")
    return found


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--tests", type=int, default=100)
    ap.add_argument("--big", type=int, default=20000)
    ap.add_argument("--only", choices=["worlds", "anchors", "speed", "real", "bias"], action="append")
    args = ap.parse_args()
    if not (DATA / "AP_MAP.osm").is_file():
        raise SystemExit(f"needs the real data in {DATA}")
    parts = args.only or ["worlds", "anchors", "speed", "real"]
    if "real" in parts:
        real()
    if "worlds" in parts:
        worlds(args.seeds, args.tests)
    if "anchors" in parts:
        anchors(args.seeds)
    if "speed" in parts:
        speed(args.big)
    if "bias" in parts:
        bias(args.seeds)


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
