"""A compact AP map: a map less its fingerprint nodes, and what that saved."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.wifi_edit import remove_fingerprints


@dataclass(frozen=True)
class Compaction:
    """What :func:`compact_map` removed and kept, with the bytes of the WiFi data before."""

    removed_fingerprints: int
    kept_fingerprints: int
    access_points: int
    fingerprint_bytes: int
    ap_bytes: int
    has_root: bool


def compact_map(m: OsmAgMap) -> Compaction:
    """Remove ``m``'s fingerprint nodes from its document, but those a way or relation uses, or deleted ones.

    Nodes at no position on Earth are still fingerprint or AP nodes of the file, and count.
    """
    doc = m.document
    fingerprints = [fp.element for fp in (*m.fingerprints, *m.unplaced_fingerprints)]
    aps = [ap.element for ap in (*m.access_points, *m.unplaced_access_points)]
    fp_bytes = sum(doc.size_of(el) for el in fingerprints)
    ap_bytes = sum(doc.size_of(el) for el in aps)
    removed, kept = remove_fingerprints(doc, fingerprints)
    return Compaction(removed, len(kept), len(aps), fp_bytes, ap_bytes, m.root is not None)


@dataclass(frozen=True)
class CompactReport:
    """A compaction between two files, as ``compact`` prints it."""

    input: str
    output: str
    compaction: Compaction
    bytes_before: int
    bytes_after: int

    def to_json(self) -> dict[str, Any]:
        """The report as in ``compact --format json``."""
        c, before, after = self.compaction, self.bytes_before, self.bytes_after
        return {"input": self.input, "output": self.output, "removed_fingerprints": c.removed_fingerprints,
                "kept_fingerprints": c.kept_fingerprints, "access_points": c.access_points,
                "bytes_before": before, "bytes_after": after, "fingerprint_bytes": c.fingerprint_bytes,
                "ap_bytes": c.ap_bytes, "ratio": round(before / after, 2) if after else None,
                "fingerprints_per_ap_data": round(c.fingerprint_bytes / c.ap_bytes, 1) if c.ap_bytes else None}

    def text_lines(self) -> list[str]:
        """The report for people, with a note when the result cannot serve as an AP map."""
        c, before, after = self.compaction, self.bytes_before, self.bytes_after
        kept = c.kept_fingerprints
        lines = [f"{self.input} -> {self.output}: removed {c.removed_fingerprints:,} fingerprint nodes, kept "
                 f"{c.access_points} AP nodes"
                 + (f" ({kept} fingerprints kept: used by a way or relation, or deleted)" if kept else ""),
                 f"  {_kb(before)} -> {_kb(after)}" + (f" ({before / after:.1f}x smaller)" if after else "")]
        if c.ap_bytes:
            lines.append(f"  WiFi data: fingerprints {_kb(c.fingerprint_bytes)}, AP nodes {_kb(c.ap_bytes)}"
                         + (f": {c.fingerprint_bytes / c.ap_bytes:.0f}x smaller" if c.fingerprint_bytes else ""))
        elif not c.access_points:
            lines.append("  note: the map has no AP nodes; run osmag-tool localize-aps first to keep an AP map")
        if not c.has_root:
            lines.append("  note: the map has no root node (name=root), so localize-scan cannot use it; "
                         "add one in JOSM")
        return lines


def _kb(n: int) -> str:
    return f"{n / 1000:,.1f} kB"
