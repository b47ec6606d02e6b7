"""``osmag-tool evaluate``: localize test scans whose true positions are known, and report errors."""

from __future__ import annotations

import logging
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from osmag_wifi_spec.localization.knn import DEFAULT_K
from osmag_wifi_spec.localization.localizer import NoFixError
from osmag_wifi_spec.tools.options import Format, OutputFormat

if TYPE_CHECKING:
    from osmag_wifi_spec.localization.calibrate import Calibration


class Method(StrEnum):
    """Localization methods ``evaluate`` can compare."""

    ap = "ap"
    centroid = "centroid"
    knn = "knn"


def evaluate(
    map_file: Annotated[Path | None, typer.Option(
        "--map", "-m", help="AP map: an osmAG map with AP nodes (methods ap and centroid).",
        show_default=False, readable=False)] = None,
    test: Annotated[Path | None, typer.Option(
        "--test", "-t", help="Test scans: fingerprint nodes whose positions are the truth.",
        show_default=False, readable=False)] = None,
    format: Format = OutputFormat.text,
    method: Annotated[Method, typer.Option(
        "--method", help="ap: the AP-map localizer; centroid: power-weighted centroid of the 3 strongest APs; "
        "knn: weighted-KNN fingerprinting on --fingerprints (baselines).")] = Method.ap,
    fingerprints: Annotated[Path | None, typer.Option(
        "--fingerprints", help="Fingerprint database for --method knn (fingerprint nodes with levels).",
        show_default=False, readable=False)] = None,
    k: Annotated[int, typer.Option("--k", min=1, help="Neighbours of --method knn.")] = DEFAULT_K,
    cv: Annotated[str | None, typer.Option(
        "--cv", help="Locate each fold with what the other folds teach. 'loo' leaves one out; a number K deals "
        "the scans into K random folds (seed 0). knn, without --test: folds of --fingerprints. ap, with --test: "
        "the localizer's receiver offset and noise settings are calibrated (as by osmag-tool calibrate) on the "
        "test scans of the other folds.",
        show_default=False)] = None,
) -> None:
    """Localize every fingerprint of the test file from its readings alone, and compare with its position.

    The localizer never sees a test node's position or floor tag. Prints the
    statistics of the paper's Table I (metres, 2-D) and the floor accuracy.
    The JSON keys are the same for every method.
    """
    import json

    from osmag_wifi_spec.errors import CalibrationError, OsmAgModelError
    from osmag_wifi_spec.localization.baselines import CentroidLocator
    from osmag_wifi_spec.localization.calibrate import cross_validate
    from osmag_wifi_spec.localization.evaluate import Evaluation, Locator
    from osmag_wifi_spec.localization.evaluate import evaluate as run
    from osmag_wifi_spec.localization.knn import KnnLocator
    from osmag_wifi_spec.localization.localizer import Localizer
    from osmag_wifi_spec.model.wifi import in_frame
    from osmag_wifi_spec.tools.common import load_map, progress, warn_about
    from osmag_wifi_spec.tools.main import is_quiet

    folds = _folds(cv, method)
    if method is Method.knn and fingerprints is None:
        raise typer.BadParameter("--method knn needs --fingerprints DB.osm", param_hint="--fingerprints")
    if method is not Method.knn and fingerprints is not None:
        raise typer.BadParameter("only --method knn uses a fingerprint database", param_hint="--fingerprints")
    if method is not Method.knn and map_file is None:
        raise typer.BadParameter(f"--method {method.value} needs --map AP_MAP.osm", param_hint="--map")
    if cv is not None and test is not None and method is Method.knn:
        raise typer.BadParameter("knn: give --test or --cv, not both", param_hint="--cv")
    if cv is not None and test is None and method is Method.ap:
        raise typer.BadParameter("--cv with --method ap needs --test TEST.osm to calibrate on", param_hint="--test")
    if cv is None and test is None:
        raise typer.BadParameter("give --test TEST.osm" + (" (or --cv loo)" if method is Method.knn else ""),
                                 param_hint="--test")
    tests = load_map(test, needs="fingerprint", warn=False) if test is not None else None
    if tests is not None and not tests.fingerprints:
        raise OsmAgModelError("the test file has no fingerprint nodes", path=test,
                              hint="give a file with osmAG:node:type=fingerprint nodes")
    test_fps = tests.fingerprints if tests is not None else []
    calibrations: list[Calibration] = []
    model = "none"
    locator: Locator
    if method is Method.knn:
        assert fingerprints is not None
        db = load_map(fingerprints, needs="fingerprint", warn=False)
        if not db.fingerprints:
            raise OsmAgModelError("has no fingerprint nodes", path=fingerprints,
                                  hint="give a survey: a map with osmAG:node:type=fingerprint nodes")
        frame = (tests if tests is not None else db).require_frame()
        warn_about(tests, db)
        try:
            locator = KnnLocator(db.fingerprints, frame, k=k)
        except NoFixError as exc:
            raise OsmAgModelError(exc.message, path=fingerprints) from None
        source = fingerprints
    else:
        assert map_file is not None
        ap_map = load_map(map_file, needs="AP", warn=False)
        localizer = Localizer(ap_map)
        warn_about(tests, ap_map)
        locator = localizer if method is Method.ap else CentroidLocator(localizer)
        test_fps = in_frame(test_fps, localizer.frame)  # the test file may have another root node
        model = localizer.model.source if method is Method.ap else "none"
        source = map_file
    result: Evaluation
    if tests is None:
        assert isinstance(locator, KnnLocator)
        if folds is not None and not 2 <= folds <= len(locator):
            raise typer.BadParameter(f"{folds} folds for {len(locator)} fingerprints: give 2 to {len(locator)}",
                                     param_hint="--cv")
        with progress("cross-validating", len(locator), quiet=is_quiet()) as advance:
            result = locator.cross_validate(folds, progress=advance)
        test_name = f"{fingerprints} ({_cv_name(folds)})"
    elif cv is not None:
        assert isinstance(locator, Localizer) and test is not None
        n = len(test_fps)
        if folds is not None and not 2 <= folds <= n:
            raise typer.BadParameter(f"{folds} folds for {n} test scans: give 2 to {n}", param_hint="--cv")
        with progress("calibrating: settings tried", None, quiet=is_quiet()) as advance:
            try:
                result, calibrations = cross_validate(locator, test_fps, folds, progress=advance)
            except CalibrationError as exc:
                exc.with_path(test).with_hint("give more test scans, or fewer folds")
                raise
        test_name = f"{test} ({_cv_name(folds)}, calibrated on the other folds)"
    else:
        with progress("locating", len(test_fps), quiet=is_quiet()) as advance:
            result = run(locator, test_fps, progress=advance)
        test_name = str(test)
    m = result.metrics()
    no_level = sum(p.level_true is None for p in result.points)
    if no_level:
        logging.getLogger(__name__).warning(
            "%s: %d test fingerprint(s) have no level tag within -999..999, such as node %s: the floor accuracy "
            "counts the others (osmag-tool validate lists them)", test or fingerprints, no_level,
            next(p.id for p in result.points if p.level_true is None))
    if format is OutputFormat.json:
        extra: dict[str, object] = {"k": k, "cv": cv} if method is Method.knn else {}
        if calibrations:
            extra = {"cv": cv, "calibrations": [c.to_json() for c in calibrations]}
        typer.echo(json.dumps({"method": method.value, "map": str(source), "test": test_name, "model": model,
                               **extra, **m, "points": [p.to_json() for p in result.points]}, indent=2))
        return
    detail = f"knn, k={k}" if method is Method.knn else method.value
    typer.echo(f"{test_name} on {source} ({detail}): {m['n']} scans, {m['failed']} failed")
    typer.echo("  mean    std     RMSE    median  p95     max     (m)   floor    within sigma")
    cols = [m[k] for k in ("mean_m", "std_m", "rmse_m", "median_m", "p95_m", "max_m")]
    typer.echo("  " + "".join(f"{c:<8.2f}" if c is not None else "-       " for c in cols)
               + "      " + _percent(m["floor_accuracy"], 1).ljust(9) + _percent(m["within_sigma"], 0))
    if m["latency_ms_median"] is not None:
        typer.echo(f"  median time per fix {m['latency_ms_median']:.2f} ms")
    if calibrations:
        typer.echo("  calibrated per fold: " + "; ".join(
            f"{name} {_span([getattr(c, name) for c in calibrations])}"
            for name in ("rx_offset", "sigma_slope", "fix_sigma_scale")))


def _span(values: list[float]) -> str:
    lo, hi = round(min(values), 2), round(max(values), 2)
    return f"{lo:g}" if lo == hi else f"{lo:g}..{hi:g}"


def _cv_name(folds: int | None) -> str:
    return "leave-one-out" if folds is None else f"{folds}-fold"


def _folds(cv: str | None, method: Method) -> int | None:
    """None for leave-one-out (or no --cv), else the number of folds."""
    if cv is None:
        return None
    if method is Method.centroid:
        raise typer.BadParameter("--cv works with --method ap or knn (the centroid learns nothing)",
                                 param_hint="--cv")
    if cv.strip().lower() == "loo":
        return None
    try:
        return int(cv)
    except ValueError:
        raise typer.BadParameter(f"{cv!r}: give loo or a number of folds such as 5", param_hint="--cv") from None


def _percent(value: float | None, digits: int) -> str:
    return "-" if value is None else f"{value:.{digits}%}"
