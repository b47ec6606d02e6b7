"""Open a written map in a running JOSM, through its remote control (127.0.0.1:8111).

JOSM's remote control answers plain GET requests.  A small file goes in
the request itself (``/load_data``).  A larger one JOSM fetches by URL
(``/import``): it is served once from a loopback HTTP server of our own
until JOSM has read it.  Then ``/zoom`` shows the data.  Every new layer
is marked ``upload_policy=never``: osmAG maps are not for the OSM server.
"""

from __future__ import annotations

import http.server
import os
import threading
import urllib.error
import urllib.parse
import urllib.request
from dataclasses import dataclass, field
from pathlib import Path

#: Where JOSM listens; ``OSMAG_JOSM_URL`` points elsewhere (another port, a test server).
DEFAULT_URL = "http://127.0.0.1:8111"
#: Files up to this size go in the request itself (``/load_data``).
LOAD_DATA_MAX_BYTES = 64_000
#: How long to wait for JOSM to answer a request, and to fetch a served file (s).
TIMEOUT_S = 5.0
FETCH_TIMEOUT_S = 60.0


class JosmNotRunning(Exception):
    """No JOSM answered on the remote-control port, or it refused the request (``refused``)."""

    def __init__(self, message: str, *, refused: bool = False) -> None:
        super().__init__(message)
        self.refused = refused


@dataclass
class Sent:
    """What was sent to JOSM: the request paths, in order."""

    url: str
    requests: list[str] = field(default_factory=list)
    method: str = ""


def remote_url() -> str:
    """JOSM's remote-control address."""
    return os.environ.get("OSMAG_JOSM_URL", DEFAULT_URL).rstrip("/")


def send_file(path: Path, bounds: tuple[float, float, float, float] | None, *,
              layer_name: str | None = None, base: str | None = None) -> Sent:
    """Load ``path`` as a new layer in a running JOSM and zoom to ``bounds`` (min_lon, min_lat, max_lon, max_lat).

    Raises
    ------
    JosmNotRunning
        When nothing answers on the remote-control port, or JOSM says no.
    """
    base = base or remote_url()
    sent = Sent(base)
    _get(base, "/version", sent)
    name = layer_name or path.name
    head = {"new_layer": "true", "layer_name": name, "upload_policy": "never"}
    data = path.read_bytes()
    if len(data) <= LOAD_DATA_MAX_BYTES:
        sent.method = "load_data"
        _get(base, "/load_data?" + urllib.parse.urlencode({**head, "data": data.decode("utf-8")}), sent)
    else:
        sent.method = "import"
        with _ServeOnce(data, path.name) as served:
            # JOSM reads every parameter after url= as part of the URL: it goes last.
            _get(base, "/import?" + urllib.parse.urlencode(head) + "&url=" + served.url, sent)
            if not served.fetched.wait(FETCH_TIMEOUT_S):
                raise JosmNotRunning(f"JOSM did not fetch the file within {FETCH_TIMEOUT_S:.0f} s")
    if bounds is not None:
        left, bottom, right, top = bounds
        _get(base, "/zoom?" + urllib.parse.urlencode(
            {"left": f"{left:.7f}", "bottom": f"{bottom:.7f}", "right": f"{right:.7f}", "top": f"{top:.7f}"}), sent)
    return sent


def _get(base: str, request: str, sent: Sent) -> None:
    sent.requests.append(request)
    try:
        with urllib.request.urlopen(base + request, timeout=TIMEOUT_S) as reply:
            reply.read()
    except urllib.error.HTTPError as exc:
        detail = exc.read().decode("utf-8", "replace").strip().splitlines()
        raise JosmNotRunning(f"JOSM refused {request.split('?')[0]}: HTTP {exc.code}"
                             + (f" {detail[0][:200]}" if detail else ""), refused=True) from None
    except (urllib.error.URLError, OSError) as exc:
        reason = getattr(exc, "reason", exc)
        raise JosmNotRunning(f"no JOSM answers at {base} ({reason})") from None


class _ServeOnce:
    """Serve one file on a free loopback port until it has been fetched (or the block ends)."""

    def __init__(self, data: bytes, name: str) -> None:
        self.fetched = threading.Event()
        token = urllib.parse.quote(name)
        outer = self

        class Handler(http.server.BaseHTTPRequestHandler):
            def do_GET(self) -> None:
                if self.path != f"/{token}":
                    self.send_error(404)
                    return
                self.send_response(200)
                self.send_header("Content-Type", "application/xml")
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
