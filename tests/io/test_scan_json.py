"""Scan files: the spec's two shapes, and one clear error for everything else."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from osmag_wifi_spec.errors import OsmAgFileError, OsmAgParseError
from osmag_wifi_spec.io.scan_json import read_scan_file


def _write(tmp_path: Path, doc: object | str) -> Path:
    p = tmp_path / "scan.json"
    p.write_text(doc if isinstance(doc, str) else json.dumps(doc))
    return p


def test_one_scan_and_several(tmp_path: Path) -> None:
    one = read_scan_file(_write(tmp_path, {"readings": [{"bssid": "AA-BB-CC-DD-EE-FF", "rssi": -50.5, "freq": 5180}]}))
    assert one[0].readings == (("aa:bb:cc:dd:ee:ff", -50.5, 5180.0),)
    many = read_scan_file(_write(tmp_path, {"scans": [{"readings": [{"bssid": "aa:bb:cc:dd:ee:ff", "rssi": -50}],
                                                       "timestamp_ns": 5}] * 3}))
    assert len(many) == 3 and many[0].timestamp_ns == 5 and many[0].readings[0][2] is None


@pytest.mark.parametrize(
    ("doc", "message"),
    [
        ('{"readings": [', "malformed JSON"),
        ({"readings": [{"bssid": "zz", "rssi": -50}]}, "readings[0].bssid"),
        ({"scans": [{"readings": [{"bssid": "aa:bb:cc:dd:ee:ff", "rssi": "x"}]}]}, "scans[0].readings[0].rssi"),
        ({"readings": []}, "no readings"),
        ({"foo": 1}, "neither a readings list nor scans"),
        ({"readings": [{"bssid": "aa:bb:cc:dd:ee:ff", "rssi": -50}], "scans": [{"readings": []}]},
         "both a readings list and scans"),
        ([1, 2], "JSON object"),
        ({"scans": "x"}, "scans: 'x' is not of type"),
        ('{"readings": [{"bssid": "aa:bb:cc:dd:ee:ff", "rssi": NaN}]}', "NaN is not a number JSON allows"),
        ('{"readings": [{"bssid": "aa:bb:cc:dd:ee:ff", "rssi": -1e400}]}', "-1e400 is not a finite number"),
        ("[" * 100_000, "nested too deeply"),
    ],
)
def test_bad_scans(tmp_path: Path, doc: object, message: str) -> None:
    with pytest.raises(OsmAgParseError, match=message.replace("[", r"\[")) as info:
        read_scan_file(_write(tmp_path, doc))
    assert str(info.value).startswith(str(tmp_path / "scan.json"))


def test_malformed_json_has_line_and_column(tmp_path: Path) -> None:
    with pytest.raises(OsmAgParseError) as info:
        read_scan_file(_write(tmp_path, '{\n  "readings": [\n    {"bssid": }\n  ]\n}'))
    assert (info.value.line, info.value.column) == (3, 15)


def test_oversized_file_is_refused(tmp_path: Path) -> None:
    big = tmp_path / "scan.json"
    big.write_text('{"readings": []}' + " " * 9_000_000)
    with pytest.raises(OsmAgParseError, match="too large for a scan file"):
        read_scan_file(big)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(OsmAgFileError, match="no such file"):
        read_scan_file(tmp_path / "nope.json")


def test_an_rssi_of_thousands_of_digits_is_one_short_line(tmp_path: Path) -> None:
    scan = tmp_path / "big.json"
    scan.write_text('{"readings": [{"bssid": "aa:bb:cc:dd:ee:ff", "rssi": -' + "9" * 5000 + "}]}")
    with pytest.raises(OsmAgParseError) as info:
        read_scan_file(scan)
    assert "is an integer of 5,000 digits, too long for any value here" in str(info.value)
    assert len(str(info.value)) < 300
