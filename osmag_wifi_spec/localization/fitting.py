"""Fit the propagation model to a survey, given access points of known position.

Three fits, per band (2.4 and 5 GHz) where the survey has enough links on it:

* **two-stage**, the paper's: RSSI0 and n by least squares on line-of-sight
  links (no wall, same level), then one mean wall loss W on the walled links
  with RSSI0 and n fixed, and (beyond the paper) a floor loss F on the links
  between levels;
* **robust**: RSSI0, n, W and F all at once by robust least squares
  (``scipy.optimize.least_squares``, soft L1) on the links heard, W and F
  shared between bands where one band has too few walled or cross-level links;
* **censored**: the same parameters and the residual sigma by maximum
  likelihood, with the links *not* heard as censored observations ("weaker
  than the cut-off", a Tobit model; the cut-off is estimated from the weakest
  readings).  A survey hears an AP only above the receiver's sensitivity, so
  far links are heard only when shadowing favours them; fitting the heard ones
  alone flattens n.  This is the fit stored by default.

Every wall crossed counts.  The censored fit also tries a loss of its own
for each kind of wall (:data:`~osmag_wifi_spec.model.walls.WALL_KINDS`:
``outline`` walls against ``inner`` ones) and keeps it only where it
improves a held-out fit (:func:`choose_wall_kinds`); the other two fits keep
one loss for every wall.  A link is one survey position and one known AP on
one band: its strongest reading over the AP's BSSIDs on that band.  An AP
node may list one radio only: its other radio is found in the survey by the
grouping rule (:func:`~.grouping.sibling_radios`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from osmag_wifi_spec.defaults import FitMethod
from osmag_wifi_spec.errors import InsufficientDataError, OsmAgFitError
from osmag_wifi_spec.localization.grouping import APIndex, sibling_radios
from osmag_wifi_spec.localization.links import DEFAULT_RX_HEIGHT_M, LinkGeometry, ap_height
from osmag_wifi_spec.localization.propagation import MIN_DISTANCE_M, BandModel, PropagationModel
from osmag_wifi_spec.localization.readings import SurveyReadings
from osmag_wifi_spec.localization.splits import checkerboard
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.walls import WALL_KINDS, WallMap, build_walls
from osmag_wifi_spec.model.wifi import AccessPoint, in_frame

FloatArray = npt.NDArray[np.float64]

#: A band gets its own RSSI0 and n with this many links, its own W / F with this many walled / cross-level links.
MIN_BAND_LINKS = 50
MIN_TERM_LINKS = 30
#: Scale of the soft-L1 loss (dB): residuals beyond it count less and less.
F_SCALE_DB = 4.0
#: Transmit offsets (dB) have a zero-mean normal prior this wide, and stay within the bound.
TX_PRIOR_DB = 5.0
TX_BOUND_DB = 20.0
#: Percentile of the heard readings taken as the receiver's detection floor (links not heard lie below it).
CUTOFF_PERCENTILE = 0.5
#: The held-out test of a kind of wall splits the survey into a checkerboard of squares this big (m), per level.
HOLDOUT_BLOCK_M = 10.0
#: A kind of wall keeps a loss of its own when it raises the held-out log-likelihood in each half, and its gain
#: per square of the checkerboard is this many standard errors above zero.
KEEP_T = 2.0


@dataclass
class Links:
    """Survey links to known APs, as parallel arrays."""

    fingerprint: npt.NDArray[np.int64]
    ap: npt.NDArray[np.int64]
    band: npt.NDArray[np.str_]
    #: Strongest reading (dBm); NaN for a link not heard.
    rssi: FloatArray
    dist: FloatArray
    walls: FloatArray
    floors: FloatArray
    #: (N, kinds) walls of each kind of WALL_KINDS crossed (their sum is ``walls``); None where not counted.
    kind_walls: FloatArray | None = None

    def __len__(self) -> int:
        return len(self.rssi)

    @property
    def heard(self) -> npt.NDArray[np.bool_]:
        """Links with a reading (the others are censored: weaker than the cut-off)."""
        out: npt.NDArray[np.bool_] = np.isfinite(self.rssi)
        return out

    def select(self, mask: npt.NDArray[np.bool_]) -> Links:
        """The links where ``mask`` is true."""
        return Links(self.fingerprint[mask], self.ap[mask], self.band[mask], self.rssi[mask], self.dist[mask],
                     self.walls[mask], self.floors[mask], None if self.kind_walls is None else self.kind_walls[mask])

    def of_kind(self, kind: str) -> FloatArray:
        """Walls of ``kind`` each link crosses (none where kinds were not counted)."""
        if self.kind_walls is None:
            return np.zeros(len(self))
        out: FloatArray = self.kind_walls[:, WALL_KINDS.index(kind)]
        return out


def survey_links(
    survey: OsmAgMap, aps: list[AccessPoint], walls: WallMap | None = None
) -> Links:
    """Every (fingerprint, known AP, band) link of the survey with its geometry.

    AP positions are taken from their lat/lon in the survey's frame (the APs'
    file may have another root node); APs without a level have no links.
    """
    walls = walls if walls is not None else build_walls(survey)
    aps = in_frame(aps, survey.require_frame())
    readings = SurveyReadings.of(survey.fingerprints)
    owner = ap_owner(aps, readings)
    ap_xy = np.array([[a.x, a.y] for a in aps]).reshape(-1, 2)
    ap_lv = np.array([a.level or 0 for a in aps], dtype=np.int64)
    ap_z = np.array([survey.elevation(int(lv)) + ap_height(a.tags) for lv, a in zip(ap_lv, aps, strict=True)])
    return links_of(survey, walls, readings, owner, ap_xy, ap_lv, ap_z)


def ap_owner(aps: list[AccessPoint], readings: SurveyReadings) -> npt.NDArray[np.int64]:
    """Per BSSID of ``readings``, the index of the AP of ``aps`` it belongs to, or -1 (APs without a level: -1)."""
    index = APIndex(aps, sibling_radios(aps, readings))
    owner = np.array([-1 if (i := index.lookup(b)) is None else i for b in readings.bssids], dtype=np.int64)
    owner[np.isin(owner, [i for i, a in enumerate(aps) if a.level is None])] = -1  # nowhere to put them
    return owner


#: Decides which links not heard to keep, from their (AP, band index, 3-D distance, floors), before walls are counted.
CensoredFilter = Callable[[npt.NDArray[np.int64], npt.NDArray[np.int64], FloatArray, FloatArray],
                          npt.NDArray[np.bool_]]


def links_of(survey: OsmAgMap, walls: WallMap, readings: SurveyReadings, owner: npt.NDArray[np.int64],
             ap_xy: FloatArray, ap_lv: npt.NDArray[np.int64], ap_z: FloatArray,
             keep_censored: CensoredFilter | None = None) -> Links:
    """The links of APs at ``ap_xy`` on ``ap_lv`` (``ap_z`` high), BSSID ``b`` belonging to AP ``owner[b]``.

    Heard links are each (fingerprint, AP, band)'s strongest reading; the links
    not heard are every (fingerprint that heard something, AP, band the AP is
    heard on somewhere) left, or those of them ``keep_censored`` keeps (band
    index into :data:`LINK_BANDS`).
    """
    who, fp_i, band_i, rssi_i = readings.strongest(owner, default_band="")
    heard = band_i != ""
    if not heard.any():
        return Links(*(np.zeros(0, dtype=t) for t in (np.int64, np.int64, "<U3", float, float, float, float)))
    who, fp_i, rssi_i = who[heard], fp_i[heard], rssi_i[heard]
    b_i = np.searchsorted(LINK_BANDS, band_i[heard])
    fps = survey.fingerprints
    # Per fingerprint once, then per link by index (links outnumber fingerprints a hundredfold).
    fp_xy = np.array([[f.x, f.y] for f in fps]).reshape(-1, 2)
    fp_lv = np.array([f.level if f.level is not None else 0 for f in fps], dtype=np.int64)
    elevation = {int(v): survey.elevation(int(v)) for v in np.unique(fp_lv[np.unique(fp_i)])}
    fp_z = np.array([elevation.get(int(v), 0.0) for v in fp_lv]) + DEFAULT_RX_HEIGHT_M

    def audible(f: npt.NDArray[np.int64], a: npt.NDArray[np.int64], b: npt.NDArray[np.int64]
                ) -> npt.NDArray[np.bool_]:
        assert keep_censored is not None
        horiz = np.hypot(*(fp_xy[f] - ap_xy[a]).T)
        return keep_censored(a, b, np.sqrt(horiz ** 2 + (fp_z[f] - ap_z[a]) ** 2),
                             np.abs(fp_lv[f] - ap_lv[a]).astype(float))

    m_fp, m_ap, m_b = _not_heard(fp_i, who, b_i, int(ap_xy.shape[0]), audible if keep_censored else None)
    fp_all = np.concatenate([fp_i, m_fp])
    ap_all = np.concatenate([who, m_ap])
    band = LINK_BANDS[np.concatenate([b_i, m_b])]
    rssi = np.concatenate([rssi_i, np.full(len(m_fp), math.nan)])
    # Walls per kind where the map has walls of more than one kind (their sum: every wall, as counted alone).
    kinds = any(bool((lw.kind != 0).any()) for lw in walls.levels.values())
    geometry = LinkGeometry(survey, walls, ap_xy, ap_lv, ap_z, kinds=kinds)
    dist, _, n_walls, floors = geometry.links(ap_all, fp_xy[fp_all], fp_lv[fp_all], fp_z[fp_all])
    by_kind = n_walls if kinds else None
    if by_kind is not None:
        n_walls = by_kind.sum(axis=1)
    return Links(fp_all, ap_all, band.astype("<U3"), rssi, dist, n_walls, floors, by_kind)


def _not_heard(fp_i: npt.NDArray[np.int64], who: npt.NDArray[np.int64], b_i: npt.NDArray[np.int64], n_ap: int,
               keep: Callable[[npt.NDArray[np.int64], npt.NDArray[np.int64], npt.NDArray[np.int64]],
                              npt.NDArray[np.bool_]] | None
               ) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """(fingerprint, AP, band index) of the links not heard, those ``keep`` keeps of them.

    They are the product of the fingerprints and the (AP, band) pairs heard, less the heard.
    """
    n_b = len(LINK_BANDS)
    key = (fp_i * n_ap + who) * n_b + b_i
    ap_band = np.unique(who * n_b + b_i)
    every = (np.unique(fp_i)[:, None] * n_ap * n_b + ap_band[None, :]).ravel()
    missing = every[~np.isin(every, key)]
    m_fp, m_rest = np.divmod(missing, n_ap * n_b)
    m_ap, m_b = np.divmod(m_rest, n_b)
    if keep is not None and len(missing):
        kept = keep(m_fp, m_ap, m_b)
        return m_fp[kept], m_ap[kept], m_b[kept]
    return m_fp, m_ap, m_b


#: Band tokens of links, sorted (a link's band index points here).
LINK_BANDS = np.array(["", "2G4", "5G", "6G"])


def _band_codes(band: npt.NDArray[np.str_]) -> tuple[list[str], npt.NDArray[np.intp]]:
    """The distinct band tokens of ``band``, sorted, and each link's index into them."""
    token = np.searchsorted(LINK_BANDS, band)
    if len(band) and not (LINK_BANDS[np.minimum(token, len(LINK_BANDS) - 1)] == band).all():
        names, inverse = np.unique(band, return_inverse=True)
        return [str(b) for b in names.tolist()], inverse.ravel()
    present = np.flatnonzero(np.bincount(token, minlength=len(LINK_BANDS)))
    remap = np.zeros(len(LINK_BANDS), dtype=np.intp)
    remap[present] = np.arange(len(present))
    return [str(LINK_BANDS[t]) for t in present.tolist()], remap[token]


@dataclass
class BandFit:
    """Fitted parameters of one band, with standard errors (NaN where not estimated)."""

    band: str
    links: int
    rssi0: float
    n: float
    wall_loss: float
    floor_loss: float
    sigma: float
    se: dict[str, float] = field(default_factory=dict)
    #: Parameters a joint fit left at a bound of its search: the survey does not determine them.
    at_bound: tuple[str, ...] = ()
    #: Kinds of wall with a loss of their own (dB per wall; ``wall_loss`` is then the other walls'); their
    #: standard errors are in ``se`` as ``wall_loss:<kind>``.
    kind_loss: dict[str, float] = field(default_factory=dict)

    def band_model(self) -> BandModel:
        """The fit as model parameters (a loss not estimated counts as none)."""
        def loss(v: float) -> float:
            return max(v, 0.0) if math.isfinite(v) else 0.0

        return BandModel(self.rssi0, self.n, loss(self.wall_loss), loss(self.floor_loss),
                         max(self.sigma, 0.5) if math.isfinite(self.sigma) else 6.0,
                         kind_loss=tuple(sorted((k, loss(v)) for k, v in self.kind_loss.items())))

    def to_json(self) -> dict[str, object]:
        """The fit as ``fit-model --format json`` prints it."""
        out: dict[str, object] = {
            "links": self.links, "RSSI0": _r(self.rssi0), "n": _r(self.n), "wall_loss": _r(self.wall_loss),
            "floor_loss": _r(self.floor_loss), "sigma": _r(self.sigma),
            "se": {k: _r(v) for k, v in self.se.items()}, "at_bound": list(self.at_bound)}
        if self.kind_loss:
            out["wall_loss_by_kind"] = {k: _r(v) for k, v in sorted(self.kind_loss.items())}
        return out


@dataclass
class FitResult:
    """The fits of one survey, per band."""

    fits: dict[FitMethod, dict[str, BandFit]]
    links: int
    los_links: int
    walled_links: int
    floor_links: int
    censored_links: int = 0
    #: The kinds of wall the censored fit tried a loss of its own for, kept or not.
    wall_kinds: list[WallKindTrial] = field(default_factory=list)

    def model(self, method: FitMethod = FitMethod.censored) -> PropagationModel:
        """One fit as a propagation model (every wall counts); the all-band values are the largest band's.

        The censored fit needs links not heard; without any, the robust fit stands in.
        """
        fits = self.stored(method)
        main = max(fits.values(), key=lambda b: b.links)
        return PropagationModel(main.band_model(), {b: f.band_model() for b, f in fits.items()}, source="map",
                                links=self.links)

    def stored(self, method: FitMethod) -> dict[str, BandFit]:
        """The per-band fits :meth:`model` turns into a model (the robust fit stands in for a censored one missing)."""
        return self.fits.get(method) or self.fits[FitMethod.robust]

    def method_tag(self, method: FitMethod) -> str:
        """The value of ``osmAG:WiFi:model:method`` for a stored fit."""
        if method is FitMethod.censored and method not in self.fits:
            method = FitMethod.robust
        return {FitMethod.censored: "joint-censored", FitMethod.robust: "joint-soft_l1",
                FitMethod.two_stage: "two-stage"}[method]

    def to_json(self) -> dict[str, object]:
        """The fits as ``fit-model --format json`` prints them."""
        return {"links": self.links, "los_links": self.los_links, "walled_links": self.walled_links,
                "floor_links": self.floor_links, "censored_links": self.censored_links,
                "wall_kinds": [t.to_json() for t in self.wall_kinds],
                **{m.value: {band: b.to_json() for band, b in sorted(f.items())} for m, f in self.fits.items()}}


def _param(name: str) -> str:
    """The kind of a design slot: RSSI0, n, wall_loss (of any kind of wall), floor_loss, log_sigma or tx."""
    if name.startswith("tx:"):
        return "tx"
    return "wall_loss" if "wall_loss" in name.split(":") else name.rsplit(":", 1)[-1]


def _r(v: float) -> float | None:
    return None if v is None or not math.isfinite(v) else round(float(v), 3)


def _robust_sigma(res: FloatArray) -> float:
    if len(res) == 0:
        return math.nan
    return float(1.4826 * np.median(np.abs(res - np.median(res))))


def fit_two_stage(links: Links) -> dict[str, BandFit]:
    """The paper's fit, per band: RSSI0, n on line-of-sight links; then W on walled links; then F across floors.

    Raises OsmAgFitError (a ValueError) when no band has three line-of-sight links.
    """
    out = {}
    heard = links.select(links.heard)
    bands = sorted(set(heard.band.tolist()))
    # Bands with enough links, as for the joint fits; if none has, every band.
    enough = [b for b in bands if (heard.band == b).sum() >= MIN_BAND_LINKS] or bands
    for band in enough:
        fit = _two_stage(heard.select(heard.band == band), band)
        if fit is not None:
            out[band] = fit
    if not out:
        raise OsmAgFitError("fewer than 3 line-of-sight links on every band: too few to fit RSSI0 and n")
    return out


def _two_stage(links: Links, band: str) -> BandFit | None:
    logd = np.log10(np.maximum(links.dist, MIN_DISTANCE_M))
    los = (links.walls == 0) & (links.floors == 0)
    if los.sum() < 3:
        return None
    a = np.column_stack([np.ones(los.sum()), -10.0 * logd[los]])
    (rssi0, n), *_ = np.linalg.lstsq(a, links.rssi[los], rcond=None)
    lost = rssi0 - 10.0 * n * logd - links.rssi  # what walls and floors took
    walled = (links.walls > 0) & (links.floors == 0)
    wall = _through_origin(links.walls[walled], lost[walled])
    cross = links.floors > 0
    floor = _through_origin(links.floors[cross], (lost - np.nan_to_num(wall) * links.walls)[cross])
    pred = rssi0 - 10.0 * n * logd - np.nan_to_num(wall) * links.walls - np.nan_to_num(floor) * links.floors
    return BandFit(band, len(links), float(rssi0), float(n), wall, floor, _robust_sigma(links.rssi - pred))


def _through_origin(x: FloatArray, y: FloatArray) -> float:
    """Least-squares slope of y = b x (NaN without data)."""
    return float((x * y).sum() / (x * x).sum()) if len(x) and (x * x).sum() > 0 else math.nan


class _Design:
    """Which parameter each link uses: RSSI0, n, sigma per band; W, F (and W of each of ``kinds``) per band or shared.

    With ``kinds``, ``wall_loss`` is the loss of the walls of no kind given, and each kind's walls have a
    loss of their own (``<band>:wall_loss:<kind>``, or ``wall_loss:<kind>`` shared by the bands).
    """

    def __init__(self, links: Links, tx_aps: int = 0, kinds: tuple[str, ...] = ()) -> None:
        heard = links.heard
        tokens, token = _band_codes(links.band)

        def per_band(mask: npt.NDArray[np.bool_]) -> dict[str, int]:
            counts = np.bincount(token[mask], minlength=len(tokens))
            return {t: int(c) for t, c in zip(tokens, counts.tolist(), strict=True)}

        heard_n = per_band(heard)
        bands = [b for b in tokens if heard_n[b] >= MIN_BAND_LINKS]
        self.bands = bands or [b for b in tokens if heard_n[b]]
        self.names: list[str] = []
        walled, cross = per_band(heard & (links.walls > 0)), per_band(heard & (links.floors > 0))
        own_w = {b for b in self.bands if walled[b] >= MIN_TERM_LINKS}
        own_f = {b for b in self.bands if cross[b] >= MIN_TERM_LINKS}
        r0 = {b: self._slot(f"{b}:RSSI0") for b in self.bands}
        n = {b: self._slot(f"{b}:n") for b in self.bands}
        shared_w = self._slot("wall_loss") if len(own_w) < len(self.bands) else -1
        shared_f = self._slot("floor_loss") if len(own_f) < len(self.bands) else -1
        w = {b: self._slot(f"{b}:wall_loss") if b in own_w else shared_w for b in self.bands}
        f = {b: self._slot(f"{b}:floor_loss") if b in own_f else shared_f for b in self.bands}
        sig = {b: self._slot(f"{b}:log_sigma") for b in self.bands}
        kind_slots = []
        for kind in kinds:
            crossing = per_band(heard & (links.of_kind(kind) > 0))
            own = {b for b in self.bands if crossing[b] >= MIN_TERM_LINKS}
            shared = self._slot(f"wall_loss:{kind}") if len(own) < len(self.bands) else -1
            kind_slots.append({b: self._slot(f"{b}:wall_loss:{kind}") if b in own else shared for b in self.bands})
        used = [tokens.index(b) for b in self.bands]
        self.keep = np.isin(token, used)
        remap = np.full(len(tokens), -1, dtype=np.intp)
        remap[used] = np.arange(len(used))
        #: Per link, its band's index in self.bands; the slot of each term per band (per link on demand:
        #: a large survey's links are many).
        self.code = remap[token if self.keep.all() else token[self.keep]]

        def table(slots: dict[str, int]) -> npt.NDArray[np.int64]:
            return np.array([slots[b] for b in self.bands], dtype=np.int64)

        self._r0, self._n, self._w, self._f, self._s = (table(x) for x in (r0, n, w, f, sig))
        # The wall terms' regressors: the walls of no kind fitted, then each kind's walls.
        kept = links if self.keep.all() else links.select(self.keep)
        self.kinds = kinds
        self.kind_name = {k: {b: self.names[slots[b]] for b in self.bands} for k, slots in zip(kinds, kind_slots,
                                                                                                 strict=True)}
        x_kind = [kept.of_kind(k) for k in kinds]
        self.x_w = kept.walls - np.sum(x_kind, axis=0) if kinds else kept.walls
        self._kind_terms = [(table(slots), x) for slots, x in zip(kind_slots, x_kind, strict=True)]
        # A transmit offset per AP (dB, all bands), where asked for: "tx:<AP index>".
        self.tx0 = len(self.names)
        self.names += [f"tx:{a}" for a in range(tx_aps)]
        self.tx_aps = tx_aps
        self.ap = kept.ap
        self.wall_name = {b: self.names[w[b]] for b in self.bands}
        self.floor_name = {b: self.names[f[b]] for b in self.bands}

    def _slot(self, name: str) -> int:
        self.names.append(name)
        return len(self.names) - 1

    def _per_link(self, table: npt.NDArray[np.int64]) -> npt.NDArray[np.int64]:
        """Each link's slot from ``table``, a slot per band."""
        return table[self.code]

    def sigma_slot(self, rows: npt.NDArray[np.int64]) -> npt.NDArray[np.int64]:
        """The log-sigma slot of each of ``rows``."""
        return self._s[self.code[rows]]

    def cell(self) -> npt.NDArray[np.int64]:
        """Per link, its cell: the links of one band (and AP, with offsets) share every parameter."""
        out: npt.NDArray[np.int64] = (self.code * self.tx_aps + self.ap if self.tx_aps else self.code).astype(np.int64)
        return out

    def columns(self, lk: Links, logd: FloatArray) -> list[tuple[npt.NDArray[np.int64], FloatArray]]:
        """(slot per link, derivative of the mean in that slot) of every term of the mean."""
        slot = self._per_link
        cols = [(slot(self._r0), np.ones(len(lk))), (slot(self._n), -10.0 * logd), (slot(self._w), -self.x_w),
                (slot(self._f), -lk.floors)]
        cols += [(slot(table), -x) for table, x in self._kind_terms]
        if self.tx_aps:
            cols.append((self.tx0 + self.ap, np.ones(len(lk))))
        return cols

    def bounds(self) -> tuple[FloatArray, FloatArray]:
        table = {"RSSI0": (-100.0, 20.0), "n": (0.5, 8.0), "wall_loss": (0.0, 40.0), "floor_loss": (0.0, 60.0),
                 "log_sigma": (math.log(0.5), math.log(30.0)), "tx": (-TX_BOUND_DB, TX_BOUND_DB)}
        lo = np.array([table[_param(n)][0] for n in self.names])
        hi = np.array([table[_param(n)][1] for n in self.names])
        return lo, hi

    def start(self, guess: dict[str, BandFit]) -> FloatArray:
        """Starting values: the two-stage fit where it has them."""
        default = {"RSSI0": -35.0, "n": 2.5, "wall_loss": 5.0, "floor_loss": 15.0, "log_sigma": math.log(6.0)}

        def value(name: str) -> float:
            if _param(name) == "wall_loss" and not name.endswith(":wall_loss") and name != "wall_loss":
                name = name.rsplit(":", 1)[0]  # a kind's loss starts at every wall's
            band, _, param = name.rpartition(":")
            g = guess.get(band) or (next(iter(guess.values())) if guess else None)
            v = {"RSSI0": g.rssi0, "n": g.n, "wall_loss": g.wall_loss, "floor_loss": g.floor_loss,
                 "log_sigma": math.log(g.sigma) if g.sigma > 0 else math.nan}[param] if g else math.nan
            return v if math.isfinite(v) else default[param]

        lo, hi = self.bounds()
        out: FloatArray = np.clip(np.array([0.0 if n.startswith("tx:") else value(n) for n in self.names]),
                                  lo + 1e-6, hi - 1e-6)
        return out

    def mean(self, theta: FloatArray, logd: FloatArray, links: Links) -> FloatArray:
        """Model RSSI of each link."""
        per_link = [theta[t][self.code] for t in (self._r0, self._n, self._w, self._f)]
        out: FloatArray = (per_link[0] - 10.0 * per_link[1] * logd - per_link[2] * self.x_w
                           - per_link[3] * links.floors)
        for table, x in self._kind_terms:
            out = out - theta[table][self.code] * x
        if self.tx_aps:
            out = out + theta[self.tx0 + self.ap]
        return out

    def pinned(self, theta: FloatArray) -> set[str]:
        """Names of the parameters at a bound of the search."""
        lo, hi = self.bounds()
        # A loss of 0 is physics, not the search's limit: only the other bounds mean "undetermined".
        near = [(v - a, b - v) for v, a, b in zip(theta.tolist(), lo.tolist(), hi.tolist(), strict=True)]
        return {n for n, v, (below, above) in zip(self.names, theta.tolist(), near, strict=True)
                if min(above, math.inf if _param(n).endswith("_loss") else below) <= 1e-6 * max(1.0, abs(v))}

    def band_fits(self, theta: FloatArray, se: FloatArray, links: Links) -> dict[str, BandFit]:
        value = dict(zip(self.names, theta.tolist(), strict=True))
        err = dict(zip(self.names, se.tolist(), strict=True))
        pinned = self.pinned(theta)
        out = {}
        for b in self.bands:
            w, f = self.wall_name[b], self.floor_name[b]
            slots = {"RSSI0": f"{b}:RSSI0", "n": f"{b}:n", "wall_loss": w, "floor_loss": f}
            slots.update({f"wall_loss:{k}": self.kind_name[k][b] for k in self.kinds})
            out[b] = BandFit(
                b, int(((links.band == b) & links.heard).sum()), value[f"{b}:RSSI0"], value[f"{b}:n"], value[w],
                value[f], math.exp(value[f"{b}:log_sigma"]),
                se={p: err[slot] for p, slot in slots.items()},
                at_bound=tuple(p for p, slot in slots.items() if slot in pinned),
                kind_loss={k: value[self.kind_name[k][b]] for k in self.kinds},
            )
        return out


def fit_robust(links: Links, guess: dict[str, BandFit], *, f_scale: float = F_SCALE_DB) -> dict[str, BandFit]:
    """Joint robust least squares (soft L1) on the heard links, per band where the data supports it."""
    from scipy.optimize import least_squares  # slow to import; only fits need it

    lk = links.select(links.heard)
    design = _Design(lk)
    lk = lk.select(design.keep)
    logd = np.log10(np.maximum(lk.dist, MIN_DISTANCE_M))
    x0 = design.start(guess)
    lo, hi = design.bounds()
    free = np.array([not n.endswith("log_sigma") for n in design.names])

    def residuals(t: FloatArray) -> FloatArray:
        out: FloatArray = lk.rssi - design.mean(np.where(free, t, x0), logd, lk)
        return out

    fit = least_squares(residuals, x0, bounds=(lo, hi), loss="soft_l1", f_scale=f_scale)
    theta = fit.x.copy()
    for b in design.bands:
        theta[design.names.index(f"{b}:log_sigma")] = math.log(max(_robust_sigma(fit.fun[lk.band == b]), 0.5))
    s = _robust_sigma(fit.fun)
    jac = fit.jac[:, free]
    se = np.full(len(theta), math.nan)
    try:
        se[free] = np.sqrt(np.clip(np.diag(s * s * np.linalg.inv(jac.T @ jac)), 0.0, None))
    except np.linalg.LinAlgError:
        pass
    return design.band_fits(theta, se, lk)


def fit_censored(links: Links, guess: dict[str, BandFit]) -> dict[str, BandFit]:
    """Joint maximum likelihood with the links not heard as censored ones (Tobit), per band.

    The cut-off is the 0.5th percentile of the heard readings.
    """
    return censored_fit(links, guess).bands


@dataclass
class CensoredFit:
    """A censored fit: per band, and where asked for each AP's transmit offset (dB, zero mean) with its error."""

    bands: dict[str, BandFit]
    tx_offset: FloatArray
    tx_se: FloatArray
    #: Negative log-likelihood at the optimum per link heard (links not heard that add nothing may be left out
    #: without changing it), and the optimiser's iterations.
    loss: float
    iterations: int
    theta: FloatArray
    names: list[str]


def censored_fit(links: Links, guess: dict[str, BandFit], *, tx_aps: int = 0,
                 start: FloatArray | None = None, standard_errors: bool = True,
                 kinds: tuple[str, ...] = (), cutoff: float | None = None) -> CensoredFit:
    """:func:`fit_censored`, with a transmit offset for each of ``tx_aps`` APs (``links.ap`` indexes them).

    The offsets have a zero-mean prior (:data:`TX_PRIOR_DB`) and are then
    shifted to zero mean, their mean going into each band's RSSI0: RSSI0 is
    the mean AP's.  ``start`` is a previous fit's ``theta`` to start from.
    Each of ``kinds`` (of :data:`~osmag_wifi_spec.model.walls.WALL_KINDS`)
    gets a wall loss of its own.  ``cutoff`` (dBm) is the detection floor,
    found from the heard readings unless given.
    """
    from scipy.optimize import minimize  # slow to import; only fits need it

    design = _Design(links, tx_aps, kinds)
    lk = links if design.keep.all() else links.select(design.keep)  # no copy of a large survey's links
    heard = lk.heard
    logd = np.log10(np.maximum(lk.dist, MIN_DISTANCE_M))
    cutoff = detection_cutoff(lk) if cutoff is None else cutoff
    x0 = start if start is not None and len(start) == len(design.names) else design.start(guess)
    lo, hi = design.bounds()
    cells = _Cells(design, lk, logd, cutoff)
    tx = slice(design.tx0, len(design.names))

    def nll(theta: FloatArray) -> tuple[float, FloatArray]:
        total, g = cells.nll(theta)
        # The offsets' prior: the gauge that defines RSSI0.
        total += 0.5 * float(np.sum(theta[tx] ** 2)) / TX_PRIOR_DB ** 2
        g[tx] += theta[tx] / TX_PRIOR_DB ** 2
        return total, g

    def hessian(theta: FloatArray) -> FloatArray:
        h = cells.curvature(theta)
        h[tx, tx] += np.eye(len(design.names) - design.tx0) / TX_PRIOR_DB ** 2
        return h

    if tx_aps:
        # Many offsets, each tied to RSSI0: Newton's method with the exact curvature converges
        # in a few steps where a quasi-Newton one takes hundreds.
        x, loss, iterations, curvature = _newton(nll, hessian, x0, lo, hi)
        se = _gauge_se(curvature, design) if standard_errors else np.full(len(x0), math.nan)
    else:
        fit = minimize(nll, x0, jac=True, method="L-BFGS-B", bounds=list(zip(lo, hi, strict=True)))
        x, loss, iterations = fit.x, float(fit.fun), int(fit.nit)
        se = _numeric_se(lambda t: nll(t)[1], x) if standard_errors else np.full(len(x), math.nan)
    theta = x.copy()
    offsets = theta[tx].copy()
    if tx_aps:
        shift = float(offsets.mean())
        offsets -= shift
        for b in design.bands:
            theta[design.names.index(f"{b}:RSSI0")] += shift
    return CensoredFit(design.band_fits(theta, se, lk), offsets, se[tx].copy(), loss / max(int(heard.sum()), 1),
                       iterations, x, design.names)


def detection_cutoff(links: Links) -> float:
    """The detection floor (dBm) the censored fit assumes: the :data:`CUTOFF_PERCENTILE` of the heard readings."""
    return float(np.percentile(links.rssi[links.heard], CUTOFF_PERCENTILE))


class _Cells:
    """A censored fit's links grouped in cells: heard or not, band and AP.

    Every term of the mean has one parameter per cell (RSSI0, n, the losses
    and sigma per band, the offset per AP), so the likelihood's gradient and
    curvature are sums over each cell's links: one dense product a cell, not
    a scatter per link and term.  The links are kept in cell order, the heard
    ones first.
    """

    def __init__(self, design: _Design, lk: Links, logd: FloatArray, cutoff: float) -> None:
        from scipy.special import log_ndtr

        self._log_ndtr = log_ndtr
        self.cutoff = cutoff
        self.k = len(design.names)
        cols = design.columns(lk, logd)
        heard = lk.heard
        cell = design.cell()
        key = np.where(heard, 0, int(cell.max(initial=0)) + 1) + cell
        # A radix sort where the keys fit 16 bits (a few hundred APs).
        order = np.argsort(key.astype(np.int16) if key.max(initial=0) < 2 ** 15 else key, kind="stable")
        key = key[order]
        starts = np.flatnonzero(np.r_[True, key[1:] != key[:-1]]) if len(key) else np.zeros(0, dtype=np.int64)
        self.starts = starts
        self.counts = np.diff(np.r_[starts, len(key)])
        first = order[starts]
        #: Per cell, the parameter of each term, and of sigma; per term, each link's derivative of the mean.
        self.slots = np.column_stack([ix[first] for ix, _ in cols]).astype(np.int64)
        self.sigma_slot = design.sigma_slot(first)
        self.x = np.empty((len(cols), len(key)))
        for t, (_, v) in enumerate(cols):
            np.take(v, order, out=self.x[t])
        self.heard = int(heard.sum())
        self.rssi = np.take(lk.rssi, order[: self.heard])
        self._last: tuple[bytes, tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]] | None = None

    def _mean(self, theta: FloatArray) -> FloatArray:
        coef = theta[self.slots]
        out = np.empty(self.x.shape[1])
        for c, (a, n) in enumerate(zip(self.starts.tolist(), self.counts.tolist(), strict=True)):
            np.dot(coef[c], self.x[:, a:a + n], out=out[a:a + n])
        return out

    def _sigma(self, theta: FloatArray) -> FloatArray:
        out: FloatArray = np.repeat(np.exp(theta[self.sigma_slot]), self.counts)
        return out

    def _per_cell(self, values: FloatArray) -> FloatArray:
        """Sums over each cell's links of ``values`` times each term's derivative: (cells, terms)."""
        out = np.empty((len(self.starts), len(self.x)))
        for c, (a, n) in enumerate(zip(self.starts.tolist(), self.counts.tolist(), strict=True)):
            np.dot(self.x[:, a:a + n], values[a:a + n], out=out[c])
        return out

    def _scatter(self, per_term: FloatArray, per_sigma: FloatArray) -> FloatArray:
        g: FloatArray = np.bincount(self.slots.ravel(), weights=per_term.ravel(), minlength=self.k).astype(float)
        g += np.bincount(self.sigma_slot, weights=per_sigma, minlength=self.k)
        return g

    def _terms(self, theta: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        """Sigma per link, the heard links' residuals r, the others' z, log Phi(z) and phi(z) / Phi(z).

        Newton's method asks for the gradient and the curvature at the same point: the last is kept.
        """
        key = theta.tobytes()
        if self._last is not None and self._last[0] == key:
            return self._last[1]
        mu, sig = self._mean(theta), self._sigma(theta)
        h = self.heard
        r = (self.rssi - mu[:h]) / sig[:h]
        z = (self.cutoff - mu[h:]) / sig[h:]
        log_cdf = self._log_ndtr(z)
        ratio = np.exp(-0.5 * z * z - 0.5 * math.log(2 * math.pi) - log_cdf)
        out = (sig, r, z, log_cdf, ratio)
        self._last = (key, out)
        return out

    def nll(self, theta: FloatArray) -> tuple[float, FloatArray]:
        """Negative log-likelihood and its gradient (without the offsets' prior)."""
        if not self.x.shape[1]:
            return 0.0, np.zeros(self.k)
        sig, r, z, log_cdf, ratio = self._terms(theta)
        h = self.heard
        total = float(np.sum(np.log(sig[:h]) + 0.5 * r * r)) - float(np.sum(log_cdf))
        grad_mu = np.concatenate([-r / sig[:h], ratio / sig[h:]])
        grad_ls = np.add.reduceat(np.concatenate([1.0 - r * r, ratio * z]), self.starts)  # d/d log sigma
        return total, self._scatter(self._per_cell(grad_mu), grad_ls)

    def curvature(self, theta: FloatArray) -> FloatArray:
        """The likelihood's Hessian, less the cross terms of mean and sigma.

        The mean is linear in RSSI0, n, the losses and the offsets, so their
        block is X' diag(h) X with h the second derivative per link in its
        mean: per cell, a dense terms-by-terms product.
        """
        k = self.k
        out = np.zeros((k, k))
        if not self.x.shape[1]:
            return out
        sig, r, z, _, ratio = self._terms(theta)
        h = self.heard
        h_mu = np.concatenate([1.0 / sig[:h] ** 2, ratio * (z + ratio) / sig[h:] ** 2])
        h_ls = np.concatenate([2.0 * r * r, np.maximum(z * ratio * (z * (z + ratio) - 1.0), 0.0)])
        blocks = np.empty((len(self.starts), len(self.x), len(self.x)))
        for c, (a, n) in enumerate(zip(self.starts.tolist(), self.counts.tolist(), strict=True)):
            xc = self.x[:, a:a + n]
            np.dot(xc * h_mu[a:a + n], xc.T, out=blocks[c])
        np.add.at(out, (self.slots[:, :, None], self.slots[:, None, :]), blocks)
        out[np.diag_indices(k)] += np.bincount(self.sigma_slot, weights=np.add.reduceat(h_ls, self.starts),
                                               minlength=k)
        return out


def _newton(nll: Callable[[FloatArray], tuple[float, FloatArray]], hessian: Callable[[FloatArray], FloatArray],
            x0: FloatArray, lo: FloatArray, hi: FloatArray, *, max_iter: int = 60, tol: float = 1e-7
            ) -> tuple[FloatArray, float, int, FloatArray]:
    """Damped Newton steps kept inside [lo, hi], each halved until the loss falls.

    Returns the optimum, its loss, the iterations and the Hessian there.
    """
    x = np.clip(x0, lo, hi)
    f, g = nll(x)
    h = hessian(x)
    it = 0
    for it in range(1, max_iter + 1):  # noqa: B007 - the count is returned
        damp = 1e-6 * np.maximum(np.abs(np.diag(h)), 1e-9)
        try:
            step = -np.linalg.solve(h + np.diag(damp), g)
        except np.linalg.LinAlgError:
            step = -g / np.maximum(np.abs(np.diag(h)), 1e-9)
        t = 1.0
        while True:
            trial = np.clip(x + t * step, lo, hi)
            f_new, g_new = nll(trial)
            if f_new <= f or t < 1e-4:
                break
            t *= 0.5
        done = f - f_new <= tol * max(abs(f), 1.0)
        if f_new <= f:
            x, f, g = trial, f_new, g_new
            h = hessian(x)
        if done:
            break
    return x, float(f), it, h


def _gauge_se(hessian: FloatArray, design: _Design) -> FloatArray:
    """Standard errors of the parameters as reported: offsets less their mean, RSSI0s plus it."""
    k = len(hessian)
    # As in _numeric_se: a parameter no link informs has no curvature, and no error.
    live = np.abs(np.diag(hessian)) > 0
    cov = np.zeros((k, k))
    try:
        cov[np.ix_(live, live)] = np.linalg.inv(hessian[np.ix_(live, live)])
    except np.linalg.LinAlgError:
        return np.full(k, math.nan)
    # Each reported value is a linear map of the fitted ones: a row of g.
    g = np.eye(k)
    n_tx = k - design.tx0
    g[design.tx0:, design.tx0:] -= 1.0 / n_tx
    for b in design.bands:
        g[design.names.index(f"{b}:RSSI0"), design.tx0:] += 1.0 / n_tx
    out: FloatArray = np.sqrt(np.clip(np.einsum("ij,jk,ik->i", g, cov, g), 0.0, None))
    out[~live] = math.nan
    return out


def _numeric_se(grad: Callable[[FloatArray], FloatArray], theta: FloatArray) -> FloatArray:
    """Standard errors from the inverse of the Hessian of the negative log-likelihood."""
    k = len(theta)
    h = np.zeros((k, k))
    for i in range(k):
        step = 1e-4 * max(1.0, abs(theta[i]))
        up, down = theta.copy(), theta.copy()
        up[i] += step
        down[i] -= step
        h[:, i] = (grad(up) - grad(down)) / (2 * step)
    h = 0.5 * (h + h.T)
    # A parameter no link informs (a floor loss on a map of one level) has no curvature: it gets no error,
    # and leaves the others theirs.
    live = np.abs(np.diag(h)) > 0
    out: FloatArray = np.full(k, math.nan)
    try:
        out[live] = np.sqrt(np.clip(np.diag(np.linalg.inv(h[np.ix_(live, live)])), 0.0, None))
    except np.linalg.LinAlgError:
        pass
    return out


@dataclass
class WallKindTrial:
    """Whether a kind of wall got a loss of its own (:func:`choose_wall_kinds`)."""

    kind: str
    #: Links heard that cross at least one wall of the kind.
    links: int
    tried: bool
    kept: bool
    #: Held-out log-likelihood gained with the kind's own loss (nats): per half, and per held-out link heard.
    gain_nats: tuple[float, ...] = ()
    gain_per_link: float = math.nan
    #: The gain per square of the checkerboard, in standard errors over the squares, and the squares.
    gain_t: float = math.nan
    squares: int = 0
    why: str = ""

    def describe(self, bands: dict[str, BandFit]) -> str:
        """One line for ``fit-model``'s text report: the kind's losses if kept, else why it has none."""
        if not self.tried:
            return f"{self.kind} walls: not tried ({self.why}); one loss for every wall"
        gain = (" and ".join(f"{g:+.1f}" for g in self.gain_nats)
                + f" nats in the two halves, {self.gain_t:.1f} standard errors over {self.squares} squares")
        if not self.kept:
            return f"{self.kind} walls: tried and dropped, held-out log-likelihood {gain} (one loss for every wall)"
        losses = ", ".join(f"{_pm_text(b.kind_loss[self.kind], b.se.get('wall_loss:' + self.kind, math.nan))} dB "
                           f"({band}, other walls {b.wall_loss:.2f})"
                           for band, b in sorted(bands.items()) if self.kind in b.kind_loss)
        return (f"{self.kind} walls: a loss of their own, {losses}; kept for held-out log-likelihood {gain}, "
                f"over {self.links:,} links heard through them")

    def to_json(self) -> dict[str, object]:
        """The trial as ``fit-model --format json`` prints it."""
        return {"kind": self.kind, "links": self.links, "tried": self.tried, "kept": self.kept,
                "heldout_gain_nats": [_r(g) for g in self.gain_nats], "heldout_gain_per_link": _r(self.gain_per_link),
                "heldout_t": _r(self.gain_t), "squares": self.squares, "why": self.why}


def _pm_text(value: float, err: float) -> str:
    return f"{value:.2f}" + (f" ± {err:.2f}" if math.isfinite(err) else "")


def spatial_blocks(xy: FloatArray, level: npt.NDArray[np.int64], block_m: float = HOLDOUT_BLOCK_M
                   ) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """The square (``block_m``) each position lies in, as a number, and its half, 0 or 1, of a checkerboard.

    The checkerboard shifts by one square a level, so that the halves alternate up a building too.

    Examples
    --------
    >>> block, half = spatial_blocks(np.array([[1.0, 1], [11, 1], [11, 11], [2, 3]]), np.array([1, 1, 1, 1]))
    >>> half.tolist(), len(set(block.tolist()))
    ([1, 0, 1, 1], 3)
    """
    level = np.asarray(level, dtype=np.int64)
    cells, half = checkerboard(xy, block_m, 2, level)
    _, block = np.unique(np.column_stack([cells, level]), axis=0, return_inverse=True)
    return block.ravel().astype(np.int64), half


def survey_blocks(survey: OsmAgMap) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """:func:`spatial_blocks` of the survey's fingerprints (those without a level on level 0)."""
    fps = survey.fingerprints
    xy = np.array([[f.x, f.y] for f in fps]).reshape(-1, 2)
    return spatial_blocks(xy, np.array([f.level if f.level is not None else 0 for f in fps], dtype=np.int64))


def censored_nll(bands: dict[str, BandFit], tx_offset: FloatArray | None, links: Links, cutoff: float
                 ) -> FloatArray:
    """Negative log-likelihood of each of ``links`` under fitted ``bands`` (and APs' offsets), heard or censored.

    Links on bands without a fit get 0.
    """
    from scipy.special import log_ndtr

    out: FloatArray = np.zeros(len(links))
    on = np.isin(links.band, list(bands))
    lk = links if on.all() else links.select(on)
    names = sorted(bands)
    code = np.searchsorted(names, lk.band)
    table = np.array([[b.rssi0, b.n, b.wall_loss, b.floor_loss, b.sigma] for b in (bands[n] for n in names)])
    r0, n, w, f, sig = (table[code, j] for j in range(5))
    kinds = sorted({k for b in bands.values() for k in b.kind_loss})
    others = lk.walls - sum((lk.of_kind(k) for k in kinds), np.zeros(len(lk)))
    mu = r0 - 10.0 * n * np.log10(np.maximum(lk.dist, MIN_DISTANCE_M)) - w * others - f * lk.floors
    for k in kinds:
        w_k = np.array([bands[b].kind_loss.get(k, bands[b].wall_loss) for b in names])[code]
        mu = mu - w_k * lk.of_kind(k)
    if tx_offset is not None and len(tx_offset):
        mu = mu + tx_offset[lk.ap]
    heard = lk.heard
    terms = np.empty(len(lk))
    r = (lk.rssi[heard] - mu[heard]) / sig[heard]
    terms[heard] = np.log(sig[heard]) + 0.5 * r * r + 0.5 * math.log(2 * math.pi)
    terms[~heard] = -log_ndtr((cutoff - mu[~heard]) / sig[~heard])
    out[on] = terms
    return out


def choose_wall_kinds(links: Links, guess: dict[str, BandFit],
                      blocks: tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]], *, tx_aps: int = 0,
                      start: FloatArray | None = None) -> tuple[tuple[str, ...], list[WallKindTrial]]:
    """The kinds of wall that earn a loss of their own, and a trial of each kind that could have one.

    Each kind the survey supports (:data:`MIN_TERM_LINKS` heard links through
    its walls) is tried in turn: the censored fit with and without the kind's
    own loss on one half of the fingerprints, compared by the log-likelihood
    of the other half's links, heard and censored, both ways round.
    ``blocks`` gives each fingerprint's square and half
    (:func:`spatial_blocks`).  Shadowing is correlated in space, so links are
    not independent but squares nearly are: the kind is kept where it gains
    in both halves and the gain per square is positive by
    :data:`KEEP_T` standard errors over the squares.  Deterministic.
    ``start`` is the whole survey's fit without kinds (its ``theta``), where
    the halves' fits without kinds start.
    """
    from osmag_wifi_spec.localization.propagation import OWN_LOSS_KINDS

    kept: tuple[str, ...] = ()
    trials = []
    block = np.asarray(blocks[0])[links.fingerprint]
    half = np.asarray(blocks[1])[links.fingerprint]
    parts = [(links.select(half != h), links.select(half == h), block[half == h]) for h in (0, 1)]
    heard = links.heard
    for kind in OWN_LOSS_KINDS:
        crossing = heard & (links.of_kind(kind) > 0)
        support = int(crossing.sum())
        if support < MIN_TERM_LINKS:
            trials.append(WallKindTrial(kind, support, False, False,
                                        why=f"only {support} heard links cross a wall of this kind "
                                            f"(at least {MIN_TERM_LINKS} needed)"))
            continue
        if any(not (crossing & (half == h)).any() or not test.heard.any() or not train.heard.any()
               for h, (train, test, _) in enumerate(parts)):
            trials.append(WallKindTrial(kind, support, False, False,
                                        why="the links through its walls lie in one half of the survey only"))
            continue
        gains, per_block, test_heard = [], [], 0
        for train, test, test_block in parts:
            cutoff = detection_cutoff(train)
            base, more = (censored_nll(fit.bands, fit.tx_offset if tx_aps else None, test, cutoff)
                          for fit in (censored_fit(train, guess, tx_aps=tx_aps, kinds=k, standard_errors=False,
                                                   cutoff=cutoff, start=None if kept or k else start)
                                      for k in (kept, (*kept, kind))))
            gain = base - more
            gains.append(float(gain.sum()))
            sums = np.bincount(test_block, weights=gain)
            per_block.append(sums[np.bincount(test_block) > 0])
            test_heard += int(test.heard.sum())
        g = np.concatenate(per_block)
        t = float(g.sum() / (math.sqrt(len(g)) * g.std(ddof=1))) if len(g) > 1 and g.std() > 0 else math.nan
        keep = all(x > 0 for x in gains) and t >= KEEP_T
        trials.append(WallKindTrial(kind, support, True, keep, tuple(gains), sum(gains) / max(test_heard, 1), t,
                                    len(g), "" if keep else "no better on held-out links: one loss for these walls "
                                                            "too"))
        if keep:
            kept = (*kept, kind)
    return kept, trials


def fit_model(survey: OsmAgMap, known: list[AccessPoint], walls: WallMap | None = None, *,
              wall_kinds: bool = True) -> FitResult:
    """All fits of a survey against APs of known position (the censored one only with links not heard).

    The censored fit gives kinds of wall a loss of their own where held-out links say so
    (:func:`choose_wall_kinds`; not with ``wall_kinds=False``).

    Raises
    ------
    InsufficientDataError
        If no reading of the survey belongs to a known AP.
    OsmAgFitError
        If too few links are line-of-sight (both are ValueErrors).
    """
    links = survey_links(survey, known, walls)
    heard = links.select(links.heard)
    if len(heard) == 0:
        raise InsufficientDataError("no reading of the survey belongs to one of the known APs")
    fits = {FitMethod.two_stage: fit_two_stage(links)}
    fits[FitMethod.robust] = fit_robust(links, fits[FitMethod.two_stage])
    trials: list[WallKindTrial] = []
    if len(heard) < len(links):
        one_w = censored_fit(links, fits[FitMethod.two_stage])
        fits[FitMethod.censored] = one_w.bands
        if wall_kinds:
            kinds, trials = choose_wall_kinds(links, fits[FitMethod.two_stage], survey_blocks(survey),
                                              start=one_w.theta)
            if kinds:
                fits[FitMethod.censored] = censored_fit(links, fits[FitMethod.two_stage], kinds=kinds).bands
    return FitResult(
        fits, links=len(heard),
        los_links=int(((heard.walls == 0) & (heard.floors == 0)).sum()),
        walled_links=int(((heard.walls > 0) & (heard.floors == 0)).sum()),
        floor_links=int((heard.floors > 0).sum()), censored_links=len(links) - len(heard), wall_kinds=trials,
    )
