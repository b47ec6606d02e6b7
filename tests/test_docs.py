"""The docs say what the code does.

The README holds every command and the exit codes; the generated reference pages under
docs/reference/ hold every command's help and every rule, and must be current; every page of
the site is in mkdocs.yml.
"""

from __future__ import annotations

import re

import pytest

from osmag_wifi_spec import docs
from osmag_wifi_spec.tools.main import app
from osmag_wifi_spec.validators import RULES
from tests.conftest import ROOT

README = (ROOT / "README.md").read_text(encoding="utf-8")
DOCS = ROOT / "docs"


def _quick_start() -> list[str]:
    section = README.split("## Quick start", 1)[1]
    block = re.search(r"```sh\n(.*?)```", section, re.S)
    assert block
    return [line for line in block.group(1).splitlines() if line.strip()]


def test_every_command_is_in_the_readme() -> None:
    for command in app.registered_commands:
        assert f"`osmag-tool {command.name}" in README, command.name
    for group in app.registered_groups:
        assert f"`osmag-tool {group.name} " in README, group.name


def test_every_rule_is_in_the_rule_reference_with_its_severity() -> None:
    page = (DOCS / "reference" / "rules.md").read_text(encoding="utf-8")
    for code, rule in RULES.items():
        assert f"| `{code}` | {rule.severity.value} | {rule.title.replace('|', chr(92) + '|')} |" in page, code


def test_every_rule_is_explained_in_the_guide_with_its_severity() -> None:
    page = (DOCS / "guide" / "map.md").read_text(encoding="utf-8")
    for code, rule in RULES.items():
        assert f"| `{code}` | {rule.severity.value} |" in page, code


def test_every_command_has_its_help_in_the_command_reference() -> None:
    page = (DOCS / "reference" / "cli.md").read_text(encoding="utf-8")
    names = docs.command_names()
    assert ["validate"] in names and ["josm", "export"] in names
    for args in names:
        assert f"## `osmag-tool {' '.join(args)}`\n\n```text\n Usage: osmag-tool {' '.join(args)} " in page, args


@pytest.mark.parametrize("page", docs.PAGES)
def test_generated_reference_page_is_current(page: str) -> None:
    expected = docs.render()[page]
    actual = (ROOT / page).read_text(encoding="utf-8") if (ROOT / page).exists() else None
    assert actual == expected, f"{page} is stale: run `{docs.REGENERATE}`"


def test_every_page_of_the_docs_is_in_the_site_navigation() -> None:
    nav = (ROOT / "mkdocs.yml").read_text(encoding="utf-8")
    pages = sorted(p.relative_to(DOCS).as_posix() for p in DOCS.rglob("*.md"))
    assert "guide/map.md" in pages and "spec.md" in pages
    for page in pages:
        assert f": {page}\n" in nav, f"{page} is not in mkdocs.yml's nav"


def test_exit_codes_are_documented() -> None:
    for code in ("| 0 |", "| 1 |", "| 2 |", "| 3 |", "| 130 |", "| 141 |", "| 143 |"):
        assert code in README
    assert "Exit codes: 0 success; 1 errors found; 2 unreadable input or usage error; 3 internal error" in (
        app.info.help or ""
    )
    assert "130 interrupted (Ctrl-C); 143 terminated (SIGTERM)" in (app.info.help or "")


def test_readme_is_the_front_door() -> None:
    # What it is, a picture, install, the quick start, the commands, links: the rest is the site.
    assert len(README.encode("utf-8")) <= 10_000, len(README.encode("utf-8"))
    pictures = re.findall(r"!\[[^]]*\]\((docs/images/[^)]+)\)", README)
    assert pictures and all((ROOT / p).is_file() for p in pictures)
    for link in re.findall(r"\]\(((?:docs/|CONTRIBUTING)[^)#]+)", README):
        assert (ROOT / link).is_file(), link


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


def test_ci_builds_the_docs_strictly_after_the_tests() -> None:
    lines = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    tests = lines.index(_quick_start()[1])
    build = next(i for i, line in enumerate(lines) if "mkdocs build --strict" in line)
    assert build > tests
    assert any("'.[docs]'" in line for line in lines[tests:build + 1])
