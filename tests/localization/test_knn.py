"""Weighted-KNN fingerprinting: matching, the level vote, unknown BSSIDs, cross-validation."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.defaults import KnnStyle
from osmag_wifi_spec.errors import OsmAgParameterError
from osmag_wifi_spec.localization.knn import KnnLocator
from osmag_wifi_spec.localization.localizer import NoFixError, Reading, Scan
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.tools.main import app
from tests.mapkit import FRAME, MapKit, two_rooms

APS = [(0.0, 0.0), (10.0, 0.0), (5.0, 5.0)]


def _bssid(level: int, j: int) -> str:
    return f"aa:00:00:00:0{level}:0{j}"  # each level hears its own APs


def _readings(p: tuple[float, float], level: int = 1) -> list[tuple[str, float]]:
    return [(_bssid(level, j), _rssi(p, ap)) for j, ap in enumerate(APS)]


def _rssi(p: tuple[float, float], ap: tuple[float, float]) -> float:
    return round(-40.0 - 25.0 * math.log10(max(math.dist(p, ap), 0.5)), 1)


def _grid_map(levels: tuple[int, ...] = (1,)) -> OsmAgMap:
    """Fingerprints every metre on a 10 m x 5 m floor, with a smooth RSSI field per level."""
    kit = MapKit()
    for level in levels:
        two_rooms(kit, level=level)
        for x in range(11):
            for y in range(6):
                p = (float(x), float(y))
                kit.fingerprint(p, level, [(b, str(r), "5180") for b, r in _readings(p, level)])
    return OsmAgMap.from_document(kit.doc)


def _scan(*readings: tuple[str, float]) -> Scan:
    return Scan.of(Reading(b, r, 5180.0) for b, r in readings)


def test_a_scan_equal_to_a_fingerprint_is_located_there() -> None:
    m = _grid_map()
    knn = KnnLocator(m.fingerprints, FRAME, k=3)
    fix = knn.locate(_scan(*_readings((3.0, 2.0))))
    assert math.hypot(fix.x - 3.0, fix.y - 2.0) < 0.01
    assert fix.level == 1
    assert len(fix.aps_used) == 3  # the neighbours' node ids


def test_between_fingerprints_the_neighbours_are_averaged() -> None:
    knn = KnnLocator(_grid_map().fingerprints, FRAME, k=4)
    fix = knn.locate(_scan(*_readings((3.5, 2.5))))
    assert math.hypot(fix.x - 3.5, fix.y - 2.5) < 0.6
    assert fix.sigma_m > 0.3  # the neighbours are spread


def test_the_level_is_voted_first() -> None:
    m = _grid_map(levels=(1, 2))
    knn = KnnLocator(m.fingerprints, FRAME, k=5)
    fix = knn.locate(_scan(*_readings((7.0, 1.0), 2)))
    assert fix.level == 2
    assert fix.level_probability == pytest.approx(1.0)


def test_unknown_bssids_are_ignored_and_counted() -> None:
    knn = KnnLocator(_grid_map().fingerprints, FRAME)
    readings = _readings((2.0, 2.0))
    fix = knn.locate(_scan(*readings, ("ff:ff:ff:ff:ff:01", -50.0), ("ff:ff:ff:ff:ff:02", -60.0)))
    assert fix.unknown_bssids == 2
    assert math.hypot(fix.x - 2.0, fix.y - 2.0) < 0.01
    with pytest.raises(NoFixError, match="none of the 1 BSSIDs"):
        knn.locate(_scan(("ff:ff:ff:ff:ff:01", -50.0)))
    with pytest.raises(NoFixError, match="no readings"):
        knn.locate(Scan.of([]))


def test_leave_one_out_never_finds_the_fingerprint_itself() -> None:
    fps = _grid_map().fingerprints
    default = KnnLocator(fps, FRAME, k=1).cross_validate().errors
    assert np.all(default > 0.5) and np.median(default) < 1.5  # a neighbour, a metre or a diagonal away
    knn = KnnLocator(fps, FRAME, k=1, style=KnnStyle.union)
    result = knn.cross_validate()
    errors = result.errors
    assert len(errors) == 66
    assert np.all(errors > 0.5)  # the nearest other print is a metre away
    assert np.median(errors) == pytest.approx(1.0)
    five = knn.cross_validate(5)
    assert five.metrics()["n"] == 66
    assert five.metrics()["mean_m"] >= result.metrics()["mean_m"]  # fewer prints to match
    with pytest.raises(OsmAgParameterError, match="give 2 to 66"):
        knn.cross_validate(100)


def test_held_out_bssids_not_in_the_rest_are_not_dimensions() -> None:
    kit = MapKit()
    two_rooms(kit)
    kit.fingerprint((1.0, 1.0), 1, [("aa:00:00:00:00:01", "-50", "5180")])
    kit.fingerprint((8.0, 1.0), 1, [("aa:00:00:00:00:01", "-70", "5180")])
    kit.fingerprint((2.0, 1.0), 1, [("aa:00:00:00:00:01", "-52", "5180"), ("bb:00:00:00:00:01", "-40", "5180")])
    knn = KnnLocator(OsmAgMap.from_document(kit.doc).fingerprints, FRAME, k=2)
    held_out = knn.cross_validate().points[2]
    # Its own BSSID counts nowhere else: over the shared one it is 2 dB from the first
    # print and 18 dB from the second, so it lands near the first (with the extra
    # dimension both would be about 60 dB away, and it would land halfway).
    assert held_out.x is not None and held_out.x < 2.0


def test_evaluate_knn_has_the_ap_method_keys(samples: Path, runner: CliRunner) -> None:
    building = str(samples / "building.osm")
    ap = runner.invoke(app, ["evaluate", "--map", building, "--test", building, "--format", "json"])
    knn = runner.invoke(app, ["evaluate", "--method", "knn", "--fingerprints", building, "--test", building,
                              "--format", "json"])
    loo = runner.invoke(app, ["evaluate", "--method", "knn", "--fingerprints", building, "--cv", "loo",
                              "--format", "json"])
    for r in (ap, knn, loo):
        assert r.exit_code == 0, r.output
    a, b, c = (json.loads(r.stdout) for r in (ap, knn, loo))
    assert set(a) <= set(b) and set(b) == set(c)
    assert set(a["points"][0]) == set(b["points"][0])
    assert b["mean_m"] == pytest.approx(0.0, abs=1e-6)  # every test scan is in the database
    assert c["mean_m"] > 0.5 and "leave-one-out" in c["test"]


@pytest.mark.parametrize(("args", "message"), [
    (["--method", "knn", "--cv", "loo"], "--fingerprints"),
    (["--cv", "loo", "--map", "{b}"], "--cv with --method ap needs --test"),
    (["--method", "knn", "--fingerprints", "{b}", "--cv", "loo", "--test", "{b}"], "not both"),
    (["--method", "knn", "--fingerprints", "{b}", "--cv", "many"], "loo or a number"),
    (["--method", "knn", "--fingerprints", "{b}", "--cv", "1"], "give 2 to"),
    (["--map", "{b}"], "--test"),
    (["--map", "{b}", "--test", "{b}", "--fingerprints", "{b}"], "only --method knn"),
])
def test_evaluate_knn_usage_errors(samples: Path, runner: CliRunner, args: list[str], message: str) -> None:
    b = str(samples / "building.osm")
    result = runner.invoke(app, ["evaluate", *(a.replace("{b}", b) for a in args)])
    assert result.exit_code == 2
    assert message in result.output


def test_more_neighbours_than_fingerprints_is_warned(samples: Path, runner: CliRunner) -> None:
    b = str(samples / "building.osm")
    result = runner.invoke(app, ["evaluate", "--method", "knn", "--fingerprints", b, "--test", b, "--k", "1000"])
    assert result.exit_code == 0, result.output
    assert "k = 1000 is more than the" in result.stderr


@pytest.mark.realdata
def test_real_leave_one_out(real_data: Path, runner: CliRunner) -> None:
    result = runner.invoke(app, ["evaluate", "--method", "knn", "--fingerprints",
                                 str(real_data / "FingerprintedAreas.osm"), "--cv", "loo", "--format", "json"])
    assert result.exit_code == 0, result.output
    m = json.loads(result.stdout)
    assert m["n"] == 66 and m["failed"] == 0
    assert m["floor_accuracy"] >= 0.95
    assert 2.0 < m["median_m"] < 8.0  # 66 scans far apart: neighbours are metres away


def test_only_neighbours_on_the_voted_level_are_averaged() -> None:
    kit = MapKit()
    two_rooms(kit)
    two_rooms(kit, level=2)
    b = "aa:00:00:00:00:01"
    kit.fingerprint((0.0, 0.0), 1, [(b, "-50", "5180")])
    kit.fingerprint((9.0, 0.0), 2, [(b, "-51", "5180")])
    kit.fingerprint((9.0, 1.0), 2, [(b, "-51.5", "5180")])
    knn = KnnLocator(OsmAgMap.from_document(kit.doc).fingerprints, FRAME, k=3)
    near_one = knn.locate(_scan((b, -50.2)))
    assert near_one.level == 1 and math.hypot(near_one.x, near_one.y) < 0.01
    near_two = knn.locate(_scan((b, -51.2)))
    assert near_two.level == 2
    assert near_two.x == pytest.approx(9.0, abs=0.01) and 0.0 < near_two.y < 1.0  # not pulled west by level 1
    assert near_two.level_probability < 1.0


# The distances, on a scan that hears six BSSIDs weakly: the print beside it reads them
# 8 dB stronger and also hears six more the scan missed; a print 50 m away hears one of the
# six, at -90 dBm.  Over the union of BSSIDs the far print reads -100 where the scan reads
# little, so it looks nearer.
NEAR_SIX = [f"aa:00:00:00:00:0{j}" for j in range(6)]
NEAR_EXTRA = [f"bb:00:00:00:00:0{j}" for j in range(6)]


def _near_and_far() -> OsmAgMap:
    kit = MapKit()
    two_rooms(kit)
    kit.fingerprint((1.0, 1.0), 1, [(b, "-72", "5180") for b in NEAR_SIX] + [(b, "-65", "5180") for b in NEAR_EXTRA])
    kit.fingerprint((51.0, 1.0), 1, [(NEAR_SIX[0], "-90", "5180")])
    return OsmAgMap.from_document(kit.doc)


@pytest.mark.parametrize(("style", "wins"), [
    (None, "near"), (KnnStyle.scan, "near"), (KnnStyle.shared, "near"), (KnnStyle.powed, "near"),
    (KnnStyle.union, "far"), (KnnStyle.paper, "far"),
])
def test_a_far_print_that_hears_little_wins_only_over_the_union(style: KnnStyle | None, wins: str) -> None:
    kwargs = {} if style is None else {"style": style}
    knn = KnnLocator(_near_and_far().fingerprints, FRAME, k=1, **kwargs)  # type: ignore[arg-type]
    fix = knn.locate(_scan(*[(b, -80.0) for b in NEAR_SIX]))
    assert (fix.x < 10.0) == (wins == "near"), fix.x


def test_only_shared_charges_a_print_for_what_the_scan_did_not_hear() -> None:
    kit = MapKit()
    two_rooms(kit)
    heard = [("aa:00:00:00:00:01", -60.0), ("aa:00:00:00:00:02", -70.0)]
    kit.fingerprint((1.0, 1.0), 1, [(b, str(r + 5), "5180") for b, r in heard])
    kit.fingerprint((9.0, 1.0), 1, [(b, str(r + 3), "5180") for b, r in heard]
                    + [(f"dd:00:00:00:00:0{j}", "-50", "5180") for j in range(4)])
    fps = OsmAgMap.from_document(kit.doc).fingerprints
    scan = _scan(*heard)
    # Over the scan's BSSIDs the second print is nearer (3 dB against 5 dB) ...
    assert KnnLocator(fps, FRAME, k=1, style=KnnStyle.scan).locate(scan).x > 5.0
    # ... but it hears four strong BSSIDs the scan did not, each 20 dB.
    assert KnnLocator(fps, FRAME, k=1, style=KnnStyle.shared).locate(scan).x < 5.0


def test_paper_keeps_5_ghz_readings_and_averages_neighbours_of_every_level() -> None:
    kit = MapKit()
    two_rooms(kit, level=1)
    two_rooms(kit, level=2)
    kit.fingerprint((2.0, 2.0), 1, [("aa:00:00:00:00:01", "-60", "5180"), ("aa:00:00:00:00:02", "-50", "2412")])
    kit.fingerprint((8.0, 2.0), 2, [("aa:00:00:00:00:01", "-62", "5180"), ("aa:00:00:00:00:02", "-50", "2412")])
    fps = OsmAgMap.from_document(kit.doc).fingerprints
    paper = KnnLocator(fps, FRAME, k=2, style=KnnStyle.paper)
    fix = paper.locate(Scan.of([Reading("aa:00:00:00:00:01", -61.0, 5180.0)]))
    assert 4.0 < fix.x < 6.0  # the mean of both, across the two levels
    voted = KnnLocator(fps, FRAME, k=2).locate(Scan.of([Reading("aa:00:00:00:00:01", -61.0, 5180.0)]))
    assert min(abs(voted.x - 2.0), abs(voted.x - 8.0)) < 0.01  # the default places on the voted level only
    with pytest.raises(NoFixError):
        paper.locate(Scan.of([Reading("aa:00:00:00:00:02", -50.0, 2412.0)]))


def test_holding_out_a_block_never_matches_a_print_of_the_block() -> None:
    knn = KnnLocator(_grid_map().fingerprints, FRAME, k=3)
    west = (knn.radio.xy[:, 0] < 5.0).astype(np.int64)
    result = knn.cross_validate(west)
    for p in result.points:
        assert p.x is not None
        assert (p.x >= 5.0) == (p.x_true < 5.0)  # located among the other half's prints only
    assert result.metrics()["mean_m"] > knn.cross_validate().metrics()["mean_m"]


def test_a_print_that_shares_no_bssid_with_the_scan_is_no_neighbour() -> None:
    kit = MapKit()
    two_rooms(kit)
    kit.fingerprint((1.0, 1.0), 1, [("aa:00:00:00:00:01", "-60", "5180")])
    for y in (1.0, 4.0):
        kit.fingerprint((9.0, y), 1, [("bb:00:00:00:00:01", "-95", "5180")])
    fps = OsmAgMap.from_document(kit.doc).fingerprints
    scan = _scan(("aa:00:00:00:00:01", -62.0))
    for style in (KnnStyle.scan, KnnStyle.shared, KnnStyle.powed):
        fix = KnnLocator(fps, FRAME, k=3, style=style).locate(scan)
        assert fix.x == pytest.approx(1.0) and len(fix.aps_used) == 1, style
    # The union ranks them all: the two prints that heard nothing of the scan pull the fix east.
    union = KnnLocator(fps, FRAME, k=3, style=KnnStyle.union).locate(scan)
    assert len(union.aps_used) == 3 and union.x > 1.5
