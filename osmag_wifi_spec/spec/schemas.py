"""The JSON Schema documents of the specification, and a fast way to apply them.

The schemas ship as package data and load through :mod:`importlib.resources`.
``jsonschema`` is the reference: it words every violation message (the test
suite checks the schemas themselves against the metaschema).  But it costs
about a millisecond per survey node, and a survey has thousands.  So
:class:`TagSchema` first screens tags with a predicate compiled from the
schema (for the small subset of JSON Schema that tag schemas use), and asks
``jsonschema`` only about nodes that fail; it is imported only then, as it
takes 3.5 MB and 50 ms that a valid map never needs.  The test suite checks,
on random tag sets, that both always agree.

Subschemas of ``patternProperties`` apply to each property on its own, so
:meth:`TagSchema.value_predicate` lets callers check the thousands of
indexed reading values of a survey once per distinct value.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import cache, cached_property
from importlib import resources
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import jsonschema

#: Schema documents shipped with the package, by short name.
SCHEMA_NAMES = ("fingerprint-node", "ap-node", "fix-node", "root-node", "scan")

Predicate = Callable[[Any], bool]

_ANNOTATIONS = {"description", "title", "$schema", "$id", "$defs", "$comment", "examples", "default"}


@cache
def load_schema(name: str) -> dict[str, Any]:
    """Load schema ``name`` (see :data:`SCHEMA_NAMES`) from the package data."""
    if name not in SCHEMA_NAMES:
        raise KeyError(f"no schema {name!r}; known: {', '.join(SCHEMA_NAMES)}")
    res = resources.files("osmag_wifi_spec.spec").joinpath(f"schemas/{name}.schema.json")
    schema: dict[str, Any] = json.loads(res.read_text("utf-8"))
    return schema


def compile_predicate(schema: Mapping[str, Any] | bool, defs: Mapping[str, Any]) -> Predicate | None:
    """A fast ``instance -> bool`` equal to jsonschema's verdict, or None if unsupported.

    Supports ``type`` (string, object), ``const``, ``enum``, ``pattern``,
    ``minLength``, ``maxLength``, local ``$ref``, ``required``,
    ``properties``, ``patternProperties`` and ``additionalProperties``.
    """
    if schema is True:
        return lambda _: True
    if schema is False:
        return lambda _: False
    assert isinstance(schema, Mapping)
    keywords = {k: v for k, v in schema.items() if k not in _ANNOTATIONS}
    if set(keywords) == {"type", "pattern"} and keywords["type"] == "string":
        # The common tag-value shape, in one call.
        rx = re.compile(keywords["pattern"])
        return lambda v: isinstance(v, str) and rx.search(v) is not None
    checks: list[Predicate] = []
    for keyword, arg in keywords.items():
        check = _compile_keyword(keyword, arg, schema, defs)
        if check is None:
            return None
        checks.append(check)
    if not checks:
        return _TRUE
    if len(checks) == 1:
        return checks[0]

    def every(v: Any) -> bool:
        for c in checks:
            if not c(v):
                return False
        return True

    return every


def _compile_keyword(
    keyword: str, arg: Any, schema: Mapping[str, Any], defs: Mapping[str, Any]
) -> Predicate | None:
    if keyword == "type":
        kinds = {"string": str, "object": dict}
        if arg not in kinds:
            return None
        t = kinds[arg]
        return lambda v: isinstance(v, t)
    if keyword == "const":
        return lambda v: bool(v == arg and type(v) is type(arg))
    if keyword == "enum":
        allowed = set(arg) if all(isinstance(a, str) for a in arg) else None
        if allowed is None:
            return None
        return lambda v: isinstance(v, str) and v in allowed
    if keyword == "pattern":
        rx = re.compile(arg)
        return lambda v: not isinstance(v, str) or rx.search(v) is not None
    if keyword == "minLength":
        return lambda v: not isinstance(v, str) or len(v) >= arg
    if keyword == "maxLength":
        return lambda v: not isinstance(v, str) or len(v) <= arg
    if keyword == "$ref":
        m = re.fullmatch(r"#/\$defs/([^/]+)", arg)
        if not m or m.group(1) not in defs:
            return None
        return compile_predicate(defs[m.group(1)], defs)
    if keyword in ("required", "properties", "patternProperties", "additionalProperties"):
        return _compile_object(schema, defs) if keyword == _first_object_keyword(schema) else _TRUE
    return None


def _TRUE(_: Any) -> bool:
    return True


_OBJECT_KEYWORDS = ("required", "properties", "patternProperties", "additionalProperties")


def _first_object_keyword(schema: Mapping[str, Any]) -> str:
    return next(k for k in schema if k in _OBJECT_KEYWORDS)


def _compile_object(schema: Mapping[str, Any], defs: Mapping[str, Any]) -> Predicate | None:
    required = tuple(schema.get("required", ()))
    props: dict[str, Predicate] = {}
    for key, sub in schema.get("properties", {}).items():
        p = compile_predicate(sub, defs)
        if p is None:
            return None
        props[key] = p
    patterns: list[tuple[re.Pattern[str], Predicate]] = []
    for rx, sub in schema.get("patternProperties", {}).items():
        p = compile_predicate(sub, defs)
        if p is None:
            return None
        patterns.append((re.compile(rx), p))
    extra = compile_predicate(schema.get("additionalProperties", True), defs)
    if extra is None:
        return None
    memo: dict[str, tuple[Predicate, ...]] = {}

    def applicable(key: str) -> tuple[Predicate, ...]:
        # Which subschemas apply to a key depends only on the key: remember it.
        hit = memo.get(key)
        if hit is None:
            found = [p for rx, p in patterns if rx.search(key)]
            if key in props:
                found.append(props[key])
            hit = tuple(found) if found else (extra,)
            memo[key] = hit
        return hit

    def check(v: Any) -> bool:
        if not isinstance(v, dict):
            return True
        for r in required:
            if r not in v:
                return False
        for key, value in v.items():
            for p in applicable(key):
                if not p(value):
                    return False
        return True

    return check


@dataclass(frozen=True)
class SchemaViolation:
    """One way a tag set fails its schema."""

    key: str | None
    message: str


class TagSchema:
    """Apply a node schema (an object schema over string tag values) quickly."""

    def __init__(self, schema: Mapping[str, Any]) -> None:
        self.schema = schema
        self._defs = schema.get("$defs", {})
        self._predicate = compile_predicate(schema, self._defs)
        self._patterns = [
            (re.compile(p), sub) for p, sub in schema.get("patternProperties", {}).items()
        ]

    @cached_property
    def _reference(self) -> jsonschema.Draft202012Validator:
        import jsonschema

        return jsonschema.Draft202012Validator(self.schema)

    def is_valid(self, tags: Mapping[str, str]) -> bool:
        """Whether ``tags`` satisfy the schema (same verdict as jsonschema)."""
        if self._predicate is None:
            return bool(self._reference.is_valid(dict(tags)))
        return self._predicate(dict(tags) if not isinstance(tags, dict) else tags)

    def violations(self, tags: Mapping[str, str]) -> list[SchemaViolation]:
        """Every way ``tags`` fails the schema (empty when valid), worded by jsonschema."""
        if self.is_valid(tags):
            return []
        out = []
        for err in self._reference.iter_errors(dict(tags)):
            key = str(err.path[0]) if err.path else None
            out.append(SchemaViolation(key, _message(err, key)))
        return out

    def value_predicate(self, key: str) -> Predicate:
        """Predicate for the values of ``key`` under ``patternProperties``.

        Raises
        ------
        KeyError
            If no pattern property of the schema matches ``key``.
        """
        for rx, sub in self._patterns:
            if rx.search(key):
                p = compile_predicate(sub, self._defs)
                if p is None:
                    import jsonschema

                    validator = jsonschema.Draft202012Validator({"$defs": self._defs, **sub})
                    return lambda v: bool(validator.is_valid(v))
                return p
        raise KeyError(key)


def _message(err: jsonschema.ValidationError, key: str | None) -> str:
    """A one-line message a mapper understands."""
    shown = key if key is not None else "?"
    if err.validator == "required":
        missing = re.findall(r"'([^']*)'", err.message)
        return f"missing required tag {missing[0] if missing else err.message}"
    if err.validator == "const":
        return f"{shown}={err.instance!r} must be {err.validator_value!r}"
    if err.validator == "enum":
        allowed = ", ".join(map(str, err.validator_value))
        return f"{shown}={err.instance!r} is not one of {allowed}"
    desc = err.schema.get("description") if isinstance(err.schema, dict) else None
    if desc:
        return f"{shown}={err.instance!r} is not {desc}"
    return f"{shown}: {err.message}"


@cache
def tag_schema(name: str) -> TagSchema:
    """The shared :class:`TagSchema` for node schema ``name``."""
    return TagSchema(load_schema(name))
