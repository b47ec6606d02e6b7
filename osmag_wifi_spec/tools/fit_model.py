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
    from osmag_wifi_spec.localization.holdout import HeldOut
    from osmag_wifi_spec.localization.propagation import PropagationModel
    from osmag_wifi_spec.localization.selfcal import SelfCalibration
    from osmag_wifi_spec.model.osmag import OsmAgMap
    from osmag_wifi_spec.model.walls import WallMap
    from osmag_wifi_spec.model.wifi import AccessPoint


def fit_model(
    survey: MapFile,
    output: Output,
    aps: Annotated[Path | None, typer.Option(
        "--aps", help="A map with APs of known position: those tagged osmAG:WiFi:AP:source=surveyed, else all "
        "but estimated ones. Without it, the model and every AP are fitted from the survey alone.",
        show_default=False, readable=False)] = None,
    format: Format = OutputFormat.text,
    method: Annotated[FitMethod | None, typer.Option(
        "--method", help="Fit stored on the root node: joint (every AP placed in the same fit, the --aps "
        "held fixed; the default without --aps), censored (links not heard count too; the default with "
        "--aps), robust (soft-L1 least squares) or two-stage (the paper's); all but joint need --aps.",
        show_default=False)] = None,
    overwrite: Overwrite = False,
    allow_upload: AllowUpload = False,
) -> None:
    """Fit RSSI0, n, wall loss and floor loss to a survey, with or without APs of known position.

    Without --aps (or with --method joint), the fit places every AP the survey
    hears while it fits the model: per band RSSI0, n, wall and floor loss and
    sigma, a transmit offset per AP, and the APs' positions and levels, by
    alternating the two from several starts (--aps are held fixed). It prints
    the model with standard errors, the APs placed, and how the fit converged.
    With --aps and another --method, it prints the paper's two-stage fit and the
    joint fits against the known APs only. Either way it writes SURVEY with the
    chosen fit as osmAG:WiFi:model:* tags on its root node, which every later
    step (localize-aps, localize-scan) reads. After the fit, the survey's
    fingerprints are located held out (2 folds, a checkerboard of 12 m squares, each on the
    APs placed without it; with --aps and another --method, on the known APs),
    which sets the localizer's fix_sigma_scale (63% of those fixes within
    sigma_m) and level_temperature (the level probability as often right as
    it says); calibrate on scans of known position overrides them. Nothing else in SURVEY changes,
    but for upload='never' on <osm> (see --allow-upload). Exit code 2 when a
    file cannot be read, the output exists, or the survey cannot identify the
    model (too few fingerprints, links or APs, one level of several).
    """
    import json

    from osmag_wifi_spec.errors import InsufficientDataError, ModelRangeError, OsmAgModelError
    from osmag_wifi_spec.io.atomic import check_writable
    from osmag_wifi_spec.model.walls import build_walls
    from osmag_wifi_spec.model.wifi_edit import keep_off_openstreetmap, set_model, surveyed_access_points
    from osmag_wifi_spec.tools.common import load_map, warn_about

    if method is None:
        method = FitMethod.censored if aps is not None else FitMethod.joint
    if aps is None and method is not FitMethod.joint:
        raise typer.BadParameter(f"{method.value} fits the model to known APs: give them with --aps, or use "
                                 "--method joint", param_hint="--method")
    check_writable(output, overwrite=overwrite, inputs=[survey, aps])
    m = load_map(survey, written=True, needs="fingerprint", warn=False, keep_bytes=False)  # written back from the file
    aps_map = load_map(aps, needs="AP", warn=False) if aps is not None else None
    found = surveyed_access_points(aps_map) if aps_map is not None else None
    known = found.aps if found is not None else []
    if found is not None and not found.total:
        raise OsmAgModelError("has no AP nodes", path=aps, hint="give the APs whose positions you know")
    if found is not None and not known:
        raise OsmAgModelError(f"has no AP of known position ({found.summary()})", path=aps,
                              hint="give the APs whose positions you know, or tag them osmAG:WiFi:AP:source=surveyed")
    if not m.fingerprints:
        raise OsmAgModelError("has no fingerprint nodes", path=survey,
                              hint="give a survey (import-fingerprints, or simulate)")
    m.require_frame()
    assert m.root is not None
    warn_about(m, aps_map)
    walls = build_walls(m)
    if method is FitMethod.joint:
        selfcal = _self_calibrate(survey, m, known, walls)
        model, stored = selfcal.model, "self-calibrated"
    else:
        from osmag_wifi_spec.localization.fitting import fit_model as run

        try:
            result = run(m, known, walls)
        except InsufficientDataError as exc:
            exc.with_path(survey).with_hint("check that --aps holds APs this survey hears")
            raise
        stored = result.method_tag(method)
        try:
            model = result.model(method)
        except ModelRangeError as exc:  # an unbounded fit can leave the spec's ranges
            raise ModelRangeError(f"the {stored} fit gives no usable model: {exc.message}", path=survey,
                                  hint="try another --method, or check the survey's positions and --aps") from None
    held = _held_out(m, model, known, selfcal if method is FitMethod.joint else None, walls)
    model = held.apply(model)
    set_model(m.document, m.root, [*model.to_tags(), ("osmAG:WiFi:model:method", stored)])
    if not allow_upload:
        keep_off_openstreetmap(m.document)
    m.document.write(output, overwrite=overwrite)
    if found is not None:
        logging.getLogger(__name__).info("%s: %s", aps, found.summary())
    head = {"survey": str(survey), "output": str(output), "stored": stored, "known_aps": len(known),
            "held_out": held.to_json()}
    if method is FitMethod.joint:
        from osmag_wifi_spec.localization.selfcal_report import report_json, report_lines

        if format is OutputFormat.json:
            typer.echo(json.dumps({**head, **report_json(selfcal, m.require_frame())}, indent=2))
        else:
            lines = report_lines(survey, output, selfcal)
            typer.echo("\n".join([*lines[:-1], *_held_out_lines(held), lines[-1]]))
        return
    if format is OutputFormat.json:
        typer.echo(json.dumps({**head, **result.to_json()}, indent=2))
        return
    _print_text(survey, output, len(known), result, stored, method, held)


def _held_out(m: OsmAgMap, model: PropagationModel, known: list[AccessPoint], selfcal: SelfCalibration | None,
              walls: WallMap) -> HeldOut:
    """The localizer's uncertainty settings learned on the survey held out, with a progress bar."""
    from osmag_wifi_spec.localization.holdout import held_out, progress_steps
    from osmag_wifi_spec.tools.common import progress
    from osmag_wifi_spec.tools.runtime import is_quiet

    # The joint fit's anchors are the known APs it kept (a contradicting one was placed like the others).
    anchors = selfcal.anchors if selfcal is not None else known
    placed = selfcal.estimates if selfcal is not None else None
    with progress("locating the survey held out", progress_steps(), quiet=is_quiet()) as advance:
        return held_out(m, model, known=anchors, placed=placed, walls=walls, progress=advance)


def _held_out_lines(h: HeldOut) -> list[str]:
    """What the held-out fixes gave, as text."""
    from osmag_wifi_spec.localization.holdout import BLOCK_M

    if not h.learned:
        return [f"  held out: {len(h.fixes)} fingerprints located on APs placed without them, too few to learn from: "
                "fix_sigma_scale and level_temperature left at 1 (calibrate on scans of known position sets them)"]
    how = (f"{h.folds} folds of {BLOCK_M:g} m squares, each located on the APs placed without it" if h.folds > 1
           else "located on the known APs")
    return [f"  held out: {len(h.fixes)} fingerprints ({how}): {h.within_sigma(1.0):.0%} within sigma_m, "
            f"{h.within_sigma():.0%} with fix_sigma_scale {h.fix_sigma_scale:.3f}",
            f"    level right {h.level_accuracy:.0%}, mean level probability {h.level_probability(1.0):.2f}, "
            f"{h.level_probability():.2f} with level_temperature {h.level_temperature:.3f}; both stored with the model"]


def _self_calibrate(survey: Path, m: OsmAgMap, known: list[AccessPoint], walls: WallMap) -> SelfCalibration:
    """The joint fit, with a progress bar and a warning per known AP the survey contradicts."""
    import logging

    from osmag_wifi_spec.errors import InsufficientDataError
    from osmag_wifi_spec.localization.selfcal import progress_steps, self_calibrate
    from osmag_wifi_spec.tools.common import progress
    from osmag_wifi_spec.tools.runtime import is_quiet

    with progress("fitting the model and placing APs", progress_steps(), quiet=is_quiet()) as advance:
        try:
            out = self_calibrate(m, known, walls=walls, progress=advance)
        except InsufficientDataError as exc:
            exc.with_path(survey)
            raise
    log = logging.getLogger(__name__)
    for c in out.contradictions:
        log.warning("known AP node %d (level %s) lies %.1f m from where its readings put it (level %d, "
                    "1-sigma %.1f m), so the fit placed it as unknown: check its position and level",
                    c.anchor.id, c.anchor.level, c.distance_m, c.level, c.sigma_m)
    return out


def _print_text(survey: Path, output: Path, known: int, result: FitResult, stored: str, method: FitMethod,
                held: HeldOut) -> None:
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
    for trial in result.wall_kinds:
        typer.echo(f"  censored fit, {trial.describe(result.fits.get(FitMethod.censored, {}))}")
    typer.echo("\n".join(_held_out_lines(held)))
    typer.echo(f"  stored the {stored} fit on the root node of {output}")
    pinned = [f"{', '.join(b.at_bound)} ({band})" for band, b in sorted(result.stored(method).items()) if b.at_bound]
    if pinned:
        typer.echo(f"  note: {'; '.join(pinned)} stopped at the fit's bounds, so the survey does not determine "
                   "them: check its positions and --aps, or store another --method")
