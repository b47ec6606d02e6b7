"""JSON as the scan and result files use it: numbers only where JSON has them, no giant integers, no deep nesting.

Every JSON file or line the package reads goes through :func:`loads` (a line of JSON lines)
or :func:`load_json` (a whole file), so that a hostile file gets one error with its line and
column, never a crash deep in the decoder. The packaged specification's own JSON is read with
``json`` directly.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

from osmag_wifi_spec.errors import OsmAgParseError, clip

#: Integers longer than this are no RSSI, time or id (and Python's int() refuses thousands of digits).
MAX_INT_DIGITS = 64
#: Deeper JSON is refused: a scan file is 5 levels deep, evaluate's output 3.
MAX_DEPTH = 100


class JsonTextError(json.JSONDecodeError):
    """JSON refused although it may parse; ``msg``, ``lineno`` and ``colno`` say what and where.

    ``key`` is the object key the offending value is under (None at the top).
    A subclass of :class:`json.JSONDecodeError`, so that code catching that gets the position too.
    """

    def __init__(self, msg: str, doc: str, pos: int, key: str | None = None) -> None:
        super().__init__(msg, doc, pos)
        self.key = key

    @property
    def what(self) -> str:
        """The message, naming the key: ``freq: NaN is not a number JSON allows``."""
        return self.msg if self.key is None else f"{self.key}: {self.msg}"


class JsonNumberError(JsonTextError):
    """A number JSON does not allow (NaN, Infinity), or none of ours can be; the message says which."""


class JsonDepthError(JsonTextError):
    """JSON nested deeper than :data:`MAX_DEPTH`."""


class _Refused(ValueError):
    # Raised by the decoder's hooks, which do not know where they are; loads() locates the token.
    pass


def number_problem(token: str) -> str | None:
    """Why a JSON number or constant token is refused, or None.

    >>> number_problem("-50"), number_problem("NaN"), number_problem("1e400")
    (None, 'NaN is not a number JSON allows', '1e400 is not a finite number')
    """
    if token in ("NaN", "Infinity", "-Infinity"):
        return f"{token} is not a number JSON allows"
    if any(c in token for c in ".eE"):
        return None if math.isfinite(float(token)) else f"{clip(token, 20)} is not a finite number"
    digits = len(token.lstrip("-"))
    if digits > MAX_INT_DIGITS:
        return f"{token[:20]}… is an integer of {digits:,} digits, too long for any value here"
    return None


def _hook(convert: type[int] | type[float]) -> Any:
    def parse(token: str) -> Any:
        problem = number_problem(token)
        if problem is not None:
            raise _Refused(problem)
        return convert(token)

    return parse


def _constant(token: str) -> Any:
    raise _Refused(f"{token} is not a number JSON allows")


def loads(text: str) -> Any:
    r"""``json.loads`` refusing NaN, Infinity, floats beyond doubles, integers of over 64 digits, deep nesting.

    Nesting deeper than :data:`MAX_DEPTH` is refused.

    Raises
    ------
    JsonNumberError
        For such a number, with its line, column and key.
    JsonDepthError
        For such nesting, at the bracket that opens the level beyond the limit.
    json.JSONDecodeError
        For malformed JSON.

    Examples
    --------
    >>> loads('{"rssi": -50}')
    {'rssi': -50}
    >>> loads('{"readings": [{"rssi": -50,\n  "freq": NaN}]}')
    Traceback (most recent call last):
    ...
    osmag_wifi_spec.io.json_text.JsonNumberError: NaN is not a number JSON allows: line 2 column 11 (char 38)
    """
    try:
        doc = json.loads(text, parse_constant=_constant, parse_float=_hook(float), parse_int=_hook(int))
    except _Refused:
        raise _locate_number(text) from None
    except RecursionError:
        raise _locate_depth(text) from None
    # Counting brackets is quick; only a document with many walks its tree.
    if text.count("[") + text.count("{") > MAX_DEPTH and _deeper_than(doc, MAX_DEPTH):
        raise _locate_depth(text)
    return doc


def load_json(data: bytes, *, path: Path, hint: str, number_hints: Mapping[str, str] | None = None) -> Any:
    """Decode a JSON file's bytes: UTF-8 (a byte order mark dropped, as for every text file read), then :func:`loads`.

    ``hint`` says what the file should be; ``number_hints`` maps an object key
    to what a number under it should be (the hint for a refused one).

    Raises
    ------
    OsmAgParseError
        For text that is not UTF-8, and for everything :func:`loads` refuses,
        with the line and column.
    """
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line, column = _line_column(data, exc.start)
        raise OsmAgParseError("not UTF-8 text", path=path, line=line, column=column,
                              hint="save the file as UTF-8") from None
    try:
        return loads(text)
    except JsonTextError as exc:
        field_hint = (number_hints or {}).get(exc.key or "") if isinstance(exc, JsonNumberError) else None
        raise OsmAgParseError(exc.what, path=path, line=exc.lineno, column=exc.colno,
                              hint=field_hint or hint) from None
    except json.JSONDecodeError as exc:
        raise OsmAgParseError(f"malformed JSON: {exc.msg}", path=path, line=exc.lineno, column=exc.colno,
                              hint=hint) from None


def _line_column(data: bytes, pos: int) -> tuple[int, int]:
    pos += 3 if data.startswith(b"\xef\xbb\xbf") else 0  # utf-8-sig counts from after the mark
    line_start = data.rfind(b"\n", 0, pos) + 1
    return data.count(b"\n", 0, pos) + 1, pos - line_start + 1


# A JSON string (skipped, or a key when a colon follows), a number or constant, or a bracket.
_TOKEN = re.compile(r'("(?:[^"\\]|\\.)*")(\s*:)?|(-?Infinity|NaN|-?(?:0|[1-9][0-9]*)(?:\.[0-9]+)?(?:[eE][-+]?[0-9]+)?)'
                    r"|([\[{])|([\]}])")


def _tokens(text: str) -> Iterator[tuple[re.Match[str], str | None, int]]:
    """Each number, constant and opening bracket of ``text``, with the key it is under and its depth."""
    keys: list[str | None] = []
    key: str | None = None
    for m in _TOKEN.finditer(text):
        string, colon, _number, opening, _closing = m.groups()
        if string is not None:
            if colon is not None:
                key = json.loads(string)
        elif opening is not None:
            keys.append(key)
            yield m, key, len(keys)
        elif _closing is not None:
            key = keys.pop() if keys else None
        else:
            yield m, key, len(keys)


def _locate_number(text: str) -> JsonNumberError:
    # The decoder reads in order: the first refused token of the text is the one it stopped at.
    for m, key, _depth in _tokens(text):
        problem = number_problem(m.group(3)) if m.group(3) is not None else None
        if problem is not None:
            return JsonNumberError(problem, text, m.start(3), key)
    raise AssertionError("a refused number that the scan does not find")


def _locate_depth(text: str) -> JsonDepthError:
    for m, key, depth in _tokens(text):
        if m.group(4) is not None and depth > MAX_DEPTH:
            return JsonDepthError(f"JSON nested too deeply (over {MAX_DEPTH} levels)", text, m.start(), key)
    raise AssertionError("deep nesting that the scan does not find")


def _deeper_than(doc: Any, limit: int) -> bool:
    # Level by level, without recursion: the point is to refuse what would recurse too far.
    frontier = [doc] if isinstance(doc, list | dict) else []
    depth = 0
    while frontier:
        depth += 1
        if depth > limit:
            return True
        frontier = [v for c in frontier for v in (c.values() if isinstance(c, dict) else c)
                    if isinstance(v, list | dict)]
    return False
