"""WiFi bands and channel centre frequencies, from the specification data."""

from __future__ import annotations

from functools import cache

import numpy as np
import numpy.typing as npt

from osmag_wifi_spec.spec.keys import raw_spec

#: A received WiFi signal lies in this range (dBm); readings outside it are not physical.
RSSI_VALID_DBM = (-120.0, 0.0)
#: For validate and the JOSM rules: RSSI outside [RSSI_MIN_DBM, RSSI_MAX_DBM] is an error; above RSSI_WARN_DBM,
#: a warning.
(RSSI_MIN_DBM, RSSI_MAX_DBM), RSSI_WARN_DBM = RSSI_VALID_DBM, -20.0

#: Band tokens in the order used everywhere (tags, model, reports).
BAND_TOKENS: tuple[str, ...] = ("2G4", "5G", "6G")

#: Frequency ranges of the bands, MHz (inclusive), for classifying readings.
_BAND_RANGES_MHZ = {"2G4": (2400, 2500), "5G": (5150, 5925), "6G": (5925.5, 7125)}


@cache
def channel_table() -> dict[str, dict[int, int]]:
    """Channel number -> centre frequency (MHz), per band token.

    Examples
    --------
    >>> t = channel_table()
    >>> t["2G4"][1], t["2G4"][14], t["5G"][36], t["5G"][149], t["6G"][1]
    (2412, 2484, 5180, 5745, 5955)
    """
    out: dict[str, dict[int, int]] = {}
    for token, band in raw_spec()["bands"].items():
        ch = band["channels"]
        numbers = band.get("channel_list") or list(range(ch["first"], ch["last"] + 1, ch["step"]))
        table = {int(n): int(ch["base_mhz"] + ch["spacing_mhz"] * n) for n in numbers}
        table.update({int(n): int(f) for n, f in band.get("extra_channels", {}).items()})
        out[token] = table
    return out


@cache
def channel_centres_mhz() -> npt.NDArray[np.int64]:
    """Every valid channel centre frequency, sorted (MHz)."""
    freqs = {f for table in channel_table().values() for f in table.values()}
    return np.array(sorted(freqs), dtype=np.int64)


def is_channel_centre(freq_mhz: npt.ArrayLike) -> npt.NDArray[np.bool_]:
    """True where ``freq_mhz`` is the centre frequency of a WiFi channel."""
    f = np.asarray(freq_mhz, dtype=float)
    # searchsorted, not np.isin: isin sorts a copy of every reading, several arrays the size of the survey's.
    centres = channel_centres_mhz().astype(float)
    at = np.minimum(np.searchsorted(centres, f), len(centres) - 1)
    return np.asarray(centres[at] == f)


def band_of(freq_mhz: npt.ArrayLike) -> npt.NDArray[np.str_]:
    """Band token (``2G4``, ``5G``, ``6G``) of each frequency, ``''`` if none.

    Examples
    --------
    >>> band_of([2437, 5180, 5745, 6115, 900]).tolist()
    ['2G4', '5G', '5G', '6G', '']
    """
    f = np.asarray(freq_mhz, dtype=float)
    out = np.full(f.shape, "", dtype="<U3")
    for token, (lo, hi) in _BAND_RANGES_MHZ.items():
        out[(f >= lo) & (f <= hi)] = token
    return out
