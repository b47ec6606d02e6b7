"""``osmag-tool calibrate``: tune the robot localizer's noise settings on scans of known position."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from osmag_wifi_spec.localization.calibrate import MAX_SCANS
from osmag_wifi_spec.tools.options import Format, MapFile, Output, OutputFormat, Overwrite


def calibrate(
    ap_map: MapFile,
    scans: Annotated[Path, typer.Option(
        "--scans", "-s", help="Scans of known position: fingerprint nodes (a survey, or test scans held out "
        "from the survey that placed the APs).", show_default=False, readable=False)],
    output: Output,
    format: Format = OutputFormat.text,
    max_scans: Annotated[int, typer.Option(
        "--max-scans", min=5, help="Use at most this many scans (a fixed random sample of more).")] = MAX_SCANS,
    overwrite: Overwrite = False,
) -> None:
    """Choose the localizer's sigma_slope and fix_sigma_scale by locating scans of known position.

    Each scan is located on AP_MAP from its readings alone, once per slope
    tried; the slope with the smallest mean error wins, and the uncertainty
    factor is set so that 63% of the fixes fall within sigma_m. Writes AP_MAP
    with both as osmAG:WiFi:model:* tags on its root node (with the model
    they were tuned for); nothing else changes.
    """
    import json

    from osmag_wifi_spec.errors import OsmAgModelError
    from osmag_wifi_spec.io.atomic import check_writable
    from osmag_wifi_spec.localization.calibrate import SLOPES
    from osmag_wifi_spec.localization.calibrate import calibrate as run
    from osmag_wifi_spec.localization.localizer import Localizer
    from osmag_wifi_spec.model.wifi import in_frame
    from osmag_wifi_spec.model.wifi_edit import MODEL_PREFIX, set_model
    from osmag_wifi_spec.tools.common import load_map, progress
    from osmag_wifi_spec.tools.main import is_quiet

    check_writable(output, overwrite=overwrite)
    m = load_map(ap_map)
    known = load_map(scans).fingerprints
    if not known:
        raise OsmAgModelError("has no fingerprint nodes", path=scans,
                              hint="give scans of known position (osmAG:node:type=fingerprint)")
    localizer = Localizer(m)
    known = in_frame(known, localizer.frame)  # the scans' file may have another root node
    with progress("calibrating", min(len(known), max_scans) * len(SLOPES), quiet=is_quiet()) as advance:
        try:
            cal = run(localizer, known, max_scans=max_scans, progress=advance)
        except ValueError as exc:
            raise OsmAgModelError(str(exc), path=scans, hint="check that the scans hear APs of the map") from None
    assert m.root is not None
    method = dict(m.root.tags).get(MODEL_PREFIX + "method", localizer.model.source)
    set_model(m.document, m.root, [*cal.apply(localizer.model).to_tags(), (MODEL_PREFIX + "method", method)])
    m.document.write(output, overwrite=overwrite)
    if format is OutputFormat.json:
        typer.echo(json.dumps({"map": str(ap_map), "scans": str(scans), "output": str(output),
                               "model": localizer.model.source, **cal.to_json()}, indent=2))
        return
    typer.echo(f"{scans}: {cal.scans} scans located on {ap_map} ({localizer.model.source} model)")
    typer.echo("  sigma_slope  mean error (m)")
    for slope, err in cal.mean_error_m.items():
        typer.echo(f"  {slope:<12g} {err:.2f}" + ("  <- chosen" if slope == cal.sigma_slope else ""))
    typer.echo(f"  fix_sigma_scale {cal.fix_sigma_scale:.3f} (63% of these fixes within sigma_m)")
    typer.echo(f"  stored both on the root node of {output}")
