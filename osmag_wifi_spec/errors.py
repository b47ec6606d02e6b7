"""Exceptions raised by the library.

Every expected failure derives from :class:`OsmAgError` and from the builtin it
resembles, so callers can catch either.  The CLI turns them into one line
``Error: <file>:<line>:<col>: <what>`` and an exit code; the library itself
never prints or exits.
"""

from __future__ import annotations

from pathlib import Path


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
        How to fix it, in one sentence.
    """

    #: Exit code the CLI uses for this kind of error.
    exit_code: int = 2

    def __init__(
        self,
        message: str,
        *,
        path: str | Path | None = None,
        line: int | None = None,
        column: int | None = None,
        hint: str | None = None,
    ) -> None:
        super().__init__(message)
        self.message = message
        self.path = None if path is None else str(path)
        self.line = line
        self.column = column
        self.hint = hint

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

    def __str__(self) -> str:
        where = self.location()
        text = f"{where}: {self.message}" if where else self.message
        if self.hint:
            text += f" ({self.hint})"
        return text


class OsmAgParseError(OsmAgError, ValueError):
    """A file is not well-formed, or is not the kind of file expected."""


class OsmAgFileError(OsmAgError, OSError):
    """A file is missing, unreadable, or must not be overwritten."""


class OsmAgModelError(OsmAgError, ValueError):
    """A map lacks what an operation needs (a root node, levels, APs...)."""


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
