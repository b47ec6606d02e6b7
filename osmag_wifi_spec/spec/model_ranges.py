"""The values a propagation-model tag on the root node may take.

One definition for ``osmag-tool validate`` (MODEL_INVALID) and for the model
loader (:meth:`~osmag_wifi_spec.localization.propagation.PropagationModel.from_tags`):
a value the validator passes never makes a command compute NaN, and one it
reports is refused by every command.  The ranges are data, in ``keys.json``.

>>> model_value_problem("osmAG:WiFi:model:n", "2.5") is None
True
>>> model_value_problem("osmAG:WiFi:model:5G:n", "1e308")
'osmAG:WiFi:model:5G:n=1e308 is outside 0.5..10'
"""

from __future__ import annotations

import math
import re
from functools import cache

from osmag_wifi_spec.spec.keys import raw_spec

MODEL_PREFIX = "osmAG:WiFi:model:"
#: Parameters that count something: whole numbers only.
WHOLE_PARAMS = ("links", "max_walls")
#: Settings of the whole model, never of one band (``osmAG:WiFi:model:<band>:<setting>`` is not read).
WHOLE_MODEL_SETTINGS = ("links", "fix_sigma_scale", "rx_offset", "level_temperature")


@cache
def model_ranges() -> dict[str, tuple[float, float]]:
    """Parameter name -> (lowest, highest) accepted value, both included."""
    return {p: (float(lo), float(hi)) for p, (lo, hi) in raw_spec()["model_ranges"]["ranges"].items()}


@cache
def _model_key() -> re.Pattern[str]:
    bands = "|".join(raw_spec()["bands"])
    params = "|".join(map(re.escape, model_ranges()))
    return re.compile(rf"{re.escape(MODEL_PREFIX)}(?:(?:{bands}):)?({params})")


def model_param(key: str) -> str | None:
    """The parameter a canonical model key sets (``osmAG:WiFi:model:5G:n`` -> ``n``), or None."""
    match = _model_key().fullmatch(key)
    return match.group(1) if match else None


#: A number as the root-node schema writes one: ASCII, no sign but minus, no blanks or underscores.
_NUMBER = re.compile(r"-?[0-9]+(\.[0-9]+)?([eE][-+]?[0-9]+)?")


def model_value_problem(key: str, text: str) -> str | None:
    """Why ``key=text`` is no usable model value (one phrase naming the tag), or None if it is.

    ``key`` is a canonical key; keys that set no model parameter are None.
    """
    param = model_param(key)
    if param is None:
        return None
    whole = param in WHOLE_PARAMS
    # float() alone would also take blanks, underscores and non-ASCII digits, which validate refuses.
    value = float(text) if _NUMBER.fullmatch(text) else math.nan
    if not math.isfinite(value) or (whole and not value.is_integer()):
        return f"{key}={text} is not a {'whole' if whole else 'finite'} number"
    problem = model_range_problem(param, value)
    return None if problem is None else f"{key}={text} {problem}"


def model_range_problem(param: str, value: float) -> str | None:
    """Why ``value`` is no value of model parameter ``param`` (``is outside 0.5..10``), or None."""
    if not math.isfinite(value):
        return f"is {value}, not a finite number"
    lo, hi = model_ranges()[param]
    return None if lo <= value <= hi else f"is outside {lo:g}..{hi:g}"
