"""Hostile inputs: each is one ``Error:`` line on stderr and exit 2, never a traceback nor an internal error.

Every case runs one command on files made in ``tmp_path`` (large ones at test time, none in
the repo) and checks what a user would see: the exit code, exactly one line on stderr that
starts with ``Error: `` and says what is wrong, the inputs unchanged (hashed before and after)
and nothing left in the output folder. Cases that need a real file descriptor (a full disk
as standard output, a reader that goes away) run the CLI in a subprocess.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.tools.main import app

T0 = 1_753_940_907
BSSID = "02:5a:00:00:00:01"


@dataclass(frozen=True)
class Files:
    """Where a case reads (``inp``, holding a sample map, scan and survey) and writes (``out``, empty)."""

    inp: Path
    out: Path

    @property
    def map(self) -> Path:
        return self.inp / "building.osm"

    @property
    def scan(self) -> Path:
        return self.inp / "scan.json"

    def write(self, name: str, data: str | bytes) -> Path:
        path = self.inp / name
        if isinstance(data, str):
            path.write_text(data, encoding="utf-8")
        else:
            path.write_bytes(data)
        return path

    def survey(self, poses: str | None = None, scans: str | None = None) -> list[str | Path]:
        """import-fingerprints arguments up to the output, with these poses or scans instead of good ones."""
        p = self.write("poses.csv", poses if poses is not None else POSES)
        s = self.write("scans.jsonl", scans if scans is not None else SCANS)
        return ["import-fingerprints", self.map, "--scans", s, "--poses", p]


POSES = "t,x,y,level\n" + "".join(f"{T0 + t}.0,10.0,10.0,1\n" for t in range(10))
SCANS = "".join(json.dumps({"timestamp_ns": (T0 + t) * 10**9,
                            "readings": [{"bssid": BSSID, "rssi": -50, "freq": 5180}]}) + "\n" for t in range(1, 9))
BIG_FIELD = "1" * 140_000  # over csv's field limit of 131,072 characters


@pytest.fixture
def files(samples: Path, tmp_path: Path) -> Files:
    f = Files(tmp_path / "in", tmp_path / "out")
    f.inp.mkdir()
    f.out.mkdir()
    shutil.copy(samples / "building.osm", f.map)
    shutil.copy(samples / "scan.json", f.scan)
    return f


#: (name, build): build writes the hostile input and returns the command line and words the error must hold.
Case = Callable[[Files], tuple[list[str | Path], str]]
CASES: dict[str, Case] = {}


def case(func: Case) -> Case:
    CASES[func.__name__] = func
    return func


def _hashes(folder: Path) -> dict[str, str]:
    out = {}
    for p in sorted(folder.iterdir()):
        if p.is_symlink():
            out[p.name] = "-> " + os.readlink(p)
        elif p.is_file():
            out[p.name] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


def assert_one_error_line(stderr: str, *words: str) -> None:
    assert "Traceback" not in stderr and "internal error" not in stderr, stderr[:2000]
    lines = stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: "), stderr[:2000]
    for w in words:
        assert w in lines[0], (w, lines[0][:2000])


# -- trajectories and scan files (CSV) ----------------------------------------------------------------


@case
def poses_field_over_the_csv_limit_with_strict(f: Files) -> tuple[list[str | Path], str]:
    poses = POSES.replace(f"{T0 + 3}.0,10.0,", f"{T0 + 3}.0,{BIG_FIELD},", 1)
    return [*f.survey(poses=poses), "-o", f.out / "o.osm", "--strict"], \
        "poses.csv:5: a field of over 131,072 characters"


@case
def poses_header_over_the_csv_limit(f: Files) -> tuple[list[str | Path], str]:
    return [*f.survey(poses="t,x,y," + BIG_FIELD + "\n" + POSES), "-o", f.out / "o.osm"], \
        "poses.csv:1: cannot read the header line: a field of over 131,072 characters"


@case
def wigle_header_over_the_csv_limit(f: Files) -> tuple[list[str | Path], str]:
    wigle = "WigleWifi-1.6,appRelease=2.70\nMAC,SSID,AuthMode,FirstSeen,Channel,RSSI," + BIG_FIELD + "\n"
    return [*f.survey(scans=wigle), "-o", f.out / "o.osm"], \
        "scans.jsonl:2: cannot read the header line: a field of over 131,072 characters"


def test_a_poses_field_over_the_csv_limit_is_a_skipped_row_as_in_a_wigle_file(files: Files,
                                                                             runner: CliRunner) -> None:
    poses = POSES.replace(f"{T0 + 3}.0,10.0,", f"{T0 + 3}.0,{BIG_FIELD},", 1)
    result = runner.invoke(app, [str(a) for a in [*files.survey(poses=poses), "-o", files.out / "o.osm"]])
    assert result.exit_code == 0, result.output[:2000]
    assert result.stderr == "WARNING: " + f"{files.inp / 'poses.csv'}:5: a field of over 131,072 characters " \
        "(row skipped)\n", result.stderr[:2000]
    assert "skipped 1 bad row" in result.stdout


# -- the test of every case above (last, once all are registered) ----------------------------------


@pytest.mark.parametrize("name", sorted(CASES))
def test_hostile_input_is_one_error_line(name: str, files: Files, runner: CliRunner) -> None:
    args, words = CASES[name](files)
    before = _hashes(files.inp)
    result = runner.invoke(app, [str(a) for a in args])
    assert result.exit_code == 2, (result.exit_code, result.output[:2000])
    assert_one_error_line(result.stderr, words)
    assert _hashes(files.inp) == before, "an input changed"
    assert sorted(files.out.iterdir()) == [], "a file was left in the output folder"
