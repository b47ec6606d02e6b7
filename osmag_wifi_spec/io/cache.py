"""A small on-disk cache of computed arrays, so that work done for a map at one run is not redone at the next.

The localizer caches the geometry of its AP-to-candidate links here (distances, walls and
floors crossed), which take seconds to compute and milliseconds to read.  Entries are named by
a key that hashes everything they were computed from, so a changed map, grid or version never
reads a stale entry.  The folder is ``$OSMAG_WIFI_CACHE``, else ``$XDG_CACHE_HOME/osmag-wifi``,
else ``~/.cache/osmag-wifi``; ``OSMAG_WIFI_CACHE=off`` turns the cache off.  At most
:data:`MAX_ENTRIES` entries are kept (the least recently used go).  The cache is never needed:
any failure to read or write it only means the work is done again.
"""

from __future__ import annotations

import contextlib
import logging
import os
import zipfile
import zlib
from pathlib import Path

import numpy as np
import numpy.typing as npt

from osmag_wifi_spec.io.atomic import atomic_output

log = logging.getLogger(__name__)

#: Entries kept in the folder.
MAX_ENTRIES = 8
_SUFFIX = ".npz"


def cache_dir() -> Path | None:
    """The cache folder, or None when the cache is turned off."""
    given = os.environ.get("OSMAG_WIFI_CACHE")
    if given is not None:
        return None if given.strip().lower() in ("", "0", "off", "no", "false") else Path(given)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "osmag-wifi"


def load_arrays(key: str) -> dict[str, npt.NDArray[np.generic]] | None:
    """The arrays stored under ``key``, or None (not cached, unreadable, or the cache off)."""
    folder = cache_dir()
    if folder is None:
        return None
    path = folder / f"{key}{_SUFFIX}"
    try:
        # Opened here, so that a damaged entry's file is closed too (np.load leaves it open then).
        with path.open("rb") as f, np.load(f, allow_pickle=False) as data:
            out = {name: data[name] for name in data.files}
        os.utime(path)  # recently used
    except FileNotFoundError:
        return None
    except (OSError, ValueError, EOFError, KeyError, TypeError, AttributeError, zipfile.BadZipFile, zlib.error) as exc:
        # A truncated or foreign entry only costs the work again; the next save replaces it.
        log.debug("cache entry %s unreadable: %s", path, exc)
        with contextlib.suppress(OSError):
            path.unlink(missing_ok=True)
        return None
    return out


def save_arrays(key: str, arrays: dict[str, npt.NDArray[np.generic]]) -> None:
    """Store ``arrays`` under ``key`` (atomically), and drop the oldest entries beyond :data:`MAX_ENTRIES`."""
    folder = cache_dir()
    if folder is None:
        return
    try:
        folder.mkdir(parents=True, exist_ok=True)
        # Not synced: a damaged entry is found on reading and recomputed, and syncing 13 MB costs a load 0.1 s.
        with atomic_output(folder / f"{key}{_SUFFIX}", overwrite=True, durable=False) as fh:
            np.savez(fh, **arrays)  # type: ignore[arg-type]
        entries = sorted(folder.glob(f"*{_SUFFIX}"), key=lambda p: p.stat().st_mtime, reverse=True)
        for old in entries[MAX_ENTRIES:]:
            old.unlink(missing_ok=True)
    except OSError as exc:  # OsmAgFileError too: a cache that cannot be written costs only time
        log.debug("cannot write the cache entry %s in %s: %s", key, folder, exc)
