"""Expected failures exit 2 with their one line; a bug, even a ValueError from inside numpy, exits 3.

The library raises the project's own errors (:mod:`osmag_wifi_spec.errors`) and names no
command-line flag: the CLI words the flag where an error's ``param`` says.
"""

from __future__ import annotations

import ast
import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

import osmag_wifi_spec
from osmag_wifi_spec.errors import (
    BadRowError,
    CalibrationError,
    InsufficientDataError,
    ModelRangeError,
    NoFixError,
    OsmAgError,
    OsmAgFitError,
    OsmAgModelError,
    OsmAgParameterError,
    OsmAgParseError,
)
from osmag_wifi_spec.tools.main import app
from osmag_wifi_spec.tools.runtime import EXIT_CODES, exit_code_of, flag_of

S = 10**9
T0 = 1_753_940_907 * S
AP = "02:5a:00:00:00:01"
POSES = "t,x,y,level\n" + "".join(f"{T0 / S + t:.1f},10.0,10.0,1\n" for t in (0, 10))


def _scans(*rssi: float) -> str:
    return "".join(json.dumps({"timestamp_ns": T0 + (i + 1) * S, "readings": [{"bssid": AP, "rssi": r, "freq": 5180}]})
                   + "\n" for i, r in enumerate(rssi))


@pytest.fixture
def files(samples: Path, tmp_path: Path) -> dict[str, str]:
    (tmp_path / "scans.jsonl").write_text(_scans(-50, -52, -54))
    (tmp_path / "poses.csv").write_text(POSES)
    return {"b": str(samples / "building.osm"), "tmp": str(tmp_path), "scans": str(tmp_path / "scans.jsonl"),
            "poses": str(tmp_path / "poses.csv")}


FIT = ["fit-model", "{b}", "--aps", "{b}", "-o", "{tmp}/out.osm"]
CALIBRATE = ["calibrate", "{b}", "--scans", "{b}", "-o", "{tmp}/out.osm"]
CV = ["evaluate", "-m", "{b}", "-t", "{b}", "--cv", "5"]
SIMULATE = ["simulate", "{b}", "--aps", "{b}", "-o", "{tmp}/out.osm", "-n", "20"]
IMPORT = ["import-fingerprints", "{b}", "--scans", "{scans}", "--poses", "{poses}", "-o", "{tmp}/out.osm"]

#: Each command that caught ValueError broadly, and the library call it made there.
CALLS = [
    pytest.param(FIT, "osmag_wifi_spec.localization.fitting.fit_model", id="fit-model"),
    pytest.param(FIT, "osmag_wifi_spec.localization.fitting.FitResult.model", id="fit-model-model"),
    pytest.param(CALIBRATE, "osmag_wifi_spec.localization.calibrate.calibrate", id="calibrate"),
    pytest.param(CV, "osmag_wifi_spec.localization.calibrate.cross_validate", id="evaluate-cv"),
    pytest.param(SIMULATE, "osmag_wifi_spec.localization.simulate.simulate_survey", id="simulate"),
    pytest.param(IMPORT, "osmag_wifi_spec.model.survey_join.JoinOptions", id="import-fingerprints"),
]


def _args(args: list[str], files: dict[str, str]) -> list[str]:
    return [a.format(**files) for a in args]


def _raising(exc: BaseException | None) -> Any:
    def call(*args: object, **kwargs: object) -> None:
        if exc is None:
            np.reshape(np.arange(3), (2, 2))  # numpy's own ValueError: a bug, not the user's input
        else:
            raise exc

    return call


@pytest.mark.parametrize(("args", "target"), CALLS)
def test_a_value_error_from_inside_numpy_is_an_internal_error(
        files: dict[str, str], runner: CliRunner, monkeypatch: pytest.MonkeyPatch, args: list[str],
        target: str) -> None:
    monkeypatch.setattr(target, _raising(None))
    result = runner.invoke(app, _args(args, files))
    assert result.exit_code == 3, result.output
    assert result.stderr.startswith("Error: internal error: ValueError: cannot reshape array of size 3"), result.stderr
    assert "a bug in osmag-wifi" in result.stderr and result.stderr.count("\n") == 1


@pytest.mark.parametrize(("args", "target", "exc", "line"), [
    pytest.param(FIT, "osmag_wifi_spec.localization.fitting.fit_model",
                 OsmAgFitError("fewer than 3 line-of-sight links on every band: too few to fit RSSI0 and n"),
                 "{b}: fewer than 3 line-of-sight links on every band: too few to fit RSSI0 and n "
                 "(check that --aps holds APs this survey hears)", id="fit"),
    pytest.param(FIT, "osmag_wifi_spec.localization.fitting.fit_model",
                 InsufficientDataError("no reading of the survey belongs to one of the known APs"),
                 "{b}: no reading of the survey belongs to one of the known APs "
                 "(check that --aps holds APs this survey hears)", id="fit-no-reading"),
    pytest.param(FIT, "osmag_wifi_spec.localization.fitting.FitResult.model",
                 ModelRangeError("n=0.3 is outside 0.5..10"),
                 "{b}: the joint-censored fit gives no usable model: n=0.3 is outside 0.5..10 "
                 "(try another --method, or check the survey's positions and --aps)", id="fit-range"),
    pytest.param(CALIBRATE, "osmag_wifi_spec.localization.calibrate.calibrate",
                 CalibrationError("only 3 of 3 calibration scans could be located; 5 are needed"),
                 "{b}: only 3 of 3 calibration scans could be located; 5 are needed "
                 "(check that the scans hear APs of the map)", id="calibrate"),
    pytest.param(CV, "osmag_wifi_spec.localization.calibrate.cross_validate",
                 CalibrationError("only 3 of 3 calibration scans could be located; 5 are needed"),
                 "{b}: only 3 of 3 calibration scans could be located; 5 are needed "
                 "(give more test scans, or fewer folds)", id="evaluate-cv"),
    pytest.param(SIMULATE, "osmag_wifi_spec.localization.simulate.simulate_survey",
                 InsufficientDataError("the map has no areas to drive through"),
                 "{b}: the map has no areas to drive through (the map needs areas to drive through)", id="simulate"),
    pytest.param(IMPORT, "osmag_wifi_spec.model.survey_join.join_survey",
                 InsufficientDataError("none of the 3 scans can be used: 3 taken faster than 1.5 m/s",
                                       hint="raise {flag}, or check the trajectory's units", param="max_speed"),
                 "{poses}: none of the 3 scans can be used: 3 taken faster than 1.5 m/s "
                 "(raise --max-speed, or check the trajectory's units)", id="import-fingerprints"),
])
def test_each_expected_failure_exits_2_with_its_one_line(
        files: dict[str, str], runner: CliRunner, monkeypatch: pytest.MonkeyPatch, args: list[str], target: str,
        exc: OsmAgError, line: str) -> None:
    monkeypatch.setattr(target, _raising(exc))
    result = runner.invoke(app, _args(args, files))
    assert result.exit_code == 2, result.output
    assert result.stderr == "Error: " + line.format(**files) + "\n"


def test_an_argument_the_library_refuses_is_a_usage_error_naming_the_flag(
        files: dict[str, str], runner: CliRunner, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr("osmag_wifi_spec.model.survey_join.JoinOptions", _raising(
        OsmAgParameterError("window -1 s: give a finite number of seconds, 0 or more", param="window_s")))
    result = runner.invoke(app, _args(IMPORT, files))
    assert result.exit_code == 2, result.output
    said = " ".join(result.stderr.replace("│", " ").split())  # Typer's box, unwrapped
    assert "Invalid value for --window: window -1 s: give a finite number of seconds, 0 or more" in said, said


@pytest.mark.parametrize(("content", "where", "hint"), [
    pytest.param(_scans(-50) + '{"timestamp_ns": oops}\n', "2:", "fix the row, or leave out --strict to skip bad rows",
                 id="row"),
    pytest.param(_scans(-50, 7), "2:", "fix the reading, or leave out --strict to drop bad readings", id="reading"),
])
def test_strict_names_its_flag_in_the_hint(files: dict[str, str], runner: CliRunner, content: str, where: str,
                                           hint: str) -> None:
    Path(files["scans"]).write_text(content)
    result = runner.invoke(app, [*_args(IMPORT, files), "--strict"])
    assert result.exit_code == 2, result.output
    assert result.stderr.startswith(f"Error: {files['scans']}:{where}") and result.stderr.endswith(f" ({hint})\n")
    assert result.stderr.count("\n") == 1


def test_the_classes_are_the_builtins_old_callers_catch() -> None:
    for cls in (OsmAgFitError, CalibrationError, InsufficientDataError, ModelRangeError, OsmAgParameterError,
                BadRowError):
        assert issubclass(cls, OsmAgError) and issubclass(cls, ValueError), cls
    assert issubclass(OsmAgFitError, OsmAgModelError) and issubclass(BadRowError, OsmAgParseError)
    assert not hasattr(OsmAgError, "exit_code"), "the CLI maps errors to exit codes (EXIT_CODES)"
    assert exit_code_of(NoFixError("no reading")) == 1 and exit_code_of(OsmAgFitError("few")) == 2
    assert set(EXIT_CODES.values()) <= {1, 2}


def test_with_path_keeps_the_error_and_sets_its_file() -> None:
    exc = BadRowError("bad", hint="fix the row, or leave out {flag} to skip bad rows", param="strict")
    assert exc.with_path("scans.jsonl", line=4) is exc
    assert exc.render(flag_of) == "scans.jsonl:4: bad (fix the row, or leave out --strict to skip bad rows)"
    assert str(exc) == "scans.jsonl:4: bad (fix the row, or leave out strict to skip bad rows)"
    assert flag_of("max_speed") == "--max-speed" and flag_of("scan_time_ns") == "--scan-time SECONDS"


_FLAG = re.compile(r"(?<![\w-])--[a-z]")
_LIBRARY = ("io", "model", "localization", "validators", "spec")


def _flag_literals(source: str) -> list[tuple[int, str]]:
    """String literals of ``source`` that name a flag (``--strict``), docstrings left out."""
    tree = ast.parse(source)
    docs = {id(n.value) for n in ast.walk(tree) if isinstance(n, ast.Expr) and isinstance(n.value, ast.Constant)}
    return [(n.lineno, n.value) for n in ast.walk(tree) if isinstance(n, ast.Constant) and isinstance(n.value, str)
            and id(n) not in docs and _FLAG.search(n.value)]


def test_library_messages_name_no_command_line_flag() -> None:
    root = Path(osmag_wifi_spec.__file__).parent
    found = [f"{path.relative_to(root)}:{line}: {text[:80]!r}" for folder in _LIBRARY
             for path in sorted((root / folder).rglob("*.py")) for line, text in _flag_literals(path.read_text())]
    assert not found, "the library names the argument (param) and the CLI its flag:\n" + "\n".join(found)


def test_the_flag_scan_finds_a_flag_in_a_message_and_not_in_a_docstring() -> None:
    source = '"""Run ``x --format json``."""\ndef f():\n    """As --cv says."""\n    raise ValueError("--cv needs 2")\n'
    assert _flag_literals(source) == [(4, "--cv needs 2")]
    assert _flag_literals('hint = f"pass --overwrite to replace {it}"\n')
