"""``fit-model`` learns the localizer's uncertainty from its survey, held out, and stores it with the model."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.localization.propagation import PropagationModel
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.tools.main import app


@pytest.fixture(scope="module")
def world(samples: Path, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """A survey of the sample in a world the model cannot capture: walls 80 % apart, 5 dB transmit offsets."""
    d = tmp_path_factory.mktemp("uncertainty")
    building = str(samples / "building.osm")
    result = CliRunner().invoke(app, [
        "simulate", building, "--aps", building, "-o", str(d / "survey.osm"), "--points", "300", "--seed", "4",
        "--sigma", "8", "--wall-spread", "0.8", "--tx-offsets", "5", "--truth-out", str(d / "truth.osm")])
    assert result.exit_code == 0, result.output
    return {"survey": d / "survey.osm", "truth": d / "truth.osm", "dir": d}


def _stored(path: Path) -> PropagationModel:
    model = PropagationModel.from_tags(dict(OsmAgMap.from_document(read_osm(path)).root.tags))  # type: ignore[union-attr]
    assert model is not None
    return model


@pytest.mark.parametrize("aps", [False, True], ids=["joint", "known APs"])
def test_fit_model_stores_the_held_out_settings_on_the_root_node(world: dict[str, Path], runner: CliRunner,
                                                                 aps: bool) -> None:
    d = world["dir"]
    extra = ["--aps", str(world["truth"])] if aps else []
    outs = []
    for k in range(2):
        out = d / f"fitted-{aps}-{k}.osm"
        result = runner.invoke(app, ["fit-model", str(world["survey"]), *extra, "-o", str(out), "-f", "json"])
        assert result.exit_code == 0, result.output
        outs.append((out, json.loads(result.output)["held_out"]))
    (first, held), (second, again) = outs
    # The same survey gives the same settings, byte for byte.
    assert held == again and first.read_bytes() == second.read_bytes()
    assert held["learned"] and held["fixes"] >= 100 and held["folds"] == (1 if aps else 2)
    # The model does not know this world's offsets and wall spread: sigma_m needs widening.
    assert held["within_sigma_unscaled"] < 0.55 and held["fix_sigma_scale"] > 1.0
    model = _stored(first)
    assert model.fix_sigma_scale == pytest.approx(held["fix_sigma_scale"], abs=1e-3)
    assert model.level_temperature == pytest.approx(held["level_temperature"], abs=1e-3)


def test_fit_model_says_what_it_learned(world: dict[str, Path], runner: CliRunner) -> None:
    out = world["dir"] / "fitted-text.osm"
    result = runner.invoke(app, ["fit-model", str(world["survey"]), "--aps", str(world["truth"]), "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert "held out: 300 fingerprints (located on the known APs)" in result.output
    assert "with fix_sigma_scale" in result.output and "with level_temperature" in result.output
