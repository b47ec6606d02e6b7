"""Hostile inputs: each is one ``Error:`` line on stderr and exit 2, never a traceback nor an internal error.

Every case runs one command on files made in ``tmp_path`` (large ones at test time, none in
the repo) and checks what a user would see: the exit code, exactly one line on stderr that
starts with ``Error: `` and says what is wrong, the inputs unchanged (hashed before and after)
and nothing left in the output folder. Cases that need a real file descriptor (a full disk
as standard output, a reader that goes away) run the CLI in a subprocess.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.tools.main import app
from tests.conftest import ROOT
from tests.mapkit import MapKit

T0 = 1_753_940_907
BSSID = "02:5a:00:00:00:01"


@dataclass(frozen=True)
class Files:
    """Where a case reads (``inp``, holding a sample map, scan and survey) and writes (``out``, empty)."""

    inp: Path
    out: Path

    @property
    def map(self) -> Path:
        return self.inp / "building.osm"

    @property
    def scan(self) -> Path:
        return self.inp / "scan.json"

    def write(self, name: str, data: str | bytes) -> Path:
        path = self.inp / name
        if isinstance(data, str):
            path.write_text(data, encoding="utf-8")
        else:
            path.write_bytes(data)
        return path

    def survey(self, poses: str | None = None, scans: str | None = None) -> list[str | Path]:
        """import-fingerprints arguments up to the output, with these poses or scans instead of good ones."""
        p = self.write("poses.csv", poses if poses is not None else POSES)
        s = self.write("scans.jsonl", scans if scans is not None else SCANS)
        return ["import-fingerprints", self.map, "--scans", s, "--poses", p]


POSES = "t,x,y,level\n" + "".join(f"{T0 + t}.0,10.0,10.0,1\n" for t in range(10))
SCANS = "".join(json.dumps({"timestamp_ns": (T0 + t) * 10**9,
                            "readings": [{"bssid": BSSID, "rssi": -50, "freq": 5180}]}) + "\n" for t in range(1, 9))
BIG_FIELD = "1" * 140_000  # over csv's field limit of 131,072 characters


@pytest.fixture
def files(samples: Path, tmp_path: Path) -> Files:
    f = Files(tmp_path / "in", tmp_path / "out")
    f.inp.mkdir()
    f.out.mkdir()
    shutil.copy(samples / "building.osm", f.map)
    shutil.copy(samples / "scan.json", f.scan)
    return f


#: (name, build): build writes the hostile input and returns the command line, then words the error must hold.
Case = Callable[[Files], tuple[Any, ...]]
CASES: dict[str, Case] = {}


def case(func: Case) -> Case:
    CASES[func.__name__] = func
    return func


def _hashes(folder: Path) -> dict[str, str]:
    out = {}
    for p in sorted(folder.iterdir()):
        if p.is_symlink():
            out[p.name] = "-> " + os.readlink(p)
        elif p.is_file():
            out[p.name] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


def assert_one_error_line(stderr: str, *words: str) -> None:
    assert "Traceback" not in stderr and "internal error" not in stderr, stderr[:2000]
    lines = stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: "), stderr[:2000]
    for w in words:
        assert w in lines[0], (w, lines[0][:2000])


# -- trajectories and scan files (CSV) ----------------------------------------------------------------


@case
def poses_field_over_the_csv_limit_with_strict(f: Files) -> tuple[list[str | Path], str]:
    poses = POSES.replace(f"{T0 + 3}.0,10.0,", f"{T0 + 3}.0,{BIG_FIELD},", 1)
    return [*f.survey(poses=poses), "-o", f.out / "o.osm", "--strict"], \
        "poses.csv:5: a field of over 131,072 characters"


@case
def poses_header_over_the_csv_limit(f: Files) -> tuple[list[str | Path], str]:
    return [*f.survey(poses="t,x,y," + BIG_FIELD + "\n" + POSES), "-o", f.out / "o.osm"], \
        "poses.csv:1: cannot read the header line: a field of over 131,072 characters"


@case
def wigle_header_over_the_csv_limit(f: Files) -> tuple[list[str | Path], str]:
    wigle = "WigleWifi-1.6,appRelease=2.70\nMAC,SSID,AuthMode,FirstSeen,Channel,RSSI," + BIG_FIELD + "\n"
    return [*f.survey(scans=wigle), "-o", f.out / "o.osm"], \
        "scans.jsonl:2: cannot read the header line: a field of over 131,072 characters"


def test_a_poses_field_over_the_csv_limit_is_a_skipped_row_as_in_a_wigle_file(files: Files,
                                                                             runner: CliRunner) -> None:
    poses = POSES.replace(f"{T0 + 3}.0,10.0,", f"{T0 + 3}.0,{BIG_FIELD},", 1)
    result = runner.invoke(app, [str(a) for a in [*files.survey(poses=poses), "-o", files.out / "o.osm"]])
    assert result.exit_code == 0, result.output[:2000]
    assert result.stderr == "WARNING: " + f"{files.inp / 'poses.csv'}:5: a field of over 131,072 characters " \
        "(row skipped)\n", result.stderr[:2000]
    assert "skipped 1 bad row" in result.stdout


@case
def poses_not_utf8(f: Files) -> tuple[list[str | Path], str]:
    args = f.survey()
    f.write("poses.csv", ("# caf\u00e9\n" + POSES).encode("latin-1"))
    return [*args, "-o", f.out / "o.osm"], "poses.csv: not UTF-8 text"


def test_a_survey_whose_files_start_with_a_bom_is_read(files: Files, runner: CliRunner) -> None:
    args = files.survey()
    for name in ("poses.csv", "scans.jsonl"):
        files.write(name, b"\xef\xbb\xbf" + (files.inp / name).read_bytes())
    result = runner.invoke(app, [str(a) for a in [*args, "-o", files.out / "o.osm"]])
    assert result.exit_code == 0 and not result.stderr, result.output[:2000]
    assert "2 fingerprints from 8 scans" in result.stdout, result.stdout


# -- JSON: scans for localize-scan, evaluate's output for plot --errors --------------------------------

READING = '{"bssid": "02:5a:00:00:00:01", "rssi": -50, "freq": 5180}'


def at(text: str, token: str) -> str:
    """``line:column`` (1-based) of the first ``token`` in ``text``."""
    pos = text.index(token)
    return f"{text.count(chr(10), 0, pos) + 1}:{pos - text.rfind(chr(10), 0, pos)}"


@case
def plot_errors_nested_3000_deep(f: Files) -> tuple[list[str | Path], str]:
    nested = f.write("eval.json", "[" * 3000 + "]" * 3000)
    return ["plot", f.map, "-o", f.out / "x.png", "--errors", nested], \
        "eval.json:1:101: JSON nested too deeply (over 100 levels) (give the output of osmag-tool evaluate"


@case
def scan_nested_3000_deep(f: Files) -> tuple[list[str | Path], str]:
    text = '{"readings": ' + "[" * 3000 + "]" * 3000 + "}"
    scan = f.write("deep.json", text)
    return ["localize-scan", scan, "--map", f.map, "--osm", f.out / "fix.osm"], \
        f"deep.json:1:{text.index('[') + 100}: readings: JSON nested too deeply (over 100 levels)"


@case
def scan_nan_freq(f: Files) -> tuple[list[str | Path], str]:
    text = '{"readings": [\n  ' + READING.replace("5180", "NaN") + "]}"
    scan = f.write("nan.json", text)
    return ["localize-scan", scan, "--map", f.map], \
        f"nan.json:{at(text, 'NaN')}: freq: NaN is not a number JSON allows (write each freq as a whole number of MHz)"


@case
def scan_infinite_rssi(f: Files) -> tuple[list[str | Path], str]:
    text = '{"readings": [' + READING.replace("-50", "-Infinity") + "]}"
    scan = f.write("inf.json", text)
    return ["localize-scan", scan, "--map", f.map], \
        f"inf.json:{at(text, '-Inf')}: rssi: -Infinity is not a number JSON allows (write each rssi as a finite " \
        "number of dBm)"


@case
def scan_rssi_beyond_doubles(f: Files) -> tuple[list[str | Path], str]:
    text = '{"readings": [' + READING.replace("-50", "-5" + "0" * 400 + ".0") + "]}"
    scan = f.write("huge.json", text)
    return ["localize-scan", scan, "--map", f.map], \
        f"huge.json:{at(text, '-500')}: rssi: -5000000000000000000… (404 characters) is not a finite number"


@case
def scan_freq_of_100k_digits(f: Files) -> tuple[list[str | Path], str]:
    text = '{"readings": [' + READING.replace("5180", "1" * 100_000) + "]}"
    scan = f.write("long.json", text)
    return ["localize-scan", scan, "--map", f.map], \
        f"long.json:{at(text, '111')}: freq: 11111111111111111111… is an integer of 100,000 digits, too long"


@case
def scan_not_utf8(f: Files) -> tuple[list[str | Path], str]:
    scan = f.write("latin1.json", ('{"readings": [' + READING + '],\n "site": "caf\u00e9"}').encode("latin-1"))
    return ["localize-scan", scan, "--map", f.map], "latin1.json:2:14: not UTF-8 text (save the file as UTF-8)"


@case
def scan_string_of_100k_characters(f: Files) -> tuple[list[str | Path], str]:
    scan = f.write("bssid.json", '{"readings": [' + READING.replace("02:5a:00:00:00:01", "a" * 100_000) + "]}")
    return ["localize-scan", scan, "--map", f.map], "bssid.json: readings[0].bssid: 'aaaa"


def test_a_scan_or_errors_file_with_a_bom_is_read(files: Files, runner: CliRunner) -> None:
    plain = runner.invoke(app, ["localize-scan", str(files.scan), "--map", str(files.map), "--format", "json"])
    bom = files.write("bom.json", b"\xef\xbb\xbf" + files.scan.read_bytes())
    result = runner.invoke(app, ["localize-scan", str(bom), "--map", str(files.map), "--format", "json"])
    assert result.exit_code == 0 == plain.exit_code, result.output
    assert json.loads(result.stdout) == {**json.loads(plain.stdout), "scan": str(bom)}
    errors = files.write("eval.json", b"\xef\xbb\xbf" + json.dumps({"points": []}).encode())
    result = runner.invoke(app, ["plot", str(files.map), "-o", str(files.out / "x.png"), "--errors", str(errors)])
    assert "not UTF-8" not in result.output and "BOM" not in result.output, result.output


# -- paths: long names, links that loop, devices ----------------------------------------------------

LONG_NAME = "n" * 300 + ".osm"  # over the 255 bytes a file name may have


@case
def output_name_over_255_bytes(f: Files) -> tuple[list[str | Path], str]:
    # How many n's the clipped path shows depends on how deep the temporary folder is.
    return ["normalize", f.map, "-o", f.out / LONG_NAME], \
        "n… (" + f"{len(str(f.out / LONG_NAME)):,} characters): the file name has " \
        f"{len(LONG_NAME):,} bytes, and its folder takes at most 255"


@case
def output_path_over_path_max(f: Files) -> tuple[list[str | Path], str]:
    deep = f.out / ("a/" * 3000 + "x.osm")
    return ["localize-scan", f.scan, "--map", f.map, "--osm", deep], \
        f"… ({len(str(deep)):,} characters): cannot write: File name too long (a name may have 255 bytes"


@case
def input_name_over_255_bytes(f: Files) -> tuple[list[str | Path], str]:
    return ["compact", f.inp / LONG_NAME, "-o", f.out / "c.osm"], "characters): cannot read: File name too long"


@case
def input_symlink_loop(f: Files) -> tuple[list[str | Path], str]:
    (f.inp / "loop.osm").symlink_to("loop2.osm")
    (f.inp / "loop2.osm").symlink_to("loop.osm")
    return ["compact", f.inp / "loop.osm", "-o", f.out / "c.osm"], \
        "loop.osm: cannot read: Too many levels of symbolic links"


@case
def output_symlink_loop(f: Files) -> tuple[list[str | Path], str]:
    (f.out / "loop.osm").symlink_to("loop2.osm")
    (f.out / "loop2.osm").symlink_to("loop.osm")
    args: list[str | Path] = ["compact", f.map, "-o", f.out / "loop.osm", "--overwrite"]
    return args, "loop.osm: is a symbolic link that loops"


@case
def input_dev_zero(f: Files) -> tuple[list[str | Path], str]:
    return ["localize-scan", "/dev/zero", "--map", f.map], "/dev/zero: is a device, not a regular file"


@case
def output_dev_full(f: Files) -> tuple[list[str | Path], str]:
    return ["compact", f.map, "-o", "/dev/full", "--overwrite"], \
        "/dev/full: is a device, not a regular file; it is never replaced"


# -- standard output: a full disk, a reader that goes away (a real file descriptor: a subprocess) -----


def _cli(*args: str | Path, stdout: Any) -> subprocess.Popen[bytes]:
    # From the repository's root, so that its package is the one run.
    return subprocess.Popen([sys.executable, "-m", "osmag_wifi_spec", *map(str, args)], cwd=ROOT,
                            stdout=stdout, stderr=subprocess.PIPE)


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="no /dev/full")
def test_standard_output_on_a_full_disk_is_one_error_line(files: Files) -> None:
    with open("/dev/full", "wb") as full:
        proc = _cli("validate", files.map, stdout=full)
        _, err = proc.communicate()
    assert proc.returncode == 2, err
    assert_one_error_line(err.decode(), "Error: no space left writing standard output (No space left on device; ")


def test_a_reader_that_goes_away_stops_the_command_quietly(files: Files) -> None:
    proc = _cli("validate", files.map, stdout=subprocess.PIPE)
    assert proc.stdout is not None
    proc.stdout.close()  # before the command writes: its first write finds no reader (as after ``| head -1``)
    _, err = proc.communicate()
    assert (proc.returncode, err) == (141, b"")


# -- plot: a coverage grid too fine for memory -------------------------------------------------------


@case
def plot_grid_of_5_cm_on_a_150_m_floor(f: Files) -> tuple[list[str | Path], str, str]:
    pytest.importorskip("matplotlib")  # the grid is checked once drawing starts
    kit = MapKit()
    kit.area("F", [(0, 0), (150, 0), (150, 150), (0, 150)], area_type="structure")
    kit.ap((75, 75), 1, {"5G": [BSSID]})
    big = kit.write(f.inp / "big.osm")
    return ["plot", big, "-o", f.out / "cov.png", "--bssid", BSSID, "--grid", "0.05"], \
        "big.osm: a 0.05 m coverage grid over level 1 would have 9,0", \
        " cells, more than the 1,000,000 a picture may have (give --grid 0.16 or more)"


# -- ids beyond 64 bits: one behaviour whatever their length ----------------------------------------


@pytest.mark.parametrize("digits", [19, 4_299, 4_301, 100_000])
def test_an_id_beyond_64_bits_is_one_finding_whatever_its_length(files: Files, runner: CliRunner,
                                                                 digits: int) -> None:
    # Python's int() refuses 4,301 digits: the file was unreadable (exit 2) there, a finding (exit 1) below.
    huge = "-" + "9" * digits
    text = files.map.read_text(encoding="utf-8")
    path = files.write("huge.osm", text.replace("<node id='-3' ", f"<node id='{huge}' ", 1))
    result = runner.invoke(app, ["validate", str(path), "--format", "json"])
    assert result.exit_code == 1 and not result.stderr, result.output[:2000]
    found = [f for f in json.loads(result.stdout)["files"][0]["findings"] if f["code"] == "ID_OUT_OF_RANGE"]
    assert [(f["line"], len(f["element"]) < 80, len(f["message"]) < 80) for f in found] == [(15, True, True)]
    assert found[0]["message"] == (f"id {huge} does not fit in 64 bits" if digits < 40 else
                                   f"an id of {digits + 1:,} characters does not fit in 64 bits")


# -- XML: entities, deep nesting, encodings ----------------------------------------------------------

XML_HEAD = "<?xml version='1.0' encoding='UTF-8'?>\n"
NODE = "  <node id='-1' lat='31.0' lon='121.0'>\n    <tag k='name' v='{}' />\n  </node>\n"
LAUGHS = "".join(f'<!ENTITY l{i} "{("&l" + str(i - 1) + ";") * 10 if i else "lol"}">\n' for i in range(10))


@case
def xml_billion_laughs(f: Files) -> tuple[list[str | Path], str]:
    text = XML_HEAD + "<!DOCTYPE osm [\n" + LAUGHS + "]>\n<osm version='0.6'>\n" + NODE.format("&l9;") + "</osm>\n"
    path = f.write("laughs.osm", text)
    return ["validate", path], f"laughs.osm:{at(text, '<!ENTITY')}: XML entities expand to too much text"


@case
def xml_external_entity(f: Files) -> tuple[list[str | Path], str, str]:
    text = (XML_HEAD + '<!DOCTYPE osm [<!ENTITY xxe SYSTEM "file:///etc/passwd">]>\n<osm version=\'0.6\'>\n'
            + NODE.format("&xxe;") + "</osm>\n")
    return ["info", f.write("xxe.osm", text)], "xxe.osm:5:", ": malformed XML: Attribute references external entity"


@case
def xml_nested_3000_deep(f: Files) -> tuple[list[str | Path], str]:
    text = XML_HEAD + "<osm version='0.6'>\n" + "<a>" * 3000 + "</a>" * 3000 + "\n</osm>\n"
    return ["validate", f.write("deep.osm", text)], \
        "deep.osm:3:6144: XML nested too deeply (over 2048 levels); JOSM files are 3 levels deep"


@case
def xml_not_utf8(f: Files) -> tuple[list[str | Path], str, str]:
    text = XML_HEAD + "<osm version='0.6'>\n" + NODE.format("caf\u00e9") + "</osm>\n"
    return ["compact", f.write("latin1.osm", text.encode("latin-1")), "-o", f.out / "c.osm"], \
        "latin1.osm:4:", ": malformed XML: Invalid bytes in character encoding"


def test_an_osm_file_with_a_bom_is_read(files: Files, runner: CliRunner) -> None:
    bom = files.write("bom.osm", b"\xef\xbb\xbf" + files.map.read_bytes())
    result = runner.invoke(app, ["validate", str(bom)])
    assert result.exit_code == 0 and not result.stderr, result.output


@pytest.mark.parametrize("ref", ["-" + "9" * 5000, "x", None], ids=["5000-digits", "a-word", "none"])
def test_a_relation_member_of_no_node_id_is_kept_by_compact(files: Files, runner: CliRunner, ref: str | None) -> None:
    member = "<member type='node' role=''" + (f" ref='{ref}'" if ref is not None else "") + " />"
    text = files.map.read_text(encoding="utf-8").replace(
        "</osm>", f"  <relation id='-900' action='modify'>\n    {member}\n  </relation>\n</osm>")
    result = runner.invoke(app, ["compact", str(files.write("rel.osm", text)), "-o", str(files.out / "c.osm")])
    assert result.exit_code == 0, result.output[:2000]
    assert member in (files.out / "c.osm").read_text(encoding="utf-8")


# -- options and outputs -------------------------------------------------------------------------------


@case
def output_is_an_existing_folder(f: Files) -> tuple[list[str | Path], str]:
    return ["normalize", f.map, "-o", f.out], f"{f.out}: is a folder (give the path of a file to write)"


@case
def plot_output_is_an_existing_folder(f: Files) -> tuple[list[str | Path], str]:
    return ["plot", f.map, "-o", f.out, "--overwrite"], f"{f.out}: is a folder (give the path of a file to write)"


@case
def scan_is_a_folder(f: Files) -> tuple[list[str | Path], str]:
    return ["localize-scan", f.out, "--map", f.map, "--osm", f.out / "fix.osm"], f"{f.out}: is a folder, not a file"


@pytest.mark.parametrize(("args", "words"), [
    (["plot", "{map}", "-o", "{out}/x.png", "--grid", "nan"], "nan is not a number of metres from 0.05 to 10"),
    (["simulate", "{map}", "--aps", "{map}", "-o", "{out}/s.osm", "--levels", "9" * 5000],
     "'9999999999999999999999999999999999999999'… (5,000 characters) is not a list of level numbers"),
    (["simulate", "{map}", "--aps", "{map}", "-o", "{out}/s.osm", "--levels", "9" * 4000],
     "… (4,000 characters) is not a level of"),
])
def test_a_bad_option_is_a_usage_error_that_says_why_in_short(files: Files, runner: CliRunner, args: list[str],
                                                                words: str) -> None:
    result = runner.invoke(app, [a.format(map=files.map, out=files.out) for a in args])
    assert result.exit_code == 2, result.output[:2000]
    flat = " ".join(line.strip("│ ") for line in result.stderr.splitlines())
    assert words in flat and len(result.stderr) < 1500 and "Traceback" not in result.output, result.stderr
    assert sorted(files.out.iterdir()) == []


# -- the test of every case above (last, once all are registered) ----------------------------------


@pytest.mark.parametrize("name", sorted(CASES))
def test_hostile_input_is_one_error_line(name: str, files: Files, runner: CliRunner) -> None:
    args, *words = CASES[name](files)
    before, there = _hashes(files.inp), sorted(files.out.iterdir())
    result = runner.invoke(app, [str(a) for a in args])
    assert result.exit_code == 2, (result.exit_code, result.output[:2000])
    assert_one_error_line(result.stderr, *words)
    assert _hashes(files.inp) == before, "an input changed"
    assert sorted(files.out.iterdir()) == there, "a file was left in the output folder"
