"""``osmag-tool validate``: check maps against osmAG rules and the WiFi tag spec."""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer

from osmag_wifi_spec.tools.options import MapFiles, Overwrite


class ReportFormat(StrEnum):
    """How validate prints its findings."""

    text = "text"
    json = "json"
    geojson = "geojson"


def _codes(values: list[str] | None, flag: str) -> set[str]:
    """Codes of a repeatable option that also takes comma lists (``--ignore A,B --ignore C``)."""
    from osmag_wifi_spec.validators import RULES

    codes = {c.strip().upper() for v in values or () for c in v.split(",") if c.strip()}
    unknown = sorted(codes - set(RULES))
    if unknown:
        raise typer.BadParameter(f"unknown finding code(s): {', '.join(unknown)}", param_hint=flag)
    return codes


def validate(
    maps: MapFiles,
    format: Annotated[
        ReportFormat | None,
        typer.Option("--format", "-f", help="text for people, json for scripts (shape in the README), geojson: "
                     "the findings as points for a map layer (JOSM opens it). Default text; geojson with --josm.",
                     show_default=False),
    ] = None,
    strict: Annotated[bool, typer.Option("--strict", help="Fail (exit 1) on warnings too.")] = False,
    ignore: Annotated[
        list[str] | None,
        typer.Option("--ignore", metavar="CODE[,CODE]", help="Leave out findings with these codes (repeatable)."),
    ] = None,
    select: Annotated[
        list[str] | None,
        typer.Option("--select", metavar="CODE[,CODE]", help="Report only findings with these codes (repeatable)."),
    ] = None,
    baseline: Annotated[
        Path | None,
        typer.Option("--baseline", metavar="OLD.json", help="A report saved with --format json: report only the "
                     "findings it does not have (same file, code, object and message), and pass or fail on "
                     "those.", show_default=False),
    ] = None,
    output: Annotated[
        Path | None,
        typer.Option("--output", "-o", help="Write the report to this file instead of stdout.", show_default=False),
    ] = None,
    overwrite: Overwrite = False,
    josm: Annotated[
        bool,
        typer.Option("--josm", help="Also open the findings as a layer in a running JOSM (remote control on "
                     "127.0.0.1:8111), from the GeoJSON file --output writes."),
    ] = False,
) -> None:
    """Check osmAG maps: structure (root, areas, parents, passages, furniture) and WiFi tags.

    Prints one line per finding, grouped by file, and a summary. Every
    finding about an object carries its lat/lon (JSON, GeoJSON). With
    --baseline, only the findings new since a saved report count: a mapper
    works through a large report over several days.

    Exit code 0 when no errors were found (warnings allowed unless --strict),
    1 when some were, 2 when a file cannot be read as an osmAG map or an
    option is wrong (an unknown code, a baseline that is no validate report).
    """
    from osmag_wifi_spec.errors import OsmAgError
    from osmag_wifi_spec.tools.common import progress
    from osmag_wifi_spec.tools.runtime import EXIT_FINDINGS, EXIT_INPUT, EXIT_OK, is_quiet
    from osmag_wifi_spec.validators import Report, baseline_for, validate_path
    from osmag_wifi_spec.validators.reporters import REPORTER_BY_NAME, findings_bounds

    ignored = _codes(ignore, "--ignore")
    selected = _codes(select, "--select")
    fmt = format or (ReportFormat.geojson if josm else ReportFormat.text)
    if josm and (fmt is not ReportFormat.geojson or output is None or output.suffix.lower() != ".geojson"):
        raise typer.BadParameter("--josm opens a GeoJSON file: give --output FINDINGS.geojson (and no other --format)",
                                 param_hint="--josm")
    if output is not None:
        from osmag_wifi_spec.io.atomic import check_writable

        check_writable(output, overwrite=overwrite, inputs=[*maps, baseline])
    if baseline is not None:
        from osmag_wifi_spec.io.reports import read_baseline

        known = read_baseline(baseline)
    reports: list[Report] = []
    # A bar for several files (a few seconds each for a large survey); one file shows none.
    with progress("validating", len(maps), quiet=is_quiet() or len(maps) < 2) as advance:
        for path in maps:
            try:
                report = validate_path(path)
            except OsmAgError as exc:
                typer.echo(f"Error: {exc}", err=True)
                reports.append(Report(path=str(path), fatal=str(exc)))
                advance()
                continue
            report.findings = [f for f in report.findings
                               if f.code not in ignored and (not selected or f.code in selected)]
            if baseline is not None:
                report.known = report.drop_known(baseline_for(report.path, known))
            reports.append(report)
            advance()
    text = REPORTER_BY_NAME[fmt.value](reports, baseline=str(baseline) if baseline is not None else None)
    if output is None:
        typer.echo(text, nl=False)
    else:
        from osmag_wifi_spec.io.atomic import write_bytes_atomic

        write_bytes_atomic(output, text.encode(), overwrite=overwrite)
        if not is_quiet():
            typer.echo(f"Wrote {output}", err=True)
        if josm:
            from osmag_wifi_spec.tools.common import open_in_josm

            open_in_josm(output, None, bounds=findings_bounds(reports))
    if any(r.fatal for r in reports):
        raise typer.Exit(EXIT_INPUT)
    failed = any(r.errors or (strict and r.warnings) for r in reports)
    raise typer.Exit(EXIT_FINDINGS if failed else EXIT_OK)

