"""JSON as the scan and result files use it: numbers only where JSON has them, and no giant integers."""

from __future__ import annotations

import json
import math
from typing import Any

#: Integers longer than this are no RSSI, time or id (and Python's int() refuses thousands of digits).
MAX_INT_DIGITS = 64


class JsonNumberError(ValueError):
    """A number JSON does not allow (NaN, Infinity), or none of ours can be; the message says which."""


def _constant(name: str) -> Any:
    raise JsonNumberError(f"{name} is not a number JSON allows")


def _float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise JsonNumberError(f"{text} is not a number JSON allows")
    return value


def _int(text: str) -> int:
    digits = len(text.lstrip("-"))
    if digits > MAX_INT_DIGITS:
        raise JsonNumberError(f"{text[:20]}... is an integer of {digits:,} digits, too long for any value here")
    return int(text)


def loads(text: str) -> Any:
    """``json.loads`` refusing NaN, Infinity, floats beyond the double range and integers of over 64 digits.

    Raises
    ------
    JsonNumberError
        For such a number; ``json.JSONDecodeError`` for malformed JSON.
    """
    return json.loads(text, parse_constant=_constant, parse_float=_float, parse_int=_int)
