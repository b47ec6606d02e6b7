"""The localizer's uncertainty settings, learned from the survey itself with its fingerprints held out.

``fit-model`` fits the model to every fingerprint of a survey; this module
then learns how far the localizer's fixes on that model can be trusted,
without scans of known position other than the survey's own:

1. The fingerprints are dealt into :data:`FOLDS` folds as a checkerboard of
   :data:`BLOCK_M` squares on x, y (every level above a square with it):
   neighbouring readings share shadowing, so a fingerprint's neighbours are
   held out with it, while each fold's squares lie all over the building, so
   that every AP keeps readings from around it (large blocks would hold out a
   whole wing and its APs with it).
2. For each fold, the APs are placed again without that fold's fingerprints
   (the model held fixed, refined from the fit's places, the search skipped);
   known APs stay where they are.  Without placed APs (the fits with known
   APs only) the known APs are the map, and nothing is placed.
3. A sample of the fold's fingerprints is located as scans, from their
   readings alone, on those APs (a grid of :data:`GRID_M`, coarser than the
   robot's: it changes errors and ``sigma_m`` alike, and the scale learned by
   less than 10 % either way on simulated surveys, at half the work), and
   compared with their recorded positions and levels.

From the held-out fixes: ``fix_sigma_scale`` by calibrate's rule (63 % of
the errors within ``sigma_m``, :func:`~.calibrate.coverage_scale`) and the
``level_temperature`` with the least log-loss of the true levels
(:func:`~.calibrate.learned_level_temperature`: 1 unless :data:`~.calibrate.MIN_WRONG_LEVELS`
levels came out wrong).  What is located never sees its position or level:
they only score the fix.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt

from osmag_wifi_spec.io.osm_xml import OsmElement
from osmag_wifi_spec.localization.aps import APEstimate, localize_aps
from osmag_wifi_spec.localization.calibrate import coverage_scale, learned_level_temperature
from osmag_wifi_spec.localization.evaluate import scan_of
from osmag_wifi_spec.localization.localizer import Localizer
from osmag_wifi_spec.localization.offsets import estimate_offsets
from osmag_wifi_spec.localization.propagation import PropagationModel
from osmag_wifi_spec.localization.readings import SurveyReadings
from osmag_wifi_spec.localization.splits import checkerboard
from osmag_wifi_spec.model.frame import LocalFrame
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.walls import WallMap, build_walls
from osmag_wifi_spec.model.wifi import AccessPoint, Fingerprint, in_frame
from osmag_wifi_spec.model.wifi_edit import ap_tags

FloatArray = npt.NDArray[np.float64]

#: Folds, and the side of the checkerboard's squares (m): a few times the distance over which indoor
#: shadowing decorrelates (5 m in the simulator), and less than a wing.
FOLDS = 2
BLOCK_M = 12.0
#: Held-out fingerprints located in all, at most (a fixed sample of each fold): enough for a 63 % quantile.
MAX_FIXES = 300
#: Spacing of the held-out localizer's candidates (m): a quarter of the robot's candidates, half the work.
GRID_M = 2.0
#: Fewer held-out fixes than this learn nothing: the settings stay neutral.
MIN_FIXES = 10


@dataclass(frozen=True)
class HeldOutFix:
    """One held-out fingerprint located: its error, sigma (unscaled), levels and level log-masses."""

    fingerprint: int
    error_m: float
    sigma_m: float
    level_true: int | None
    level_est: int
    #: Untempered log-likelihood mass of each level of :attr:`HeldOut.levels`.
    log_mass: tuple[float, ...]


@dataclass(frozen=True)
class HeldOut:
    """What the held-out fixes say: the settings learned and how the fixes fared."""

    fix_sigma_scale: float
    level_temperature: float
    folds: int
    levels: tuple[int, ...]
    fixes: tuple[HeldOutFix, ...]

    @property
    def learned(self) -> bool:
        """Whether there were enough held-out fixes to learn from (else the settings are neutral)."""
        return len(self.fixes) >= MIN_FIXES

    def within_sigma(self, scale: float | None = None) -> float:
        """Share of held-out errors within ``sigma_m`` times ``scale`` (default: the learned scale)."""
        s = self.fix_sigma_scale if scale is None else scale
        if not self.fixes:
            return math.nan
        return float(np.mean([f.error_m <= f.sigma_m * s for f in self.fixes]))

    @property
    def level_accuracy(self) -> float:
        """Share of held-out fixes (with a level) on their true level."""
        right = [f.level_est == f.level_true for f in self.fixes if f.level_true is not None]
        return float(np.mean(right)) if right else math.nan

    def level_probability(self, temperature: float | None = None) -> float:
        """Mean level probability of the held-out fixes, tempered by ``temperature`` (default: the learned)."""
        t = self.level_temperature if temperature is None else temperature
        rows = [f for f in self.fixes if f.level_true is not None]
        if not rows:
            return math.nan
        z = np.array([f.log_mass for f in rows]) / t
        z -= z.max(axis=1, keepdims=True)
        p = np.exp(z)
        p /= p.sum(axis=1, keepdims=True)
        chosen = np.searchsorted(self.levels, [f.level_est for f in rows])
        return float(np.mean(p[np.arange(len(rows)), chosen]))

    def apply(self, model: PropagationModel) -> PropagationModel:
        """``model`` with the learned ``fix_sigma_scale`` and ``level_temperature``."""
        return model.with_uncertainty(self.fix_sigma_scale, self.level_temperature)

    def to_json(self) -> dict[str, object]:
        """The held-out figures as ``fit-model --format json`` prints them."""
        def r(v: float, digits: int = 4) -> float | None:
            return round(v, digits) if math.isfinite(v) else None

        return {"learned": self.learned, "folds": self.folds, "fixes": len(self.fixes),
                "fix_sigma_scale": round(self.fix_sigma_scale, 3),
                "level_temperature": round(self.level_temperature, 3),
                "within_sigma_unscaled": r(self.within_sigma(1.0)), "within_sigma": r(self.within_sigma()),
                "level_accuracy": r(self.level_accuracy),
                "level_probability_untempered": r(self.level_probability(1.0)),
                "level_probability": r(self.level_probability())}


def fold_of(fingerprints: Sequence[Fingerprint], folds: int = FOLDS, block_m: float = BLOCK_M) -> npt.NDArray[np.int64]:
    """The fold of each fingerprint: the squares of a ``block_m`` checkerboard on x, y, dealt round the folds."""
    return checkerboard([[f.x, f.y] for f in fingerprints], block_m, folds)[1]


def held_out(
    survey: OsmAgMap,
    model: PropagationModel,
    *,
    known: Sequence[AccessPoint] = (),
    placed: Sequence[APEstimate] | None = None,
    walls: WallMap | None = None,
    folds: int = FOLDS,
    max_fixes: int = MAX_FIXES,
    progress: Callable[[int], None] | None = None,
) -> HeldOut:
    """Locate a sample of the survey's fingerprints, each fold on APs placed without it; learn the settings.

    ``placed`` are the APs the fit placed (their places start each fold's
    refinement), ``known`` the APs of known position, held where they are.
    Without ``placed`` the known APs are the map and one fold holds every
    fingerprint (nothing they locate on was placed from them).  ``progress``
    is called with 1 per fold (:func:`progress_steps` in all).
    """
    tick = progress or (lambda _n: None)
    frame = survey.require_frame()
    walls = walls if walls is not None else build_walls(survey)
    known = in_frame(list(known), frame)
    fps = [f for f in survey.fingerprints if len(f.rssi)]
    fold = fold_of(fps, folds) if placed is not None else np.zeros(len(fps), dtype=np.int64)
    ks = np.unique(fold)
    if placed is not None and len(ks) < 2:  # every fingerprint in squares of one colour: nothing to hold out
        tick(folds)
        return _learn([], (), 0)
    per_fold = math.ceil(max_fixes / max(len(ks), 1))
    neutral = model.with_uncertainty(1.0, 1.0)
    start = {b: (e.x, e.y, e.level) for e in placed or () for b in e.group.all}
    known_bssids = [b for a in known for b in a.all_bssids()]
    located: list[HeldOutFix] = []
    levels: tuple[int, ...] = ()
    for k in ks:
        rows = np.flatnonzero(fold == k)
        if len(rows) > per_fold:
            rows = np.sort(np.random.default_rng(int(k)).choice(rows, per_fold, replace=False))
        aps = list(known)
        if placed is not None:
            train = [f for f, fk in zip(fps, fold, strict=True) if fk != k]
            part, readings = replace(survey, fingerprints=train), SurveyReadings.of(train)
            again = localize_aps(part, neutral, known_bssids=known_bssids, walls=walls, start=start,
                                 readings=readings).estimates
            # Their transmit offsets too, as localize-aps writes them, from this fold's training part
            # only (the fit's own offsets saw the fingerprints held out).
            offset, _ = estimate_offsets(part, walls, readings, neutral, again, {})
            for e, o in zip(again, offset.tolist(), strict=True):
                e.tx_offset_db = o
            aps += _access_points(frame, again)
        tick(1)
        if not aps:
            continue
        loc = Localizer(replace(survey, access_points=aps), model=neutral, walls=walls, grid_m=GRID_M)
        levels = tuple(int(v) for v in loc.levels)
        located += _locate(loc, [fps[int(i)] for i in rows])
    tick(folds - len(ks))
    return _learn(located, levels, len(ks))


def progress_steps(folds: int = FOLDS) -> int:
    """Steps :func:`held_out` reports, for a progress bar."""
    return folds


def _locate(loc: Localizer, fps: Sequence[Fingerprint]) -> list[HeldOutFix]:
    out = []
    for fp in fps:
        evidence = loc.evidence(scan_of(fp))  # the readings, and nothing else of the fingerprint
        if not evidence.observations:
            continue
        fix = loc.fix_of(evidence, evidence.loglik)
        out.append(HeldOutFix(fp.id, math.hypot(fix.x - fp.x, fix.y - fp.y), fix.sigma_m, fp.level, fix.level,
                              tuple(loc.level_log_mass(evidence.loglik).tolist())))
    return out


def _learn(fixes: list[HeldOutFix], levels: tuple[int, ...], folds: int) -> HeldOut:
    if len(fixes) < MIN_FIXES:
        return HeldOut(1.0, 1.0, folds, levels, tuple(fixes))
    scale = coverage_scale([f.error_m for f in fixes], [f.sigma_m for f in fixes])
    return HeldOut(scale, learn_temperature(fixes, levels), folds, levels, tuple(fixes))


def learn_temperature(fixes: Sequence[HeldOutFix], levels: Sequence[int], default: float = 1.0) -> float:
    """The level temperature the fixes give, or ``default`` when too few got the level wrong."""
    rows = [f for f in fixes if f.level_true in levels]
    truth = np.searchsorted(np.asarray(levels), [int(f.level_true or 0) for f in rows])
    return learned_level_temperature(np.array([f.log_mass for f in rows]).reshape(len(rows), len(levels)), truth,
                                     default)


def _access_points(frame: LocalFrame, estimates: Sequence[APEstimate]) -> list[AccessPoint]:
    """Placed APs as the AP nodes ``localize-aps`` would write, for a localizer (never written)."""
    if not estimates:
        return []
    lat, lon = frame.to_latlon(np.array([e.x for e in estimates]), np.array([e.y for e in estimates]))
    out = []
    for k, (e, la, lo) in enumerate(zip(estimates, np.atleast_1d(lat).tolist(), np.atleast_1d(lon).tolist(),
                                        strict=True)):
        tags = ap_tags(e.to_record())
        node = OsmElement("node", {"id": str(-(k + 1)), "lat": f"{la:.9f}", "lon": f"{lo:.9f}"}, tags=tags)
        out.append(AccessPoint(element=node, lat=la, lon=lo, x=e.x, y=e.y, level=e.level, tags=dict(tags),
                               bssids={b: list(v) for b, v in e.group.bssids.items()}))
    return out
