"""Reading .osm XML into an :class:`~osmag_wifi_spec.io.osm_xml.OsmDocument`.

lxml (libxml2) parses and checks the file.  Every top-level item then gets
the exact bytes it spans in the file (when each item starts on a line of its
own, as JOSM writes them), so unchanged items are written back verbatim.

Validation is interactive, so reading is tuned for surveys of 10 MB:

* files over a few megabytes are parsed as two halves in two threads
  (libxml2 releases the GIL); any doubt, and the whole file is parsed once;
* tags are read with one C-level regex over the text, where lxml's own
  count confirms the regex found exactly its tags; otherwise from lxml's
  children.
"""

from __future__ import annotations

import re
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from itertools import chain
from pathlib import Path

import numpy as np
from lxml import etree

from osmag_wifi_spec.errors import OsmAgFileError, OsmAgParseError
from osmag_wifi_spec.io.osm_xml import (
    OSM_START_TAG,
    UPLOAD_VALUES,
    ElementKind,
    Item,
    OsmDocument,
    OsmElement,
    RawItem,
    XmlStyle,
)

#: Files at least this large are parsed in two halves, in parallel.
PARALLEL_PARSE_MIN_BYTES = 4_000_000


def read_osm(path: str | Path) -> OsmDocument:
    """Read an .osm XML file losslessly.

    Raises
    ------
    OsmAgFileError
        If the file is missing or unreadable.
    OsmAgParseError
        If it is not well-formed XML, or not an OSM file; the error carries
        the line and column.
    """
    p = Path(path)
    try:
        data = p.read_bytes()
    except FileNotFoundError:
        raise OsmAgFileError("no such file", path=p, hint="check the path") from None
    except IsADirectoryError:
        raise OsmAgFileError("is a folder, not a file", path=p) from None
    except OSError as exc:
        raise OsmAgFileError(f"cannot read: {exc.strerror}", path=p) from None
    return parse_osm_bytes(data, path=p)


def parse_osm_bytes(data: bytes, *, path: Path | None = None) -> OsmDocument:
    """Parse .osm XML from bytes (see :func:`read_osm`)."""
    parsed = _parse(data, path)
    root = parsed.roots[0]
    _check_root(root, path)
    children = [c for r in parsed.roots for c in r]
    lines = [
        c.sourceline + offset for r, offset in zip(parsed.roots, parsed.line_offsets, strict=True) for c in r
    ]
    style = XmlStyle.detect(data[:4096])
    spans = _item_spans(data, parsed, children, lines)
    fast = _tags_by_regex(data, parsed.roots, spans[1], style.quote) if spans else None
    items: list[Item] = []
    for j, el in enumerate(children):
        tag = el.tag
        raw = data[spans[1][j][0] : spans[1][j][1]] if spans is not None else None
        if tag in ("node", "way", "relation"):
            element = _read_element(el, lines[j], path, fast[j] if fast is not None else None)
            element.raw = raw
            items.append(element)
        else:
            name = tag if isinstance(tag, str) else ""
            text = raw if raw is not None else etree.tostring(el, with_tail=False)
            items.append(RawItem(text, lines[j], name))
    if spans is None:
        # Items do not each start on a line of their own: keep the data, not the bytes.
        return OsmDocument(
            osm_attrs=dict(root.attrib), items=items, style=style,
            prolog=_prolog_without_items(data), epilogue=None, path=path,
        )
    prolog, _, epilogue = spans
    return OsmDocument(
        osm_attrs=dict(root.attrib), items=items, style=style,
        prolog=prolog, epilogue=epilogue, path=path,
    )


def _check_root(root: etree._Element, path: Path | None) -> None:
    if root.tag != "osm":
        raise OsmAgParseError(
            f"not an OSM file: the root element is <{root.tag}>, not <osm>",
            path=path, line=root.sourceline, column=1, hint="give an .osm file saved by JOSM",
        )
    version = root.get("version")
    if version != "0.6":
        raise OsmAgParseError(
            f"unsupported OSM version {version!r} (JOSM reads only 0.6)",
            path=path, line=root.sourceline, hint="set version='0.6' on <osm>",
        )
    upload = root.get("upload")
    if upload is not None and upload.lower() not in UPLOAD_VALUES:
        raise OsmAgParseError(
            f"upload={upload!r} on <osm> is not true, false or never; JOSM refuses the file",
            path=path, line=root.sourceline, hint="use upload='never' or remove it",
        )


# -- parsing -------------------------------------------------------------------


@dataclass
class _Parsed:
    """The file as one or two lxml trees; chunk lines plus offset = file lines."""

    roots: list[etree._Element]
    line_offsets: list[int]


def _parser(huge: bool) -> etree.XMLParser:
    # huge_tree lifts libxml2's safety limits (10 MB text nodes) but parses
    # slower, so it is only the retry for files that need it.
    return etree.XMLParser(
        resolve_entities=False, no_network=True, huge_tree=huge, remove_comments=False
    )


def _parse(data: bytes, path: Path | None) -> _Parsed:
    if len(data) >= PARALLEL_PARSE_MIN_BYTES:
        halves = _parse_halves(data)
        if halves is not None:
            return halves
    return _Parsed([_parse_whole(data, path)], [0])


def _parse_whole(data: bytes, path: Path | None) -> etree._Element:
    for huge in (False, True):
        try:
            return etree.fromstring(data, _parser(huge))
        except etree.XMLSyntaxError as exc:
            if not huge and "huge" in str(exc).lower():
                continue
            line, col = exc.position if exc.position else (None, None)
            msg = str(exc.msg or exc).split(", line ")[0]
            raise OsmAgParseError(
                f"malformed XML: {msg}", path=path, line=line, column=col,
                hint="fix the XML, or reopen and save the file in JOSM",
            ) from None
    raise AssertionError("unreachable")


_ITEM_LINE = re.compile(rb"\n[ \t]*<(?:node|way|relation)[ \t\r\n/>]")


def _parse_halves(data: bytes) -> _Parsed | None:
    """Parse the two halves of a large file in parallel, split between two items.

    Either half failing (the split fell inside a comment, an entity is
    declared in the prolog, the file is malformed) returns None, and the
    caller parses the whole file, which also words any error correctly.
    """
    head = OSM_START_TAG.search(data, 0, 65536)
    if head is None:
        return None
    cut_match = _ITEM_LINE.search(data, max(len(data) // 2, head.end()))
    if cut_match is None:
        return None
    cut = cut_match.start() + 1
    header = data[: head.end()] + b"\n"
    first = data[:cut] + b"</osm>\n"
    second = header + data[cut:]
    with ThreadPoolExecutor(max_workers=2) as pool:
        jobs = [pool.submit(etree.fromstring, chunk, _parser(False)) for chunk in (first, second)]
        try:
            roots = [job.result() for job in jobs]
        except etree.XMLSyntaxError:
            return None
    # Lines of the second half: drop the copied header, add the lines before the cut.
    offset = data.count(b"\n", 0, cut) - header.count(b"\n")
    return _Parsed(roots, [0, offset])


# -- items and their bytes -------------------------------------------------------


def _item_spans(
    data: bytes, parsed: _Parsed, children: list[etree._Element], lines: list[int]
) -> tuple[bytes, list[tuple[int, int]], bytes] | None:
    """Byte spans of the items, when each starts on a line of its own."""
    if not children or any("\n" not in (r.text or "") for r in parsed.roots):
        return None
    if any(b <= a for a, b in zip(lines, lines[1:], strict=False)):
        return None
    # The first half's last item is followed by the "</osm>" we appended.
    if any("\n" not in (c.tail or "") for c in children):
        return None
    nl = np.flatnonzero(np.frombuffer(data, dtype=np.uint8) == 10)
    starts = np.concatenate(([0], nl + 1)).tolist()
    close = data.rfind(b"</osm")
    if close < 0:
        return None
    close_line_start = data.rfind(b"\n", 0, close) + 1
    # libxml2 (2.14) reports some lines past 65535 one too high: check each
    # item really starts on its line, and take the line above where it does.
    for j, c in enumerate(children):
        mark = b"<" + (c.tag.encode() if isinstance(c.tag, str) else b"!")
        for line in (lines[j], lines[j] - 1, lines[j] + 1):
            if 0 < line <= len(starts) and data.startswith(mark, _INDENT.match(data, starts[line - 1]).end()):
                lines[j] = line
                break
        else:
            return None
    if any(b <= a for a, b in zip(lines, lines[1:], strict=False)):
        return None
    offsets = [starts[ln - 1] for ln in lines] + [close_line_start]
    if data[close_line_start:close].strip() or offsets[-1] <= offsets[-2]:
        return None
    spans = list(zip(offsets[:-1], offsets[1:], strict=True))
    return data[: offsets[0]], spans, data[close_line_start:]


_INDENT = re.compile(rb"[ \t]*")


def _prolog_without_items(data: bytes) -> bytes:
    m = OSM_START_TAG.search(data)
    if not m:
        return b"<?xml version='1.0' encoding='UTF-8'?>\n<osm version='0.6'>\n"
    return data[: m.end()] + b"\n"


# Every tag of the file as JOSM writes it.  One C-level regex over the text is
# several times faster than walking lxml's 100k child elements.  It is used
# only when lxml counts as many tags as it found, and nothing in the file
# could make the two readings differ: entities, comments, CDATA, processing
# instructions, tabs or CRs (XML turns those into spaces in attribute values).
_TAG_RX = {
    q: re.compile(rf"<tag k={q}([^{q}\n]*){q} v={q}([^{q}\n]*){q} ?/>") for q in ("'", '"')
}
_COUNT_TAGS = etree.XPath("count(*/tag)")


def _tags_by_regex(
    data: bytes, roots: list[etree._Element], spans: list[tuple[int, int]], quote: str
) -> list[list[tuple[str, str]]] | None:
    """Tags of each top-level item, or None where the fast reading may differ."""
    body = data[spans[0][0] : spans[-1][1]]
    if any(mark in body for mark in (b"&", b"<!", b"<?", b"\t", b"\r")):
        return None
    text = data.decode("utf-8")
    findall = _TAG_RX[quote].findall
    if text.isascii():
        out = [findall(text, a, b) for a, b in spans]
    else:
        out = [findall(data[a:b].decode("utf-8")) for a, b in spans]
    # Every regex hit is a real <tag> (no comments or CDATA can fake one); if
    # lxml counts as many, none was missed either.
    if sum(map(len, out)) != sum(int(_COUNT_TAGS(r)) for r in roots):
        return None
    return out


def _read_element(
    el: etree._Element, line: int, path: Path | None, fast_tags: list[tuple[str, str]] | None
) -> OsmElement:
    kind: ElementKind = el.tag  # type: ignore[assignment]
    attrs = dict(el.attrib)
    id_text = attrs.get("id")
    try:
        if id_text is None or int(id_text) == 0:
            raise ValueError
    except ValueError:
        raise OsmAgParseError(
            f"<{kind}> has {'no id' if id_text is None else f'id={id_text!r}'}; "
            "JOSM needs a non-zero integer id",
            path=path, line=line, hint="give it a unique negative id",
        ) from None
    if kind == "node" and fast_tags is not None:
        return OsmElement(kind, attrs, fast_tags, line=line)
    # Filtering children by name in C is several times faster than reading
    # ``child.tag`` in Python.
    tags: list[tuple[str, str]]
    if fast_tags is not None:
        tags = fast_tags
    else:
        tags = [(c.get("k"), c.get("v")) for c in el.iterchildren("tag")]  # type: ignore[misc]
    refs: list[str] = [c.get("ref") for c in el.iterchildren("nd")]  # type: ignore[misc]
    members = [dict(c.attrib) for c in el.iterchildren("member")]
    extra: list[bytes] = []
    if len(el) != len(tags) + len(refs) + len(members):
        known = {"tag", "nd", "member"}
        extra = [
            etree.tostring(c, with_tail=False)
            for c in el
            if not (isinstance(c.tag, str) and c.tag in known)
        ]
    if None in chain.from_iterable(tags):
        for child in el.iterchildren("tag"):
            missing = "k" if child.get("k") is None else "v" if child.get("v") is None else ""
            if missing:
                raise OsmAgParseError(
                    f"<tag> in {kind}/{id_text} lacks its {missing} attribute",
                    path=path, line=child.sourceline + line - el.sourceline,
                    hint="every tag needs k and v",
                )
    if None in refs:
        raise OsmAgParseError(f"<nd> in {kind}/{id_text} has no ref", path=path, line=line)
    return OsmElement(kind, attrs, tags, refs, members, extra, line)
