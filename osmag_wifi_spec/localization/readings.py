"""A survey's readings as flat arrays, so grouping and fitting need no loop per reading."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from itertools import chain

import numpy as np
import numpy.typing as npt

from osmag_wifi_spec.model.wifi import Fingerprint
from osmag_wifi_spec.spec.bands import RSSI_VALID_DBM, band_of

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]


@dataclass(frozen=True)
class SurveyReadings:
    """Every complete reading of the fingerprints: one row per reading."""

    #: Index of the reading's fingerprint.
    fp: IntArray
    #: Index into :attr:`bssids`.
    bssid: IntArray
    #: Distinct lower-case BSSIDs, sorted.
    bssids: list[str]
    rssi: FloatArray
    #: Band token of the reading's frequency ('' when unknown).
    band: npt.NDArray[np.str_]
    #: Whether the reading is usable: RSSI in range, fingerprint with a level and a position.
    valid: npt.NDArray[np.bool_]

    @classmethod
    def of(cls, fingerprints: Sequence[Fingerprint]) -> SurveyReadings:
        """The readings of ``fingerprints``, in their order."""
        counts = [len(fp.bssids) for fp in fingerprints]
        fp = np.repeat(np.arange(len(fingerprints), dtype=np.int64), counts)
        names = np.array(list(chain.from_iterable(f.bssids for f in fingerprints)), dtype=str)
        bssids, code = np.unique(names, return_inverse=True) if len(names) else (np.array([], dtype=str), fp)
        rssi = np.concatenate([f.rssi for f in fingerprints]) if fingerprints else np.zeros(0)
        freq = np.concatenate([f.freq for f in fingerprints]) if fingerprints else np.zeros(0)
        placed = np.array([f.level is not None and math.isfinite(f.x) and math.isfinite(f.y) for f in fingerprints],
                          dtype=bool)
        lo, hi = RSSI_VALID_DBM
        valid = (rssi >= lo) & (rssi <= hi) & placed[fp] if len(fp) else np.zeros(0, dtype=bool)
        return cls(fp, code.astype(np.int64), bssids.tolist(), rssi, band_of(freq), valid)

    def strongest(self, owner: IntArray, *, bands: set[str] | None = None, default_band: str = "5G"
                  ) -> tuple[IntArray, IntArray, npt.NDArray[np.str_], FloatArray]:
        """The strongest valid reading per (owner, fingerprint, band), sorted that way.

        ``owner`` gives, per BSSID index, the AP (or radio) it belongs to, -1
        for none.  Readings without a band count as ``default_band``;
        with ``bands``, only those bands are kept.
        """
        tokens, token = self._band_tokens
        # Bands by number, in the order of their names: sorting numbers is faster than sorting strings.
        names, rank = np.unique(np.where(tokens == "", default_band, tokens), return_inverse=True)
        band = rank.ravel()[token]
        who = owner[self.bssid] if len(self.bssid) else np.zeros(0, dtype=np.int64)
        keep = self.valid & (who >= 0)
        if bands is not None:
            keep &= np.isin(names, sorted(bands))[band]
        who, fp, band, rssi = who[keep], self.fp[keep], band[keep], self.rssi[keep]
        # One key for (owner, fingerprint, band), strongest first within each.
        key = (who * (int(fp.max(initial=0)) + 1) + fp) * len(names) + band
        order = np.lexsort((-rssi, key))
        key = key[order]
        first = np.ones(len(key), dtype=bool)
        first[1:] = key[1:] != key[:-1]
        pick = order[first]
        return who[pick], fp[pick], names[band[pick]], rssi[pick]

    @cached_property
    def _band_tokens(self) -> tuple[npt.NDArray[np.str_], IntArray]:
        """The distinct band tokens of the readings, and each reading's index into them."""
        tokens, inverse = np.unique(self.band, return_inverse=True)
        return tokens, inverse.ravel().astype(np.int64)
