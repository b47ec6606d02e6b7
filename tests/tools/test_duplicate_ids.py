"""A map with an id used twice: read with one warning line, never written back (JOSM would refuse the output)."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.tools.main import app
from tests.tools.test_bad_input import AP_77, edited

SECOND_AP = "<node id='-78' action='modify' lat='31.17505411623'"
WHERE = "node/-77 is on line 52 and again on line 63"


@pytest.fixture
def dup(samples: Path, tmp_path: Path) -> Path:
    """The sample building whose second AP node has the first one's id."""
    assert AP_77 in (samples / "building.osm").read_text(encoding="utf-8")
    return edited(samples, tmp_path, SECOND_AP, SECOND_AP.replace("-78", "-77"), "dup.osm")


def test_the_document_names_each_repeat_with_the_first(dup: Path, samples: Path) -> None:
    assert read_osm(samples / "building.osm").duplicates() == []
    pairs = read_osm(dup).duplicates()
    assert [(a.ref, a.line, b.ref, b.line) for a, b in pairs] == [("node/-77", 52, "node/-77", 63)]


@pytest.mark.parametrize("args", [
    ["info", "{dup}"],
    ["evaluate", "--map", "{dup}", "--test", "{building}"],
    ["localize-scan", "{scan}", "--map", "{dup}", "--osm", "{tmp}/fix.osm"],
    ["localize-aps", "{building}", "-o", "{tmp}/out.osm", "--truth", "{dup}"],
    ["simulate", "{building}", "--aps", "{dup}", "-o", "{tmp}/out.osm", "-n", "20"],
])
def test_a_command_reading_the_map_warns_once_naming_both_lines(dup: Path, samples: Path, runner: CliRunner,
                                                                tmp_path: Path, args: list[str]) -> None:
    names = {"dup": dup, "building": samples / "building.osm", "scan": samples / "scan.json", "tmp": tmp_path}
    result = runner.invoke(app, [a.format(**names) for a in args])
    assert result.exit_code == 0, result.output
    assert result.stderr.count("\n") == 1, result.stderr
    assert result.stderr.startswith(f"WARNING: {dup}: {WHERE}, which JOSM refuses"), result.stderr
    assert "give each copy but the first a new negative id" in result.stderr


@pytest.mark.parametrize("args", [
    ["compact", "{dup}", "-o", "{tmp}/out.osm"],
    ["normalize", "{dup}", "-o", "{tmp}/out.osm"],
    ["normalize", "{dup}", "--in-place"],
    ["fit-model", "{dup}", "--aps", "{building}", "-o", "{tmp}/out.osm"],
    ["calibrate", "{dup}", "--scans", "{building}", "-o", "{tmp}/out.osm"],
    ["localize-aps", "{dup}", "-o", "{tmp}/out.osm"],
    ["simulate", "{dup}", "--aps", "{building}", "-o", "{tmp}/out.osm", "-n", "20"],
    ["simulate", "{building}", "--aps", "{dup}", "-o", "{tmp}/out.osm", "-n", "20", "--truth-out", "{tmp}/t.osm"],
    ["import-fingerprints", "{dup}", "--scans", "{scan}", "--poses", "{tmp}/poses.csv", "-o", "{tmp}/out.osm"],
])
def test_a_command_writing_the_map_back_refuses_it(dup: Path, samples: Path, runner: CliRunner, tmp_path: Path,
                                                   args: list[str]) -> None:
    (tmp_path / "poses.csv").write_text("t,x,y,level\n0,1,1,1\n")
    names = {"dup": dup, "building": samples / "building.osm", "scan": samples / "scan.json", "tmp": tmp_path}
    before = dup.read_bytes()
    result = runner.invoke(app, [a.format(**names) for a in args])
    assert result.exit_code == 2, result.output
    assert result.stderr.count("\n") == 1 and "Traceback" not in result.output, result.stderr
    assert result.stderr.startswith(f"Error: {dup}:63: {WHERE}, so JOSM would refuse the file written"), \
        result.stderr
    assert not (tmp_path / "out.osm").exists() and not (tmp_path / "t.osm").exists()
    assert dup.read_bytes() == before
