"""Open a written map in a running JOSM, through its remote control (127.0.0.1:8111).

JOSM's remote control answers plain GET requests.  The file is opened as
File > Open does (``/open_file``): the layer is the file, named after it,
and saving in JOSM writes back to it.  JOSM only allows that with
Preferences > Remote Control > "Open local files" (off by default), and it
takes no upload policy, so it is used only for files marked
``upload='never'``.  Otherwise a copy goes in: a small file in the request
itself (``/load_data``), a larger one fetched by URL (``/import``) from a
loopback HTTP server of our own until JOSM has read it; those layers are
marked ``upload_policy=never``.  Then ``/zoom`` shows the data.

With "Confirm all Remote Control actions manually", JOSM answers a request
only once the person has clicked in its dialog: nothing listening fails
fast (the connection), an answer may take up to :data:`CONFIRM_TIMEOUT_S`,
and no request is sent while another still waits.
"""

from __future__ import annotations

import html
import http.client
import http.server
import io
import os
import re
import select
import threading
import urllib.parse
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from lxml import etree

from osmag_wifi_spec.errors import OsmAgError

#: Where JOSM listens; ``OSMAG_JOSM_URL`` points elsewhere (another port, a test server).
DEFAULT_URL = "http://127.0.0.1:8111"
#: Files up to this size go in the request itself (``/load_data``).
LOAD_DATA_MAX_BYTES = 64_000
#: How long to wait for the connection (s): when no JOSM runs, this fails at once or after this.
TIMEOUT_S = 5.0
#: How long to wait for JOSM's answer once connected (s): time for a person to confirm.
CONFIRM_TIMEOUT_S = 120.0
#: After this long without an answer, JOSM is most likely showing its confirmation dialog (s).
NOTICE_AFTER_S = 2.0
#: How long JOSM may take to fetch a served file after it said yes (s).
FETCH_TIMEOUT_S = 60.0


class JosmRemoteError(OsmAgError, OSError):
    """JOSM's remote control could not be reached, said no, or did not answer."""


class JosmNotRunning(JosmRemoteError):
    """Nothing answers on the remote-control port."""


class JosmRefused(JosmRemoteError):
    """JOSM answered a request with an HTTP error; ``by_user`` when a person said no."""

    def __init__(self, message: str, *, by_user: bool) -> None:
        super().__init__(message)
        self.by_user = by_user


class JosmNoAnswer(JosmRemoteError):
    """JOSM took the request but did not answer in time (a dialog may still be open there)."""


@dataclass
class Sent:
    """What was sent to JOSM: the request paths in order, how the file went, and what fell short."""

    url: str
    requests: list[str] = field(default_factory=list)
    #: ``open_file``, ``load_data`` or ``import``.
    method: str = ""
    #: Why the file went in as a copy instead of through ``open_file`` (None when it did not).
    fallback: str | None = None
    #: JOSM refused ``open_file`` by its preferences (or does not know it): a copy went in instead.
    open_file_refused: bool = False
    #: Why the view was not moved to the data (None when it was, or when there were no bounds).
    zoom_error: str | None = None


def remote_url() -> str:
    """JOSM's remote-control address."""
    return os.environ.get("OSMAG_JOSM_URL", DEFAULT_URL).rstrip("/")


def send_file(path: Path, bounds: tuple[float, float, float, float] | None, *,
              layer_name: str | None = None, base: str | None = None,
              on_wait: Callable[[str], None] | None = None) -> Sent:
    """Open ``path`` as a new layer in a running JOSM and zoom to ``bounds`` (min_lon, min_lat, max_lon, max_lat).

    ``layer_name`` names a copy's layer; a file opened with ``open_file`` is named after the file.
    ``on_wait(request)`` is called when JOSM has not answered a request after
    :data:`NOTICE_AFTER_S`, i.e. it waits for the person to confirm.

    Raises
    ------
    JosmRemoteError
        When nothing answers on the remote-control port, JOSM says no, or it does not answer in time.
    """
    base = base or remote_url()
    sent = Sent(base)
    _get(base, "/version", sent, on_wait)
    data = path.read_bytes()
    # JOSM 18646 marks a GeoJSON layer upload-discouraged itself (GeoJSONReader).
    if is_geojson(path) or _upload_policy(data) == "never":
        try:
            _get(base, "/open_file?" + urllib.parse.urlencode({"filename": str(path.resolve())}), sent, on_wait)
            sent.method = "open_file"
        except JosmRefused as exc:
            if exc.by_user:
                raise
            sent.fallback, sent.open_file_refused = str(exc), True  # "Open local files" is off
    else:
        sent.fallback = "the file is not marked upload='never' and open_file cannot mark the layer"
    if not sent.method:
        _send_copy(base, path, data, layer_name or path.name, sent, on_wait)
    if bounds is not None:
        left, bottom, right, top = bounds
        try:
            _get(base, "/zoom?" + urllib.parse.urlencode(
                {"left": f"{left:.7f}", "bottom": f"{bottom:.7f}", "right": f"{right:.7f}", "top": f"{top:.7f}"}),
                sent, on_wait)
        except JosmRemoteError as exc:
            sent.zoom_error = str(exc)  # the layer is open all the same
    return sent


def _send_copy(base: str, path: Path, data: bytes, name: str, sent: Sent,
               on_wait: Callable[[str], None] | None) -> None:
    head = {"new_layer": "true", "layer_name": name, "upload_policy": "never"}
    if len(data) <= LOAD_DATA_MAX_BYTES and not is_geojson(path):  # load_data takes OSM XML only
        sent.method = "load_data"
        _get(base, "/load_data?" + urllib.parse.urlencode({**head, "data": data.decode("utf-8")}), sent, on_wait)
        return
    sent.method = "import"
    with _ServeOnce(data, path.name) as served:
        # JOSM reads every parameter after url= as part of the URL: it goes last.
        _get(base, "/import?" + urllib.parse.urlencode(head) + "&url=" + served.url, sent, on_wait)
        if not served.fetched.wait(FETCH_TIMEOUT_S):
            raise JosmNoAnswer(f"JOSM did not fetch the file within {FETCH_TIMEOUT_S:.0f} s; see its messages")


def _upload_policy(data: bytes) -> str | None:
    """The ``upload`` attribute of ``<osm>``, or None (also when the file does not parse)."""
    try:
        for _, element in etree.iterparse(io.BytesIO(data), events=("start",)):
            value = element.get("upload") if element.tag == "osm" else None
            return None if value is None else str(value).lower()
    except etree.XMLSyntaxError:
        pass
    return None


def _get(base: str, request: str, sent: Sent, on_wait: Callable[[str], None] | None) -> bytes:
    """Send one request and wait for its answer; a person may have to confirm it in JOSM first."""
    sent.requests.append(request)
    command = request.split("?")[0]
    url = urllib.parse.urlsplit(base)
    connection_type = http.client.HTTPSConnection if url.scheme == "https" else http.client.HTTPConnection
    conn = connection_type(url.hostname or "127.0.0.1", url.port, timeout=TIMEOUT_S)
    try:
        try:
            conn.connect()
        except OSError as exc:
            raise JosmNotRunning(f"no JOSM answers at {base} ({exc})") from None
        assert conn.sock is not None
        conn.sock.settimeout(CONFIRM_TIMEOUT_S)
        try:
            conn.request("GET", url.path + request)
            waited = not select.select([conn.sock], [], [], NOTICE_AFTER_S)[0]
            if waited and on_wait is not None:
                on_wait(command)
            reply = conn.getresponse()
            body = reply.read()
        except TimeoutError:
            raise JosmNoAnswer(f"JOSM did not answer {command} within {CONFIRM_TIMEOUT_S:.0f} s; its "
                               "confirmation dialog may still be open, and yes there still does it") from None
        except (OSError, http.client.HTTPException) as exc:
            raise JosmNotRunning(f"no JOSM answers {command} at {base} ({exc or type(exc).__name__})") from None
    finally:
        conn.close()
    if reply.status >= 400:
        detail = _error_text(body)
        # JOSM checks its preferences before it asks, so a slow "no" came from a person.
        by_user = "by user" in detail or (waited and "by preferences" not in detail)
        raise JosmRefused(f"JOSM refused {command}: HTTP {reply.status}" + (f" {detail}" if detail else ""),
                          by_user=by_user)
    return body


def _error_text(body: bytes) -> str:
    """The message in JOSM's error page (``<p>RemoteControl: 'x' forbidden by preferences</p>``), shortened."""
    text = body.decode("utf-8", "replace")
    found = re.search(r"<p>(.*?)</p>", text, re.S)
    text = found.group(1) if found else re.sub(r"<[^>]+>", " ", text)
    return " ".join(html.unescape(text).split())[:200]


def is_geojson(path: Path) -> bool:
    """Whether JOSM reads the file as GeoJSON (by its name, as JOSM's importers and URL patterns do)."""
    return path.suffix.lower() == ".geojson"


class _ServeOnce:
    """Serve one file on a free loopback port until it has been fetched (or the block ends)."""

    def __init__(self, data: bytes, name: str) -> None:
        self.fetched = threading.Event()
        token = urllib.parse.quote(name)
        kind = "application/geo+json" if is_geojson(Path(name)) else "application/xml"
        outer = self

        class Handler(http.server.BaseHTTPRequestHandler):
            def do_GET(self) -> None:
                if self.path != f"/{token}":
                    self.send_error(404)
                    return
                self.send_response(200)
                self.send_header("Content-Type", kind)
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)
                outer.fetched.set()

            def log_message(self, format: str, *args: object) -> None:
                pass  # keep the command's output clean

        self._server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.url = f"http://127.0.0.1:{self._server.server_address[1]}/{token}"
        self._thread = threading.Thread(target=self._server.serve_forever, daemon=True)

    def __enter__(self) -> _ServeOnce:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._server.shutdown()
        self._server.server_close()
