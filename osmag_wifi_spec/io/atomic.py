"""Atomic file output: write to a temporary file beside the target, then rename."""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

from osmag_wifi_spec.errors import OsmAgFileError, clip
from osmag_wifi_spec.io.files import NAME_LIMITS, kind_of


def check_writable(path: Path, *, overwrite: bool, inputs: Iterable[str | Path | None] = ()) -> None:
    """Refuse to replace an existing file unless ``overwrite`` is set, and never one of the command's ``inputs``.

    Only a regular file is ever replaced: a device, a pipe or a folder at
    ``path`` is refused even with ``overwrite``. A symbolic link is followed
    (see :func:`output_target`). ``inputs`` are checked first, by
    :func:`check_not_an_input`.

    Raises
    ------
    OsmAgFileError
        If ``path`` is an input, exists and ``overwrite`` is false, is not a
        regular file, or its folder is missing.
    """
    check_not_an_input(path, inputs)
    target = output_target(path)
    try:
        st: os.stat_result | None = target.stat()
    except (FileNotFoundError, NotADirectoryError):
        st = None  # a missing folder, or a file where one should be: worded below
    except OSError as exc:
        raise OsmAgFileError(f"cannot write: {exc.strerror or exc}", path=path) from None
    if st is not None and stat.S_ISDIR(st.st_mode):
        raise OsmAgFileError("is a folder", path=path, hint="give the path of a file to write")
    if st is not None and not stat.S_ISREG(st.st_mode):
        raise OsmAgFileError(f"is {kind_of(st.st_mode)}, not a regular file; it is never replaced", path=path,
                             hint="give the path of a file to write")
    if st is not None and not overwrite:
        raise OsmAgFileError(
            "output file exists", path=path, hint="pass --overwrite to replace it"
        )
    folder = target.parent
    if not folder.is_dir():
        if folder.exists():
            raise OsmAgFileError(f"{folder} is not a folder", path=path, hint="give a path inside a folder")
        raise OsmAgFileError(f"folder {folder} does not exist", path=path, hint="create it first")


def output_target(path: str | Path) -> Path:
    """The file written for ``path``: a symbolic link's target, so that the link survives the rename.

    Raises
    ------
    OsmAgFileError
        If ``path`` is a symbolic link that leads back to itself, or too long a name.
    """
    p = Path(path)
    try:
        link = p.is_symlink()
    except OSError as exc:  # ENAMETOOLONG: a name or the whole path longer than the system allows
        raise OsmAgFileError(f"cannot write: {exc.strerror or exc}", path=clip(str(p), 80),
                             hint=f"{NAME_LIMITS}: give a shorter one") from None
    return _resolved(p) if link else p


def _resolved(path: Path) -> Path:
    try:
        return path.resolve(strict=False)
    except (OSError, RuntimeError):  # RuntimeError before Python 3.13, OSError (ELOOP) after
        raise OsmAgFileError("is a symbolic link that loops", path=path,
                             hint="remove the link, or give the path of a file to write") from None


@dataclass(frozen=True)
class _Staged:
    """A temporary file beside an output, written in full and synced, waiting to be renamed."""

    given: Path
    target: Path
    tmp: str

    def rename(self, written: Sequence[Path] = ()) -> None:
        """Rename it onto the output (on failure, remove it and say which outputs were already written)."""
        try:
            os.replace(self.tmp, self.target)
        except BaseException as exc:
            _remove([self.tmp])
            if not isinstance(exc, OSError):
                raise
            before = f"; already written: {', '.join(map(str, written))}" if written else ""
            raise OsmAgFileError(f"cannot write: {exc.strerror or exc}{before}", path=self.given) from None


@contextlib.contextmanager
def _staging(path: str | Path, *, overwrite: bool) -> Iterator[tuple[BinaryIO, _Staged]]:
    """Open a temporary file beside ``path``'s target; when the block succeeds it is synced and kept, else removed."""
    given = Path(path)
    check_writable(given, overwrite=overwrite)
    target = output_target(given)
    try:
        fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    except OSError as exc:  # a read-only folder, a full disk: one line, not an internal error
        raise OsmAgFileError(f"cannot write: {exc.strerror or exc}", path=given) from None
    staged = _Staged(given, target, tmp_name)
    try:
        with os.fdopen(fd, "wb") as fh:
            yield fh, staged
            fh.flush()
            os.fsync(fh.fileno())
        _copy_mode(target, Path(tmp_name))
    except BaseException as exc:
        _remove([tmp_name])
        if isinstance(exc, OSError) and not isinstance(exc, OsmAgFileError):
            raise OsmAgFileError(f"cannot write: {exc.strerror or exc}", path=given) from None
        raise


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
    with _staging(path, overwrite=overwrite) as (fh, staged):
        yield fh
    staged.rename()


def write_bytes_atomic(path: str | Path, data: bytes, *, overwrite: bool = False) -> None:
    """Write ``data`` to ``path`` atomically (see :func:`atomic_output`)."""
    with atomic_output(path, overwrite=overwrite) as fh:
        fh.write(data)


def check_distinct_outputs(paths: Iterable[str | Path]) -> None:
    """Refuse outputs of which two are one file (the same path, or a symbolic link to another).

    Raises
    ------
    OsmAgFileError
        Naming the second path and the output it is also.
    """
    seen: dict[Path, str | Path] = {}
    for path in paths:
        same = seen.setdefault(_resolved(Path(path)), path)
        if same is not path:
            raise OsmAgFileError(f"is also the output {same}", path=path, hint="give each output its own file")


def check_not_an_input(output: str | Path, inputs: Iterable[str | Path | None]) -> None:
    """Refuse an output that is one of the inputs, so that ``--overwrite`` cannot replace what is read.

    Two paths are one file when they resolve to the same path (symbolic links
    followed), or when both exist and are the same file (a hard link, another
    spelling of a mount). Inputs given as None (options not given) are skipped.

    Raises
    ------
    OsmAgFileError
        Naming the output and the input it is.

    Examples
    --------
    >>> check_not_an_input("out.osm", ["map.osm", None])
    >>> check_not_an_input("./map.osm", ["map.osm"])
    Traceback (most recent call last):
    ...
    osmag_wifi_spec.errors.OsmAgFileError: ./map.osm: the output is also the input map.osm (write to another \
file: an input is never replaced)
    """
    out = Path(output)
    for given in inputs:
        if given is None:
            continue
        src = Path(given)
        if not _same_file(out, src):
            continue
        raise OsmAgFileError(f"the output is also the input {given}", path=output,
                             hint="write to another file: an input is never replaced")


def _same_file(a: Path, b: Path) -> bool:
    try:
        if a.resolve() == b.resolve():
            return True
    except (OSError, RuntimeError):  # a symlink loop: compare what can be compared below
        pass
    try:
        return os.path.samefile(a, b)
    except (OSError, ValueError):
        return False  # one of them does not exist (yet): not the same file


def write_files_atomic(outputs: Mapping[Path, bytes], *, overwrite: bool = False) -> None:
    """Write several files, each atomically, and none unless every one could be staged.

    Every output is first written in full to a temporary file beside it and
    synced; only then are they renamed onto their paths, one after another.
    A failure while staging (a missing folder, a full disk) writes nothing.
    Renames of distinct files cannot be made atomic together: should one fail
    (rare once all are staged), the outputs renamed before it stay written and
    the rest are untouched. Either way no temporary file is left behind, and
    each path holds its old content or the complete new one, never a part.

    Raises
    ------
    OsmAgFileError
        If two outputs are one file (nothing is written), as :func:`check_writable`
        or a failed write for any of them while staging (nothing is written), or
        if a rename fails (naming the file, and the outputs already written).
    """
    check_distinct_outputs(outputs)
    staged: list[_Staged] = []
    try:
        for path, data in outputs.items():
            with _staging(path, overwrite=overwrite) as (fh, st):
                fh.write(data)
            staged.append(st)
    except BaseException:
        _remove(st.tmp for st in staged)
        raise
    for k, st in enumerate(staged):
        try:
            st.rename([s.given for s in staged[:k]])
        except BaseException:
            _remove(s.tmp for s in staged[k + 1:])
            raise


def _remove(names: Iterable[str]) -> None:
    for name in names:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(name)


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
