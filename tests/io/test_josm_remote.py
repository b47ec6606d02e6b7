"""Sending written files to JOSM's remote control, against a recording server on loopback."""

from __future__ import annotations

import http.server
import threading
import urllib.parse
import urllib.request
from collections.abc import Iterator
from pathlib import Path

import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.io.josm_remote import LOAD_DATA_MAX_BYTES, JosmNotRunning, send_file
from osmag_wifi_spec.tools.main import app


class FakeJosm:
    """Answers like JOSM's remote control and records each request; fetches /import URLs as JOSM does."""

    def __init__(self, status: int = 200) -> None:
        self.requests: list[str] = []
        self.fetched: list[bytes] = []
        outer = self

        class Handler(http.server.BaseHTTPRequestHandler):
            def do_GET(self) -> None:
                outer.requests.append(self.path)
                if self.path.startswith("/import?"):
                    url = self.path.split("&url=", 1)[1]
                    with urllib.request.urlopen(url, timeout=5) as r:
                        outer.fetched.append(r.read())
                body = b"OK\r\n" if status == 200 else b"Remote control is not allowed to do that\r\n"
                self.send_response(status)
                self.send_header("Content-Length", str(len(body)))
                self.end_headers()
                self.wfile.write(body)

            def log_message(self, format: str, *args: object) -> None:
                pass

        self.server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.url = f"http://127.0.0.1:{self.server.server_address[1]}"
        threading.Thread(target=self.server.serve_forever, daemon=True).start()

    def close(self) -> None:
        self.server.shutdown()
        self.server.server_close()

    def query(self, i: int) -> dict[str, str]:
        return dict(urllib.parse.parse_qsl(urllib.parse.urlsplit(self.requests[i]).query, keep_blank_values=True))


@pytest.fixture
def josm() -> Iterator[FakeJosm]:
    fake = FakeJosm()
    yield fake
    fake.close()


def _small_map(tmp_path: Path) -> Path:
    path = tmp_path / "fix.osm"
    path.write_text("<?xml version='1.0' encoding='UTF-8'?>\n<osm version='0.6' upload='never'>\n"
                    "  <node id='-1' lat='31.1' lon='121.5'><tag k='name' v='root &amp; more' /></node>\n</osm>\n",
                    encoding="utf-8")
    return path


def test_a_small_file_goes_in_the_request(josm: FakeJosm, tmp_path: Path) -> None:
    path = _small_map(tmp_path)
    sent = send_file(path, (121.4, 31.0, 121.6, 31.2), base=josm.url)
    assert sent.method == "load_data"
    assert [r.split("?")[0] for r in josm.requests] == ["/version", "/load_data", "/zoom"]
    q = josm.query(1)
    assert q["data"] == path.read_text(encoding="utf-8")  # exactly the file, escapes and all
    assert (q["new_layer"], q["layer_name"], q["upload_policy"]) == ("true", "fix.osm", "never")
    assert josm.query(2) == {"left": "121.4000000", "bottom": "31.0000000", "right": "121.6000000",
                             "top": "31.2000000"}


def test_a_large_file_is_fetched_by_url(josm: FakeJosm, samples: Path) -> None:
    path = samples / "building.osm"
    assert path.stat().st_size > LOAD_DATA_MAX_BYTES
    sent = send_file(path, None, layer_name="survey", base=josm.url)
    assert sent.method == "import"
    imp = josm.requests[1]
    assert imp.startswith("/import?") and "upload_policy=never" in imp and "layer_name=survey" in imp
    assert imp.index("&url=") > imp.index("upload_policy")  # url is the last parameter
    assert josm.fetched == [path.read_bytes()]
    assert len(josm.requests) == 2  # no bounds, no zoom


def test_josm_saying_no_is_reported() -> None:
    fake = FakeJosm(status=403)
    try:
        with pytest.raises(JosmNotRunning, match="JOSM refused /version: HTTP 403"):
            send_file(Path(__file__), None, base=fake.url)
    finally:
        fake.close()


def test_commands_send_their_output_to_josm(josm: FakeJosm, samples: Path, runner: CliRunner, tmp_path: Path,
                                            monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("OSMAG_JOSM_URL", josm.url)
    fix = tmp_path / "fix.osm"
    result = runner.invoke(app, ["localize-scan", str(samples / "scan.json"), "--map", str(samples / "building.osm"),
                                 "--osm", str(fix), "--josm"])
    assert result.exit_code == 0, result.output
    assert "josm: opened" in result.output
    assert josm.query(1)["data"] == fix.read_text(encoding="utf-8")
    zoom = josm.query(2)
    assert float(zoom["left"]) < float(zoom["right"]) and float(zoom["bottom"]) < float(zoom["top"])


def test_without_josm_the_file_is_still_written(samples: Path, runner: CliRunner, tmp_path: Path,
                                                monkeypatch: pytest.MonkeyPatch) -> None:
    closed = FakeJosm()
    url = closed.url
    closed.close()  # nothing listens there now
    monkeypatch.setenv("OSMAG_JOSM_URL", url)
    fix = tmp_path / "fix.osm"
    result = runner.invoke(app, ["localize-scan", str(samples / "scan.json"), "--map", str(samples / "building.osm"),
                                 "--osm", str(fix), "--josm"])
    assert result.exit_code == 0, result.output
    lines = [line for line in result.output.splitlines() if line.startswith("josm:")]
    assert len(lines) == 1 and f"no JOSM answers at {url}" in lines[0] and "it is written" in lines[0]
    assert fix.is_file()


@pytest.mark.parametrize("command", ["localize-aps", "import-fingerprints", "normalize", "localize-scan"])
def test_every_command_that_writes_a_map_takes_josm(runner: CliRunner, command: str) -> None:
    result = runner.invoke(app, [command, "--help"], terminal_width=200)
    assert result.exit_code == 0 and "--josm" in result.output


def test_normalize_sends_its_output(josm: FakeJosm, samples: Path, runner: CliRunner, tmp_path: Path,
                                    monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("OSMAG_JOSM_URL", josm.url)
    out = tmp_path / "normalized.osm"
    result = runner.invoke(app, ["normalize", str(samples / "building.osm"), "-o", str(out), "--josm"])
    assert result.exit_code == 0, result.output
    assert josm.fetched == [out.read_bytes()]  # 99 kB: fetched by URL
