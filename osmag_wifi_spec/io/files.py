"""Opening input files: one-line errors for a missing file, a folder or a device.

A pipe (FIFO) is read like a file, so that ``validate <(zcat map.osm.gz)`` works.
"""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

from osmag_wifi_spec.errors import OsmAgFileError, clip

#: What the system allows, for messages about a name too long (Linux; macOS allows 1,024 bytes a path).
NAME_LIMITS = "a name may have 255 bytes and a path 4,096"


def input_stat(path: Path) -> os.stat_result:
    """The ``stat`` of an input file, refusing anything but a regular file or a pipe.

    A device such as ``/dev/zero`` never ends, so it is refused before it is
    opened; a pipe (process substitution, a FIFO) is read to its end.

    Raises
    ------
    OsmAgFileError
        If ``path`` is missing, a folder, a device or a socket, or cannot be read.
    """
    try:
        st = path.stat()
    except FileNotFoundError:
        raise OsmAgFileError("no such file", path=path, hint="check the path") from None
    except OSError as exc:
        if exc.errno == errno.ENAMETOOLONG:  # the path is then no use in full: thousands of characters
            raise OsmAgFileError(f"cannot read: {exc.strerror}", path=clip(str(path), 80),
                                 hint=f"{NAME_LIMITS}: check it") from None
        raise OsmAgFileError(f"cannot read: {exc.strerror or exc}", path=path) from None
    if stat.S_ISDIR(st.st_mode):
        raise OsmAgFileError("is a folder, not a file", path=path)
    if not (stat.S_ISREG(st.st_mode) or stat.S_ISFIFO(st.st_mode)):
        raise OsmAgFileError(f"is {kind_of(st.st_mode)}, not a regular file", path=path,
                             hint="save the data to a file and give its path")
    return st


def kind_of(mode: int) -> str:
    """What a file that is not regular is (``st_mode``), for error messages."""
    if stat.S_ISFIFO(mode):
        return "a pipe (FIFO)"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "a device"


def read_input_bytes(path: Path) -> bytes:
    """The bytes of an input file or pipe (see :func:`input_stat` for what is refused)."""
    input_stat(path)
    try:
        return path.read_bytes()
    except OSError as exc:
        raise OsmAgFileError(f"cannot read: {exc.strerror or exc}", path=path) from None
