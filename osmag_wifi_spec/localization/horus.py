"""Probabilistic fingerprinting in the manner of Horus (Youssef and Agrawala, 2005).

Each print holds, per BSSID, a Gaussian of its readings: their mean, and a
spread of sqrt(std**2 + :data:`SCAN_SIGMA_DB` ** 2), as one scan is as noisy
as the receiver whatever the print's own spread.  A scan's negative
log-likelihood at a print sums, over the BSSIDs the scan heard:

* heard by the print too: the Gaussian's, ``z**2 / 2 + log(sigma)``;
* not heard by the print: it would have read it below the receiver's floor
  (the 1st percentile of the database's readings), so the floor is its mean.

BSSIDs only the print heard add nothing, as in Horus: scans and prints of one
survey list very different numbers of BSSIDs (16 to 104 on the real data), and
charging a print for each one the scan missed made the fixes on the real
scans worse, not better.

Each term is capped at :data:`TERM_CAP` (3 sigma), so one odd BSSID cannot
outweigh the rest.  The ``k`` most likely prints give the fix, weighted by
their likelihood (Horus's centre of mass); the level is voted first.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import cached_property

import numpy as np

from osmag_wifi_spec.defaults import DEFAULT_K
from osmag_wifi_spec.localization.radiomap import MISSING_DBM, BoolArray, FloatArray, PrintMatcher, RadioMap, blocks
from osmag_wifi_spec.model.frame import LocalFrame
from osmag_wifi_spec.model.wifi import Fingerprint

#: The spread of one scan's reading about a print's mean (dB).
SCAN_SIGMA_DB = 4.0
#: The receiver's floor is this quantile of the database's readings.
FLOOR_QUANTILE = 0.01
#: Largest negative log-likelihood one BSSID adds: a 3-sigma miss.
TERM_CAP = 4.5


class HorusLocator(PrintMatcher):
    """Locate scans by the likelihood of their readings at each print (see the module docstring).

    Parameters
    ----------
    fingerprints
        The database: fingerprint nodes with a level (others are left out).
    frame
        The local frame to answer in.
    k
        Number of most likely prints averaged.
    """

    def __init__(self, fingerprints: Sequence[Fingerprint], frame: LocalFrame, *, k: int = DEFAULT_K) -> None:
        super().__init__(RadioMap(fingerprints, frame), k)

    @cached_property
    def _gaussians(self) -> tuple[FloatArray, FloatArray]:
        """Each print's spread per BSSID (dB) and its log, built once."""
        sigma = np.sqrt(self.radio.std**2 + SCAN_SIGMA_DB**2)
        return sigma, np.log(sigma)

    def _scores(self, values: FloatArray, heard: BoolArray, train: BoolArray | None) -> FloatArray:
        r = self.radio
        sigma, log_sigma = self._gaussians
        # The receiver's floor, from the prints matched against only; a quantile, as a few
        # readings lie far below the rest.
        known = r.heard if train is None else r.heard & train[:, None]
        floor = float(np.quantile(r.mean[known], FLOOR_QUANTILE)) if known.any() else MISSING_DBM
        # Only the BSSIDs some scan heard add terms.
        cols = np.flatnonzero(heard.any(axis=0))
        values, heard = values[:, cols], heard[:, cols]
        mu, db_heard, sigma, log_sigma = r.mean[:, cols], r.heard[:, cols], sigma[:, cols], log_sigma[:, cols]
        out = np.empty((len(values), len(r)))
        for part in blocks(len(values), len(r), len(cols)):
            q, qh = values[part, None, :], heard[part, None, :]
            both = qh & db_heard[None]
            z = np.where(both, (q - mu[None]) / sigma[None], np.maximum(q - floor, 0.0) / SCAN_SIGMA_DB)
            terms = np.minimum(0.5 * z * z, TERM_CAP) + np.where(both, log_sigma[None], math.log(SCAN_SIGMA_DB))
            out[part] = np.where(qh, terms, 0.0).sum(axis=2)
        return out

    def _weights(self, scores: FloatArray) -> FloatArray:
        """Likelihoods relative to the best print's."""
        w: FloatArray = np.exp(-(scores - scores.min()))
        return w
