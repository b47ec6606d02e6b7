"""A fingerprint database as matrices, and what fingerprinting baselines share.

:class:`RadioMap` holds one row per fingerprint and one column per BSSID: the
mean, spread and count of the readings, and whether the print heard it.
:class:`PrintMatcher` is the common part of the KNN and probabilistic
baselines: it scores a scan against every print (lower is nearer), takes the
``k`` best, and turns them into a fix; it also cross-validates over any split
of the database, each fold matched only against the other folds' prints and
only on the BSSIDs those prints hear, as a new scan would be.
"""

from __future__ import annotations

import logging
import math
from collections import defaultdict
from collections.abc import Callable, Iterator, Sequence
from functools import cached_property

import numpy as np
import numpy.typing as npt

from osmag_wifi_spec.errors import OsmAgParameterError
from osmag_wifi_spec.localization.evaluate import Evaluation, PointResult
from osmag_wifi_spec.localization.localizer import Fix, NoFixError, Scan, average_scan
from osmag_wifi_spec.localization.splits import fold_labels
from osmag_wifi_spec.model.frame import LocalFrame
from osmag_wifi_spec.model.wifi import Fingerprint
from osmag_wifi_spec.spec.bands import RSSI_VALID_DBM

log = logging.getLogger(__name__)

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.int64]

#: What a BSSID not heard reads where a distance needs a number: below every real reading.
MISSING_DBM = -100.0
#: Elements of one block of (scans x prints x BSSIDs) computed at once.
_BLOCK = 1 << 22


class RadioMap:
    """Fingerprints as matrices (see the module docstring).

    Parameters
    ----------
    fingerprints
        The database; prints without a level or without readings (in ``band``) are left out.
    frame
        The local frame to answer in; positions are taken from lat/lon.
    band
        Only readings with a frequency in this range (MHz) count; None keeps every reading.
    """

    def __init__(self, fingerprints: Sequence[Fingerprint], frame: LocalFrame, *,
                 band: tuple[float, float] | None = None) -> None:
        self.band = band
        stats = [_reading_stats(fp, band) if fp.level is not None else {} for fp in fingerprints]
        usable = [(fp, s) for fp, s in zip(fingerprints, stats, strict=True) if s]
        if len(usable) < len(fingerprints):
            where = "" if band is None else f" in {band[0]:g}..{band[1]:g} MHz"
            log.warning("left out %d fingerprint(s) without a level or readings%s",
                        len(fingerprints) - len(usable), where)
        if not usable:
            raise NoFixError("the fingerprint database has no fingerprint with a level and readings")
        self.frame = frame
        #: The fingerprints kept, one per row.
        self.prints = [fp for fp, _ in usable]
        self.ids = np.array([fp.id for fp, _ in usable], dtype=np.int64)
        self.levels = np.array([fp.level for fp, _ in usable], dtype=np.int64)
        lat = np.array([fp.lat for fp, _ in usable])
        lon = np.array([fp.lon for fp, _ in usable])
        self.xy: FloatArray = np.column_stack(frame.to_xy(lat, lon))
        self.column: dict[str, int] = {}
        for _, s in usable:
            for b in s:
                self.column.setdefault(b, len(self.column))
        n, m = len(usable), len(self.column)
        self.mean: FloatArray = np.zeros((n, m))
        self.std: FloatArray = np.zeros((n, m))
        self.count: IntArray = np.zeros((n, m), dtype=np.int64)
        for i, (_, s) in enumerate(usable):
            cols = [self.column[b] for b in s]
            self.mean[i, cols] = [v[0] for v in s.values()]
            self.std[i, cols] = [v[1] for v in s.values()]
            self.count[i, cols] = [v[2] for v in s.values()]
        self.heard: BoolArray = self.count > 0

    def __len__(self) -> int:
        return len(self.ids)

    @cached_property
    def heard_f(self) -> FloatArray:
        """:attr:`heard` as 0.0 and 1.0, for matrix products."""
        return self.heard.astype(float)

    def query(self, scan: Scan) -> tuple[FloatArray, BoolArray, int, int]:
        """The scan as a row (mean RSSI, heard), the BSSIDs not in the database, and the readings dropped.

        Raises NoFixError when no BSSID of the scan is in the database.
        """
        readings, freq, dropped = average_scan(scan)
        if self.band is not None:
            lo, hi = self.band
            readings = {b: r for b, r in readings.items() if b in freq and lo <= freq[b] <= hi}
        values, heard = np.zeros(len(self.column)), np.zeros(len(self.column), dtype=bool)
        for b, r in readings.items():
            j = self.column.get(b)
            if j is not None:
                values[j], heard[j] = r, True
        if not heard.any():
            if not scan.readings:
                raise NoFixError("the scan has no readings")
            raise NoFixError(f"none of the {len(readings)} BSSIDs heard is in the fingerprint database"
                             if readings else f"no reading was usable ({dropped} dropped)")
        return values, heard, len(readings) - int(heard.sum()), dropped


class PrintMatcher:
    """Locate scans by the prints of a :class:`RadioMap` that score best (see the module docstring).

    Subclasses give :meth:`_scores` and may change :meth:`_weights` and :meth:`_place`.
    """

    #: How the fix is named in reports (``model_source``).
    model_source = "none"
    #: Only prints that heard one of the scan's BSSIDs can be neighbours.  Without it, the
    #: prints sharing nothing tie (at the largest Sørensen distance, for one), and which of
    #: them fill up the ``k`` would be chance.
    needs_shared_bssid = True

    def __init__(self, radio: RadioMap, k: int) -> None:
        if k < 1:
            raise OsmAgParameterError("k must be at least 1", param="k")
        if k > len(radio):
            log.warning("k = %d is more than the %d usable fingerprints: every fix is their weighted mean",
                        k, len(radio))
        self.radio, self.k = radio, k

    @property
    def frame(self) -> LocalFrame:
        """The local frame fixes are given in."""
        return self.radio.frame

    def __len__(self) -> int:
        return len(self.radio)

    def _scores(self, values: FloatArray, heard: BoolArray, train: BoolArray | None) -> FloatArray:
        """(scans x prints) dissimilarity of scans (rows over the database's BSSIDs) to every print.

        ``train`` marks the prints a cross-validation fold may learn from (None: all).
        The scans hear no BSSID that those prints do not, so a BSSID none of them
        heard adds the same to every one of them, or nothing.
        """
        raise NotImplementedError

    def _weights(self, scores: FloatArray) -> FloatArray:
        """Weights of the neighbours from their scores, best first (1 / score)."""
        return 1.0 / (scores + 1e-6)

    def _place(self, near: IntArray, w: FloatArray) -> tuple[int, float, IntArray, FloatArray]:
        """The level, its share of the weight, and the neighbours (and weights) the position averages.

        The level is voted first; ties go to the best neighbour's level.  Only
        neighbours on that level place the fix.
        """
        levels = self.radio.levels[near]
        votes: dict[int, float] = defaultdict(float)
        for lv, wi in zip(levels.tolist(), w.tolist(), strict=True):
            votes[lv] += wi
        level = max(votes, key=lambda lv: (votes[lv], lv == int(levels[0])))
        on = levels == level
        return level, votes[level] / float(w.sum()), near[on], w[on]

    def locate(self, scan: Scan) -> Fix:
        """Locate one scan on the whole database."""
        values, heard, unknown, dropped = self.radio.query(scan)
        scores = self._matched(values[None, :], heard[None, :], None)[0]
        return self._fix(scores, values, heard, unknown, dropped)

    def _matched(self, values: FloatArray, heard: BoolArray, train: BoolArray | None) -> FloatArray:
        """:meth:`_scores`, infinite for the prints that may not be neighbours."""
        scores = self._scores(values, heard, train)
        if self.needs_shared_bssid:
            shares = heard.astype(float) @ self.radio.heard_f.T > 0
            scores = np.where(shares, scores, np.inf)
        if train is not None:
            scores[:, ~train] = np.inf
        return scores

    def _fix(self, scores: FloatArray, values: FloatArray, heard: BoolArray, unknown: int, dropped: int) -> Fix:
        k = min(self.k, int(np.isfinite(scores).sum()))
        if k == 0:
            raise NoFixError("no fingerprint of the database is left to compare with")
        near = np.argpartition(scores, k - 1)[:k]
        near = near[np.argsort(scores[near], kind="stable")]
        w = self._weights(scores[near])
        level, share, used, wl = self._place(near, w)
        wl = wl / wl.sum()
        pts = self.radio.xy[used]
        xy = wl @ pts
        dev = pts - xy
        cov = (dev * wl[:, None]).T @ dev
        lat, lon = self.frame.to_latlon(xy[0], xy[1])
        best = int(near[0])
        # RMS dB difference to the best print over what the scan heard (its unheard as MISSING_DBM).
        theirs = np.where(self.radio.heard[best], self.radio.mean[best], MISSING_DBM)[heard]
        residual = float(np.sqrt(np.mean((values[heard] - theirs) ** 2)))
        return Fix(
            x=float(xy[0]), y=float(xy[1]), lat=float(lat), lon=float(lon), level=level,
            level_probability=share,
            cov=((float(cov[0, 0]), float(cov[0, 1])), (float(cov[1, 0]), float(cov[1, 1]))),
            sigma_m=math.sqrt(max(float(np.trace(cov)), 0.0)),
            aps_used=tuple(int(i) for i in self.radio.ids[near]), residual_db=residual,
            unknown_bssids=unknown, dropped_readings=dropped, model_source=self.model_source,
        )

    def cross_validate(self, folds: int | npt.ArrayLike | None = None, *, seed: int = 0,
                       progress: Callable[[], None] | None = None) -> Evaluation:
        """Locate every database fingerprint with the other folds as the database.

        ``folds`` is None to leave one out, a number of random folds (``seed``),
        or the fold of each usable fingerprint (e.g. from
        :meth:`~osmag_wifi_spec.localization.splits.Split.labels`).  The truth
        is each node's own position and level.
        """
        n = len(self.radio)
        fold = fold_labels(folds, n, seed=seed)
        heard, values = self.radio.heard, self.radio.mean
        prints_hearing = heard.sum(axis=0)
        results: dict[int, PointResult] = {}
        for f in np.unique(fold):
            in_fold = fold == f
            test = np.flatnonzero(in_fold)
            # Only BSSIDs the training prints hear are dimensions, as for a new scan.
            seen = prints_hearing - heard[test].sum(axis=0) > 0
            q_heard = heard[test] & seen
            q_values = np.where(q_heard, values[test], 0.0)
            scores = self._matched(q_values, q_heard, ~in_fold) if not in_fold.all() \
                else np.full((len(test), n), np.inf)
            for row, i in enumerate(test.tolist()):
                results[i] = self._held_out(i, scores[row], q_values[row], q_heard[row])
                if progress is not None:
                    progress()
        return Evaluation([results[i] for i in range(n)])

    def _held_out(self, i: int, scores: FloatArray, values: FloatArray, heard: BoolArray) -> PointResult:
        x, y = float(self.radio.xy[i, 0]), float(self.radio.xy[i, 1])
        level, node = int(self.radio.levels[i]), int(self.radio.ids[i])
        if not heard.any():
            return PointResult(node, None, level, None, None, x_true=x, y_true=y,
                               failure="none of its BSSIDs is heard by the other fingerprints")
        unknown = int(self.radio.heard[i].sum() - heard.sum())
        try:
            fix = self._fix(scores, values, heard, unknown, 0)
        except NoFixError as exc:
            return PointResult(node, None, level, None, None, x_true=x, y_true=y, failure=exc.message)
        return PointResult(node, math.hypot(fix.x - x, fix.y - y), level, fix.level, fix.sigma_m,
                           fix.x, fix.y, x, y)


def blocks(n_scans: int, n_prints: int, n_cols: int) -> Iterator[slice]:
    """Slices of the scans, so that (scans x prints x BSSIDs) of one slice stays small."""
    step = max(1, _BLOCK // max(1, n_prints * n_cols))
    for start in range(0, n_scans, step):
        yield slice(start, min(start + step, n_scans))


def _reading_stats(fp: Fingerprint, band: tuple[float, float] | None) -> dict[str, tuple[float, float, int]]:
    """BSSID -> (mean, std, count) of the readings a scan would keep (and in ``band``)."""
    lo, hi = RSSI_VALID_DBM
    values: dict[str, list[float]] = defaultdict(list)
    for b, r, f in zip(fp.bssids, fp.rssi.tolist(), fp.freq.tolist(), strict=True):
        if not (math.isfinite(r) and lo <= r <= hi):
            continue
        if band is not None and not (math.isfinite(f) and band[0] <= f <= band[1]):
            continue
        values[b].append(r)
    return {b: (float(np.mean(v)), float(np.std(v)), len(v)) for b, v in values.items()}
