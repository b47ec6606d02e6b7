"""The guarded JSON loader: refused numbers and deep nesting get their line, column and key."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from osmag_wifi_spec.errors import OsmAgParseError
from osmag_wifi_spec.io.json_text import MAX_DEPTH, JsonDepthError, JsonNumberError, load_json, loads


@pytest.mark.parametrize(("text", "key", "where"), [
    ('{"list": [{"q": 1}, NaN]}', "list", (1, 21)),
    ('{"s": "NaN 1e999 \\" x", "x":\n 1e999}', "x", (2, 2)),
    ("[1, -Infinity]", None, (1, 5)),
    ('{"a": {"b": 1}, "c": ' + "9" * 65 + "}", "c", (1, 22)),
])
def test_a_refused_number_is_located_under_its_key(text: str, key: str | None, where: tuple[int, int]) -> None:
    with pytest.raises(JsonNumberError) as info:
        loads(text)
    assert (info.value.key, (info.value.lineno, info.value.colno)) == (key, where)


def test_the_depth_limit_holds_also_where_the_decoder_would_not_fail() -> None:
    assert loads("[" * MAX_DEPTH + "]" * MAX_DEPTH) is not None
    deeper = '{"x": ' + "[" * MAX_DEPTH + "]" * MAX_DEPTH + "}"
    json.loads(deeper)  # the decoder reads it; jsonschema, recursing over it, might not
    with pytest.raises(JsonDepthError) as info:
        loads(deeper)
    assert (info.value.key, info.value.colno) == ("x", len('{"x": ') + MAX_DEPTH)


def test_a_bom_is_dropped_and_bytes_that_are_not_utf8_are_located(tmp_path: Path) -> None:
    assert load_json(b'\xef\xbb\xbf{"a": 1}', path=tmp_path, hint="h") == {"a": 1}
    with pytest.raises(OsmAgParseError) as info:
        load_json(b'\xef\xbb\xbf{"a":\n "\xe9"}', path=tmp_path, hint="h")
    assert (info.value.line, info.value.column, info.value.message) == (2, 3, "not UTF-8 text")
