"""Shared fixtures: the CLI runner, tiny inline maps, samples and the real data."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

import pytest
from typer.testing import CliRunner

ROOT = Path(__file__).resolve().parent.parent
SAMPLES = ROOT / "samples"
REAL_DATA = Path(os.environ.get("OSMAG_REAL_DATA", ROOT.parent / "shared" / "data" / "shanghaitech"))
REAL_FILES = ("base_map.osm", "AP_MAP.osm", "FingerprintedAreas.osm")


def _require(what: str, ok: bool, env: str) -> None:
    # CI sets the env var so that a missing dependency fails instead of skipping.
    if ok:
        return
    if os.environ.get(env):
        pytest.fail(f"{what} is required ({env} is set) but not available")
    pytest.skip(f"{what} not available")


#: Fixtures that make a test need a marker, so that ``-m "not josm"`` and ``-m "not realdata"`` leave it out.
MARKED_BY_FIXTURE = {"real_data": "realdata", "real_base_map": "realdata", "josm_installed": "josm",
                     "josm_gui_installed": "josm"}


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    unmarked = []
    for item in items:
        if item.get_closest_marker("josm") is not None:
            item.add_marker(pytest.mark.slow)  # most start a JVM, which takes seconds
        used = set(getattr(item, "fixturenames", ()))
        missing = {m for f, m in MARKED_BY_FIXTURE.items() if f in used and item.get_closest_marker(m) is None}
        unmarked += [f"{item.nodeid}: mark it {m}" for m in sorted(missing)]
    if unmarked:
        raise pytest.UsageError("tests that need JOSM or the real data without its marker:\n  " + "\n  ".join(unmarked))


@pytest.fixture(autouse=True, scope="session")
def _own_cache(tmp_path_factory: pytest.TempPathFactory) -> None:
    """The localizer's on-disk cache in a folder of the test session, never the user's."""
    os.environ["OSMAG_WIFI_CACHE"] = str(tmp_path_factory.mktemp("cache"))


@pytest.fixture
def runner() -> CliRunner:
    return CliRunner()


@pytest.fixture(scope="session")
def real_data() -> Path:
    _require(f"real data in {REAL_DATA}", all((REAL_DATA / f).is_file() for f in REAL_FILES),
             "OSMAG_REQUIRE_REAL_DATA")
    return REAL_DATA


@pytest.fixture(scope="session")
def real_base_map(real_data: Path):  # type: ignore[no-untyped-def]
    from osmag_wifi_spec.io.osm_reader import read_osm
    from osmag_wifi_spec.model.osmag import OsmAgMap

    return OsmAgMap.from_document(read_osm(real_data / "base_map.osm"))


@pytest.fixture(scope="session")
def josm_installed() -> None:
    from tests import josm as josm_module

    _require(f"JOSM ({josm_module.JOSM_JAR}) and java", josm_module.available(), "OSMAG_REQUIRE_JOSM")


@pytest.fixture(scope="session")
def josm_gui_installed(josm_installed: None) -> None:
    from tests import josm as josm_module

    _require(f"a virtual X display for JOSM's window ({', '.join(josm_module.GUI_TOOLS)})",
             josm_module.gui_available(), "OSMAG_REQUIRE_JOSM")


@pytest.fixture(scope="session")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The project's wheel, built once per session from a copy of the source.

    A copy, because pip builds a local folder in place: builds in the checkout would leave build/
    (whose stale files a later wheel would ship) and race each other under pytest -n.
    """
    import shutil
    import subprocess
    import sys

    src, out = tmp_path_factory.mktemp("wheel-src"), tmp_path_factory.mktemp("wheel")
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy2(ROOT / name, src / name)
    shutil.copytree(ROOT / "osmag_wifi_spec", src / "osmag_wifi_spec",
                    ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", str(out),
                    str(src)], check=True, capture_output=True)
    (built,) = out.glob("osmag_wifi-*.whl")
    return built


@pytest.fixture(scope="session")
def samples() -> Path:
    return SAMPLES


HEADER = "<?xml version='1.0' encoding='UTF-8'?>\n<osm version='0.6' generator='JOSM'>\n"
ROOT_NODE = "  <node id='-1' action='modify' visible='true' lat='31.0' lon='121.0'>\n    <tag k='name' v='root' />\n  </node>\n"


@pytest.fixture
def osm_file(tmp_path: Path) -> Callable[..., Path]:
    """Write an .osm file from the given body (items between <osm> and </osm>)."""
    counter = iter(range(1000))

    def make(body: str, *, root: bool = True, header: str = HEADER, name: str | None = None) -> Path:
        path = tmp_path / (name or f"map{next(counter)}.osm")
        path.write_text(header + (ROOT_NODE if root else "") + body + "</osm>\n", encoding="utf-8")
        return path

    return make
