"""What a map holds, at a glance: levels, areas, passages, WiFi objects, model tags and sizes."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from itertools import chain, compress
from typing import Any

import numpy as np

from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.wifi import reading_blocks
from osmag_wifi_spec.spec.bands import BAND_TOKENS, band_of
from osmag_wifi_spec.spec.model_ranges import MODEL_PREFIX


@dataclass
class LevelSummary:
    """Counts on one level."""

    level: int
    elevation_m: float
    height_m: float
    areas: int = 0
    passages: int = 0
    access_points: int = 0
    fingerprints: int = 0


@dataclass
class MapSummary:
    """The summary ``osmag-tool info`` prints."""

    file_bytes: int
    has_root: bool
    levels: list[LevelSummary]
    areas_by_type: dict[str, int]
    passages: int
    access_points: int
    fingerprints: int
    readings: int
    #: Distinct BSSIDs per band, over fingerprints and AP nodes ('' for readings without a WiFi frequency).
    bssids_by_band: dict[str, int]
    bssids: int
    #: BSSIDs heard on more than one band (a scanner or tagging slip worth a look).
    bssids_on_two_bands: int
    #: Model tags on the root node (key without the prefix -> value); empty when the map has none.
    model: dict[str, str]
    fingerprint_bytes: int
    ap_bytes: int
    #: Objects without a level (or with a level no area has).
    unplaced: dict[str, int] = field(default_factory=dict)

    @property
    def wifi_bytes(self) -> int:
        """Bytes of fingerprint and AP nodes."""
        return self.fingerprint_bytes + self.ap_bytes

    def to_json(self) -> dict[str, Any]:
        """The summary as ``info --format json`` prints it."""
        return {
            "file_bytes": self.file_bytes, "root_node": self.has_root,
            "levels": [vars(lv) for lv in self.levels],
            "areas_by_type": self.areas_by_type, "passages": self.passages,
            "access_points": self.access_points, "fingerprints": self.fingerprints, "readings": self.readings,
            "bssids": self.bssids, "bssids_by_band": self.bssids_by_band,
            "bssids_on_two_bands": self.bssids_on_two_bands,
            "model": self.model or None,
            "wifi_bytes": self.wifi_bytes, "fingerprint_bytes": self.fingerprint_bytes, "ap_bytes": self.ap_bytes,
            "wifi_share": round(self.wifi_bytes / self.file_bytes, 4) if self.file_bytes else None,
            "unplaced": self.unplaced,
        }


def summarize(m: OsmAgMap, file_bytes: int | None = None) -> MapSummary:
    """Summarise ``m``; ``file_bytes`` defaults to the size of the document as written."""
    doc = m.document
    per_level = {n: LevelSummary(n, lv.elevation_m, lv.height_m) for n, lv in sorted(m.levels.items())}
    unplaced: Counter[str] = Counter()

    def count(level: int | None, what: str) -> None:
        if level in per_level:
            setattr(per_level[level], what, getattr(per_level[level], what) + 1)
        else:
            unplaced[what] += 1

    for a in m.areas:
        count(a.level, "areas")
    for p in m.passages:
        count(p.level, "passages")
    for ap in m.access_points:
        count(ap.level, "access_points")
    for fp in m.fingerprints:
        count(fp.level, "fingerprints")
    by_band: dict[str, set[str]] = {}
    for block in reading_blocks(m.fingerprints):
        bssids = list(chain.from_iterable(fp.bssids for fp in block))
        band_heard = band_of(np.concatenate([fp.freq for fp in block]))
        # One C-level pass per band, not a Python step per reading.
        for band in ("", *BAND_TOKENS):
            heard = band_heard == band
            if heard.any():
                by_band.setdefault(band, set()).update(compress(bssids, heard.tolist()))
    for ap in m.access_points:
        for band, macs in ap.bssids.items():
            by_band.setdefault(band, set()).update(macs)
    order = {b: i for i, b in enumerate(BAND_TOKENS)}
    bands = {b: len(by_band[b]) for b in sorted(by_band, key=lambda b: order.get(b, len(order)))}
    root = m.root.tag_dict() if m.root is not None else {}
    return MapSummary(
        file_bytes=file_bytes if file_bytes is not None else len(doc.to_bytes()),
        has_root=m.root is not None,
        levels=list(per_level.values()),
        areas_by_type=dict(Counter(a.area_type or "(none)" for a in m.areas).most_common()),
        passages=len(m.passages), access_points=len(m.access_points), fingerprints=len(m.fingerprints),
        readings=sum(len(fp.bssids) for fp in m.fingerprints),
        bssids_by_band=bands, bssids=len(set().union(*by_band.values())) if by_band else 0,
        bssids_on_two_bands=sum(n > 1 for n in Counter(b for band, macs in by_band.items() if band
                                                        for b in macs).values()),
        model={k[len(MODEL_PREFIX):]: v for k, v in root.items() if k.startswith(MODEL_PREFIX)},
        fingerprint_bytes=sum(doc.size_of(fp.element) for fp in m.fingerprints),
        ap_bytes=sum(doc.size_of(ap.element) for ap in m.access_points),
        unplaced=dict(unplaced),
    )
