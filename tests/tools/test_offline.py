"""``osmag-tool simulate``, ``fit-model`` and ``localize-aps`` on the sample: outputs, losslessness, errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.tools.main import app
from osmag_wifi_spec.validators import validate_path


@pytest.fixture(scope="module")
def offline(samples: Path, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """survey.osm (simulated), fitted.osm (with the model), apmap.osm (with the APs placed)."""
    d = tmp_path_factory.mktemp("offline")
    runner = CliRunner()
    building = str(samples / "building.osm")
    steps = [
        ["simulate", building, "--aps", building, "-o", str(d / "survey.osm"), "--points", "600", "--sigma", "4",
         "--seed", "2", "--truth-out", str(d / "truth.osm")],
        ["fit-model", str(d / "survey.osm"), "--aps", building, "-o", str(d / "fitted.osm")],
        ["localize-aps", str(d / "fitted.osm"), "-o", str(d / "apmap.osm")],
    ]
    for args in steps:
        result = runner.invoke(app, args)
        assert result.exit_code == 0, (args[0], result.output)
    bare = read_osm(samples / "building.osm")
    for el in list(bare.elements("node")):
        if el.get("osmAG:node:type"):
            bare.remove(el)
    bare.write(d / "bare.osm")
    return {name: d / f"{name}.osm" for name in ("survey", "fitted", "apmap", "truth", "bare")}


def test_simulate_writes_a_survey_without_the_truth(offline: dict[str, Path], samples: Path) -> None:
    survey = OsmAgMap.from_document(read_osm(offline["survey"]))
    assert survey.access_points == [] and len(survey.fingerprints) > 500
    assert all(fp.tags["level"] == str(fp.level) for fp in survey.fingerprints)
    new = [fp for fp in survey.fingerprints if fp.element.attrs.get("action") == "modify"]
    assert len(new) >= 500 and all(fp.id < 0 for fp in new)
    truth = OsmAgMap.from_document(read_osm(offline["truth"]))
    assert all(set(ap.bssids) == {"2G4", "5G"} for ap in truth.access_points)
    assert not [f for f in validate_path(offline["survey"]).findings if f.severity == "error"]


def test_fit_model_stores_the_model_and_changes_nothing_else(offline: dict[str, Path], samples: Path,
                                                            runner: CliRunner, tmp_path: Path) -> None:
    before, after = read_osm(offline["survey"]), read_osm(offline["fitted"])
    root = OsmAgMap.from_document(after).root
    assert root is not None and root.get("osmAG:WiFi:model:method") == "joint-censored"
    assert float(root.get("osmAG:WiFi:model:5G:n") or 0) == pytest.approx(2.4, abs=0.4)
    changed = [(a.kind, a.id) for a, b in zip(before.elements(), after.elements(), strict=True)
               if a.raw != b.raw]
    assert changed == [("node", root.id)]
    out = runner.invoke(app, ["fit-model", str(offline["survey"]), "--aps", str(samples / "building.osm"),
                              "-o", str(tmp_path / "two-stage.osm"), "--format", "json", "--method", "two-stage"])
    doc = json.loads(out.stdout)
    assert doc["stored"] == "two-stage" and set(doc["censored"]) == {"2G4", "5G"}
    assert {"RSSI0", "n", "wall_loss", "floor_loss", "sigma", "se"} <= set(doc["censored"]["5G"])
    assert doc["links"] > 1000 and doc["censored_links"] > 0
    assert doc["known_aps"] == len(OsmAgMap.from_document(read_osm(samples / "building.osm")).access_points)


def test_localize_aps_writes_ap_nodes_and_keeps_everything_else(offline: dict[str, Path]) -> None:
    before, after = read_osm(offline["fitted"]), read_osm(offline["apmap"])
    kept = {(el.kind, el.id): el.raw for el in before.elements()}
    assert all(kept[(el.kind, el.id)] == el.raw for el in after.elements() if (el.kind, el.id) in kept)
    assert set(kept) <= {(el.kind, el.id) for el in after.elements()}
    aps = OsmAgMap.from_document(after).access_points
    assert len(aps) == 3 and all(ap.id < 0 and ap.element.attrs.get("action") == "modify" for ap in aps)
    tags = aps[0].tags
    assert {"osmAG:WiFi:AP:level", "osmAG:WiFi:AP:sigma_m", "osmAG:WiFi:AP:evidence", "osmAG:WiFi:AP:height",
            "osmAG:WiFi:AP:source"} <= set(tags) and set(aps[0].bssids) == {"2G4", "5G"}
    # JOSM's level filter reads level: each AP carries its own.
    assert [ap.tags["level"] for ap in aps] == [str(ap.level) for ap in aps] and {ap.level for ap in aps} == {1, 2}
    assert not [f for f in validate_path(offline["apmap"]).findings if f.severity == "error"]


def test_localize_aps_again_updates_instead_of_duplicating(offline: dict[str, Path], tmp_path: Path,
                                                           runner: CliRunner) -> None:
    again = tmp_path / "again.osm"
    result = runner.invoke(app, ["localize-aps", str(offline["apmap"]), "-o", str(again)])
    assert result.exit_code == 0 and "(0 added, 3 updated)" in result.stdout
    assert len(OsmAgMap.from_document(read_osm(again)).access_points) == 3


def test_an_update_keeps_what_the_mapper_added(offline: dict[str, Path], tmp_path: Path,
                                              runner: CliRunner) -> None:
    doc = read_osm(offline["apmap"])
    node = next(n for n in doc.elements("node") if n.get("osmAG:node:type") == "AP")
    node.set_tag("osmAG:WiFi:BSSID:6G:0", "de:ad:be:ef:00:01")  # a radio the survey never heard
    node.set_tag("osmAG:WiFi:AP:height", "2.2")
    node.set_tag("note", "behind the ceiling panel")
    edited, again = tmp_path / "edited.osm", tmp_path / "again.osm"
    doc.write(edited)
    result = runner.invoke(app, ["localize-aps", str(edited), "-o", str(again)])
    assert result.exit_code == 0, result.output
    after = read_osm(again).nodes[node.id]
    assert after.get("osmAG:WiFi:BSSID:6G:0") == "de:ad:be:ef:00:01"
    assert after.get("osmAG:WiFi:AP:height") == "2.2" and after.get("note") == "behind the ceiling panel"
    assert after.get("osmAG:WiFi:AP:source") == "estimated"


def test_surveyed_aps_are_not_moved(offline: dict[str, Path], tmp_path: Path, runner: CliRunner) -> None:
    doc = read_osm(offline["apmap"])
    node = next(n for n in doc.elements("node") if n.get("osmAG:node:type") == "AP")
    node.set_tag("osmAG:WiFi:AP:source", "surveyed")
    node.set_position("31.0001", "121.0001")
    edited, again = tmp_path / "edited.osm", tmp_path / "again.osm"
    doc.write(edited)
    result = runner.invoke(app, ["localize-aps", str(edited), "-o", str(again), "-f", "json"])
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["known_kept"] == 1
    after = read_osm(again).nodes[node.id]
    assert (after.attrs["lat"], after.attrs["lon"]) == ("31.0001", "121.0001")


def test_known_aps_are_kept_as_they_are(offline: dict[str, Path], samples: Path, tmp_path: Path,
                                        runner: CliRunner) -> None:
    out = tmp_path / "known.osm"
    result = runner.invoke(app, ["localize-aps", str(offline["fitted"]), "-o", str(out), "--known",
                                 str(samples / "building.osm"), "--format", "json"])
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert doc["placed"] == 0 and doc["known_kept"] == 3
    known = {ap.element.attrs["lat"]: ap.tags for ap in OsmAgMap.from_document(read_osm(samples / "building.osm"))
             .access_points}
    written = {ap.element.attrs["lat"]: ap.tags for ap in OsmAgMap.from_document(read_osm(out)).access_points}
    # As they are, and with the level tag JOSM's level filter reads.
    assert written == {lat: {**tags, "level": tags["osmAG:WiFi:AP:level"]} for lat, tags in known.items()}


def test_localize_aps_truth_comparison(offline: dict[str, Path], runner: CliRunner) -> None:
    args = ["localize-aps", str(offline["fitted"]), "-o", str(offline["apmap"]), "--overwrite", "--truth",
            str(offline["truth"])]
    text = runner.invoke(app, args)
    assert text.exit_code == 0, text.output
    assert "against the truth: 3 of 3 true APs placed" in text.stdout
    assert "wall-aware" in text.stdout and "plain" in text.stdout and "per AP" in text.stdout
    doc = json.loads(runner.invoke(app, [*args, "--format", "json"]).stdout)
    summary = doc["truth"]["wall-aware"]
    assert summary["n"] == 3 and summary["floor_accuracy"] == 1.0 and summary["mean_m"] < 3.0
    assert set(doc["truth"]) == {"wall-aware", "plain"} and len(doc["aps"]) == 3
    assert doc["size"]["ap_bytes"] / doc["size"]["ap_nodes"] < 1000 and doc["size"]["ratio"] > 50


@pytest.mark.parametrize(
    ("args", "code", "words"),
    [
        (["localize-aps", "{building}", "-o", "{tmp}/x.osm"], 0, ""),  # the sample's own fingerprints
        (["localize-aps", "{tmp}/nope.osm", "-o", "{tmp}/x.osm"], 2, "no such file"),
        (["localize-aps", "{fitted}", "-o", "{tmp}/x.osm", "--known", "{survey}"], 2, "has no AP nodes"),
        (["localize-aps", "{fitted}", "-o", "{apmap}"], 2, "--overwrite"),
        (["localize-aps", "{fitted}", "-o", "{fitted}", "--overwrite"], 2, "the output is also the input"),
        (["fit-model", "{survey}", "--aps", "{survey}", "-o", "{tmp}/x.osm"], 2, "has no AP nodes"),
        (["fit-model", "{bare}", "--aps", "{building}", "-o", "{tmp}/x.osm"], 2, "has no fingerprint nodes"),
        (["localize-aps", "{bare}", "-o", "{tmp}/x.osm"], 2, "has no fingerprint nodes"),
        (["simulate", "{building}", "--aps", "{building}", "-o", "{tmp}/x.osm", "--levels", "one"], 2, "--levels"),
        (["simulate", "{building}", "--aps", "{building}", "-o", "{tmp}/x.osm", "--levels", "9"], 2,
         "--levels: 9 is not a level"),
    ],
)
def test_bad_input(offline: dict[str, Path], samples: Path, tmp_path: Path, runner: CliRunner, args: list[str],
                   code: int, words: str) -> None:
    names = {k: str(v) for k, v in offline.items()} | {"building": str(samples / "building.osm"), "tmp": str(tmp_path)}
    result = runner.invoke(app, [a.format(**names) for a in args])
    assert result.exit_code == code, result.output
    assert words in result.output and "Traceback" not in result.output
    if code:
        assert not (tmp_path / "x.osm").exists(), "no output on failure"


def _flat(text: str) -> str:
    # Usage errors come in a box, wrapped: compare with the whitespace collapsed.
    return " ".join(text.replace("│", " ").split())


@pytest.mark.parametrize(("option", "words"), [
    (["--sigma", "inf"], "Invalid value for '--sigma': inf is not a number of dB from 0 to 30"),
    (["--sigma", "1e300"], "Invalid value for '--sigma': 1e+300 is not a number of dB from 0 to 30"),
    (["--sigma", "nan"], "Invalid value for '--sigma': nan is not a number of dB from 0 to 30"),
    (["--sigma", "-1"], "Invalid value for '--sigma': -1 is not a number of dB from 0 to 30"),
    (["--seed", "-1"], "Invalid value for '--seed'"),
    (["--levels", ","], "Invalid value for --levels: ',' is not a list of level numbers"),
    (["--points", "0"], "Invalid value for '--points'"),
])
def test_simulate_refuses_bad_numbers_as_usage_errors(samples: Path, runner: CliRunner, tmp_path: Path,
                                                      option: list[str], words: str) -> None:
    building = str(samples / "building.osm")
    result = runner.invoke(app, ["simulate", building, "--aps", building, "-o", str(tmp_path / "x.osm"), *option])
    assert result.exit_code == 2, result.output
    assert words in _flat(result.output), result.output
    assert "building.osm:" not in result.output, "the option is to blame, not the map"
    assert "Traceback" not in result.output and list(tmp_path.iterdir()) == []


def test_simulate_refuses_one_file_for_both_outputs(samples: Path, runner: CliRunner, tmp_path: Path) -> None:
    building, out = str(samples / "building.osm"), tmp_path / "x.osm"
    out.symlink_to(tmp_path / "target.osm")  # the same file by another name
    result = runner.invoke(app, ["simulate", building, "--aps", building, "-o", str(tmp_path / "target.osm"),
                                 "--truth-out", str(out), "-n", "5"])
    assert result.exit_code == 2, result.output
    # The box may wrap the long temporary path anywhere, even inside a word: compare without any spaces.
    expected = f"Invalid value for --truth-out: {out} is also the survey's output (-o)"
    assert expected.replace(" ", "") in "".join(_flat(result.output).split())
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.osm"]


def test_simulate_writes_neither_output_when_the_truth_cannot_be_written(samples: Path, runner: CliRunner,
                                                                        tmp_path: Path) -> None:
    building, out = str(samples / "building.osm"), tmp_path / "survey.osm"
    (tmp_path / "file").write_text("")
    result = runner.invoke(app, ["simulate", building, "--aps", building, "-o", str(out),
                                 "--truth-out", str(tmp_path / "file" / "truth.osm"), "-n", "5"])
    assert result.exit_code == 2, result.output
    assert result.stderr == f"Error: {tmp_path / 'file' / 'truth.osm'}: {tmp_path / 'file'} is not a folder " \
                            "(give a path inside a folder)\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"], "no survey, no temporary file"


def test_simulate_says_when_the_map_holds_fewer_positions_than_asked(samples: Path, runner: CliRunner,
                                                                    tmp_path: Path) -> None:
    building, out = str(samples / "building.osm"), tmp_path / "x.osm"
    result = runner.invoke(app, ["simulate", building, "--aps", building, "-o", str(out), "-n", "100000"])
    assert result.exit_code == 0, result.output
    written = len(OsmAgMap.from_document(read_osm(out)).fingerprints)
    assert written < 100000
    assert "not the 100000 asked for" in _flat(result.output) and "heard no AP" not in result.output
    # APs 2 km away: the same positions, but none hears anything.
    far = tmp_path / "far.osm"
    doc = read_osm(samples / "building.osm")
    for node in doc.elements("node"):
        if node.get("osmAG:node:type") == "AP":
            node.set_position(float(node.attrs["lat"]) + 0.02, node.attrs["lon"])
    doc.write(far)
    silent = runner.invoke(app, ["simulate", building, "--aps", str(far), "-o", str(tmp_path / "y.osm"), "-n", "50"])
    assert silent.exit_code == 0, silent.output
    assert "50 of 50 positions heard no AP" in _flat(silent.output) and "at most" not in silent.output


def test_a_noisy_simulation_still_validates(samples: Path, runner: CliRunner, tmp_path: Path) -> None:
    building, out = str(samples / "building.osm"), tmp_path / "x.osm"
    result = runner.invoke(app, ["simulate", building, "--aps", building, "-o", str(out), "--sigma", "30"])
    assert result.exit_code == 0, result.output
    rssi = [r for fp in OsmAgMap.from_document(read_osm(out)).fingerprints for r in fp.rssi.tolist()]
    assert max(rssi) == 0.0, "30 dB of shadowing next to an AP saturates the receiver"
    assert "RSSI_OUT_OF_RANGE" not in {f.code for f in validate_path(out).findings}


@pytest.fixture(scope="module")
def small(samples: Path, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """A 100-point simulated survey (survey.osm) and the same with every reading -60 dBm (flat.osm).

    The flat one has no path loss to fit. Fitting it is what these tests are about, and on the
    600-point survey of :func:`offline` such a fit runs 50-100 times longer for the same verdict.
    """
    d = tmp_path_factory.mktemp("small")
    building = str(samples / "building.osm")
    result = CliRunner().invoke(app, ["simulate", building, "--aps", building, "-o", str(d / "survey.osm"),
                                      "--points", "100", "--sigma", "4", "--seed", "2"])
    assert result.exit_code == 0, result.output
    doc = read_osm(d / "survey.osm")
    for node in doc.elements("node"):
        for k, _ in node.tags:
            if k.startswith("osmAG:WiFi:RSSI:"):
                node.set_tag(k, "-60")
    doc.write(d / "flat.osm")
    return {"survey": d / "survey.osm", "flat": d / "flat.osm"}


def test_fit_model_says_when_the_stored_fit_stopped_at_its_bounds(small: dict[str, Path], samples: Path,
                                                                 runner: CliRunner, tmp_path: Path) -> None:
    flat = small["flat"]
    args = ["fit-model", str(flat), "--aps", str(samples / "building.osm"), "--method", "robust"]
    result = runner.invoke(app, [*args, "-o", str(tmp_path / "fitted.osm")])
    assert result.exit_code == 0, result.output
    assert "n (5G)" in result.output and "stopped at the fit's bounds" in result.output
    normal = runner.invoke(app, ["fit-model", str(small["survey"]), "--aps", str(samples / "building.osm"),
                                 "-o", str(tmp_path / "normal.osm")])
    assert normal.exit_code == 0 and "bounds" not in normal.output
    data = json.loads(runner.invoke(app, [*args, "-o", str(tmp_path / "j.osm"), "--format", "json"]).stdout)
    assert data["robust"]["5G"]["at_bound"] == ["n"], "a wall loss of 0 is no search limit"


def test_fit_model_refuses_to_store_a_fit_no_command_could_load(small: dict[str, Path], samples: Path,
                                                                runner: CliRunner, tmp_path: Path) -> None:
    # The two-stage fit's n comes out about 0, outside the spec's range.
    flat = small["flat"]
    out = tmp_path / "fitted.osm"
    result = runner.invoke(app, ["fit-model", str(flat), "--aps", str(samples / "building.osm"), "-o", str(out),
                                 "--method", "two-stage"])
    assert result.exit_code == 2, result.output
    assert result.stderr.startswith(f"Error: {flat}: the two-stage fit gives no usable model: n=")
    assert "is outside 0.5..10" in result.stderr and not out.exists()
