"""``import-fingerprints`` with a trajectory in its own frame: --transform, --control-points, --align, the check."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.io.recording import write_recording
from osmag_wifi_spec.model.alignment import Transform2D
from osmag_wifi_spec.model.osmag import read_map
from osmag_wifi_spec.model.recording import recording_of, timed_fingerprints
from osmag_wifi_spec.tools.main import app
from osmag_wifi_spec.validators import validate_path
from tests.surveykit import strip_fingerprints

#: The survey's own frame: the map's frame rotated 30° and shifted (its inverse takes it back).
MOVE = Transform2D(120.0, -45.0, 30.0)


def _inverse(t: Transform2D) -> Transform2D:
    back = Transform2D(yaw_deg=-t.yaw_deg).apply([[t.x, t.y]])[0]
    return Transform2D(-float(back[0]), -float(back[1]), -t.yaw_deg)


def _moved_survey(source: Path, tmp_path: Path, move: Transform2D = MOVE) -> dict[str, Path]:
    """``source``'s fingerprints as a recording in another frame, and ``source`` without them."""
    rec = recording_of(read_map(source))
    write_recording(replace(rec, xy=move.apply(rec.xy), yaw=rec.yaw + move.yaw), tmp_path / "scans.jsonl",
                    tmp_path / "poses.csv")
    return {"map": strip_fingerprints(source, tmp_path / "bare.osm"), "scans": tmp_path / "scans.jsonl",
            "poses": tmp_path / "poses.csv", "out": tmp_path / "out.osm"}


def _run(runner: CliRunner, s: dict[str, Path], *extra: str) -> object:
    return runner.invoke(app, ["import-fingerprints", str(s["map"]), "--scans", str(s["scans"]), "--poses",
                               str(s["poses"]), "-o", str(s["out"]), "--window", "0", *extra])


def _errors(source: Path, out: Path) -> float:
    """Largest distance (m) of an imported fingerprint from where it was in ``source`` (matched by time)."""
    want = {fp.tags["time_start_ns"]: fp for fp in timed_fingerprints(read_map(source))}
    got = read_map(out).fingerprints
    assert len(got) == len(want)
    return max(math.hypot(fp.x - want[fp.tags["time_start_ns"]].x, fp.y - want[fp.tags["time_start_ns"]].y)
               for fp in got)


def test_a_wrong_frame_import_is_refused_with_its_likely_cause(samples: Path, runner: CliRunner,
                                                               tmp_path: Path) -> None:
    s = _moved_survey(samples / "building.osm", tmp_path)
    result = _run(runner, s)
    assert result.exit_code == 1, result.output
    assert "fall outside every area of their level" in result.stderr
    assert "probably in its own frame" in result.stderr and "pass --align, --transform x,y,yaw" in result.stderr
    assert not s["out"].exists(), "nothing written"
    anyway = _run(runner, s, "--allow-outside")
    assert anyway.exit_code == 0 and s["out"].exists()


def test_a_known_transform_puts_the_survey_back_and_is_stored(samples: Path, runner: CliRunner,
                                                              tmp_path: Path) -> None:
    s = _moved_survey(samples / "building.osm", tmp_path)
    back = _inverse(MOVE)
    result = _run(runner, s, "--transform", f"{back.x!r},{back.y!r},{back.yaw_deg!r}", "--format", "json")
    assert result.exit_code == 0, result.output
    assert _errors(samples / "building.osm", s["out"]) < 1e-3
    root = read_map(s["out"]).root
    assert root is not None and root.get("osmAG:WiFi:survey:transform_method") == "transform"
    assert Transform2D.parse(root.get("osmAG:WiFi:survey:transform") or "").to_tag() == back.to_tag()
    doc = json.loads(result.stdout)
    assert doc["transform"]["method"] == "transform" and doc["transform"]["yaw_deg"] == pytest.approx(-30.0)
    # The spec knows the keys: validate checks the stored value, and finds nothing wrong with it.
    assert not [f for f in validate_path(s["out"]).findings if "survey:transform" in f.message]
    text = s["out"].read_text()
    broken = tmp_path / "broken.osm"
    broken.write_text(text.replace(f"v='{back.to_tag()}'", "v='12,north,30,1'"))
    assert [f.code for f in validate_path(broken).findings if "survey:transform" in f.message] == ["MODEL_INVALID"]
    # The yaws turn with the trajectory: moved by 30° and back, they are the map's again.
    want = {fp.tags["time_start_ns"]: float(fp.tags["osmAG:WiFi:Yaw"])
            for fp in timed_fingerprints(read_map(samples / "building.osm"))}
    for fp in read_map(s["out"]).fingerprints:
        turn = float(fp.tags["osmAG:WiFi:Yaw"]) - want[fp.tags["time_start_ns"]]
        assert abs(math.remainder(turn, 2 * math.pi)) < 1e-9


@pytest.mark.parametrize("target", ["map", "latlon"])
def test_control_points_fit_the_transform_and_print_the_residual(samples: Path, runner: CliRunner, tmp_path: Path,
                                                                 target: str) -> None:
    s = _moved_survey(samples / "building.osm", tmp_path)
    m = read_map(samples / "building.osm")
    frame = m.require_frame()
    pairs = [(5.0, 5.0), (40.0, 10.0), (20.0, 30.0)]
    moved = MOVE.apply(pairs)
    control = tmp_path / "control.csv"
    if target == "map":
        rows = [f"{a!r},{b!r},{x},{y}" for (a, b), (x, y) in zip(moved.tolist(), pairs, strict=True)]
        control.write_text("x,y,map_x,map_y\n" + "\n".join(rows) + "\n")
    else:
        lat, lon = frame.to_latlon(*np.array(pairs).T)
        rows = [f"{a!r},{b!r},{la!r},{lo!r}" for (a, b), la, lo in zip(moved.tolist(), lat.tolist(), lon.tolist(),
                                                                        strict=True)]
        control.write_text("x,y,lat,lon\n" + "\n".join(rows) + "\n")
    result = _run(runner, s, "--control-points", str(control))
    assert result.exit_code == 0, result.output
    assert "fitted to 3 control points: residual rms 0.00 m" in result.stderr
    assert _errors(samples / "building.osm", s["out"]) < 0.01
    one = tmp_path / "one.csv"
    one.write_text("x,y,map_x,map_y\n1,2,3,4\n")
    few = _run(runner, s, "--control-points", str(one), "--overwrite")
    assert few.exit_code == 2 and f"{one}: 1 control point pair(s): a fit needs two or more" in few.stderr
    same = tmp_path / "same.csv"
    same.write_text("x,y,map_x,map_y\n1,2,3,4\n5,6,3,4\n")
    flat = _run(runner, s, "--control-points", str(same), "--similarity", "--overwrite")
    assert flat.exit_code == 2 and f"{same}: the control points' map positions all coincide" in flat.stderr


@pytest.mark.parametrize(("extra", "words"), [
    (["--transform", "1,2"], "is not x,y,yaw[,scale]"),
    (["--transform", "1,2,3", "--align"], "give one of"),
    (["--similarity"], "Invalid value for --similarity"),
])
def test_frame_options_are_checked(samples: Path, runner: CliRunner, tmp_path: Path, extra: list[str],
                                   words: str) -> None:
    result = _run(runner, _moved_survey(samples / "building.osm", tmp_path), *extra)
    assert result.exit_code == 2 and words in result.stderr, result.output


@pytest.mark.realdata
@pytest.mark.slow
def test_a_real_trajectory_in_another_frame_is_aligned_back(real_data: Path, runner: CliRunner,
                                                           tmp_path: Path) -> None:
    """The 66 real test scans, rotated 30° and shifted, come back within 0.5 m and 1° with --align only."""
    source = real_data / "FingerprintedAreas.osm"
    s = _moved_survey(source, tmp_path)
    assert _run(runner, s).exit_code == 1, "refused without --align"
    result = _run(runner, s, "--align", "--format", "json")
    assert result.exit_code == 0, result.output
    found = json.loads(result.stdout)["transform"]
    want = _inverse(MOVE)
    assert abs((found["yaw_deg"] - want.yaw_deg + 180) % 360 - 180) < 1.0
    assert _errors(source, s["out"]) < 0.5
    assert found["inside"] == 1.0 and not found["ambiguous"]
    assert read_map(s["out"]).root.get("osmAG:WiFi:survey:transform_method") == "align"  # type: ignore[union-attr]


def test_fingerprints_in_the_areas_of_another_level_blame_the_level_numbers(runner: CliRunner,
                                                                            tmp_path: Path) -> None:
    from tests.mapkit import MapKit

    kit = MapKit()
    kit.area("A", [(0, 0), (10, 0), (10, 10), (0, 10)], level=1)
    kit.area("B", [(20, 0), (30, 0), (30, 10), (20, 10)], level=2)
    kit.doc.write(tmp_path / "map.osm")
    t0 = 1_760_000_000 * 10**9
    (tmp_path / "poses.csv").write_text("timestamp_ns,x,y,level\n" + "".join(
        f"{t0 + k * 10**9},{21 + k},5,1\n" for k in range(8)))
    (tmp_path / "scans.jsonl").write_text("".join(
        json.dumps({"timestamp_ns": t0 + k * 10**9 + 5 * 10**8,
                    "readings": [{"bssid": "02:5a:00:00:00:01", "rssi": -50, "freq": 5180}]}) + "\n"
        for k in range(7)))
    s = {"map": tmp_path / "map.osm", "scans": tmp_path / "scans.jsonl", "poses": tmp_path / "poses.csv",
         "out": tmp_path / "out.osm"}
    result = _run(runner, s)
    assert result.exit_code == 1, result.output
    assert "7 of them lie in areas of another level" in result.stderr
    assert "fix the level column, or pass --level N" in result.stderr
    assert _run(runner, s, "--level", "2").exit_code == 0
