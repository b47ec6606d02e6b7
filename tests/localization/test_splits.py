"""Cross-validation splits: leave-one-out, random folds, walks by time, spatial blocks."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from osmag_wifi_spec.errors import InsufficientDataError, OsmAgParameterError
from osmag_wifi_spec.localization.splits import Split, fold_labels
from osmag_wifi_spec.model.wifi import Fingerprint


def _fps(seconds: list[int | None]) -> list[Fingerprint]:
    """Fingerprints -1, -2, … scanned at these seconds (None: no time tag)."""
    return [Fingerprint(SimpleNamespace(id=-k), 0.0, 0.0, 0.0, 0.0, 1,  # type: ignore[arg-type]
                        {} if s is None else {"time_start_ns": str(s * 10**9)})
            for k, s in enumerate(seconds, start=1)]


def test_walks_are_folds_in_the_order_they_started_whatever_the_file_order() -> None:
    labels = Split("walks").labels(_fps([500, 0, 10, 200, 215, 30]), np.zeros((6, 2)))
    assert labels.tolist() == [2, 0, 0, 1, 1, 0]


def test_one_walk_or_an_untimed_scan_is_refused_with_what_to_do() -> None:
    with pytest.raises(InsufficientDataError, match="one walk") as one:
        Split("walks").labels(_fps([0, 10, 20]), np.zeros((3, 2)))
    assert "blocks" in (one.value.hint or "")
    with pytest.raises(InsufficientDataError, match="node -2"):
        Split("walks").labels(_fps([0, None, 500]), np.zeros((3, 2)))


def test_blocks_group_scans_by_place_and_do_not_change_between_runs() -> None:
    rng = np.random.default_rng(3)
    west = rng.normal((0.0, 0.0), 2.0, size=(20, 2))
    east = rng.normal((100.0, 0.0), 2.0, size=(20, 2))
    north = rng.normal((50.0, 80.0), 2.0, size=(20, 2))
    xy = np.vstack([west, east, north])
    split = Split("blocks", 3)
    labels = split.labels(_fps([0] * 60), xy)
    assert sorted(np.unique(labels).tolist()) == [0, 1, 2]
    for group in (labels[:20], labels[20:40], labels[40:]):
        assert len(set(group.tolist())) == 1  # a cluster is never cut
    assert np.array_equal(labels, split.labels(_fps([0] * 60), xy))


def test_scans_at_one_place_make_no_blocks() -> None:
    with pytest.raises(InsufficientDataError, match="one block"):
        Split("blocks", 3).labels(_fps([0] * 5), np.ones((5, 2)))


def test_random_folds_are_balanced_and_seeded() -> None:
    labels = fold_labels(4, 10)
    assert sorted(np.bincount(labels).tolist()) == [2, 2, 3, 3]
    assert np.array_equal(labels, Split("random", 4).labels(_fps([0] * 10), np.zeros((10, 2))))
    assert fold_labels(None, 3).tolist() == [0, 1, 2]
    with pytest.raises(OsmAgParameterError, match="give 2 to 3"):
        fold_labels(5, 3)
    with pytest.raises(OsmAgParameterError, match="2 fold labels for 3"):
        fold_labels([0, 1], 3)


def test_a_split_knows_whether_it_takes_a_number() -> None:
    assert Split("blocks", 6).name == "6 spatial blocks"
    assert Split("walks").name == "leave-one-walk-out"
    with pytest.raises(OsmAgParameterError):
        Split("blocks")
    with pytest.raises(OsmAgParameterError):
        Split("walks", 3)
