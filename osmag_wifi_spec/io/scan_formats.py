"""Survey scan files for ``import-fingerprints``: JSON lines, WiGLE CSV and ``iw`` scan text.

The format is detected from the content (:func:`detect_scan_format`):

* **JSON lines**: one scan per line, ``{"timestamp_ns": N, "readings": [{"bssid", "rssi", "freq"}]}``
  (the spec's scan object with a Unix time in nanoseconds; ``freq`` optional);
* **WiGLE CSV** (``WigleWifi-1.4`` / ``1.6``): columns found by name; only ``Type=WIFI`` rows
  are kept, and rows with the same ``FirstSeen`` form one scan.  ``FirstSeen`` is read as UTC;
  without a ``Frequency`` column (v1.4) the frequency comes from ``Channel``;
* **iw**: the text ``iw dev <if> scan`` prints.  A line ``# timestamp_ns: N`` (or
  ``# t: SECONDS``) starts a new scan at that Unix time; the BSS blocks before the first such
  line form one scan at the ``scan_time_ns`` given by the caller.  Readings whose
  ``last seen`` is older than :data:`IW_STALE_MS` come from the driver's cache, not the
  scan, and are left out.

``nmcli`` output is recognised and refused: its ``SIGNAL`` is a 0-100 quality, not dBm.

Everything is returned as flat arrays (:class:`ScanLog`).  A row that cannot be read
becomes a :class:`BadRow` (file and line), or with ``strict`` an :class:`OsmAgParseError`.
"""

from __future__ import annotations

import calendar
import csv
import io
import json
import math
import re
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from decimal import ROUND_HALF_EVEN, Decimal, InvalidOperation
from functools import cache
from pathlib import Path
from typing import Any, TypeGuard

import numpy as np
import numpy.typing as npt

from osmag_wifi_spec.defaults import ScanFormat
from osmag_wifi_spec.errors import FLAG, BadRowError, OsmAgParseError, clip
from osmag_wifi_spec.io import json_text
from osmag_wifi_spec.io.files import read_input_bytes
from osmag_wifi_spec.spec.bands import RSSI_VALID_DBM, channel_centres_mhz, channel_table
from osmag_wifi_spec.words import plural

#: ``iw`` readings last seen longer ago than this (ms) are cached entries from earlier scans.
IW_STALE_MS = 10_000
#: Times are Unix nanoseconds from 0 up to this (the year 2116): differences then fit in int64.
MAX_TIME_NS = 2**62
#: Frequencies a WiFi reading may have (MHz), as in the scan schema.
FREQ_MIN_MHZ, FREQ_MAX_MHZ = 2400, 7125

BSSID_RE = re.compile(r"[0-9A-Fa-f]{2}([:-][0-9A-Fa-f]{2}){5}")
_IW_BSS = re.compile(r"BSS ([0-9A-Fa-f]{2}(?::[0-9A-Fa-f]{2}){5})")
_IW_TIME = re.compile(r"#\s*(timestamp_ns|t)\s*[:=]\s*(\S+)\s*")
_IW_FREQ = re.compile(r"\s+freq:\s*(\S+)")
_IW_SIGNAL = re.compile(r"\s+signal:\s*(\S+)\s*(\S*)")
_IW_LAST_SEEN = re.compile(r"\s+last seen:\s*([0-9]+)\s*ms ago")
_NMCLI_TERSE = re.compile(r"[0-9A-Fa-f]{2}(\\:[0-9A-Fa-f]{2}){5}")
_WIGLE_TIME = re.compile(r"(\d{4})-(\d{1,2})-(\d{1,2})[ T](\d{1,2}):(\d{2}):(\d{2})(?:\.(\d{1,9}))?")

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


class _Builder:
    """Collects scans and bad rows while a file is parsed."""

    def __init__(self, path: Path, fmt: ScanFormat, strict: bool, tick: Ticker) -> None:
        self.path, self.format, self.strict, self.tick = path, fmt, strict, tick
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
        if self.strict:
            raise BadRowError(message, path=self.path, line=line, param="strict",
                              hint=f"fix the row, or leave out {FLAG} to skip bad rows")
        self.bad.append(BadRow(self.path, line, message))

    def bad_reading(self, line: int, message: str) -> None:
        if self.strict:
            raise BadRowError(message, path=self.path, line=line, param="strict",
                              hint=f"fix the reading, or leave out {FLAG} to drop bad readings")
        self.bad.append(BadRow(self.path, line, message, skipped="reading"))

    def add_scan(self, time_ns: int, line: int, readings: list[Reading]) -> None:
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


def csv_header(text: str, *, path: Path, line: int) -> list[str]:
    """The column names of a CSV header line, stripped and lower-cased.

    Raises
    ------
    OsmAgParseError
        If csv cannot read the line (a field over its limit of 131,072 characters, say).
    """
    try:
        names = next(csv.reader([text]), [])
    except csv.Error as exc:
        raise OsmAgParseError(f"cannot read the header line: {csv_problem(exc)}", path=path, line=line,
                              hint="start the file with a header line of column names") from None
    return [h.strip().lower() for h in names]


def csv_rows(text: str, lines_before: int) -> Iterator[tuple[int, list[str] | csv.Error]]:
    """The rows of CSV ``text``, each with the file line it ends on (``text`` starts after ``lines_before``).

    A row csv cannot read comes as its :class:`csv.Error` and reading goes on
    with the next line, so that one bad row is skipped like any other.
    """
    reader = csv.reader(io.StringIO(text))
    while True:
        try:
            row = next(reader)
        except StopIteration:
            return
        except csv.Error as exc:
            yield lines_before + reader.line_num, exc
            continue
        yield lines_before + reader.line_num, row


def csv_problem(exc: csv.Error) -> str:
    """What a csv error means, in the words of a bad-row message."""
    if "field limit" in str(exc):
        return f"a field of over {csv.field_size_limit():,} characters"
    return f"malformed CSV: {exc}"


def read_text_file(path: str | Path, what: str) -> str:
    """The text of a UTF-8 file (a BOM is dropped), with one-line errors for missing or binary files."""
    p = Path(path)
    try:
        # Universal newlines, as read_text gives: CRLF files read like LF ones.
        return read_input_bytes(p).decode("utf-8-sig").replace("\r\n", "\n").replace("\r", "\n")
    except UnicodeDecodeError:
        raise OsmAgParseError("not UTF-8 text", path=p, hint=f"give the {what} as a UTF-8 text file") from None


def read_scans(path: str | Path, *, format: ScanFormat | None = None, scan_time_ns: int | None = None,
               strict: bool = False, progress: Callable[[int], None] | None = None) -> ScanLog:
    """Read a survey's scan file.

    Parameters
    ----------
    path
        The file.
    format
        Force a format instead of detecting it.
    scan_time_ns
        Unix time (ns) of the ``iw`` BSS blocks before the first timestamp line.
    strict
        Raise on the first bad row instead of skipping it.
    progress
        Called now and then with the number of characters read since the last call
        (a progress bar's ``advance``; the total is about the file size).

    Raises
    ------
    OsmAgFileError
        If the file is missing or unreadable.
    OsmAgParseError
        If it is empty, nmcli output, not a format this reads, or (``strict``) has a bad row;
        always with the file and, where it helps, the line.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "scans.jsonl"
    >>> _ = p.write_text('{"timestamp_ns": 5, "readings": [{"bssid": "AA:bb:cc:dd:ee:01", "rssi": -50}]}')
    >>> log = read_scans(p)
    >>> log.format.value, log.time_ns.tolist(), log.readings(0)
    ('jsonl', [5], [('aa:bb:cc:dd:ee:01', -50.0, None)])
    """
    p = Path(path)
    text = read_text_file(p, "scan file")
    if not text.strip():
        raise OsmAgParseError("the scan file is empty", path=p, hint="give the scans of the survey")
    fmt = format or detect_scan_format(text, path=p)
    parse: dict[ScanFormat, Callable[[str, _Builder, int | None], None]] = {
        ScanFormat.jsonl: _parse_jsonl, ScanFormat.wigle: _parse_wigle, ScanFormat.iw: _parse_iw,
    }
    builder = _Builder(p, fmt, strict, Ticker(progress))
    parse[fmt](text, builder, scan_time_ns)
    builder.tick.done()
    return builder.build()


def detect_scan_format(text: str, *, path: Path | None = None) -> ScanFormat:
    r"""The format of a scan file's text.

    Raises
    ------
    OsmAgParseError
        For ``nmcli`` output (its SIGNAL is not dBm), a single-scan JSON file, or an unknown format.

    Examples
    --------
    >>> detect_scan_format("WigleWifi-1.6,appRelease=2.70\nMAC,SSID,AuthMode,FirstSeen,Channel,Frequency,RSSI\n")
    <ScanFormat.wigle: 'wigle'>
    >>> detect_scan_format("BSS 5c:c0:a0:c0:15:12(on wlan0)\n\tsignal: -51.00 dBm\n")
    <ScanFormat.iw: 'iw'>
    """
    lines = [(i, s) for i, s in enumerate(text.splitlines()[:200], 1) if s.strip()]
    if not lines:
        raise OsmAgParseError("the scan file is empty", path=path)
    first_no, first = lines[0]
    head = first.strip()
    _refuse_nmcli(lines, path)
    if head.startswith("WigleWifi-") or head.upper().startswith("MAC,SSID,"):
        return ScanFormat.wigle
    if head.startswith("{"):
        if head == "{" or _is_one_json_object(text):
            raise OsmAgParseError(
                "this is a single scan for localize-scan, not a survey", path=path, line=first_no,
                hint='a survey has one scan per line: {"timestamp_ns": ..., "readings": [...]}')
        return ScanFormat.jsonl
    if any(_IW_BSS.match(s) or _IW_TIME.fullmatch(s) for _, s in lines):
        return ScanFormat.iw
    raise OsmAgParseError(
        "not a scan file import-fingerprints reads", path=path, line=first_no,
        hint=f"give JSON lines, a WiGLE CSV or the output of iw dev <if> scan (or force one with {FLAG})",
        param="format")


def _refuse_nmcli(lines: list[tuple[int, str]], path: Path | None) -> None:
    no, head = lines[0]
    tokens = set(head.split())
    terse = next(((i, s) for i, s in lines[:20] if _NMCLI_TERSE.search(s)), None)
    if ("SIGNAL" in tokens and tokens & {"BSSID", "SSID", "CHAN", "IN-USE", "BARS"}) or terse is not None:
        raise OsmAgParseError(
            "this is nmcli output: its SIGNAL is a 0-100 quality, not an RSSI in dBm, so it cannot be imported",
            path=path, line=terse[0] if terse is not None and "SIGNAL" not in tokens else no,
            hint="record the scans with iw dev <if> scan, which prints the signal in dBm")


def _is_one_json_object(text: str) -> bool:
    try:
        doc = json_text.loads(text)
    except ValueError:  # not one JSON document (JSON lines, or broken): not the single-scan form
        return False
    return isinstance(doc, dict) and ("scans" in doc or "timestamp_ns" not in doc)


# -- JSON lines -------------------------------------------------------------------------------------


def _parse_jsonl(text: str, out: _Builder, _scan_time: int | None) -> None:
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
        problem, time_ns, readings, dropped = _check_scan(doc)
        if problem:
            out.bad_row(no, problem)
            continue
        for message in dropped:
            out.bad_reading(no, message)
        if readings:  # a scan whose every reading was dropped is not a scan
            out.add_scan(time_ns, no, readings)


def _check_scan(doc: Any) -> tuple[str, int, list[Reading], list[str]]:
    """(problem or '', time, readings, why readings were dropped) of one decoded JSON line.

    A row that is malformed is a problem; a reading whose RSSI or frequency is a number
    but not one WiFi gives is dropped and the scan's other readings are kept.
    """
    if not isinstance(doc, dict):
        return "a line must be a JSON object with timestamp_ns and readings", 0, [], []
    if "scans" in doc:  # the scan-file form, whose samples a survey would lose
        return "a line is one scan: give its readings list, not scans (one line per scan)", 0, [], []
    t = doc.get("timestamp_ns")
    if t is None:
        return "the scan has no timestamp_ns (Unix time in nanoseconds)", 0, [], []
    if not isinstance(t, int) or isinstance(t, bool) or not 0 <= t < MAX_TIME_NS:
        return f"timestamp_ns {clip(repr(t))} is not a Unix time in nanoseconds (a whole number, 0 or more)", 0, [], []
    rs = doc.get("readings")
    if not isinstance(rs, list):
        return "the scan has no readings list", 0, [], []
    if not rs:
        return "the scan has no readings", 0, [], []
    readings: list[Reading] = []
    dropped: list[str] = []
    lo, hi = RSSI_VALID_DBM
    channels = _channel_centres()
    for i, r in enumerate(rs):
        if not isinstance(r, dict):
            return f"readings[{i}] is not an object with bssid and rssi", 0, [], []
        bssid, rssi, freq = r.get("bssid"), r.get("rssi"), r.get("freq")
        if not isinstance(bssid, str) or not BSSID_RE.fullmatch(bssid):
            return f"readings[{i}].bssid {clip(repr(bssid))} is not a BSSID such as 5c:c0:a0:c0:15:12", 0, [], []
        if not _is_number(rssi) or not math.isfinite(rssi):
            return f"readings[{i}].rssi {clip(repr(rssi))} is not a finite number of dBm", 0, [], []
        if freq is not None and not _is_whole(freq):
            return f"readings[{i}].freq {clip(repr(freq))} is not a whole number of MHz", 0, [], []
        # The range and channel tests inline: this runs a million times in a large survey.
        if not lo <= rssi <= hi:
            dropped.append(f"readings[{i}].rssi {rssi_problem(rssi)}")
        elif freq is not None and freq not in channels:
            dropped.append(f"readings[{i}].freq {freq_problem(freq)}")
        else:
            readings.append((bssid, float(rssi), None if freq is None else float(freq)))
    return "", t, readings, dropped


def _is_number(value: Any) -> TypeGuard[int | float]:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _is_whole(value: Any) -> bool:
    return _is_number(value) and math.isfinite(value) and value == int(value)


def _freq_problem(freq: Any) -> str:
    if freq is None:
        return ""
    if not _is_whole(freq):
        return f"{freq!r} is not a whole number of MHz"
    return freq_problem(freq)


def freq_problem(freq: float) -> str:
    """Why a frequency (MHz) is not a WiFi channel's centre, or ''; the channels validate checks."""
    if not FREQ_MIN_MHZ <= freq <= FREQ_MAX_MHZ:
        return f"{freq:g} MHz is outside WiFi's {FREQ_MIN_MHZ}-{FREQ_MAX_MHZ} MHz"
    if freq not in _channel_centres():
        return f"{freq:g} MHz is not a WiFi channel's centre frequency (2412, 5180, ...)"
    return ""


def rssi_problem(rssi: float) -> str:
    """Why a finite RSSI (dBm) is not one a receiver reports, or ''; the range validate and the localizer use."""
    lo, hi = RSSI_VALID_DBM
    if not lo <= rssi <= hi:
        return f"{rssi:g} dBm is outside {lo:g}..{hi:g} dBm, the range of a received WiFi signal"
    return ""


@cache
def _channel_centres() -> frozenset[int]:
    # A set, not is_channel_centre: this runs once per reading.
    return frozenset(channel_centres_mhz().tolist())


# -- WiGLE CSV --------------------------------------------------------------------------------------


def wigle_time_ns(text: str) -> int | None:
    """Unix ns of a WiGLE ``FirstSeen`` (``YYYY-MM-DD HH:MM:SS``, read as UTC), or None.

    Examples
    --------
    >>> wigle_time_ns("2025-07-31 05:48:27")
    1753940907000000000
    >>> wigle_time_ns("2025-7-31 05:48:27.5"), wigle_time_ns("yesterday")
    (1753940907500000000, None)
    """
    m = _WIGLE_TIME.fullmatch(text.strip())
    if m is None:
        return None
    y, mo, d, h, mi, s = (int(g) for g in m.groups()[:6])
    if not (1 <= mo <= 12 and 1 <= d <= 31 and h < 24 and mi < 60 and s < 61):
        return None
    frac = m.group(7) or ""
    return calendar.timegm((y, mo, d, h, mi, s, 0, 0, 0)) * 10**9 + int(frac.ljust(9, "0") or 0)


def _channel_freq(channel: str) -> float | None:
    # 6 GHz channels reuse 2.4 and 5 GHz numbers: a bare channel means 2.4 GHz (1-14) or 5 GHz.
    try:
        ch = int(channel)
    except ValueError:
        return None
    table = channel_table()
    f = table["2G4"].get(ch) if 1 <= ch <= 14 else table["5G"].get(ch)
    return None if f is None else float(f)


def _parse_wigle(text: str, out: _Builder, _scan_time: int | None) -> None:
    lines = text.splitlines(keepends=True)
    start = 1 if lines and lines[0].startswith("WigleWifi-") else 0
    while start < len(lines) and not lines[start].strip():
        start += 1
    if start >= len(lines):
        raise OsmAgParseError("the WiGLE file has no header line (MAC,SSID,AuthMode,FirstSeen,...)", path=out.path,
                              line=start + 1)
    header_no = start + 1
    header = csv_header(lines[start], path=out.path, line=header_no)
    col = {name: i for i, name in reversed(list(enumerate(header)))}
    for need, name in (("mac", "MAC"), ("firstseen", "FirstSeen"), ("rssi", "RSSI")):
        if need not in col:
            raise OsmAgParseError(f"the WiGLE header has no {name} column", path=out.path, line=header_no,
                                  hint="a WiGLE CSV has a header MAC,SSID,AuthMode,FirstSeen,Channel,...,RSSI,...")
    i_mac, i_time, i_rssi = col["mac"], col["firstseen"], col["rssi"]
    i_freq, i_chan, i_type = col.get("frequency"), col.get("channel"), col.get("type")
    width = max(v for v in (i_mac, i_time, i_rssi, i_freq, i_chan, i_type) if v is not None) + 1
    scans: dict[int, tuple[int, list[Reading]]] = {}
    for no, row in csv_rows("".join(lines[start + 1:]), header_no):
        if isinstance(row, csv.Error):
            out.bad_row(no, csv_problem(row))
            continue
        out.tick(sum(map(len, row)) + len(row))
        if not row or not "".join(row).strip():
            continue
        if len(row) < width:
            out.bad_row(no, f"{len(row)} fields, the header has {len(header)}")
            continue
        if i_type is not None and row[i_type].strip().upper() != "WIFI":
            continue  # Bluetooth and cell rows share the file
        mac, rssi_text = row[i_mac].strip(), row[i_rssi].strip()
        if not BSSID_RE.fullmatch(mac):
            out.bad_row(no, f"MAC {clip(mac, quote=True)} is not a BSSID such as 5c:c0:a0:c0:15:12")
            continue
        rssi = _float(rssi_text)
        if rssi is None:
            out.bad_row(no, f"RSSI {clip(rssi_text, quote=True)} is not a finite number of dBm")
            continue
        if problem := rssi_problem(rssi):
            out.bad_row(no, f"RSSI {problem}")
            continue
        t = wigle_time_ns(row[i_time])
        if t is None:
            seen = clip(row[i_time].strip(), quote=True)
            out.bad_row(no, f"FirstSeen {seen} is not a time such as 2025-07-31 05:48:27")
            continue
        freq = _float(row[i_freq]) if i_freq is not None else None
        if freq is not None and not freq:
            freq = None
        if freq is None and i_chan is not None:
            freq = _channel_freq(row[i_chan].strip())
        problem = _freq_problem(freq)
        if problem:
            out.bad_row(no, f"Frequency {problem}")
            continue
        scans.setdefault(t, (no, []))[1].append((mac, rssi, freq))
    for t, (no, readings) in sorted(scans.items()):
        out.add_scan(t, no, readings)


def _float(text: str) -> float | None:
    try:
        value = float(text)
    except ValueError:
        return None
    return value if math.isfinite(value) else None


# -- iw ---------------------------------------------------------------------------------------------


def _parse_iw(text: str, out: _Builder, scan_time: int | None) -> None:
    lines = text.splitlines()
    state = _IwState(out, scan_time, marked=any(_IW_TIME.fullmatch(s) for s in lines))
    for no, line in enumerate(lines, 1):
        out.tick(len(line) + 1)
        if (m := _IW_TIME.fullmatch(line)) is not None:
            state.start_scan(no, m.group(1), m.group(2))
        elif (m := _IW_BSS.match(line)) is not None:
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

    def read(self, line: str, no: int, out: _Builder) -> None:
        if (m := _IW_SIGNAL.match(line)) is not None:
            value, unit = _float(m.group(1)), m.group(2)
            if value is None or unit != "dBm":
                what = "in dBm" if unit != "dBm" else "a finite number of dBm"
                out.bad_row(no, f"signal {clip((m.group(1) + ' ' + unit).strip(), quote=True)} is not {what}")
                self.bad = True
            elif problem := rssi_problem(value):
                out.bad_row(no, f"signal {problem}")
                self.bad = True
            self.signal = value
        elif (m := _IW_FREQ.match(line)) is not None:
            freq = _float(m.group(1))
            problem = (_freq_problem(freq) if freq is not None
                       else f"{clip(m.group(1), quote=True)} is not a number of MHz")
            if problem:
                out.bad_row(no, f"freq {problem}")
                self.bad = True
            self.freq = freq
        elif (m := _IW_LAST_SEEN.match(line)) is not None:
            self.last_seen_ms = int(m.group(1))


class _IwState:
    """The scan being filled: a timestamp line starts one; blocks before the first use ``scan_time_ns``."""

    def __init__(self, out: _Builder, scan_time: int | None, *, marked: bool) -> None:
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


def time_ns_of(text: str) -> int | None:
    """A whole number of nanoseconds in [0, MAX_TIME_NS), or None."""
    try:
        t = int(text.strip())
    except ValueError:
        return None
    return t if 0 <= t < MAX_TIME_NS else None


def seconds_to_ns(text: str) -> int | None:
    """Exact nanoseconds of a decimal time in seconds, or None outside [0, MAX_TIME_NS).

    Decimal keeps the digits a float would round (a float holds Unix times to 0.2 us).

    Examples
    --------
    >>> seconds_to_ns("1753940907.534356992"), seconds_to_ns("1.5e3"), seconds_to_ns("nan"), seconds_to_ns("-1")
    (1753940907534356992, 1500000000000, None, None)
    """
    try:
        d = Decimal(text.strip())
    except InvalidOperation:
        return None
    if not d.is_finite() or not 0 <= d < Decimal(MAX_TIME_NS) / 10**9:
        return None
    return int((d * 10**9).to_integral_value(ROUND_HALF_EVEN))
