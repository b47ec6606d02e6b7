"""The lossless .osm document model and its writer (reading: :mod:`.osm_reader`).

The reader parses with lxml and keeps, for every top-level item of ``<osm>``
(node, way, relation, bounds, comment), the exact bytes it had in the file.
The writer emits those bytes again for every item nobody changed, and
serialises only changed or new objects, in the file's own style (quote
character, indentation, self-closing spelling).  An unchanged document
therefore writes back byte for byte, and an edited one differs only in the
objects that were edited.

JOSM's conventions for what we change (see JOSM's OsmWriter/OsmReader):

* new objects get negative ids below the smallest id in the file (of those
  within JOSM's 64 bits), and carry no version or changeset;
* a changed object gets ``action='modify'``; deleted ones keep
  ``action='delete'`` and stay in the file;
* ``upload`` on ``<osm>`` is kept; files we create carry ``upload='never'``;
* tag keys and values are at most 255 characters;
* no custom attributes or elements are added (JOSM drops them on save).

pyosmium is not used here: it drops ``action``, rewrites ``upload`` and
rounds coordinates (see :mod:`osmag_wifi_spec.io.pbf` for read-only use).
"""

from __future__ import annotations

import contextlib
import gc
import hashlib
import os
import re
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import BinaryIO, Literal

from osmag_wifi_spec.errors import OsmAgFileError, OsmAgModelError, ReadOnlyDocumentError, clip
from osmag_wifi_spec.io.atomic import write_bytes_atomic

ElementKind = Literal["node", "way", "relation"]
KINDS: tuple[ElementKind, ...] = ("node", "way", "relation")

#: The ids JOSM reads: a Java long (0 is no id either).
MIN_ID, MAX_ID = -(2**63), 2**63 - 1
# An id as int() reads it (surrounding spaces, a sign, leading zeros), for ids too long for int().
_LONG_ID = re.compile(r"\s*([+-]?)0*([0-9]+)\s*")


def id_number(text: str) -> int:
    """The integer an ``id`` attribute holds, for ids of any length.

    An id of over 64 digits is beyond 64 bits whatever its digits: it gets a
    stand-in integer that no shorter id can have, distinct for distinct
    digits, so that it is read, indexed and reported (ID_OUT_OF_RANGE) like
    any id beyond 64 bits. int() would refuse it past 4,300 digits, and take
    quadratic time before.

    Raises
    ------
    ValueError
        If ``text`` is not an integer.

    Examples
    --------
    >>> id_number("-42"), id_number("-" + "9" * 5000) < -10**64
    (-42, True)
    """
    if len(text) <= 66:
        return int(text)
    m = _LONG_ID.fullmatch(text)
    if m is None:
        raise ValueError(f"not an integer: {text[:20]!r}...")
    sign, digits = m.groups()
    if len(digits) <= 64:
        return int(sign + digits)
    stand_in = 10**64 + int.from_bytes(hashlib.blake2b(digits.encode(), digest_size=16).digest(), "big")
    return -stand_in if sign == "-" else stand_in


#: JOSM's limit for tag keys and values (``Tagged.MAX_TAG_LENGTH``).
MAX_TAG_LENGTH = 255

#: The most nodes a way may have: the OSM API's ``waynodes maximum``, which JOSM checks before an upload.
MAX_WAY_NODES = 2000

#: Attributes JOSM writes on objects, in its order.  Used only for objects we
#: create; existing objects keep the order they had.
_NEW_OBJECT_ATTRS = ("id", "action", "visible")

UPLOAD_VALUES = ("true", "false", "never")

OSM_START_TAG = re.compile(rb"<osm(?:\s+[^\s=>]+\s*=\s*(?:\"[^\"]*\"|'[^']*'))*\s*>")


@contextlib.contextmanager
def bulk_allocation() -> Iterator[None]:
    """Pause the cyclic garbage collector while building many small objects.

    Reading a survey creates about a million strings and tuples, none of them
    in reference cycles; CPython's collector would rescan them all a few dozen
    times on the way, which costs a fifth of the reading time.
    """
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


def format_coordinate(value: float) -> str:
    """Format a latitude or longitude the way JOSM does (at most 11 decimals).

    Examples
    --------
    >>> format_coordinate(31.179479604530001)
    '31.17947960453'
    >>> format_coordinate(121.5)
    '121.5'
    """
    text = f"{value:.11f}".rstrip("0")
    return text + "0" if text.endswith(".") else text


@dataclass(frozen=True)
class XmlStyle:
    """How a file spells its XML, so that new objects look like the old ones."""

    quote: str = "'"
    self_close: str = " />"
    indent: str = "  "
    child_indent: str = "    "
    newline: str = "\n"
    #: Whether objects carry ``visible='true'`` (JOSM omits it in files with
    #: ``upload='never'``).
    visible: bool = True

    @classmethod
    def detect(cls, sample: bytes) -> XmlStyle:
        """Guess the style from the first few objects of a file."""
        text = sample.decode("utf-8", errors="replace")
        quote = "'"
        m = re.search(r"""\sid\s*=\s*(['"])""", text)
        if m:
            quote = m.group(1)
        self_close = " />" if re.search(r"""['"] />""", text) else "/>"
        newline = "\r\n" if "\r\n" in text else "\n"
        indent, child_indent = "  ", "    "
        m = re.search(r"^([ \t]*)<(?:node|way|relation)\b", text, re.M)
        if m:
            indent = m.group(1)
        m = re.search(r"^([ \t]*)<(?:tag|nd|member)\b", text, re.M)
        if m:
            child_indent = m.group(1)
        elif indent:
            child_indent = indent * 2
        visible = bool(re.search(r"\svisible\s*=", text))
        return cls(quote, self_close, indent, child_indent, newline, visible)

    def escape(self, value: str) -> str:
        """Escape an attribute value as JOSM's ``XmlWriter.encode`` does."""
        if not _NEEDS_ESCAPE.search(value):
            return value
        return _NEEDS_ESCAPE.sub(lambda m: _ESCAPES[m.group(0)], value)

    def attrs(self, attrs: Mapping[str, str]) -> str:
        """Serialise attributes as `` k='v'`` pairs, in mapping order."""
        q = self.quote
        return "".join(f" {k}={q}{self.escape(v)}{q}" for k, v in attrs.items())


_ESCAPES = {
    "&": "&amp;",
    "<": "&lt;",
    ">": "&gt;",
    '"': "&quot;",
    "'": "&apos;",
    "\n": "&#xA;",
    "\r": "&#xD;",
    "\t": "&#x9;",
}
_NEEDS_ESCAPE = re.compile("[&<>\"'\n\r\t]")


class FileSource:
    """The regular file a document was read from, when the document holds no copy of its bytes.

    Writing the document reads its untouched objects from the file again; a
    file that changed since it was read (size, time, inode) is refused rather
    than mixed with what was read.
    """

    __slots__ = ("_identity", "path", "size")

    def __init__(self, path: Path, st: os.stat_result) -> None:
        self.path = path
        self.size = st.st_size
        self._identity = (st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns)

    @contextlib.contextmanager
    def open(self) -> Iterator[BinaryIO]:
        """The file, open for reading, once checked to be the one that was read.

        Raises
        ------
        OsmAgFileError
            If the file is gone, unreadable, or changed since it was read.
        """
        try:
            f = self.path.open("rb")  # closed by the with below
        except OSError as exc:
            raise OsmAgFileError(f"cannot read again: {exc.strerror or exc}", path=self.path) from None
        with f:
            st = os.fstat(f.fileno())
            if (st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns) != self._identity:
                raise OsmAgFileError("changed since it was read", path=self.path,
                                     hint="run the command again once nothing else writes the file")
            yield f


class FileSpan:
    """An object's bytes in its :class:`FileSource`, read when they are written (or compared)."""

    __slots__ = ("end", "source", "start")

    def __init__(self, source: FileSource, start: int, end: int) -> None:
        self.source, self.start, self.end = source, start, end

    def __len__(self) -> int:
        return self.end - self.start

    def read(self, f: BinaryIO) -> bytes:
        """The bytes, from ``f``, the source opened with :meth:`FileSource.open`."""
        f.seek(self.start)
        return f.read(self.end - self.start)

    def __bytes__(self) -> bytes:
        with self.source.open() as f:
            return self.read(f)

    def __eq__(self, other: object) -> bool:
        if isinstance(other, FileSpan):
            return bytes(self) == bytes(other)
        if isinstance(other, bytes | memoryview):
            return bytes(self) == other
        return NotImplemented

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"FileSpan({self.source.path}, {self.start}, {self.end})"


@dataclass(eq=False)
class OsmElement:
    """One node, way or relation, with its attributes and tags in file order.

    Change it only through its methods: they mark the object for JOSM
    (``action='modify'``) and make the writer serialise it anew.  Untouched
    objects are written back with the exact bytes they were read with.
    """

    kind: ElementKind
    attrs: dict[str, str]
    tags: list[tuple[str, str]] = field(default_factory=list)
    refs: list[str] = field(default_factory=list)
    members: list[dict[str, str]] = field(default_factory=list)
    #: Children we do not model (JOSM ignores them), serialised by lxml.
    extra_children: list[bytes] = field(default_factory=list)
    #: 1-based line of the element's start tag in the source file.
    line: int | None = None
    #: The element's bytes in the file: a view of the file's bytes (so that they are held once), or
    #: where they are in the file, for a document that holds no copy of it (see :class:`FileSource`).
    raw: bytes | memoryview | FileSpan | None = field(default=None, repr=False)
    _tag_dict: dict[str, str] | None = field(default=None, repr=False)

    @property
    def id(self) -> int:
        """The object's id (negative for objects not yet uploaded; see :func:`id_number` for long ones)."""
        return id_number(self.attrs["id"])

    @property
    def ref(self) -> str:
        """``node/-539159``-style reference used in findings and messages (a long id cut to 40 characters)."""
        return f"{self.kind}/{clip(self.attrs.get('id', '?'))}"

    @property
    def action(self) -> str | None:
        """JOSM's ``action`` attribute (``modify``, ``delete``) or None."""
        return self.attrs.get("action")

    @property
    def is_deleted(self) -> bool:
        """True for objects JOSM marked ``action='delete'``."""
        return self.attrs.get("action") == "delete"

    @property
    def is_modified(self) -> bool:
        """True when this object will be serialised anew on write."""
        return self.raw is None

    def tag_dict(self) -> dict[str, str]:
        """Tags as a dict; for a key given twice the last value wins, as in JOSM."""
        if self._tag_dict is None:
            self._tag_dict = dict(self.tags)
        return self._tag_dict

    def get(self, key: str, default: str | None = None) -> str | None:
        """Value of tag ``key``, or ``default``."""
        return self.tag_dict().get(key, default)

    # -- changes -------------------------------------------------------------

    def mark_modified(self) -> None:
        """Flag the object as changed, the way JOSM does on edit."""
        self.raw = None
        self._tag_dict = None
        if self.attrs.get("action") != "delete":
            self.attrs["action"] = "modify"

    def set_tag(self, key: str, value: str) -> None:
        """Set tag ``key``, keeping its position if it exists, else appending it.

        Raises
        ------
        ValueError
            If key or value exceed JOSM's 255-character limit, or the key is empty.
        """
        _check_tag(key, value)
        for i, (k, v) in enumerate(self.tags):
            if k == key:
                if v == value:
                    return
                self.tags[i] = (key, value)
                break
        else:
            self.tags.append((key, value))
        self.mark_modified()

    def remove_tag(self, key: str) -> bool:
        """Remove every tag with ``key``; return whether one was there."""
        kept = [(k, v) for k, v in self.tags if k != key]
        if len(kept) == len(self.tags):
            return False
        self.tags = kept
        self.mark_modified()
        return True

    def replace_tags(self, tags: Iterable[tuple[str, str]]) -> None:
        """Replace all tags at once (no change, no mark, if they are equal)."""
        new = list(tags)
        for k, v in new:
            _check_tag(k, v)
        if new != self.tags:
            self.tags = new
            self.mark_modified()

    def set_position(self, lat: float | str, lon: float | str) -> None:
        """Move a node; floats are formatted as JOSM formats coordinates."""
        if self.kind != "node":
            raise TypeError(f"{self.ref} is not a node")
        lat_s = lat if isinstance(lat, str) else format_coordinate(lat)
        lon_s = lon if isinstance(lon, str) else format_coordinate(lon)
        if self.attrs.get("lat") == lat_s and self.attrs.get("lon") == lon_s:
            return
        self.attrs["lat"] = lat_s
        self.attrs["lon"] = lon_s
        self.mark_modified()

    def delete(self) -> None:
        """Mark the object deleted for JOSM; it stays in the file."""
        self.attrs["action"] = "delete"
        self.raw = None

    # -- output --------------------------------------------------------------

    def serialize(self, style: XmlStyle) -> str:
        """Serialise the object as XML text in ``style``, ending with a newline."""
        q, nl, ci = style.quote, style.newline, style.child_indent
        head = f"{style.indent}<{self.kind}{style.attrs(self.attrs)}"
        lines = [f"{ci}<nd ref={q}{style.escape(r)}{q}{style.self_close}" for r in self.refs]
        lines += [f"{ci}<member{style.attrs(m)}{style.self_close}" for m in self.members]
        lines += [
            f"{ci}<tag k={q}{style.escape(k)}{q} v={q}{style.escape(v)}{q}{style.self_close}"
            for k, v in self.tags
        ]
        lines += [ci + b.decode("utf-8").strip() for b in self.extra_children]
        if not lines and self.kind == "node":
            return head + style.self_close + nl
        return head + ">" + nl + "".join(line + nl for line in lines) + (
            f"{style.indent}</{self.kind}>{nl}"
        )


@dataclass(eq=False)
class RawItem:
    """A top-level item we do not model (``<bounds>``, a comment), kept verbatim."""

    text: bytes
    line: int | None = None
    tag: str = ""


Item = OsmElement | RawItem


# Characters XML 1.0 cannot hold (surrogates, controls but tab/newline/CR, U+FFFE/F).
_NOT_XML = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]")


def _check_tag(key: str, value: str) -> None:
    if not key:
        raise ValueError("empty tag key")
    if len(key) > MAX_TAG_LENGTH or len(value) > MAX_TAG_LENGTH:
        raise ValueError(
            f"tag {key[:40]!r} is longer than JOSM's limit of {MAX_TAG_LENGTH} characters"
        )
    if _NOT_XML.search(key) or _NOT_XML.search(value):
        raise ValueError(f"tag {key[:40]!r} holds a character XML cannot store")


class OsmDocument:
    """An .osm file in memory: header, objects in file order, and their bytes.

    Build one with :func:`read_osm` or :meth:`OsmDocument.new`.
    """

    def __init__(
        self,
        *,
        osm_attrs: dict[str, str],
        items: list[Item],
        style: XmlStyle,
        prolog: bytes | None = None,
        epilogue: bytes | None = None,
        path: Path | None = None,
        read_only: bool = False,
        head_span: tuple[int, int] | None = None,
    ) -> None:
        self.path = path
        self.osm_attrs = osm_attrs
        self.items = items
        self.style = style
        self._prolog = prolog
        self._epilogue = epilogue
        self._header_dirty = prolog is None
        #: Where the ``<osm ...>`` start tag sits in the prolog (past any comments).
        self._head_span = head_span
        self.read_only = read_only
        self._index: dict[ElementKind, dict[int, OsmElement]] = {k: {} for k in KINDS}
        for item in items:
            if isinstance(item, OsmElement):
                self._index[item.kind][item.id] = item
        # Ids beyond 64 bits (which JOSM cannot read, and validate reports) must not push new ones out too.
        self._min_id = min((i for d in self._index.values() for i in d if MIN_ID <= i), default=0)
        self._insert_at_cache: dict[ElementKind, int] | None = None

    # -- construction --------------------------------------------------------

    @classmethod
    def new(cls, *, generator: str = "osmag-wifi") -> OsmDocument:
        """An empty document for a file we create (``upload='never'``)."""
        return cls(
            osm_attrs={"version": "0.6", "upload": "never", "generator": generator},
            items=[],
            style=XmlStyle(visible=False),
        )

    # -- access --------------------------------------------------------------

    @property
    def nodes(self) -> Mapping[int, OsmElement]:
        """Nodes by id."""
        return self._index["node"]

    @property
    def ways(self) -> Mapping[int, OsmElement]:
        """Ways by id."""
        return self._index["way"]

    @property
    def relations(self) -> Mapping[int, OsmElement]:
        """Relations by id."""
        return self._index["relation"]

    def elements(self, kind: ElementKind | None = None) -> Iterator[OsmElement]:
        """Objects in file order, optionally of one kind."""
        for item in self.items:
            if isinstance(item, OsmElement) and (kind is None or item.kind == kind):
                yield item

    def get(self, kind: ElementKind, id_: int) -> OsmElement | None:
        """The object ``kind/id_``, or None."""
        return self._index[kind].get(id_)

    def ids_out_of_range(self) -> list[OsmElement]:
        """Objects whose id JOSM cannot read: 0, or beyond 64 bits. Without any (the usual case), no loop."""
        ids = [i for d in self._index.values() for i in (min(d, default=-1), max(d, default=-1))]
        if MIN_ID <= min(ids) and max(ids) <= MAX_ID and all(0 not in d for d in self._index.values()):
            return []
        return [el for el in self.elements() if el.id == 0 or not MIN_ID <= el.id <= MAX_ID]

    def duplicates(self) -> list[tuple[OsmElement, OsmElement]]:
        """Objects that repeat the kind and id of an earlier one, as (first, again) pairs in file order.

        JOSM refuses to open such a file. The index (:meth:`get`) holds the last
        of them. Without repeats (the usual case) this is one sum, no loop.
        """
        elements = [item for item in self.items if isinstance(item, OsmElement)]
        if len(elements) == sum(len(d) for d in self._index.values()):
            return []
        first: dict[tuple[ElementKind, int], OsmElement] = {}
        out: list[tuple[OsmElement, OsmElement]] = []
        for el in elements:
            seen = first.setdefault((el.kind, el.id), el)
            if seen is not el:
                out.append((seen, el))
        return out

    @property
    def upload(self) -> str | None:
        """The ``upload`` policy on ``<osm>`` (``true``, ``false``, ``never``) or None."""
        return self.osm_attrs.get("upload")

    def set_upload(self, value: str) -> None:
        """Set the upload policy JOSM reads from ``<osm upload=...>``."""
        if value not in UPLOAD_VALUES:
            raise ValueError(f"upload must be one of {', '.join(UPLOAD_VALUES)}")
        if self.osm_attrs.get("upload") != value:
            self.osm_attrs["upload"] = value
            self._header_dirty = True

    # -- changes -------------------------------------------------------------

    def next_id(self) -> int:
        """A fresh negative id, below every id in the file that JOSM can read (JOSM's rule).

        Ids below :data:`MIN_ID` are no ids to JOSM, so they are not counted:
        the new id stays within its 64 bits.
        """
        if self._min_id <= MIN_ID:
            raise OsmAgModelError(f"no negative id is left below {MIN_ID}, the smallest JOSM reads",
                                  path=self.path, hint="renumber the objects in JOSM")
        self._min_id = min(self._min_id, 0) - 1
        return self._min_id

    def add(
        self,
        kind: ElementKind,
        tags: Iterable[tuple[str, str]] = (),
        *,
        lat: float | str | None = None,
        lon: float | str | None = None,
        refs: Iterable[int | str] = (),
    ) -> OsmElement:
        """Create a new object with a fresh negative id, placed with its kind.

        New nodes go after the last node, new ways after the last way, and so
        on, which is the order JOSM writes.
        """
        self._check_writable()
        attrs = {"id": str(self.next_id()), "action": "modify"}
        if self.style.visible:
            attrs["visible"] = "true"
        if kind == "node":
            if lat is None or lon is None:
                raise ValueError("a new node needs lat and lon")
            attrs["lat"] = lat if isinstance(lat, str) else format_coordinate(lat)
            attrs["lon"] = lon if isinstance(lon, str) else format_coordinate(lon)
        tag_list = list(tags)
        for k, v in tag_list:
            _check_tag(k, v)
        el = OsmElement(kind, attrs, tag_list, [str(r) for r in refs])
        self.items.insert(self._insert_position(kind), el)
        self._index[kind][el.id] = el
        # Everything from this kind on has moved one place down.
        rank = KINDS.index(kind)
        for k in KINDS[rank:]:
            self._insert_at[k] += 1
        return el

    def remove(self, element: OsmElement) -> None:
        """Take an object out of the document entirely (not a JOSM delete)."""
        self._check_writable()
        self.items.remove(element)
        del self._index[element.kind][element.id]
        self._insert_at_cache = None

    def remove_all(self, elements: Iterable[OsmElement]) -> int:
        """Take many objects out at once (one pass over the file); returns how many."""
        self._check_writable()
        chosen = list(elements)
        gone = {id(el) for el in chosen}
        before = len(self.items)
        self.items = [item for item in self.items if id(item) not in gone]
        for el in chosen:
            self._index[el.kind].pop(el.id, None)
        self._insert_at_cache = None
        return before - len(self.items)

    @property
    def _insert_at(self) -> dict[ElementKind, int]:
        if self._insert_at_cache is None:
            pos = dict.fromkeys(KINDS, 0)
            for i, item in enumerate(self.items):
                if isinstance(item, OsmElement):
                    for k in KINDS[KINDS.index(item.kind) :]:
                        pos[k] = i + 1
                elif item.tag == "bounds":
                    for k in KINDS:
                        pos[k] = max(pos[k], i + 1)
            self._insert_at_cache = pos
        return self._insert_at_cache

    def _insert_position(self, kind: ElementKind) -> int:
        return self._insert_at[kind]

    def _check_writable(self) -> None:
        if self.read_only:
            raise ReadOnlyDocumentError(
                "this document was read with pyosmium and is read-only", path=self.path,
                hint="commands that write a map need .osm XML: convert the .pbf with osmium cat, or save it from JOSM",
            )

    # -- output --------------------------------------------------------------

    def to_bytes(self) -> bytes:
        """The document as .osm XML bytes."""
        self._check_writable()
        style = self.style
        out: list[bytes | memoryview] = [self._header_bytes()]
        with contextlib.ExitStack() as stack:
            source: BinaryIO | None = None  # opened at the first object read from the file
            for item in self.items:
                if isinstance(item, RawItem):
                    out.append(item.text)
                elif isinstance(item.raw, FileSpan):
                    if source is None:
                        source = stack.enter_context(item.raw.source.open())
                    out.append(item.raw.read(source))
                elif item.raw is not None:
                    out.append(item.raw)
                else:
                    out.append(item.serialize(style).encode("utf-8"))
        out.append(
            self._epilogue
            if self._epilogue is not None
            else f"</osm>{style.newline}".encode()
        )
        return b"".join(out)

    def size_of(self, element: OsmElement) -> int:
        """Bytes the element takes in the written file."""
        return len(element.raw) if element.raw is not None else len(element.serialize(self.style).encode("utf-8"))

    def write(self, path: str | Path, *, overwrite: bool = False) -> None:
        """Write the document atomically; refuse to replace a file without ``overwrite``."""
        write_bytes_atomic(path, self.to_bytes(), overwrite=overwrite)

    def _header_bytes(self) -> bytes:
        style = self.style
        start = f"<osm{style.attrs(self.osm_attrs)}>".encode()
        if self._prolog is None:
            decl = f"<?xml version={style.quote}1.0{style.quote} encoding={style.quote}UTF-8{style.quote}?>"
            return (decl + style.newline).encode() + start + style.newline.encode()
        if not self._header_dirty:
            return self._prolog
        if self._head_span is not None:
            a, b = self._head_span
            return self._prolog[:a] + start + self._prolog[b:]
        return OSM_START_TAG.sub(lambda _: start, self._prolog, count=1)
