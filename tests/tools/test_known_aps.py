"""Known APs live in the map: fit-model --aps and localize-aps --known take the surveyed ones."""

from __future__ import annotations

from pathlib import Path

from typer.testing import CliRunner

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.wifi_edit import surveyed_access_points
from osmag_wifi_spec.tools.main import app


def _marked(samples: Path, path: Path, sources: list[str | None]) -> Path:
    """The sample building with its three APs tagged osmAG:WiFi:AP:source as given (None: no tag)."""
    doc = read_osm(samples / "building.osm")
    aps = [n for n in doc.elements("node") if n.get("osmAG:node:type") == "AP"]
    assert len(aps) == len(sources) == 3
    for ap, source in zip(aps, sources, strict=True):
        ap.replace_tags([(k, v) for k, v in ap.tags if k != "osmAG:WiFi:AP:source"]
                        + ([("osmAG:WiFi:AP:source", source)] if source else []))
    doc.write(path, overwrite=True)
    return path


def test_the_surveyed_aps_of_a_map_are_its_known_ones(samples: Path, tmp_path: Path) -> None:
    def known(sources: list[str | None]) -> tuple[int, bool]:
        found = surveyed_access_points(OsmAgMap.from_document(read_osm(_marked(samples, tmp_path / "k.osm",
                                                                                  sources))))
        return len(found.aps), found.marked

    assert known(["surveyed", "estimated", None]) == (1, True)
    assert known([None, None, "estimated"]) == (2, False)  # a file of known APs cut out by hand
    assert known(["estimated"] * 3) == (0, False)  # computed positions are no known ones


def test_localize_aps_keeps_the_surveyed_aps_and_compares_the_others(samples: Path, tmp_path: Path,
                                                                     runner: CliRunner) -> None:
    survey = _marked(samples, tmp_path / "survey.osm", ["estimated"] * 3)
    known = _marked(samples, tmp_path / "known.osm", ["surveyed", "estimated", "estimated"])
    out = tmp_path / "out.osm"
    result = runner.invoke(app, ["localize-aps", str(survey), "-o", str(out), "--known", str(known),
                                 "--truth", str(samples / "building.osm")])
    assert result.exit_code == 0, result.output
    assert f"  known APs: {known}: 1 of 3 AP nodes surveyed" in result.stdout
    assert "2 APs placed" in result.stdout and "1 known kept" in result.stdout
    assert "against the truth: 2 of 2 true APs placed (1 known AP left out, not placed again)" in result.stdout
    assert "not placed:" not in result.stdout


def test_a_map_of_estimated_aps_has_no_known_ones(samples: Path, tmp_path: Path, runner: CliRunner) -> None:
    estimated = _marked(samples, tmp_path / "est.osm", ["estimated"] * 3)
    result = runner.invoke(app, ["fit-model", str(samples / "building.osm"), "--aps", str(estimated), "-o",
                                 str(tmp_path / "fitted.osm")])
    assert result.exit_code == 2
    assert "has no AP of known position (0 AP nodes taken as known" in result.stderr
    assert not (tmp_path / "fitted.osm").exists()


def test_fit_model_says_how_many_known_aps_it_found(samples: Path, tmp_path: Path, runner: CliRunner) -> None:
    result = runner.invoke(app, ["-v", "fit-model", str(samples / "building.osm"), "--aps",
                                 str(samples / "building.osm"), "-o", str(tmp_path / "fitted.osm")])
    assert result.exit_code == 0, result.output
    assert "INFO: " in result.stderr and "3 of 3 AP nodes surveyed" in result.stderr
    assert "links to 3 known APs" in result.stdout


def test_a_true_ap_two_estimates_match_counts_once() -> None:
    from osmag_wifi_spec.defaults import Method
    from osmag_wifi_spec.localization.ap_report import TruthComparison
    from osmag_wifi_spec.localization.evaluate import Evaluation, PointResult

    # 48 true APs; one radio's BSSIDs split into two groups, both placed and matched to AP 7.
    points = [PointResult(i, 2.0, 1, 1, 3.0) for i in range(48)] + [PointResult(7, 9.0, 1, 1, 3.0)]
    comparison = TruthComparison(Method.wall_aware, 48, {"wall-aware": Evaluation(points)}, [])
    first = comparison.text_lines()[0]
    assert first == "  against the truth: 48 of 48 true APs placed (1 more estimate matched a true AP already placed)"
