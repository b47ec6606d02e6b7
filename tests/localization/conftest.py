"""Fixtures of the localization tests: the sample building and a localizer on it."""

from __future__ import annotations

from pathlib import Path

import pytest

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.localization.localizer import Localizer
from osmag_wifi_spec.model.osmag import OsmAgMap


@pytest.fixture(scope="module")
def sample_map(samples: Path) -> OsmAgMap:
    return OsmAgMap.from_document(read_osm(samples / "building.osm"))


@pytest.fixture(scope="module")
def localizer(sample_map: OsmAgMap) -> Localizer:
    return Localizer(sample_map)
