"""Calibrate the robot localizer's noise settings on scans of known position.

Two settings are learnt, and stored on the root node with the model:

* ``sigma_slope``: how fast a reading's spread grows with how far it lies
  below the scan's strongest reading.  The log-distance model is worst for
  far, weak links (more clutter than a wall count captures), so trusting them
  less helps; by how much is a property of the building and the AP map, so
  it is chosen by the localization error on the calibration scans.
* ``fix_sigma_scale``: the factor that makes ``sigma_m`` honest, so that 63 %
  of the calibration fixes fall within it (a 2-D Gaussian's share within
  sqrt(trace) of its covariance).

Calibration scans must not be the scans the result is judged on:
``evaluate --cv`` calibrates on the other folds.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from osmag_wifi_spec.localization.evaluate import Evaluation, PointResult, evaluate
from osmag_wifi_spec.localization.localizer import Localizer
from osmag_wifi_spec.localization.propagation import PropagationModel
from osmag_wifi_spec.model.wifi import Fingerprint

#: Slopes tried, in fractions of sigma per 10 dB below the strongest reading.
SLOPES = (0.0, 0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0)
#: Share of errors a 2-D Gaussian has within sqrt(trace(cov)): 1 - 1/e.
COVERAGE = 1.0 - math.exp(-1.0)
#: Calibration scans used at most (a seeded sample of a larger survey).
MAX_SCANS = 400
#: Fewer calibration scans than this give no usable calibration.
MIN_SCANS = 5


@dataclass(frozen=True)
class Calibration:
    """The chosen noise settings and the error each slope gave."""

    sigma_slope: float
    fix_sigma_scale: float
    scans: int
    mean_error_m: dict[float, float]

    def apply(self, model: PropagationModel) -> PropagationModel:
        """``model`` with these settings on every band."""
        return replace(model, default=replace(model.default, sigma_slope=self.sigma_slope),
                       bands={b: replace(bm, sigma_slope=self.sigma_slope) for b, bm in model.bands.items()},
                       fix_sigma_scale=self.fix_sigma_scale)

    def to_json(self) -> dict[str, object]:
        """The calibration as ``calibrate --format json`` prints it."""
        return {"sigma_slope": self.sigma_slope, "fix_sigma_scale": round(self.fix_sigma_scale, 3),
                "scans": self.scans,
                "mean_error_m": {f"{s:g}": round(e, 3) for s, e in self.mean_error_m.items()}}


def calibrate(
    localizer: Localizer,
    scans: Sequence[Fingerprint],
    *,
    slopes: Sequence[float] = SLOPES,
    max_scans: int = MAX_SCANS,
    progress: Callable[[], None] | None = None,
) -> Calibration:
    """Choose ``sigma_slope`` by mean error over ``scans`` and ``fix_sigma_scale`` by coverage.

    Only the fingerprints' readings reach the localizer; their positions
    score the fixes.  Ties go to the smaller slope.

    Raises
    ------
    ValueError
        If fewer than :data:`MIN_SCANS` scans could be located.
    """
    if len(scans) > max_scans:
        pick = np.sort(np.random.default_rng(0).choice(len(scans), max_scans, replace=False))
        scans = [scans[int(i)] for i in pick]
    runs = _runs(localizer, scans, slopes, progress)
    return _choose(runs, np.ones(len(scans), dtype=bool))


def cross_validate(
    localizer: Localizer,
    scans: Sequence[Fingerprint],
    folds: int | None = None,
    *,
    seed: int = 0,
    slopes: Sequence[float] = SLOPES,
    progress: Callable[[], None] | None = None,
) -> tuple[Evaluation, list[Calibration]]:
    """Locate each fold of ``scans`` calibrated on the other folds (``None``: leave one out).

    The localizer learns nothing from a scan but these two settings, so
    every scan is located once per slope and each fold's choice is made
    on the others' errors.

    Raises
    ------
    ValueError
        If there are fewer than 2 folds or more folds than scans, or a fold's
        calibration scans cannot be located.
    """
    n = len(scans)
    if folds is None:
        fold = np.arange(n)
    elif not 2 <= folds <= n:
        raise ValueError(f"{folds} folds for {n} scans: give 2 to {n}")
    else:
        fold = np.random.default_rng(seed).permutation(n) % folds
    runs = _runs(localizer, scans, slopes, progress)
    points: list[PointResult | None] = [None] * n
    chosen = []
    for k in np.unique(fold):
        cal = _choose(runs, fold != k)
        chosen.append(cal)
        for i in np.flatnonzero(fold == k):
            p = runs[cal.sigma_slope].points[i]
            points[i] = replace(p, sigma_m=None if p.sigma_m is None else p.sigma_m * cal.fix_sigma_scale)
    out = Evaluation([p for p in points if p is not None])
    for r in runs.values():
        out.latencies_s += r.latencies_s
    return out, chosen


def _runs(localizer: Localizer, scans: Sequence[Fingerprint], slopes: Sequence[float],
          progress: Callable[[], None] | None) -> dict[float, Evaluation]:
    return {s: evaluate(localizer.tuned(s, 1.0), scans, progress=progress) for s in slopes}


def _choose(runs: dict[float, Evaluation], mask: np.ndarray) -> Calibration:
    """The calibration the scans where ``mask`` holds give."""
    slopes = list(runs)
    # (error, sigma) of each located calibration scan, per slope.
    scored = {s: np.array([(p.error_m, p.sigma_m) for p, m in zip(r.points, mask, strict=True)
                           if m and p.error_m is not None and p.sigma_m], dtype=float).reshape(-1, 2)
              for s, r in runs.items()}
    located = len(scored[slopes[0]])
    if located < MIN_SCANS:
        raise ValueError(f"only {located} of {int(mask.sum())} calibration scans could be located;"
                         f" {MIN_SCANS} are needed")
    mean = {s: float(e[:, 0].mean()) for s, e in scored.items()}
    best = min(slopes, key=lambda s: (round(mean[s], 6), s))
    ratios = scored[best][:, 0] / scored[best][:, 1]
    return Calibration(best, max(float(np.quantile(ratios, COVERAGE)), 1e-3), int(mask.sum()), mean)
