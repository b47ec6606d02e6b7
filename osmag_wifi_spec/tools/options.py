"""Options shared by several commands, as ``Annotated`` aliases."""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer


class OutputFormat(StrEnum):
    """How a command prints its result."""

    text = "text"
    json = "json"


MapFile = Annotated[
    Path,
    typer.Argument(
        help="osmAG map (.osm as saved by JOSM; .osm.pbf is read-only).",
        show_default=False,
        readable=False,  # reading errors get our one-line message, not a usage box
    ),
]
MapFiles = Annotated[
    list[Path],
    typer.Argument(
        help="One or more osmAG maps (.osm as saved by JOSM; .osm.pbf is read-only).",
        show_default=False,
        readable=False,
    ),
]
ApMapFile = Annotated[
    Path,
    typer.Option("--map", "-m", help="AP map: an osmAG map with AP nodes.", show_default=False, readable=False),
]
Format = Annotated[
    OutputFormat,
    typer.Option("--format", "-f", help="text for people, json for scripts (shape in the README)."),
]
Output = Annotated[
    Path,
    typer.Option("--output", "-o", help="File to write.", show_default=False),
]
Overwrite = Annotated[
    bool,
    typer.Option("--overwrite", help="Replace the output file if it exists."),
]
SendToJosm = Annotated[
    bool,
    typer.Option("--josm", help="Also open the written file as a new layer in a running JOSM (remote control on "
                 "127.0.0.1:8111; set OSMAG_JOSM_URL for another address). Without JOSM the file is still written."),
]
AllowUpload = Annotated[
    bool,
    typer.Option("--allow-upload", help="Keep the input's upload policy on the output. Without it, an output that "
                 "holds WiFi tags gets upload='never' on <osm>, so that JOSM refuses to upload it to OpenStreetMap: "
                 "BSSIDs, signal readings and survey times describe a private network and where its surveyor "
                 "went, not the map."),
]
