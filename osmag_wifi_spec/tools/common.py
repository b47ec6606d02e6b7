"""Helpers the commands share: loading maps, writing outputs, progress bars."""

from __future__ import annotations

import contextlib
import gc
import math
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Literal

import typer

if TYPE_CHECKING:  # commands import this module for number_in at --help time: keep it light
    from osmag_wifi_spec.io.osm_xml import OsmDocument
    from osmag_wifi_spec.io.scans import BadRow
    from osmag_wifi_spec.model.osmag import OsmAgMap


def number_in(lo: float, hi: float, unit: str) -> Callable[[float | None], float | None]:
    """A Typer callback refusing NaN, infinities and numbers outside ``[lo, hi]`` (a usage error, exit 2).

    Typer's own ``min``/``max`` let NaN through to a misleading message, so options
    that feed arithmetic use this instead. An option not given (None) passes.
    """

    def check(value: float | None) -> float | None:
        if value is None:
            return None
        if not (math.isfinite(value) and lo <= value <= hi):
            raise typer.BadParameter(f"{value:g} is not a number {f'of {unit} ' if unit else ''}from {lo:g} to {hi:g}")
        return value

    return check


def load_map(path: Path, *, written: bool = False, needs: Literal["fingerprint", "AP"] | None = None,
             warn: bool = True, keep_bytes: bool = True) -> OsmAgMap:
    """Read a map file and build its model (errors name the file).

    Defects the model works around are named in one warning line each. A map
    whose ids repeat is read with a warning, but refused when the command
    writes it back (``written``): JOSM would refuse the output as it refuses
    the input. When the command ``needs`` the map's fingerprint or AP nodes
    and every one is at no position on Earth, that is the one error line
    (not a warning, then "no fingerprint nodes"); a map without any is left
    to the command, whose message says what to give instead. A command reading
    several maps passes ``warn=False`` and calls :func:`warn_about` once all
    are loaded and checked, so that an error is never preceded by a warning
    and a file given twice warns once. ``keep_bytes=False`` holds no copy of
    the file (see :func:`~osmag_wifi_spec.io.osm_reader.read_osm`).

    A command keeps its maps to the end, so their objects are moved out of the
    garbage collector's reach: later collections need not scan a survey's
    million tags again.
    """
    from osmag_wifi_spec.io import read_map_document
    from osmag_wifi_spec.model.osmag import OsmAgMap

    m = OsmAgMap.from_document(read_map_document(path, keep_bytes=keep_bytes), warn=False)
    m.require_osmag_content()
    if written:
        m.require_unique_ids()  # before any warning: the error is the one line
    if needs is not None:
        m.require_placed(needs)
    if warn:
        m.log_warnings()
    gc.freeze()
    return m


def input_size(path: Path, doc: OsmDocument) -> int:
    """The bytes of a map as read: the file's size, or for a pipe the document's (written back byte for byte)."""
    return path.stat().st_size if path.is_file() else len(doc.to_bytes())


def warn_about(*maps: OsmAgMap | None) -> None:
    """Log the warnings of each map (see :meth:`OsmAgMap.log_warnings`), once per file."""
    seen: set[Path] = set()
    for m in maps:
        if m is None or m.document.path is None:
            continue
        key = Path(m.document.path).resolve()
        if key not in seen:
            seen.add(key)
            m.log_warnings()


@contextlib.contextmanager
def progress(label: str, total: int | None, *, quiet: bool = False,
             unit: Literal["steps", "bytes"] = "steps") -> Iterator[Callable[..., None]]:
    """A progress bar on stderr (nothing when quiet or not a terminal); yields ``advance(steps=1)``.

    With ``total=None`` (work of unknown length) it counts steps and time instead.
    ``unit="bytes"`` counts in kB and MB ("12.3/23.0 MB"), not in raw bytes.
    """
    if quiet or not sys.stderr.isatty():
        yield lambda steps=1: None
        return
    from rich.progress import (
        BarColumn,
        DownloadColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    done = DownloadColumn() if unit == "bytes" else MofNCompleteColumn()
    columns = ((done, TimeRemainingColumn()) if total is not None
               else (TextColumn("{task.completed} done"), TimeElapsedColumn()))
    from rich.console import Console

    # rich's default console is stdout: the bar would mix into data piped on, and hide when stdout is a file.
    with Progress(TextColumn(label), BarColumn(), *columns, transient=True, console=Console(stderr=True)) as bar:
        task = bar.add_task(label, total=total)
        yield lambda steps=1: bar.advance(task, steps)


def open_in_josm(path: Path, doc: OsmDocument | None, *,
                 bounds: tuple[float, float, float, float] | None = None) -> None:
    """Send a written file to a running JOSM and zoom to its data; a line or two on stderr, never an error.

    The view goes to ``doc``'s nodes, or to ``bounds`` (min lon, min lat, max lon, max lat) for a file that
    is no map (GeoJSON findings).
    """
    from osmag_wifi_spec.io.josm_remote import (
        CONFIRM_TIMEOUT_S,
        JosmNoAnswer,
        JosmRefused,
        JosmRemoteError,
        send_file,
    )

    def waiting(request: str) -> None:
        typer.echo(f"josm: waiting for you to confirm in JOSM… ({request}, up to {CONFIRM_TIMEOUT_S:.0f} s)",
                   err=True)

    try:
        sent = send_file(path, _bounds(doc) if doc is not None else bounds, layer_name=path.name, on_wait=waiting)
    except JosmRemoteError as exc:
        if isinstance(exc, JosmRefused) and exc.by_user:
            then = f"you said no in JOSM: {path} is written, not opened"
        elif isinstance(exc, JosmRefused):
            then = f"check Preferences > Remote Control allows loading data, then open {path} (it is written)"
        elif isinstance(exc, JosmNoAnswer):
            then = f"or open {path} yourself (it is written)"
        else:
            then = f"start JOSM and enable Preferences > Remote Control, then open {path} (it is written)"
        typer.echo(f"josm: {exc}; {then}", err=True)
        return
    zoom = f"; no zoom: {sent.zoom_error}" if sent.zoom_error else " and zoomed to it"
    typer.echo(f"josm: opened {path} as a new layer ({sent.method}){zoom}", err=True)
    if sent.fallback:
        allow = ("; allow Preferences > Remote Control > Open local files to open the file itself"
                 if sent.open_file_refused else "")
        typer.echo(f"josm: the layer is a copy, not linked to the file ({sent.fallback}){allow}", err=True)


def _bounds(doc: OsmDocument) -> tuple[float, float, float, float] | None:
    lat = [float(n.attrs["lat"]) for n in doc.elements("node") if "lat" in n.attrs and not n.is_deleted]
    lon = [float(n.attrs["lon"]) for n in doc.elements("node") if "lon" in n.attrs and not n.is_deleted]
    if not lat:
        return None
    pad = 0.0001  # a few metres, so that the data does not touch the window's edge
    return min(lon) - pad, min(lat) - pad, max(lon) + pad, max(lat) + pad


#: Bad rows listed one by one on stderr, per file; the rest are counted.
SHOWN_BAD_ROWS = 5


def warn_bad_rows(path: Path, rows: tuple[BadRow, ...]) -> None:
    """A warning per bad row of an input file, for the first few; a count of the rest."""
    import logging

    from osmag_wifi_spec.words import plural

    logger = logging.getLogger(__name__)
    for r in rows[:SHOWN_BAD_ROWS]:
        logger.warning("%s (%s)", r, "reading dropped" if r.skipped == "reading" else "row skipped")
    hidden = rows[SHOWN_BAD_ROWS:]
    if hidden:
        dropped = sum(r.skipped == "reading" for r in hidden)
        # Worded as each line above is: rows are skipped, readings dropped.
        parts = [f"{plural(n, f'more bad {what}')} {done}"
                 for n, what, done in ((len(hidden) - dropped, "row", "skipped"), (dropped, "reading", "dropped"))
                 if n]
        logger.warning("%s: %s", path, " and ".join(parts))
