"""``osmag-tool evaluate``: localize test scans whose true positions are known, and report errors."""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer

from osmag_wifi_spec.tools.options import Format, OutputFormat


class Method(StrEnum):
    """Localization methods ``evaluate`` can compare."""

    ap = "ap"
    centroid = "centroid"


def evaluate(
    map_file: Annotated[Path, typer.Option("--map", "-m", help="AP map: an osmAG map with AP nodes.",
                                           show_default=False, readable=False)],
    test: Annotated[Path, typer.Option("--test", "-t", help="Test scans: fingerprint nodes whose positions "
                                                            "are the truth.", show_default=False, readable=False)],
    format: Format = OutputFormat.text,
    method: Annotated[Method, typer.Option(
        "--method", help="ap: the AP-map localizer; centroid: power-weighted centroid of the 3 strongest APs "
        "(a baseline).")] = Method.ap,
) -> None:
    """Localize every fingerprint of the test file from its readings alone, and compare with its position.

    The localizer never sees a test node's position or floor tag. Prints the
    statistics of the paper's Table I (metres, 2-D) and the floor accuracy.
    """
    import json

    from osmag_wifi_spec.errors import OsmAgModelError
    from osmag_wifi_spec.localization.baselines import CentroidLocator
    from osmag_wifi_spec.localization.evaluate import evaluate as run
    from osmag_wifi_spec.localization.localizer import Localizer
    from osmag_wifi_spec.tools.common import load_map, progress
    from osmag_wifi_spec.tools.main import is_quiet

    localizer = Localizer(load_map(map_file))
    tests = load_map(test)
    if not tests.fingerprints:
        raise OsmAgModelError("the test file has no fingerprint nodes", path=test,
                              hint="give a file with osmAG:node:type=fingerprint nodes")
    locator = localizer if method is Method.ap else CentroidLocator(localizer)
    with progress("locating", len(tests.fingerprints), quiet=is_quiet()) as advance:
        result = run(locator, tests.fingerprints, progress=advance)
    m = result.metrics()
    if format is OutputFormat.json:
        typer.echo(json.dumps({"method": method.value, "map": str(map_file), "test": str(test),
                               "model": localizer.model.source if method is Method.ap else "none",
                               **m, "points": [p.to_json() for p in result.points]}, indent=2))
        return
    typer.echo(f"{test} on {map_file} ({method.value}): {m['n']} scans, {m['failed']} failed")
    typer.echo("  mean    std     RMSE    median  p95     max     (m)   floor    within sigma")
    cols = [m[k] for k in ("mean_m", "std_m", "rmse_m", "median_m", "p95_m", "max_m")]
    typer.echo("  " + "".join(f"{c:<8.2f}" if c is not None else "-       " for c in cols)
               + "      " + _percent(m["floor_accuracy"], 1).ljust(9) + _percent(m["within_sigma"], 0))
    if m["latency_ms_median"] is not None:
        typer.echo(f"  median time per fix {m['latency_ms_median']:.2f} ms")


def _percent(value: float | None, digits: int) -> str:
    return "-" if value is None else f"{value:.{digits}%}"
