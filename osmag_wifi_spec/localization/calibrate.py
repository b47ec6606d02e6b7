"""Calibrate the robot localizer's receiver and noise settings on scans of known position.

Three settings are learnt, and stored on the root node with the model:

* ``rx_offset``: dB added to every reading, the receiver's gain against the
  model's.  A robot's WiFi card rarely reads what the survey's did.
* ``sigma_slope``: how fast a reading's spread grows with how far it lies
  below the scan's strongest reading.  The log-distance model is worst for
  far, weak links (more clutter than a wall count captures), so trusting them
  less helps; by how much is a property of the building and the AP map.
* ``fix_sigma_scale``: the factor that makes ``sigma_m`` honest, so that 63 %
  of the calibration fixes fall within it (a 2-D Gaussian's share within
  sqrt(trace) of its covariance).
* ``level_temperature``: divides each level's log-likelihood mass, chosen by
  the log-loss of the scans' true levels, where at least
  :data:`MIN_WRONG_LEVELS` scans come out on a wrong level; else the model's
  (``fit-model`` learns one from the survey, held out) is kept.

The first two are chosen by the mean localization error over the scans, by
coordinate search on grids (offset, then slope, until neither moves); each
setting tried locates every scan once.  Calibration scans must not be the
scans the result is judged on: ``evaluate --cv`` calibrates on the other folds.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt

from osmag_wifi_spec.defaults import MAX_SCANS
from osmag_wifi_spec.errors import CalibrationError
from osmag_wifi_spec.localization.evaluate import Evaluation, PointResult, evaluate
from osmag_wifi_spec.localization.localizer import Localizer
from osmag_wifi_spec.localization.propagation import PropagationModel
from osmag_wifi_spec.localization.splits import fold_labels
from osmag_wifi_spec.model.wifi import Fingerprint
from osmag_wifi_spec.spec.model_ranges import model_ranges

#: Receiver offsets tried (dB).
OFFSETS = tuple(float(v) for v in range(-12, 13, 2))
#: Slopes tried, in fractions of sigma per 10 dB below the strongest reading.
SLOPES = (0.0, 0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0)
#: Rounds of the coordinate search at most (it settles in two or three).
MAX_ROUNDS = 4
#: Share of errors a 2-D Gaussian has within sqrt(trace(cov)): 1 - 1/e.
COVERAGE = 1.0 - math.exp(-1.0)
#: Fewer calibration scans than this give no usable calibration.
MIN_SCANS = 5
#: Level temperatures tried (1: the likelihood as it is), and the wrong levels needed to learn one:
#: one or two mistakes among the calibration scans say too little about how sure the others should be.
TEMPERATURES = tuple(float(v) for v in np.round(np.geomspace(1.0, 30.0, 69), 3))
MIN_WRONG_LEVELS = 3

#: (rx_offset, sigma_slope)
Setting = tuple[float, float]


@dataclass(frozen=True)
class Calibration:
    """The chosen settings and the mean error of every setting the search tried."""

    rx_offset: float
    sigma_slope: float
    fix_sigma_scale: float
    scans: int
    mean_error_m: dict[Setting, float]
    #: The level temperature learned from the scans' levels; None keeps the model's.
    level_temperature: float | None = None
    #: Scans located on another level than their own, with the chosen setting.
    wrong_levels: int = 0

    def apply(self, model: PropagationModel) -> PropagationModel:
        """``model`` with these settings (the slope on every band)."""
        return model.with_localizer_settings(self.rx_offset, self.sigma_slope, self.fix_sigma_scale,
                                             self.level_temperature)

    def along(self, axis: int) -> dict[float, float]:
        """Mean error along one grid through the chosen setting: 0 offsets, 1 slopes."""
        chosen = (self.rx_offset, self.sigma_slope)
        return {k[axis]: e for k, e in sorted(self.mean_error_m.items()) if k[1 - axis] == chosen[1 - axis]}

    def to_json(self) -> dict[str, object]:
        """The calibration as ``calibrate --format json`` prints it."""
        return {"rx_offset": self.rx_offset, "sigma_slope": self.sigma_slope,
                "fix_sigma_scale": round(self.fix_sigma_scale, 3), "scans": self.scans,
                "tried": [{"rx_offset": o, "sigma_slope": s, "mean_error_m": round(e, 3)}
                          for (o, s), e in sorted(self.mean_error_m.items())]}


class _Runs:
    """Every scan located once per setting, on demand and kept."""

    def __init__(self, localizer: Localizer, scans: Sequence[Fingerprint],
                 progress: Callable[[], None] | None) -> None:
        self.localizer, self.scans, self.progress = localizer, scans, progress
        self.runs: dict[Setting, Evaluation] = {}

    def __call__(self, setting: Setting) -> Evaluation:
        if setting not in self.runs:
            located = self.localizer.tuned(setting[0], setting[1], 1.0)
            self.runs[setting] = evaluate(located, self.scans)
            if self.progress is not None:
                self.progress()
        return self.runs[setting]

    def scored(self, setting: Setting, mask: npt.NDArray[np.bool_]) -> npt.NDArray[np.float64]:
        """(error, sigma) of each located scan where ``mask`` holds."""
        points = self(setting).points
        return np.array([(p.error_m, p.sigma_m) for p, m in zip(points, mask, strict=True)
                         if m and p.error_m is not None and p.sigma_m], dtype=float).reshape(-1, 2)


def calibrate(
    localizer: Localizer,
    scans: Sequence[Fingerprint],
    *,
    max_scans: int = MAX_SCANS,
    offsets: Sequence[float] = OFFSETS,
    slopes: Sequence[float] = SLOPES,
    progress: Callable[[], None] | None = None,
) -> Calibration:
    """Choose ``rx_offset`` and ``sigma_slope`` by mean error over ``scans``, ``fix_sigma_scale`` by coverage.

    Only the fingerprints' readings reach the localizer; their positions
    score the fixes.  ``progress`` is called once per setting tried.  Give
    ``offsets=(0.0,)`` for a receiver that reads as the model expects.

    Raises
    ------
    CalibrationError
        If fewer than :data:`MIN_SCANS` scans could be located (a ValueError).
    """
    if len(scans) > max_scans:
        pick = np.sort(np.random.default_rng(0).choice(len(scans), max_scans, replace=False))
        scans = [scans[int(i)] for i in pick]
    cal = _search(_Runs(localizer, scans, progress), np.ones(len(scans), dtype=bool), offsets, slopes)
    return _with_level_temperature(cal, localizer, scans)


def _with_level_temperature(cal: Calibration, localizer: Localizer, scans: Sequence[Fingerprint]) -> Calibration:
    """``cal`` with the level temperature its scans give at its setting (the model's where too few are wrong)."""
    from osmag_wifi_spec.localization.evaluate import scan_of

    located = localizer.tuned(cal.rx_offset, cal.sigma_slope, 1.0, 1.0)
    levels = located.levels
    rows, truth = [], []
    for fp in scans:
        if fp.level is None or fp.level not in levels:
            continue
        evidence = located.evidence(scan_of(fp))  # its readings only; the level only scores
        if evidence.observations:
            rows.append(located.level_log_mass(evidence.loglik))
            truth.append(int(np.searchsorted(levels, fp.level)))
    lm = np.array(rows).reshape(len(rows), len(levels))
    wrong = int((np.argmax(lm, axis=1) != np.array(truth, dtype=np.int64)).sum()) if rows else 0
    return replace(cal, level_temperature=learned_level_temperature(lm, truth, localizer.model.level_temperature),
                   wrong_levels=wrong)


def cross_validate(
    localizer: Localizer,
    scans: Sequence[Fingerprint],
    folds: int | npt.ArrayLike | None = None,
    *,
    seed: int = 0,
    offsets: Sequence[float] = OFFSETS,
    slopes: Sequence[float] = SLOPES,
    progress: Callable[[], None] | None = None,
) -> tuple[Evaluation, list[Calibration]]:
    """Locate each fold of ``scans`` calibrated on the other folds.

    ``folds`` is None to leave one out, a number of random folds (``seed``), or
    the fold of each scan (:meth:`~osmag_wifi_spec.localization.splits.Split.labels`).

    The localizer learns nothing from a scan but these settings, so the
    folds share the located scans and each fold's choice is made on the
    others' errors only.

    Raises
    ------
    OsmAgParameterError
        If there are fewer than 2 folds or more folds than scans (``param`` "folds").
    CalibrationError
        If a fold's calibration scans cannot be located (both are ValueErrors).
    """
    fold = fold_labels(folds, len(scans), seed=seed)
    runs = _Runs(localizer, scans, progress)
    points: list[PointResult | None] = [None] * len(scans)
    chosen = []
    for k in np.unique(fold):
        cal = _search(runs, fold != k, offsets, slopes)
        chosen.append(cal)
        located = runs((cal.rx_offset, cal.sigma_slope)).points
        for i in np.flatnonzero(fold == k):
            p = located[i]
            points[i] = replace(p, sigma_m=None if p.sigma_m is None else p.sigma_m * cal.fix_sigma_scale)
    out = Evaluation([p for p in points if p is not None])
    for r in runs.runs.values():
        out.latencies_s += r.latencies_s
    return out, chosen


def calibrations_per_fold(
    localizer: Localizer,
    scans: Sequence[Fingerprint],
    folds: int | npt.ArrayLike | None = None,
    *,
    seed: int = 0,
    progress: Callable[[], None] | None = None,
) -> tuple[npt.NDArray[np.int64], list[Calibration]]:
    """The fold of each scan (as :func:`cross_validate` deals them) and each fold's calibration on the others.

    For localizers that use more than one scan at a time (tracking), which
    then locate each fold's scans with its calibration.

    Raises
    ------
    OsmAgParameterError, CalibrationError
        As :func:`cross_validate`.
    """
    fold = fold_labels(folds, len(scans), seed=seed)
    runs = _Runs(localizer, scans, progress)
    return fold, [_search(runs, fold != k, OFFSETS, SLOPES) for k in np.unique(fold)]


def _search(runs: _Runs, mask: npt.NDArray[np.bool_], offsets: Sequence[float],
            slopes: Sequence[float]) -> Calibration:
    """The calibration the scans where ``mask`` holds give."""
    # Start from no offset and a middling slope.
    offset, slope = min(offsets, key=abs), min(slopes, key=lambda s: abs(s - 1.0))
    located = len(runs.scored((offset, slope), mask))
    if located < MIN_SCANS:
        raise CalibrationError(f"only {located} of {int(mask.sum())} calibration scans could be located;"
                         f" {MIN_SCANS} are needed")
    mean: dict[Setting, float] = {}

    def error(setting: Setting) -> float:
        if setting not in mean:
            mean[setting] = float(runs.scored(setting, mask)[:, 0].mean())
        # Ties go to the smaller offset and slope.
        return round(mean[setting], 6)

    for _ in range(MAX_ROUNDS):
        before = (offset, slope)
        offset = min(offsets, key=lambda o: (error((o, slope)), abs(o)))
        slope = min(slopes, key=lambda s: (error((offset, s)), s))
        if (offset, slope) == before:
            break
    best = runs.scored((offset, slope), mask)
    return Calibration(offset, slope, coverage_scale(best[:, 0], best[:, 1]), int(mask.sum()), mean)


def coverage_scale(errors: npt.ArrayLike, sigmas: npt.ArrayLike) -> float:
    """The factor on ``sigmas`` that puts :data:`COVERAGE` of ``errors`` within them (1 without any).

    Pairs with no error or no positive sigma are left out; the factor stays
    within the range the spec stores, so that a map carrying it loads.
    """
    e, s = np.asarray(errors, dtype=float).ravel(), np.asarray(sigmas, dtype=float).ravel()
    ok = np.isfinite(e) & np.isfinite(s) & (s > 0)
    if not ok.any():
        return 1.0
    return float(np.clip(np.quantile(e[ok] / s[ok], COVERAGE), *model_ranges()["fix_sigma_scale"]))


def learned_level_temperature(log_mass: npt.ArrayLike, truth: npt.ArrayLike, default: float = 1.0) -> float:
    """:func:`level_temperature`, or ``default`` where fewer than :data:`MIN_WRONG_LEVELS` fixes chose a wrong level.

    A fix's level is the one of most mass, as the localizer chooses it.
    """
    lm = np.asarray(log_mass, dtype=float)
    t = np.asarray(truth, dtype=np.int64)
    if lm.ndim != 2 or not len(t) or int((np.argmax(lm, axis=1) != t).sum()) < MIN_WRONG_LEVELS:
        return default
    return level_temperature(lm, t)


def level_temperature(log_mass: npt.ArrayLike, truth: npt.ArrayLike) -> float:
    """The level temperature (1 or more) with the least log-loss of the true levels.

    ``log_mass`` holds per fix (a row) each level's log-likelihood mass
    (:meth:`Localizer.level_log_mass`, untempered), ``truth`` the column of
    the fix's true level.  Where every level was right, flattening only adds
    loss, so the result is 1: neutral.
    """
    lm = np.asarray(log_mass, dtype=float)
    t = np.asarray(truth, dtype=np.int64)
    if not len(t):
        return 1.0
    lm = np.where(np.isfinite(lm), lm, -np.inf)
    lm = lm - lm.max(axis=1, keepdims=True)
    true = lm[np.arange(len(t)), t]
    best, best_loss = 1.0, math.inf
    for temp in TEMPERATURES:
        z = lm / temp
        loss = float(np.mean(np.log(np.exp(z).sum(axis=1)) - true / temp))
        if loss < best_loss - 1e-9:  # ties go to the cooler (the first)
            best, best_loss = float(temp), loss
    return best
