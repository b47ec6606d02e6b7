"""Input files: a device, a pipe or a folder gets one line (exit 2 in the CLI), never a hang or a MemoryError."""

from __future__ import annotations

import os
import threading
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.errors import OsmAgFileError, OsmAgParseError
from osmag_wifi_spec.io import read_map_document
from osmag_wifi_spec.io.poses import read_poses
from osmag_wifi_spec.io.scan_formats import read_scans
from osmag_wifi_spec.io.scan_json import read_scan_file
from osmag_wifi_spec.tools.main import app

READERS: list[Callable[[Path], Any]] = [read_map_document, read_scans, read_poses, read_scan_file]


@pytest.fixture
def fifo(tmp_path: Path) -> Iterator[Path]:
    """A FIFO with a writer waiting: a reader that opens it gets an empty file instead of hanging."""
    path = tmp_path / "pipe.osm"
    os.mkfifo(path)
    writer = threading.Thread(target=lambda: open(path, "wb").close(), daemon=True)
    writer.start()
    yield path
    if writer.is_alive():  # nobody opened the FIFO (as it should be): let the writer go
        os.close(os.open(path, os.O_RDONLY | os.O_NONBLOCK))
    writer.join(5)


@pytest.mark.parametrize("read", READERS)
def test_a_pipe_is_refused_without_being_opened(fifo: Path, read: Callable[[Path], Any]) -> None:
    with pytest.raises(OsmAgFileError) as info:
        read(fifo)
    assert str(info.value) == f"{fifo}: is a pipe (FIFO), not a regular file (save the data to a file and give its path)"


@pytest.mark.parametrize("read", READERS)
def test_a_device_is_refused(read: Callable[[Path], Any]) -> None:
    # /dev/null reads as empty; /dev/zero, never ending, ran out of memory.
    with pytest.raises(OsmAgFileError, match=r"^/dev/null: is a device, not a regular file"):
        read(Path(os.devnull))


def test_a_pbf_named_device_or_folder_is_refused(tmp_path: Path) -> None:
    os.mkfifo(tmp_path / "map.osm.pbf")
    with pytest.raises(OsmAgFileError, match="is a pipe"):
        read_map_document(tmp_path / "map.osm.pbf")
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


def test_commands_refuse_devices_and_pipes_in_one_line(runner: CliRunner, fifo: Path) -> None:
    result = runner.invoke(app, ["validate", os.devnull])
    assert result.exit_code == 2, result.output
    assert f"{os.devnull}: is a device, not a regular file" in result.output and "Traceback" not in result.output
    result = runner.invoke(app, ["info", str(fifo)])
    assert result.exit_code == 2, result.output
    assert result.stderr == f"Error: {fifo}: is a pipe (FIFO), not a regular file " \
                            "(save the data to a file and give its path)\n"
