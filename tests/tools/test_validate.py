"""``osmag-tool validate``: output formats, exit codes, bad input."""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path

import jsonschema
from typer.testing import CliRunner

from osmag_wifi_spec.tools.main import app
from tests.mapkit import two_rooms


def test_clean_map_exits_0_with_a_summary(samples: Path, runner: CliRunner) -> None:
    result = runner.invoke(app, ["validate", str(samples / "building.osm")])
    assert result.exit_code == 0, result.output
    assert result.stdout.strip().endswith("Checked 1 file: 0 errors, 0 warnings, 0 info.")


def test_errors_exit_1_one_line_each_with_file_and_line(samples: Path, runner: CliRunner) -> None:
    path = samples / "invalid" / "missing_parent.osm"
    result = runner.invoke(app, ["validate", str(path)])
    assert result.exit_code == 1
    lines = [line for line in result.stdout.splitlines() if "PARENT_MISSING" in line and "names no area" in line]
    assert len(lines) == 1
    assert lines[0].strip().startswith(f"{path}:") and "error PARENT_MISSING way/" in lines[0]
    assert "PARENT_MISSING (1): fix the name, or add the parent area" in result.stdout


def test_json_shape(samples: Path, runner: CliRunner) -> None:
    result = runner.invoke(app, ["validate", "--format", "json", str(samples / "invalid" / "rssi_out_of_range.osm"),
                                 str(samples / "building.osm")])
    assert result.exit_code == 1
    doc = json.loads(result.stdout)
    assert set(doc) == {"spec_version", "counts", "files"}
    bad, good = doc["files"]
    assert good["counts"] == {"error": 0, "warning": 0, "info": 0} and good["readable"] is True
    (finding,) = bad["findings"]
    assert set(finding) == {"code", "severity", "element", "line", "message", "hint", "lat", "lon"}
    assert 31.0 < finding["lat"] < 31.3 and 121.4 < finding["lon"] < 121.7  # the sample building, in Shanghai
    assert finding["code"] == "RSSI_OUT_OF_RANGE" and finding["element"].startswith("node/")
    assert isinstance(finding["line"], int) and doc["counts"]["error"] == 1


def test_strict_fails_on_warnings(samples: Path, runner: CliRunner) -> None:
    path = str(samples / "invalid" / "duplicate_way.osm")
    assert runner.invoke(app, ["validate", path]).exit_code == 0
    assert runner.invoke(app, ["validate", "--strict", path]).exit_code == 1


def test_ignore_codes(samples: Path, runner: CliRunner) -> None:
    path = str(samples / "invalid" / "missing_parent.osm")
    assert runner.invoke(app, ["validate", "--ignore", "PARENT_MISSING", path]).exit_code == 0
    bad = runner.invoke(app, ["validate", "--ignore", "NOT_A_CODE", path])
    assert bad.exit_code == 2 and "NOT_A_CODE" in bad.output


def test_missing_file_exits_2_without_traceback(tmp_path: Path, samples: Path, runner: CliRunner) -> None:
    missing = tmp_path / "nope.osm"
    result = runner.invoke(app, ["validate", str(samples / "building.osm"), str(missing)])
    assert result.exit_code == 2
    assert result.stderr.strip() == f"Error: {missing}: no such file (check the path)"
    assert "Checked 1 file: 0 errors, 0 warnings, 0 info; 1 unreadable." in result.stdout
    assert "Traceback" not in result.output


def test_malformed_xml_names_line_and_column(tmp_path: Path, runner: CliRunner) -> None:
    path = tmp_path / "broken.osm"
    path.write_text("<?xml version='1.0'?>\n<osm version='0.6'>\n  <node id='-1' lat='1' lon='2'\n</osm>\n")
    result = runner.invoke(app, ["validate", str(path)])
    assert result.exit_code == 2
    assert result.stderr.startswith(f"Error: {path}:4:1: malformed XML:")


def test_folder_and_pbf(tmp_path: Path, runner: CliRunner) -> None:
    assert "is a folder" in runner.invoke(app, ["validate", str(tmp_path)]).stderr
    path = two_rooms().write(tmp_path / "m.osm")
    import osmium

    with osmium.SimpleWriter(str(tmp_path / "m.osm.pbf")) as w:
        for obj in osmium.FileProcessor(str(path)):
            w.add(obj)
    result = runner.invoke(app, ["validate", str(tmp_path / "m.osm.pbf")])
    assert result.exit_code == 0, result.output


def test_unreadable_file_gets_one_error_line(samples: Path, runner: CliRunner, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    # Root reads any file, whatever its mode: refuse it as the system would anyone else, whichever way it is read.
    original_read, original_open = Path.read_bytes, Path.open

    def deny(self: Path) -> None:
        if self.name == "building.osm":
            raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(Path, "read_bytes", lambda self: deny(self) or original_read(self))
    monkeypatch.setattr(Path, "open", lambda self, *a, **k: deny(self) or original_open(self, *a, **k))
    result = runner.invoke(app, ["validate", str(samples / "building.osm")])
    assert result.exit_code == 2
    assert result.stderr.strip() == f"Error: {samples / 'building.osm'}: cannot read: Permission denied"


def test_ignore_and_select_take_comma_lists(samples: Path, runner: CliRunner) -> None:
    path = str(samples / "invalid" / "missing_parent.osm")
    assert runner.invoke(app, ["validate", "--ignore", "SIBLINGS_OVERLAP,PARENT_MISSING", path]).exit_code == 0
    only = runner.invoke(app, ["validate", "--select", "RSSI_INVALID, WAY_DUPLICATE", path])
    assert only.exit_code == 0 and "PARENT_MISSING" not in only.stdout
    assert runner.invoke(app, ["validate", "--select", "WAY_DUPLICATE", "--select", "PARENT_MISSING",
                               path]).exit_code == 1
    bad = runner.invoke(app, ["validate", "--select", "PARENT_MISSING,NOPE", path])
    assert bad.exit_code == 2 and "NOPE" in bad.output


def test_a_baseline_leaves_out_what_a_saved_report_has(tmp_path: Path, runner: CliRunner) -> None:
    kit = two_rooms()
    kit.area("X1", [(1, 1), (2, 1), (2, 2), (1, 2)], parent="Nowhere")
    path = kit.write(tmp_path / "m.osm")
    saved = tmp_path / "old.json"
    assert runner.invoke(app, ["validate", str(path), "-f", "json", "-o", str(saved)]).exit_code == 1
    again = runner.invoke(app, ["validate", str(path), "--baseline", str(saved)])
    assert again.exit_code == 0, again.output
    assert "1 finding of" in again.stdout and "0 errors" in again.stdout
    kit.area("X2", [(6, 1), (7, 1), (7, 2), (6, 2)], parent="Elsewhere")  # a new mistake
    kit.write(path)
    new = runner.invoke(app, ["validate", str(path), "--baseline", str(saved), "-f", "json"])
    assert new.exit_code == 1
    doc = json.loads(new.stdout)
    assert [f["message"] for f in doc["files"][0]["findings"]] == [
        "osmAG:parent='Elsewhere' of area X2 names no area"]
    assert doc["baseline"] == {"path": str(saved), "known": 1}
    schema = json.loads(resources.files("osmag_wifi_spec.spec").joinpath(
        "schemas/output/validate.schema.json").read_text("utf-8"))
    jsonschema.Draft202012Validator(schema).validate(doc)


def test_a_baseline_that_is_no_report_is_one_error_line(tmp_path: Path, runner: CliRunner) -> None:
    path = two_rooms().write(tmp_path / "m.osm")
    other = tmp_path / "other.json"
    other.write_text('{"files": [{"path": "m.osm"}]}')
    result = runner.invoke(app, ["validate", str(path), "--baseline", str(other)])
    assert result.exit_code == 2
    assert result.stderr.strip() == (f"Error: {other}: files[0] has no \"path\" and \"findings\" "
                                     "(give a report osmag-tool validate wrote as JSON)")


def test_geojson_places_each_finding_for_a_map_layer(tmp_path: Path, runner: CliRunner) -> None:
    kit = two_rooms()
    ap = kit.ap((30, 40), 1, {"5G": ["02:00:00:00:00:01"]})
    path = kit.write(tmp_path / "m.osm")
    out = tmp_path / "findings.geojson"
    result = runner.invoke(app, ["validate", str(path), "-f", "geojson", "-o", str(out)])
    assert result.exit_code == 0, result.output
    doc = json.loads(out.read_text())
    (feature,) = doc["features"]
    assert feature["geometry"]["type"] == "Point"
    lon, lat = feature["geometry"]["coordinates"]
    assert abs(lat - float(ap.attrs["lat"])) < 1e-7 and abs(lon - float(ap.attrs["lon"])) < 1e-7
    assert feature["properties"]["code"] == "AP_OUTSIDE_AREAS" and feature["properties"]["element"] == ap.ref
    assert feature["properties"]["findings"] == 1
    assert runner.invoke(app, ["validate", str(path), "-f", "geojson", "-o", str(out)]).exit_code == 2  # no overwrite


def test_josm_needs_a_geojson_file(tmp_path: Path, runner: CliRunner) -> None:
    path = two_rooms().write(tmp_path / "m.osm")
    result = runner.invoke(app, ["validate", str(path), "--josm"])
    assert result.exit_code == 2 and "FINDINGS.geojson" in result.output
    assert runner.invoke(app, ["validate", str(path), "--josm", "-f", "json", "-o",
                               str(tmp_path / "f.geojson")]).exit_code == 2


def test_geojson_gives_one_point_per_spot_as_josm_merges_them(tmp_path: Path, runner: CliRunner) -> None:
    kit = two_rooms()
    node = kit.node((3, 3), [("osmAG:node:type", "AP"), ("osmAG:WiFi:AP:level", "1"),
                             ("osmAG:WIFI:Frequency:2.4G", "2.4G"), ("osmAG:WiFi:BSSID:5G:0", "02:AB:00:00:00:01")],
                    shared=False)
    out = tmp_path / "findings.geojson"
    result = runner.invoke(app, ["validate", str(kit.write(tmp_path / "m.osm")), "-f", "geojson", "-o", str(out)])
    assert result.exit_code == 0, result.output
    (feature,) = json.loads(out.read_text())["features"]
    props = feature["properties"]
    assert props["findings"] == 2
    assert (props["code"], props["severity"], props["code:2"], props["severity:2"]) == (
        "KEY_DEPRECATED", "warning", "BSSID_CASE", "info")  # the worst first
    assert props["element"] == props["element:2"] == node.ref
    assert all(len(v) <= 255 for v in props.values() if isinstance(v, str))
