"""JOSM validator rules (a MapCSS tag-checker file) generated from the tag specification.

Every rule mirrors one rule of ``osmag-tool validate`` and carries its code:
JOSM shows the finding under the group ``osmAG CODE: title``. The rules are
written so that a JOSM finding is always one the Python validator reports
too, with the same code on the same object; where the Python validator
reads the first of two spellings of a key, a rule only fires when the key
has one spelling. Rules that need several objects at once (parents,
containment, passages on walls, the map's levels...) are listed in
:data:`PYTHON_ONLY` with the reason.

MapCSS cannot loop over the reading index ``i`` of ``osmAG:WiFi:RSSI:<i>``,
so the per-reading rules are spelled out for ``i`` in 0 to
:data:`MAX_READING_INDEX` and for the AP list index ``k`` in 0 to
:data:`MAX_LIST_INDEX`. Each rule carries ``assertMatch`` and
``assertNoMatch`` examples, which ``josm validate`` checks (the editor
checks them only with the advanced preference
``validator.check_assert_local_rules``).
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from functools import cache
from itertools import combinations
from typing import Any, Literal

from osmag_wifi_spec.josm.keys import (
    MAX_LIST_INDEX,
    MAX_READING_INDEX,
    any_index_pattern,
    band_spellings,
    covered_params,
    fill,
    keys_pattern,
    spellings,
)
from osmag_wifi_spec.josm.mapcss import alternation, matches, regex, string
from osmag_wifi_spec.model.wifi import TX_OFFSET_KEY, TX_OFFSET_LIMIT_DB
from osmag_wifi_spec.spec.bands import RSSI_MAX_DBM, RSSI_MIN_DBM, RSSI_WARN_DBM, channel_table
from osmag_wifi_spec.spec.keys import key_table, spec_version
from osmag_wifi_spec.spec.schemas import load_schema
from osmag_wifi_spec.validators.findings import FURNITURE_KEYS, RULES, Severity

#: Rules of ``osmag-tool validate`` that MapCSS cannot express, and why.
PYTHON_ONLY: dict[str, str] = {
    "ROOT_MISSING": "looks at the whole file",
    "ROOT_MULTIPLE": "looks at the whole file",
    "ROOT_POSITION_INVALID": "MapCSS cannot test a node's coordinates",
    "AREA_TOO_FEW_NODES": "MapCSS cannot count the nodes of a way",
    "AREA_SELF_INTERSECTS": "geometry (JOSM's own 'Self crossing ways' warning finds it too)",
    "AREA_NAME_AMBIGUOUS": "compares the areas of a level",
    "VERTICAL_ONE_LEVEL": "compares the areas of every level",
    "FURNITURE_PARENT_MISSING": "looks up another area by name",
    "FURNITURE_OUTSIDE": "geometry of furniture and its parent area",
    "AP_OUTSIDE_AREAS": "geometry of an AP and the areas of its level",
    "PARENT_MISSING": "looks up another area by name",
    "PARENT_OTHER_LEVEL": "looks up another area by name",
    "PARENT_NOT_CONTAINING": "geometry of two areas",
    "SIBLINGS_OVERLAP": "geometry of several areas",
    "PASSAGE_NODE_COUNT": "MapCSS cannot count the nodes of a way",
    "PASSAGE_AREA_MISSING": "looks up other areas by name",
    "PASSAGE_LEVEL_MISMATCH": "compares the levels of the areas a passage joins",
    "PASSAGE_OFF_BOUNDARY": "geometry of a passage and two areas",
    "NODE_MISSING": "JOSM refuses a file whose way refers to a missing new node",
    "WAY_TOO_MANY_NODES": "MapCSS cannot count the nodes of a way (JOSM checks the limit before an upload)",
    "NODE_POSITION_INVALID": "MapCSS cannot test a node's coordinates",
    "ID_DUPLICATE": "JOSM refuses a file with a repeated id",
    "ID_OUT_OF_RANGE": "JOSM refuses a file with an id of 0 or beyond 64 bits",
    "WAY_DUPLICATE": "compares ways (JOSM's own 'Duplicated ways' error finds it too)",
    "TAG_TOO_LONG": "JOSM's own 'Tag value longer than 255 characters' error finds it",
    "TAG_REPEATED": "JOSM keeps one value per key when it reads a file",
    "KEY_CONFLICT": "compares every spelling of every key with each other",
    "BSSID_ON_SEVERAL_APS": "compares AP nodes",
    "WIFI_LEVEL_UNKNOWN": "needs the levels of the whole map",
    "WIFI_LEVEL_MISMATCH": "compares two tags as integers, the osmAG level key in any of its spellings",
    "FINGERPRINT_OUTSIDE": "geometry of a fingerprint and the areas of its level",
    "AP_OUTSIDE": "geometry of an AP and the whole map",
    "MODEL_INVALID": "applies to the map's root node, the first of the nodes tagged name=root",
    "MODEL_SETTING_PER_BAND": "applies to the map's root node, the first of the nodes tagged name=root",
    "SPEC_NEWER": "applies to the map's root node, the first of the nodes tagged name=root",
}

#: Rules covered only in part, and what stays with the Python validator.
PARTLY: dict[str, str] = {
    "BSSID_REPEATED": "on AP nodes; on fingerprints only the Python validator knows which readings are complete",
    "KEY_ALIAS": "on the objects a key belongs to",
    "KEY_DEPRECATED": "on the objects a key belongs to",
    "VALUE_ALIAS": "on the objects a key belongs to",
}

_SEVERITY = {Severity.ERROR: "throwError", Severity.WARNING: "throwWarning", Severity.INFO: "throwOther"}


@dataclass(frozen=True)
class Example:
    """An object for ``assertMatch``/``assertNoMatch``: JOSM builds it from the text."""

    osm_type: Literal["node", "way"]
    tags: tuple[tuple[str, str], ...]

    def __post_init__(self) -> None:
        for k, v in self.tags:
            # JOSM's assertion parser splits on whitespace and '='.
            if any(c.isspace() or c in "=\"'" for c in k + v) or not v:
                raise ValueError(f"tag {k}={v!r} cannot be written in an assertion")

    def assertion(self) -> str:
        """The object as JOSM's assertion text, ``node k=v k2=v2``."""
        return " ".join([self.osm_type, *(f"{k}={v}" for k, v in self.tags)])


@dataclass(frozen=True)
class Check:
    """One tag-checker rule: selectors, the finding, a fix, and examples."""

    code: str
    selectors: tuple[str, ...]
    #: What is at fault, short (``{1.key}={1.value}``), or empty when the group title says it all;
    #: JOSM fills ``{1.key}``, ``{1.value}`` from the selector's conditions.
    message: str
    matches: tuple[Example, ...]
    misses: tuple[Example, ...]
    #: Fix instructions, rendered (``fixChangeKey: "a => b"``).
    fixes: tuple[str, ...] = ()
    #: What to do, when not the Python rule's hint (a rule with a fix says what the fix does).
    hint: str = ""
    #: Objects the rule leaves alone on purpose although the Python validator reports them
    #: (``assertNoMatch`` too): it reads the first of two spellings, which MapCSS cannot tell.
    gaps: tuple[Example, ...] = ()
    note: str = ""

    def __post_init__(self) -> None:
        if not (self.selectors and self.matches and self.misses):
            raise ValueError(f"{self.code}: a rule needs selectors and examples that match and that do not")

    @property
    def group(self) -> str:
        """The heading JOSM groups the findings under: the Python rule's code and title."""
        return f"osmAG {self.code}: {RULES[self.code].title}"

    def blocks(self) -> list[tuple[tuple[str, ...], tuple[Example, ...], tuple[Example, ...]]]:
        """The rule blocks of the file: selectors, and the examples each asserts to match and to miss.

        A rule with a fix gets one block per selector: JOSM 18646 builds every
        finding's fix from the first selector of its block that matches, so
        two findings of one block on one object would repeat one fix (a
        repeated rename removes the key). Each example is asserted on the
        block that matches it, which must be exactly one.
        """
        if not self.fixes:
            return [(self.selectors, self.matches, (*self.misses, *self.gaps))]
        owners = [_owners(self, e) for e in self.matches]
        blocks: list[tuple[tuple[str, ...], tuple[Example, ...], tuple[Example, ...]]] = []
        for n, selector in enumerate(self.selectors):
            mine = tuple(e for e, owner in zip(self.matches, owners, strict=True) if owner == n)
            blocks.append(((selector,), mine, (*self.misses, *self.gaps) if n == 0 else ()))
        return blocks

    def render(self) -> str:
        """The rule as MapCSS text."""
        rule = RULES[self.code]
        # JOSM's panel shows the group (code and title), then this: what is at fault, and what to do.
        text = ": ".join(t for t in (self.message, self.hint or rule.hint) if t)
        out = [f"/* {self.note} */"] if self.note else []
        for selectors, hits, misses in self.blocks():
            lines = [",\n".join(selectors) + " {"]
            lines.append(f"  group: {string(self.group)};")
            lines.append(f"  {_SEVERITY[rule.severity]}: {string(text)};")
            lines += [f"  {fix};" for fix in self.fixes]
            lines += [f"  assertMatch: {string(e.assertion())};" for e in hits]
            lines += [f"  assertNoMatch: {string(e.assertion())};" for e in misses]
            lines.append("}")
            out.append("\n".join(lines))
        return "\n".join(out)


def class_conditions() -> dict[str, str]:
    """Each kind's class and the selector that sets it, for :func:`mapcss.matches`."""
    return {kind.css_class: kind.osm_type + kind.condition for kind in kinds().values()}


def matching_selectors(check: Check, example: Example) -> list[int]:
    """Indices of the check's selectors that match the example (by :func:`mapcss.matches`)."""
    tags = dict(example.tags)
    classes = class_conditions()
    return [n for n, s in enumerate(check.selectors) if matches(s, example.osm_type, tags, classes)]


def _owners(check: Check, example: Example) -> int:
    found = matching_selectors(check, example)
    if len(found) != 1:
        raise ValueError(f"{check.code}: example {example.assertion()!r} matches {len(found)} selectors, not one")
    return found[0]


# -- the objects the Python validator knows -----------------------------------------------


@dataclass(frozen=True)
class Kind:
    """An osmAG object kind and how MapCSS selects it, as the Python validator classifies it."""

    name: str
    osm_type: Literal["node", "way"]
    #: The condition that selects it, spelled out.
    condition: str
    #: Tags of a valid example object.
    base: tuple[tuple[str, str], ...]

    @property
    def css_class(self) -> str:
        """The class the first rules of the file set on these objects."""
        return f"osmag_{self.name.lower()}"

    def select(self, *conditions: str, fix: bool = False) -> str:
        """A selector for this kind with more conditions.

        JOSM 18646 matches a fix's selector again without the classes earlier
        rules set, so rules with a fix spell the kind out instead of using its
        class; the others use the shorter class.
        """
        head = self.condition if fix else f".{self.css_class}"
        return f"{self.osm_type}{head}{''.join(conditions)}"

    def example(self, changes: Mapping[str, str | None] | None = None) -> Example:
        """The valid example with tags set (value) or removed (None)."""
        tags = dict(self.base)
        for k, v in (changes or {}).items():
            if v is None:
                tags.pop(k, None)
            else:
                tags[k] = v
        return Example(self.osm_type, tuple(tags.items()))


MAC = "5c:c0:a0:c0:15:12"


@cache
def kinds() -> dict[str, Kind]:
    """The object kinds, by the key table's object name."""
    t = key_table()
    type_spec = t.spec_for("osmAG:node:type")

    def node_type(value: str) -> str:
        names = [value, *(a for a, c in type_spec.value_aliases.items() if c == value)]
        if len(names) == 1:
            return f"[{string(type_spec.key)}={string(value)}]"
        return f"[{string(type_spec.key)}=~{regex('^' + alternation(names) + '$')}]"

    out = {
        "fingerprint": Kind("fingerprint", "node", node_type("fingerprint"), (
            ("osmAG:node:type", "fingerprint"), ("osmAG:WiFi:Fingerprint:Floor", "1"),
            ("osmAG:WiFi:BSSID:1", MAC), ("osmAG:WiFi:RSSI:1", "-57.5"), ("osmAG:WiFi:Freq:1", "5180"))),
        "AP": Kind("AP", "node", node_type("AP"), (
            ("osmAG:node:type", "AP"), ("osmAG:WiFi:AP:level", "1"), ("osmAG:WiFi:BSSID:5G:0", MAC))),
        "fix": Kind("fix", "node", node_type("fix"), (
            ("osmAG:node:type", "fix"), ("osmAG:WiFi:Fix:level", "1"))),
        "area": Kind("area", "way", '["osmAG:type"=area]', (
            ("osmAG:type", "area"), ("osmAG:areaType", "room"), ("level", "1"), ("name", "R1"))),
        "passage": Kind("passage", "way", '["osmAG:type"=passage]', (
            ("osmAG:type", "passage"), ("osmAG:from", "R1"), ("osmAG:to", "C1"), ("level", "1"))),
    }
    return out


def _not(*keys: str) -> str:
    return "".join(f"[!{string(k)}]" for k in keys)


def _none_of(keys: Iterable[str]) -> str:
    keys = list(keys)
    if not keys:
        return ""
    return _not(keys[0]) if len(keys) == 1 else f"[!{regex(keys_pattern(keys))}]"


def _any_of(keys: Iterable[str]) -> str:
    keys = list(keys)
    return f"[{string(keys[0])}]" if len(keys) == 1 else f"[{regex(keys_pattern(keys))}]"


# -- value formats, from the JSON Schemas -----------------------------------------------------


def _value_schema(schema_name: str, key: str) -> dict[str, Any] | None:
    """The (dereferenced) subschema of a canonical key's value, if the schema has one."""
    schema = load_schema(schema_name)
    sub = schema.get("properties", {}).get(key)
    if sub is None:
        sub = next((s for p, s in schema.get("patternProperties", {}).items() if re.search(p, key)), None)
    if sub is None:
        return None
    ref = sub.get("$ref", "")
    resolved: dict[str, Any] = schema["$defs"][ref.split("/")[-1]] if ref else sub
    return resolved


def _pattern(schema_name: str, key: str) -> tuple[str, str]:
    """The value pattern of ``key`` and what it describes."""
    sub = _value_schema(schema_name, key)
    assert sub is not None and "pattern" in sub, key
    return sub["pattern"], sub.get("description", f"matching {sub['pattern']}")


# -- the rules ------------------------------------------------------------------------------------


def checks() -> list[Check]:
    """Every rule of the generated file, in file order."""
    return [*_structure(), *_spelling(), *_wifi_nodes(), *_readings(), *_access_points(), *_whole_nodes()]


def _structure() -> Iterator[Check]:
    k = kinds()
    area, passage = k["area"], k["passage"]
    type_spec = key_table().spec_for("osmAG:type")
    furniture = "".join(f"[!{string(key)}]" for key in FURNITURE_KEYS)
    yield Check("WAY_UNTYPED", (f'way[!"osmAG:type"]{furniture}',), "",
                (Example("way", (("name", "wall"),)),),
                (area.example(), passage.example(), Example("way", (("osmAG:furniture_type", "oven"),))))
    yield Check("TYPE_UNKNOWN", (f'way["osmAG:type"]["osmAG:type"!~{regex(keys_pattern(type_spec.values))}]',),
                "{0.key}={0.value}",
                (Example("way", (("osmAG:type", "room"),)),), (area.example(), passage.example()))
    yield Check("AREA_NOT_CLOSED", (area.select("!:closed"),), "",
                (area.example(),), (passage.example(),),
                note="JOSM's assertion objects are open ways: no closed example can be given")
    at = key_table().spec_for("osmAG:areaType")
    at_keys = (at.key, *at.aliases)
    yield Check("AREA_TYPE_MISSING", (area.select(_not(*at_keys)),), "",
                (area.example({at.key: None}),), (area.example(), area.example({at.key: None, at.aliases[0]: "room"})))
    known = keys_pattern([*at.values, *at.value_aliases])
    yield Check("AREA_TYPE_UNKNOWN", tuple(
        area.select(f"[{string(s)}]", f"[{string(s)}!~{regex(known)}]", _not(*(o for o in at_keys if o != s)))
        for s in at_keys),
        "{1.key}={1.value}",
        (area.example({at.key: "office"}), area.example({at.key: None, at.aliases[0]: "office"})),
        (area.example(), area.example({at.key: "stair"})))
    wall = key_table().spec_for("osmAG:WiFi:wall")
    yield Check("WALL_KIND_UNKNOWN",
                (area.select(f"[{string(wall.key)}]", f"[{string(wall.key)}!~{regex(keys_pattern(wall.values))}]"),),
                "{1.key}={1.value}",
                (area.example({wall.key: "concrete"}),), (area.example(), area.example({wall.key: "outline"})))
    yield Check("LEVEL_MISSING", (area.select(_not("level")), passage.select(_not("level"))), "",
                (area.example({"level": None}), passage.example({"level": None})), (area.example(),))
    # parse_level: ASCII digits within -999..999, Unicode white space around them.
    level = regex(r"^(?U)\s*-?0*[0-9]{1,3}\s*$")
    yield Check("LEVEL_NOT_INTEGER", tuple(kind.select('["level"]', f'["level"!~{level}]') for kind in (area, passage)),
                "{1.key}={1.value}",
                (area.example({"level": "1;2"}), passage.example({"level": "1.5"}), area.example({"level": "1000"})),
                (area.example({"level": "-1"}), passage.example()))
    for side in ("osmAG:from", "osmAG:to"):
        yield Check("PASSAGE_REF_MISSING", (passage.select(_not(side)),), f"no {side}",
                    (passage.example({side: None}),), (passage.example(),))


def _spelling() -> Iterator[Check]:
    t = key_table()
    k = kinds()
    samples = _sample_values()
    for spec in t.specs:
        objects = [k[o] for o in spec.objects if o in ("fingerprint", "AP", "area", "passage")]
        pairs = [(params, *spellings(spec, **params)) for params in covered_params(spec)]
        if not objects or not any(aliases for _, _, aliases in pairs):
            continue
        # Only with one spelling present: renaming must not overwrite a value.
        renames = tuple(
            kind.select(f"[{string(alias)}]", _not(canonical), _none_of(a for a in aliases if a != alias), fix=True)
            for kind in objects for _params, canonical, aliases in pairs for alias in aliases)
        # Examples at index 1 (where the published data starts) and at the last index covered.
        ends = sorted({min(1, len(pairs) - 1), len(pairs) - 1})
        value = samples[spec.key]
        kind = objects[0]
        matches = tuple(kind.example({pairs[n][1]: None, pairs[n][2][0]: value}) for n in ends)
        _, canonical, aliases = pairs[ends[0]]
        yield Check("KEY_ALIAS", renames, "{1.key}", matches,
                    (kind.example({canonical: value}),), fixes=('fixChangeKey: "{1.key} => {2.key}"',),
                    hint="Fix renames it to {2.key}",
                    gaps=(kind.example({canonical: value, aliases[0]: value}),), note=f"aliases of {spec.key}")
    for dep in t.deprecations:
        objects = [k[o] for o in dep.objects if o in ("fingerprint", "AP", "area", "passage")]
        keys = list(dict.fromkeys(
            fill(template, {"band": band}) for template in (dep.key, *dep.also)
            for names in band_spellings().values() for band in names))
        selectors = tuple(kind.select(f"[{string(key)}]", fix=True) for kind in objects for key in keys)
        yield Check("KEY_DEPRECATED", selectors, "{1.key}",
                    (objects[0].example({keys[0]: "2.4G"}), objects[0].example({keys[-1]: "6E"})),
                    (objects[0].example(),), fixes=('fixRemove: "{1.key}"',), note=f"deprecated: {dep.key}",
                    hint=f"{dep.why.split(';')[0]}; Fix removes it")
    for spec in t.specs:
        objects = [k[o] for o in spec.objects if o in ("fingerprint", "AP", "area", "passage")]
        is_type = spec.key == "osmAG:node:type"
        for alias_value, canonical_value in spec.value_aliases.items():
            # The node type's alias value is what makes the node a fingerprint or an AP: it comes alone.
            targets = [kind for kind in objects if not is_type or kind.name == canonical_value]
            selectors = tuple(
                f"node[{string(key)}={string(alias_value)}]" if is_type
                else kind.select(f"[{string(key)}={string(alias_value)}]", fix=True)
                for kind in targets for key in (spec.key, *spec.aliases))
            slot = 0 if is_type else 1
            kind = targets[0]
            message = f"{{{slot}.key}}={alias_value}"
            fix = f'fixAdd: "{{{slot}.key}}={canonical_value}"'
            yield Check("VALUE_ALIAS", selectors, message, (kind.example({spec.key: alias_value}),),
                        (kind.example({spec.key: canonical_value}),), fixes=(fix,),
                        hint=f"Fix writes {canonical_value}")


def _sample_values() -> dict[str, str]:
    """A valid value for each key template (for the examples)."""
    return {
        "osmAG:WiFi:BSSID:<i>": MAC, "osmAG:WiFi:RSSI:<i>": "-57.5", "osmAG:WiFi:Freq:<i>": "5180",
        "osmAG:WiFi:Fingerprint:Floor": "1", "osmAG:WiFi:Yaw": "0.5", "osmAG:WiFi:AP:level": "1",
        "osmAG:WiFi:BSSID:<band>:<k>": MAC, "osmAG:areaType": "room",
    }


_SCHEMAS = {"fingerprint": "fingerprint-node", "AP": "ap-node", "fix": "fix-node"}


def _wifi_nodes() -> Iterator[Check]:
    t = key_table()
    k = kinds()
    type_spec = t.spec_for("osmAG:node:type")
    every_type = [*type_spec.values, *type_spec.value_aliases]
    yield Check("WIFI_TYPE_UNKNOWN",
                (f'node["osmAG:node:type"]["osmAG:node:type"!~{regex(keys_pattern(every_type))}]',),
                "{0.key}={0.value}",
                (Example("node", (("osmAG:node:type", "router"),)),),
                tuple(kind.example() for kind in (k["fingerprint"], k["AP"], k["fix"])))
    for name, schema_name in _SCHEMAS.items():
        kind = k[name]
        schema = load_schema(schema_name)
        # An alias of the node type (osmAG:node:type=ap) is VALUE_ALIAS, with its Fix, and nothing else.
        for key in schema["required"]:
            if key == "osmAG:node:type":
                continue
            canonical, aliases = spellings(t.spec_for(key))
            yield Check("WIFI_SCHEMA", (kind.select(_not(canonical, *aliases)),), f"no {key}",
                        (kind.example({key: None}),), (kind.example(),), hint="the tag is required")
        for key in schema["properties"]:
            if key == "osmAG:node:type":
                continue
            value = _value_schema(schema_name, key)
            assert value is not None
            if "enum" in value:
                pattern, what = keys_pattern(value["enum"]), "one of " + ", ".join(value["enum"])
                good = value["enum"][0]
            elif "pattern" in value:
                pattern, what = value["pattern"], value.get("description", "valid")
                good = next(v for v in ("1", "0.5", "-1") if re.search(pattern, v))
            else:
                continue  # any text
            _, aliases = spellings(t.spec_for(key))
            yield Check("WIFI_SCHEMA", (kind.select(f"[{string(key)}]", f"[{string(key)}!~{regex(pattern)}]",
                                                    _none_of(aliases)),),
                        "{1.key}={1.value}", (kind.example({key: "x1"}),),
                        (kind.example({key: good}), kind.example()), hint=f"must be {what}")


def _reading_spellings() -> dict[str, tuple[tuple[str, tuple[str, ...]], ...]]:
    """Per part (BSSID, RSSI, Freq): (canonical key, aliases) for every covered index."""
    t = key_table()
    out = {}
    for part in ("BSSID", "RSSI", "Freq"):
        spec = t.spec_for(f"osmAG:WiFi:{part}:<i>")
        out[part] = tuple(spellings(spec, i=str(i)) for i in range(MAX_READING_INDEX + 1))
    return out


def _readings() -> Iterator[Check]:
    fp = kinds()["fingerprint"]
    parts = _reading_spellings()
    indices = range(MAX_READING_INDEX + 1)

    def at(i: int, **values: str | None) -> Example:
        return fp.example({f"osmAG:WiFi:{p}:{i}": v for p, v in values.items()})

    full = {"BSSID": MAC, "RSSI": "-57.5", "Freq": "5180"}
    # READING_INCOMPLETE: one finding per reading, as osmag-tool validate reports it. A block per set of
    # missing parts, a selector per index: exactly one selector matches an incomplete reading. The first
    # present part is tested in its canonical spelling (condition 1, named in the message).
    names = list(parts)
    for missing in (m for r in (2, 1) for m in combinations(names, r)):
        present = [p for p in names if p not in missing]
        yield Check("READING_INCOMPLETE", tuple(
            fp.select(f"[{string(parts[present[0]][i][0])}]", *(_any_of([parts[p][i][0], *parts[p][i][1]])
                                                                 for p in present[1:]),
                      *(_none_of([parts[m][i][0], *parts[m][i][1]]) for m in missing))
            for i in indices),
            "{1.key}",
            (at(1, **dict.fromkeys(missing)), at(MAX_READING_INDEX, **{**full, **dict.fromkeys(missing)})),
            # The missing part in an alias spelling completes the reading.
            (fp.example(), fp.example({f"osmAG:WiFi:{p}:2": full[p] for p in present}
                                      | {parts[m][2][1][0]: full[m] for m in missing})),
            hint=f"no {' or '.join(missing)} of the same index")
    schema = "fingerprint-node"
    for part, code in (("BSSID", "BSSID_INVALID"), ("RSSI", "RSSI_INVALID"), ("Freq", "FREQ_INVALID")):
        pattern, _ = _pattern(schema, f"osmAG:WiFi:{part}:0")
        yield Check(code, tuple(
            fp.select(f"[{string(key)}]", f"[{string(key)}!~{regex(pattern)}]", _none_of(aliases))
            for key, aliases in parts[part]),
            "{1.key}={1.value}",
            (at(1, **{part: "x1"}), at(MAX_READING_INDEX, **{**full, part: "x1"})),
            (fp.example(), at(MAX_READING_INDEX, **full)))
    number, _ = _pattern(schema, "osmAG:WiFi:RSSI:0")

    def rssi(*conditions: str) -> tuple[str, ...]:
        # The Python validator checks the RSSI of complete readings (a BSSID of the same index).
        out = []
        for (key, aliases), (b_key, b_aliases) in zip(parts["RSSI"], parts["BSSID"], strict=True):
            conds = [c.replace("KEY", string(key)) for c in conditions]
            out.append(fp.select(f"[{string(key)}]", f"[{string(key)}=~{regex(number)}]", *conds,
                                 _none_of(aliases), _any_of([b_key, *b_aliases])))
        return tuple(out)

    yield Check("RSSI_OUT_OF_RANGE", rssi(f"[KEY < {RSSI_MIN_DBM:g}]") + rssi(f"[KEY > {RSSI_MAX_DBM:g}]"),
                "{1.key}={1.value}",
                (at(1, RSSI="12.5"), at(MAX_READING_INDEX, **{**full, "RSSI": "-120.5"})),
                (fp.example(), at(1, RSSI="0"), at(1, RSSI="-120"), fp.example({"osmAG:WiFi:RSSI:7": "12.5"})))
    yield Check("RSSI_SUSPICIOUS", rssi(f"[KEY > {RSSI_WARN_DBM:g}]", f"[KEY <= {RSSI_MAX_DBM:g}]"),
                "{1.key}={1.value}",
                (at(1, RSSI="-19.5"), at(MAX_READING_INDEX, **{**full, "RSSI": "0"})),
                (fp.example(), at(1, RSSI="-20"), at(1, RSSI="7")))
    channels = sorted({str(f) for table in channel_table().values() for f in table.values()})
    selectors = []
    for (key, aliases), b, r in zip(parts["Freq"], parts["BSSID"], parts["RSSI"], strict=True):
        # float(...) of more than 308 digits is infinite, which the Python validator skips.
        selectors.append(fp.select(f"[{string(key)}]", f"[{string(key)}=~/^[0-9]{{1,308}}$/]",
                                   f"[{string(key)}!~{regex('^0*' + alternation(channels) + '$')}]",
                                   _none_of(aliases), _any_of([b[0], *b[1]]), _any_of([r[0], *r[1]])))
    yield Check("FREQ_NOT_CHANNEL", tuple(selectors),
                "{1.key}={1.value}",
                (at(1, Freq="5190"), at(MAX_READING_INDEX, **{**full, "Freq": "2400"})),
                (fp.example(), at(1, Freq="02412"), fp.example({"osmAG:WiFi:Freq:9": "5190"})))


def _access_points() -> Iterator[Check]:
    ap = kinds()["AP"]
    spec = key_table().spec_for("osmAG:WiFi:BSSID:<band>:<k>")
    every_bssid = any_index_pattern(spec)
    yield Check("AP_NO_BSSID", (ap.select(f"[!{regex(every_bssid)}]"),), "",
                (ap.example({"osmAG:WiFi:BSSID:5G:0": None}),),
                (ap.example(), ap.example({"osmAG:WiFi:BSSID:5G:0": None, "osmAG:WIFI:BSSID:5.8G:0": MAC})))
    tx = string(TX_OFFSET_KEY)
    number, _ = _pattern("ap-node", TX_OFFSET_KEY)
    yield Check("AP_TX_OFFSET_RANGE", tuple(ap.select(f"[{tx}]", f"[{tx}=~{regex(number)}]", f"[{tx} {op}]")
                                            for op in (f"< {-TX_OFFSET_LIMIT_DB:g}", f"> {TX_OFFSET_LIMIT_DB:g}")),
                "{1.key}={1.value}",
                (ap.example({TX_OFFSET_KEY: "31"}), ap.example({TX_OFFSET_KEY: "-30.5"})),
                (ap.example(), ap.example({TX_OFFSET_KEY: "-30"}), ap.example({TX_OFFSET_KEY: "12.5"})))
    listed = f"tag_regex({string(every_bssid)})"
    yield Check("BSSID_REPEATED", (ap.select(f"[count(uniq_list({listed})) < count({listed})]"),),
                "",
                (ap.example({"osmAG:WiFi:BSSID:5G:4": MAC}),),
                (ap.example({"osmAG:WiFi:BSSID:5G:4": "5c:c0:a0:c0:15:13"}),),
                note="exact-case repeats; the Python validator also finds repeats that differ in case")
    pattern, _ = _pattern("ap-node", "osmAG:WiFi:BSSID:5G:0")
    selectors = []
    for params in covered_params(spec):
        key, aliases = spellings(spec, **params)
        selectors.append(ap.select(f"[{string(key)}]", f"[{string(key)}!~{regex(pattern)}]", _none_of(aliases)))
    yield Check("BSSID_INVALID", tuple(selectors), "{1.key}={1.value}",
                (ap.example({"osmAG:WiFi:BSSID:5G:0": "5c:c0:a0:c0:15"}),
                 ap.example({f"osmAG:WiFi:BSSID:6G:{MAX_LIST_INDEX}": "x1"})),
                (ap.example(), ap.example({"osmAG:WiFi:BSSID:2G4:1": MAC.upper()})))


def _whole_nodes() -> Iterator[Check]:
    """Rules on all the readings or BSSIDs of a node at once, whatever their indices."""
    t = key_table()
    ap, fp = kinds()["AP"], kinds()["fingerprint"]
    # Upper case is cosmetic; only with canonical keys, whose values the Python validator reads.
    case = '[regexp_test("(?s).*[A-Z].*", join_list(" ", tag_regex({})))]'
    alias_bssid = regex("^osmAG:(?:WIFI:BSSID:|WiFi:BSSID:(?:" + alternation(
        s for names in band_spellings().values() for s in names[1:]) + "):)")
    yield Check("BSSID_CASE", (fp.select(case.format(string(any_index_pattern(t.spec_for("osmAG:WiFi:BSSID:<i>")))),
                                         f"[!{alias_bssid}]"),
                               ap.select(case.format(string("BSSID")), f"[!{alias_bssid}]")),
                "",
                (fp.example({"osmAG:WiFi:BSSID:1": MAC.upper()}), ap.example({"osmAG:WiFi:BSSID:5G:0": MAC.upper()})),
                (fp.example(), ap.example(), fp.example({"name": "ABC"})))
    reading_specs = [t.spec_for(f"osmAG:WiFi:{p}:<i>") for p in ("BSSID", "RSSI", "Freq")]
    any_reading = "^(?:" + "|".join(any_index_pattern(s)[1:-1] for s in reading_specs) + ")$"
    yield Check("FINGERPRINT_EMPTY", (fp.select(f"[!{regex(any_reading)}]"),), "",
                (fp.example({f"osmAG:WiFi:{p}:1": None for p in ("BSSID", "RSSI", "Freq")}),),
                (fp.example(), fp.example({"osmAG:WiFi:BSSID:1": None, "osmAG:WiFi:Freq:1": None})))


def class_rules() -> list[str]:
    """The rules that set a class per object kind, for the other rules' selectors."""
    return [f"{kind.osm_type}{kind.condition} {{ set {kind.css_class}; }}" for kind in kinds().values()]


def covered_codes() -> list[str]:
    """Codes of the Python rules the file mirrors, in the validator's order."""
    found = {c.code for c in checks()}
    return [code for code in RULES if code in found]


def render() -> str:
    """The whole ``osmag-wifi.validator.mapcss``."""
    head = f"""/*
 * osmAG WiFi: JOSM validator rules (tag checker), generated from the osmag-wifi tag specification {spec_version()}.
 * Do not edit: regenerate with `osmag-tool josm export DIR`.
 *
 * Each finding is grouped as "osmAG CODE: title", CODE being the rule of `osmag-tool validate` it mirrors;
 * a finding here is one `osmag-tool validate` reports too, on the same object. Per-reading rules cover
 * osmAG:WiFi:BSSID/RSSI/Freq:<i> for i = 0..{MAX_READING_INDEX} and AP lists
 * osmAG:WiFi:BSSID:<band>:<k> for k = 0..{MAX_LIST_INDEX}; `osmag-tool validate` checks every index, and the
 * rules that need several objects at once.
 */

meta {{
  title: "osmAG WiFi";
  version: "{spec_version()}";
  description: "osmAG structure and WiFi tags, as osmag-tool validate checks them";
  author: "osmag-wifi";
}}

/* Object kinds, as osmag-tool validate reads them */
"""
    body = "\n\n".join(c.render() for c in checks())
    return head + "\n".join(class_rules()) + "\n\n" + body + "\n"


__all__ = ["PARTLY", "PYTHON_ONLY", "Check", "Example", "Kind", "checks", "covered_codes", "kinds", "render"]
