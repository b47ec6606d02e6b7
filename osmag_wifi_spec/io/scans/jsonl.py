"""JSON lines: one scan per line, ``{"timestamp_ns": N, "readings": [{"bssid", "rssi", "freq"}]}``.

The spec's scan object with a Unix time in nanoseconds; ``freq`` is optional.
"""

from __future__ import annotations

import json
import math
from typing import Any

from osmag_wifi_spec.errors import clip
from osmag_wifi_spec.io import json_text
from osmag_wifi_spec.io.scans.log import UNTIMED, Reading, ScanBuilder
from osmag_wifi_spec.io.scans.values import (
    BSSID_RE,
    MAX_TIME_NS,
    channel_centres,
    freq_problem,
    is_number,
    is_whole,
    rssi_problem,
)
from osmag_wifi_spec.spec.bands import RSSI_VALID_DBM


def parse(text: str, out: ScanBuilder, _scan_time: int | None) -> None:
    """Fill ``out`` with the scans of JSON lines ``text``; a line that is no scan is a bad row."""
    for no, line in enumerate(text.splitlines(), 1):
        out.tick(len(line) + 1)
        if not line.strip():
            continue
        try:
            doc = json_text.loads(line)
        except json_text.JsonTextError as exc:
            out.bad_row(no, exc.what)
            continue
        except json.JSONDecodeError as exc:
            out.bad_row(no, f"malformed JSON: {exc.msg}")
            continue
        problem, time_ns, readings, dropped = _check_scan(doc, out.untimed)
        if problem:
            out.bad_row(no, problem)
            continue
        for message in dropped:
            out.bad_reading(no, message)
        if readings:  # a scan whose every reading was dropped is not a scan
            out.add_scan(time_ns, no, readings)


def _check_scan(doc: Any, untimed: bool = False) -> tuple[str, int, list[Reading], list[str]]:
    """(problem or '', time, readings, why readings were dropped) of one decoded JSON line.

    A row that is malformed is a problem; a reading whose RSSI or frequency is a number
    but not one WiFi gives is dropped and the scan's other readings are kept.
    """
    if not isinstance(doc, dict):
        return "a line must be a JSON object with timestamp_ns and readings", 0, [], []
    if "scans" in doc:  # the scan-file form, whose samples a survey would lose
        return "a line is one scan: give its readings list, not scans (one line per scan)", 0, [], []
    t = doc.get("timestamp_ns")
    if t is None and not untimed:
        return "the scan has no timestamp_ns (Unix time in nanoseconds)", 0, [], []
    if t is not None and (not isinstance(t, int) or isinstance(t, bool) or not 0 <= t < MAX_TIME_NS):
        return f"timestamp_ns {clip(repr(t))} is not a Unix time in nanoseconds (a whole number, 0 or more)", 0, [], []
    if t is None:
        t = UNTIMED
    rs = doc.get("readings")
    if not isinstance(rs, list):
        return "the scan has no readings list", 0, [], []
    if not rs:
        return "the scan has no readings", 0, [], []
    readings: list[Reading] = []
    dropped: list[str] = []
    lo, hi = RSSI_VALID_DBM
    channels = channel_centres()
    for i, r in enumerate(rs):
        if not isinstance(r, dict):
            return f"readings[{i}] is not an object with bssid and rssi", 0, [], []
        bssid, rssi, freq = r.get("bssid"), r.get("rssi"), r.get("freq")
        if not isinstance(bssid, str) or not BSSID_RE.fullmatch(bssid):
            return f"readings[{i}].bssid {clip(repr(bssid))} is not a BSSID such as 5c:c0:a0:c0:15:12", 0, [], []
        if not is_number(rssi) or not math.isfinite(rssi):
            return f"readings[{i}].rssi {clip(repr(rssi))} is not a finite number of dBm", 0, [], []
        if freq is not None and not is_whole(freq):
            return f"readings[{i}].freq {clip(repr(freq))} is not a whole number of MHz", 0, [], []
        # The range and channel tests inline: this runs a million times in a large survey.
        if not lo <= rssi <= hi:
            dropped.append(f"readings[{i}].rssi {rssi_problem(rssi)}")
        elif freq is not None and freq not in channels:
            dropped.append(f"readings[{i}].freq {freq_problem(freq)}")
        else:
            readings.append((bssid, float(rssi), None if freq is None else float(freq)))
    return "", t, readings, dropped
