"""Scan files: ``{"readings": [{bssid, rssi, freq}]}`` or ``{"scans": [...]}`` (spec: scan.schema.json)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import jsonschema

from osmag_wifi_spec.errors import OsmAgParseError, clip
from osmag_wifi_spec.io import json_text
from osmag_wifi_spec.io.files import input_stat, read_input_bytes
from osmag_wifi_spec.spec.schemas import load_schema


@dataclass(frozen=True)
class ScanSample:
    """One scan as read from a file: (bssid, rssi, freq or None) readings and an optional time."""

    readings: tuple[tuple[str, float, float | None], ...]
    timestamp_ns: int | None = None


def read_scan_file(path: str | Path) -> list[ScanSample]:
    """Read a scan file; several ``scans`` are returned as samples to be averaged.

    Raises
    ------
    OsmAgFileError
        If the file is missing or unreadable.
    OsmAgParseError
        If it is not JSON (with line and column), does not follow the scan
        schema (with the JSON path), or holds no reading at all.
    """
    p = Path(path)
    size = input_stat(p).st_size
    if size > MAX_SCAN_BYTES:
        raise OsmAgParseError(
            f"{size / 1e6:.0f} MB is too large for a scan file (at most {MAX_SCAN_BYTES // 10**6} MB)",
            path=p, hint="a scan file holds the scans of one spot; import surveys with import-fingerprints",
        )
    return parse_scan_text(read_input_bytes(p), path=p)


def parse_scan_text(data: bytes, *, path: Path) -> list[ScanSample]:
    """The samples of a scan file's bytes (see :func:`read_scan_file`; ``path`` names it in messages)."""
    doc = json_text.load_json(data, path=path, hint="a scan file is one JSON object with a readings list",
                              number_hints=SCAN_NUMBER_HINTS)
    return parse_scan(doc, path=path)


#: Scan files beyond this size are refused: one spot's scans take kilobytes.
MAX_SCAN_BYTES = 8 * 10**6
#: What a number under each key of a scan should be, for the hint of one JSON refuses.
SCAN_NUMBER_HINTS = {
    "rssi": "write each rssi as a finite number of dBm",
    "freq": "write each freq as a whole number of MHz",
    "timestamp_ns": "write timestamp_ns as a whole number of nanoseconds",
}


def parse_scan(doc: Any, *, path: Path | None = None) -> list[ScanSample]:
    """Check a decoded scan document against the spec and return its samples."""
    validator = jsonschema.Draft202012Validator(load_schema("scan"))
    errors = sorted(validator.iter_errors(doc), key=lambda e: len(list(e.absolute_path)))
    if errors:
        raise OsmAgParseError(_explain(doc, errors), path=path,
                              hint='see the JSON schema "scan" of the spec for the format')
    scans = doc["scans"] if "scans" in doc else [doc]
    out = []
    for s in scans:
        readings = tuple(
            (str(r["bssid"]).replace("-", ":").lower(), float(r["rssi"]),
             float(r["freq"]) if r.get("freq") is not None else None)
            for r in s["readings"]
        )
        out.append(ScanSample(readings, s.get("timestamp_ns")))
    if not any(s.readings for s in out):
        raise OsmAgParseError("the scan has no readings", path=path,
                              hint="a scan needs at least one {bssid, rssi, freq} reading")
    return out


def _explain(doc: Any, errors: list[jsonschema.ValidationError]) -> str:
    # oneOf (one scan, or scans) hides the useful message: take the deepest one.
    best = errors[0]
    for e in errors:
        for sub in e.context or ():
            if len(list(sub.absolute_path)) >= len(list(best.absolute_path)):
                best = sub
    where = "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in best.absolute_path).lstrip(".")
    if not isinstance(doc, dict):
        return "a scan file must be a JSON object with a readings list"
    if "readings" not in doc and "scans" not in doc:
        return "the scan has neither a readings list nor scans"
    if "readings" in doc and "scans" in doc:
        return "the scan has both a readings list and scans: put the readings inside the scans"
    return f"{where or 'scan'}: {clip(best.message, 200)}"
