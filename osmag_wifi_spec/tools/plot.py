"""``osmag-tool plot``: a picture of the map per level, with APs, fingerprints, errors or one AP's coverage."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from osmag_wifi_spec.tools.common import number_in
from osmag_wifi_spec.tools.options import MapFile, Overwrite

if TYPE_CHECKING:
    from osmag_wifi_spec.model.osmag import OsmAgMap
    from osmag_wifi_spec.plotting import TrackPath

_FORMATS = ("png", "svg", "pdf")


def plot(
    map_file: MapFile,
    output: Annotated[Path, typer.Option(
        "--output", "-o", help="Image to write: .png, .svg or .pdf.", show_default=False)],
    level: Annotated[list[int] | None, typer.Option(
        "--level", "-l", metavar="L", help="Draw only this level (repeatable; default: every level, one panel "
        "each).", show_default=False)] = None,
    errors: Annotated[Path | None, typer.Option(
        "--errors", help="JSON of 'osmag-tool evaluate --format json' made with --map MAP (the same map, so "
        "the same root node): an arrow from each true position to its estimate, coloured by the error.",
        show_default=False, readable=False)] = None,
    bssid: Annotated[str | None, typer.Option(
        "--bssid", help="Draw the RSSI the localizer predicts for this BSSID under the plan (the map's "
        "root-node model, else the paper's), with the fingerprints' readings of it on the same colour scale.",
        show_default=False)] = None,
    fingerprints: Annotated[Path | None, typer.Option(
        "--fingerprints", help="Also draw the fingerprints of this osmAG file (a survey or test scans of the "
        "same building; placed by latitude and longitude).", show_default=False,
        readable=False)] = None,
    grid: Annotated[float | None, typer.Option(
        "--grid", callback=number_in(0.05, 10.0, "metres"), help="Cell size of the --bssid heat map in metres, "
        "0.05 to 10 (default: about 400 cells across the map; at most 1 million cells in all).",
        show_default=False)] = None,
    track: Annotated[Path | None, typer.Option(
        "--track", help="Draw this track: the .csv of 'osmag-tool track' made with MAP (or a map with the same "
        "root node), as a line per level.", show_default=False, readable=False)] = None,
    truth: Annotated[Path | None, typer.Option(
        "--truth", help="Draw the reference path too: a CSV with t or timestamp_ns, x, y (local metres of MAP's "
        "root) or lat, lon, and level, such as simulate --walks writes.", show_default=False,
        readable=False)] = None,
    dpi: Annotated[int, typer.Option("--dpi", min=30, max=600, help="Resolution of a PNG.")] = 110,
    overwrite: Overwrite = False,
) -> None:
    """Draw MAP level by level: areas by type, walls, doors, access points and fingerprints.

    Walls are those the localizer counts (shared edges merged, doors cut out);
    an AP with osmAG:WiFi:AP:sigma_m gets a dashed circle of that radius.
    Coordinates are local metres from the root node (x east, y north), with a
    scale bar. --errors and --bssid add the localization errors or one AP's
    predicted coverage; --track and --truth a track and its reference path.
    Needs matplotlib, the plot extra of osmag-wifi.

    Exit codes: 0 written; 2 unreadable input, unknown level or BSSID, a file
    that is not evaluate's JSON, an existing output without --overwrite, or
    matplotlib not installed.
    """
    from osmag_wifi_spec.errors import OsmAgModelError
    from osmag_wifi_spec.io.atomic import check_writable, write_bytes_atomic
    from osmag_wifi_spec.io.files import read_input_bytes
    from osmag_wifi_spec.io.json_text import load_json
    from osmag_wifi_spec.localization.coverage import CoverageGridTooFine, error_points
    from osmag_wifi_spec.plotting import render
    from osmag_wifi_spec.tools.common import load_map

    check_writable(output, overwrite=overwrite)  # first: a folder is "a folder", whatever its name ends in
    fmt = output.suffix.lower().lstrip(".")
    if fmt not in _FORMATS:
        raise typer.BadParameter(f"{output.name} does not end in .png, .svg or .pdf", param_hint="--output")
    points = None
    if errors is not None:
        data = load_json(read_input_bytes(errors), path=errors,  # a regular file: not a device, not a FIFO
                         hint="give the output of osmag-tool evaluate --format json")
        points = error_points(data, path=errors)
    m = load_map(map_file)
    extra = load_map(fingerprints).fingerprints if fingerprints is not None else []
    if fingerprints is not None and not extra:
        raise OsmAgModelError("has no fingerprint nodes", path=fingerprints,
                              hint="give a file with osmAG:node:type=fingerprint nodes")
    paths = [_path(p, name, m, is_truth) for p, name, is_truth in ((track, "track", False), (truth, "truth", True))
             if p is not None]
    try:
        image, summary = render(m, title=map_file.name, levels=level, errors=points, bssid=bssid,
                                fingerprints=extra, grid_m=grid, dpi=dpi, fmt=fmt, paths=paths)
    except CoverageGridTooFine as exc:
        fewer = ", or fewer levels with --level" if exc.levels > 1 else ""
        exc.with_path(map_file).with_hint(f"give --grid {exc.finest_m:g} or more{fewer}")
        raise
    write_bytes_atomic(output, image, overwrite=overwrite)
    typer.echo(f"{output}: {summary.describe()}")


def _path(path: Path, label: str, m: OsmAgMap, truth: bool) -> TrackPath:
    """A track or true path file as a path in ``m``'s frame (read as import-fingerprints reads poses)."""
    import numpy as np

    from osmag_wifi_spec.errors import OsmAgParseError
    from osmag_wifi_spec.io.poses import read_poses
    from osmag_wifi_spec.model.survey_join import poses_on_map
    from osmag_wifi_spec.plotting import TrackPath

    frame = m.require_frame()
    poses = poses_on_map(read_poses(path), frame)
    if poses.level is None and len(m.levels) > 1:
        raise OsmAgParseError("has no level column", path=path, hint="give the track with its level column")
    if poses.xy is not None:
        xy = poses.xy
    else:
        assert poses.latlon is not None  # a pose file has one or the other
        xy = np.column_stack(frame.to_xy(poses.latlon[:, 0], poses.latlon[:, 1]))
    level = poses.level if poses.level is not None else np.full(len(poses), min(m.levels, default=0))
    order = np.argsort(poses.time_ns, kind="stable")
    return TrackPath(f"{label} ({path.name})", xy[order], level[order], truth=truth)
