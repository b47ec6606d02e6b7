"""Cross-validation splits: which fold each scan of a set belongs to.

Four splits, from the most forgiving to the most honest about new places:

* ``loo``: every scan is its own fold (leave one out).  Near-duplicate
  neighbours of a test scan stay in the training set, so fingerprinting looks
  its best.
* ``random``: the scans are dealt into ``k`` folds at random (seed 0).
* ``walks``: one fold per walk (:func:`~osmag_wifi_spec.localization.walks.split_walks`,
  a new walk after a time gap).  A walk covers its own corridors, so holding it
  out is the closest a survey comes to locating in an area without prints.
* ``blocks``: ``k`` spatial blocks by k-means on the scans' x, y (seeded), for
  scans without times.  A block holds every level above its area.

Splits use the truth (positions, times) only to group the scans; what is
located never sees it.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from osmag_wifi_spec.errors import InsufficientDataError, OsmAgParameterError
from osmag_wifi_spec.localization.walks import DEFAULT_MAX_GAP_S, split_walks
from osmag_wifi_spec.model.wifi import Fingerprint

IntArray = npt.NDArray[np.int64]
SplitKind = Literal["loo", "random", "walks", "blocks"]

#: Seed of the random folds and of the k-means blocks.
SPLIT_SEED = 0


@dataclass(frozen=True)
class Split:
    """A cross-validation split: its kind and, for ``random`` and ``blocks``, the number of folds."""

    kind: SplitKind
    k: int | None = None

    def __post_init__(self) -> None:
        if self.kind in ("random", "blocks"):
            if self.k is None or self.k < 2:
                raise OsmAgParameterError(f"a {self.kind} split needs at least 2 folds", param="k")
        elif self.k is not None:
            raise OsmAgParameterError(f"a {self.kind} split takes no number of folds", param="k")

    @property
    def name(self) -> str:
        """The split in words, as reports show it."""
        return {"loo": "leave-one-out", "random": f"{self.k}-fold", "walks": "leave-one-walk-out",
                "blocks": f"{self.k} spatial blocks"}[self.kind]

    def labels(self, fingerprints: Sequence[Fingerprint], xy: npt.ArrayLike, *,
               max_gap_s: float = DEFAULT_MAX_GAP_S) -> IntArray:
        """The fold of each fingerprint, 0 .. folds-1; ``xy`` holds their positions (m), one row each.

        Raises
        ------
        OsmAgParameterError
            If there are more random folds or blocks than scans (``param`` "k").
        InsufficientDataError
            For walks, if a fingerprint has no time or there is only one walk.
        """
        n = len(fingerprints)
        if self.k is not None and self.k > n:
            raise OsmAgParameterError(f"{self.k} folds for {n} scans: give 2 to {n}", param="k")
        if self.kind == "loo":
            return np.arange(n, dtype=np.int64)
        if self.kind == "random":
            return fold_labels(self.k, n)
        if self.kind == "walks":
            return walk_labels(fingerprints, max_gap_s)
        assert self.k is not None
        return block_labels(np.asarray(xy, dtype=float).reshape(n, 2), self.k)


def fold_labels(folds: int | npt.ArrayLike | None, n: int, *, seed: int = SPLIT_SEED) -> IntArray:
    """The fold of each of ``n`` items: None leaves one out, a number deals random folds, labels pass through.

    Raises OsmAgParameterError (``param`` "folds") for fewer than 2 or more than ``n``
    random folds, or labels of another length.
    """
    if folds is None:
        return np.arange(n, dtype=np.int64)
    if isinstance(folds, int | np.integer):
        if not 2 <= folds <= n:
            raise OsmAgParameterError(f"{folds} folds for {n} scans: give 2 to {n}", param="folds")
        return (np.random.default_rng(seed).permutation(n) % folds).astype(np.int64)
    labels = np.asarray(folds, dtype=np.int64)
    if labels.shape != (n,):
        raise OsmAgParameterError(f"{labels.size} fold labels for {n} scans", param="folds")
    return labels


def walk_labels(fingerprints: Sequence[Fingerprint], max_gap_s: float = DEFAULT_MAX_GAP_S) -> IntArray:
    """The walk of each fingerprint, numbered in the order the walks started.

    Raises InsufficientDataError if a fingerprint has no time, or all are one walk.
    """
    walks = split_walks(fingerprints, max_gap_s)
    if len(walks) < 2:
        raise InsufficientDataError(
            f"the {len(fingerprints)} scans are one walk (no gap over {max_gap_s:g} s): "
            "there is no other walk to learn from",
            hint="split the scans into spatial blocks instead")
    walk_of = {id(fp): w for w, walk in enumerate(walks) for fp in walk}
    return np.array([walk_of[id(fp)] for fp in fingerprints], dtype=np.int64)


def block_labels(xy: npt.NDArray[np.float64], k: int) -> IntArray:
    """``k`` spatial blocks by k-means on ``xy`` (k-means++ start, seed 0), numbered 0 .. blocks-1.

    A block left empty by k-means is dropped, and there are never more blocks
    than distinct places, so there may be fewer than ``k``.  Raises
    InsufficientDataError when every scan stands at one place.
    """
    from scipy.cluster.vq import kmeans2

    places = len(np.unique(xy, axis=0))
    if places < 2:
        raise InsufficientDataError(f"the {len(xy)} scans stand at one place: there is only one block",
                                    hint="give scans from more than one place")
    k = min(k, places)  # k-means++ cannot seed more centres than places
    with warnings.catch_warnings():
        # An empty cluster only means fewer blocks; the labels below renumber them.
        warnings.filterwarnings("ignore", message="One of the clusters is empty")
        _, raw = kmeans2(xy, k, minit="++", seed=np.random.default_rng(SPLIT_SEED))
    _, labels = np.unique(raw, return_inverse=True)
    return labels.astype(np.int64)


def checkerboard(xy: npt.ArrayLike, block_m: float, folds: int = 2, level: npt.ArrayLike | None = None
                 ) -> tuple[IntArray, IntArray]:
    """The square of a ``block_m`` checkerboard each position lies in, and its fold: the squares dealt round.

    The squares are (column, row) pairs, and with ``level`` (per position)
    one set a level, the fold shifting by one square a level, so that the
    folds alternate up a building too.

    Examples
    --------
    >>> cell, fold = checkerboard([[1.0, 1], [11, 1], [11, 11], [2, 3]], 10.0)
    >>> fold.tolist(), cell.tolist()
    ([0, 1, 0, 0], [[0, 0], [1, 0], [1, 1], [0, 0]])
    """
    cell = np.floor(np.asarray(xy, dtype=float).reshape(-1, 2) / block_m).astype(np.int64)
    shift = np.zeros(len(cell), dtype=np.int64) if level is None else np.asarray(level, dtype=np.int64)
    fold: IntArray = (cell[:, 0] + cell[:, 1] + shift) % folds
    return cell, fold
