"""Helpers the commands share: loading maps, writing outputs, progress bars."""

from __future__ import annotations

import contextlib
import gc
import sys
from collections.abc import Callable, Iterator
from pathlib import Path

from osmag_wifi_spec.io import read_map_document
from osmag_wifi_spec.model.osmag import OsmAgMap


def load_map(path: Path) -> OsmAgMap:
    """Read a map file and build its model (errors name the file).

    A command keeps its maps to the end, so their objects are moved out of the
    garbage collector's reach: later collections need not scan a survey's
    million tags again.
    """
    m = OsmAgMap.from_document(read_map_document(path))
    gc.freeze()
    return m


@contextlib.contextmanager
def progress(label: str, total: int, *, quiet: bool = False) -> Iterator[Callable[..., None]]:
    """A progress bar on stderr (nothing when quiet or not a terminal); yields ``advance(steps=1)``."""
    if quiet or not sys.stderr.isatty():
        yield lambda steps=1: None
        return
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    with Progress(TextColumn(label), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
                  transient=True) as bar:
        task = bar.add_task(label, total=total)
        yield lambda steps=1: bar.advance(task, steps)
