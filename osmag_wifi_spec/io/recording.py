"""A robot's raw recording as ``import-fingerprints`` reads it: JSON-lines scans and a CSV or TUM trajectory.

The inverse of :func:`~osmag_wifi_spec.io.scans.read_scans` (JSON lines) and
:func:`~osmag_wifi_spec.io.poses.read_poses`: ``export-fingerprints`` and
``simulate --recording`` write through :func:`write_recording`.

* **Scans**: one line per scan, ``{"timestamp_ns": N, "readings": [{"bssid", "rssi", "freq"}]}``.
* **Poses**, by the file's suffix: ``.tum`` gives TUM (``timestamp tx ty tz qx qy qz qw``,
  seconds with every nanosecond kept; z is the level's floor elevation, from which the
  import finds the level again; the yaw as a quaternion about z); anything else a CSV
  ``timestamp_ns,x,y,z,level`` with ``yaw`` when every pose has one.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from osmag_wifi_spec.io.atomic import write_files_atomic
from osmag_wifi_spec.io.scans.log import Reading

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class Recording:
    """Timed scans, and the trajectory they were taken along (poses at times of their own)."""

    scan_time_ns: npt.NDArray[np.int64]
    readings: Sequence[Sequence[Reading]]
    time_ns: npt.NDArray[np.int64]
    #: Local metres (east, north of the map's root), one row per pose.
    xy: FloatArray
    #: Metres above the lowest floor (the level's floor elevation).
    z: FloatArray
    level: npt.NDArray[np.int64]
    #: Heading (rad); NaN where unknown.
    yaw: FloatArray

    def __post_init__(self) -> None:
        n = len(self.time_ns)
        if self.xy.shape != (n, 2) or not len(self.z) == len(self.level) == len(self.yaw) == n:
            raise ValueError("a recording's pose arrays differ in length")
        if len(self.readings) != len(self.scan_time_ns):
            raise ValueError("a recording's scans and their times differ in length")

    def __len__(self) -> int:
        """The number of scans."""
        return len(self.scan_time_ns)


def is_tum(path: Path) -> bool:
    """Whether a trajectory file is written as TUM (by its suffix)."""
    return path.suffix.lower() == ".tum"


def write_recording(recording: Recording, scans: Path, poses: Path, *, overwrite: bool = False) -> None:
    """Write the scans as JSON lines and the poses as CSV or TUM (see the module docstring), both or neither.

    Raises
    ------
    OsmAgFileError
        If an output exists (without ``overwrite``), the two are one file, or a write fails.
    """
    write_files_atomic({scans: scans_jsonl(recording).encode("utf-8"),
                        poses: (poses_tum(recording) if is_tum(poses) else poses_csv(recording)).encode("utf-8")},
                       overwrite=overwrite)


def scans_jsonl(recording: Recording) -> str:
    """The scans as JSON lines."""
    lines = []
    for t, readings in zip(recording.scan_time_ns.tolist(), recording.readings, strict=True):
        rows = [{"bssid": b, "rssi": r, **({} if f is None or math.isnan(f) else {"freq": round(f)})}
                for b, r, f in readings]
        lines.append(json.dumps({"timestamp_ns": t, "readings": rows}) + "\n")
    return "".join(lines)


def poses_csv(recording: Recording) -> str:
    """The poses as CSV, with a yaw column when every pose has a yaw."""
    with_yaw = bool(len(recording.yaw)) and not np.isnan(recording.yaw).any()
    out = ["timestamp_ns,x,y,z,level" + (",yaw" if with_yaw else "") + "\n"]
    for i, t in enumerate(recording.time_ns.tolist()):
        x, y = recording.xy[i].tolist()
        row = f"{t},{x!r},{y!r},{float(recording.z[i])!r},{int(recording.level[i])}"
        out.append(row + (f",{float(recording.yaw[i])!r}" if with_yaw else "") + "\n")
    return "".join(out)


def poses_tum(recording: Recording) -> str:
    """The poses as TUM lines (``timestamp tx ty tz qx qy qz qw``); an unknown yaw is written as 0."""
    out = ["# timestamp tx ty tz qx qy qz qw\n"]
    for i, t in enumerate(recording.time_ns.tolist()):
        yaw = float(recording.yaw[i])
        half = 0.0 if math.isnan(yaw) else yaw / 2.0
        x, y = recording.xy[i].tolist()
        out.append(f"{t // 10**9}.{t % 10**9:09d} {x!r} {y!r} {float(recording.z[i])!r} 0.0 0.0 "
                   f"{math.sin(half)!r} {math.cos(half)!r}\n")
    return "".join(out)
