"""Count the walls crossed by many rays at once: the wall-counting API for arbitrary rays.

:class:`WallIndex` takes the wall segments of one level (as
:func:`~osmag_wifi_spec.model.walls.build_walls` makes them: shared edges
merged, doors cut out) and counts, for arrays of rays from ``p[i]`` to
``q[i]``, the walls each crosses, or sums a weight per wall.  Any rays will
do: between fingerprints, across a door, from a robot to every AP.  For many
rays from a few fixed origins (the localizer's APs to every grid cell),
:class:`~osmag_wifi_spec.localization.sweep.SweepCounter` is faster (9-17x on
the real map) and is what the localizers use; the tests check the two
against each other ray for ray, and both against shapely's exact
intersections.

A GEOS STRtree (through shapely) finds, in C, the walls whose bounding
boxes a ray's box overlaps; numpy then decides for all those pairs at once
which are real crossings, rejecting most with one cheap side test first.
Degenerate cases follow one rule: a ray crosses as few walls as
the ray shifted a hair to either side would.  So a ray through the joint of
a straight wall crosses it once, a ray grazing a corner or running along a
wall crosses nothing, and a ray through a door (a gap in the walls) crosses
nothing.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import shapely

__all__ = ["WallIndex", "crossing_pairs"]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

#: Orientation values this small (relative to the lengths involved) count as zero.
_REL_EPS = 1e-9


class WallIndex:
    """An index over wall segments for counting ray crossings (see the module docstring for the rule).

    Parameters
    ----------
    segments
        (N, 4) array of x1, y1, x2, y2, in metres; for a level of a map,
        ``build_walls(m).levels[level].segments``.

    Examples
    --------
    Two parallel walls; one ray crosses both, one stops between them, one
    runs along the first wall, one passes through the gap at its end:

    >>> walls = WallIndex(np.array([[0.0, -1, 0, 1], [2, -1, 2, 1]]))
    >>> p = np.array([[-1.0, 0], [-1, 0], [0, -1], [-1, 1.5]])
    >>> q = np.array([[3.0, 0], [1, 0], [0, 1], [3, 1.5]])
    >>> walls.count(p, q).tolist()
    [2, 1, 0, 0]
    >>> walls.weighted(p, q, np.array([5.0, 3.0])).tolist()
    [8.0, 5.0, 0.0, 0.0]
    """

    def __init__(self, segments: FloatArray) -> None:
        self.segments = np.asarray(segments, dtype=float).reshape(-1, 4)
        lines = shapely.linestrings(self.segments.reshape(-1, 2, 2)) if len(self.segments) else []
        self._tree = shapely.STRtree(lines)

    def __len__(self) -> int:
        return len(self.segments)

    def count(self, p: FloatArray, q: FloatArray) -> IntArray:
        """Walls crossed by each ray from ``p[i]`` to ``q[i]``.

        Parameters
        ----------
        p, q
            (M, 2) arrays of the rays' ends, in the walls' frame.

        Returns
        -------
        numpy.ndarray
            (M,) int64 counts.
        """
        n_plus, n_minus, _, _ = self._tally(p, q, None)
        counts: IntArray = np.minimum(n_plus, n_minus).astype(np.int64)
        return counts

    def weighted(self, p: FloatArray, q: FloatArray, weights: FloatArray) -> FloatArray:
        """Sum of ``weights[wall]`` over the walls each ray crosses (same rule as :meth:`count`).

        ``weights`` has one value per segment (a loss in dB, say); returns (M,) floats.
        """
        n_plus, n_minus, w_plus, w_minus = self._tally(p, q, np.asarray(weights, dtype=float))
        out: FloatArray = np.where(n_plus <= n_minus, w_plus, w_minus)
        return out

    def _tally(
        self, p: FloatArray, q: FloatArray, weights: FloatArray | None
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        p = np.asarray(p, dtype=float).reshape(-1, 2)
        q = np.asarray(q, dtype=float).reshape(-1, 2)
        m = len(p)
        n_plus, n_minus = np.zeros(m), np.zeros(m)
        w_plus, w_minus = np.zeros(m), np.zeros(m)
        if m == 0 or len(self.segments) == 0:
            return n_plus, n_minus, w_plus, w_minus
        # A long diagonal ray's box covers half the map; the boxes of its
        # short pieces cover a small part of that.  Candidates come from the
        # pieces, the test is against the whole ray, and a crossing counts in
        # the piece whose stretch of the ray holds it, so it counts once.
        length = np.hypot(q[:, 0] - p[:, 0], q[:, 1] - p[:, 1])
        pieces = np.maximum(np.ceil(length / _PIECE_M), 1).astype(np.int64)
        for sl in _batches(pieces):
            k = pieces[sl]
            ray = np.repeat(np.arange(sl.start, sl.stop), k)
            j = np.arange(len(ray)) - np.repeat(np.cumsum(k) - k, k)
            t0, t1 = j / k.repeat(k), (j + 1) / k.repeat(k)
            d = q[ray] - p[ray]
            # Padded a hair along the ray, so a wall at a piece's end is
            # found by both pieces despite rounding; ``own`` keeps one.
            pad = (_PAD_M / np.maximum(length[ray], 1e-300))[:, None] * d
            a, b = p[ray] + t0[:, None] * d - pad, p[ray] + t1[:, None] * d + pad
            # Box overlap only: GEOS's exact predicate is slower than numpy's test below.
            piece_i, seg_i = self._tree.query(shapely.linestrings(np.stack([a, b], axis=1)))
            if len(piece_i) == 0:
                continue
            ray_i = ray[piece_i]
            # Most box neighbours have both wall ends on one side of the ray: drop them first.
            keep = _straddles(p[ray_i], q[ray_i], self.segments[seg_i])
            piece_i, ray_i, seg_i = piece_i[keep], ray_i[keep], seg_i[keep]
            plus, minus, t = crossing_pairs(p[ray_i], q[ray_i], self.segments[seg_i], with_t=True)
            # The first and last pieces also own crossings rounded just past the ray's ends.
            own = ((t >= t0[piece_i]) | (t0[piece_i] <= 0.0)) & ((t < t1[piece_i]) | (t1[piece_i] >= 1.0))
            hit_p, hit_m = plus & own, minus & own
            n_plus += np.bincount(ray_i[hit_p], minlength=m)
            n_minus += np.bincount(ray_i[hit_m], minlength=m)
            if weights is not None:
                w_plus += np.bincount(ray_i[hit_p], weights=weights[seg_i[hit_p]], minlength=m)
                w_minus += np.bincount(ray_i[hit_m], weights=weights[seg_i[hit_m]], minlength=m)
        return n_plus, n_minus, w_plus, w_minus


#: Ray pieces per batch, which bounds the memory of the pair arrays.
_CHUNK = 16384
#: Rays are looked up in the index in pieces at most this long (metres).
_PIECE_M = 12.0
_PAD_M = 1e-6


def _batches(pieces: IntArray) -> list[slice]:
    """Consecutive runs of rays with at most about ``_CHUNK`` pieces each (at least one ray)."""
    ends = np.cumsum(pieces)
    out, start = [], 0
    while start < len(pieces):
        before = ends[start - 1] if start else 0
        stop = max(int(np.searchsorted(ends, before + _CHUNK, side="right")), start + 1)
        out.append(slice(start, stop))
        start = stop
    return out


def _straddles(p: FloatArray, q: FloatArray, seg: FloatArray) -> npt.NDArray[np.bool_]:
    """Whether the wall's ends are not strictly on one side of the ray's line (a superset of crossings)."""
    rx, ry = q[:, 0] - p[:, 0], q[:, 1] - p[:, 1]
    da = rx * (seg[:, 1] - p[:, 1]) - ry * (seg[:, 0] - p[:, 0])
    db = rx * (seg[:, 3] - p[:, 1]) - ry * (seg[:, 2] - p[:, 0])
    # An end within crossing_pairs' tolerance of the ray counts as on it there, so keep it.
    eps = _REL_EPS * np.hypot(rx, ry) * np.hypot(seg[:, 2] - seg[:, 0], seg[:, 3] - seg[:, 1])
    keep: npt.NDArray[np.bool_] = (da * db <= 0) | (np.abs(da) <= eps) | (np.abs(db) <= eps)
    return keep


def crossing_pairs(
    p: FloatArray, q: FloatArray, seg: FloatArray, *, with_t: bool = False
) -> tuple[npt.NDArray[np.bool_], ...] | tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_], FloatArray]:
    """Whether each ray p->q crosses each segment, once shifted a hair left and once right.

    Rows of ``p``, ``q`` and ``seg`` are paired.  Returns two boolean arrays
    (shift to the ray's left, shift to its right); away from degenerate
    cases they are equal and say whether the ray properly crosses the segment.
    With ``with_t``, also where along the ray (0 at p, 1 at q) the lines meet.
    """
    px, py, qx, qy = p[:, 0], p[:, 1], q[:, 0], q[:, 1]
    ax, ay, bx, by = seg[:, 0], seg[:, 1], seg[:, 2], seg[:, 3]
    rx, ry = qx - px, qy - py  # ray direction
    sx, sy = bx - ax, by - ay  # segment direction
    scale = np.hypot(rx, ry) * np.hypot(sx, sy) + 1e-300
    eps = _REL_EPS * scale
    # Side of the wall's ends relative to the ray, and of the ray's ends relative to the wall.
    da = rx * (ay - py) - ry * (ax - px)
    db = rx * (by - py) - ry * (bx - px)
    dp = sx * (py - ay) - sy * (px - ax)
    dq = sx * (qy - ay) - sy * (qx - ax)
    # Shifting the ray by +e along its left normal n = (-ry, rx) leaves a wall
    # end that lay on it on its right (da - e|r|^2 < 0), and moves a ray end
    # that lay on the wall's line to the side of sign(dp + e s.r).
    s_dot_r = np.sign(sx * rx + sy * ry)
    out = []
    for shift in (1.0, -1.0):
        sa = np.where(np.abs(da) > eps, np.sign(da), -shift)
        sb = np.where(np.abs(db) > eps, np.sign(db), -shift)
        sp = np.where(np.abs(dp) > eps, np.sign(dp), shift * s_dot_r)
        sq = np.where(np.abs(dq) > eps, np.sign(dq), shift * s_dot_r)
        out.append((sa * sb < 0) & (sp * sq < 0))
    if not with_t:
        return out[0], out[1]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = dp / (dp - dq)  # the ray's ends' signed distances to the wall's line
    return out[0], out[1], t
