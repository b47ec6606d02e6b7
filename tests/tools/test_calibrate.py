"""``osmag-tool calibrate`` and ``evaluate --cv`` with the AP-map localizer, on the sample."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.localization.propagation import PropagationModel
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.tools.main import app


@pytest.fixture
def files(samples: Path, tmp_path: Path) -> dict[str, str]:
    bare = read_osm(samples / "building.osm")
    for el in list(bare.elements("node")):
        if el.get("osmAG:node:type") == "fingerprint":
            bare.remove(el)
    bare.write(tmp_path / "no-scans.osm")
    return {"building": str(samples / "building.osm"), "tmp": str(tmp_path), "bare": str(tmp_path / "no-scans.osm")}


def test_calibrate_stores_the_settings_and_changes_nothing_else(files: dict[str, str], runner: CliRunner,
                                                                tmp_path: Path) -> None:
    out = tmp_path / "calibrated.osm"
    result = runner.invoke(app, ["calibrate", files["building"], "--scans", files["building"], "-o", str(out),
                                 "--format", "json"])
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert doc["scans"] == 34 and len(doc["tried"]) >= 13 + 7
    chosen = next(t for t in doc["tried"]
                  if (t["rx_offset"], t["sigma_slope"]) == (doc["rx_offset"], doc["sigma_slope"]))
    through = [t["mean_error_m"] for t in doc["tried"]
               if doc["rx_offset"] == t["rx_offset"] or doc["sigma_slope"] == t["sigma_slope"]]
    assert chosen["mean_error_m"] == min(through), "the search stops where neither grid improves"
    before, after = read_osm(Path(files["building"])), read_osm(out)
    m = OsmAgMap.from_document(after)
    assert m.root is not None
    changed = [(a.kind, a.id) for a, b in zip(before.elements(), after.elements(), strict=True) if a.raw != b.raw]
    assert changed == [("node", m.root.id)]
    model = PropagationModel.from_tags(m.root.tag_dict())
    assert model is not None
    assert model.fix_sigma_scale == pytest.approx(doc["fix_sigma_scale"], abs=1e-3)
    assert model.default.sigma_slope == doc["sigma_slope"] and model.rx_offset == doc["rx_offset"]
    # The model it was tuned for stays as it was.
    original = OsmAgMap.from_document(before).root
    assert original is not None
    was = PropagationModel.from_tags(original.tag_dict())
    assert was is not None
    params = ("rssi0", "n", "wall_loss", "floor_loss", "sigma", "max_walls")
    assert [getattr(model.default, p) for p in params] == [getattr(was.default, p) for p in params]
    evaluated = runner.invoke(app, ["evaluate", "-m", str(out), "-t", files["building"], "-f", "json"])
    assert 0.5 <= json.loads(evaluated.stdout)["within_sigma"] <= 0.75


def test_a_map_without_a_model_gets_the_papers_with_the_settings(files: dict[str, str], runner: CliRunner,
                                                                 tmp_path: Path) -> None:
    doc = read_osm(Path(files["building"]))
    root = OsmAgMap.from_document(doc).root
    assert root is not None
    root.replace_tags([(k, v) for k, v in root.tags if not k.startswith("osmAG:WiFi:model:")])
    doc.write(tmp_path / "no-model.osm")
    out = tmp_path / "calibrated.osm"
    result = runner.invoke(app, ["calibrate", str(tmp_path / "no-model.osm"), "--scans", files["building"],
                                 "-o", str(out)])
    assert result.exit_code == 0, result.output
    root = OsmAgMap.from_document(read_osm(out)).root
    assert root is not None
    model = PropagationModel.from_tags(root.tag_dict())
    # Without the paper's one-wall cap stored too, the map would now mean "every wall counts".
    assert model is not None and model.default.max_walls == 1 and model.default.rssi0 == -28.79
    assert root.get("osmAG:WiFi:model:method") == "paper"


def test_evaluate_cv_calibrates_each_fold_on_the_others(files: dict[str, str], runner: CliRunner) -> None:
    result = runner.invoke(app, ["evaluate", "-m", files["building"], "-t", files["building"], "--cv", "3"])
    assert result.exit_code == 0, result.output
    assert "3-fold, calibrated on the other folds" in result.output and "calibrated per fold" in result.output
    doc = json.loads(runner.invoke(app, ["evaluate", "-m", files["building"], "-t", files["building"], "--cv", "3",
                                         "-f", "json"]).stdout)
    assert doc["n"] == 34 and doc["failed"] == 0 and len(doc["calibrations"]) == 3
    assert sorted(c["scans"] for c in doc["calibrations"]) == [22, 23, 23]


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["calibrate", "{building}", "--scans", "{bare}", "-o", "{tmp}/x.osm"], "has no fingerprint nodes"),
        (["calibrate", "{bare}", "--scans", "{tmp}/nope.osm", "-o", "{tmp}/x.osm"], "no such file"),
        (["calibrate", "{building}", "--scans", "{building}", "-o", "{bare}"], "--overwrite"),
        (["calibrate", "{building}", "--scans", "{building}", "-o", "{building}", "--overwrite"],
         "the output is also the input"),
        (["evaluate", "-m", "{building}", "--cv", "3"], "needs --test"),
        (["evaluate", "-m", "{building}", "-t", "{building}", "--cv", "99"], "99 folds for 34 test scans"),
        (["evaluate", "-m", "{building}", "-t", "{building}", "--cv", "3", "--method", "centroid"],
         "--cv works with --method ap, knn or horus"),
    ],
)
def test_bad_input(files: dict[str, str], runner: CliRunner, tmp_path: Path, args: list[str], words: str) -> None:
    result = runner.invoke(app, [a.format(**files) for a in args])
    assert result.exit_code == 2, result.output
    assert words in result.output and "Traceback" not in result.output
    assert not (tmp_path / "x.osm").exists(), "no output on failure"
