"""``osmag-tool compact`` and ``osmag-tool info`` on the sample and the real data."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.tools.main import app
from osmag_wifi_spec.validators import validate_path
from tests.mapkit import MapKit, two_rooms


def test_compact_drops_only_the_fingerprints(samples: Path, runner: CliRunner, tmp_path: Path) -> None:
    src, out = samples / "building.osm", tmp_path / "apmap.osm"
    result = runner.invoke(app, ["compact", str(src), "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert "removed 34 fingerprint nodes, kept 3 AP nodes" in result.output
    before, after = read_osm(src), read_osm(out)
    fingerprint = [el for el in before.elements() if el.get("osmAG:node:type") == "fingerprint"]
    assert len(fingerprint) == 34
    assert not [el for el in after.elements() if el.get("osmAG:node:type") == "fingerprint"]
    kept = [el for el in before.elements() if el.get("osmAG:node:type") != "fingerprint"]
    assert [el.raw for el in after.elements()] == [el.raw for el in kept]  # byte for byte, in order
    assert after.upload == before.upload
    root = next(el for el in after.elements("node") if el.get("name") == "root")
    assert any(k.startswith("osmAG:WiFi:model:") for k, _ in root.tags)
    assert not [f for f in validate_path(out).findings if f.severity.value == "error"]


def test_compact_json_and_overwrite(samples: Path, runner: CliRunner, tmp_path: Path) -> None:
    out = tmp_path / "apmap.osm"
    args = ["compact", str(samples / "building.osm"), "-o", str(out), "--format", "json"]
    first = runner.invoke(app, args)
    assert first.exit_code == 0, first.output
    report = json.loads(first.stdout)
    assert report["removed_fingerprints"] == 34 and report["bytes_after"] == out.stat().st_size
    assert report["ratio"] == pytest.approx(report["bytes_before"] / report["bytes_after"], abs=0.01)
    again = runner.invoke(app, args)
    assert again.exit_code == 2 and "--overwrite" in again.output
    missing = runner.invoke(app, ["compact", str(tmp_path / "nope.osm"), "-o", str(tmp_path / "x.osm")])
    assert missing.exit_code == 2 and "nope.osm: no such file" in missing.output
    assert not (tmp_path / "x.osm").exists()


def test_compact_keeps_a_fingerprint_a_way_uses(runner: CliRunner, tmp_path: Path) -> None:
    kit = two_rooms(MapKit())
    a = kit.fingerprint((1.0, 1.0), 1, [("aa:00:00:00:00:01", "-50", "5180")])
    kit.fingerprint((2.0, 1.0), 1, [("aa:00:00:00:00:01", "-52", "5180")])
    kit.doc.add("way", [("note", "uses a fingerprint node")], refs=[a.id, kit.node((9.0, 4.0)).id])
    src = kit.write(tmp_path / "map.osm")
    result = runner.invoke(app, ["compact", str(src), "-o", str(tmp_path / "out.osm")])
    assert result.exit_code == 0, result.output
    assert "removed 1 fingerprint nodes" in result.output and "1 fingerprints kept" in result.output
    assert read_osm(tmp_path / "out.osm").nodes.get(a.id) is not None


def test_info_text_and_json(samples: Path, runner: CliRunner) -> None:
    text = runner.invoke(app, ["info", str(samples / "building.osm")])
    assert text.exit_code == 0, text.output
    assert "2 levels" in text.output and "3 APs, 34 fingerprints" in text.output
    data = json.loads(runner.invoke(app, ["info", str(samples / "building.osm"), "-f", "json"]).stdout)
    assert [lv["level"] for lv in data["levels"]] == [1, 2]
    assert sum(lv["fingerprints"] for lv in data["levels"]) == data["fingerprints"] == 34
    assert sum(lv["access_points"] for lv in data["levels"]) == 3
    assert data["model"] is not None and data["model"]["method"]
    assert set(data["bssids_by_band"]) <= {"2G4", "5G", "6G", ""}
    assert 0 < data["wifi_share"] < 1
    assert data["wifi_bytes"] == data["fingerprint_bytes"] + data["ap_bytes"]


def test_info_without_model_or_root(runner: CliRunner, tmp_path: Path) -> None:
    kit = two_rooms(MapKit(root=False))
    src = kit.write(tmp_path / "bare.osm")
    result = runner.invoke(app, ["info", str(src)])
    assert result.exit_code == 0, result.output
    assert "no root node" in result.output and "no osmAG:WiFi:model:* tags" in result.output
    compacted = runner.invoke(app, ["compact", str(src), "-o", str(tmp_path / "ap.osm")])
    assert compacted.exit_code == 0 and "no root node (name=root), so localize-scan cannot use it" in compacted.output


@pytest.mark.realdata
def test_info_and_compact_on_real_data(real_data: Path, runner: CliRunner, tmp_path: Path) -> None:
    data = json.loads(runner.invoke(app, ["info", str(real_data / "FingerprintedAreas.osm"), "-f", "json"]).stdout)
    assert data["fingerprints"] == 66 and len(data["levels"]) == 3
    # The real scans report 21 BSSIDs on both bands.
    assert data["bssids"] == sum(data["bssids_by_band"].values()) - data["bssids_on_two_bands"]
    assert data["bssids_on_two_bands"] > 0
    result = runner.invoke(app, ["compact", str(real_data / "AP_MAP.osm"), "-o", str(tmp_path / "c.osm"),
                                 "-f", "json"])
    report = json.loads(result.stdout)
    assert report["access_points"] == 48 and report["removed_fingerprints"] == 0
    # Nothing to strip; the AP map holds WiFi data, so JOSM must not upload it.
    head = b'<osm version="0.6" generator="wifi_loc_ap_positioning">'
    assert (tmp_path / "c.osm").read_bytes() == (real_data / "AP_MAP.osm").read_bytes().replace(
        head, head[:-1] + b' upload="never">', 1)


def test_info_refuses_a_file_without_osmag(runner: CliRunner, osm_file) -> None:  # type: ignore[no-untyped-def]
    path = osm_file("  <node id='1' lat='31.0' lon='121.0'><tag k='amenity' v='bench' /></node>\n", root=False)
    result = runner.invoke(app, ["info", str(path)])
    assert result.exit_code == 2 and "not an osmAG map" in result.output
