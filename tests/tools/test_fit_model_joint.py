"""``osmag-tool fit-model`` without ``--aps`` and ``simulate``'s radio worlds, as a user runs them."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.wifi import TX_OFFSET_KEY
from osmag_wifi_spec.tools.main import app


@pytest.fixture(scope="module")
def world(samples: Path, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """A survey of the sample in a world unlike the defaults, and the true APs."""
    d = tmp_path_factory.mktemp("joint")
    building = str(samples / "building.osm")
    result = CliRunner().invoke(app, [
        "simulate", building, "--aps", building, "-o", str(d / "survey.osm"), "--points", "300", "--seed", "4",
        "--rssi0", "-42", "--exponent", "2.8", "--floor-loss", "20", "--tx-offsets", "3", "--rx-offset", "-2",
        "--truth-out", str(d / "truth.osm")])
    assert result.exit_code == 0, result.output
    return {"survey": d / "survey.osm", "truth": d / "truth.osm", "dir": d}


def test_simulate_records_its_world_on_the_root_node(world: dict[str, Path]) -> None:
    root = OsmAgMap.from_document(read_osm(world["survey"])).root
    assert root is not None
    tags = {k.removeprefix("osmAG:WiFi:simulation:"): v for k, v in root.tags
            if k.startswith("osmAG:WiFi:simulation:")}
    assert tags == {"RSSI0": "-42", "n": "2.8", "wall_loss": "6", "wall_spread": "0.35", "floor_loss": "20",
                    "tx_offset_sd": "3", "rx_offset": "-2", "sigma": "6", "seed": "4", "points": "300",
                    "survey": "all", "outline_wall_loss": "6"}


def test_simulate_hears_the_world_it_is_given(samples: Path, runner: CliRunner, tmp_path: Path) -> None:
    building = str(samples / "building.osm")

    def readings(*extra: str) -> dict[tuple[float, float, str], float]:
        out = tmp_path / f"s{len(list(tmp_path.iterdir()))}.osm"
        result = runner.invoke(app, ["simulate", building, "--aps", building, "-o", str(out), "--points", "150",
                                     "--seed", "3", *extra])
        assert result.exit_code == 0, result.output
        fps = OsmAgMap.from_document(read_osm(out)).fingerprints
        return {(round(fp.x, 2), round(fp.y, 2), b): float(r) for fp in fps
                for b, r in zip(fp.bssids, fp.rssi, strict=True)}

    def shift(other: dict[tuple[float, float, str], float]) -> float:
        both = plain.keys() & other.keys()
        return sum(other[k] - plain[k] for k in both) / len(both)

    plain = readings()
    # The same seed draws the same noise: readings heard in both differ by the world alone.
    assert shift(readings("--rx-offset", "10")) == pytest.approx(10.0, abs=0.5)
    assert shift(readings("--exponent", "3.4")) < -5.0


def test_simulate_drives_the_corridors_only(samples: Path, runner: CliRunner, tmp_path: Path) -> None:
    building = samples / "building.osm"
    out = tmp_path / "corridors.osm"
    result = runner.invoke(app, ["simulate", str(building), "--aps", str(building), "-o", str(out),
                                 "--points", "100", "--corridors-only"])
    assert result.exit_code == 0, result.output
    m = OsmAgMap.from_document(read_osm(out))
    corridors = [a.valid_polygon for a in m.areas if a.area_type == "corridor"]
    import shapely

    assert m.fingerprints and all(any(c is not None and c.contains(shapely.Point(fp.x, fp.y)) for c in corridors)
                                  for fp in m.fingerprints)


def test_fit_model_without_aps_stores_a_model_localize_aps_uses(world: dict[str, Path], runner: CliRunner) -> None:
    d = world["dir"]
    result = runner.invoke(app, ["fit-model", str(world["survey"]), "-o", str(d / "fitted.osm")])
    assert result.exit_code == 0, result.output
    assert "3 APs placed from the survey alone" in result.output and "convergence:" in result.output
    assert "transmit offsets:" in result.output and "±" in result.output
    root = OsmAgMap.from_document(read_osm(d / "fitted.osm")).root
    assert root is not None and root.get("osmAG:WiFi:model:method") == "self-calibrated"
    assert float(root.get("osmAG:WiFi:model:5G:n") or 0) == pytest.approx(2.8, abs=0.8)
    placed = runner.invoke(app, ["localize-aps", str(d / "fitted.osm"), "-o", str(d / "apmap.osm"),
                                 "--truth", str(world["truth"]), "-f", "json"])
    assert placed.exit_code == 0, placed.output
    assert "no fitted model" not in placed.output
    assert len(OsmAgMap.from_document(read_osm(d / "apmap.osm")).access_points) == 3


def test_localize_aps_writes_each_aps_transmit_offset(world: dict[str, Path], runner: CliRunner) -> None:
    d = world["dir"]
    fitted = d / "fitted-tx.osm"
    assert runner.invoke(app, ["fit-model", str(world["survey"]), "-o", str(fitted)]).exit_code == 0
    placed = runner.invoke(app, ["localize-aps", str(fitted), "-o", str(d / "tx.osm"), "-f", "json"])
    assert placed.exit_code == 0, placed.output
    reported = [ap["tx_offset_db"] for ap in json.loads(placed.stdout)["aps"]]
    stored = [float(ap.tags[TX_OFFSET_KEY]) for ap in OsmAgMap.from_document(read_osm(d / "tx.osm")).access_points]
    # The world sends with 3 dB of spread: the offsets differ, and what is reported is what is stored.
    assert len(stored) == 3 and max(stored) - min(stored) > 1.0
    assert sorted(stored) == pytest.approx(sorted(reported), abs=0.051)
    text = runner.invoke(app, ["localize-aps", str(d / "tx.osm"), "-o", str(d / "tx-again.osm")])
    assert "transmit offsets over the model: spread" in text.stdout
    # Placed again without them, the AP nodes lose their old offsets: those belonged to the old places.
    again = runner.invoke(app, ["localize-aps", str(d / "tx.osm"), "-o", str(d / "no-tx.osm"), "--no-tx-offsets",
                                "-f", "json"])
    assert again.exit_code == 0, again.output
    assert all(ap["tx_offset_db"] is None for ap in json.loads(again.stdout)["aps"])
    aps = OsmAgMap.from_document(read_osm(d / "no-tx.osm")).access_points
    assert len(aps) == 3 and not any(TX_OFFSET_KEY in ap.tags for ap in aps)


def test_fit_model_json_reports_the_self_calibration(world: dict[str, Path], runner: CliRunner) -> None:
    out = world["dir"] / "fitted-json.osm"
    result = runner.invoke(app, ["fit-model", str(world["survey"]), "-o", str(out), "-f", "json"])
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    sc = doc["self_calibration"]
    assert doc["stored"] == "self-calibrated" and set(doc["joint"]) == {"2G4", "5G"}
    assert sc["aps_placed"] == 3 and sc["aps_known"] == doc["known_aps"] == 0
    assert sc["rounds"] >= 2 and len(sc["aps"]) == 3
    assert all(ap["level"] in (1, 2) and ap["sigma_m"] > 0 for ap in sc["aps"])
    assert {"RSSI0", "n", "wall_loss", "floor_loss"} <= set(doc["joint"]["5G"]["se"])


def test_fit_model_names_a_known_ap_its_readings_put_elsewhere(world: dict[str, Path], runner: CliRunner,
                                                               tmp_path: Path) -> None:
    doc = read_osm(world["truth"])
    aps = [n for n in doc.elements("node") if n.get("osmAG:node:type") == "AP"]
    moved = aps[0]
    moved.set_position(moved.attrs["lat"], f"{float(moved.attrs['lon']) + 0.00025:.7f}")  # about 24 m east
    doc.write(tmp_path / "known.osm")
    result = runner.invoke(app, ["fit-model", str(world["survey"]), "--aps", str(tmp_path / "known.osm"),
                                 "--method", "joint", "-o", str(tmp_path / "fitted.osm")])
    assert result.exit_code == 0, result.output
    assert f"known AP node {moved.id} (level" in result.stderr and "from where its readings put it" in result.stderr


@pytest.mark.parametrize(("args", "message"), [
    (["--points", "20"], "20 fingerprint(s) with readings: fitting the model without known APs needs at least 30"),
    (["--points", "200", "--levels", "1"], "the survey covers level 1 only of the map's levels 1, 2"),
])
def test_fit_model_refuses_a_survey_that_cannot_identify_the_model(samples: Path, runner: CliRunner,
                                                                   tmp_path: Path, args: list[str],
                                                                   message: str) -> None:
    building = str(samples / "building.osm")
    survey = tmp_path / "survey.osm"
    assert runner.invoke(app, ["simulate", building, "--aps", building, "-o", str(survey), *args]).exit_code == 0
    out = tmp_path / "fitted.osm"
    result = runner.invoke(app, ["fit-model", str(survey), "-o", str(out)])
    assert result.exit_code == 2, result.output
    assert result.stderr.startswith(f"Error: {survey}: {message}") and result.stderr.count("\n") == 1
    assert not out.exists()


def test_fit_model_methods_that_need_known_aps_say_so(world: dict[str, Path], runner: CliRunner,
                                                      tmp_path: Path) -> None:
    result = runner.invoke(app, ["fit-model", str(world["survey"]), "-o", str(tmp_path / "x.osm"),
                                 "--method", "robust"])
    text = " ".join(result.output.replace("│", " ").split())  # the usage box wraps the message
    assert result.exit_code == 2 and "robust fits the model to known APs: give them with --aps" in text


def test_validate_checks_the_simulation_tags(world: dict[str, Path], runner: CliRunner, tmp_path: Path) -> None:
    doc = read_osm(world["survey"])
    root = OsmAgMap.from_document(doc).root
    assert root is not None
    root.set_tag("osmAG:WiFi:simulation:survey", "hallways")
    doc.write(tmp_path / "bad.osm")
    result = runner.invoke(app, ["validate", str(tmp_path / "bad.osm")])
    assert result.exit_code == 1 and "osmAG:WiFi:simulation:survey='hallways' is not one of all, corridors" in result.output


def test_a_survey_changed_during_the_fit_is_not_written_over(world: dict[str, Path], runner: CliRunner,
                                                             tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # fit-model writes the survey back from its file (no copy held): a file edited meanwhile must stop it.
    import shutil

    from osmag_wifi_spec.localization import selfcal

    survey = tmp_path / "survey.osm"
    shutil.copy(world["survey"], survey)
    fit = selfcal.self_calibrate

    def edited_meanwhile(*args, **kwargs):  # type: ignore[no-untyped-def]
        survey.write_bytes(survey.read_bytes().replace(b"</osm>", b"<!-- saved in JOSM -->\n</osm>"))
        return fit(*args, **kwargs)

    monkeypatch.setattr(selfcal, "self_calibrate", edited_meanwhile)
    out = tmp_path / "fitted.osm"
    result = runner.invoke(app, ["fit-model", str(survey), "-o", str(out)])
    assert result.exit_code == 2, result.output
    assert "changed since it was read" in result.output and "Traceback" not in result.output
    assert [p.name for p in tmp_path.iterdir()] == ["survey.osm"]  # no output, no temporary file
