"""Simulated WiFi surveys on a real floor plan, with known access points as the truth.

The survey behind the paper is not public, so AP localization needs a testbed:
this module drives a virtual robot along the map and synthesises what it hears
from known APs.

* **Where**: along the paths a robot drives: through every area along its long
  axis, and from its middle through each of its passages (doors), sampled every
  ``spacing`` metres on every level, then thinned or densified to ``points``.
* **What**: the multi-wall model of :data:`TRUTH`, with a random loss per wall
  (walls differ), spatially correlated shadowing per radio (correlation length
  5 m, mostly shared by an AP's radios) plus white noise, together of standard
  deviation ``sigma``; readings below the sensitivity cut-off are not heard,
  readings above 0 dBm (a large ``sigma`` next to an AP) read 0 dBm,
  and a position that hears nothing gives no fingerprint.  Each AP has a 5 GHz and a
  2.4 GHz radio with several BSSIDs (virtual interfaces) that read nearly alike.
  An AP listing BSSIDs on one band only gets its other radio at the radio
  prefix one below, the layout the ShanghaiTech APs use.
"""

from __future__ import annotations

import math
import re
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass, field, replace
from itertools import pairwise

import numpy as np
import numpy.typing as npt
import shapely

from osmag_wifi_spec.defaults import SIMULATED_BANDS, SIMULATED_WALL_SPREAD
from osmag_wifi_spec.errors import InsufficientDataError
from osmag_wifi_spec.io.recording import Recording
from osmag_wifi_spec.localization.links import DEFAULT_RX_HEIGHT_M, LinkGeometry, ap_height
from osmag_wifi_spec.model.osmag import Area, OsmAgMap
from osmag_wifi_spec.model.placement import NodePlacer
from osmag_wifi_spec.model.walls import WALL_KINDS, WallMap, build_walls
from osmag_wifi_spec.model.wifi import AccessPoint, in_frame
from osmag_wifi_spec.model.wifi_edit import add_fingerprint, set_bssids
from osmag_wifi_spec.spec.bands import RSSI_VALID_DBM

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class TruthBand:
    """The model the simulated readings come from, on one band."""

    rssi0: float
    n: float
    wall_loss: float
    floor_loss: float
    channels: tuple[int, ...]


#: The simulation's truth, per band (channel centre frequencies in MHz).
TRUTH = {
    "5G": TruthBand(*SIMULATED_BANDS["5G"], (5180, 5200, 5220, 5240, 5260, 5280, 5300, 5320)),
    "2G4": TruthBand(*SIMULATED_BANDS["2G4"], (2412, 2437, 2462)),
}
#: Spread of the per-wall loss, relative to the band's mean wall loss.
WALL_SPREAD = SIMULATED_WALL_SPREAD


@dataclass(frozen=True)
class Physics:
    """The radio world a survey is simulated in: the model per band and what varies around it.

    ``tx_offset_sd`` draws a transmit offset per AP (dB, shifted to zero mean
    over the APs, so that each band's RSSI0 stays the mean AP's);
    ``rx_offset`` is added to every reading (the surveying receiver's gain);
    ``outline_factor`` multiplies the loss of the building's outline walls
    (kind ``outline`` of :data:`~osmag_wifi_spec.model.walls.WALL_KINDS`) on
    every band.
    """

    bands: Mapping[str, TruthBand] = field(default_factory=lambda: dict(TRUTH))
    wall_spread: float = WALL_SPREAD
    tx_offset_sd: float = 0.0
    rx_offset: float = 0.0
    outline_factor: float = 1.0

    @classmethod
    def of(cls, *, rssi0: float | None = None, n: float | None = None, wall_loss: float | None = None,
           floor_loss: float | None = None, outline_wall_loss: float | None = None, **kw: float) -> Physics:
        """The default world with the 5 GHz values given; 2.4 GHz keeps its default relation to 5 GHz.

        That is: RSSI0 5 dB stronger, n 0.1 lower, wall and floor losses scaled as by default.
        ``outline_wall_loss`` is the 5 GHz loss of an outline wall (default: ``wall_loss``), in the
        same relation to the other walls' on 2.4 GHz.  Raises ValueError for an outline loss with no
        wall loss to relate it to.
        """
        five, two = TRUTH["5G"], TRUTH["2G4"]
        r0 = five.rssi0 if rssi0 is None else rssi0
        nn = five.n if n is None else n
        w = five.wall_loss if wall_loss is None else wall_loss
        f = five.floor_loss if floor_loss is None else floor_loss
        if outline_wall_loss is not None and outline_wall_loss != w:
            if w <= 0:
                raise ValueError("an outline wall loss needs a wall loss above 0 to relate it to")
            kw = {**kw, "outline_factor": outline_wall_loss / w}
        bands = {"5G": replace(five, rssi0=r0, n=nn, wall_loss=w, floor_loss=f),
                 "2G4": replace(two, rssi0=r0 + two.rssi0 - five.rssi0, n=nn + two.n - five.n,
                                wall_loss=w * two.wall_loss / five.wall_loss,
                                floor_loss=f * two.floor_loss / five.floor_loss)}
        return cls(bands, **kw)

    def tags(self) -> list[tuple[str, str]]:
        """The world as ``osmAG:WiFi:simulation:*`` tags (5 GHz values; 2.4 GHz follows as :meth:`of` says)."""
        five = self.bands["5G"]
        return [(SIMULATION_PREFIX + k, v) for k, v in (
            ("RSSI0", f"{five.rssi0:g}"), ("n", f"{five.n:g}"), ("wall_loss", f"{five.wall_loss:g}"),
            ("wall_spread", f"{self.wall_spread:g}"), ("floor_loss", f"{five.floor_loss:g}"),
            ("tx_offset_sd", f"{self.tx_offset_sd:g}"), ("rx_offset", f"{self.rx_offset:g}"),
            ("outline_wall_loss", f"{five.wall_loss * self.outline_factor:g}"))]


#: Root-node tags that record how a survey was simulated.
SIMULATION_PREFIX = "osmAG:WiFi:simulation:"
#: Readings below this are not heard (dBm).
SENSITIVITY_DBM = -90.0
#: Share of the shadowing variance that is spatially correlated, and its correlation length.
CORRELATED_SHARE = 0.7
CORRELATION_M = 5.0


#: The simulated robot stands this long (s) at each survey position while it scans ...
SCAN_S = 1.0
#: ... drives this fast (m/s) in a straight line to the next one ...
SPEED_M_S = 0.8
#: ... and takes this long (s) to change levels (a lift).
LEVEL_CHANGE_S = 60.0
#: Unix time (s) at which a simulated survey starts.
START_S = 1_760_000_000


@dataclass(frozen=True)
class SimulatedFingerprint:
    """One simulated scan: where, on which level, the readings (bssid, rssi, freq), and when (Unix ns)."""

    x: float
    y: float
    level: int
    readings: tuple[tuple[str, float, int], ...]
    time_start_ns: int = 0
    time_end_ns: int = 0


@dataclass(frozen=True)
class Radio:
    """One radio of a simulated AP."""

    ap: int
    band: str
    bssids: tuple[str, ...]
    freq: int


def is_corridor(a: Area) -> bool:
    """A corridor: ``osmAG:areaType=corridor``, or a room named as one (``C1-F2-cor-1``, ``E1d-F1-COR-01``)."""
    return a.area_type == "corridor" or bool(_CORRIDOR_NAME.search(a.name or ""))


_CORRIDOR_NAME = re.compile(r"(?i)(?:^|[^a-z])(?:cor|corridor|hallway)(?:[^a-z]|$)")


def survey_path(m: OsmAgMap, *, spacing: float = 1.0, corridors_only: bool = False) -> list[tuple[float, float, int]]:
    """Points along the paths a robot drives, every ``spacing`` metres, on every level (or in its corridors)."""
    doors: dict[int, list[FloatArray]] = {}
    for p in m.passages:
        if len(p.xy) == 2 and np.isfinite(p.xy).all():
            mid = p.xy.mean(axis=0)
            for a in (p.from_area, p.to_area):
                if a is not None:
                    doors.setdefault(a.id, []).append(mid)
    out: list[tuple[float, float, int]] = []
    for a in m.areas:
        poly = a.valid_polygon
        if poly is None or a.level is None or a.area_type == "structure" or (corridors_only and not is_corridor(a)):
            continue
        out += [(x, y, a.level) for x, y in _area_path(a, poly, doors.get(a.id, []), spacing)]
    return out


def _area_path(a: Area, poly: shapely.Polygon, doors: list[FloatArray], spacing: float) -> list[tuple[float, float]]:
    centre = np.array(poly.representative_point().coords[0])
    lines = []
    rect = poly.minimum_rotated_rectangle
    coords = np.array(rect.exterior.coords)[:4]
    edges = np.diff(np.vstack([coords, coords[:1]]), axis=0)
    axis = edges[np.argmax(np.hypot(edges[:, 0], edges[:, 1]))]
    if np.hypot(*axis) > 0:
        u = axis / np.hypot(*axis)
        span = float(np.hypot(*edges[np.argmax(np.hypot(edges[:, 0], edges[:, 1]))]))
        lines.append(shapely.LineString([centre - u * span, centre + u * span]).intersection(poly))
    lines += [shapely.LineString([centre, d]) for d in doors if np.hypot(*(d - centre)) > 0.1]
    pts: list[tuple[float, float]] = []
    inner = poly.buffer(-0.2)
    for line in lines:
        for part in getattr(line, "geoms", [line]):
            if part.length == 0 or part.geom_type != "LineString":
                continue
            ts = np.arange(spacing / 2, part.length, spacing)
            for pt in shapely.line_interpolate_point(part, ts):
                if inner.is_empty or inner.contains(pt):
                    pts.append((pt.x, pt.y))
    return pts


def radios_of(aps: Sequence[AccessPoint], rng: np.random.Generator) -> list[Radio]:
    """Radios of the APs: the bands they list, and a 2.4 GHz or 5 GHz one at the prefix below if missing."""
    out = []
    for i, ap in enumerate(aps):
        bands = {b: list(dict.fromkeys(macs)) for b, macs in ap.bssids.items() if macs}
        if not bands:
            continue
        if "2G4" not in bands and "5G" in bands:
            bands["2G4"] = [sibling_bssid(b) for b in bands["5G"]]
        if "5G" not in bands and "2G4" in bands:
            bands["5G"] = [sibling_bssid(b, +1) for b in bands["2G4"]]
        for band in ("5G", "2G4"):
            if band in bands:
                freq = int(rng.choice(TRUTH[band].channels))
                out.append(Radio(i, band, tuple(bands[band]), freq))
    return out


def sibling_bssid(bssid: str, step: int = -1) -> str:
    """The BSSID one radio prefix away: the 11th hex digit block moved by ``step``.

    Examples
    --------
    >>> sibling_bssid("a0:44:5c:9b:ec:72")
    'a0:44:5c:9b:ec:62'
    """
    h = bssid.replace(":", "").lower()
    prefix = (int(h[:11], 16) + step) % (16 ** 11)
    full = f"{prefix:011x}{h[11]}"
    return ":".join(full[k:k + 2] for k in range(0, 12, 2))


class _Field:
    """A smooth random field (random Fourier features) with unit variance, per radio and level."""

    def __init__(self, rng: np.random.Generator, n: int = 64) -> None:
        self.w = rng.normal(0.0, 1.0 / CORRELATION_M, (n, 2))
        self.b = rng.uniform(0.0, 2 * np.pi, n)
        self.scale = math.sqrt(2.0 / n)

    def __call__(self, xy: FloatArray) -> FloatArray:
        out: FloatArray = self.scale * np.cos(xy @ self.w.T + self.b).sum(axis=1)
        return out


#: Survey positions lie at least this far apart along the paths (m), however many are asked for.
MIN_SPACING_M = 0.25


@dataclass(frozen=True)
class SimulatedSurvey:
    """The fingerprints of a simulated survey, and the radios they were simulated from (the truth)."""

    fingerprints: list[SimulatedFingerprint]
    radios: list[Radio]
    #: Survey positions driven to; those that heard no AP gave no fingerprint.
    positions: int
    #: The positions in the order driven (local metres), their levels, and when the robot stood at each (Unix ns).
    path_xy: FloatArray | None = None
    path_level: npt.NDArray[np.int64] | None = None
    path_start_ns: npt.NDArray[np.int64] | None = None
    path_end_ns: npt.NDArray[np.int64] | None = None
    #: Levels whose shadowing fields were drawn (the survey's levels): part of the world's seed.
    field_levels: tuple[int, ...] = ()
    #: Transmit offset of each AP (dB, in the order of the APs given).
    tx_offsets: tuple[float, ...] = ()


def drive_times(xy: FloatArray, level: npt.NDArray[np.int64]) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """When the robot arrives at and leaves each position, driven in order (see :data:`SCAN_S` and the rest).

    Examples
    --------
    >>> start, end = drive_times(np.array([[0.0, 0.0], [4.0, 0.0]]), np.array([1, 1]))
    >>> ((start - START_S * 10**9) / 1e9).tolist(), ((end - start) / 1e9).tolist()
    ([0.0, 6.0], [1.0, 1.0])
    """
    step = np.hypot(*np.diff(xy, axis=0).T) / SPEED_M_S + np.where(np.diff(level) != 0, LEVEL_CHANGE_S, 0.0)
    start_s = np.r_[0.0, np.cumsum(step + SCAN_S)]
    start = START_S * 10**9 + np.round(start_s * 1e9).astype(np.int64)
    return start, start + round(SCAN_S * 1e9)


def simulate_survey(
    m: OsmAgMap,
    aps: Sequence[AccessPoint],
    *,
    points: int = 1500,
    sigma: float = 6.0,
    seed: int = 0,
    levels: Collection[int] | None = None,
    walls: WallMap | None = None,
    at: tuple[FloatArray, npt.NDArray[np.int64]] | None = None,
    field_levels: Collection[int] | None = None,
    physics: Physics | None = None,
    corridors_only: bool = False,
) -> SimulatedSurvey:
    """Simulate ``points`` fingerprints on map ``m`` (on ``levels``, default all) hearing ``aps``.

    ``at`` gives the positions and levels instead of the robot path: the same
    ``seed``, ``field_levels`` (a survey's :attr:`SimulatedSurvey.field_levels`)
    and ``physics`` then give the same world (radios, wall losses, shadowing) there.
    ``physics`` is the radio world (default: :data:`TRUTH`); with
    ``corridors_only`` the robot drives the corridors (:func:`is_corridor`)
    only.  See the module docstring.  Raises InsufficientDataError (a
    ValueError) if there is nowhere to drive.
    """
    physics = physics if physics is not None else Physics()
    rng = np.random.default_rng(seed)
    walls = walls if walls is not None else build_walls(m)
    aps = in_frame(aps, m.require_frame())  # the APs' file may have another root node
    if at is not None:
        pos, lvl = at
    else:
        pos, lvl = _path_points(m, points, levels, corridors_only)
    z = np.array([m.elevation(int(v)) for v in lvl]) + DEFAULT_RX_HEIGHT_M
    radios = radios_of(aps, rng)
    # Each wall gets its own loss, a random factor of the band's mean (walls differ).
    factor = {lv: np.clip(1.0 + rng.normal(0.0, physics.wall_spread, len(w.segments)), 0.2, None)
              for lv, w in walls.levels.items()}
    if physics.outline_factor != 1.0:
        outline = WALL_KINDS.index("outline")
        factor = {lv: np.where(walls.levels[lv].kind == outline, f * physics.outline_factor, f)
                  for lv, f in factor.items()}
    # Their own stream, so that a world without offsets simulates as before.
    tx = np.random.default_rng([seed, 1]).normal(0.0, physics.tx_offset_sd, len(aps))
    tx -= tx.mean() if len(tx) else 0.0
    placed = [i for i, ap in enumerate(aps) if ap.level is not None]
    ap_xy = np.array([[aps[i].x, aps[i].y] for i in placed]).reshape(-1, 2)
    ap_lv = np.array([aps[i].level for i in placed], dtype=np.int64)
    ap_z = np.array([m.elevation(int(aps[i].level or 0)) + ap_height(aps[i].tags) for i in placed])
    links = LinkGeometry(m, walls, ap_xy, ap_lv, ap_z, wall_weights=factor)
    row_of = {i: k for k, i in enumerate(placed)}
    sd_corr, sd_white = sigma * math.sqrt(CORRELATED_SHARE), sigma * math.sqrt(1.0 - CORRELATED_SHARE)
    # The radios of one AP see much the same obstacles: they share most of their shadowing.
    # The levels whose shadowing is drawn are part of the world: walks elsewhere on the same levels pass them.
    world_levels = sorted(int(v) for v in (field_levels if field_levels is not None else np.unique(lvl)))
    if not {int(v) for v in np.unique(lvl)} <= set(world_levels):
        raise ValueError("positions on levels whose shadowing is not drawn")
    fields = {(ap, lv): (_Field(rng), _Field(rng)) for ap in {r.ap for r in radios} for lv in world_levels}
    geometry: dict[int, tuple[FloatArray, FloatArray, FloatArray]] = {}
    heard_fp: list[npt.NDArray[np.int64]] = []
    heard_bssid: list[str] = []
    heard_rssi: list[FloatArray] = []
    heard_freq: list[int] = []
    for radio in radios:
        if radio.ap not in row_of:
            continue
        if radio.ap not in geometry:
            d, _, weighted_walls, floors = links.links(np.full(len(pos), row_of[radio.ap]), pos, lvl, z)
            geometry[radio.ap] = (d, weighted_walls, floors)
        d, weighted_walls, floors = geometry[radio.ap]
        truth = physics.bands[radio.band]
        shadow = np.zeros(len(pos))
        for lv in np.unique(lvl):
            sel = lvl == lv
            shared, own = fields[(radio.ap, int(lv))]
            shadow[sel] = (math.sqrt(0.8) * shared(pos[sel]) + math.sqrt(0.2) * own(pos[sel])) * sd_corr
        rssi = (truth.rssi0 - 10 * truth.n * np.log10(np.maximum(d, 1.0)) - truth.wall_loss * weighted_walls
                - truth.floor_loss * floors + shadow + rng.normal(0.0, sd_white, len(pos))
                + tx[radio.ap] + physics.rx_offset)
        j = np.flatnonzero(rssi >= SENSITIVITY_DBM)
        for b in radio.bssids:
            # Virtual interfaces of one radio read within about a dB of each other, in 0.5 dB steps.
            value = np.round((rssi[j] + rng.normal(0.0, 0.5, len(j))) * 2) / 2
            value = np.minimum(value, RSSI_VALID_DBM[1])  # a receiver saturates; and so the output validates
            keep = value >= SENSITIVITY_DBM
            heard_fp.append(j[keep])
            heard_rssi.append(value[keep])
            heard_bssid += [b] * int(keep.sum())
            heard_freq += [radio.freq] * int(keep.sum())
    fp_all = np.concatenate(heard_fp) if heard_fp else np.zeros(0, dtype=np.int64)
    rssi_all = np.concatenate(heard_rssi) if heard_rssi else np.zeros(0)
    order = np.argsort(fp_all, kind="stable")
    bounds = np.searchsorted(fp_all[order], np.arange(len(pos) + 1))
    start, end = drive_times(pos, lvl)
    out = []
    for k in range(len(pos)):
        idx = order[bounds[k]:bounds[k + 1]].tolist()
        if idx:  # a scan that heard nothing is not a fingerprint
            readings = tuple((heard_bssid[i], float(rssi_all[i]), heard_freq[i]) for i in idx)
            out.append(SimulatedFingerprint(float(pos[k, 0]), float(pos[k, 1]), int(lvl[k]), readings,
                                            int(start[k]), int(end[k])))
    return SimulatedSurvey(out, radios, len(pos), pos, lvl, start, end, tuple(world_levels), tuple(tx.tolist()))


def survey_recording(m: OsmAgMap, survey: SimulatedSurvey) -> Recording:
    """The raw recording of a simulated survey: a scan at each fingerprint's start, and the path driven.

    The trajectory holds two poses per position, as the robot arrives and as it leaves.
    """
    assert survey.path_xy is not None and survey.path_level is not None
    assert survey.path_start_ns is not None and survey.path_end_ns is not None
    n = len(survey.path_xy)
    level = np.repeat(survey.path_level, 2)
    return Recording(
        scan_time_ns=np.array([fp.time_start_ns for fp in survey.fingerprints], dtype=np.int64),
        readings=[[(b, r, float(f)) for b, r, f in fp.readings] for fp in survey.fingerprints],
        time_ns=np.column_stack([survey.path_start_ns, survey.path_end_ns]).ravel(),
        xy=np.repeat(survey.path_xy, 2, axis=0), z=np.array([m.elevation(int(v)) for v in level]),
        level=level, yaw=np.full(2 * n, np.nan),
    )


def _path_points(m: OsmAgMap, points: int, levels: Collection[int] | None, corridors_only: bool = False
                 ) -> tuple[FloatArray, npt.NDArray[np.int64]]:
    path = [p for p in survey_path(m, corridors_only=corridors_only) if levels is None or p[2] in levels]
    if not path:
        raise InsufficientDataError(f"the map has no {'corridors' if corridors_only else 'areas'} to drive through"
                                    + (" on those levels" if levels else ""))
    if len(path) < points:
        denser = survey_path(m, spacing=max(MIN_SPACING_M, len(path) / points), corridors_only=corridors_only)
        path = [p for p in denser if levels is None or p[2] in levels]
    chosen = np.linspace(0, len(path) - 1, min(points, len(path))).round().astype(int)
    pos = np.array([path[i][:2] for i in chosen])
    lvl = np.array([path[i][2] for i in chosen], dtype=np.int64)
    return pos, lvl


#: Simulated walks: walking speed (m/s), time between scans (s), scans a walk.
WALK_SPEED, WALK_PERIOD_S, WALK_SCANS = 0.7, 2.0, 40
#: Odometry noise of simulated walks: scale error (share of each step) and white noise per step (m).
ODOMETRY_SCALE_NOISE, ODOMETRY_NOISE_M = 0.03, 0.05


@dataclass(frozen=True)
class SimulatedWalk:
    """A walk along the robot path: per scan its time (s from the start), true position and level, readings.

    ``fingerprints[k]`` is None where the scan heard no AP.  ``odometry`` is
    the true path with drift, in a frame turned by ``heading`` (rad) and
    starting at its origin, as a robot's odometry would report it.
    """

    time_s: FloatArray
    xy: FloatArray
    level: npt.NDArray[np.int64]
    fingerprints: tuple[SimulatedFingerprint | None, ...]
    odometry: FloatArray
    heading: float


def simulate_walks(
    m: OsmAgMap, aps: Sequence[AccessPoint], count: int, *, sigma: float = 6.0, seed: int = 0,
    levels: Collection[int] | None = None, scans: int = WALK_SCANS, speed: float = WALK_SPEED,
    period_s: float = WALK_PERIOD_S, walls: WallMap | None = None, field_levels: Collection[int] | None = None,
    physics: Physics | None = None,
) -> list[SimulatedWalk]:
    """``count`` walks of ``scans`` scans along the robot path, in the world of :func:`simulate_survey`.

    The world is the one ``seed`` and ``physics`` give.
    A walk is a run of the path without a jump between areas, sampled every
    ``speed * period_s`` metres; fewer walks come back when the path has
    fewer such runs, and shorter ones when it has no run that long.
    ``field_levels`` are the survey's (default: every level the path visits,
    as a survey of all levels has them).
    Raises InsufficientDataError if there is nowhere to drive.
    """
    step = speed * period_s
    path = [p for p in survey_path(m, spacing=step) if levels is None or p[2] in levels]
    if not path:
        raise InsufficientDataError("the map has no areas to drive through" + (" on those levels" if levels else ""))
    xy = np.array([p[:2] for p in path])
    lv = np.array([p[2] for p in path], dtype=np.int64)
    jump = (np.hypot(*np.diff(xy, axis=0).T) > 2.0 * step) | (np.diff(lv) != 0)
    starts = np.concatenate(([0], np.flatnonzero(jump) + 1, [len(xy)]))
    runs = list(pairwise(starts.tolist()))
    # On a small map a walk is as long as the longest run of the path.
    scans = min(scans, max(b - a for a, b in runs))
    runs = [(a, b) for a, b in runs if b - a >= scans]
    rng = np.random.default_rng([seed, 1])  # apart from the world's own draws
    picked: list[int] = rng.choice(len(runs), min(count, len(runs)), replace=False).tolist() if runs else []
    chosen = []
    for r in picked:
        a, b = runs[int(r)]
        first = int(rng.integers(a, b - scans + 1))
        chosen.append(np.arange(first, first + scans))
    if not chosen:
        return []
    idx = np.concatenate(chosen)
    world = field_levels if field_levels is not None else sorted({int(v) for v in lv})
    survey = simulate_survey(m, aps, sigma=sigma, seed=seed, walls=walls, at=(xy[idx], lv[idx]),
                             field_levels=world, physics=physics)
    heard = {(fp.x, fp.y, fp.level): fp for fp in survey.fingerprints}
    out = []
    for sel in chosen:
        true = xy[sel]
        heading = float(rng.uniform(-math.pi, math.pi))
        steps = np.diff(true, axis=0)
        steps = steps * (1.0 + rng.normal(0.0, ODOMETRY_SCALE_NOISE, (len(steps), 1)))
        steps += rng.normal(0.0, ODOMETRY_NOISE_M, steps.shape)
        c, s = math.cos(heading), math.sin(heading)
        path_odo = np.vstack([np.zeros((1, 2)), np.cumsum(steps, axis=0)]) @ np.array([[c, -s], [s, c]])
        out.append(SimulatedWalk(
            np.arange(scans, dtype=np.float64) * period_s, true, lv[sel],
            tuple(heard.get((float(x), float(y), int(v))) for (x, y), v in zip(true, lv[sel], strict=True)),
            path_odo, heading))
    return out


def record_radios(aps: Sequence[AccessPoint], survey: SimulatedSurvey) -> None:
    """List on each AP node of ``aps`` the BSSIDs the simulation gave its radios, on bands it lists none of.

    ``aps`` are the APs the survey was simulated from: their nodes then hold
    the truth an AP map can be compared with.
    """
    for radio in survey.radios:
        node = aps[radio.ap].element
        if not any(k.lower().startswith(f"osmag:wifi:bssid:{radio.band.lower()}:") for k, _ in node.tags):
            set_bssids(node, radio.band, radio.bssids)


def apply_survey(m: OsmAgMap, survey: SimulatedSurvey) -> tuple[int, int]:
    """Turn ``m``'s document into the survey: its AP and fingerprint nodes out, the survey's in.

    The AP nodes are the truth, and old fingerprints another survey.  Returns
    the numbers of AP and fingerprint nodes removed.
    """
    doc, frame = m.document, m.require_frame()
    # The survey holds neither the AP truth nor fingerprints of another survey, placed or not.
    aps = [ap.element for ap in (*m.access_points, *m.unplaced_access_points)]
    fingerprints = [fp.element for fp in (*m.fingerprints, *m.unplaced_fingerprints)]
    doc.remove_all(aps + fingerprints)
    placer = NodePlacer.for_map(m)  # off the positions other nodes hold (a door's node)
    for fp in survey.fingerprints:
        times = [("time_start_ns", str(fp.time_start_ns)), ("time_end_ns", str(fp.time_end_ns))]
        add_fingerprint(doc, frame, fp.x, fp.y, fp.level, fp.readings, times if fp.time_start_ns else (),
                        placer=placer)
    return len(aps), len(fingerprints)


def hand_placed(aps: Sequence[AccessPoint], per_level: int = 4) -> list[AccessPoint]:
    """APs to play the few a mapper places by hand to fit the model: per level, spread from west to east."""
    out: list[AccessPoint] = []
    for level in sorted({a.level for a in aps if a.level is not None}):
        on = sorted((a for a in aps if a.level == level), key=lambda a: a.x)
        picks = sorted({round(k * (len(on) - 1) / max(per_level - 1, 1)) for k in range(per_level)})
        out += [on[i] for i in picks]
    return out
