"""Helpers the commands share: loading maps, writing outputs, progress bars."""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Iterator
from pathlib import Path

from osmag_wifi_spec.io import read_map_document
from osmag_wifi_spec.model.osmag import OsmAgMap


def load_map(path: Path) -> OsmAgMap:
    """Read a map file and build its model (errors name the file)."""
    return OsmAgMap.from_document(read_map_document(path))


@contextlib.contextmanager
def progress(label: str, total: int, *, quiet: bool = False) -> Iterator[object]:
    """A progress bar on stderr (nothing when quiet or not a terminal); yields ``advance()``."""
    if quiet or not sys.stderr.isatty():
        yield lambda: None
        return
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    with Progress(TextColumn(label), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
                  transient=True) as bar:
        task = bar.add_task(label, total=total)
        yield lambda: bar.advance(task)
