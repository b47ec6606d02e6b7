"""WiFi objects of an osmAG map: fingerprints and access points.

Keys are read through the specification's key table, so aliases found in
real files (``osmAG:WIFI:...``, dotted band names) mean the same as their
canonical spelling.  Each object keeps its canonical tag dict (``tags``) and
the non-canonical keys it used (``aliased``), for the validator.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field, replace
from typing import TypeVar

import numpy as np
import numpy.typing as npt

from osmag_wifi_spec.io.osm_xml import OsmElement
from osmag_wifi_spec.model.frame import LocalFrame
from osmag_wifi_spec.spec.keys import KeyStatus, ResolvedKey, key_table

NODE_TYPE_KEY = "osmAG:node:type"
FINGERPRINT_LEVEL_KEY = "osmAG:WiFi:Fingerprint:Floor"
AP_LEVEL_KEY = "osmAG:WiFi:AP:level"
FIX_LEVEL_KEY = "osmAG:WiFi:Fix:level"
#: The OSM indoor key that JOSM's level filter reads; on WiFi nodes it mirrors the osmAG level key.
OSM_LEVEL_KEY = "level"
#: The osmAG level key of each WiFi node type (canonical spelling), which ``level`` mirrors.
LEVEL_KEY_BY_TYPE = {"fingerprint": FINGERPRINT_LEVEL_KEY, "AP": AP_LEVEL_KEY, "fix": FIX_LEVEL_KEY}
#: APs farther than this (m) outside the box of the map's areas are misplaced (a flipped sign, a wrong frame).
AP_OUTSIDE_LIMIT_M = 500.0
#: An AP's transmit offset over the model's RSSI0 (dB), and the largest the tools take.
TX_OFFSET_KEY = "osmAG:WiFi:AP:tx_offset"
TX_OFFSET_LIMIT_DB = 30.0

# Reading fields, by the template of their key.
_READING_FIELDS = {
    "osmAG:WiFi:BSSID:<i>": 0,
    "osmAG:WiFi:RSSI:<i>": 1,
    "osmAG:WiFi:Freq:<i>": 2,
}
_AP_BSSID = "osmAG:WiFi:BSSID:<band>:<k>"


@dataclass(eq=False)
class WifiNode:
    """What fingerprints and access points share."""

    element: OsmElement
    lat: float
    lon: float
    x: float
    y: float
    #: Level as an integer, or None if missing or not an integer.
    level: int | None
    #: Tags in canonical spelling (first occurrence wins); for fingerprints
    #: without the reading triplets (see ``raw_readings``).
    tags: dict[str, str]
    #: Keys found in a non-canonical spelling, with what they resolve to.
    aliased: list[ResolvedKey] = field(default_factory=list)
    #: Canonical keys that occurred more than once after canonicalisation.
    repeated: list[tuple[str, str, str]] = field(default_factory=list)

    @property
    def id(self) -> int:
        """The node id."""
        return self.element.id


@dataclass(eq=False)
class Fingerprint(WifiNode):
    """A WiFi scan at a known position (the node's)."""

    #: Reading indices as written (the i of ``osmAG:WiFi:BSSID:i``) of complete readings.
    index: list[str] = field(default_factory=list)
    #: Lower-case BSSIDs of complete readings.
    bssids: list[str] = field(default_factory=list)
    rssi: npt.NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    freq: npt.NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    #: Indices with only part of the BSSID/RSSI/Freq triplet: index -> present parts.
    incomplete: dict[str, tuple[str, ...]] = field(default_factory=dict)
    #: Reading values as written, for BSSID, RSSI and Freq: (indices, texts); the reading
    #: keys are not repeated in :attr:`tags`. Lists, not dicts, as a survey holds a million
    #: readings: when every reading is complete they are :attr:`index` and its texts, in its order.
    as_written: tuple[tuple[list[str], list[str]], ...] = (([], []), ([], []), ([], []))

    @property
    def time_start_ns(self) -> int | None:
        """The scan's start (Unix time, whole nanoseconds) from its ``time_start_ns`` tag, or None."""
        text = self.tags.get("time_start_ns", "").strip()
        return int(text) if text.isascii() and text.isdigit() else None

    @property
    def raw_readings(self) -> tuple[dict[str, str], ...]:
        """Reading values as written, index -> text, for BSSID, RSSI and Freq (built anew on each call)."""
        return tuple(dict(zip(i, v, strict=True)) for i, v in self.as_written)

    def reading_tags(self) -> dict[str, str]:
        """The reading tags in canonical spelling (``osmAG:WiFi:RSSI:3`` -> value)."""
        out: dict[str, str] = {}
        for name, (index, values) in zip(("BSSID", "RSSI", "Freq"), self.as_written, strict=True):
            out.update({f"osmAG:WiFi:{name}:{i}": v for i, v in zip(index, values, strict=True)})
        return out


@dataclass(eq=False)
class AccessPoint(WifiNode):
    """One physical access point and the BSSIDs it sends, per band."""

    #: band token -> lower-case BSSIDs in list order (duplicates kept).
    bssids: dict[str, list[str]] = field(default_factory=dict)

    @property
    def tx_offset_db(self) -> float:
        """The AP's transmit offset (``osmAG:WiFi:AP:tx_offset``, dB); 0 where none is given or it is no number."""
        try:
            value = float(self.tags.get(TX_OFFSET_KEY, "0"))
        except ValueError:
            return 0.0
        return value if math.isfinite(value) and abs(value) <= TX_OFFSET_LIMIT_DB else 0.0

    def all_bssids(self) -> list[str]:
        """Every BSSID of the AP, each once, in band then list order."""
        seen: dict[str, None] = {}
        for band in self.bssids.values():
            for b in band:
                seen.setdefault(b, None)
        return list(seen)


N = TypeVar("N", bound=WifiNode)


#: Readings that :func:`reading_blocks` puts in one block.
READINGS_AT_ONCE = 1 << 16


def reading_blocks(fps: Sequence[Fingerprint], limit: int | None = None) -> Iterator[Sequence[Fingerprint]]:
    """``fps`` in order, in runs of at most ``limit`` readings (default :data:`READINGS_AT_ONCE`).

    A fingerprint with more has a run of its own. For work on many readings
    at once without arrays of a whole survey's million, which would take more
    than the model holds of them.
    """
    limit = READINGS_AT_ONCE if limit is None else limit
    start = 0
    while start < len(fps):
        stop, n = start + 1, len(fps[start].rssi)
        while stop < len(fps) and n + len(fps[stop].rssi) <= limit:
            n += len(fps[stop].rssi)
            stop += 1
        yield fps[start:stop]
        start = stop


def in_frame(nodes: Sequence[N], frame: LocalFrame) -> list[N]:
    """The APs (or fingerprints) with x, y re-expressed in ``frame`` (from their lat/lon).

    Another file may have its own root node (or none): positions from it only
    mean something in another map after this.
    """
    if not nodes:
        return []
    x, y = frame.to_xy(np.array([a.lat for a in nodes]), np.array([a.lon for a in nodes]))
    return [replace(a, x=float(xi), y=float(yi)) for a, xi, yi in zip(nodes, x.tolist(), y.tolist(), strict=True)]


_LEVEL = re.compile(r"\s*(-?)0*([0-9]+)\s*")
#: Levels beyond this (either sign) are typos, not floors; numbers that big overflow array maths.
MAX_LEVEL = 999


def parse_level(text: str | None) -> int | None:
    """An osmAG level number (plain ASCII digits, -999..999), or None when absent, not an integer or out of range.

    Examples
    --------
    >>> parse_level("2"), parse_level("-1"), parse_level("1;2"), parse_level("1_0"), parse_level("1000")
    (2, -1, None, None, None)
    """
    if text is None:
        return None
    match = _LEVEL.fullmatch(text)
    # Length first: int() of thousands of digits is slow, then refused.
    if match is None or len(match.group(2)) > len(str(MAX_LEVEL)):
        return None
    value = int(match.group(1) + match.group(2))
    return value if abs(value) <= MAX_LEVEL else None


def is_integer_text(text: str) -> bool:
    """Whether ``text`` is an integer as :func:`parse_level` reads one, whatever its size."""
    return _LEVEL.fullmatch(text) is not None


@dataclass(frozen=True)
class LevelMirror:
    """A WiFi node's osmAG level key and the OSM ``level`` tag that mirrors it."""

    #: The osmAG level key (canonical spelling) of the node's type.
    key: str
    #: That key's value as written (its first spelling), or None when absent.
    value: str | None
    #: The ``level`` tag's value (the first), or None when absent.
    written: str | None

    @property
    def level(self) -> int | None:
        """The osmAG level as an integer, or None when absent or not one."""
        return parse_level(self.value)

    @property
    def mismatch(self) -> bool:
        """Whether ``level`` and the osmAG key are both integers, and differ."""
        mirrored = parse_level(self.written)
        return mirrored is not None and self.level is not None and mirrored != self.level

    def missing_tag(self) -> tuple[str, str] | None:
        """The ``level`` tag to add: when the node has none and its osmAG level is an integer."""
        level = self.level
        return (OSM_LEVEL_KEY, str(level)) if self.written is None and level is not None else None


def level_mirror(tags: Sequence[tuple[str, str]]) -> LevelMirror | None:
    """The level keys of a fingerprint, AP or fix node, read in any spelling; None for other tags.

    Examples
    --------
    >>> m = level_mirror([("osmAG:node:type", "ap"), ("osmAG:WIFI:AP:level", "02")])
    >>> m.key, m.level, m.written, m.missing_tag()
    ('osmAG:WiFi:AP:level', 2, None, ('level', '2'))
    >>> level_mirror([("osmAG:node:type", "fix"), ("osmAG:WiFi:Fix:level", "1"), ("level", "2")]).mismatch
    True
    """
    # The node's type as the map model reads it: the last value, as JOSM keeps it.
    kind = next((v for k, v in reversed(tags) if k == NODE_TYPE_KEY), None)
    key = LEVEL_KEY_BY_TYPE.get(key_table().canonical_value(NODE_TYPE_KEY, kind)) if kind is not None else None
    if key is None:
        return None
    value = next((v for k, v in tags if (_KEY_INFO.get(k) or _key_info(k))[0] == key), None)
    written = next((v for k, v in tags if k == OSM_LEVEL_KEY), None)
    return LevelMirror(key, value, written)


def with_level_mirror(tags: Sequence[tuple[str, str]]) -> list[tuple[str, str]]:
    """``tags`` plus the ``level`` tag a WiFi node lacks (see :meth:`LevelMirror.missing_tag`).

    The new tag goes at the end, or in key order when the tags were sorted by key (as JOSM writes them).
    """
    mirror = level_mirror(tags)
    extra = mirror.missing_tag() if mirror is not None else None
    out = list(tags)
    if extra is None:
        return out
    keys = [k for k, _ in out]
    out.append(extra)
    return sorted(out, key=lambda kv: kv[0]) if keys == sorted(keys) else out


# Per raw key: (canonical key, resolution if not canonical, reading slot, index).
_KeyInfo = tuple[str, "ResolvedKey | None", int, str]
_KEY_INFO: dict[str, _KeyInfo] = {}


def _key_info(key: str) -> _KeyInfo:
    # Surveys repeat the same few hundred keys on every node: resolve each once.
    r = key_table().resolve(key)
    plain = r.status is KeyStatus.CANONICAL or r.status is KeyStatus.UNKNOWN
    canonical = key if plain or r.canonical is None else r.canonical
    slot = _READING_FIELDS.get(r.spec.key, -1) if r.spec is not None else -1
    # The index as written: "01" and "1" are two keys, so two readings.
    index = r.params["i"] if slot >= 0 else ""
    info: _KeyInfo = (canonical, None if plain else r, slot, index)
    _KEY_INFO[key] = info
    return info


def canonicalize(
    element: OsmElement,
) -> tuple[dict[str, str], list[ResolvedKey], list[tuple[str, str, str]]]:
    """Canonical tag dict of ``element``, its aliased keys, and repeated keys.

    Returns
    -------
    tags
        canonical key -> value (first occurrence wins); deprecated keys
        without replacement and unknown keys keep their spelling.
    aliased
        resolutions of every key not spelled canonically.
    repeated
        (canonical key, kept value, dropped value) for keys given twice.
    """
    tags, aliased, repeated, _parts = _canonicalize(element, split_readings=False)
    return tags, aliased, repeated


def _canonicalize(
    element: OsmElement, *, split_readings: bool
) -> tuple[dict[str, str], list[ResolvedKey], list[tuple[str, str, str]], tuple[dict[str, str], ...]]:
    # The hot loop of reading a survey: keep it to dict operations.
    tags: dict[str, str] = {}
    aliased: list[ResolvedKey] = []
    repeated: list[tuple[str, str, str]] = []
    parts: tuple[dict[str, str], ...] = ({}, {}, {})
    memo_get = _KEY_INFO.get
    for k, v in element.tags:
        info = memo_get(k)
        if info is None:
            info = _key_info(k)
        ck, resolved, slot, index = info
        if resolved is not None:
            aliased.append(resolved)
        if slot >= 0 and split_readings:
            d = parts[slot]
            if index in d:
                repeated.append((ck, d[index], v))
            else:
                d[index] = v
            continue
        if ck in tags:
            repeated.append((ck, tags[ck], v))
        else:
            tags[ck] = v
    return tags, aliased, repeated, parts


def read_fingerprint(
    element: OsmElement, lat: float, lon: float, x: float, y: float
) -> Fingerprint:
    """Build a :class:`Fingerprint` from a node tagged as one."""
    tags, aliased, repeated, parts = _canonicalize(element, split_readings=True)
    b, rs, fr = parts
    incomplete: dict[str, tuple[str, ...]] = {}
    whole = b.keys() == rs.keys() == fr.keys()
    if not whole:
        for i in b.keys() | rs.keys() | fr.keys():
            present = tuple(
                name for name, d in zip(("BSSID", "RSSI", "Freq"), parts, strict=True) if i in d
            )
            if len(present) < 3:
                incomplete[i] = present
        complete = sorted(b.keys() & rs.keys(), key=_index_order)
    else:
        complete = sorted(b, key=_index_order)
    written = [b[i] for i in complete]
    rssi_texts = [rs[i] for i in complete]
    freq_texts = [fr.get(i, "nan") for i in complete]
    joined = "\n".join(written)
    lowered = joined.lower()
    # Most surveys write lower case already: then the BSSIDs are the texts as written.
    bssids = lowered.split("\n") if lowered != joined else written
    # With every reading complete (the usual case), the texts as written share the
    # lists of the complete readings: no second copy of a survey's million readings.
    as_written = (((complete, written), (complete, rssi_texts), (complete, freq_texts)) if whole
                  else tuple((list(d), list(d.values())) for d in parts))
    return Fingerprint(
        element=element, lat=lat, lon=lon, x=x, y=y,
        level=parse_level(tags.get(FINGERPRINT_LEVEL_KEY)),
        tags=tags, aliased=aliased, repeated=repeated,
        index=complete,
        bssids=bssids,
        rssi=_floats(rssi_texts),
        freq=_floats(freq_texts),
        incomplete=incomplete, as_written=as_written,
    )


def _index_order(i: str) -> tuple[int, str]:
    return int(i), i


def read_access_point(
    element: OsmElement, lat: float, lon: float, x: float, y: float
) -> AccessPoint:
    """Build an :class:`AccessPoint` from a node tagged as one."""
    tags, aliased, repeated = canonicalize(element)
    resolve = key_table().resolve
    lists: dict[str, list[tuple[int, str]]] = {}
    # Repeated canonical keys (a 5G and a 5.8G spelling of one slot) still name BSSIDs.
    extra = [(ck, dropped) for ck, _, dropped in repeated]
    for k, v in [*tags.items(), *extra]:
        r = resolve(k)
        if r.spec is not None and r.spec.key == _AP_BSSID:
            lists.setdefault(r.params["band"], []).append((int(r.params["k"]), v.lower()))
    bssids = {band: [b for _, b in sorted(items)] for band, items in sorted(lists.items())}
    return AccessPoint(
        element=element, lat=lat, lon=lon, x=x, y=y,
        level=parse_level(tags.get(AP_LEVEL_KEY)),
        tags=tags, aliased=aliased, repeated=repeated, bssids=bssids,
    )


def _floats(values: list[str]) -> npt.NDArray[np.float64]:
    try:
        return np.asarray(values, dtype=float)
    except ValueError:
        out = np.empty(len(values))
        for j, v in enumerate(values):
            try:
                out[j] = float(v)
            except ValueError:
                out[j] = np.nan
        return out
