"""AP localization: grouping, placement near the truth, skipped and known APs, and the real-map targets."""

from __future__ import annotations

from pathlib import Path

import pytest

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.localization.aps import Method, group_survey, localize_aps
from osmag_wifi_spec.localization.evaluate import compare_aps, evaluate
from osmag_wifi_spec.localization.fitting import fit_model
from osmag_wifi_spec.localization.localizer import Localizer
from osmag_wifi_spec.localization.propagation import PropagationModel
from osmag_wifi_spec.localization.readings import SurveyReadings
from osmag_wifi_spec.localization.simulate import apply_survey, hand_placed, simulate_survey
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.wifi_edit import add_fingerprint, merge_access_points, set_bssids


def _survey(base: Path, aps: Path, *, points: int, sigma: float, seed: int, levels: set[int] | None = None,
            keep_fingerprints: bool = False) -> tuple[OsmAgMap, OsmAgMap]:
    """A simulated survey of ``base`` hearing the APs of ``aps``, and the truth."""
    truth = OsmAgMap.from_document(read_osm(aps))
    m = OsmAgMap.from_document(read_osm(base))
    if not keep_fingerprints:
        for fp in m.fingerprints:
            m.document.remove(fp.element)
    apply_survey(m, simulate_survey(m, truth.access_points, points=points, sigma=sigma, seed=seed, levels=levels))
    return OsmAgMap.from_document(m.document), truth


@pytest.fixture(scope="module")
def sample_survey(samples: Path) -> tuple[OsmAgMap, OsmAgMap, PropagationModel]:
    survey, truth = _survey(samples / "building.osm", samples / "building.osm", points=800, sigma=4.0, seed=2)
    return survey, truth, fit_model(survey, truth.access_points).model()


def test_grouping_joins_virtual_interfaces_and_both_radios(sample_survey) -> None:  # type: ignore[no-untyped-def]
    survey, truth, _ = sample_survey
    groups = group_survey(SurveyReadings.of(survey.fingerprints))
    assert sorted(sorted(g.all) for g in groups) == sorted(sorted(ap.all_bssids()) for ap in truth.access_points)
    assert all(set(g.bssids) == {"2G4", "5G"} for g in groups)


def test_aps_are_placed_near_the_truth(sample_survey) -> None:  # type: ignore[no-untyped-def]
    survey, truth, model = sample_survey
    frame = survey.require_frame()
    steps: list[int] = []
    result = localize_aps(survey, model, progress=steps.append)
    errors, missing = compare_aps(result.estimates, truth.access_points, frame)
    m = errors.metrics()
    assert not missing and m["n"] == 3 and m["floor_accuracy"] == 1.0
    # A small building and three APs: the fitted model is off by a few dB, so metres, not decimetres.
    assert m["mean_m"] < 2.5 and m["max_m"] < 3.5, [p.error_m for p in errors.points]
    assert all(0.05 < e.sigma_m < 5.0 and e.evidence >= e.fingerprints > 100 for e in result.estimates)
    assert sum(steps) > 3, "progress is reported"
    for method in (Method.plain, Method.paper):
        other = compare_aps(localize_aps(survey, model, method=method).estimates, truth.access_points, frame)[0]
        assert other.metrics()["n"] == 3 and other.metrics()["mean_m"] < 6.0, method


def test_rarely_heard_and_known_aps(sample_survey) -> None:  # type: ignore[no-untyped-def]
    survey, truth, model = sample_survey
    doc, frame = survey.document, survey.require_frame()
    for x in (5.0, 6.0):  # a stranger's AP heard twice
        add_fingerprint(doc, frame, x, 10.0, 1, [("0a:bb:cc:00:00:10", -70.0, 5180)])
    survey = OsmAgMap.from_document(doc)
    known = truth.access_points[0].all_bssids()
    result = localize_aps(survey, model, known_bssids=known)
    assert [(g.all, n) for g, n in result.skipped] == [(["0a:bb:cc:00:00:10"], 2)]
    placed = {b for e in result.estimates for b in e.group.all}
    assert len(result.estimates) == 2 and not placed & set(known), "a known AP and its other radio stay out"


@pytest.mark.slow
@pytest.mark.realdata
def test_real_map_targets(real_data: Path) -> None:
    """The issue's targets on the real floor plan, the 48 published APs as the truth, sigma 6 dB."""
    survey, truth = _survey(real_data / "base_map.osm", real_data / "AP_MAP.osm", points=1500, sigma=6.0, seed=1)
    frame = survey.require_frame()
    model = fit_model(survey, hand_placed(truth.access_points)).model()
    wall_aware = compare_aps(localize_aps(survey, model).estimates, truth.access_points, frame)[0].metrics()
    plain = compare_aps(localize_aps(survey, model, method=Method.plain).estimates, truth.access_points,
                        frame)[0].metrics()
    assert wall_aware["n"] == 48
    assert wall_aware["mean_m"] <= 2.5 and wall_aware["mean_m"] <= 0.7 * plain["mean_m"], (wall_aware, plain)
    assert wall_aware["floor_accuracy"] >= 0.95


@pytest.mark.slow
@pytest.mark.realdata
def test_robot_on_an_estimated_ap_map(real_data: Path) -> None:
    """The robot localizer on APs placed from a simulated survey, within 15 % of its error on the true APs."""
    truth = OsmAgMap.from_document(read_osm(real_data / "AP_MAP.osm"))
    m = OsmAgMap.from_document(read_osm(real_data / "base_map.osm"))
    simulated = simulate_survey(m, truth.access_points, points=1500, sigma=6.0, seed=1)
    apply_survey(m, simulated)
    survey = OsmAgMap.from_document(m.document)
    model = fit_model(survey, hand_placed(truth.access_points)).model()
    # The AP map: the survey with the placed APs written into it, as localize-aps does.
    result = localize_aps(survey, model)
    merge_access_points(survey, [e.to_record() for e in result.estimates])
    estimated = OsmAgMap.from_document(survey.document)
    # The true AP map lists every radio the simulation gave each AP.
    for radio in simulated.radios:
        set_bssids(truth.access_points[radio.ap].element, radio.band, radio.bssids)
    truth = OsmAgMap.from_document(truth.document)
    tests, _ = _survey(real_data / "base_map.osm", real_data / "AP_MAP.osm", points=200, sigma=6.0, seed=2,
                       levels={1, 2})
    on_truth = evaluate(Localizer(truth, model=model), tests.fingerprints).metrics()
    on_estimated = evaluate(Localizer(estimated, model=model), tests.fingerprints).metrics()
    assert on_truth["failed"] == on_estimated["failed"] == 0
    assert on_estimated["mean_m"] <= 1.15 * on_truth["mean_m"], (on_estimated, on_truth)


#: localize_aps on a seeded survey of the sample building (400 points, sigma 4 dB, seed 2) with the root node's
#: model, per method and AP (sorted by BSSID): x, y, level, sigma_m, evidence, residual_db. Recorded before the
#: placement code was split into named strategies; a refactoring must not move a number.
PLACED = {
    Method.wall_aware: [
        (18.648589288311996, 9.661811749870695, 1, 1.6300259694096562, 384, 10.476317746206322),
        (25.269457092520526, 9.75718533665876, 1, 1.8626462481203563, 399, 10.077413271021891),
        (31.550000727512057, 11.500000028141153, 2, 1.9215079184798964, 391, 8.785344457799335),
    ],
    Method.paper: [
        (17.171224582522296, 10.233151468682552, 1, 1.6185568463565418, 384, 10.334535506833307),
        (25.08880243569713, 9.280882545499605, 1, 1.6447599403826751, 399, 10.149082531184737),
        (30.65582043301944, 11.87406068700541, 2, 3.4700912565625432, 391, 12.692380511841458),
    ],
    Method.plain: [
        (17.26086098601543, 10.312515183325857, 1, 1.6015799320690198, 384, 10.325052874642482),
        (25.269457092520526, 9.25718533665876, 1, 1.645427266676182, 399, 10.149338680596449),
        (30.979262607720017, 9.153549377183479, 2, 2.2044189869448116, 391, 9.593012228450748),
    ],
}


@pytest.mark.parametrize("method", list(Method), ids=str)
def test_placement_is_unchanged_on_a_seeded_survey(samples: Path, method: Method) -> None:
    survey, truth = _survey(samples / "building.osm", samples / "building.osm", points=400, sigma=4.0, seed=2)
    result = localize_aps(survey, PropagationModel.of_map(truth), method=method)
    got = sorted(((min(e.group.bssids["5G"]), e.x, e.y, e.level, e.sigma_m, e.evidence, e.residual_db)
                  for e in result.estimates), key=lambda r: r[0])
    assert [r[0] for r in got] == ["02:5a:00:00:01:10", "02:5a:00:00:02:10", "02:5a:00:00:03:10"]
    for row, want in zip(got, PLACED[method], strict=True):
        x, y, level, sigma, evidence, rms = row[1:]
        assert (level, evidence) == (want[2], want[4]), row
        assert [x, y, sigma, rms] == pytest.approx([want[0], want[1], want[3], want[5]], rel=1e-9, abs=1e-9), row


def test_a_dense_survey_measures_an_aps_residual_correlation_on_a_sample(monkeypatch: pytest.MonkeyPatch) -> None:
    # A survey ten times as dense has a hundred times the pairs within 2 m, not another correlation: the
    # inflation of an AP's sigma comes from an even sample of its readings, and matches all of them.
    import numpy as np

    from osmag_wifi_spec.localization import aps

    rng = np.random.default_rng(2)
    n = 6000
    x = np.sort(rng.uniform(0, 600, n))
    # Shadowing that varies over a few metres along the path, plus noise of its own at each reading.
    res = 4 * np.sin(x / 3.0) + 3 * np.sin(x / 1.3 + 1) + rng.normal(0, 3, n)
    ap = np.repeat([0, 1], n // 2)
    fields = {name: np.zeros(n) for name in aps._ROW_FIELDS}
    fields.update(fingerprint=np.arange(n), band=np.full(n, "5G"), fingerprint_xy=np.column_stack([x, np.zeros(n)]),
                  fingerprint_level=np.ones(n, dtype=np.int64), kind_loss=np.zeros((n, 0)))
    links = aps._Links(None, None, ap=ap, **fields)  # type: ignore[arg-type]
    sampled = aps._path_inflation(links, res)
    monkeypatch.setattr(aps, "CORRELATION_ROWS", 10 ** 9)
    every = aps._path_inflation(links, res)
    assert np.all(every > 1.5)  # correlated: the readings are worth fewer than they are
    assert sampled == pytest.approx(every, rel=0.15)
