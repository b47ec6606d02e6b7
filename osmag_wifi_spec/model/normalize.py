"""Rewrite a map's tags into the specification's canonical spelling, losing nothing.

What is rewritten, all through the key table (:mod:`osmag_wifi_spec.spec.keys`):

* keys in an alias spelling (``osmAG:WIFI:*``, dotted band names such as
  ``5.8G``, ``osmAG:areatype``) get their canonical key, deprecated keys
  with a replacement get the replacement, and deprecated keys without one
  are removed (the spec says they carry nothing);
* values of BSSID keys that are MAC addresses are lower-cased (other values
  of BSSID keys are left alone and counted), and alias values get their
  canonical value (``osmAG:node:type=ap`` becomes ``AP``, ``osmAG:areaType=stair``
  ``stairs``), as the key table's ``value_aliases`` say;
* exact duplicates are dropped: a tag whose canonical key and value another
  tag of the object already has, and a BSSID listed a second time in one
  band list of an access point (``osmAG:WiFi:BSSID:5G:0=aa:..`` and
  ``osmAG:WiFi:BSSID:5G:3=aa:..``): the first stays;
* a fingerprint, AP or fix node without ``level`` gets the one its osmAG
  level key says (``osmAG:WiFi:AP:level=2`` adds ``level=2``), for JOSM's
  level filter, when that key is an integer.  A ``level`` that says another
  level is never overwritten: it is reported, for a person to settle.

The remaining list indices of a band are not renumbered: the spec asks only
that they be unique per band, and keys that stay put keep JOSM's history and
a reviewer's diff readable.

When two spellings of one key disagree (``osmAG:WiFi:Yaw=1`` and
``osmAG:WIFI:Yaw=2``) nothing is dropped: the tag already spelled
canonically (else the first) takes the canonical key, the other stays as it
was, under its own key, and the conflict is reported for a person to settle.

Nothing else changes: deleted objects, keys the table does not know and
values the table names no alias for are left as they are.  Each tag keeps its
place; an object whose tags were sorted by key (as JOSM writes them) stays
sorted.  Only changed objects go through :meth:`OsmElement.replace_tags`,
so the rest of the document writes back byte for byte.
"""

from __future__ import annotations

import re
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from functools import cache
from typing import Any

from osmag_wifi_spec.io.osm_xml import OsmDocument
from osmag_wifi_spec.model.wifi import OSM_LEVEL_KEY, level_mirror, parse_level
from osmag_wifi_spec.spec.keys import KeySpec, KeyStatus, key_table
from osmag_wifi_spec.spec.schemas import load_schema

#: How many element references a report keeps per kind of change.
EXAMPLES = 5

# The table's placeholder for a list index ("unique per band on one node"):
# BSSIDs under keys that differ only in it form one list.
_LIST_INDEX = "k"


class Change(StrEnum):
    """What normalizing did to one tag (or, for the last three, noticed and left)."""

    RENAMED = "keys_renamed"
    VALUE_RENAMED = "values_renamed"
    REPLACED = "deprecated_replaced"
    LOWERCASED = "bssids_lowercased"
    DROPPED = "duplicates_dropped"
    REMOVED = "deprecated_removed"
    LEVEL_ADDED = "levels_added"
    CONFLICT = "conflicts_kept"
    NOT_MAC = "bssids_not_mac"
    LEVEL_CONFLICT = "level_conflicts_kept"


#: Kinds that change the file; the others are reported but leave the tag as it was.
CHANGING = (Change.RENAMED, Change.VALUE_RENAMED, Change.REPLACED, Change.LOWERCASED, Change.DROPPED, Change.REMOVED,
            Change.LEVEL_ADDED)


@dataclass(frozen=True)
class TagEvent:
    """One thing done to (or noticed about) one tag.

    Attributes
    ----------
    kind
        What happened.
    key, value
        The tag as found; for an added ``level``, the tag added.
    other
        Renamed or lower-cased: the tag written in its place.  Dropped: the
        tag it duplicates, as written.  Conflict: the tag that holds the
        canonical key.  Level added or in conflict: the osmAG level tag
        (canonical key, value as written).  Left alone: None.
    """

    kind: Change
    key: str
    value: str
    other: tuple[str, str] | None = None


@dataclass(frozen=True)
class TagsResult:
    """The normalized tags of one object and what was done to get them."""

    tags: list[tuple[str, str]]
    events: list[TagEvent]
    changed: bool


@dataclass(frozen=True)
class Conflict:
    """Two spellings of one key with different values, both kept in the file."""

    element: str
    key: str
    value: str
    other_key: str
    other_value: str

    def to_json(self) -> dict[str, str]:
        """The conflict as a JSON object."""
        return {"element": self.element, "key": self.key, "value": self.value,
                "other_key": self.other_key, "other_value": self.other_value}


@dataclass
class NormalizeReport:
    """What :func:`normalize_document` changed, and what it left for a person."""

    #: Objects looked at (deleted ones are not).
    objects: int = 0
    objects_changed: int = 0
    #: Tags per kind of change.
    counts: dict[Change, int] = field(default_factory=lambda: dict.fromkeys(Change, 0))
    #: The first few objects (``node/-12``) per kind of change.
    examples: dict[Change, list[str]] = field(default_factory=lambda: {c: [] for c in Change})
    #: The first few changed objects.
    changed_examples: list[str] = field(default_factory=list)
    #: Renamed keys by the canonical key (template) they now have.
    renamed_to: Counter[str] = field(default_factory=Counter)
    #: Alias values by the canonical tag they now are (``osmAG:node:type=AP``).
    values_renamed_to: Counter[str] = field(default_factory=Counter)
    #: Every conflict, in file order.
    conflicts: list[Conflict] = field(default_factory=list)
    #: Every ``level`` that says another level than the node's osmAG level key, in file order.
    level_conflicts: list[Conflict] = field(default_factory=list)

    @property
    def changed(self) -> bool:
        """Whether any object was changed."""
        return self.objects_changed > 0

    def add(self, ref: str, result: TagsResult) -> None:
        """Count the events of one object."""
        self.objects += 1
        if result.changed:
            self.objects_changed += 1
            if len(self.changed_examples) < EXAMPLES:
                self.changed_examples.append(ref)
        table = key_table()
        for ev in result.events:
            self.counts[ev.kind] += 1
            shown = self.examples[ev.kind]
            if len(shown) < EXAMPLES and ref not in shown:
                shown.append(ref)
            if ev.kind in (Change.RENAMED, Change.REPLACED) and ev.other is not None:
                spec = table.resolve(ev.other[0]).spec
                self.renamed_to[spec.key if spec is not None else ev.other[0]] += 1
            elif ev.kind is Change.VALUE_RENAMED and ev.other is not None:
                self.values_renamed_to["=".join(ev.other)] += 1
            elif ev.kind is Change.CONFLICT and ev.other is not None:
                self.conflicts.append(Conflict(ref, *ev.other, ev.key, ev.value))
            elif ev.kind is Change.LEVEL_CONFLICT and ev.other is not None:
                self.level_conflicts.append(Conflict(ref, *ev.other, ev.key, ev.value))

    def to_json(self) -> dict[str, Any]:
        """The report as the JSON object ``osmag-tool normalize --format json`` prints."""
        return {
            "changed": self.changed,
            "objects": self.objects,
            "objects_changed": self.objects_changed,
            "changed_examples": list(self.changed_examples),
            "counts": {c.value: n for c, n in self.counts.items()},
            "examples": {c.value: list(refs) for c, refs in self.examples.items()},
            "renamed_to": dict(self.renamed_to.most_common()),
            "values_renamed_to": dict(self.values_renamed_to.most_common()),
            "conflicts": [c.to_json() for c in self.conflicts],
            "level_conflicts": [c.to_json() for c in self.level_conflicts],
        }


@cache
def _mac() -> re.Pattern[str]:
    # The spec's own definition of a BSSID, so normalize and validate agree.
    pattern: str = load_schema("ap-node")["$defs"]["bssid"]["pattern"]
    return re.compile(pattern)


def _is_bssid(spec: KeySpec | None) -> bool:
    # The rule KeyTable.canonical_value lower-cases by.
    return spec is not None and "BSSID" in spec.key


@dataclass(frozen=True)
class _KeyFacts:
    """What the key table says about one key, as normalizing needs it."""

    #: The key to write: the canonical key, the replacement, or the key itself.
    ck: str
    #: RENAMED or REPLACED when ``ck`` differs from the key; REMOVED for a
    #: deprecated key without replacement; else None.
    kind: Change | None
    bssid: bool
    #: For keys of a BSSID list (``...:<band>:<k>``): the list, without its index.
    bssid_list: tuple[str, tuple[tuple[str, str], ...]] | None


@cache
def _key_facts(key: str) -> _KeyFacts:
    # A survey repeats the same few hundred keys: look each up once.
    table = key_table()
    r = table.resolve(key)
    ck, kind = key, None
    if r.status is KeyStatus.ALIAS and r.canonical is not None:
        ck, kind = r.canonical, Change.RENAMED
    elif r.status is KeyStatus.DEPRECATED:
        if r.canonical is not None:
            ck, kind = r.canonical, Change.REPLACED
        else:
            kind = Change.REMOVED
    canonical = table.resolve(ck)
    bssid = _is_bssid(canonical.spec)
    bssid_list = None
    if bssid and canonical.spec is not None and _LIST_INDEX in canonical.params:
        rest = tuple(sorted((p, v) for p, v in canonical.params.items() if p != _LIST_INDEX))
        bssid_list = (canonical.spec.key, rest)
    return _KeyFacts(ck, kind, bssid, bssid_list)


def removed_as_deprecated(key: str) -> bool:
    """Whether normalizing removes ``key``: deprecated, with no replacement (the spec says it carries nothing)."""
    return _key_facts(key).kind is Change.REMOVED


@dataclass(frozen=True)
class _Tag:
    key: str
    value: str
    facts: _KeyFacts
    #: The value to write (a MAC lower-cased, an alias value canonical).
    cv: str
    mac: bool
    #: ``cv`` is the canonical value of an alias value (``osmAG:node:type=ap`` -> ``AP``).
    alias_value: bool = False

    @property
    def ck(self) -> str:
        return self.facts.ck


def _tag(key: str, value: str) -> _Tag:
    facts = _key_facts(key)
    mac = facts.bssid and _mac().search(value) is not None
    if mac:
        return _Tag(key, value, facts, value.lower(), mac)
    cv = value if facts.bssid else key_table().canonical_value(facts.ck, value)
    return _Tag(key, value, facts, cv, mac, alias_value=cv != value)


def normalize_tags(tags: Sequence[tuple[str, str]], *, node: bool = True) -> TagsResult:
    """Normalize one object's tags (see the module docstring for the rules).

    ``level`` is added to WiFi nodes only: pass ``node=False`` for ways and relations.

    Examples
    --------
    >>> r = normalize_tags([("osmAG:WiFi:BSSID:5G:0", "A0:44:5C:9B:EC:70"),
    ...                     ("osmAG:WIFI:BSSID:5.8G:1", "a0:44:5c:9b:ec:71"),
    ...                     ("osmAG:WiFi:BSSID:5G:2", "a0:44:5c:9b:ec:70")])
    >>> r.tags
    [('osmAG:WiFi:BSSID:5G:0', 'a0:44:5c:9b:ec:70'), ('osmAG:WiFi:BSSID:5G:1', 'a0:44:5c:9b:ec:71')]
    >>> [e.kind.value for e in r.events]
    ['duplicates_dropped', 'bssids_lowercased', 'keys_renamed']
    """
    events: list[TagEvent] = []

    # Exact duplicates first, so that a key freed by a dropped tag goes to the
    # tag that is left (normalizing twice then changes nothing).
    first: dict[tuple[object, str], _Tag] = {}
    kept: list[_Tag] = []
    for k, v in tags:
        t = _tag(k, v)
        in_list = (t.facts.bssid_list, t.cv) if t.mac and t.facts.bssid_list is not None else None
        earlier = first.get((t.ck, t.cv)) or (first.get(in_list) if in_list else None)
        if earlier is not None:
            events.append(TagEvent(Change.DROPPED, k, v, (earlier.key, earlier.value)))
            continue
        first[(t.ck, t.cv)] = t
        if in_list is not None:
            first[in_list] = t
        kept.append(t)

    # Who takes each canonical key: the tag already spelled so, else the first.
    owner: dict[str, _Tag] = {}
    for t in kept:
        if t.facts.kind is Change.REMOVED:
            continue  # every spelling of it goes
        held = owner.get(t.ck)
        if held is None or (t.key == t.ck and held.key != held.ck):
            owner[t.ck] = t

    out: list[tuple[str, str]] = []
    for t in kept:
        kind = t.facts.kind
        if kind is Change.REMOVED:
            events.append(TagEvent(kind, t.key, t.value))
            continue
        holder = owner[t.ck]
        if holder is not t:
            events.append(TagEvent(Change.CONFLICT, t.key, t.value, (holder.ck, holder.cv)))
            out.append((t.key, t.value))
            continue
        if kind is not None:
            events.append(TagEvent(kind, t.key, t.value, (t.ck, t.cv)))
        if t.facts.bssid and not t.mac:
            events.append(TagEvent(Change.NOT_MAC, t.key, t.value))
        elif t.alias_value:
            events.append(TagEvent(Change.VALUE_RENAMED, t.key, t.value, (t.ck, t.cv)))
        elif t.value != t.cv:
            events.append(TagEvent(Change.LOWERCASED, t.key, t.value, (t.ck, t.cv)))
        out.append((t.ck, t.cv))
    if node:
        _mirror_level(out, events)

    keys = [k for k, _ in tags]
    if keys == sorted(keys):
        out.sort(key=lambda kv: kv[0])  # stable: a key given twice keeps its order
    return TagsResult(out, events, out != list(tags))


def _mirror_level(out: list[tuple[str, str]], events: list[TagEvent]) -> None:
    """Add the ``level`` a WiFi node lacks, or report the one that says another level."""
    mirror = level_mirror(out)
    if mirror is None or mirror.level is None or mirror.value is None:
        return
    if mirror.written is not None:
        if parse_level(mirror.written) != mirror.level:
            events.append(TagEvent(Change.LEVEL_CONFLICT, OSM_LEVEL_KEY, mirror.written, (mirror.key, mirror.value)))
        return
    if any(ev.kind is Change.CONFLICT and ev.other is not None and ev.other[0] == mirror.key for ev in events):
        return  # two spellings of the level key disagree: no copy of either
    tag = mirror.missing_tag()
    if tag is not None:
        out.append(tag)
        events.append(TagEvent(Change.LEVEL_ADDED, *tag, (mirror.key, mirror.value)))


def normalize_document(doc: OsmDocument) -> NormalizeReport:
    """Normalize every object of ``doc`` in place and report what changed.

    Objects JOSM marked deleted are skipped (their tags no longer matter and
    the deletion must reach the server as it is).  Changed objects get
    ``action='modify'``; the others keep their bytes.
    """
    report = NormalizeReport()
    for el in doc.elements():
        if el.is_deleted:
            continue
        result = normalize_tags(el.tags, node=el.kind == "node")
        report.add(el.ref, result)
        if result.changed:
            el.replace_tags(result.tags)
    return report
