"""Transmit offsets: how much louder or quieter each AP sends than the model's RSSI0.

Two APs of one building rarely send alike (transmit power, antenna, mount),
and an AP that sends 4 dB loud looks 1.5x as close as it is to a model
that ignores it.  :func:`place_aps` places the APs for a fixed model, then
alternates: the offsets for those places (:func:`transmit_offsets`, by
censored maximum likelihood: a link not heard says the AP was weaker there
than the detection floor), then the places refined for those offsets.  The
offsets are stored on the AP nodes (``osmAG:WiFi:AP:tx_offset``) and the
localizer adds them to RSSI0 for that AP's readings.

The model is held fixed here, so an offset is relative to it: if the stored
model's RSSI0 is off for the whole building, every offset takes the same
share of that error.  The offsets have a zero-mean normal prior
(:data:`~.fitting.TX_PRIOR_DB`), so an AP heard rarely keeps one near zero.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
import numpy.typing as npt

from osmag_wifi_spec.localization.aps import APEstimate, APResult, localize_aps
from osmag_wifi_spec.localization.fitting import (
    CUTOFF_PERCENTILE,
    LINK_BANDS,
    TX_BOUND_DB,
    TX_PRIOR_DB,
    CensoredFilter,
    Links,
    detection_cutoff,
    links_of,
)
from osmag_wifi_spec.localization.links import DEFAULT_AP_HEIGHT_M
from osmag_wifi_spec.localization.propagation import PropagationModel
from osmag_wifi_spec.localization.readings import SurveyReadings
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.walls import WallMap, build_walls

FloatArray = npt.NDArray[np.float64]

#: Rounds of (offsets, then places refined for them) after the first placement.
ROUNDS = 2
#: Links not heard are left out where the model, walls aside, puts them this many sigmas below the cut-off.
CENSORED_SIGMAS = 4.0
#: Newton steps per offset at most, the step (dB) below which they stop, and the longest step taken.
NEWTON_STEPS = 30
NEWTON_TOL_DB = 1e-3
MAX_STEP_DB = 5.0


def place_aps(
    survey: OsmAgMap,
    model: PropagationModel,
    *,
    known_bssids: Sequence[str] = (),
    walls: WallMap | None = None,
    progress: Callable[[int], None] | None = None,
) -> APResult:
    """Place every AP the survey hears (wall-aware) with its transmit offset, for a fixed ``model``.

    ``progress`` gets :func:`progress_steps` steps in all.
    """
    walls = walls if walls is not None else build_walls(survey)
    tick = progress or (lambda _n: None)
    readings = SurveyReadings.of(survey.fingerprints)
    result = localize_aps(survey, model, known_bssids=known_bssids, walls=walls, progress=tick, readings=readings)
    offsets: dict[str, float] = {}
    for _ in range(ROUNDS):
        if not result.estimates:
            break
        offset, se = estimate_offsets(survey, walls, readings, model, result.estimates, offsets)
        found = {min(e.group.all): (float(o), float(s)) for e, o, s in zip(result.estimates, offset, se, strict=True)}
        offsets = {b: found[min(e.group.all)][0] for e in result.estimates for b in e.group.all}
        start = {min(e.group.all): (e.x, e.y, e.level) for e in result.estimates}
        result = localize_aps(survey, model, known_bssids=known_bssids, walls=walls, tx_offsets=offsets,
                              start=start, readings=readings)
        # The places were refined for these offsets: the pair is the result (a fresh estimate would
        # move the offsets by a few tenths of a dB and cost another count of every link's walls).
        for e in result.estimates:
            e.tx_offset_db, e.tx_se_db = found[min(e.group.all)]
        tick(1)
    return result


def progress_steps() -> int:
    """Steps :func:`place_aps` reports, for a progress bar."""
    from osmag_wifi_spec.localization.aps import progress_steps as placing

    return placing() + ROUNDS


def estimate_offsets(survey: OsmAgMap, walls: WallMap, readings: SurveyReadings, model: PropagationModel,
                     estimates: Sequence[APEstimate], offsets: dict[str, float]) -> tuple[FloatArray, FloatArray]:
    """Per estimate, its transmit offset (dB) and standard error at its place, ``offsets`` (by BSSID) so far."""
    owner = estimate_owner(readings, estimates)
    ap_xy = np.array([[e.x, e.y] for e in estimates]).reshape(-1, 2)
    ap_lv = np.array([e.level for e in estimates], dtype=np.int64)
    ap_z = np.array([survey.elevation(int(lv)) for lv in ap_lv]).reshape(-1) + DEFAULT_AP_HEIGHT_M
    tx = np.array([np.mean([offsets.get(b, 0.0) for b in e.group.all]) for e in estimates]).reshape(-1)
    links = links_of(survey, walls, readings, owner, ap_xy, ap_lv, ap_z,
                     keep_censored=audible(readings, model, tx))
    return transmit_offsets(links, model, len(estimates))


def estimate_owner(readings: SurveyReadings, estimates: Sequence[APEstimate], first: int = 0,
                   owner: npt.NDArray[np.int64] | None = None) -> npt.NDArray[np.int64]:
    """Per BSSID of ``readings``, the index (from ``first``) of the estimate it belongs to, else ``owner``'s or -1."""
    out = np.full(len(readings.bssids), -1, dtype=np.int64) if owner is None else owner.copy()
    code = {b: i for i, b in enumerate(readings.bssids)}
    for k, e in enumerate(estimates):
        out[[code[b] for b in e.group.all if b in code]] = first + k
    return out


def audible(readings: SurveyReadings, model: PropagationModel, tx: FloatArray) -> CensoredFilter:
    """Keep the links not heard that the model could have heard: walls aside, within CENSORED_SIGMAS of the cut-off.

    The others add nothing to the likelihood (less than 1e-6 each), and
    leaving them out spares counting their walls.  ``tx`` is each AP's offset.
    """
    valid = readings.rssi[readings.valid]
    cutoff = float(np.percentile(valid, CUTOFF_PERCENTILE)) if len(valid) else -100.0
    params = np.array([[b.rssi0, b.n, b.floor_loss, b.sigma]
                       for b in (model.for_band(str(t) or None) for t in LINK_BANDS.tolist())])

    def keep(ap: npt.NDArray[np.int64], band: npt.NDArray[np.int64], dist: FloatArray,
             floors: FloatArray) -> npt.NDArray[np.bool_]:
        r0, n, f, sig = params[band].T
        loudest = r0 + tx[ap] - 10.0 * n * np.log10(np.maximum(dist, 1.0)) - f * floors
        out: npt.NDArray[np.bool_] = loudest > cutoff - CENSORED_SIGMAS * sig
        return out

    return keep


def transmit_offsets(links: Links, model: PropagationModel, n_aps: int) -> tuple[FloatArray, FloatArray]:
    """Each AP's transmit offset (dB) over ``model`` and its standard error, by censored maximum likelihood.

    Every AP's offset is its own one-parameter problem (the model is fixed),
    convex in the offset, so all are solved at once by Newton steps.
    """
    from scipy.special import log_ndtr

    if n_aps == 0:
        return np.zeros(0), np.zeros(0)
    heard = links.heard
    if not heard.any():
        return np.zeros(n_aps), np.full(n_aps, TX_PRIOR_DB)
    cutoff = detection_cutoff(links)
    mu = np.empty(len(links))
    sig = np.empty(len(links))
    walls = links.walls if links.kind_walls is None else links.kind_walls  # per kind, where counted
    for band in np.unique(links.band).tolist():
        rows = links.band == band
        mu[rows] = model.rssi(links.dist[rows], walls[rows], links.floors[rows], band or None)
        sig[rows] = model.for_band(band or None).sigma
    ap_h, ap_c = links.ap[heard], links.ap[~heard]
    y, mu_h, s_h = links.rssi[heard], mu[heard], sig[heard]
    mu_c, s_c = mu[~heard], sig[~heard]
    # The heard links' part is quadratic: its sums once.
    prec_h = np.bincount(ap_h, weights=1.0 / s_h ** 2, minlength=n_aps)
    pull_h = np.bincount(ap_h, weights=(y - mu_h) / s_h ** 2, minlength=n_aps)
    o = np.zeros(n_aps)
    h = np.ones(n_aps)
    for _ in range(NEWTON_STEPS):
        z = (cutoff - mu_c - o[ap_c]) / s_c
        ratio = np.exp(-0.5 * z * z - 0.5 * math.log(2 * math.pi) - log_ndtr(z))  # phi(z) / Phi(z)
        g = prec_h * o - pull_h + np.bincount(ap_c, weights=ratio / s_c, minlength=n_aps) + o / TX_PRIOR_DB ** 2
        h = (prec_h + np.bincount(ap_c, weights=ratio * (z + ratio) / s_c ** 2, minlength=n_aps)
             + 1.0 / TX_PRIOR_DB ** 2).astype(np.float64)
        step = np.clip(g / h, -MAX_STEP_DB, MAX_STEP_DB)
        o = np.clip(o - step, -TX_BOUND_DB, TX_BOUND_DB)
        if np.max(np.abs(step)) < NEWTON_TOL_DB:
            break
    return o, 1.0 / np.sqrt(h)
