"""Exceptions raised by the library.

Every expected failure derives from :class:`OsmAgError` and from the builtin it
resembles, so callers can catch either.  The CLI turns them into one line
``Error: <file>:<line>:<col>: <what>`` and an exit code (its own mapping: no class
here carries one); the library itself never prints or exits.

Messages never name a command-line flag.  An error about one of the caller's
arguments names it in ``param``, and its hint may hold the marker ``{flag}``
where the argument goes: ``str()`` shows the argument's name there, the CLI the
flag that sets it (:meth:`OsmAgError.render`).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any, Self

#: Where a hint names the argument in ``param``: the CLI puts its flag there.
FLAG = "{flag}"


class OsmAgError(Exception):
    """Base class of every error this package raises on purpose.

    Parameters
    ----------
    message
        What went wrong, in one sentence.
    path
        The file concerned, if any.
    line, column
        1-based position in that file, if known.
    hint
        How to fix it, in one sentence; ``{flag}`` in it stands for the argument ``param``.
    param
        The argument of the call the failure concerns (``strict``, ``overwrite``), if any.
    """

    def __init__(
        self,
        message: str,
        *,
        path: str | Path | None = None,
        line: int | None = None,
        column: int | None = None,
        hint: str | None = None,
        param: str | None = None,
    ) -> None:
        super().__init__(message)
        self.message = message
        self.path = None if path is None else str(path)
        self.line = line
        self.column = column
        self.hint = hint
        self.param = param

    def with_path(self, path: str | Path, *, line: int | None = None, column: int | None = None) -> Self:
        """Attach the file concerned (and the position in it) to this error, and return it.

        For a caller that knows the file a library call worked on: ``raise exc.with_path(scans)``
        keeps the class, message, hint and ``param``.

        >>> str(OsmAgFitError("too few links to fit").with_path("survey.osm"))
        'survey.osm: too few links to fit'
        """
        self.path, self.line, self.column = str(path), line, column
        return self

    def with_hint(self, hint: str) -> Self:
        """Replace the hint (a caller that knows better how to fix it), and return this error."""
        self.hint = hint
        return self

    def location(self) -> str:
        """Return ``file:line:col`` (as far as known), or an empty string."""
        if self.path is None:
            return ""
        parts = [self.path]
        if self.line is not None:
            parts.append(str(self.line))
            if self.column is not None:
                parts.append(str(self.column))
        return ":".join(parts)

    def render(self, flag: Callable[[str], str] | None = None) -> str:
        """The one line for this error; ``flag`` words ``param`` where the hint names it (default: its name).

        >>> exc = OsmAgParseError("bad row", path="p.csv", line=3, param="strict",
        ...                       hint="fix the row, or leave out {flag} to skip bad rows")
        >>> exc.render(lambda name: "--" + name)
        'p.csv:3: bad row (fix the row, or leave out --strict to skip bad rows)'
        >>> str(exc)
        'p.csv:3: bad row (fix the row, or leave out strict to skip bad rows)'
        """
        where = self.location()
        text = f"{where}: {self.message}" if where else self.message
        if self.hint:
            hint = self.hint
            if self.param is not None:
                hint = hint.replace(FLAG, flag(self.param) if flag is not None else self.param)
            text += f" ({hint})"
        return text

    def __str__(self) -> str:
        return self.render()


class OsmAgParseError(OsmAgError, ValueError):
    """A file is not well-formed, or is not the kind of file expected."""


class OsmAgFileError(OsmAgError, OSError):
    """A file is missing, unreadable, or must not be overwritten."""


class OsmAgModelError(OsmAgError, ValueError):
    """A map lacks what an operation needs (a root node, levels, APs...)."""


class InsufficientDataError(OsmAgModelError):
    """There is too little data for the operation: no area to drive through, no reading of a known AP."""


class ControlPointError(InsufficientDataError):
    """The control points cannot fix a transform: too few pairs, or all at one spot."""


class OsmAgFitError(InsufficientDataError):
    """Too few links to fit the propagation model (line-of-sight links on every band)."""


class CalibrationError(InsufficientDataError):
    """Too few calibration scans could be located to calibrate the localizer."""


class ModelRangeError(OsmAgModelError):
    """Propagation-model parameters outside the spec's ranges (a fit that ran away, or values given so)."""


class BadRowError(OsmAgParseError):
    """A row (or a reading) of a file that reading with ``strict`` refuses, rather than skipping it."""


class OsmAgParameterError(OsmAgError, ValueError):
    """An argument of a call is out of its range; ``param`` names it (a command words its flag)."""


class SurveyOutsideError(OsmAgModelError):
    """Too many of a survey's fingerprints fall outside every area of their level.

    ``cause`` says why it is likely: ``frame`` (the trajectory in its own frame), ``transform``
    (the transform given does not fit) or ``level`` (the level numbers differ).
    """

    def __init__(self, message: str, *, cause: str, **kwargs: Any) -> None:
        super().__init__(message, **kwargs)
        self.cause = cause


class NoFixError(OsmAgError):
    """The scan holds no reading of a known access point, so there is no position."""


class SpecError(OsmAgError, ValueError):
    """The packaged tag specification is inconsistent (a bug in this package)."""


class ReadOnlyDocumentError(OsmAgError, TypeError):
    """A document read with pyosmium (.pbf) was asked to change or be written."""


def clip(text: str, limit: int = 40, *, quote: bool = False) -> str:
    """``text`` for a one-line message (``quote``: as a Python literal), cut to ``limit`` characters when longer.

    A hostile file can hold a value of megabytes; a message shows enough of it to find it.

    >>> clip("-4242"), clip("x y", quote=True)
    ('-4242', "'x y'")
    >>> clip("9" * 5000, 20)
    '99999999999999999999… (5,000 characters)'
    >>> clip("9" * 5000, 20, quote=True)
    "'99999999999999999999'… (5,000 characters)"
    """
    if len(text) <= limit:
        return repr(text) if quote else text
    head = repr(text[:limit]) if quote else text[:limit]
    return f"{head}… ({len(text):,} characters)"
