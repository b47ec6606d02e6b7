"""JOSM's own window, under Xvfb, with our presets, paint style and rules installed as a mapper would."""

from __future__ import annotations

from pathlib import Path

import pytest

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.josm import export
from tests import josm
from tests.conftest import SAMPLES

pytestmark = [pytest.mark.josm]

#: Doors, access points, and the sample's fingerprints (11 to 15 BSSIDs heard), in our style's colours.
DOOR, AP, FINGERPRINT = "#ff7f00", "#2166ac", "#fc8d59"


def _drawn(rgb: josm.np.ndarray) -> bool:
    return all(josm.has_colour(rgb, c) for c in (DOOR, AP, FINGERPRINT))


def test_josm_opens_the_sample_with_our_files_and_its_level_buttons_filter_it(josm_gui_installed: None,
                                                                             tmp_path: Path) -> None:
    files = tmp_path / "osmag-josm"
    export(files)
    sample = SAMPLES / "building.osm"
    doc = read_osm(sample)
    levels = {w.get("level") for w in doc.elements("way")} - {None}
    aps = [n for n in doc.elements("node") if n.get("osmAG:node:type") == "AP"]
    with josm.josm_window(sample, files, tmp_path) as window:
        shot = window.wait_for(_drawn)
        log = window.log.read_text(encoding="utf-8", errors="replace")
        assert window.proc.poll() is None, log[-3000:]
        rgb = josm.pixels(shot)
        assert _drawn(rgb), f"no doors, APs or fingerprints in our colours on {shot}"
        # Our three files loaded without complaint.
        assert f"Adding {files / 'osmag-wifi.validator.mapcss'} to tag checker" in log
        assert not [line for line in log.splitlines() if "SEVERE" in line and "osmag-wifi" in line]
        # JOSM's level buttons (the auto filter on `level`): a "level:" label, then one per level, highest first.
        buttons = josm.level_buttons(rgb)
        assert len(buttons) == 1 + len(levels), (buttons, levels, shot)
        x, y = buttons[-1]  # the lowest level
        window.click(x, y)
        pressed = window.wait_for(lambda px: josm.button_pressed(px, x, y), timeout=30)
        assert josm.button_pressed(josm.pixels(pressed), x, y), pressed
        filtered = window.settled()
        # The filter keys on `level` alone: the level-1 APs stay drawn only if they carry it
        # (osmAG keeps it in osmAG:WiFi:AP:level); otherwise JOSM greys them out with the other level.
        level_1_aps = [n for n in aps if n.get("osmAG:WiFi:AP:level") == min(levels, key=int)]
        assert level_1_aps
        tagged = all(n.get("level") is not None for n in level_1_aps)
        assert josm.has_colour(josm.pixels(filtered), AP) == tagged, filtered
