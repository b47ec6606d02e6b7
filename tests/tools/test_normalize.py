"""``osmag-tool normalize``: output, --in-place, --overwrite, bad options, and the real data."""

from __future__ import annotations

import json
from collections import Counter
from collections.abc import Callable
from pathlib import Path

import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.tools.main import app
from osmag_wifi_spec.validators import validate_path
from tests.conftest import REAL_FILES

AP = ("  <node id='1' lat='31.0001' lon='121.0001'>\n    <tag k='osmAG:node:type' v='AP' />\n"
      "    <tag k='osmAG:WIFI:AP:level' v='1' />\n    <tag k='osmAG:WiFi:BSSID:5.8G:0' v='A0:44:5C:9B:EC:70' />\n"
      "    <tag k='osmAG:WiFi:BSSID:5G:1' v='A0:44:5C:9B:EC:71' />\n"
      "    <tag k='osmAG:WiFi:BSSID:5G:2' v='a0:44:5c:9b:ec:70' />\n  </node>\n")
CLEAN = ("  <node id='2' lat='31.0002' lon='121.0002'>\n    <tag k='level' v='1' />\n"
         "    <tag k='osmAG:WiFi:AP:level' v='1' />\n    <tag k='osmAG:node:type' v='AP' />\n  </node>\n")


def test_writes_the_normalized_map_and_reports_each_kind(osm_file: Callable[..., Path], runner: CliRunner,
                                                         tmp_path: Path) -> None:
    src, out = osm_file(AP + CLEAN), tmp_path / "out.osm"
    before = src.read_bytes()
    result = runner.invoke(app, ["normalize", str(src), "-o", str(out)])
    assert result.exit_code == 0, result.output
    lines = result.stdout.splitlines()
    assert lines[0] == f"{src} -> {out}: changed 1 of 3 objects"
    assert any("keys renamed to the canonical spelling" in line and " 2  e.g. node/1" in line for line in lines)
    assert any("BSSIDs lower-cased" in line and " 2  e.g. node/1" in line for line in lines)
    assert any("duplicate tags dropped" in line and " 1  e.g. node/1" in line for line in lines)
    assert any("level tags added to WiFi nodes" in line and " 1  e.g. node/1" in line for line in lines)
    assert "renamed to: osmAG:WiFi:AP:level (1), osmAG:WiFi:BSSID:<band>:<k> (1)" in result.stdout
    assert src.read_bytes() == before  # the input is never touched without --in-place
    doc = read_osm(out)
    assert doc.nodes[1].tags == [("osmAG:node:type", "AP"), ("osmAG:WiFi:AP:level", "1"),
                                 ("osmAG:WiFi:BSSID:5G:0", "a0:44:5c:9b:ec:70"),
                                 ("osmAG:WiFi:BSSID:5G:1", "a0:44:5c:9b:ec:71"), ("level", "1")]
    assert doc.nodes[1].action == "modify" and doc.nodes[2].action is None


def test_json_report(osm_file: Callable[..., Path], runner: CliRunner, tmp_path: Path) -> None:
    src, out = osm_file(AP + CLEAN), tmp_path / "out.osm"
    result = runner.invoke(app, ["normalize", str(src), "-o", str(out), "--format", "json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["input"] == str(src) and data["output"] == str(out) and data["written"] is True
    assert data["changed"] is True and data["objects"] == 3 and data["objects_changed"] == 1
    assert data["counts"] == {"keys_renamed": 2, "values_renamed": 0, "deprecated_replaced": 0, "bssids_lowercased": 2,
                              "duplicates_dropped": 1, "levels_added": 1, "conflicts_kept": 0, "deprecated_removed": 0,
                              "bssids_not_mac": 0, "level_conflicts_kept": 0}
    assert data["examples"]["bssids_lowercased"] == ["node/1"] and data["examples"]["conflicts_kept"] == []
    assert data["changed_examples"] == ["node/1"] and data["conflicts"] == [] and data["level_conflicts"] == []


def test_a_level_that_says_another_level_is_listed_and_kept(osm_file: Callable[..., Path], runner: CliRunner,
                                                            tmp_path: Path) -> None:
    src = osm_file(CLEAN.replace("k='level' v='1'", "k='level' v='2'"))
    out = tmp_path / "out.osm"
    result = runner.invoke(app, ["normalize", str(src), "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert "already normalized, nothing to change" in result.stdout
    assert any("level tags that say another level (kept)" in line and " 1  e.g. node/2" in line
               for line in result.stdout.splitlines())
    assert "level on node/2: level='2' but osmAG:WiFi:AP:level='1'" in result.stdout
    assert read_osm(out).nodes[2].get("level") == "2"


def test_conflicts_are_listed_and_stay_in_the_file(osm_file: Callable[..., Path], runner: CliRunner,
                                                   tmp_path: Path) -> None:
    src = osm_file("  <node id='5' lat='31.0' lon='121.0'>\n    <tag k='osmAG:WIFI:Yaw' v='2.0' />\n"
                   "    <tag k='osmAG:WiFi:Yaw' v='1.0' />\n  </node>\n")
    out = tmp_path / "out.osm"
    result = runner.invoke(app, ["normalize", str(src), "-o", str(out), "--allow-upload"])
    assert result.exit_code == 0, result.output
    assert "already normalized, nothing to change" in result.stdout
    assert "conflict on node/5: osmAG:WiFi:Yaw='1.0' and osmAG:WIFI:Yaw='2.0'" in result.stdout
    assert out.read_bytes() == src.read_bytes()


def test_nothing_to_change_still_writes_the_output(osm_file: Callable[..., Path], runner: CliRunner,
                                                    tmp_path: Path) -> None:
    src, out = osm_file(CLEAN), tmp_path / "out.osm"
    result = runner.invoke(app, ["normalize", str(src), "-o", str(out), "--allow-upload"])
    assert result.exit_code == 0, result.output
    assert result.stdout == (f"{src}: already normalized, nothing to change (2 objects); wrote {out} unchanged\n")
    assert out.read_bytes() == src.read_bytes()


def test_in_place_rewrites_the_map_only_when_something_changed(osm_file: Callable[..., Path],
                                                               runner: CliRunner) -> None:
    src = osm_file(AP)
    result = runner.invoke(app, ["normalize", str(src), "--in-place"])
    assert result.exit_code == 0, result.output
    assert read_osm(src).nodes[1].get("osmAG:WiFi:AP:level") == "1"
    after_first = src.stat()
    again = runner.invoke(app, ["normalize", str(src), "--in-place", "-f", "json"])
    assert again.exit_code == 0, again.output
    data = json.loads(again.stdout)
    assert data["changed"] is False and data["written"] is False
    assert src.stat().st_ino == after_first.st_ino and src.stat().st_mtime_ns == after_first.st_mtime_ns
    text = runner.invoke(app, ["normalize", str(src), "--in-place"])
    assert text.stdout.endswith("already normalized, nothing to change (2 objects); file not rewritten\n")


def test_existing_output_needs_overwrite(osm_file: Callable[..., Path], runner: CliRunner, tmp_path: Path) -> None:
    src, out = osm_file(AP), tmp_path / "out.osm"
    out.write_text("keep me", encoding="utf-8")
    refused = runner.invoke(app, ["normalize", str(src), "-o", str(out)])
    assert refused.exit_code == 2, refused.output
    assert refused.output.strip() == f"Error: {out}: output file exists (pass --overwrite to replace it)"
    assert out.read_text(encoding="utf-8") == "keep me"
    replaced = runner.invoke(app, ["normalize", str(src), "-o", str(out), "--overwrite"])
    assert replaced.exit_code == 0, replaced.output
    assert read_osm(out).nodes[1].get("osmAG:WiFi:AP:level") == "1"


@pytest.mark.parametrize(("args", "message"), [
    ([], "give -o OUT.osm, or --in-place to rewrite MAP itself"),
    (["--in-place", "-o", "x.osm"], "give either -o OUT.osm or --in-place, not both"),
])
def test_bad_option_combinations_exit_2(osm_file: Callable[..., Path], runner: CliRunner, args: list[str],
                                        message: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    src = osm_file(AP)
    before = src.read_bytes()
    result = runner.invoke(app, ["normalize", str(src), *args])
    assert result.exit_code == 2, result.output
    assert message in " ".join(result.output.replace("│", " ").split()) and "Traceback" not in result.output
    assert src.read_bytes() == before and not Path("x.osm").exists()


def test_missing_map_is_one_line_and_exit_2(runner: CliRunner, tmp_path: Path) -> None:
    result = runner.invoke(app, ["normalize", str(tmp_path / "nope.osm"), "-o", str(tmp_path / "out.osm")])
    assert result.exit_code == 2, result.output
    assert result.output.count("\n") == 1 and result.output.startswith("Error: ") and "nope.osm" in result.output
    assert "Traceback" not in result.output and not (tmp_path / "out.osm").exists()


def test_unwritable_output_is_one_line_and_exit_2(osm_file: Callable[..., Path], runner: CliRunner,
                                                  tmp_path: Path) -> None:
    not_a_folder = tmp_path / "file.txt"
    not_a_folder.write_text("", encoding="utf-8")
    result = runner.invoke(app, ["normalize", str(osm_file(AP)), "-o", str(not_a_folder / "out.osm")])
    assert result.exit_code == 2, result.output
    assert result.output.startswith(f"Error: {not_a_folder / 'out.osm'}: {not_a_folder} is not a folder") and \
        result.output.count("\n") == 1


def test_help_names_the_rules_and_exit_codes(runner: CliRunner) -> None:
    result = runner.invoke(app, ["normalize", "--help"])
    assert result.exit_code == 0
    text = " ".join(result.stdout.split())
    for words in ("osmAG:WIFI:*", "lower-cased", "conflict", "--in-place", "Exit code 0", "2 when MAP cannot be read"):
        assert words in text, words


def _finding_counts(path: Path) -> Counter[str]:
    return Counter(f.code for f in validate_path(path).findings)


@pytest.mark.realdata
@pytest.mark.parametrize("name", REAL_FILES)
def test_real_files_normalize_to_fewer_findings(real_data: Path, runner: CliRunner, tmp_path: Path,
                                                name: str) -> None:
    src, out = real_data / name, tmp_path / name
    result = runner.invoke(app, ["normalize", str(src), "-o", str(out), "-f", "json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    before, after = _finding_counts(src), _finding_counts(out)
    if name != "AP_MAP.osm":
        if name == "base_map.osm":  # spelled canonically already, and no WiFi node
            assert data["changed"] is False and out.read_bytes() == src.read_bytes() and after == before
            return
        # The test scans are spelled canonically; each gets the level its Fingerprint:Floor says.
        assert data["objects_changed"] == data["counts"]["levels_added"] == 66 and after == before
        assert sum(data["counts"].values()) == 66
        doc = read_osm(out)
        assert doc.upload == "never"  # WiFi data: JOSM must not upload it to OpenStreetMap
        fps = [n for n in doc.elements("node") if n.get("osmAG:node:type") == "fingerprint"]
        assert {n.get("level") for n in fps} == {"1", "2"}
        assert all(n.get("level") == n.get("osmAG:WiFi:Fingerprint:Floor") for n in fps)
        return
    # The AP map: 48 APs with upper-case BSSIDs, each listing one of them twice (one lists two twice).
    assert data["objects_changed"] == 48
    assert data["counts"]["bssids_lowercased"] + data["counts"]["duplicates_dropped"] == 240
    assert data["counts"]["duplicates_dropped"] == 57 and data["counts"]["keys_renamed"] == 0
    assert data["counts"]["deprecated_removed"] == 144  # osmAG:WIFI:Frequency:*, three per AP
    assert data["counts"]["levels_added"] == 48 and read_osm(out).upload == "never"
    assert before["BSSID_CASE"] == before["BSSID_REPEATED"] == 48 and before["KEY_DEPRECATED"] == 144
    assert after["BSSID_CASE"] == after["BSSID_REPEATED"] == after["KEY_DEPRECATED"] == 0
    assert after == before - Counter({"BSSID_CASE": 48, "BSSID_REPEATED": 48, "KEY_DEPRECATED": 144})
    assert sum(after.values()) < sum(before.values())
    again = runner.invoke(app, ["normalize", str(out), "--in-place", "-f", "json"])
    assert json.loads(again.stdout)["changed"] is False


def test_a_doctype_with_entities_is_refused_and_a_plain_one_copied_byte_for_byte(
        osm_file: Callable[..., Path], runner: CliRunner, tmp_path: Path) -> None:
    # Read with its entities substituted, the "unchanged" copy was not the input (v='&e;' became v='x').
    header = "<?xml version='1.0' encoding='UTF-8'?>\n<!DOCTYPE osm [\n  <!ENTITY e 'x'>\n]>\n<osm version='0.6'>\n"
    src, out = osm_file(CLEAN.replace("v='1'", "v='&e;'"), header=header), tmp_path / "out.osm"
    result = runner.invoke(app, ["normalize", str(src), "-o", str(out)])
    assert result.exit_code == 2, result.output
    assert result.stderr.startswith(f"Error: {src}:3: entity declarations are not supported; JOSM never writes "
                                    "them (") and result.stderr.count("\n") == 1, result.stderr
    assert not out.exists()
    plain = osm_file(CLEAN, header=header.replace("<!DOCTYPE osm [\n  <!ENTITY e 'x'>\n]>", "<!DOCTYPE osm>"))
    result = runner.invoke(app, ["normalize", str(plain), "-o", str(out), "--allow-upload"])
    assert result.exit_code == 0, result.output
    assert "already normalized" in result.stdout and out.read_bytes() == plain.read_bytes()
