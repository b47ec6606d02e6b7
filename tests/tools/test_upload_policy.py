"""Maps we write with WiFi data carry upload='never', so JOSM will not upload them to OpenStreetMap."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.recording import export_recording
from osmag_wifi_spec.model.wifi_edit import holds_wifi_data, keep_off_openstreetmap
from osmag_wifi_spec.tools.main import app
from tests.conftest import SAMPLES
from tests.mapkit import two_rooms
from tests.surveykit import strip_fingerprints

#: Every command that writes a map back, with the outputs it writes ({open}: the sample without upload='never').
COMMANDS = {
    "normalize": (["normalize", "{open}", "-o", "{tmp}/out.osm"], ["out.osm"]),
    "compact": (["compact", "{open}", "-o", "{tmp}/out.osm"], ["out.osm"]),
    "fit-model": (["fit-model", "{open}", "--aps", "{open}", "-o", "{tmp}/out.osm"], ["out.osm"]),
    "calibrate": (["calibrate", "{open}", "--scans", "{open}", "-o", "{tmp}/out.osm"], ["out.osm"]),
    "localize-aps": (["localize-aps", "{open}", "-o", "{tmp}/out.osm"], ["out.osm"]),
    "simulate": (["simulate", "{open}", "--aps", "{open}", "-o", "{tmp}/out.osm", "-n", "40", "--truth-out",
                  "{tmp}/truth.osm"], ["out.osm", "truth.osm"]),
    "import-fingerprints": (["import-fingerprints", "{bare}", "--scans", "{tmp}/scans.jsonl", "--poses",
                             "{tmp}/poses.csv", "-o", "{tmp}/out.osm"], ["out.osm"]),
}


@pytest.fixture
def inputs(tmp_path: Path) -> dict[str, str]:
    """The sample with an uploadable header, and a survey of its fingerprints to import onto it without them."""
    text = (SAMPLES / "building.osm").read_text(encoding="utf-8")
    assert " upload='never'" in text
    open_map = tmp_path / "open.osm"
    open_map.write_text(text.replace(" upload='never'", "", 1), encoding="utf-8")
    export_recording(OsmAgMap.from_document(read_osm(open_map)), tmp_path / "scans.jsonl", tmp_path / "poses.csv")
    bare = strip_fingerprints(open_map, tmp_path / "bare.osm")
    assert read_osm(bare).upload is None
    return {"open": str(open_map), "bare": str(bare), "tmp": str(tmp_path)}


@pytest.mark.parametrize("command", COMMANDS)
def test_outputs_with_wifi_data_are_never_uploaded(command: str, inputs: dict[str, str], runner: CliRunner,
                                                   tmp_path: Path) -> None:
    args, outputs = COMMANDS[command]
    result = runner.invoke(app, [a.format(**inputs) for a in args])
    assert result.exit_code == 0, result.output
    for name in outputs:
        head = (tmp_path / name).read_bytes().split(b"\n")[1]
        assert head == b"<osm version='0.6' generator='osmag-wifi' upload='never'>", (command, name)
    assert "upload" not in result.output  # nothing extra is printed


@pytest.mark.parametrize("command", COMMANDS)
def test_allow_upload_keeps_the_inputs_header(command: str, inputs: dict[str, str], runner: CliRunner,
                                              tmp_path: Path) -> None:
    args, outputs = COMMANDS[command]
    result = runner.invoke(app, [*(a.format(**inputs) for a in args), "--allow-upload"])
    assert result.exit_code == 0, result.output
    for name in outputs:
        assert read_osm(tmp_path / name).upload is None, (command, name)
    help_text = " ".join(runner.invoke(app, [command, "--help"]).stdout.split())
    assert "--allow-upload" in help_text and "OpenStreetMap" in help_text


def test_normalize_says_when_only_the_header_changed(inputs: dict[str, str], runner: CliRunner,
                                                     tmp_path: Path) -> None:
    src = tmp_path / "canonical.osm"
    doc = read_osm(Path(inputs["open"]))
    for el in doc.elements("node"):  # the sample's WiFi nodes, with the level normalize would add
        if el.get("osmAG:node:type") in ("AP", "fingerprint") and el.get("level") is None:
            el.set_tag("level", el.get("osmAG:WiFi:AP:level") or el.get("osmAG:WiFi:Fingerprint:Floor") or "")
    doc.write(src)
    out = tmp_path / "out.osm"
    result = runner.invoke(app, ["normalize", str(src), "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert result.stdout.splitlines()[0].endswith(f"wrote {out}, unchanged but for upload='never'")
    assert out.read_bytes() == src.read_bytes().replace(b"generator='osmag-wifi'>",
                                                        b"generator='osmag-wifi' upload='never'>", 1)
    # In place, a map with nothing to normalize is not rewritten, its header neither.
    before = src.read_bytes()
    again = runner.invoke(app, ["normalize", str(src), "--in-place"])
    assert again.exit_code == 0 and again.stdout.rstrip().endswith("file not rewritten")
    assert src.read_bytes() == before


def test_a_map_without_wifi_tags_keeps_its_header() -> None:
    kit = two_rooms()
    kit.doc.osm_attrs.pop("upload")
    assert not holds_wifi_data(kit.doc) and not keep_off_openstreetmap(kit.doc) and kit.doc.upload is None
    kit.node((2, 2), [("osmAG:WIFI:Yaw", "1.0")], shared=False)  # any WiFi key, in any spelling
    assert holds_wifi_data(kit.doc) and keep_off_openstreetmap(kit.doc) and kit.doc.upload == "never"
    assert not keep_off_openstreetmap(kit.doc)  # already never: nothing to change
