"""Edits of WiFi data in a document, in the spec's canonical tags and JOSM's conventions.

Everything here changes an :class:`~osmag_wifi_spec.io.osm_xml.OsmDocument`
in memory; new objects get fresh negative ids, changed ones ``action='modify'``,
and nothing else in the document is touched.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from itertools import chain

from osmag_wifi_spec.io.osm_xml import OsmDocument, OsmElement
from osmag_wifi_spec.model.frame import LocalFrame
from osmag_wifi_spec.model.wifi import AccessPoint
from osmag_wifi_spec.spec.keys import spec_version
from osmag_wifi_spec.spec.model_ranges import MODEL_PREFIX


def fingerprint_tags(level: int, readings: Iterable[tuple[str, float, float | None]],
                     extra: Iterable[tuple[str, str]] = ()) -> list[tuple[str, str]]:
    """Tags of a fingerprint node, sorted by key as JOSM writes them."""
    tags = [("osmAG:WiFi:Fingerprint:Floor", str(level)), ("osmAG:node:type", "fingerprint"), *extra]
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
                    extra: Iterable[tuple[str, str]] = ()) -> OsmElement:
    """Add a fingerprint node at local (x, y)."""
    lat, lon = frame.to_latlon(x, y)
    return doc.add("node", fingerprint_tags(level, readings, extra), lat=float(lat), lon=float(lon))


def set_model(doc: OsmDocument, root: OsmElement, tags: Sequence[tuple[str, str]]) -> None:
    """Replace the propagation-model tags on the root node (other tags untouched)."""
    kept = [(k, v) for k, v in root.tags if not k.startswith(MODEL_PREFIX) and k != "osmAG:WiFi:spec_version"]
    new = [*kept, *tags, ("osmAG:WiFi:spec_version", spec_version())]
    root.replace_tags(sorted(new, key=lambda kv: kv[0]) if _sorted(root.tags) else new)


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


def ap_tags(rec: APRecord) -> list[tuple[str, str]]:
    """Canonical tags of an AP node."""
    tags = [("osmAG:node:type", "AP"), ("osmAG:WiFi:AP:level", str(rec.level)),
            ("osmAG:WiFi:AP:source", rec.source)]
    if rec.height_m is not None:
        tags.append(("osmAG:WiFi:AP:height", f"{rec.height_m:.1f}"))
    if rec.sigma_m is not None:
        tags.append(("osmAG:WiFi:AP:sigma_m", f"{rec.sigma_m:.2f}"))
    if rec.evidence is not None:
        tags.append(("osmAG:WiFi:AP:evidence", str(rec.evidence)))
    for band, macs in sorted(rec.bssids.items()):
        tags += [(f"osmAG:WiFi:BSSID:{band}:{k}", mac.lower()) for k, mac in enumerate(dict.fromkeys(macs))]
    return sorted(tags)


def set_bssids(node: OsmElement, band: str, bssids: Sequence[str]) -> None:
    """Set the BSSIDs an AP node lists on ``band`` (canonical keys), leaving its other tags as they are."""
    prefix = f"osmAG:WiFi:BSSID:{band}:"
    kept = [(k, v) for k, v in node.tags if not k.startswith(prefix)]
    new = [(f"{prefix}{i}", b.lower()) for i, b in enumerate(dict.fromkeys(bssids))]
    tags = [*kept, *new]
    node.replace_tags(sorted(tags) if _sorted(node.tags) else tags)


def copy_node(doc: OsmDocument, node: OsmElement) -> OsmElement:
    """Add a copy of a node from another file (same position and tags, a new id)."""
    return doc.add("node", list(node.tags), lat=node.attrs["lat"], lon=node.attrs["lon"])


def write_access_points(doc: OsmDocument, frame: LocalFrame, records: Sequence[APRecord],
                        existing: Mapping[str, AccessPoint]) -> tuple[int, int]:
    """Add or update AP nodes; ``existing`` maps BSSIDs to AP nodes already in ``doc``.

    An AP sharing a BSSID with a node in the document updates that node, so
    APs are never duplicated: the node moves, keeps every tag outside the
    WiFi namespace and the BSSIDs it listed (the estimate's are added), and
    keeps a height a mapper tagged.  Returns (added, updated).
    """
    added = updated = 0
    for rec in records:
        lat, lon = frame.to_latlon(rec.x, rec.y)
        ap = next((existing[b] for macs in rec.bssids.values() for b in macs if b in existing), None)
        if ap is None:
            doc.add("node", ap_tags(rec), lat=float(lat), lon=float(lon))
            added += 1
            continue
        bands = sorted({*ap.bssids, *rec.bssids})
        merged = {band: [*ap.bssids.get(band, []), *rec.bssids.get(band, [])] for band in bands}
        height = _number(ap.tags.get("osmAG:WiFi:AP:height"))
        rec = replace(rec, bssids=merged, height_m=height if height is not None else rec.height_m)
        node = ap.element
        keep = [(k, v) for k, v in node.tags if not (k.startswith("osmAG:WiFi:") or k.startswith("osmAG:WIFI:")
                                                     or k == "osmAG:node:type")]
        node.replace_tags(sorted([*keep, *ap_tags(rec)]))
        node.set_position(float(lat), float(lon))
        updated += 1
    return added, updated


def _number(text: str | None) -> float | None:
    try:
        value = float(text) if text is not None else math.nan
    except ValueError:
        return None
    return value if math.isfinite(value) else None

def remove_fingerprints(doc: OsmDocument, fingerprints: Sequence[OsmElement]) -> tuple[int, list[OsmElement]]:
    """Take fingerprint nodes out of the document, for a compact AP map.

    Nodes a way or relation refers to stay (removing them would break that
    object), as do nodes JOSM marked deleted (their deletion must reach the
    server).  Returns the number removed and the nodes kept.
    """
    used = set(map(int, chain.from_iterable(w.refs for w in doc.elements("way"))))  # in C: a way may hold thousands
    used |= {int(mb["ref"]) for rel in doc.elements("relation") for mb in rel.members if mb.get("type") == "node"}
    keep = [n for n in fingerprints if n.id in used or n.is_deleted]
    kept = {id(n) for n in keep}
    return doc.remove_all(n for n in fingerprints if id(n) not in kept), keep
