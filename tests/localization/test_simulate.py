"""Simulated surveys: reproducible, on the robot's paths, heard through the multi-wall model."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import shapely

from osmag_wifi_spec.errors import InsufficientDataError
from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.localization.simulate import (
    SENSITIVITY_DBM,
    TRUTH,
    SimulatedSurvey,
    apply_survey,
    sibling_bssid,
    simulate_survey,
)
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.walls import build_walls


@pytest.fixture(scope="module")
def sample(samples: Path) -> OsmAgMap:
    return OsmAgMap.from_document(read_osm(samples / "building.osm"))


def _simulate(m: OsmAgMap, **kw: object) -> SimulatedSurvey:
    return simulate_survey(m, m.access_points, **kw)  # type: ignore[arg-type]


def test_same_seed_same_survey(sample: OsmAgMap) -> None:
    a, b = _simulate(sample, points=200, seed=3), _simulate(sample, points=200, seed=3)
    assert a.fingerprints == b.fingerprints
    assert _simulate(sample, points=200, seed=4).fingerprints != a.fingerprints


def test_positions_follow_the_mapped_areas_of_each_level(sample: OsmAgMap) -> None:
    walls = build_walls(sample)
    survey = _simulate(sample, points=300, seed=1)
    assert 250 <= len(survey.fingerprints) <= 300
    for fp in survey.fingerprints:
        assert walls.levels[fp.level].footprint.contains(shapely.Point(fp.x, fp.y))
    assert {fp.level for fp in survey.fingerprints} == {1, 2}
    only_2 = _simulate(sample, points=100, seed=1, levels={2})
    assert {fp.level for fp in only_2.fingerprints} == {2}
    with pytest.raises(InsufficientDataError, match="no areas to drive through on those levels"):
        _simulate(sample, points=10, levels={7})


def test_readings_virtual_interfaces_and_cut_off(sample: OsmAgMap) -> None:
    survey = _simulate(sample, points=300, seed=1)
    ap = sample.access_points[0]
    heard = [dict((b, r) for b, r, _ in fp.readings) for fp in survey.fingerprints]
    assert min(r for h in heard for r in h.values()) >= SENSITIVITY_DBM
    # Every virtual interface of a radio is heard where the radio is, within about a dB.
    macs = ap.bssids["5G"]
    together = [h for h in heard if macs[0] in h]
    assert together and all(all(m in h for m in macs) for h in together[:50] if h[macs[0]] > -80)
    spread = [np.ptp([h[m] for m in macs]) for h in together if all(m in h for m in macs)]
    assert np.median(spread) <= 2.0
    freqs = {f for fp in survey.fingerprints for b, _, f in fp.readings if b in ap.bssids["2G4"]}
    assert len(freqs) == 1 and freqs <= set(TRUTH["2G4"].channels)


def test_without_noise_the_readings_are_the_model(sample: OsmAgMap) -> None:
    survey = _simulate(sample, points=300, seed=1, sigma=0.0)
    ap = sample.access_points[0]
    mac = ap.bssids["5G"][0]
    # Positions in the AP's own corridor, in line of sight and a few metres away.
    near = [(fp, dict((b, r) for b, r, _ in fp.readings)[mac]) for fp in survey.fingerprints
            if fp.level == ap.level and abs(fp.y - ap.y) < 1.0 and 2.0 < abs(fp.x - ap.x) < 6.0
            and mac in {b for b, _, _ in fp.readings}]
    assert near
    t = TRUTH["5G"]
    for fp, rssi in near:
        d = np.sqrt((fp.x - ap.x) ** 2 + (fp.y - ap.y) ** 2 + 2.0 ** 2)  # AP 3 m, receiver 1 m above the floor
        assert rssi == pytest.approx(t.rssi0 - 10 * t.n * np.log10(d), abs=2.0)


def test_sibling_radio_and_the_survey_document(sample: OsmAgMap, samples: Path) -> None:
    assert sibling_bssid("a0:44:5c:9b:ec:72") == "a0:44:5c:9b:ec:62"
    assert sibling_bssid("a0:44:5c:9b:ec:62", +1) == "a0:44:5c:9b:ec:72"
    m = OsmAgMap.from_document(read_osm(samples / "building.osm"))
    survey = _simulate(m, points=50, seed=1)
    assert apply_survey(m, survey) == (3, len(sample.fingerprints))
    out = OsmAgMap.from_document(m.document)
    # Neither the AP truth nor the map's own (real) survey is left in it.
    assert out.access_points == [] and len(out.fingerprints) == len(survey.fingerprints)
