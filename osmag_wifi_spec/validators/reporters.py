"""Render validation reports as text (for people) or JSON (for machines)."""

from __future__ import annotations

import json
from collections import Counter
from collections.abc import Callable, Sequence

from osmag_wifi_spec.spec.keys import spec_version
from osmag_wifi_spec.validators.findings import RULES, Report, Severity
from osmag_wifi_spec.words import plural


def _counts_line(c: Counter[str]) -> str:
    return (
        f"{plural(c['error'], 'error', grouped=False)}, {plural(c['warning'], 'warning', grouped=False)}, "
        f"{c['info']} info"
    )


def render_text(reports: Sequence[Report]) -> str:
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
        lines.append(f"{r.path}: {_counts_line(c)} ({objects})")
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
    if unreadable:
        summary += f"; {unreadable} unreadable"
    lines.append("")
    lines.append(summary + ".")
    return "\n".join(lines) + "\n"


def render_json(reports: Sequence[Report]) -> str:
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
    doc = {"spec_version": spec_version(), "counts": dict(total), "files": files}
    return json.dumps(doc, indent=2, ensure_ascii=False) + "\n"


#: Reporters by ``--format`` name.
REPORTER_BY_NAME: dict[str, Callable[[Sequence[Report]], str]] = {
    "text": render_text,
    "json": render_json,
}
