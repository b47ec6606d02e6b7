"""``osmag-tool josm``: files for the JOSM editor, generated from the tag specification."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from osmag_wifi_spec.tools.runtime import error_boundary

app = typer.Typer(
    name="josm",
    help="Files for the JOSM editor, generated from the tag specification: tagging presets, "
         "a paint style and validator rules.",
    no_args_is_help=True,
)

#: What each file is, and where it goes in JOSM's preferences (the tabs of JOSM 18646's Preferences, F12).
WHERE = {
    "osmag-wifi.presets.xml": "tagging presets: Preferences > Tagging Presets",
    "osmag-wifi.mapcss": "paint style: Preferences > Map Paint Styles",
    "osmag-wifi.validator.mapcss": "validator rules: Preferences > Data validator > Tag checker rules",
}


@app.command("export")
def export(
    directory: Annotated[
        # A str: Typer would turn "" into Path("."), the current folder, before it could be refused.
        str, typer.Argument(metavar="DIR", help="Folder to write the three files into (created if missing).",
                            show_default=False),
    ],
    overwrite: Annotated[bool, typer.Option("--overwrite", help="Replace the files if they exist.")] = False,
) -> None:
    """Write the JOSM tagging presets, paint style and validator rules into DIR.

    The files are generated from the tag specification this osmag-tool
    implements: osmag-wifi.presets.xml (forms for areas, passages, access
    points, fingerprints, fixes and the root node), osmag-wifi.mapcss (a paint style:
    areas by type, doors, APs, fingerprints) and osmag-wifi.validator.mapcss
    (the per-object rules of osmag-tool validate; JOSM groups each finding as
    "osmAG CODE: ...", CODE being the osmag-tool validate rule).

    Add them in JOSM (Edit > Preferences, F12) with the + button beside the
    active list of Tagging Presets, of Map Paint Styles, and of Data
    validator > Tag checker rules.

    Exit codes: 0 written; 2 a file exists (nothing is written without
    --overwrite), or DIR is a file.
    """
    if not directory.strip():
        raise typer.BadParameter("the folder name is empty: give one such as josm-files, or . for the current folder",
                                 param_hint="DIR")
    # Sub-app commands are not wrapped by the table in main, so take the error boundary here.
    error_boundary(_export)(Path(directory), overwrite)


def _export(directory: Path, overwrite: bool) -> None:
    from osmag_wifi_spec.josm.generate import export as write_files
    from osmag_wifi_spec.spec.keys import spec_version

    paths = write_files(directory, overwrite=overwrite)
    typer.echo(f"Wrote {len(paths)} JOSM files for the osmAG WiFi tag specification {spec_version()}:")
    width = max(len(str(p)) for p in paths)
    for path in paths:
        size = path.stat().st_size / 1000
        typer.echo(f"  {path!s:<{width}}  {size:6.1f} kB  {WHERE[path.name]}")
