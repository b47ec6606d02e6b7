"""``osmag-tool validate``: check maps against osmAG rules and the WiFi tag spec."""

from __future__ import annotations

from typing import Annotated

import typer

from osmag_wifi_spec.tools.options import Format, MapFiles, OutputFormat


def validate(
    maps: MapFiles,
    format: Format = OutputFormat.text,
    strict: Annotated[bool, typer.Option("--strict", help="Fail (exit 1) on warnings too.")] = False,
    ignore: Annotated[
        list[str] | None,
        typer.Option("--ignore", metavar="CODE", help="Leave out findings with this code (repeatable)."),
    ] = None,
) -> None:
    """Check osmAG maps: structure (root, areas, parents, passages) and WiFi tags.

    Prints one line per finding, grouped by file, and a summary.  Exit code 0
    when no errors were found (warnings allowed unless --strict), 1 when some
    were, 2 when a file cannot be read as an osmAG map.
    """
    from osmag_wifi_spec.errors import OsmAgError
    from osmag_wifi_spec.tools.runtime import EXIT_FINDINGS, EXIT_INPUT, EXIT_OK
    from osmag_wifi_spec.validators import RULES, Report, validate_path
    from osmag_wifi_spec.validators.reporters import REPORTER_BY_NAME

    ignored = {c.strip().upper() for c in ignore or ()}
    unknown = sorted(ignored - set(RULES))
    if unknown:
        raise typer.BadParameter(f"unknown finding code(s): {', '.join(unknown)}", param_hint="--ignore")
    reports: list[Report] = []
    for path in maps:
        try:
            report = validate_path(path)
        except OsmAgError as exc:
            typer.echo(f"Error: {exc}", err=True)
            reports.append(Report(path=str(path), fatal=str(exc)))
            continue
        report.findings = [f for f in report.findings if f.code not in ignored]
        reports.append(report)
    typer.echo(REPORTER_BY_NAME[format.value](reports), nl=False)
    if any(r.fatal for r in reports):
        raise typer.Exit(EXIT_INPUT)
    failed = any(r.errors or (strict and r.warnings) for r in reports)
    raise typer.Exit(EXIT_FINDINGS if failed else EXIT_OK)
