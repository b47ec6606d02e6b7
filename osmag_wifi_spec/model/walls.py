"""Walls and floors of an osmAG map, in the local metric frame.

The walls of a level are the boundary segments of its areas, with

* shared edges merged: neighbouring areas draw the wall between them twice,
  through the same nodes or, in maps traced from CAD plans, as two parallel
  edges a wall's thickness apart (about 0.2 m in the ShanghaiTech map); either
  way a ray through that wall must count it once;
* doors cut out: a passage's two nodes lie on the wall it opens, and the
  part of the wall between them is removed.

Floors are the horizontal slabs between levels, at each level's elevation,
under the footprint of that level's areas.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import shapely

from osmag_wifi_spec.model.osmag import OsmAgMap, Passage

FloatArray = npt.NDArray[np.float64]

#: Parallel edges within this distance are the two faces of one wall.
WALL_THICKNESS_M = 0.35
MERGE_ANGLE_RAD = math.radians(2.0)
#: Collinear pieces closer than this along their line are one wall.
MERGE_GAP_M = 0.03
#: A passage opens a wall it lies on within this distance (metres).
DOOR_TOLERANCE_M = 0.3
#: Wall pieces shorter than this (left over by cuts and merges) are dropped.
MIN_WALL_M = 0.02


@dataclass(frozen=True)
class LevelWalls:
    """The walls of one level."""

    level: int
    #: (N, 4) array of x1, y1, x2, y2 in metres.
    segments: FloatArray
    #: Union of the level's areas (None when it has no valid area).
    footprint: shapely.Geometry | None
    #: Floor height above the lowest level's floor, and floor-to-floor height.
    elevation_m: float
    height_m: float


@dataclass(frozen=True)
class WallMap:
    """Walls of every level and the floor slabs between them."""

    levels: dict[int, LevelWalls]

    @property
    def wall_count(self) -> int:
        """Number of wall segments on all levels."""
        return sum(len(lv.segments) for lv in self.levels.values())


def build_walls(m: OsmAgMap) -> WallMap:
    """Walls and floors of map ``m``; passages open the walls they lie on."""
    out: dict[int, LevelWalls] = {}
    for number, level in sorted(m.levels.items()):
        areas = [a for a in m.areas_on(number) if len(a.xy) >= 2 and np.isfinite(a.xy).all()]
        segs = _ring_edges([a.xy for a in areas])
        # A merged wall sits at its faces' mean line, which can bring it within
        # a thickness of pieces it did not touch before; merge until settled.
        for _ in range(5):
            merged = merge_collinear(segs)
            if len(merged) == len(segs):
                break
            segs = merged
        doors = [
            p.xy for p in m.passages
            if len(p.xy) == 2 and np.isfinite(p.xy).all() and _on_level(p, number)
        ]
        if doors:
            segs = cut_openings(segs, np.array([d.ravel() for d in doors]))
        polys = [a.valid_polygon for a in areas if a.valid_polygon is not None]
        footprint = shapely.union_all(polys) if polys else None
        if footprint is not None:
            shapely.prepare(footprint)
        out[number] = LevelWalls(number, segs, footprint, level.elevation_m, level.height_m)
    return WallMap(out)


def _on_level(p: Passage, number: int) -> bool:
    a, b = p.from_area, p.to_area
    if a is not None and b is not None and a.level is not None and b.level is not None and a.level != b.level:
        return False  # a stair flight between levels opens no wall
    return p.level == number or (a is not None and a.level == number)


def _ring_edges(rings: list[FloatArray]) -> FloatArray:
    if not rings:
        return np.zeros((0, 4))
    parts = [np.hstack([r, np.roll(r, -1, axis=0)]) for r in rings if len(r) >= 2]
    segs = np.vstack(parts) if parts else np.zeros((0, 4))
    length = np.hypot(segs[:, 2] - segs[:, 0], segs[:, 3] - segs[:, 1])
    return segs[length > MIN_WALL_M]


def _directions(segs: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Unit direction of each segment, turned to an angle in [0, pi)."""
    theta = np.mod(np.arctan2(segs[:, 3] - segs[:, 1], segs[:, 2] - segs[:, 0]), np.pi)
    return np.cos(theta), np.sin(theta)


def merge_collinear(segs: FloatArray) -> FloatArray:
    """Merge overlapping segments of one wall (same line, or its two faces), so it counts once.

    Examples
    --------
    >>> merge_collinear(np.array([[0, 0, 4, 0], [4, 0, 2, 0], [6, 0, 8, 0.0]])).tolist()
    [[0.0, 0.0, 4.0, 0.0], [6.0, 0.0, 8.0, 0.0]]
    >>> merge_collinear(np.array([[0, 0, 4, 0], [1, 0.2, 5, 0.2]])).tolist()  # two faces of a wall
    [[0.0, 0.1, 5.0, 0.1]]
    """
    if len(segs) == 0:
        return segs
    ux, uy = _directions(segs)
    lines = shapely.linestrings(segs.reshape(-1, 2, 2))
    near_i, near_j = shapely.STRtree(lines).query(lines, predicate="dwithin", distance=WALL_THICKNESS_M)
    # Faces and pieces join transitively: a long face may link two short
    # ones that do not overlap each other, whatever the input order.
    parent = list(range(len(segs)))

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i, j in zip(near_i.tolist(), near_j.tolist(), strict=True):
        if i < j and root(i) != root(j) and _same_line(segs[i], segs[j]):
            parent[root(j)] = root(i)
    groups: dict[int, list[int]] = {}
    for i in range(len(segs)):
        groups.setdefault(root(i), []).append(i)
    out: list[list[float]] = []
    for members in sorted(groups.values()):
        first = members[0]
        out += _union_on_line(segs[members], float(ux[first]), float(uy[first]))
    return np.array(out, dtype=float).reshape(-1, 4)


def _union_on_line(group: FloatArray, ux: float, uy: float) -> list[list[float]]:
    """Union of a wall's segments, along the line through their mean offset."""
    nx, ny = -uy, ux
    off = float(np.mean(np.concatenate([group[:, 0] * nx + group[:, 1] * ny, group[:, 2] * nx + group[:, 3] * ny])))
    ox, oy = off * nx, off * ny
    t = np.column_stack([group[:, 0] * ux + group[:, 1] * uy, group[:, 2] * ux + group[:, 3] * uy])
    t.sort(axis=1)
    t = t[np.argsort(t[:, 0])]
    out = []
    start, end = t[0].tolist()
    for a, b in t[1:].tolist():
        if a <= end + MERGE_GAP_M:
            end = max(end, b)
        else:
            out.append([ox + start * ux, oy + start * uy, ox + end * ux, oy + end * uy])
            start, end = a, b
    out.append([ox + start * ux, oy + start * uy, ox + end * ux, oy + end * uy])
    return out


def _same_line(a: FloatArray, b: FloatArray) -> bool:
    """Whether ``b`` is parallel to ``a`` and within a wall's thickness of its line, and they overlap."""
    ta = math.atan2(a[3] - a[1], a[2] - a[0]) % math.pi
    tb = math.atan2(b[3] - b[1], b[2] - b[0]) % math.pi
    diff = abs(ta - tb)
    if min(diff, math.pi - diff) > MERGE_ANGLE_RAD:
        return False
    ux, uy = math.cos(ta), math.sin(ta)
    if (abs(-uy * (b[0] - a[0]) + ux * (b[1] - a[1])) > WALL_THICKNESS_M
            or abs(-uy * (b[2] - a[0]) + ux * (b[3] - a[1])) > WALL_THICKNESS_M):
        return False
    ta0, ta1 = sorted((0.0, (a[2] - a[0]) * ux + (a[3] - a[1]) * uy))
    tb0, tb1 = sorted(((b[0] - a[0]) * ux + (b[1] - a[1]) * uy, (b[2] - a[0]) * ux + (b[3] - a[1]) * uy))
    return bool(tb0 <= ta1 + MERGE_GAP_M and ta0 <= tb1 + MERGE_GAP_M)


def cut_openings(segs: FloatArray, openings: FloatArray, tolerance: float = DOOR_TOLERANCE_M) -> FloatArray:
    """Remove from each wall the part an opening (door segment) lies on.

    Examples
    --------
    >>> cut_openings(np.array([[0, 0, 10, 0.0]]), np.array([[4, 0, 5, 0.0]])).tolist()
    [[0.0, 0.0, 4.0, 0.0], [5.0, 0.0, 10.0, 0.0]]
    """
    if len(segs) == 0 or len(openings) == 0:
        return segs
    ax, ay, bx, by = segs.T
    length = np.hypot(bx - ax, by - ay)
    ux, uy = (bx - ax) / length, (by - ay) / length
    pieces: list[list[tuple[float, float]]] = [[(0.0, float(L))] for L in length]
    for px, py, qx, qy in openings.tolist():
        # Distance of both door ends from each wall's line, and their position along it.
        dp = np.abs(-uy * (px - ax) + ux * (py - ay))
        dq = np.abs(-uy * (qx - ax) + ux * (qy - ay))
        tp = ux * (px - ax) + uy * (py - ay)
        tq = ux * (qx - ax) + uy * (qy - ay)
        lo, hi = np.minimum(tp, tq), np.maximum(tp, tq)
        hit = (dp <= tolerance) & (dq <= tolerance) & (hi > 0) & (lo < length) & (hi - lo > MIN_WALL_M)
        for i in np.flatnonzero(hit).tolist():
            kept = []
            for a, b in pieces[i]:
                if lo[i] > a:
                    kept.append((a, min(b, float(lo[i]))))
                if hi[i] < b:
                    kept.append((max(a, float(hi[i])), b))
            pieces[i] = [(a, b) for a, b in kept if b - a > MIN_WALL_M]
    out = [
        [ax[i] + a * ux[i], ay[i] + a * uy[i], ax[i] + b * ux[i], ay[i] + b * uy[i]]
        for i, parts in enumerate(pieces) for a, b in parts
    ]
    return np.array(out, dtype=float).reshape(-1, 4)
