"""``osmag-tool export-fingerprints``: a map's fingerprints as a raw recording (scans and poses)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from osmag_wifi_spec.tools.options import MapFile, Overwrite


def export_fingerprints(
    map_file: MapFile,
    scans: Annotated[Path, typer.Option("--scans", help="JSON-lines scan file to write.", show_default=False)],
    poses: Annotated[Path, typer.Option(
        "--poses", help="Trajectory to write: TUM if it ends in .tum, else CSV.", show_default=False)],
    overwrite: Overwrite = False,
) -> None:
    """Write MAP's fingerprints as the recording a robot makes: scans (JSON lines) and poses (CSV or TUM).

    The inverse of import-fingerprints: each fingerprint becomes one scan at its
    time_start_ns, with its readings, and one pose at its position, its level's
    floor (z, and a level column in CSV) and its yaw. Importing the two files
    onto MAP without its fingerprints gives them back. Positions are metres in
    the map's local frame (east and north of its root node). Both files are
    written, or neither. Exit code 2 when the map cannot be read, has a
    fingerprint without time_start_ns, or an output exists.
    """
    from osmag_wifi_spec.io.atomic import check_distinct_outputs, check_writable
    from osmag_wifi_spec.model.recording import export_recording
    from osmag_wifi_spec.tools.common import load_map
    from osmag_wifi_spec.words import plural

    for path in (scans, poses):
        check_writable(path, overwrite=overwrite, inputs=[map_file])
    check_distinct_outputs([scans, poses])
    m = load_map(map_file, needs="fingerprint")
    m.require_frame()
    recording = export_recording(m, scans, poses, overwrite=overwrite)
    levels = sorted(set(recording.level.tolist()))
    typer.echo(f"{scans}, {poses}: {plural(len(recording), 'scan')} on "
               f"{plural(len(levels), 'level', grouped=False)} ({', '.join(map(str, levels))})")
