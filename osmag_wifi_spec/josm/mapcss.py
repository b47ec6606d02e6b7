"""Small builders for MapCSS text: string and regex literals, and compact regular expressions.

JOSM's MapCSS regular expressions are Java ones; everything built here uses
the syntax Java and Python share, so the tests can check a pattern in Python
and JOSM runs the same text.
"""

from __future__ import annotations

import re
from collections import defaultdict
from collections.abc import Iterable
from functools import cache

_SPECIAL = set(".^$*+?()[]{}|\\")


def string(text: str) -> str:
    r"""A MapCSS string literal.

    Examples
    --------
    >>> print(string('say "hi"'))
    "say \"hi\""
    """
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def regex(pattern: str) -> str:
    """A MapCSS regular-expression literal ``/.../``."""
    if "/" in pattern or "\n" in pattern:
        raise ValueError(f"pattern {pattern!r} cannot be a MapCSS regex literal")
    return f"/{pattern}/"


def escape(text: str) -> str:
    """``text`` as a regex that matches it literally (valid in Java and Python)."""
    return "".join("\\" + c if c in _SPECIAL else c for c in text)


def alternation(words: Iterable[str]) -> str:
    """A compact regular expression, without anchors, matching exactly ``words``.

    Words sharing a prefix share it in the pattern, and characters followed by
    the same rest become a character class, so the 111 WiFi channel centre
    frequencies fit in a pattern of about a hundred characters.

    Examples
    --------
    >>> alternation(["osmAG:WiFi:Freq:7", "osmAG:WIFI:Freq:7", "osmAG:WiFi:Frequency:7"])
    'osmAG:W(?:IFI:Freq|iFi:Freq(?:uency)?):7'
    >>> alternation(["2412", "2417", "2422"])
    '24(?:1[27]|22)'
    """
    text, _atomic = _alternation(frozenset(words))
    return text


@cache
def _alternation(words: frozenset[str]) -> tuple[str, bool]:
    """Pattern for ``words`` and whether it is one atom (safe before ``?``)."""
    if not words:
        raise ValueError("no words to match")
    rest = words - {""}
    if not rest:
        return "", True
    # Optional suffixes factor out: {"Freq:7", "Frequency:7"} -> "Freq(?:uency)?:7".
    suffix = _common_suffix(rest) if "" not in words else ""
    if suffix and len(rest) > 1:
        body, atomic = _alternation(frozenset(w[: len(w) - len(suffix)] for w in rest))
        return (body + escape(suffix), False) if body else (escape(suffix), len(suffix) == 1)
    tails: dict[str, set[str]] = defaultdict(set)
    for w in rest:
        tails[w[0]].add(w[1:])
    heads: dict[frozenset[str], list[str]] = defaultdict(list)
    for char, tail in tails.items():
        heads[frozenset(tail)].append(char)
    branches = sorted(_char_class(sorted(chars)) + _alternation(tail)[0] for tail, chars in heads.items())
    if len(branches) == 1:
        body = branches[0]
        atomic = len(heads) == 1 and _is_atom(body)
    else:
        body, atomic = "(?:" + "|".join(branches) + ")", True
    if "" in words:
        return (body + "?", True) if atomic else ("(?:" + body + ")?", True)
    return body, atomic


def _common_suffix(words: frozenset[str]) -> str:
    first = next(iter(words))
    n = 0
    while n < len(first) and all(len(w) > n and w[-1 - n] == first[-1 - n] for w in words):
        n += 1
    # Keep at least one character per word so prefixes stay distinct.
    n = min(n, min(len(w) for w in words) - 1) if len(words) > 1 else 0
    return first[len(first) - n:] if n > 0 else ""


def _is_atom(body: str) -> bool:
    return len(body) == 1 or (len(body) == 2 and body[0] == "\\") or bool(re.fullmatch(r"\[[^\]]*\]", body))


def _char_class(chars: list[str]) -> str:
    if len(chars) == 1:
        return escape(chars[0])
    runs: list[list[str]] = []
    for c in chars:
        if runs and ord(c) == ord(runs[-1][-1]) + 1 and c.isalnum() and runs[-1][-1].isalnum():
            runs[-1].append(c)
        else:
            runs.append([c])
    parts = []
    for run in runs:
        if len(run) >= 3:
            parts.append(f"{_in_class(run[0])}-{_in_class(run[-1])}")
        else:
            parts.extend(_in_class(c) for c in run)
    return "[" + "".join(parts) + "]"


def _in_class(c: str) -> str:
    return "\\" + c if c in "]\\^-[" else c


#: One condition of a selector: ``[...]`` with quoted strings and regex literals inside.
_CONDITION = re.compile(r'\[(?:[^\]"/]|"(?:[^"\\]|\\.)*"|/(?:[^/\\]|\\.)*/)*\]')
_STR = r'"((?:[^"\\]|\\.)*)"'
_RE = r"/((?:[^/\\]|\\.)*)/"


def _unquote(text: str) -> str:
    return re.sub(r"\\(.)", r"\1", text)


def conditions(selector: str) -> tuple[str, list[str]]:
    """A simple selector's head (``node``, ``way``, ``node.cls``) and its ``[...]`` conditions, in order.

    Examples
    --------
    >>> conditions('node.fp["a"][!/^b$/]')
    ('node.fp', ['["a"]', '[!/^b$/]'])
    """
    head = selector.split("[", 1)[0]
    found = _CONDITION.findall(selector[len(head):])
    if "".join(found) != selector[len(head):]:
        raise ValueError(f"cannot split {selector!r} into conditions")
    return head, found


def matches(selector: str, osm_type: str, tags: dict[str, str], classes: dict[str, str] | None = None) -> bool:
    """Whether an object matches a selector, for the conditions the generated files use.

    It reads type, key presence and absence, ``=``, ``=~``, ``!~`` and key
    regexes; ``classes`` maps a class to the selector text that sets it. It
    raises ``ValueError`` on anything else (pseudo-classes, comparisons,
    functions), so a test cannot pass by ignoring a condition.

    Examples
    --------
    >>> matches('node["a"][!"b"]', "node", {"a": "1"})
    True
    >>> matches('node["a"=~/^1$/][!/^b/]', "node", {"a": "1", "bc": "2"})
    False
    """
    head, conds = conditions(selector)
    kind, _, cls = head.partition(".")
    if kind != osm_type:
        return False
    if cls:
        if classes is None or cls not in classes:
            raise ValueError(f"unknown class .{cls} in {selector!r}")
        if not matches(classes[cls], osm_type, tags, classes):
            return False
    return all(_holds(c, tags) for c in conds)


def _holds(condition: str, tags: dict[str, str]) -> bool:
    body = condition[1:-1]
    if m := re.fullmatch(_STR, body):
        return _unquote(m.group(1)) in tags
    if m := re.fullmatch("!" + _STR, body):
        return _unquote(m.group(1)) not in tags
    if m := re.fullmatch(_STR + r'=(?:' + _STR + r'|([^"/\[\]=~!<>]+))', body):
        value = _unquote(m.group(2)) if m.group(2) is not None else m.group(3)
        return tags.get(_unquote(m.group(1))) == value
    if m := re.fullmatch(_STR + r"([=!])~" + _RE, body):
        value = tags.get(_unquote(m.group(1)))
        if value is None:
            return m.group(2) == "!"
        found = re.search(_python_regex(m.group(3)), value) is not None
        return found != (m.group(2) == "!")
    if m := re.fullmatch(r"(!?)" + _RE, body):
        found = any(re.search(_python_regex(m.group(2)), k) for k in tags)
        return found != (m.group(1) == "!")
    if m := re.fullmatch(_STR + r" (<=?|>=?) (-?[0-9.]+)", body):
        try:
            value = float(tags.get(_unquote(m.group(1)), ""))
        except ValueError:
            return False
        return bool({"<": value < float(m.group(3)), "<=": value <= float(m.group(3)),
                     ">": value > float(m.group(3)), ">=": value >= float(m.group(3))}[m.group(2)])
    raise ValueError(f"condition {condition} is not one this matcher reads")


def _python_regex(pattern: str) -> str:
    # Java's (?U) (Unicode classes) is Python's default for text, and Python refuses it past the start.
    return pattern.replace("(?U)", "")
