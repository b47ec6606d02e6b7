"""The uncertainty fit-model learns from its own survey, held out, and the level temperature."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.localization import holdout
from osmag_wifi_spec.localization.aps import localize_aps
from osmag_wifi_spec.localization.calibrate import calibrate, learned_level_temperature, level_temperature
from osmag_wifi_spec.localization.evaluate import scan_of
from osmag_wifi_spec.localization.localizer import Localizer
from osmag_wifi_spec.localization.propagation import PropagationModel
from osmag_wifi_spec.localization.simulate import Physics, apply_survey, simulate_survey
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.wifi_edit import set_bssids


@pytest.fixture(scope="module")
def world(samples: Path) -> tuple[OsmAgMap, OsmAgMap]:
    """A survey of the sample in a world the model does not capture (wide wall spread, 5 dB transmit offsets),
    and the sample's APs with the BSSIDs the simulation gave them."""
    m = OsmAgMap.from_document(read_osm(samples / "building.osm"))
    truth = OsmAgMap.from_document(read_osm(samples / "building.osm"))
    sim = simulate_survey(m, m.access_points, points=300, sigma=8.0, seed=4,
                          physics=Physics.of(wall_spread=0.8, tx_offset_sd=5.0))
    apply_survey(m, sim)
    for radio in sim.radios:
        set_bssids(truth.access_points[radio.ap].element, radio.band, radio.bssids)
    return OsmAgMap.from_document(m.document), OsmAgMap.from_document(truth.document)


@pytest.fixture(scope="module")
def survey(world: tuple[OsmAgMap, OsmAgMap]) -> OsmAgMap:
    return world[0]


def test_held_out_folds_never_place_aps_from_the_fingerprints_they_locate(
        survey: OsmAgMap, monkeypatch: pytest.MonkeyPatch) -> None:
    model = PropagationModel.of_map(survey)
    placed = localize_aps(survey, model).estimates
    used: list[set[int]] = []
    sent: list[set[int]] = []
    located: list[set[int]] = []
    real_place, real_offsets, real_locate = holdout.localize_aps, holdout.estimate_offsets, holdout._locate

    def place(m: OsmAgMap, *args: object, **kw: object):  # type: ignore[no-untyped-def]
        used.append({fp.id for fp in m.fingerprints})
        return real_place(m, *args, **kw)  # type: ignore[arg-type]

    def offsets(m: OsmAgMap, *args: object, **kw: object):  # type: ignore[no-untyped-def]
        sent.append({fp.id for fp in m.fingerprints})
        return real_offsets(m, *args, **kw)  # type: ignore[arg-type]

    def locate(loc: Localizer, fps):  # type: ignore[no-untyped-def]
        located.append({fp.id for fp in fps})
        return real_locate(loc, fps)

    monkeypatch.setattr(holdout, "localize_aps", place)
    monkeypatch.setattr(holdout, "estimate_offsets", offsets)
    monkeypatch.setattr(holdout, "_locate", locate)
    h = holdout.held_out(survey, model, placed=placed)
    assert len(used) == len(sent) == len(located) == holdout.FOLDS == h.folds
    for train, tx, test in zip(used, sent, located, strict=True):
        assert test and not train & test and not tx & test  # places and transmit offsets alike
    # Every fold is located, and together they cover the sample of the survey.
    assert len(set().union(*located)) == len(h.fixes) > 100


def test_an_overconfident_world_gets_a_scale_above_one(world: tuple[OsmAgMap, OsmAgMap]) -> None:
    survey, truth = world
    model = PropagationModel.of_map(survey)  # the sample's model, without the world's offsets and wall spread
    h = holdout.held_out(survey, model, known=truth.access_points)
    assert h.learned and h.folds == 1
    assert h.within_sigma(1.0) < 0.55 and h.fix_sigma_scale > 1.0
    assert abs(h.within_sigma() - 0.63) < 0.05
    # Applied to the model, the localizer's sigma_m grows by the scale and nothing else moves.
    loc = Localizer(truth, model=model)
    tuned = Localizer(truth, model=h.apply(model))
    scan = scan_of(survey.fingerprints[0])
    a, b = loc.locate(scan), tuned.locate(scan)
    assert (b.x, b.y, b.level) == pytest.approx((a.x, a.y, a.level))
    assert b.sigma_m == pytest.approx(a.sigma_m * h.fix_sigma_scale)


def test_held_out_is_deterministic(survey: OsmAgMap) -> None:
    model = PropagationModel.of_map(survey)
    placed = localize_aps(survey, model).estimates
    first = holdout.held_out(survey, model, placed=placed).to_json()
    assert holdout.held_out(survey, model, placed=placed).to_json() == first


def test_temperature_lowers_an_unsure_level_and_keeps_a_sure_one(sample_map: OsmAgMap) -> None:
    model = PropagationModel.of_map(sample_map)
    plain = Localizer(sample_map, model=model)
    warm = plain.tuned(model.rx_offset, model.default.sigma_slope, model.fix_sigma_scale, 4.0)
    fixes = [(plain.locate(scan_of(fp)), warm.locate(scan_of(fp))) for fp in sample_map.fingerprints]
    sure = max(fixes, key=lambda f: f[0].level_probability)
    unsure = min(fixes, key=lambda f: f[0].level_probability)
    assert sure[0].level_probability > 0.999 and sure[1].level_probability > 0.99
    assert unsure[1].level_probability < unsure[0].level_probability - 0.05
    # The level chosen and the position on it do not change.
    for a, b in fixes:
        assert (b.level, b.x, b.y, b.sigma_m) == pytest.approx((a.level, a.x, a.y, a.sigma_m))


def test_level_temperature_learns_from_confident_mistakes_only() -> None:
    # Three levels; 20 fixes right with a clear margin, 5 sure of the wrong level.
    right = np.tile([0.0, -6.0, -9.0], (20, 1))
    wrong = np.tile([-6.0, 0.0, -9.0], (5, 1))
    lm, truth = np.vstack([right, wrong]), np.zeros(25, dtype=np.int64)
    assert level_temperature(lm, truth) > 1.5
    assert level_temperature(right, np.zeros(20, dtype=np.int64)) == 1.0
    # Two mistakes are too few to learn from: the stored value stays.
    assert learned_level_temperature(np.vstack([right, wrong[:2]]), np.zeros(22, dtype=np.int64), 2.5) == 2.5


@pytest.mark.parametrize("stored", [1.0, 2.5])
def test_calibrate_keeps_the_stored_temperature_when_every_level_is_right(
        sample_map: OsmAgMap, stored: float) -> None:
    model = replace(PropagationModel.of_map(sample_map), level_temperature=stored)
    loc = Localizer(sample_map, model=model)
    cal = calibrate(loc, sample_map.fingerprints, offsets=(0.0,), slopes=(0.0,))
    assert cal.wrong_levels == 0 and cal.apply(model).level_temperature == stored


def test_calibrate_learns_a_temperature_from_scans_on_a_wrong_level(sample_map: OsmAgMap) -> None:
    model = PropagationModel.of_map(sample_map)
    loc = Localizer(sample_map, model=model)
    levels = sorted(sample_map.levels)
    # Five scans whose level tag says the other level: the localizer, sure of its own, is wrong for them.
    scans = [replace(fp, level=levels[1] if fp.level == levels[0] else levels[0]) if k < 5 else fp
             for k, fp in enumerate(sample_map.fingerprints)]
    cal = calibrate(loc, scans, offsets=(0.0,), slopes=(0.0,))
    assert cal.wrong_levels == 5 and cal.level_temperature is not None and cal.level_temperature > 1.0
    few = calibrate(loc, scans[2:], offsets=(0.0,), slopes=(0.0,))
    assert few.wrong_levels == 3 and few.level_temperature is not None and few.level_temperature > 1.0
    # Two wrong are too few to learn from: the stored value stays.
    two = calibrate(loc, scans[3:], offsets=(0.0,), slopes=(0.0,))
    assert two.wrong_levels == 2 and two.apply(model).level_temperature == model.level_temperature


def test_a_survey_in_one_square_learns_nothing_and_stays_neutral(sample_map: OsmAgMap) -> None:
    model = PropagationModel.of_map(sample_map)
    placed = localize_aps(sample_map, model).estimates
    fps = sample_map.fingerprints
    one = [fp for fp, k in zip(fps, holdout.fold_of(fps), strict=True) if k == 0]
    x0, y0 = (np.floor(np.array([one[0].x, one[0].y]) / holdout.BLOCK_M)).tolist()
    square = [fp for fp in one if (math.floor(fp.x / holdout.BLOCK_M), math.floor(fp.y / holdout.BLOCK_M)) == (x0, y0)]
    h = holdout.held_out(replace(sample_map, fingerprints=square), model, placed=placed)
    assert not h.learned and (h.fix_sigma_scale, h.level_temperature) == (1.0, 1.0)
    assert h.apply(model).to_tags() == model.to_tags()
