"""``osmag-tool validate``: output formats, exit codes, bad input."""

from __future__ import annotations

import json
from pathlib import Path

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
    assert set(finding) == {"code", "severity", "element", "line", "message", "hint"}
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
    original = Path.read_bytes

    def deny(self: Path) -> bytes:
        if self.name == "building.osm":
            raise PermissionError(13, "Permission denied")
        return original(self)

    monkeypatch.setattr(Path, "read_bytes", deny)
    result = runner.invoke(app, ["validate", str(samples / "building.osm")])
    assert result.exit_code == 2
    assert result.stderr.strip() == f"Error: {samples / 'building.osm'}: cannot read: Permission denied"
