"""The ``$ osmag-tool ...`` transcripts of the docs print what the docs say.

Every text block of the README and docs/ whose commands run on the shipped samples (or need no
input, as ``josm export``) is run command by command in one temporary folder, and each
command's output is compared line by line with the block. Blocks on the real data in
../shared, with pipes, or talking to a running JOSM are left out: the real-data tests check
those figures. So is the Quick start's output, which is checked by its own test below.
"""

from __future__ import annotations

import re
import shlex
from dataclasses import dataclass
from pathlib import Path

import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.tools.main import app
from tests.conftest import ROOT

PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
_BLOCK = re.compile(r"^```(?:text|console)\n(.*?)^```", re.S | re.M)


@dataclass(frozen=True)
class Step:
    command: str
    expected: str


@dataclass(frozen=True)
class Transcript:
    page: Path
    line: int
    steps: tuple[Step, ...]

    @property
    def id(self) -> str:
        return f"{self.page.relative_to(ROOT)}:{self.line}"


def _runs_here(block: str) -> bool:
    if "../shared" in block or "--josm" in block or "|" in block:
        return False
    commands = [line for line in block.splitlines() if line.startswith("$ ")]
    return bool(commands) and all(c.startswith("$ osmag-tool ") for c in commands) and (
        "samples/" in block or all(c.startswith("$ osmag-tool josm export ") for c in commands)
    )


def transcripts() -> list[Transcript]:
    found = []
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        for match in _BLOCK.finditer(text):
            block = match.group(1)
            if not _runs_here(block):
                continue
            steps: list[Step] = []
            for chunk in re.split(r"^\$ ", block, flags=re.M)[1:]:
                command, _, output = chunk.partition("\n")
                steps.append(Step(command, output))
            found.append(Transcript(page, text.count("\n", 0, match.start()) + 1, tuple(steps)))
    return found


def _run(command: str, cwd: Path, monkeypatch: pytest.MonkeyPatch) -> str:
    args = shlex.split(command)
    assert args[0] == "osmag-tool", command
    monkeypatch.chdir(cwd)
    result = CliRunner().invoke(app, args[1:], prog_name="osmag-tool", env={"COLUMNS": "200", "NO_COLOR": "1"})
    assert result.exception is None or isinstance(result.exception, SystemExit), (command, result.exception)
    return result.output


def _lines(text: str) -> list[str]:
    return [line.rstrip() for line in text.strip("\n").splitlines()]


@pytest.fixture
def workdir(tmp_path: Path) -> Path:
    (tmp_path / "samples").symlink_to(ROOT / "samples")
    return tmp_path


def test_the_docs_have_transcripts_to_run() -> None:
    ids = [t.id for t in transcripts()]
    assert any(i.startswith("README.md:") for i in ids) and any(i.startswith("docs/guide/josm.md:") for i in ids), ids


@pytest.mark.parametrize("transcript", transcripts(), ids=lambda t: t.id)
def test_transcript(transcript: Transcript, workdir: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    for step in transcript.steps:
        output = _run(step.command, workdir, monkeypatch)
        assert _lines(output) == _lines(step.expected), f"{transcript.id}: $ {step.command}"


def test_quick_start_prints_what_the_readme_says(workdir: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme.split("## Quick start", 1)[1]
    first = re.search(r"```sh\n(.*?)\n", section)
    printed = re.search(r"It prints:\n\n```text\n(.*?)```", section, re.S)
    assert first and printed
    commands = [part.strip() for part in first.group(1).split("&&") if part.strip().startswith("osmag-tool ")]
    assert len(commands) == 2, commands
    output = "".join(_run(command, workdir, monkeypatch) for command in commands)
    assert _lines(output) == _lines(printed.group(1))
