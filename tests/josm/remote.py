"""Real JOSM with its GUI under Xvfb: remote control on a free port, a fresh home, dialogs answered by xdotool."""

from __future__ import annotations

import contextlib
import os
import shutil
import socket
import subprocess
import threading
import time
from collections.abc import Iterator
from pathlib import Path

from tests.josm import JOSM_JAR, available

#: Title of the dialog JOSM shows for each request with "Confirm all Remote Control actions manually".
CONFIRM_TITLE = "Confirm Remote Control action"
START_TIMEOUT_S = 120.0  # JOSM starts in ~10 s, far slower on a busy machine


def gui_available() -> bool:
    return available() and all(shutil.which(tool) for tool in ("Xvfb", "xdotool"))


@contextlib.contextmanager
def xvfb() -> Iterator[str]:
    """A virtual X display of its own (``:N``), gone afterwards."""
    read, write = os.pipe()
    proc = subprocess.Popen(["Xvfb", "-displayfd", str(write), "-screen", "0", "1280x1024x24", "-nolisten", "tcp"],
                            pass_fds=(write,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(write)
    try:
        with os.fdopen(read) as pipe:
            number = pipe.readline().strip()  # Xvfb writes it once it accepts clients
        if not number:
            raise RuntimeError("Xvfb did not start")
        yield f":{number}"
    finally:
        _stop(proc)


class GuiJosm:
    """One JOSM process with remote control on, its preferences in a fresh ``josm.home``."""

    def __init__(self, home: Path, display: str, *, confirm: bool = False, open_files: bool = True) -> None:
        self.home = home
        self.display = display
        self.port = _free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        prefs = {
            "remotecontrol.enabled": "true",
            "remote.control.port": str(self.port),
            "remotecontrol.permission.open-files": str(open_files).lower(),
            "remotecontrol.always-confirm": str(confirm).lower(),
            "autosave.interval": "1",  # seconds: how the tests read a layer's data back
        }
        home.mkdir(parents=True, exist_ok=True)
        (home / "preferences.xml").write_text(
            "<?xml version='1.0' encoding='UTF-8'?>\n"
            "<preferences xmlns='http://josm.openstreetmap.de/preferences-1.0' version='18646'>\n"
            + "".join(f"  <tag key='{k}' value='{v}'/>\n" for k, v in prefs.items())
            + "</preferences>\n", encoding="utf-8")
        self.log_path = home / "josm.log"
        with self.log_path.open("wb") as log:
            # Java ignores $HOME: josm.home and user.home keep the user's own JOSM untouched.
            # The quick compiler only: JOSM starts in half the time.
            self.proc = subprocess.Popen(
                ["java", "-XX:TieredStopAtLevel=1", f"-Djosm.home={home}", f"-Duser.home={home}", "-jar", str(JOSM_JAR),
                 # No network, but /import still fetches from our loopback server.
                 "--offline=osm_api,josm_website,cache_updates,certificates"],
                env={**os.environ, "DISPLAY": display}, stdout=log, stderr=subprocess.STDOUT)

    def wait_ready(self) -> None:
        # A connection, not a request: with confirmation on, even /version opens a dialog.
        deadline = time.monotonic() + START_TIMEOUT_S
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"JOSM exited ({self.proc.returncode}): {self.log()[-2000:]}")
            with contextlib.suppress(OSError), socket.create_connection(("127.0.0.1", self.port), timeout=1):
                return
            time.sleep(0.2)
        raise RuntimeError(f"JOSM's remote control did not open within {START_TIMEOUT_S:.0f} s")

    def log(self) -> str:
        return self.log_path.read_text(encoding="utf-8", errors="replace")

    def received(self) -> list[str]:
        """The request paths JOSM logged, in order."""
        mark = "RemoteControl received: GET "
        return [line.split(mark, 1)[1].rsplit(" HTTP/", 1)[0] for line in self.log().splitlines() if mark in line]

    def autosaved(self, layer: str) -> list[Path]:
        return sorted((self.home / "autosave").glob(f"{layer}_*.osm"))

    @contextlib.contextmanager
    def answering(self, keys: list[str], *, after_s: float = 0.0) -> Iterator[list[str]]:
        """Answer each confirmation dialog in turn: ``Return`` is "Yes, once", ``Escape`` is no.

        Yields the keys pressed so far. ``after_s`` leaves each dialog open that long first.
        """
        pressed: list[str] = []
        stop = threading.Event()

        def run() -> None:
            done: set[str] = set()
            tried: dict[str, str] = {}
            while not stop.is_set():
                found = self._xdotool("search", "--onlyvisible", "--name", CONFIRM_TITLE).split()
                for window in (w for w in found if w not in done):
                    if window not in tried:
                        stop.wait(0.3 + after_s)  # let Swing lay the dialog out
                        tried[window] = keys[len(pressed)] if len(pressed) < len(keys) else "Return"
                        pressed.append(tried[window])
                    if self._press(window, tried[window]):  # again, if the first press went astray
                        done.add(window)
                stop.wait(0.1)

        thread = threading.Thread(target=run, daemon=True)
        thread.start()
        try:
            yield pressed
        finally:
            stop.set()
            thread.join(10)

    def _press(self, window: str, key: str) -> bool:
        """Press ``key`` in the dialog; True once it has closed."""
        shell = self._xdotool("getwindowgeometry", "--shell", window)
        geometry = dict(line.split("=", 1) for line in shell.splitlines() if "=" in line)
        if "X" not in geometry:
            return True  # closed meanwhile
        # A click on the dialog's icon gives it the keyboard: no window manager runs here.
        self._xdotool("mousemove", str(int(geometry["X"]) + 10), str(int(geometry["Y"]) + 10), "click", "1")
        time.sleep(0.2)
        self._xdotool("key", key)
        for _ in range(30):
            if window not in self._xdotool("search", "--onlyvisible", "--name", CONFIRM_TITLE).split():
                return True
            time.sleep(0.1)
        return False

    def _xdotool(self, *args: str) -> str:
        proc = subprocess.run(["xdotool", *args], env={**os.environ, "DISPLAY": self.display},
                              capture_output=True, text=True, timeout=10, check=False)
        return proc.stdout

    def stop(self) -> None:
        _stop(self.proc)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _stop(proc: subprocess.Popen[bytes]) -> None:
    proc.terminate()
    try:
        proc.wait(10)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(10)
