"""Self-calibration: the model and the APs from the survey alone, in worlds whose radio is not the defaults'."""

from __future__ import annotations

import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from osmag_wifi_spec.errors import InsufficientDataError
from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.localization.aps import localize_aps
from osmag_wifi_spec.localization.evaluate import compare_aps
from osmag_wifi_spec.localization.grouping import APIndex
from osmag_wifi_spec.localization.propagation import PropagationModel
from osmag_wifi_spec.localization.selfcal import self_calibrate
from osmag_wifi_spec.localization.selfcal_report import report_lines
from osmag_wifi_spec.localization.simulate import Physics, apply_survey, simulate_survey
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.wifi_edit import set_bssids

#: Worlds unlike the simulator's defaults (5 GHz values; 2.4 GHz follows).
STRONG_FLOORS = Physics.of(rssi0=-42.0, n=2.9, floor_loss=20.0, tx_offset_sd=3.0)
THICK_WALLS = Physics.of(rssi0=-33.0, n=2.0, wall_loss=9.0)


def _survey(base: Path, aps: Path, physics: Physics, *, points: int, seed: int, corridors_only: bool = False,
            levels: set[int] | None = None) -> tuple[OsmAgMap, OsmAgMap, tuple[float, ...]]:
    """A survey of ``base`` hearing ``aps``' APs in ``physics``; the truth, with every simulated BSSID; offsets."""
    truth = OsmAgMap.from_document(read_osm(aps))
    m = OsmAgMap.from_document(read_osm(base))
    sim = simulate_survey(m, truth.access_points, points=points, seed=seed, physics=physics,
                          corridors_only=corridors_only, levels=levels)
    apply_survey(m, sim)
    for radio in sim.radios:
        set_bssids(truth.access_points[radio.ap].element, radio.band, radio.bssids)
    return OsmAgMap.from_document(m.document), OsmAgMap.from_document(truth.document), sim.tx_offsets


@pytest.mark.parametrize("seed", [5, 6])
@pytest.mark.parametrize("physics", [STRONG_FLOORS, THICK_WALLS], ids=["strong-floors", "thick-walls"])
def test_every_ap_is_placed_on_its_level_without_any_ap_given(samples: Path, physics: Physics, seed: int) -> None:
    building = samples / "building.osm"
    survey, truth, _ = _survey(building, building, physics, points=300, seed=seed)
    result = self_calibrate(survey)
    errors = compare_aps(result.estimates, truth.access_points, survey.require_frame())[0]
    metrics = errors.metrics()
    assert metrics["n"] == 3 and metrics["failed"] == 0 and metrics["floor_accuracy"] == 1.0
    assert metrics["mean_m"] < 3.0, metrics
    assert result.model.source == "map" and set(result.model.bands) == {"2G4", "5G"}
    # The gauge: offsets of zero mean, so RSSI0 is the mean AP's.
    assert abs(float(np.mean(result.tx_offset))) < 1e-6 and len(result.tx_offset) == 3
    assert len(result.rounds) >= 2 and np.isfinite(result.loss)


def test_known_aps_are_held_fixed_and_the_others_placed(samples: Path) -> None:
    building = samples / "building.osm"
    survey, truth, _ = _survey(building, building, THICK_WALLS, points=300, seed=7)
    known = truth.access_points[:2]
    result = self_calibrate(survey, known)
    assert len(result.anchors) == 2 and len(result.estimates) == 1
    third = compare_aps(result.estimates, truth.access_points, survey.require_frame())[0].metrics()
    assert third["n"] == 1 and third["mean_m"] < 3.0 and third["floor_accuracy"] == 1.0
    assert len(result.tx_offset) == 3 and result.contradictions == []
    # Without standard errors for the offsets the report leaves theirs out, with no warning.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        lines = report_lines(Path("s.osm"), Path("o.osm"), replace(result, tx_se=np.full(3, np.nan)))
    offsets = next(line for line in lines if "transmit offsets" in line)
    assert offsets.endswith("(zero mean: RSSI0 is the mean AP's)")


def test_an_anchor_far_from_its_readings_is_named(samples: Path) -> None:
    building = samples / "building.osm"
    survey, truth, _ = _survey(building, building, THICK_WALLS, points=300, seed=8)
    good, bad = truth.access_points[0], truth.access_points[1]
    # 22 m along the corridor, in its lat/lon (the frame self_calibrate reads).
    moved = replace(bad, lon=bad.lon + 22.0 / survey.require_frame().metres_per_degree[0])
    result = self_calibrate(survey, [good, moved])
    assert [c.anchor.id for c in result.contradictions] == [bad.id]
    assert result.contradictions[0].distance_m > 15.0


def test_a_survey_too_small_or_on_one_level_is_refused(samples: Path) -> None:
    building = samples / "building.osm"
    few, _, _ = _survey(building, building, THICK_WALLS, points=20, seed=1)
    with pytest.raises(InsufficientDataError, match=r"^20 fingerprint\(s\) with readings: .* at least 30"):
        self_calibrate(few)
    one_level, truth, _ = _survey(building, building, THICK_WALLS, points=200, seed=1, levels={1})
    with pytest.raises(InsufficientDataError, match="covers level 1 only of the map's levels 1, 2"):
        self_calibrate(one_level)
    # Known APs resolve both: the floor loss and the scale come from them.
    assert self_calibrate(one_level, truth.access_points[:2]).estimates


def test_a_flat_survey_says_its_exponent_stopped_at_the_bound(samples: Path) -> None:
    building = samples / "building.osm"
    survey, _, _ = _survey(building, building, THICK_WALLS, points=100, seed=2)
    for fp in survey.fingerprints:
        for k, _ in fp.element.tags:
            if k.startswith("osmAG:WiFi:RSSI:"):
                fp.element.set_tag(k, "-60")
    result = self_calibrate(OsmAgMap.from_document(survey.document))
    assert all("n" in b.at_bound for b in result.bands.values())


@pytest.mark.slow
@pytest.mark.realdata
@pytest.mark.parametrize("seed", [11, 12])
def test_real_building_unlike_the_paper_from_its_corridors(real_data: Path, seed: int) -> None:
    """The issue's world: a corridors-only survey, no AP given, radio far from the paper's model."""
    physics = Physics.of(rssi0=-38.0, n=3.0, floor_loss=22.0, tx_offset_sd=3.0)
    survey, truth, tx = _survey(real_data / "base_map.osm", real_data / "AP_MAP.osm", physics, points=600,
                                seed=seed, corridors_only=True)
    frame = survey.require_frame()
    result = self_calibrate(survey)
    ours = compare_aps(result.estimates, truth.access_points, frame)[0].metrics()
    paper = compare_aps(localize_aps(survey, PropagationModel.paper()).estimates, truth.access_points,
                        frame)[0].metrics()
    assert ours["mean_m"] < 3.5 and ours["floor_accuracy"] >= 0.85, ours
    assert ours["mean_m"] < 0.75 * paper["mean_m"], (ours, paper)
    five = result.bands["5G"]
    assert abs(five.rssi0 - -38.0) < 4.0 and abs(five.n - 3.0) < 0.3 and abs(five.floor_loss - 22.0) < 5.0
    # The offsets follow the simulated ones (by the APs' BSSIDs).
    index = APIndex(truth.access_points)
    pairs = [(result.tx_offset[k], tx[i]) for k, e in enumerate(result.estimates)
             if (i := index.lookup(e.group.all[0])) is not None]
    fitted, simulated = np.array(pairs).T
    assert np.corrcoef(fitted, simulated)[0, 1] > 0.6


def test_a_survey_that_hears_the_aps_from_one_side_only_is_refused(samples: Path) -> None:
    building = samples / "building.osm"
    survey, _, _ = _survey(building, building, THICK_WALLS, points=400, seed=3)
    # The western third only: the APs at x = 27 m and 34 m are heard from the west alone.
    survey.document.remove_all([fp.element for fp in survey.fingerprints if fp.x > 14.0])
    west = OsmAgMap.from_document(survey.document)
    with pytest.raises(InsufficientDataError, match=r"^only [0-2] of the 3 APs placed are heard from more than one side"):
        self_calibrate(west)
