"""``osmag-tool fit-model``: fit the propagation model of a survey and store it on the root node."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from osmag_wifi_spec.defaults import PAPER_N, PAPER_RSSI0_DBM, PAPER_WALL_DB, FitMethod
from osmag_wifi_spec.tools.options import AllowUpload, Format, MapFile, Output, OutputFormat, Overwrite

if TYPE_CHECKING:
    from osmag_wifi_spec.localization.fitting import BandFit, FitResult


def fit_model(
    survey: MapFile,
    aps: Annotated[Path, typer.Option("--aps", help="A map with APs of known position: those tagged "
                                            "osmAG:WiFi:AP:source=surveyed, else all but estimated ones.",
                                      show_default=False, readable=False)],
    output: Output,
    format: Format = OutputFormat.text,
    method: Annotated[FitMethod, typer.Option(
        "--method", help="Fit stored on the root node: censored (links not heard count too), robust "
        "(soft-L1 least squares) or two-stage (the paper's).")] = FitMethod.censored,
    overwrite: Overwrite = False,
    allow_upload: AllowUpload = False,
) -> None:
    """Fit RSSI0, n, wall loss and floor loss to a survey, given APs of known position.

    Prints the paper's two-stage fit and the joint fits (per band, with standard
    errors and the residual sigma), and writes SURVEY with the chosen fit as
    osmAG:WiFi:model:* tags on its root node, which every later step
    (localize-aps, localize-scan) reads. Nothing else in SURVEY changes, but for
    upload='never' on <osm> (see --allow-upload). Exit code
    2 when a file cannot be read, the output exists, or there are too few links to fit.
    """
    import json

    from osmag_wifi_spec.errors import InsufficientDataError, ModelRangeError, OsmAgModelError
    from osmag_wifi_spec.io.atomic import check_writable
    from osmag_wifi_spec.localization.fitting import fit_model as run
    from osmag_wifi_spec.model.wifi_edit import keep_off_openstreetmap, set_model, surveyed_access_points
    from osmag_wifi_spec.tools.common import load_map, warn_about

    check_writable(output, overwrite=overwrite, inputs=[survey, aps])
    m = load_map(survey, written=True, needs="fingerprint", warn=False)
    aps_map = load_map(aps, needs="AP", warn=False)
    found = surveyed_access_points(aps_map)
    known = found.aps
    if not found.total:
        raise OsmAgModelError("has no AP nodes", path=aps, hint="give the APs whose positions you know")
    if not known:
        raise OsmAgModelError(f"has no AP of known position ({found.summary()})", path=aps,
                              hint="give the APs whose positions you know, or tag them osmAG:WiFi:AP:source=surveyed")
    if not m.fingerprints:
        raise OsmAgModelError("has no fingerprint nodes", path=survey,
                              hint="give a survey (import-fingerprints, or simulate)")
    m.require_frame()
    assert m.root is not None
    warn_about(m, aps_map)
    try:
        result = run(m, known)
    except InsufficientDataError as exc:
        exc.with_path(survey).with_hint("check that --aps holds APs this survey hears")
        raise
    stored = result.method_tag(method)
    try:
        model = result.model(method)
    except ModelRangeError as exc:  # an unbounded fit can leave the spec's ranges
        raise ModelRangeError(f"the {stored} fit gives no usable model: {exc.message}", path=survey,
                              hint="try another --method, or check the survey's positions and --aps") from None
    set_model(m.document, m.root, [*model.to_tags(), ("osmAG:WiFi:model:method", stored)])
    if not allow_upload:
        keep_off_openstreetmap(m.document)
    m.document.write(output, overwrite=overwrite)
    logging.getLogger(__name__).info("%s: %s", aps, found.summary())
    if format is OutputFormat.json:
        typer.echo(json.dumps({"survey": str(survey), "output": str(output), "stored": stored,
                               **result.to_json()}, indent=2))
        return
    _print_text(survey, output, len(known), result, stored, method)


def _print_text(survey: Path, output: Path, known: int, result: FitResult, stored: str, method: FitMethod) -> None:
    typer.echo(f"{survey}: {result.links} links to {known} known APs ({result.los_links} line of sight, "
               f"{result.walled_links} through walls, {result.floor_links} between levels; "
               f"{result.censored_links} not heard)")
    typer.echo("  fit              band  links  RSSI0 (dBm)     n              wall (dB)      floor (dB)     "
               "sigma (dB)")
    # The paper fitted 5 GHz channels only, counting at most one wall, and has no floor loss.
    typer.echo(f"  paper            5G        -  {PAPER_RSSI0_DBM:<15.2f} {PAPER_N:<14.2f} "
               f"{f'{PAPER_WALL_DB:.2f} (1 wall)':<14} -              -")

    def pm(b: BandFit, name: str, value: float, digits: int) -> str:
        err = b.se.get(name, float("nan"))
        text = "-" if value != value else f"{value:.{digits}f}"
        return text + (f" ± {err:.{digits}f}" if err == err and value == value else "")

    for fit_method, fits in result.fits.items():
        for band, b in sorted(fits.items()):
            typer.echo(f"  {fit_method.value:<16} {band:<4} {b.links:>6}  {pm(b, 'RSSI0', b.rssi0, 2):<15} "
                       f"{pm(b, 'n', b.n, 3):<14} {pm(b, 'wall_loss', b.wall_loss, 2):<14} "
                       f"{pm(b, 'floor_loss', b.floor_loss, 2):<14} {b.sigma:.2f}")
    typer.echo(f"  stored the {stored} fit on the root node of {output}")
    pinned = [f"{', '.join(b.at_bound)} ({band})" for band, b in sorted(result.stored(method).items()) if b.at_bound]
    if pinned:
        typer.echo(f"  note: {'; '.join(pinned)} stopped at the fit's bounds, so the survey does not determine "
                   "them: check its positions and --aps, or store another --method")
