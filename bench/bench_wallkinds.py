"""Wall kinds (outline walls against inner ones) on the real ShanghaiTech floor plan.

    python bench/bench_wallkinds.py [--seeds 3] [--tests 100] [--skip-sim] [--skip-selfcal] [--skip-real]
                                    [--plot docs/images/wall_kinds.png]

* **The map**: segments and metres of each kind per level of base_map.osm
  (``--plot`` draws them).
* **Simulated worlds** on the real building, the 48 published APs as the
  truth, sigma 6 dB, seeds 1..N; outline walls 3x or 2x the inner walls' loss,
  or equal (with the default spread of the loss from wall to wall, 0.35):

  - *known APs*: ``fit-model --aps`` with all 48 on a full survey of 1,500
    positions, with wall kinds (today's code) and without (one W): whether
    the outline kind is kept, the losses found, the AP error of
    ``localize-aps`` run with each model, and the robot's mean error on test
    scans of the same world (another seed) located with the true APs and
    each model;
  - *self-calibration*: ``fit-model`` without ``--aps`` on a corridors-only
    survey of 600 positions, with and without kinds: kept, losses, AP error of
    the fit, robot error with its AP map.

* **Speed** of the localizer on AP_MAP.osm with a model that gives outline
  walls a loss of their own against one without (same code, same map): the
  warm-up (link geometry of 48 APs to every candidate, no cache) and the
  per-fix median over the 66 real scans.
* **Real data**: fit-model on FingerprintedAreas.osm with and without
  ``--aps AP_MAP.osm`` (is the outline kind tried, kept, what losses), and
  ``evaluate --cv 6`` on the AP map localize-aps makes from the fit with
  ``--aps``.

Every figure printed comes from this run; the machine's load makes the times noisy.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

# The same surveys as bench_selfcal.py's (run from bench/, which is then on the path).
from bench_selfcal import DATA, load, simulated  # type: ignore[import-not-found]

from osmag_wifi_spec.localization.aps import localize_aps
from osmag_wifi_spec.localization.evaluate import compare_aps, evaluate
from osmag_wifi_spec.localization.fitting import FitMethod, fit_model
from osmag_wifi_spec.localization.localizer import Localizer
from osmag_wifi_spec.localization.propagation import PropagationModel
from osmag_wifi_spec.localization.selfcal import self_calibrate
from osmag_wifi_spec.localization.simulate import Physics, apply_survey, simulate_survey
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.walls import WALL_KINDS, build_walls
from osmag_wifi_spec.model.wifi_edit import merge_access_points

ISSUE = {"rssi0": -38.0, "n": 3.0, "floor_loss": 22.0, "tx_offset_sd": 3.0}


@dataclass(frozen=True)
class World:
    label: str
    physics: Physics


WORLDS = [
    World("outline 18 dB, inner 6 (3x), default", Physics.of(outline_wall_loss=18.0)),
    World("outline 12 dB, inner 6 (2x), issue's", Physics.of(outline_wall_loss=12.0, **ISSUE)),
    World("equal 6 dB, default", Physics()),
    World("equal 6 dB, issue's", Physics.of(**ISSUE)),
]


def test_scans(truth: OsmAgMap, physics: Physics, seed: int, tests: int) -> list:  # type: ignore[type-arg]
    base = load("base_map.osm")
    apply_survey(base, simulate_survey(base, truth.access_points, points=tests, sigma=6.0, seed=1000 + seed,
                                       physics=physics))
    return OsmAgMap.from_document(base.document).fingerprints


def losses(model: PropagationModel) -> str:
    """5 GHz and 2.4 GHz inner / outline losses."""
    out = []
    for band in ("5G", "2G4"):
        b = model.for_band(band)
        k = b.kind_losses()
        out.append(f"{k[0]:.1f}/{k[WALL_KINDS.index('outline')]:.1f}" if b.kind_loss else f"{b.wall_loss:.1f}")
    return " ".join(f"{x:>9}" for x in out)


def known_aps(seeds: int, tests: int) -> None:
    print("Known APs: fit-model --aps with all 48, full survey of 1,500 positions, sigma 6 dB "
          "(losses: 5 GHz, 2.4 GHz, inner/outline dB; errors in m):")
    print(f"  {'world':<40} {'seed':>4} {'outline':>7} {'t':>6} {'kinds 5G':>9} {'2G4':>9} {'one W 5G':>9} {'2G4':>9}"
          f" {'AP kinds':>8} {'one W':>6} {'robot kinds':>11} {'one W':>6} {'fit s':>6}")
    for w in WORLDS:
        rows = []
        for seed in range(1, seeds + 1):
            s, truth = simulated(w.physics, seed, 1500, corridors_only=False)
            walls = build_walls(s)
            t0 = time.perf_counter()
            with_kinds = fit_model(s, truth.access_points, walls)
            secs = time.perf_counter() - t0
            one_w = fit_model(s, truth.access_points, walls, wall_kinds=False)
            trial = with_kinds.wall_kinds[0]
            models = (with_kinds.model(FitMethod.censored), one_w.model(FitMethod.censored))
            frame = s.require_frame()
            ap = [compare_aps(localize_aps(s, m, walls=walls).estimates, truth.access_points, frame)[0]
                  .metrics()["mean_m"] for m in models]
            scans = test_scans(truth, w.physics, seed, tests)
            robot = [evaluate(Localizer(truth, model=m, walls=build_walls(truth)), scans).metrics()["mean_m"]
                     for m in models]
            rows.append((trial.kept, *ap, *robot))
            print(f"  {w.label:<40} {seed:>4} {_state(trial):>7} {trial.gain_t:>6.1f} "
                  f"{losses(models[0])} {losses(models[1])} {ap[0]:>8.2f} {ap[1]:>6.2f} {robot[0]:>11.2f} "
                  f"{robot[1]:>6.2f} {secs:>6.1f}", flush=True)
        _mean_row(w.label, rows)


def selfcal(seeds: int, tests: int) -> None:
    print("Self-calibration: fit-model without --aps, corridors-only survey of 600 positions, sigma 6 dB:")
    print(f"  {'world':<40} {'seed':>4} {'outline':>7} {'t':>6} {'kinds 5G':>9} {'2G4':>9} {'one W 5G':>9} {'2G4':>9}"
          f" {'AP kinds':>8} {'one W':>6} {'robot kinds':>11} {'one W':>6} {'fit s':>6}")
    for w in WORLDS:
        rows = []
        for seed in range(1, seeds + 1):
            scans = None
            ap, robot, models, trial, secs = [], [], [], None, 0.0
            for kinds in (True, False):
                s, truth = simulated(w.physics, seed, 600, corridors_only=True)
                walls = build_walls(s)
                t0 = time.perf_counter()
                r = self_calibrate(s, walls=walls, wall_kinds=kinds, standard_errors=False)
                if kinds:
                    secs, trial = time.perf_counter() - t0, r.wall_kinds[0]
                models.append(r.model)
                ap.append(compare_aps(r.estimates, truth.access_points, s.require_frame())[0].metrics()["mean_m"])
                scans = scans if scans is not None else test_scans(truth, w.physics, seed, tests)
                merge_access_points(s, [e.to_record() for e in r.estimates])
                placed = OsmAgMap.from_document(s.document)
                robot.append(evaluate(Localizer(placed, model=r.model, walls=walls), scans).metrics()["mean_m"])
            assert trial is not None
            rows.append((trial.kept, *ap, *robot))
            print(f"  {w.label:<40} {seed:>4} {_state(trial):>7} {trial.gain_t:>6.1f} "
                  f"{losses(models[0])} {losses(models[1])} {ap[0]:>8.2f} {ap[1]:>6.2f} {robot[0]:>11.2f} "
                  f"{robot[1]:>6.2f} {secs:>6.1f}", flush=True)
        _mean_row(w.label, rows)


def _state(trial) -> str:  # type: ignore[no-untyped-def]
    """kept, dropped, or not tried (with the heard links through outline walls)."""
    return "kept" if trial.kept else "dropped" if trial.tried else f"n/a {trial.links}"


def _mean_row(label: str, rows: list[tuple[bool, float, float, float, float]]) -> None:
    kept = sum(r[0] for r in rows)
    ap_k, ap_1, ro_k, ro_1 = (statistics.mean(r[i] for r in rows) for i in range(1, 5))
    print(f"  {label:<40} mean: kept {kept}/{len(rows)}; AP {ap_k:.2f} vs {ap_1:.2f} m (ratio {ap_k / ap_1:.3f}); "
          f"robot {ro_k:.2f} vs {ro_1:.2f} m (ratio {ro_k / ro_1:.3f})", flush=True)


def the_map(plot: Path | None) -> None:
    m = load("base_map.osm")
    walls = build_walls(m)
    print("base_map.osm walls by kind (segments, metres):")
    for level, kinds in walls.kind_lengths().items():
        text = ", ".join(f"{k} {n} / {metres:,.0f} m" for k, (n, metres) in kinds.items())
        share = kinds["outline"][1] / sum(v[1] for v in kinds.values())
        print(f"  level {level}: {text} (outline {share:.0%} of the metres)")
    if plot is not None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        levels = sorted(walls.levels)
        fig, axes = plt.subplots(1, len(levels), figsize=(5.5 * len(levels), 5.5))
        for ax, level in zip(axes, levels, strict=True):
            lw = walls.levels[level]
            for k, colour in ((0, "#999999"), (WALL_KINDS.index("outline"), "#c0392b")):
                seg = lw.segments[lw.kind == k]
                for x1, y1, x2, y2 in seg.tolist():
                    ax.plot([x1, x2], [y1, y2], color=colour, lw=1.4 if k else 0.7)
            ax.set_title(f"level {level}: outline (red), inner (grey)")
            ax.set_aspect("equal")
            ax.set_xlabel("m east")
        axes[0].set_ylabel("m north")
        fig.tight_layout()
        plot.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(plot, dpi=80)
        print(f"  drew {plot}")


def real() -> None:
    print("Real data: FingerprintedAreas.osm (66 scans):")
    base = [sys.executable, "-m", "osmag_wifi_spec", "-q"]
    with tempfile.TemporaryDirectory() as tmp:
        fitted = Path(tmp) / "fitted.osm"
        for label, extra in (("with --aps AP_MAP.osm", ["--aps", str(DATA / "AP_MAP.osm")]), ("without --aps", [])):
            out = subprocess.run([*base, "fit-model", str(DATA / "FingerprintedAreas.osm"), *extra, "-o",
                                  str(fitted), "--overwrite", "-f", "json"], capture_output=True, text=True)
            if out.returncode != 0:
                print(f"  fit-model {label} exits {out.returncode}: {out.stderr.strip()}")
                continue
            doc = json.loads(out.stdout)
            trials = doc.get("wall_kinds") or doc.get("self_calibration", {}).get("wall_kinds", [])
            for t in trials:
                print(f"  fit-model {label}: {t['kind']} tried {t['tried']}, kept {t['kept']}, "
                      f"{t['links']} heard links through its walls; {t['why'] or 'kept'}")
            fits = doc.get("censored") or doc.get("joint") or {}
            for band, b in sorted(fits.items()):
                print(f"    {band}: wall {b['wall_loss']} dB, by kind {b.get('wall_loss_by_kind', {})}")
        fitted = Path(tmp) / "fitted-aps.osm"
        apmap = Path(tmp) / "apmap.osm"
        subprocess.run([*base, "fit-model", str(DATA / "FingerprintedAreas.osm"), "--aps", str(DATA / "AP_MAP.osm"),
                        "-o", str(fitted)], check=True, capture_output=True)
        subprocess.run([*base, "localize-aps", str(fitted), "-o", str(apmap)], check=True, capture_output=True)
        ev = subprocess.run([*base, "evaluate", "--map", str(apmap), "--test", str(DATA / "FingerprintedAreas.osm"),
                             "--cv", "6", "-f", "json"], capture_output=True, text=True)
        if ev.returncode == 0:
            e = json.loads(ev.stdout)
            r = e.get("result", e)
            print(f"  evaluate --cv 6 on the AP map of fit-model --aps then localize-aps: "
                  f"{json.dumps({k: r[k] for k in ('mean_m', 'median_m', 'p95_m', 'floor_accuracy') if k in r})}")
        else:
            print(f"  evaluate exits {ev.returncode}: {ev.stderr.strip()}")


def speed(repeat: int) -> None:
    from dataclasses import replace

    from osmag_wifi_spec.localization.evaluate import scan_of

    m = load("AP_MAP.osm")
    walls = build_walls(m)
    scans = [scan_of(fp) for fp in load("FingerprintedAreas.osm").fingerprints]
    plain = PropagationModel.paper()
    plain = replace(plain, default=replace(plain.default, max_walls=None))
    kinds = replace(plain, default=replace(plain.default, kind_loss=(("outline", 20.0),)))
    print(f"Localizer on AP_MAP.osm, 48 APs (best of {repeat}; noisy machine):")
    for label, model in (("one W", plain), ("outline kind", kinds)):
        warm, per_fix = [], []
        for _ in range(repeat):
            t0 = time.perf_counter()
            loc = Localizer(m, model=model, walls=walls)
            loc.warm(cache=False)
            warm.append(time.perf_counter() - t0)
            times = []
            for scan in scans:
                t1 = time.perf_counter()
                loc.locate(scan)
                times.append(time.perf_counter() - t1)
            per_fix.append(statistics.median(times))
        print(f"  {label:<13} warm-up {min(warm):.2f} s, per fix median {min(per_fix) * 1e3:.2f} ms", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--tests", type=int, default=100)
    ap.add_argument("--skip-sim", action="store_true")
    ap.add_argument("--skip-selfcal", action="store_true")
    ap.add_argument("--skip-real", action="store_true")
    ap.add_argument("--plot", type=Path, default=None)
    ap.add_argument("--speed", type=int, default=3, help="repeats of the speed part (0: skip it)")
    args = ap.parse_args()
    the_map(args.plot)
    if args.speed:
        speed(args.speed)
    if not args.skip_real:
        real()
    if not args.skip_sim:
        known_aps(args.seeds, args.tests)
    if not args.skip_selfcal:
        selfcal(args.seeds, args.tests)


if __name__ == "__main__":
    main()
