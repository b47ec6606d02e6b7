"""Walls and floors of an osmAG map, in the local metric frame.

The walls of a level are the boundary segments of its areas, with

* shared edges merged: neighbouring areas draw the wall between them twice,
  through the same nodes or, in maps traced from CAD plans, as two parallel
  edges a wall's thickness apart (about 0.2 m in the ShanghaiTech map); either
  way a ray through that wall must count it once;
* doors cut out: a passage's two nodes lie on the wall it opens, and the
  part of the wall between them is removed;
* a kind (:data:`WALL_KINDS`) per wall: ``outline`` where the wall bounds the
  level's mapped building (one side of it lies outside every area of the
  level: an exterior wall), ``inner`` elsewhere; an area tagged
  ``osmAG:WiFi:wall=<kind>`` gives its own walls that kind instead.

Floors are the horizontal slabs between levels, at each level's elevation,
under the footprint of that level's areas.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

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
#: Kinds of wall; a wall's kind is its index here.  ``inner`` (0) is every wall of no other kind.
WALL_KINDS = ("inner", "outline")
#: The area tag by which a mapper chooses the kind of that area's walls.
WALL_KIND_KEY = "osmAG:WiFi:wall"
#: A wall bounds the building where a point this far (m) to one side of it lies outside every area:
#: beyond the gap between the two faces of a wall traced from a CAD plan.
OUTLINE_PROBE_M = 0.5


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
    #: Per segment, its kind: an index into :data:`WALL_KINDS` (None: every wall ``inner``).
    kinds: npt.NDArray[np.int8] | None = field(default=None, repr=False, compare=False)
    #: Spatial index over :attr:`segments` (as line strings, in their order).
    tree: shapely.STRtree = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        lines = shapely.linestrings(self.segments.reshape(-1, 2, 2)) if len(self.segments) else []
        object.__setattr__(self, "tree", shapely.STRtree(lines))
        kinds = np.zeros(len(self.segments), np.int8) if self.kinds is None else np.asarray(self.kinds, np.int8)
        if kinds.shape != (len(self.segments),):
            raise ValueError(f"{kinds.shape} wall kinds for {len(self.segments)} walls")
        object.__setattr__(self, "kinds", kinds)

    @property
    def kind(self) -> npt.NDArray[np.int8]:
        """Per segment, its kind (an index into :data:`WALL_KINDS`)."""
        assert self.kinds is not None  # set in __post_init__
        return self.kinds


@dataclass(frozen=True)
class WallMap:
    """Walls of every level and the floor slabs between them."""

    levels: dict[int, LevelWalls]

    @property
    def wall_count(self) -> int:
        """Number of wall segments on all levels."""
        return sum(len(lv.segments) for lv in self.levels.values())

    def kind_lengths(self) -> dict[int, dict[str, tuple[int, float]]]:
        """Per level and kind, the walls of that kind: (segments, metres)."""
        out = {}
        for level, lw in sorted(self.levels.items()):
            length = np.hypot(lw.segments[:, 2] - lw.segments[:, 0], lw.segments[:, 3] - lw.segments[:, 1])
            out[level] = {name: (int((lw.kind == k).sum()), float(length[lw.kind == k].sum()))
                          for k, name in enumerate(WALL_KINDS)}
        return out


def grid_points(walls: WallMap, spacing: float) -> tuple[FloatArray, npt.NDArray[np.int64]]:
    """Points of a square grid (``spacing`` metres) inside each level's mapped areas: (xy, level)."""
    pts: list[FloatArray] = [np.zeros((0, 2))]
    lvs: list[npt.NDArray[np.int64]] = [np.zeros(0, dtype=np.int64)]
    for level, lw in sorted(walls.levels.items()):
        f = lw.footprint
        if f is None or f.is_empty:
            continue
        x0, y0, x1, y1 = f.bounds
        xs = np.arange(math.floor(x0 / spacing), math.ceil(x1 / spacing) + 1) * spacing
        ys = np.arange(math.floor(y0 / spacing), math.ceil(y1 / spacing) + 1) * spacing
        gx, gy = np.meshgrid(xs, ys)
        p = np.column_stack([gx.ravel(), gy.ravel()])
        p = p[shapely.contains_xy(f, p[:, 0], p[:, 1])]
        pts.append(p)
        lvs.append(np.full(len(p), level, dtype=np.int64))
    return np.vstack(pts), np.concatenate(lvs)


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
        kinds = wall_kinds(segs, footprint, [(a.xy, a.element.tag_dict().get(WALL_KIND_KEY)) for a in areas])
        out[number] = LevelWalls(number, segs, footprint, level.elevation_m, level.height_m, kinds)
    return WallMap(out)


def wall_kinds(segs: FloatArray, footprint: shapely.Geometry | None,
               tagged: Sequence[tuple[FloatArray, str | None]] = ()) -> npt.NDArray[np.int8]:
    """The kind of each wall (an index into :data:`WALL_KINDS`).

    ``outline`` where, at most of three points along the wall, a point
    :data:`OUTLINE_PROBE_M` to one side lies outside ``footprint`` (the union
    of the level's areas); ``inner`` elsewhere.  ``tagged`` holds each area's
    ring and its ``osmAG:WiFi:wall`` value (None, or a value that is no kind:
    no effect): a wall whose midpoint lies on an edge of such a ring, within
    a wall's thickness and parallel to it, takes that kind (so one straight
    wall along areas of different kinds takes the kind of its middle; where
    two tagged rings share it, the later one's).

    Examples
    --------
    >>> box = shapely.box(0, 0, 10, 4)
    >>> wall_kinds(np.array([[0, 0, 10, 0], [5, 0, 5, 4.0]]), box).tolist()  # the box's edge, a wall across it
    [1, 0]
    """
    kinds = np.zeros(len(segs), np.int8)
    if len(segs) == 0:
        return kinds
    d = segs[:, 2:] - segs[:, :2]
    normal = np.column_stack([-d[:, 1], d[:, 0]]) / np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-12)[:, None]
    if footprint is not None and not footprint.is_empty:
        outside = np.zeros(len(segs), np.int64)
        for t in (0.25, 0.5, 0.75):
            p = segs[:, :2] + t * d
            sides = [p + s * OUTLINE_PROBE_M * normal for s in (1.0, -1.0)]
            out = [~shapely.contains_xy(footprint, q[:, 0], q[:, 1]) for q in sides]
            outside += out[0] ^ out[1]  # open on one side; both sides outside is a stray wall, not the outline
        kinds[outside >= 2] = WALL_KINDS.index("outline")
    rings = [(xy, WALL_KINDS.index(v)) for xy, v in tagged if v in WALL_KINDS and len(xy) >= 2]
    if rings:
        edges = np.vstack([np.hstack([xy, np.roll(xy, -1, axis=0)]) for xy, _ in rings])
        edge_kind = np.concatenate([np.full(len(xy), k, np.int8) for xy, k in rings])
        mid = segs[:, :2] + 0.5 * d
        probe = np.column_stack([mid, mid + 1e-3 * d])  # the midpoint, as a short piece along the wall
        t = WALL_THICKNESS_M
        near_s, near_e = shapely.STRtree(shapely.linestrings(edges.reshape(-1, 2, 2))).query(
            shapely.buffer(shapely.points(mid), t))
        on = _same_line(edges[near_e], probe[near_s])
        # A later area's tag wins where two tagged areas share a wall (the order is the file's).
        kinds[near_s[on]] = edge_kind[near_e[on]]
    return kinds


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
    # Boxes grown by a wall's thickness find every candidate; _same_line decides (cheaper than GEOS's dwithin).
    t = WALL_THICKNESS_M
    boxes = shapely.box(np.minimum(segs[:, 0], segs[:, 2]) - t, np.minimum(segs[:, 1], segs[:, 3]) - t,
                        np.maximum(segs[:, 0], segs[:, 2]) + t, np.maximum(segs[:, 1], segs[:, 3]) + t)
    near_i, near_j = shapely.STRtree(lines).query(boxes)
    keep = near_i < near_j
    near_i, near_j = near_i[keep], near_j[keep]
    same = _same_line(segs[near_i], segs[near_j])
    # Faces and pieces join transitively: a long face may link two short
    # ones that do not overlap each other, whatever the input order.
    parent = list(range(len(segs)))

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i, j in zip(near_i[same].tolist(), near_j[same].tolist(), strict=True):
        ri, rj = root(i), root(j)
        if ri != rj:
            parent[max(ri, rj)] = min(ri, rj)
    groups: dict[int, list[int]] = {}
    for i in range(len(segs)):
        groups.setdefault(root(i), []).append(i)
    out: list[FloatArray] = []
    for members in sorted(groups.values()):
        first = members[0]
        if len(members) == 1:
            out.append(segs[first:first + 1])
        else:
            out.append(np.array(_union_on_line(segs[members], float(ux[first]), float(uy[first]))))
    return np.vstack(out).astype(float).reshape(-1, 4)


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


def _same_line(a: FloatArray, b: FloatArray) -> npt.NDArray[np.bool_]:
    """Per row, whether wall ``b`` is parallel to ``a``, within a wall's thickness of its line, and overlaps it."""
    ta = np.mod(np.arctan2(a[:, 3] - a[:, 1], a[:, 2] - a[:, 0]), np.pi)
    tb = np.mod(np.arctan2(b[:, 3] - b[:, 1], b[:, 2] - b[:, 0]), np.pi)
    diff = np.abs(ta - tb)
    parallel = np.minimum(diff, np.pi - diff) <= MERGE_ANGLE_RAD
    ux, uy = np.cos(ta), np.sin(ta)
    near = ((np.abs(-uy * (b[:, 0] - a[:, 0]) + ux * (b[:, 1] - a[:, 1])) <= WALL_THICKNESS_M)
            & (np.abs(-uy * (b[:, 2] - a[:, 0]) + ux * (b[:, 3] - a[:, 1])) <= WALL_THICKNESS_M))
    a_end = (a[:, 2] - a[:, 0]) * ux + (a[:, 3] - a[:, 1]) * uy
    b0 = (b[:, 0] - a[:, 0]) * ux + (b[:, 1] - a[:, 1]) * uy
    b1 = (b[:, 2] - a[:, 0]) * ux + (b[:, 3] - a[:, 1]) * uy
    overlap = ((np.minimum(b0, b1) <= np.maximum(0.0, a_end) + MERGE_GAP_M)
               & (np.minimum(0.0, a_end) <= np.maximum(b0, b1) + MERGE_GAP_M))
    out: npt.NDArray[np.bool_] = parallel & near & overlap
    return out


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
