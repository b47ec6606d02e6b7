"""Splitting a survey into walks by scan time."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import pytest

from osmag_wifi_spec.errors import InsufficientDataError
from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.localization.walks import split_walks
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.wifi import Fingerprint


def _fps(seconds: list[int | None]) -> list[Fingerprint]:
    """Fingerprints -1, -2, … scanned at these seconds (None: no time tag)."""
    return [Fingerprint(SimpleNamespace(id=-k), 0.0, 0.0, 0.0, 0.0, 1,  # type: ignore[arg-type]
                        {} if s is None else {"time_start_ns": str(s * 10**9)})
            for k, s in enumerate(seconds, start=1)]


def test_gaps_longer_than_the_limit_start_a_new_walk_and_walks_are_time_sorted():
    fps = _fps([30, 0, 10, 200, 215, 400])
    walks = split_walks(fps, max_gap_s=60)
    assert [[int(fp.tags["time_start_ns"]) // 10**9 for fp in w] for w in walks] == [[0, 10, 30], [200, 215], [400]]


def test_a_time_that_is_not_whole_nanoseconds_counts_as_none():
    fps = _fps([0, 10])
    fps[1].tags["time_start_ns"] = "-5"
    with pytest.raises(InsufficientDataError, match=r"\(node -2\)"):
        split_walks(fps)


def test_a_fingerprint_without_a_time_is_named():
    fps = _fps([0, None, 10])
    with pytest.raises(InsufficientDataError, match=r"1 fingerprint without a time_start_ns tag in whole nanoseconds \(node -2\)"):
        split_walks(fps)


@pytest.mark.realdata
def test_the_real_test_scans_form_five_walks(real_data: Path):
    m = OsmAgMap.from_document(read_osm(real_data / "FingerprintedAreas.osm"))
    walks = split_walks(m.fingerprints)
    assert sorted(len(w) for w in walks) == [4, 9, 11, 16, 26]
