"""No command writes over one of its inputs, not even with --overwrite, nor through a symbolic link."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.tools.main import app

# {m}: the map, {l}: a symbolic link to it, {s}: the scan file; the last is the file that must survive.
CASES = {
    "localize-scan --osm the map": (["localize-scan", "{s}", "--map", "{m}", "--osm", "{m}"], "{m}", "{m}"),
    "localize-scan --osm the scan": (["localize-scan", "{s}", "--map", "{m}", "--osm", "{s}"], "{s}", "{s}"),
    "compact through a link": (["compact", "{l}", "-o", "{m}"], "{m}", "{l}"),
    "normalize -o a link to MAP": (["normalize", "{m}", "-o", "{l}"], "{l}", "{m}"),
    "simulate -o the map": (["simulate", "{m}", "--aps", "{m}", "-o", "{m}"], "{m}", "{m}"),
    "simulate --truth-out --aps": (["simulate", "{m}", "--aps", "{l}", "-o", "{d}/sim.osm", "--truth-out", "{m}"],
                                   "{m}", "{m}"),
    "fit-model -o --aps": (["fit-model", "{m}", "--aps", "{l}", "-o", "{l}"], "{l}", "{m}"),
    "calibrate -o --scans": (["calibrate", "{d}/other.osm", "--scans", "{m}", "-o", "{l}"], "{l}", "{m}"),
    "localize-aps -o --truth": (["localize-aps", "{d}/other.osm", "-o", "{m}", "--truth", "{m}"], "{m}", "{m}"),
    "localize-aps -o --known": (["localize-aps", "{d}/other.osm", "-o", "{l}", "--known", "{m}"], "{l}", "{m}"),
    "import-fingerprints -o --poses": (["import-fingerprints", "{m}", "--scans", "{s}", "--poses", "{d}/poses.csv",
                                        "-o", "{d}/poses.csv"], "{d}/poses.csv", "{d}/poses.csv"),
}


@pytest.mark.parametrize("case", CASES)
def test_an_output_that_is_an_input_is_refused_and_the_input_kept(samples: Path, runner: CliRunner, tmp_path: Path,
                                                                  case: str) -> None:
    args, output, kept = CASES[case]
    m = tmp_path / "m.osm"
    shutil.copy(samples / "building.osm", m)
    shutil.copy(samples / "building.osm", tmp_path / "other.osm")
    shutil.copy(samples / "scan.json", tmp_path / "scan.json")
    (tmp_path / "poses.csv").write_text("t,x,y,level\n0,1,1,1\n")
    (tmp_path / "ml.osm").symlink_to(m)
    names = {"m": str(m), "l": str(tmp_path / "ml.osm"), "s": str(tmp_path / "scan.json"), "d": str(tmp_path)}
    before = {p: p.read_bytes() for p in tmp_path.iterdir()}

    result = runner.invoke(app, [a.format(**names) for a in args] + ["--overwrite"])

    assert result.exit_code == 2, result.output
    assert result.stderr.count("\n") == 1 and "Traceback" not in result.output, result.stderr
    assert result.stderr.startswith(f"Error: {output.format(**names)}: the output is also the input "), result.stderr
    assert kept.format(**names) in result.stderr
    assert {p: p.read_bytes() for p in tmp_path.iterdir()} == before
    assert (tmp_path / "ml.osm").is_symlink()


def test_normalize_in_place_still_rewrites_the_map(samples: Path, runner: CliRunner, tmp_path: Path) -> None:
    m = tmp_path / "m.osm"
    m.write_text((samples / "building.osm").read_text().replace("'osmAG:WiFi:BSSID:5G:0' v='02:5a:00:00:01:10'",
                                                                "'osmAG:WiFi:BSSID:5G:0' v='02:5A:00:00:01:10'"))
    before = m.read_bytes()
    result = runner.invoke(app, ["normalize", str(m), "--in-place"])
    assert result.exit_code == 0, result.output
    assert m.read_bytes() != before and b"v='02:5A:00:00:01:10'" not in m.read_bytes()


def test_two_spellings_of_one_file_are_one_file(tmp_path: Path) -> None:
    from osmag_wifi_spec.errors import OsmAgFileError
    from osmag_wifi_spec.io.atomic import check_not_an_input

    (tmp_path / "sub").mkdir()
    m = tmp_path / "m.osm"
    m.write_text("x")
    (tmp_path / "hard.osm").hardlink_to(m)
    check_not_an_input(tmp_path / "new.osm", [m, None])  # a file yet to be written is no input
    for same in (tmp_path / "sub" / ".." / "m.osm", tmp_path / "hard.osm"):
        with pytest.raises(OsmAgFileError, match="the output is also the input"):
            check_not_an_input(same, [None, m])
