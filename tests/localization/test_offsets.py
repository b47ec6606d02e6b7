"""Transmit offsets: estimated with the APs' places, stored on the AP nodes, used by the localizer."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.localization.aps import localize_aps
from osmag_wifi_spec.localization.evaluate import compare_aps
from osmag_wifi_spec.localization.fitting import Links, fit_model
from osmag_wifi_spec.localization.localizer import Localizer
from osmag_wifi_spec.localization.offsets import place_aps, transmit_offsets
from osmag_wifi_spec.localization.propagation import PropagationModel
from osmag_wifi_spec.localization.simulate import Physics, apply_survey, simulate_survey
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.wifi import TX_OFFSET_KEY

TRUE_OFFSETS = np.array([-6.0, 0.0, 4.0])


def _links(seed: int) -> tuple[Links, PropagationModel]:
    """Links of three APs sending TRUE_OFFSETS over the paper's model, the weak ones not heard."""
    model = PropagationModel.paper()
    rng = np.random.default_rng(seed)
    n = 3000
    ap = np.repeat(np.arange(3), n)
    dist = rng.uniform(2.0, 60.0, 3 * n)
    walls = rng.integers(0, 4, 3 * n).astype(float)
    floors = np.zeros(3 * n)
    rssi = model.rssi(dist, walls, floors) + TRUE_OFFSETS[ap] + rng.normal(0.0, model.default.sigma, 3 * n)
    rssi[rssi < -85.0] = np.nan  # the receiver's detection floor
    return Links(np.arange(3 * n), ap, np.full(3 * n, "5G"), rssi, dist, walls, floors), model


@pytest.mark.parametrize("seed", [1, 2])
def test_offsets_are_found_and_the_links_not_heard_count(seed: int) -> None:
    links, model = _links(seed)
    offset, se = transmit_offsets(links, model, 3)
    np.testing.assert_allclose(offset, TRUE_OFFSETS, atol=0.6)
    assert np.all((se > 0.05) & (se < 0.5))
    # Without the links not heard, the heard ones alone overstate a quiet AP: it is heard only where loud.
    heard, _ = transmit_offsets(links.select(links.heard), model, 3)
    assert heard[0] > TRUE_OFFSETS[0] + 1.0
    assert abs(offset[0] - TRUE_OFFSETS[0]) < abs(heard[0] - TRUE_OFFSETS[0]) / 2


def test_an_ap_without_links_keeps_the_prior() -> None:
    links, model = _links(3)
    offset, se = transmit_offsets(links, model, 4)  # AP 3 has no link
    assert offset[3] == 0.0 and se[3] > 4.0


def _survey(samples: Path, seed: int) -> tuple[OsmAgMap, OsmAgMap, tuple[float, ...]]:
    truth = OsmAgMap.from_document(read_osm(samples / "building.osm"))
    m = OsmAgMap.from_document(read_osm(samples / "building.osm"))
    for fp in m.fingerprints:
        m.document.remove(fp.element)
    sim = simulate_survey(m, truth.access_points, points=400, sigma=4.0, seed=seed,
                          physics=Physics.of(tx_offset_sd=5.0))
    apply_survey(m, sim)
    return OsmAgMap.from_document(m.document), truth, sim.tx_offsets


def test_aps_placed_with_their_offsets(samples: Path) -> None:
    survey, truth, true_tx = _survey(samples, seed=3)
    model = fit_model(survey, truth.access_points).model()
    steps: list[int] = []
    result = place_aps(survey, model, progress=steps.append)
    owner = {b: i for i, a in enumerate(truth.access_points) for b in a.all_bssids()}
    found = {owner[e.group.all[0]]: e.tx_offset_db for e in result.estimates}
    assert sorted(found) == [0, 1, 2]
    # Offsets ranked as sent, the loudest and quietest within 1.5 dB.
    assert np.argsort([found[i] for i in range(3)]).tolist() == np.argsort(true_tx).tolist(), (found, true_tx)
    for i in (int(np.argmax(true_tx)), int(np.argmin(true_tx))):
        assert found[i] == pytest.approx(true_tx[i], abs=1.5)
    frame = survey.require_frame()
    with_tx = compare_aps(result.estimates, truth.access_points, frame)[0].metrics()["mean_m"]
    without = compare_aps(localize_aps(survey, model).estimates, truth.access_points, frame)[0].metrics()["mean_m"]
    assert with_tx < without, (with_tx, without)
    assert sum(steps) > 5


def test_the_localizer_adds_an_aps_offset(sample_map: OsmAgMap) -> None:
    base = Localizer(sample_map, warm=False)
    m = OsmAgMap.from_document(read_osm(Path(sample_map.document.path)))
    node = m.access_points[1].element
    node.replace_tags(sorted([*node.tags, (TX_OFFSET_KEY, "-4.5")]))
    shifted = Localizer(OsmAgMap.from_document(m.document), warm=False)
    np.testing.assert_allclose(shifted.predicted_rssi(1), base.predicted_rssi(1) - 4.5, atol=1e-4)
    np.testing.assert_array_equal(shifted.predicted_rssi(0), base.predicted_rssi(0))


def test_outline_walls_cost_their_own_loss() -> None:
    from dataclasses import replace

    from osmag_wifi_spec.model.walls import WALL_KINDS

    links, paper = _links(4)
    # A model whose outline walls cost 15 dB, the inner ones the paper's 10.77, every wall counted.
    band = replace(paper.default, kind_loss=(("outline", 15.0),), max_walls=None)
    model = replace(paper, default=band, bands={})
    kinds = np.zeros((len(links), len(WALL_KINDS)))
    kinds[:, WALL_KINDS.index("outline")] = links.walls % 2  # some links through the outline too
    kinds[:, WALL_KINDS.index("inner")] = links.walls
    rng = np.random.default_rng(4)
    rssi = model.rssi(links.dist, kinds, links.floors) + TRUE_OFFSETS[links.ap] + rng.normal(0.0, band.sigma, len(links))
    rssi[rssi < -85.0] = np.nan
    walled = replace(links, rssi=rssi, walls=kinds.sum(axis=1), kind_walls=kinds)
    offset, _ = transmit_offsets(walled, model, 3)
    np.testing.assert_allclose(offset, TRUE_OFFSETS, atol=0.6)
    # Counted as walls of one kind, the outline's extra 4 dB would go into the offsets.
    blind, _ = transmit_offsets(replace(walled, kind_walls=None), model, 3)
    assert np.all(blind < offset - 0.5)
