"""Trajectory files: CSV with a header, or TUM; detected by content; bad rows with their line."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from osmag_wifi_spec.errors import OsmAgParseError
from osmag_wifi_spec.io.poses import PoseFormat, read_poses


def _file(tmp_path: Path, text: str, name: str = "poses.txt") -> Path:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def test_csv_with_seconds_keeps_nanoseconds_exact(tmp_path: Path) -> None:
    poses = read_poses(_file(tmp_path, "t,x,y\n1753940907.534356992,1.5,-2\n1753940908.5,2.5,-2\n"))
    assert poses.format is PoseFormat.csv
    assert poses.time_ns.tolist() == [1_753_940_907_534_356_992, 1_753_940_908_500_000_000]
    assert poses.xy is not None and poses.xy.tolist() == [[1.5, -2.0], [2.5, -2.0]]
    assert poses.latlon is None and poses.z is None and poses.yaw is None and poses.level is None


def test_csv_columns_by_name_in_any_order(tmp_path: Path) -> None:
    text = ("# exported from the robot\n"
            " Level , YAW,note, y ,x,z,timestamp_ns\n"
            "2,0.5,start,10.0,3.0,3.1,100\n"
            "\n"
            "2,0.6,,10.5,3.5,3.2,200\n")
    poses = read_poses(_file(tmp_path, text, "p.csv"))
    assert poses.time_ns.tolist() == [100, 200] and poses.line.tolist() == [3, 5]
    assert poses.xy is not None and poses.xy.tolist() == [[3.0, 10.0], [3.5, 10.5]]
    assert poses.level is not None and poses.level.tolist() == [2, 2]
    assert poses.z is not None and poses.z.tolist() == [3.1, 3.2]
    assert poses.yaw is not None and poses.yaw.tolist() == [0.5, 0.6]


def test_csv_lat_lon(tmp_path: Path) -> None:
    poses = read_poses(_file(tmp_path, "timestamp_ns,lat,lon,level\n1,31.1795,121.5914,1\n2,31.1796,121.5914,1\n"))
    assert poses.xy is None and poses.latlon is not None
    assert poses.latlon.tolist() == [[31.1795, 121.5914], [31.1796, 121.5914]]


def test_tum_with_comments(tmp_path: Path) -> None:
    s = math.sqrt(0.5)
    text = ("# timestamp tx ty tz qx qy qz qw\n"
            f"1753940907.1 1.0 2.0 0.05 0 0 0 1\n"
            f"1753940907.2 1.1 2.0 0.05 0 0 {s} {s}\n"
            f"1753940907.3 1.2 2.0 3.05 0 0 2 0\n")  # not normalised: the yaw is the same
    poses = read_poses(_file(tmp_path, text, "traj.tum"))
    assert poses.format is PoseFormat.tum
    assert poses.time_ns.tolist() == [1_753_940_907_100_000_000, 1_753_940_907_200_000_000,
                                      1_753_940_907_300_000_000]
    assert poses.z is not None and poses.z.tolist() == [0.05, 0.05, 3.05]
    assert poses.yaw is not None
    assert np.allclose(poses.yaw, [0.0, math.pi / 2, math.pi])
    assert poses.level is None


@settings(max_examples=50, deadline=None)
@given(st.lists(st.tuples(st.floats(-200, 200), st.floats(-200, 200), st.floats(-math.pi + 1e-6, math.pi - 1e-6)),
                min_size=1, max_size=10))
def test_tum_round_trip(tmp_path_factory: pytest.TempPathFactory, rows: list[tuple[float, float, float]]) -> None:
    lines = [f"{1_700_000_000 + i}.25 {x!r} {y!r} 0.0 0 0 {math.sin(a / 2)!r} {math.cos(a / 2)!r}"
             for i, (x, y, a) in enumerate(rows)]
    path = tmp_path_factory.mktemp("tum") / "t.txt"
    path.write_text("\n".join(lines) + "\n")
    poses = read_poses(path)
    assert poses.time_ns.tolist() == [(1_700_000_000 + i) * 10**9 + 250_000_000 for i in range(len(rows))]
    assert poses.xy is not None and poses.xy.tolist() == [[x, y] for x, y, _ in rows]
    assert poses.yaw is not None and np.allclose(poses.yaw, [a for _, _, a in rows], atol=1e-9)


@pytest.mark.parametrize(("row", "words"), [
    ("3,abc,1,1", "x 'abc' is not a finite number"),
    ("3,1", "2 fields, the header has 4"),
    ("3,1,nan,1", "y 'nan' is not a finite number"),
    ("soon,1,1,1", "t 'soon' is not a time in seconds (0 or more)"),
    ("-5,1,1,1", "t '-5' is not a time in seconds"),
    ("1e12,1,1,1", "t '1e12' is not a time in seconds"),
    ("3,1,1,1.5", "level '1.5' is not an integer"),
])
def test_csv_bad_rows_are_skipped_with_their_line(tmp_path: Path, row: str, words: str) -> None:
    path = _file(tmp_path, f"t,x,y,level\n1,0,0,1\n{row}\n5,1,1,1\n")
    poses = read_poses(path)
    assert poses.time_ns.tolist() == [10**9, 5 * 10**9]
    (bad,) = poses.bad_rows
    assert bad.line == 3 and words in bad.message, bad
    with pytest.raises(OsmAgParseError) as info:
        read_poses(path, strict=True)
    assert info.value.line == 3 and str(info.value).startswith(f"{path}:3: ")


def test_tum_bad_rows(tmp_path: Path) -> None:
    path = _file(tmp_path, "1 0 0 0 0 0 0 1\n2 0 0 0 0 0 0\n3 0 x 0 0 0 0 1\n4 0 0 0 0 0 0 0\n5 1 0 0 0 0 0 1\n")
    poses = read_poses(path)
    assert [(r.line, r.message) for r in poses.bad_rows] == [
        (2, "7 fields; a TUM line has 8 (timestamp tx ty tz qx qy qz qw)"),
        (3, "ty 'x' is not a finite number"), (4, "the quaternion is zero")]
    assert poses.time_ns.tolist() == [10**9, 5 * 10**9]


@pytest.mark.parametrize(("text", "words", "line"), [
    ("", "the trajectory file is empty", None),
    ("# only a comment\n", "the trajectory file is empty", None),
    ("x,y\n1,2\n", "no time column", 1),
    ("t,a,b\n1,2,3\n", "no position columns", 1),
    ("1.0,2.0,3.0\n", "no header line", 1),
    ("time x y\n", "not a trajectory file", 1),
    ("t,x,y\n", "no pose could be read", None),
    ("t,x,y\nx,1,1\n", "no pose could be read: 1 bad row skipped, the first at line 2: t 'x' is not a time", None),
])
def test_unreadable_trajectories(tmp_path: Path, text: str, words: str, line: int | None) -> None:
    with pytest.raises(OsmAgParseError, match=words) as info:
        read_poses(_file(tmp_path, text))
    assert info.value.line == line


def test_positions_off_earth_are_bad_rows_in_file_order(tmp_path: Path) -> None:
    # Line 3 is off Earth and has a bad level: it is reported as off Earth. Line 4 has a bad time.
    path = _file(tmp_path, "t,lat,lon,level\n1,31.2,121.6,1\n2,95,121.6,x\n-3,31.2,121.6,1\n4,31.2,-181,1\n"
                           "5,-90,180,2\n")
    poses = read_poses(path)
    assert poses.time_ns.tolist() == [10**9, 5 * 10**9] and poses.level is not None and poses.level.tolist() == [1, 2]
    assert poses.latlon is not None and poses.latlon.tolist() == [[31.2, 121.6], [-90.0, 180.0]]
    assert [(b.line, b.message) for b in poses.bad_rows] == [
        (3, "lat, lon 95, 121.6 is not a position on Earth"),
        (4, "t '-3' is not a time in seconds (0 or more)"),
        (5, "lat, lon 31.2, -181 is not a position on Earth"),
    ]
    with pytest.raises(OsmAgParseError) as info:
        read_poses(path, strict=True)
    assert info.value.line == 3, info.value
