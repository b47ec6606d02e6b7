"""The docs say what the code does: every command, rule and exit code is in the README."""

from __future__ import annotations

import re

from osmag_wifi_spec.tools.main import app
from osmag_wifi_spec.validators import RULES
from tests.conftest import ROOT

README = (ROOT / "README.md").read_text(encoding="utf-8")


def _quick_start() -> list[str]:
    section = README.split("## Quick start", 1)[1]
    block = re.search(r"```sh\n(.*?)```", section, re.S)
    assert block
    return [line for line in block.group(1).splitlines() if line.strip()]


def test_every_command_is_in_the_readme() -> None:
    for command in app.registered_commands:
        assert f"`osmag-tool {command.name}" in README, command.name


def test_every_rule_is_in_the_readme_with_its_severity() -> None:
    for code, rule in RULES.items():
        assert f"| `{code}` | {rule.severity.value} |" in README, code


def test_exit_codes_are_documented() -> None:
    for code in ("| 0 |", "| 1 |", "| 2 |", "| 3 |", "| 130 |", "| 143 |"):
        assert code in README
    assert "Exit codes: 0 success; 1 errors found; 2 unreadable input or usage error; 3 internal error" in (
        app.info.help or ""
    )
    assert "130 interrupted (Ctrl-C); 143 terminated (SIGTERM)" in (app.info.help or "")


def test_quick_start_is_two_commands_and_ci_runs_the_second() -> None:
    first, second = _quick_start()
    assert "pip install ." in first and "osmag-tool" in first
    assert "pytest" in second
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert second in ci.splitlines(), "the CI must run the README's test command"
    # CI installs JOSM, the JDK its tests compile against, and the virtual display of the GUI tests.
    assert '[ -f /usr/share/josm/josm.jar ] || need+=(josm)' in ci and 'apt-get install -y -qq "${need[@]}"' in ci
    for package in ("default-jdk-headless", "xvfb", "xdotool", "imagemagick"):
        assert f"need+=({package})" in ci, package
