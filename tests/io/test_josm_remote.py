"""Sending written files to JOSM's remote control: against a recording server on loopback, and real JOSM."""

from __future__ import annotations

import http.server
import re
import threading
import time
import urllib.error
import urllib.parse
import urllib.request
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
from lxml import etree
from typer.testing import CliRunner, Result

from osmag_wifi_spec.io import josm_remote
from osmag_wifi_spec.io.josm_remote import LOAD_DATA_MAX_BYTES, JosmNoAnswer, JosmRefused, send_file
from osmag_wifi_spec.tools.main import app
from tests.josm.remote import START_TIMEOUT_S, GuiJosm, xvfb

FORBIDDEN = "<!DOCTYPE html><html><body><h1>HTTP Error 403: Forbidden</h1><p>RemoteControl: '{}' forbidden by {}</p></body></html>"


class FakeJosm:
    """Answers like JOSM's remote control and records each request; fetches /import URLs as JOSM does.

    ``answers`` maps a command (``/open_file``) to its HTTP status and body; ``delays`` holds
    commands back that long, as JOSM does while its confirmation dialog is open.
    """

    def __init__(self, status: int = 200, *, answers: dict[str, tuple[int, str]] | None = None,
                 delays: dict[str, float] | None = None) -> None:
        self.requests: list[str] = []
        self.fetched: list[bytes] = []
        self.most_at_once = 0
        self._at_once = 0
        self._lock = threading.Lock()
        self._release = threading.Event()
        outer = self

        class Handler(http.server.BaseHTTPRequestHandler):
            def do_GET(self) -> None:
                command = self.path.split("?")[0]
                with outer._lock:
                    outer.requests.append(self.path)
                    outer._at_once += 1
                    outer.most_at_once = max(outer.most_at_once, outer._at_once)
                try:
                    outer._release.wait((delays or {}).get(command, 0))
                    code, text = (answers or {}).get(command, (status, ""))
                    if code == 200 and self.path.startswith("/import?"):
                        url = self.path.split("&url=", 1)[1]
                        with urllib.request.urlopen(url, timeout=5) as r:
                            outer.fetched.append(r.read())
                    body = (text or ("OK\r\n" if code == 200 else "Remote control is not allowed to do that\r\n")
                            ).encode("utf-8")
                finally:
                    # Answered from here on: the client may send its next request before this thread
                    # writes the last byte, which is no second request while one waits.
                    with outer._lock:
                        outer._at_once -= 1
                self.send_response(code)
                self.send_header("Content-Length", str(len(body)))
                self.end_headers()
                self.wfile.write(body)

            def log_message(self, format: str, *args: object) -> None:
                pass

        self.server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.url = f"http://127.0.0.1:{self.server.server_address[1]}"
        threading.Thread(target=self.server.serve_forever, args=(0.05,), daemon=True).start()

    def close(self) -> None:
        self._release.set()
        self.server.shutdown()
        self.server.server_close()

    def commands(self) -> list[str]:
        return [r.split("?")[0] for r in self.requests]

    def query(self, i: int) -> dict[str, str]:
        return dict(urllib.parse.parse_qsl(urllib.parse.urlsplit(self.requests[i]).query, keep_blank_values=True))


@pytest.fixture
def josm() -> Iterator[FakeJosm]:
    fake = FakeJosm()
    yield fake
    fake.close()


@pytest.fixture
def fake_josm() -> Iterator[Callable[..., FakeJosm]]:
    """A FakeJosm with the given answers and delays, closed after the test."""
    made: list[FakeJosm] = []

    def make(**kwargs: Any) -> FakeJosm:
        made.append(FakeJosm(**kwargs))
        return made[-1]

    yield make
    for fake in made:
        fake.close()


#: JOSM's answer to open_file while Preferences > Remote Control > "Open local files" is off.
OPEN_FILES_OFF = {"/open_file": (403, FORBIDDEN.format("open_file", "preferences"))}


def _small_map(tmp_path: Path, upload: str = " upload='never'") -> Path:
    path = tmp_path / "fix.osm"
    path.write_text(f"<?xml version='1.0' encoding='UTF-8'?>\n<osm version='0.6'{upload}>\n"
                    "  <node id='-1' lat='31.1' lon='121.5'><tag k='name' v='root &amp; more' /></node>\n</osm>\n",
                    encoding="utf-8")
    return path


def test_a_file_marked_upload_never_is_opened_as_the_file(josm: FakeJosm, tmp_path: Path,
                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    path = _small_map(tmp_path)
    monkeypatch.chdir(tmp_path)
    sent = send_file(Path("fix.osm"), (121.4, 31.0, 121.6, 31.2), base=josm.url)
    assert (sent.method, sent.fallback) == ("open_file", None)
    assert josm.commands() == ["/version", "/open_file", "/zoom"]
    assert josm.query(1) == {"filename": str(path.resolve())}  # absolute: JOSM runs elsewhere
    assert josm.query(2) == {"left": "121.4000000", "bottom": "31.0000000", "right": "121.6000000",
                             "top": "31.2000000"}


def test_an_odd_path_reaches_josm_intact(josm: FakeJosm, tmp_path: Path) -> None:
    folder = tmp_path / "a b&c=d+é"
    folder.mkdir()
    path = _small_map(folder)
    send_file(path, None, base=josm.url)
    assert josm.query(1) == {"filename": str(path.resolve())}


def test_without_open_files_a_small_copy_goes_in_the_request(fake_josm: Callable[..., FakeJosm],
                                                             tmp_path: Path) -> None:
    josm = fake_josm(answers=OPEN_FILES_OFF)
    path = _small_map(tmp_path)
    sent = send_file(path, (121.4, 31.0, 121.6, 31.2), base=josm.url)
    assert sent.method == "load_data" and sent.open_file_refused
    assert sent.fallback == "JOSM refused /open_file: HTTP 403 RemoteControl: 'open_file' forbidden by preferences"
    assert josm.commands() == ["/version", "/open_file", "/load_data", "/zoom"]
    q = josm.query(2)
    assert q["data"] == path.read_text(encoding="utf-8")  # exactly the file, escapes and all
    assert (q["new_layer"], q["layer_name"], q["upload_policy"]) == ("true", "fix.osm", "never")


@pytest.mark.parametrize("upload", ["", " upload='false'", " upload='true'"])
def test_a_file_that_may_be_uploaded_goes_as_a_copy_that_may_not(josm: FakeJosm, tmp_path: Path,
                                                                 upload: str) -> None:
    # open_file takes no upload policy: JOSM would take the file's own.
    sent = send_file(_small_map(tmp_path, upload), None, base=josm.url)
    assert josm.commands() == ["/version", "/load_data"]
    assert josm.query(1)["upload_policy"] == "never"
    assert sent.fallback and "upload='never'" in sent.fallback and not sent.open_file_refused


def test_a_large_copy_is_fetched_by_url(fake_josm: Callable[..., FakeJosm], samples: Path) -> None:
    josm = fake_josm(answers=OPEN_FILES_OFF)
    path = samples / "building.osm"
    assert path.stat().st_size > LOAD_DATA_MAX_BYTES
    sent = send_file(path, None, layer_name="survey", base=josm.url)
    assert sent.method == "import"
    imp = josm.requests[2]
    assert imp.startswith("/import?") and "upload_policy=never" in imp and "layer_name=survey" in imp
    assert imp.index("&url=") > imp.index("upload_policy")  # url is the last parameter
    assert josm.fetched == [path.read_bytes()]
    assert len(josm.requests) == 3  # no bounds, no zoom


def test_josm_saying_no_is_reported() -> None:
    fake = FakeJosm(status=403)
    try:
        with pytest.raises(JosmRefused, match="JOSM refused /version: HTTP 403"):
            send_file(Path(__file__), None, base=fake.url)
    finally:
        fake.close()


def test_a_person_saying_no_to_open_file_is_not_asked_again(fake_josm: Callable[..., FakeJosm],
                                                            tmp_path: Path) -> None:
    josm = fake_josm(answers={"/open_file": (403, FORBIDDEN.format("open_file", "user's choice"))})
    with pytest.raises(JosmRefused, match="forbidden by user's choice") as caught:
        send_file(_small_map(tmp_path), (121.4, 31.0, 121.6, 31.2), base=josm.url)
    assert caught.value.by_user
    assert josm.commands() == ["/version", "/open_file"]  # no copy, no zoom


@pytest.fixture
def quick_notice(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(josm_remote, "NOTICE_AFTER_S", 0.05)


def test_a_request_held_for_confirmation_is_told_and_waited_for(fake_josm: Callable[..., FakeJosm],
                                                                tmp_path: Path, quick_notice: None) -> None:
    # Beyond the 5 s the connection may take: a person answers the dialog.
    josm = fake_josm(delays={"/open_file": 0.5, "/zoom": 0.5})
    told: list[str] = []
    sent = send_file(_small_map(tmp_path), (121.4, 31.0, 121.6, 31.2), base=josm.url, on_wait=told.append)
    assert sent.method == "open_file" and sent.zoom_error is None
    assert told == ["/open_file", "/zoom"]
    assert josm.commands() == ["/version", "/open_file", "/zoom"]
    assert josm.most_at_once == 1  # never a second request while one waits


def test_a_quick_answer_is_not_told(josm: FakeJosm, tmp_path: Path) -> None:
    told: list[str] = []
    send_file(_small_map(tmp_path), (121.4, 31.0, 121.6, 31.2), base=josm.url, on_wait=told.append)
    assert told == []


def test_a_slow_no_came_from_a_person(fake_josm: Callable[..., FakeJosm], tmp_path: Path,
                                      quick_notice: None) -> None:
    josm = fake_josm(answers={"/open_file": (403, "")}, delays={"/open_file": 0.5})
    with pytest.raises(JosmRefused) as caught:
        send_file(_small_map(tmp_path), None, base=josm.url)
    assert caught.value.by_user and josm.commands() == ["/version", "/open_file"]


def test_no_answer_in_time_sends_nothing_more(fake_josm: Callable[..., FakeJosm], tmp_path: Path,
                                              quick_notice: None, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(josm_remote, "CONFIRM_TIMEOUT_S", 0.3)
    josm = fake_josm(delays={"/open_file": 30})
    with pytest.raises(JosmNoAnswer, match="did not answer /open_file"):
        send_file(_small_map(tmp_path), (121.4, 31.0, 121.6, 31.2), base=josm.url)
    assert josm.commands() == ["/version", "/open_file"]


def test_a_refused_zoom_still_counts_the_layer_open(fake_josm: Callable[..., FakeJosm], tmp_path: Path) -> None:
    josm = fake_josm(answers={"/zoom": (403, FORBIDDEN.format("zoom", "preferences"))})
    sent = send_file(_small_map(tmp_path), (121.4, 31.0, 121.6, 31.2), base=josm.url)
    assert sent.method == "open_file" and sent.zoom_error and "/zoom" in sent.zoom_error


def _localize(runner: CliRunner, samples: Path, fix: Path) -> Result:
    return runner.invoke(app, ["localize-scan", str(samples / "scan.json"), "--map", str(samples / "building.osm"),
                               "--osm", str(fix), "--josm"])


def _josm_lines(result: Result) -> list[str]:
    return [line for line in result.output.splitlines() if line.startswith("josm:")]


def test_commands_send_their_output_to_josm(josm: FakeJosm, samples: Path, runner: CliRunner, tmp_path: Path,
                                            monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("OSMAG_JOSM_URL", josm.url)
    fix = tmp_path / "fix.osm"
    result = _localize(runner, samples, fix)
    assert result.exit_code == 0, result.output
    assert _josm_lines(result) == [f"josm: opened {fix} as a new layer (open_file) and zoomed to it"]
    assert josm.query(1) == {"filename": str(fix.resolve())}
    zoom = josm.query(2)
    assert float(zoom["left"]) < float(zoom["right"]) and float(zoom["bottom"]) < float(zoom["top"])


def test_a_copy_is_said_to_be_one(fake_josm: Callable[..., FakeJosm], samples: Path, runner: CliRunner,
                                  tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    josm = fake_josm(answers=OPEN_FILES_OFF)
    monkeypatch.setenv("OSMAG_JOSM_URL", josm.url)
    fix = tmp_path / "fix.osm"
    result = _localize(runner, samples, fix)
    assert result.exit_code == 0, result.output
    opened, note = _josm_lines(result)
    assert opened == f"josm: opened {fix} as a new layer (load_data) and zoomed to it"
    assert "a copy, not linked to the file" in note and "forbidden by preferences" in note
    assert "Open local files" in note
    assert josm.query(2)["data"] == fix.read_text(encoding="utf-8")


def test_the_command_says_it_waits_for_a_confirmation(fake_josm: Callable[..., FakeJosm], samples: Path,
                                                      runner: CliRunner, tmp_path: Path, quick_notice: None,
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    josm = fake_josm(delays={"/open_file": 0.5})
    monkeypatch.setenv("OSMAG_JOSM_URL", josm.url)
    fix = tmp_path / "fix.osm"
    result = _localize(runner, samples, fix)
    assert result.exit_code == 0, result.output
    assert _josm_lines(result) == ["josm: waiting for you to confirm in JOSM… (/open_file, up to 120 s)",
                                   f"josm: opened {fix} as a new layer (open_file) and zoomed to it"]


def test_the_command_reports_a_persons_no_as_such(fake_josm: Callable[..., FakeJosm], samples: Path,
                                                  runner: CliRunner, tmp_path: Path,
                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    josm = fake_josm(answers={"/open_file": (403, FORBIDDEN.format("open_file", "user's choice"))})
    monkeypatch.setenv("OSMAG_JOSM_URL", josm.url)
    fix = tmp_path / "fix.osm"
    result = _localize(runner, samples, fix)
    assert result.exit_code == 0, result.output
    (line,) = _josm_lines(result)
    assert "JOSM refused /open_file" in line and "you said no in JOSM" in line and "is written, not opened" in line
    assert "no JOSM answers" not in line


def test_without_josm_the_file_is_still_written(samples: Path, runner: CliRunner, tmp_path: Path,
                                                monkeypatch: pytest.MonkeyPatch) -> None:
    closed = FakeJosm()
    url = closed.url
    closed.close()  # nothing listens there now
    monkeypatch.setenv("OSMAG_JOSM_URL", url)
    fix = tmp_path / "fix.osm"
    result = _localize(runner, samples, fix)
    assert result.exit_code == 0, result.output
    lines = _josm_lines(result)
    assert len(lines) == 1 and f"no JOSM answers at {url}" in lines[0] and "it is written" in lines[0]
    assert fix.is_file()


@pytest.mark.parametrize("command", ["localize-aps", "import-fingerprints", "normalize", "localize-scan"])
def test_every_command_that_writes_a_map_takes_josm(runner: CliRunner, command: str) -> None:
    result = runner.invoke(app, [command, "--help"], terminal_width=200)
    assert result.exit_code == 0 and "--josm" in result.output


def test_normalize_sends_its_output(fake_josm: Callable[..., FakeJosm], samples: Path, runner: CliRunner,
                                    tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    josm = fake_josm(answers=OPEN_FILES_OFF)
    monkeypatch.setenv("OSMAG_JOSM_URL", josm.url)
    out = tmp_path / "normalized.osm"
    result = runner.invoke(app, ["normalize", str(samples / "building.osm"), "-o", str(out), "--josm"])
    assert result.exit_code == 0, result.output
    assert josm.commands()[1:3] == ["/open_file", "/import"]
    assert josm.fetched == [out.read_bytes()]  # 99 kB: fetched by URL


# -- against real JOSM, its GUI under Xvfb ---------------------------------------------------------


@dataclass
class RealJosms:
    confirm: GuiJosm  # opens local files, and asks before each request
    closed: GuiJosm  # may not open local files (JOSM's default), asks nothing


@pytest.fixture(scope="module")
def real_josm(josm_gui_installed: None, tmp_path_factory: pytest.TempPathFactory) -> Iterator[RealJosms]:
    with xvfb() as display:
        started: list[GuiJosm] = []
        try:
            for name, options in (("confirm", {"confirm": True}), ("closed", {"open_files": False})):
                started.append(GuiJosm(tmp_path_factory.mktemp(f"josm-{name}"), display, **options))
            for josm in started:  # they start side by side
                josm.wait_ready()
            yield RealJosms(*started)
        finally:
            for josm in started:
                josm.stop()


def _josm_like_map(samples: Path, tmp_path: Path) -> Path:
    """The sample with ids as a JOSM session hands them out (-9000001, -9000002, ...).

    JOSM keeps a file's negative id only below every id it has handed out of that type, and its
    start-up alone hands out over 100,000: the sample's -1, -2 ... would be renumbered in any case.
    """
    text = (samples / "building.osm").read_text(encoding="utf-8")
    text = re.sub(r"\b(id|ref)='-(\d+)'", lambda m: f"{m[1]}='-{9_000_000 + int(m[2])}'", text)
    path = tmp_path / "josm-like.osm"
    path.write_text(text, encoding="utf-8")
    return path


def _ids(path: Path) -> tuple[set[tuple[str, str]], str | None]:
    root = etree.parse(str(path)).getroot()
    return {(e.tag, e.get("id")) for e in root if e.tag in ("node", "way", "relation")}, root.get("upload")


def _layer_as_josm_holds_it(josm: GuiJosm, layer: str) -> Path:
    """The layer's data as JOSM writes it: add a node far off, then read JOSM's autosave of the layer."""
    # As long as JOSM may take to start: on a busy machine (or beside pytest -n's other worker) loading is slow too.
    deadline = time.monotonic() + START_TIMEOUT_S
    while True:  # JOSM answers 400 until the file has loaded and is the edit layer
        try:
            with urllib.request.urlopen(josm.url + "/add_node?lat=31.3&lon=121.8", timeout=60) as r:
                r.read()
            break
        except urllib.error.HTTPError:
            if time.monotonic() > deadline:
                raise
            time.sleep(0.2)
    while not josm.autosaved(layer):
        assert time.monotonic() < deadline, f"JOSM did not autosave {layer}"
        time.sleep(0.2)
    time.sleep(0.5)  # the file may still be being written
    return josm.autosaved(layer)[-1]


@pytest.mark.josm
def test_real_josm_waits_for_confirmation_and_opens_the_file_with_its_ids(
        real_josm: RealJosms, samples: Path, runner: CliRunner, tmp_path: Path,
        monkeypatch: pytest.MonkeyPatch) -> None:
    josm = real_josm.confirm
    monkeypatch.setenv("OSMAG_JOSM_URL", josm.url)
    monkeypatch.setattr(josm_remote, "NOTICE_AFTER_S", 0.5)  # each dialog stays open longer than that
    out = tmp_path / "normalized.osm"
    with josm.answering([], after_s=1.0) as pressed:
        result = runner.invoke(app, ["normalize", str(_josm_like_map(samples, tmp_path)), "-o", str(out), "--josm"])
        assert result.exit_code == 0, result.output
        assert _josm_lines(result) == [
            *(f"josm: waiting for you to confirm in JOSM… ({r}, up to 120 s)" for r in ("/version", "/open_file",
                                                                                       "/zoom")),
            f"josm: opened {out} as a new layer (open_file) and zoomed to it"]
        assert pressed == ["Return"] * 3
        assert f"Open file: {out.resolve()} " in josm.log()
        held, held_upload = _ids(_layer_as_josm_holds_it(josm, out.name))
    ids, upload = _ids(out)
    assert ids <= held and len(held - ids) == 1  # every id as in the file, plus the added node
    assert (upload, held_upload) == ("never", "never")  # JOSM took the file's upload policy


@pytest.mark.josm
def test_real_josm_a_persons_no_is_final(real_josm: RealJosms, samples: Path, runner: CliRunner, tmp_path: Path,
                                         monkeypatch: pytest.MonkeyPatch) -> None:
    josm = real_josm.confirm
    monkeypatch.setenv("OSMAG_JOSM_URL", josm.url)
    before = len(josm.received())
    fix = tmp_path / "refused.osm"
    with josm.answering(["Return", "Escape"]) as pressed:  # yes to /version, no to /open_file
        result = _localize(runner, samples, fix)
    assert result.exit_code == 0, result.output
    (line,) = [line for line in _josm_lines(result) if "waiting" not in line]
    assert line.startswith("josm: JOSM refused /open_file: HTTP 403 RemoteControl: 'open_file' forbidden by user's")
    assert "you said no in JOSM" in line
    assert pressed == ["Return", "Escape"]
    assert [r.split("?")[0] for r in josm.received()[before:]] == ["/version", "/open_file"]  # no copy, no zoom


@pytest.mark.josm
def test_real_josm_without_open_files_gets_a_copy(real_josm: RealJosms, samples: Path, runner: CliRunner,
                                                  tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    josm = real_josm.closed
    monkeypatch.setenv("OSMAG_JOSM_URL", josm.url)
    out = tmp_path / "normalized.osm"
    result = runner.invoke(app, ["normalize", str(_josm_like_map(samples, tmp_path)), "-o", str(out), "--josm"])
    assert result.exit_code == 0, result.output
    opened, note = _josm_lines(result)
    assert opened == f"josm: opened {out} as a new layer (import) and zoomed to it"
    assert "'open_file' forbidden by preferences" in note and "Open local files" in note
    assert [r.split("?")[0] for r in josm.received()] == ["/version", "/open_file", "/import", "/zoom"]
    held, held_upload = _ids(_layer_as_josm_holds_it(josm, out.name))
    assert _ids(out)[0] <= held  # a copy keeps the ids as the file does: JOSM reads both alike
    assert held_upload == "never"  # and is no more uploadable than the file


@pytest.mark.josm
def test_real_josm_renumbers_small_ids_whichever_way(real_josm: RealJosms, samples: Path, runner: CliRunner,
                                                     tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # What the README says of ids: JOSM's start-up has handed out -1, -2 ... already.
    josm = real_josm.closed
    monkeypatch.setenv("OSMAG_JOSM_URL", josm.url)
    fix = tmp_path / "fix.osm"
    result = _localize(runner, samples, fix)
    assert result.exit_code == 0, result.output
    ids, _ = _ids(fix)
    held, _ = _ids(_layer_as_josm_holds_it(josm, fix.name))
    assert ids == {("node", "-1"), ("node", "-2")} and not ids & held


def test_validate_opens_its_geojson_findings_and_zooms_to_them(josm: FakeJosm, runner: CliRunner, tmp_path: Path,
                                                              monkeypatch: pytest.MonkeyPatch) -> None:
    from tests.mapkit import two_rooms

    monkeypatch.setenv("OSMAG_JOSM_URL", josm.url)
    kit = two_rooms()
    ap = kit.ap((30, 40), 1, {"5G": ["02:00:00:00:00:01"]})
    out = tmp_path / "findings.geojson"
    result = runner.invoke(app, ["validate", str(kit.write(tmp_path / "m.osm")), "--josm", "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert josm.commands() == ["/version", "/open_file", "/zoom"]
    assert josm.query(1) == {"filename": str(out.resolve())}
    zoom = josm.query(2)
    assert float(zoom["left"]) < float(ap.attrs["lon"]) < float(zoom["right"])
    assert float(zoom["bottom"]) < float(ap.attrs["lat"]) < float(zoom["top"])


def test_geojson_goes_by_url_when_open_files_is_off(fake_josm: Callable[..., FakeJosm], tmp_path: Path) -> None:
    josm = fake_josm(answers=OPEN_FILES_OFF)
    path = tmp_path / "findings.geojson"
    path.write_text('{"type": "FeatureCollection", "features": []}\n')
    sent = send_file(path, None, base=josm.url)
    assert sent.method == "import"  # load_data takes OSM XML only
    assert josm.requests[2].split("&url=")[1].endswith("/findings.geojson")  # JOSM's GeoJSON URL pattern
    assert josm.fetched == [path.read_bytes()]
