"""``osmag-tool import-fingerprints``: a robot's WiFi scans and trajectory, joined into fingerprint nodes."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from osmag_wifi_spec.defaults import DEFAULT_MAX_SPEED, DEFAULT_RADIUS_M, DEFAULT_WINDOW_S, ScanFormat
from osmag_wifi_spec.tools.common import number_in, warn_bad_rows
from osmag_wifi_spec.tools.options import AllowUpload, Format, MapFile, Output, OutputFormat, Overwrite, SendToJosm

if TYPE_CHECKING:
    from osmag_wifi_spec.io.poses import Poses
    from osmag_wifi_spec.io.scans import ScanLog
    from osmag_wifi_spec.model.alignment import Transform2D
    from osmag_wifi_spec.model.frame import LocalFrame


def import_fingerprints(
    map_file: MapFile,
    scans: Annotated[Path, typer.Option(
        "--scans", help="The survey's WiFi scans: JSON lines, a WiGLE CSV, or iw scan output (detected).",
        show_default=False, readable=False)],
    poses: Annotated[Path, typer.Option(
        "--poses", help="The robot's trajectory: CSV with a header (t or timestamp_ns; x, y or lat, lon; "
        "optional z, yaw, level) or TUM (timestamp tx ty tz qx qy qz qw).", show_default=False, readable=False)],
    output: Output,
    scan_format: Annotated[ScanFormat | None, typer.Option(
        "--scan-format", help="Read --scans as this format instead of detecting it.", show_default=False)] = None,
    scan_time: Annotated[float | None, typer.Option(
        "--scan-time", help="Unix time (s) of an iw dump that has no '# timestamp_ns: N' line.",
        show_default=False)] = None,
    window: Annotated[float, typer.Option(
        "--window", callback=number_in(0.0, 86_400.0, "seconds"),
        help="Average consecutive scans within this many seconds at one spot into one "
        "fingerprint (0: one fingerprint per scan).")] = DEFAULT_WINDOW_S,
    radius: Annotated[float, typer.Option(
        "--radius", callback=number_in(0.01, 10_000.0, "metres"),
        help="A window ends when the robot is this far (m) from where it began.")
    ] = DEFAULT_RADIUS_M,
    max_speed: Annotated[float, typer.Option(
        "--max-speed", callback=number_in(0.01, 1_000.0, "m/s"),
        help="Drop scans taken while the robot moved faster than this (m/s).")
    ] = DEFAULT_MAX_SPEED,
    level: Annotated[int | None, typer.Option(
        "--level", help="Put every fingerprint on this level (default: the trajectory's level column, "
        "else its z against the map's level heights).", show_default=False)] = None,
    transform: Annotated[str | None, typer.Option(
        "--transform", help="The trajectory is in its own frame: move it into the map's by x,y,yaw[,scale] "
        "(map = scale * R(yaw) * p + (x, y); metres, degrees counter-clockwise).", show_default=False)] = None,
    control_points: Annotated[Path | None, typer.Option(
        "--control-points", help="The trajectory is in its own frame: fit the transform to this CSV of "
        "trajectory x,y against map_x,map_y (local metres) or lat,lon, two or more pairs.", show_default=False,
        readable=False)] = None,
    similarity: Annotated[bool, typer.Option(
        "--similarity", help="With --control-points: fit a scale too (a trajectory in other units).")] = False,
    align: Annotated[bool, typer.Option(
        "--align", help="The trajectory is in its own frame: find the rotation and shift that keep it inside "
        "the walkable areas of its levels, crossing walls only through passages.")] = False,
    allow_outside: Annotated[bool, typer.Option(
        "--allow-outside", help="Import even when more than 10 % of the fingerprints fall outside every area "
        "of their level.")] = False,
    strict: Annotated[bool, typer.Option(
        "--strict", help="Stop at the first bad row (exit 2) instead of skipping and counting it.")] = False,
    format: Format = OutputFormat.text,
    overwrite: Overwrite = False,
    josm: SendToJosm = False,
    allow_upload: AllowUpload = False,
) -> None:
    """Join a survey's WiFi scans with the robot's trajectory; write MAP plus fingerprint nodes.

    Each scan is placed where the trajectory was at the scan's time (linear
    interpolation; both files on one clock, Unix time). Scans outside the
    trajectory's time span, or taken faster than --max-speed, are dropped and
    counted. Consecutive scans at one spot (within --radius of the first,
    less than --window s after it) are averaged into one fingerprint: the
    mean position and, per BSSID, the mean RSSI in dB over the scans that
    heard it. The level comes from --level, else the trajectory's level
    column, else its z (metres above the lowest floor): the highest level
    whose floor is at or below z + 0.5 m.

    Fingerprints get the spec's tags (readings, level, yaw, time_start_ns,
    time_end_ns, osmAG:WiFi:Samples) as new JOSM objects; one that would share
    its position with another node is put 5 cm off it, inside the areas. The
    rest of MAP is written back unchanged, but for upload='never' on <osm>
    (see --allow-upload). Formats are detected by content; nmcli output is
    refused, as its SIGNAL is not dBm. An iw file is timed by a line
    '# timestamp_ns: N' (or '# t: SECONDS') before each dump, or by
    --scan-time for a single dump.

    A trajectory in its own frame (SLAM odometry, x, y only) is moved into the
    map's local frame by --transform, by the least-squares fit to
    --control-points (residual printed), or by --align: a search over every
    rotation and shift for the one under which the trajectory runs inside the
    walkable areas of its levels (then refined); when a distinct second answer
    fits nearly as well (a symmetric building), both are printed. The transform
    used is stored on the root node (osmAG:WiFi:survey:transform). When more than
    10 % of the fingerprints fall outside every area of their level, nothing is
    written and the likely cause is named (exit 1), unless --allow-outside.

    Unreadable rows are reported with file and line, skipped and counted;
    with --strict the first one stops the import. Exit codes: 0 written;
    1 fingerprints outside the map; 2 unreadable input, a bad row with
    --strict, or no usable scan.
    """
    import json
    import time

    from osmag_wifi_spec.errors import (
        ControlPointError,
        OsmAgFileError,
        OsmAgModelError,
        OsmAgParameterError,
        SurveyOutsideError,
    )
    from osmag_wifi_spec.io.atomic import check_writable
    from osmag_wifi_spec.io.poses import read_control_points
    from osmag_wifi_spec.model.alignment import COARSE_STEP_DEG, LevelAreas
    from osmag_wifi_spec.model.survey_frame import check_inside, locate_track
    from osmag_wifi_spec.model.survey_join import JoinOptions, join_survey, track_from_poses
    from osmag_wifi_spec.model.survey_report import ImportReport
    from osmag_wifi_spec.model.wifi_edit import add_fingerprints, keep_off_openstreetmap
    from osmag_wifi_spec.tools.common import load_map, open_in_josm, progress
    from osmag_wifi_spec.tools.runtime import flag_of, is_quiet

    start = time.perf_counter()
    check_writable(output, overwrite=overwrite, inputs=[map_file, scans, poses])
    scan_time_ns = _scan_time_ns(scan_time)
    m = load_map(map_file, written=True)
    if m.document.read_only:
        raise OsmAgFileError("a map read through pyosmium (.pbf, .o5m, .opl) cannot be edited", path=map_file,
                             hint="give the map as .osm XML, as JOSM saves it")
    frame = m.require_frame()
    if level is not None and m.levels and level not in m.levels:
        raise typer.BadParameter(f"{level} is not a level of {map_file} ({_join(sorted(m.levels))})",
                                 param_hint="--level")
    given = _transform(transform, control_points, align)
    if similarity and control_points is None:
        raise typer.BadParameter("a scale is fitted to control points: give --control-points too",
                                 param_hint="--similarity")
    control = read_control_points(control_points) if control_points is not None else None
    log, trajectory = _read(scans, poses, frame, scan_format, scan_time_ns, strict)
    if trajectory.latlon is not None and (given is not None or control is not None or align):
        raise typer.BadParameter(f"{poses} gives lat, lon: it is on the map already, so it takes no transform",
                                 param_hint="--transform, --control-points or --align")
    try:
        options = JoinOptions(window_s=window, radius_m=radius, max_speed=max_speed, level=level)
    except OsmAgParameterError as exc:
        raise typer.BadParameter(exc.message, param_hint=flag_of(exc.param or "")) from None
    areas = LevelAreas(m)
    levels = {n: lv.elevation_m for n, lv in m.levels.items()}
    try:
        turns = round(360 / COARSE_STEP_DEG)  # the alignment's progress: one step per rotation tried
        with progress("aligning the trajectory", turns, quiet=is_quiet() or not align) as advance:
            track, survey_frame = locate_track(m, track_from_poses(trajectory, frame), frame, options=options,
                                               transform=given, control=control, similarity=similarity,
                                               align=align, areas=areas, progress=advance)
        fps = join_survey(log, track, options=options, levels=levels)
    except OsmAgModelError as exc:
        exc.with_path(control_points if isinstance(exc, ControlPointError) and control_points else poses)
        raise
    for text in survey_frame.lines():
        typer.echo(text, err=True)
    unknown = sorted(set(fps.levels) - set(m.levels)) if m.levels else []
    if unknown and trajectory.level is not None:
        line = int(trajectory.line[trajectory.level == unknown[0]][0])
        raise OsmAgModelError(f"level {unknown[0]} is not a level of the map ({_join(sorted(m.levels))})",
                              path=poses, line=line, hint="fix the level column, or pass --level N")
    if not allow_outside:
        try:
            check_inside(areas, fps, survey_frame, levels=m.levels)
        except SurveyOutsideError as exc:
            raise exc.with_path(poses).with_hint(_OUTSIDE_HINTS[exc.cause]) from None
    with progress("adding fingerprints", len(fps), quiet=is_quiet()) as advance:
        nudged = add_fingerprints(m, fps, progress=advance)
    root = m.root
    assert root is not None  # require_frame found it
    for key, value in survey_frame.tags():
        root.set_tag(key, value)
    if not allow_upload:
        keep_off_openstreetmap(m.document)
    m.document.write(output, overwrite=overwrite)
    if josm:
        open_in_josm(output, m.document)
    report = ImportReport(str(map_file), str(output), str(scans), str(poses), log, trajectory, options, fps,
                          nudged, time.perf_counter() - start, survey_frame)
    typer.echo(json.dumps(report.to_json(), indent=2) if format is OutputFormat.json else report.text())


#: The hint of the outside check, by its likely cause, with the flags that fix it.
_OUTSIDE_HINTS = {
    "frame": "pass --align, --transform x,y,yaw or --control-points FILE to place the trajectory; or "
             "--allow-outside to import it anyway",
    "transform": "check the transform, or try --align; or --allow-outside to import anyway",
    "level": "fix the level column, or pass --level N; or --allow-outside to import anyway",
}


def _transform(text: str | None, control_points: Path | None, align: bool) -> Transform2D | None:
    """--transform as a transform; a usage error for two of --transform, --control-points and --align."""
    from osmag_wifi_spec.errors import OsmAgParameterError
    from osmag_wifi_spec.model.alignment import Transform2D

    if sum((text is not None, control_points is not None, align)) > 1:
        raise typer.BadParameter("give one of them: each places the trajectory on its own",
                                 param_hint="--transform, --control-points and --align")
    if text is None:
        return None
    try:
        return Transform2D.parse(text)
    except OsmAgParameterError as exc:
        raise typer.BadParameter(exc.message, param_hint="--transform") from None


def _scan_time_ns(scan_time: float | None) -> int | None:
    """--scan-time in nanoseconds (None if not given); a usage error unless a Unix time."""
    from osmag_wifi_spec.io.scans import seconds_to_ns

    if scan_time is None:
        return None
    scan_time_ns = seconds_to_ns(repr(scan_time))
    if scan_time_ns is None or scan_time_ns < 0:
        raise typer.BadParameter(f"{scan_time} is not a Unix time in seconds", param_hint="--scan-time")
    return scan_time_ns


def _read(scans: Path, poses: Path, frame: LocalFrame, scan_format: ScanFormat | None, scan_time_ns: int | None,
          strict: bool) -> tuple[ScanLog, Poses]:
    """Read the scans and the trajectory (on the map's frame), with a progress bar each; warn of bad rows."""
    from osmag_wifi_spec.io.poses import read_poses
    from osmag_wifi_spec.io.scans import NoRowsError, read_scans
    from osmag_wifi_spec.model.survey_join import poses_on_map
    from osmag_wifi_spec.tools.common import progress
    from osmag_wifi_spec.tools.runtime import is_quiet

    try:
        with progress(f"reading {scans.name}", _size(scans), quiet=is_quiet(), unit="bytes") as advance:
            log = read_scans(scans, format=scan_format, scan_time_ns=scan_time_ns, strict=strict, progress=advance)
        if scan_time_ns is not None and log.format is not ScanFormat.iw:
            raise typer.BadParameter(f"{scans} is {log.format.value}, whose scans carry their own times; "
                                     "--scan-time is for iw output", param_hint="--scan-time")
        with progress(f"reading {poses.name}", _size(poses), quiet=is_quiet(), unit="bytes") as advance:
            trajectory = poses_on_map(read_poses(poses, strict=strict, progress=advance), frame, strict=strict)
    except NoRowsError as exc:  # every row bad: list the first ones, as when some are
        warn_bad_rows(Path(exc.path or ""), exc.bad_rows)
        raise
    for path, rows in ((scans, log.bad_rows), (poses, trajectory.bad_rows)):
        warn_bad_rows(path, rows)
    return log, trajectory


def _size(path: Path) -> int | None:
    """The progress bar's total: the file's bytes, or unknown for a pipe."""
    try:
        return path.stat().st_size if path.is_file() else None
    except OSError:
        return 0  # the reader reports it


def _join(numbers: list[int]) -> str:
    return ", ".join(str(n) for n in numbers)
