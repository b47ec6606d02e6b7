"""The robot localizer on the synthetic sample (known truth) and on the real data."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.localization.evaluate import evaluate, scan_of
from osmag_wifi_spec.localization.localizer import Localizer, NoFixError, Reading, Scan
from osmag_wifi_spec.model.osmag import OsmAgMap


def test_sample_fingerprints_are_located(localizer: Localizer, sample_map: OsmAgMap) -> None:
    m = evaluate(localizer, sample_map.fingerprints).metrics()
    assert m["failed"] == 0 and m["floor_accuracy"] == 1.0
    assert m["mean_m"] < 2.5 and m["max_m"] < 8.0
    assert 0.4 < m["within_sigma"] < 0.9
    assert localizer.model.source == "map"


def test_the_localizer_sees_only_readings(localizer: Localizer, sample_map: OsmAgMap) -> None:
    fp = sample_map.fingerprints[5]
    moved = replace(fp, x=fp.x + 50.0, y=fp.y - 20.0, level=2 if fp.level == 1 else 1)
    a, b = localizer.locate(scan_of(fp)), localizer.locate(scan_of(moved))
    assert (a.x, a.y, a.level) == (b.x, b.y, b.level)


def _scan(*readings: tuple[str, float, float]) -> Scan:
    return Scan.of(Reading(b, r, f) for b, r, f in readings)


def test_no_known_ap_is_no_fix(localizer: Localizer) -> None:
    with pytest.raises(NoFixError, match="none of the 1 BSSIDs"):
        localizer.locate(_scan(("aa:bb:cc:dd:ee:ff", -50, 5180)))
    with pytest.raises(NoFixError, match="no readings"):
        localizer.locate(Scan.of([]))


def test_one_and_two_aps(localizer: Localizer, sample_map: OsmAgMap) -> None:
    ap = sample_map.access_points[0]
    one = localizer.locate(_scan(("02:5a:00:00:01:10", -40, 5180)))
    assert one.aps_used == (ap.id,) and one.level == 1
    assert np.hypot(one.x - ap.x, one.y - ap.y) < 5.0, "a strong reading of one AP: near it"
    two = localizer.locate(_scan(("02:5a:00:00:01:10", -55, 5180), ("02:5a:00:00:02:10", -55, 5745)))
    assert len(two.aps_used) == 2
    assert two.sigma_m > one.sigma_m / 2, "an ambiguous fix says so"


def test_unknown_repeated_and_out_of_range_readings(localizer: Localizer) -> None:
    base = [("02:5a:00:00:01:10", -50.0, 5180.0), ("02:5a:00:00:02:10", -62.0, 5745.0),
            ("02:5a:00:00:03:10", -70.0, 5220.0)]
    fix = localizer.locate(_scan(*base, ("aa:bb:cc:dd:ee:01", -40, 5180), ("aa:bb:cc:dd:ee:02", -45, 2412),
                                 ("02:5a:00:00:01:11", 12.0, 5180)))
    assert fix.unknown_bssids == 2 and fix.dropped_readings == 1
    plain = localizer.locate(_scan(*base))
    assert (fix.x, fix.y) == (plain.x, plain.y)
    # Upper-case BSSIDs match; a virtual interface the map does not list (…:17) is used as its radio.
    upper = localizer.locate(_scan(*[(b.upper(), r, f) for b, r, f in base]))
    assert (upper.x, upper.y) == (plain.x, plain.y)
    virtual = localizer.locate(_scan(("02:5a:00:00:01:17", -50.0, 5180.0), *base[1:]))
    assert virtual.aps_used == plain.aps_used


def test_samples_are_averaged(localizer: Localizer) -> None:
    a = [Reading("02:5a:00:00:01:10", -48.0, 5180.0), Reading("02:5a:00:00:02:10", -60.0, 5745.0)]
    b = [Reading("02:5a:00:00:01:10", -52.0, 5180.0), Reading("02:5a:00:00:02:10", -64.0, 5745.0)]
    mean = [Reading("02:5a:00:00:01:10", -50.0, 5180.0), Reading("02:5a:00:00:02:10", -62.0, 5745.0)]
    two = localizer.locate(Scan((tuple(a), tuple(b))))
    one = localizer.locate(Scan.of(mean))
    assert (two.x, two.y) == pytest.approx((one.x, one.y))
    # A BSSID twice in one sample counts once, as its mean.
    dup = localizer.locate(Scan.of([a[0], b[0], a[1], b[1]]))
    assert (dup.x, dup.y) == pytest.approx((one.x, one.y))


def test_outlier_reading_is_down_weighted(localizer: Localizer, sample_map: OsmAgMap) -> None:
    fp = next(f for f in sample_map.fingerprints if len(f.bssids) >= 8)
    clean = localizer.locate(scan_of(fp))
    readings = list(scan_of(fp).readings)
    readings[0] = Reading(readings[0].bssid, readings[0].rssi - 30.0, readings[0].freq)
    hurt = localizer.locate(Scan.of(readings))
    assert np.hypot(hurt.x - clean.x, hurt.y - clean.y) < 4.0


def test_map_without_aps(samples: Path) -> None:
    from osmag_wifi_spec.errors import OsmAgModelError

    doc = read_osm(samples / "building.osm")
    for el in list(doc.elements("node")):
        if el.get("osmAG:node:type") == "AP":
            doc.remove(el)
    with pytest.raises(OsmAgModelError, match="no access point"):
        Localizer(OsmAgMap.from_document(doc))


def test_misplaced_aps_are_left_out(caplog: pytest.LogCaptureFixture) -> None:
    from tests.mapkit import two_rooms

    kit = two_rooms()
    kit.ap((2, 2), 1, {"5G": ["02:00:00:00:00:10"]})
    kit.ap((3e4, 0), 1, {"5G": ["02:00:00:00:00:20"]})  # a flipped sign or a wrong frame: 30 km away
    kit.node((8, 2), [("osmAG:node:type", "AP"), ("osmAG:WiFi:BSSID:5G:0", "02:00:00:00:00:30")], shared=False)
    loc = Localizer(OsmAgMap.from_document(kit.doc))
    # The AP without a level is on the map's only level; the far one is left out, with a warning.
    assert sorted(a.all_bssids()[0][-2:] for a in loc.aps) == ["10", "30"]
    assert "left out 1 access point" in caplog.text
    with pytest.raises(NoFixError, match="all 1 readings were dropped"):
        loc.locate(_scan(("02:00:00:00:00:10", float("nan"), 5180)))


@pytest.mark.realdata
def test_real_data_accuracy(real_data: Path) -> None:
    aps = OsmAgMap.from_document(read_osm(real_data / "AP_MAP.osm"))
    tests = OsmAgMap.from_document(read_osm(real_data / "FingerprintedAreas.osm"))
    m = evaluate(Localizer(aps), tests.fingerprints).metrics()
    # The README's table; the published code gets 4.93 m mean, 14.2 m p95 without the true floor.
    assert m["failed"] == 0 and m["floor_accuracy"] >= 0.97
    assert m["mean_m"] < 4.9 and m["p95_m"] < 11.0
    assert 0.53 <= m["within_sigma"] <= 0.73


def test_loglik_is_the_sum_of_student_t_terms(localizer: Localizer, sample_map: OsmAgMap) -> None:
    # The blocked product must give what one log1p per reading gives (the Tracker reads it).
    from osmag_wifi_spec.localization.localizer import _Observation

    rng = np.random.default_rng(1)
    # More readings than one block, some far off every prediction.
    obs = [_Observation(int(rng.integers(len(localizer.aps))), str(rng.choice(["5G", "2G4"])),
                        float(rng.uniform(-100, -20))) for _ in range(30)]
    nu, strongest = 4.0, max(o.rssi for o in obs)
    want = np.zeros(localizer.candidates)
    for o in obs:
        scale = localizer.model.for_band(o.band).reading_sigma(o.rssi, strongest) * np.sqrt((nu - 2) / nu)
        z = (o.rssi - localizer.predicted_rssi(o.ap, o.band)) / scale
        want -= 0.5 * (nu + 1) * np.log1p(z * z / nu)
    # The predictions are float32; the reference subtracts in float32, the localizer in float64.
    np.testing.assert_allclose(localizer._loglik(obs), want, rtol=1e-6, atol=1e-3)


def test_a_warm_localizer_gives_the_same_fixes(sample_map: OsmAgMap, samples: Path) -> None:
    cold, warm = Localizer(sample_map), Localizer.from_file(samples / "building.osm")
    for fp in sample_map.fingerprints[:5]:
        a, b = cold.locate(scan_of(fp)), warm.locate(scan_of(fp))
        assert (a.x, a.y, a.level) == pytest.approx((b.x, b.y, b.level))


def test_the_package_exports_the_localizer(samples: Path) -> None:
    import osmag_wifi_spec

    assert osmag_wifi_spec.Localizer is Localizer
    assert osmag_wifi_spec.read_map(samples / "building.osm").access_points
    with pytest.raises(AttributeError):
        _ = osmag_wifi_spec.NoSuchThing  # type: ignore[attr-defined]


@pytest.mark.parametrize(("args", "message"), [
    (("02:5a:00:00:01:10", "-57", 5180), "rssi must be a number .dBm., not the str '-57'; convert it"),
    (("02:5a:00:00:01:10", -57, "5180"), "freq must be a number .MHz."),
    ((0x25A, -57, 5180), "bssid must be a str"),
    (("02:5a:00:00:01:10", True, 5180), "rssi must be a number"),
])
def test_a_reading_of_the_wrong_types_is_refused(args: tuple[object, object, object], message: str) -> None:
    with pytest.raises(TypeError, match=message):
        Reading(*args)  # type: ignore[arg-type]


def test_the_link_geometry_is_cached_on_disk(sample_map: OsmAgMap, tmp_path: Path,
                                             monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("OSMAG_WIFI_CACHE", str(tmp_path / "cache"))
    first = Localizer(sample_map, warm=True)
    assert len(list((tmp_path / "cache").glob("*.npz"))) == 1
    # A second localizer on the same map reads it: its links are never counted again.
    monkeypatch.setattr("osmag_wifi_spec.localization.links.LinkGeometry.links",
                        lambda *a, **k: pytest.fail("geometry recomputed"))
    second = Localizer(sample_map, warm=True)
    for fp in sample_map.fingerprints[:5]:
        a, b = first.locate(scan_of(fp)), second.locate(scan_of(fp))
        assert (a.x, a.y, a.level, a.sigma_m) == (b.x, b.y, b.level, b.sigma_m)
    monkeypatch.undo()
    # Another grid is another entry; with the cache off nothing is written.
    monkeypatch.setenv("OSMAG_WIFI_CACHE", str(tmp_path / "cache"))
    Localizer(sample_map, warm=True, grid_m=2.0)
    assert len(list((tmp_path / "cache").glob("*.npz"))) == 2
    monkeypatch.setenv("OSMAG_WIFI_CACHE", "off")
    Localizer(sample_map, warm=True, grid_m=3.0)
    assert len(list((tmp_path / "cache").glob("*.npz"))) == 2


def test_an_unreadable_cache_only_costs_time(sample_map: OsmAgMap, tmp_path: Path,
                                             monkeypatch: pytest.MonkeyPatch) -> None:
    cache = tmp_path / "cache"
    monkeypatch.setenv("OSMAG_WIFI_CACHE", str(cache))
    Localizer(sample_map, warm=True)
    (entry,) = cache.glob("*.npz")
    entry.write_bytes(b"not an npz file")
    fix = Localizer(sample_map, warm=True).locate(scan_of(sample_map.fingerprints[0]))
    assert fix.level == sample_map.fingerprints[0].level
    monkeypatch.setenv("OSMAG_WIFI_CACHE", str(tmp_path / "a-file"))
    (tmp_path / "a-file").write_text("")
    assert Localizer(sample_map, warm=True).locate(scan_of(sample_map.fingerprints[0])).level == fix.level


@pytest.mark.parametrize("damage", ["zip header only", "no walls array"])
def test_a_damaged_cache_entry_is_recomputed_and_replaced(damage: str, sample_map: OsmAgMap, tmp_path: Path,
                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    cache = tmp_path / "cache"
    monkeypatch.setenv("OSMAG_WIFI_CACHE", str(cache))
    truth = Localizer(sample_map, warm=True).locate(scan_of(sample_map.fingerprints[0]))
    (entry,) = cache.glob("*.npz")
    if damage == "zip header only":
        entry.write_bytes(b"PK\x03\x04garbage")
    else:
        with np.load(entry) as data:
            kept = {name: data[name] for name in data.files if name != "walls"}
        np.savez(entry, **kept)
    fix = Localizer(sample_map, warm=True).locate(scan_of(sample_map.fingerprints[0]))
    assert (fix.x, fix.y, fix.level) == (truth.x, truth.y, truth.level)
    with np.load(next(cache.glob("*.npz"))) as data:
        assert {"dist", "walls", "floors"} <= set(data.files)
@pytest.mark.realdata
def test_the_localizer_geometry_is_that_of_the_model_fit(real_data: Path) -> None:
    # The localizer fans out from each AP to its candidates (LinkGeometry.fan); the model fit and
    # the AP localizer ask LinkGeometry.links. On a map of several levels (links through floors)
    # they must agree to the last bit, or a map would predict other values than were fitted.
    aps = OsmAgMap.from_document(read_osm(real_data / "AP_MAP.osm"))
    loc = Localizer(aps, warm=False)
    xy, level, z = loc._cand_xy, loc._cand_level, loc._cand_z
    for ap in range(0, len(loc.aps), 5):
        fan = loc._links.fan(ap, xy, level, z)
        links = loc._links.links(np.full(len(xy), ap), xy, level, z)
        for a, b in zip(fan, links, strict=True):
            np.testing.assert_array_equal(a, b)
        assert links[2].max() > 10 and (links[3] > 0).any()


@pytest.mark.realdata
def test_a_cold_first_fix_is_the_warm_fix(real_data: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # A cold localizer counts the walls of a scan's heard APs on the spot; a warm one counted them
    # for every AP at load. The fixes must be the same to the last bit, not only close.
    monkeypatch.setenv("OSMAG_WIFI_CACHE", "off")
    aps = OsmAgMap.from_document(read_osm(real_data / "AP_MAP.osm"))
    tests = OsmAgMap.from_document(read_osm(real_data / "FingerprintedAreas.osm"))
    warm = Localizer(aps, warm=True)
    for fp in tests.fingerprints[::11]:
        cold = Localizer(aps, walls=warm.walls)
        a, b = cold.locate(scan_of(fp)), warm.locate(scan_of(fp))
        assert len(a.aps_used) > 1
        assert (a.x, a.y, a.level, a.sigma_m, a.residual_db) == (b.x, b.y, b.level, b.sigma_m, b.residual_db)
        for ap in {warm.aps.index(next(x for x in warm.aps if x.id == i)) for i in a.aps_used}:
            np.testing.assert_array_equal(cold.predicted_rssi(ap, "5G"), warm.predicted_rssi(ap, "5G"))
