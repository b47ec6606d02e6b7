"""``osmag-tool import-fingerprints``: scans + trajectory -> fingerprint nodes, errors, and the real round trip."""

from __future__ import annotations

import json
import math
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.recording import export_recording, timed_fingerprints
from osmag_wifi_spec.model.wifi import Fingerprint
from osmag_wifi_spec.tools.main import app
from osmag_wifi_spec.validators import validate_path
from tests.surveykit import strip_fingerprints

S = 10**9
T0 = 1_753_940_907 * S
A, B = "02:5a:00:00:00:01", "02:5a:00:00:00:02"

# Stand at (10, 10) in the level-1 corridor, dash to (30, 10) at 4 m/s, stand there.
POSES = "t,x,y,level\n" + "".join(f"{T0 / S + t:.1f},{x},10.0,1\n" for t, x in
                                  ((0, 10.0), (10, 10.0), (15, 30.0), (25, 30.0)))
SCANS = [  # (seconds after T0, readings)
    (-5, [(A, -40, 5180)]),  # before the trajectory
    (1, [(A, -50, 5180), (B, -70, 2412)]), (2, [(A, -52, 5180)]), (3, [(A, -54, 5180), (B, -72, 2412)]),
    (12, [(A, -60, 5180)]), (13, [(A, -61, 5180)]),  # during the dash
    (20, [(B, -45, 2412)]), (21, [(B, -47, 2412)]), (22, [(B, -49, 2412)]),
    (40, [(A, -40, 5180)]),  # after it
]


def _jsonl(scans: list[tuple[float, list[tuple[str, float, int]]]]) -> str:
    return "".join(json.dumps({"timestamp_ns": T0 + round(t * S),
                               "readings": [{"bssid": b, "rssi": r, "freq": f} for b, r, f in rs]}) + "\n"
                   for t, rs in scans)


@pytest.fixture
def survey(tmp_path: Path) -> dict[str, Path]:
    scans = tmp_path / "scans.jsonl"
    lines = _jsonl(SCANS).splitlines(keepends=True)
    scans.write_text("".join(lines[:3]) + '{"timestamp_ns": oops}\n' + "".join(lines[3:]))
    poses = tmp_path / "poses.csv"
    poses.write_text(POSES)
    return {"scans": scans, "poses": poses, "out": tmp_path / "out.osm"}


def _new_fingerprints(out: Path, before: Path) -> list[Fingerprint]:
    old = set(read_osm(before).nodes)
    return [fp for fp in OsmAgMap.from_document(read_osm(out)).fingerprints if fp.id not in old]


def _run(runner: CliRunner, map_file: Path, s: dict[str, Path], *extra: str) -> object:
    return runner.invoke(app, ["import-fingerprints", str(map_file), "--scans", str(s["scans"]),
                               "--poses", str(s["poses"]), "-o", str(s["out"]), *extra])


def test_import_writes_averaged_fingerprints_and_says_what_it_dropped(
        samples: Path, runner: CliRunner, survey: dict[str, Path]) -> None:
    result = _run(runner, samples / "building.osm", survey)
    assert result.exit_code == 0, result.output
    assert result.stdout == (f"{survey['out']}: 2 fingerprints from 10 scans (window 4 s) on level 1; "
                             "dropped 2 outside the trajectory, 2 too fast; skipped 1 bad row\n")
    assert f"{survey['scans']}:4: malformed JSON" in result.stderr
    m = OsmAgMap.from_document(read_osm(survey["out"]))
    new = sorted(_new_fingerprints(survey["out"], samples / "building.osm"), key=lambda fp: fp.tags["time_start_ns"])
    assert len(new) == 2 and len(m.fingerprints) == 34 + 2
    first, second = new
    assert math.hypot(first.x - 10, first.y - 10) < 1e-3 and math.hypot(second.x - 30, second.y - 10) < 1e-3
    assert first.bssids == [A, B] and first.rssi.tolist() == [-52.0, -71.0] and first.freq.tolist() == [5180, 2412]
    assert second.bssids == [B] and second.rssi.tolist() == [-47.0]
    assert first.level == 1 and first.tags["osmAG:WiFi:Samples"] == "3"
    assert [fp.tags["level"] for fp in new] == ["1", "1"]  # for JOSM's level filter
    assert (first.tags["time_start_ns"], first.tags["time_end_ns"]) == (str(T0 + S), str(T0 + 3 * S))
    assert all(fp.element.attrs.get("action") == "modify" for fp in new)
    report = validate_path(survey["out"])
    assert report.errors == 0 and report.warnings == 0, [f.message for f in report.findings]


def test_the_rest_of_the_map_is_written_back_unchanged(samples: Path, runner: CliRunner,
                                                      survey: dict[str, Path]) -> None:
    assert _run(runner, samples / "building.osm", survey).exit_code == 0
    before, after = read_osm(samples / "building.osm"), read_osm(survey["out"])
    kept = {(el.kind, el.id): el.raw for el in before.elements()}
    after_ids = {(el.kind, el.id) for el in after.elements()}
    assert set(kept) <= after_ids and len(after_ids) == len(kept) + 2
    assert all(kept[(el.kind, el.id)] == el.raw for el in after.elements() if (el.kind, el.id) in kept)
    assert min(after.nodes) < min(before.nodes), "new nodes get ids below the file's"


def test_json_report_has_the_same_counts(samples: Path, runner: CliRunner, survey: dict[str, Path]) -> None:
    result = _run(runner, samples / "building.osm", survey, "--format", "json", "--window", "0")
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert doc["fingerprints"] == 6 and doc["scans"] == 10 and doc["scans_used"] == 6 and doc["window_s"] == 0
    assert doc["dropped"] == {"outside_trajectory": 2, "too_fast": 2, "below_lowest_level": 0}
    assert doc["bad_rows"] == {"scans": 1, "poses": 0} and doc["levels"] == [1]
    assert doc["bad_row_examples"][0].startswith(f"{survey['scans']}:4: ")
    assert doc["scan_format"] == "jsonl" and doc["pose_format"] == "csv"


def test_strict_stops_at_the_bad_row(samples: Path, runner: CliRunner, survey: dict[str, Path]) -> None:
    result = _run(runner, samples / "building.osm", survey, "--strict")
    assert result.exit_code == 2, result.output
    assert result.stderr.startswith(f"Error: {survey['scans']}:4: malformed JSON")
    assert "Traceback" not in result.output and not survey["out"].exists()


def test_an_existing_output_is_kept_without_overwrite(samples: Path, runner: CliRunner,
                                                     survey: dict[str, Path]) -> None:
    survey["out"].write_text("mine")
    result = _run(runner, samples / "building.osm", survey)
    assert result.exit_code == 2 and "--overwrite" in result.stderr
    assert survey["out"].read_text() == "mine"
    assert _run(runner, samples / "building.osm", survey, "--overwrite").exit_code == 0
    assert survey["out"].read_text() != "mine"


def test_level_from_z_in_a_tum_trajectory(samples: Path, runner: CliRunner, tmp_path: Path) -> None:
    # In the stairwell (40, 14): z 0.1 m on level 1, then up to 3.1 m (level 2's floor is at 3.0 m).
    tum = tmp_path / "traj.tum"
    tum.write_text("# timestamp tx ty tz qx qy qz qw\n" + "".join(
        f"{T0 / S + t:.1f} 40.0 14.0 {z} 0 0 0 1\n" for t, z in ((0, 0.1), (10, 0.1), (20, 3.1), (30, 3.1))))
    scans = tmp_path / "s.jsonl"
    scans.write_text(_jsonl([(5, [(A, -50, 5180)]), (25, [(A, -60, 5180)])]))
    out = tmp_path / "z.osm"
    result = runner.invoke(app, ["import-fingerprints", str(samples / "building.osm"), "--scans", str(scans),
                                 "--poses", str(tum), "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert "2 fingerprints from 2 scans (window 4 s) on levels 1, 2" in result.stdout
    new = _new_fingerprints(out, samples / "building.osm")
    assert sorted(fp.level for fp in new) == [1, 2] and all(fp.tags["osmAG:WiFi:Yaw"] == "0.0" for fp in new)
    assert validate_path(out).errors == 0


def test_wigle_scans_with_lat_lon_poses(samples: Path, runner: CliRunner, tmp_path: Path) -> None:
    m = OsmAgMap.from_document(read_osm(samples / "building.osm"))
    assert m.frame is not None
    lat, lon = (float(v) for v in m.frame.to_latlon(20.0, 10.0))
    poses = tmp_path / "p.csv"
    poses.write_text(f"t,lat,lon,level\n1753940900,{lat!r},{lon!r},1\n1753940920,{lat!r},{lon!r},1\n")
    wigle = tmp_path / "w.csv"
    wigle.write_text("WigleWifi-1.6,appRelease=2.70\n"
                     "MAC,SSID,AuthMode,FirstSeen,Channel,Frequency,RSSI,CurrentLatitude,CurrentLongitude,"
                     "AltitudeMeters,AccuracyMeters,RCOIs,MfgrId,Type\n"
                     f"{A.upper()},lab,[ESS],2025-07-31 05:48:27,36,5180,-51,0,0,0,0,,,WIFI\n"
                     "11:22:33:44:55:66,pods,[LE],2025-07-31 05:48:27,0,0,-80,0,0,0,0,,,BLE\n"
                     f"{A.upper()},lab,[ESS],2025-07-31 05:48:28,36,5180,-55,0,0,0,0,,,WIFI\n")
    out = tmp_path / "w.osm"
    result = runner.invoke(app, ["import-fingerprints", str(samples / "building.osm"), "--scans", str(wigle),
                                 "--poses", str(poses), "-o", str(out), "-f", "json"])
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert (doc["scan_format"], doc["scans"], doc["fingerprints"]) == ("wigle", 2, 1)
    (fp,) = _new_fingerprints(out, samples / "building.osm")
    assert math.hypot(fp.x - 20, fp.y - 10) < 1e-3 and fp.bssids == [A] and fp.rssi.tolist() == [-53.0]


def test_iw_dump_timed_by_scan_time(samples: Path, runner: CliRunner, tmp_path: Path) -> None:
    iw = tmp_path / "scan.txt"
    iw.write_text(f"BSS {A}(on wlan0)\n\tfreq: 5180.0\n\tsignal: -58.00 dBm\n\tlast seen: 20 ms ago\n"
                  f"BSS {B}(on wlan0)\n\tfreq: 2412\n\tsignal: -70.00 dBm\n\tlast seen: 25000 ms ago\n")
    poses = tmp_path / "p.csv"
    poses.write_text(f"t,x,y\n{T0 / S:.0f},20,10\n{T0 / S + 10:.0f},20,10\n")
    args = ["import-fingerprints", str(samples / "building.osm"), "--scans", str(iw), "--poses", str(poses),
            "-o", str(tmp_path / "iw.osm"), "--level", "2"]
    untimed = runner.invoke(app, args)
    assert untimed.exit_code == 2 and "the iw scan has no time" in untimed.stderr and "--scan-time" in untimed.stderr
    timed_run = runner.invoke(app, [*args, "--scan-time", str(T0 / S + 5)])
    assert timed_run.exit_code == 0, timed_run.output
    assert timed_run.stdout.endswith("1 fingerprint from 1 scan (window 4 s) on level 2; "
                                     "left out 1 stale iw reading\n")


@pytest.mark.parametrize(("scan_text", "pose_text", "extra", "words"), [
    (None, POSES.replace(",level", "").replace(",1\n", "\n"), [], "gives no level: it has no level column and no z"),
    (None, POSES.replace(",1\n", ",7\n"), [], "level 7 is not a level of the map (1, 2)"),
    (None, "t,x,y,level\n0,1,1,1\n", [], "the trajectory has 1 pose(s); it needs at least two"),
    (None, POSES, ["--level", "7"], "7 is not a level of"),
    (None, POSES, ["--scan-time", "5"], "--scan-time is for iw output"),
    ("IN-USE  BSSID              SSID  MODE   CHAN  RATE        SIGNAL  BARS  SECURITY\n"
     "*       02:5A:00:00:00:01  lab   Infra  36    540 Mbit/s  82      ▂▄▆█  WPA2\n", POSES, [],
     "nmcli output: its SIGNAL is a 0-100 quality"),
    ("", POSES, [], "the scan file is empty"),
    (None, "", [], "the trajectory file is empty"),
    (_jsonl([(500, [(A, -50, 5180)])]), POSES, [], "none of the 1 scans can be used: 1 outside the trajectory"),
])
def test_input_problems_are_one_line_and_exit_2(samples: Path, runner: CliRunner, survey: dict[str, Path],
                                                scan_text: str | None, pose_text: str, extra: list[str],
                                                words: str) -> None:
    if scan_text is not None:
        survey["scans"].write_text(scan_text)
    survey["poses"].write_text(pose_text)
    result = _run(runner, samples / "building.osm", survey, *extra)
    assert result.exit_code == 2, result.output
    # Usage errors come in a box, wrapped: compare with the whitespace collapsed.
    assert words in " ".join(result.output.replace("│", " ").split()), result.output
    assert "Traceback" not in result.output and not survey["out"].exists()


def test_missing_files(samples: Path, runner: CliRunner, survey: dict[str, Path], tmp_path: Path) -> None:
    survey["scans"] = tmp_path / "nope.jsonl"
    result = _run(runner, samples / "building.osm", survey)
    assert result.exit_code == 2 and result.stderr == f"Error: {survey['scans']}: no such file (check the path)\n"
    missing_map = _run(runner, tmp_path / "nomap.osm", survey)
    assert missing_map.exit_code == 2 and "no such file" in missing_map.stderr


def test_a_pbf_map_is_refused_before_any_work(samples: Path, runner: CliRunner, survey: dict[str, Path]) -> None:
    import osmium

    pbf = survey["out"].with_name("building.osm.pbf")
    with osmium.SimpleWriter(str(pbf)) as writer:
        for obj in osmium.FileProcessor(str(samples / "building.osm")):
            writer.add(obj)
    result = _run(runner, pbf, survey)
    assert result.exit_code == 2 and "cannot be edited" in result.stderr and ".osm XML" in result.stderr


def _flat(text: str) -> str:
    # Usage errors come in a box, wrapped: compare with the whitespace collapsed.
    return " ".join(text.replace("│", " ").split())


def test_poses_off_the_map_are_bad_rows(samples: Path, runner: CliRunner, survey: dict[str, Path]) -> None:
    rows = POSES.splitlines(keepends=True)
    survey["poses"].write_text("".join(rows[:2]) + f"{T0 / S + 5:.1f},1e300,10.0,1\n" + "".join(rows[2:]))
    result = _run(runner, samples / "building.osm", survey)
    assert result.exit_code == 0, result.output
    assert (f"WARNING: {survey['poses']}:3: x, y 1e+300, 10 m is more than 100 km from the map's root node "
            "(row skipped)\n") in result.stderr
    assert result.stdout.endswith("; skipped 2 bad rows\n")  # and the fixture's bad scan line
    lons = [float(el.attrs["lon"]) for el in read_osm(survey["out"]).elements("node")]
    assert max(lons) - min(lons) < 0.01, "no node thrown off the map"
    assert validate_path(survey["out"]).errors == 0


def test_when_every_row_is_bad_the_first_ones_are_listed(samples: Path, runner: CliRunner,
                                                         survey: dict[str, Path]) -> None:
    survey["poses"].write_text("t,x,y,level\n" + "".join(f"{T0 / S + i},1e300,10,1\n" for i in range(60)))
    result = _run(runner, samples / "building.osm", survey)
    assert result.exit_code == 2, result.output
    warned = [line for line in result.stderr.splitlines() if line.startswith("WARNING: ")]
    assert warned[:5] == [f"WARNING: {survey['poses']}:{n}: x, y 1e+300, 10 m is more than 100 km from the map's "
                          "root node (row skipped)" for n in range(2, 7)]
    assert warned[5:] == [f"WARNING: {survey['poses']}: 55 more bad rows skipped"]
    assert result.stderr.splitlines()[-1] == (
        f"Error: {survey['poses']}: no pose is on the map: 60 bad rows skipped, the first at line 2: x, y 1e+300, "
        "10 m is more than 100 km from the map's root node (x, y are metres east and north of the map's root node)")
    assert "Traceback" not in result.output and list(survey["out"].parent.glob("*.osm")) == []


@pytest.mark.parametrize(("name", "text", "first"), [
    ("iw.txt", "# timestamp_ns: 1753940908000000000\nBSS 02:5a:00:00:00:01(on wlan0)\n\tsignal: nan dBm\n",
     "3: signal 'nan dBm' is not a finite number of dBm"),
    ("wigle.csv", "WigleWifi-1.6,x\nMAC,FirstSeen,RSSI,Type\n" f"{A},2025-07-31 05:48:28,loud,WIFI\n",
     "3: RSSI 'loud' is not a finite number of dBm"),
    ("scans.jsonl", _jsonl([(1, [(A, 500, 5180)])]), "1: readings[0].rssi 500 dBm is outside -120..0 dBm"),
])
def test_a_scan_file_of_bad_rows_lists_them(samples: Path, runner: CliRunner, survey: dict[str, Path],
                                            name: str, text: str, first: str) -> None:
    survey["scans"] = survey["scans"].with_name(name)
    survey["scans"].write_text(text)
    result = _run(runner, samples / "building.osm", survey)
    assert result.exit_code == 2, result.output
    assert result.stderr.startswith(f"WARNING: {survey['scans']}:{first}"), result.stderr
    error = result.stderr.splitlines()[-1]
    assert error.startswith(f"Error: {survey['scans']}: no scan could be read: ")
    assert f"skipped, the first at line {first}" in error
    assert not survey["out"].exists()


def test_readings_no_receiver_gives_are_dropped_so_the_output_validates(
        samples: Path, runner: CliRunner, survey: dict[str, Path]) -> None:
    survey["scans"].write_text(_jsonl([(1, [(A, 500, 5180), (B, -70, 2412)]), (2, [(A, -52, 5181)]),
                                       (3, [(A, -54, 5180)])]))
    result = _run(runner, samples / "building.osm", survey, "--format", "json")
    assert result.exit_code == 0, result.output
    assert result.stderr == (
        f"WARNING: {survey['scans']}:1: readings[0].rssi 500 dBm is outside -120..0 dBm, the range of a received "
        "WiFi signal (reading dropped)\n"
        f"WARNING: {survey['scans']}:2: readings[0].freq 5181 MHz is not a WiFi channel's centre frequency "
        "(2412, 5180, ...) (reading dropped)\n")
    doc = json.loads(result.stdout)
    assert doc["bad_readings"] == 2 and doc["bad_rows"] == {"scans": 0, "poses": 0} and doc["scans"] == 2
    (fp,) = _new_fingerprints(survey["out"], samples / "building.osm")
    assert fp.bssids == [B, A] and fp.rssi.tolist() == [-70.0, -54.0]
    report = validate_path(survey["out"])
    assert report.errors == 0 and report.warnings == 0, [f.message for f in report.findings]


def test_the_overflow_line_counts_dropped_readings_apart_from_skipped_rows(
        samples: Path, runner: CliRunner, survey: dict[str, Path]) -> None:
    # Seven readings no receiver gives, then an unreadable line: five are listed, the rest counted by kind.
    scans = _jsonl([(1 + t / 4, [(A, 500, 5180), (B, -70, 2412)]) for t in range(7)])
    survey["scans"].write_text(scans + '{"timestamp_ns": oops}\n')
    result = _run(runner, samples / "building.osm", survey)
    assert result.exit_code == 0, result.output
    warned = [line for line in result.stderr.splitlines() if line.startswith("WARNING: ")]
    assert len(warned) == 6 and all(line.endswith("(reading dropped)") for line in warned[:5]), warned
    assert warned[5] == f"WARNING: {survey['scans']}: 1 more bad row skipped and 2 more bad readings dropped"
    assert result.stdout.endswith("; skipped 1 bad row and 7 bad readings\n"), result.stdout


@pytest.mark.parametrize(("option", "words"), [
    (["--window", "1e308"], "Invalid value for '--window': 1e+308 is not a number of seconds from 0 to 86400"),
    (["--window", "inf"], "Invalid value for '--window': inf is not a number of seconds from 0 to 86400"),
    (["--window", "nan"], "Invalid value for '--window': nan is not a number of seconds from 0 to 86400"),
    (["--window", "-1"], "Invalid value for '--window': -1 is not a number of seconds from 0 to 86400"),
    (["--radius", "inf"], "Invalid value for '--radius': inf is not a number of metres from 0.01 to 10000"),
    (["--max-speed", "nan"], "Invalid value for '--max-speed': nan is not a number of m/s from 0.01 to 1000"),
])
def test_non_finite_options_are_usage_errors(samples: Path, runner: CliRunner, survey: dict[str, Path],
                                             option: list[str], words: str) -> None:
    result = _run(runner, samples / "building.osm", survey, *option)
    assert result.exit_code == 2, result.output
    assert words in _flat(result.output), result.output
    assert not survey["out"].exists()


def test_a_pipe_is_never_replaced_nor_a_device_read(samples: Path, runner: CliRunner,
                                                    survey: dict[str, Path]) -> None:
    import os
    import stat

    fifo = survey["out"]
    os.mkfifo(fifo)
    result = _run(runner, samples / "building.osm", survey, "--overwrite")
    assert result.exit_code == 2, result.output
    assert result.stderr == (f"Error: {fifo}: is a pipe (FIFO), not a regular file; it is never replaced "
                             "(give the path of a file to write)\n")
    assert stat.S_ISFIFO(fifo.lstat().st_mode)
    survey["poses"], survey["out"] = Path(os.devnull), fifo.with_name("x.osm")
    result = _run(runner, samples / "building.osm", survey)
    assert result.exit_code == 2, result.output
    assert result.stderr == (f"Error: {os.devnull}: is a device, not a regular file "
                             "(save the data to a file and give its path)\n")
    assert sorted(p.name for p in fifo.parent.iterdir()) == ["out.osm", "poses.csv", "scans.jsonl"]


@pytest.mark.realdata
def test_real_fingerprints_survive_export_and_import(real_data: Path, runner: CliRunner, tmp_path: Path) -> None:
    """The 66 test scans, exported as a survey and imported onto their map without them, come back."""
    source = real_data / "FingerprintedAreas.osm"
    original = OsmAgMap.from_document(read_osm(source))
    scans, poses = tmp_path / "scans.jsonl", tmp_path / "poses.csv"
    assert len(export_recording(original, scans, poses)) == 66
    bare = strip_fingerprints(source, tmp_path / "bare.osm")
    out = tmp_path / "imported.osm"
    result = runner.invoke(app, ["import-fingerprints", str(bare), "--scans", str(scans), "--poses", str(poses),
                                 "-o", str(out)])
    assert result.exit_code == 0, result.output
    # The data holds two readings above 0 dBm (+7 and +17, RSSI_OUT_OF_RANGE): dropped, the rest of their scans kept.
    assert result.stdout == f"{out}: 66 fingerprints from 66 scans (window 4 s) on levels 1, 2; skipped 2 bad readings\n"
    assert result.stderr.count("dBm is outside -120..0 dBm") == 2 and result.stderr.count("(reading dropped)") == 2
    back = {fp.tags["time_start_ns"]: fp for fp in OsmAgMap.from_document(read_osm(out)).fingerprints}
    assert len(back) == 66
    for fp in timed_fingerprints(original):
        new = back[fp.tags["time_start_ns"]]
        assert math.hypot(new.x - fp.x, new.y - fp.y) < 1e-3
        heard = fp.rssi <= 0
        assert len(new.bssids) == heard.sum() >= len(fp.bssids) - 1
        assert (new.level, new.bssids, new.freq.tolist()) == \
            (fp.level, [b for b, ok in zip(fp.bssids, heard, strict=True) if ok], fp.freq[heard].tolist())
        assert new.tags["level"] == str(fp.level)
        # RSSI tags are written to 0.01 dB: the data's rare finer means (-30.333...)
        # round, every other value is kept exactly.
        assert np.abs(new.rssi - fp.rssi[heard]).max() <= 0.005 + 1e-9
        exact = np.round(fp.rssi[heard], 2) == fp.rssi[heard]
        assert (new.rssi[exact] == fp.rssi[heard][exact]).all()
        assert float(new.tags["osmAG:WiFi:Yaw"]) == pytest.approx(float(fp.tags["osmAG:WiFi:Yaw"]), abs=1e-12)
    # The import adds no finding: the validator says of it what it says of the original, less the two readings.
    assert Counter(f.code for f in validate_path(out).findings) == \
        Counter(f.code for f in validate_path(source).findings) - Counter({"RSSI_OUT_OF_RANGE": 2})


def test_a_scan_taken_on_a_door_node_is_put_5_cm_off_it(samples: Path, runner: CliRunner, tmp_path: Path) -> None:
    # JOSM flags two nodes at one position, and merging them would make the fingerprint part of the door.
    from osmag_wifi_spec.model.placement import NUDGE_M, osm_cell

    building = OsmAgMap.from_document(read_osm(samples / "building.osm"))
    door = next(p for p in building.passages if p.level == 1 and p.from_area and p.to_area
                and p.from_area.level == p.to_area.level == 1)
    x, y = (float(v) for v in door.xy[0])
    poses, scans, out = tmp_path / "poses.csv", tmp_path / "scans.jsonl", tmp_path / "out.osm"
    poses.write_text("t,x,y,level\n" + "".join(f"{T0 / S + t:.1f},{x!r},{y!r},1\n" for t in (0, 10)))
    scans.write_text(_jsonl([(1, [(A, -50, 5180)]), (2, [(A, -52, 5180)])]))
    result = runner.invoke(app, ["import-fingerprints", str(samples / "building.osm"), "--scans", str(scans),
                                 "--poses", str(poses), "-o", str(out), "-f", "json"])
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["nudged"] == 1
    (fp,) = _new_fingerprints(out, samples / "building.osm")
    node = read_osm(samples / "building.osm").nodes[door.node_ids[0]]
    assert osm_cell(fp.element.attrs["lat"], fp.element.attrs["lon"]) != osm_cell(node.attrs["lat"], node.attrs["lon"])
    assert math.hypot(fp.x - x, fp.y - y) == pytest.approx(NUDGE_M, abs=1e-6)
    assert "FINGERPRINT_OUTSIDE" not in {f.code for f in validate_path(out).findings}
