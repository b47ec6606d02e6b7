"""The validator on the paper's real data: it loads every file and reports its real defects."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import pytest

from osmag_wifi_spec.validators import validate_path

pytestmark = pytest.mark.realdata


def _codes(path: Path) -> Counter[str]:
    return Counter(f.code for f in validate_path(path).findings)


def test_base_map_defects(real_data: Path) -> None:
    report = validate_path(real_data / "base_map.osm")
    c = Counter(f.code for f in report.findings)
    assert report.counts["areas"] == 250 and report.counts["passages"] == 269
    # Rooms of building E1d name parents E1d-F1..F3 that the map does not have.
    missing = {f.message.split("'")[1] for f in report.findings if f.code == "PARENT_MISSING"}
    assert missing == {"E1d-F1", "E1d-F2", "E1d-F3"} and c["PARENT_MISSING"] == 78
    assert c["WAY_DUPLICATE"] == 5  # two areas and three passages drawn twice
    assert c["AREA_SELF_INTERSECTS"] == 4
    assert c["PASSAGE_AREA_MISSING"] == 11  # e.g. osmAG:to='fycl'
    assert c["WAY_UNTYPED"] == 1
    assert "FINGERPRINT_OUTSIDE" not in c and "ROOT_MISSING" not in c


def test_fingerprint_quirks(real_data: Path) -> None:
    report = validate_path(real_data / "FingerprintedAreas.osm")
    c = Counter(f.code for f in report.findings)
    assert report.counts["fingerprints"] == 66 and report.counts["readings"] == 3255
    out_of_range = sorted(f.message for f in report.findings if f.code == "RSSI_OUT_OF_RANGE")
    # The values as the file writes them (17.0), as JOSM's panel shows them too.
    assert out_of_range == ["osmAG:WiFi:RSSI:1=17.0 dBm is outside [-120, 0]",
                            "osmAG:WiFi:RSSI:1=7.0 dBm is outside [-120, 0]"]
    assert c["RSSI_SUSPICIOUS"] == 5
    assert "FINGERPRINT_OUTSIDE" not in c, "every real test scan lies in a mapped area"
    assert "FREQ_NOT_CHANNEL" not in c and "READING_INCOMPLETE" not in c


def test_ap_map_quirks(real_data: Path) -> None:
    c = _codes(real_data / "AP_MAP.osm")
    assert c["KEY_DEPRECATED"] == 3 * 48  # osmAG:WIFI:Frequency:2.4G and two more on every AP, one finding per key
    assert c["BSSID_REPEATED"] == 48  # list entry 4 repeats entry 0
    assert c["BSSID_CASE"] == 48
    assert "BSSID_ON_SEVERAL_APS" not in c and "WIFI_LEVEL_UNKNOWN" not in c
