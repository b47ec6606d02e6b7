"""The tests in real JOSM, and how they run it.

This module runs JOSM: its own reader and validator on files, headless, in one JVM; and its
GUI under Xvfb. :mod:`tests.josm.remote` runs JOSM with remote control on, for the tests of
``--josm``; ``java/`` holds the small programs that drive JOSM's own classes.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import time
from collections import Counter
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

JOSM_JAR = Path(os.environ.get("JOSM_JAR", "/usr/share/josm/josm.jar"))


def available() -> bool:
    return JOSM_JAR.is_file() and shutil.which("java") is not None


@dataclass
class JosmResult:
    loaded: bool
    #: "Errors: <message>" / "Warnings: <message>" -> count
    findings: Counter[str]

    @property
    def errors(self) -> Counter[str]:
        return Counter({k: v for k, v in self.findings.items() if k.startswith("Errors")})

    def new_errors_over(self, before: JosmResult) -> Counter[str]:
        return self.errors - before.errors


def home_options(home: Path) -> list[str]:
    """Java options that keep JOSM's preferences and caches in ``home``.

    Java takes the user's home from the system, not from $HOME, so without
    these JOSM would read and write the real ~/.josm (or ~/.config/JOSM).
    """
    return [f"-Djosm.home={home}", f"-Duser.home={home}"]


def java(args: list[str], home: Path, timeout: int = 600) -> subprocess.CompletedProcess[str]:
    """Run headless Java with JOSM's folders in ``home`` (see :func:`home_options`)."""
    home.mkdir(parents=True, exist_ok=True)
    return subprocess.run(["java", "-Djava.awt.headless=true", *home_options(home), *args],
                          env={**os.environ, "HOME": str(home)}, capture_output=True, text=True, timeout=timeout,
                          check=False)


def validate(paths: list[Path], workdir: Path) -> dict[Path, JosmResult]:
    """JOSM's verdict on each file (``java -jar josm.jar validate``)."""
    args = ["-jar", str(JOSM_JAR), "validate"]
    outputs = []
    for i, p in enumerate(paths):
        out = workdir / f"josm-{i}.geojson"
        outputs.append(out)
        args += ["-i", str(p.resolve()), "-o", str(out)]
    proc = java(args, workdir / "josm-home", timeout=900)
    results = {}
    for p, out in zip(paths, outputs, strict=True):
        if not out.exists():
            results[p] = JosmResult(False, Counter())
            continue
        found: Counter[str] = Counter()
        for line in out.read_text(encoding="utf-8").splitlines():
            line = line.strip().lstrip("\x1e")
            if not line:
                continue
            obj = json.loads(line)
            feats = obj.get("features", []) if obj.get("type") == "FeatureCollection" else [obj]
            for f in feats:
                props = f.get("properties") or {}
                if "severity" in props:
                    found[f"{props['severity']}: {props.get('message', '')}"] += 1
        results[p] = JosmResult(proc.returncode == 0, found)
    return results


# -- the JOSM window, under a virtual X display ---------------------------------------------------

#: The programs a GUI session needs beside java: the X server, ImageMagick's import, xdotool.
GUI_TOOLS = ("Xvfb", "import", "xdotool")
#: MapCSSTagChecker.ENTRIES_PREF_KEY in JOSM 18646: Preferences > Data validator > Tag checker rules.
RULES_PREF = "validator.org.openstreetmap.josm.data.validation.tests.MapCSSTagChecker.entries"
#: The teal of JOSM's level buttons (the auto filter, top left of the map), and of the one pressed.
LEVEL_BUTTON = (0, 160, 160)
LEVEL_BUTTON_PRESSED = (0, 112, 112)


def gui_available() -> bool:
    return available() and all(shutil.which(tool) for tool in GUI_TOOLS)


def preferences_xml(files: Path) -> str:
    """A JOSM preferences.xml that installs our three files from ``files`` and keeps the window clean.

    The paint style comes after JOSM's own, as pressing + in Preferences > Map Paint Styles leaves
    it; presets and rules are ours alone, which is all a smoke test needs and starts JOSM faster.
    """
    def entries(key: str, maps: list[dict[str, str]]) -> str:
        body = "".join("    <map>" + "".join(f"<tag key={quoteattr(k)} value={quoteattr(v)}/>" for k, v in m.items())
                       + "</map>\n" for m in maps)
        return f"  <maps key={quoteattr(key)}>\n{body}  </maps>\n"

    ours = {"active": "true", "title": "osmAG WiFi"}
    return ("<?xml version='1.0' encoding='UTF-8'?>\n"
            "<preferences xmlns='http://josm.openstreetmap.de/preferences-1.0' version='18646'>\n"
            # No message of the day, no plugin update questions, and no "JOSM crashed last time,
            # restore the data?" after JOSM is stopped with a layer open.
            "  <tag key='help.displaymotd' value='false'/>\n"
            "  <tag key='autosave.enabled' value='false'/>\n"
            "  <tag key='pluginmanager.version-based-update.policy' value='never'/>\n"
            "  <tag key='pluginmanager.time-based-update.policy' value='never'/>\n"
            + entries("taggingpreset.entries", [{"title": "osmAG WiFi", "url": str(files / "osmag-wifi.presets.xml")}])
            + entries("mappaint.style.entries", [
                {"active": "true", "title": "JOSM default (MapCSS)", "ptoken": "standard",
                 "url": "resource://styles/standard/elemstyles.mapcss"},
                {**ours, "url": str(files / "osmag-wifi.mapcss")}])
            + entries(RULES_PREF, [{**ours, "url": str(files / "osmag-wifi.validator.mapcss")}])
            + "</preferences>\n")


def pixels(png: Path) -> np.ndarray:
    """The RGB values of a PNG, as integers 0-255 (height x width x 3)."""
    from matplotlib import image

    data = image.imread(str(png))
    return np.asarray((data[..., :3] * 255).round().astype(int))


def has_colour(rgb: np.ndarray, colour: str) -> bool:
    """Whether any pixel is exactly ``colour`` (``#rrggbb``)."""
    target = [int(colour[i:i + 2], 16) for i in (1, 3, 5)]
    return bool((rgb == target).all(axis=-1).any())


def level_buttons(rgb: np.ndarray) -> list[tuple[int, int]]:
    """Centres (x, y) of JOSM's level buttons, top to bottom: the "level:" label first."""
    teal = (rgb[:400, :300] == LEVEL_BUTTON).all(axis=-1)
    rows = np.flatnonzero(teal.any(axis=1))
    if rows.size == 0:
        return []
    # Buttons are separated by rows without teal.
    groups = np.split(rows, np.flatnonzero(np.diff(rows) > 1) + 1)
    out = []
    for g in groups:
        cols = np.flatnonzero(teal[g].any(axis=0))
        out.append((int(cols.mean()), int(g.mean())))
    return out


def button_pressed(rgb: np.ndarray, x: int, y: int) -> bool:
    """Whether the level button around (x, y) shows JOSM's pressed colour."""
    return bool((rgb[max(y - 6, 0):y + 7, max(x - 6, 0):x + 7] == LEVEL_BUTTON_PRESSED).all(axis=-1).any())


class JosmWindow:
    """A running JOSM GUI on its own X display: screenshots and mouse clicks."""

    def __init__(self, display: str, proc: subprocess.Popen[bytes], log: Path, shots: Path) -> None:
        self.display = display
        self.proc = proc
        self.log = log
        self.shots = shots
        self._n = 0

    def screenshot(self, name: str | None = None) -> Path:
        """The whole screen as a PNG (``import -window root``)."""
        self._n += 1
        out = self.shots / f"{name or f'screen-{self._n}'}.png"
        subprocess.run(["import", "-display", self.display, "-window", "root", str(out)], check=True,
                       capture_output=True, timeout=60)
        return out

    def click(self, x: int, y: int) -> None:
        subprocess.run(["xdotool", "mousemove", str(x), str(y), "click", "1"], check=True, capture_output=True,
                       env={**os.environ, "DISPLAY": self.display}, timeout=30)

    def wait_for(self, ready: Callable[[np.ndarray], bool], *, timeout: float = 120) -> Path:
        """Screenshots until ``ready`` holds for one (the last is returned either way)."""
        deadline = time.monotonic() + timeout
        while True:
            shot = self.screenshot("last")
            if ready(pixels(shot)) or time.monotonic() > deadline or self.proc.poll() is not None:
                return shot
            time.sleep(1)

    def settled(self, *, timeout: float = 30) -> Path:
        """Screenshots until two in a row are the same: JOSM has finished repainting."""
        previous = pixels(self.screenshot("last"))

        def same(rgb: np.ndarray) -> bool:
            nonlocal previous
            done = rgb.shape == previous.shape and bool((rgb == previous).all())
            previous = rgb
            return done

        return self.wait_for(same, timeout=timeout)


def _stop(proc: subprocess.Popen[bytes]) -> None:
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGTERM)  # its own session: JOSM and whatever it started
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=15)


@contextmanager
def josm_window(osm: Path, files: Path, work: Path, *, size: str = "1280x800") -> Iterator[JosmWindow]:
    """JOSM's GUI with our files from ``files`` installed, showing ``osm``, on a new virtual display.

    JOSM's home is ``work/home`` (JOSM ignores $HOME; -Djosm.home and -Duser.home pin it there),
    with the preferences of :func:`preferences_xml`. JOSM and Xvfb are stopped on leaving.
    """
    home = work / "home"
    home.mkdir(parents=True, exist_ok=True)
    (home / "preferences.xml").write_text(preferences_xml(files), encoding="utf-8")
    # Xvfb picks a free display and writes its number to the pipe.
    read_end, write_end = os.pipe()
    xvfb = subprocess.Popen(["Xvfb", "-displayfd", str(write_end), "-screen", "0", f"{size}x24", "-nolisten", "tcp"],
                            pass_fds=(write_end,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    os.close(write_end)
    josm = None
    try:
        with os.fdopen(read_end) as pipe:
            display = ":" + pipe.readline().strip()
        log = work / "josm.log"
        with log.open("wb") as out:
            josm = subprocess.Popen(
                ["java", *home_options(home), "-jar", str(JOSM_JAR), "--offline=all", "--skip-plugins",
                 f"--geometry={size}+0+0", str(osm)],
                env={**os.environ, "DISPLAY": display, "HOME": str(home)}, stdout=out, stderr=subprocess.STDOUT,
                start_new_session=True)
        yield JosmWindow(display, josm, log, work)
    finally:
        if josm is not None:
            _stop(josm)
        _stop(xvfb)
