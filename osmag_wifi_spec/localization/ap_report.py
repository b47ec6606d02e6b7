"""What ``localize-aps`` did, as one object: the placement, the merge into the map, the truth comparison.

:class:`APReport` renders itself for scripts (:meth:`APReport.to_json`) and
for people (:meth:`APReport.text_lines`); the command only prints it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from osmag_wifi_spec.defaults import Method
from osmag_wifi_spec.localization.aps import APEstimate, APResult, localize_aps
from osmag_wifi_spec.localization.evaluate import Evaluation, compare_aps
from osmag_wifi_spec.localization.propagation import PropagationModel
from osmag_wifi_spec.model.frame import LocalFrame
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.walls import WallMap
from osmag_wifi_spec.model.wifi import AccessPoint
from osmag_wifi_spec.model.wifi_edit import MergeResult
from osmag_wifi_spec.words import plural


@dataclass(frozen=True)
class TruthComparison:
    """Placed APs against true AP nodes, for the chosen method and the plain and wall-aware ones."""

    method: Method
    #: True APs compared with: those not known beforehand.
    n_truth: int
    by_method: dict[str, Evaluation]
    not_placed: list[AccessPoint]
    #: True APs left out of the comparison: known (``--known``, or surveyed in the map), so not placed again.
    n_known: int = 0

    def to_json(self) -> dict[str, Any]:
        """The ``truth`` and ``truth_not_placed`` keys of ``localize-aps --format json``."""
        return {"truth": {name: {**ev.metrics(), "points": [p.to_json() for p in ev.points]}
                          for name, ev in self.by_method.items()},
                "truth_not_placed": [a.id for a in self.not_placed]}

    def text_lines(self) -> list[str]:
        """The comparison for people: a table of methods, then every AP, worst first."""
        def cell(v: float | None, fmt: str) -> str:
            if v is not None:
                return format(v, fmt)
            return format("-", fmt.split(".")[0])  # the column's width ("<8" of "<8.2f"): the columns stay aligned

        missing, method = self.not_placed, self.method
        placed = self.by_method[method.value].points
        found = len({p.id for p in placed})
        notes = [f"{plural(self.n_known, 'known AP')} left out, not placed again"] if self.n_known else []
        if len(placed) > found:
            # One radio's BSSIDs split into two groups: each placed, both matched to the one true AP.
            notes.append(f"{plural(len(placed) - found, 'more estimate')} matched a true AP already placed")
        if missing:
            notes.append(f"not placed: {', '.join(str(a.id) for a in missing[:8])}"
                         + (f" and {len(missing) - 8} more" if len(missing) > 8 else ""))
        if not self.n_truth and self.n_known:
            return [f"  against the truth: {'the' if self.n_known == 1 else 'all'} {plural(self.n_known, 'true AP')} "
                    f"{'is' if self.n_known == 1 else 'are'} known, kept and not placed again"]
        lines = [f"  against the truth: {found} of {plural(self.n_truth, 'true AP')} placed"
                 + (f" ({'; '.join(notes)})" if notes else "")]
        if not any(ev.points for ev in self.by_method.values()):
            return lines  # no figures to show: not a table of dashes
        lines.append("  method      mean    std     median  p95     max     (m)   level    within sigma")
        for name, ev in self.by_method.items():
            s = ev.metrics()
            lines.append(f"  {name:<11} " + "".join(cell(s[k], "<8.2f") for k in ("mean_m", "std_m", "median_m",
                                                                                   "p95_m", "max_m"))
                         + "      " + cell(s["floor_accuracy"], ".1%").ljust(9) + cell(s["within_sigma"], ".0%"))
        plain = {p.id: p for p in self.by_method.get(Method.plain.value, self.by_method[method.value]).points}
        if not placed:
            return lines
        lines += [f"  per AP, {method.value}, worst first:",
                  "    node          level     error (m)  sigma (m)  plain (m)"]
        for p in sorted(placed, key=lambda p: -(p.error_m or 0.0)):
            other = plain.get(p.id)
            level = f"{p.level_est}" + ("" if p.level_est == p.level_true else f" (true {p.level_true})")
            lines.append(f"    {p.id:<13} {level:<9} {cell(p.error_m, '<10.2f')} {cell(p.sigma_m, '<10.2f')} "
                         f"{cell(other.error_m if other else None, '.2f')}")
        return lines


def compare_with_truth(m: OsmAgMap, model: PropagationModel, result: APResult, truth: Sequence[AccessPoint], *,
                       known_bssids: Sequence[str] = (), walls: WallMap | None = None) -> TruthComparison:
    """Compare ``result`` with the true APs, and the plain and wall-aware methods too (each placed once more)."""
    frame = m.require_frame()
    by_method: dict[str, Evaluation] = {}
    missing: list[AccessPoint] = []
    fixed = {b.lower() for b in known_bssids}
    # A known AP is kept, not placed: comparing it would only list it as not placed.
    unknown = [ap for ap in truth if not {b.lower() for b in ap.all_bssids()} & fixed]
    for other in dict.fromkeys([result.method, Method.wall_aware, Method.plain]):
        res = result if other is result.method else localize_aps(m, model, known_bssids=known_bssids, method=other,
                                                                  walls=walls)
        by_method[other.value], missing = compare_aps(res.estimates, unknown, frame)
    return TruthComparison(result.method, len(unknown), by_method, missing, n_known=len(truth) - len(unknown))


def ap_data_sizes(m: OsmAgMap) -> dict[str, Any]:
    """AP nodes of ``m``'s document and their bytes, against the bytes of its fingerprints."""
    doc = m.document
    ap_nodes = [n for n in doc.elements("node") if n.get("osmAG:node:type") == "AP"]
    ap_bytes = sum(doc.size_of(n) for n in ap_nodes)
    fp_bytes = sum(doc.size_of(fp.element) for fp in m.fingerprints)
    return {"ap_nodes": len(ap_nodes), "ap_bytes": ap_bytes, "fingerprint_bytes": fp_bytes,
            "ratio": round(fp_bytes / ap_bytes, 1) if ap_bytes else None}


@dataclass(frozen=True)
class APReport:
    """One run of ``localize-aps``: files, method, time, placement, merge, sizes, truth."""

    survey: str
    output: str
    frame: LocalFrame
    result: APResult
    merge: MergeResult
    seconds: float
    size: dict[str, Any]
    truth: TruthComparison | None = field(default=None)
    #: Where the known APs came from and how many there were (``--known``), for the text.
    known: str | None = None

    def to_json(self) -> dict[str, Any]:
        """The report as in ``localize-aps --format json``."""
        merge = self.merge.to_json()
        return {
            "survey": self.survey, "output": self.output, "method": self.result.method.value,
            "seconds": round(self.seconds, 3), "placed": len(self.result.estimates),
            **merge,
            "skipped": [{"bssids": g.all, "fingerprints": n} for g, n in self.result.skipped],
            "aps": [_ap_json(e, self.frame) for e in self.result.estimates],
            "size": self.size,
            **(self.truth.to_json() if self.truth is not None else {}),
        }

    def text_lines(self) -> list[str]:
        """The report for people."""
        result, merge, size = self.result, self.merge, self.size
        kept = merge.known_kept
        lines = [f"{self.survey} -> {self.output}: {plural(len(result.estimates), 'AP')} placed ({merge.added} added, "
                 f"{merge.updated} updated" + (f", {kept} known kept" if kept else "")
                 + f"), {len(result.skipped)} skipped; {result.method.value}, {self.seconds:.1f} s"]
        if self.known is not None:
            lines.append(f"  known APs: {self.known}")
        if result.skipped:
            shown = ", ".join(f"{g.all[0]} ({n})" for g, n in result.skipped[:5])
            more = f" and {len(result.skipped) - 5} more" if len(result.skipped) > 5 else ""
            lines.append(f"  skipped, heard in too few fingerprints: {shown}{more}")
        tx = [(e.tx_offset_db, e.tx_se_db) for e in result.estimates if e.tx_offset_db is not None]
        if tx:
            o = np.array([t[0] for t in tx])
            se = np.array([t[1] for t in tx], dtype=float)
            lines.append(f"  transmit offsets over the model: spread {o.std():.1f} dB, from {o.min():+.1f} to "
                         f"{o.max():+.1f} dB (median standard error {np.median(se):.1f} dB), on the AP nodes")
        if size["ap_bytes"]:
            per_ap = size["ap_bytes"] / max(size["ap_nodes"], 1) / 1000
            lines.append(f"  AP data {size['ap_bytes'] / 1000:.1f} kB ({per_ap:.2f} kB per AP); the survey's "
                         f"fingerprints {size['fingerprint_bytes'] / 1000:,.0f} kB: {size['ratio']:,.0f}x smaller")
        if merge.deprecated_removed:
            lines.append(f"  {plural(merge.deprecated_removed, 'deprecated key')} without a replacement removed from "
                         "the AP nodes written (osmAG:WIFI:Frequency:*; osmag-tool normalize removes them too)")
        if self.truth is not None:
            lines += self.truth.text_lines()
        return lines


def _ap_json(e: APEstimate, frame: LocalFrame) -> dict[str, Any]:
    lat, lon = frame.to_latlon(e.x, e.y)
    return {"bssids": e.group.bssids, "lat": round(float(lat), 8), "lon": round(float(lon), 8),
            "x": round(e.x, 3), "y": round(e.y, 3), "level": e.level, "sigma_m": round(e.sigma_m, 3),
            "evidence": e.evidence, "fingerprints": e.fingerprints, "residual_db": round(e.residual_db, 2),
            "tx_offset_db": None if e.tx_offset_db is None else round(e.tx_offset_db, 2),
            "tx_se_db": None if e.tx_se_db is None else round(e.tx_se_db, 2)}
