"""Walks: a survey's fingerprints as the sequences a robot or surveyor recorded them in.

A walk is a run of scans sorted by ``time_start_ns`` with no gap longer than
``max_gap_s`` between consecutive scans.  Tracking runs over walks, and
evaluation holds out one walk at a time (the closest the shipped data comes to
areas without fingerprints).
"""

from __future__ import annotations

from collections.abc import Sequence
from itertools import pairwise

import numpy as np

from osmag_wifi_spec.defaults import WALK_MAX_GAP_S
from osmag_wifi_spec.errors import InsufficientDataError
from osmag_wifi_spec.model.wifi import Fingerprint
from osmag_wifi_spec.words import plural

#: A new walk starts after a gap longer than this (s).
DEFAULT_MAX_GAP_S = WALK_MAX_GAP_S
TIME_KEY = "time_start_ns"


def time_ns(fp: Fingerprint) -> int | None:
    """The fingerprint's scan start (Unix ns), or None when it has none or it is not whole nanoseconds."""
    return fp.time_start_ns


def split_walks(
    fingerprints: Sequence[Fingerprint], max_gap_s: float = DEFAULT_MAX_GAP_S
) -> list[list[Fingerprint]]:
    """The fingerprints as walks, each sorted by time, in the order they started.

    Raises InsufficientDataError naming the fingerprints that carry no usable
    ``time_start_ns`` (a walk needs every scan's time).
    """
    times = [time_ns(fp) for fp in fingerprints]
    untimed = [fp.id for fp, t in zip(fingerprints, times, strict=True) if t is None]
    if untimed:
        shown = ", ".join(str(i) for i in untimed[:5]) + (" …" if len(untimed) > 5 else "")
        raise InsufficientDataError(
            f"{plural(len(untimed), 'fingerprint')} without a {TIME_KEY} tag in whole nanoseconds (node {shown}): "
            "walks need the time of every scan",
            hint="import the survey with its scan times, or evaluate without walks")
    if not fingerprints:
        return []
    t = np.asarray(times, dtype=np.int64)
    order = np.argsort(t, kind="stable")
    gaps = np.diff(t[order]) > max_gap_s * 1e9
    starts = np.concatenate(([0], np.flatnonzero(gaps) + 1, [len(order)]))
    return [[fingerprints[int(i)] for i in order[a:b]] for a, b in pairwise(starts)]
