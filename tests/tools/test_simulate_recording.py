"""``osmag-tool simulate``: timed fingerprints, and a raw recording that import-fingerprints reads back."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from typer.testing import CliRunner

from osmag_wifi_spec.model.osmag import read_map
from osmag_wifi_spec.model.recording import timed_fingerprints
from osmag_wifi_spec.tools.main import app
from tests.surveykit import strip_fingerprints


def test_simulated_fingerprints_are_timed_along_the_path_and_recorded(samples: Path, runner: CliRunner,
                                                                       tmp_path: Path) -> None:
    building, out, rec = samples / "building.osm", tmp_path / "sim.osm", tmp_path / "rec"
    args = ["simulate", str(building), "--aps", str(building), "-o", str(out), "-n", "200", "--recording", str(rec)]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    assert f"wrote the recording to {rec / 'scans.jsonl'} and {rec / 'poses.csv'}" in result.stdout
    fps = timed_fingerprints(read_map(out))
    start = np.array([int(fp.tags["time_start_ns"]) for fp in fps])
    end = np.array([int(fp.tags["time_end_ns"]) for fp in fps])
    assert (end > start).all() and (start[1:] >= end[:-1]).all(), "one scan after another"
    same_level = np.diff([fp.level for fp in fps]) == 0
    step = np.hypot(np.diff([fp.x for fp in fps]), np.diff([fp.y for fp in fps]))
    speed = step / ((start[1:] - end[:-1]) / 1e9)
    assert np.all(speed[same_level] < 1.5), "a walking robot's speed between scans"
    bare, back = strip_fingerprints(out, tmp_path / "bare.osm"), tmp_path / "back.osm"
    imported = runner.invoke(app, ["import-fingerprints", str(bare), "--scans", str(rec / "scans.jsonl"),
                                   "--poses", str(rec / "poses.csv"), "-o", str(back), "--window", "0"])
    assert imported.exit_code == 0, imported.output
    again = {int(fp.tags["time_start_ns"]): fp for fp in read_map(back).fingerprints}
    assert sorted(again) == start.tolist()
    for fp in fps:
        new = again[int(fp.tags["time_start_ns"])]
        assert (new.level, new.bssids, new.rssi.tolist()) == (fp.level, fp.bssids, fp.rssi.tolist())
        assert np.hypot(new.x - fp.x, new.y - fp.y) < 0.06, "where it was simulated (5 cm off a node it would hide)"
    refused = runner.invoke(app, [*args[:5], str(tmp_path / "other.osm"), *args[6:]])
    assert refused.exit_code == 2 and "output file exists" in refused.stderr
