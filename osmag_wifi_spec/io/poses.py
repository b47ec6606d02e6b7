"""Robot trajectories for ``import-fingerprints``: CSV with a header, or TUM, detected by content.

* **CSV**: a header line naming the columns, in any order (case and spaces ignored):
  the time, ``t`` (Unix seconds, decimals kept exactly) or ``timestamp_ns``; the position,
  ``x, y`` (metres in the map's local frame) or ``lat, lon`` (degrees); optionally
  ``z`` (metres above the lowest level's floor), ``yaw`` (radians, counter-clockwise from
  east) and ``level``.  Other columns are ignored; lines starting with ``#`` are comments.
* **TUM** (``timestamp tx ty tz qx qy qz qw``, whitespace separated, ``#`` comments), as
  SLAM tools such as LIO-SAM and evo write it: seconds, then the position in the map's local
  frame and the orientation, of which the yaw is kept.

Rows come back in file order as arrays (:class:`Poses`); unreadable rows become
:class:`~osmag_wifi_spec.io.scans.BadRow` entries, or with ``strict`` an error.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path

import numpy as np
import numpy.typing as npt

from osmag_wifi_spec.errors import FLAG, BadRowError, OsmAgParseError, clip
from osmag_wifi_spec.io.scans import (
    BadRow,
    NoRowsError,
    Ticker,
    csv_header,
    csv_problem,
    csv_rows,
    read_text_file,
    seconds_to_ns,
    time_ns_of,
)
from osmag_wifi_spec.model.frame import on_earth

FloatArray = npt.NDArray[np.float64]


class PoseFormat(StrEnum):
    """Trajectory file formats."""

    csv = "csv"
    tum = "tum"


@dataclass(frozen=True, eq=False)
class Poses:
    """A trajectory as read: one row per pose, in file order.

    Exactly one of ``xy`` (local metres) and ``latlon`` (degrees) is set;
    ``z``, ``yaw`` and ``level`` are None when the file has no such column.
    """

    path: Path
    format: PoseFormat
    time_ns: npt.NDArray[np.int64]
    line: npt.NDArray[np.int64]
    xy: FloatArray | None
    latlon: FloatArray | None
    z: FloatArray | None = None
    yaw: FloatArray | None = None
    level: npt.NDArray[np.int64] | None = None
    bad_rows: tuple[BadRow, ...] = ()

    def __post_init__(self) -> None:
        if (self.xy is None) == (self.latlon is None):
            raise ValueError("give exactly one of xy and latlon")
        n = len(self.time_ns)
        for name in ("line", "xy", "latlon", "z", "yaw", "level"):
            a = getattr(self, name)
            if a is not None and len(a) != n:
                raise ValueError(f"{name} has {len(a)} rows, time_ns {n}")

    def __len__(self) -> int:
        return len(self.time_ns)


def read_poses(path: str | Path, *, strict: bool = False, progress: Callable[[int], None] | None = None) -> Poses:
    r"""Read a trajectory file (CSV with a header, or TUM).

    ``strict`` raises on the first bad row instead of skipping it; ``progress``
    is called now and then with the number of characters read since the last call.

    Raises
    ------
    OsmAgFileError
        If the file is missing or unreadable.
    OsmAgParseError
        If it is empty, neither format, a CSV header lacks the time or position columns,
        no pose can be read, or (``strict``) a row is bad; with the file and line.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "poses.csv"
    >>> _ = p.write_text("t,x,y,level\n1753940907.5,1.0,2.0,1\n1753940908.5,2.0,2.0,1\n")
    >>> poses = read_poses(p)
    >>> poses.format.value, poses.time_ns.tolist(), poses.xy.tolist(), poses.level.tolist()
    ('csv', [1753940907500000000, 1753940908500000000], [[1.0, 2.0], [2.0, 2.0]], [1, 1])
    """
    p = Path(path)
    text = read_text_file(p, "trajectory")
    lines = text.splitlines()
    first = next(((i, s) for i, s in enumerate(lines, 1) if s.strip() and not s.lstrip().startswith("#")), None)
    if first is None:
        raise OsmAgParseError("the trajectory file is empty", path=p, hint="give the poses of the survey")
    no, head = first
    fields = head.split()
    tick = Ticker(progress)
    if "," not in head and len(fields) == 8 and all(_number(f) is not None for f in fields):
        poses = _read_tum(p, lines, strict, tick)
    elif "," in head:
        poses = _read_csv(p, lines, no, strict, tick)
    else:
        raise OsmAgParseError(
            "not a trajectory file import-fingerprints reads", path=p, line=no,
            hint="give a CSV with a header (t or timestamp_ns, x, y or lat, lon) or a TUM file "
                 "(timestamp tx ty tz qx qy qz qw)")
    tick.done()
    return poses


class _Rows:
    def __init__(self, path: Path, strict: bool) -> None:
        self.path, self.strict = path, strict
        self.bad: list[BadRow] = []

    def bad_row(self, line: int, message: str) -> None:
        if self.strict:
            raise BadRowError(message, path=self.path, line=line, param="strict",
                              hint=f"fix the row, or leave out {FLAG} to skip bad rows")
        self.bad.append(BadRow(self.path, line, message))

    def check_any(self, n: int) -> None:
        if not n:
            raise NoRowsError("no pose could be read", self.bad, path=self.path, hint="check the trajectory file")


def _number(text: str) -> float | None:
    try:
        value = float(text)
    except ValueError:
        return None
    return value if math.isfinite(value) else None


def yaw_of_quaternion(qx: FloatArray, qy: FloatArray, qz: FloatArray, qw: FloatArray) -> FloatArray:
    """Heading (rad, counter-clockwise from x) of quaternions, any scale.

    Examples
    --------
    >>> s = math.sqrt(0.5)
    >>> round(float(yaw_of_quaternion(np.array(0.0), np.array(0.0), np.array(s), np.array(s))), 12)
    1.570796326795
    """
    return np.arctan2(2.0 * (qw * qz + qx * qy), qw * qw + qx * qx - qy * qy - qz * qz)


def _read_tum(path: Path, lines: list[str], strict: bool, tick: Ticker) -> Poses:
    rows = _Rows(path, strict)
    times: list[int] = []
    nos: list[int] = []
    values: list[list[float]] = []
    for no, line in enumerate(lines, 1):
        tick(len(line) + 1)
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        parts = s.split()
        if len(parts) != 8:
            rows.bad_row(no, f"{len(parts)} fields; a TUM line has 8 (timestamp tx ty tz qx qy qz qw)")
            continue
        t = seconds_to_ns(parts[0])
        nums = [_number(x) for x in parts[1:]]
        if t is None:
            rows.bad_row(no, f"timestamp {clip(parts[0], quote=True)} is not a time in seconds (0 or more)")
            continue
        bad = next((i for i, v in enumerate(nums) if v is None), None)
        if bad is not None:
            name = ("tx", "ty", "tz", "qx", "qy", "qz", "qw")[bad]
            rows.bad_row(no, f"{name} {clip(parts[bad + 1], quote=True)} is not a finite number")
            continue
        clean = [float(v) for v in nums if v is not None]
        if not any(clean[3:]):
            rows.bad_row(no, "the quaternion is zero")
            continue
        times.append(t)
        nos.append(no)
        values.append(clean)
    rows.check_any(len(times))
    v = np.array(values, dtype=np.float64)
    return Poses(path=path, format=PoseFormat.tum, time_ns=np.array(times, dtype=np.int64),
                 line=np.array(nos, dtype=np.int64), xy=v[:, 0:2].copy(), latlon=None, z=v[:, 2].copy(),
                 yaw=yaw_of_quaternion(v[:, 3], v[:, 4], v[:, 5], v[:, 6]), bad_rows=tuple(rows.bad))


_TIME_COLUMNS = ("timestamp_ns", "t")


def _read_csv(path: Path, lines: list[str], header_no: int, strict: bool, tick: Ticker) -> Poses:
    rows = _Rows(path, strict)
    header = csv_header(lines[header_no - 1], path=path, line=header_no)
    col = {name: i for i, name in reversed(list(enumerate(header)))}
    time_col = next((c for c in _TIME_COLUMNS if c in col), None)
    if all(_number(h) is not None for h in header if h):
        raise OsmAgParseError("the trajectory CSV has no header line", path=path, line=header_no,
                              hint="start it with a header such as t,x,y,level")
    if time_col is None:
        raise OsmAgParseError("the trajectory header has no time column (t in seconds, or timestamp_ns)",
                              path=path, line=header_no, hint="name the columns, e.g. t,x,y,level")
    pos = ("x", "y") if "x" in col and "y" in col else ("lat", "lon") if "lat" in col and "lon" in col else None
    if pos is None:
        raise OsmAgParseError("the trajectory header has no position columns (x, y or lat, lon)",
                              path=path, line=header_no, hint="name the columns, e.g. t,x,y,level")
    optional = [c for c in ("z", "yaw", "level") if c in col]
    wanted = [time_col, *pos, *optional]
    width = max(col[c] for c in wanted) + 1
    times: list[int] = []
    nos: list[int] = []
    values: list[list[float]] = []
    levels: list[int] = []
    # Bad rows, reported after the loop with those off Earth (tested on all positions at once), in line order.
    bad: list[tuple[int, str]] = []
    # Per row read: why its level is no level number, or ''. Reported only for a row on Earth, as before.
    level_problem: list[str] = []
    for no, row in csv_rows("\n".join(lines[header_no:]), header_no):
        if isinstance(row, csv.Error):  # a field over csv's limit: a bad row, as in a WiGLE file
            bad.append((no, csv_problem(row)))
            continue
        tick(sum(map(len, row)) + len(row))
        if not row or not "".join(row).strip() or row[0].lstrip().startswith("#"):
            continue
        if len(row) < width:
            bad.append((no, f"{len(row)} fields, the header has {len(header)}"))
            continue
        text = row[col[time_col]].strip()
        t = time_ns_of(text) if time_col == "timestamp_ns" else seconds_to_ns(text)
        if t is None:
            what = "a time in nanoseconds" if time_col == "timestamp_ns" else "a time in seconds"
            what += " (0 or more)"
            bad.append((no, f"{time_col} {clip(text, quote=True)} is not {what}"))
            continue
        nums: list[float] = []
        for c in (*pos, *(c for c in optional if c != "level")):
            value = _number(row[col[c]])
            if value is None:
                bad.append((no, f"{c} {clip(row[col[c]].strip(), quote=True)} is not a finite number"))
                break
            nums.append(value)
        else:
            problem = ""
            if "level" in optional:
                lv = _int(row[col["level"]])
                if lv is None:
                    problem = f"level {clip(row[col['level']].strip(), quote=True)} is not an integer level number"
                levels.append(0 if lv is None else lv)
            level_problem.append(problem)
            times.append(t)
            nos.append(no)
            values.append(nums)
    v = np.array(values, dtype=np.float64).reshape(len(values), len(pos) + len(optional) - ("level" in optional))
    off = ~on_earth(v[:, 0], v[:, 1]) if pos == ("lat", "lon") else np.zeros(len(v), dtype=bool)
    dropped = off | np.array([bool(p) for p in level_problem], dtype=bool)
    for k in np.flatnonzero(dropped).tolist():
        bad.append((nos[k], f"lat, lon {v[k, 0]:g}, {v[k, 1]:g} is not a position on Earth" if off[k]
                    else level_problem[k]))
    for no, message in sorted(bad, key=lambda b: b[0]):  # in file order: --strict stops at the first
        rows.bad_row(no, message)
    keep = ~dropped
    v = v[keep]
    rows.check_any(len(v))
    extra = {c: v[:, 2 + i].copy() for i, c in enumerate(c for c in optional if c != "level")}
    return Poses(
        path=path, format=PoseFormat.csv, time_ns=np.array(times, dtype=np.int64)[keep],
        line=np.array(nos, dtype=np.int64)[keep],
        xy=v[:, :2].copy() if pos == ("x", "y") else None, latlon=v[:, :2].copy() if pos == ("lat", "lon") else None,
        z=extra.get("z"), yaw=extra.get("yaw"),
        level=np.array(levels, dtype=np.int64)[keep] if "level" in optional else None, bad_rows=tuple(rows.bad),
    )


def _int(text: str) -> int | None:
    try:
        return int(text.strip())
    except ValueError:
        return None


@dataclass(frozen=True, eq=False)
class ControlPoints:
    """Trajectory positions paired with their known map positions (``map_xy`` or ``latlon``)."""

    path: Path
    line: npt.NDArray[np.int64]
    #: In the trajectory's own frame (m).
    xy: FloatArray
    map_xy: FloatArray | None
    latlon: FloatArray | None

    def __len__(self) -> int:
        return len(self.xy)


def read_control_points(path: str | Path) -> ControlPoints:
    r"""Read a control-point CSV: a header with ``x, y`` (trajectory) and ``map_x, map_y`` or ``lat, lon``.

    Raises
    ------
    OsmAgFileError
        If the file is missing or unreadable.
    OsmAgParseError
        If the header lacks the columns, a row is not numbers (with its line), or fewer than two rows are given.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "control.csv"
    >>> _ = p.write_text("x,y,map_x,map_y\n0,0,5,5\n1,0,5,6\n")
    >>> read_control_points(p).map_xy.tolist()
    [[5.0, 5.0], [5.0, 6.0]]
    """
    p = Path(path)
    lines = read_text_file(p, "control-point file").splitlines()
    first = next(((i, s) for i, s in enumerate(lines, 1) if s.strip() and not s.lstrip().startswith("#")), None)
    hint = "start it with a header: x,y,map_x,map_y (map metres) or x,y,lat,lon"
    if first is None:
        raise OsmAgParseError("the control-point file is empty", path=p, hint=hint)
    no, head = first
    header = csv_header(head, path=p, line=no)
    col = {name: i for i, name in reversed(list(enumerate(header)))}
    target = ("map_x", "map_y") if {"map_x", "map_y"} <= set(col) else ("lat", "lon") if {"lat", "lon"} <= set(col) \
        else None
    if not {"x", "y"} <= set(col) or target is None:
        raise OsmAgParseError("the control-point header needs x, y and map_x, map_y or lat, lon", path=p, line=no,
                              hint=hint)
    wanted = ("x", "y", *target)
    rows: list[list[float]] = []
    nos: list[int] = []
    for line_no, row in csv_rows("\n".join(lines[no:]), no):
        if isinstance(row, csv.Error):
            raise OsmAgParseError(csv_problem(row), path=p, line=line_no)
        if not row or not "".join(row).strip() or row[0].lstrip().startswith("#"):
            continue
        values = [_number(row[col[c]]) if col[c] < len(row) else None for c in wanted]
        bad = next((c for c, v in zip(wanted, values, strict=True) if v is None), None)
        if bad is not None:
            text = row[col[bad]].strip() if col[bad] < len(row) else ""
            raise OsmAgParseError(f"{bad} {clip(text, quote=True)} is not a finite number", path=p, line=line_no,
                                  hint="give each pair as numbers: trajectory x, y and its map position")
        rows.append([float(v) for v in values if v is not None])
        nos.append(line_no)
    if len(rows) < 2:
        raise OsmAgParseError(f"{len(rows)} control point pair(s): a fit needs two or more", path=p,
                              hint="give two or more trajectory points whose map positions are known, far apart")
    v = np.array(rows, dtype=np.float64)
    if target == ("lat", "lon") and not on_earth(v[:, 2], v[:, 3]).all():
        k = int(np.flatnonzero(~on_earth(v[:, 2], v[:, 3]))[0])
        raise OsmAgParseError(f"lat, lon {v[k, 2]:g}, {v[k, 3]:g} is not a position on Earth", path=p, line=nos[k])
    return ControlPoints(p, np.array(nos, dtype=np.int64), v[:, :2].copy(),
                         v[:, 2:].copy() if target == ("map_x", "map_y") else None,
                         v[:, 2:].copy() if target == ("lat", "lon") else None)
