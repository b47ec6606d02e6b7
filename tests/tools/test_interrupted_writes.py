"""A write stopped by a signal leaves no partial output and no temporary file (SIGKILL: until the next run)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.tools.main import app
from tests.conftest import ROOT

# Runs the CLI with os.fsync sending the signal to the process itself: it arrives while the
# output's temporary file is written in full but not yet renamed.
_SIGNAL_IN_FSYNC = """
import os, signal, sys
from osmag_wifi_spec.tools.main import app
sig, real = getattr(signal, sys.argv[1]), os.fsync
def fsync(fd):
    os.kill(os.getpid(), sig)
    real(fd)
os.fsync = fsync
app(sys.argv[2:], prog_name="osmag-tool")
"""


def _run_signalled(name: str, args: list[str]) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", _SIGNAL_IN_FSYNC, name, *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=120, check=False)


@pytest.mark.parametrize(("name", "code", "said"), [("SIGTERM", 143, "terminated"), ("SIGINT", 130, "interrupted")])
def test_a_signal_while_writing_removes_the_temporary_file(samples: Path, tmp_path: Path, name: str, code: int,
                                                           said: str) -> None:
    out = tmp_path / "out.osm"
    result = _run_signalled(name, ["normalize", str(samples / "building.osm"), "-o", str(out)])
    assert result.returncode == code, result.stderr
    assert result.stderr == f"Error: {said}\n"
    assert os.listdir(tmp_path) == [], "no output and no temporary file"


def test_after_sigkill_the_next_run_removes_the_temporary_file(samples: Path, tmp_path: Path,
                                                                runner: CliRunner) -> None:
    out = tmp_path / "out.osm"
    result = _run_signalled("SIGKILL", ["normalize", str(samples / "building.osm"), "-o", str(out)])
    assert result.returncode == -signal.SIGKILL
    left = os.listdir(tmp_path)
    assert len(left) == 1 and left[0].startswith(".out.osm.osmag-") and left[0].endswith(".tmp"), left
    again = runner.invoke(app, ["normalize", str(samples / "building.osm"), "-o", str(out)])
    assert again.exit_code == 0, again.output
    assert os.listdir(tmp_path) == ["out.osm"]
    assert out.read_bytes() == (samples / "building.osm").read_bytes()
