"""Input files: a device or a folder gets one line (exit 2 in the CLI), never a hang or a MemoryError; a pipe is read."""

from __future__ import annotations

import json
import os
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.errors import OsmAgFileError, OsmAgParseError
from osmag_wifi_spec.io import read_map_document
from osmag_wifi_spec.io.poses import read_poses
from osmag_wifi_spec.io.scan_json import read_scan_file
from osmag_wifi_spec.io.scans import read_scans
from osmag_wifi_spec.tools.main import app

READERS: list[Callable[[Path], Any]] = [read_map_document, read_scans, read_poses, read_scan_file]


def _piped(tmp_path: Path, data: bytes, name: str = "pipe.osm") -> tuple[Path, threading.Thread]:
    """A FIFO whose writer sends ``data``, as ``<(zcat map.osm.gz)`` would."""
    path = tmp_path / name
    os.mkfifo(path)

    def write() -> None:
        with open(path, "wb") as fh:
            fh.write(data)

    writer = threading.Thread(target=write, daemon=True)
    writer.start()
    return path, writer


def test_a_map_through_a_pipe_is_read_like_a_file(samples: Path, tmp_path: Path, runner: CliRunner) -> None:
    pipe, writer = _piped(tmp_path, (samples / "building.osm").read_bytes())
    result = runner.invoke(app, ["validate", str(pipe)])
    writer.join(5)
    assert result.exit_code == 0, result.output
    assert "3 access points, 34 fingerprints" in result.output


def test_a_scan_through_a_pipe_is_read_like_a_file(samples: Path, tmp_path: Path) -> None:
    pipe, writer = _piped(tmp_path, (samples / "scan.json").read_bytes(), "scan.json")
    assert len(read_scan_file(pipe)[0].readings) > 3
    writer.join(5)


@pytest.mark.parametrize("read", READERS)
def test_a_device_is_refused(read: Callable[[Path], Any]) -> None:
    # /dev/null reads as empty; /dev/zero, never ending, ran out of memory.
    with pytest.raises(OsmAgFileError, match=r"^/dev/null: is a device, not a regular file"):
        read(Path(os.devnull))


def test_a_pbf_named_folder_is_refused(tmp_path: Path) -> None:
    (tmp_path / "dir.pbf").mkdir()
    with pytest.raises(OsmAgFileError, match="is a folder"):
        read_map_document(tmp_path / "dir.pbf")


def test_xml_named_pbf_says_to_rename_it(samples: Path, tmp_path: Path) -> None:
    wrong = tmp_path / "map.osm.pbf"
    wrong.write_bytes((samples / "building.osm").read_bytes())
    with pytest.raises(OsmAgParseError) as info:
        read_map_document(wrong)
    assert str(info.value) == f"{wrong}: is .osm XML, not PBF (rename it to end in .osm, so that it is read as XML)"
    junk = tmp_path / "junk.pbf"
    junk.write_bytes(b"\0\0\0\x10garbage")
    with pytest.raises(OsmAgParseError, match=r"cannot read with libosmium: .* \(check that the file is complete"):
        read_map_document(junk)


def test_commands_refuse_devices_in_one_line(runner: CliRunner) -> None:
    result = runner.invoke(app, ["validate", os.devnull])
    assert result.exit_code == 2, result.output
    assert f"{os.devnull}: is a device, not a regular file" in result.output and "Traceback" not in result.output


def test_info_and_compact_through_a_pipe_count_the_bytes_read(samples: Path, tmp_path: Path,
                                                             runner: CliRunner) -> None:
    data = (samples / "building.osm").read_bytes()
    pipe, writer = _piped(tmp_path, data)
    result = runner.invoke(app, ["info", str(pipe), "--format", "json"])
    writer.join(5)
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["file_bytes"] == len(data)
    pipe.unlink()
    pipe, writer = _piped(tmp_path, data)
    result = runner.invoke(app, ["compact", str(pipe), "-o", str(tmp_path / "ap.osm"), "--format", "json"])
    writer.join(5)
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["bytes_before"] == len(data)
