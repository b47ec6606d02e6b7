"""The key table: canonical keys, aliases found in real files, deprecations."""

from __future__ import annotations

import re

import pytest

from osmag_wifi_spec.spec import key_table
from osmag_wifi_spec.spec.keys import KeyStatus, raw_spec

JOSM_UNCOMMON_CHARACTER = re.compile(r"""[=+/&<>;'"%#@\\,.{}?*^$]""")  # deprecated.mapcss


@pytest.mark.parametrize(
    ("key", "status", "canonical"),
    [
        ("osmAG:WiFi:BSSID:12", "canonical", "osmAG:WiFi:BSSID:12"),
        ("osmAG:WIFI:BSSID:12", "alias", "osmAG:WiFi:BSSID:12"),
        ("osmAG:WiFi:BSSID:5G:3", "canonical", "osmAG:WiFi:BSSID:5G:3"),
        ("osmAG:WiFi:BSSID:2.4G:0", "alias", "osmAG:WiFi:BSSID:2G4:0"),
        ("osmAG:WIFI:BSSID:5.8G:1", "alias", "osmAG:WiFi:BSSID:5G:1"),
        ("osmAG:WIFI:Frequency:2.4G", "deprecated", None),
        ("osmAG:WiFi:level", "alias", "osmAG:WiFi:AP:level"),
        ("osmAG:areatype", "alias", "osmAG:areaType"),
        ("osmAG:WiFi:model:5G:wall_loss", "canonical", "osmAG:WiFi:model:5G:wall_loss"),
        ("osmAG:WiFi:Bogus", "unknown", None),
    ],
)
def test_resolution(key: str, status: str, canonical: str | None) -> None:
    r = key_table().resolve(key)
    assert (r.status.value, r.canonical) == (status, canonical)


def test_value_aliases_and_bssid_case() -> None:
    t = key_table()
    assert t.canonical_value("osmAG:areaType", "stair") == "stairs"
    assert t.canonical_value("osmAG:WiFi:BSSID:1", "AA:BB:CC:DD:EE:FF") == "aa:bb:cc:dd:ee:ff"
    assert t.canonical_value("name", "Room A") == "Room A"


def test_canonical_keys_avoid_josm_uncommon_character_warning() -> None:
    for row in raw_spec()["keys"]:
        sample = (row["key"].replace("<i>", "1").replace("<k>", "0").replace("<band>", "2G4").replace("<param>", "n")
                  .replace("<setting>", "wall_spread"))
        assert not JOSM_UNCOMMON_CHARACTER.search(sample), row["key"]
    # ...while the dataset's dotted band flag does trip it, hence its deprecation.
    assert JOSM_UNCOMMON_CHARACTER.search("osmAG:WIFI:Frequency:2.4G")
    assert key_table().resolve("osmAG:WIFI:Frequency:2.4G").status is KeyStatus.DEPRECATED


def test_each_decimal_key_of_the_spec_page_has_its_own_example() -> None:
    from osmag_wifi_spec.spec.render import render_markdown

    rows = [line for line in render_markdown().splitlines() if "a decimal number (such as" in line]
    examples = [line.split("(such as ", 1)[1].split(")", 1)[0] for line in rows]
    assert len(rows) >= 7 and len(set(examples)) == len(examples), examples
    yaw = next(line for line in rows if line.startswith("| `osmAG:WiFi:Yaw`"))
    assert "| rad |" in yaw and "-57.5" not in yaw
