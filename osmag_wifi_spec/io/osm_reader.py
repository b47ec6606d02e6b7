"""Reading .osm XML into an :class:`~osmag_wifi_spec.io.osm_xml.OsmDocument`.

lxml (libxml2) parses and checks the file.  Every top-level item then gets
the exact bytes it spans in the file (when each item starts on a line of its
own, as JOSM writes them), so unchanged items are written back verbatim; the
items hold views of the file's bytes, so those are in memory once. Commands
that change little or nothing (validate, info, compact, fit-model) read with
``keep_bytes=False``: the file is read a slice at a time, and items hold
where their bytes are in it.

Validation is interactive, and a 10 MB survey holds some 200,000 ``<tag>``
elements; building and walking an lxml element for each costs most of the
time, and about ten times the file in memory.  So where a file is written the
way JOSM writes it, its ``<tag k=.. v=.. />`` and ``<nd ref=.. />`` elements
are cut out with one C-level regex, and lxml parses the rest (the skeleton:
nodes, ways, their members).  The file is cut in slices of a megabyte, in
bytes, and each distinct tag is decoded once (a survey repeats a few thousand
of them a million times), so neither the file's text nor its pieces ever
exist whole.  The cut-out pieces are well-formed by the regex's own grammar,
their references (``&apos;``) are resolved as XML resolves them, and every
condition that could make the two readings differ sends the file down the
plain path instead, where lxml reads everything (see :func:`_split_tags`).
Tests check both paths give the same document.
"""

from __future__ import annotations

import operator
import os
import re
import stat
from array import array
from collections.abc import Iterator
from dataclasses import dataclass
from itertools import accumulate, chain, compress, filterfalse, pairwise, repeat
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np
import numpy.typing as npt
from lxml import etree

from osmag_wifi_spec.errors import OsmAgFileError, OsmAgParseError
from osmag_wifi_spec.io.files import input_stat, read_input_bytes
from osmag_wifi_spec.io.osm_xml import (
    OSM_START_TAG,
    UPLOAD_VALUES,
    ElementKind,
    FileSource,
    FileSpan,
    Item,
    OsmDocument,
    OsmElement,
    RawItem,
    XmlStyle,
    bulk_allocation,
    id_number,
)


def read_osm(path: str | Path, *, keep_bytes: bool = True) -> OsmDocument:
    """Read an .osm XML file losslessly.

    ``keep_bytes=False`` holds no copy of a regular file's bytes, for a
    command that reads more than it writes: the file is read a slice at a
    time, and writing the document reads its untouched objects from the file
    again (refusing a file that changed meanwhile; see
    :class:`~osmag_wifi_spec.io.osm_xml.FileSource`). A pipe, and a file
    whose odd spelling takes the plain path, are held whole all the same.

    Raises
    ------
    OsmAgFileError
        If the file is missing or unreadable.
    OsmAgParseError
        If it is not well-formed XML, or not an OSM file; the error carries
        the line and column.
    """
    p = Path(path)
    if not keep_bytes and stat.S_ISREG(input_stat(p).st_mode):
        try:
            f = p.open("rb")  # closed by the with below
        except OSError as exc:
            raise OsmAgFileError(f"cannot read: {exc.strerror or exc}", path=p) from None
        with f, bulk_allocation():
            source = FileSource(p, os.fstat(f.fileno()))
            style = XmlStyle.detect(f.read(4096))
            f.seek(0)
            doc = _parse_fast(f, source, style, p)
        if doc is not None:
            return doc
    return parse_osm_bytes(read_input_bytes(p), path=p)


def parse_osm_bytes(data: bytes, *, path: Path | None = None, fast: bool = True) -> OsmDocument:
    """Parse .osm XML from bytes (see :func:`read_osm`).

    ``fast=False`` forces the plain path, where lxml reads every tag.
    """
    with bulk_allocation():
        style = XmlStyle.detect(data[:4096])
        doc = _parse_fast(data, None, style, path) if fast else None
        return doc if doc is not None else _parse_plain(data, style, path)


def _parse_fast(data: bytes | BinaryIO, source: FileSource | None, style: XmlStyle,
                path: Path | None) -> OsmDocument | None:
    """The fast path (tags cut out by regex, the skeleton parsed by lxml), or None where the plain path must read.

    ``data`` is the file's bytes, whose views the items keep; or the file,
    open at its start, whose spans in ``source`` they keep.
    """
    size = source.size if source is not None else None
    split = _split_tags(data, style.quote, size)
    if split is None:
        return None
    sk = split.skeleton
    skeleton = _read_skeleton(sk)
    if skeleton is None or not skeleton.plain_enough():
        return None  # let the full parse word the error, or read the odd nesting
    children = skeleton.children
    starts = _locate_elements(sk, children)
    if starts is None:
        return None
    # Cutting tags out removed no newline: skeleton lines are file lines.
    lines = _line_numbers(sk, starts)
    spans = _skeleton_spans(split, children, starts, lines)
    cut = _assign_cut(split, children, starts)
    if cut is None:
        return None  # a cut-out tag did not sit inside its element: read it all with lxml
    del split  # the tags and references now belong to the items
    if spans is None and any(c.tag not in ("node", "way", "relation") for c in children):
        return None  # an item kept as text, which only a tree can give without its bytes
    # Items keep views into the file's bytes, not copies of them: one copy of the file in memory;
    # or, with no copy, where they are in the file.
    view = memoryview(data) if isinstance(data, bytes) else None
    file = None if isinstance(data, bytes) else data
    items: list[Item] = []
    for j, c in enumerate(children):
        raw: memoryview | FileSpan | None = None
        if spans is not None:
            a, b = spans[1][j]
            if view is not None:
                raw = view[a:b]
            else:
                assert source is not None
                raw = FileSpan(source, a, b)
        if c.tag in ("node", "way", "relation"):
            element = _skeleton_element(c, lines[j], path, cut[j])
            element.raw = raw
            items.append(element)
        else:
            assert raw is not None
            text = bytes(raw) if file is None or not isinstance(raw, FileSpan) else raw.read(file)
            items.append(RawItem(text, lines[j], c.tag))
    # The prolog and what follows the last item hold no cut-out piece: the skeleton's are the file's.
    head, _ = _skeleton_bounds(sk)
    head_span = (head.start(), head.end()) if head is not None else None
    if spans is None:
        # Items do not each start on a line of their own: keep the data, not the bytes.
        prolog = sk[: head.end()] + b"\n" if head is not None else _NO_PROLOG
        return OsmDocument(
            osm_attrs=skeleton.root_attrs, items=items, style=style,
            prolog=prolog, epilogue=None, path=path, head_span=head_span,
        )
    prolog, _, epilogue = spans
    return OsmDocument(
        osm_attrs=skeleton.root_attrs, items=items, style=style,
        prolog=prolog, epilogue=epilogue, path=path, head_span=head_span,
    )


def _parse_plain(data: bytes, style: XmlStyle, path: Path | None) -> OsmDocument:
    """The plain path: lxml reads every tag."""
    root = _parse_xml(data, path)
    assert root is not None
    _check_root(root, path)
    children = list(root)
    starts = _locate_items(data, children)
    if starts is None:
        lines = [c.sourceline for c in children]
        spans = None
    else:
        lines = _line_numbers(data, starts)
        spans = _item_spans(data, root, children, lines)
        if spans is not None and not _spans_agree(data, spans[1], children):
            spans = None  # an odd file (names inside comments...): keep the data, not the bytes
    items: list[Item] = []
    view = memoryview(data)
    for j, el in enumerate(children):
        tag = el.tag
        raw = view[spans[1][j][0] : spans[1][j][1]] if spans is not None else None
        if tag in ("node", "way", "relation"):
            element = _read_element(el, lines[j], path, None)
            element.raw = raw
            items.append(element)
        else:
            name = tag if isinstance(tag, str) else ""
            text = (bytes(raw) if raw is not None
                    else etree.tostring(el, encoding="unicode", with_tail=False).encode("utf-8"))
            items.append(RawItem(text, lines[j], name))
    head, _ = _root_bounds(data, root)
    head_span = (head.start(), head.end()) if head is not None else None
    if spans is None:
        # Items do not each start on a line of their own: keep the data, not the bytes.
        return OsmDocument(
            osm_attrs=dict(root.attrib), items=items, style=style,
            prolog=_prolog_without_items(data, root), epilogue=None, path=path, head_span=head_span,
        )
    prolog, _, epilogue = spans
    return OsmDocument(
        osm_attrs=dict(root.attrib), items=items, style=style,
        prolog=prolog, epilogue=epilogue, path=path, head_span=head_span,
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


def _parser(huge: bool) -> etree.XMLParser:
    # huge_tree lifts libxml2's safety limits (10 MB text nodes) but parses
    # slower, so it is only the retry for files that need it.
    return etree.XMLParser(
        resolve_entities=False, no_network=True, huge_tree=huge, remove_comments=False
    )


def _parse_xml(data: bytes, path: Path | None, *, quiet: bool = False) -> etree._Element | None:
    """Parse with lxml; on failure raise a worded error (or, ``quiet``, return None).

    ``quiet`` parses are of skeletons, which never hold a DOCTYPE; the others
    are checked by :func:`_check_doctype`.
    """
    for huge in (False, True):
        parser = _parser(huge)
        try:
            root = etree.fromstring(data, parser)
            if not quiet:
                _check_doctype(root, data, path, parser.error_log)
            return root
        except etree.XMLSyntaxError as exc:
            if not huge and "huge" in str(exc).lower():
                continue
            if quiet:
                return None
            raise _xml_error(exc, data, path) from None
    raise AssertionError("unreachable")


_ENTITY_HINT = ("replace each reference by its text (&amp; for a literal &) and remove the declarations; "
                "JOSM refuses the file as it is")
_UNDECLARED = re.compile(r"Entity '([^']*)'")
_COMMENT = re.compile(rb"<!--.*?-->", re.S)


def _check_doctype(root: etree._Element, data: bytes, path: Path | None, log: etree._ListErrorLog) -> None:
    """Refuse what a DOCTYPE makes libxml2 read otherwise than JOSM, which ignores DTDs.

    libxml2 substitutes entities declared in the internal subset (so that an
    unchanged object would be written back with the text, not the reference),
    reads undeclared ones as nothing, and normalises the spaces of attributes
    declared other than CDATA. A DOCTYPE without such declarations is kept and
    written back as it is.
    """
    dtd = root.getroottree().docinfo.internalDTD
    if dtd is None:
        return
    if next(iter(dtd.iterentities()), None) is not None:
        raise OsmAgParseError("entity declarations are not supported; JOSM never writes them", path=path,
                              line=_declaration_line(data, root, b"<!ENTITY"), hint=_ENTITY_HINT)
    for err in log:
        if err.type == etree.ErrorTypes.WAR_UNDECLARED_ENTITY:  # an external DTD's, which is never read
            m = _UNDECLARED.search(err.message)
            name = f" &{m.group(1)};" if m else ""
            raise OsmAgParseError(f"entity{name} is not declared, nor supported; JOSM never writes entities",
                                  path=path, line=err.line, hint=_ENTITY_HINT)
    line = _declaration_line(data, root, b"<!ATTLIST")
    if line is not None:
        raise OsmAgParseError("attribute declarations (<!ATTLIST>) are not supported; JOSM never writes them",
                              path=path, line=line, hint="remove them from the DOCTYPE: JOSM does not read them")


def _declaration_line(data: bytes, root: etree._Element, marker: bytes) -> int | None:
    """The line of the first ``marker`` before the root element, outside comments."""
    head, _ = _root_bounds(data, root)
    prolog = data[: head.start()] if head is not None else data
    blanked = _COMMENT.sub(lambda m: b"-" * len(m.group()), prolog)  # same offsets, no marker inside
    at = blanked.find(marker)
    return None if at < 0 else data.count(b"\n", 0, at) + 1


_DEPTH = re.compile(r"Excessive depth in document: (\d+)")
# Advice for the libxml2 programmer, not for the user of a file.
_LIBXML_ADVICE = re.compile(r",? (?:use XML_PARSE_HUGE option|see xmlCtxtSetMaxAmplification)\.?")


def _xml_error(exc: etree.XMLSyntaxError, data: bytes, path: Path | None) -> OsmAgParseError:
    line, col = exc.position if exc.position else (None, None)
    msg = str(exc.msg or exc).split(", line ")[0]
    if (depth := _DEPTH.search(msg)) is not None:
        return OsmAgParseError(f"XML nested too deeply (over {depth.group(1)} levels); JOSM files are 3 levels deep",
                               path=path, line=line, column=col, hint="give an .osm file saved by JOSM")
    if "entity amplification" in msg:
        # libxml2 places this inside the entity's text, as if it were line 1: point at the declarations.
        at = data.find(b"<!ENTITY")
        if at >= 0:
            line, col = data.count(b"\n", 0, at) + 1, at - data.rfind(b"\n", 0, at)
        return OsmAgParseError("XML entities expand to too much text (a 'billion laughs' file); JOSM files "
                               "declare no entities", path=path, line=line, column=col,
                               hint="remove the entity declarations, or give an .osm file saved by JOSM")
    return OsmAgParseError(f"malformed XML: {_LIBXML_ADVICE.sub('', msg)}", path=path, line=line, column=col,
                           hint="fix the XML, or reopen and save the file in JOSM")


# -- the fast path: tags cut out by regex, the skeleton parsed by lxml ----------------

# A <tag> or <nd> element exactly as JOSM (quote ') or minidom (quote ") write it.
# Only integer references are cut out: any other goes to lxml, which words the error.
# Split yields, per cut-out piece, the whole <tag> (or None) and the <nd>'s reference (or None).
_CUT_RX = {
    q: re.compile(rf"(<tag k={q}[^{q}]*{q} v={q}[^{q}]*{q} ?/>)|<nd ref={q}(-?[0-9]{{1,64}}){q} ?/>".encode())
    for q in ("'", '"')
}
_TAG_KV = {q: re.compile(rf"<tag k={q}([^{q}]*){q} v={q}([^{q}]*){q}".encode()) for q in ("'", '"')}


class _Tags(dict[bytes, tuple[str, str]]):
    """A ``<tag>`` element's text -> its (key, value), decoded once per distinct text.

    Surveys repeat a few thousand tags millions of times: one tuple each, found
    by one hash in C, instead of new strings and a tuple per occurrence.
    """

    def __init__(self, quote: str) -> None:
        super().__init__()
        self.kv = _TAG_KV[quote]
        self.strings: dict[str, str] = {}  # keys repeat across values, and values across keys

    def __missing__(self, text: bytes) -> tuple[str, str]:
        m = self.kv.match(text)
        assert m is not None  # _CUT_RX took it
        k, v = _attribute_value(m.group(1)), _attribute_value(m.group(2))
        value = self[text] = (self.strings.setdefault(k, k), self.strings.setdefault(v, v))
        return value


_REFERENCE = re.compile(rb"&(?:(amp|lt|gt|quot|apos)|#([0-9]{1,7})|#x([0-9a-fA-F]{1,6}));")
_NAMED = {b"amp": "&", b"lt": "<", b"gt": ">", b"quot": '"', b"apos": "'"}


def _attribute_value(raw: bytes) -> str:
    """An attribute's value as XML reads it: UTF-8, references resolved (JOSM writes ' as &apos;).

    Raises ValueError where lxml would refuse the file (a bare '&', a reference to no XML
    character), so that the plain path words the error. Literal tabs and line breaks, which
    XML would turn into spaces, never get here.
    """
    if b"&" not in raw:
        return raw.decode("utf-8")
    out: list[str] = []
    pos = 0
    for m in _REFERENCE.finditer(raw):
        if raw.find(b"&", pos, m.start()) >= 0:
            raise ValueError("an '&' that starts no reference")
        out.append(raw[pos : m.start()].decode("utf-8"))
        name, decimal, hexadecimal = m.groups()
        if name is not None:
            out.append(_NAMED[name])
        else:
            code = int(decimal) if decimal is not None else int(hexadecimal, 16)
            if not (code in (0x9, 0xA, 0xD) or 0x20 <= code <= 0xD7FF or 0xE000 <= code <= 0xFFFD
                    or 0x10000 <= code <= 0x10FFFF):
                raise ValueError("a reference to no XML character")
            out.append(chr(code))
        pos = m.end()
    if raw.find(b"&", pos) >= 0:
        raise ValueError("an '&' that starts no reference")
    out.append(raw[pos:].decode("utf-8"))
    return "".join(out)


# What may not stay in the skeleton once everything is cut: a <tag> or <nd> the
# regex did not take (its siblings' order would break), and children that are
# not self-closing (a cut-out tag could have sat inside one).
_LEFT_IN_SKELETON = re.compile(rb"<tag|<nd[ \r\n/>]|</nd\b|</member\b")
# Anything that could make a regex reading differ from an XML reading: tabs
# and lone CRs (XML turns them into spaces in attribute values), control
# characters; and comments, CDATA, DOCTYPE and processing instructions (the
# "<!" and "<?" checks). CRs of CRLF line ends are fine: a value holding one
# would hold a newline too, which the line count refuses. References ('&')
# are resolved by _attribute_value.
_UNSAFE_BYTES = bytes([*range(10), 11, 12, *range(14, 32)])
#: Bytes split at a time, so that the regex's pieces of the whole file never
#: exist at once (they would take several times the file).
_CHUNK = 1 << 18


def _unsafe(body: bytes) -> bool:
    # translate() deletes in one C pass; a regex character class is 6x slower here.
    # U+FFFE and U+FFFF are not XML characters either.
    return (len(body.translate(None, _UNSAFE_BYTES)) != len(body)
            or body.count(b"\r") != body.count(b"\r\n")
            or b"\xef\xbf\xbe" in body or b"\xef\xbf\xbf" in body)


@dataclass
class _Split:
    skeleton: bytes
    #: Byte offset in the skeleton where each cut-out tag was.
    tag_offsets: npt.NDArray[np.signedinteger[Any]]
    tags: list[tuple[str, str]]
    #: Byte offset in the skeleton where each cut-out node reference was.
    ref_offsets: npt.NDArray[np.signedinteger[Any]]
    refs: list[str]
    #: Byte offset in the file of each line's first byte (skeleton lines are file lines).
    line_starts: npt.NDArray[np.signedinteger[Any]]
    #: The file's length in bytes.
    size: int


_DECLARED = re.compile(rb"""^\s*<\?xml[^>]*?encoding\s*=\s*['"]([^'"]*)['"]""")


def _markup(piece: bytes) -> bool:
    """Whether the bytes between two cut-out pieces are blank or whole markup (begin with '<', end with '>')."""
    return piece.isspace() or (piece.lstrip().startswith(b"<") and piece.rstrip().endswith(b">"))


def _chunks(source: bytes | BinaryIO) -> Iterator[bytes]:
    """The file in slices of about :data:`_CHUNK` bytes, each ending after a newline (or at the end).

    Slices end after a newline, so never inside a piece the regex could take
    whole (a piece holding a newline is refused by :func:`_split_tags`).
    """
    if isinstance(source, bytes):
        a = 0
        while a < len(source):
            nl = source.find(b"\n", a + _CHUNK)
            b = len(source) if nl < 0 else nl + 1
            yield source[a:b]
            a = b
        return
    while chunk := source.read(_CHUNK):
        yield chunk + source.readline()


def _split_tags(source: bytes | BinaryIO, quote: str, size: int | None = None) -> _Split | None:
    """Cut the tags and node references out of a file; None where the regex's reading could differ from lxml's.

    ``source`` is the file's bytes, or the file open at its start (``size``
    bytes long), which is then read a slice at a time and never held whole.
    The file is split by slices and in bytes: only the distinct cut-out pieces
    are decoded (lxml checks the skeleton's encoding).
    """
    if size is None:
        assert isinstance(source, bytes)
        size = len(source)
    chunks = _chunks(source)
    first_chunk = next(chunks, b"")
    # The <osm> start tag ends within 64 kB, so within the first slice; the declaration comes before it.
    head = OSM_START_TAG.search(first_chunk, 0, 65536)
    if head is None:
        return None
    declared = _DECLARED.match(first_chunk)
    if declared is not None and declared.group(1).lower().replace(b"_", b"-") not in (b"utf-8", b"utf8"):
        return None  # the regex reads UTF-8; lxml honours other encodings
    rx = _CUT_RX[quote]
    read = _Tags(quote).__getitem__
    ref_strings: dict[str, str] = {}  # one string per node id, however often ways name it
    tags: list[tuple[str, str]] = []
    refs: list[str] = []
    pieces: list[bytes] = []  # the skeleton, between (and before) cut-out pieces
    # 32-bit offsets where they fit: a survey has a million of them. They grow in place, slice by
    # slice (no list of arrays to join, which would hold them twice).
    typecode, offset_type = ("i", np.intc) if size < 2**31 else ("q", np.longlong)
    tag_offsets, ref_offsets, line_starts = array(typecode), array(typecode), array(typecode, [0])
    carry: list[bytes] = []  # bytes after the last cut so far
    n_lt = n_nl = done = 0
    a = 0
    for chunk in chain([first_chunk], chunks):
        if _unsafe(chunk[max(head.end() - a, 0) :]):
            return None
        n_lt += chunk.count(b"<")
        newlines = np.flatnonzero(np.frombuffer(chunk, dtype=np.uint8) == 10)
        n_nl += len(newlines)
        line_starts.frombytes((newlines + (a + 1)).astype(offset_type).tobytes())
        del newlines
        parts = rx.split(chunk)
        a += len(chunk)
        del chunk
        texts = parts[0::3]
        if len(texts) == 1:
            carry.append(texts[0])
            continue
        first = b"".join([*carry, texts[0]])
        # The file's first piece holds the prolog; every other lies between two cuts.
        if not (first.rstrip().endswith(b">") if not pieces else _markup(first)):
            return None
        for t in filterfalse(bytes.isspace, texts[1:-1]):  # blank ones skipped in C
            if not (t.lstrip().startswith(b"<") and t.rstrip().endswith(b">")):
                return None
        carry = [texts[-1]]
        complete = [first, *texts[1:-1]]
        pieces.append(b"".join(complete))
        ends = np.cumsum(np.fromiter(map(len, complete), dtype=np.int64, count=len(complete)))
        ends += done
        done = int(ends[-1])
        cut_tags, cut_refs = parts[1::3], parts[2::3]
        ref_here = list(map(operator.is_not, cut_refs, repeat(None)))
        try:
            if True in ref_here:
                tags += map(read, compress(cut_tags, map(operator.not_, ref_here)))
                numbers = list(map(bytes.decode, compress(cut_refs, ref_here)))
                refs += map(ref_strings.setdefault, numbers, numbers)
                is_ref = np.array(ref_here, dtype=bool)
                tag_offsets.frombytes(ends[~is_ref].astype(offset_type).tobytes())
                ref_offsets.frombytes(ends[is_ref].astype(offset_type).tobytes())
            else:
                tags += map(read, cut_tags)
                tag_offsets.frombytes(ends.astype(offset_type).tobytes())
        except ValueError:  # not UTF-8, or a reference lxml would refuse
            return None
    del read, ref_strings  # the distinct pieces' bytes
    if a != size:
        return None  # the file changed while it was read: the plain path reads it again, whole
    if not pieces:
        return None  # nothing to cut out: nothing to gain
    last = b"".join(carry)
    if not last.lstrip().startswith(b"<"):
        return None
    skeleton = b"".join([*pieces, last])
    del pieces
    # A '<' inside a cut-out value would be malformed XML that lxml never saw;
    # every '<' of the file must be the skeleton's or one per cut-out piece.
    n_cut = len(tags) + len(refs)
    if n_lt != skeleton.count(b"<") + n_cut or _LEFT_IN_SKELETON.search(skeleton):
        return None
    # No '<' hides in a cut-out piece, so comments, CDATA, a DOCTYPE or processing
    # instructions (beyond the XML declaration) would show in the skeleton.
    if b"<!" in skeleton or skeleton.find(b"<?", head.end()) >= 0:
        return None
    # Nor may a value span lines: the skeleton must keep every line where it was.
    if n_nl != skeleton.count(b"\n"):
        return None
    return _Split(skeleton, np.frombuffer(tag_offsets, dtype=offset_type), tags,
                  np.frombuffer(ref_offsets, dtype=offset_type), refs, np.frombuffer(line_starts, dtype=offset_type),
                  size)


class _Item:
    """A top-level element of a skeleton: what the fast path reads of it."""

    __slots__ = ("attrib", "members", "tag")

    def __init__(self, tag: str, attrib: dict[str, str]) -> None:
        self.tag, self.attrib = tag, attrib
        self.members: list[dict[str, str]] = []

    def get(self, key: str) -> str | None:
        return self.attrib.get(key)


# Attribute values that repeat from object to object (JOSM's action='modify', visible='true'...) are
# shared, as are all names: ids, coordinates and times are rarely seen twice.
_UNIQUE_VALUES = frozenset({"id", "lat", "lon", "timestamp"})


class _SkeletonReader:
    """An lxml parser target that keeps what the fast path reads of a skeleton, and builds no tree.

    A tree of a survey's skeleton takes several times the skeleton (14 MB for
    a 25 MB survey), and once freed it leaves the heap in pieces that the
    rest of the run cannot use.
    """

    def __init__(self) -> None:
        self.depth = 0
        self.root_tag: str | None = None
        self.root_attrs: dict[str, str] = {}
        self.children: list[_Item] = []
        #: Whether anything but empty <nd> and <member> lies inside the items (a cut-out tag might have
        #: sat in it), or a comment or processing instruction outside them.
        self.odd = False
        self._names: dict[str, str] = {}

    def start(self, tag: str, attrib: dict[str, str]) -> None:
        depth = self.depth
        self.depth += 1
        if depth == 0:
            self.root_tag, self.root_attrs = tag, dict(attrib)
        elif depth == 1:
            share = self._names.setdefault
            self.children.append(_Item(tag, {share(k, k): v if k in _UNIQUE_VALUES else share(v, v)
                                              for k, v in attrib.items()}))
        elif depth == 2 and tag == "member":  # every <nd> was cut out, or the skeleton refused
            self.children[-1].members.append(dict(attrib))
        else:
            self.odd = True

    def end(self, tag: str) -> None:
        self.depth -= 1

    def data(self, text: str) -> None:
        if self.depth > 2:  # text inside an <nd> or <member>
            self.odd = True

    def comment(self, text: str) -> None:
        self.odd = True

    def pi(self, target: str, data: str | None = None) -> None:
        self.odd = True

    def close(self) -> None:
        return None

    def plain_enough(self) -> bool:
        """Whether the fast path reads this skeleton: nothing odd, and a root JOSM reads (else lxml words why)."""
        upload = self.root_attrs.get("upload")
        return (not self.odd and self.root_tag == "osm" and self.root_attrs.get("version") == "0.6"
                and (upload is None or upload.lower() in UPLOAD_VALUES))


def _read_skeleton(skeleton: bytes) -> _SkeletonReader | None:
    """The skeleton's items as lxml parses them, or None if it is no well-formed XML."""
    for huge in (False, True):
        reader = _SkeletonReader()
        parser = etree.XMLParser(target=reader, resolve_entities=False, no_network=True, huge_tree=huge,
                                 remove_comments=False)
        try:
            etree.fromstring(skeleton, parser)
        except etree.XMLSyntaxError as exc:
            if not huge and "huge" in str(exc).lower():
                continue
            return None
        return reader
    return None


_Cut = tuple[list[tuple[str, str]], list[str]]


def _assign_cut(split: _Split, children: list[_Item], starts: list[int]) -> list[_Cut] | None:
    """The cut-out tags and node references of each top-level item, or None if one sat outside its element."""
    sk = split.skeleton
    item_starts = np.asarray(starts)
    # Item j's pieces are those from the first at or after its start to the first at or after the next's.
    tag_bounds, ref_bounds = ([*np.searchsorted(offsets, item_starts).tolist(), len(offsets)]
                              for offsets in (split.tag_offsets, split.ref_offsets))
    if tag_bounds[0] > 0 or ref_bounds[0] > 0:
        return None  # a piece before the first item
    tag_offsets, ref_offsets = split.tag_offsets, split.ref_offsets  # indexed per item, not made a list
    ends = [*starts[1:], len(sk)]
    out: list[_Cut] = []
    for j, el in enumerate(children):
        a, b = tag_bounds[j], tag_bounds[j + 1]
        c, d = ref_bounds[j], ref_bounds[j + 1]
        if a == b and c == d:
            out.append(([], []))
            continue
        kind = el.tag
        if kind not in ("node", "way", "relation"):
            return None
        # Every cut-out piece must lie between the item's start tag and its end tag.
        start, end = starts[j], ends[j]
        first = min(int(tag_offsets[a]) if a < b else end, int(ref_offsets[c]) if c < d else end)
        last = max(int(tag_offsets[b - 1]) if a < b else start, int(ref_offsets[d - 1]) if c < d else start)
        open_end = sk.find(b">", start, end)
        close = sk.rfind(b"</" + kind.encode() + b">", start, end)
        if open_end < 0 or close < 0 or sk[open_end - 1] == ord("/") or not (open_end < first <= last <= close):
            return None
        out.append((split.tags[a:b], split.refs[c:d]))
    return out


#: libxml2's line numbers are exact below this line.
_EXACT_LINES = 65000
_ID_ATTR = re.compile(rb"""\sid\s*=\s*(['"])(-?[0-9]+)\1""")
_AFTER_NAME = frozenset(b" \t\r\n/>")


_ELEMENT_START = re.compile(
    rb"""<(node|way|relation|bounds)(?=[ \t\n/>])(?:[^>]*?\sid\s*=\s*['"](-?[0-9]+)['"])?"""
)


def _locate_elements(buf: bytes, children: list[_Item]) -> list[int] | None:
    """Offsets of top-level elements in one regex pass, if they match lxml's children.

    Only for skeletons, which hold no comments, CDATA or processing
    instructions, so every ``<node`` is a start tag.  Children of top-level
    elements (nd, member) never match the pattern.
    """
    found = [(m.start(), m.group(1), m.group(2)) for m in _ELEMENT_START.finditer(buf)]
    if len(found) != len(children):
        return None
    for (_, kind, id_), c in zip(found, children, strict=True):
        want = c.get("id")
        if kind.decode() != c.tag or (want is not None and (id_ is None or id_.decode() != want)):
            return None
    return [pos for pos, _, _ in found]


def _locate_items(buf: bytes, children: list[etree._Element]) -> list[int] | None:
    """Byte offset of each top-level item in ``buf``, found in order.

    libxml2 (2.14) misreports line numbers past line 65535, sometimes by
    dozens of lines, so items are found in the bytes instead: each element's
    start tag, checked against the id lxml read; each comment's ``<!--``.
    Below that line lxml's line is exact and the search starts there, so a
    name inside the previous element is not mistaken for the next item.
    """
    out: list[int] = []
    pos = 0
    line_starts: npt.NDArray[np.signedinteger[Any]] | None = None
    for c in children:
        if c.sourceline is not None and c.sourceline < _EXACT_LINES:
            if line_starts is None:
                line_starts = _line_starts(buf)
            if c.sourceline - 1 < len(line_starts):
                pos = max(pos, int(line_starts[c.sourceline - 1]))
        tag = c.tag
        if isinstance(tag, str):
            marker = b"<" + tag.encode()
            want = c.get("id")
            while True:
                i = buf.find(marker, pos)
                if i < 0:
                    return None
                after = i + len(marker)
                if after < len(buf) and buf[after] in _AFTER_NAME:
                    if want is None:
                        break
                    m = _ID_ATTR.search(buf, after, buf.find(b">", after))
                    if m is not None and m.group(2).decode() == want:
                        break
                pos = after
            out.append(i)
            pos = after
        else:
            marker = b"<!--" if isinstance(c, etree._Comment) else b"<?"
            i = buf.find(marker, pos)
            if i < 0:
                return None
            out.append(i)
            close = buf.find(b"-->" if marker == b"<!--" else b"?>", i)
            pos = close if close > 0 else i + len(marker)
    return out


def _line_starts(buf: bytes) -> npt.NDArray[np.signedinteger[Any]]:
    """The offset of each line's first byte."""
    out: npt.NDArray[np.signedinteger[Any]] = np.empty(
        buf.count(b"\n") + 1, dtype=np.int32 if len(buf) < 2**31 else np.int64
    )
    out[0] = 0
    # By slices: a mask (and the offsets) of the whole file at once would take more than the file.
    step, i = 1 << 20, 1
    view = np.frombuffer(buf, dtype=np.uint8)
    for a in range(0, len(view), step):
        nl = np.flatnonzero(view[a : a + step] == 10)
        out[i : i + len(nl)] = nl + (a + 1)
        i += len(nl)
    return out


def _line_numbers(buf: bytes, offsets: list[int]) -> list[int]:
    """The line of each offset (increasing), counting newlines between them: no array of every line."""
    steps = map(buf.count, repeat(b"\n"), [0, *offsets[:-1]], offsets)
    return list(accumulate(steps, initial=1))[1:]


# -- items and their bytes ---------------------------------------------------------


_INDENT = re.compile(rb"[ \t]*")
#: A node id as a reference: an integer of at most 64 digits (JOSM's ids have 19; Python's int()
#: refuses thousands, so a longer run of digits is no id either).
_REF = re.compile(r"-?[0-9]{1,64}")


def shown(value: str, limit: int = 40) -> str:
    """``value`` quoted for a one-line message, shortened when long."""
    return repr(value) if len(value) <= limit else f"{value[:limit]!r}... ({len(value):,} characters)"


def _indent_end(data: bytes, pos: int) -> int:
    m = _INDENT.match(data, pos)
    return m.end() if m else pos


def _item_spans(
    data: bytes, root: etree._Element, children: list[etree._Element], lines: list[int]
) -> tuple[bytes, list[tuple[int, int]], bytes] | None:
    """Byte spans of the items, when each starts on a line of its own."""
    if not children:
        return None
    all_starts = _line_starts(data)
    if not all(0 < ln <= len(all_starts) for ln in (min(lines), max(lines))):
        return None
    starts: list[int] = all_starts[np.asarray(lines) - 1].tolist()
    del all_starts
    for c, start in zip(children, starts, strict=True):
        mark = b"<" + (c.tag.encode() if isinstance(c.tag, str) else b"!" if isinstance(c, etree._Comment) else b"?")
        if not data.startswith(mark, _indent_end(data, start)):
            return None
    if any(b <= a for a, b in pairwise(lines)):
        return None
    head, close = _root_bounds(data, root)
    if head is None or close < 0:
        return None
    close_line_start = data.rfind(b"\n", 0, close) + 1
    offsets = [*starts, close_line_start]
    if data[close_line_start:close].strip() or offsets[-1] <= offsets[-2]:
        return None
    if head.end() > offsets[0]:
        return None  # the first item shares the <osm> line
    spans = list(pairwise(offsets))
    return data[: offsets[0]], spans, data[close_line_start:]


def _skeleton_spans(
    split: _Split, children: list[_Item], starts: list[int], lines: list[int]
) -> tuple[bytes, list[tuple[int, int]], bytes] | None:
    """What :func:`_item_spans` finds in the file, found in the skeleton: the file need not be at hand.

    Cut-out pieces lie inside elements (see :func:`_assign_cut`), so the
    skeleton holds the file's bytes from each item's line start to the item,
    before the first item and after the last; the file's line starts place them.
    """
    if not children:
        return None
    sk, line_starts = split.skeleton, split.line_starts
    if not all(0 < ln <= len(line_starts) for ln in (min(lines), max(lines))):
        return None
    for start in starts:
        line_start = sk.rfind(b"\n", 0, start) + 1
        if _indent_end(sk, line_start) != start:
            return None
    if any(b <= a for a, b in pairwise(lines)):
        return None
    head, close = _skeleton_bounds(sk)
    if head is None or close < 0:
        return None
    close_line_start = sk.rfind(b"\n", 0, close) + 1
    if sk[close_line_start:close].strip():
        return None
    shift = split.size - len(sk)  # the bytes cut out, all before the last line
    offsets: list[int] = [*line_starts[np.asarray(lines) - 1].tolist(), close_line_start + shift]
    if offsets[-1] <= offsets[-2]:
        return None
    if head.end() > offsets[0]:
        return None  # the first item shares the <osm> line
    return sk[: offsets[0]], list(pairwise(offsets)), sk[close_line_start:]


def _sibling_marker(node: etree._Element) -> bytes:
    if isinstance(node, etree._Comment):
        return b"<!--" + (node.text or "").encode("utf-8") + b"-->"
    marker: bytes = etree.tostring(node, with_tail=False)
    return marker


def _root_bounds(data: bytes, root: etree._Element) -> tuple[re.Match[bytes] | None, int]:
    """The real ``<osm ...>`` start tag and the offset of ``</osm``, past comments around the root."""
    pos = 0
    for sib in reversed(list(root.itersiblings(preceding=True))):
        found = data.find(_sibling_marker(sib), pos)
        if found < 0:
            return None, -1
        pos = found + len(_sibling_marker(sib))
    head = OSM_START_TAG.search(data, pos)
    end = len(data)
    for sib in reversed(list(root.itersiblings())):
        found = data.rfind(_sibling_marker(sib), 0, end)
        if found < 0:
            return None, -1
        end = found
    return head, data.rfind(b"</osm", 0, end)


def _spans_agree(data: bytes, spans: list[tuple[int, int]], children: list[etree._Element]) -> bool:
    """Whether each span, parsed on its own, is the element lxml read there.

    Needed only off the fast path, where a comment could hold text that looks
    like the next item's start tag.
    """
    parser = _parser(True)
    for (a, b), c in zip(spans, children, strict=True):
        if not isinstance(c.tag, str):
            continue
        try:
            frag = etree.fromstring(data[a:b].strip(), parser)
        except etree.XMLSyntaxError:
            return False
        if frag.tag != c.tag or dict(frag.attrib) != dict(c.attrib) or len(frag) != len(c):
            return False
    return True


_NO_PROLOG = b"<?xml version='1.0' encoding='UTF-8'?>\n<osm version='0.6'>\n"


def _prolog_without_items(data: bytes, root: etree._Element) -> bytes:
    head, _ = _root_bounds(data, root)
    if head is None:
        return _NO_PROLOG
    return data[: head.end()] + b"\n"


def _skeleton_bounds(sk: bytes) -> tuple[re.Match[bytes] | None, int]:
    """:func:`_root_bounds` of a skeleton, where nothing but the XML declaration lies around the root."""
    return OSM_START_TAG.search(sk), sk.rfind(b"</osm")


def _check_id(kind: str, id_text: str | None, line: int, path: Path | None) -> None:
    try:
        if id_text is None:
            raise ValueError
        id_number(id_text)  # 0 and ids beyond 64 bits are read too, for validate to report (ID_OUT_OF_RANGE)
    except ValueError:
        raise OsmAgParseError(
            f"<{kind}> has {'no id' if id_text is None else f'id={shown(id_text)}'}; "
            "JOSM needs a non-zero integer id",
            path=path, line=line, hint="give it a unique negative id",
        ) from None


def _skeleton_element(item: _Item, line: int, path: Path | None, cut: _Cut) -> OsmElement:
    """One node, way or relation of the fast path: the regex took its tags and node references."""
    kind: ElementKind = item.tag  # type: ignore[assignment]
    _check_id(kind, item.attrib.get("id"), line, path)
    tags, refs = cut
    if not item.members:
        return OsmElement(kind, item.attrib, tags, refs, line=line)
    return OsmElement(kind, item.attrib, tags, refs, item.members, [], line)


def _read_element(el: etree._Element, line: int, path: Path | None, cut: _Cut | None) -> OsmElement:
    """One node, way or relation; ``cut`` holds its tags and node references when the regex took them."""
    kind: ElementKind = el.tag
    attrs = dict(el.attrib)
    id_text = attrs.get("id")
    _check_id(kind, id_text, line, path)
    n_children = len(el)
    if cut is not None:
        # The regex took every tag and integer reference: lxml saw only members and odd children.
        tags, refs = cut
        if n_children == 0:
            return OsmElement(kind, attrs, tags, refs, line=line)
        members = [dict(c.attrib) for c in el.iterchildren("member")]
        return OsmElement(kind, attrs, tags, refs, members, _extra_children(el, n_children, len(members)), line)
    if kind == "node" and n_children == 0:
        return OsmElement(kind, attrs, [], line=line)
    # Filtering children by name in C is several times faster than
    # reading ``child.tag`` in Python.
    tags = [(c.get("k"), c.get("v")) for c in el.iterchildren("tag")]
    refs = [c.get("ref") for c in el.iterchildren("nd")]
    members = [dict(c.attrib) for c in el.iterchildren("member")]
    extra = _extra_children(el, n_children, len(tags) + len(refs) + len(members))
    if None in chain.from_iterable(tags):  # type: ignore[operator]
        for child in el.iterchildren("tag"):
            missing = "k" if child.get("k") is None else "v" if child.get("v") is None else ""
            if missing:
                # libxml2's own line is exact only below 65535.
                where = child.sourceline if child.sourceline < _EXACT_LINES else line
                raise OsmAgParseError(
                    f"<tag> in {kind}/{id_text} lacks its {missing} attribute",
                    path=path, line=where, hint="every tag needs k and v",
                )
    if None in refs:
        raise OsmAgParseError(f"<nd> in {kind}/{id_text} has no ref", path=path, line=line)
    bad = next((r for r in refs if not _REF.fullmatch(r)), None)
    if bad is not None:
        raise OsmAgParseError(
            f"<nd ref={shown(bad)}> in {kind}/{id_text} is not a node id; JOSM refuses the file",
            path=path, line=line, hint="refer to nodes by their integer id",
        )
    return OsmElement(kind, attrs, tags, refs, members, extra, line)


def _extra_children(el: etree._Element, n_children: int, n_known: int) -> list[bytes]:
    """Children we do not model (JOSM ignores them), as lxml serialises them."""
    if n_children == n_known:
        return []
    known = {"tag", "nd", "member"}
    return [
        etree.tostring(c, encoding="unicode", with_tail=False).encode("utf-8")
        for c in el
        if not (isinstance(c.tag, str) and c.tag in known)
    ]
