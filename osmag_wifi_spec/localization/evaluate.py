"""Evaluate localization against the truth: robots on test fingerprints, APs on true AP nodes.

The robot localizer is given each fingerprint's readings and nothing else:
not its position, not its floor tag.  AP positions are compared only after
they were placed.  Errors are 2-D, in metres.
"""

from __future__ import annotations

import math
import time
from collections import Counter
from collections.abc import Callable, Collection, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from osmag_wifi_spec.defaults import EvalMethod, KnnStyle
from osmag_wifi_spec.localization.aps import APEstimate
from osmag_wifi_spec.localization.grouping import APIndex
from osmag_wifi_spec.localization.localizer import Fix, NoFixError, Reading, Scan
from osmag_wifi_spec.model.frame import LocalFrame
from osmag_wifi_spec.model.wifi import AccessPoint, Fingerprint

if TYPE_CHECKING:
    import numpy.typing as npt

    from osmag_wifi_spec.localization.calibrate import Calibration
    from osmag_wifi_spec.localization.localizer import Localizer
    from osmag_wifi_spec.localization.radiomap import PrintMatcher


class Locator(Protocol):
    """Anything that turns a scan into a fix (the AP-map localizer, baselines)."""

    def locate(self, scan: Scan) -> Fix:
        """Locate one scan."""


def scan_of(fp: Fingerprint) -> Scan:
    """The readings of a fingerprint as a scan, and nothing else of it."""
    freqs = [None if math.isnan(f) else float(f) for f in fp.freq.tolist()]
    return Scan.of(Reading(b, float(r), f) for b, r, f in zip(fp.bssids, fp.rssi.tolist(), freqs, strict=True))


@dataclass(frozen=True)
class PointResult:
    """How one test fingerprint was located."""

    id: int
    error_m: float | None
    level_true: int | None
    level_est: int | None
    sigma_m: float | None
    x: float | None = None
    y: float | None = None
    x_true: float = 0.0
    y_true: float = 0.0
    failure: str | None = None

    def to_json(self) -> dict[str, Any]:
        """The point as in ``evaluate --format json``."""
        return {
            "id": self.id, "error_m": _round(self.error_m), "level_true": self.level_true,
            "level_est": self.level_est, "sigma_m": _round(self.sigma_m),
            "x": _round(self.x), "y": _round(self.y), "x_true": _round(self.x_true), "y_true": _round(self.y_true),
            **({"failure": self.failure} if self.failure else {}),
        }


@dataclass
class Evaluation:
    """Errors of a localizer over a test set, with the paper's Table I statistics."""

    points: list[PointResult] = field(default_factory=list)
    latencies_s: list[float] = field(default_factory=list)

    @property
    def errors(self) -> np.ndarray:
        """2-D errors of the located points (m)."""
        return np.array([p.error_m for p in self.points if p.error_m is not None], dtype=float)

    def metrics(self) -> dict[str, Any]:
        """n, failed, mean/std/RMSE/median/p95/max (m), floor accuracy, sigma coverage, latency."""
        e = self.errors
        located = [p for p in self.points if p.error_m is not None]
        levels = [p for p in located if p.level_true is not None]
        within = [p for p in located if p.sigma_m is not None]

        def stat(fn: Callable[[np.ndarray], float]) -> float | None:
            return round(float(fn(e)), 3) if len(e) else None

        return {
            "n": len(self.points),
            "failed": len(self.points) - len(located),
            "mean_m": stat(np.mean), "std_m": stat(np.std),
            "rmse_m": stat(lambda a: math.sqrt(float(np.mean(a * a)))),
            "median_m": stat(np.median), "p95_m": stat(lambda a: float(np.percentile(a, 95))),
            "max_m": stat(np.max),
            "floor_accuracy": round(sum(p.level_est == p.level_true for p in levels) / len(levels), 4)
            if levels else None,
            "within_sigma": round(sum(p.error_m <= p.sigma_m for p in within) / len(within), 4)  # type: ignore[operator]
            if within else None,
            "latency_ms_median": round(float(np.median(self.latencies_s)) * 1000, 3) if self.latencies_s else None,
        }


def evaluate(
    locator: Locator, fingerprints: Sequence[Fingerprint], *, progress: Callable[[], None] | None = None
) -> Evaluation:
    """Locate every fingerprint from its readings alone and compare with its node position."""
    out = Evaluation()
    for fp in fingerprints:
        scan = scan_of(fp)
        t0 = time.perf_counter()
        try:
            fix = locator.locate(scan)
        except NoFixError as exc:
            out.points.append(PointResult(fp.id, None, fp.level, None, None, x_true=fp.x, y_true=fp.y,
                                          failure=exc.message))
        else:
            out.latencies_s.append(time.perf_counter() - t0)
            out.points.append(PointResult(
                fp.id, math.hypot(fix.x - fp.x, fix.y - fp.y), fp.level, fix.level, fix.sigma_m,
                fix.x, fix.y, fp.x, fp.y,
            ))
        if progress is not None:
            progress()
    return out


def evaluate_fingerprints_cv(
    folds: int | npt.ArrayLike | None, locator: PrintMatcher, *, progress: Callable[[], None] | None = None
) -> Evaluation:
    """Modes knn and horus without test scans: locate each database fingerprint with the other folds as the database.

    ``folds`` is None for leave-one-out, a number of random folds, or the fold
    of each of the locator's fingerprints (``locator.radio.prints``).
    """
    return locator.cross_validate(folds, progress=progress)


def evaluate_calibrated_cv(
    folds: int | npt.ArrayLike | None, localizer: Localizer, tests: Sequence[Fingerprint], *,
    progress: Callable[[], None] | None = None,
) -> tuple[Evaluation, list[Calibration]]:
    """Mode ap with cv: locate each fold of ``tests`` calibrated on the other folds, and the calibrations.

    ``folds`` is as for :func:`evaluate_fingerprints_cv`, over ``tests``.

    Raises :class:`~osmag_wifi_spec.errors.CalibrationError` when a fold has too few scans to calibrate on.
    """
    from osmag_wifi_spec.localization.calibrate import cross_validate

    return cross_validate(localizer, tests, folds, progress=progress)


@dataclass(frozen=True)
class EvaluationReport:
    """An evaluation with what it evaluated, as ``evaluate`` prints it."""

    method: EvalMethod
    #: The cross-validation asked for (``loo``, a number of folds, ``walks``, ``blocks:K``), or None.
    cv: str | None
    source: str
    test_name: str
    model: str
    k: int
    evaluation: Evaluation
    calibrations: tuple[Calibration, ...] = ()
    #: What the timing depends on (``48 APs, candidates every 1 m``), printed beside it.
    setup: str = ""
    #: Walks tracked (``mode`` track, smoothed or not); None when each scan was located alone.
    walks: int | None = None
    smoothed: bool = False
    #: The distance of method knn.
    knn_style: KnnStyle | None = None
    #: The folds the cross-validation made (walks found, blocks kept), or None without one.
    folds: int | None = None

    def to_json(self) -> dict[str, Any]:
        """The report as in ``evaluate --format json`` (the same keys for every method)."""
        fingerprinting = self.method in (EvalMethod.knn, EvalMethod.horus)
        extra: dict[str, object] = {"k": self.k, "cv": self.cv} if fingerprinting else {}
        if self.knn_style is not None:
            extra["knn_style"] = self.knn_style.value
        if self.calibrations:
            extra = {"cv": self.cv, "calibrations": [c.to_json() for c in self.calibrations]}
        if "cv" in extra:
            extra["folds"] = self.folds
        if self.walks is not None:
            extra |= {"mode": "track", "walks": self.walks, "smoothed": self.smoothed}
        return {"method": self.method.value, "map": self.source, "test": self.test_name, "model": self.model,
                **extra, **self.evaluation.metrics(), "points": [p.to_json() for p in self.evaluation.points]}

    def text_lines(self) -> list[str]:
        """The report for people: a header, the Table I statistics, the calibrations."""
        m = self.evaluation.metrics()
        detail = self.method.value
        if self.knn_style is not None:
            detail += f" {self.knn_style.value}"
        if self.method in (EvalMethod.knn, EvalMethod.horus):
            detail += f", k={self.k}"
        if self.folds is not None and self.cv is not None and not self.cv.strip().isdigit():
            detail += f", {self.folds} folds"
        if self.walks is not None:
            detail += f", tracked over {self.walks} walks" + (", smoothed" if self.smoothed else "")
        lines = [f"{self.test_name} on {self.source} ({detail}): {m['n']} scans, {m['failed']} failed",
                 "  mean    std     RMSE    median  p95     max     (m)   floor    within sigma"]
        cols = [m[k] for k in ("mean_m", "std_m", "rmse_m", "median_m", "p95_m", "max_m")]
        lines.append("  " + "".join(f"{c:<8.2f}" if c is not None else "-       " for c in cols)
                     + "      " + _percent(m["floor_accuracy"], 1).ljust(9) + _percent(m["within_sigma"], 0))
        if m["latency_ms_median"] is not None:
            lines.append(f"  median time per fix {m['latency_ms_median']:.2f} ms"
                         + (f" ({self.setup})" if self.setup else ""))
        if self.calibrations:
            lines.append("  calibrated per fold: " + "; ".join(
                f"{name} {_span([getattr(c, name) for c in self.calibrations])}"
                for name in ("rx_offset", "sigma_slope", "fix_sigma_scale")))
        return lines


def _span(values: list[float]) -> str:
    lo, hi = round(min(values), 2), round(max(values), 2)
    return f"{lo:g}" if lo == hi else f"{lo:g}..{hi:g}"


def _percent(value: float | None, digits: int) -> str:
    return "-" if value is None else f"{value:.{digits}%}"


def compare_aps(
    estimates: Sequence[APEstimate], truth: Sequence[AccessPoint], frame: LocalFrame
) -> tuple[Evaluation, list[AccessPoint]]:
    """Errors of placed APs against true AP nodes (matched by BSSID), and the true APs not placed.

    Positions compare in ``frame`` (the survey's): the truth file may have
    another root node.  A point's ``id`` is the true AP node's id.
    """
    index = APIndex(truth)
    out = Evaluation()
    matched: set[int] = set()
    for est in estimates:
        votes = Counter(i for b in est.group.all if (i := index.lookup(b)) is not None)
        if not votes:
            continue
        i = votes.most_common(1)[0][0]
        ap = truth[i]
        matched.add(i)
        x, y = (float(v) for v in frame.to_xy(ap.lat, ap.lon))
        out.points.append(PointResult(ap.id, math.hypot(est.x - x, est.y - y), ap.level, est.level, est.sigma_m,
                                      est.x, est.y, x, y))
    return out, [ap for i, ap in enumerate(truth) if i not in matched]


def _coverage_scale(points: Sequence[PointResult]) -> float:
    """The factor that puts 63 % of these points' errors within their sigma_m (1 without any)."""
    from osmag_wifi_spec.localization.calibrate import coverage_scale

    pairs = [(p.error_m, p.sigma_m) for p in points if p.error_m is not None and p.sigma_m]
    return coverage_scale(*zip(*pairs, strict=True)) if pairs else 1.0


def _round(v: float | None) -> float | None:
    return None if v is None else round(float(v), 3)


def evaluate_walks(
    localizer: Localizer, walks: Sequence[Sequence[Fingerprint]], *, smooth: bool = False,
    max_speed: float | None = None, only: Collection[int] | None = None,
    progress: Callable[[], None] | None = None,
) -> Evaluation:
    """Track each walk from its readings and scan times alone and compare each fix with its node position.

    ``smooth`` scores the forward-backward fixes, else the causal ones.
    ``only`` keeps the points of the fingerprints with these ids (a fold);
    every scan of a walk is tracked.
    """
    from osmag_wifi_spec.localization.tracking import DEFAULT_MAX_SPEED, MotionModel, Tracker
    from osmag_wifi_spec.localization.walks import time_ns

    motion = MotionModel(localizer)
    out = Evaluation()
    for walk in walks:
        tracker = Tracker(localizer, max_speed=max_speed or DEFAULT_MAX_SPEED, motion=motion, history=smooth)
        t0 = time_ns(walk[0]) or 0
        fixes = []
        for fp in walk:
            start = time.perf_counter()
            fixes.append(tracker.update(scan_of(fp), ((time_ns(fp) or 0) - t0) / 1e9))
            out.latencies_s.append(time.perf_counter() - start)
            if progress is not None:
                progress()
        if smooth:
            fixes = tracker.smooth()
        for fp, fix in zip(walk, fixes, strict=True):
            if only is not None and fp.id not in only:
                continue
            out.points.append(PointResult(
                fp.id, math.hypot(fix.x - fp.x, fix.y - fp.y), fp.level, fix.level, fix.sigma_m,
                fix.x, fix.y, fp.x, fp.y,
            ))
    return out


def evaluate_walks_cv(
    folds: int | npt.ArrayLike | None, localizer: Localizer, tests: Sequence[Fingerprint],
    walks: Sequence[Sequence[Fingerprint]], *, smooth: bool = False, max_speed: float | None = None,
    progress: Callable[[], None] | None = None,
) -> tuple[Evaluation, list[Calibration]]:
    """Track the walks once per fold, calibrated on the other folds, scoring that fold's scans.

    The tracker reads the other folds' scans of a walk too (their readings
    and times, never their positions): a robot hears every scan it takes.
    Each fold's ``sigma_m`` is scaled so that 63 % of the other folds'
    tracked errors fall within it, as calibrate does for single scans: the
    tracker's share of error shared along a walk is a default, this is the
    receiver's and the map's own.
    """
    from osmag_wifi_spec.localization.calibrate import calibrations_per_fold

    fold, calibrations = calibrations_per_fold(localizer, tests, folds, progress=progress)
    fold_of = {fp.id: int(k) for fp, k in zip(tests, fold, strict=True)}
    out = Evaluation()
    for k, cal in zip(np.unique(fold), calibrations, strict=True):
        tuned = localizer.tuned(cal.rx_offset, cal.sigma_slope, cal.fix_sigma_scale)
        run = evaluate_walks(tuned, walks, smooth=smooth, max_speed=max_speed)
        mine = [p for p in run.points if fold_of.get(p.id) == int(k)]
        # sigma_m made honest on the other folds' tracked scans, as calibrate does for single scans.
        scale = _coverage_scale([p for p in run.points if fold_of.get(p.id, int(k)) != int(k)])
        out.points += [replace(p, sigma_m=None if p.sigma_m is None else p.sigma_m * scale) for p in mine]
        out.latencies_s += run.latencies_s
    order = {fp.id: i for i, fp in enumerate(tests)}
    out.points.sort(key=lambda p: order.get(p.id, 0))
    return out, calibrations
