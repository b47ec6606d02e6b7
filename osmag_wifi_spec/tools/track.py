"""``osmag-tool track``: follow a moving receiver over a file of timed scans on an AP map."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from osmag_wifi_spec.defaults import ODOMETRY_DRIFT, ODOMETRY_NOISE_M, TRACK_MAX_SPEED, WALK_MAX_GAP_S, ScanFormat
from osmag_wifi_spec.tools.common import number_in
from osmag_wifi_spec.tools.options import ApMapFile, Overwrite, SendToJosm
from osmag_wifi_spec.words import plural

if TYPE_CHECKING:
    from osmag_wifi_spec.io.osm_xml import OsmDocument
    from osmag_wifi_spec.localization.tracking import OdometryTrack, Track
    from osmag_wifi_spec.model.osmag import OsmAgMap

#: Output formats by file name ending.
SUFFIXES = (".csv", ".geojson", ".osm")


def track(
    scans: Annotated[Path, typer.Argument(
        help="Timed scans: JSON lines with timestamp_ns, a WiGLE CSV, or iw scan text (as import-fingerprints "
        "reads).", show_default=False, readable=False)],
    map_file: ApMapFile,
    output: Annotated[Path, typer.Option(
        "--output", "-o", help="File to write: .csv (a row per scan), .geojson (a line per track and level, a "
        "point per fix) or .osm (fix nodes and ways, for JOSM).", show_default=False)],
    odometry: Annotated[Path | None, typer.Option(
        "--odometry", help="Odometry: a CSV (t or timestamp_ns, x, y) or TUM trajectory in its own frame; only "
        "its relative steps are used, its rotation to the map is estimated.", show_default=False,
        readable=False)] = None,
    odometry_drift: Annotated[float, typer.Option(
        "--odometry-drift", callback=number_in(0.0, 0.5, ""),
        help="With --odometry: its error per metre travelled (0.05: 5 %), from 0 to 0.5; the track spreads by "
        "it.")] = ODOMETRY_DRIFT,
    odometry_noise: Annotated[float, typer.Option(
        "--odometry-noise", callback=number_in(0.0, 2.0, "m"),
        help="With --odometry: its error per step between scans, on each axis (m), from 0 to 2.")] = ODOMETRY_NOISE_M,
    smooth: Annotated[bool, typer.Option(
        "--smooth", help="Write smoothed fixes, each given the whole track (offline), not the causal ones.")] = False,
    max_speed: Annotated[float, typer.Option(
        "--max-speed", callback=number_in(0.01, 100.0, "m/s"),
        help="Top speed of the receiver (m/s).")] = TRACK_MAX_SPEED,
    max_gap: Annotated[float, typer.Option(
        "--max-gap", min=0.0,
        help="A new track starts after a gap between scans longer than this (s).")] = WALK_MAX_GAP_S,
    scan_format: Annotated[ScanFormat | None, typer.Option(
        "--scan-format", help="Force the scan file's format instead of detecting it.", show_default=False)] = None,
    overwrite: Overwrite = False,
    josm: SendToJosm = False,
) -> None:
    """Track the scans of SCANS on an AP map: a fix per scan, using the scans before it and the map's paths.

    Scans are sorted by time (said when they were not); scans of the same
    time are merged; a scan that hears no AP of the map moves the track on
    without a measurement. A gap longer than --max-gap starts a new track.
    Prints one line per track. The .osm output is a new file beside the map
    (upload='never'); --josm opens it in a running JOSM.
    """
    import logging

    from osmag_wifi_spec.errors import OsmAgParameterError, OsmAgParseError
    from osmag_wifi_spec.io.atomic import check_writable, write_bytes_atomic
    from osmag_wifi_spec.io.scans import read_scans
    from osmag_wifi_spec.localization.localizer import Localizer, Reading, Scan
    from osmag_wifi_spec.localization.tracking import TimedScans, track_scans
    from osmag_wifi_spec.tools.common import load_map, open_in_josm, progress
    from osmag_wifi_spec.tools.runtime import is_quiet

    suffix = output.suffix.lower()
    if suffix not in SUFFIXES:
        raise typer.BadParameter(f"{output.name}: give a file ending in {', '.join(SUFFIXES)}", param_hint="-o")
    if josm and suffix != ".osm":
        raise typer.BadParameter("--josm opens .osm outputs only", param_hint="--josm")
    if odometry is None and (odometry_drift, odometry_noise) != (ODOMETRY_DRIFT, ODOMETRY_NOISE_M):
        raise typer.BadParameter("they describe the odometry: give it with --odometry",
                                 param_hint="--odometry-drift/--odometry-noise")
    check_writable(output, overwrite=overwrite, inputs=[scans, map_file, odometry])
    log = read_scans(scans, format=scan_format)
    if len(log) == 0:
        raise OsmAgParseError("the scan file holds no scans", path=scans, hint="give the scans to track")
    if log.bad_rows:
        logging.getLogger(__name__).warning("%s: %s left out, such as %s", scans,
                                            plural(len(log.bad_rows), "bad row"), log.bad_rows[0])
    timed = TimedScans.of(log.time_ns, [Scan.of(Reading(b, r, f) for b, r, f in log.readings(i))
                                        for i in range(len(log))])
    if timed.reordered:
        typer.echo(f"{scans}: the scans were not in time order; tracked sorted by time", err=True)
    if timed.merged:
        typer.echo(f"{scans}: {plural(timed.merged, 'scan')} with the time of another merged into it", err=True)
    odo = _odometry(odometry) if odometry is not None else None
    ap_map = load_map(map_file, needs="AP")
    localizer = Localizer(ap_map, warm=True)  # every AP gets predicted: take its geometry from the cache
    try:
        with progress("tracking", len(timed.scans), quiet=is_quiet()) as advance:
            tracks = track_scans(localizer, timed, max_gap_s=max_gap, max_speed=max_speed, smooth=smooth,
                                 odometry=odo, odometry_drift=odometry_drift, odometry_noise_m=odometry_noise,
                                 progress=advance)
    except OsmAgParameterError as exc:
        if exc.param == "odometry" and odometry is not None:
            exc.with_path(odometry).with_hint("give the odometry recorded with these scans")
        raise
    doc = _osm(tracks, ap_map) if suffix == ".osm" else None
    data = doc.to_bytes() if doc is not None else _text(tracks, suffix)
    write_bytes_atomic(output, data, overwrite=overwrite)
    for k, t in enumerate(tracks, 1):
        typer.echo(_summary(k, t))
    n = len(timed.scans)
    typer.echo(f"wrote {output}: {plural(len(tracks), 'track')}, {n} fix{'' if n == 1 else 'es'}"
               + (", smoothed" if smooth else ""))
    if josm and doc is not None:
        open_in_josm(output, doc)


def _odometry(path: Path) -> OdometryTrack:
    import numpy as np

    from osmag_wifi_spec.errors import OsmAgParseError
    from osmag_wifi_spec.io.poses import read_poses
    from osmag_wifi_spec.localization.tracking import OdometryTrack

    poses = read_poses(path)
    if poses.xy is None:
        raise OsmAgParseError("the odometry has no x, y columns", path=path,
                              hint="give odometry positions in metres (x, y), not lat, lon")
    order = np.argsort(poses.time_ns, kind="stable")
    return OdometryTrack(poses.time_ns[order], poses.xy[order])


def _text(tracks: list[Track], suffix: str) -> bytes:
    from osmag_wifi_spec.io.tracks import tracks_csv, tracks_geojson

    return tracks_csv(tracks) if suffix == ".csv" else tracks_geojson(tracks)


def _osm(tracks: list[Track], ap_map: OsmAgMap) -> OsmDocument:
    from osmag_wifi_spec.io.tracks import tracks_osm
    from osmag_wifi_spec.model.placement import NodePlacer

    root = ap_map.root
    assert root is not None  # the localizer needs one
    return tracks_osm(tracks, (root.attrs["lat"], root.attrs["lon"]), NodePlacer.for_map(ap_map).place)


def _summary(k: int, t: Track) -> str:
    import numpy as np

    f = t.fixes
    span = (int(t.time_ns[-1]) - int(t.time_ns[0])) / 1e9
    xy = np.array([[a.x, a.y] for a in f])
    travelled = float(np.hypot(*np.diff(xy, axis=0).T).sum()) if len(f) > 1 else 0.0
    levels = sorted({a.level for a in f})
    blind = f"; {t.blind} heard no AP of the map" if t.blind else ""
    return (f"track {k}: {plural(len(f), 'scan')} over {span:.0f} s, level{'s' if len(levels) > 1 else ''} "
            f"{', '.join(map(str, levels))}, {travelled:.0f} m, median sigma "
            f"{float(np.median([a.sigma_m for a in f])):.1f} m{blind}")
