"""Atomic file output: write to a temporary file beside the target, then rename."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import BinaryIO

from osmag_wifi_spec.errors import OsmAgFileError


def check_writable(path: Path, *, overwrite: bool) -> None:
    """Refuse to replace an existing file unless ``overwrite`` is set.

    Raises
    ------
    OsmAgFileError
        If ``path`` exists and ``overwrite`` is false, or its folder is missing.
    """
    if path.exists() and not overwrite:
        raise OsmAgFileError(
            "output file exists", path=path, hint="pass --overwrite to replace it"
        )
    if not path.parent.exists():
        raise OsmAgFileError(
            f"folder {path.parent} does not exist", path=path, hint="create it first"
        )


@contextlib.contextmanager
def atomic_output(path: str | Path, *, overwrite: bool = False) -> Iterator[BinaryIO]:
    """Open a temporary file that replaces ``path`` only when the block succeeds.

    A crash or exception inside the block leaves no partial output: the
    temporary file is removed and ``path`` is untouched.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "out.txt"
    >>> with atomic_output(target) as fh:
    ...     _ = fh.write(b"hello")
    >>> target.read_bytes()
    b'hello'
    """
    target = Path(path)
    check_writable(target, overwrite=overwrite)
    try:
        fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    except OSError as exc:  # a read-only folder, a full disk: one line, not an internal error
        raise OsmAgFileError(f"cannot write: {exc.strerror or exc}", path=target) from None
    try:
        with os.fdopen(fd, "wb") as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        _copy_mode(target, Path(tmp_name))
        os.replace(tmp_name, target)
    except BaseException as exc:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp_name)
        if isinstance(exc, OSError) and not isinstance(exc, OsmAgFileError):
            raise OsmAgFileError(f"cannot write: {exc.strerror or exc}", path=target) from None
        raise


def write_bytes_atomic(path: str | Path, data: bytes, *, overwrite: bool = False) -> None:
    """Write ``data`` to ``path`` atomically (see :func:`atomic_output`)."""
    with atomic_output(path, overwrite=overwrite) as fh:
        fh.write(data)


def _copy_mode(target: Path, tmp: Path) -> None:
    # mkstemp creates 0600; give the file the mode a plain open() would have,
    # or keep the mode of the file being replaced.
    if target.exists():
        mode = target.stat().st_mode & 0o777
    else:
        umask = os.umask(0)
        os.umask(umask)
        mode = 0o666 & ~umask
    os.chmod(tmp, mode)
