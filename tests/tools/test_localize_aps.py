"""``osmag-tool localize-aps`` on the published survey: where the AP nodes land."""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

import pytest
import shapely
from typer.testing import CliRunner

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.placement import NUDGE_M, osm_cell
from osmag_wifi_spec.tools.main import app


@pytest.mark.realdata
def test_no_ap_lands_on_a_node_of_the_map(real_data: Path, runner: CliRunner, tmp_path: Path) -> None:
    # The search keeps APs inside the areas by moving them onto their outline: 3 of the 61 end on a corner,
    # where JOSM reports "Nodes at same position" and Merge Nodes would make the AP part of the wall.
    survey, out = real_data / "FingerprintedAreas.osm", tmp_path / "aps.osm"
    result = runner.invoke(app, ["localize-aps", str(survey), "-o", str(out), "-f", "json"])
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    assert report["added"] == 61 and report["nudged"] == 3
    doc = read_osm(out)
    cells = Counter(osm_cell(n.attrs["lat"], n.attrs["lon"]) for n in doc.elements("node"))
    aps = OsmAgMap.from_document(doc).access_points
    assert all(cells[osm_cell(ap.element.attrs["lat"], ap.element.attrs["lon"])] == 1 for ap in aps)
    # The three are 5 cm from where they were estimated, inside the areas of their level.
    estimated = {tuple(a["bssids"]["5G"] if "5G" in a["bssids"] else a["bssids"]["2G4"]): a for a in report["aps"]}
    m = OsmAgMap.from_document(doc)
    moved = 0
    for ap in aps:
        est = estimated[tuple(ap.bssids.get("5G") or ap.bssids["2G4"])]
        d = float(shapely.distance(shapely.Point(ap.x, ap.y), shapely.Point(est["x"], est["y"])))
        if d > 1e-3 + 1e-6:  # the report rounds x and y to the millimetre
            moved += 1
            assert d == pytest.approx(NUDGE_M, abs=2e-3)
            footprint = shapely.union_all([a.valid_polygon for a in m.areas_on(ap.level) if a.valid_polygon])
            assert footprint.contains(shapely.Point(ap.x, ap.y))
    assert moved == 3


@pytest.mark.realdata
def test_known_aps_are_copied_without_the_deprecated_band_flags(real_data: Path, runner: CliRunner,
                                                               tmp_path: Path) -> None:
    out = tmp_path / "aps.osm"
    result = runner.invoke(app, ["localize-aps", str(real_data / "FingerprintedAreas.osm"), "--known",
                                 str(real_data / "AP_MAP.osm"), "-o", str(out), "-f", "json"])
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    # Three osmAG:WIFI:Frequency:* flags on each of the 48 known APs, removed as normalize removes them.
    assert report["known_kept"] == 48 and report["deprecated_removed"] == 144
    assert "Frequency" not in out.read_text("utf-8")
    text = runner.invoke(app, ["localize-aps", str(real_data / "FingerprintedAreas.osm"), "--known",
                               str(real_data / "AP_MAP.osm"), "-o", str(tmp_path / "again.osm")])
    assert "144 deprecated keys without a replacement removed from the AP nodes written" in text.stdout
