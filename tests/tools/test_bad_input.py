"""Maps with one bad value: every command says so in one line, with a documented exit code, and never prints NaN."""

from __future__ import annotations

import json
import re
from collections.abc import Callable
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


def findings(runner: CliRunner, path: Path) -> list[dict[str, object]]:
    result = run(runner, "validate", path, "--format", "json")
    assert result.exit_code in (0, 1) and not result.stderr, result.output
    found: list[dict[str, object]] = json.loads(result.stdout)["files"][0]["findings"]
    return found


@pytest.mark.parametrize("lat", ["nan", "95", "inf", "x"])
def test_a_fingerprint_off_earth_is_an_error_and_left_out_by_every_command(
        samples: Path, runner: CliRunner, tmp_path: Path, lat: str) -> None:
    bad = edited(samples, tmp_path, FINGERPRINT_80, FINGERPRINT_80.replace("'31.17509019371'", f"'{lat}'"))
    errors = [f for f in findings(runner, bad) if f["severity"] == "error"]
    assert [(f["code"], f["line"], f["element"]) for f in errors] == [("NODE_POSITION_INVALID", 85, "node/-80")]
    assert f"lat='{lat}'" in str(errors[0]["message"]) and "lon within -180..180" in str(errors[0]["hint"])
    warning = f"WARNING: {bad}: left out 1 node(s) at no position on Earth"
    for args in (["evaluate", "--map", samples / "building.osm", "--test", bad],
                 ["calibrate", samples / "building.osm", "--scans", bad, "-o", tmp_path / "cal.osm"],
                 ["localize-aps", bad, "-o", tmp_path / "aps.osm"],
                 ["fit-model", bad, "--aps", samples / "building.osm", "-o", tmp_path / "fit.osm"]):
        result = run(runner, *args)
        assert result.exit_code == 0, result.output
        assert result.stderr.startswith(warning) and "node/-80 at line 85" in result.stderr, result.stderr
        assert result.stderr.count("\n") == 1, result.stderr
        assert_no_nan(result.stdout)
    assert "33 scans" in run(runner, "evaluate", "--map", samples / "building.osm", "--test", bad).stdout
    assert_no_nan((tmp_path / "cal.osm").read_text(encoding="utf-8"))


def test_an_ap_off_earth_is_an_error_and_left_out(samples: Path, runner: CliRunner, tmp_path: Path) -> None:
    bad = edited(samples, tmp_path, AP_77, AP_77.replace("'31.17509199758'", "'nan'"))
    assert [(f["code"], f["line"], f["element"]) for f in findings(runner, bad)] == [
        ("NODE_POSITION_INVALID", 52, "node/-77")]
    for args in (["localize-scan", samples / "scan.json", "--map", bad],
                 ["fit-model", samples / "building.osm", "--aps", bad, "-o", tmp_path / "fit.osm"]):
        result = run(runner, *args)
        assert result.exit_code == 0, result.output
        # One warning naming the node, no LAPACK noise, no "validate lists them" that validate does not.
        assert result.stderr.startswith(f"WARNING: {bad}: left out 1 node(s)") and "node/-77 at line 52" in result.stderr
        assert result.stderr.count("\n") == 1, result.stderr
        assert_no_nan(result.stdout)


@pytest.mark.parametrize(("old", "new"), [("lat='31.17502705811'", "lat='x'"), ("lat='31.17502705811'", "lat='nan'"),
                                          ("lat='31.17502705811'", "lat='inf'"), (" lat='31.17502705811'", "")])
def test_a_corner_off_earth_is_an_error_naming_the_node(samples: Path, runner: CliRunner, tmp_path: Path,
                                                         old: str, new: str) -> None:
    corner = "<node id='-5' action='modify' lat='31.17502705811'"
    bad = edited(samples, tmp_path, corner, corner.replace(old, new))
    errors = [f for f in findings(runner, bad) if f["severity"] == "error"]
    assert [(f["code"], f["line"], f["element"]) for f in errors] == [("NODE_POSITION_INVALID", 17, "node/-5")]
    assert "way/-16" in str(errors[0]["message"]), "names an area that loses its outline"
    result = run(runner, "validate", bad)
    assert result.exit_code == 1 and not result.stderr, result.stderr  # no shapely RuntimeWarning either
    located = run(runner, "localize-scan", samples / "scan.json", "--map", bad)
    assert located.exit_code == 0 and "node/-5 at line 17" in located.stderr, located.output
    assert_no_nan(located.stdout)


@pytest.mark.parametrize(("lat", "shown"), [("'1e308'", "lat='1e308'"), ("'nan'", "lat='nan'"),
                                            ("'abc'", "lat='abc'"), (None, "no lat")])
def test_a_root_off_earth_is_named_as_such(samples: Path, runner: CliRunner, tmp_path: Path, lat: str | None,
                                           shown: str) -> None:
    new = ROOT_LINE.replace(" lat='31.175'", "" if lat is None else f" lat={lat}")
    bad = edited(samples, tmp_path, ROOT_LINE, new)
    result = run(runner, "localize-scan", samples / "scan.json", "--map", bad)
    assert_one_error_line(result, 2, f"Error: {bad}:3: the root node node/-1 is at no position on Earth ({shown}, "
                          "lon='121.595')")
    assert "no node tagged name=root" not in result.stderr
    found = findings(runner, bad)
    assert [f["code"] for f in found] == ["ROOT_POSITION_INVALID"] and shown in str(found[0]["message"])
    assert "None" not in str(found[0]["message"])


def test_a_level_beyond_999_is_an_error_and_no_level(samples: Path, runner: CliRunner, tmp_path: Path) -> None:
    text = (samples / "building.osm").read_text(encoding="utf-8").splitlines(keepends=True)
    assert text[1764] == "    <tag k='level' v='1' />\n"  # way/-16, the floor of level 1
    text[1764] = "    <tag k='level' v='99999999999999999999' />\n"
    bad = tmp_path / "bad.osm"
    bad.write_text("".join(text), encoding="utf-8")
    errors = [f for f in findings(runner, bad) if f["severity"] == "error"]
    assert [(f["code"], f["line"]) for f in errors] == [("LEVEL_NOT_INTEGER", 1747)]
    assert "level='99999999999999999999' is outside -999..999" in str(errors[0]["message"])
    for args in (["localize-scan", samples / "scan.json", "--map", bad],
                 ["evaluate", "--map", bad, "--test", samples / "building.osm"],
                 ["calibrate", bad, "--scans", samples / "building.osm", "-o", tmp_path / "cal.osm"],
                 ["info", bad]):
        result = run(runner, *args)
        assert result.exit_code == 0, result.output
        assert "99999" not in result.stdout and "e+20" not in result.stdout, result.stdout
        assert_no_nan(result.stdout)


def test_repeated_and_oversized_ids_are_errors(samples: Path, runner: CliRunner, tmp_path: Path) -> None:
    ways = edited(samples, tmp_path, "<way id='-39' ", "<way id='-16' ", "ways.osm")
    assert [(f["code"], f["line"], f["element"], f["message"]) for f in findings(runner, ways)] == [
        ("ID_DUPLICATE", 1770, "way/-16", "way/-16 is on line 1747 and again on line 1770")]
    nodes = edited(samples, tmp_path, "<node id='-3' ", "<node id='-2' ", "nodes.osm")
    dup = [f for f in findings(runner, nodes) if f["code"] == "ID_DUPLICATE"]
    assert [(f["line"], f["message"]) for f in dup] == [(15, "node/-2 is on line 14 and again on line 15")]
    huge = "-99999999999999999999999999"
    text = (samples / "building.osm").read_text(encoding="utf-8")
    path = tmp_path / "huge.osm"
    path.write_text(text.replace("<node id='-3' ", f"<node id='{huge}' ").replace("ref='-3'", f"ref='{huge}'"),
                    encoding="utf-8")
    result = run(runner, "validate", path)
    assert result.exit_code == 1, result.output
    assert f"{path}:15: error ID_OUT_OF_RANGE node/{huge}: id {huge} does not fit in 64 bits" in result.stdout


def test_new_ids_stay_within_64_bits_on_a_map_with_an_id_beyond_them(samples: Path, runner: CliRunner,
                                                                      tmp_path: Path) -> None:
    huge = "-99999999999999999999999"
    text = (samples / "building.osm").read_text(encoding="utf-8")
    path = tmp_path / "huge.osm"
    path.write_text(text.replace("<node id='-3' ", f"<node id='{huge}' ").replace("ref='-3'", f"ref='{huge}'"),
                    encoding="utf-8")
    out = tmp_path / "survey.osm"
    result = run(runner, "simulate", path, "--aps", samples / "building.osm", "-o", out, "-n", "20")
    assert result.exit_code == 0, result.output
    out_of_range = [f["element"] for f in findings(runner, out) if f["code"] == "ID_OUT_OF_RANGE"]
    assert out_of_range == [f"node/{huge}"], "only the map's own id; the new ones are JOSM's"


def test_an_id_of_0_is_a_finding_for_validate_and_a_warning_elsewhere(samples: Path, runner: CliRunner,
                                                                       tmp_path: Path) -> None:
    zero = edited(samples, tmp_path, AP_77, AP_77.replace("id='-77'", "id='0'"), "zero.osm")
    result = run(runner, "validate", zero)
    assert result.exit_code == 1, result.output
    assert f"{zero}:52: error ID_OUT_OF_RANGE node/0: id 0 is not allowed" in result.stdout
    result = run(runner, "compact", zero, "-o", tmp_path / "out.osm")
    assert result.exit_code == 0, result.output
    assert result.stderr.count("\n") == 1, result.stderr
    assert result.stderr.startswith(f"WARNING: {zero}: node/0 at line 52: an id of 0 or beyond 64 bits, which JOSM "
                                    "cannot read"), result.stderr


def test_singular_counts_and_no_table_of_dashes(samples: Path, runner: CliRunner, tmp_path: Path,
                                                osm_file: Callable[..., Path]) -> None:
    one_level = osm_file(
        "  <node id='-2' action='modify' lat='31.0' lon='121.0001' />\n"
        "  <node id='-3' action='modify' lat='31.0001' lon='121.0001' />\n"
        "  <node id='-4' action='modify' lat='31.0001' lon='121.0' />\n"
        "  <way id='-5' action='modify'>\n    <nd ref='-1' />\n    <nd ref='-2' />\n    <nd ref='-3' />\n"
        "    <nd ref='-4' />\n    <nd ref='-1' />\n    <tag k='level' v='1' />\n"
        "    <tag k='osmAG:type' v='area' />\n    <tag k='osmAG:areaType' v='room' />\n  </way>\n")
    result = run(runner, "info", one_level)
    assert result.exit_code == 0, result.output
    assert result.stdout.splitlines()[0].endswith("kB, 1 level"), result.stdout
    result = run(runner, "simulate", samples / "building.osm", "--aps", samples / "building.osm",
                 "-o", tmp_path / "s.osm", "-n", "1", "--levels", "1")
    assert result.exit_code == 0, result.output
    assert ": 1 fingerprint on 1 level, " in result.stdout, result.stdout
    # Every true AP is known (surveyed), so none is placed: the comparison says so, without a table of dashes.
    result = run(runner, "localize-aps", samples / "building.osm", "-o", tmp_path / "aps.osm",
                 "--truth", samples / "building.osm")
    assert result.exit_code == 0, result.output
    assert "against the truth: all 3 true APs are known, kept and not placed again" in result.stdout
    assert not re.search(r"^  method |--|^    node ", result.stdout, re.M), result.stdout
