"""The CLI as a whole: help, version, the error boundary."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.tools import runtime
from osmag_wifi_spec.tools.main import app
from tests.conftest import ROOT

COMMANDS = sorted(c.name for c in app.registered_commands if c.name)


def test_every_command_has_help(runner: CliRunner) -> None:
    assert COMMANDS
    for name in COMMANDS:
        result = runner.invoke(app, [name, "--help"])
        assert result.exit_code == 0, name
        assert "Usage: osmag-tool " + name in result.stdout
        doc = app.registered_commands[[c.name for c in app.registered_commands].index(name)].callback.__doc__
        assert doc and len(doc.strip()) > 20, f"{name} needs a docstring for its help"


def test_top_level_help_lists_exit_codes(runner: CliRunner) -> None:
    result = runner.invoke(app, ["--help"])
    assert result.exit_code == 0
    assert "Exit codes" in result.stdout and "validate" in result.stdout


# Help for every command, in one fresh interpreter; then which heavy modules it imported.
_HELP_IMPORTS = """
import contextlib, io, sys
from osmag_wifi_spec.tools import main
for args in [["--help"], *([c.name, "--help"] for c in main.app.registered_commands), ["josm", "export", "--help"]]:
    with contextlib.redirect_stdout(io.StringIO()), contextlib.suppress(SystemExit):
        main.app(args, prog_name="osmag-tool")
print(" ".join(sorted(m for m in ("numpy", "scipy", "shapely", "lxml", "osmium") if m in sys.modules)))
"""


def test_help_imports_no_numerical_library() -> None:
    # --help shows option choices and defaults without importing numpy and scipy: it answers at once.
    out = subprocess.run([sys.executable, "-c", _HELP_IMPORTS], cwd=ROOT, capture_output=True, text=True, check=True,
                         env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert out.stdout.split() == [], out.stdout + out.stderr


# validate, info and compact of an .osm map in a fresh interpreter; then which modules it imported that
# the map does not need (osmium reads PBF; jsonschema words schema violations, of which it has none).
_MAP_IMPORTS = """
import contextlib, io, sys
from osmag_wifi_spec.tools import main
with contextlib.redirect_stdout(io.StringIO()), contextlib.suppress(SystemExit):
    main.app(sys.argv[1:], prog_name="osmag-tool")
print(" ".join(sorted(m for m in ("scipy", "osmium", "jsonschema", "matplotlib", "rich.progress")
                      if m in sys.modules)))
"""


@pytest.mark.parametrize("command", ["validate", "info", "compact"])
def test_reading_an_osm_map_imports_only_what_it_needs(command: str, samples: Path, tmp_path: Path) -> None:
    # Each of these modules is megabytes of memory that every run would hold, whatever the map.
    args = [command, str(samples / "building.osm"), *(["-o", str(tmp_path / "out.osm")] if command == "compact" else [])]
    out = subprocess.run([sys.executable, "-c", _MAP_IMPORTS, *args], cwd=ROOT, capture_output=True, text=True,
                         check=True, env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert out.stdout.split() == [], out.stdout + out.stderr
    if command == "compact":
        assert (tmp_path / "out.osm").is_file(), out.stderr


def test_version(runner: CliRunner) -> None:
    result = runner.invoke(app, ["--version"])
    assert result.exit_code == 0 and result.stdout.startswith("osmag-tool 0.")


def test_internal_error_exits_3_in_one_line(samples: Path, runner: CliRunner, monkeypatch: pytest.MonkeyPatch) -> None:
    def broken(path: object) -> None:
        raise ZeroDivisionError("boom")

    monkeypatch.setattr("osmag_wifi_spec.validators.validate_path", broken)
    result = runner.invoke(app, ["validate", str(samples / "building.osm")])
    assert result.exit_code == 3
    assert result.stderr.startswith("Error: internal error: ZeroDivisionError: boom")
    assert "Traceback" not in result.output + result.stderr
    debug = runner.invoke(app, ["--debug", "validate", str(samples / "building.osm")])
    assert isinstance(debug.exception, ZeroDivisionError)
    runtime.reset()


def test_spec_command_prints_the_page_and_schemas(runner: CliRunner) -> None:
    page = runner.invoke(app, ["spec"])
    assert page.exit_code == 0 and page.stdout.startswith("# osmAG WiFi tag specification")
    schema = runner.invoke(app, ["spec", "--schema", "scan"])
    assert schema.exit_code == 0 and '"readings"' in schema.stdout
    assert runner.invoke(app, ["spec", "--schema", "nope"]).exit_code == 2
