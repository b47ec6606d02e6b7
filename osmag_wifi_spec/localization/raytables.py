"""Wall crossings seen from fixed points (the access points), by direction.

A localizer asks, thousands of times per fix, how many walls lie between an
access point and a candidate position.  The answer depends only on the
direction and distance from the AP, so for each AP (and each level whose
walls matter) a table lists, for ``n_dir`` directions around it, the
distances at which the walls cross that direction.  A query is then a
binary search: walls crossed = crossings closer than the target.

The table is built analytically, without casting rays: each wall covers a
half-open interval of directions as seen from the AP, so a direction through
the joint of two walls of a straight line meets one of them, and a direction
grazing a corner meets neither (the rule of :mod:`.crossings`).  The only
approximation is the direction, rounded to the nearest of ``n_dir``
(0.18 degrees for 2048: 3 cm to the side at 10 m).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

#: Directions per table.
N_DIRECTIONS = 2048
#: Keys are (row, distance) packed as row * SPAN + distance; distances stay below SPAN metres.
_SPAN = 1.0e5


class CrossingTables:
    """Directional wall-crossing tables for a set of origins over a set of wall levels.

    Parameters
    ----------
    origins
        (A, 2) positions (metres) the rays start from.
    walls
        Wall segments ((N, 4) arrays) by level.
    n_dir
        Directions per table.
    """

    def __init__(self, origins: FloatArray, walls: dict[int, FloatArray], n_dir: int = N_DIRECTIONS) -> None:
        self.origins = np.asarray(origins, dtype=float).reshape(-1, 2)
        self.walls = walls
        self.n_dir = n_dir
        self._step = 2.0 * np.pi / n_dir
        self._table_id: dict[tuple[int, int], int] = {}
        self._keys = np.zeros(0)
        self._pending: list[npt.NDArray[np.floating]] = []

    @property
    def tables(self) -> int:
        """Number of (origin, level) tables built so far."""
        return len(self._table_id)

    def build(self, pairs: list[tuple[int, int]]) -> None:
        """Build the tables for (origin index, level) pairs not built yet."""
        for pair in pairs:
            if pair in self._table_id:
                continue
            tid = len(self._table_id)
            self._table_id[pair] = tid
            k, dist = self._crossings(self.origins[pair[0]], self.walls.get(pair[1], np.zeros((0, 4))))
            self._pending.append((tid * self.n_dir + k) * _SPAN + np.minimum(dist, _SPAN * 0.99))
        if self._pending:
            # Table ids only grow, so appending keeps the key array sorted.
            self._keys = np.concatenate([self._keys, *(np.sort(p) for p in self._pending)])
            self._pending = []

    def count(
        self,
        origin: IntArray,
        level: IntArray,
        xy: FloatArray,
        r_lo: FloatArray | None = None,
        r_hi: FloatArray | None = None,
    ) -> IntArray:
        """Walls of ``level[i]`` crossed from ``origins[origin[i]]`` towards ``xy[i]``.

        Only crossings at horizontal distances in ``[r_lo, r_hi)`` from the
        origin count (default: from the origin to ``xy``), which lets a ray
        between levels count each level's walls on its own stretch.
        """
        origin = np.asarray(origin, dtype=np.int64).ravel()
        level = np.asarray(level, dtype=np.int64).ravel()
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        pairs = list(dict.fromkeys(zip(origin.tolist(), level.tolist(), strict=True)))
        missing = [p for p in pairs if p not in self._table_id]
        if missing:
            self.build(missing)
        tid = np.array([self._table_id[(o, lv)] for o, lv in zip(origin.tolist(), level.tolist(), strict=True)],
                       dtype=np.int64)
        v = xy - self.origins[origin]
        dist = np.hypot(v[:, 0], v[:, 1])
        k = np.rint(np.arctan2(v[:, 1], v[:, 0]) / self._step).astype(np.int64) % self.n_dir
        lo = np.zeros_like(dist) if r_lo is None else np.maximum(np.asarray(r_lo, dtype=float), 0.0)
        hi = dist if r_hi is None else np.asarray(r_hi, dtype=float)
        # Beyond SPAN a key would run into the next direction's.
        lo, hi = np.minimum(lo, _SPAN * 0.99), np.minimum(hi, _SPAN * 0.99)
        base = (tid * self.n_dir + k) * _SPAN
        a = np.searchsorted(self._keys, base + lo, side="left")
        b = np.searchsorted(self._keys, base + np.maximum(hi, lo), side="left")
        counts: IntArray = (b - a).astype(np.int64)
        return counts

    def _crossings(self, o: FloatArray, seg: FloatArray) -> tuple[IntArray, FloatArray]:
        """(direction index, distance) of every wall crossing around ``o``."""
        if len(seg) == 0:
            return np.zeros(0, dtype=np.int64), np.zeros(0)
        ax, ay = seg[:, 0] - o[0], seg[:, 1] - o[1]
        bx, by = seg[:, 2] - o[0], seg[:, 3] - o[1]
        ta, tb = np.arctan2(ay, ax), np.arctan2(by, bx)
        delta = np.mod(tb - ta + np.pi, 2 * np.pi) - np.pi  # signed sweep from a to b, in (-pi, pi]
        start = np.where(delta >= 0, ta, tb)
        span = np.abs(delta)
        # Walls through the origin (span ~ pi), seen edge-on (span ~ 0) or
        # ending at it (a ray from a wall's end, shifted a hair, misses it) block nothing.
        touches = np.minimum(np.hypot(ax, ay), np.hypot(bx, by)) <= 1e-9 * (1.0 + np.hypot(o[0], o[1]))
        ok = (span > 1e-12) & (span < np.pi - 1e-9) & ~touches
        # Half-open interval [start, start + span) of directions, as indices.
        first = np.ceil(start / self._step - 1e-12).astype(np.int64)
        last = np.ceil((start + span) / self._step - 1e-12).astype(np.int64)  # exclusive
        n = np.where(ok, np.maximum(last - first, 0), 0)
        if n.sum() == 0:
            return np.zeros(0, dtype=np.int64), np.zeros(0)
        wall = np.repeat(np.arange(len(seg)), n)
        offsets = np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)
        k = first[wall] + offsets
        theta = k * self._step
        ux, uy = np.cos(theta), np.sin(theta)
        sx, sy = (bx - ax)[wall], (by - ay)[wall]
        # o + t u = a + s (b - a)  =>  t = (a x s) / (u x s)
        t = (ax[wall] * sy - ay[wall] * sx) / (ux * sy - uy * sx)
        return np.mod(k, self.n_dir), np.abs(t)
