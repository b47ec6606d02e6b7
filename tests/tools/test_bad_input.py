"""Maps with one bad value: every command says so in one line, with a documented exit code, and never prints NaN."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from typer.testing import CliRunner, Result

from osmag_wifi_spec.tools.main import app

ROOT_LINE = "<node id='-1' action='modify' lat='31.175' lon='121.595'>"
FINGERPRINT_80 = "<node id='-80' action='modify' lat='31.17509019371'"
AP_77 = "<node id='-77' action='modify' lat='31.17509199758'"


def edited(samples: Path, tmp_path: Path, old: str, new: str, name: str = "bad.osm") -> Path:
    """The sample building with one piece of text replaced."""
    text = (samples / "building.osm").read_text(encoding="utf-8")
    assert text.count(old) == 1, old
    path = tmp_path / name
    path.write_text(text.replace(old, new), encoding="utf-8")
    return path


def run(runner: CliRunner, *args: str | Path) -> Result:
    return runner.invoke(app, [str(a) for a in args])


def assert_one_error_line(result: Result, code: int, *words: str) -> None:
    assert result.exit_code == code, result.output
    assert "Traceback" not in result.output and result.stderr.count("\n") == 1, result.stderr
    assert result.stderr.startswith("Error: "), result.stderr
    for w in words:
        assert w in result.stderr, (w, result.stderr)


def assert_no_nan(text: str) -> None:
    """No NaN or infinity in what a command computed (stdout, files written)."""
    assert not re.search(r"\bnan\b|\binf\b|Infinity", text, re.I), text


@pytest.mark.parametrize(("tag", "value", "words"), [
    ("osmAG:WiFi:model:n' v='2.5'", "1e308", "osmAG:WiFi:model:n=1e308 is outside 0.5..10"),
    ("osmAG:WiFi:model:RSSI0' v='-30'", "1e308", "osmAG:WiFi:model:RSSI0=1e308 is outside -150..50"),
    ("osmAG:WiFi:model:n' v='2.5'", "nan", "osmAG:WiFi:model:n=nan is not a finite number"),
])
def test_a_model_value_out_of_range_is_refused_by_every_command(samples: Path, runner: CliRunner, tmp_path: Path,
                                                                 tag: str, value: str, words: str) -> None:
    key = tag.split("'")[0]
    bad = edited(samples, tmp_path, tag, f"{key}' v='{value}'")
    where = f"Error: {bad}:3: root node tag {words}"
    for args in (["localize-scan", samples / "scan.json", "--map", bad, "--osm", tmp_path / "fix.osm"],
                 ["localize-scan", samples / "scan.json", "--map", bad, "--format", "json"],
                 ["evaluate", "--map", bad, "--test", samples / "building.osm"],
                 ["localize-aps", bad, "-o", tmp_path / "aps.osm"],
                 ["calibrate", bad, "--scans", samples / "building.osm", "-o", tmp_path / "cal.osm"]):
        result = run(runner, *args)
        assert_one_error_line(result, 2, where)
        assert_no_nan(result.stdout)
    assert not (tmp_path / "fix.osm").exists() and not (tmp_path / "cal.osm").exists()
    report = json.loads(run(runner, "validate", bad, "--format", "json").stdout)
    assert [f["code"] for f in report["files"][0]["findings"]] == ["MODEL_INVALID"]
