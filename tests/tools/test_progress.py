"""Progress bars: on stderr only, and in MB when they count bytes."""

from __future__ import annotations

import io
import sys

import pytest

from osmag_wifi_spec.tools.common import progress


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_a_bar_counting_bytes_shows_mb_on_stderr(monkeypatch: pytest.MonkeyPatch,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    err = _Terminal()
    monkeypatch.setattr(sys, "stderr", err)
    with progress("reading scans.jsonl", 22_964_175, unit="bytes") as advance:
        advance(12_345_678)
    shown = err.getvalue()
    assert "/23.0 MB" in shown and "22964175" not in shown
    assert capsys.readouterr().out == ""  # data on stdout stays clean


def test_no_bar_when_stderr_is_no_terminal(monkeypatch: pytest.MonkeyPatch) -> None:
    err = io.StringIO()
    monkeypatch.setattr(sys, "stderr", err)
    with progress("placing APs", 10) as advance:
        advance(3)
    assert err.getvalue() == ""
