"""Survey scan files for ``import-fingerprints``: JSON lines, WiGLE CSV and ``iw`` scan text.

The format is detected from the content (:func:`detect_scan_format`, here); each has
its module, whose ``parse`` fills a :class:`~osmag_wifi_spec.io.scans.log.ScanBuilder`:

* **JSON lines** (:mod:`.jsonl`): one scan per line, ``{"timestamp_ns": N, "readings": [{"bssid", "rssi", "freq"}]}``
  (the spec's scan object with a Unix time in nanoseconds; ``freq`` optional);
* **WiGLE CSV** (:mod:`.wigle`) (``WigleWifi-1.4`` / ``1.6``): columns found by name; only ``Type=WIFI`` rows
  are kept, and rows with the same ``FirstSeen`` form one scan.  ``FirstSeen`` is read as UTC;
  without a ``Frequency`` column (v1.4) the frequency comes from ``Channel``;
* **iw** (:mod:`.iw`): the text ``iw dev <if> scan`` prints.  A line ``# timestamp_ns: N`` (or
  ``# t: SECONDS``) starts a new scan at that Unix time; the BSS blocks before the first such
  line form one scan at the ``scan_time_ns`` given by the caller.  Readings whose
  ``last seen`` is older than :data:`IW_STALE_MS` come from the driver's cache, not the
  scan, and are left out.

``nmcli`` output is recognised and refused: its ``SIGNAL`` is a 0-100 quality, not dBm.

Everything is returned as flat arrays (:class:`ScanLog`).  A row that cannot be read
becomes a :class:`BadRow` (file and line), or with ``strict`` an :class:`OsmAgParseError`.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path

from osmag_wifi_spec.defaults import ScanFormat
from osmag_wifi_spec.errors import FLAG, OsmAgParseError
from osmag_wifi_spec.io import json_text
from osmag_wifi_spec.io.scans import iw, jsonl, wigle
from osmag_wifi_spec.io.scans.log import (
    IW_STALE_MS,
    UNTIMED,
    BadRow,
    NoRowsError,
    Reading,
    ScanBuilder,
    ScanLog,
    Ticker,
    count_skipped,
)
from osmag_wifi_spec.io.scans.text import csv_header, csv_problem, csv_rows, read_text_file
from osmag_wifi_spec.io.scans.values import (
    BSSID_RE,
    FREQ_MAX_MHZ,
    FREQ_MIN_MHZ,
    MAX_TIME_NS,
    freq_problem,
    rssi_problem,
    seconds_to_ns,
    time_ns_of,
)
from osmag_wifi_spec.io.scans.wigle import wigle_time_ns

__all__ = [
    "BSSID_RE",
    "FREQ_MAX_MHZ",
    "FREQ_MIN_MHZ",
    "IW_STALE_MS",
    "MAX_TIME_NS",
    "UNTIMED",
    "BadRow",
    "NoRowsError",
    "Reading",
    "ScanFormat",
    "ScanLog",
    "Ticker",
    "count_skipped",
    "csv_header",
    "csv_problem",
    "csv_rows",
    "detect_scan_format",
    "freq_problem",
    "is_single_scan",
    "read_scans",
    "read_text_file",
    "rssi_problem",
    "seconds_to_ns",
    "time_ns_of",
    "wigle_time_ns",
]

#: Each format's parser: it fills a builder from the file's text (and, for iw, the time of unmarked blocks).
PARSERS: dict[ScanFormat, Callable[[str, ScanBuilder, int | None], None]] = {
    ScanFormat.jsonl: jsonl.parse, ScanFormat.wigle: wigle.parse, ScanFormat.iw: iw.parse,
}

_NMCLI_TERSE = re.compile(r"[0-9A-Fa-f]{2}(\\:[0-9A-Fa-f]{2}){5}")


def read_scans(path: str | Path, *, format: ScanFormat | None = None, scan_time_ns: int | None = None,
               strict: bool = False, progress: Callable[[int], None] | None = None, untimed: bool = False,
               text: str | None = None) -> ScanLog:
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
    untimed
        Accept scans without a time (they get :data:`UNTIMED`), as localization needs none;
        an iw dump without timestamp lines is then one scan.
    text
        The file's text, already read (standard input); ``path`` then only names it in messages.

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
    if text is None:
        text = read_text_file(p, "scan file")
    if not text.strip():
        raise OsmAgParseError("the scan file is empty", path=p, hint="give the scans of the survey")
    fmt = format or detect_scan_format(text, path=p)
    builder = ScanBuilder(p, fmt, strict, Ticker(progress), untimed=untimed)
    if untimed and scan_time_ns is None:
        scan_time_ns = UNTIMED
    PARSERS[fmt](text, builder, scan_time_ns)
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
    if any(iw.IW_BSS.match(s) or iw.IW_TIME.fullmatch(s) for _, s in lines):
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


def is_single_scan(text: str) -> bool:
    """Whether ``text`` is the one-scan JSON form (``{"readings": ...}`` or ``{"scans": ...}``), not JSON lines.

    A text starting with ``{`` whose first line is no JSON value of its own (a pretty-printed
    object, or a broken one) counts as the one-scan form too, so that its parser says what is wrong.
    """
    head = text.lstrip()
    if not head.startswith("{"):
        return False
    if _is_one_json_object(text):
        return True
    try:
        json_text.loads(head.split("\n", 1)[0])
    except ValueError:
        return True
    return False


def _is_one_json_object(text: str) -> bool:
    try:
        doc = json_text.loads(text)
    except ValueError:  # not one JSON document (JSON lines, or broken): not the single-scan form
        return False
    return isinstance(doc, dict) and ("scans" in doc or "timestamp_ns" not in doc)
