"""The table of canonical tag keys, their aliases and deprecations.

The table is data (``keys.json``, shipped with the package).  This module
turns it into a resolver: given any key found in a file, it says whether it
is canonical, an alias (and of what), deprecated, or unknown.  Keys carry
placeholders such as ``osmAG:WiFi:BSSID:<i>``; a resolved key reports their
values (``i='3'``).
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from enum import StrEnum
from functools import cache
from importlib import resources
from typing import Any

from osmag_wifi_spec.errors import SpecError


class KeyStatus(StrEnum):
    """How a key relates to the specification."""

    CANONICAL = "canonical"
    ALIAS = "alias"
    DEPRECATED = "deprecated"
    UNKNOWN = "unknown"


@dataclass(frozen=True)
class KeySpec:
    """One row of the key table."""

    key: str
    objects: tuple[str, ...]
    description: str
    required: bool = False
    unit: str | None = None
    values: tuple[str, ...] = ()
    value_aliases: dict[str, str] = field(default_factory=dict)
    aliases: tuple[str, ...] = ()


@dataclass(frozen=True)
class Deprecation:
    """A key that should no longer be written."""

    key: str
    objects: tuple[str, ...]
    also: tuple[str, ...]
    replacement: str | None
    why: str


@dataclass(frozen=True)
class ResolvedKey:
    """What a key found in a file means.

    Attributes
    ----------
    key
        The key as found.
    status
        canonical, alias, deprecated or unknown.
    canonical
        The canonical spelling (None for deprecated keys without replacement
        and for unknown keys).
    spec
        The table row for the canonical key, if any.
    params
        Placeholder values, canonicalised (``band='2G4'`` for ``2.4G``).
    """

    key: str
    status: KeyStatus
    canonical: str | None = None
    spec: KeySpec | None = None
    params: dict[str, str] = field(default_factory=dict)
    deprecation: Deprecation | None = None


@cache
def _raw_table() -> dict[str, Any]:
    text = resources.files("osmag_wifi_spec.spec").joinpath("keys.json").read_text("utf-8")
    data: dict[str, Any] = json.loads(text)
    return data


def spec_version() -> str:
    """Version of the tag specification this package implements."""
    return str(_raw_table()["spec_version"])


def band_aliases() -> dict[str, str]:
    """Map every accepted band spelling (canonical or alias) to its canonical token."""
    out: dict[str, str] = {}
    for token, band in _raw_table()["bands"].items():
        out[token] = token
        for alias in band.get("aliases", ()):
            out[alias] = token
    return out


class KeyTable:
    """Resolver over the key table.  Use :func:`key_table` for the shared instance."""

    def __init__(self, table: dict[str, Any]) -> None:
        self.placeholders: dict[str, dict[str, str]] = table["placeholders"]
        self.specs: tuple[KeySpec, ...] = tuple(
            KeySpec(
                key=row["key"],
                objects=tuple(row["objects"]),
                description=row["description"],
                required=bool(row.get("required", False)),
                unit=row.get("unit"),
                values=tuple(row.get("values", ())),
                value_aliases=dict(row.get("value_aliases", {})),
                aliases=tuple(row.get("aliases", ())),
            )
            for row in table["keys"]
        )
        self.deprecations: tuple[Deprecation, ...] = tuple(
            Deprecation(
                key=row["key"],
                objects=tuple(row["objects"]),
                also=tuple(row.get("also", ())),
                replacement=row.get("replacement"),
                why=row["why"],
            )
            for row in table["deprecated"]
        )
        self._bands = band_aliases()
        # (regex, spec, status, deprecation) tried in order; canonical first.
        self._patterns: list[tuple[re.Pattern[str], KeySpec | None, KeyStatus, Deprecation | None]] = []
        for spec in self.specs:
            self._patterns.append((self._compile(spec.key, False), spec, KeyStatus.CANONICAL, None))
        for spec in self.specs:
            for alias in spec.aliases:
                self._patterns.append((self._compile(alias, True), spec, KeyStatus.ALIAS, None))
        for dep in self.deprecations:
            for template in (dep.key, *dep.also):
                self._patterns.append((self._compile(template, True), None, KeyStatus.DEPRECATED, dep))
        # Canonical keys with an alias spelling of a placeholder value
        # (osmAG:WiFi:BSSID:2.4G:0) are aliases too.
        for spec in self.specs:
            if "<band>" in spec.key:
                self._patterns.append((self._compile(spec.key, True), spec, KeyStatus.ALIAS, None))
        self._memo: dict[str, ResolvedKey] = {}

    def _compile(self, template: str, lenient: bool) -> re.Pattern[str]:
        parts = re.split(r"(<[a-z]+>)", template)
        rx = []
        for part in parts:
            m = re.fullmatch(r"<([a-z]+)>", part)
            if not m:
                rx.append(re.escape(part))
                continue
            name = m.group(1)
            if name not in self.placeholders:
                raise SpecError(f"keys.json: unknown placeholder <{name}> in {template}")
            if name == "band" and lenient:
                alt = "|".join(re.escape(b) for b in sorted(self._bands, key=len, reverse=True))
                rx.append(f"(?P<band>{alt})")
            else:
                rx.append(f"(?P<{name}>{self.placeholders[name]['pattern']})")
        return re.compile("".join(rx) + r"\Z")

    def resolve(self, key: str) -> ResolvedKey:
        """Say what ``key`` is.

        Examples
        --------
        >>> t = key_table()
        >>> r = t.resolve("osmAG:WIFI:BSSID:5.8G:0")
        >>> r.status.value, r.canonical
        ('alias', 'osmAG:WiFi:BSSID:5G:0')
        >>> t.resolve("osmAG:WiFi:RSSI:12").params
        {'i': '12'}
        """
        hit = self._memo.get(key)
        if hit is not None:
            return hit
        result = ResolvedKey(key, KeyStatus.UNKNOWN)
        for rx, spec, status, dep in self._patterns:
            m = rx.match(key)
            if not m:
                continue
            params = {k: v for k, v in m.groupdict().items() if v is not None}
            if "band" in params:
                params["band"] = self._bands[params["band"]]
            canonical = None
            target = spec.key if spec is not None else dep.replacement if dep else None
            if target is not None:
                canonical = _fill(target, params)
            if status is KeyStatus.ALIAS and canonical == key:
                status = KeyStatus.CANONICAL
            result = ResolvedKey(key, status, canonical, spec, params, dep)
            break
        self._memo[key] = result
        return result

    def canonical_key(self, key: str) -> str:
        """The canonical spelling of ``key``, or ``key`` itself when it has none."""
        r = self.resolve(key)
        return r.canonical if r.canonical is not None else key

    def canonical_value(self, key: str, value: str) -> str:
        """Canonical spelling of ``value`` for canonical ``key`` (value aliases, MAC case)."""
        r = self.resolve(key)
        spec = r.spec
        if spec is None:
            return value
        if spec.value_aliases and value in spec.value_aliases:
            return spec.value_aliases[value]
        if "BSSID" in spec.key:
            return value.lower()
        return value

    def spec_for(self, template: str) -> KeySpec:
        """The table row whose key is ``template`` (e.g. ``osmAG:WiFi:BSSID:<i>``)."""
        for spec in self.specs:
            if spec.key == template:
                return spec
        raise KeyError(template)


def _fill(template: str, params: dict[str, str]) -> str:
    return re.sub(r"<([a-z]+)>", lambda m: params[m.group(1)], template)


@cache
def key_table() -> KeyTable:
    """The key table of the packaged specification (built once)."""
    return KeyTable(_raw_table())


def raw_spec() -> dict[str, Any]:
    """The key table as the JSON data it is stored as."""
    return _raw_table()
