"""Reading a scan or trajectory file's text, and its CSV rows with the lines they end on."""

from __future__ import annotations

import csv
import io
from collections.abc import Iterator
from pathlib import Path

from osmag_wifi_spec.errors import OsmAgParseError
from osmag_wifi_spec.io.files import read_input_bytes


def read_text_file(path: str | Path, what: str) -> str:
    """The text of a UTF-8 file (a BOM is dropped), with one-line errors for missing or binary files."""
    p = Path(path)
    try:
        # Universal newlines, as read_text gives: CRLF files read like LF ones.
        return read_input_bytes(p).decode("utf-8-sig").replace("\r\n", "\n").replace("\r", "\n")
    except UnicodeDecodeError:
        raise OsmAgParseError("not UTF-8 text", path=p, hint=f"give the {what} as a UTF-8 text file") from None


def csv_header(text: str, *, path: Path, line: int) -> list[str]:
    """The column names of a CSV header line, stripped and lower-cased.

    Raises
    ------
    OsmAgParseError
        If csv cannot read the line (a field over its limit of 131,072 characters, say).
    """
    try:
        names = next(csv.reader([text]), [])
    except csv.Error as exc:
        raise OsmAgParseError(f"cannot read the header line: {csv_problem(exc)}", path=path, line=line,
                              hint="start the file with a header line of column names") from None
    return [h.strip().lower() for h in names]


def csv_rows(text: str, lines_before: int) -> Iterator[tuple[int, list[str] | csv.Error]]:
    """The rows of CSV ``text``, each with the file line it ends on (``text`` starts after ``lines_before``).

    A row csv cannot read comes as its :class:`csv.Error` and reading goes on
    with the next line, so that one bad row is skipped like any other.
    """
    reader = csv.reader(io.StringIO(text))
    while True:
        try:
            row = next(reader)
        except StopIteration:
            return
        except csv.Error as exc:
            yield lines_before + reader.line_num, exc
            continue
        yield lines_before + reader.line_num, row


def csv_problem(exc: csv.Error) -> str:
    """What a csv error means, in the words of a bad-row message."""
    if "field limit" in str(exc):
        return f"a field of over {csv.field_size_limit():,} characters"
    return f"malformed CSV: {exc}"
