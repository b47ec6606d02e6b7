"""``osmag-tool localize-scan`` and ``osmag-tool evaluate``."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.tools.main import app
from osmag_wifi_spec.validators import validate_path


def test_localize_scan_text_and_json(samples: Path, runner: CliRunner) -> None:
    args = ["localize-scan", str(samples / "scan.json"), "--map", str(samples / "building.osm")]
    text = runner.invoke(app, args)
    assert text.exit_code == 0, text.output
    assert text.stdout.startswith(f"{samples / 'scan.json'}: level 1 (") and "from 3 APs" in text.stdout
    out = runner.invoke(app, [*args, "--format", "json"])
    fix = json.loads(out.stdout)
    assert {"lat", "lon", "x", "y", "level", "sigma_m", "aps_used"} <= set(fix)
    # The sample scan was taken at x 26 m, y 10.5 m on level 1.
    assert fix["level"] == 1 and abs(fix["x"] - 26.0) < 3 and abs(fix["y"] - 10.5) < 3
    assert len(fix["aps_used"]) == 3


def test_localize_scan_writes_a_fix_node_for_josm(samples: Path, runner: CliRunner, tmp_path: Path) -> None:
    out = tmp_path / "fix.osm"
    args = ["localize-scan", str(samples / "scan.json"), "--map", str(samples / "building.osm"), "--osm", str(out)]
    assert runner.invoke(app, args).exit_code == 0
    doc = read_osm(out)
    assert doc.upload == "never"
    root, node = list(doc.elements("node"))
    assert root.get("name") == "root"
    assert node.id < 0 and node.get("osmAG:node:type") == "fix" and node.get("osmAG:WiFi:Fix:level") == "1"
    assert node.get("level") == "1"  # for JOSM's level filter
    again = runner.invoke(app, args)
    assert again.exit_code == 2 and again.stderr == f"Error: {out}: output file exists (pass --overwrite to replace it)\n"
    assert runner.invoke(app, [*args, "--overwrite"]).exit_code == 0


@pytest.mark.parametrize(
    ("scan", "exit_code", "words"),
    [
        ('{"readings": [{"bssid": "aa:bb:cc:dd:ee:ff", "rssi": -50, "freq": 5180}]}', 1, "none of the 1 BSSIDs"),
        ('{"readings": []}', 2, "no readings"),
        ('{"readings": [{"bssid": "aa:bb:cc:dd:ee:ff", "rssi": 50, "freq": 5180}]}', 1,
         "outside -120..0 dBm (a received WiFi signal lies between -120 and 0 dBm"),
        ('{"readings": [{"bssid": "aa:bb:cc:dd:ee:ff", "rssi": -50}, {"bssid": "aa:bb:cc:dd:ee:00", "rssi": 9}]}',
         1, "none of the 1 BSSIDs heard is an access point of the map, and 1 readings were dropped"),
        ("{", 2, "malformed JSON"),
    ],
)
def test_localize_scan_bad_input(samples: Path, runner: CliRunner, tmp_path: Path, scan: str, exit_code: int,
                                 words: str) -> None:
    path = tmp_path / "s.json"
    path.write_text(scan)
    result = runner.invoke(app, ["localize-scan", str(path), "--map", str(samples / "building.osm")])
    assert result.exit_code == exit_code, result.output
    assert result.stderr.startswith(f"Error: {path}:") and words in result.stderr and "Traceback" not in result.output
    assert result.stderr.count("\n") == 1


def test_localize_scan_map_problems(samples: Path, runner: CliRunner, tmp_path: Path) -> None:
    scan = str(samples / "scan.json")
    missing = runner.invoke(app, ["localize-scan", scan, "--map", str(tmp_path / "nope.osm")])
    assert missing.exit_code == 2 and "no such file" in missing.stderr
    no_aps = runner.invoke(app, ["localize-scan", scan, "--map", str(samples / "invalid" / "unknown_wifi_type.osm")])
    assert no_aps.exit_code == 0, "one AP left"
    base = tmp_path / "base.osm"
    doc = read_osm(samples / "building.osm")
    for el in list(doc.elements("node")):
        if el.get("osmAG:node:type") == "AP":
            doc.remove(el)
    doc.write(base)
    result = runner.invoke(app, ["localize-scan", scan, "--map", str(base)])
    assert result.exit_code == 2 and "no access point nodes" in result.stderr


def test_evaluate_json_keys(samples: Path, runner: CliRunner) -> None:
    result = runner.invoke(app, ["evaluate", "--map", str(samples / "building.osm"), "--test",
                                 str(samples / "building.osm"), "--format", "json"])
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    for key in ("n", "failed", "mean_m", "std_m", "rmse_m", "median_m", "p95_m", "max_m", "floor_accuracy"):
        assert key in doc
    assert doc["n"] == 34 and len(doc["points"]) == 34
    assert {"id", "error_m", "level_true", "level_est"} <= set(doc["points"][0])


def test_evaluate_text_and_centroid(samples: Path, runner: CliRunner) -> None:
    for method in ("ap", "centroid"):
        result = runner.invoke(app, ["evaluate", "-m", str(samples / "building.osm"), "-t",
                                     str(samples / "building.osm"), "--method", method])
        assert result.exit_code == 0, result.output
        assert "34 scans, 0 failed" in result.stdout and "floor" in result.stdout


def test_evaluate_needs_fingerprints(samples: Path, runner: CliRunner, tmp_path: Path) -> None:
    result = runner.invoke(app, ["evaluate", "-m", str(samples / "building.osm"), "-t",
                                 str(samples / "invalid" / "missing_parent.osm")])
    assert result.exit_code == 0
    bare = tmp_path / "bare.osm"
    doc = read_osm(samples / "building.osm")
    for el in list(doc.elements("node")):
        if el.get("osmAG:node:type") == "fingerprint":
            doc.remove(el)
    doc.write(bare)
    result = runner.invoke(app, ["evaluate", "-m", str(samples / "building.osm"), "-t", str(bare)])
    assert result.exit_code == 2 and "no fingerprint nodes" in result.stderr


def test_fix_file_validates(samples: Path, runner: CliRunner, tmp_path: Path) -> None:
    out = tmp_path / "fix.osm"
    runner.invoke(app, ["localize-scan", str(samples / "scan.json"), "--map", str(samples / "building.osm"),
                        "--osm", str(out)])
    assert validate_path(out).findings == []


def test_evaluate_warns_of_test_scans_without_a_level(samples: Path, runner: CliRunner, tmp_path: Path) -> None:
    doc = read_osm(samples / "building.osm")
    fp = next(n for n in doc.elements("node") if n.get("osmAG:node:type") == "fingerprint")
    fp.set_tag("osmAG:WiFi:Fingerprint:Floor", "5000")
    test = tmp_path / "test.osm"
    doc.write(test)
    result = runner.invoke(app, ["evaluate", "--map", str(samples / "building.osm"), "--test", str(test)])
    assert result.exit_code == 0, result.output
    assert f"1 test fingerprint(s) have no level tag within -999..999, such as node {fp.id}" in result.stderr
    assert "34 scans" in result.stdout, "it is still located: the level is the truth, not an input"


# -- many scans in one call ------------------------------------------------------------------------------

AP1, AP2, AP3 = "02:5a:00:00:01:10", "02:5a:00:00:02:10", "02:5a:00:00:03:10"


def _line(*readings: tuple[str, float, int], t: int | None = None) -> str:
    doc: dict[str, object] = {"readings": [{"bssid": b, "rssi": r, "freq": f} for b, r, f in readings]}
    if t is not None:
        doc = {"timestamp_ns": t, **doc}
    return json.dumps(doc) + "\n"


def _schema() -> Any:
    from tests.tools.test_json_output import _schema as schema

    return jsonschema.Draft202012Validator(schema("localize-scan"))


def test_json_lines_give_one_fix_per_scan(samples: Path, runner: CliRunner, tmp_path: Path) -> None:
    scans = tmp_path / "scans.jsonl"
    scans.write_text(_line((AP1, -40, 5180), t=5) + "\n" + _line((AP2, -40, 5745))
                     + _line(("aa:bb:cc:dd:ee:ff", -50, 5180)) + "not json\n" + _line((AP3, -41, 5220), t=9))
    result = runner.invoke(app, ["localize-scan", str(scans), "--map", str(samples / "building.osm"), "-f", "json"])
    assert result.exit_code == 1, "one scan heard no AP of the map"
    rows = [json.loads(line) for line in result.stdout.splitlines()]
    assert [r["line"] for r in rows] == [1, 3, 4, 6], "in file order, by line; the bad line skipped"
    assert [r.get("timestamp_ns") for r in rows] == [5, None, None, 9]
    assert "error" in rows[2] and "lat" not in rows[2] and "none of the 1 BSSIDs" in rows[2]["error"]
    aps = {ap.bssids["5G"][0]: ap for ap in OsmAgMap.from_document(read_osm(samples / "building.osm")).access_points}
    for r, bssid in zip([rows[0], rows[1], rows[3]], [AP1, AP2, AP3], strict=True):
        assert np.hypot(r["x"] - aps[bssid].x, r["y"] - aps[bssid].y) < 5.0, "a strong reading: near its AP"
    validator = _schema()
    assert all(validator.is_valid(r) for r in rows), [list(validator.iter_errors(r)) for r in rows]
    assert f"{scans}:5: malformed JSON" in result.stderr and f"{scans}:4: no fix: none of the 1" in result.stderr


def test_stdin_and_csv(samples: Path, runner: CliRunner) -> None:
    text = _line((AP1, -40, 5180), t=5) + _line((AP2, -40, 5745))
    result = runner.invoke(app, ["localize-scan", "-", "--map", str(samples / "building.osm"), "-f", "csv"],
                           input=text)
    assert result.exit_code == 0, result.output
    rows = list(csv.DictReader(io.StringIO(result.stdout)))
    assert [(r["scan"], r["line"], r["timestamp_ns"], r["error"]) for r in rows] == [
        ("<stdin>", "1", "5", ""), ("<stdin>", "2", "", "")]
    assert all(float(r["sigma_m"]) > 0 and r["level"] == "1" and r["aps_used"] for r in rows)
    text_out = runner.invoke(app, ["localize-scan", "-", "--map", str(samples / "building.osm")], input=text)
    assert text_out.stdout.startswith("<stdin>:1: level 1 (") and "\n<stdin>:2: level 1 (" in text_out.stdout
    one = runner.invoke(app, ["localize-scan", "-", "--map", str(samples / "building.osm"), "-f", "json"],
                        input=(samples / "scan.json").read_text())
    assert one.exit_code == 0 and json.loads(one.stdout)["scan"] == "-", "a single JSON object, as from a file"


def test_iw_and_wigle_files(samples: Path, runner: CliRunner, tmp_path: Path) -> None:
    iw = tmp_path / "scan.txt"
    iw.write_text("".join(f"BSS {b}(on wlan0)\n\tfreq: {f}\n\tsignal: {r}.00 dBm\n\tlast seen: 100 ms ago\n"
                          for b, r, f in ((AP1, -40, 5180), (AP2, -70, 5745))))
    wigle = tmp_path / "wigle.csv"
    wigle.write_text("WigleWifi-1.6,appRelease=2.70\nMAC,SSID,AuthMode,FirstSeen,Channel,Frequency,RSSI,Type\n"
                     f"{AP1},lab,[ESS],2025-07-31 05:48:27,36,5180,-40,WIFI\n"
                     f"{AP2},lab,[ESS],2025-07-31 05:48:27,149,5745,-70,WIFI\n"
                     f"{AP2},lab,[ESS],2025-07-31 05:48:40,149,5745,-40,WIFI\n")
    for path, n in ((iw, 1), (wigle, 2)):
        result = runner.invoke(app, ["localize-scan", str(path), "--map", str(samples / "building.osm"), "-f", "json"])
        assert result.exit_code == 0, result.output
        assert len(result.stdout.splitlines()) == n
    osm = tmp_path / "fixes.osm"
    runner.invoke(app, ["localize-scan", str(wigle), "--map", str(samples / "building.osm"), "--osm", str(osm)])
    assert sum(el.get("osmAG:node:type") == "fix" for el in read_osm(osm).elements("node")) == 2
    assert validate_path(osm).findings == []
