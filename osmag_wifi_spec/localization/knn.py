"""Weighted-KNN fingerprinting: the baseline the paper compares the AP map against.

A scan is matched to its ``k`` nearest fingerprints in signal space; the
level is their weighted vote, and the position the weighted mean, in metres,
of the neighbours on that level.  Weights are 1 / distance.  Except in the
``union`` and ``paper`` styles, which reproduce older code, only prints that
heard at least one of the scan's BSSIDs can be neighbours.  What "nearest"
means is the style (:class:`~osmag_wifi_spec.defaults.KnnStyle`):

``union``
    Euclidean (dB) over every BSSID of the database, one not heard reading
    :data:`MISSING_DBM` (this project's first KNN).  A print that hears little
    reads -100 almost everywhere, as a far-away scan does, so far prints can
    win, even prints that heard none of the scan's BSSIDs.
``scan``
    Euclidean over the BSSIDs the scan heard, a print that lacks one reading
    :data:`MISSING_DBM` there.  What prints hear beyond the scan is ignored.
``shared``
    RMS difference over the BSSIDs both hear, each BSSID only one of them
    hears counting as a difference of :data:`SHARED_PENALTY_DB`, over all the
    BSSIDs either hears.  A print that hears little shares little and is far.
``powed``
    Torres-Sospedra et al. (2015): readings as ((RSSI - min) / -min) ** e
    with min = :data:`POWED_MIN_DBM` (0 when not heard), compared with the
    Sørensen (Bray-Curtis) distance, their best combination on UJIIndoorLoc.
``paper``
    The published code's KNN: 5 GHz readings (5180-5320 MHz) only, ``union``
    with -100 dBm, scikit-learn's distance weights (an exact match takes all
    the weight), and the position averaged over all ``k`` neighbours whatever
    their level.  The published code then moves the fix into the building
    outline of the test point's *true* level; that uses the truth, so it is
    left out here.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import cached_property

import numpy as np

from osmag_wifi_spec.defaults import DEFAULT_K, DEFAULT_KNN_STYLE, KnnStyle
from osmag_wifi_spec.errors import OsmAgParameterError
from osmag_wifi_spec.localization.radiomap import (
    MISSING_DBM,
    BoolArray,
    FloatArray,
    IntArray,
    PrintMatcher,
    RadioMap,
    blocks,
)
from osmag_wifi_spec.model.frame import LocalFrame
from osmag_wifi_spec.model.wifi import Fingerprint

__all__ = ["MISSING_DBM", "PAPER_BAND_MHZ", "POWED_MIN_DBM", "SHARED_PENALTY_DB", "KnnLocator"]

#: Difference (dB) a BSSID heard by only one of scan and print counts as, in the ``shared`` style.
SHARED_PENALTY_DB = 20.0
#: The lowest RSSI of the ``powed`` representation (UJIIndoorLoc's -104 dBm); weaker reads as not heard.
POWED_MIN_DBM = -104.0
#: The band the published code keeps (MHz): channels 36-64.
PAPER_BAND_MHZ = (5180.0, 5320.0)


class KnnLocator(PrintMatcher):
    """Locate scans by their nearest fingerprints in RSSI space (see the module docstring).

    Parameters
    ----------
    fingerprints
        The database: fingerprint nodes with a level (others are left out).
    frame
        The local frame to answer in; fingerprint positions are taken from
        their lat/lon, so a database with another root node still fits.
    k
        Number of neighbours.
    style
        The distance (:class:`~osmag_wifi_spec.defaults.KnnStyle`).
    """

    def __init__(self, fingerprints: Sequence[Fingerprint], frame: LocalFrame, *, k: int = DEFAULT_K,
                 style: KnnStyle = DEFAULT_KNN_STYLE) -> None:
        if k < 1:
            raise OsmAgParameterError("k must be at least 1", param="k")
        self.style = KnnStyle(style)
        band = PAPER_BAND_MHZ if self.style is KnnStyle.paper else None
        super().__init__(RadioMap(fingerprints, frame, band=band), k)
        # Today's union and the published code rank every print, sharing a BSSID or not.
        self.needs_shared_bssid = self.style not in (KnnStyle.union, KnnStyle.paper)

    @cached_property
    def _db(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """The database side of the style's distance, built once: (x, x**2, row sums of x and x**2).

        ``x`` is the powed readings for ``powed``, the readings with 0 where not
        heard for ``shared``, and the readings with MISSING_DBM for the others.
        """
        r = self.radio
        if self.style is KnnStyle.powed:
            x = _powed(r.mean, r.heard)
        elif self.style is KnnStyle.shared:
            x = np.where(r.heard, r.mean, 0.0)
        else:
            x = np.where(r.heard, r.mean, MISSING_DBM)
        x2 = x * x
        return x, x2, x.sum(axis=1), x2.sum(axis=1)

    def _scores(self, values: FloatArray, heard: BoolArray, train: BoolArray | None) -> FloatArray:
        x, x2, x_sum, x2_sum = self._db
        style = self.style
        if style is KnnStyle.powed:
            return _sorensen(_powed(values, heard), x, x_sum)
        if style is KnnStyle.shared:
            return _shared(values, heard, self.radio.heard_f, x, x2, SHARED_PENALTY_DB)
        if style is KnnStyle.scan:
            h = heard.astype(float)
            q = np.where(heard, values, 0.0)
            d2 = (q * q).sum(axis=1)[:, None] - 2.0 * q @ x.T + h @ x2.T
        else:  # union and paper
            q = np.where(heard, values, MISSING_DBM)
            d2 = (q * q).sum(axis=1)[:, None] + x2_sum[None, :] - 2.0 * q @ x.T
        out: FloatArray = np.sqrt(np.maximum(d2, 0.0))
        return out

    def _weights(self, scores: FloatArray) -> FloatArray:
        if self.style is KnnStyle.paper and np.any(scores == 0.0):
            exact: FloatArray = (scores == 0.0).astype(float)  # scikit-learn: exact matches share all the weight
            return exact
        return super()._weights(scores)

    def _place(self, near: IntArray, w: FloatArray) -> tuple[int, float, IntArray, FloatArray]:
        level, share, used, wl = super()._place(near, w)
        if self.style is KnnStyle.paper:
            return level, share, near, w  # the published code averages every neighbour
        return level, share, used, wl


def _shared(qv: FloatArray, qh: BoolArray, b: FloatArray, dv: FloatArray, dv2: FloatArray,
            penalty: float) -> FloatArray:
    """RMS difference over the union of heard BSSIDs, each unshared one counting ``penalty`` dB.

    ``b`` is 1.0 where a print heard a BSSID; ``dv`` and ``dv2`` are its readings and
    their squares, 0 where not heard.
    """
    a = qh.astype(float)
    q = np.where(qh, qv, 0.0)
    sq = (q * q) @ b.T - 2.0 * q @ dv.T + a @ dv2.T
    both = a @ b.T
    either = a.sum(axis=1)[:, None] + b.sum(axis=1)[None, :] - both
    total = np.maximum(sq, 0.0) + penalty**2 * (either - both)
    out: FloatArray = np.sqrt(total / np.maximum(either, 1.0))
    return out


def _powed(values: FloatArray, heard: BoolArray) -> FloatArray:
    """Torres-Sospedra's powed representation: 0 when not heard, up to 1 at 0 dBm."""
    positive = np.where(heard, np.maximum(values - POWED_MIN_DBM, 0.0), 0.0)
    return (positive / -POWED_MIN_DBM) ** math.e


def _sorensen(q: FloatArray, d: FloatArray, d_sum: FloatArray) -> FloatArray:
    """Sørensen (Bray-Curtis) distance of every row of ``q`` to every row of ``d`` (row sums ``d_sum``), 0 .. 1.

    Where a scan reads 0, ``|q - d|`` is ``d``: only the columns some scan heard
    are compared one by one, the rest come from the row sums.
    """
    out = np.empty((len(q), len(d)))
    cols = np.flatnonzero((q > 0).any(axis=0))
    qc, dc = q[:, cols], d[:, cols]
    rest = d_sum - dc.sum(axis=1)
    for part in blocks(len(q), len(d), len(cols)):
        num = np.abs(qc[part, None, :] - dc[None, :, :]).sum(axis=2) + rest[None, :]
        den = q[part].sum(axis=1)[:, None] + d_sum[None, :]
        out[part] = np.divide(num, den, out=np.ones_like(num), where=den > 0)
    return out
