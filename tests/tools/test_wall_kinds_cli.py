"""Wall kinds from the command line: simulate's outline loss, fit-model's report, localize-aps with the model."""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path

import jsonschema
import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.model.osmag import read_map
from osmag_wifi_spec.tools.main import app
from tests.mapkit import two_buildings

SCHEMA = json.loads(resources.files("osmag_wifi_spec.spec").joinpath("schemas/output/fit-model.schema.json")
                    .read_text("utf-8"))


@pytest.fixture(scope="module")
def worlds(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """The two-building campus, a survey where outline walls take 15 dB (others 5) and its fitted model."""
    d = tmp_path_factory.mktemp("wall-kinds")
    campus = two_buildings().write(d / "campus.osm")
    steps = [
        ["simulate", str(campus), "--aps", str(campus), "-o", str(d / "survey.osm"), "--points", "2000",
         "--seed", "3", "--sigma", "4", "--wall-loss", "5", "--outline-wall-loss", "15", "--wall-spread", "0"],
        ["fit-model", str(d / "survey.osm"), "--aps", str(campus), "-o", str(d / "fitted.osm")],
    ]
    for args in steps:
        result = CliRunner().invoke(app, args)
        assert result.exit_code == 0, (args[0], result.output)
    return {"campus": campus, "survey": d / "survey.osm", "fitted": d / "fitted.osm", "dir": d}


def test_simulate_records_the_outline_loss(worlds: dict[str, Path]) -> None:
    root = read_map(worlds["survey"]).root
    assert root is not None
    tags = root.tag_dict()
    assert tags["osmAG:WiFi:simulation:outline_wall_loss"] == "15"
    assert tags["osmAG:WiFi:simulation:wall_loss"] == "5"


@pytest.mark.parametrize("args", [["--outline-wall-loss", "-3"], ["--outline-wall-loss", "x"],
                                  ["--wall-loss", "0", "--outline-wall-loss", "10"]])
def test_simulate_refuses_a_bad_outline_loss(worlds: dict[str, Path], runner: CliRunner, tmp_path: Path,
                                             args: list[str]) -> None:
    campus = str(worlds["campus"])
    result = runner.invoke(app, ["simulate", campus, "--aps", campus, "-o", str(tmp_path / "s.osm"), *args])
    assert result.exit_code == 2, result.output
    assert "--outline-wall-loss" in result.output and "Traceback" not in result.output
    assert not (tmp_path / "s.osm").exists()


def test_fit_model_stores_and_reports_the_kept_kind(worlds: dict[str, Path], runner: CliRunner,
                                                    tmp_path: Path) -> None:
    root = read_map(worlds["fitted"]).root
    assert root is not None
    tags = root.tag_dict()
    assert float(tags["osmAG:WiFi:model:2G4:wall_loss:outline"]) > 2 * float(tags["osmAG:WiFi:model:2G4:wall_loss"])
    args = ["fit-model", str(worlds["survey"]), "--aps", str(worlds["campus"]), "-o", str(tmp_path / "f.osm")]
    text = runner.invoke(app, args)
    assert text.exit_code == 0, text.output
    assert "outline walls: a loss of their own" in text.stdout and " ± " in text.stdout
    report = runner.invoke(app, [*args, "--format", "json", "--overwrite"])
    assert report.exit_code == 0, report.output
    doc = json.loads(report.stdout)
    jsonschema.validate(doc, SCHEMA)
    (trial,) = doc["wall_kinds"]
    assert trial["kind"] == "outline" and trial["kept"] and trial["heldout_t"] >= 2
    assert "outline" in doc["censored"]["2G4"]["wall_loss_by_kind"]
    assert "wall_loss:outline" in doc["censored"]["2G4"]["se"]


def test_localize_aps_places_the_aps_with_the_kinds_losses(worlds: dict[str, Path], runner: CliRunner) -> None:
    out = worlds["dir"] / "aps.osm"
    result = runner.invoke(app, ["localize-aps", str(worlds["fitted"]), "-o", str(out), "--truth",
                                 str(worlds["campus"]), "--format", "json"])
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    placed = doc["truth"]["wall-aware"]
    assert placed["n"] == 16 and placed["failed"] == 0, "both radios of the 8 APs"
    assert placed["mean_m"] < 2.5 and placed["floor_accuracy"] == 1.0


def test_a_bad_outline_loss_on_the_root_node_exits_2(worlds: dict[str, Path], runner: CliRunner,
                                                     tmp_path: Path) -> None:
    text = worlds["fitted"].read_text("utf-8")
    key = "k='osmAG:WiFi:model:2G4:wall_loss:outline' v='"
    start = text.index(key) + len(key)
    bad = tmp_path / "bad.osm"
    bad.write_text(text[:start] + "lots" + text[text.index("'", start):], "utf-8")
    result = runner.invoke(app, ["localize-aps", str(bad), "-o", str(tmp_path / "aps.osm")])
    assert result.exit_code == 2, result.output
    assert "wall_loss:outline=lots" in result.output and "Traceback" not in result.output
    assert not (tmp_path / "aps.osm").exists()


@pytest.mark.parametrize(("value", "why"), [("-3", "not a non-negative number"), ("250", "outside 0..100")])
def test_validate_reports_a_bad_outline_loss(worlds: dict[str, Path], runner: CliRunner, tmp_path: Path,
                                             value: str, why: str) -> None:
    text = worlds["fitted"].read_text("utf-8")
    key = "k='osmAG:WiFi:model:5G:wall_loss:outline' v='"
    start = text.index(key) + len(key)
    bad = tmp_path / "bad.osm"
    bad.write_text(text[:start] + value + text[text.index("'", start):], "utf-8")
    result = runner.invoke(app, ["validate", str(bad), "--format", "json"])
    doc = json.loads(result.stdout)
    found = [f for f in doc["files"][0]["findings"] if f["code"] == "MODEL_INVALID"]
    assert len(found) == 1 and "osmAG:WiFi:model:5G:wall_loss:outline" in found[0]["message"], found
    assert why in found[0]["message"] and value in found[0]["message"]
