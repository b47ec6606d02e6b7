"""``osmag-tool localize-scan``: locate one scan on an AP map."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from osmag_wifi_spec.tools.options import Format, OutputFormat, Overwrite, SendToJosm


def localize_scan(
    scan: Annotated[Path, typer.Argument(help="Scan file (JSON: readings, or scans to average).",
                                         show_default=False, readable=False)],
    map_file: Annotated[Path, typer.Option("--map", "-m", help="AP map: an osmAG map with AP nodes.",
                                           show_default=False, readable=False)],
    format: Format = OutputFormat.text,
    osm: Annotated[Path | None, typer.Option("--osm", help="Also write the fix as a node to this .osm file "
                                                            "(open it in JOSM over the map).",
                                             show_default=False)] = None,
    overwrite: Overwrite = False,
    josm: SendToJosm = False,
) -> None:
    """Locate one WiFi scan on an AP map: position, level and 1-sigma uncertainty.

    The scan file holds {"readings": [{"bssid", "rssi", "freq"}]}, or {"scans": [...]}
    of several samples taken at one spot, which are averaged. Exit code 1 when no
    reading belongs to an AP of the map, 2 when a file cannot be read or the
    --osm output exists.

    The --osm file is new, so it carries upload='never' (a robot's position is
    not map data), and its fix node is put 5 cm off any node of the map it
    would sit on.
    """
    import json

    from osmag_wifi_spec.io.atomic import check_writable
    from osmag_wifi_spec.io.osm_xml import OsmDocument
    from osmag_wifi_spec.io.scan_json import read_scan_file
    from osmag_wifi_spec.localization.localizer import Localizer, NoFixError, Reading, Scan
    from osmag_wifi_spec.model.placement import NodePlacer
    from osmag_wifi_spec.tools.common import load_map, open_in_josm

    if osm is not None:
        check_writable(osm, overwrite=overwrite, inputs=[scan, map_file])
    samples = read_scan_file(scan)
    ap_map = load_map(map_file, needs="AP")
    localizer = Localizer(ap_map)
    try:
        fix = localizer.locate(Scan(tuple(tuple(Reading(b, r, f) for b, r, f in s.readings) for s in samples)))
    except NoFixError as exc:
        exc.with_path(scan)
        raise
    if osm is not None:
        # The map's root too, so the file is an osmAG file of its own (and validates).
        doc = OsmDocument.new()
        root = ap_map.root
        assert root is not None
        doc.add("node", [("name", "root")], lat=root.attrs["lat"], lon=root.attrs["lon"])
        # Opened over the map, the fix must not sit on one of its nodes (merged by accident).
        lat, lon = NodePlacer.for_map(ap_map).place(fix.x, fix.y, fix.level)
        doc.add("node", [
            ("level", str(fix.level)), ("osmAG:WiFi:Fix:aps", str(len(fix.aps_used))),
            ("osmAG:WiFi:Fix:level", str(fix.level)), ("osmAG:WiFi:Fix:sigma_m", f"{fix.sigma_m:.2f}"),
            ("osmAG:node:type", "fix"),
        ], lat=lat, lon=lon)
        doc.write(osm, overwrite=overwrite)
        if josm:
            open_in_josm(osm, doc)
    if format is OutputFormat.json:
        typer.echo(json.dumps({"scan": str(scan), **fix.to_json()}, indent=2))
        return
    notes = []
    if fix.unknown_bssids:
        notes.append(f"{fix.unknown_bssids} BSSIDs not in the map ignored")
    if fix.dropped_readings:
        notes.append(f"{fix.dropped_readings} readings outside [-120, 0] dBm dropped")
    model = "the paper's model (the map has no model tags)" if fix.model_source == "paper" else "the map's model"
    typer.echo(
        f"{scan}: level {fix.level} ({fix.level_probability:.0%}), x {fix.x:.2f} m, y {fix.y:.2f} m "
        f"(lat {fix.lat:.8f}, lon {fix.lon:.8f}), sigma {fix.sigma_m:.1f} m, from {len(fix.aps_used)} APs"
    )
    typer.echo(f"  residual {fix.residual_db:.1f} dB; {model}" + "".join(f"; {n}" for n in notes))
    if osm is not None:
        typer.echo(f"  wrote {osm}")
