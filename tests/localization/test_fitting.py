"""Model fits: exact on noiseless links, the censored fit recovers a simulation's truth, bad input."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from osmag_wifi_spec.errors import InsufficientDataError, OsmAgFitError
from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.localization.fitting import FitMethod, Links, fit_model, fit_two_stage, survey_links
from osmag_wifi_spec.localization.simulate import TRUTH, apply_survey, simulate_survey
from osmag_wifi_spec.model.osmag import OsmAgMap


def _links(rng: np.random.Generator, n: int, walls: np.ndarray, floors: np.ndarray, noise: float = 0.0) -> Links:
    dist = rng.uniform(1.5, 40.0, n)
    rssi = -35.0 - 10 * 2.2 * np.log10(dist) - 4.0 * walls - 14.0 * floors + rng.normal(0, noise, n)
    return Links(np.arange(n), np.zeros(n, dtype=np.int64), np.full(n, "5G"), rssi, dist, walls.astype(float),
                 floors.astype(float))


def test_two_stage_is_exact_on_noiseless_links() -> None:
    rng = np.random.default_rng(0)
    n = 300
    walls = np.where(np.arange(n) < 100, 0, rng.integers(1, 5, n))
    floors = np.where(np.arange(n) % 7 == 0, 1, 0)
    fit = fit_two_stage(_links(rng, n, walls, floors))["5G"]
    assert (fit.rssi0, fit.n, fit.wall_loss, fit.floor_loss) == pytest.approx((-35.0, 2.2, 4.0, 14.0), abs=1e-6)
    with pytest.raises(OsmAgFitError, match="line-of-sight"):
        fit_two_stage(_links(rng, 10, np.ones(10), np.zeros(10)))


@pytest.fixture(scope="module")
def simulated(samples: Path) -> tuple[OsmAgMap, OsmAgMap]:
    truth = OsmAgMap.from_document(read_osm(samples / "building.osm"))
    m = OsmAgMap.from_document(read_osm(samples / "building.osm"))
    for fp in m.fingerprints:
        m.document.remove(fp.element)  # the sample's own survey came from another model
    apply_survey(m, simulate_survey(m, truth.access_points, points=1500, sigma=4.0, seed=5))
    survey = OsmAgMap.from_document(m.document)
    return survey, truth


def test_censored_fit_recovers_the_simulated_model(simulated: tuple[OsmAgMap, OsmAgMap]) -> None:
    survey, truth = simulated
    result = fit_model(survey, truth.access_points)
    censored = result.fits[FitMethod.censored]
    assert set(censored) == {"2G4", "5G"}, "the APs' 2.4 GHz radios count, found by the grouping rule"
    for band, fit in censored.items():
        t = TRUTH[band]
        assert fit.rssi0 == pytest.approx(t.rssi0, abs=3.0), band
        assert fit.n == pytest.approx(t.n, abs=0.25), band
        assert fit.wall_loss == pytest.approx(t.wall_loss, abs=1.5), band
        assert fit.se["n"] < 0.2
    # Fitting the heard links alone underestimates n: far links are heard only when shadowing is kind.
    robust = result.fits[FitMethod.robust]["5G"]
    assert robust.n < censored["5G"].n
    model = result.model(FitMethod.censored)
    assert model.for_band("2G4").rssi0 == censored["2G4"].rssi0
    assert result.method_tag(FitMethod.censored) == "joint-censored"


def test_links_need_known_aps_the_survey_hears(simulated: tuple[OsmAgMap, OsmAgMap], samples: Path) -> None:
    survey, _ = simulated
    from tests.mapkit import MapKit

    kit = MapKit()
    kit.ap((1.0, 1.0), 1, {"5G": ["0a:00:00:00:00:10"]})
    stranger = OsmAgMap.from_document(kit.doc).access_points
    assert len(survey_links(survey, stranger)) == 0
    with pytest.raises(InsufficientDataError, match="no reading of the survey belongs to one of the known APs"):
        fit_model(survey, stranger)


def test_known_aps_from_a_file_with_another_root_are_placed_by_lat_lon(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from dataclasses import replace

    from osmag_wifi_spec.localization.fitting import survey_links
    from osmag_wifi_spec.model.wifi import in_frame
    from tests.mapkit import FRAME, MapKit, two_rooms

    kit = two_rooms(MapKit())
    kit.fingerprint((2.0, 2.0), 1, [("aa:00:00:00:00:01", "-50", "5180")])
    kit.fingerprint((8.0, 2.0), 1, [("aa:00:00:00:00:01", "-60", "5180")])
    kit.ap((1.0, 1.0), 1, {"5G": ["aa:00:00:00:00:01"]})
    survey = OsmAgMap.from_document(kit.doc)
    ap = survey.access_points[0]
    # As read from a file whose root node lies 11 m away: other x, y, the same lat/lon.
    shifted = replace(ap, x=ap.x + 11.0, y=ap.y - 3.0)
    assert in_frame([shifted], FRAME)[0].x == pytest.approx(1.0, abs=1e-6)
    assert survey_links(survey, [shifted]).dist.tolist() == pytest.approx(survey_links(survey, [ap]).dist.tolist())
    no_level = replace(ap, level=None)
    assert len(survey_links(survey, [no_level]).dist) == 0


def _censored_links(rng: np.random.Generator, n: int = 4000, aps: int = 6) -> Links:
    """Links of ``aps`` APs on two bands, some crossing outline walls, the weakest not heard."""
    dist = rng.uniform(1.5, 60.0, n)
    ap = rng.integers(0, aps, n)
    band = np.where(rng.random(n) < 0.6, "2G4", "5G")
    kind_walls = np.column_stack([rng.integers(0, 4, n), rng.integers(0, 2, n)]).astype(float)
    walls, floors = kind_walls.sum(axis=1), rng.integers(0, 2, n).astype(float)
    tx = rng.normal(0, 3, aps)
    rssi = (np.where(band == "5G", -40.0, -34.0) - 10 * 2.8 * np.log10(dist) - 4.0 * walls - 15.0 * floors
            + tx[ap] + rng.normal(0, 5, n))
    rssi[rssi < -92.0] = np.nan
    return Links(np.arange(n), ap, band, rssi, dist, walls, floors, kind_walls)


def test_censored_fit_curvature_is_the_likelihoods_second_derivative() -> None:
    # The fit sums its gradient and curvature per (band, AP) cell: they must be the likelihood's own.
    from osmag_wifi_spec.localization.fitting import _Cells, _Design, detection_cutoff

    lk = _censored_links(np.random.default_rng(3))
    design = _Design(lk, tx_aps=6, kinds=("outline",))
    logd = np.log10(np.maximum(lk.dist, 1.0))
    cells = _Cells(design, lk, logd, detection_cutoff(lk))
    theta = design.start({}) + np.random.default_rng(4).normal(0, 0.05, len(design.names))
    _, grad = cells.nll(theta)
    h = cells.curvature(theta)
    mean_terms = [i for i, name in enumerate(design.names) if not name.endswith("log_sigma")]
    for i in mean_terms:
        step = np.zeros(len(theta))
        step[i] = 1e-5
        (up, g_up), (down, g_down) = cells.nll(theta + step), cells.nll(theta - step)
        assert (up - down) / 2e-5 == pytest.approx(grad[i], rel=1e-4, abs=1e-3)
        assert ((g_up - g_down) / 2e-5)[mean_terms] == pytest.approx(h[i, mean_terms], rel=1e-4, abs=1e-3)


def test_censored_fit_recovers_offsets_and_kinds_on_two_bands() -> None:
    from osmag_wifi_spec.localization.fitting import censored_fit

    lk = _censored_links(np.random.default_rng(5), n=20000)
    fit = censored_fit(lk, {}, tx_aps=6, kinds=("outline",))
    assert fit.bands["5G"].n == pytest.approx(2.8, abs=0.1)
    assert fit.bands["5G"].rssi0 - fit.bands["2G4"].rssi0 == pytest.approx(-6.0, abs=0.6)
    assert fit.bands["2G4"].kind_loss["outline"] == pytest.approx(4.0, abs=0.6)
    assert fit.tx_offset.mean() == pytest.approx(0.0, abs=1e-9)
    assert np.all(np.isfinite(fit.tx_se)) and np.all(fit.tx_se > 0)
