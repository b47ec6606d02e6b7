"""``osmag-tool localize-aps``: place the survey's access points and write them into the map."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from osmag_wifi_spec.defaults import Method
from osmag_wifi_spec.tools.common import plural
from osmag_wifi_spec.tools.options import AllowUpload, Format, MapFile, Output, OutputFormat, Overwrite, SendToJosm

if TYPE_CHECKING:
    from osmag_wifi_spec.localization.aps import APResult
    from osmag_wifi_spec.localization.evaluate import Evaluation
    from osmag_wifi_spec.model.osmag import OsmAgMap
    from osmag_wifi_spec.model.placement import NodePlacer
    from osmag_wifi_spec.model.wifi import AccessPoint


def localize_aps(
    survey: MapFile,
    output: Output,
    known: Annotated[Path | None, typer.Option(
        "--known", help="APs whose positions you know (AP nodes): kept as they are, not placed again.",
        show_default=False, readable=False)] = None,
    truth: Annotated[Path | None, typer.Option(
        "--truth", help="True AP nodes to compare with: per-AP and summary errors for this method, plain "
        "trilateration and the wall-aware method (each placed once more).", show_default=False,
        readable=False)] = None,
    method: Annotated[Method, typer.Option(
        "--method", help="wall-aware: robust least squares on RSSI with walls; paper: the paper's "
        "wall-compensated trilateration; plain: trilateration without walls.")] = Method.wall_aware,
    format: Format = OutputFormat.text,
    overwrite: Overwrite = False,
    josm: SendToJosm = False,
    allow_upload: AllowUpload = False,
) -> None:
    """Place every access point the survey's fingerprints hear, and write them as AP nodes.

    BSSIDs are grouped into physical APs (virtual interfaces share all but the
    last hex digit; an AP's other radio sits at the prefix one below, when the
    readings agree). Each AP gets a position inside the mapped areas, a level, a
    1-sigma uncertainty and the evidence behind it, using the propagation model
    on SURVEY's root node (run fit-model first). Existing AP nodes with the same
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
    from osmag_wifi_spec.localization.aps import localize_aps as run
    from osmag_wifi_spec.localization.aps import progress_steps
    from osmag_wifi_spec.localization.propagation import PropagationModel
    from osmag_wifi_spec.model.placement import NodePlacer
    from osmag_wifi_spec.model.walls import build_walls
    from osmag_wifi_spec.model.wifi_edit import copy_node, keep_off_openstreetmap, write_access_points
    from osmag_wifi_spec.tools.common import load_map, open_in_josm, progress, warn_about
    from osmag_wifi_spec.tools.runtime import is_quiet

    check_writable(output, overwrite=overwrite, inputs=[survey, known, truth])
    m = load_map(survey, written=True, needs="fingerprint", warn=False)
    frame = m.require_frame()
    if not m.fingerprints:
        raise OsmAgModelError("has no fingerprint nodes to place APs from", path=survey,
                              hint="give a survey (import-fingerprints, or simulate)")
    known_map = load_map(known, needs="AP", warn=False) if known is not None else None
    known_aps = known_map.access_points if known_map is not None else []
    if known is not None and not known_aps:
        raise OsmAgModelError("has no AP nodes", path=known, hint="give the AP nodes whose positions you know")
    truth_map = load_map(truth, needs="AP", warn=False) if truth is not None else None
    truth_aps = truth_map.access_points if truth_map is not None else []
    if truth is not None and not truth_aps:
        raise OsmAgModelError("has no AP nodes", path=truth, hint="give the true AP nodes to compare with")
    warn_about(m, known_map, truth_map)
    model = PropagationModel.of_map(m)
    if model.source == "paper":
        logging.getLogger(__name__).warning(
            "%s has no fitted model on its root node: using the paper's; run osmag-tool fit-model first", survey)
    # APs a mapper surveyed are known too: kept as they are, not placed again.
    surveyed = [ap for ap in m.access_points if ap.tags.get("osmAG:WiFi:AP:source") == "surveyed"]
    known_bssids = [b for ap in [*known_aps, *surveyed] for b in ap.all_bssids()]
    walls = build_walls(m)

    start = time.perf_counter()
    with progress("placing APs", progress_steps(method), quiet=is_quiet()) as advance:
        result = run(m, model, known_bssids=known_bssids, method=method, walls=walls, progress=advance)
    seconds = time.perf_counter() - start

    doc = m.document
    # No AP node lands on a position another node holds (a wall's corner): JOSM would flag both.
    placer = NodePlacer.for_map(m)
    kept = [ap for ap in m.access_points if set(ap.all_bssids()) & set(known_bssids)]
    # An AP node at no position on Earth is still the node of its BSSIDs: moved, never duplicated.
    unplaced = {b: ap for ap in m.unplaced_access_points for b in ap.all_bssids()}
    moved = [_move(unplaced, ap, placer) for ap in known_aps]
    listed = {b for ap in m.access_points for b in ap.all_bssids()} | unplaced.keys()
    copies = [copy_node(doc, ap.element, placer) for ap in known_aps if not set(ap.all_bssids()) & listed]
    copied = [node for node, _ in copies]
    kept += [ap for ap in moved if ap is not None]
    existing = {b: ap for ap in [*m.access_points, *m.unplaced_access_points] if ap not in kept
                for b in ap.all_bssids()}
    written = write_access_points(doc, frame, [e.to_record() for e in result.estimates], existing, placer)
    added, updated = written.added, written.updated
    deprecated_removed = written.deprecated_removed + sum(n for _, n in copies)
    if not allow_upload:
        keep_off_openstreetmap(doc)
    doc.write(output, overwrite=overwrite)
    if josm:
        open_in_josm(output, doc)
    placed_nodes = [n for n in doc.elements("node") if n.get("osmAG:node:type") == "AP"]
    size = _sizes(m, placed_nodes)

    comparisons: dict[str, Evaluation] = {}
    missing: list[Any] = []
    if truth_aps:
        from osmag_wifi_spec.localization.evaluate import compare_aps

        for other in dict.fromkeys([method, Method.wall_aware, Method.plain]):
            res = result if other is method else run(m, model, known_bssids=known_bssids, method=other,
                                                       walls=walls)
            comparisons[other.value], missing = compare_aps(res.estimates, truth_aps, frame)

    if format is OutputFormat.json:
        typer.echo(json.dumps({
            "survey": str(survey), "output": str(output), "method": method.value, "seconds": round(seconds, 3),
            "placed": len(result.estimates), "added": added, "updated": updated,
            "known_kept": len(kept) + len(copied), "nudged": placer.nudged,
            "deprecated_removed": deprecated_removed,
            "skipped": [{"bssids": g.all, "fingerprints": n} for g, n in result.skipped],
            "aps": [_ap_json(e, frame) for e in result.estimates],
            "size": size,
            **({"truth": {name: {**ev.metrics(), "points": [p.to_json() for p in ev.points]}
                          for name, ev in comparisons.items()}, "truth_not_placed": [a.id for a in missing]}
               if truth_aps else {}),
        }, indent=2))
        return
    _print_text(survey, output, method, result, seconds, added, updated, len(kept) + len(copied), size)
    if deprecated_removed:
        typer.echo(f"  {plural(deprecated_removed, 'deprecated key')} without a replacement removed from the AP nodes "
                   "written (osmAG:WIFI:Frequency:*; osmag-tool normalize removes them too)")
    if truth_aps:
        _print_truth(comparisons, method, len(truth_aps), missing)


def _move(unplaced: dict[str, AccessPoint], known: AccessPoint, placer: NodePlacer) -> AccessPoint | None:
    """Put the unplaced AP node sharing a BSSID with ``known`` at its position; that node, if any."""
    from osmag_wifi_spec.model.wifi_edit import move_node

    ap = next((unplaced[b] for b in known.all_bssids() if b in unplaced), None)
    if ap is not None:
        move_node(ap.element, known.element, placer)
    return ap


def _sizes(m: OsmAgMap, ap_nodes: list[Any]) -> dict[str, Any]:
    doc = m.document
    ap_bytes = sum(doc.size_of(n) for n in ap_nodes)
    fp_bytes = sum(doc.size_of(fp.element) for fp in m.fingerprints)
    return {"ap_nodes": len(ap_nodes), "ap_bytes": ap_bytes, "fingerprint_bytes": fp_bytes,
            "ratio": round(fp_bytes / ap_bytes, 1) if ap_bytes else None}


def _ap_json(e: Any, frame: Any) -> dict[str, Any]:
    lat, lon = frame.to_latlon(e.x, e.y)
    return {"bssids": e.group.bssids, "lat": round(float(lat), 8), "lon": round(float(lon), 8),
            "x": round(e.x, 3), "y": round(e.y, 3), "level": e.level, "sigma_m": round(e.sigma_m, 3),
            "evidence": e.evidence, "fingerprints": e.fingerprints, "residual_db": round(e.residual_db, 2)}


def _print_text(survey: Path, output: Path, method: Method, result: APResult, seconds: float, added: int,
                updated: int, kept: int, size: dict[str, Any]) -> None:
    typer.echo(f"{survey} -> {output}: {plural(len(result.estimates), 'AP')} placed ({added} added, {updated} updated"
               + (f", {kept} known kept" if kept else "") + f"), {len(result.skipped)} skipped; "
               f"{method.value}, {seconds:.1f} s")
    if result.skipped:
        shown = ", ".join(f"{g.all[0]} ({n})" for g, n in result.skipped[:5])
        more = f" and {len(result.skipped) - 5} more" if len(result.skipped) > 5 else ""
        typer.echo(f"  skipped, heard in too few fingerprints: {shown}{more}")
    if size["ap_bytes"]:
        per_ap = size["ap_bytes"] / max(size["ap_nodes"], 1) / 1000
        typer.echo(f"  AP data {size['ap_bytes'] / 1000:.1f} kB ({per_ap:.2f} kB per AP); the survey's "
                   f"fingerprints {size['fingerprint_bytes'] / 1000:,.0f} kB: {size['ratio']:,.0f}x smaller")


def _print_truth(comparisons: dict[str, Evaluation], method: Method, n_truth: int, missing: list[Any]) -> None:
    def cell(v: float | None, fmt: str) -> str:
        if v is not None:
            return format(v, fmt)
        return format("-", fmt.split(".")[0])  # the column's width ("<8" of "<8.2f"): the columns stay aligned

    placed = comparisons[method.value].points
    typer.echo(f"  against the truth: {len(placed)} of {plural(n_truth, 'true AP')} placed"
               + (f" (not placed: {', '.join(str(a.id) for a in missing[:8])})" if missing else ""))
    if not any(ev.points for ev in comparisons.values()):
        return  # no figures to show: not a table of dashes
    typer.echo("  method      mean    std     median  p95     max     (m)   level    within sigma")
    for name, ev in comparisons.items():
        s = ev.metrics()
        typer.echo(f"  {name:<11} " + "".join(cell(s[k], "<8.2f") for k in ("mean_m", "std_m", "median_m", "p95_m",
                                                                           "max_m"))
                   + "      " + cell(s["floor_accuracy"], ".1%").ljust(9) + cell(s["within_sigma"], ".0%"))
    plain = {p.id: p for p in comparisons.get(Method.plain.value, comparisons[method.value]).points}
    if not placed:
        return
    typer.echo(f"  per AP, {method.value}, worst first:")
    typer.echo("    node          level     error (m)  sigma (m)  plain (m)")
    for p in sorted(placed, key=lambda p: -(p.error_m or 0.0)):
        other = plain.get(p.id)
        level = f"{p.level_est}" + ("" if p.level_est == p.level_true else f" (true {p.level_true})")
        typer.echo(f"    {p.id:<13} {level:<9} {cell(p.error_m, '<10.2f')} {cell(p.sigma_m, '<10.2f')} "
                   f"{cell(other.error_m if other else None, '.2f')}")
