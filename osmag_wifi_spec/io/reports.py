"""Saved ``validate --format json`` reports, read back as a baseline."""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import Any

from osmag_wifi_spec.errors import OsmAgParseError
from osmag_wifi_spec.io.files import read_input_bytes
from osmag_wifi_spec.io.json_text import load_json

_HINT = "give a report osmag-tool validate wrote as JSON"

#: One finding as a baseline knows it: code, element, message (see ``Finding.key``).
FindingKey = tuple[str, str | None, str]


def read_baseline(path: Path) -> dict[str, Counter[FindingKey]]:
    """The findings of a saved report, by file path, as counts of (code, element, message).

    Raises
    ------
    OsmAgParseError
        When the file is no JSON, or no report of ``validate``, naming what is missing.
    """
    doc = load_json(read_input_bytes(path), path=path, hint=_HINT)
    files = doc.get("files") if isinstance(doc, dict) else None
    if not isinstance(files, list):
        raise OsmAgParseError("not a validate report: no \"files\" list at the top", path=path, hint=_HINT)
    out: dict[str, Counter[FindingKey]] = {}
    for i, entry in enumerate(files):
        found = entry.get("findings") if isinstance(entry, dict) else None
        if not isinstance(found, list) or not isinstance(entry.get("path"), str):
            raise OsmAgParseError(f"files[{i}] has no \"path\" and \"findings\"", path=path, hint=_HINT)
        keys: Counter[FindingKey] = out.setdefault(entry["path"], Counter())
        for j, f in enumerate(found):
            if not _is_finding(f):
                raise OsmAgParseError(f"files[{i}].findings[{j}] has no string \"code\" and \"message\"",
                                      path=path, hint=_HINT)
            keys[(f["code"], f.get("element"), f["message"])] += 1
    return out


def _is_finding(f: Any) -> bool:
    return (isinstance(f, dict) and isinstance(f.get("code"), str) and isinstance(f.get("message"), str)
            and isinstance(f.get("element"), str | None))
