"""Wall crossings of many rays from a few origins (access points), by an angular sweep.

The localizer asks how many walls lie between each access point and every
candidate position; the AP localizer asks the same from each trial AP
position to the survey positions.  Seen from an origin, each wall covers an
interval of directions, so after sorting an origin's rays by direction each
wall finds the rays it may cross by binary search, and only those (ray,
wall) pairs are tested.  Rays are grouped in rows by reach, and a pair whose
row reaches past the wall's far end (or stops short of its near point) is
settled for all its rays at once, with no test.  The cost grows with
origins x walls plus the crossings found; counts are exact (weighted sums
to rounding).
:meth:`SweepCounter.fan` is the localizer's case: one origin, the same many
points, rays sorted once for every level's walls.

Each wall covers a half-open interval of directions, so a ray through the
joint of two walls of a straight line meets one of them; at a free end (a
door jamb: no other wall ends there) the interval is open, so a ray that
only touches the end passes, as it would a hair to one side.  Walls
through an origin, seen edge-on, or ending at it block nothing.  One case
differs from :class:`~.crossings.WallIndex`: a ray passing exactly through
the tip of a corner whose two legs both lie on its counter-clockwise side
counts both legs (WallIndex: none), and so may a ray ending exactly on a
joint; rays that exact are rare off a grid.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import numpy.typing as npt
import shapely

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]


class SweepCounter:
    """Wall crossings of rays from fixed origins, one batch of rays per call (see the module docstring).

    With ``weights`` (per level, one per wall), :meth:`count` sums the
    crossed walls' weights instead of counting them.  With ``kinds`` (per
    level, each wall's kind: 0 .. ``n_kinds`` - 1), :meth:`count` and
    :meth:`fan` return one column per kind, each the count (or weighted sum)
    of the crossed walls of that kind alone, from one sweep.

    Examples
    --------
    >>> sweep = SweepCounter(np.zeros((1, 2)), {1: np.array([[2.0, -1, 2, 1], [4, -1, 4, 1]])})
    >>> sweep.count(np.zeros(2, int), np.ones(2, int), np.array([[3.0, 0], [5, 0.5]])).tolist()
    [1.0, 2.0]
    """

    def __init__(self, origins: FloatArray, walls: dict[int, FloatArray],
                 weights: dict[int, FloatArray] | None = None, trees: dict[int, shapely.STRtree] | None = None,
                 kinds: dict[int, npt.NDArray[np.integer]] | None = None, n_kinds: int = 1) -> None:
        self.origins = np.asarray(origins, dtype=float).reshape(-1, 2)
        self.walls = {int(lv): np.asarray(w, dtype=float).reshape(-1, 4) for lv, w in walls.items()}
        self.weights = weights
        #: Per level, each wall's kind, or None (one count per ray).
        self.kinds = None if kinds is None else {int(lv): np.asarray(k, dtype=np.int64) for lv, k in kinds.items()}
        self.n_kinds = n_kinds if kinds is not None else 1
        #: STRtrees over each level's walls, in their order (built when first needed unless given).
        self._trees: dict[int, shapely.STRtree] = dict(trees or {})
        self._free: dict[int, tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_]]] = {}

    def count(
        self,
        origin: IntArray,
        level: IntArray,
        xy: FloatArray,
        r_lo: FloatArray | None = None,
        r_hi: FloatArray | None = None,
    ) -> FloatArray:
        """Walls of ``level[i]`` crossed from ``origins[origin[i]]`` towards ``xy[i]``.

        Only crossings at horizontal distances in ``[r_lo, r_hi)`` from the
        origin count (default: from the origin to ``xy``), which lets a ray
        between levels count each level's walls on its own stretch.
        """
        origin = np.asarray(origin, dtype=np.int64).ravel()
        level = np.asarray(level, dtype=np.int64).ravel()
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        # np.take rather than fancy indexing, here and below: the same values, several times faster.
        v = xy - np.take(self.origins, origin, axis=0)
        dist = np.hypot(v[:, 0], v[:, 1])
        lo = np.zeros_like(dist) if r_lo is None else np.maximum(np.asarray(r_lo, dtype=float), 0.0)
        hi = dist if r_hi is None else np.asarray(r_hi, dtype=float)
        out = self._zeros(len(origin))
        jobs = []
        low = int(level.min()) if len(level) else 0
        for lv in (np.flatnonzero(np.bincount(level - low)) + low).tolist():
            seg = self.walls.get(int(lv))
            if seg is None or len(seg) == 0:
                continue
            q = np.flatnonzero((level == lv) & (hi > lo))
            # Big batches in two halves by origin, for two threads: numpy lets go of the GIL.
            halves = [q] if len(q) < _SPLIT_RAYS else [q[origin[q] % 2 == 0], q[origin[q] % 2 == 1]]
            jobs += [(int(lv), part) for part in halves if len(part)]

        def run(job: tuple[int, IntArray]) -> None:
            lv, q = job
            w = None if self.weights is None else np.asarray(self.weights[lv], dtype=float)
            out[q] = self._level(np.take(origin, q), np.take(v, q, axis=0), np.take(dist, q), np.take(lo, q),
                                 np.take(hi, q), lv, w)

        if len(jobs) > 1 and len(origin) >= _SPLIT_RAYS:
            with ThreadPoolExecutor(max_workers=_THREADS) as pool:
                list(pool.map(run, jobs))
        else:
            for job in jobs:
                run(job)
        return out

    def fan(self, origin: int, xy: FloatArray, stretches: Mapping[int, tuple[FloatArray, FloatArray]]) -> FloatArray:
        """Walls crossed from ``origins[origin]`` towards each of ``xy``, summed over levels.

        ``stretches[level]`` is a pair of arrays ``(f0, f1)``, one value per point: the walls of
        ``level`` count where met between the fractions ``f0`` and ``f1`` of the way to each point
        (none where ``f1 <= f0``).  The counts are those of :meth:`count` with ``r_lo = f0 * d`` and
        ``r_hi = f1 * d``, but the rays' directions are found and sorted once for every level (one
        origin to the same many points, as the localizer asks).
        """
        o = self.origins[int(origin)]
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        v = xy - o
        dist = np.hypot(v[:, 0], v[:, 1])
        ux, uy = v[:, 0] / np.maximum(dist, 1e-300), v[:, 1] / np.maximum(dist, 1e-300)
        phi = np.mod(np.arctan2(v[:, 1], v[:, 0]), 2 * np.pi)
        by_direction = np.argsort(phi)
        out = self._zeros(len(xy))
        for level, (f0, f1) in stretches.items():
            seg = self.walls.get(int(level))
            if seg is None or len(seg) == 0:
                continue
            ray = by_direction[np.take(f1 > f0, by_direction)]
            lo, hi = np.maximum(np.take(f0, ray) * np.take(dist, ray), 0.0), np.take(f1, ray) * np.take(dist, ray)
            keep = hi > lo
            ray, lo, hi = ray[keep], lo[keep], hi[keep]
            if len(ray) == 0:
                continue
            # Rows by reach as in _level, but finer (so that more pairs are settled without a test), each
            # row's rays still in direction order (a stable sort).
            reach = (np.log(np.maximum(hi, 1.0)) * _FAN_ROWS_PER_E).astype(np.int16)
            by_reach = np.argsort(reach, kind="stable")  # a radix sort, on 16-bit keys
            ray, lo, hi, reach = ray[by_reach], lo[by_reach], hi[by_reach], reach[by_reach]
            starts = np.flatnonzero(np.r_[True, reach[1:] != reach[:-1]])
            row = np.repeat(np.arange(len(starts)), np.diff(np.r_[starts, len(ray)]))
            key = row * 8.0 + np.take(phi, ray)
            rx, ry = np.take(ux, ray), np.take(uy, ray)
            end_x, end_y = o[0] + rx * hi, o[1] + ry * hi
            boxes = shapely.box(np.minimum(np.minimum.reduceat(end_x, starts), o[0]),
                                np.minimum(np.minimum.reduceat(end_y, starts), o[1]),
                                np.maximum(np.maximum.reduceat(end_x, starts), o[0]),
                                np.maximum(np.maximum.reduceat(end_y, starts), o[1]))
            pair_row, wall = self._tree(int(level)).query(boxes)
            w = None if self.weights is None else np.asarray(self.weights[int(level)], dtype=float)
            # Rays from the origin (the AP's own storey) need no lower reach: one column fewer to gather.
            columns = [rx, ry, lo, hi] if lo.any() else [rx, ry, hi]
            out[ray] += self._crossings(int(level), key, np.column_stack(columns),
                                        np.tile(o, (len(starts), 1)), pair_row, wall, w)
        return out

    def _level(self, origin: IntArray, v: FloatArray, length: FloatArray, lo: FloatArray, hi: FloatArray,
               level: int, weight: FloatArray | None) -> FloatArray:
        # One row per origin and reach: short rays (the stretches of links between levels) query a small
        # box, so meet fewer walls.
        bands = len(_REACH_M) + 1
        group = origin * bands + np.searchsorted(_REACH_M, hi)
        present = np.bincount(group, minlength=len(self.origins) * bands) > 0
        used = np.flatnonzero(present) // bands
        o_row = np.cumsum(present)[group] - 1
        ux, uy = v[:, 0] / np.maximum(length, 1e-300), v[:, 1] / np.maximum(length, 1e-300)
        phi = np.mod(np.arctan2(v[:, 1], v[:, 0]), 2 * np.pi)
        # Rays sorted by (origin row, direction): key = row * 8 + direction, as 2 pi < 8.
        key = o_row * 8.0 + phi
        order = np.argsort(key)
        key = key[order]
        o = self.origins[used]
        # (origin row, wall) pairs: walls in the box that holds the origin and the ray ends (to hi).
        end_x, end_y = np.take(o[:, 0], o_row) + ux * hi, np.take(o[:, 1], o_row) + uy * hi
        lo_x, lo_y, hi_x, hi_y = o[:, 0].copy(), o[:, 1].copy(), o[:, 0].copy(), o[:, 1].copy()
        np.minimum.at(lo_x, o_row, end_x)
        np.minimum.at(lo_y, o_row, end_y)
        np.maximum.at(hi_x, o_row, end_x)
        np.maximum.at(hi_y, o_row, end_y)
        row, wall = self._tree(level).query(shapely.box(lo_x, lo_y, hi_x, hi_y))
        rays = np.take(np.column_stack([ux, uy, lo, hi]), order, axis=0)
        out = self._zeros(len(origin))
        out[order] = self._crossings(level, key, rays, o, row, wall, weight)
        return out

    def _zeros(self, n: int) -> FloatArray:
        """A result of ``n`` rays: a count each, or a column per kind."""
        out: FloatArray = np.zeros(n) if self.kinds is None else np.zeros((n, self.n_kinds))
        return out

    def _crossings(self, level: int, key: FloatArray, rays: FloatArray, o: FloatArray, row: IntArray,
                   wall: IntArray, weight: FloatArray | None) -> FloatArray:
        """Walls (or their weights) crossed by each ray, rays in ``key`` order (per kind, with kinds).

        ``key`` is each ray's origin row x 8 + direction, ascending, and every row has rays; ``rays``
        holds each ray's unit direction and reach [lo, hi) in that order (or only hi, where every lo is
        0); ``o`` the rows' origins; (``row``, ``wall``) the pairs to test, walls of ``level`` near each
        row's rays.
        """
        seg = self.walls[level]
        ax, ay = seg[wall, 0] - o[row, 0], seg[wall, 1] - o[row, 1]
        bx, by = seg[wall, 2] - o[row, 0], seg[wall, 3] - o[row, 1]
        ta, tb = np.arctan2(ay, ax), np.arctan2(by, bx)
        delta = np.mod(tb - ta + np.pi, 2 * np.pi) - np.pi  # signed sweep from a to b, in (-pi, pi]
        span = np.abs(delta)
        eps = (1e-9 * (1.0 + np.hypot(o[:, 0], o[:, 1]))) ** 2
        touches = np.minimum(ax * ax + ay * ay, bx * bx + by * by) <= eps[row]
        pair = np.flatnonzero((span > 1e-12) & (span < np.pi - 1e-9) & ~touches)
        base = row[pair] * 8.0
        s0 = np.mod(np.where(delta[pair] >= 0, ta[pair], tb[pair]), 2 * np.pi)
        s1 = s0 + span[pair]
        # An interval past 2 pi wraps round to the first of the same origin's rays.
        free_a, free_b = self._free_ends(level)
        starts_free = np.where(delta[pair] >= 0, free_a[wall[pair]], free_b[wall[pair]])
        first = np.where(starts_free, np.searchsorted(key, base + s0, side="right"),
                         np.searchsorted(key, base + s0, side="left"))
        last = np.searchsorted(key, base + np.minimum(s1, 2 * np.pi), side="left")
        wraps = np.flatnonzero(s1 > 2 * np.pi)
        first = np.concatenate([first, np.searchsorted(key, base[wraps], side="left")])
        last = np.concatenate([last, np.searchsorted(key, base[wraps] + s1[wraps] - 2 * np.pi, side="left")])
        pair = np.concatenate([pair, pair[wraps]])
        # Distance along each ray to its wall: o + t u = a + s (b - a)  =>  t = (a x s) / (u x s).
        # The wall's terms once per (origin, wall) pair, repeated over its rays; the rays' in their
        # sorted order, so each pair's rays are one contiguous run.
        pax, pay = ax[pair], ay[pair]
        sx, sy = bx[pair] - pax, by[pair] - pay
        num = pax * sy - pay * sx
        w = None if weight is None else weight[wall[pair]]
        n = np.maximum(last - first, 0)
        # Pairs that their row's reach settles, with no ray tested: a ray reaching past the wall's far end
        # and starting before its near point crosses it; one ending before the near point, or starting
        # past the far end, does not.  The margin leaves rounding to the test.
        starts = np.searchsorted(key, 8.0 * np.arange(len(o)))  # every row has rays
        hi = rays[:, -1]
        near, far = _near_far(pax, pay, sx, sy)
        near, far = near * (1.0 - _MARGIN), far * (1.0 + _MARGIN)
        r = row[pair]
        crossed = far < np.take(np.minimum.reduceat(hi, starts), r)
        missed = np.take(np.maximum.reduceat(hi, starts), r) <= near
        if rays.shape[1] == 4:
            lo = rays[:, 2]
            crossed &= np.take(np.maximum.reduceat(lo, starts), r) < near
            missed |= np.take(np.minimum.reduceat(lo, starts), r) > far
        crossed &= n > 0
        # With kinds, each ray has a slot per kind (ray * K + kind): the same sums, one per kind.
        k_n = self.n_kinds
        kind = None if self.kinds is None else np.take(self.kinds[level], wall[pair])
        slot_first, slot_last = (first, last) if kind is None else (first * k_n + kind, last * k_n + kind)
        size = (len(key) + 1) * k_n
        settled: FloatArray = np.cumsum(
            (np.bincount(slot_first[crossed], weights=None if w is None else w[crossed], minlength=size)
             - np.bincount(slot_last[crossed], weights=None if w is None else w[crossed], minlength=size)
             ).reshape(len(key) + 1, k_n), axis=0)[:-1]
        test = np.flatnonzero(~(crossed | missed) & (n > 0))
        first, last, n, num, sx, sy = first[test], last[test], n[test], num[test], sx[test], sy[test]
        w = None if w is None else w[test]
        kind = None if kind is None else kind[test]
        # In blocks of pairs whose rays' working arrays stay in the cache; the hits in pair order, so that
        # weighted sums add up in the same order as at once.
        ends = np.cumsum(n)
        cuts = np.searchsorted(ends, np.arange(_BLOCK_RAYS, int(ends[-1]) if len(ends) else 0, _BLOCK_RAYS))
        hits, weights, kinds = [], [], []
        for k0, k1 in zip(np.r_[0, cuts], np.r_[cuts, len(test)], strict=True):
            pos, runs = _runs(first[k0:k1], last[k0:k1])
            ray = np.take(rays, pos, axis=0)
            den = np.repeat(sy[k0:k1], runs)
            den *= ray[:, 0]
            cross = np.repeat(sx[k0:k1], runs)
            cross *= ray[:, 1]
            den -= cross
            t = np.repeat(num[k0:k1], runs)
            t = np.abs(np.divide(t, den, out=t), out=t)
            if rays.shape[1] == 4:
                hit = t >= ray[:, 2]
                hit &= t < ray[:, 3]
            else:
                hit = t < ray[:, 2]
            hits.append(pos[hit])
            if w is not None:
                weights.append(np.repeat(w[k0:k1], runs)[hit])
            if kind is not None:
                kinds.append(np.repeat(kind[k0:k1], runs)[hit])
        slots = np.concatenate(hits) if hits else np.zeros(0, np.int64)
        if kind is not None and kinds:
            slots = slots * k_n + np.concatenate(kinds)
        found = np.bincount(slots, weights=np.concatenate(weights) if w is not None and weights else None,
                            minlength=len(key) * k_n).reshape(len(key), k_n)
        out: FloatArray = settled + found
        return out if self.kinds is not None else out[:, 0]

    def _free_ends(self, level: int) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_]]:
        """Whether each wall's first and second end is free: no other wall of the level ends there."""
        hit = self._free.get(level)
        if hit is None:
            seg = self.walls[level]
            ends = np.round(np.vstack([seg[:, :2], seg[:, 2:]]), 6)  # micrometres: the same node
            _, inverse, counts = np.unique(ends, axis=0, return_inverse=True, return_counts=True)
            free = counts[inverse.ravel()] == 1
            hit = self._free[level] = (free[: len(seg)], free[len(seg):])
        return hit

    def _tree(self, level: int) -> shapely.STRtree:
        tree = self._trees.get(level)
        if tree is None:
            tree = self._trees[level] = shapely.STRtree(shapely.linestrings(self.walls[level].reshape(-1, 2, 2)))
        return tree


#: Reaches (m) that split an origin's rays into rows of their own.
_REACH_M = np.array([1.0, 3.0, 10.0, 30.0])
#: Rows of one origin's rays (:meth:`SweepCounter.fan`) by reach, each half as far again as the last (by log).
_FAN_ROWS_PER_E = 1.0 / np.log(1.5)
#: Relative margin within which a pair's outcome is left to the test of each ray rather than settled.
_MARGIN = 1e-6
#: (Ray, wall) pairs tested at once: their working arrays (about 100 bytes a pair) fit in a core's cache.
_BLOCK_RAYS = 1 << 15
#: Batches of at least this many rays are counted in threads.
_SPLIT_RAYS = 20_000
_THREADS = min(2, os.cpu_count() or 1)


def _near_far(ax: FloatArray, ay: FloatArray, sx: FloatArray, sy: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Distance from the origin to the nearest and the farthest point of each segment a -> a + s."""
    along = np.clip(-(ax * sx + ay * sy) / np.maximum(sx * sx + sy * sy, 1e-300), 0.0, 1.0)
    near = np.hypot(ax + along * sx, ay + along * sy)
    far = np.maximum(np.hypot(ax, ay), np.hypot(ax + sx, ay + sy))
    return near, far


def _runs(first: IntArray, last: IntArray) -> tuple[IntArray, IntArray]:
    """Every position in each range [first, last), ranges in turn, and each range's length."""
    n = np.maximum(last - first, 0)
    start = np.cumsum(n) - n
    return np.arange(int(n.sum())) + np.repeat(first - start, n), n
