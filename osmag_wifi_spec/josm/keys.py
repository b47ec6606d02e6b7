"""Concrete spellings of the key table's templates, for MapCSS, which has no placeholders."""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Iterator
from functools import cache

from osmag_wifi_spec.josm.mapcss import alternation
from osmag_wifi_spec.spec.keys import KeySpec, band_aliases, raw_spec

#: Reading indices ``i`` the per-reading rules cover (the published scans go up to 104).
MAX_READING_INDEX = 127
#: AP list indices ``k`` of ``osmAG:WiFi:BSSID:<band>:<k>`` the rules cover (the published APs use 0-4).
MAX_LIST_INDEX = 15


@cache
def band_spellings() -> dict[str, tuple[str, ...]]:
    """Every spelling of each band, the canonical token first (``5G``, then ``5.2G``, ``5.8G``...)."""
    out: dict[str, list[str]] = {}
    for spelling, token in band_aliases().items():
        out.setdefault(token, []).append(spelling)
    return {token: (token, *sorted(s for s in names if s != token)) for token, names in out.items()}


def fill(template: str, params: dict[str, str]) -> str:
    """``template`` with its placeholders replaced (``<i>`` by ``params["i"]``...)."""
    for name, value in params.items():
        template = template.replace(f"<{name}>", value)
    return template


def spellings(spec: KeySpec, **params: str) -> tuple[str, tuple[str, ...]]:
    """The canonical key of ``spec`` for ``params``, and every alias spelling of it.

    Band placeholders take every spelling of the band (``5.8G`` for ``5G``),
    as the key table reads them.

    Examples
    --------
    >>> from osmag_wifi_spec.spec import key_table
    >>> spellings(key_table().spec_for("osmAG:WiFi:RSSI:<i>"), i="7")
    ('osmAG:WiFi:RSSI:7', ('osmAG:WIFI:RSSI:7',))
    """
    canonical = fill(spec.key, params)
    bands = band_spellings()[params["band"]] if "band" in params else ("",)
    out: list[str] = []
    for template in (spec.key, *spec.aliases):
        for band in bands if "<band>" in template else ("",):
            key = fill(template, {**params, "band": band} if band else params)
            if key != canonical and key not in out:
                out.append(key)
    return canonical, tuple(out)


def covered_params(spec: KeySpec) -> Iterator[dict[str, str]]:
    """The placeholder values the rules spell out for a key template, canonical bands only."""
    names = [n for n in ("i", "k", "band", "param") if f"<{n}>" in spec.key]
    values = {
        "i": [str(i) for i in range(MAX_READING_INDEX + 1)],
        "k": [str(k) for k in range(MAX_LIST_INDEX + 1)],
        "band": list(band_spellings()),
        "param": raw_spec()["placeholders"]["param"]["pattern"].split("|"),
    }
    for combo in itertools.product(*(values[n] for n in names)):
        yield dict(zip(names, combo, strict=True))


def keys_pattern(keys: Iterable[str]) -> str:
    """An anchored regex matching exactly ``keys``."""
    return "^" + alternation(keys) + "$"


def any_index_pattern(spec: KeySpec) -> str:
    """An anchored regex matching every spelling of ``spec``, any band, any reading or list index.

    Examples
    --------
    >>> from osmag_wifi_spec.spec import key_table
    >>> any_index_pattern(key_table().spec_for("osmAG:WiFi:RSSI:<i>"))
    '^osmAG:W(?:IFI|iFi):RSSI:[0-9]+$'
    """
    # The index goes in as a marker character, the same in every key, and comes out as [0-9]+.
    marker = "\x00"
    keys: list[str] = []
    for band in band_spellings() if "<band>" in spec.key else [None]:
        params = {n: marker for n in ("i", "k") if f"<{n}>" in spec.key} | ({"band": band} if band else {})
        canonical, aliases = spellings(spec, **params)
        keys += [canonical, *aliases]
    return keys_pattern(keys).replace(marker, "[0-9]+")
