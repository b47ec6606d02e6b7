"""Schemas: they load as package data (also from a wheel), match the key table, and the
fast validator always agrees with jsonschema."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import jsonschema
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import osmag_wifi_spec
from osmag_wifi_spec.model.wifi import MAX_LEVEL, parse_level
from osmag_wifi_spec.spec import SCHEMA_NAMES, key_table, load_schema, tag_schema
from osmag_wifi_spec.spec.keys import raw_spec
from osmag_wifi_spec.spec.render import render_markdown
from tests.conftest import ROOT


@pytest.mark.parametrize("name", SCHEMA_NAMES)
def test_schemas_are_valid_2020_12(name: str) -> None:
    schema = load_schema(name)
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    jsonschema.Draft202012Validator.check_schema(schema)


def _covers(schema: dict, template: str) -> bool:
    import re

    sample = (template.replace("<i>", "7").replace("<k>", "0").replace("<band>", "6G").replace("<param>", "RSSI0")
              .replace("<setting>", "wall_spread"))
    if sample in schema.get("properties", {}):
        return True
    return any(re.search(p, sample) for p in schema.get("patternProperties", {}))


@pytest.mark.parametrize(("obj", "schema"), [("fingerprint", "fingerprint-node"), ("AP", "ap-node"),
                                             ("root", "root-node")])
def test_key_table_and_schema_agree(obj: str, schema: str) -> None:
    s = load_schema(schema)
    rows = [r for r in raw_spec()["keys"] if obj in r["objects"]]
    for row in rows:
        assert _covers(s, row["key"]), f"{row['key']} is in keys.json but not in {schema}"
    templates = {r["key"] for r in rows} | {"name"}
    for prop in s.get("properties", {}):
        spec = key_table().resolve(prop).spec
        assert prop == "name" or (spec is not None and spec.key in templates), (
            f"{prop} is in {schema} but not in keys.json"
        )
    required = {r["key"] for r in rows if r.get("required")}
    assert set(s.get("required", [])) <= required | {"name"}


def test_spec_page_is_generated_from_the_data() -> None:
    page = (ROOT / "docs" / "spec.md").read_text(encoding="utf-8")
    assert page == render_markdown(), "docs/spec.md is stale: run `osmag-tool spec > docs/spec.md`"


_mac = st.from_regex(r"\A[0-9A-Fa-f]{2}(:[0-9A-Fa-f]{2}){5}\Z") | st.text(max_size=8)
_num = st.from_regex(r"\A-?[0-9]{1,3}(\.[0-9])?\Z") | st.text(max_size=5)
_keys = st.sampled_from([
    "osmAG:node:type", "osmAG:WiFi:Fingerprint:Floor", "osmAG:WiFi:AP:level", "osmAG:WiFi:Yaw",
    "osmAG:WiFi:BSSID:3", "osmAG:WiFi:RSSI:3", "osmAG:WiFi:Freq:3", "osmAG:WiFi:BSSID:5G:0",
    "osmAG:WiFi:AP:source", "osmAG:WiFi:AP:sigma_m", "name", "osmAG:WiFi:model:n",
    "osmAG:WiFi:model:5G:RSSI0", "osmAG:WiFi:spec_version", "note",
])
_values = st.sampled_from(["fingerprint", "AP", "root", "surveyed", "2", "-3", "x", ""]) | _mac | _num


@settings(max_examples=400, deadline=None)
@given(tags=st.dictionaries(_keys, _values, max_size=8), name=st.sampled_from(["fingerprint-node", "ap-node",
                                                                               "root-node"]))
def test_fast_validator_agrees_with_jsonschema(tags: dict[str, str], name: str) -> None:
    reference = jsonschema.Draft202012Validator(load_schema(name))
    ts = tag_schema(name)
    assert ts.is_valid(tags) == reference.is_valid(tags)
    assert bool(ts.violations(tags)) == (not reference.is_valid(tags))


def test_schemas_load_from_an_installed_wheel(wheel: Path, tmp_path: Path) -> None:
    assert wheel.name.startswith(f"osmag_wifi-{osmag_wifi_spec.__version__}-"), "one version: the package's"
    names = zipfile.ZipFile(wheel).namelist()
    assert "osmag_wifi_spec/spec/schemas/scan.schema.json" in names
    assert "osmag_wifi_spec/spec/schemas/output/validate.schema.json" in names
    assert "osmag_wifi_spec/spec/keys.json" in names
    target = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(target), str(wheel)],
                   check=True, capture_output=True)
    code = (
        "import json, osmag_wifi_spec.spec as s, osmag_wifi_spec.spec.keys as k;"
        "print(json.dumps([s.__file__, sorted(s.load_schema('fingerprint-node')['required']), k.spec_version()]))"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, check=True, capture_output=True, text=True,
                         env={**os.environ, "PYTHONPATH": str(target)})
    where, required, version = json.loads(out.stdout)
    assert where.startswith(str(target)), "imported from the wheel, not the source tree"
    assert required == ["osmAG:WiFi:Fingerprint:Floor", "osmAG:node:type"]
    assert version == raw_spec()["spec_version"]


@pytest.mark.parametrize("schema", ["ap-node", "fingerprint-node", "fix-node"])
def test_the_schemas_level_is_the_models_level(schema: str) -> None:
    # The bound is written in the schemas and in model.wifi.MAX_LEVEL: they must not drift apart.
    pattern = re.compile(load_schema(schema)["$defs"]["level"]["pattern"])
    for value in range(-MAX_LEVEL - 2, MAX_LEVEL + 3):
        for text in (str(value), str(value).replace("-", "-0") if value < 0 else f"0{value}"):
            assert (pattern.search(text) is not None) == (parse_level(text) is not None), text
