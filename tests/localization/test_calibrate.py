"""Calibrating the localizer: receiver offset, slope, coverage, and folds that never see themselves."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from osmag_wifi_spec.errors import CalibrationError, OsmAgParameterError
from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.localization.calibrate import COVERAGE, calibrate, cross_validate
from osmag_wifi_spec.localization.evaluate import evaluate
from osmag_wifi_spec.localization.localizer import Localizer, Reading, Scan
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.wifi import Fingerprint


def _weak_readings_scrambled(fps: list[Fingerprint], seed: int = 0) -> list[Fingerprint]:
    """The fingerprints with every reading 15 dB or more below the strongest shifted by up to +-15 dB."""
    rng = np.random.default_rng(seed)
    out = []
    for fp in fps:
        weak = fp.rssi < fp.rssi.max() - 15.0
        rssi = np.clip(fp.rssi + weak * rng.uniform(-15.0, 15.0, len(fp.rssi)), -95.0, -20.0)
        out.append(replace(fp, rssi=rssi))
    return out


def test_noisy_weak_readings_get_a_slope_and_the_fixes_improve(localizer: Localizer,
                                                               sample_map: OsmAgMap) -> None:
    scans = _weak_readings_scrambled(sample_map.fingerprints)
    cal = calibrate(localizer, scans, offsets=(0.0,))  # the receiver reads as the model expects
    assert cal.sigma_slope > 0 and cal.scans == len(scans) and cal.rx_offset == 0.0
    slopes = cal.along(1)
    assert slopes[cal.sigma_slope] < 0.95 * slopes[0.0]
    # Applied to the model, the scale makes 63 % of these fixes fall within sigma_m.
    tuned = Localizer(sample_map, model=cal.apply(localizer.model))
    within = evaluate(tuned, scans).metrics()["within_sigma"]
    assert within == pytest.approx(COVERAGE, abs=1.5 / len(scans))


def test_clean_scans_keep_a_small_slope(localizer: Localizer, sample_map: OsmAgMap) -> None:
    # The sample's readings follow the model with one sigma for all: trusting weak ones less gains little.
    cal = calibrate(localizer, sample_map.fingerprints)
    assert cal.sigma_slope <= 1.0 and abs(cal.rx_offset) <= 2.0
    assert cal.along(1)[cal.sigma_slope] <= cal.along(1)[0.0]


def test_a_receiver_reading_weaker_gets_its_offset_back(localizer: Localizer, sample_map: OsmAgMap) -> None:
    # A receiver that reads 8 dB below the survey's: the fixes drift away from the APs until corrected.
    weak = [replace(fp, rssi=fp.rssi - 8.0) for fp in sample_map.fingerprints]
    cal = calibrate(localizer, weak)
    assert 6.0 <= cal.rx_offset <= 10.0
    offsets = cal.along(0)
    assert offsets[cal.rx_offset] < offsets[0.0]
    # The offset reaches the readings: a tuned localizer puts a scan where the corrected readings say.
    fp = weak[0]
    scan = Scan.of(Reading(b, float(r), float(f)) for b, r, f in zip(fp.bssids, fp.rssi, fp.freq, strict=True))
    tuned = localizer.tuned(cal.rx_offset, cal.sigma_slope, 1.0)
    fix, plain = tuned.locate(scan), localizer.locate(scan)
    assert np.hypot(fix.x - fp.x, fix.y - fp.y) < np.hypot(plain.x - fp.x, plain.y - fp.y) + 1e-9


def test_each_fold_is_calibrated_on_the_others_only(localizer: Localizer, sample_map: OsmAgMap) -> None:
    scans = _weak_readings_scrambled(sample_map.fingerprints)
    n = len(scans)
    result, cals = cross_validate(localizer, scans, 4, offsets=(0.0,))
    assert [p.id for p in result.points] == [fp.id for fp in scans], "points keep the scans' order"
    assert len(cals) == 4 and sum(n - c.scans for c in cals) == n
    loo, loo_cals = cross_validate(localizer, scans, offsets=(0.0,))
    assert len(loo_cals) == n and all(c.scans == n - 1 for c in loo_cals)
    assert loo.metrics()["failed"] == 0


def test_too_few_scans(localizer: Localizer, sample_map: OsmAgMap) -> None:
    with pytest.raises(CalibrationError, match="only 3 of 3 calibration scans"):
        calibrate(localizer, sample_map.fingerprints[:3])
    with pytest.raises(OsmAgParameterError, match="give 2 to"):
        cross_validate(localizer, sample_map.fingerprints[:6], 7)


@pytest.mark.slow
@pytest.mark.realdata
def test_real_data_calibrated_on_other_folds(real_data: Path) -> None:
    aps = OsmAgMap.from_document(read_osm(real_data / "AP_MAP.osm"))
    tests = OsmAgMap.from_document(read_osm(real_data / "FingerprintedAreas.osm"))
    result, cals = cross_validate(Localizer(aps), tests.fingerprints, 6)
    m = result.metrics()
    # The README's table: 4.66 m mean and 9.65 m p95 uncalibrated, 3.22 and 6.77 calibrated on the other folds.
    assert m["failed"] == 0 and m["floor_accuracy"] >= 0.97
    assert m["mean_m"] < 3.5 and m["p95_m"] < 7.5
    assert 0.53 <= m["within_sigma"] <= 0.73
    # These scans read weaker than the paper's model expects.
    assert all(c.sigma_slope > 0 and c.rx_offset > 0 for c in cals)
