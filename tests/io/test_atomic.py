"""Atomic outputs: only a regular file is ever replaced, a symbolic link is written through, all or none."""

from __future__ import annotations

import errno
import os
import stat
import subprocess
import sys
from pathlib import Path

import pytest

from osmag_wifi_spec.errors import OsmAgFileError
from osmag_wifi_spec.io import atomic
from osmag_wifi_spec.io.atomic import check_distinct_outputs, check_writable, write_bytes_atomic, write_files_atomic
from osmag_wifi_spec.tools.runtime import flag_of


def test_a_pipe_is_never_replaced_even_with_overwrite(tmp_path: Path) -> None:
    fifo = tmp_path / "out.osm"
    os.mkfifo(fifo)
    with pytest.raises(OsmAgFileError) as info:
        write_bytes_atomic(fifo, b"data", overwrite=True)
    assert str(info.value) == (f"{fifo}: is a pipe (FIFO), not a regular file; it is never replaced "
                               "(give the path of a file to write)")
    assert stat.S_ISFIFO(fifo.lstat().st_mode) and os.listdir(tmp_path) == ["out.osm"]


def test_a_device_is_refused_before_anything_is_staged(tmp_path: Path) -> None:
    # check_writable only looks: /dev/null is never written, whatever the outcome.
    with pytest.raises(OsmAgFileError, match="is a device, not a regular file; it is never replaced"):
        check_writable(Path(os.devnull), overwrite=True)


def test_a_symlink_to_a_file_is_written_through(tmp_path: Path) -> None:
    target, link = tmp_path / "real.osm", tmp_path / "link.osm"
    target.write_bytes(b"old")
    link.symlink_to(target.name)
    with pytest.raises(OsmAgFileError, match="output file exists"):
        write_bytes_atomic(link, b"new")
    write_bytes_atomic(link, b"new", overwrite=True)
    assert link.is_symlink() and os.readlink(link) == "real.osm" and target.read_bytes() == b"new"
    assert sorted(os.listdir(tmp_path)) == ["link.osm", "real.osm"]


def test_a_dangling_symlink_creates_its_target(tmp_path: Path) -> None:
    link = tmp_path / "link.osm"
    link.symlink_to("new.osm")
    write_bytes_atomic(link, b"data")
    assert link.is_symlink() and (tmp_path / "new.osm").read_bytes() == b"data"


def test_a_file_where_the_folder_should_be(tmp_path: Path) -> None:
    (tmp_path / "file").write_text("")
    with pytest.raises(OsmAgFileError) as info:
        write_bytes_atomic(tmp_path / "file" / "out.osm", b"data")
    assert str(info.value) == f"{tmp_path / 'file' / 'out.osm'}: {tmp_path / 'file'} is not a folder " \
                              "(give a path inside a folder)"


def test_several_files_are_written_all_or_none(tmp_path: Path) -> None:
    a, b = tmp_path / "a.osm", tmp_path / "b.osm"
    (tmp_path / "file").write_text("")
    with pytest.raises(OsmAgFileError, match="is not a folder"):
        write_files_atomic({a: b"A", tmp_path / "file" / "b.osm": b"B"})
    assert sorted(os.listdir(tmp_path)) == ["file"], "the first was staged, then removed: no output, no temp file"
    link = tmp_path / "link.osm"
    link.symlink_to(a)
    with pytest.raises(OsmAgFileError, match=f"^{link}: is also the output {a}"):
        write_files_atomic({a: b"A", link: b"B"})
    write_files_atomic({a: b"A", b: b"B"})
    assert a.read_bytes() == b"A" and b.read_bytes() == b"B"


def test_a_failed_rename_leaves_no_temporary_file_and_says_what_was_written(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    a, b, c = tmp_path / "a.osm", tmp_path / "b.osm", tmp_path / "c.osm"
    b.write_bytes(b"old B")
    renamed: list[str] = []
    real_replace = os.replace

    def replace(src: str, dst: str | Path) -> None:
        if Path(dst).name == "b.osm":
            raise OSError(28, "No space left on device")
        renamed.append(Path(dst).name)
        real_replace(src, dst)

    monkeypatch.setattr(os, "replace", replace)
    with pytest.raises(OsmAgFileError) as info:
        write_files_atomic({a: b"A", b: b"B", c: b"C"}, overwrite=True)
    assert str(info.value) == f"{b}: cannot write: No space left on device; already written: {a}"
    assert renamed == ["a.osm"], "every file was staged before the first rename, and none renamed after a failure"
    assert sorted(os.listdir(tmp_path)) == ["a.osm", "b.osm"], "no temporary file is left, c is not written"
    assert a.read_bytes() == b"A" and b.read_bytes() == b"old B"


def test_distinct_outputs_are_checked_before_anything_is_written(tmp_path: Path) -> None:
    a = tmp_path / "a.osm"
    (tmp_path / "sub").mkdir()
    check_distinct_outputs([a, tmp_path / "b.osm"])
    with pytest.raises(OsmAgFileError, match=r"^.*sub/\.\./a\.osm: is also the output .*/a\.osm"):
        check_distinct_outputs([a, tmp_path / "sub" / ".." / "a.osm"])


def test_an_output_link_that_loops_is_one_line(tmp_path: Path) -> None:
    loop = tmp_path / "loop.osm"
    loop.symlink_to(loop)
    with pytest.raises(OsmAgFileError, match=r"loop\.osm: is a symbolic link that loops \(remove the link"):
        check_writable(loop, overwrite=True)
    with pytest.raises(OsmAgFileError, match="loops"):
        check_distinct_outputs([tmp_path / "a.osm", loop])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["loop.osm"]


@pytest.mark.parametrize("length", [241, 242, 250, 255])
def test_an_output_name_up_to_the_longest_the_folder_allows_is_written(tmp_path: Path, length: int) -> None:
    # The temporary file's name is shortened where the output's own name leaves it no room.
    out = tmp_path / ("a" * (length - 4) + ".osm")
    write_bytes_atomic(out, b"data")
    assert out.read_bytes() == b"data" and os.listdir(tmp_path) == [out.name]


def test_a_long_name_of_several_byte_characters_is_written(tmp_path: Path) -> None:
    out = tmp_path / ("地图" * 41 + ".osm")  # 250 bytes in UTF-8: shortening must not split a character
    assert len(os.fsencode(out.name)) == 250
    write_bytes_atomic(out, b"data")
    assert out.read_bytes() == b"data" and os.listdir(tmp_path) == [out.name]


def test_the_module_examples_run() -> None:
    import doctest

    from osmag_wifi_spec.io import atomic

    assert doctest.testmod(atomic).failed == 0


def _dead_pid() -> int:
    child = subprocess.Popen([sys.executable, "-c", ""])
    child.wait()
    return child.pid


def test_temporary_files_of_killed_writers_are_removed_by_the_next_write(tmp_path: Path) -> None:
    out = tmp_path / "out.osm"
    dead, alive = _dead_pid(), os.getppid()
    stale = tmp_path / f".out.osm.osmag-{dead}-0123abcd.tmp"
    kept = [tmp_path / f".out.osm.osmag-{alive}-0123abcd.tmp",  # its writer may still be at work
            tmp_path / f".other.osm.osmag-{dead}-0123abcd.tmp",  # another output's
            tmp_path / ".out.osm.k3j4x9q2.tmp"]  # not this pattern: not ours to remove
    for p in [stale, *kept]:
        p.write_bytes(b"partial")
    write_bytes_atomic(out, b"data")
    assert sorted(os.listdir(tmp_path)) == sorted(["out.osm", *(p.name for p in kept)])


def _no_renameat2(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(atomic, "_rename_noreplace_syscall", lambda src, dst: False)


def _no_hard_links(monkeypatch: pytest.MonkeyPatch) -> None:
    def link(src: object, dst: object, **kwargs: object) -> None:
        raise PermissionError(errno.EPERM, "Operation not permitted")  # vfat, exFAT

    monkeypatch.setattr(os, "link", link)


@pytest.mark.parametrize("how", ["renameat2", "hard link", "neither"])
def test_a_file_written_by_another_program_meanwhile_is_never_replaced(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, how: str) -> None:
    # The output did not exist when the write began, and does when it ends: the check
    # at the start has passed, the rename must not replace what the other program wrote.
    if how != "renameat2":
        _no_renameat2(monkeypatch)
    if how == "neither":
        _no_hard_links(monkeypatch)
    out = tmp_path / "out.osm"
    with pytest.raises(OsmAgFileError) as info, atomic.atomic_output(out) as fh:
        fh.write(b"ours")
        out.write_bytes(b"theirs")
    assert info.value.render(flag_of) == (f"{out}: output file exists: another program wrote it while this one "
                                          "worked (pass --overwrite to replace it)"), "as the CLI words it"
    assert out.read_bytes() == b"theirs" and os.listdir(tmp_path) == ["out.osm"]


@pytest.mark.parametrize("how", ["renameat2", "hard link", "neither"])
def test_a_new_output_is_written_whichever_way_the_system_allows(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, how: str) -> None:
    if how != "renameat2":
        _no_renameat2(monkeypatch)
    if how == "neither":
        _no_hard_links(monkeypatch)
    out = tmp_path / "out.osm"
    write_bytes_atomic(out, b"ours")
    assert out.read_bytes() == b"ours" and os.listdir(tmp_path) == ["out.osm"]
    assert out.stat().st_nlink == 1, "the temporary name is gone, not a second link"
    write_bytes_atomic(out, b"again", overwrite=True)
    assert out.read_bytes() == b"again" and os.listdir(tmp_path) == ["out.osm"]


def test_the_check_tries_the_folder_and_leaves_nothing_there(tmp_path: Path) -> None:
    check_writable(tmp_path / "out.osm", overwrite=False)
    assert os.listdir(tmp_path) == []
    with pytest.raises(OsmAgFileError) as info:
        check_writable(tmp_path / ("a" * 252 + ".osm"), overwrite=False)
    # The path is cut in the message: the name alone is too long to read.
    assert str(info.value).endswith(f"aaa… ({len(str(tmp_path / ('a' * 252 + '.osm'))):,} characters): the file "
                                    "name has 256 bytes, and its folder takes at most 255 (give a shorter name)")
