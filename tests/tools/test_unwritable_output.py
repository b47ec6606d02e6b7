"""An output folder that cannot be written is found before the work, by every command that writes.

Tests run as root, where a folder's mode stops nothing. /sys refuses new files to root too
(Permission denied), and a regular file where the folder should be refuses them to anyone.
"""

from __future__ import annotations

import errno
import os
import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.tools.main import app

# {m}: a map that is not even XML, so a command that reads it before checking its output says so instead;
# {s}: a scan file; {o}: the output's folder.
COMMANDS = {
    "normalize": ["normalize", "{m}", "-o", "{o}/out.osm"],
    "compact": ["compact", "{m}", "-o", "{o}/out.osm"],
    "import-fingerprints": ["import-fingerprints", "{m}", "--scans", "{s}", "--poses", "{s}", "-o", "{o}/out.osm"],
    "localize-aps": ["localize-aps", "{m}", "-o", "{o}/out.osm"],
    "fit-model": ["fit-model", "{m}", "--aps", "{m}", "-o", "{o}/out.osm"],
    "calibrate": ["calibrate", "{m}", "--scans", "{m}", "-o", "{o}/out.osm"],
    "simulate": ["simulate", "{m}", "--aps", "{m}", "-o", "{d}/survey.osm", "--truth-out", "{o}/truth.osm"],
    "plot": ["plot", "{m}", "-o", "{o}/out.png"],
    "localize-scan --osm": ["localize-scan", "{s}", "--map", "{m}", "--osm", "{o}/fix.osm"],
    "josm export": ["josm", "export", "{o}"],
}


@pytest.fixture
def unwritable() -> Path:
    folder = Path("/sys")
    try:
        fd = os.open(folder / ".osmag-probe", os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    except OSError:
        return folder
    os.close(fd)
    os.unlink(folder / ".osmag-probe")
    pytest.skip("/sys takes new files here")


@pytest.mark.parametrize("folder", ["unwritable", "a file"])
@pytest.mark.parametrize("command", COMMANDS)
def test_an_unwritable_output_folder_is_refused_before_the_inputs_are_read(
        samples: Path, runner: CliRunner, tmp_path: Path, unwritable: Path, command: str, folder: str) -> None:
    (tmp_path / "bad.osm").write_text("this is not XML")
    shutil.copy(samples / "scan.json", tmp_path / "scan.json")
    (tmp_path / "file").write_text("")
    out = unwritable if folder == "unwritable" else tmp_path / "file"
    names = {"m": tmp_path / "bad.osm", "s": tmp_path / "scan.json", "o": out, "d": tmp_path}
    before = sorted(os.listdir(tmp_path))

    result = runner.invoke(app, [a.format(**names) for a in COMMANDS[command]])

    assert result.exit_code == 2, result.output
    assert result.stderr.count("\n") == 1 and "malformed" not in result.stderr, result.stderr
    if folder == "unwritable":
        assert f": cannot write in {out}: Permission denied (give an output in a folder you can write to)" \
            in result.stderr, result.stderr
    else:
        assert f"{out} is not a folder" in result.stderr or "is a file, not a folder" in result.stderr, result.stderr
    assert sorted(os.listdir(tmp_path)) == before


def test_normalize_in_place_checks_the_maps_folder_first(samples: Path, runner: CliRunner, tmp_path: Path,
                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    # As if the map's folder were on a read-only mount: no new file can be made there.
    m = tmp_path / "m.osm"
    m.write_text("this is not XML")
    real_open = os.open

    def read_only(path: str | Path, flags: int, *args: int) -> int:
        if Path(path).parent == tmp_path and flags & os.O_CREAT:
            raise OSError(errno.EROFS, "Read-only file system")
        return real_open(path, flags, *args)

    monkeypatch.setattr(os, "open", read_only)
    result = runner.invoke(app, ["normalize", str(m), "--in-place"])
    assert result.exit_code == 2, result.output
    assert result.stderr == (f"Error: {m}: cannot write in {tmp_path}: Read-only file system "
                             "(give an output in a folder you can write to)\n")
