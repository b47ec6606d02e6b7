"""The text ``iw dev <if> scan`` prints.

A line ``# timestamp_ns: N`` (or ``# t: SECONDS``) starts a new scan at that
Unix time; the BSS blocks before the first such line form one scan at the
``scan_time_ns`` given by the caller.  Readings whose ``last seen`` is older
than :data:`~osmag_wifi_spec.io.scans.log.IW_STALE_MS` come from the driver's
cache, not the scan, and are left out.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from osmag_wifi_spec.errors import FLAG, OsmAgParseError, clip
from osmag_wifi_spec.io.scans.log import IW_STALE_MS, Reading, ScanBuilder
from osmag_wifi_spec.io.scans.values import finite_float, freq_value_problem, rssi_problem, seconds_to_ns, time_ns_of

IW_BSS = re.compile(r"BSS ([0-9A-Fa-f]{2}(?::[0-9A-Fa-f]{2}){5})")
IW_TIME = re.compile(r"#\s*(timestamp_ns|t)\s*[:=]\s*(\S+)\s*")
_IW_FREQ = re.compile(r"\s+freq:\s*(\S+)")
_IW_SIGNAL = re.compile(r"\s+signal:\s*(\S+)\s*(\S*)")
_IW_LAST_SEEN = re.compile(r"\s+last seen:\s*([0-9]+)\s*ms ago")


def parse(text: str, out: ScanBuilder, scan_time: int | None) -> None:
    """Fill ``out`` with the scans of iw text: one per timestamp line, or one at ``scan_time``."""
    lines = text.splitlines()
    state = _IwState(out, scan_time, marked=any(IW_TIME.fullmatch(s) for s in lines))
    for no, line in enumerate(lines, 1):
        out.tick(len(line) + 1)
        if (m := IW_TIME.fullmatch(line)) is not None:
            state.start_scan(no, m.group(1), m.group(2))
        elif (m := IW_BSS.match(line)) is not None:
            state.end_bss()
            state.bss = _IwBss(m.group(1), no)
        elif state.bss is not None and not state.bss.bad:
            state.bss.read(line, no, out)
    state.end_scan()
    if state.orphans and not state.marked:
        raise OsmAgParseError(
            "the iw scan has no time", path=out.path,
            hint=f"pass {FLAG}, or write a line # timestamp_ns: N before each dump", param="scan_time_ns")


@dataclass
class _IwBss:
    """One BSS block of iw output while it is read."""

    bssid: str
    line: int
    signal: float | None = None
    freq: float | None = None
    last_seen_ms: int | None = None
    bad: bool = False

    def read(self, line: str, no: int, out: ScanBuilder) -> None:
        if (m := _IW_SIGNAL.match(line)) is not None:
            value, unit = finite_float(m.group(1)), m.group(2)
            if value is None or unit != "dBm":
                what = "in dBm" if unit != "dBm" else "a finite number of dBm"
                out.bad_row(no, f"signal {clip((m.group(1) + ' ' + unit).strip(), quote=True)} is not {what}")
                self.bad = True
            elif problem := rssi_problem(value):
                out.bad_row(no, f"signal {problem}")
                self.bad = True
            self.signal = value
        elif (m := _IW_FREQ.match(line)) is not None:
            freq = finite_float(m.group(1))
            problem = (freq_value_problem(freq) if freq is not None
                       else f"{clip(m.group(1), quote=True)} is not a number of MHz")
            if problem:
                out.bad_row(no, f"freq {problem}")
                self.bad = True
            self.freq = freq
        elif (m := _IW_LAST_SEEN.match(line)) is not None:
            self.last_seen_ms = int(m.group(1))


class _IwState:
    """The scan being filled: a timestamp line starts one; blocks before the first use ``scan_time_ns``."""

    def __init__(self, out: ScanBuilder, scan_time: int | None, *, marked: bool) -> None:
        self.out, self.marked = out, marked
        self.time: int | None = scan_time
        self.line = 1
        self.from_marker = False
        self.skip = False  # after a timestamp line that could not be read
        self.readings: list[Reading] = []
        self.bss: _IwBss | None = None
        self.orphans = 0

    def start_scan(self, no: int, kind: str, value: str) -> None:
        self.end_scan()
        t = _marker_time(kind, value)
        if t is None:
            self.out.bad_row(no, f"{kind} {clip(value, quote=True)} is not a Unix time")
        self.time, self.line, self.from_marker, self.skip, self.readings = t, no, True, t is None, []

    def end_bss(self) -> None:
        b, self.bss = self.bss, None
        if b is None or b.bad or self.skip:
            return
        if b.signal is None:
            self.out.bad_row(b.line, f"BSS {b.bssid} has no signal line")
        elif self.time is None:
            self.orphans += 1
            if self.marked:
                self.out.bad_row(b.line, f"BSS {b.bssid} comes before the first timestamp line")
        elif b.last_seen_ms is not None and b.last_seen_ms > IW_STALE_MS:
            self.out.stale += 1
        else:
            self.readings.append((b.bssid, b.signal, b.freq))

    def end_scan(self) -> None:
        self.end_bss()
        if self.skip or self.time is None:
            return
        if self.readings:
            self.out.add_scan(self.time, self.line, self.readings)
        elif self.from_marker:
            self.out.bad_row(self.line, "no usable BSS (with a recent signal) after this timestamp line")


def _marker_time(kind: str, value: str) -> int | None:
    return time_ns_of(value) if kind == "timestamp_ns" else seconds_to_ns(value)
