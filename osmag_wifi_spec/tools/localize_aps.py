"""``osmag-tool localize-aps``: place the survey's access points and write them into the map."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from osmag_wifi_spec.defaults import Method
from osmag_wifi_spec.tools.options import AllowUpload, Format, MapFile, Output, OutputFormat, Overwrite, SendToJosm


def localize_aps(
    survey: MapFile,
    output: Output,
    known: Annotated[Path | None, typer.Option(
        "--known", help="A map with APs whose positions you know (tagged osmAG:WiFi:AP:source=surveyed, else all "
        "but estimated ones): kept as they are, not placed again.",
        show_default=False, readable=False)] = None,
    truth: Annotated[Path | None, typer.Option(
        "--truth", help="True AP nodes to compare with: per-AP and summary errors for this method, plain "
        "trilateration and the wall-aware method (each placed once more).", show_default=False,
        readable=False)] = None,
    method: Annotated[Method, typer.Option(
        "--method", help="wall-aware: robust least squares on RSSI with walls; paper: the paper's "
        "wall-compensated trilateration; plain: trilateration without walls.")] = Method.wall_aware,
    tx_offsets: Annotated[bool, typer.Option(
        "--tx-offsets/--no-tx-offsets", help="Estimate each AP's transmit offset over the model (how much "
        "louder or quieter it sends) with its place, and write it as osmAG:WiFi:AP:tx_offset, which the "
        "localizer adds to RSSI0 (wall-aware method only).")] = True,
    format: Format = OutputFormat.text,
    overwrite: Overwrite = False,
    josm: SendToJosm = False,
    allow_upload: AllowUpload = False,
) -> None:
    """Place every access point the survey's fingerprints hear, and write them as AP nodes.

    BSSIDs are grouped into physical APs (virtual interfaces share all but the
    last hex digit; an AP's other radio sits at the prefix one below, when the
    readings agree). Each AP gets a position inside the mapped areas, a level, a
    1-sigma uncertainty, the evidence behind it and its transmit offset, using
    the propagation model on SURVEY's root node (run fit-model first). Existing AP nodes with the same
    BSSIDs are updated, never duplicated; an AP node that would share its
    position with another node (a wall's corner) is put 5 cm off it, inside
    the areas; everything else is written back unchanged, but for
    upload='never' on <osm> (see --allow-upload). APs heard in fewer than 5
    fingerprints are skipped and listed. Exit code 2 when a file cannot be read, the output exists, or SURVEY has no
    fingerprints.
    """
    import json
    import logging
    import time

    from osmag_wifi_spec.errors import OsmAgModelError
    from osmag_wifi_spec.io.atomic import check_writable
    from osmag_wifi_spec.localization.ap_report import APReport, ap_data_sizes, compare_with_truth
    from osmag_wifi_spec.localization.aps import localize_aps as run
    from osmag_wifi_spec.localization.aps import progress_steps
    from osmag_wifi_spec.localization.offsets import place_aps
    from osmag_wifi_spec.localization.offsets import progress_steps as offset_steps
    from osmag_wifi_spec.localization.propagation import PropagationModel
    from osmag_wifi_spec.model.walls import build_walls
    from osmag_wifi_spec.model.wifi_edit import (
        fixed_bssids,
        keep_off_openstreetmap,
        merge_access_points,
        surveyed_access_points,
    )
    from osmag_wifi_spec.tools.common import load_map, open_in_josm, progress, warn_about
    from osmag_wifi_spec.tools.runtime import is_quiet

    check_writable(output, overwrite=overwrite, inputs=[survey, known, truth])
    m = load_map(survey, written=True, needs="fingerprint", warn=False)
    frame = m.require_frame()
    if not m.fingerprints:
        raise OsmAgModelError("has no fingerprint nodes to place APs from", path=survey,
                              hint="give a survey (import-fingerprints, or simulate)")
    known_map = load_map(known, needs="AP", warn=False) if known is not None else None
    found = surveyed_access_points(known_map) if known_map is not None else None
    known_aps = found.aps if found is not None else []
    if found is not None and not found.total:
        raise OsmAgModelError("has no AP nodes", path=known, hint="give the AP nodes whose positions you know")
    if found is not None and not known_aps:
        raise OsmAgModelError(f"has no AP of known position ({found.summary()})", path=known,
                              hint="give the AP nodes whose positions you know, or tag them "
                              "osmAG:WiFi:AP:source=surveyed")
    truth_map = load_map(truth, needs="AP", warn=False) if truth is not None else None
    truth_aps = truth_map.access_points if truth_map is not None else []
    if truth is not None and not truth_aps:
        raise OsmAgModelError("has no AP nodes", path=truth, hint="give the true AP nodes to compare with")
    warn_about(m, known_map, truth_map)
    model = PropagationModel.of_map(m)
    if model.source == "paper":
        logging.getLogger(__name__).warning(
            "%s has no fitted model on its root node: using the paper's; run osmag-tool fit-model first", survey)
    known_bssids = fixed_bssids(m, known_aps)
    walls = build_walls(m)
    start = time.perf_counter()
    with_offsets = tx_offsets and method is Method.wall_aware
    steps = offset_steps() if with_offsets else progress_steps(method)
    with progress("placing APs", steps, quiet=is_quiet()) as advance:
        if with_offsets:
            result = place_aps(m, model, known_bssids=known_bssids, walls=walls, progress=advance)
        else:
            result = run(m, model, known_bssids=known_bssids, method=method, walls=walls, progress=advance)
    seconds = time.perf_counter() - start
    merged = merge_access_points(m, [e.to_record() for e in result.estimates], known_aps)
    if not allow_upload:
        keep_off_openstreetmap(m.document)
    m.document.write(output, overwrite=overwrite)
    if josm:
        open_in_josm(output, m.document)
    report = APReport(str(survey), str(output), frame, result, merged, seconds, ap_data_sizes(m),
                      compare_with_truth(m, model, result, truth_aps, known_bssids=known_bssids, walls=walls)
                      if truth_aps else None, known=f"{known}: {found.summary()}" if found is not None else None)
    if format is OutputFormat.json:
        typer.echo(json.dumps(report.to_json(), indent=2))
    else:
        typer.echo("\n".join(report.text_lines()))
