"""A map's fingerprints as the raw recording a robot would have made (the inverse of the survey import).

Each fingerprint becomes one scan at its ``time_start_ns``, taken at the
fingerprint's position, with its readings (its mean RSSI per BSSID); the
trajectory holds one pose per scan, at the level's floor elevation, with the
fingerprint's yaw.  Imported with ``import-fingerprints``, the recording
gives the same positions, levels, readings, yaws and start times again
(readings outside -120..0 dBm are dropped by the import, as for any survey).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from osmag_wifi_spec.errors import OsmAgModelError
from osmag_wifi_spec.io.recording import Recording, write_recording
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.wifi import Fingerprint
from osmag_wifi_spec.words import plural

#: How long (s) the robot of an exported recording stands still either side of each scan: the import measures
#: its speed over a second around a scan, and a fingerprint is a spot the robot stood at.
HOLD_S = 0.5
HOLD_NS = round(HOLD_S * 1e9)


def timed_fingerprints(m: OsmAgMap) -> list[Fingerprint]:
    """The map's placed fingerprints in time order.

    Raises
    ------
    OsmAgModelError
        If the map has none, or one has no whole ``time_start_ns`` (the first is named).
    """
    fps = [fp for fp in m.fingerprints if fp.level is not None and math.isfinite(fp.x) and math.isfinite(fp.y)]
    if not fps:
        raise OsmAgModelError("the map has no fingerprint nodes with a position and a level", path=m.document.path,
                              hint="give a survey, such as one import-fingerprints or simulate wrote")
    untimed = [fp for fp in fps if fp.time_start_ns is None]
    if untimed:
        first = untimed[0]
        raise OsmAgModelError(
            f"{plural(len(untimed), 'fingerprint')} of {len(fps)} have no time_start_ns (whole nanoseconds), "
            f"such as node {first.id}", path=m.document.path, line=first.element.line,
            hint="a recording is ordered by time: give every fingerprint its time_start_ns")
    return sorted(fps, key=lambda fp: (fp.time_start_ns, fp.id))


def recording_of(m: OsmAgMap, fingerprints: Sequence[Fingerprint] | None = None) -> Recording:
    """The recording of ``fingerprints`` (default: :func:`timed_fingerprints` of ``m``), in time order.

    The robot stands at each fingerprint for up to :data:`HOLD_S` either side of its scan (less when
    the next scan comes sooner), and drives straight from one to the next.
    """
    fps = list(fingerprints) if fingerprints is not None else timed_fingerprints(m)
    t = np.array([fp.time_start_ns for fp in fps], dtype=np.int64)
    levels = np.array([int(fp.level or 0) for fp in fps], dtype=np.int64)
    xy = np.array([[fp.x, fp.y] for fp in fps], dtype=np.float64).reshape(-1, 2)
    yaw = np.array([_yaw(fp) for fp in fps], dtype=np.float64)
    # A third of the gap at most, so that the poses of neighbouring scans keep their order.
    gap = np.diff(t)
    before = np.minimum(np.r_[HOLD_NS, gap // 3], HOLD_NS)
    after = np.minimum(np.r_[gap // 3, HOLD_NS], HOLD_NS)
    times = np.column_stack([t - before, t, t + after]).ravel()
    keep = np.r_[True, np.diff(times) > 0]  # a hold of 0 ns repeats the scan's time
    pick = np.repeat(np.arange(len(fps)), 3)[keep]
    return Recording(
        scan_time_ns=t,
        readings=[[(b, float(r), None if math.isnan(f) else float(f))
                   for b, r, f in zip(fp.bssids, fp.rssi.tolist(), fp.freq.tolist(), strict=True)] for fp in fps],
        time_ns=times[keep], xy=xy[pick], z=np.array([m.elevation(int(lv)) for lv in levels[pick]], dtype=np.float64),
        level=levels[pick], yaw=yaw[pick],
    )


def export_recording(m: OsmAgMap, scans: str | Path, poses: str | Path, *, overwrite: bool = False) -> Recording:
    """Write the map's fingerprints as a recording (scans as JSON lines, poses as CSV or, for .tum, TUM).

    Raises
    ------
    OsmAgModelError
        As :func:`timed_fingerprints`.
    OsmAgFileError
        As :func:`~osmag_wifi_spec.io.recording.write_recording`.
    """
    recording = recording_of(m)
    write_recording(recording, Path(scans), Path(poses), overwrite=overwrite)
    return recording


def _yaw(fp: Fingerprint) -> float:
    try:
        value = float(fp.tags.get("osmAG:WiFi:Yaw", "nan"))
    except ValueError:
        return math.nan
    return value if math.isfinite(value) else math.nan
