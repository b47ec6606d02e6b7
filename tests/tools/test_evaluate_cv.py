"""evaluate: --method horus, --knn-style, and the walk and block splits of --cv for every learning method."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.tools.main import app


def _json(runner: CliRunner, *args: str) -> dict:  # type: ignore[type-arg]
    result = runner.invoke(app, ["evaluate", *args, "--format", "json"])
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)  # type: ignore[no-any-return]


def test_walks_and_blocks_hold_out_whole_areas(samples: Path, runner: CliRunner) -> None:
    b = str(samples / "building.osm")
    for method in ("knn", "horus"):
        runs = {cv: _json(runner, "--method", method, "--fingerprints", b, "--cv", cv)
                for cv in ("loo", "walks", "blocks:3")}
        assert runs["walks"]["folds"] == 2 and runs["blocks:3"]["folds"] == 3
        assert runs["loo"]["folds"] == 34
        # A held-out area has no near prints: the errors grow.
        assert runs["walks"]["mean_m"] > 1.5 * runs["loo"]["mean_m"]
        assert runs["blocks:3"]["mean_m"] > 1.5 * runs["loo"]["mean_m"]
        assert "leave-one-walk-out" in runs["walks"]["test"]


def test_the_ap_method_calibrates_on_the_other_walks(samples: Path, runner: CliRunner) -> None:
    b = str(samples / "building.osm")
    out = _json(runner, "--map", b, "--test", b, "--cv", "walks")
    assert out["folds"] == 2 and len(out["calibrations"]) == 2
    assert {c["scans"] for c in out["calibrations"]} == {34 - n for n in _walk_sizes(samples)}


def _walk_sizes(samples: Path) -> set[int]:
    from osmag_wifi_spec.io import read_map_document
    from osmag_wifi_spec.localization.walks import split_walks
    from osmag_wifi_spec.model.osmag import OsmAgMap

    m = OsmAgMap.from_document(read_map_document(samples / "building.osm"), warn=False)
    return {len(w) for w in split_walks(m.fingerprints)}


def test_knn_style_is_reported_and_changes_the_fixes(samples: Path, runner: CliRunner) -> None:
    b = str(samples / "building.osm")
    default = _json(runner, "--method", "knn", "--fingerprints", b, "--cv", "walks")
    union = _json(runner, "--method", "knn", "--fingerprints", b, "--cv", "walks", "--knn-style", "union")
    assert default["knn_style"] == "powed" and union["knn_style"] == "union"
    assert [p["x"] for p in default["points"]] != [p["x"] for p in union["points"]]


def test_scans_without_times_cannot_make_walks(tmp_path: Path, samples: Path, runner: CliRunner) -> None:
    text = (samples / "building.osm").read_text(encoding="utf-8")
    untimed = tmp_path / "untimed.osm"
    untimed.write_text("\n".join(line for line in text.splitlines() if "time_start_ns" not in line), encoding="utf-8")
    result = runner.invoke(app, ["evaluate", "--method", "knn", "--fingerprints", str(untimed), "--cv", "walks"])
    assert result.exit_code == 2, result.output
    assert "untimed.osm" in result.output and "time_start_ns" in result.output
    assert "Traceback" not in result.output
    blocks = runner.invoke(app, ["evaluate", "--method", "knn", "--fingerprints", str(untimed), "--cv", "blocks"])
    assert blocks.exit_code == 0, blocks.output
    assert "6 spatial blocks" in blocks.output


@pytest.mark.parametrize(("args", "message"), [
    (["--map", "{b}", "--test", "{b}", "--knn-style", "powed"], "--knn-style goes with --method knn"),
    (["--method", "horus", "--fingerprints", "{b}", "--knn-style", "scan", "--cv", "loo"], "--knn-style"),
    (["--method", "horus", "--cv", "loo"], "--method horus needs --fingerprints"),
    (["--method", "horus", "--fingerprints", "{b}", "--cv", "blocks:x"], "blocks:K"),
    (["--method", "horus", "--fingerprints", "{b}", "--cv", "blocks:99"], "99 folds for 34"),
    (["--method", "knn", "--fingerprints", "{b}", "--cv", "walk"], "walks"),
])
def test_usage_errors(samples: Path, runner: CliRunner, args: list[str], message: str) -> None:
    b = str(samples / "building.osm")
    result = runner.invoke(app, ["evaluate", *(a.replace("{b}", b) for a in args)])
    assert result.exit_code == 2, result.output
    assert message in result.output


@pytest.mark.realdata
@pytest.mark.slow
def test_on_real_walks_the_default_knn_beats_union_and_paper(real_data: Path, runner: CliRunner) -> None:
    db = str(real_data / "FingerprintedAreas.osm")
    mean = {style: _json(runner, "--method", "knn", "--fingerprints", db, "--cv", "walks",
                         *(["--knn-style", style] if style else []))["mean_m"] for style in ("", "union", "paper")}
    assert mean[""] < mean["paper"] < mean["union"]
    ap = _json(runner, "--map", str(real_data / "AP_MAP.osm"), "--test", db, "--cv", "walks")
    assert ap["folds"] == 5 and ap["mean_m"] < mean[""]


def test_a_test_file_that_is_the_database_is_named(samples: Path, runner: CliRunner) -> None:
    b = str(samples / "building.osm")
    result = runner.invoke(app, ["evaluate", "--method", "knn", "--fingerprints", b, "--test", b])
    assert result.exit_code == 0, result.output
    assert "34 of 34 test scans are also prints of" in result.stderr and "locate themselves at 0 m" in result.stderr
    held_out = runner.invoke(app, ["evaluate", "--method", "knn", "--fingerprints", b, "--cv", "walks"])
    assert "also prints of" not in held_out.stderr
