"""Weighted-KNN fingerprinting: the baseline the paper compares the AP map against.

Each fingerprint of the database is a vector of RSSI over the union of the
database's BSSIDs; a BSSID not heard reads :data:`MISSING_DBM`.  A scan is
matched to its ``k`` nearest fingerprints in signal space (Euclidean, dB);
the level is their weighted vote, and the position the weighted mean, in
metres, of the neighbours on that level.  Weights are 1 / distance.
"""

from __future__ import annotations

import logging
import math
from collections import defaultdict
from collections.abc import Callable, Sequence

import numpy as np
import numpy.typing as npt

from osmag_wifi_spec.defaults import DEFAULT_K
from osmag_wifi_spec.errors import OsmAgParameterError
from osmag_wifi_spec.localization.evaluate import Evaluation, PointResult
from osmag_wifi_spec.localization.localizer import Fix, NoFixError, Scan, average_scan
from osmag_wifi_spec.model.frame import LocalFrame
from osmag_wifi_spec.model.wifi import Fingerprint
from osmag_wifi_spec.spec.bands import RSSI_VALID_DBM

log = logging.getLogger(__name__)

FloatArray = npt.NDArray[np.float64]

#: What a BSSID not heard reads in the RSSI vectors: below every real reading.
MISSING_DBM = -100.0
#: Keeps the weight of an exact match finite.
_EPS_DB = 1e-6


class KnnLocator:
    """Locate scans by their nearest fingerprints in RSSI space.

    Parameters
    ----------
    fingerprints
        The database: fingerprint nodes with a level (others are left out).
    frame
        The local frame to answer in; fingerprint positions are taken from
        their lat/lon, so a database with another root node still fits.
    k
        Number of neighbours.
    """

    def __init__(self, fingerprints: Sequence[Fingerprint], frame: LocalFrame, *, k: int = DEFAULT_K) -> None:
        if k < 1:
            raise OsmAgParameterError("k must be at least 1", param="k")
        usable = [fp for fp in fingerprints if fp.level is not None and len(fp.bssids)]
        if len(usable) < len(fingerprints):
            log.warning("left out %d fingerprint(s) without a level or readings", len(fingerprints) - len(usable))
        if not usable:
            raise NoFixError("the fingerprint database has no fingerprint with a level and readings")
        if k > len(usable):
            log.warning("k = %d is more than the %d usable fingerprints: every fix is their weighted mean",
                        k, len(usable))
        self.k = k
        self.frame = frame
        self.ids = np.array([fp.id for fp in usable], dtype=np.int64)
        self.levels = np.array([fp.level for fp in usable], dtype=np.int64)
        lat = np.array([fp.lat for fp in usable])
        lon = np.array([fp.lon for fp in usable])
        self.xy = np.column_stack(frame.to_xy(lat, lon))
        self.column: dict[str, int] = {}
        for fp in usable:
            for b in fp.bssids:
                self.column.setdefault(b, len(self.column))
        self.vectors = np.vstack([self._vector(_reading_means(fp)) for fp in usable])
        self._norms = np.einsum("ij,ij->i", self.vectors, self.vectors)

    def __len__(self) -> int:
        return len(self.ids)

    def _vector(self, readings: dict[str, float]) -> FloatArray:
        v = np.full(len(self.column), MISSING_DBM)
        for b, rssi in readings.items():
            j = self.column.get(b)
            if j is not None:
                v[j] = rssi
        return v

    def locate(self, scan: Scan) -> Fix:
        """Locate one scan (see the module docstring)."""
        readings, _, dropped = average_scan(scan)
        known = {b: r for b, r in readings.items() if b in self.column}
        unknown = len(readings) - len(known)
        if not known:
            if not scan.readings:
                raise NoFixError("the scan has no readings")
            raise NoFixError(f"none of the {len(readings)} BSSIDs heard is in the fingerprint database"
                             if readings else f"all {dropped} readings were dropped")
        v = self._vector(known)
        d2 = np.maximum(self._norms + v @ v - 2.0 * (self.vectors @ v), 0.0)
        return self._fix(np.sqrt(d2), unknown, dropped, len(known))

    def _fix(self, dist: FloatArray, unknown: int, dropped: int, heard: int) -> Fix:
        k = min(self.k, int(np.isfinite(dist).sum()))
        if k == 0:
            raise NoFixError("no fingerprint of the database is left to compare with")
        near = np.argpartition(dist, k - 1)[:k]
        near = near[np.argsort(dist[near], kind="stable")]
        w = 1.0 / (dist[near] + _EPS_DB)
        votes: dict[int, float] = defaultdict(float)
        for lv, wi in zip(self.levels[near].tolist(), w.tolist(), strict=True):
            votes[lv] += wi
        # The level first; ties go to the nearest neighbour's level.
        level = max(votes, key=lambda lv: (votes[lv], lv == int(self.levels[near[0]])))
        on = self.levels[near] == level
        wl = w[on] / w[on].sum()
        pts = self.xy[near[on]]
        xy = wl @ pts
        dev = pts - xy
        cov = (dev * wl[:, None]).T @ dev
        lat, lon = self.frame.to_latlon(xy[0], xy[1])
        return Fix(
            x=float(xy[0]), y=float(xy[1]), lat=float(lat), lon=float(lon), level=level,
            level_probability=votes[level] / float(w.sum()),
            cov=((float(cov[0, 0]), float(cov[0, 1])), (float(cov[1, 0]), float(cov[1, 1]))),
            sigma_m=math.sqrt(max(float(np.trace(cov)), 0.0)),
            aps_used=tuple(int(i) for i in self.ids[near]),
            residual_db=float(dist[near[0]]) / math.sqrt(max(heard, 1)),
            unknown_bssids=unknown, dropped_readings=dropped, model_source="none",
        )

    def cross_validate(self, folds: int | None = None, *, seed: int = 0,
                       progress: Callable[[], None] | None = None) -> Evaluation:
        """Locate every database fingerprint with the others as the database.

        ``folds=None`` leaves one out at a time; otherwise the fingerprints
        are dealt into ``folds`` folds at random (``seed``) and each fold is
        located on the rest.  The truth is each node's own position and level.
        """
        n = len(self)
        if folds is None:
            fold = np.arange(n)
        else:
            if not 2 <= folds <= n:
                raise OsmAgParameterError(f"cross-validation needs 2 to {n} folds for {n} fingerprints", param="folds")
            fold = np.random.default_rng(seed).permutation(n) % folds
        heard = self.vectors > MISSING_DBM
        gram = self.vectors @ self.vectors.T
        d2 = self._norms[:, None] + self._norms[None, :] - 2.0 * gram
        out = Evaluation()
        results: dict[int, PointResult] = {}
        for f in np.unique(fold):
            test, train = np.flatnonzero(fold == f), np.flatnonzero(fold != f)
            # Only BSSIDs the training prints hear are dimensions, as for a new scan.  On the
            # others every training print reads MISSING_DBM, so they add the same amount to a
            # test print's distance to each of them: take it off.
            unseen = ~heard[train].any(axis=0)
            extra = ((self.vectors[np.ix_(test, unseen)] - MISSING_DBM) ** 2).sum(axis=1)
            dist = np.full((len(test), len(self)), np.inf)
            dist[:, train] = np.sqrt(np.maximum(d2[np.ix_(test, train)] - extra[:, None], 0.0))
            known = (heard[test] & ~unseen).sum(axis=1)
            for row, i in enumerate(test.tolist()):
                results[i] = self._held_out(i, dist[row], int(heard[i].sum() - known[row]), int(known[row]))
                if progress is not None:
                    progress()
        out.points = [results[i] for i in range(len(self))]
        return out

    def _held_out(self, i: int, dist: FloatArray, unknown: int, known: int) -> PointResult:
        x, y = float(self.xy[i, 0]), float(self.xy[i, 1])
        level, node = int(self.levels[i]), int(self.ids[i])
        if known == 0:
            return PointResult(node, None, level, None, None, x_true=x, y_true=y,
                               failure="none of its BSSIDs is heard by the other fingerprints")
        try:
            fix = self._fix(dist, unknown, 0, known)
        except NoFixError as exc:
            return PointResult(node, None, level, None, None, x_true=x, y_true=y, failure=exc.message)
        return PointResult(node, math.hypot(fix.x - x, fix.y - y), level, fix.level, fix.sigma_m,
                           fix.x, fix.y, x, y)


def _reading_means(fp: Fingerprint) -> dict[str, float]:
    lo, hi = RSSI_VALID_DBM
    values: dict[str, list[float]] = defaultdict(list)
    for b, r in zip(fp.bssids, fp.rssi.tolist(), strict=True):
        if math.isfinite(r) and lo <= r <= hi:  # the readings a scan would keep
            values[b].append(r)
    return {b: float(np.mean(v)) for b, v in values.items()}

