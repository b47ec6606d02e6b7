"""``osmag-tool evaluate``: localize test scans whose true positions are known, and report errors."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from osmag_wifi_spec.defaults import (
    DEFAULT_BLOCKS,
    DEFAULT_K,
    DEFAULT_KNN_STYLE,
    TRACK_MAX_SPEED,
    WALK_MAX_GAP_S,
    KnnStyle,
)
from osmag_wifi_spec.defaults import EvalMethod as Method
from osmag_wifi_spec.tools.evaluate_plan import FINGERPRINT_METHODS, EvaluationPlan, PlanError
from osmag_wifi_spec.tools.options import Format, OutputFormat

if TYPE_CHECKING:
    from collections.abc import Sequence

    import numpy.typing as npt

    from osmag_wifi_spec.localization.calibrate import Calibration
    from osmag_wifi_spec.localization.evaluate import Evaluation, EvaluationReport, Locator
    from osmag_wifi_spec.localization.splits import IntArray
    from osmag_wifi_spec.model.osmag import OsmAgMap
    from osmag_wifi_spec.model.wifi import Fingerprint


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
        "knn: weighted-KNN fingerprinting on --fingerprints; horus: the likelihood of the scan under a Gaussian "
        "per BSSID and fingerprint (baselines).")] = Method.ap,
    fingerprints: Annotated[Path | None, typer.Option(
        "--fingerprints", help="Fingerprint database for --method knn or horus (fingerprint nodes with levels).",
        show_default=False, readable=False)] = None,
    k: Annotated[int, typer.Option("--k", min=1, help="Neighbours of --method knn and horus.")] = DEFAULT_K,
    knn_style: Annotated[KnnStyle | None, typer.Option(
        "--knn-style", help="Distance of --method knn: union (every BSSID of the database, unheard = -100 dBm), "
        "scan (the BSSIDs the scan heard), shared (those both heard, 20 dB for each unshared one), powed "
        "(Torres-Sospedra's powed RSSI, Sorensen distance), paper (the published code's KNN, 5 GHz only). "
        f"[default: {DEFAULT_KNN_STYLE.value}]", show_default=False)] = None,
    cv: Annotated[str | None, typer.Option(
        "--cv", help="Locate each fold with what the other folds teach. 'loo' leaves one out; a number K deals "
        "the scans into K random folds (seed 0); 'walks' holds out one walk at a time (a new walk after a "
        f"60 s gap in time_start_ns); 'blocks:K' holds out K spatial blocks (k-means on x, y, seed 0; "
        f"'blocks' is {DEFAULT_BLOCKS}). knn and horus, without --test: folds of --fingerprints. ap, with "
        "--test: the localizer's receiver offset and noise settings are calibrated (as by osmag-tool "
        "calibrate) on the test scans of the other folds.",
        show_default=False)] = None,
    track: Annotated[bool, typer.Option(
        "--track", help="ap: track the test scans as walks (sorted by time_start_ns, split at gaps over "
        "--max-gap) instead of locating each alone.")] = False,
    smooth: Annotated[bool, typer.Option(
        "--smooth", help="With --track: score the smoothed fixes (each given the whole walk).")] = False,
    max_gap: Annotated[float, typer.Option(
        "--max-gap", min=0.0,
        help="With --track: a new walk starts after a gap longer than this (s).")] = WALK_MAX_GAP_S,
    max_speed: Annotated[float, typer.Option(
        "--max-speed", min=0.01, help="With --track: top speed of the receiver (m/s).")] = TRACK_MAX_SPEED,
) -> None:
    """Localize every fingerprint of the test file from its readings alone, and compare with its position.

    The localizer never sees a test node's position or floor tag. Prints the
    statistics of the paper's Table I (metres, 2-D) and the floor accuracy.
    The JSON keys are the same for every method.
    """
    from osmag_wifi_spec.errors import CalibrationError, OsmAgModelError
    from osmag_wifi_spec.localization.evaluate import (
        EvaluationReport,
        evaluate_calibrated_cv,
        evaluate_fingerprints_cv,
    )
    from osmag_wifi_spec.localization.evaluate import evaluate as run
    from osmag_wifi_spec.localization.localizer import Localizer
    from osmag_wifi_spec.localization.radiomap import PrintMatcher
    from osmag_wifi_spec.tools.common import load_map, progress
    from osmag_wifi_spec.tools.runtime import is_quiet

    try:
        plan = _plan(method, map_file, test, fingerprints, cv, knn_style)
        style = knn_style or DEFAULT_KNN_STYLE
        if smooth and not track:
            raise PlanError("--smooth smooths tracks: give --track too", "--smooth")
        tests = load_map(test, needs="fingerprint", warn=False) if test is not None else None
        if tests is not None and not tests.fingerprints:
            raise OsmAgModelError("the test file has no fingerprint nodes", path=test,
                                  hint="give a file with osmAG:node:type=fingerprint nodes")
        locator, test_fps, model, source = _locator(plan, tests, map_file, fingerprints, k, style, test)
        if track:
            assert test is not None  # the plan tracks test scans only
            tracked, fold_cals, walks = _tracked(plan, locator, test, test_fps, smooth, max_gap, max_speed)
            report = EvaluationReport(plan.method, plan.cv, str(source), _track_name(test, plan), model, k, tracked,
                                      tuple(fold_cals), walks=walks, smoothed=smooth,
                                      setup=_setup(locator))
            _print(report, format)
            return
        calibrations: list[Calibration] = []
        result: Evaluation
        folds = None
        if tests is None:
            assert isinstance(locator, PrintMatcher) and plan.split is not None and fingerprints is not None
            plan.check_folds(len(locator), "fingerprints")
            labels = _fold_labels(plan, locator.radio.prints, locator.radio.xy, fingerprints)
            folds = int(labels.max()) + 1
            with progress("cross-validating", len(locator), quiet=is_quiet()) as advance:
                result = evaluate_fingerprints_cv(labels, locator, progress=advance)
            test_name = f"{fingerprints} ({plan.cv_name})"
        elif plan.split is not None:
            assert isinstance(locator, Localizer) and test is not None
            plan.check_folds(len(test_fps), "test scans")
            labels = _fold_labels(plan, test_fps, [(fp.x, fp.y) for fp in test_fps], test)
            folds = int(labels.max()) + 1
            with progress("calibrating: settings tried", None, quiet=is_quiet()) as advance:
                try:
                    result, calibrations = evaluate_calibrated_cv(labels, locator, test_fps, progress=advance)
                except CalibrationError as exc:
                    assert test is not None  # the plan calibrates on test scans only
                    exc.with_path(test).with_hint("give more test scans, or fewer folds")
                    raise
            test_name = f"{test} ({plan.cv_name}, calibrated on the other folds)"
        else:
            with progress("locating", len(test_fps), quiet=is_quiet()) as advance:
                result = run(locator, test_fps, progress=advance)
            test_name = str(test)
    except PlanError as exc:
        raise typer.BadParameter(exc.message, param_hint=exc.option) from None
    _warn_no_level(result, test or fingerprints)
    report = EvaluationReport(plan.method, plan.cv, str(source), test_name, model, k, result, tuple(calibrations),
                              knn_style=style if plan.method is Method.knn else None, folds=folds,
                              setup=_setup(locator))
    _print(report, format)


def _print(report: EvaluationReport, format: OutputFormat) -> None:
    import json

    if format is OutputFormat.json:
        typer.echo(json.dumps(report.to_json(), indent=2))
    else:
        typer.echo("\n".join(report.text_lines()))


def _setup(locator: object) -> str:
    """What a fix's time depends on, for the line that prints it."""
    from osmag_wifi_spec.localization.localizer import Localizer
    from osmag_wifi_spec.localization.radiomap import PrintMatcher
    from osmag_wifi_spec.words import plural

    if isinstance(locator, Localizer):
        return f"{plural(len(locator.aps), 'AP')}, candidates every {locator.grid_m:g} m, {locator.model.source} model"
    if isinstance(locator, PrintMatcher):
        return f"{plural(len(locator), 'fingerprint')} searched"
    return ""


def _track_name(test: Path, plan: EvaluationPlan) -> str:
    return f"{test} ({plan.cv_name}, calibrated on the other folds)" if plan.cv is not None else str(test)


def _tracked(plan: EvaluationPlan, locator: Locator, test: Path, test_fps: list[Fingerprint], smooth: bool,
             max_gap: float, max_speed: float) -> tuple[Evaluation, list[Calibration], int]:
    """Track the test scans as walks: the evaluation, the calibrations of --cv, and the number of walks."""
    from osmag_wifi_spec.errors import CalibrationError, InsufficientDataError
    from osmag_wifi_spec.localization.evaluate import evaluate_walks, evaluate_walks_cv
    from osmag_wifi_spec.localization.localizer import Localizer
    from osmag_wifi_spec.localization.walks import split_walks
    from osmag_wifi_spec.tools.common import progress
    from osmag_wifi_spec.tools.runtime import is_quiet

    if not isinstance(locator, Localizer):
        raise PlanError("--track works with --method ap", "--track")
    try:
        walks = split_walks(test_fps, max_gap)
    except InsufficientDataError as exc:
        hint = "give test scans with time_start_ns tags, or evaluate without --track"
        raise exc.with_path(test).with_hint(hint) from None
    calibrations: list[Calibration] = []
    if plan.split is not None:
        plan.check_folds(len(test_fps), "test scans")
        labels = _fold_labels(plan, test_fps, [(fp.x, fp.y) for fp in test_fps], test)
        with progress("calibrating: settings tried", None, quiet=is_quiet()) as advance:
            try:
                result, calibrations = evaluate_walks_cv(labels, locator, test_fps, walks, smooth=smooth,
                                                         max_speed=max_speed, progress=advance)
            except CalibrationError as exc:
                raise exc.with_path(test).with_hint("give more test scans, or fewer folds") from None
    else:
        with progress("tracking", len(test_fps), quiet=is_quiet()) as advance:
            result = evaluate_walks(locator, walks, smooth=smooth, max_speed=max_speed, progress=advance)
    return result, calibrations, len(walks)


def _fold_labels(plan: EvaluationPlan, prints: Sequence[Fingerprint], xy: npt.ArrayLike, path: Path) -> IntArray:
    """The fold of each print under the plan's split; a split the scans cannot make names ``path``."""
    from osmag_wifi_spec.errors import InsufficientDataError

    assert plan.split is not None
    try:
        return plan.split.labels(prints, xy)
    except InsufficientDataError as exc:
        raise exc.with_path(path) from None


def _plan(method: Method, map_file: Path | None, test: Path | None, fingerprints: Path | None,
          cv: str | None, knn_style: KnnStyle | None) -> EvaluationPlan:
    return EvaluationPlan(method, has_map=map_file is not None, has_test=test is not None,
                          has_fingerprints=fingerprints is not None, cv=cv, has_knn_style=knn_style is not None)


def _locator(plan: EvaluationPlan, tests: OsmAgMap | None, map_file: Path | None, fingerprints: Path | None,
             k: int, style: KnnStyle, test: Path | None = None) -> tuple[Locator, list[Fingerprint], str, Path]:
    """The locator of the plan's method, the test fingerprints in its frame, its model's name and its file."""
    from osmag_wifi_spec.errors import OsmAgModelError
    from osmag_wifi_spec.localization.baselines import CentroidLocator
    from osmag_wifi_spec.localization.horus import HorusLocator
    from osmag_wifi_spec.localization.knn import KnnLocator
    from osmag_wifi_spec.localization.localizer import Localizer, NoFixError
    from osmag_wifi_spec.model.wifi import in_frame
    from osmag_wifi_spec.tools.common import load_map, warn_about

    test_fps = tests.fingerprints if tests is not None else []
    if plan.method in FINGERPRINT_METHODS:
        assert fingerprints is not None
        db = load_map(fingerprints, needs="fingerprint", warn=False)
        if not db.fingerprints:
            raise OsmAgModelError("has no fingerprint nodes", path=fingerprints,
                                  hint="give a survey: a map with osmAG:node:type=fingerprint nodes")
        frame = (tests if tests is not None else db).require_frame()
        warn_about(tests, db)
        _warn_shared_prints(test_fps, db.fingerprints, test, fingerprints)
        try:
            locator = (KnnLocator(db.fingerprints, frame, k=k, style=style) if plan.method is Method.knn
                       else HorusLocator(db.fingerprints, frame, k=k))
            return locator, list(test_fps), "none", fingerprints
        except NoFixError as exc:
            raise OsmAgModelError(exc.message, path=fingerprints) from None
    assert map_file is not None
    ap_map = load_map(map_file, needs="AP", warn=False)
    localizer = Localizer(ap_map, warm=True)  # every AP gets predicted: take its geometry from the cache
    warn_about(tests, ap_map)
    test_fps = in_frame(test_fps, localizer.frame)  # the test file may have another root node
    if plan.method is Method.ap:
        return localizer, list(test_fps), localizer.model.source, map_file
    return CentroidLocator(localizer), list(test_fps), "none", map_file


def _warn_shared_prints(tests: Sequence[Fingerprint], prints: Sequence[Fingerprint], test: Path | None,
                        fingerprints: Path) -> None:
    """Warn when test scans are also prints of the database: the baseline then finds each one itself."""
    import logging

    def key(fp: Fingerprint) -> tuple[object, ...]:
        return (round(fp.x, 2), round(fp.y, 2), fp.level, tuple(sorted(zip(fp.bssids, fp.rssi.tolist(), strict=True))))

    known = {key(fp) for fp in prints}
    shared = sum(key(fp) in known for fp in tests)
    if shared:
        logging.getLogger(__name__).warning(
            "%s: %d of %d test scans are also prints of %s (same place and readings), so they locate themselves "
            "at 0 m: give test scans the database does not hold, or --cv without --test", test, shared,
            len(tests), fingerprints)


def _warn_no_level(result: Evaluation, name: Path | None) -> None:
    no_level = [p for p in result.points if p.level_true is None]
    if no_level:
        logging.getLogger(__name__).warning(
            "%s: %d test fingerprint(s) have no level tag within -999..999, such as node %s: the floor accuracy "
            "counts the others (osmag-tool validate lists them)", name, len(no_level), no_level[0].id)
