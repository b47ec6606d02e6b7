"""The Horus-style baseline: a Gaussian per BSSID and print, the likelihood of the scan."""

from __future__ import annotations

import math

import pytest

from osmag_wifi_spec.localization.horus import HorusLocator
from osmag_wifi_spec.localization.localizer import NoFixError, Reading, Scan
from osmag_wifi_spec.model.osmag import OsmAgMap
from tests.mapkit import FRAME, MapKit, two_rooms

SIX = [f"aa:00:00:00:00:0{j}" for j in range(6)]


def _two_prints(first: list[float], second: list[float], *, level2: int = 1) -> OsmAgMap:
    kit = MapKit()
    two_rooms(kit)
    if level2 != 1:
        two_rooms(kit, level=level2)
    kit.fingerprint((1.0, 1.0), 1, [(b, str(r), "5180") for b, r in zip(SIX, first, strict=True)])
    kit.fingerprint((9.0, 4.0), level2, [(b, str(r), "5180") for b, r in zip(SIX, second, strict=True)])
    return OsmAgMap.from_document(kit.doc)


def _scan(values: list[float]) -> Scan:
    return Scan.of(Reading(b, r, 5180.0) for b, r in zip(SIX, values, strict=True))


def test_the_most_likely_print_places_the_fix() -> None:
    scan = [-50.0, -55.0, -60.0, -65.0, -70.0, -75.0]
    m = _two_prints([v + 2 for v in scan], [v - 7 for v in scan])
    fix = HorusLocator(m.fingerprints, FRAME, k=2).locate(_scan(scan))
    assert math.hypot(fix.x - 1.0, fix.y - 1.0) < 0.1  # 2 dB off is far likelier than 7 dB off
    assert fix.aps_used[0] == m.fingerprints[0].id


def test_one_odd_bssid_does_not_outweigh_the_others() -> None:
    scan = [-50.0, -55.0, -60.0, -65.0, -70.0, -75.0]
    # The first print matches five BSSIDs within 1 dB and misses one by 40 dB; the second
    # is 6 dB off on all six.  Uncapped, the 40 dB miss alone (z = 10) would decide.
    first = [v + 1 for v in scan[:5]] + [scan[5] + 40]
    m = _two_prints(first, [v + 6 for v in scan])
    fix = HorusLocator(m.fingerprints, FRAME, k=1).locate(_scan(scan))
    assert fix.x < 5.0


def test_the_level_is_the_likeliest_prints_and_unknown_scans_fail() -> None:
    scan = [-50.0, -55.0, -60.0, -65.0, -70.0, -75.0]
    m = _two_prints([v - 9 for v in scan], scan, level2=2)
    horus = HorusLocator(m.fingerprints, FRAME, k=2)
    fix = horus.locate(_scan(scan))
    assert fix.level == 2 and fix.level_probability > 0.9
    with pytest.raises(NoFixError, match="none of the 1 BSSIDs"):
        horus.locate(Scan.of([Reading("ff:00:00:00:00:01", -50.0, 5180.0)]))


def test_leave_one_out_locates_each_print_on_the_other() -> None:
    scan = [-50.0, -55.0, -60.0, -65.0, -70.0, -75.0]
    result = HorusLocator(_two_prints(scan, scan).fingerprints, FRAME, k=1).cross_validate()
    assert [round(p.error_m or 0.0, 2) for p in result.points] == [round(math.hypot(8.0, 3.0), 2)] * 2
