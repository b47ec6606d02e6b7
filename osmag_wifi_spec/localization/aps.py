"""Localize access points from a survey: the offline phase.

1. **Group** the survey's BSSIDs into access points (:mod:`.grouping`).
2. **Observe**: per AP, every fingerprint that heard it, with the AP's
   strongest reading there per band (its virtual interfaces read alike).
3. **Search**, with the walls counted exactly from every candidate position
   to the survey positions (:mod:`.sweep`) and a robust (soft-L1) cost on the
   RSSI residuals: the candidates start at plain trilateration and at the
   AP's strongest reading, on each level among its ten strongest readings';
   the cheapest is the centre of a pattern search on shrinking grids, kept
   inside the mapped areas of its level.  This uses each AP's strongest
   readings, which carry most of the information.  Wall losses make the cost
   jump wherever the AP crosses a wall, so a search beats a local solver here.
4. **Refine** on all the readings: iteratively reweighted Gauss-Newton steps
   on the RSSI residuals, each kept only if the cost with the walls recounted
   fell (else halved).
5. **Uncertainty**: the covariance of the last Gauss-Newton step, with the
   residual variance inflated for the residuals' correlation along the survey
   path (shadowing is smooth in space, so neighbouring readings are not
   independent evidence).

An AP's height above its floor is not estimated: the receiver's height varies
too little for RSSI to tell 2.5 m from 3.5 m, so APs sit at the usual ceiling
mount, :data:`~.links.DEFAULT_AP_HEIGHT_M`, and their level carries the height.

For comparison, ``Method.plain`` is trilateration on distances from the
line-of-sight model (floors compensated), and ``Method.paper`` the paper's
loop: count the walls at the estimate, compensate the distances, trilaterate
again.  Both take the level of the AP's strongest readings.
"""

from __future__ import annotations

import math
from collections import Counter, defaultdict
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
import shapely

from osmag_wifi_spec.defaults import Method
from osmag_wifi_spec.localization.grouping import group_radios, radio_codes, radio_prefix, radio_profiles
from osmag_wifi_spec.localization.links import DEFAULT_AP_HEIGHT_M, DEFAULT_RX_HEIGHT_M, LinkGeometry
from osmag_wifi_spec.localization.propagation import MIN_DISTANCE_M, PropagationModel
from osmag_wifi_spec.localization.readings import SurveyReadings
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.walls import WallMap, build_walls
from osmag_wifi_spec.model.wifi_edit import APRecord

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

#: An AP heard in fewer fingerprints than this is not placed.
MIN_FINGERPRINTS = 5
#: Readings per AP the search uses (the strongest).
SEARCH_READINGS = 120
#: The search's grids round the best point so far: (radius, spacing) in metres.
PATTERN = ((4.0, 2.0), (1.5, 1.0), (0.75, 0.5))
#: Refinement: at most this many Gauss-Newton steps, of at most this length (m).
ITERATIONS = 4
MAX_STEP_M = 3.0
#: An AP whose estimate moved less than this keeps its wall counts (m).
SETTLED_M = 0.05
#: Scale of the soft-L1 loss (dB): residuals beyond it count less and less.
F_SCALE_DB = 4.0
#: The paper's loop runs this many times.
PAPER_ITERATIONS = 10
#: An AP's residual correlation (its sigma's inflation) is measured on at most this many of its readings, taken
#: evenly: the pairs within 2 m grow with the square of a survey's density, their correlation does not.
CORRELATION_ROWS = 1000


@dataclass
class APGroup:
    """BSSIDs the survey hears from one physical AP, per band."""

    bssids: dict[str, list[str]]

    @property
    def all(self) -> list[str]:
        """Every BSSID of the group."""
        return [b for macs in self.bssids.values() for b in macs]


@dataclass
class APEstimate:
    """Where one AP was placed."""

    group: APGroup
    x: float
    y: float
    level: int
    height_m: float
    sigma_m: float
    #: Readings (per fingerprint and band, the strongest BSSID) the position rests on.
    evidence: int
    fingerprints: int
    residual_db: float
    #: Transmit offset over the model (dB) and its standard error, where estimated (:mod:`.offsets`).
    tx_offset_db: float | None = None
    tx_se_db: float | None = None


    def to_record(self) -> APRecord:
        """The estimate as an AP node to write."""
        return APRecord(self.x, self.y, self.level, self.group.bssids, height_m=self.height_m,
                        sigma_m=self.sigma_m, evidence=self.evidence, tx_offset_db=self.tx_offset_db)


@dataclass
class APResult:
    """All APs of a survey: placed, and skipped (heard too rarely)."""

    estimates: list[APEstimate] = field(default_factory=list)
    skipped: list[tuple[APGroup, int]] = field(default_factory=list)
    method: Method = Method.wall_aware


def group_survey(readings: SurveyReadings, known: Sequence[str] = ()) -> list[APGroup]:
    """Group the survey's BSSIDs into APs, leaving out the APs that hold a ``known`` BSSID."""
    known_prefixes = {radio_prefix(b) for b in known}
    prefixes, radio = radio_codes(readings.bssids)
    members: dict[str, list[str]] = defaultdict(list)
    for b, k in zip(readings.bssids, radio.tolist(), strict=True):
        members[prefixes[k]].append(b)
    # A radio's band: the one most of its readings carry.
    band_count: dict[str, Counter[str]] = defaultdict(Counter)
    keys = radio[readings.bssid] * len(_BANDS) + np.searchsorted(_BANDS, readings.band)
    pairs, n = np.unique(keys, return_counts=True)
    for key, c in zip(pairs.tolist(), n.tolist(), strict=True):
        k, b = divmod(key, len(_BANDS))
        if _BANDS[b]:
            band_count[prefixes[k]][str(_BANDS[b])] += c
    out = []
    for group in group_radios(radio_profiles(readings)):
        if known_prefixes.intersection(group):
            continue  # a known AP, or its other radio
        by_band: dict[str, list[str]] = defaultdict(list)
        for p in group:
            band = band_count[p].most_common(1)[0][0] if band_count[p] else "5G"
            by_band[band] += members[p]
        out.append(APGroup({b: sorted(v) for b, v in sorted(by_band.items())}))
    return out


_BANDS = np.array(["", "2G4", "5G", "6G"])


def localize_aps(
    survey: OsmAgMap,
    model: PropagationModel,
    *,
    known_bssids: Sequence[str] = (),
    method: Method = Method.wall_aware,
    walls: WallMap | None = None,
    progress: Callable[[int], None] | None = None,
    tx_offsets: Mapping[str, float] | None = None,
    start: Mapping[str, tuple[float, float, int]] | None = None,
    readings: SurveyReadings | None = None,
) -> APResult:
    """Place every AP the survey hears (see the module docstring).

    ``progress`` is called with the number of steps just done; there are
    :func:`progress_steps` in all.  ``tx_offsets`` are transmit offsets (dB,
    added to RSSI0) by BSSID; an AP takes the mean of its BSSIDs' offsets.
    ``start`` gives, by an AP's smallest BSSID, where to refine it from (x, y,
    level): when every AP has one, the wall-aware search is skipped.  ``readings`` are the
    survey's fingerprints' (:meth:`SurveyReadings.of`), where a caller has them already.
    """
    walls = walls if walls is not None else build_walls(survey)
    readings = readings if readings is not None else SurveyReadings.of(survey.fingerprints)
    groups = group_survey(readings, known_bssids)
    obs = _Observations.of(readings, groups, set(model.bands) or None)
    tick = progress or (lambda _n: None)
    tick(1)
    n_fp = obs.fingerprints_per_ap(len(groups))
    placed = [g for g in range(len(groups)) if n_fp[g] >= MIN_FINGERPRINTS]
    result = APResult(method=method)
    result.skipped = [(groups[g], int(n_fp[g])) for g in range(len(groups)) if n_fp[g] < MIN_FINGERPRINTS]
    if not placed:
        return result
    links = _Links.of(survey, walls, model, obs.only(placed))
    if tx_offsets:
        offset = np.array([np.mean([tx_offsets[b] for b in groups[g].all if b in tx_offsets] or [0.0])
                           for g in placed])
        links.rssi0 += offset[links.ap]
    walls_at = None
    if method is Method.wall_aware:
        begin = [start.get(min(groups[g].all)) for g in placed] if start is not None else [None]
        if all(b is not None for b in begin):
            xy = np.array([[b[0], b[1]] for b in begin if b is not None]).reshape(-1, 2)
            levels = np.array([b[2] for b in begin if b is not None], dtype=np.int64)
            tick(1 + len(PATTERN))
        else:
            xy, levels = _search(links, tick)
        xy, _, walls_at = _refine(links, xy, levels, tick)
    else:
        levels = links.strongest_levels()
        xy = _trilaterate(links, levels)
        tick(1)
        if method is Method.paper:
            xy = _paper_loop(links, xy, levels, tick)
    sigma, rms = _uncertainty(links, xy, levels, walls_at)
    counts = np.bincount(links.ap, minlength=links.n_aps)
    for k, g in enumerate(placed):
        result.estimates.append(APEstimate(
            group=groups[g], x=float(xy[k, 0]), y=float(xy[k, 1]), level=int(levels[k]),
            height_m=DEFAULT_AP_HEIGHT_M, sigma_m=float(sigma[k]), evidence=int(counts[k]),
            fingerprints=int(n_fp[g]), residual_db=float(rms[k]),
        ))
    return result


def progress_steps(method: Method = Method.wall_aware) -> int:
    """Steps :func:`localize_aps` reports at most, for a progress bar."""
    return 2 + (1 + len(PATTERN) + ITERATIONS if method is Method.wall_aware
                else PAPER_ITERATIONS if method is Method.paper else 0)


@dataclass
class _Observations:
    """Heard links, one row per (AP, fingerprint, band): the strongest reading, sorted by AP."""

    ap: IntArray
    fp: IntArray
    band: npt.NDArray[np.str_]
    rssi: FloatArray

    @classmethod
    def of(cls, readings: SurveyReadings, groups: Sequence[APGroup], bands: set[str] | None) -> _Observations:
        code = {b: i for i, b in enumerate(readings.bssids)}
        owner = np.full(len(readings.bssids), -1, dtype=np.int64)
        for g, grp in enumerate(groups):
            owner[[code[b] for b in grp.all if b in code]] = g
        return cls(*readings.strongest(owner, bands=bands))

    def fingerprints_per_ap(self, n: int) -> IntArray:
        pairs = np.unique(self.ap * (int(self.fp.max()) + 1) + self.fp) if len(self.ap) else self.ap
        out: IntArray = np.bincount(pairs // (int(self.fp.max()) + 1) if len(self.ap) else pairs,
                                    minlength=n).astype(np.int64)
        return out

    def only(self, aps: Sequence[int]) -> _Observations:
        """The rows of ``aps``, renumbered 0..len(aps)-1."""
        remap = np.full(int(self.ap.max()) + 1 if len(self.ap) else 0, -1, dtype=np.int64)
        remap[np.asarray(aps, dtype=np.int64)] = np.arange(len(aps))
        keep = remap[self.ap] >= 0
        return _Observations(remap[self.ap[keep]], self.fp[keep], self.band[keep], self.rssi[keep])


#: The per-row fields of :class:`_Links`: what :meth:`_Links.replicate` copies for the rows it picks.
_ROW_FIELDS = ("rssi", "band", "fingerprint", "fingerprint_xy", "fingerprint_level", "receiver_z",
               "rssi0", "path_loss_exponent", "wall_loss", "floor_loss", "max_walls", "kind_loss")


@dataclass(eq=False)
class _Links:
    """The heard links of the APs to place, one row per (AP, fingerprint, band), as flat arrays.

    Each row carries its reading, the survey geometry of its fingerprint and
    the model's terms on its band.  Rows are sorted by AP;
    ``row_start[a]:row_start[a + 1]`` are AP ``a``'s rows.
    """

    map: OsmAgMap
    walls: WallMap
    #: Per row: the AP (0 .. n_aps - 1), the fingerprint (index into the map's), the band and the RSSI (dBm).
    ap: IntArray
    fingerprint: IntArray
    band: npt.NDArray[np.str_]
    rssi: FloatArray
    #: Per row: where the fingerprint was taken (local metres), its level and the receiver's height (m).
    fingerprint_xy: FloatArray
    fingerprint_level: IntArray
    receiver_z: FloatArray
    #: Per row: the model on its band (dBm at 1 m, path-loss exponent, dB per wall and floor, walls counted at
    #: most; inf: every wall).
    rssi0: FloatArray
    path_loss_exponent: FloatArray
    wall_loss: FloatArray
    floor_loss: FloatArray
    max_walls: FloatArray
    #: Per row, dB per wall of each kind (WALL_KINDS) where the model gives kinds losses of their own: the walls
    #: counted are then their loss in dB, and ``wall_loss`` is 1.  (N, 0) otherwise.
    kind_loss: FloatArray
    n_aps: int = field(init=False)
    row_start: IntArray = field(init=False)

    def __post_init__(self) -> None:
        self.n_aps = int(self.ap.max()) + 1 if len(self.ap) else 0
        self.row_start = np.searchsorted(self.ap, np.arange(self.n_aps + 1))

    @classmethod
    def of(cls, m: OsmAgMap, walls: WallMap, model: PropagationModel, obs: _Observations) -> _Links:
        """The links of ``obs``, with the positions of ``m``'s fingerprints and ``model``'s terms per band."""
        fps = m.fingerprints
        # Per fingerprint, then per row (observations only come from fingerprints with a level).
        fp_xy = np.array([[f.x, f.y] for f in fps]).reshape(-1, 2)
        fp_level = np.array([f.level if f.level is not None else 0 for f in fps], dtype=np.int64)
        level = fp_level[obs.fp]
        bands, row_band = np.unique(obs.band, return_inverse=True)
        params = np.array([[p.rssi0, p.n, p.wall_loss, p.floor_loss, np.inf if p.max_walls is None else p.max_walls]
                           for p in (model.for_band(b if b in model.bands else None) for b in bands.tolist())]
                          ).reshape(-1, 5)[row_band]
        rssi0, exponent, wall_loss, floor_loss, max_walls = (params[:, k].copy() for k in range(5))
        kind_loss = np.zeros((len(obs.ap), 0))
        if model.has_wall_kinds:
            kind_loss = np.array([model.for_band(b if b in model.bands else None).kind_losses()
                                  for b in bands.tolist()]).reshape(len(bands), -1)[row_band]
            wall_loss, max_walls = np.ones(len(obs.ap)), np.full(len(obs.ap), np.inf)
        return cls(m, walls, ap=obs.ap, fingerprint=obs.fp, band=obs.band, rssi=obs.rssi,
                   fingerprint_xy=fp_xy[obs.fp], fingerprint_level=level,
                   receiver_z=_elevations(m, level) + DEFAULT_RX_HEIGHT_M,
                   rssi0=rssi0, path_loss_exponent=exponent, wall_loss=wall_loss, floor_loss=floor_loss,
                   max_walls=max_walls, kind_loss=kind_loss)

    def rows_of(self, a: int) -> IntArray:
        """Row indices of AP ``a``."""
        return np.arange(self.row_start[a], self.row_start[a + 1])

    def replicate(self, of: IntArray, strongest: int | None = None) -> _Links:
        """Links whose AP ``k`` has the rows of this AP ``of[k]`` (one AP per candidate position).

        With ``strongest``, only each AP's that many strongest readings.
        """
        chosen = np.arange(len(self.ap))
        if strongest is not None:
            # Rank of each row among its AP's rows, strongest first.
            order = np.lexsort((-self.rssi, self.ap))
            rank = np.empty(len(order), dtype=np.int64)
            rank[order] = np.arange(len(order)) - self.row_start[self.ap[order]]
            chosen = np.flatnonzero(rank < strongest)
        first = np.searchsorted(self.ap[chosen], np.arange(self.n_aps + 1))
        counts = first[of + 1] - first[of]
        offsets = np.arange(int(counts.sum())) - np.repeat(np.cumsum(counts) - counts, counts)
        rows = chosen[np.repeat(first[of], counts) + offsets]
        ap = np.repeat(np.arange(len(of)), counts).astype(np.int64)
        return _Links(self.map, self.walls, ap=ap, **{name: getattr(self, name)[rows] for name in _ROW_FIELDS})

    # -- the model on the links ---------------------------------------------------------------

    def per_ap_sum(self, values: FloatArray, ap: IntArray | None = None, n: int | None = None) -> FloatArray:
        """Sum of per-row ``values`` for each AP (rows of ``ap`` if given, ``n`` APs)."""
        out = np.bincount(self.ap if ap is None else ap, weights=values, minlength=self.n_aps if n is None else n)
        return out.astype(float)

    def ap_z(self, levels: IntArray) -> FloatArray:
        """Height (m) of APs on ``levels``: the usual ceiling mount above each floor."""
        return _elevations(self.map, levels) + DEFAULT_AP_HEIGHT_M

    def count_links(self, xy: FloatArray, levels: IntArray, rows: IntArray | None = None,
                    origin: IntArray | None = None) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Distance, walls and floors of ``rows`` seen from AP positions ``xy`` (by ``origin``).

        Where walls have losses by kind, the walls are their loss in dB on each row's band.
        """
        rows = np.arange(len(self.ap)) if rows is None else rows
        origin = self.ap[rows] if origin is None else origin
        # An AP's two bands at one fingerprint are one link: count its walls once.
        key = origin * (int(self.fingerprint.max(initial=0)) + 1) + self.fingerprint[rows]
        _, first, back = np.unique(key, return_index=True, return_inverse=True)
        unique_rows = rows[first]
        by_kind = self.kind_loss.shape[1] > 0
        geo = LinkGeometry(self.map, self.walls, xy, levels, self.ap_z(levels), kinds=by_kind)
        dist, _, walls, floors = geo.links(origin[first], self.fingerprint_xy[unique_rows],
                                           self.fingerprint_level[unique_rows], self.receiver_z[unique_rows])
        if by_kind:
            return dist[back], np.einsum("ij,ij->i", walls[back], self.kind_loss[rows]), floors[back]
        return dist[back], walls[back], floors[back]

    def distance_floors(self, xy: FloatArray, levels: IntArray) -> tuple[FloatArray, FloatArray]:
        """Per row: the 3-D distance from the AP at ``xy`` on ``levels``, and the floors between them."""
        f = self.fingerprint_xy
        horiz = np.hypot(xy[self.ap, 0] - f[:, 0], xy[self.ap, 1] - f[:, 1])
        dz = self.ap_z(levels)[self.ap] - self.receiver_z
        return np.sqrt(horiz ** 2 + dz ** 2), np.abs(self.fingerprint_level - levels[self.ap]).astype(float)

    def predict(self, dist: FloatArray, walls: FloatArray, floors: FloatArray,
                rows: IntArray | slice = slice(None)) -> FloatArray:
        """RSSI (dBm) the model predicts for ``rows`` over links of these distances, walls and floors."""
        out: FloatArray = (self.rssi0[rows]
                           - 10.0 * self.path_loss_exponent[rows] * np.log10(np.maximum(dist, MIN_DISTANCE_M))
                           - self.wall_loss[rows] * np.minimum(walls, self.max_walls[rows])
                           - self.floor_loss[rows] * floors)
        return out

    def rssi_slope(self, dist: FloatArray) -> FloatArray:
        """Per row, the residual's gradient in the AP's position divided by ``xy - f``."""
        # d(residual)/d(xy) = 10 n / ln 10 * (xy - f) / d^2  (the prediction falls with distance)
        out: FloatArray = (10.0 * self.path_loss_exponent / math.log(10.0)
                           / np.maximum(dist, MIN_DISTANCE_M) ** 2)
        return out

    def exact_cost(self, xy: FloatArray, levels: IntArray, walls: FloatArray | None = None) -> FloatArray:
        """Robust cost of each AP at ``xy`` on ``levels`` (walls counted there unless given)."""
        if walls is None:
            walls = self.count_links(xy, levels)[1]
        dist, floors = self.distance_floors(xy, levels)
        return self.per_ap_sum(_soft_l1(self.rssi - self.predict(dist, walls, floors)))

    def inside(self, xy: FloatArray, levels: IntArray) -> FloatArray:
        """Positions outside the mapped areas of their level, moved onto the nearest mapped point."""
        out = xy.copy()
        for lv in np.unique(levels):
            f = self.walls.levels[int(lv)].footprint if int(lv) in self.walls.levels else None
            if f is None:
                continue
            sel = np.flatnonzero(levels == lv)
            outside = sel[~shapely.contains_xy(f, xy[sel, 0], xy[sel, 1])]
            if len(outside):
                out[outside] = shapely.get_coordinates(shapely.shortest_line(shapely.points(xy[outside]), f))[1::2]
        return out

    def gauss_newton_step(self, xy: FloatArray, deriv: FloatArray, res: FloatArray, w: FloatArray
                          ) -> tuple[FloatArray, FloatArray]:
        """One weighted Gauss-Newton step per AP for residuals ``res`` with gradient ``deriv * (xy - f)``.

        Returns the steps, at most :data:`MAX_STEP_M` long, and the normal matrices, (n, 2, 2).
        """
        dx = xy[self.ap, 0] - self.fingerprint_xy[:, 0]
        dy = xy[self.ap, 1] - self.fingerprint_xy[:, 1]
        jx, jy = deriv * dx, deriv * dy
        h = np.empty((self.n_aps, 2, 2))
        h[:, 0, 0] = self.per_ap_sum(w * jx * jx) + 1e-9
        h[:, 1, 1] = self.per_ap_sum(w * jy * jy) + 1e-9
        h[:, 0, 1] = h[:, 1, 0] = self.per_ap_sum(w * jx * jy)
        g = np.column_stack([self.per_ap_sum(w * jx * res), self.per_ap_sum(w * jy * res)])
        step = np.asarray(-np.linalg.solve(h, g[:, :, None])[:, :, 0], dtype=float)
        norm = np.hypot(step[:, 0], step[:, 1])
        step *= np.minimum(1.0, MAX_STEP_M / np.maximum(norm, 1e-12))[:, None]
        return step, h

    def strongest_levels(self) -> IntArray:
        """Each AP's level by its strongest readings: the most common level of its ten strongest."""
        out = np.empty(self.n_aps, dtype=np.int64)
        for a in range(self.n_aps):
            s, e = self.row_start[a], self.row_start[a + 1]
            top = s + np.argsort(-self.rssi[s:e])[:10]
            out[a] = Counter(self.fingerprint_level[top].tolist()).most_common(1)[0][0]
        return out


def _elevations(m: OsmAgMap, levels: IntArray) -> FloatArray:
    """Floor elevation (m) of each of ``levels``."""
    known = np.unique(levels)
    heights = np.array([m.elevation(int(v)) for v in known])
    out: FloatArray = heights[np.searchsorted(known, levels)] if len(levels) else np.zeros(0)
    return out


# -- wall-aware: search, then refinement ----------------------------------------------------------


def _search(links: _Links, tick: Callable[[int], None]) -> tuple[FloatArray, IntArray]:
    """Start positions and levels for :func:`_refine`, by a coarse-to-fine search with exact walls.

    Starts, per AP and per level among its ten strongest readings': plain
    trilateration and the position of the strongest reading.  The cheapest
    start (walls counted exactly) is the centre of a pattern search on
    shrinking grids, :data:`PATTERN`.  Costs here use each AP's
    :data:`SEARCH_READINGS` strongest readings, which carry most of the
    information and keep the rays short.
    """
    strongest = links.strongest_levels()
    plain = _trilaterate(links, strongest)
    of: list[int] = []
    xy: list[FloatArray] = []
    level: list[int] = []
    for a in range(links.n_aps):
        rows = links.rows_of(a)
        top = rows[np.argsort(-links.rssi[rows], kind="stable")[:10]]
        for lv in sorted(set(links.fingerprint_level[top].tolist())):
            on_level = top[links.fingerprint_level[top] == lv]
            of += [a, a]
            xy += [plain[a], links.fingerprint_xy[on_level[0]]]
            level += [lv, lv]
    c_of, c_xy, c_lv = np.array(of, dtype=np.int64), np.array(xy), np.array(level, dtype=np.int64)
    c_xy = links.inside(c_xy, c_lv)
    c_of, c_xy, c_lv = _cheapest(links, c_of, c_xy, c_lv)
    tick(2)
    for radius, spacing in PATTERN:
        offsets = _disc(radius, spacing)
        k = len(offsets)
        c_of = np.repeat(c_of, k)
        c_lv = np.repeat(c_lv, k)
        c_xy = links.inside((c_xy[:, None, :] + offsets[None]).reshape(-1, 2), c_lv)
        # Points outside the areas land on the same border point: try each once.
        _, once = np.unique(np.column_stack([c_of, np.round(c_xy, 3)]), axis=0, return_index=True)
        once.sort()
        c_of, c_xy, c_lv = _cheapest(links, c_of[once], c_xy[once], c_lv[once])
        tick(1)
    return c_xy, c_lv


def _cheapest(links: _Links, of: IntArray, xy: FloatArray, level: IntArray
              ) -> tuple[IntArray, FloatArray, IntArray]:
    """Of several candidates (AP ``of[k]`` at ``xy[k]`` on ``level[k]``), each AP's cheapest."""
    sub = links.replicate(of, strongest=SEARCH_READINGS)
    cost = sub.exact_cost(xy, level)
    order = np.lexsort((cost, of))
    first = order[np.r_[True, of[order][1:] != of[order][:-1]]]
    return of[first], xy[first], level[first]


def _refine(links: _Links, xy: FloatArray, levels: IntArray, tick: Callable[[int], None]
           ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Wall-aware robust least squares on the RSSI residuals, all APs at once.

    Each iteration takes an iteratively reweighted Gauss-Newton step with the
    walls as last counted, recounts the walls at the new position, and keeps
    it only if the exact cost fell; otherwise the step is halved.  Wall
    counts jump as an estimate crosses a wall, so without that check the
    steps can climb.  Returns the positions, their exact costs and the walls
    of every reading's link from them.
    """
    xy = xy.copy()
    walls = links.count_links(xy, levels)[1]
    cost = links.exact_cost(xy, levels, walls)
    scale = np.ones(links.n_aps)
    active = np.ones(links.n_aps, dtype=bool)
    for _ in range(ITERATIONS):
        dist, floors = links.distance_floors(xy, levels)
        res = links.rssi - links.predict(dist, walls, floors)
        step, _ = links.gauss_newton_step(xy, links.rssi_slope(dist), res, _irls_weight(res))
        trial = links.inside(xy + step * scale[:, None], levels)
        active &= np.hypot(*(trial - xy).T) > SETTLED_M
        if not active.any():
            break
        rows = np.flatnonzero(active[links.ap])
        trial_walls = walls.copy()
        _, trial_walls[rows], _ = links.count_links(trial, levels, rows)
        trial_cost = links.exact_cost(trial, levels, trial_walls)
        better = active & (trial_cost < cost)
        xy[better], cost[better] = trial[better], trial_cost[better]
        take = better[links.ap]
        walls[take] = trial_walls[take]
        scale = np.where(better, 1.0, scale * 0.5)
        tick(1)
    return xy, cost, walls


# -- trilateration (plain and paper) --------------------------------------------------------------


def _trilaterate(links: _Links, levels: IntArray, walls: FloatArray | None = None,
                iterations: int = 20) -> FloatArray:
    """Robust least squares on distances from the model, compensated for floors (and ``walls`` if given)."""
    f = links.fingerprint_xy
    floors = np.abs(links.fingerprint_level - levels[links.ap])
    loss = links.floor_loss * floors + (0.0 if walls is None else links.wall_loss * np.minimum(walls, links.max_walls))
    d_obs = np.maximum(10.0 ** ((links.rssi0 - (links.rssi + loss)) / (10.0 * links.path_loss_exponent)),
                       MIN_DISTANCE_M)
    dz = links.ap_z(levels)[links.ap] - links.receiver_z
    # Start at the power-weighted centroid of the AP's survey positions.
    power = 10.0 ** (links.rssi / 10.0)
    xy = np.column_stack([links.per_ap_sum(power * f[:, 0]), links.per_ap_sum(power * f[:, 1])])
    xy /= links.per_ap_sum(power)[:, None]
    for _ in range(iterations):
        d3 = np.sqrt(np.hypot(xy[links.ap, 0] - f[:, 0], xy[links.ap, 1] - f[:, 1]) ** 2 + dz ** 2)
        # A distance from RSSI is uncertain in proportion to itself: residuals relative to it.
        res = (d3 - d_obs) / d_obs
        step, _ = links.gauss_newton_step(xy, 1.0 / (np.maximum(d3, 1e-6) * d_obs), res, _irls_weight(res, 0.3))
        xy = links.inside(xy + step, levels)
    return xy


def _paper_loop(links: _Links, xy: FloatArray, levels: IntArray, tick: Callable[[int], None]) -> FloatArray:
    """The paper's loop: count walls at the estimate, compensate the distances, trilaterate again."""
    for _ in range(PAPER_ITERATIONS):
        _, walls, _ = links.count_links(xy, levels)
        xy = _trilaterate(links, levels, walls=walls)
        tick(1)
    return xy


# -- uncertainty ----------------------------------------------------------------------------------


def _uncertainty(links: _Links, xy: FloatArray, levels: IntArray, walls: FloatArray | None = None
                ) -> tuple[FloatArray, FloatArray]:
    """1-sigma position uncertainty (sqrt of the covariance trace) and RMS residual of each AP.

    ``walls`` are the links' walls from ``xy`` where already counted.
    """
    if walls is None:
        walls = links.count_links(xy, levels)[1]
    dist, floors = links.distance_floors(xy, levels)
    res = links.rssi - links.predict(dist, walls, floors)
    w = _irls_weight(res)
    _, h = links.gauss_newton_step(xy, links.rssi_slope(dist), res, w)
    counts = np.bincount(links.ap, minlength=links.n_aps)
    rms = np.sqrt(links.per_ap_sum(res * res) / np.maximum(counts, 1))
    s2 = links.per_ap_sum(w * res * res) / np.maximum(links.per_ap_sum(w) - 2.0, 1.0)
    cov_trace = (h[:, 0, 0] + h[:, 1, 1]) / np.maximum(np.linalg.det(h), 1e-300)
    sigma = np.sqrt(np.maximum(s2 * cov_trace * _path_inflation(links, res), 0.0))
    return sigma, rms


def _path_inflation(links: _Links, res: FloatArray) -> FloatArray:
    """Per AP, (1 + rho) / (1 - rho) for the correlation rho of residuals up to 2 m apart on one level."""
    # One index for all APs: each AP's rows, and each level, shifted far apart so pairs stay within both.
    span = 1e4
    count = np.diff(links.row_start)
    stride = np.maximum(-(-count // CORRELATION_ROWS), 1)
    rows = np.flatnonzero((np.arange(len(links.ap)) - links.row_start[links.ap]) % stride[links.ap] == 0)
    f = links.fingerprint_xy[rows]
    pos = shapely.points(f[:, 0] + links.ap[rows] * span, f[:, 1] + links.fingerprint_level[rows] * span)
    i, j = shapely.STRtree(pos).query(pos, predicate="dwithin", distance=2.0)
    keep = i < j
    i, j = rows[i[keep]], rows[j[keep]]
    n = links.n_aps
    out = np.ones(n)
    pairs = np.bincount(links.ap[i], minlength=n)
    a, b = res[i], res[j]
    # Per-AP Pearson correlation from sums over its pairs.
    by = links.ap[i]
    s_a, s_b = links.per_ap_sum(a, by), links.per_ap_sum(b, by)
    s_aa, s_bb, s_ab = links.per_ap_sum(a * a, by), links.per_ap_sum(b * b, by), links.per_ap_sum(a * b, by)
    with np.errstate(divide="ignore", invalid="ignore"):
        cov = s_ab / pairs - s_a * s_b / pairs ** 2
        var = np.sqrt((s_aa / pairs - (s_a / pairs) ** 2) * (s_bb / pairs - (s_b / pairs) ** 2))
        rho = np.clip(cov / var, 0.0, 0.95)
    ok = (pairs >= 10) & np.isfinite(rho)
    out[ok] = (1.0 + rho[ok]) / (1.0 - rho[ok])
    return out


def _soft_l1(res: FloatArray, scale: float = F_SCALE_DB) -> FloatArray:
    out: FloatArray = 2.0 * (np.sqrt(1.0 + (res / scale) ** 2) - 1.0)
    return out


def _irls_weight(res: FloatArray, scale: float = F_SCALE_DB) -> FloatArray:
    """Weights that make least squares minimise the soft-L1 loss."""
    out: FloatArray = 1.0 / np.sqrt(1.0 + (res / scale) ** 2)
    return out


def _disc(radius: float, spacing: float) -> FloatArray:
    """Offsets of a square grid of ``spacing`` through the centre, within ``radius`` of it."""
    k = math.floor(radius / spacing + 1e-9)
    r = np.arange(-k, k + 1) * spacing
    gx, gy = np.meshgrid(r, r)
    pts = np.column_stack([gx.ravel(), gy.ravel()])
    out: FloatArray = pts[np.hypot(pts[:, 0], pts[:, 1]) <= radius + 1e-9]
    return out
