"""``osmag-tool calibrate``: tune the robot localizer's receiver and noise settings on scans of known position."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from osmag_wifi_spec.defaults import MAX_SCANS
from osmag_wifi_spec.tools.options import AllowUpload, Format, MapFile, Output, OutputFormat, Overwrite


def calibrate(
    ap_map: MapFile,
    scans: Annotated[Path, typer.Option(
        "--scans", "-s", help="Scans of known position: fingerprint nodes taken by the robot's receiver (a "
        "survey, or better, scans held out from the survey that placed the APs).", show_default=False,
        readable=False)],
    output: Output,
    format: Format = OutputFormat.text,
    max_scans: Annotated[int, typer.Option(
        "--max-scans", min=5, help="Use at most this many scans (a fixed random sample of more).")] = MAX_SCANS,
    overwrite: Overwrite = False,
    allow_upload: AllowUpload = False,
) -> None:
    """Choose the localizer's rx_offset, sigma_slope and fix_sigma_scale by locating scans of known position.

    Each scan is located on AP_MAP from its readings alone, once per setting
    tried: the receiver offset and the slope with the smallest mean error
    win (a coordinate search on grids), and the uncertainty factor is set so
    that 63% of the fixes fall within sigma_m. Where 3 or more scans come out
    on a wrong level, the level_temperature is learnt too (else the map's,
    from fit-model, is kept). Writes AP_MAP with them
    as osmAG:WiFi:model:* tags on its root node (with the model they were
    tuned for); nothing else changes, but for upload='never' on <osm> (see
    --allow-upload). Exit code 2 when a file cannot be read,
    the output exists, or fewer than 5 scans can be located.
    """
    import json

    from osmag_wifi_spec.errors import CalibrationError, OsmAgModelError
    from osmag_wifi_spec.io.atomic import check_writable
    from osmag_wifi_spec.localization.calibrate import MIN_WRONG_LEVELS
    from osmag_wifi_spec.localization.calibrate import calibrate as run
    from osmag_wifi_spec.localization.localizer import Localizer
    from osmag_wifi_spec.model.wifi import in_frame
    from osmag_wifi_spec.model.wifi_edit import keep_off_openstreetmap, set_model
    from osmag_wifi_spec.spec.model_ranges import MODEL_PREFIX
    from osmag_wifi_spec.tools.common import load_map, progress, warn_about
    from osmag_wifi_spec.tools.runtime import is_quiet

    check_writable(output, overwrite=overwrite, inputs=[ap_map, scans])
    m = load_map(ap_map, written=True, needs="AP", warn=False)
    scans_map = load_map(scans, needs="fingerprint", warn=False)
    known = scans_map.fingerprints
    if not known:
        raise OsmAgModelError("has no fingerprint nodes", path=scans,
                              hint="give scans of known position (osmAG:node:type=fingerprint)")
    localizer = Localizer(m, warm=True)  # every AP is predicted for the calibration scans: the geometry cache helps
    warn_about(m, scans_map)
    known = in_frame(known, localizer.frame)  # the scans' file may have another root node
    with progress("calibrating: settings tried", None, quiet=is_quiet()) as advance:
        try:
            cal = run(localizer, known, max_scans=max_scans, progress=advance)
        except CalibrationError as exc:
            exc.with_path(scans).with_hint("check that the scans hear APs of the map")
            raise
    assert m.root is not None
    method = dict(m.root.tags).get(MODEL_PREFIX + "method", localizer.model.source)
    tuned = cal.apply(localizer.model)
    stored_temperature = tuned.level_temperature
    set_model(m.document, m.root, [*tuned.to_tags(), (MODEL_PREFIX + "method", method)])
    if not allow_upload:
        keep_off_openstreetmap(m.document)
    m.document.write(output, overwrite=overwrite)
    if format is OutputFormat.json:
        typer.echo(json.dumps({"map": str(ap_map), "output": str(output),
                               "model": localizer.model.source, **cal.to_json(),
                               "level_temperature": round(stored_temperature, 3),
                               "level_temperature_learned": cal.wrong_levels >= MIN_WRONG_LEVELS,
                               "wrong_levels": cal.wrong_levels},
                              indent=2))
        return
    typer.echo(f"{scans}: {cal.scans} scans located on {ap_map} ({localizer.model.source} model), "
               f"{len(cal.mean_error_m)} settings tried")
    for axis, name, other in ((0, "rx_offset (dB)", f"sigma_slope {cal.sigma_slope:g}"),
                              (1, "sigma_slope", f"rx_offset {cal.rx_offset:g} dB")):
        chosen = (cal.rx_offset, cal.sigma_slope)[axis]
        row = "  ".join(f"{v:g}: {e:.2f}" + ("*" if v == chosen else "") for v, e in cal.along(axis).items())
        typer.echo(f"  {name}, mean error (m) with {other}:\n    {row}")
    typer.echo(f"  chosen: rx_offset {cal.rx_offset:g} dB, sigma_slope {cal.sigma_slope:g}; "
               f"fix_sigma_scale {cal.fix_sigma_scale:.3f} (63% of these fixes within sigma_m)")
    learned = cal.wrong_levels >= MIN_WRONG_LEVELS
    typer.echo(f"  level_temperature {stored_temperature:.3f} "
               + (f"(learned: {cal.wrong_levels} of these scans on a wrong level)" if learned else
                  f"(kept: {cal.wrong_levels} of these scans on a wrong level, {MIN_WRONG_LEVELS} are needed to "
                  "learn one)"))
    typer.echo(f"  stored on the root node of {output}")
