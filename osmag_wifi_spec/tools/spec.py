"""``osmag-tool spec``: print the WiFi tag specification."""

from __future__ import annotations

from typing import Annotated

import typer


def spec(
    schema: Annotated[
        str | None,
        typer.Option("--schema", metavar="NAME", help="Print one JSON Schema instead (fingerprint-node, "
                     "ap-node, fix-node, root-node, scan)."),
    ] = None,
) -> None:
    """Print the tag specification as Markdown (the page in docs/spec.md), or one schema."""
    import json

    from osmag_wifi_spec.spec.render import render_markdown
    from osmag_wifi_spec.spec.schemas import SCHEMA_NAMES, load_schema

    if schema is None:
        typer.echo(render_markdown(), nl=False)
        return
    if schema not in SCHEMA_NAMES:
        raise typer.BadParameter(f"{schema!r} is not one of {', '.join(SCHEMA_NAMES)}", param_hint="--schema")
    typer.echo(json.dumps(load_schema(schema), indent=2))
