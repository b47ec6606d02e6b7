"""A loss of their own for outline walls: learned where held-out links support it, stored, and used."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from osmag_wifi_spec.errors import OsmAgModelError
from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.localization.fitting import FitMethod, fit_model
from osmag_wifi_spec.localization.localizer import Localizer
from osmag_wifi_spec.localization.propagation import BandModel, PropagationModel
from osmag_wifi_spec.localization.simulate import Physics, apply_survey, simulate_survey
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.walls import WALL_KINDS
from tests.mapkit import two_buildings

#: 5 GHz inner and outline losses of the simulated world (2.4 GHz: three quarters of each).
INNER_DB, OUTLINE_DB = 5.0, 15.0


@pytest.fixture(scope="module")
def campus(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return two_buildings().write(tmp_path_factory.mktemp("campus") / "campus.osm")


def _survey(campus: Path, outline_db: float, seed: int = 3) -> tuple[OsmAgMap, OsmAgMap]:
    m, truth = (OsmAgMap.from_document(read_osm(campus)) for _ in range(2))
    physics = Physics.of(wall_loss=INNER_DB, outline_wall_loss=outline_db, wall_spread=0.0)
    apply_survey(m, simulate_survey(m, truth.access_points, points=2000, sigma=4.0, seed=seed, physics=physics))
    return OsmAgMap.from_document(m.document), truth


def test_the_fit_recovers_a_simulated_outline_loss(campus: Path) -> None:
    survey, truth = _survey(campus, OUTLINE_DB)
    result = fit_model(survey, truth.access_points)
    (trial,) = result.wall_kinds
    assert trial.kind == "outline" and trial.tried and trial.kept, trial
    assert all(g > 0 for g in trial.gain_nats) and trial.gain_t >= 2.0
    fits = result.fits[FitMethod.censored]
    # 2.4 GHz hears many links between the buildings: its outline loss within 2 dB of the truth (11.25 dB).
    assert fits["2G4"].kind_loss["outline"] == pytest.approx(OUTLINE_DB * 0.75, abs=2.0)
    assert fits["2G4"].wall_loss == pytest.approx(INNER_DB * 0.75, abs=1.0)
    # 5 GHz hears few through two outline walls: its loss is less sure, but well above the inner walls'.
    assert fits["5G"].kind_loss["outline"] > 2 * fits["5G"].wall_loss
    assert fits["5G"].se["wall_loss:outline"] > fits["2G4"].se["wall_loss:outline"]
    tags = dict(result.model(FitMethod.censored).to_tags())
    assert float(tags["osmAG:WiFi:model:2G4:wall_loss:outline"]) == pytest.approx(fits["2G4"].kind_loss["outline"],
                                                                                   abs=0.01)
    # The other fits keep one loss for every wall.
    assert not result.fits[FitMethod.robust]["2G4"].kind_loss


def test_equal_losses_keep_one_wall_loss(campus: Path) -> None:
    survey, truth = _survey(campus, INNER_DB)
    result = fit_model(survey, truth.access_points)
    (trial,) = result.wall_kinds
    assert trial.tried and not trial.kept, trial
    assert "one loss" in trial.why
    model = result.model(FitMethod.censored)
    assert not model.has_wall_kinds
    assert not any(":outline" in k for k, _ in model.to_tags())


def test_a_survey_that_never_crosses_the_outline_does_not_try_it(samples: Path) -> None:
    # The sample is one rectangular building: no link between two points inside it crosses its outline.
    m, truth = (OsmAgMap.from_document(read_osm(samples / "building.osm")) for _ in range(2))
    for fp in m.fingerprints:
        m.document.remove(fp.element)
    apply_survey(m, simulate_survey(m, truth.access_points, points=600, sigma=4.0, seed=2))
    result = fit_model(OsmAgMap.from_document(m.document), truth.access_points)
    (trial,) = result.wall_kinds
    assert not trial.tried and not trial.kept and trial.links == 0
    assert "heard links cross a wall of this kind" in trial.why


def test_kind_losses_round_trip_through_tags() -> None:
    five = BandModel(-36.0, 2.4, 5.0, 16.0, 6.0, kind_loss=(("outline", 14.5),))
    two = BandModel(-31.0, 2.3, 3.8, 13.0, 6.0, kind_loss=(("outline", 11.25),))
    model = PropagationModel(five, {"5G": five, "2G4": two})
    tags = dict(model.to_tags())
    assert tags["osmAG:WiFi:model:wall_loss:outline"] == "14.50"
    assert tags["osmAG:WiFi:model:2G4:wall_loss:outline"] == "11.25"
    back = PropagationModel.from_tags(tags)
    assert back is not None and back.has_wall_kinds
    assert back.for_band("2G4").kind_losses().tolist() == [3.8, 11.25]
    assert back.for_band("5G").kind_losses().tolist() == [5.0, 14.5]
    # A band that sets none takes the all-band model's.
    only_all = PropagationModel.from_tags({"osmAG:WiFi:model:wall_loss:outline": "12",
                                           "osmAG:WiFi:model:5G:n": "2.5"})
    assert only_all is not None and dict(only_all.for_band("5G").kind_loss) == {"outline": 12.0}


@pytest.mark.parametrize("value", ["abc", "150", "-1", "nan"])
def test_a_bad_outline_loss_is_refused_naming_the_tag(value: str) -> None:
    with pytest.raises(OsmAgModelError, match="wall_loss:outline"):
        PropagationModel.from_tags({"osmAG:WiFi:model:5G:wall_loss:outline": value})


def test_wall_term_sums_each_kinds_loss() -> None:
    b = BandModel(-36.0, 2.4, 5.0, 16.0, kind_loss=(("outline", 14.0),))
    per_kind = np.array([[2.0, 0.0], [1.0, 2.0]])
    assert b.wall_term(per_kind).tolist() == [10.0, 33.0]
    assert BandModel(-36.0, 2.4, 5.0, 16.0).wall_term(per_kind).tolist() == [10.0, 15.0], "no kinds: one loss"
    capped = BandModel(-36.0, 2.4, 5.0, 16.0, max_walls=1, kind_loss=(("outline", 14.0),))
    assert capped.wall_term(per_kind).tolist() == [5.0, 5.0], "the paper's cap counts walls, not kinds"


def test_the_localizer_predicts_the_outline_loss_behind_outline_walls(campus: Path) -> None:
    m = OsmAgMap.from_document(read_osm(campus))
    plain = Localizer(m, model=PropagationModel(BandModel(-36.0, 2.4, 5.0, 16.0)))
    kinds = Localizer(m, model=PropagationModel(BandModel(-36.0, 2.4, 5.0, 16.0, kind_loss=(("outline", 14.0),))))
    ap = 0  # in the west building
    gap = plain.predicted_rssi(ap) - kinds.predicted_rssi(ap)
    walls = kinds._links.fan(ap, kinds.candidate_xy, kinds.candidate_level, kinds._cand_z)[2]
    outline = walls[:, WALL_KINDS.index("outline")]
    # 9 dB more per outline wall crossed, and only there: the east building lies behind two.
    np.testing.assert_allclose(gap, 9.0 * outline, atol=1e-3)
    east = kinds.candidate_xy[:, 0] > 48
    assert (outline[east] == 2).all() and (outline[~east] == 0).all()


def test_self_calibration_learns_the_outline_loss_without_known_aps(campus: Path) -> None:
    from osmag_wifi_spec.localization.selfcal import self_calibrate

    survey, truth = _survey(campus, OUTLINE_DB)
    result = self_calibrate(survey)
    (trial,) = result.wall_kinds
    assert trial.kept, trial
    two = result.bands["2G4"]
    assert two.kind_loss["outline"] > 2 * two.wall_loss
    assert result.model.has_wall_kinds
    assert np.isfinite(two.se["wall_loss:outline"]) and np.isnan(two.se["floor_loss"]), "one level: no floor loss"
    # The APs, placed with the outline loss, lie where they are.
    placed = np.array([[e.x, e.y] for e in result.estimates])
    true = np.array([[a.x, a.y] for a in truth.access_points])
    nearest = np.min(np.hypot(*(placed[:, None, :] - true[None, :, :]).transpose(2, 0, 1)), axis=1)
    assert np.median(nearest) < 3.0


def test_the_geometry_cache_keeps_counts_per_kind_apart(campus: Path) -> None:
    m = OsmAgMap.from_document(read_osm(campus))
    plain_model = PropagationModel(BandModel(-36.0, 2.4, 5.0, 16.0))
    kinds_model = PropagationModel(BandModel(-36.0, 2.4, 5.0, 16.0, kind_loss=(("outline", 14.0),)))
    kinds = Localizer(m, model=kinds_model)
    plain = Localizer(m, model=plain_model)
    assert kinds._geometry_key() != plain._geometry_key()
    kinds.warm()
    plain.warm()
    again = Localizer(m, model=kinds_model)
    assert again.load_cached_geometry(), "the entry written by the first localizer with kinds"
    np.testing.assert_array_equal(again.predicted_rssi(0), kinds.predicted_rssi(0))
    again_plain = Localizer(m, model=plain_model)
    assert again_plain.load_cached_geometry()
    np.testing.assert_array_equal(again_plain.predicted_rssi(0), plain.predicted_rssi(0))
    assert not np.array_equal(again.predicted_rssi(0), again_plain.predicted_rssi(0))
