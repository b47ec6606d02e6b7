"""WiGLE CSV (``WigleWifi-1.4`` / ``1.6``).

Columns are found by name; only ``Type=WIFI`` rows are kept, and rows with the
same ``FirstSeen`` form one scan.  ``FirstSeen`` is read as UTC; without a
``Frequency`` column (v1.4) the frequency comes from ``Channel``.
"""

from __future__ import annotations

import calendar
import csv
import re

from osmag_wifi_spec.errors import OsmAgParseError, clip
from osmag_wifi_spec.io.scans.log import Reading, ScanBuilder
from osmag_wifi_spec.io.scans.text import csv_header, csv_problem, csv_rows
from osmag_wifi_spec.io.scans.values import BSSID_RE, finite_float, freq_value_problem, rssi_problem
from osmag_wifi_spec.spec.bands import channel_table

_WIGLE_TIME = re.compile(r"(\d{4})-(\d{1,2})-(\d{1,2})[ T](\d{1,2}):(\d{2}):(\d{2})(?:\.(\d{1,9}))?")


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


def parse(text: str, out: ScanBuilder, _scan_time: int | None) -> None:
    """Fill ``out`` with the scans of WiGLE CSV ``text``: one per ``FirstSeen``, in time order."""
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
        rssi = finite_float(rssi_text)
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
        freq = finite_float(row[i_freq]) if i_freq is not None else None
        if freq is not None and not freq:
            freq = None
        if freq is None and i_chan is not None:
            freq = _channel_freq(row[i_chan].strip())
        problem = freq_value_problem(freq)
        if problem:
            out.bad_row(no, f"Frequency {problem}")
            continue
        scans.setdefault(t, (no, []))[1].append((mac, rssi, freq))
    for t, (no, readings) in sorted(scans.items()):
        out.add_scan(t, no, readings)
