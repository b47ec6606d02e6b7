"""A write stopped by a signal leaves no partial output and no temporary file (SIGKILL: until the next run)."""

from __future__ import annotations

import contextlib
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.io.osm_reader import read_osm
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


# SIGTERM's exception, raised just after the temporary file is made and before the code that
# removes it on failure begins: the one moment no ``finally`` covers.
_SIGNAL_AFTER_CREATION = """
import sys
from osmag_wifi_spec.io import atomic
from osmag_wifi_spec.tools.main import app
from osmag_wifi_spec.tools.runtime import Terminated
def staged(*args):
    raise Terminated
atomic._Staged = staged
app(sys.argv[1:], prog_name="osmag-tool")
"""


def test_a_signal_just_after_the_temporary_file_is_made_leaves_none(samples: Path, tmp_path: Path) -> None:
    out = tmp_path / "out.osm"
    result = subprocess.run([sys.executable, "-c", _SIGNAL_AFTER_CREATION, "normalize", str(samples / "building.osm"),
                             "-o", str(out)], cwd=ROOT, capture_output=True, text=True, timeout=120, check=False)
    assert result.returncode == 143 and result.stderr == "Error: terminated\n", result.stderr
    assert os.listdir(tmp_path) == []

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
    assert out.read_bytes() == _normalized(samples / "building.osm", tmp_path / "whole")


# Imports first, says so, then waits for the start signal (a file), so that all writers race for real.
_AT_THE_SIGNAL = """
import os, sys, time
from osmag_wifi_spec.tools.main import app
import osmag_wifi_spec.tools.normalize, osmag_wifi_spec.model.normalize, osmag_wifi_spec.model.osmag
print("ready", flush=True)
while not os.path.exists(sys.argv[1]):
    time.sleep(0.001)
app(sys.argv[2:], prog_name="osmag-tool")
"""


def _normalized(src: Path, folder: Path) -> bytes:
    """What an uninterrupted normalize writes for ``src`` (it adds the WiFi nodes' level tags)."""
    folder.mkdir()
    done = subprocess.run([sys.executable, "-m", "osmag_wifi_spec", "normalize", str(src), "-o",
                           str(folder / "out.osm")], cwd=ROOT, capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    return (folder / "out.osm").read_bytes()


@pytest.mark.slow
def test_of_eight_writers_to_one_new_output_exactly_one_writes_it(samples: Path, tmp_path: Path) -> None:
    out, go = tmp_path / "race.osm", tmp_path / "go"
    # Already normalized, so that each writer's output is its input, byte for byte.
    text = _normalized(samples / "building.osm", tmp_path / "whole").decode("utf-8")
    inputs = []
    for i in range(8):  # each writer's copy is byte-identical to its input, which differs by a comment
        inputs.append(tmp_path / f"in{i}.osm")
        inputs[-1].write_text(text.replace("</osm>", f"  <!-- writer {i} -->\n</osm>"), encoding="utf-8")
    writers = [subprocess.Popen([sys.executable, "-c", _AT_THE_SIGNAL, str(go), "normalize", str(p), "-o", str(out)],
                                cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
               for p in inputs]
    for w in writers:
        assert w.stdout is not None and w.stdout.readline() == "ready\n"
    go.touch()
    done = [(w.wait(timeout=120), *w.communicate()) for w in writers]
    won = [i for i, (code, _, _) in enumerate(done) if code == 0]
    assert len(won) == 1, done
    for i, (code, stdout, stderr) in enumerate(done):
        if i != won[0]:
            assert code == 2 and stdout == "", (code, stdout, stderr)
            assert stderr.startswith(f"Error: {out}: output file exists") and stderr.count("\n") == 1, stderr
    assert out.read_bytes() == inputs[won[0]].read_bytes()
    assert sorted(os.listdir(tmp_path)) == sorted(["go", "race.osm", "whole", *(p.name for p in inputs)])


# -- signals at random moments ----------------------------------------------------------------------

COMMANDS = {
    "normalize": ["normalize", "{big}", "-o", "{out}"],
    "compact": ["compact", "{big}", "-o", "{out}"],
    "localize-aps": ["localize-aps", "{small}", "-o", "{out}"],
}
#: Exit codes a run may end with, as the signal comes before, during or after the command's own
#: handling (before: Python's default action; SIGINT during start-up: Typer's "Aborted!", 1).
ENDINGS = {signal.SIGTERM: {0, 143, -signal.SIGTERM}, signal.SIGINT: {0, 130, 1, -signal.SIGINT},
           signal.SIGKILL: {0, -signal.SIGKILL}}


@pytest.fixture(scope="module")
def big_map(tmp_path_factory: pytest.TempPathFactory, samples: Path) -> Path:
    """The sample building with 1,000 more fingerprints (2.5 MB), so that writing takes a while."""
    text = (samples / "building.osm").read_text(encoding="utf-8")
    start = text.rindex("  <node", 0, text.index("v='fingerprint'"))
    node = text[start:text.index("</node>\n", start) + len("</node>\n")]
    head = node[:node.index(" action=")]
    copies = "".join(node.replace(head, f"  <node id='{-100000 - k}'", 1) for k in range(1000))
    path = tmp_path_factory.mktemp("big") / "big.osm"
    path.write_text(text.replace(node, node + copies, 1), encoding="utf-8")
    return path


def _start(args: list[str]) -> subprocess.Popen[bytes]:
    return subprocess.Popen([sys.executable, "-m", "osmag_wifi_spec", *args], cwd=ROOT,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def _hidden(folder: Path) -> list[str]:
    return [n for n in os.listdir(folder) if n.startswith(".")]


def _being_written(folder: Path) -> bool:
    """Whether a temporary file with data in it is there (not the empty one the early check makes)."""
    for name in _hidden(folder):
        with contextlib.suppress(FileNotFoundError):  # renamed or removed meanwhile
            if (folder / name).stat().st_size:
                return True
    return False


@pytest.mark.slow
@pytest.mark.parametrize("command", COMMANDS)
def test_a_write_killed_at_any_moment_leaves_the_old_state_or_the_whole_output(
        command: str, samples: Path, big_map: Path, tmp_path: Path, runner: CliRunner) -> None:
    rng = random.Random(command)
    files = {"big": big_map, "small": samples / "building.osm"}
    inputs = {p: p.read_bytes() for p in files.values()}
    (tmp_path / "whole").mkdir()
    done = runner.invoke(app, [a.format(**files, out=tmp_path / "whole" / "out.osm") for a in COMMANDS[command]])
    assert done.exit_code == 0, done.output
    whole = (tmp_path / "whole" / "out.osm").read_bytes()
    read_osm(tmp_path / "whole" / "out.osm")  # a valid map
    trials = [(sig, how) for sig in ENDINGS for how in ("at random", "while written")]
    for k, (sig, how) in enumerate(trials):
        folder = tmp_path / f"trial{k}"
        folder.mkdir()
        out = folder / "out.osm"
        args = [a.format(**files, out=out) for a in COMMANDS[command]]
        run = _start(args)
        if how == "at random":
            with contextlib.suppress(subprocess.TimeoutExpired):
                run.wait(timeout=rng.uniform(0.0, 1.5))  # a run takes about a second
        else:
            while run.poll() is None and not _being_written(folder):
                time.sleep(0.0002)
            time.sleep(rng.uniform(0.0, 0.003))
        if run.poll() is None:
            run.send_signal(sig)
        code = run.wait(timeout=120)
        trial = f"{sig.name} {how}: exit code {code}, left {os.listdir(folder)}"
        assert code in ENDINGS[sig], trial
        assert {p: p.read_bytes() for p in inputs} == inputs, trial
        assert not out.exists() or out.read_bytes() == whole, trial
        if sig is signal.SIGKILL:  # it cannot be caught: the next run removes what it left
            again = runner.invoke(app, [*args, "--overwrite"])
            assert again.exit_code == 0, again.output
            assert out.read_bytes() == whole, trial
        assert _hidden(folder) == [], trial
