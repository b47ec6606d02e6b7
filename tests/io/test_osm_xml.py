"""The lossless document layer: byte-identical round trips and JOSM's rules for edits."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from osmag_wifi_spec.errors import OsmAgFileError, OsmAgModelError, OsmAgParseError
from osmag_wifi_spec.io import osm_reader
from osmag_wifi_spec.io.osm_reader import parse_osm_bytes, read_osm
from osmag_wifi_spec.io.osm_xml import OsmDocument, XmlStyle, format_coordinate
from tests.conftest import REAL_FILES


@pytest.mark.realdata
@pytest.mark.parametrize("name", REAL_FILES)
def test_real_file_round_trip_is_byte_identical(real_data: Path, name: str) -> None:
    data = (real_data / name).read_bytes()
    assert read_osm(real_data / name).to_bytes() == data


@pytest.mark.realdata
@pytest.mark.parametrize("name", REAL_FILES)
def test_editing_one_tag_changes_only_that_object(real_data: Path, name: str, tmp_path: Path) -> None:
    src = real_data / name
    doc = read_osm(src)
    way = next(doc.elements("way"))
    way.set_tag("note", "checked")
    out = tmp_path / name
    doc.write(out)
    before, after = read_osm(src), read_osm(out)
    changed = [
        (a.ref, a.tags, b.tags) for a, b in zip(before.elements(), after.elements(), strict=True)
        if a.raw != b.raw
    ]
    assert [c[0] for c in changed] == [way.ref]
    assert changed[0][2] == [*changed[0][1], ("note", "checked")]
    # Everything else, coordinates as strings included, is untouched.
    for a, b in zip(before.elements(), after.elements(), strict=True):
        if a.ref != way.ref:
            assert a.attrs == b.attrs and a.tags == b.tags and a.refs == b.refs
    assert after.osm_attrs == before.osm_attrs


def test_changed_object_gets_action_modify_and_keeps_attribute_order(tmp_path: Path) -> None:
    text = ("<?xml version='1.0' encoding='UTF-8'?>\n<osm version='0.6' generator='JOSM'>\n"
            "  <node id='42' timestamp='2024-01-01T00:00:00Z' uid='7' user='me' visible='true' version='3' "
            "changeset='99' lat='31.00000000001' lon='121.5'>\n    <tag k='a' v='1' />\n  </node>\n</osm>\n")
    doc = parse_osm_bytes(text.encode())
    node = doc.nodes[42]
    node.set_tag("a", "2")
    out = doc.to_bytes().decode()
    assert ("<node id='42' timestamp='2024-01-01T00:00:00Z' uid='7' user='me' visible='true' version='3' "
            "changeset='99' lat='31.00000000001' lon='121.5' action='modify'>") in out
    assert "<tag k='a' v='2' />" in out


def test_new_objects_get_ids_below_the_smallest_and_no_version(tmp_path: Path) -> None:
    text = ("<?xml version='1.0' encoding='UTF-8'?>\n<osm version='0.6' generator='JOSM'>\n"
            "  <node id='-7' action='modify' visible='true' lat='1.0' lon='2.0' />\n"
            "  <node id='5' version='2' changeset='3' visible='true' lat='1.0' lon='2.0' />\n"
            "  <way id='-3' action='modify' visible='true'>\n    <nd ref='-7' />\n    <nd ref='5' />\n  </way>\n"
            "</osm>\n")
    doc = parse_osm_bytes(text.encode())
    a = doc.add("node", [("name", "x")], lat=1.5, lon=2.5)
    b = doc.add("node", [], lat=1.25, lon=2.25)
    assert (a.id, b.id) == (-8, -9)
    assert "version" not in a.attrs and "changeset" not in a.attrs
    assert a.attrs["action"] == "modify"
    out = parse_osm_bytes(doc.to_bytes())
    kinds = [e.kind for e in out.elements()]
    assert kinds == ["node", "node", "node", "node", "way"], "new nodes go after the nodes, before the ways"
    assert out.nodes[-8].attrs["lat"] == "1.5"


def test_new_ids_stay_within_64_bits_below_an_id_beyond_them() -> None:
    huge = -99999999999999999999999
    text = ("<?xml version='1.0' encoding='UTF-8'?>\n<osm version='0.6' generator='JOSM'>\n"
            f"  <node id='{huge}' action='modify' lat='1.0' lon='2.0' />\n"
            "  <node id='-7' action='modify' lat='1.0' lon='2.0' />\n</osm>\n")
    doc = parse_osm_bytes(text.encode())
    assert [doc.next_id(), doc.add("node", [], lat=1.0, lon=2.0).id] == [-8, -9]
    lowest = parse_osm_bytes(text.replace("-7", str(-(2**63))).encode())
    with pytest.raises(OsmAgModelError, match="no negative id is left"):
        lowest.next_id()


def test_deleted_objects_stay_with_action_delete() -> None:
    text = ("<?xml version='1.0' encoding='UTF-8'?>\n<osm version='0.6' generator='JOSM'>\n"
            "  <node id='1' action='delete' version='1' visible='true' lat='1.0' lon='2.0' />\n"
            "  <node id='2' version='1' visible='true' lat='1.0' lon='2.0' />\n</osm>\n")
    doc = parse_osm_bytes(text.encode())
    doc.nodes[2].delete()
    out = parse_osm_bytes(doc.to_bytes())
    assert [n.action for n in out.elements()] == ["delete", "delete"]


def test_upload_policy_is_kept_and_new_files_never_upload() -> None:
    text = b"<?xml version='1.0' encoding='UTF-8'?>\n<osm version='0.6' upload='false' generator='JOSM'>\n  <node id='-1' lat='1' lon='2' />\n</osm>\n"
    doc = parse_osm_bytes(text)
    doc.nodes[-1].set_tag("a", "b")
    assert b"upload='false'" in doc.to_bytes()
    new = OsmDocument.new()
    new.add("node", [("a", "b")], lat=1.0, lon=2.0)
    head = new.to_bytes().splitlines()[1]
    assert head == b"<osm version='0.6' upload='never' generator='osmag-wifi'>"
    assert b"visible" not in new.to_bytes(), "JOSM writes no visible attribute in upload='never' files"


def test_set_upload_rewrites_only_the_header() -> None:
    text = b"<?xml version='1.0' encoding='UTF-8'?>\n<osm version='0.6' generator='JOSM'>\n  <node id='-1' lat='1' lon='2' />\n</osm>\n"
    doc = parse_osm_bytes(text)
    doc.set_upload("never")
    assert doc.to_bytes() == text.replace(b"generator='JOSM'>", b"generator='JOSM' upload='never'>")


def test_tags_beyond_josm_limit_are_refused() -> None:
    doc = OsmDocument.new()
    node = doc.add("node", [], lat=1.0, lon=2.0)
    with pytest.raises(ValueError, match="255"):
        node.set_tag("note", "x" * 256)
    node.set_tag("note", "x" * 255)


def test_new_objects_follow_the_files_quote_style() -> None:
    text = b'<?xml version="1.0" ?>\n<osm version="0.6" generator="x">\n  <node id="-1" action="modify" visible="true" lat="1" lon="2"/>\n</osm>\n'
    doc = parse_osm_bytes(text)
    doc.add("node", [("name", "it's <new> & \"quoted\"\tand\nnewline")], lat=3.0, lon=4.0)
    out = doc.to_bytes()
    assert b'<node id="-2" action="modify" visible="true" lat="3.0" lon="4.0">' in out
    assert b'v="it&apos;s &lt;new&gt; &amp; &quot;quoted&quot;&#x9;and&#xA;newline"/>' in out
    assert parse_osm_bytes(out).nodes[-2].tags == [("name", "it's <new> & \"quoted\"\tand\nnewline")]


def test_write_refuses_to_overwrite_and_is_atomic(tmp_path: Path) -> None:
    target = tmp_path / "out.osm"
    target.write_text("keep me")
    doc = OsmDocument.new()
    with pytest.raises(OsmAgFileError, match="exists"):
        doc.write(target)
    assert target.read_text() == "keep me"
    doc.write(target, overwrite=True)
    assert target.read_bytes().startswith(b"<?xml")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.osm"], "no temporary file left behind"


def test_failed_write_leaves_no_partial_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    doc = OsmDocument.new()

    def boom() -> bytes:
        raise RuntimeError("disk full")

    monkeypatch.setattr(doc, "to_bytes", boom)
    with pytest.raises(RuntimeError):
        doc.write(tmp_path / "out.osm")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("text", "message", "line"),
    [
        (b"<?xml version='1.0'?>\n<osm version='0.6'>\n  <node id='1' lat='1' lon='2'>\n</osm>\n", "malformed XML", 4),
        (b"<?xml version='1.0'?>\n<gpx version='1.1'>\n</gpx>\n", "not an OSM file", 2),
        (b"<osm version='0.5'>\n</osm>\n", "unsupported OSM version", 1),
        (b"<osm version='0.6' upload='yes'>\n</osm>\n", "upload='yes'", 1),
        (b"<osm version='0.6'>\n  <node lat='1' lon='2' />\n</osm>\n", "no id", 2),
        (b"<osm version='0.6'>\n  <node id='1' lat='1' lon='2'>\n    <tag k='a' />\n  </node>\n</osm>\n", "lacks its v", 3),
        (b"", "malformed XML", None),
    ],
)
def test_bad_input_names_the_line(text: bytes, message: str, line: int | None) -> None:
    with pytest.raises(OsmAgParseError, match=message) as info:
        parse_osm_bytes(text, path=Path("x.osm"))
    if line is not None:
        assert info.value.line == line
    assert str(info.value).startswith("x.osm:")


def test_missing_file_and_folder(tmp_path: Path) -> None:
    with pytest.raises(OsmAgFileError, match="no such file"):
        read_osm(tmp_path / "nope.osm")
    with pytest.raises(OsmAgFileError, match="folder"):
        read_osm(tmp_path)


def test_items_on_one_line_still_read_and_write_losslessly() -> None:
    text = b"<osm version='0.6'><node id='-1' lat='1' lon='2'><tag k='a' v='b'/></node><node id='-2' lat='3' lon='4'/></osm>"
    doc = parse_osm_bytes(text)
    again = parse_osm_bytes(doc.to_bytes())
    assert [(e.attrs, e.tags) for e in again.elements()] == [(e.attrs, e.tags) for e in doc.elements()]


def test_comments_bounds_and_entities_survive(tmp_path: Path) -> None:
    text = (b"<?xml version='1.0' encoding='UTF-8'?>\n<osm version='0.6' generator='JOSM'>\n"
            b"  <bounds minlat='1' minlon='2' maxlat='3' maxlon='4' origin='x &amp; y' />\n"
            b"  <!-- a comment with <tag k='fake' v='x' /> inside -->\n"
            b"  <node id='-1' action='modify' visible='true' lat='1.10' lon='2.20'>\n"
            b"    <tag k='name' v='A &amp; B' />\n  </node>\n</osm>\n")
    doc = parse_osm_bytes(text)
    assert doc.nodes[-1].tags == [("name", "A & B")]
    doc.add("node", [("x", "y")], lat=1.0, lon=2.0)
    out = doc.to_bytes()
    assert b"<bounds minlat='1' minlon='2' maxlat='3' maxlon='4' origin='x &amp; y' />" in out
    assert b"<!-- a comment with <tag k='fake' v='x' /> inside -->" in out
    assert b"lat='1.10' lon='2.20'" in out, "coordinates keep their exact text"


def _same(a: OsmDocument, b: OsmDocument) -> None:
    assert [(e.kind, e.attrs, e.tags, e.refs, e.line, e.raw) for e in a.elements()] == [
        (e.kind, e.attrs, e.tags, e.refs, e.line, e.raw) for e in b.elements()
    ]
    assert [(type(i).__name__, getattr(i, "text", None)) for i in a.items] == [
        (type(i).__name__, getattr(i, "text", None)) for i in b.items
    ]


def test_fast_tag_reading_equals_lxml_reading(samples: Path) -> None:
    data = (samples / "building.osm").read_bytes()
    _same(parse_osm_bytes(data), parse_osm_bytes(data, fast=False))


@pytest.mark.realdata
@pytest.mark.parametrize("name", REAL_FILES)
def test_fast_reading_equals_lxml_reading_on_real_files(real_data: Path, name: str) -> None:
    data = (real_data / name).read_bytes()
    _same(parse_osm_bytes(data), parse_osm_bytes(data, fast=False))


def _read_both_ways(path: Path) -> tuple[OsmDocument, OsmDocument] | type[Exception]:
    """The file read with and without a copy of its bytes, or the error both readings raise alike."""
    try:
        kept = read_osm(path)
    except OsmAgParseError as exc:
        with pytest.raises(OsmAgParseError) as again:
            read_osm(path, keep_bytes=False)
        assert str(again.value) == str(exc)
        return OsmAgParseError
    return kept, read_osm(path, keep_bytes=False)


def test_reading_without_a_copy_of_the_file_reads_the_same(samples: Path, tmp_path: Path) -> None:
    # validate and info hold no copy of the file; compact reads the objects it keeps from it again.
    paths = [samples / "building.osm", *sorted((samples / "invalid").glob("*.osm"))]
    read = 0
    for path in paths:
        both = _read_both_ways(path)
        if both is OsmAgParseError:
            continue
        kept, streamed = both  # type: ignore[misc]
        _same(kept, streamed)
        assert streamed.to_bytes() == path.read_bytes(), path.name
        read += 1
    assert read > 20


@pytest.mark.realdata
@pytest.mark.parametrize("name", REAL_FILES)
def test_reading_real_files_without_a_copy_reads_the_same(real_data: Path, name: str) -> None:
    kept, streamed = _read_both_ways(real_data / name)  # type: ignore[misc]
    _same(kept, streamed)
    assert all(not isinstance(e.raw, memoryview) for e in streamed.elements()), "no view of a copy of the file"
    assert streamed.to_bytes() == (real_data / name).read_bytes()


def test_a_file_changed_since_it_was_read_is_not_written_from(samples: Path, tmp_path: Path) -> None:
    path = tmp_path / "m.osm"
    path.write_bytes((samples / "building.osm").read_bytes())
    doc = read_osm(path, keep_bytes=False)
    path.write_bytes(path.read_bytes().replace(b"name", b"label"))  # someone saved it meanwhile
    with pytest.raises(OsmAgFileError, match="changed since it was read"):
        doc.write(tmp_path / "out.osm")
    assert not (tmp_path / "out.osm").exists()


@pytest.mark.parametrize(
    "body",
    [
        # a stray top-level tag after a self-closing node must not join that node
        "  <node id='-2' lat='1' lon='2' />\n  <tag k='stray' v='x' />\n",
        "  <node id='-2' lat='1' lon='2'>\n    <tag k='a' v='1' />\n  </node>\n  <tag k='stray' v='x' />\n",
        # a tag the regex does not take (extra attribute) keeps its place among the others
        "  <node id='-2' lat='1' lon='2'>\n    <tag k='a' v='1' />\n    <tag k='b' v='2' x='y' />\n"
        "    <tag k='c' v='3' />\n  </node>\n",
        # comments and tabs go down the plain path
        "  <node id='-2' lat='1' lon='2'>\n    <!-- <tag k='fake' v='x' /> -->\n    <tag k='a' v='1' />\n  </node>\n",
        # references in values are resolved as XML resolves them
        "  <node id='-2' lat='1' lon='2'>\n    <tag k='a' v='x &amp; y' />\n  </node>\n",
        "  <node id='-2' lat='1' lon='2'>\n    <tag k='name' v='Dean&apos;s &lt;office&gt;' />\n"
        "    <tag k='note' v='two&#10;lines &#x1F600; &#233;' />\n  </node>\n",
        "  <node id='-2' lat='1' lon='2'>\n\t<tag k='a' v='1' />\n  </node>\n",
        "  <node id='-2' lat='1' lon='2'><tag k='a' v='1' /><tag k='b' v='2' /></node>\n",
        # a tag inside a member that is not self-closing is the member's, not the relation's
        "  <relation id='1'>\n    <member type='node' ref='1' role=''><tag k='a' v='b' /></member>\n"
        "    <tag k='c' v='d' />\n  </relation>\n",
        # <bounds> is kept as text, read from the file again when there is no copy of it
        "  <bounds minlat='1' minlon='2' maxlat='3' maxlon='4' />\n  <node id='-2' lat='1' lon='2'>\n"
        "    <tag k='a' v='1' />\n  </node>\n",
        # node references the regex does not take keep their order among the others
        "  <way id='1'>\n    <nd ref='1' />\n    <nd ref='2' x='y' />\n    <nd ref='3' />\n    <tag k='a' v='b' />\n"
        "  </way>\n",
    ],
)
def test_fast_path_never_reads_differently(body: str, tmp_path: Path) -> None:
    data = ("<?xml version='1.0' encoding='UTF-8'?>\n<osm version='0.6'>\n" + body + "</osm>\n").encode()
    _same(parse_osm_bytes(data), parse_osm_bytes(data, fast=False))
    (tmp_path / "m.osm").write_bytes(data)
    _same(parse_osm_bytes(data), read_osm(tmp_path / "m.osm", keep_bytes=False))


H = b"<?xml version='1.0' encoding='UTF-8'?>\n<osm version='0.6'>\n"


@pytest.mark.parametrize(
    "body",
    [
        b"  <way id='1'>\n    <nd ref='1' <tag k='a' v='b' />/>\n  </way>\n",  # a tag inside a start tag
        b"  <relation id='1'>\n    <member type='node' ref='1' role=\"<tag k='a' v='b' />\"/>\n  </relation>\n",
        "  <node id='1' lat='1' lon='2'>\n    <tag k='a' v='\ufffe' />\n  </node>\n".encode(),
        b"  <node id='1' lat='1' lon='2'>\n    <tag k='a' v='R &amp D' />\n  </node>\n",  # a bare '&'
        b"  <node id='1' lat='1' lon='2'>\n    <tag k='a' v='&nbsp;' />\n  </node>\n",  # no DTD declares it
        b"  <node id='1' lat='1' lon='2'>\n    <tag k='a' v='&#0;' />\n  </node>\n",  # no XML character
    ],
)
def test_fast_path_rejects_what_lxml_rejects(body: bytes) -> None:
    with pytest.raises(OsmAgParseError, match="malformed XML"):
        parse_osm_bytes(H + body + b"</osm>\n")


def test_files_with_crlf_line_ends_read_the_same_both_ways() -> None:
    data = (H + b"  <node id='-1' lat='1' lon='2'>\n    <tag k='a' v='1' />\n  </node>\n"
            b"  <way id='-2'>\n    <nd ref='-1' />\n    <tag k='b' v='2' />\n  </way>\n</osm>\n").replace(b"\n", b"\r\n")
    doc = parse_osm_bytes(data)
    _same(doc, parse_osm_bytes(data, fast=False))
    assert doc.ways[-2].refs == ["-1"] and doc.to_bytes() == data
    assert osm_reader._split_tags(data, "'") is not None, "the fast path reads them"
    # a reference the regex does not take (its attribute on the next line) keeps its place
    odd = data.replace(b"<nd ref='-1' />", b"<nd ref='-3' />\r\n    <nd\r\n ref='-1' />")
    assert parse_osm_bytes(odd).ways[-2].refs == parse_osm_bytes(odd, fast=False).ways[-2].refs == ["-3", "-1"]


def test_references_in_values_take_the_fast_path() -> None:
    # JOSM writes every ' in a value as &apos;: one name like "Dean's office" must not send a whole
    # survey down the plain path, where lxml holds every tag (some 20 times the file in memory).
    data = H + b"  <node id='-1' lat='1' lon='2'>\n    <tag k='name' v='Dean&apos;s office' />\n  </node>\n</osm>\n"
    assert osm_reader._split_tags(data, "'") is not None
    assert parse_osm_bytes(data).nodes[-1].tags == [("name", "Dean's office")]


def test_tags_nested_in_unknown_children_stay_there() -> None:
    data = H + (b"  <way id='1'>\n    <nd ref='1' />\n    <foo>\n      <tag k='a' v='b' />\n    </foo>\n"
                b"    <tag k='c' v='d' />\n  </way>\n</osm>\n")
    doc = parse_osm_bytes(data)
    _same(doc, parse_osm_bytes(data, fast=False))
    assert doc.ways[1].tags == [("c", "d")]
    doc.ways[1].set_tag("c", "e")
    assert parse_osm_bytes(doc.to_bytes()).ways[1].extra_children == doc.ways[1].extra_children


def test_declared_encoding_is_honoured() -> None:
    data = ("<?xml version='1.0' encoding='ISO-8859-1'?>\n<osm version='0.6'>\n  <node id='1' lat='1' lon='2'>\n"
            "    <tag k='name' v='caf\u00e9' />\n  </node>\n</osm>\n").encode("latin-1")
    assert parse_osm_bytes(data).nodes[1].tags == [("name", "caf\u00e9")]


@pytest.mark.parametrize(
    "text",
    [
        # a top-level tag after a way, and a commented-out copy of the next node inside a way
        H + b"  <way id='1'>\n    <nd ref='1' />\n    <tag k='a' v='b' />\n  </way>\n  <tag k='x' v='y' />\n</osm>\n",
        H + b"  <way id='1'>\n    <nd ref='2' />\n    <!--\n  <node id='2' lat='0' lon='0' />\n    -->\n  </way>\n"
            b"  <node id='2' lat='1' lon='2'>\n    <tag k='a' v='b' />\n  </node>\n</osm>\n",
        # comments around the root that mention <osm> and </osm>
        b"<?xml version='1.0'?>\n<!-- converted from <osm version='0.5'> -->\n<osm version='0.6'>\n"
        b"  <node id='1' lat='1' lon='2'>\n    <tag k='a' v='b' />\n  </node>\n</osm>\n<!--\n</osm>\n-->\n",
    ],
)
def test_editing_odd_files_never_corrupts_them(text: bytes) -> None:
    doc = parse_osm_bytes(text)
    assert doc.to_bytes() == text
    for el in list(doc.elements()):
        edited = parse_osm_bytes(text)
        edited.get(el.kind, el.id).set_tag("a", "changed")  # type: ignore[union-attr]
        edited.set_upload("never")
        again = parse_osm_bytes(edited.to_bytes())
        assert again.upload == "never"
        assert again.get(el.kind, el.id).get("a") == "changed"  # type: ignore[union-attr]
        assert len(list(again.elements())) == len(list(doc.elements()))


def test_unwritable_characters_are_refused() -> None:
    node = OsmDocument.new().add("node", [], lat=1.0, lon=2.0)
    for bad in ("\x01", "\ud800", "\uffff"):
        with pytest.raises(ValueError, match="XML"):
            node.set_tag("a", bad)


def test_non_integer_node_reference_is_an_input_error() -> None:
    with pytest.raises(OsmAgParseError, match="not a node id"):
        parse_osm_bytes(H + b"  <way id='1'>\n    <nd ref='x' />\n  </way>\n</osm>\n")


def test_thousands_of_digits_are_no_node_reference_and_the_message_stays_one_short_line() -> None:
    digits = b"9" * 5000
    with pytest.raises(OsmAgParseError) as ref:
        parse_osm_bytes(H + b"  <way id='1'>\n    <nd ref='-" + digits + b"' />\n  </way>\n</osm>\n")
    assert "not a node id" in str(ref.value) and "(5,001 characters)" in str(ref.value) and len(str(ref.value)) < 200


@pytest.mark.parametrize("digits", [20, 4_299, 4_301, 100_000])
def test_an_id_of_any_length_beyond_64_bits_is_read_as_out_of_range(digits: int) -> None:
    # Python's int() stops at 4,300 digits; the id is read, for validate to report, whatever its length.
    long = b"9" * digits
    doc = parse_osm_bytes(H + b"  <node id='-" + long + b"' lat='1' lon='2' />\n  <node id='-" + long[:-1]
                          + b"8' lat='1' lon='2' />\n  <node id='-1' lat='1' lon='2' />\n</osm>\n")
    assert [el.line for el in doc.ids_out_of_range()] == [3, 4]
    assert not doc.duplicates(), "two long ids that differ are two ids"
    cut = f"-{'9' * digits}" if digits < 40 else f"-{'9' * 39}… ({digits + 1:,} characters)"
    assert next(doc.elements("node")).ref == f"node/{cut}"


def test_malformed_value_is_caught_on_the_fast_path() -> None:
    data = (b"<?xml version='1.0'?>\n<osm version='0.6'>\n  <node id='-1' lat='1' lon='2'>\n"
            b"    <tag k='a' v='b<c' />\n  </node>\n</osm>\n")
    with pytest.raises(OsmAgParseError, match="malformed XML") as info:
        parse_osm_bytes(data)
    assert info.value.line == 4


def _big_survey() -> bytes:
    # Over 65535 lines, where libxml2 misreports some line numbers.
    lines = ["<?xml version='1.0' encoding='UTF-8'?>", "<osm version='0.6' generator='JOSM'>"]
    for n in range(1, 2201):
        lines.append(f"  <node id='-{n}' action='modify' visible='true' lat='31.{n:05d}' lon='121.5'>")
        lines += [f"    <tag k='osmAG:WiFi:RSSI:{i}' v='-{40 + i}.5' />" for i in range(30)]
        lines.append("  </node>")
        lines.append(f"  <node id='-{n + 5000}' action='modify' visible='true' lat='31.{n:05d}' lon='121.6' />")
    lines.append("</osm>")
    return ("\n".join(lines) + "\n").encode()


def test_both_paths_report_true_lines_past_65535() -> None:
    data = _big_survey()
    assert data.count(b"\n") > 65535
    fast, plain = parse_osm_bytes(data), parse_osm_bytes(data, fast=False)
    _same(fast, plain)
    assert fast.to_bytes() == data
    # Each object's line, counted from the bytes: the newlines before its first "<node id='...'".
    starts: dict[int, int] = {}
    for m in re.finditer(rb"<node id='([^']*)'", data):
        starts.setdefault(int(m.group(1)), m.start())
    newlines = np.flatnonzero(np.frombuffer(data, dtype=np.uint8) == ord("\n"))
    for e in fast.elements():
        assert e.line == int(np.searchsorted(newlines, starts[e.id])) + 1, e.ref


def test_editing_an_object_past_line_65535_keeps_its_neighbours() -> None:
    doc = parse_osm_bytes(_big_survey())
    node = doc.nodes[-2150]
    assert node.line is not None and node.line > 65535
    node.set_tag("note", "x")
    again = parse_osm_bytes(doc.to_bytes())
    assert again.nodes[-2150].tags[-1] == ("note", "x")
    assert again.nodes[-2149].tags == doc.nodes[-2149].tags
    assert again.nodes[-2151].tags == doc.nodes[-2151].tags


def test_format_coordinate_matches_josm() -> None:
    assert format_coordinate(31.17947960453) == "31.17947960453"
    assert format_coordinate(-0.5) == "-0.5"
    assert format_coordinate(1e-12) == "0.0"


def test_style_detection() -> None:
    josm = XmlStyle.detect(b"<osm version='0.6'>\n  <node id='1' visible='true' lat='1' lon='2' />\n</osm>")
    assert (josm.quote, josm.self_close, josm.visible) == ("'", " />", True)
    mini = XmlStyle.detect(b'<osm version="0.6">\n\t<node id="1" lat="1" lon="2"/>\n</osm>')
    assert (mini.quote, mini.self_close, mini.indent, mini.visible) == ('"', "/>", "\t", False)


# -- property: anything we serialise reads back as the same data -------------------

_text = st.text(alphabet=st.characters(codec="utf-8", exclude_categories=("Cs", "Cc")) | st.sampled_from("&<>\"'\t\n"),
                max_size=12)
_key = st.text(alphabet="abcdefghijklmnopqrstuvwxyzAB:_0123456789", min_size=1, max_size=12)


@settings(max_examples=60, suppress_health_check=[HealthCheck.too_slow], deadline=None)
@given(
    nodes=st.lists(st.tuples(st.lists(st.tuples(_key, _text), max_size=4),
                             st.floats(-89, 89), st.floats(-179, 179)), min_size=1, max_size=6),
    quote=st.sampled_from(["'", '"']),
)
def test_serialised_documents_read_back_identically(nodes: list, quote: str) -> None:
    doc = OsmDocument.new()
    doc.style = XmlStyle(quote=quote)
    for tags, lat, lon in nodes:
        doc.add("node", tags, lat=lat, lon=lon)
    ids = [e.id for e in doc.elements("node")]
    doc.add("way", [("name", "w")], refs=ids)
    back = parse_osm_bytes(doc.to_bytes())
    assert [(e.kind, e.attrs, e.tags, e.refs) for e in back.elements()] == [
        (e.kind, e.attrs, e.tags, e.refs) for e in doc.elements()
    ]
    # And written again unchanged, it is byte-identical.
    assert back.to_bytes() == doc.to_bytes()



def test_a_failed_write_is_a_file_error_and_leaves_nothing(tmp_path: Path) -> None:
    target = tmp_path / "taken"
    target.mkdir()  # a folder where the file should go: refused before anything is staged
    with pytest.raises(OsmAgFileError, match="is a folder"):
        OsmDocument.new().write(target, overwrite=True)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["taken"]  # no temporary file left


_ENTITY_FILE = (b"<?xml version='1.0' encoding='UTF-8'?>\n<!DOCTYPE osm [\n  <!ENTITY e 'x'>\n"
                b"  <!ENTITY nd \"<nd ref='2' />\">\n]>\n<osm version='0.6'>\n"
                b"  <node id='1' lat='1' lon='2'>\n    <tag k='note' v='&e;' />\n  </node>\n"
                b"  <node id='2' lat='1' lon='2.001' />\n"
                b"  <way id='3'>\n    <nd ref='1' />\n    &nd;\n    <tag k='a' v='b' />\n  </way>\n</osm>\n")


@pytest.mark.parametrize(
    ("text", "line", "what"),
    [
        # Read, &e; was 'x' and the way's &nd; moved after its tags when written back.
        (_ENTITY_FILE, 3, "entity declarations are not supported; JOSM never writes them"),
        (H.replace(b"\n<osm", b"\n<!DOCTYPE osm [<!ENTITY % p 'x'>]>\n<osm") + b"</osm>\n", 2,
         "entity declarations are not supported; JOSM never writes them"),
        # An external DTD is never read, so its entities are unknown: lxml read v='&e;' as ''.
        (H.replace(b"\n<osm", b"\n<!DOCTYPE osm SYSTEM 'osm.dtd'>\n<osm")
         + b"  <node id='1' lat='1' lon='2'>\n    <tag k='a' v='&e;' />\n  </node>\n</osm>\n", 5,
         "entity &e; is not declared, nor supported; JOSM never writes entities"),
        # lxml would collapse the value's spaces (v is declared NMTOKENS); JOSM ignores the declaration.
        (H.replace(b"\n<osm", b"\n<!DOCTYPE osm [\n<!ATTLIST tag v NMTOKENS #IMPLIED>\n]>\n<osm")
         + b"  <node id='1' lat='1' lon='2'>\n    <tag k='a' v=' b  c ' />\n  </node>\n</osm>\n", 3,
         "attribute declarations (<!ATTLIST>) are not supported; JOSM never writes them"),
    ],
    ids=["entities", "a parameter entity", "an external DTD's entity", "an attribute declaration"],
)
def test_a_doctype_that_changes_the_reading_is_refused_naming_its_line(text: bytes, line: int, what: str) -> None:
    with pytest.raises(OsmAgParseError) as info:
        parse_osm_bytes(text, path=Path("x.osm"))
    assert str(info.value).startswith(f"x.osm:{line}: {what} (")
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("doctype", [b"<!DOCTYPE osm>", b"<!DOCTYPE osm SYSTEM 'osm.dtd'>",
                                     b"<!DOCTYPE osm [\n  <!-- <!ENTITY e 'x'> is a comment -->\n]>",
                                     b"<!DOCTYPE osm [\n  <!ELEMENT osm (node*)>\n  <!ELEMENT node (tag*)>\n]>"],
                         ids=["name only", "an external DTD", "a comment", "element declarations"])
def test_a_plain_doctype_is_read_and_written_back_byte_for_byte(doctype: bytes) -> None:
    text = H.replace(b"\n<osm", b"\n" + doctype + b"\n<osm") + (
        b"  <node id='1' lat='1' lon='2'>\n    <tag k='a' v='x &amp; y' />\n  </node>\n"
        b"  <node id='2' lat='1' lon='3'>\n    <tag k='b' v='c' />\n  </node>\n</osm>\n")
    doc = parse_osm_bytes(text)
    assert doc.to_bytes() == text and doc.nodes[1].tags == [("a", "x & y")]
    doc.nodes[2].set_tag("b", "d")
    edited = doc.to_bytes()
    assert edited.startswith(H.replace(b"\n<osm", b"\n" + doctype + b"\n<osm"))
    assert parse_osm_bytes(edited).nodes[2].tags == [("b", "d")]
