"""The shipped samples: the building is clean, each defective copy fails as documented."""

from __future__ import annotations

import importlib.util
import json
import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.tools.main import app
from osmag_wifi_spec.validators import validate_path
from tests.conftest import SAMPLES

EXPECTED: dict[str, dict[str, str]] = json.loads((SAMPLES / "invalid" / "EXPECTED.json").read_text())


def test_building_has_no_findings(samples: Path) -> None:
    report = validate_path(samples / "building.osm")
    assert report.findings == []
    assert report.counts["fingerprints"] == 34 and report.counts["access_points"] == 3


def test_every_invalid_file_is_listed(samples: Path) -> None:
    assert sorted(p.name for p in (samples / "invalid").glob("*.osm")) == sorted(EXPECTED)


@pytest.mark.parametrize("name", sorted(n for n, e in EXPECTED.items() if "code" in e))
def test_invalid_sample_fails_with_its_finding(name: str, runner: CliRunner) -> None:
    path = SAMPLES / "invalid" / name
    want = EXPECTED[name]
    report = validate_path(path)
    assert want["code"] in report.codes()
    plain = runner.invoke(app, ["validate", str(path)])
    strict = runner.invoke(app, ["validate", "--strict", str(path)])
    assert strict.exit_code == 1, strict.output
    assert plain.exit_code == (1 if want["severity"] == "error" else 0), plain.output
    assert want["code"] in plain.output


@pytest.mark.parametrize("name", sorted(n for n, e in EXPECTED.items() if "error" in e))
def test_unreadable_sample_exits_2_with_one_line(name: str, runner: CliRunner) -> None:
    path = SAMPLES / "invalid" / name
    result = runner.invoke(app, ["validate", str(path)])
    assert result.exit_code == 2
    errors = [line for line in result.stderr.splitlines() if line.startswith("Error:")]
    assert len(errors) == 1 and EXPECTED[name]["error"] in errors[0] and str(path) in errors[0]
    assert "Traceback" not in result.output + result.stderr


def test_generator_reproduces_the_shipped_files(tmp_path: Path) -> None:
    spec = importlib.util.spec_from_file_location("make_samples", SAMPLES / "make_samples.py")
    assert spec and spec.loader
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    module.main(tmp_path)
    for shipped in [SAMPLES / "building.osm", *sorted((SAMPLES / "invalid").iterdir())]:
        made = tmp_path / shipped.relative_to(SAMPLES)
        assert made.read_bytes() == shipped.read_bytes(), f"{shipped} is stale: run samples/make_samples.py"


def test_findings_do_not_depend_on_how_many_readings_are_checked_at_once(samples: Path, tmp_path: Path,
                                                                         runner: CliRunner, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    # validate checks RSSI and channels, and info counts BSSIDs per band, a block of fingerprints at a time.
    text = (samples / "building.osm").read_text()
    text = re.sub(r"(RSSI:1' v=')-4", r"\g<1>1", text)  # out of range, in some fingerprints
    text = re.sub(r"(RSSI:2' v=')-", r"\g<1>-1", text)  # below -100 dBm, or suspiciously strong
    text = re.sub(r"(Freq:3' v=')(\d+)", r"\g<1>5181", text)  # no channel centre, in every fingerprint
    bad = tmp_path / "bad.osm"
    bad.write_text(text)
    whole = [runner.invoke(app, [command, "--format", "json", str(bad)]).stdout for command in ("validate", "info")]
    assert whole[0].count("osmAG:WiFi:Freq:3=5181 MHz is not") == 34 and "RSSI_OUT_OF_RANGE" in whole[0]
    monkeypatch.setattr("osmag_wifi_spec.model.wifi.READINGS_AT_ONCE", 20)  # a fingerprint or two at a time
    assert [runner.invoke(app, [command, "--format", "json", str(bad)]).stdout
            for command in ("validate", "info")] == whole
