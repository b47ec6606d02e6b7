"""Values a scan file holds, checked as every format checks them: times, BSSIDs, RSSI and frequencies."""

from __future__ import annotations

import math
import re
from decimal import ROUND_HALF_EVEN, Decimal, InvalidOperation
from functools import cache
from typing import Any, TypeGuard

from osmag_wifi_spec.spec.bands import RSSI_VALID_DBM, channel_centres_mhz

#: Times are Unix nanoseconds from 0 up to this (the year 2116): differences then fit in int64.
MAX_TIME_NS = 2**62
#: Frequencies a WiFi reading may have (MHz), as in the scan schema.
FREQ_MIN_MHZ, FREQ_MAX_MHZ = 2400, 7125

BSSID_RE = re.compile(r"[0-9A-Fa-f]{2}([:-][0-9A-Fa-f]{2}){5}")


def time_ns_of(text: str) -> int | None:
    """A whole number of nanoseconds in [0, MAX_TIME_NS), or None."""
    try:
        t = int(text.strip())
    except ValueError:
        return None
    return t if 0 <= t < MAX_TIME_NS else None


def seconds_to_ns(text: str) -> int | None:
    """Exact nanoseconds of a decimal time in seconds, or None outside [0, MAX_TIME_NS).

    Decimal keeps the digits a float would round (a float holds Unix times to 0.2 us).

    Examples
    --------
    >>> seconds_to_ns("1753940907.534356992"), seconds_to_ns("1.5e3"), seconds_to_ns("nan"), seconds_to_ns("-1")
    (1753940907534356992, 1500000000000, None, None)
    """
    try:
        d = Decimal(text.strip())
    except InvalidOperation:
        return None
    if not d.is_finite() or not 0 <= d < Decimal(MAX_TIME_NS) / 10**9:
        return None
    return int((d * 10**9).to_integral_value(ROUND_HALF_EVEN))


def is_number(value: Any) -> TypeGuard[int | float]:
    """Whether a decoded JSON value is a number (not a bool)."""
    return isinstance(value, int | float) and not isinstance(value, bool)


def is_whole(value: Any) -> bool:
    """Whether a decoded JSON value is a finite whole number."""
    return is_number(value) and math.isfinite(value) and value == int(value)


def freq_value_problem(freq: Any) -> str:
    """Why a frequency as read (None: not given) is not a WiFi channel's, or ''."""
    if freq is None:
        return ""
    if not is_whole(freq):
        return f"{freq!r} is not a whole number of MHz"
    return freq_problem(freq)


def freq_problem(freq: float) -> str:
    """Why a frequency (MHz) is not a WiFi channel's centre, or ''; the channels validate checks."""
    if not FREQ_MIN_MHZ <= freq <= FREQ_MAX_MHZ:
        return f"{freq:g} MHz is outside WiFi's {FREQ_MIN_MHZ}-{FREQ_MAX_MHZ} MHz"
    if freq not in channel_centres():
        return f"{freq:g} MHz is not a WiFi channel's centre frequency (2412, 5180, ...)"
    return ""


def rssi_problem(rssi: float) -> str:
    """Why a finite RSSI (dBm) is not one a receiver reports, or ''; the range validate and the localizer use."""
    lo, hi = RSSI_VALID_DBM
    if not lo <= rssi <= hi:
        return f"{rssi:g} dBm is outside {lo:g}..{hi:g} dBm, the range of a received WiFi signal"
    return ""


@cache
def channel_centres() -> frozenset[int]:
    """Centre frequencies (MHz) of the WiFi channels."""
    # A set, not is_channel_centre: this runs once per reading.
    return frozenset(channel_centres_mhz().tolist())


def finite_float(text: str) -> float | None:
    """The finite number ``text`` spells, or None."""
    try:
        value = float(text)
    except ValueError:
        return None
    return value if math.isfinite(value) else None
