"""When every fingerprint or AP node is at no position on Earth, the one error line says so, not "has none"."""

from __future__ import annotations

import re
from collections.abc import Iterable
from pathlib import Path

import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.tools.main import app

FINGERPRINT_IDS = range(-113, -79)  # the sample's 34 fingerprints, -80 (line 85) to -113
AP_IDS = (-77, -78, -79)  # its three APs; -77 on line 52


def _node_start(i: int) -> str:
    return f"<node id='{i}' action='modify' lat='"


def with_lat(text: str, ids: Iterable[int], lat: str) -> str:
    for i in ids:
        text, n = re.subn(re.escape(_node_start(i)) + "[^']*'", _node_start(i) + lat + "'", text)
        assert n == 1, i
    return text


@pytest.fixture
def maps(samples: Path, tmp_path: Path) -> dict[str, Path]:
    text = (samples / "building.osm").read_text(encoding="utf-8")
    out = {"building": samples / "building.osm", "scan": samples / "scan.json", "tmp": tmp_path}
    for name, body in (("nofp", with_lat(text, FINGERPRINT_IDS, "NaN")), ("noap", with_lat(text, AP_IDS, "inf"))):
        out[name] = tmp_path / f"{name}.osm"
        out[name].write_text(body, encoding="utf-8")
    # The only AP node, at lat 95: the other two taken out.
    one = re.sub(r"  <node id='-7[89]' .*?</node>\n", "", with_lat(text, [-77], "95"), flags=re.S)
    out["oneap"] = tmp_path / "oneap.osm"
    out["oneap"].write_text(one, encoding="utf-8")
    return out


FP = "{nofp}:85: all 34 fingerprint nodes were left out, at no position on Earth: node/-80 at line 85, lat='NaN'"
AP = "{noap}:52: all 3 AP nodes were left out, at no position on Earth: node/-77 at line 52, lat='inf'"
ONE = "{oneap}:52: the only AP node was left out, at no position on Earth: node/-77 at line 52, lat='95'"


@pytest.mark.parametrize(("args", "words"), [
    (["evaluate", "--map", "{building}", "--test", "{nofp}"], FP),
    (["evaluate", "--method", "knn", "--fingerprints", "{nofp}", "--cv", "loo"], FP),
    (["evaluate", "--method", "knn", "--fingerprints", "{nofp}", "--test", "{building}"], FP),
    (["calibrate", "{building}", "--scans", "{nofp}", "-o", "{tmp}/out.osm"], FP),
    (["fit-model", "{nofp}", "--aps", "{building}", "-o", "{tmp}/out.osm"], FP),
    (["localize-aps", "{nofp}", "-o", "{tmp}/out.osm"], FP),
    (["localize-scan", "{scan}", "--map", "{noap}"], AP),
    (["evaluate", "--map", "{noap}", "--test", "{building}", "--method", "centroid"], AP),
    (["calibrate", "{noap}", "--scans", "{building}", "-o", "{tmp}/out.osm"], AP),
    (["fit-model", "{building}", "--aps", "{noap}", "-o", "{tmp}/out.osm"], AP),
    (["localize-aps", "{building}", "-o", "{tmp}/out.osm", "--truth", "{noap}"], AP),
    (["localize-aps", "{building}", "-o", "{tmp}/out.osm", "--known", "{noap}"], AP),
    (["simulate", "{building}", "--aps", "{noap}", "-o", "{tmp}/out.osm", "-n", "20"], AP),
    (["localize-scan", "{scan}", "--map", "{oneap}"], ONE),
    # the same file in two roles: the error alone, not first a warning about the same nodes
    (["fit-model", "{noap}", "--aps", "{noap}", "-o", "{tmp}/out.osm"], AP),
    (["calibrate", "{nofp}", "--scans", "{nofp}", "-o", "{tmp}/out.osm"], FP),
])
def test_the_error_says_they_were_left_out_and_where(maps: dict[str, Path], runner: CliRunner, args: list[str],
                                                     words: str) -> None:
    result = runner.invoke(app, [a.format(**maps) for a in args])
    assert result.exit_code == 2, result.output
    assert result.stderr.count("\n") == 1 and "Traceback" not in result.output, result.stderr
    assert result.stderr.startswith("Error: " + words.format(**maps)), result.stderr
    assert "a lat within -90..90 and a lon within -180..180" in result.stderr
    assert not (maps["tmp"] / "out.osm").exists()


def test_a_file_given_twice_warns_once(maps: dict[str, Path], runner: CliRunner) -> None:
    out = maps["tmp"] / "out.osm"
    result = runner.invoke(app, ["simulate", str(maps["nofp"]), "--aps", str(maps["nofp"]), "-o", str(out),
                                 "-n", "20"])
    assert result.exit_code == 0, result.output
    assert result.stderr.count("\n") == 1 and result.stderr.startswith("WARNING: "), result.stderr
    assert "left out 34 node(s) at no position on Earth" in result.stderr
