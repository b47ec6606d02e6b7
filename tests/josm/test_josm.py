"""Every kind of file the project writes loads in real JOSM and gains no JOSM error."""

from __future__ import annotations

from pathlib import Path

import pytest

from osmag_wifi_spec.io.osm_reader import read_osm
from tests import josm
from tests.conftest import REAL_DATA, REAL_FILES, SAMPLES

pytestmark = [pytest.mark.josm]


def _edited_copy(src: Path, dst: Path) -> Path:
    """What our tools do to a map: add an AP node with spec tags, edit one way's tag."""
    doc = read_osm(src)
    ref = next(doc.elements("node"))
    doc.add("node", [("osmAG:node:type", "AP"), ("osmAG:WiFi:AP:level", "1"),
                     ("osmAG:WiFi:BSSID:5G:0", "02:5a:00:00:09:10"), ("osmAG:WiFi:BSSID:2G4:0", "02:5a:00:00:09:20"),
                     ("osmAG:WiFi:AP:sigma_m", "1.5"), ("osmAG:WiFi:AP:evidence", "12")],
            lat=float(ref.attrs["lat"]) + 1e-5, lon=float(ref.attrs["lon"]))
    next(doc.elements("way")).set_tag("note", "checked by osmag-wifi")
    doc.write(dst)
    return dst


def _command_outputs(tmp_path: Path) -> list[Path]:
    from typer.testing import CliRunner

    from osmag_wifi_spec.tools.main import app

    fix = tmp_path / "fix.osm"
    result = CliRunner().invoke(app, ["localize-scan", str(SAMPLES / "scan.json"), "--map",
                                      str(SAMPLES / "building.osm"), "--osm", str(fix)])
    assert result.exit_code == 0, result.output
    return [fix, _findings_layer(tmp_path)]


def _findings_layer(tmp_path: Path) -> Path:
    """validate --format geojson of a map with many findings, stacked levels and APs with several each."""
    from typer.testing import CliRunner

    from osmag_wifi_spec.tools.main import app

    real = REAL_DATA / "AP_MAP.osm"
    maps = [real] if real.is_file() else sorted((SAMPLES / "invalid").glob("*.osm"))
    out = tmp_path / "findings.geojson"
    result = CliRunner().invoke(app, ["validate", *map(str, maps), "-f", "geojson", "-o", str(out)])
    assert result.exit_code in (1, 2), result.output  # findings (and, among the samples, unreadable files)
    assert out.stat().st_size > 1000
    return out


def _offline_outputs(tmp_path: Path) -> list[tuple[Path, Path]]:
    """(input, output) of simulate, fit-model, localize-aps, calibrate and compact on the sample."""
    from typer.testing import CliRunner

    from osmag_wifi_spec.tools.main import app

    building = SAMPLES / "building.osm"
    survey, fitted, apmap = tmp_path / "survey.osm", tmp_path / "fitted.osm", tmp_path / "apmap.osm"
    for args in (["simulate", str(building), "--aps", str(building), "-o", str(survey), "--points", "100"],
                 ["fit-model", str(survey), "--aps", str(building), "-o", str(fitted)],
                 ["localize-aps", str(fitted), "-o", str(apmap)],
                 ["calibrate", str(apmap), "--scans", str(survey), "-o", str(tmp_path / "calibrated.osm")],
                 ["compact", str(apmap), "-o", str(tmp_path / "compact.osm")]):
        result = CliRunner().invoke(app, args)
        assert result.exit_code == 0, result.output
    return [(building, survey), (survey, fitted), (fitted, apmap), (apmap, tmp_path / "calibrated.osm"),
            (apmap, tmp_path / "compact.osm")]


def _import_output(tmp_path: Path) -> tuple[Path, Path]:
    """(input, output) of import-fingerprints: the sample's fingerprints exported as a survey, imported back."""
    from typer.testing import CliRunner

    from osmag_wifi_spec.model.osmag import OsmAgMap
    from osmag_wifi_spec.model.recording import export_recording
    from osmag_wifi_spec.tools.main import app
    from tests.surveykit import strip_fingerprints

    scans, poses = tmp_path / "survey.jsonl", tmp_path / "poses.csv"
    export_recording(OsmAgMap.from_document(read_osm(SAMPLES / "building.osm")), scans, poses)
    bare, imported = strip_fingerprints(SAMPLES / "building.osm", tmp_path / "bare.osm"), tmp_path / "imported.osm"
    result = CliRunner().invoke(app, ["import-fingerprints", str(bare), "--scans", str(scans), "--poses", str(poses),
                                      "-o", str(imported)])
    assert result.exit_code == 0, result.output
    return bare, imported


def _normalized_real(tmp_path: Path) -> list[tuple[Path, Path]]:
    """(input, output) of normalize on each real file (the AP map has upper-case and repeated BSSIDs)."""
    from typer.testing import CliRunner

    from osmag_wifi_spec.tools.main import app

    pairs = []
    for name in REAL_FILES:
        out = tmp_path / f"normalized-{name}"
        result = CliRunner().invoke(app, ["normalize", str(REAL_DATA / name), "-o", str(out)])
        assert result.exit_code == 0, result.output
        pairs.append((REAL_DATA / name, out))
    return pairs


def _real_ap_map(tmp_path: Path) -> tuple[Path, Path]:
    """(input, output) of localize-aps on the published survey, where 3 APs are estimated on a wall's corner."""
    from typer.testing import CliRunner

    from osmag_wifi_spec.tools.main import app

    survey, out = REAL_DATA / "FingerprintedAreas.osm", tmp_path / "real-apmap.osm"
    result = CliRunner().invoke(app, ["localize-aps", str(survey), "-o", str(out)])
    assert result.exit_code == 0, result.output
    return survey, out


def test_written_files_load_in_josm_without_new_errors(josm_installed: None, tmp_path: Path) -> None:
    files = {"building": SAMPLES / "building.osm"}
    pairs = []
    if all((REAL_DATA / f).is_file() for f in REAL_FILES):
        for name in REAL_FILES:
            pairs.append((REAL_DATA / name, _edited_copy(REAL_DATA / name, tmp_path / name)))
        pairs += _normalized_real(tmp_path)
        pairs.append(_real_ap_map(tmp_path))
    edited_sample = _edited_copy(SAMPLES / "building.osm", tmp_path / "building-edited.osm")
    pairs.append((SAMPLES / "building.osm", edited_sample))
    pairs += _offline_outputs(tmp_path)
    pairs.append(_import_output(tmp_path))
    # Files our commands create from scratch must load with no JOSM error at all.
    created = _command_outputs(tmp_path)
    # A file JOSM does flag, to show the harness sees errors at all.
    known_bad = SAMPLES / "invalid" / "duplicate_way.osm"
    paths = [files["building"], known_bad, *created, *[p for pair in pairs for p in pair]]
    results = josm.validate(list(dict.fromkeys(paths)), tmp_path)
    assert all(r.loaded for r in results.values()), {str(p): r.loaded for p, r in results.items()}
    assert results[SAMPLES / "building.osm"].errors == {}, results[SAMPLES / "building.osm"].errors
    assert results[known_bad].errors["Errors: Duplicated ways"] == 1
    for path in created:
        assert results[path].errors == {}, (path.name, results[path].errors)
        # One point per spot: JOSM would merge points at one position, joining their tags.
        assert results[path].findings["Warnings: Nodes at same position"] == 0, path.name
    for before, after in pairs:
        new = results[after].new_errors_over(results[before])
        assert not new, f"{after.name}: JOSM errors not in the input: {dict(new)}"
        uncommon = results[after].findings["Warnings: key with uncommon character"]
        if after.name.startswith("normalized-"):
            # The dotted keys JOSM warns of are the deprecated band flags, which normalize removes.
            assert uncommon == 0, after.name
        else:
            assert uncommon == results[before].findings["Warnings: key with uncommon character"]
        # No node we write shares a position with another: a mapper could merge them.
        same = "Warnings: Nodes at same position"
        assert results[after].findings[same] <= results[before].findings[same], (after.name, same)
