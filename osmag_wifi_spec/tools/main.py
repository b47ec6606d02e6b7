"""Entry point of ``osmag-tool``: the app, its global options and the table of commands.

No command imports this module; what they share at run time (exit codes, the
-q/--debug state, the error boundary) is in :mod:`osmag_wifi_spec.tools.runtime`,
whose docstring lists the exit codes.
"""

from __future__ import annotations

import importlib
import logging
import sys
from typing import Annotated

import typer

from osmag_wifi_spec import __version__
from osmag_wifi_spec.tools import runtime

app = typer.Typer(
    name="osmag-tool",
    help=(
        "Validate osmAG indoor maps against the WiFi tag specification, and localize "
        "access points and robots from WiFi scans.\n\n"
        "Exit codes: 0 success; 1 errors found; 2 unreadable input or usage error; "
        "3 internal error (rerun with --debug); 130 interrupted (Ctrl-C); 143 terminated (SIGTERM)."
    ),
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)

#: Every command, in the order of ``--help``: (name, module in osmag_wifi_spec.tools, function).
#: A function of None means the module's own Typer app, a group of subcommands.
COMMANDS: tuple[tuple[str, str, str | None], ...] = (
    ("validate", "validate", "validate"),
    ("localize-scan", "localize_scan", "localize_scan"),
    ("track", "track", "track"),
    ("evaluate", "evaluate", "evaluate"),
    ("simulate", "simulate", "simulate"),
    ("fit-model", "fit_model", "fit_model"),
    ("localize-aps", "localize_aps", "localize_aps"),
    ("calibrate", "calibrate", "calibrate"),
    ("import-fingerprints", "import_fingerprints", "import_fingerprints"),
    ("export-fingerprints", "export_fingerprints", "export_fingerprints"),
    ("compact", "compact", "compact"),
    ("info", "info", "info"),
    ("spec", "spec", "spec"),
    ("plot", "plot", "plot"),
    ("josm", "josm", None),
    ("normalize", "normalize", "normalize"),
)


def _version(value: bool) -> None:
    if value:
        from osmag_wifi_spec.spec.keys import spec_version

        typer.echo(f"osmag-tool {__version__} (WiFi tag specification {spec_version()})")
        raise typer.Exit()


@app.callback()
def main(
    debug: Annotated[bool, typer.Option("--debug", help="Show tracebacks instead of one-line errors.")] = False,
    verbose: Annotated[int, typer.Option("--verbose", "-v", count=True, help="More log output (repeatable).")] = 0,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="Only errors on stderr.")] = False,
    version: Annotated[
        bool, typer.Option("--version", callback=_version, is_eager=True, help="Show the version and exit.")
    ] = False,
) -> None:
    """Validate and localize with osmAG WiFi maps."""
    runtime.configure(debug=debug, quiet=quiet)
    level = logging.ERROR if quiet else logging.WARNING - 10 * min(verbose, 2)
    logging.basicConfig(stream=sys.stderr, level=level, format="%(levelname)s: %(message)s", force=True)


def _register() -> None:
    for name, module_name, function in COMMANDS:
        module = importlib.import_module(f"osmag_wifi_spec.tools.{module_name}")
        if function is None:
            app.add_typer(module.app, name=name)
        else:
            app.command(name=name)(runtime.error_boundary(getattr(module, function)))


_register()
