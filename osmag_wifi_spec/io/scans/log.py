"""What reading a scan file gives (:class:`ScanLog`, the rows it skipped), and the builder the parsers fill."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from osmag_wifi_spec.defaults import ScanFormat
from osmag_wifi_spec.errors import FLAG, BadRowError, OsmAgParseError
from osmag_wifi_spec.words import plural

#: ``iw`` readings last seen longer ago than this (ms) are cached entries from earlier scans.


#: ``iw`` readings last seen longer ago than this (ms) are cached entries from earlier scans.
IW_STALE_MS = 10_000
#: The time of a scan that has none (allowed when read for localization only).
UNTIMED = -1

Reading = tuple[str, float, float | None]


@dataclass(frozen=True)
class BadRow:
    """A row that could not be read, and why."""

    path: Path
    line: int
    message: str
    #: What was left out: the ``row``, or one ``reading`` of it (the rest of the scan is kept).
    skipped: str = "row"

    def __str__(self) -> str:
        return f"{self.path}:{self.line}: {self.message}"


class NoRowsError(OsmAgParseError):
    """Not one row of a file could be read; ``bad_rows`` holds why, and the message the first reason."""

    def __init__(self, message: str, bad_rows: list[BadRow] | tuple[BadRow, ...], **kwargs: Any) -> None:
        self.bad_rows = tuple(bad_rows)
        if self.bad_rows:
            first = self.bad_rows[0]
            message += f": {count_skipped(self.bad_rows)} skipped, the first at line {first.line}: {first.message}"
        super().__init__(message, **kwargs)


def count_skipped(bad_rows: tuple[BadRow, ...]) -> str:
    """``3 bad rows and 1 bad reading``: what ``bad_rows`` left out."""
    readings = sum(r.skipped == "reading" for r in bad_rows)
    parts = [plural(n, f"bad {what}") for n, what in ((len(bad_rows) - readings, "row"), (readings, "reading")) if n]
    return " and ".join(parts)



@dataclass(frozen=True, eq=False)
class ScanLog:
    """The scans of a survey file as flat arrays.

    Attributes
    ----------
    time_ns, line
        Per scan: Unix time (ns) and the line of the file where it starts.
    reading_scan, bssid_id, rssi, freq
        Per reading: its scan (row of ``time_ns``), BSSID (index into ``bssids``),
        RSSI (dBm) and frequency (MHz, NaN when the file gives none).
    bssids
        Lower-case BSSIDs in order of first appearance.
    bad_rows
        Rows skipped as unreadable, and readings dropped as not WiFi's (``skipped="reading"``).
    stale
        ``iw`` readings left out as cached (see :data:`IW_STALE_MS`).
    """

    path: Path
    format: ScanFormat
    time_ns: npt.NDArray[np.int64]
    line: npt.NDArray[np.int64]
    reading_scan: npt.NDArray[np.int64]
    bssid_id: npt.NDArray[np.int64]
    bssids: tuple[str, ...]
    rssi: npt.NDArray[np.float64]
    freq: npt.NDArray[np.float64]
    bad_rows: tuple[BadRow, ...] = ()
    stale: int = 0

    def __post_init__(self) -> None:
        if len(self.time_ns) != len(self.line):
            raise ValueError("time_ns and line differ in length")
        m = len(self.reading_scan)
        if not len(self.bssid_id) == len(self.rssi) == len(self.freq) == m:
            raise ValueError("reading arrays differ in length")

    def __len__(self) -> int:
        return len(self.time_ns)

    def readings(self, scan: int) -> list[Reading]:
        """The (bssid, rssi, freq or None) readings of one scan, in file order."""
        rows = np.flatnonzero(self.reading_scan == scan)
        return [(self.bssids[self.bssid_id[j]], float(self.rssi[j]),
                 None if math.isnan(self.freq[j]) else float(self.freq[j])) for j in rows]


class Ticker:
    """Passes reading progress, in characters, to a progress bar's ``advance`` in steps of 64 k."""

    STEP = 1 << 16

    def __init__(self, advance: Callable[[int], None] | None) -> None:
        self.advance, self.pending = advance, 0

    def __call__(self, chars: int) -> None:
        """Count ``chars`` more characters read."""
        self.pending += chars
        if self.pending >= self.STEP and self.advance is not None:
            self.advance(self.pending)
            self.pending = 0

    def done(self) -> None:
        """Report what is left."""
        if self.pending and self.advance is not None:
            self.advance(self.pending)
        self.pending = 0


class ScanBuilder:
    """Collects scans and bad rows while a file is parsed; each format's ``parse`` fills one."""

    def __init__(self, path: Path, fmt: ScanFormat, strict: bool, tick: Ticker, *, untimed: bool = False) -> None:
        self.path, self.format, self.strict, self.tick = path, fmt, strict, tick
        #: Whether a scan may come without a time (it gets :data:`UNTIMED`): scans to localize need none.
        self.untimed = untimed
        self.times: list[int] = []
        self.lines: list[int] = []
        self.r_scan: list[int] = []
        self.r_bssid: list[int] = []
        self.r_rssi: list[float] = []
        self.r_freq: list[float] = []
        self.bssid_ids: dict[str, int] = {}
        self.bad: list[BadRow] = []
        self.stale = 0

    def bad_row(self, line: int, message: str) -> None:
        """Skip a row that cannot be read (with ``strict``: raise)."""
        if self.strict:
            raise BadRowError(message, path=self.path, line=line, param="strict",
                              hint=f"fix the row, or leave out {FLAG} to skip bad rows")
        self.bad.append(BadRow(self.path, line, message))

    def bad_reading(self, line: int, message: str) -> None:
        """Drop one reading of a row and keep the rest (with ``strict``: raise)."""
        if self.strict:
            raise BadRowError(message, path=self.path, line=line, param="strict",
                              hint=f"fix the reading, or leave out {FLAG} to drop bad readings")
        self.bad.append(BadRow(self.path, line, message, skipped="reading"))

    def add_scan(self, time_ns: int, line: int, readings: list[Reading]) -> None:
        """Add one scan, starting at file ``line``; BSSIDs are lower-cased, ``-`` becomes ``:``."""
        scan = len(self.times)
        self.times.append(time_ns)
        self.lines.append(line)
        for bssid, rssi, freq in readings:
            key = bssid.replace("-", ":").lower()
            self.r_scan.append(scan)
            self.r_bssid.append(self.bssid_ids.setdefault(key, len(self.bssid_ids)))
            self.r_rssi.append(rssi)
            self.r_freq.append(math.nan if freq is None else freq)

    def build(self) -> ScanLog:
        """The scans as flat arrays; :class:`NoRowsError` if there is not one."""
        if not self.times:
            raise NoRowsError("no scan could be read", self.bad, path=self.path,
                              hint=f"check the file against the {self.format.value} format")
        return ScanLog(
            path=self.path, format=self.format,
            time_ns=np.array(self.times, dtype=np.int64), line=np.array(self.lines, dtype=np.int64),
            reading_scan=np.array(self.r_scan, dtype=np.int64), bssid_id=np.array(self.r_bssid, dtype=np.int64),
            bssids=tuple(self.bssid_ids), rssi=np.array(self.r_rssi, dtype=np.float64),
            freq=np.array(self.r_freq, dtype=np.float64), bad_rows=tuple(self.bad), stale=self.stale,
        )
