"""Render validation reports as text (for people) or JSON (for machines)."""

from __future__ import annotations

import json
from collections import Counter
from collections.abc import Callable, Sequence
from typing import Any

from osmag_wifi_spec.spec.keys import spec_version
from osmag_wifi_spec.validators.findings import RULES, Report, Severity
from osmag_wifi_spec.words import plural


def _counts_line(c: Counter[str]) -> str:
    return (
        f"{plural(c['error'], 'error', grouped=False)}, {plural(c['warning'], 'warning', grouped=False)}, "
        f"{c['info']} info"
    )


def render_text(reports: Sequence[Report], *, baseline: str | None = None) -> str:
    """One line per finding, grouped by file, then how to fix each kind, then a summary."""
    lines: list[str] = []
    total: Counter[str] = Counter({s.value: 0 for s in Severity})
    codes: Counter[str] = Counter()
    for r in reports:
        if r.fatal is not None:
            continue
        c = r.by_severity()
        total.update(c)
        # The keys are plurals (the JSON's); one of them reads singular.
        objects = ", ".join(f"{v} {k.replace('_', ' ').removesuffix('s') if v == 1 else k.replace('_', ' ')}"
                            for k, v in r.counts.items())
        known = f"; {plural(r.known, 'finding')} of {baseline} left out" if r.known else ""
        lines.append(f"{r.path}: {_counts_line(c)} ({objects}){known}")
        for f in r.findings:
            where = f"{r.path}:{f.line}" if f.line is not None else r.path
            element = f" {f.element}" if f.element else ""
            lines.append(f"  {where}: {f.severity.value} {f.code}{element}: {f.message}")
            codes[f.code] += 1
    if codes:
        lines.append("")
        lines.append("How to fix:")
        for code, n in sorted(codes.items(), key=lambda kv: (-kv[1], kv[0])):
            rule = RULES[code]
            lines.append(f"  {code} ({n}): {rule.hint}")
    checked = [r for r in reports if r.fatal is None]
    unreadable = len(reports) - len(checked)
    summary = f"Checked {plural(len(checked), 'file', grouped=False)}: {_counts_line(total)}"
    if baseline is not None:
        summary += f" new since {baseline} ({sum(r.known or 0 for r in checked):,} known left out)"
    if unreadable:
        summary += f"; {unreadable} unreadable"
    lines.append("")
    lines.append(summary + ".")
    return "\n".join(lines) + "\n"


def render_json(reports: Sequence[Report], *, baseline: str | None = None) -> str:
    """The reports as the JSON document described in the README."""
    total: Counter[str] = Counter({s.value: 0 for s in Severity})
    files = []
    for r in reports:
        c = r.by_severity()
        total.update(c)
        files.append({
            "path": r.path,
            "readable": r.fatal is None,
            "fatal": r.fatal,
            "counts": dict(c),
            "objects": r.counts,
            "findings": [f.to_json() for f in r.findings],
        })
    doc: dict[str, Any] = {"spec_version": spec_version(), "counts": dict(total), "files": files}
    if baseline is not None:
        doc["baseline"] = {"path": baseline, "known": sum(r.known or 0 for r in reports)}
    return json.dumps(doc, indent=2, ensure_ascii=False) + "\n"


def render_geojson(reports: Sequence[Report], *, baseline: str | None = None) -> str:
    """The findings that have a place as GeoJSON points (RFC 7946), one feature per spot, for a map layer.

    JOSM opens the file as a layer beside the map and makes one node of all
    points at one position (joining their tags with ``;``), and the levels of
    an osmAG map share positions: so the findings of one spot are one
    feature. Its first finding's code, severity, message, hint, file, element
    and line are plain properties (JOSM shows them as tags), the next ones the
    same keys with ``:2``, ``:3``...; ``findings`` counts them, and the first
    is the worst. Values are cut to the 255 characters a JOSM tag holds.
    Findings without a place (about a whole file) are counted in the
    collection's ``unplaced`` member.
    """
    spots: dict[tuple[float, float], list[dict[str, Any]]] = {}
    unplaced = 0
    for r in reports:
        for f in r.findings:
            if f.lat is None or f.lon is None:
                unplaced += 1
                continue
            # JOSM counts positions equal to 1e-7 degrees (about 1 cm).
            spots.setdefault((round(f.lon, 7), round(f.lat, 7)), []).append(
                {"code": f.code, "severity": f.severity.value, "message": f.message, "hint": f.hint,
                 "file": r.path, "element": f.element, "line": f.line})
    features = []
    for (lon, lat), found in spots.items():
        found.sort(key=lambda x: _SEVERITY_ORDER.index(x["severity"]))  # the worst first: its severity is the spot's
        props: dict[str, Any] = {"findings": len(found)}
        for i, one in enumerate(found, 1):
            suffix = "" if i == 1 else f":{i}"
            # JOSM turns every property into a tag: leave out the empty ones.
            props |= {k + suffix: _tag_value(v) for k, v in one.items() if v is not None}
        features.append({"type": "Feature", "geometry": {"type": "Point", "coordinates": [lon, lat]},
                         "properties": props})
    doc: dict[str, Any] = {"type": "FeatureCollection", "spec_version": spec_version(), "unplaced": unplaced,
                           "features": features}
    if baseline is not None:
        doc["baseline"] = {"path": baseline, "known": sum(r.known or 0 for r in reports)}
    return json.dumps(doc, indent=1, ensure_ascii=False) + "\n"


_SEVERITY_ORDER = [s.value for s in Severity]  # error, warning, info: the worst first
#: The longest tag value JOSM and the OSM API take.
_MAX_TAG = 255


def _tag_value(v: Any) -> Any:
    if isinstance(v, str) and len(v) > _MAX_TAG:
        return v[:_MAX_TAG - 1] + "…"
    return v


def findings_bounds(reports: Sequence[Report]) -> tuple[float, float, float, float] | None:
    """Min lon, min lat, max lon, max lat of the placed findings, a little padded (for JOSM's view)."""
    spots = [(f.lon, f.lat) for r in reports for f in r.findings if f.lat is not None and f.lon is not None]
    if not spots:
        return None
    lon = [s[0] for s in spots]
    lat = [s[1] for s in spots]
    pad = 0.0001  # a few metres, so that no point touches the window's edge
    return min(lon) - pad, min(lat) - pad, max(lon) + pad, max(lat) + pad


#: Reporters by ``--format`` name.
REPORTER_BY_NAME: dict[str, Callable[..., str]] = {
    "text": render_text,
    "json": render_json,
    "geojson": render_geojson,
}
