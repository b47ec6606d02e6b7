"""``osmag-tool normalize``: rewrite alias and deprecated keys, BSSID case and duplicates in canonical form."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from osmag_wifi_spec.tools.options import AllowUpload, Format, MapFile, OutputFormat, Overwrite, SendToJosm

if TYPE_CHECKING:
    from osmag_wifi_spec.io.osm_xml import OsmDocument
    from osmag_wifi_spec.model.normalize import NormalizeReport


def normalize(
    map_file: MapFile,
    output: Annotated[Path | None, typer.Option(
        "--output", "-o", help="File to write (required unless --in-place).",
        show_default=False)] = None,
    in_place: Annotated[bool, typer.Option(
        "--in-place", help="Rewrite MAP itself, atomically; an already normalized MAP is not rewritten.")] = False,
    overwrite: Overwrite = False,
    format: Format = OutputFormat.text,
    josm: SendToJosm = False,
    allow_upload: AllowUpload = False,
) -> None:
    """Rewrite MAP's tags in the canonical spelling of the WiFi tag specification.

    Keys in an alias spelling (osmAG:WIFI:*, dotted bands such as 5.8G,
    osmAG:areatype) get their canonical key, deprecated keys with a
    replacement get it, and deprecated keys without one
    (osmAG:WIFI:Frequency:*, which the spec says carry nothing) are removed.
    BSSIDs that are MAC addresses are lower-cased. Exact duplicates are
    dropped (the first stays): the same tag twice after that, or the same
    BSSID twice in one band list of an AP; the other list indices are kept as
    they are. Two spellings of one key with different values are both kept
    and reported as a conflict, for you to settle. Fingerprint, AP and fix
    nodes without a level tag get the one their osmAG level key says
    (osmAG:WiFi:AP:level=2 adds level=2), so that JOSM's level filter shows
    them on their level; a level tag that says another level is kept and
    reported.

    Nothing else is touched: unchanged objects are written back byte for byte,
    changed ones get action='modify' for JOSM, each tag keeps its place, and
    non-MAC BSSID values and deleted objects are left as they are (the first
    are counted). An output holding WiFi tags gets upload='never' (see
    --allow-upload).

    Reports the changes per kind, with the first objects of each. Exit code 0
    when the output is written (also when nothing changed; with --in-place an
    unchanged MAP is not rewritten), 2 when MAP cannot be read, the output
    exists without --overwrite, or -o and --in-place are both given or both
    missing.
    """
    import json

    from osmag_wifi_spec.io import read_map_document
    from osmag_wifi_spec.io.atomic import check_writable
    from osmag_wifi_spec.model.normalize import normalize_document
    from osmag_wifi_spec.model.osmag import OsmAgMap
    from osmag_wifi_spec.model.wifi_edit import keep_off_openstreetmap

    target = _target(map_file, output, in_place)
    # Before reading a large map. --in-place is the one way to rewrite MAP itself.
    check_writable(target, overwrite=overwrite or in_place, inputs=[] if in_place else [map_file])
    doc = read_map_document(map_file)
    m = OsmAgMap.from_document(doc, warn=False)
    m.require_osmag_content()
    m.require_unique_ids()  # JOSM would refuse the output as it refuses MAP
    m.log_warnings()
    report = normalize_document(doc)
    sealed = not allow_upload and keep_off_openstreetmap(doc)
    written = _write_output(doc, target, rewrite=report.changed or not in_place, overwrite=overwrite or in_place)
    if josm:
        from osmag_wifi_spec.tools.common import open_in_josm

        open_in_josm(target, doc)
    if format is OutputFormat.json:
        data = {"input": str(map_file), "output": str(target), "written": written is not None, **report.to_json()}
        typer.echo(json.dumps(data, indent=2))
        return
    typer.echo(_render(map_file, target, written, report, sealed=sealed))


def _target(map_file: Path, output: Path | None, in_place: bool) -> Path:
    if in_place and output is not None:
        raise typer.BadParameter("give either -o OUT.osm or --in-place, not both", param_hint="'--output'")
    if in_place:
        return map_file
    if output is None:
        raise typer.BadParameter("give -o OUT.osm, or --in-place to rewrite MAP itself", param_hint="'--output'")
    return output


def _write_output(doc: OsmDocument, target: Path, *, rewrite: bool, overwrite: bool) -> Path | None:
    """The one place the command writes: ``target``, atomically; returns it, or None when nothing was written."""
    if not rewrite:
        return None
    doc.write(target, overwrite=overwrite)
    return target


_LABELS = {
    "keys_renamed": "keys renamed to the canonical spelling",
    "values_renamed": "alias values given their canonical value",
    "deprecated_replaced": "deprecated keys replaced",
    "bssids_lowercased": "BSSIDs lower-cased",
    "duplicates_dropped": "duplicate tags dropped",
    "levels_added": "level tags added to WiFi nodes",
    "conflicts_kept": "conflicts (two spellings, two values; both kept)",
    "deprecated_removed": "deprecated keys with no replacement removed",
    "bssids_not_mac": "BSSID values that are not MAC addresses",
    "level_conflicts_kept": "level tags that say another level (kept)",
}


def _render(map_file: Path, target: Path, written: Path | None, report: NormalizeReport, *, sealed: bool) -> str:
    from osmag_wifi_spec.model.normalize import CHANGING, Change

    if not report.changed:
        where = "file not rewritten" if written is None else (
            f"wrote {written}, unchanged but for upload='never'" if sealed else f"wrote {written} unchanged")
        lines = [f"{map_file}: already normalized, nothing to change ({report.objects:,} objects); {where}"]
    else:
        lines = [f"{map_file} -> {target}: changed {report.objects_changed:,} of {report.objects:,} objects"]
    width = max(len(label) for label in _LABELS.values())

    def line(kind: Change) -> str:
        n, refs = report.counts[kind], report.examples[kind][:3]  # the JSON has a few more
        text = f"  {_LABELS[kind.value]:<{width}} {n:>7,}"
        return text + (f"  e.g. {', '.join(refs)}" if refs else "")

    if report.changed:
        lines += [line(kind) for kind in CHANGING]
        if report.renamed_to:
            lines.append("  renamed to: " + ", ".join(f"{k} ({n:,})" for k, n in report.renamed_to.most_common()))
        if report.values_renamed_to:
            lines.append("  values now: " + ", ".join(f"{k} ({n:,})"
                                                      for k, n in report.values_renamed_to.most_common()))
    left = [kind for kind in Change if kind not in CHANGING and report.counts[kind]]
    if left:
        lines.append("left as they were:")
        lines += [line(kind) for kind in left]
    for c in report.conflicts[:5]:
        lines.append(f"  conflict on {c.element}: {c.key}={c.value!r} and {c.other_key}={c.other_value!r}")
    if len(report.conflicts) > 5:
        lines.append(f"  ... and {len(report.conflicts) - 5:,} more conflicts (--format json lists them all)")
    for c in report.level_conflicts[:5]:
        lines.append(f"  level on {c.element}: {c.other_key}={c.other_value!r} but {c.key}={c.value!r}")
    if len(report.level_conflicts) > 5:
        more = len(report.level_conflicts) - 5
        lines.append(f"  ... and {more:,} more level conflicts (--format json lists them all)")
    return "\n".join(lines)
