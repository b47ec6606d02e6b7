"""``osmag-tool export-fingerprints``: a map's fingerprints as a recording, and back through the import."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.io.poses import read_poses
from osmag_wifi_spec.io.scans import read_scans
from osmag_wifi_spec.model.osmag import OsmAgMap, read_map
from osmag_wifi_spec.tools.main import app
from tests.surveykit import strip_fingerprints


def _signature(m: OsmAgMap) -> list[tuple[object, ...]]:
    return sorted((fp.tags["time_start_ns"], round(fp.x, 6), round(fp.y, 6), fp.level, tuple(fp.bssids),
                   tuple(fp.rssi.tolist()), tuple(fp.freq.tolist()), fp.tags.get("osmAG:WiFi:Yaw"))
                  for fp in m.fingerprints)


@pytest.mark.parametrize("suffix", [".csv", ".tum"])
def test_export_then_import_gives_the_same_fingerprints(samples: Path, runner: CliRunner, tmp_path: Path,
                                                        suffix: str) -> None:
    source = samples / "building.osm"
    scans, poses = tmp_path / "scans.jsonl", tmp_path / f"poses{suffix}"
    result = runner.invoke(app, ["export-fingerprints", str(source), "--scans", str(scans), "--poses", str(poses)])
    assert result.exit_code == 0, result.output
    original = read_map(source)
    assert result.stdout == f"{scans}, {poses}: {len(original.fingerprints)} scans on 2 levels (1, 2)\n"
    assert len(read_scans(scans)) == len(original.fingerprints) < len(read_poses(poses))
    bare, out = strip_fingerprints(source, tmp_path / "bare.osm"), tmp_path / "back.osm"
    back = runner.invoke(app, ["import-fingerprints", str(bare), "--scans", str(scans), "--poses", str(poses),
                               "-o", str(out), "--window", "0"])
    assert back.exit_code == 0, back.output
    got, want = _signature(read_map(out)), _signature(original)
    if suffix == ".tum":  # the yaw goes through a quaternion: equal to rounding
        got = [(*g[:-1], round(float(g[-1]), 9)) for g in got]
        want = [(*w[:-1], round(float(w[-1]), 9)) for w in want]
    assert got == want


def test_exports_are_refused_without_times_or_over_a_file(samples: Path, runner: CliRunner, tmp_path: Path) -> None:
    doc = read_osm(samples / "building.osm")
    first = OsmAgMap.from_document(doc).fingerprints[0]
    assert first.element.remove_tag("time_start_ns")
    untimed = tmp_path / "untimed.osm"
    doc.write(untimed)
    scans, poses = tmp_path / "s.jsonl", tmp_path / "p.csv"
    refused = runner.invoke(app, ["export-fingerprints", str(untimed), "--scans", str(scans), "--poses", str(poses)])
    assert refused.exit_code == 2, refused.output
    assert f"1 fingerprint of {len(OsmAgMap.from_document(doc).fingerprints)} have no time_start_ns" in refused.stderr
    assert f"such as node {first.id}" in refused.stderr and not scans.exists() and not poses.exists()
    poses.write_text("keep me")
    args = ["export-fingerprints", str(samples / "building.osm"), "--scans", str(scans), "--poses", str(poses)]
    result = runner.invoke(app, args)
    assert result.exit_code == 2 and "output file exists" in result.stderr
    assert poses.read_text() == "keep me" and not scans.exists(), "neither file written"
    no_fps = runner.invoke(app, ["export-fingerprints", str(strip_fingerprints(samples / "building.osm",
                                                                               tmp_path / "bare.osm")),
                                 "--scans", str(scans), "--poses", str(tmp_path / "new.csv")])
    assert no_fps.exit_code == 2 and "has no fingerprint nodes" in no_fps.stderr
