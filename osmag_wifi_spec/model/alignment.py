"""Where a survey trajectory recorded in its own frame (SLAM odometry) lies on the map.

Three ways to a 2-D transform from the trajectory's frame into the map's local frame,
``map = scale * R(yaw) * p + (x, y)``:

* **given** (:meth:`Transform2D.parse`): ``x,y,yaw[,scale]``, yaw in degrees counter-clockwise;
* **control points** (:func:`fit_control_points`): two or more trajectory points whose map
  positions are known; the least-squares rigid (or, with ``similarity``, scaled) fit of
  Umeyama (1991), with its residuals;
* **alignment** (:func:`align_trajectory`): the rigid transform under which the trajectory
  runs inside the walkable areas of its levels and crosses walls only through passages.
  A coarse search tries every rotation (2° apart) and, for each at once, every shift on
  a 1 m grid: the number of the trajectory's cells that land in walkable cells is one FFT
  cross-correlation per level.  The best few distinct answers are then refined by
  Nelder-Mead on a smooth score: each point's signed distance to the edge of the walkable
  areas (inside: ``tanh(d / CLEARANCE_M)``, so a robot keeping clear of walls scores higher;
  outside: ``-OUTSIDE_WEIGHT * d / CLEARANCE_M``), less a penalty per wall crossed between
  consecutive poses at most :data:`MAX_STEP_M` apart (longer steps are gaps in the
  recording, not paths).  Two answers that score nearly alike (a symmetric building) are
  both reported, and the alignment is then called ambiguous.

The fraction of points outside every area of their level (all areas, as ``validate``
counts them) is :func:`outside_fraction`; the import refuses a survey above
:data:`MAX_OUTSIDE_SHARE` of it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import shapely

from osmag_wifi_spec.errors import ControlPointError, InsufficientDataError, OsmAgParameterError
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.walls import WallMap, build_walls

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

#: A survey with more of its fingerprints than this outside every area of their level is refused.
MAX_OUTSIDE_SHARE = 0.10
#: Coarse search: rotation step (degrees) and cell size (m).
COARSE_STEP_DEG = 2.0
COARSE_CELL_M = 1.0
#: Distinct coarse answers refined.
REFINED = 6
#: Scale (m) of the clearance score: a point this far inside the walkable areas scores 0.76 of the most.
CLEARANCE_M = 1.0
#: A point outside costs this much per CLEARANCE_M outside.
OUTSIDE_WEIGHT = 4.0
#: Steps between consecutive poses longer than this (m) are gaps: their walls do not count.
MAX_STEP_M = 2.0
#: Score lost per wall crossed, as a share of one point's score.
CROSSING_PENALTY = 2.0
#: Points kept along the trajectory are at least this far (m) apart; at most MAX_POINTS of them.
THIN_M = 0.5
MAX_POINTS = 4000
#: Two answers differ when their rotations differ by more than this (degrees) or their shifts by more (m).
DISTINCT_DEG, DISTINCT_M = 5.0, 2.0
#: A second answer scoring at least this share of the best's makes the alignment ambiguous.
AMBIGUOUS_SHARE = 0.9


@dataclass(frozen=True)
class Transform2D:
    """``map = scale * R(yaw) * p + (x, y)``: a trajectory point ``p`` in the map's local frame.

    Examples
    --------
    >>> t = Transform2D.parse("10,-5,90")
    >>> t.apply(np.array([[1.0, 0.0]])).round(9).tolist()
    [[10.0, -4.0]]
    >>> t.to_tag()
    '10,-5,90,1'
    """

    x: float = 0.0
    y: float = 0.0
    #: Rotation, degrees counter-clockwise.
    yaw_deg: float = 0.0
    scale: float = 1.0

    def __post_init__(self) -> None:
        if not all(math.isfinite(v) for v in (self.x, self.y, self.yaw_deg, self.scale)):
            raise OsmAgParameterError("a transform's x, y, yaw and scale must be finite numbers", param="transform")
        if not 1e-6 < self.scale < 1e6:
            raise OsmAgParameterError(f"scale {self.scale:g} is not a positive factor", param="transform")

    @classmethod
    def parse(cls, text: str) -> Transform2D:
        """``x,y,yaw[,scale]``: metres, degrees, a factor.

        Raises
        ------
        OsmAgParameterError
            If it is not three or four finite numbers, or the scale is not positive.
        """
        parts = [p.strip() for p in text.split(",")]
        try:
            values = [float(p) for p in parts]
        except ValueError:
            values = []
        if len(values) not in (3, 4):
            raise OsmAgParameterError(f"{text!r} is not x,y,yaw[,scale] (metres, degrees, a factor), such as "
                                      "12.5,-3,90", param="transform")
        return cls(*values)

    @property
    def yaw(self) -> float:
        """The rotation in radians."""
        return math.radians(self.yaw_deg)

    def apply(self, xy: npt.ArrayLike) -> FloatArray:
        """Points (N, 2) of the trajectory's frame in the map's frame."""
        p = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        c, s = math.cos(self.yaw) * self.scale, math.sin(self.yaw) * self.scale
        out: FloatArray = np.column_stack([c * p[:, 0] - s * p[:, 1] + self.x, s * p[:, 0] + c * p[:, 1] + self.y])
        return out

    def to_tag(self) -> str:
        """``x,y,yaw,scale`` as stored on the root node (millimetres, 1e-4 degrees)."""
        return ",".join(_short(v, d) for v, d in ((self.x, 3), (self.y, 3), (self.yaw_deg, 4), (self.scale, 6)))

    def describe(self) -> str:
        """For people: ``rotated 30.00°, shifted (12.50, -3.00) m[, scaled 1.0200]``."""
        text = f"rotated {self.yaw_deg:.2f}°, shifted ({self.x:.2f}, {self.y:.2f}) m"
        return text + (f", scaled {self.scale:.4f}" if self.scale != 1.0 else "")


def _short(value: float, digits: int) -> str:
    text = f"{round(value, digits):.{digits}f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


@dataclass(frozen=True)
class ControlFit:
    """A transform fitted to control points, and how far each pair ends up from its map position."""

    transform: Transform2D
    residuals_m: FloatArray

    @property
    def rms_m(self) -> float:
        """Root-mean-square residual (m)."""
        return float(np.sqrt(np.mean(self.residuals_m ** 2)))

    @property
    def max_m(self) -> float:
        """Largest residual (m)."""
        return float(self.residuals_m.max())


def fit_control_points(src: npt.ArrayLike, dst: npt.ArrayLike, *, similarity: bool = False) -> ControlFit:
    """The least-squares transform taking trajectory points ``src`` (N, 2) onto map points ``dst``.

    Rigid (rotation and shift), or with ``similarity`` also a scale (Umeyama 1991).

    Raises
    ------
    ControlPointError
        With fewer than two pairs, or when the trajectory points or the map points all coincide.

    Examples
    --------
    >>> fit = fit_control_points([[0, 0], [1, 0], [0, 2]], [[5, 5], [5, 6], [3, 5]])
    >>> fit.transform.to_tag(), round(fit.rms_m, 9)
    ('5,5,90,1', 0.0)
    """
    p, q = np.asarray(src, dtype=np.float64).reshape(-1, 2), np.asarray(dst, dtype=np.float64).reshape(-1, 2)
    if len(p) < 2 or len(p) != len(q):
        raise ControlPointError(f"{len(p)} control point pair(s): a fit needs two or more")
    mp, mq = p.mean(axis=0), q.mean(axis=0)
    a, b = p - mp, q - mq
    var = float((a ** 2).sum()) / len(p)
    if var < 1e-12:
        raise ControlPointError("the control points' trajectory positions all coincide, so no rotation "
                                    "can be fitted", hint="give pairs at least a few metres apart")
    if float((b ** 2).sum()) / len(q) < 1e-12:
        raise ControlPointError("the control points' map positions all coincide, so no rotation or scale "
                                    "can be fitted", hint="give pairs at least a few metres apart")
    cov = b.T @ a / len(p)
    u, d, vt = np.linalg.svd(cov)
    sign = np.diag([1.0, 1.0 if np.linalg.det(u @ vt) >= 0 else -1.0])
    rot = u @ sign @ vt
    scale = float(np.trace(np.diag(d) @ sign) / var) if similarity else 1.0
    shift = mq - scale * rot @ mp
    t = Transform2D(float(shift[0]), float(shift[1]), math.degrees(math.atan2(rot[1, 0], rot[0, 0])), scale)
    return ControlFit(t, np.hypot(*(t.apply(p) - q).T))


class LevelAreas:
    """The areas of each level of a map, for point-in-area tests: all areas, and the walkable ones.

    Walkable areas are those a robot drives in: every area but the ``structure`` outlines
    (which hold the whole building), or all of them on a level of outlines only.
    """

    def __init__(self, m: OsmAgMap, walls: WallMap | None = None) -> None:
        self.walls = walls if walls is not None else build_walls(m)
        self.any: dict[int, shapely.Geometry] = {}
        self.walkable: dict[int, shapely.Geometry] = {}
        for level in sorted(m.levels):
            areas = [a for a in m.areas_on(level) if a.valid_polygon is not None]
            if not areas:
                continue
            self.any[level] = shapely.union_all([a.valid_polygon for a in areas])
            walk = [a.valid_polygon for a in areas if a.area_type != "structure"]
            self.walkable[level] = shapely.union_all(walk) if walk else self.any[level]
        for g in (*self.any.values(), *self.walkable.values()):
            shapely.prepare(g)
        self._edges = {lv: g.boundary for lv, g in self.walkable.items()}

    def inside_any(self, xy: FloatArray, level: IntArray) -> npt.NDArray[np.bool_]:
        """Whether each point lies in some area of its level (on an edge counts)."""
        out = np.zeros(len(xy), dtype=bool)
        for lv, g in self.any.items():
            sel = level == lv
            if sel.any():
                out[sel] = shapely.intersects_xy(g, xy[sel, 0], xy[sel, 1])
        return out

    def signed_distance(self, xy: FloatArray, level: IntArray) -> FloatArray:
        """Distance (m) of each point to the edge of its level's walkable areas: positive inside.

        A point on a level without areas is far outside (-100 m).
        """
        out = np.full(len(xy), -100.0)
        for lv, g in self.walkable.items():
            sel = np.flatnonzero(level == lv)
            if len(sel):
                d = shapely.distance(self._edges[lv], shapely.points(xy[sel]))
                out[sel] = np.where(shapely.contains_xy(g, xy[sel, 0], xy[sel, 1]), d, -d)
        return out


def outside_fraction(areas: LevelAreas, xy: FloatArray, level: IntArray) -> float:
    """Share of points outside every area of their level."""
    return float((~areas.inside_any(xy, level)).mean()) if len(xy) else 0.0


@dataclass(frozen=True)
class AlignedPose:
    """One answer of the alignment: the transform, and how the trajectory lies under it."""

    transform: Transform2D
    #: Refined score: the mean of the points' clearance scores less the crossing penalties (at most 1).
    score: float
    #: Share of the trajectory's points inside the walkable areas of their level.
    inside: float
    #: Walls crossed between consecutive poses (steps up to MAX_STEP_M).
    crossings: int

    def to_json(self) -> dict[str, object]:
        """As in ``import-fingerprints --format json``."""
        t = self.transform
        return {"x": round(t.x, 3), "y": round(t.y, 3), "yaw_deg": round(t.yaw_deg, 4), "scale": t.scale,
                "score": round(self.score, 4), "inside": round(self.inside, 4), "crossings": self.crossings}


@dataclass(frozen=True)
class Alignment:
    """The best answer, the best distinct other one, and whether they are too close to choose."""

    best: AlignedPose
    second: AlignedPose | None
    #: Trajectory points the search used (after thinning).
    points: int

    @property
    def ambiguous(self) -> bool:
        """Whether a distinct second answer scores nearly as well (a symmetric building)."""
        return self.second is not None and self.second.score >= AMBIGUOUS_SHARE * self.best.score


def thin_path(xy: FloatArray, level: IntArray) -> IntArray:
    """Indices of poses at least :data:`THIN_M` apart along the path, at most :data:`MAX_POINTS` of them.

    A level change keeps a pose.  So a robot standing still, or a 100 Hz trajectory, weighs no more than its path.
    """
    keep = [0] if len(xy) else []
    last = 0
    for i in range(1, len(xy)):  # one pass in Python over poses, not over walls; thinned once per import
        if level[i] != level[last] or math.hypot(xy[i, 0] - xy[last, 0], xy[i, 1] - xy[last, 1]) >= THIN_M:
            keep.append(i)
            last = i
    idx = np.array(keep, dtype=np.int64)
    if len(idx) > MAX_POINTS:
        idx = idx[np.linspace(0, len(idx) - 1, MAX_POINTS).round().astype(np.int64)]
    return idx


def align_trajectory(m: OsmAgMap, xy: npt.ArrayLike, level: npt.ArrayLike, *, areas: LevelAreas | None = None,
                     progress: Callable[[int], None] | None = None) -> Alignment:
    """The rigid transform that puts a trajectory (poses in time order) on the map (see the module docstring).

    ``progress`` is called with 1 per rotation tried.

    Raises
    ------
    InsufficientDataError
        If fewer than three poses lie on levels with areas, or they all coincide.
    """
    from scipy.optimize import minimize

    areas = areas if areas is not None else LevelAreas(m)
    p_all = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    lv_all = np.asarray(level, dtype=np.int64).ravel()
    on = np.isin(lv_all, list(areas.walkable))
    idx = thin_path(p_all[on], lv_all[on])
    p, lv = p_all[on][idx], lv_all[on][idx]
    if len(p) < 3 or float(np.ptp(p, axis=0).max()) < 1.0:
        raise InsufficientDataError(f"{len(p)} distinct trajectory position(s) on levels with areas: too few to "
                                    "align", hint="give the transform, or control points")
    step = np.hypot(*np.diff(p, axis=0).T)
    walk = (step <= MAX_STEP_M) & (lv[1:] == lv[:-1])
    centre = p.mean(axis=0)
    pc = p - centre
    levels = sorted(set(lv.tolist()))
    from osmag_wifi_spec.localization.crossings import WallIndex

    index = {k: WallIndex(areas.walls.levels[k].segments) for k in levels if k in areas.walls.levels}

    def crossings(q: FloatArray) -> int:
        total = 0
        for k, wall_index in index.items():
            sel = np.flatnonzero(walk & (lv[:-1] == k))
            if len(sel):
                total += int(wall_index.count(q[sel], q[sel + 1]).sum())
        return total

    def score(v: FloatArray) -> tuple[float, FloatArray]:
        q = _pose(v).apply(pc)
        d = areas.signed_distance(q, lv)
        per_point = np.where(d >= 0, np.tanh(d / CLEARANCE_M), OUTSIDE_WEIGHT * d / CLEARANCE_M)
        return float(per_point.mean()) - CROSSING_PENALTY * crossings(q) / len(q), q

    coarse = _coarse(areas, pc, lv, levels, progress)
    refined: list[AlignedPose] = []
    for v0 in coarse:
        simplex = v0 + np.array([[0.0, 0, 0], [COARSE_STEP_DEG, 0, 0], [0, COARSE_CELL_M, 0], [0, 0, COARSE_CELL_M]])
        res = minimize(lambda v: -score(v)[0], v0, method="Nelder-Mead",
                       options={"initial_simplex": simplex, "xatol": 1e-3, "fatol": 1e-7, "maxiter": 600})
        s, q = score(res.x)
        t = _pose(res.x)
        # From the centred trajectory back to the trajectory's own frame: shift by R(yaw) * centre.
        shifted = t.apply(centre[None, :])[0] - t.apply(np.zeros((1, 2)))[0]
        final = Transform2D(t.x - shifted[0], t.y - shifted[1], (t.yaw_deg + 180.0) % 360.0 - 180.0)
        inside = float((areas.signed_distance(q, lv) >= 0).mean())
        refined.append(AlignedPose(final, s, inside, crossings(q)))
    refined.sort(key=lambda a: -a.score)
    best = refined[0]
    second = next((a for a in refined[1:] if _distinct(a.transform, best.transform)), None)
    return Alignment(best, second, len(p))


def _pose(v: FloatArray) -> Transform2D:
    return Transform2D(float(v[1]), float(v[2]), float(v[0]))


def _distinct(a: Transform2D, b: Transform2D) -> bool:
    turn = abs((a.yaw_deg - b.yaw_deg + 180.0) % 360.0 - 180.0)
    return turn > DISTINCT_DEG or math.hypot(a.x - b.x, a.y - b.y) > DISTINCT_M


def _coarse(areas: LevelAreas, pc: FloatArray, lv: IntArray, levels: list[int],
            progress: Callable[[int], None] | None) -> list[FloatArray]:
    """The best distinct (yaw, x, y) of the centred trajectory, from every rotation and every shift on a grid."""
    from scipy import fft

    cell = COARSE_CELL_M
    reach = float(np.hypot(pc[:, 0], pc[:, 1]).max()) + cell
    x0, y0, x1, y1 = shapely.total_bounds(shapely.union_all([areas.walkable[k] for k in levels]))
    x0, y0 = x0 - reach, y0 - reach
    width, height = int((x1 + reach - x0) / cell) + 1, int((y1 + reach - y0) / cell) + 1
    gx, gy = np.meshgrid(x0 + (np.arange(width) + 0.5) * cell, y0 + (np.arange(height) + 0.5) * cell)
    # Every rotated trajectory fits in a square of side 2 * reach: one FFT size, and each mask transformed once.
    side = int(2 * reach / cell) + 2
    shape = (fft.next_fast_len(height + side), fft.next_fast_len(width + side))
    masks = {k: fft.rfft2(shapely.contains_xy(areas.walkable[k], gx, gy).astype(np.float64), shape)
             for k in levels}
    found: list[tuple[float, float, float, float]] = []
    for deg in np.arange(0.0, 360.0, COARSE_STEP_DEG):
        r = Transform2D(yaw_deg=float(deg)).apply(pc)
        lo = r.min(axis=0)
        cells = np.floor((r - lo) / cell).astype(np.int64)
        w, h = (int(v) + 1 for v in cells.max(axis=0))
        spectrum = np.zeros_like(next(iter(masks.values())))
        visited = 0.0
        for k in levels:
            v = np.zeros((h, w))
            sel = lv == k
            v[cells[sel, 1], cells[sel, 0]] = 1.0
            visited += v.sum()
            spectrum += masks[k] * fft.rfft2(v[::-1, ::-1], shape)
        # The correlation of the visited cells with the walkable ones, for every shift (a full convolution).
        total = fft.irfft2(spectrum, shape)[:height + h - 1, :width + w - 1]
        # Peaks of this rotation: the best shift, and the best one away from it (a parallel corridor).
        for _ in range(2):
            iy, ix = np.unravel_index(int(np.argmax(total)), total.shape)
            found.append((float(total[iy, ix]) / visited, float(deg), x0 + (ix - (w - 1)) * cell - lo[0],
                          y0 + (iy - (h - 1)) * cell - lo[1]))
            total[max(iy - 3, 0):iy + 4, max(ix - 3, 0):ix + 4] = -np.inf
        if progress is not None:
            progress(1)
    found.sort(key=lambda f: -f[0])
    picked: list[FloatArray] = []
    for _, deg, sx, sy in found:
        t = Transform2D(sx, sy, deg)
        if all(_distinct(t, _pose(v)) for v in picked):
            picked.append(np.array([deg, sx, sy]))
        if len(picked) == REFINED:
            break
    return picked
