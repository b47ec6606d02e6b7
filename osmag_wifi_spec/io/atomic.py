"""Atomic file output: write to a temporary file beside the target, then rename.

Without ``overwrite`` the rename never replaces a file, not even one another
program wrote while the work went on (:func:`rename_new`). Temporary files are
named by :data:`TEMPORARY_PATTERN`, so that what a killed writer left is known
and removed by the next write of the same output.
"""

from __future__ import annotations

import atexit
import contextlib
import errno
import functools
import hashlib
import logging
import os
import re
import secrets
import stat
import sys
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

from osmag_wifi_spec.errors import FLAG, OsmAgFileError, clip
from osmag_wifi_spec.io.files import NAME_LIMITS, kind_of


def check_writable(path: Path, *, overwrite: bool, inputs: Iterable[str | Path | None] = ()) -> None:
    """Refuse an output that cannot be written, before the work that makes it.

    Refused: one of the command's ``inputs`` (see :func:`check_not_an_input`),
    an existing file unless ``overwrite`` is set, anything but a regular file
    even with ``overwrite`` (a device, a pipe, a folder), a name longer than
    the folder allows, and a folder that is missing or takes no new file. The
    last is tried: a file is created beside the output and removed at once,
    since permissions tell nothing to root, nor of a read-only mount. A
    symbolic link is followed (see :func:`output_target`). Temporary files
    that killed writers of this output left are removed
    (:func:`remove_stale_temporaries`).

    Raises
    ------
    OsmAgFileError
        Saying which of these it is.
    """
    check_not_an_input(path, inputs)
    target = output_target(path)
    remove_stale_temporaries(target)
    _check_target(Path(path), target, overwrite=overwrite)
    try:
        fd, name = _create_temporary(target)
    except OSError as exc:
        raise OsmAgFileError(f"cannot write in {target.parent}: {exc.strerror or exc}", path=path,
                             hint="give an output in a folder you can write to") from None
    os.close(fd)
    _remove([name])


def _check_target(given: Path, target: Path, *, overwrite: bool) -> None:
    """What :func:`check_writable` can tell without writing."""
    _check_name_length(target, given)
    try:
        st: os.stat_result | None = target.stat()
    except (FileNotFoundError, NotADirectoryError):
        st = None  # a missing folder, or a file where one should be: worded below
    except OSError as exc:
        raise OsmAgFileError(f"cannot write: {exc.strerror or exc}", path=given) from None
    if st is not None and stat.S_ISDIR(st.st_mode):
        raise OsmAgFileError("is a folder", path=given, hint="give the path of a file to write")
    if st is not None and not stat.S_ISREG(st.st_mode):
        raise OsmAgFileError(f"is {kind_of(st.st_mode)}, not a regular file; it is never replaced", path=given,
                             hint="give the path of a file to write")
    if st is not None and not overwrite:
        raise OsmAgFileError("output file exists", path=given, hint=f"pass {FLAG} to replace it", param="overwrite")
    folder = target.parent
    if not folder.is_dir():
        if folder.exists():
            raise OsmAgFileError(f"{folder} is not a folder", path=given, hint="give a path inside a folder")
        raise OsmAgFileError(f"folder {folder} does not exist", path=given, hint="create it first")


def output_target(path: str | Path) -> Path:
    """The file written for ``path``: a symbolic link's target, so that the link survives the rename.

    Raises
    ------
    OsmAgFileError
        If ``path`` is a symbolic link that leads back to itself, or its name
        is longer than its folder (or the system) allows.
    """
    p = Path(path)
    _check_name_length(p, p)
    try:
        link = p.is_symlink()
    except OSError as exc:  # ENAMETOOLONG: the whole path longer than the system allows
        raise OsmAgFileError(f"cannot write: {exc.strerror or exc}", path=clip(str(p), 80),
                             hint=f"{NAME_LIMITS}: give a shorter one") from None
    return _resolved(p) if link else p


def _check_name_length(path: Path, given: Path) -> None:
    size, most = len(os.fsencode(path.name)), _name_max(path.parent)
    if size > most:
        raise OsmAgFileError(f"the file name has {size:,} bytes, and its folder takes at most {most}",
                             path=clip(str(given), 80), hint="give a shorter name")


def _resolved(path: Path) -> Path:
    try:
        return path.resolve(strict=False)
    except (OSError, RuntimeError):  # RuntimeError before Python 3.13, OSError (ELOOP) after
        raise OsmAgFileError("is a symbolic link that loops", path=path,
                             hint="remove the link, or give the path of a file to write") from None


#: A temporary file is named ``.NAME.osmag-PID-RANDOM.tmp`` beside the output NAME, RANDOM
#: being 8 hex digits: a later run writing NAME knows it by its name, and by the pid whether
#: its writer is gone.
TEMPORARY_PATTERN = ".{name}.osmag-{pid}-{random}.tmp"
#: The bytes of that name besides NAME, with the longest pid (10 digits).
_TEMPORARY_EXTRA = len(TEMPORARY_PATTERN.format(name="", pid=9_999_999_999, random="0" * 8))
_DIGEST = 8  # hex digits of the hash that stands for the cut end of a long name


def temporary_stem(name: str, name_max: int = 255) -> str:
    """The NAME part of the temporary files of an output called ``name``.

    Where ``name`` leaves too little room in a folder whose names have at most
    ``name_max`` bytes, it is cut (never inside a UTF-8 character) and a short
    hash of the whole name stands for the rest.

    Examples
    --------
    >>> temporary_stem("map.osm")
    'map.osm'
    >>> stem = temporary_stem("a" * 250 + ".osm")
    >>> len(stem), stem[-9:]
    (224, '~402520b8')
    """
    raw = os.fsencode(name)
    room = name_max - _TEMPORARY_EXTRA
    if len(raw) <= room:
        return name
    cut = max(room - 1 - _DIGEST, 0)
    while cut > 0 and raw[cut] & 0xC0 == 0x80:  # a continuation byte: back to the character's start
        cut -= 1
    return os.fsdecode(raw[:cut]) + "~" + hashlib.sha256(raw).hexdigest()[:_DIGEST]


def _name_max(folder: Path) -> int:
    try:
        return os.pathconf(folder, "PC_NAME_MAX")
    except (OSError, ValueError, AttributeError):  # no pathconf (Windows), or no such setting
        return 255


def _temporary_path(target: Path) -> Path:
    stem = temporary_stem(target.name, _name_max(target.parent))
    return target.parent / TEMPORARY_PATTERN.format(name=stem, pid=os.getpid(), random=secrets.token_hex(4))


def remove_stale_temporaries(target: Path) -> list[Path]:
    """Remove the temporary files that writers of ``target`` left when they were killed (SIGKILL, a crash).

    Only files named by :data:`TEMPORARY_PATTERN` for this very output are
    candidates, and only those whose pid is no process here: a writer still
    at work keeps its file. Returns the files removed.
    """
    folder = target.parent
    stem = temporary_stem(target.name, _name_max(folder))
    own = re.compile(re.escape(f".{stem}.osmag-") + r"([0-9]{1,10})-[0-9a-f]{8}\.tmp")
    try:
        names = os.listdir(folder)
    except OSError:
        return []  # the checks that follow word what is wrong with the folder
    removed = []
    for name in names:
        m = own.fullmatch(name)
        if m is None or _pid_alive(int(m.group(1))):
            continue
        with contextlib.suppress(OSError):
            os.unlink(folder / name)
            removed.append(folder / name)
            logging.getLogger(__name__).info("removed %s, left by a writer that was killed", folder / name)
    return removed


def _pid_alive(pid: int) -> bool:
    if pid == os.getpid() or pid <= 0 or os.name != "posix":
        # Our own pid: perhaps another thread's write. Elsewhere than POSIX, os.kill(pid, 0) would end the process.
        return True
    try:
        os.kill(pid, 0)
    except (ProcessLookupError, OverflowError):
        return False
    except OSError:
        return True  # PermissionError: another user's process
    return True


#: This process's temporary files not yet renamed or removed, by name (the value: the pid that made
#: it). A signal can land between two steps that no ``finally`` covers, such as a file's creation
#: and the ``try`` that removes it on failure: what is left then is removed at exit.
_IN_FLIGHT: dict[str, int] = {}


@atexit.register
def _remove_in_flight() -> None:
    _remove([name for name, pid in list(_IN_FLIGHT.items()) if pid == os.getpid()])  # not a forked parent's


def _create_temporary(target: Path) -> tuple[int, str]:
    """Create a new temporary file beside ``target`` (mode 0600, as mkstemp): its descriptor and name."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_BINARY", 0)
    for _ in range(100):
        name = str(_temporary_path(target))
        _IN_FLIGHT[name] = os.getpid()  # before it exists, so that no moment is left uncovered
        try:
            return os.open(name, flags, 0o600), name
        except FileExistsError:
            del _IN_FLIGHT[name]  # the same random part by chance: not ours; draw another
        except BaseException:
            del _IN_FLIGHT[name]
            raise
    raise FileExistsError(f"no free temporary name beside {target}")


@dataclass(frozen=True)
class _Staged:
    """A temporary file beside an output, written in full and synced, waiting to be renamed."""

    given: Path
    target: Path
    tmp: str
    overwrite: bool

    def rename(self, written: Sequence[Path] = ()) -> None:
        """Rename it onto the output (on failure, remove it and say which outputs were already written)."""
        try:
            if self.overwrite:
                os.replace(self.tmp, self.target)
            else:
                rename_new(self.tmp, self.target)
            _IN_FLIGHT.pop(self.tmp, None)
        except BaseException as exc:
            _remove([self.tmp])
            if not isinstance(exc, OSError):
                raise
            before = f"; already written: {', '.join(map(str, written))}" if written else ""
            if isinstance(exc, FileExistsError):
                raise OsmAgFileError(f"output file exists: another program wrote it while this one worked{before}",
                                     path=self.given, hint=f"pass {FLAG} to replace it", param="overwrite") from None
            raise OsmAgFileError(f"cannot write: {exc.strerror or exc}{before}", path=self.given) from None


def rename_new(src: str | Path, dst: str | Path) -> None:
    """Rename ``src`` to ``dst`` unless ``dst`` exists, in one step that no other program can come between.

    Linux's renameat2(RENAME_NOREPLACE) does it where the file system allows;
    elsewhere a hard link to ``dst`` (which fails if ``dst`` exists), then
    the removal of ``src``. On a file system without hard links (FAT, exFAT,
    some network and FUSE mounts) the check and the rename are two steps: a
    file another program creates between them is replaced.

    Raises
    ------
    FileExistsError
        If ``dst`` exists (``src`` is left as it is).
    """
    if _rename_noreplace_syscall(src, dst):
        return
    try:
        os.link(src, dst)
    except FileExistsError:
        raise
    except OSError as exc:
        if exc.errno not in _NO_HARD_LINKS:
            raise
        if os.path.lexists(dst):
            raise FileExistsError(errno.EEXIST, os.strerror(errno.EEXIST), str(dst)) from None
        os.replace(src, dst)
        return
    with contextlib.suppress(OSError):  # dst is written; a name left behind is removed by the next write
        os.unlink(src)


#: errno of os.link where the file system has no hard links.
_NO_HARD_LINKS = frozenset({errno.EPERM, errno.EOPNOTSUPP, errno.ENOTSUP, errno.ENOSYS, errno.EMLINK})
#: errno of renameat2 where the kernel or the file system lacks RENAME_NOREPLACE.
_NO_NOREPLACE = frozenset({errno.EINVAL, errno.ENOSYS, errno.EOPNOTSUPP, errno.ENOTSUP})
_AT_FDCWD, _RENAME_NOREPLACE = -100, 1  # <fcntl.h>, <linux/fs.h>


def _rename_noreplace_syscall(src: str | Path, dst: str | Path) -> bool:
    """renameat2(RENAME_NOREPLACE): True when done, False where not available; raises FileExistsError."""
    call = _renameat2()
    if call is None:
        return False
    import ctypes

    if call(_AT_FDCWD, os.fsencode(src), _AT_FDCWD, os.fsencode(dst), _RENAME_NOREPLACE) == 0:
        return True
    err = ctypes.get_errno()
    if err in _NO_NOREPLACE:
        return False
    raise OSError(err, os.strerror(err), str(dst))  # FileExistsError for EEXIST


@functools.cache
def _renameat2() -> Callable[[int, bytes, int, bytes, int], int] | None:
    if sys.platform != "linux":
        return None
    import ctypes

    try:
        call = ctypes.CDLL(None, use_errno=True).renameat2  # glibc 2.28 and later
    except (OSError, AttributeError):
        return None
    call.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    call.restype = ctypes.c_int
    return call


@contextlib.contextmanager
def _staging(path: str | Path, *, overwrite: bool, durable: bool = True) -> Iterator[tuple[BinaryIO, _Staged]]:
    """A temporary file beside the target of ``path``: synced (if ``durable``) and kept if the block succeeds."""
    given = Path(path)
    target = output_target(given)
    _check_target(given, target, overwrite=overwrite)
    remove_stale_temporaries(target)
    try:
        fd, tmp_name = _create_temporary(target)
    except OSError as exc:  # a read-only folder, a full disk: one line, not an internal error
        raise OsmAgFileError(f"cannot write: {exc.strerror or exc}", path=given) from None
    staged = _Staged(given, target, tmp_name, overwrite)
    try:
        with os.fdopen(fd, "wb") as fh:
            yield fh, staged
            fh.flush()
            if durable:
                os.fsync(fh.fileno())
        _copy_mode(target, Path(tmp_name))
    except BaseException as exc:
        _remove([tmp_name])
        if isinstance(exc, OSError) and not isinstance(exc, OsmAgFileError):
            raise OsmAgFileError(f"cannot write: {exc.strerror or exc}", path=given) from None
        raise


@contextlib.contextmanager
def atomic_output(path: str | Path, *, overwrite: bool = False, durable: bool = True) -> Iterator[BinaryIO]:
    """Open a temporary file that replaces ``path`` only when the block succeeds.

    A crash or exception inside the block leaves no partial output: the
    temporary file is removed and ``path`` is untouched. Without
    ``overwrite``, a file at ``path`` is never replaced, also one that
    appeared while the block ran (an :class:`OsmAgFileError` then).
    Without ``durable`` the data is not synced to disk before the rename:
    quicker, but a power cut soon after may leave a damaged file under the
    name (for caches, which check what they read).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "out.txt"
    >>> with atomic_output(target) as fh:
    ...     _ = fh.write(b"hello")
    >>> target.read_bytes()
    b'hello'
    """
    with _staging(path, overwrite=overwrite, durable=durable) as (fh, staged):
        yield fh
    staged.rename()


def write_bytes_atomic(path: str | Path, data: bytes, *, overwrite: bool = False, durable: bool = True) -> None:
    """Write ``data`` to ``path`` atomically (see :func:`atomic_output`)."""
    with atomic_output(path, overwrite=overwrite, durable=durable) as fh:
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
        _IN_FLIGHT.pop(name, None)


def _copy_mode(target: Path, tmp: Path) -> None:
    # The temporary file is made 0600; give it the mode a plain open() would,
    # or keep the mode of the file being replaced.
    if target.exists():
        mode = target.stat().st_mode & 0o777
    else:
        umask = os.umask(0)
        os.umask(umask)
        mode = 0o666 & ~umask
    os.chmod(tmp, mode)
