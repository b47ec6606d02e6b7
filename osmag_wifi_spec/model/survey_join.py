"""Join a survey's WiFi scans with the robot's trajectory into fingerprints (pure numpy).

The rules, in the order they apply (:func:`join_survey`):

1. **Trajectory.** Poses are sorted by time; of poses with the same time the first is kept.
2. **Position.** A scan's position is the trajectory interpolated linearly at the scan's time
   (x, y and z; the yaw on the unwrapped angle).
3. **Outside.** Scans before the first pose or after the last are dropped.
4. **Too fast.** A scan is dropped when the robot moved faster than ``max_speed`` around it:
   the distance between the positions :data:`SPEED_SPAN_S` / 2 before and after the scan,
   per second.  A scan taken on the move smears its readings along the path.
5. **Level.** A forced level; else the ``level`` of the pose nearest in time; else from z:
   the highest level whose floor elevation is at or below z + :data:`LEVEL_Z_TOLERANCE_M`
   (a robot's z wobbles around its floor).  Scans below the lowest floor are dropped.
6. **Windows.** Consecutive scans on one level form one fingerprint while they are less than
   ``window_s`` after the window's first scan and within ``radius_m`` of its position (the
   paper averages 3-5 s at a spot).  ``window_s`` 0 makes every scan its own fingerprint.
7. **Averaging.** A fingerprint's position is the mean of its scans' positions; the RSSI of
   each BSSID is the mean in dB over the scans that heard it (a scan that missed a BSSID does
   not count as a very weak reading); the frequency is the first one given; the yaw is the
   circular mean.  Readings keep the order in which the BSSIDs were first heard.
"""

from __future__ import annotations

import datetime as dt
import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import numpy.typing as npt

from osmag_wifi_spec.defaults import DEFAULT_MAX_SPEED, DEFAULT_RADIUS_M, DEFAULT_WINDOW_S
from osmag_wifi_spec.errors import (
    FLAG,
    BadRowError,
    InsufficientDataError,
    OsmAgModelError,
    OsmAgParameterError,
)
from osmag_wifi_spec.io.poses import Poses
from osmag_wifi_spec.io.scans import MAX_TIME_NS, BadRow, NoRowsError, ScanLog
from osmag_wifi_spec.model.alignment import Transform2D
from osmag_wifi_spec.model.frame import LocalFrame, on_earth

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

#: Time span (s) over which the robot's speed at a scan is measured.
SPEED_SPAN_S = 1.0
#: A robot's z may dip this far (m) below its floor and still be on that level.
LEVEL_Z_TOLERANCE_M = 0.5
#: Poses farther than this (m) from the map's root are bad rows: no indoor survey spans 100 km.
MAX_POSE_DISTANCE_M = 100_000.0


@dataclass(frozen=True)
class JoinOptions:
    """How scans become fingerprints (see the module docstring for the rules)."""

    window_s: float = DEFAULT_WINDOW_S
    radius_m: float = DEFAULT_RADIUS_M
    max_speed: float = DEFAULT_MAX_SPEED
    #: Put every fingerprint on this level instead of the trajectory's.
    level: int | None = None

    def __post_init__(self) -> None:
        if not (math.isfinite(self.window_s) and self.window_s >= 0):
            raise OsmAgParameterError(f"window {self.window_s} s: give a finite number of seconds, 0 or more",
                                      param="window_s")
        if not (math.isfinite(self.radius_m) and self.radius_m > 0):
            raise OsmAgParameterError(f"radius {self.radius_m} m: give a positive distance", param="radius_m")
        if not self.max_speed > 0:
            raise OsmAgParameterError(f"max speed {self.max_speed} m/s: give a positive speed", param="max_speed")


@dataclass(frozen=True, eq=False)
class Track:
    """A trajectory in the map's local frame, strictly increasing in time."""

    time_ns: IntArray
    xy: FloatArray
    z: FloatArray | None = None
    yaw: FloatArray | None = None
    level: IntArray | None = None

    def __post_init__(self) -> None:
        n = len(self.time_ns)
        if self.xy.shape != (n, 2):
            raise ValueError(f"xy has shape {self.xy.shape}, expected ({n}, 2)")
        for name in ("z", "yaw", "level"):
            a = getattr(self, name)
            if a is not None and len(a) != n:
                raise ValueError(f"{name} has {len(a)} rows, time_ns {n}")
        if n > 1 and not (np.diff(self.time_ns) > 0).all():
            raise ValueError("time_ns must increase strictly (build with Track.from_arrays)")

    @classmethod
    def from_arrays(cls, time_ns: npt.ArrayLike, xy: npt.ArrayLike, *, z: npt.ArrayLike | None = None,
                    yaw: npt.ArrayLike | None = None, level: npt.ArrayLike | None = None) -> Track:
        """Sort by time and keep the first of poses with equal times."""
        t = np.asarray(time_ns, dtype=np.int64)
        order = np.argsort(t, kind="stable")
        _, first = np.unique(t[order], return_index=True)
        pick = order[first]

        xy_arr = np.asarray(xy, dtype=np.float64).reshape(-1, 2)[pick]
        z_arr = None if z is None else np.asarray(z, dtype=np.float64)[pick]
        yaw_arr = None if yaw is None else np.asarray(yaw, dtype=np.float64)[pick]
        level_arr = None if level is None else np.asarray(level, dtype=np.int64)[pick]
        return cls(t[pick], xy_arr, z=z_arr, yaw=yaw_arr, level=level_arr)

    def __len__(self) -> int:
        return len(self.time_ns)


def poses_on_map(poses: Poses, frame: LocalFrame, *, strict: bool = False) -> Poses:
    """``poses`` without the rows that are not on Earth or far off the map, which become bad rows.

    A pose farther than :data:`MAX_POSE_DISTANCE_M` from the map's root (in x, y or z) is a
    unit or frame mix-up; written as a node it would be a coordinate JOSM cannot place.

    Raises
    ------
    BadRowError
        With ``strict``, at the first such row.
    NoRowsError
        Without, when no pose is left (the first reasons).
    """
    if poses.xy is not None:
        x, y = poses.xy[:, 0], poses.xy[:, 1]
        lat, lon = frame.to_latlon(x, y)
    else:
        assert poses.latlon is not None
        lat, lon = poses.latlon[:, 0], poses.latlon[:, 1]
        x, y = frame.to_xy(lat, lon)
    z = poses.z if poses.z is not None else np.zeros(len(poses))
    with np.errstate(invalid="ignore", over="ignore"):
        far = np.maximum.reduce([np.abs(x), np.abs(y), np.abs(z)]) > MAX_POSE_DISTANCE_M
        off_earth = ~on_earth(lat, lon)
    bad = np.flatnonzero(far | off_earth)
    if not len(bad):
        return poses
    rows = []
    for i in bad.tolist():
        where = (f"z {z[i]:g} m" if abs(z[i]) > MAX_POSE_DISTANCE_M
                 else f"x, y {x[i]:g}, {y[i]:g} m" if poses.xy is not None else f"lat, lon {lat[i]:g}, {lon[i]:g}")
        why = (f"more than {MAX_POSE_DISTANCE_M / 1000:g} km from the map's root node" if far[i]
               else f"at lat, lon {lat[i]:g}, {lon[i]:g}, not on Earth")
        row = BadRow(poses.path, int(poses.line[i]), f"{where} is {why}")
        if strict:
            raise BadRowError(row.message, path=row.path, line=row.line, param="strict",
                              hint=f"fix the row, or leave out {FLAG} to skip bad rows")
        rows.append(row)
    keep = np.ones(len(poses), dtype=bool)
    keep[bad] = False
    bad_rows = tuple(sorted((*poses.bad_rows, *rows), key=lambda r: r.line))
    if not keep.any():
        raise NoRowsError("no pose is on the map", bad_rows, path=poses.path,
                          hint="x, y are metres east and north of the map's root node" if poses.xy is not None
                          else "check that the trajectory was recorded in the building of the map")

    def kept(a: npt.NDArray[Any] | None) -> npt.NDArray[Any] | None:
        return None if a is None else a[keep]

    return replace(poses, time_ns=poses.time_ns[keep], line=poses.line[keep], xy=kept(poses.xy),
                   latlon=kept(poses.latlon), z=kept(poses.z), yaw=kept(poses.yaw), level=kept(poses.level),
                   bad_rows=bad_rows)


def track_from_poses(poses: Poses, frame: LocalFrame) -> Track:
    """The trajectory of ``poses`` in ``frame`` (lat/lon projected to local metres)."""
    if poses.xy is not None:
        xy = poses.xy
    else:
        assert poses.latlon is not None
        x, y = frame.to_xy(poses.latlon[:, 0], poses.latlon[:, 1])
        xy = np.column_stack([x, y])
    return Track.from_arrays(poses.time_ns, xy, z=poses.z, yaw=poses.yaw, level=poses.level)


@dataclass(frozen=True, eq=False)
class SurveyFingerprints:
    """Fingerprints made from a survey, as arrays, and what was dropped on the way.

    Readings of fingerprint ``i`` are rows ``offsets[i]:offsets[i + 1]`` of
    ``bssid``, ``rssi`` and ``freq`` (NaN: no frequency known).
    """

    x: FloatArray
    y: FloatArray
    level: IntArray
    #: Heading (rad), NaN without yaw in the trajectory.
    yaw: FloatArray
    time_start_ns: IntArray
    time_end_ns: IntArray
    #: Scans averaged into each fingerprint.
    samples: IntArray
    offsets: IntArray
    bssid: tuple[str, ...]
    rssi: FloatArray
    freq: FloatArray
    #: Scans in the file.
    scans: int
    #: Reason -> number of scans dropped: ``outside_trajectory``, ``too_fast``, ``below_lowest_level``.
    dropped: dict[str, int] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.x)

    @property
    def used(self) -> int:
        """Scans that went into fingerprints."""
        return int(self.samples.sum())

    @property
    def levels(self) -> list[int]:
        """The levels the fingerprints are on, sorted."""
        return sorted(set(self.level.tolist()))

    def readings(self, i: int) -> list[tuple[str, float, float | None]]:
        """(bssid, mean RSSI, freq or None) of fingerprint ``i``."""
        lo, hi = int(self.offsets[i]), int(self.offsets[i + 1])
        return [(self.bssid[j], float(self.rssi[j]), None if math.isnan(self.freq[j]) else float(self.freq[j]))
                for j in range(lo, hi)]


def join_survey(scans: ScanLog, track: Track, *, levels: Mapping[int, float],
                options: JoinOptions | None = None) -> SurveyFingerprints:
    """Turn timed scans and a trajectory into averaged, positioned fingerprints.

    Parameters
    ----------
    scans
        The survey's scans.
    track
        The robot's trajectory in the map's local frame.
    levels
        Level number -> floor elevation (m) of the map, for levels from z.
    options
        Window, radius, speed limit and forced level.

    Raises
    ------
    OsmAgModelError
        When the level cannot be known (no forced level, no level and no z in the
        trajectory), the trajectory has fewer than two poses, or no scan is left.

    Examples
    --------
    Two scans 1 s apart at a spot average into one fingerprint:

    >>> from pathlib import Path
    >>> from osmag_wifi_spec.io.scans import ScanFormat
    >>> log = ScanLog(Path("s"), ScanFormat.jsonl, np.array([10, 11]) * 10**9, np.array([1, 2]),
    ...               reading_scan=np.array([0, 1]), bssid_id=np.array([0, 0]), bssids=("aa:bb:cc:dd:ee:01",),
    ...               rssi=np.array([-50.0, -54.0]), freq=np.array([5180.0, 5180.0]))
    >>> track = Track.from_arrays(np.array([0, 20]) * 10**9, [[0.0, 0.0], [2.0, 0.0]], level=[1, 1])
    >>> fps = join_survey(log, track, levels={1: 0.0})
    >>> len(fps), fps.readings(0), round(float(fps.x[0]), 2), fps.samples.tolist()
    (1, [('aa:bb:cc:dd:ee:01', -52.0, 5180.0)], 1.05, [2])
    """
    opts = options or JoinOptions()
    if len(track) < 2:
        raise OsmAgModelError(f"the trajectory has {len(track)} pose(s); it needs at least two",
                              hint="give the poses of the whole survey")
    _check_level_source(track, levels, opts)
    order = np.argsort(scans.time_ns, kind="stable")
    t_ns = scans.time_ns[order]
    t0 = int(track.time_ns[0])
    # Offsets from the first pose keep nanoseconds exact in float64 (up to 104 days).
    tp = (track.time_ns - t0).astype(np.float64)
    ts = (t_ns - t0).astype(np.float64)
    inside = (t_ns >= track.time_ns[0]) & (t_ns <= track.time_ns[-1])
    x = np.interp(ts, tp, track.xy[:, 0])
    y = np.interp(ts, tp, track.xy[:, 1])

    half = SPEED_SPAN_S / 2 * 1e9
    lo, hi = np.clip(ts - half, tp[0], tp[-1]), np.clip(ts + half, tp[0], tp[-1])
    moved = np.hypot(np.interp(hi, tp, track.xy[:, 0]) - np.interp(lo, tp, track.xy[:, 0]),
                     np.interp(hi, tp, track.xy[:, 1]) - np.interp(lo, tp, track.xy[:, 1]))
    span = (hi - lo) / 1e9
    speed = np.divide(moved, span, out=np.zeros_like(moved), where=span > 0)
    fast = inside & (speed > opts.max_speed)

    level, known = _levels(ts, tp, track, levels, opts)
    low = inside & ~fast & ~known
    keep = inside & ~fast & known
    dropped = {"outside_trajectory": int((~inside).sum()), "too_fast": int(fast.sum()),
               "below_lowest_level": int(low.sum())}
    if not keep.any():
        hint, param = _nothing_left_hint(dropped)
        raise InsufficientDataError(_nothing_left(scans, track, dropped, opts), hint=hint, param=param)

    k = np.flatnonzero(keep)
    kx, ky, klevel, kt = x[k], y[k], level[k], t_ns[k]
    gid = window_groups(kt, np.column_stack([kx, ky]), klevel, window_s=opts.window_s, radius_m=opts.radius_m)
    n_groups = int(gid[-1]) + 1
    samples = np.bincount(gid, minlength=n_groups)
    starts = np.flatnonzero(np.r_[True, gid[1:] != gid[:-1]])
    ends = np.r_[starts[1:], len(gid)] - 1

    yaw = np.full(n_groups, np.nan)
    if track.yaw is not None:
        a = np.interp(ts[k], tp, np.unwrap(track.yaw))
        yaw = np.arctan2(np.bincount(gid, np.sin(a), n_groups), np.bincount(gid, np.cos(a), n_groups))

    offsets, bssid_ids, rssi, freq = _average_readings(scans, order, k, gid, n_groups)
    return SurveyFingerprints(
        x=np.bincount(gid, kx, n_groups) / samples, y=np.bincount(gid, ky, n_groups) / samples,
        level=klevel[starts].astype(np.int64), yaw=yaw, time_start_ns=kt[starts], time_end_ns=kt[ends],
        samples=samples.astype(np.int64), offsets=offsets, bssid=tuple(scans.bssids[b] for b in bssid_ids.tolist()),
        rssi=rssi, freq=freq, scans=len(scans), dropped=dropped,
    )


def window_groups(t_ns: IntArray, xy: FloatArray, level: IntArray, *, window_s: float,
                  radius_m: float) -> IntArray:
    """Window number of each scan (scans sorted by time).

    A window holds consecutive scans on one level less than ``window_s`` after
    its first scan and within ``radius_m`` of that scan's position.

    Examples
    --------
    >>> t = np.array([0, 1, 2, 3, 4, 5]) * 10**9
    >>> xy = np.array([[0, 0], [0.2, 0], [0.3, 0], [5, 0], [5, 0], [5, 0]], dtype=float)
    >>> window_groups(t, xy, np.ones(6, dtype=np.int64), window_s=4, radius_m=1).tolist()
    [0, 0, 0, 1, 1, 1]
    """
    n = len(t_ns)
    if window_s <= 0 or n == 0:
        return np.arange(n, dtype=np.int64)
    # The time limit alone, for every scan at once; the distance is checked per window.
    # Scan times are below MAX_TIME_NS, so a longer window changes nothing; clamped before round(), which
    # cannot take the inf of 1e308 s * 1e9, and so that t_ns + window_ns fits in int64.
    window_ns = MAX_TIME_NS if window_s * 1e9 >= MAX_TIME_NS else round(window_s * 1e9)
    limit = np.searchsorted(t_ns, t_ns + window_ns, side="left")
    gid = np.empty(n, dtype=np.int64)
    g = i = 0
    while i < n:
        j = int(limit[i])
        if j > i + 1:
            d = np.hypot(xy[i + 1:j, 0] - xy[i, 0], xy[i + 1:j, 1] - xy[i, 1])
            far = np.flatnonzero((d > radius_m) | (level[i + 1:j] != level[i]))
            if len(far):
                j = i + 1 + int(far[0])
        gid[i:j] = g
        g += 1
        i = j
    return gid


def _check_level_source(track: Track, levels: Mapping[int, float], opts: JoinOptions) -> None:
    if opts.level is not None or track.level is not None:
        return
    if track.z is None:
        raise OsmAgModelError("the trajectory gives no level: it has no level column and no z",
                              hint=f"add a level or z column, or pass {FLAG}", param="level")
    if not levels:
        raise OsmAgModelError("the map has no levels to match the trajectory's z with",
                              hint=f"pass {FLAG}, or add a level column", param="level")


def pose_levels(track: Track, levels: Mapping[int, float], options: JoinOptions | None = None
                ) -> tuple[IntArray, npt.NDArray[np.bool_]]:
    """The level of each pose of ``track``, by the rules scans follow, and whether it is known (rule 5)."""
    opts = options or JoinOptions()
    _check_level_source(track, levels, opts)
    tp = (track.time_ns - track.time_ns[0]).astype(np.float64)
    return _levels(tp, tp, track, levels, opts)


def transformed(track: Track, transform: Transform2D) -> Track:
    """``track`` moved from its own frame into the map's: positions transformed, headings turned."""
    yaw = None if track.yaw is None else track.yaw + transform.yaw
    return replace(track, xy=transform.apply(track.xy), yaw=yaw)


def _levels(ts: FloatArray, tp: FloatArray, track: Track, levels: Mapping[int, float],
            opts: JoinOptions) -> tuple[IntArray, npt.NDArray[np.bool_]]:
    """Level of each scan, and whether it is known."""
    n = len(ts)
    if opts.level is not None:
        return np.full(n, opts.level, dtype=np.int64), np.ones(n, dtype=bool)
    if track.level is not None:
        j = np.clip(np.searchsorted(tp, ts), 1, len(tp) - 1)
        nearer_left = (ts - tp[j - 1]) <= (tp[j] - ts)
        return track.level[np.where(nearer_left, j - 1, j)], np.ones(n, dtype=bool)
    assert track.z is not None
    numbers = np.array(sorted(levels, key=lambda lv: (levels[lv], lv)), dtype=np.int64)
    floors = np.array([levels[int(lv)] for lv in numbers], dtype=np.float64)
    z = np.interp(ts, tp, track.z)
    idx = np.searchsorted(floors, z + LEVEL_Z_TOLERANCE_M, side="right") - 1
    known = idx >= 0
    return numbers[np.maximum(idx, 0)], known


def _average_readings(scans: ScanLog, order: IntArray, kept: IntArray, gid: IntArray,
                      n_groups: int) -> tuple[IntArray, IntArray, FloatArray, FloatArray]:
    """Per (window, BSSID): the mean RSSI and first frequency, in order of first hearing."""
    group_of_scan = np.full(len(scans), -1, dtype=np.int64)
    group_of_scan[order[kept]] = gid
    rank = np.empty(len(scans), dtype=np.int64)
    rank[order] = np.arange(len(scans))
    r = np.flatnonzero(group_of_scan[scans.reading_scan] >= 0)
    # Time order of the scans, file order within a scan.
    r = r[np.argsort(rank[scans.reading_scan[r]], kind="stable")]
    nb = max(len(scans.bssids), 1)
    key = group_of_scan[scans.reading_scan[r]] * nb + scans.bssid_id[r]
    pairs, first, inv = np.unique(key, return_index=True, return_inverse=True)
    counts = np.bincount(inv, minlength=len(pairs))
    mean = np.bincount(inv, scans.rssi[r], len(pairs)) / counts
    f = scans.freq[r]
    heard = np.flatnonzero(~np.isnan(f))
    with_freq, first_freq = np.unique(inv[heard], return_index=True)
    freq = np.full(len(pairs), np.nan)
    freq[with_freq] = f[heard[first_freq]]
    group = pairs // nb
    o = np.lexsort((first, group))
    offsets = np.searchsorted(group[o], np.arange(n_groups + 1)).astype(np.int64)
    return offsets, (pairs % nb)[o], mean[o], freq[o]


def _utc(ns: int) -> str:
    try:
        return dt.datetime.fromtimestamp(ns / 1e9, dt.UTC).strftime("%Y-%m-%d %H:%M:%S UTC")
    except (OverflowError, OSError, ValueError):
        return f"{ns / 1e9:.3f} s"


def _nothing_left(scans: ScanLog, track: Track, dropped: dict[str, int], opts: JoinOptions) -> str:
    parts = []
    if dropped["outside_trajectory"]:
        parts.append(f"{dropped['outside_trajectory']} outside the trajectory (scans {_utc(int(scans.time_ns.min()))}"
                     f" to {_utc(int(scans.time_ns.max()))}, poses {_utc(int(track.time_ns[0]))} to "
                     f"{_utc(int(track.time_ns[-1]))})")
    if dropped["too_fast"]:
        parts.append(f"{dropped['too_fast']} taken faster than {opts.max_speed:g} m/s")
    if dropped["below_lowest_level"]:
        parts.append(f"{dropped['below_lowest_level']} below the lowest level's floor")
    return f"none of the {len(scans)} scans can be used: " + ", ".join(parts)


def _nothing_left_hint(dropped: dict[str, int]) -> tuple[str, str | None]:
    """The hint, and the argument it names."""
    if dropped["outside_trajectory"]:
        return "scans and poses must be timed on the same clock (Unix time)", None
    if dropped["too_fast"]:
        return f"raise {FLAG}, or check the trajectory's units (metres, seconds)", "max_speed"
    return f"z is metres above the lowest level's floor; or pass {FLAG}", "level"
