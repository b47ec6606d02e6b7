"""Survey scan files: JSON lines, WiGLE CSV and iw text; nmcli refused; bad rows with their line."""

from __future__ import annotations

import datetime as dt
import json
import math
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from osmag_wifi_spec.errors import OsmAgFileError, OsmAgParseError
from osmag_wifi_spec.io.scans import (
    IW_STALE_MS,
    MAX_TIME_NS,
    NoRowsError,
    ScanFormat,
    read_scans,
    wigle_time_ns,
)

A, B, C = "5c:c0:a0:c0:15:10", "5c:c0:a0:c0:15:12", "98:3f:60:34:fd:05"
T0 = 1_753_940_907_534_356_992


def _file(tmp_path: Path, text: str, name: str = "scans.txt") -> Path:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def _jsonl(*scans: dict[str, object]) -> str:
    return "".join(json.dumps(s) + "\n" for s in scans)


def _scan(t: int, *readings: tuple[str, float, int | None]) -> dict[str, object]:
    return {"timestamp_ns": t, "readings": [{"bssid": b, "rssi": r, **({} if f is None else {"freq": f})}
                                            for b, r, f in readings]}


# -- JSON lines ------------------------------------------------------------------------------------


def test_jsonl_scans_keep_times_readings_and_order(tmp_path: Path) -> None:
    text = _jsonl(_scan(T0, (A.upper(), -50.5, 5180), (B.replace(":", "-"), -61, None)),
                  _scan(T0 + 2 * 10**9, (C, -70, 2412))) + "\n"
    log = read_scans(_file(tmp_path, text))
    assert log.format is ScanFormat.jsonl
    assert log.time_ns.tolist() == [T0, T0 + 2 * 10**9] and log.line.tolist() == [1, 2]
    assert log.readings(0) == [(A, -50.5, 5180.0), (B, -61.0, None)]
    assert log.readings(1) == [(C, -70.0, 2412.0)]
    assert log.bad_rows == ()


@pytest.mark.parametrize(
    ("line", "words"),
    [
        ('{"timestamp_ns": 1, "readings": [', "malformed JSON"),
        (json.dumps({"readings": [{"bssid": A, "rssi": -50}]}), "no timestamp_ns"),
        (json.dumps({"timestamp_ns": 1.5, "readings": [{"bssid": A, "rssi": -50}]}), "not a Unix time in nanoseconds"),
        (json.dumps({"timestamp_ns": -3, "readings": [{"bssid": A, "rssi": -50}]}), "not a Unix time in nanoseconds"),
        (json.dumps({"timestamp_ns": 2**63, "readings": [{"bssid": A, "rssi": -50}]}), "not a Unix time"),
        (json.dumps(_scan(1, ("zz:zz", -50, None))), "readings[0].bssid 'zz:zz' is not a BSSID"),
        (json.dumps(_scan(1, (A, -50, None))).replace("-50", '"-50"'), "readings[0].rssi '-50' is not a finite"),
        (json.dumps(_scan(1, (A, -50, None))).replace("-50", "NaN"), "NaN is not a number JSON allows"),
        (json.dumps(_scan(1, (A, -50, 5180), (B, -50, None))).replace("5180", "5180.5"),
         "readings[0].freq 5180.5 is not a whole number"),
        (json.dumps(_scan(1, (A, -50, 900))), "900 MHz is outside"),
        (json.dumps({"timestamp_ns": 1, "readings": []}), "no readings"),
        ("[1, 2]", "a line must be a JSON object"),
        (json.dumps({**_scan(1, (A, -50, None)), "scans": [_scan(2, (B, -60, None))]}),
         "a line is one scan: give its readings list, not scans"),
        ('{"timestamp_ns": 1' + "0" * 70 + ', "readings": []}', "is an integer of 71 digits"),
    ],
)
def test_jsonl_bad_rows_are_skipped_with_their_line(tmp_path: Path, line: str, words: str) -> None:
    text = _jsonl(_scan(T0, (A, -50, 5180))) + line + "\n" + _jsonl(_scan(T0 + 1, (B, -60, 5180)))
    path = _file(tmp_path, text)
    log = read_scans(path)
    assert len(log) == 2, "the good rows around the bad one are read"
    (bad,) = log.bad_rows
    assert bad.line == 2 and words in bad.message, bad
    assert str(bad).startswith(f"{path}:2: ")
    with pytest.raises(OsmAgParseError) as info:
        read_scans(path, strict=True)
    assert info.value.line == 2 and words in info.value.message
    assert str(info.value).startswith(f"{path}:2: ") and info.value.param == "strict", "the CLI names its flag"


def test_progress_reaches_the_file_size(tmp_path: Path) -> None:
    text = _jsonl(*(_scan(T0 + i, (A, -50, 5180)) for i in range(3000)))
    steps: list[int] = []
    read_scans(_file(tmp_path, text), progress=steps.append)
    assert len(steps) > 1 and sum(steps) == len(text)


def test_a_file_of_bad_rows_is_an_error_naming_the_first(tmp_path: Path) -> None:
    with pytest.raises(NoRowsError, match="no scan could be read: 2 bad rows skipped, the first at line 1: "
                                          "the scan has no readings list") as info:
        read_scans(_file(tmp_path, '{"timestamp_ns": 1}\n{"timestamp_ns": 2}\n'))
    assert [r.line for r in info.value.bad_rows] == [1, 2]


def test_a_localize_scan_file_is_not_a_survey(tmp_path: Path, samples: Path) -> None:
    with pytest.raises(OsmAgParseError, match="single scan for localize-scan") as info:
        read_scans(samples / "scan.json")
    assert "one scan per line" in str(info.value)


def test_jsonl_readings_no_receiver_gives_are_dropped_and_the_scan_kept(tmp_path: Path) -> None:
    # What validate would report on the output (RSSI_OUT_OF_RANGE, FREQ_NOT_CHANNEL) never gets there.
    text = _jsonl(_scan(T0, (A, 500, 5180), (B, -50, 5181), (C, -60, 2412)), _scan(T0 + 1, (A, -121, None)))
    path = _file(tmp_path, text)
    log = read_scans(path)
    assert len(log) == 1 and log.readings(0) == [(C, -60.0, 2412.0)]
    assert [(str(r), r.skipped) for r in log.bad_rows] == [
        (f"{path}:1: readings[0].rssi 500 dBm is outside -120..0 dBm, the range of a received WiFi signal", "reading"),
        (f"{path}:1: readings[1].freq 5181 MHz is not a WiFi channel's centre frequency (2412, 5180, ...)",
         "reading"),
        (f"{path}:2: readings[0].rssi -121 dBm is outside -120..0 dBm, the range of a received WiFi signal",
         "reading")]
    with pytest.raises(OsmAgParseError, match=r"readings\[0\]\.rssi 500 dBm is outside") as info:
        read_scans(path, strict=True)
    assert str(info.value).startswith(f"{path}:1: ") and info.value.param == "strict", "the CLI names its flag"


def test_wigle_and_iw_rows_no_receiver_gives_are_bad_rows(tmp_path: Path) -> None:
    wigle = WIGLE_16 + f"{A},Lab,[ESS],2025-07-31 05:49:00,36,5181,-51,0,0,0,0,,,WIFI\n" \
                       f"{A},Lab,[ESS],2025-07-31 05:49:00,36,5180,12,0,0,0,0,,,WIFI\n"
    log = read_scans(_file(tmp_path, wigle, "w.csv"))
    assert [(r.line, r.message) for r in log.bad_rows] == [
        (7, "Frequency 5181 MHz is not a WiFi channel's centre frequency (2412, 5180, ...)"),
        (8, "RSSI 12 dBm is outside -120..0 dBm, the range of a received WiFi signal")]
    iw = f"# timestamp_ns: {T0}\n" + _bss(A, "5180", "500.00") + _bss(B, "5181", "-50.00") + _bss(C, "2412", "-60.00")
    log = read_scans(_file(tmp_path, iw, "iw.txt"))
    assert [(r.line, r.message) for r in log.bad_rows] == [
        (7, "signal 500 dBm is outside -120..0 dBm, the range of a received WiFi signal"),
        (14, "freq 5181 MHz is not a WiFi channel's centre frequency (2412, 5180, ...)")]
    assert log.readings(0) == [(C, -60.0, 2412.0)]


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(
    st.integers(0, MAX_TIME_NS - 1),
    st.lists(st.tuples(st.sampled_from([A, B, C, A.upper()]), st.floats(-110, -10, allow_nan=False),
                       st.sampled_from([None, 2412, 5180, 5745, 6115])), min_size=1, max_size=6),
), min_size=1, max_size=8))
def test_jsonl_round_trip(tmp_path_factory: pytest.TempPathFactory,
                          scans: list[tuple[int, list[tuple[str, float, int | None]]]]) -> None:
    path = tmp_path_factory.mktemp("jsonl") / "scans.jsonl"
    path.write_text(_jsonl(*(_scan(t, *rs) for t, rs in scans)))
    log = read_scans(path)
    assert log.time_ns.tolist() == [t for t, _ in scans]
    for i, (_, rs) in enumerate(scans):
        assert log.readings(i) == [(b.lower(), r, None if f is None else float(f)) for b, r, f in rs]


# -- WiGLE -------------------------------------------------------------------------------------------

WIGLE_16 = (
    "WigleWifi-1.6,appRelease=2.70,model=Pixel 7,release=14,device=panther,display=x,board=x,brand=google,"
    "star=Sol,body=3,subBody=0\n"
    "MAC,SSID,AuthMode,FirstSeen,Channel,Frequency,RSSI,CurrentLatitude,CurrentLongitude,AltitudeMeters,"
    "AccuracyMeters,RCOIs,MfgrId,Type\n"
    f'{A},"Lab, 5G",[WPA2-PSK-CCMP][ESS],2025-07-31 05:48:27,36,5180,-51,31.1795,121.5914,20,3,,,WIFI\n'
    f"{B},Lab,[WPA2-PSK-CCMP][ESS],2025-07-31 05:48:27,36,5180,-55,31.1795,121.5914,20,3,,,WIFI\n"
    "11:22:33:44:55:66,Headphones,Misc [LE],2025-07-31 05:48:27,0,0,-80,31.1795,121.5914,20,3,,,BLE\n"
    f"{C},,[ESS],2025-07-31 05:48:30,1,2412,-70,31.1795,121.5914,20,3,,,WIFI\n"
)


def test_wigle_rows_with_one_first_seen_form_one_scan(tmp_path: Path) -> None:
    log = read_scans(_file(tmp_path, WIGLE_16, "wigle.csv"))
    assert log.format is ScanFormat.wigle
    t = int(dt.datetime(2025, 7, 31, 5, 48, 27, tzinfo=dt.UTC).timestamp()) * 10**9
    assert log.time_ns.tolist() == [t, t + 3 * 10**9]
    assert log.readings(0) == [(A, -51.0, 5180.0), (B, -55.0, 5180.0)], "the BLE row is left out"
    assert log.readings(1) == [(C, -70.0, 2412.0)]
    assert log.line.tolist() == [3, 6]


def test_wigle_columns_are_found_by_name(tmp_path: Path) -> None:
    # v1.4 has no Frequency column: the channel gives it.
    v14 = ("WigleWifi-1.4,appRelease=1.0\n"
           "MAC,SSID,AuthMode,FirstSeen,Channel,RSSI,CurrentLatitude,CurrentLongitude,AltitudeMeters,"
           "AccuracyMeters,Type\n"
           f"{A},Lab,[WPA2],2025-7-31 5:48:27,36,-51,31.1,121.5,20,3,WIFI\n"
           f"{B},Lab,[WPA2],2025-7-31 5:48:27,6,-61,31.1,121.5,20,3,WIFI\n")
    log = read_scans(_file(tmp_path, v14, "v14.csv"))
    assert log.readings(0) == [(A, -51.0, 5180.0), (B, -61.0, 2437.0)]
    shuffled = "WigleWifi-1.6,x\nType,RSSI,MAC,FirstSeen,Frequency\n" f"WIFI,-48,{A},2025-07-31 05:48:27,5745\n"
    assert read_scans(_file(tmp_path, shuffled, "shuffled.csv")).readings(0) == [(A, -48.0, 5745.0)]


def test_wigle_bad_rows_and_missing_columns(tmp_path: Path) -> None:
    text = WIGLE_16 + f"{A},Lab,[ESS],31/07/2025 05:48,36,5180,-51,0,0,0,0,,,WIFI\n" \
                      f"nope,Lab,[ESS],2025-07-31 05:49:00,36,5180,-51,0,0,0,0,,,WIFI\n" \
                      f"{A},Lab,[ESS],2025-07-31 05:49:00,36,5180,loud,0,0,0,0,,,WIFI\n"
    log = read_scans(_file(tmp_path, text, "w.csv"))
    assert [(r.line, r.message.split(" ")[0]) for r in log.bad_rows] == [(7, "FirstSeen"), (8, "MAC"), (9, "RSSI")]
    assert len(log) == 2
    no_rssi = "WigleWifi-1.6,x\nMAC,SSID,FirstSeen,Type\n"
    with pytest.raises(OsmAgParseError, match="the WiGLE header has no RSSI column") as info:
        read_scans(_file(tmp_path, no_rssi, "h.csv"))
    assert info.value.line == 2


@given(st.datetimes(min_value=dt.datetime(1971, 1, 1), max_value=dt.datetime(2200, 1, 1)))
def test_wigle_first_seen_is_utc(when: dt.datetime) -> None:
    text = when.strftime("%Y-%m-%d %H:%M:%S")
    expected = int(when.replace(microsecond=0, tzinfo=dt.UTC).timestamp()) * 10**9
    assert wigle_time_ns(text) == expected


# -- iw ----------------------------------------------------------------------------------------------


def _bss(mac: str, freq: str, signal: str, last_seen_ms: int | None = 120) -> str:
    seen = f"\tlast seen: {last_seen_ms} ms ago\n" if last_seen_ms is not None else ""
    return (f"BSS {mac}(on wlp2s0)\n\tTSF: 1234567 usec (0d, 00:00:01)\n\tfreq: {freq}\n"
            f"\tbeacon interval: 100 TUs\n\tcapability: ESS Privacy (0x0411)\n\tsignal: {signal} dBm\n"
            f"{seen}\tSSID: lab\n\tBSS Load:\n\t\t * station count: 3\n")


def test_iw_dumps_are_timed_by_their_timestamp_lines(tmp_path: Path) -> None:
    text = (f"# timestamp_ns: {T0}\n" + _bss(A, "5180", "-51.00") + _bss(B, "2412.0", "-66.00", None)
            + _bss(C, "5745", "-80.00", IW_STALE_MS + 1)
            + "# t: 1753940911.25\n" + _bss(A, "5180", "-53.00"))
    log = read_scans(_file(tmp_path, text))
    assert log.format is ScanFormat.iw
    assert log.time_ns.tolist() == [T0, 1_753_940_911_250_000_000]
    assert log.readings(0) == [(A, -51.0, 5180.0), (B, -66.0, 2412.0)]
    assert log.readings(1) == [(A, -53.0, 5180.0)]
    assert log.stale == 1, "a BSS last seen long ago is the driver's cache, not this scan"


def test_an_iw_dump_without_time_needs_scan_time(tmp_path: Path) -> None:
    path = _file(tmp_path, _bss(A, "5180", "-51.00") + _bss(B, "5180", "-60.00"))
    with pytest.raises(OsmAgParseError, match="the iw scan has no time") as info:
        read_scans(path)
    assert info.value.param == "scan_time_ns" and "pass scan_time_ns, or" in str(info.value)
    log = read_scans(path, scan_time_ns=T0)
    assert log.time_ns.tolist() == [T0] and len(log.readings(0)) == 2


def test_iw_bad_blocks(tmp_path: Path) -> None:
    no_signal = f"BSS {B}(on wlan0)\n\tfreq: 5180\n"
    quality = f"BSS {C}(on wlan0)\n\tfreq: 5180\n\tsignal: 60/100\n"  # some drivers report no dBm
    text = f"# timestamp_ns: {T0}\n" + _bss(A, "5180", "-51.00") + no_signal + quality
    log = read_scans(_file(tmp_path, text))
    assert [(r.line, r.message) for r in log.bad_rows] == [
        (12, f"BSS {B} has no signal line"), (16, "signal '60/100' is not in dBm")]
    assert log.readings(0) == [(A, -51.0, 5180.0)]
    with pytest.raises(OsmAgParseError, match="has no signal line") as info:
        read_scans(_file(tmp_path, text), strict=True)
    assert info.value.line == 12


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.sampled_from([A, B, C]), st.sampled_from([*range(2412, 2473, 5), 2484]),
                          st.integers(-9500, -2000)),
                min_size=1, max_size=8))
def test_iw_round_trip(tmp_path_factory: pytest.TempPathFactory, bsss: list[tuple[str, int, int]]) -> None:
    text = f"# timestamp_ns: {T0}\n" + "".join(_bss(m, str(f), f"{s / 100:.2f}") for m, f, s in bsss)
    path = tmp_path_factory.mktemp("iw") / "scan.txt"
    path.write_text(text)
    assert read_scans(path).readings(0) == [(m, s / 100, float(f)) for m, f, s in bsss]


# -- what is refused -----------------------------------------------------------------------------------


@pytest.mark.parametrize("text", [
    "IN-USE  BSSID              SSID   MODE   CHAN  RATE        SIGNAL  BARS  SECURITY\n"
    f"*       {A.upper()}  Lab    Infra  36    540 Mbit/s  82      ▂▄▆█  WPA2\n",
    "BSSID              SIGNAL\n" f"{A.upper()}  82\n",
    A.upper().replace(":", "\\:") + ":82\n" + B.upper().replace(":", "\\:") + ":40\n",
])
def test_nmcli_output_is_refused_with_the_reason(tmp_path: Path, text: str) -> None:
    with pytest.raises(OsmAgParseError) as info:
        read_scans(_file(tmp_path, text))
    message = str(info.value)
    assert "nmcli" in message and "0-100" in message and "iw dev <if> scan" in message
    assert info.value.line == 1


@pytest.mark.parametrize(("text", "words"), [
    ("", "the scan file is empty"),
    ("\n  \n", "the scan file is empty"),
    ("hello world\n", "not a scan file import-fingerprints reads"),
])
def test_unreadable_scan_files(tmp_path: Path, text: str, words: str) -> None:
    with pytest.raises(OsmAgParseError, match=words):
        read_scans(_file(tmp_path, text))


def test_missing_and_binary_files(tmp_path: Path) -> None:
    with pytest.raises(OsmAgFileError, match="no such file"):
        read_scans(tmp_path / "nope.jsonl")
    binary = tmp_path / "b.bin"
    binary.write_bytes(b"\xff\xfe\x00\x81")
    with pytest.raises(OsmAgParseError, match="not UTF-8"):
        read_scans(binary)


def test_a_forced_format_is_used(tmp_path: Path) -> None:
    path = _file(tmp_path, _jsonl(_scan(T0, (A, -50, 5180))))
    with pytest.raises(OsmAgParseError, match="the WiGLE header has no MAC column"):
        read_scans(path, format=ScanFormat.wigle)
    assert math.isclose(read_scans(path, format=ScanFormat.jsonl).rssi[0], -50.0)
