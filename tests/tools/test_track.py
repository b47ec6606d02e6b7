"""``osmag-tool track`` and ``osmag-tool evaluate --track``."""

from __future__ import annotations

import csv
import itertools
import json
import math
from pathlib import Path

import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.localization.walks import time_ns
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.tools.main import app
from osmag_wifi_spec.validators import validate_path


@pytest.fixture(scope="module")
def sample_scans(samples: Path, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[tuple[int, float, float]]]:
    """The sample's fingerprints as timed JSON-lines scans, and their (time, x, y) truth."""
    m = OsmAgMap.from_document(read_osm(samples / "building.osm"))
    fps = sorted(m.fingerprints, key=lambda fp: time_ns(fp) or 0)
    path = tmp_path_factory.mktemp("scans") / "walk.jsonl"
    lines = []
    for fp in fps:
        readings = [{"bssid": b, "rssi": float(r), **({} if math.isnan(f) else {"freq": float(f)})}
                    for b, r, f in zip(fp.bssids, fp.rssi.tolist(), fp.freq.tolist(), strict=True)]
        lines.append(json.dumps({"timestamp_ns": time_ns(fp), "readings": readings}))
    path.write_text("\n".join(lines) + "\n")
    return path, [(time_ns(fp) or 0, fp.x, fp.y) for fp in fps]


def _track(runner: CliRunner, samples: Path, scans: Path, out: Path, *extra: str):  # type: ignore[no-untyped-def]
    return runner.invoke(app, ["track", str(scans), "--map", str(samples / "building.osm"), "-o", str(out), *extra])


def test_track_writes_a_csv_row_per_scan(samples: Path, runner: CliRunner, tmp_path: Path,
                                         sample_scans: tuple[Path, list[tuple[int, float, float]]]) -> None:
    scans, truth = sample_scans
    out = tmp_path / "track.csv"
    result = _track(runner, samples, scans, out, "--max-gap", "1000")
    assert result.exit_code == 0, result.output
    assert "track 1: 34 scans" in result.stdout
    rows = list(csv.DictReader(out.read_text().splitlines()))
    assert list(rows[0]) == ["timestamp_ns", "track", "x", "y", "level", "lat", "lon", "sigma_m"]
    assert [int(r["timestamp_ns"]) for r in rows] == [t for t, _, _ in truth]
    errors = [math.hypot(float(r["x"]) - x, float(r["y"]) - y) for r, (_, x, y) in zip(rows, truth, strict=True)]
    assert sum(errors) / len(errors) < 4.0


def test_track_smoothed_geojson_and_osm(samples: Path, runner: CliRunner, tmp_path: Path,
                                        sample_scans: tuple[Path, list[tuple[int, float, float]]]) -> None:
    scans, _ = sample_scans
    gj = tmp_path / "track.geojson"
    assert _track(runner, samples, scans, gj, "--smooth", "--max-gap", "1000").exit_code == 0
    features = json.loads(gj.read_text())["features"]
    points = [f for f in features if f["geometry"]["type"] == "Point"]
    assert len(points) == 34 and all(f["properties"]["sigma_m"] > 0 for f in points)
    assert any(f["geometry"]["type"] == "LineString" for f in features)
    osm = tmp_path / "track.osm"
    result = _track(runner, samples, scans, osm, "--max-gap", "1000")
    assert result.exit_code == 0, result.output
    doc = read_osm(osm)
    assert doc.upload == "never"
    assert all(e.id < 0 and e.action == "modify" for e in doc.elements())
    assert sum(e.get("osmAG:node:type") == "fix" for e in doc.elements("node")) == 34
    # The track ways are not osmAG areas or passages: validate says so, and nothing else.
    assert {f.code for f in validate_path(osm).findings} == {"WAY_UNTYPED"}


def test_unsorted_and_duplicate_scans_are_said(samples: Path, runner: CliRunner, tmp_path: Path,
                                               sample_scans: tuple[Path, list[tuple[int, float, float]]]) -> None:
    lines = sample_scans[0].read_text().splitlines()
    shuffled = tmp_path / "shuffled.jsonl"
    shuffled.write_text("\n".join([lines[3], *lines[:3], lines[0], *lines[4:]]) + "\n")
    out = tmp_path / "t.csv"
    result = _track(runner, samples, shuffled, out, "--max-gap", "1000")
    assert result.exit_code == 0, result.output
    assert "not in time order" in result.output and "1 scan with the time of another merged" in result.output
    assert len(out.read_text().splitlines()) == 1 + 34


def test_a_gap_starts_a_new_track(samples: Path, runner: CliRunner, tmp_path: Path,
                                  sample_scans: tuple[Path, list[tuple[int, float, float]]]) -> None:
    result = _track(runner, samples, sample_scans[0], tmp_path / "t.csv", "--max-gap", "2")
    assert result.exit_code == 0, result.output
    assert "track 34:" in result.stdout  # the sample's scans are 5 s apart


@pytest.mark.parametrize(("content", "name", "message"), [
    ("", "empty.jsonl", "empty"),
    ("not scans\n", "junk.jsonl", "not a scan file"),
])
def test_bad_scan_files_exit_2(samples: Path, runner: CliRunner, tmp_path: Path, content: str, name: str,
                               message: str) -> None:
    bad = tmp_path / name
    bad.write_text(content)
    result = _track(runner, samples, bad, tmp_path / "t.csv")
    assert result.exit_code == 2, result.output
    assert message in result.output and "Traceback" not in result.output
    assert not (tmp_path / "t.csv").exists()


def test_odometry_that_misses_the_scans_exits_2(samples: Path, runner: CliRunner, tmp_path: Path,
                                                sample_scans: tuple[Path, list[tuple[int, float, float]]]) -> None:
    odo = tmp_path / "odo.csv"
    odo.write_text("t,x,y\n100.0,0,0\n200.0,1,0\n")
    out = tmp_path / "t.csv"
    result = _track(runner, samples, sample_scans[0], out, "--odometry", str(odo))
    assert result.exit_code == 2, result.output
    assert "odo.csv" in result.output and "100.000 to 200.000 s" in result.output
    assert "1760000500.000" in result.output, "the scans' span too"
    assert not out.exists()


def test_odometry_of_the_walk_is_used(samples: Path, runner: CliRunner, tmp_path: Path,
                                      sample_scans: tuple[Path, list[tuple[int, float, float]]]) -> None:
    scans, truth = sample_scans
    odo = tmp_path / "odo.csv"
    # The true path, turned by 90 degrees: the tracker only uses its steps.
    odo.write_text("t,x,y\n" + "".join(f"{t / 1e9:.3f},{-y:.3f},{x:.3f}\n" for t, x, y in truth))
    out = tmp_path / "t.csv"
    result = _track(runner, samples, scans, out, "--odometry", str(odo), "--max-gap", "1000")
    assert result.exit_code == 0, result.output
    assert len(out.read_text().splitlines()) == 35


@pytest.mark.parametrize(("option", "value"), [("--odometry-drift", "nan"), ("--odometry-drift", "2"),
                                               ("--odometry-noise", "-0.1")])
def test_a_bad_odometry_error_exits_2(samples: Path, runner: CliRunner, tmp_path: Path, option: str, value: str,
                                      sample_scans: tuple[Path, list[tuple[int, float, float]]]) -> None:
    result = _track(runner, samples, sample_scans[0], tmp_path / "t.csv", option, value)
    assert result.exit_code == 2, result.output
    assert option in result.output and "Traceback" not in result.output
    assert not (tmp_path / "t.csv").exists()


def test_an_odometry_error_without_odometry_is_refused(samples: Path, runner: CliRunner, tmp_path: Path,
                                                       sample_scans: tuple[Path, list[tuple[int, float, float]]]
                                                       ) -> None:
    # Without --odometry the figure would be ignored: the user would think the track used it.
    result = _track(runner, samples, sample_scans[0], tmp_path / "t.csv", "--odometry-noise", "0.3")
    assert result.exit_code == 2, result.output
    assert "--odometry" in result.output and "Traceback" not in result.output
    assert not (tmp_path / "t.csv").exists()


def test_an_output_of_another_kind_is_refused(samples: Path, runner: CliRunner, tmp_path: Path,
                                              sample_scans: tuple[Path, list[tuple[int, float, float]]]) -> None:
    result = _track(runner, samples, sample_scans[0], tmp_path / "t.txt")
    assert result.exit_code == 2 and ".csv, .geojson, .osm" in result.output


def test_evaluate_track_json(samples: Path, runner: CliRunner) -> None:
    sample = str(samples / "building.osm")
    result = runner.invoke(app, ["evaluate", "--map", sample, "--test", sample, "--track", "--smooth",
                                 "--format", "json"])
    assert result.exit_code == 0, result.output
    out = json.loads(result.stdout)
    assert out["mode"] == "track" and out["smoothed"] is True and out["walks"] >= 1
    assert out["n"] == 34 and out["floor_accuracy"] == 1.0
    text = runner.invoke(app, ["evaluate", "--map", sample, "--test", sample, "--track", "--cv", "2"])
    assert text.exit_code == 0, text.output
    assert "tracked over" in text.stdout and "calibrated per fold" in text.stdout


def test_evaluate_track_names_fingerprints_without_a_time(samples: Path, runner: CliRunner, tmp_path: Path) -> None:
    text = (samples / "building.osm").read_text()
    first = text.index("k='time_start_ns'")
    start = text.rindex("<tag", 0, first)
    untimed = tmp_path / "untimed.osm"
    untimed.write_text(text[:start] + text[text.index("/>", first) + 2:])
    sample = str(samples / "building.osm")
    result = runner.invoke(app, ["evaluate", "--map", sample, "--test", str(untimed), "--track"])
    assert result.exit_code == 2, result.output
    assert "untimed.osm" in result.output and "without a time_start_ns tag in whole nanoseconds (node" in result.output


def test_smooth_without_track_is_refused(samples: Path, runner: CliRunner) -> None:
    sample = str(samples / "building.osm")
    result = runner.invoke(app, ["evaluate", "--map", sample, "--test", sample, "--smooth"])
    assert result.exit_code == 2 and "--track" in result.output


def test_simulated_walks_can_be_tracked(samples: Path, runner: CliRunner, tmp_path: Path) -> None:
    sample = samples / "building.osm"
    out = tmp_path / "survey.osm"
    result = runner.invoke(app, ["simulate", str(sample), "--aps", str(sample), "-o", str(out), "-n", "200",
                                 "--walks", "2", "--seed", "3"])
    assert result.exit_code == 0, result.output
    assert "2 walks written beside it" in result.stdout
    scans, truth, odo = (tmp_path / f"survey.walk-1.{ext}" for ext in ("jsonl", "truth.csv", "odometry.csv"))
    true_rows = list(csv.DictReader(truth.read_text().splitlines()))
    odo_rows = list(csv.DictReader(odo.read_text().splitlines()))
    assert len(scans.read_text().splitlines()) == len(true_rows) == len(odo_rows) >= 10
    assert [r["timestamp_ns"] for r in odo_rows] == [r["timestamp_ns"] for r in true_rows]
    # The odometry's steps are the true steps (turned, with drift): the same lengths, nearly.
    true_steps = [math.dist((float(a["x"]), float(a["y"])), (float(b["x"]), float(b["y"])))
                  for a, b in itertools.pairwise(true_rows)]
    odo_steps = [math.dist((float(a["x"]), float(a["y"])), (float(b["x"]), float(b["y"])))
                 for a, b in itertools.pairwise(odo_rows)]
    assert all(abs(t - o) < 0.5 for t, o in zip(true_steps, odo_steps, strict=True))
    tracked = tmp_path / "t.csv"
    result = _track(runner, samples, scans, tracked, "--odometry", str(odo))
    assert result.exit_code == 0, result.output
    rows = list(csv.DictReader(tracked.read_text().splitlines()))
    errors = [math.dist((float(r["x"]), float(r["y"])), (float(t["x"]), float(t["y"])))
              for r, t in zip(rows, true_rows, strict=True)]
    assert sum(errors) / len(errors) < 5.0
