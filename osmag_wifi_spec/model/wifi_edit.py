"""Edits of WiFi data in a document, in the spec's canonical tags and JOSM's conventions.

Everything here changes an :class:`~osmag_wifi_spec.io.osm_xml.OsmDocument`
in memory; new objects get fresh negative ids, changed ones ``action='modify'``,
and nothing else in the document is touched.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from itertools import chain
from typing import TYPE_CHECKING, Any

from osmag_wifi_spec.io.osm_xml import OsmDocument, OsmElement, id_number
from osmag_wifi_spec.model.frame import LocalFrame
from osmag_wifi_spec.model.normalize import removed_as_deprecated
from osmag_wifi_spec.model.placement import NodePlacer
from osmag_wifi_spec.model.wifi import (
    NODE_TYPE_KEY,
    OSM_LEVEL_KEY,
    TX_OFFSET_KEY,
    AccessPoint,
    level_mirror,
    with_level_mirror,
)
from osmag_wifi_spec.spec.keys import key_table, spec_version
from osmag_wifi_spec.spec.model_ranges import MODEL_PREFIX

if TYPE_CHECKING:
    from osmag_wifi_spec.model.osmag import OsmAgMap
    from osmag_wifi_spec.model.survey_join import SurveyFingerprints


def fingerprint_tags(level: int, readings: Iterable[tuple[str, float, float | None]],
                     extra: Iterable[tuple[str, str]] = ()) -> list[tuple[str, str]]:
    """Tags of a fingerprint node, sorted by key as JOSM writes them; ``level`` mirrors the osmAG level."""
    tags = [("level", str(level)), ("osmAG:WiFi:Fingerprint:Floor", str(level)), ("osmAG:node:type", "fingerprint"),
            *extra]
    for i, (bssid, rssi, freq) in enumerate(readings, 1):
        tags += [(f"osmAG:WiFi:BSSID:{i}", bssid.lower()), (f"osmAG:WiFi:RSSI:{i}", _rssi_text(rssi))]
        if freq is not None:
            tags.append((f"osmAG:WiFi:Freq:{i}", str(round(freq))))
    return sorted(tags)


def _rssi_text(rssi: float) -> str:
    """RSSI to 0.01 dB, written as short as it reads: -57.5, -38.25, -50.0."""
    text = f"{rssi:.2f}"
    return text[:-1] if text.endswith("0") else text


def add_fingerprint(doc: OsmDocument, frame: LocalFrame, x: float, y: float, level: int,
                    readings: Sequence[tuple[str, float, float | None]],
                    extra: Iterable[tuple[str, str]] = (), placer: NodePlacer | None = None) -> OsmElement:
    """Add a fingerprint node at local (x, y); with a ``placer``, off any position a node holds."""
    if placer is not None:
        lat, lon = placer.place(x, y, level)
    else:
        lat, lon = (float(v) for v in frame.to_latlon(x, y))
    return doc.add("node", fingerprint_tags(level, readings, extra), lat=lat, lon=lon)


def add_fingerprints(m: OsmAgMap, fps: SurveyFingerprints, *,
                     progress: Callable[[], None] | None = None) -> int:
    """Add a survey's fingerprints to ``m``'s document as fingerprint nodes; how many were nudged.

    Each node gets its readings, level, ``time_start_ns``, ``time_end_ns``,
    ``osmAG:WiFi:Samples`` and, when the trajectory has one, ``osmAG:WiFi:Yaw``.
    No fingerprint lands on a position another node holds (a door's node: JOSM
    would flag both): it is nudged 5 cm off, inside the mapped areas.
    """
    placer = NodePlacer.for_map(m)
    doc = m.document
    # One projection for all nodes; add_fingerprint would project them one by one.
    lat, lon = placer.place_all(fps.x, fps.y, fps.level)
    for i in range(len(fps)):
        extra = [("time_start_ns", str(int(fps.time_start_ns[i]))), ("time_end_ns", str(int(fps.time_end_ns[i]))),
                 ("osmAG:WiFi:Samples", str(int(fps.samples[i])))]
        yaw = float(fps.yaw[i])
        if yaw == yaw:  # NaN without yaw in the trajectory
            extra.append(("osmAG:WiFi:Yaw", repr(yaw)))
        doc.add("node", fingerprint_tags(int(fps.level[i]), fps.readings(i), extra),
                lat=float(lat[i]), lon=float(lon[i]))
        if progress is not None:
            progress()
    return placer.nudged


def set_model(doc: OsmDocument, root: OsmElement, tags: Sequence[tuple[str, str]]) -> None:
    """Replace the propagation-model tags on the root node (other tags untouched)."""
    kept = [(k, v) for k, v in root.tags if not k.startswith(MODEL_PREFIX) and k != "osmAG:WiFi:spec_version"]
    new = [*kept, *tags, ("osmAG:WiFi:spec_version", spec_version())]
    root.replace_tags(sorted(new, key=lambda kv: kv[0]) if _sorted(root.tags) else new)


def set_prefixed(root: OsmElement, prefix: str, tags: Sequence[tuple[str, str]]) -> None:
    """Replace the root node's tags that start with ``prefix`` by ``tags`` (other tags untouched)."""
    kept = [(k, v) for k, v in root.tags if not k.startswith(prefix)]
    root.replace_tags(sorted([*kept, *tags], key=lambda kv: kv[0]) if _sorted(root.tags) else [*kept, *tags])


def _sorted(tags: Sequence[tuple[str, str]]) -> bool:
    keys = [k for k, _ in tags]
    return keys == sorted(keys)


@dataclass(frozen=True)
class APRecord:
    """An access point to write: where, which level and height, and every BSSID per band."""

    x: float
    y: float
    level: int
    bssids: dict[str, list[str]]
    height_m: float | None = None
    sigma_m: float | None = None
    evidence: int | None = None
    source: str = "estimated"
    tx_offset_db: float | None = None


def ap_tags(rec: APRecord) -> list[tuple[str, str]]:
    """Canonical tags of an AP node; ``level`` mirrors the osmAG level for JOSM's level filter."""
    tags = [("level", str(rec.level)), ("osmAG:node:type", "AP"), ("osmAG:WiFi:AP:level", str(rec.level)),
            ("osmAG:WiFi:AP:source", rec.source)]
    if rec.height_m is not None:
        tags.append(("osmAG:WiFi:AP:height", f"{rec.height_m:.1f}"))
    if rec.sigma_m is not None:
        tags.append(("osmAG:WiFi:AP:sigma_m", f"{rec.sigma_m:.2f}"))
    if rec.evidence is not None:
        tags.append(("osmAG:WiFi:AP:evidence", str(rec.evidence)))
    if rec.tx_offset_db is not None:
        tags.append((TX_OFFSET_KEY, f"{rec.tx_offset_db:.1f}"))
    for band, macs in sorted(rec.bssids.items()):
        tags += [(f"osmAG:WiFi:BSSID:{band}:{k}", mac.lower()) for k, mac in enumerate(dict.fromkeys(macs))]
    return sorted(tags)


def set_bssids(node: OsmElement, band: str, bssids: Sequence[str]) -> None:
    """Set the BSSIDs an AP node lists on ``band`` (canonical keys), leaving its other tags as they are.

    A node without ``level`` gets the one its osmAG level key says.
    """
    prefix = f"osmAG:WiFi:BSSID:{band}:"
    kept = [(k, v) for k, v in node.tags if not k.startswith(prefix)]
    new = [(f"{prefix}{i}", b.lower()) for i, b in enumerate(dict.fromkeys(bssids))]
    tags = with_level_mirror([*kept, *new])
    node.replace_tags(sorted(tags) if _sorted(node.tags) else tags)


def without_deprecated(tags: Sequence[tuple[str, str]]) -> tuple[list[tuple[str, str]], int]:
    """The tags less the deprecated keys the spec gives no replacement (they carry nothing), and how many.

    ``osmag-tool normalize`` removes the same keys.

    Examples
    --------
    >>> without_deprecated([("osmAG:WIFI:Frequency:5.8G", "5.8G"), ("name", "AP 1")])
    ([('name', 'AP 1')], 1)
    """
    kept = [(k, v) for k, v in tags if not removed_as_deprecated(k)]
    return kept, len(tags) - len(kept)


def copy_node(doc: OsmDocument, node: OsmElement, placer: NodePlacer | None = None) -> tuple[OsmElement, int]:
    """Add a copy of a node from another file (same position and tags, a new id); also the deprecated keys left out.

    A WiFi node without ``level`` gets the one its osmAG level key says, and
    deprecated keys without a replacement are left out (see
    :func:`without_deprecated`). With a ``placer``, a position a node of
    ``doc`` holds is nudged off (see :mod:`~osmag_wifi_spec.model.placement`).
    """
    tags, removed = without_deprecated(with_level_mirror(node.tags))
    lat: str | float
    lon: str | float
    lat, lon = node.attrs["lat"], node.attrs["lon"]
    if placer is not None:
        lat, lon = placer.keep(lat, lon, _level(tags))
    return doc.add("node", tags, lat=lat, lon=lon), removed


def move_node(node: OsmElement, to: OsmElement, placer: NodePlacer | None = None) -> None:
    """Put ``node`` where ``to`` (a node of another file) is, as :func:`copy_node` would place a copy."""
    node.replace_tags(with_level_mirror(node.tags))
    lat: str | float
    lon: str | float
    lat, lon = to.attrs["lat"], to.attrs["lon"]
    if placer is not None:
        placer.release(node)
        lat, lon = placer.keep(lat, lon, _level(node.tags))
    node.set_position(lat, lon)


def _level(tags: Sequence[tuple[str, str]]) -> int | None:
    mirror = level_mirror(tags)
    return mirror.level if mirror is not None else None


@dataclass(frozen=True)
class WrittenAPs:
    """What :func:`write_access_points` did: AP nodes added and updated, deprecated keys removed from them."""

    added: int
    updated: int
    deprecated_removed: int = 0


def write_access_points(doc: OsmDocument, frame: LocalFrame, records: Sequence[APRecord],
                        existing: Mapping[str, AccessPoint], placer: NodePlacer | None = None) -> WrittenAPs:
    """Add or update AP nodes; ``existing`` maps BSSIDs to AP nodes already in ``doc``.

    An AP sharing a BSSID with a node in the document updates that node, so
    APs are never duplicated: the node moves, keeps the BSSIDs it listed (the
    estimate's are added), a height a mapper tagged and every tag the estimate
    does not set (``osmAG:WiFi:AP:learn``, a name, a note), but for deprecated
    keys without a replacement, which are removed as ``normalize`` does and
    counted; its ``level`` becomes the estimate's, as its osmAG level does.
    No AP node (new or moved) lands on a position another node holds: it is
    nudged 5 cm off (see :mod:`~osmag_wifi_spec.model.placement`;
    give a ``placer`` that knows the map's areas to keep it inside them).
    """
    placer = placer or NodePlacer(doc, frame)
    table = key_table()
    added = updated = removed = 0
    for rec in records:
        ap = next((existing[b] for macs in rec.bssids.values() for b in macs if b in existing), None)
        if ap is None:
            lat, lon = placer.place(rec.x, rec.y, rec.level)
            doc.add("node", ap_tags(rec), lat=lat, lon=lon)
            added += 1
            continue
        bands = sorted({*ap.bssids, *rec.bssids})
        merged = {band: [*ap.bssids.get(band, []), *rec.bssids.get(band, [])] for band in bands}
        height = _number(ap.tags.get("osmAG:WiFi:AP:height"))
        rec = replace(rec, bssids=merged, height_m=height if height is not None else rec.height_m)
        node = ap.element
        written = ap_tags(rec)
        # The estimate rewrites its own keys (in any spelling) and every BSSID list; the rest stays.
        # An offset belongs to the place it was estimated at: a new estimate without one drops it.
        rewritten = {table.canonical_key(k) for k, _ in written} | {TX_OFFSET_KEY}
        bssid_spec = table.spec_for("osmAG:WiFi:BSSID:<band>:<k>")
        keep, dropped = without_deprecated([
            (k, v) for k, v in node.tags
            if table.canonical_key(k) not in rewritten and k != OSM_LEVEL_KEY
            and table.resolve(table.canonical_key(k)).spec is not bssid_spec])
        removed += dropped
        node.replace_tags(sorted([*keep, *written]))
        placer.release(node)
        node.set_position(*placer.place(rec.x, rec.y, rec.level))
        updated += 1
    return WrittenAPs(added, updated, removed)


#: The tag that marks an AP whose position a mapper surveyed (or placed by hand from a plan).
SURVEYED_TAG = ("osmAG:WiFi:AP:source", "surveyed")
#: The published dataset's flag for APs of known position (used to fit the model).
LEARN_KEY = "osmAG:WiFi:AP:learn"


def is_surveyed(ap: AccessPoint) -> bool:
    """Whether the AP's position is known: ``osmAG:WiFi:AP:source=surveyed``, or the dataset's ``AP:learn`` flag."""
    return ap.tags.get(SURVEYED_TAG[0]) == SURVEYED_TAG[1] or LEARN_KEY in ap.tags


@dataclass(frozen=True)
class KnownAccessPoints:
    """The APs of known position a map holds (see :func:`surveyed_access_points`)."""

    aps: list[AccessPoint]
    #: AP nodes in the map, placed on Earth.
    total: int
    #: Whether they were picked by their tag; False: the map marks none, so all but estimated ones count.
    marked: bool

    def summary(self) -> str:
        """How many were found and by what, for one line of a command's output."""
        if self.marked:
            return (f"{len(self.aps):,} of {self.total:,} AP nodes surveyed "
                    f"({SURVEYED_TAG[0]}={SURVEYED_TAG[1]} or {LEARN_KEY})")
        estimated = self.total - len(self.aps)
        but = f", leaving out {estimated:,} {SURVEYED_TAG[0]}=estimated" if estimated else ""
        return (f"{len(self.aps):,} AP nodes taken as known: none is marked {SURVEYED_TAG[0]}={SURVEYED_TAG[1]}"
                f"{but}")


def surveyed_access_points(m: OsmAgMap) -> KnownAccessPoints:
    """The APs of ``m`` whose positions are known, to fit a model or to keep while placing the others.

    Those marked surveyed (:func:`is_surveyed`) when the map marks any; else
    every AP not marked ``osmAG:WiFi:AP:source=estimated``, so that a file of
    known APs cut out by hand still works and a map of computed positions
    gives none.
    """
    marked = [ap for ap in m.access_points if is_surveyed(ap)]
    if marked:
        return KnownAccessPoints(marked, len(m.access_points), True)
    unmarked = [ap for ap in m.access_points if ap.tags.get(SURVEYED_TAG[0]) != "estimated"]
    return KnownAccessPoints(unmarked, len(m.access_points), False)


def fixed_bssids(m: OsmAgMap, known: Sequence[AccessPoint]) -> list[str]:
    """BSSIDs whose APs are not to be placed: those of ``known`` (another file) and of APs a mapper surveyed."""
    surveyed = [ap for ap in m.access_points if is_surveyed(ap)]
    return [b for ap in [*known, *surveyed] for b in ap.all_bssids()]


@dataclass(frozen=True)
class MergeResult:
    """What :func:`merge_access_points` did to the map's document.

    Attributes
    ----------
    added, updated
        AP nodes of the estimates added, and existing AP nodes they updated.
    known_kept
        Known AP nodes kept as they are: already in the map, moved onto an
        unplaced node of theirs, or copied in from the known file.
    nudged
        Nodes put 5 cm off a position another node holds.
    deprecated_removed
        Deprecated keys without a replacement left out of the AP nodes written.
    """

    added: int
    updated: int
    known_kept: int
    nudged: int
    deprecated_removed: int

    def to_json(self) -> dict[str, Any]:
        """The counts under the keys of ``localize-aps --format json``."""
        return {"added": self.added, "updated": self.updated, "known_kept": self.known_kept,
                "nudged": self.nudged, "deprecated_removed": self.deprecated_removed}


def merge_access_points(m: OsmAgMap, estimates: Sequence[APRecord], known: Sequence[AccessPoint] = ()) -> MergeResult:
    """Write placed APs and known APs into ``m``'s document, as ``localize-aps`` does.

    Known APs (``known``, from another file, and the APs ``m`` has with
    ``osmAG:WiFi:AP:source=surveyed``, see :func:`fixed_bssids`) are kept as
    they are; a known AP whose BSSIDs no node of ``m`` lists is copied in,
    and an AP node of ``m`` at no position on Earth takes the position of the
    known AP sharing a BSSID (moved, never duplicated). Every other AP
    sharing a BSSID with an estimate is updated by it (see
    :func:`write_access_points`); the remaining estimates are added. No AP
    node lands on a position another node holds (a wall's corner: JOSM would
    flag both), and nudged nodes stay inside the mapped areas.
    """
    doc = m.document
    placer = NodePlacer.for_map(m)
    fixed = set(fixed_bssids(m, known))
    kept = [ap for ap in m.access_points if set(ap.all_bssids()) & fixed]
    unplaced = {b: ap for ap in m.unplaced_access_points for b in ap.all_bssids()}
    moved = [_move(unplaced, ap, placer) for ap in known]
    listed = {b for ap in m.access_points for b in ap.all_bssids()} | unplaced.keys()
    copies = [copy_node(doc, ap.element, placer) for ap in known if not set(ap.all_bssids()) & listed]
    kept += [ap for ap in moved if ap is not None]
    existing = {b: ap for ap in [*m.access_points, *m.unplaced_access_points] if ap not in kept
                for b in ap.all_bssids()}
    written = write_access_points(doc, m.require_frame(), estimates, existing, placer)
    return MergeResult(written.added, written.updated, len(kept) + len(copies), placer.nudged,
                       written.deprecated_removed + sum(n for _, n in copies))


def _move(unplaced: Mapping[str, AccessPoint], known: AccessPoint, placer: NodePlacer) -> AccessPoint | None:
    """Put the unplaced AP node sharing a BSSID with ``known`` at its position; that node, if any."""
    ap = next((unplaced[b] for b in known.all_bssids() if b in unplaced), None)
    if ap is not None:
        move_node(ap.element, known.element, placer)
    return ap


def _number(text: str | None) -> float | None:
    try:
        value = float(text) if text is not None else math.nan
    except ValueError:
        return None
    return value if math.isfinite(value) else None


def holds_wifi_data(doc: OsmDocument) -> bool:
    """Whether an object of ``doc`` carries a WiFi tag: ``osmAG:node:type`` or an ``osmAG:WiFi:*`` key (any case).

    Deleted objects count: their tags are still in the file.
    """
    for el in doc.elements():
        for k, _ in el.tags:
            if k == NODE_TYPE_KEY or k[:11].lower() == "osmag:wifi:":
                return True
    return False


def keep_off_openstreetmap(doc: OsmDocument) -> bool:
    """Mark ``doc`` ``upload='never'`` when it holds WiFi data; returns whether its header changed.

    WiFi data (BSSIDs, signal readings, scan times, where a survey went) is
    private data about a network and about whoever carried the receiver, not
    map data: with ``upload='never'`` on ``<osm>`` JOSM refuses to upload the
    file to OpenStreetMap.  A map without WiFi tags keeps its header.
    """
    if doc.upload == "never" or not holds_wifi_data(doc):
        return False
    doc.set_upload("never")
    return True


def _member_id(member: Mapping[str, str]) -> int | None:
    # The reader checks no member ref: one without a ref, or not an integer, refers to no node.
    try:
        return id_number(member.get("ref", ""))
    except ValueError:
        return None


def remove_fingerprints(doc: OsmDocument, fingerprints: Sequence[OsmElement]) -> tuple[int, list[OsmElement]]:
    """Take fingerprint nodes out of the document, for a compact AP map.

    Nodes a way or relation refers to stay (removing them would break that
    object), as do nodes JOSM marked deleted (their deletion must reach the
    server).  Returns the number removed and the nodes kept.
    """
    used: set[int | None] = set(map(int, chain.from_iterable(w.refs for w in doc.elements("way"))))  # in C
    used |= {_member_id(mb) for rel in doc.elements("relation") for mb in rel.members if mb.get("type") == "node"}
    keep = [n for n in fingerprints if n.id in used or n.is_deleted]
    kept = {id(n) for n in keep}
    return doc.remove_all(n for n in fingerprints if id(n) not in kept), keep
