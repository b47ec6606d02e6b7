"""Every command's ``--format json`` output has the shape its schema in ``spec/schemas/output/`` describes."""

from __future__ import annotations

import json
from collections.abc import Iterator
from importlib import resources
from pathlib import Path
from typing import Any

import jsonschema
import pytest
import typer.main
from typer.testing import CliRunner

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.recording import export_recording
from osmag_wifi_spec.tools.main import app
from tests.surveykit import strip_fingerprints

OUTPUT = resources.files("osmag_wifi_spec.spec").joinpath("schemas/output")
#: Commands whose --format json prints a document (spec prints the tag schemas themselves).
NOT_A_REPORT = {"spec"}


def _schema_names() -> list[str]:
    return sorted(p.name.removesuffix(".schema.json") for p in OUTPUT.iterdir() if p.name.endswith(".schema.json"))


def _schema(name: str) -> dict[str, Any]:
    schema: dict[str, Any] = json.loads(OUTPUT.joinpath(f"{name}.schema.json").read_text("utf-8"))
    return schema


def _json_commands() -> set[str]:
    group = typer.main.get_command(app)
    return {name for name, cmd in group.commands.items()  # type: ignore[attr-defined]
            if any(p.name == "format" for p in cmd.params) and name not in NOT_A_REPORT}


def _subschemas(schema: Any, where: str = "#") -> Iterator[tuple[str, dict[str, Any]]]:
    if isinstance(schema, dict):
        yield where, schema
        for key, value in schema.items():
            if key in ("properties", "$defs", "patternProperties"):
                for name, sub in value.items():
                    yield from _subschemas(sub, f"{where}/{key}/{name}")
            elif key in ("items", "additionalProperties", "propertyNames") and isinstance(value, dict):
                yield from _subschemas(value, f"{where}/{key}")


def test_every_command_with_json_output_has_a_schema() -> None:
    # validate's GeoJSON has a schema of its own, beside validate's.
    assert {n.removesuffix("-geojson") for n in _schema_names()} == _json_commands()


@pytest.mark.parametrize("name", _schema_names())
def test_output_schemas_are_valid_2020_12_and_describe_every_field(name: str) -> None:
    schema = _schema(name)
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    assert schema["$id"].endswith(f"/output/{name}.schema.json")
    jsonschema.Draft202012Validator.check_schema(schema)
    command, geojson, _ = name.partition("-geojson")
    assert schema["title"] == f"{command} --format {'geojson' if geojson else 'json'}" and schema["description"]
    for where, sub in _subschemas(schema):
        for field, prop in sub.get("properties", {}).items():
            assert prop.get("description"), f"{name}: {where}/properties/{field} has no description"
        if sub.get("properties"):
            # Fixed shapes are closed, so that a renamed or new key fails here until the schema says it.
            assert sub.get("additionalProperties") is False, f"{name}: {where} is open"
        if where.count("/") == 2 and where.startswith("#/$defs/"):
            assert sub.get("title") and sub.get("description"), f"{name}: {where} needs a title and description"


@pytest.fixture(scope="module")
def chain(tmp_path_factory: pytest.TempPathFactory, samples: Path) -> dict[str, Path]:
    """A small simulated survey of the sample, its fitted model, its AP map and the true APs."""
    d = tmp_path_factory.mktemp("json-output")
    building = str(samples / "building.osm")
    steps = [
        ["simulate", building, "--aps", building, "-o", str(d / "survey.osm"), "--points", "80", "--seed", "3",
         "--truth-out", str(d / "truth.osm")],
        ["fit-model", str(d / "survey.osm"), "--aps", building, "-o", str(d / "fitted.osm")],
        ["localize-aps", str(d / "fitted.osm"), "-o", str(d / "apmap.osm")],
    ]
    for args in steps:
        result = CliRunner().invoke(app, args)
        assert result.exit_code == 0, (args[0], result.output)
    scans, poses = d / "scans.jsonl", d / "poses.csv"
    export_recording(OsmAgMap.from_document(read_osm(samples / "building.osm")), scans, poses)
    strip_fingerprints(samples / "building.osm", d / "bare.osm")
    return {name: d / f"{name}.osm" for name in ("survey", "fitted", "apmap", "truth", "bare")} | {
        "scans": scans, "poses": poses, "dir": d}


# (schema, arguments): {sample}, {invalid}, {out} and the chain's names are filled in.
CASES = [
    ("validate", ["validate", "{sample}", "{invalid}/duplicate_way.osm", "{invalid}/alias_key.osm"]),
    ("validate", ["validate", "{out}/missing.osm"]),
    ("validate-geojson", ["validate", "{sample}", "{invalid}/rssi_out_of_range.osm", "{invalid}/missing_parent.osm"]),
    ("info", ["info", "{sample}"]),
    ("info", ["info", "{bare}"]),
    ("normalize", ["normalize", "{invalid}/alias_key.osm", "-o", "{out}/normalized.osm"]),
    ("normalize", ["normalize", "{sample}", "-o", "{out}/normalized.osm"]),
    ("localize-scan", ["localize-scan", "{samples}/scan.json", "--map", "{sample}"]),
    ("localize-aps", ["localize-aps", "{fitted}", "-o", "{out}/aps.osm"]),
    ("localize-aps", ["localize-aps", "{fitted}", "-o", "{out}/aps.osm", "--truth", "{truth}"]),
    ("evaluate", ["evaluate", "--map", "{sample}", "--test", "{sample}"]),
    ("evaluate", ["evaluate", "--method", "centroid", "--map", "{sample}", "--test", "{sample}"]),
    ("evaluate", ["evaluate", "--method", "knn", "--fingerprints", "{sample}", "--test", "{survey}"]),
    ("evaluate", ["evaluate", "--method", "knn", "--fingerprints", "{sample}", "--cv", "loo"]),
    ("evaluate", ["evaluate", "--map", "{sample}", "--test", "{sample}", "--cv", "2"]),
    ("evaluate", ["evaluate", "--method", "horus", "--fingerprints", "{sample}", "--test", "{survey}"]),
    ("evaluate", ["evaluate", "--method", "knn", "--knn-style", "paper", "--fingerprints", "{sample}",
                  "--cv", "walks"]),
    ("evaluate", ["evaluate", "--method", "horus", "--fingerprints", "{sample}", "--cv", "blocks:3"]),
    ("evaluate", ["evaluate", "--map", "{sample}", "--test", "{sample}", "--track", "--cv", "2"]),
    ("fit-model", ["fit-model", "{survey}", "--aps", "{sample}", "-o", "{out}/fitted.osm"]),
    ("fit-model", ["fit-model", "{survey}", "-o", "{out}/self-calibrated.osm"]),
    ("calibrate", ["calibrate", "{sample}", "--scans", "{sample}", "-o", "{out}/calibrated.osm"]),
    ("compact", ["compact", "{apmap}", "-o", "{out}/compact.osm"]),
    ("import-fingerprints", ["import-fingerprints", "{bare}", "--scans", "{scans}", "--poses", "{poses}",
                             "-o", "{out}/imported.osm"]),
    ("import-fingerprints", ["import-fingerprints", "{bare}", "--scans", "{scans}", "--poses", "{poses}",
                             "-o", "{out}/imported.osm", "--align"]),
]


def _ids() -> list[str]:
    seen: dict[str, int] = {}
    out = []
    for name, _ in CASES:
        seen[name] = seen.get(name, 0) + 1
        out.append(f"{name}-{seen[name]}")
    return out


IDS = _ids()


@pytest.fixture(scope="module")
def outputs(chain: dict[str, Path], samples: Path) -> dict[str, Any]:
    """Each case's JSON document, by its id (each command runs once)."""
    names = {"sample": samples / "building.osm", "samples": samples, "invalid": samples / "invalid", **chain}
    documents = {}
    for case, (name, args) in zip(IDS, CASES, strict=True):
        out = chain["dir"] / case
        out.mkdir()
        filled = [a.format(**names, out=out) for a in args]
        result = CliRunner().invoke(app, [*filled, "--format", "geojson" if name.endswith("-geojson") else "json"])
        # validate exits 1 on errors and 2 on an unreadable file; its JSON is printed all the same.
        assert result.exit_code in ((0, 1, 2) if args[0] == "validate" else (0,)), (filled, result.output)
        documents[case] = json.loads(result.stdout)
        if name.endswith("-geojson"):
            assert documents[case]["features"], (filled, "no finding placed: the case shows nothing")
    return documents


@pytest.mark.parametrize(("case", "name"), [(case, name) for case, (name, _) in zip(IDS, CASES, strict=True)],
                         ids=IDS)
def test_json_output_validates_against_its_schema(case: str, name: str, outputs: dict[str, Any]) -> None:
    document = outputs[case]
    errors = [f"{'/'.join(map(str, e.absolute_path))}: {e.message}"
              for e in jsonschema.Draft202012Validator(_schema(name)).iter_errors(document)]
    assert not errors, errors


def test_every_schema_is_exercised() -> None:
    assert {name for name, _ in CASES} == set(_schema_names())


@pytest.mark.parametrize("case", ["info-1", "localize-scan-1"])
def test_a_key_the_schema_does_not_know_fails(case: str, outputs: dict[str, Any]) -> None:
    name, document = case.rsplit("-", 1)[0], outputs[case]
    validator = jsonschema.Draft202012Validator(_schema(name))
    key = next(iter(k for k in document if k not in ("file", "scan")))
    renamed = {("renamed_" + k if k == key else k): v for k, v in document.items()}
    assert validator.is_valid(document) and not validator.is_valid(renamed)


def test_optional_keys_appear_with_their_options(outputs: dict[str, Any]) -> None:
    # localize-aps: truth and truth_not_placed only with --truth; evaluate: calibrations only with ap --cv.
    assert "truth" not in outputs["localize-aps-1"]
    assert "calibrations" not in outputs["evaluate-1"] and "k" not in outputs["evaluate-1"]
    aps = outputs["localize-aps-2"]
    assert {"truth", "truth_not_placed"} <= set(aps) and set(aps["truth"]) == {"wall-aware", "plain"}
    assert outputs["evaluate-3"]["k"] == 3 and outputs["evaluate-3"]["cv"] is None
    assert outputs["evaluate-4"]["cv"] == "loo"
    evaluated = outputs["evaluate-5"]
    assert evaluated["cv"] == "2" and len(evaluated["calibrations"]) == 2
    assert "mode" not in evaluated and "walks" not in evaluated
    tracked = outputs["evaluate-9"]
    assert tracked["mode"] == "track" and tracked["walks"] >= 1 and len(tracked["calibrations"]) == 2
    broken = {k: v for k, v in aps.items() if k != "truth_not_placed"}
    assert not jsonschema.Draft202012Validator(_schema("localize-aps")).is_valid(broken)
