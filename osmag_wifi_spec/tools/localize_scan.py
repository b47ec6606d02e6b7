"""``osmag-tool localize-scan``: locate one scan, or every scan of a file, on an AP map."""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from osmag_wifi_spec.defaults import ScanFormat
from osmag_wifi_spec.tools.options import ApMapFile, Overwrite, SendToJosm

if TYPE_CHECKING:
    from osmag_wifi_spec.errors import NoFixError
    from osmag_wifi_spec.io.osm_xml import OsmDocument
    from osmag_wifi_spec.localization.localizer import Fix, Localizer, Scan
    from osmag_wifi_spec.model.osmag import OsmAgMap

#: The columns of ``--format csv``, one row per scan.
CSV_COLUMNS = ("scan", "line", "timestamp_ns", "lat", "lon", "x", "y", "level", "level_probability", "sigma_m",
               "aps_used", "residual_db", "unknown_bssids", "dropped_readings", "model", "error")


class FixFormat(StrEnum):
    """How localize-scan prints its fixes."""

    text = "text"
    json = "json"
    csv = "csv"


def localize_scan(
    scan: Annotated[Path, typer.Argument(
        help="Scan file: one JSON object (readings, or scans to average), or many scans: JSON lines, a WiGLE "
        "CSV or iw scan output (detected). '-' reads standard input.", show_default=False, readable=False)],
    map_file: ApMapFile,
    format: Annotated[FixFormat, typer.Option(
        "--format", "-f", help="text for people; json (one object, or one line per scan of a file of many); "
        "csv (a header, then one row per scan).")] = FixFormat.text,
    scan_format: Annotated[ScanFormat | None, typer.Option(
        "--scan-format", help="Read SCAN as this format of many scans instead of detecting it.",
        show_default=False)] = None,
    osm: Annotated[Path | None, typer.Option("--osm", help="Also write the fixes as nodes to this .osm file "
                                                            "(open it in JOSM over the map).",
                                             show_default=False)] = None,
    overwrite: Overwrite = False,
    josm: SendToJosm = False,
) -> None:
    """Locate WiFi scans on an AP map: position, level and 1-sigma uncertainty of each.

    A scan file holding one JSON object, {"readings": [{"bssid", "rssi", "freq"}]}
    or {"scans": [...]} of several samples taken at one spot (averaged), gives one
    fix. A file of many scans (JSON lines, each {"readings": [...]} with an
    optional "timestamp_ns"; a WiGLE CSV; iw scan output) gives one fix per
    scan, in file order, each naming the scan's line; unreadable lines are
    skipped with a warning. The map is loaded once for all of them.

    Exit code 1 when a scan has no reading of an AP of the map (the others are
    still located and printed), 2 when a file cannot be read or the --osm output
    exists.

    The --osm file is new, so it carries upload='never' (a robot's position is
    not map data), and its fix nodes are put 5 cm off any node of the map they
    would sit on.
    """
    import json
    import logging

    from osmag_wifi_spec.errors import NoFixError
    from osmag_wifi_spec.io.atomic import check_writable
    from osmag_wifi_spec.localization.localizer import Localizer
    from osmag_wifi_spec.tools.common import load_map, open_in_josm
    from osmag_wifi_spec.tools.runtime import EXIT_FINDINGS

    stdin = str(scan) == "-"
    if osm is not None:
        check_writable(osm, overwrite=overwrite, inputs=[map_file] if stdin else [scan, map_file])
    name, lines, scans, times = _read(scan, scan_format, stdin)
    single = lines == [None]
    labels = [name if line is None else f"{name}:{line}" for line in lines]
    ap_map = load_map(map_file, needs="AP")
    localizer = Localizer(ap_map, warm=len(scans) > 1)  # many scans hear every AP: predict them all once
    if len(scans) == 1:
        localizer.load_cached_geometry()  # one scan: only the APs it hears, unless a warm run left them all
    results = _locate_all(localizer, scans)
    if single and isinstance(results[0], NoFixError):
        results[0].with_path(scan)
        raise results[0]
    if osm is not None:
        doc = _fix_document(ap_map, [r for r in results if not isinstance(r, NoFixError)])
        doc.write(osm, overwrite=overwrite)
        if josm:
            open_in_josm(osm, doc)
    failed = [(label, r) for label, r in zip(labels, results, strict=True) if isinstance(r, NoFixError)]
    if format is FixFormat.json:
        rows = [_json_row(name, line, t, r) for line, t, r in zip(lines, times, results, strict=True)]
        typer.echo(json.dumps(rows[0], indent=2) if single else "\n".join(json.dumps(r) for r in rows))
    elif format is FixFormat.csv:
        typer.echo(_csv(name, lines, times, results), nl=False)
    else:
        for label, r in zip(labels, results, strict=True):
            if not isinstance(r, NoFixError):
                typer.echo("\n".join(_text(label, r)))
    logger = logging.getLogger(__name__)
    for label, exc in failed:
        logger.warning("%s: no fix: %s (%s)", label, exc.message, exc.hint)
    if osm is not None:
        typer.echo(f"  wrote {osm}", err=format is not FixFormat.text)
    if failed:
        raise typer.Exit(EXIT_FINDINGS)


def _read(scan: Path, scan_format: ScanFormat | None,
          stdin: bool) -> tuple[str, list[int | None], list[Scan], list[int | None]]:
    """SCAN's name, and the line (None for the single-scan JSON form), scan and time (or None) of each scan."""
    import sys

    from osmag_wifi_spec.errors import OsmAgParseError
    from osmag_wifi_spec.io.files import read_input_bytes
    from osmag_wifi_spec.io.scan_json import parse_scan_text
    from osmag_wifi_spec.io.scans import UNTIMED, is_single_scan, read_scans
    from osmag_wifi_spec.localization.localizer import Reading, Scan, scans_of_log
    from osmag_wifi_spec.tools.common import warn_bad_rows

    name = "<stdin>" if stdin else str(scan)
    data = sys.stdin.buffer.read() if stdin else read_input_bytes(scan)
    try:
        text: str | None = data.decode("utf-8-sig")
    except UnicodeDecodeError:
        text = None
    if scan_format is None and (is_single_scan(text) if text is not None else data.lstrip().startswith(b"{")):
        # The one-scan form; its parser gives the line and column of what is wrong (bad UTF-8 too).
        samples = parse_scan_text(data, path=Path(name))
        one = Scan(tuple(tuple(Reading(b, r, f) for b, r, f in s.readings) for s in samples))
        return str(scan), [None], [one], [samples[0].timestamp_ns]
    if text is None:
        raise OsmAgParseError("not UTF-8 text", path=name, hint="give the scans as UTF-8 text")
    text = text.replace("\r\n", "\n").replace("\r", "\n")
    log = read_scans(Path(name), format=scan_format, untimed=True, text=text)
    warn_bad_rows(Path(name), log.bad_rows)
    times = [None if t == UNTIMED else t for t in log.time_ns.tolist()]
    return name, list(log.line.tolist()), scans_of_log(log), times


def _locate_all(localizer: Localizer, scans: list[Scan]) -> list[Fix | NoFixError]:
    from osmag_wifi_spec.errors import NoFixError
    from osmag_wifi_spec.tools.common import progress
    from osmag_wifi_spec.tools.runtime import is_quiet

    out: list[Fix | NoFixError] = []
    with progress("locating scans", len(scans), quiet=is_quiet() or len(scans) < 100) as advance:
        for s in scans:
            try:
                out.append(localizer.locate(s))
            except NoFixError as exc:
                out.append(exc)
            advance()
    return out


def _json_row(name: str, line: int | None, time_ns: int | None, r: Fix | Exception) -> dict[str, object]:
    from osmag_wifi_spec.errors import NoFixError

    where: dict[str, object] = {"scan": name}
    if line is not None:
        where["line"] = line
    if time_ns is not None:
        where["timestamp_ns"] = time_ns
    if isinstance(r, NoFixError):
        return {**where, "error": r.message, "hint": r.hint or ""}
    assert not isinstance(r, Exception)
    return {**where, **r.to_json()}


def _csv(name: str, lines: list[int | None], times: list[int | None], results: list[Fix | NoFixError]) -> str:
    import csv
    import io

    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for line, t, r in zip(lines, times, results, strict=True):
        row = _json_row(name, line, t, r)
        aps = row.get("aps_used")
        row["aps_used"] = " ".join(map(str, aps)) if isinstance(aps, list) else ""
        writer.writerow(["" if row.get(c) is None else row.get(c, "") for c in CSV_COLUMNS])
    return buffer.getvalue()


def _text(label: str, fix: Fix) -> list[str]:
    notes = []
    if fix.unknown_bssids:
        notes.append(f"{fix.unknown_bssids} BSSIDs not in the map ignored")
    if fix.dropped_readings:
        notes.append(f"{fix.dropped_readings} readings outside [-120, 0] dBm dropped")
    model = "the paper's model (the map has no model tags)" if fix.model_source == "paper" else "the map's model"
    return [
        f"{label}: level {fix.level} ({fix.level_probability:.0%}), x {fix.x:.2f} m, y {fix.y:.2f} m "
        f"(lat {fix.lat:.8f}, lon {fix.lon:.8f}), sigma {fix.sigma_m:.1f} m, from {len(fix.aps_used)} APs",
        f"  residual {fix.residual_db:.1f} dB; {model}" + "".join(f"; {n}" for n in notes),
    ]


def _fix_document(ap_map: OsmAgMap, fixes: list[Fix]) -> OsmDocument:
    """A new .osm file with the map's root and one node per fix."""
    from osmag_wifi_spec.io.osm_xml import OsmDocument
    from osmag_wifi_spec.model.placement import NodePlacer

    # The map's root too, so the file is an osmAG file of its own (and validates).
    doc = OsmDocument.new()
    root = ap_map.root
    assert root is not None
    doc.add("node", [("name", "root")], lat=root.attrs["lat"], lon=root.attrs["lon"])
    # Opened over the map, a fix must not sit on one of its nodes (merged by accident).
    placer = NodePlacer.for_map(ap_map)
    for fix in fixes:
        lat, lon = placer.place(fix.x, fix.y, fix.level)
        doc.add("node", [
            ("level", str(fix.level)), ("osmAG:WiFi:Fix:aps", str(len(fix.aps_used))),
            ("osmAG:WiFi:Fix:level", str(fix.level)), ("osmAG:WiFi:Fix:sigma_m", f"{fix.sigma_m:.2f}"),
            ("osmAG:node:type", "fix"),
        ], lat=lat, lon=lon)
    return doc
