"""Self-calibration: the propagation model and every AP's place, from the survey alone.

The offline phase without hand-placed APs.  The fit alternates two steps that
lower one objective, the censored likelihood of the survey's readings:

1. **Place** every AP the survey hears for the current model and transmit
   offsets (the wall-aware search and refinement of :mod:`.aps`, which
   starts each AP at trilateration and at its strongest readings, on each
   level among them).
2. **Fit** the model for those places: per band RSSI0, n, wall loss, floor
   loss and sigma, and a transmit offset per AP, by maximum likelihood with
   the links not heard as censored (:func:`.fitting.censored_fit`).  The
   offsets have a zero-mean prior and are shifted to zero mean (the gauge),
   so RSSI0 is the mean AP's.

until no AP moves more than :data:`SETTLED_M` and the model settles.  The
chain runs from :data:`STARTS` (path-loss exponents): a wrong start puts the
APs at distances that suit it, so each start is followed for two rounds and
the one with the better likelihood goes on.  Known APs (anchors) keep their
place and enter the fit with their offsets; first, a short chain that holds
no AP fixed checks each against where its own readings put it, and one that
lies far off is placed like the others instead (see :class:`Contradiction`).

Before fitting, the survey must be able to tell the model apart: enough
fingerprints, enough APs heard from more than one side, and every level of
the map it places APs on (:class:`~osmag_wifi_spec.errors.InsufficientDataError`
otherwise).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from osmag_wifi_spec.errors import InsufficientDataError
from osmag_wifi_spec.localization.aps import APEstimate, localize_aps
from osmag_wifi_spec.localization.fitting import (
    BandFit,
    CensoredFit,
    Links,
    WallKindTrial,
    ap_owner,
    censored_fit,
    choose_wall_kinds,
    links_of,
    survey_blocks,
)
from osmag_wifi_spec.localization.links import DEFAULT_AP_HEIGHT_M, ap_height
from osmag_wifi_spec.localization.offsets import audible, estimate_owner
from osmag_wifi_spec.localization.propagation import BandModel, PropagationModel
from osmag_wifi_spec.localization.readings import SurveyReadings
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.walls import WallMap, build_walls
from osmag_wifi_spec.model.wifi import AccessPoint, in_frame

FloatArray = npt.NDArray[np.float64]

#: Path-loss exponents the chain starts from (RSSI0 and losses start at typical indoor values).
STARTS = (2.2, 3.2)
#: Rounds each start runs before the better one goes on, and rounds in all at most.
TRIAL_ROUNDS = 2
MAX_ROUNDS = 7
#: The chain has settled when no AP moved more than this (m) and no RSSI0 more than SETTLED_DB.
SETTLED_M = 0.3
SETTLED_DB = 0.2
#: A round improves on the best when its loss (per link heard) is this much lower; this many rounds without end a chain.
IMPROVED = 1e-4
STALE_ROUNDS = 2
#: Rounds of a chain that search for each AP's place afresh; later rounds refine the last places.
SEARCH_ROUNDS = 3
#: What a survey needs to identify the model without known APs.
MIN_FINGERPRINTS = 30
MIN_TWO_SIDED_APS = 3
#: An AP is heard from one side when its strongest readings all lie within this angle seen from it (degrees).
ONE_SIDED_DEG = 150.0
#: Readings per AP the one-side test looks at (the strongest).
SIDE_READINGS = 30
#: An anchor this far (m) from where its own readings put it, and beyond 3 sigma of that, contradicts the survey.
CONTRADICTS_M = 10.0
#: Two starts disagree when their models' 5 GHz RSSI0 differ by more than this (dB) after their trial rounds.
DISAGREE_DB = 2.0


@dataclass
class Round:
    """One round of the alternation: the model after it, and how far the APs moved."""

    start: float
    loss: float
    moved_m: float
    rssi0: dict[str, float]
    n: dict[str, float]
    iterations: int


@dataclass
class Contradiction:
    """A known AP whose readings put it elsewhere."""

    anchor: AccessPoint
    distance_m: float
    level: int
    sigma_m: float


@dataclass
class SelfCalibration:
    """The outcome of :func:`self_calibrate`."""

    model: PropagationModel
    bands: dict[str, BandFit]
    estimates: list[APEstimate]
    anchors: list[AccessPoint]
    #: Per AP of the fit (anchors first, then the estimates): transmit offset (dB) and its standard error.
    tx_offset: FloatArray
    tx_se: FloatArray
    rounds: list[Round]
    converged: bool
    loss: float
    iterations: int
    links: int
    censored_links: int
    los_links: int
    walled_links: int
    floor_links: int
    #: The path-loss exponents the chains started from.
    starts: tuple[float, ...] = STARTS
    #: The start path-loss exponents whose chains disagreed after their trial rounds, with their losses.
    disagreeing_starts: list[tuple[float, float, float]] = field(default_factory=list)
    one_sided: list[APEstimate] = field(default_factory=list)
    contradictions: list[Contradiction] = field(default_factory=list)
    #: Estimates whose transmit offset stopped at the search's bound.
    offsets_at_bound: list[APEstimate] = field(default_factory=list)
    #: The kinds of wall tried for a loss of their own, kept or not (:func:`~.fitting.choose_wall_kinds`).
    wall_kinds: list[WallKindTrial] = field(default_factory=list)

    @property
    def median_sigma_m(self) -> float:
        """Median 1-sigma of the APs placed (m)."""
        return float(np.median([e.sigma_m for e in self.estimates])) if self.estimates else math.nan


def start_model(n: float) -> PropagationModel:
    """The chain's starting model: typical indoor values with path-loss exponent ``n``, every wall counted."""
    bands = {"5G": BandModel(-35.0, n, 5.0, 15.0, 6.0), "2G4": BandModel(-30.0, n, 4.0, 12.0, 6.0)}
    return PropagationModel(bands["5G"], bands, source="map")


def self_calibrate(
    survey: OsmAgMap,
    anchors: Sequence[AccessPoint] = (),
    *,
    walls: WallMap | None = None,
    progress: Callable[[int], None] | None = None,
    standard_errors: bool = True,
    wall_kinds: bool = True,
) -> SelfCalibration:
    """Fit the model and place every AP from ``survey``, with ``anchors`` (known APs) held fixed.

    ``progress`` is called with the rounds just done (:func:`progress_steps` in all).  Kinds of wall
    get a loss of their own where held-out links say so (:func:`.fitting.choose_wall_kinds`; not with
    ``wall_kinds=False``), and the APs are then placed once more with them.

    Raises
    ------
    InsufficientDataError
        If the survey cannot identify the model (see the module docstring).
    """
    tick = progress or (lambda _n: None)
    walls = walls if walls is not None else build_walls(survey)
    anchors = in_frame(list(anchors), survey.require_frame()) if anchors else []
    readings = SurveyReadings.of(survey.fingerprints)
    if not anchors:
        _require_enough(survey, readings)
    contradictions = _contradictions(survey, walls, readings, anchors) if anchors else []
    # A wrong anchor would bend the model for every AP: it is placed like the others instead.
    wrong = {id(c.anchor) for c in contradictions}
    anchors = [a for a in anchors if id(a) not in wrong]
    anchor_owner = ap_owner(anchors, readings) if anchors else np.full(len(readings.bssids), -1, dtype=np.int64)
    known = [readings.bssids[i] for i in np.flatnonzero(anchor_owner >= 0)]
    known += [b for a in anchors for b in a.all_bssids()]
    chains: dict[float, _Chain] = {}
    for n in STARTS:
        state = _Chain(survey, walls, readings, anchors, anchor_owner, known, start_model(n), n)
        for _ in range(TRIAL_ROUNDS):
            state.step(standard_errors=False)
            tick(1)
        chains[n] = state
        # A large survey's links are large: a chain waiting keeps its best round's, and only the best chain so
        # far keeps any.
        leader = min(chains.values(), key=_chain_loss)
        for c in chains.values():
            c.release_links(keep_best=c is leader)
    best = min(chains.values(), key=_chain_loss)
    disagreeing = [(c.start, c.rounds[-1].rssi0.get("5G", math.nan), c.fit.loss) for c in chains.values()
                   if c is not best and c.fit is not None and best.fit is not None
                   and abs(c.rounds[-1].rssi0.get("5G", 0.0) - best.rounds[-1].rssi0.get("5G", 0.0)) > DISAGREE_DB]
    chains = {}
    converged = best.settled
    while not converged and len(best.rounds) < MAX_ROUNDS:
        best.step(standard_errors=False)
        tick(1)
        converged = best.settled
    tick(MAX_ROUNDS - len(best.rounds))
    best.restore_best()
    # Kinds of wall with a loss of their own, where the held-out links say so; then the APs placed once more
    # with those losses.
    assert best.fit is not None
    kinds: tuple[str, ...] = ()
    trials: list[WallKindTrial] = []
    if wall_kinds:
        kinds, trials = choose_wall_kinds(best.links, best.fit.bands, survey_blocks(survey), tx_aps=len(best.ap_xy),
                                          start=best.fit.theta)
    if kinds:
        best.kinds = kinds
        best.step(standard_errors=False)
        best.restore_best()
    tick(1)
    fit = best.refit(standard_errors=standard_errors)
    assert best.estimates is not None
    est = best.estimates
    lk = best.links
    heard = lk.heard
    tx_bound = np.abs(fit.tx_offset) >= 0.999 * _tx_bound()
    for k, e in enumerate(est):
        e.tx_offset_db, e.tx_se_db = float(fit.tx_offset[len(anchors) + k]), float(fit.tx_se[len(anchors) + k])
    result = SelfCalibration(
        model=best.model, bands=fit.bands, estimates=est, anchors=anchors, tx_offset=fit.tx_offset,
        tx_se=fit.tx_se, rounds=best.rounds, converged=converged, loss=fit.loss,
        iterations=sum(r.iterations for r in best.rounds),
        links=int(heard.sum()), censored_links=int((~heard).sum()),
        los_links=int((heard & (lk.walls == 0) & (lk.floors == 0)).sum()),
        walled_links=int((heard & (lk.walls > 0) & (lk.floors == 0)).sum()),
        floor_links=int((heard & (lk.floors > 0)).sum()),
        disagreeing_starts=disagreeing,
        one_sided=[e for e, one in zip(est, _one_sided(best.links, _fingerprint_xy(survey), best.ap_xy,
                                                        len(anchors)), strict=True) if one],
        offsets_at_bound=[e for k, e in enumerate(est) if tx_bound[len(anchors) + k]],
        wall_kinds=trials,
    )
    two_sided = len(est) - len(result.one_sided)
    if two_sided < MIN_TWO_SIDED_APS and not anchors:
        raise InsufficientDataError(
            f"only {two_sided} of the {len(est)} APs placed are heard from more than one side: where an AP "
            "is heard from one side only, its distance and the path-loss exponent trade off; survey around "
            "the APs, or give some known APs")
    result.contradictions = contradictions
    return result


def _chain_loss(chain: _Chain) -> float:
    return chain.best[0] if chain.best is not None else math.inf


def progress_steps() -> int:
    """Steps :func:`self_calibrate` reports, for a progress bar."""
    return TRIAL_ROUNDS * len(STARTS) + MAX_ROUNDS - TRIAL_ROUNDS + 1


def _tx_bound() -> float:
    from osmag_wifi_spec.localization.fitting import TX_BOUND_DB

    return TX_BOUND_DB


class _Chain:
    """One run of the alternation from a start model."""

    def __init__(self, survey: OsmAgMap, walls: WallMap, readings: SurveyReadings, anchors: list[AccessPoint],
                 anchor_owner: npt.NDArray[np.int64], known: list[str], model: PropagationModel,
                 start: float) -> None:
        self.survey, self.walls, self.readings = survey, walls, readings
        self.anchors, self.anchor_owner, self.known = anchors, anchor_owner, known
        self.model, self.start = model, start
        self.tx: dict[str, float] = {}
        self.estimates: list[APEstimate] | None = None
        self.fit: CensoredFit | None = None
        self.rounds: list[Round] = []
        self.settled = False
        self.best: tuple[float, list[APEstimate], CensoredFit, PropagationModel, FloatArray, Links] | None = None
        self.stale = 0
        #: Kinds of wall with a loss of their own in the fit.
        self.kinds: tuple[str, ...] = ()
        self.ap_xy = np.zeros((0, 2))
        self.links = _no_links()

    def step(self, *, standard_errors: bool) -> None:
        before = self.estimates
        # The search in the first rounds, where the model is still far off; then refinement from the last places.
        warm = ({min(e.group.all): (e.x, e.y, e.level) for e in before}
                if before is not None and len(self.rounds) >= SEARCH_ROUNDS else None)
        placed = localize_aps(self.survey, self.model, known_bssids=self.known, walls=self.walls,
                              tx_offsets=self.tx, start=warm, readings=self.readings)
        self.estimates = placed.estimates
        if len(self.anchors) + len(self.estimates) < MIN_TWO_SIDED_APS:
            raise InsufficientDataError(
                f"the survey hears {len(self.estimates)} AP(s) often enough to place (5 fingerprints each), "
                f"and {len(self.anchors)} known: a model fit needs at least {MIN_TWO_SIDED_APS}")
        old_model = self.model
        self.fit = self._fit(standard_errors)
        self.model = self._model(self.fit)
        moved = _moved(before, self.estimates)
        self.rounds.append(Round(self.start, self.fit.loss, moved, {b: f.rssi0 for b, f in self.fit.bands.items()},
                                 {b: f.n for b, f in self.fit.bands.items()}, self.fit.iterations))
        drift = max(abs(self.model.for_band(b).rssi0 - old_model.for_band(b).rssi0) for b in self.fit.bands)
        # The two steps weigh readings differently (robust, heard only; censored, all), so the loss need
        # not fall every round: the best round so far is the result, and rounds without gain end the chain.
        if self.best is None or self.fit.loss < self.best[0] - IMPROVED:
            self.best, self.stale = (self.fit.loss, self.estimates, self.fit, self.model, self.ap_xy, self.links), 0
        else:
            self.stale += 1
        self.settled = (moved <= SETTLED_M and drift <= SETTLED_DB) or self.stale >= STALE_ROUNDS

    def release_links(self, *, keep_best: bool = False) -> None:
        """Drop the links of the last round (the next builds its own), and unless ``keep_best`` the best round's."""
        if self.best is None or self.best[5] is not self.links:
            self.links = _no_links()
        if self.best is not None and not keep_best:
            self.links = _no_links()
            self.best = (*self.best[:5], self.links)

    def restore_best(self) -> None:
        """Go back to the round of the lowest loss."""
        assert self.best is not None
        _, self.estimates, self.fit, self.model, self.ap_xy, self.links = self.best

    def refit(self, *, standard_errors: bool) -> CensoredFit:
        """The last places' fit once more, with standard errors."""
        self.fit = self._fit(standard_errors)
        self.model = self._model(self.fit)
        return self.fit

    def _fit(self, standard_errors: bool) -> CensoredFit:
        assert self.estimates is not None
        est, anchors = self.estimates, self.anchors
        owner = estimate_owner(self.readings, est, len(anchors), self.anchor_owner)
        ap_xy = np.array([[a.x, a.y] for a in anchors] + [[e.x, e.y] for e in est]).reshape(-1, 2)
        ap_lv = np.array([a.level or 0 for a in anchors] + [e.level for e in est], dtype=np.int64)
        height = [ap_height(a.tags) for a in anchors] + [DEFAULT_AP_HEIGHT_M] * len(est)
        ap_z = np.array([self.survey.elevation(int(lv)) for lv in ap_lv]).reshape(-1) + np.array(height)
        self.ap_xy = ap_xy
        if self.best is None or self.best[5] is not self.links:
            self.links = _no_links()  # before the next are built: at most two sets in memory
        tx = np.zeros(len(ap_xy))
        if self.fit is not None and len(self.fit.tx_offset) == len(ap_xy):
            tx = self.fit.tx_offset
        self.links = links_of(self.survey, self.walls, self.readings, owner, ap_xy, ap_lv, ap_z,
                              keep_censored=audible(self.readings, self.model, tx))
        guess = self.fit.bands if self.fit is not None else _guess(self.model)
        start = self.fit.theta if self.fit is not None else None
        fit = censored_fit(self.links, guess, tx_aps=len(ap_xy), start=start, standard_errors=standard_errors,
                           kinds=self.kinds)
        groups = [a.all_bssids() for a in anchors] + [e.group.all for e in est]
        self.tx = {b: float(o) for bs, o in zip(groups, fit.tx_offset.tolist(), strict=True) for b in bs}
        return fit

    def _model(self, fit: CensoredFit) -> PropagationModel:
        bands = {b: f.band_model() for b, f in fit.bands.items()}
        main = max(fit.bands.values(), key=lambda f: f.links)
        return PropagationModel(main.band_model(), bands, source="map", links=int(self.links.heard.sum()))


def _no_links() -> Links:
    return Links(*(np.zeros(0, dtype=t) for t in (np.int64, np.int64, "<U3", float, float, float, float)))


def _fingerprint_xy(survey: OsmAgMap) -> FloatArray:
    return np.array([[f.x, f.y] for f in survey.fingerprints]).reshape(-1, 2)


def _guess(model: PropagationModel) -> dict[str, BandFit]:
    return {b: BandFit(b, 0, m.rssi0, m.n, m.wall_loss, m.floor_loss, m.sigma) for b, m in model.bands.items()}


def _moved(before: list[APEstimate] | None, after: list[APEstimate]) -> float:
    """How far the APs moved between two rounds (m; a change of level counts as far)."""
    if before is None:
        return math.inf
    old = {tuple(e.group.all): e for e in before}
    out = 0.0
    for e in after:
        o = old.get(tuple(e.group.all))
        if o is None or o.level != e.level:
            return math.inf
        out = max(out, math.hypot(e.x - o.x, e.y - o.y))
    return out


def _require_enough(survey: OsmAgMap, readings: SurveyReadings) -> None:
    """Refuse a survey that cannot identify the model: too few fingerprints, or levels of the map left out."""
    used = sorted({int(readings.fp[i]) for i in np.flatnonzero(readings.valid)})
    if len(used) < MIN_FINGERPRINTS:
        raise InsufficientDataError(
            f"{len(used)} fingerprint(s) with readings: fitting the model without known APs needs at least "
            f"{MIN_FINGERPRINTS}, spread over the building")
    fps = survey.fingerprints
    surveyed = sorted({lv for j in used if (lv := fps[j].level) is not None})
    mapped = sorted(survey.levels)
    if len(mapped) > 1 and len(surveyed) < 2:
        raise InsufficientDataError(
            f"the survey covers level {surveyed[0] if surveyed else '?'} only of the map's levels "
            f"{', '.join(str(v) for v in mapped)}: without known APs the floor loss and the APs' levels cannot "
            "be told apart; survey two levels or more, or give some known APs")


def _one_sided(links: Links, fp_xy: FloatArray, ap_xy: FloatArray, skip: int) -> list[bool]:
    """Per AP ``skip + k``, whether its strongest readings lie within :data:`ONE_SIDED_DEG` seen from it."""
    heard = links.select(links.heard)
    order = np.lexsort((-heard.rssi, heard.ap))
    out = []
    bounds = np.searchsorted(heard.ap[order], np.arange(len(ap_xy) + 1))
    for a in range(skip, len(ap_xy)):
        top = order[bounds[a]:bounds[a + 1]][:SIDE_READINGS]
        if not len(top):
            out.append(False)
            continue
        d = fp_xy[heard.fingerprint[top]] - ap_xy[a]
        ang = np.sort(np.degrees(np.arctan2(d[:, 1], d[:, 0])))
        gaps = np.diff(np.r_[ang, ang[0] + 360.0])
        out.append(bool(360.0 - gaps.max() <= ONE_SIDED_DEG))
    return out


def _contradictions(survey: OsmAgMap, walls: WallMap, readings: SurveyReadings,
                    anchors: list[AccessPoint]) -> list[Contradiction]:
    """Anchors far from where their own readings put them, by a short chain that holds no AP fixed.

    Empty when the survey alone cannot identify the model.
    """
    chain = _Chain(survey, walls, readings, [], np.full(len(readings.bssids), -1, dtype=np.int64), [],
                   start_model(float(np.mean(STARTS))), float(np.mean(STARTS)))
    try:
        for _ in range(TRIAL_ROUNDS):
            chain.step(standard_errors=False)
    except InsufficientDataError:
        return []
    chain.restore_best()
    placed = localize_aps(survey, chain.model, walls=walls, tx_offsets=chain.tx, readings=readings).estimates
    owner = ap_owner(anchors, readings)
    code = {b: i for i, b in enumerate(readings.bssids)}
    out = []
    for e in placed:
        who = {int(owner[code[b]]) for b in e.group.all if b in code} - {-1}
        if len(who) != 1:
            continue
        a = anchors[who.pop()]
        d = math.hypot(e.x - a.x, e.y - a.y)
        if a.level is not None and (d > max(CONTRADICTS_M, 3 * e.sigma_m) or e.level != a.level):
            out.append(Contradiction(a, d, e.level, e.sigma_m))
    return out
