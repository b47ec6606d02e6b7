"""Normalizing tags: canonical keys, BSSID case, duplicates dropped, conflicts kept, nothing else touched."""

from __future__ import annotations

import doctest
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.io.osm_xml import OsmDocument
from osmag_wifi_spec.model import normalize as normalize_module
from osmag_wifi_spec.model.normalize import Change, normalize_document, normalize_tags
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.spec.keys import KeyStatus, KeyTable, key_table, raw_spec

MAC = "A0:44:5C:9B:EC:70"
mac = MAC.lower()


def kinds(tags: list[tuple[str, str]]) -> dict[str, int]:
    out: dict[str, int] = {}
    for ev in normalize_tags(tags).events:
        out[ev.kind.value] = out.get(ev.kind.value, 0) + 1
    return out


def test_module_examples_hold() -> None:
    assert doctest.testmod(normalize_module).failed == 0


def test_alias_keys_get_the_canonical_key_in_place() -> None:
    tags = [("osmAG:node:type", "fingerprint"), ("osmAG:WIFI:Fingerprint:Floor", "1"),
            ("osmAG:WIFI:BSSID:1", mac), ("osmAG:WIFI:RSSI:1", "-50"), ("osmAG:WiFi:Frequency:1", "5180")]
    r = normalize_tags(tags)
    assert r.tags == [("osmAG:node:type", "fingerprint"), ("osmAG:WiFi:Fingerprint:Floor", "1"),
                      ("osmAG:WiFi:BSSID:1", mac), ("osmAG:WiFi:RSSI:1", "-50"), ("osmAG:WiFi:Freq:1", "5180"),
                      ("level", "1")]
    assert r.changed and kinds(tags) == {"keys_renamed": 4, "levels_added": 1}


def test_dotted_band_names_get_the_canonical_band_token() -> None:
    r = normalize_tags([("osmAG:WiFi:BSSID:5.8G:0", mac), ("osmAG:WIFI:BSSID:2.4G:0", "02:00:00:00:00:01"),
                        ("osmAG:WiFi:BSSID:6GHz:3", "02:00:00:00:00:02")])
    assert [k for k, _ in r.tags] == ["osmAG:WiFi:BSSID:5G:0", "osmAG:WiFi:BSSID:2G4:0", "osmAG:WiFi:BSSID:6G:3"]


def test_areatype_alias_on_a_way(osm_file: Callable[..., Path]) -> None:
    path = osm_file("  <way id='5'>\n    <nd ref='-1' />\n    <tag k='level' v='1' />\n"
                    "    <tag k='osmAG:areatype' v='room' />\n    <tag k='osmAG:type' v='area' />\n  </way>\n")
    doc = read_osm(path)
    report = normalize_document(doc)
    assert doc.ways[5].tags == [("level", "1"), ("osmAG:areaType", "room"), ("osmAG:type", "area")]
    assert report.counts[Change.RENAMED] == 1 and report.examples[Change.RENAMED] == ["way/5"]
    assert report.renamed_to == {"osmAG:areaType": 1}


def test_bssids_are_lower_cased_and_non_macs_left_alone_and_counted() -> None:
    tags = [("osmAG:WiFi:BSSID:5G:0", MAC), ("osmAG:WiFi:BSSID:5G:1", "AP-Lobby"), ("name", "LOBBY AP"),
            ("osmAG:WiFi:BSSID:1", "5C:C0:A0:C0:15:12"), ("osmAG:WiFi:RSSI:1", "-50")]
    r = normalize_tags(tags)
    assert r.tags == [("osmAG:WiFi:BSSID:5G:0", mac), ("osmAG:WiFi:BSSID:5G:1", "AP-Lobby"), ("name", "LOBBY AP"),
                      ("osmAG:WiFi:BSSID:1", "5c:c0:a0:c0:15:12"), ("osmAG:WiFi:RSSI:1", "-50")]
    assert kinds(tags) == {"bssids_lowercased": 2, "bssids_not_mac": 1}


def test_a_bssid_listed_twice_in_a_band_keeps_the_first_and_the_other_indices() -> None:
    tags = [("osmAG:WiFi:BSSID:5G:0", MAC), ("osmAG:WiFi:BSSID:5G:1", "02:00:00:00:00:01"),
            ("osmAG:WiFi:BSSID:5G:2", mac), ("osmAG:WiFi:BSSID:5G:3", "02:00:00:00:00:03"),
            ("osmAG:WiFi:BSSID:2G4:0", MAC)]
    r = normalize_tags(tags)
    # 5G:2 goes; 5G:3 keeps its key (indices need only be unique); the 2.4 GHz list is another list.
    assert r.tags == [("osmAG:WiFi:BSSID:5G:0", mac), ("osmAG:WiFi:BSSID:5G:1", "02:00:00:00:00:01"),
                      ("osmAG:WiFi:BSSID:5G:3", "02:00:00:00:00:03"), ("osmAG:WiFi:BSSID:2G4:0", mac)]
    dropped = [ev for ev in r.events if ev.kind is Change.DROPPED]
    assert [(ev.key, ev.other) for ev in dropped] == [("osmAG:WiFi:BSSID:5G:2", ("osmAG:WiFi:BSSID:5G:0", MAC))]


def test_readings_of_one_bssid_in_a_fingerprint_are_not_duplicates() -> None:
    tags = [("osmAG:WiFi:BSSID:1", mac), ("osmAG:WiFi:RSSI:1", "-50"),
            ("osmAG:WiFi:BSSID:2", mac), ("osmAG:WiFi:RSSI:2", "-50")]
    assert normalize_tags(tags).tags == tags and not normalize_tags(tags).changed


def test_two_spellings_with_one_value_become_one_tag_and_exact_repeats_go() -> None:
    tags = [("osmAG:WIFI:Yaw", "1.5"), ("note", "x"), ("osmAG:WiFi:Yaw", "1.5"), ("note", "x"),
            ("osmAG:WIFI:BSSID:5.8G:0", MAC), ("osmAG:WiFi:BSSID:5G:0", mac)]
    r = normalize_tags(tags)
    # The first stays, where it was, in canonical spelling.
    assert r.tags == [("osmAG:WiFi:Yaw", "1.5"), ("note", "x"), ("osmAG:WiFi:BSSID:5G:0", mac)]
    assert kinds(tags) == {"duplicates_dropped": 3, "keys_renamed": 2, "bssids_lowercased": 1}


def test_conflicting_spellings_keep_both_values_and_are_reported(osm_file: Callable[..., Path]) -> None:
    path = osm_file("  <node id='7' lat='31.0' lon='121.0'>\n    <tag k='osmAG:WIFI:Yaw' v='2.0' />\n"
                    "    <tag k='osmAG:WiFi:Yaw' v='1.0' />\n    <tag k='osmAG:WIFI:BSSID:5.8G:0' v='02:00:00:00:00:02' />\n"
                    "    <tag k='osmAG:WIFI:BSSID:5G:0' v='02:00:00:00:00:01' />\n"
                    "    <tag k='osmAG:node:type' v='AP' />\n  </node>\n")
    doc = read_osm(path)
    report = normalize_document(doc)
    tags = doc.nodes[7].tags
    # The tag already spelled canonically keeps its key; without one, the first takes it.
    assert tags == [("osmAG:WIFI:Yaw", "2.0"), ("osmAG:WiFi:Yaw", "1.0"), ("osmAG:WiFi:BSSID:5G:0", "02:00:00:00:00:02"),
                    ("osmAG:WIFI:BSSID:5G:0", "02:00:00:00:00:01"), ("osmAG:node:type", "AP")]
    assert {v for _, v in tags} == {"2.0", "1.0", "02:00:00:00:00:02", "02:00:00:00:00:01", "AP"}
    assert [c.to_json() for c in report.conflicts] == [
        {"element": "node/7", "key": "osmAG:WiFi:Yaw", "value": "1.0", "other_key": "osmAG:WIFI:Yaw",
         "other_value": "2.0"},
        {"element": "node/7", "key": "osmAG:WiFi:BSSID:5G:0", "value": "02:00:00:00:00:02",
         "other_key": "osmAG:WIFI:BSSID:5G:0", "other_value": "02:00:00:00:00:01"},
    ]
    assert report.counts[Change.CONFLICT] == 2 and report.counts[Change.RENAMED] == 1


def test_deprecated_keys_without_replacement_are_removed_and_counted() -> None:
    tags = [("osmAG:WIFI:Frequency:5.8G", "5.8G"), ("osmAG:WiFi:BSSID:5G:0", mac)]
    r = normalize_tags(tags)
    assert r.tags == [("osmAG:WiFi:BSSID:5G:0", mac)] and r.changed
    assert kinds(tags) == {"deprecated_removed": 1}
    assert normalize_tags(r.tags).changed is False


@pytest.fixture
def table_with_replacement(monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    """The packaged table plus a deprecated key that has a replacement (the packaged one has none yet)."""
    data = dict(raw_spec())
    data["deprecated"] = [*data["deprecated"], {"key": "osmAG:WiFi:height", "objects": ["AP"],
                                                "replacement": "osmAG:WiFi:AP:height", "why": "renamed"}]
    monkeypatch.setattr(normalize_module, "key_table", lambda: KeyTable(data))
    normalize_module._key_facts.cache_clear()
    yield
    normalize_module._key_facts.cache_clear()


@pytest.mark.usefixtures("table_with_replacement")
def test_deprecated_keys_with_a_replacement_get_it() -> None:
    tags = [("osmAG:WiFi:AP:level", "1"), ("osmAG:WiFi:height", "2.5"), ("osmAG:node:type", "AP")]
    r = normalize_tags(tags)
    assert r.tags == [("level", "1"), ("osmAG:WiFi:AP:height", "2.5"), ("osmAG:WiFi:AP:level", "1"),
                      ("osmAG:node:type", "AP")]
    assert kinds(tags) == {"deprecated_replaced": 1, "levels_added": 1}


def test_sorted_tags_stay_sorted_and_unsorted_keep_their_places() -> None:
    # JOSM sorts by key; osmAG:WIFI sorts before osmAG:WiFi, so a renamed key moves.
    sorted_tags = [("osmAG:WIFI:AP:level", "1"), ("osmAG:WiFi:BSSID:5G:0", mac), ("osmAG:node:type", "AP")]
    assert normalize_tags(sorted_tags).tags == [("level", "1"), ("osmAG:WiFi:AP:level", "1"),
                                                ("osmAG:WiFi:BSSID:5G:0", mac), ("osmAG:node:type", "AP")]
    unsorted = [("osmAG:node:type", "AP"), ("osmAG:WiFi:BSSID:5G:0", mac), ("osmAG:WIFI:AP:level", "1")]
    assert normalize_tags(unsorted).tags == [("osmAG:node:type", "AP"), ("osmAG:WiFi:BSSID:5G:0", mac),
                                             ("osmAG:WiFi:AP:level", "1"), ("level", "1")]


BODY = (
    "  <node id='1' version='3' lat='31.0001' lon='121.0001'>\n    <tag k='osmAG:node:type' v='AP' />\n"
    "    <tag k='osmAG:WIFI:AP:level' v='1' />\n    <tag k='osmAG:WiFi:BSSID:5G:0' v='A0:44:5C:9B:EC:70' />\n"
    "    <tag k='osmAG:WiFi:BSSID:5G:1' v='a0:44:5c:9b:ec:70' />\n  </node>\n"
    "  <node id='2' version='1' lat=\"31.0002\"   lon='121.0002'>\n    <tag k='osmAG:node:type' v='AP' />\n"
    "    <tag k='osmAG:WiFi:AP:level' v='1' />\n    <tag k='osmAG:WiFi:BSSID:5G:0' v='02:00:00:00:00:01' />\n"
    "    <tag k='level' v='1' />\n  </node>\n"
    "  <node id='3' action='delete' version='2' lat='31.0003' lon='121.0003'>\n"
    "    <tag k='osmAG:WIFI:AP:level' v='1' />\n  </node>\n"
    "  <way id='10' version='4'>\n    <nd ref='1' />\n    <nd ref='2' />\n"
    "    <tag k='osmAG:areatype' v='room' />\n  </way>\n"
    "  <!-- a comment stays -->\n"
    "  <way id='11' version='4'>\n    <nd ref='2' />\n    <tag k='osmAG:areaType' v='room' />\n  </way>\n"
)


def test_only_changed_objects_are_rewritten_and_marked(osm_file: Callable[..., Path], tmp_path: Path) -> None:
    src = osm_file(BODY)
    doc = read_osm(src)
    report = normalize_document(doc)
    out = tmp_path / "out.osm"
    doc.write(out)
    before, after = read_osm(src), read_osm(out)
    changed = {a.ref for a, b in zip(before.elements(), after.elements(), strict=True) if a.raw != b.raw}
    assert changed == {"node/1", "way/10"}
    assert report.objects_changed == 2 and report.changed_examples == ["node/1", "way/10"]
    assert report.objects == 5  # the deleted node is not looked at
    for a, b in zip(before.elements(), after.elements(), strict=True):
        assert b.action == ("modify" if a.ref in changed else a.action)
        assert b.attrs.get("version") == a.attrs.get("version")
    assert after.nodes[1].tags == [("osmAG:node:type", "AP"), ("osmAG:WiFi:AP:level", "1"),
                                   ("osmAG:WiFi:BSSID:5G:0", "a0:44:5c:9b:ec:70"), ("level", "1")]
    assert after.nodes[3].tags == [("osmAG:WIFI:AP:level", "1")]
    # Byte for byte outside the changed objects: the odd quoting of node 2 and the comment included.
    text = out.read_text(encoding="utf-8")
    assert "<node id='2' version='1' lat=\"31.0002\"   lon='121.0002'>" in text and "<!-- a comment stays -->" in text


def test_normalizing_twice_changes_nothing_the_second_time(osm_file: Callable[..., Path], tmp_path: Path) -> None:
    doc = read_osm(osm_file(BODY))
    assert normalize_document(doc).changed
    out = tmp_path / "once.osm"
    doc.write(out)
    again = read_osm(out)
    report = normalize_document(again)
    assert not report.changed and report.objects_changed == 0
    assert again.to_bytes() == out.read_bytes()


def test_the_model_reads_the_same_wifi_data_after_normalizing(osm_file: Callable[..., Path]) -> None:
    path = osm_file(BODY + "  <node id='4' lat='31.0' lon='121.0'>\n    <tag k='osmAG:node:type' v='fingerprint' />\n"
                    "    <tag k='osmAG:WIFI:Fingerprint:Floor' v='1' />\n    <tag k='osmAG:WIFI:BSSID:1' v='02:00:00:00:00:0A' />\n"
                    "    <tag k='osmAG:WIFI:RSSI:1' v='-61.5' />\n    <tag k='osmAG:WiFi:Frequency:1' v='5180' />\n  </node>\n")
    before = OsmAgMap.from_document(read_osm(path))
    doc = read_osm(path)
    normalize_document(doc)
    after = OsmAgMap.from_document(doc)
    assert [ap.all_bssids() for ap in after.access_points] == [ap.all_bssids() for ap in before.access_points]
    assert [ap.level for ap in after.access_points] == [ap.level for ap in before.access_points] == [1, 1]
    (fp_before,), (fp_after,) = before.fingerprints, after.fingerprints
    assert fp_after.bssids == fp_before.bssids == ["02:00:00:00:00:0a"]
    assert fp_after.rssi.tolist() == fp_before.rssi.tolist() and fp_after.freq.tolist() == [5180.0]
    assert fp_after.aliased == [] and fp_before.aliased


def test_wifi_nodes_get_the_level_their_osmag_key_says() -> None:
    fp = [("osmAG:WiFi:Fingerprint:Floor", "02"), ("osmAG:node:type", "fingerprint")]
    assert normalize_tags(fp).tags == [("level", "2"), *fp]
    fix = [("osmAG:node:type", "fix"), ("osmAG:WiFi:Fix:level", "-1")]
    assert normalize_tags(fix).tags == [*fix, ("level", "-1")]
    assert kinds(fix) == {"levels_added": 1}
    # Not an integer, or not a WiFi node, or not a node: nothing to mirror.
    for tags in ([("osmAG:node:type", "AP"), ("osmAG:WiFi:AP:level", "1;2")],
                 [("osmAG:WiFi:AP:level", "1"), ("name", "x")]):
        assert normalize_tags(tags).tags == tags
    way = [("osmAG:WiFi:AP:level", "1"), ("osmAG:node:type", "AP")]
    assert normalize_tags(way, node=False).tags == way


def test_a_level_that_says_another_level_is_kept_and_reported(osm_file: Callable[..., Path]) -> None:
    path = osm_file("  <node id='7' lat='31.0001' lon='121.0001'>\n    <tag k='level' v='2' />\n"
                    "    <tag k='osmAG:WiFi:AP:level' v='1' />\n    <tag k='osmAG:node:type' v='AP' />\n  </node>\n")
    doc = read_osm(path)
    report = normalize_document(doc)
    assert not report.changed and doc.nodes[7].get("level") == "2"
    assert report.counts[Change.LEVEL_CONFLICT] == 1 and report.examples[Change.LEVEL_CONFLICT] == ["node/7"]
    assert report.to_json()["level_conflicts"] == [{"element": "node/7", "key": "osmAG:WiFi:AP:level", "value": "1",
                                                    "other_key": "level", "other_value": "2"}]
    # The same level in another spelling is no conflict.
    assert kinds([("level", "01"), ("osmAG:WiFi:AP:level", "1"), ("osmAG:node:type", "AP")]) == {}


def test_two_spellings_of_the_level_key_that_disagree_give_no_level() -> None:
    tags = [("osmAG:WiFi:AP:level", "1"), ("osmAG:WIFI:AP:level", "2"), ("osmAG:node:type", "AP")]
    r = normalize_tags(tags)
    assert r.tags == tags and kinds(tags) == {"conflicts_kept": 1}


# -- properties ---------------------------------------------------------------

_KEYS = st.sampled_from([
    "osmAG:WiFi:BSSID:5G:0", "osmAG:WiFi:BSSID:5G:1", "osmAG:WIFI:BSSID:5.8G:0", "osmAG:WiFi:BSSID:5.8G:1",
    "osmAG:WiFi:BSSID:2G4:0", "osmAG:WIFI:BSSID:2.4G:0", "osmAG:WiFi:BSSID:1", "osmAG:WIFI:BSSID:1",
    "osmAG:WiFi:Yaw", "osmAG:WIFI:Yaw", "osmAG:areatype", "osmAG:areaType", "osmAG:area_type",
    "osmAG:WIFI:Frequency:5.8G", "note", "name", "osmAG:node:type", "osmAG:WiFi:AP:level", "osmAG:WIFI:AP:level",
    "level",
])
_VALUES = st.sampled_from(["A0:44:5C:9B:EC:70", "a0:44:5c:9b:ec:70", "02:00:00:00:00:01", "AP-X", "room", "1",
                           "AP", "02", "-1"])
_TAGS = st.lists(st.tuples(_KEYS, _VALUES), max_size=10)


def _doc_with_node(tags: list[tuple[str, str]]) -> OsmDocument:
    doc = OsmDocument.new()
    doc.add("node", [("name", "root")], lat=31.0, lon=121.0)
    doc.add("node", tags, lat=31.0001, lon=121.0001)
    return doc


def _meaning(tags: list[tuple[str, str]]) -> set[tuple[str, str]]:
    """What the tags say, read through the key table (case of MACs ignored)."""
    table = key_table()
    out = set()
    for k, v in tags:
        ck = table.canonical_key(k)
        out.add((ck, v.lower() if "BSSID" in ck and ":" in v else v))
    return out


def _band_list(canonical_key: str) -> str | None:
    r = key_table().resolve(canonical_key)
    return r.params["band"] if r.spec is not None and "BSSID" in r.spec.key and "band" in r.params else None


def _band_macs(tags: list[tuple[str, str]]) -> set[tuple[str | None, str]]:
    table = key_table()
    return {(_band_list(table.canonical_key(k)), v.lower()) for k, v in tags if _band_list(table.canonical_key(k))}


@settings(max_examples=300, deadline=None)
@given(_TAGS)
def test_normalizing_is_idempotent_and_loses_no_value(tags: list[tuple[str, str]]) -> None:
    once = normalize_tags(tags)
    twice = normalize_tags(once.tags)
    assert twice.tags == once.tags and not twice.changed
    # Every (key, value) meaning survives, except a BSSID repeated in its band list under another index
    # and a deprecated key the spec says carries nothing...
    lost = _meaning(tags) - _meaning(once.tags)
    assert all(_band_list(ck) or key_table().resolve(ck).status is KeyStatus.DEPRECATED for ck, _ in lost), lost
    # ... and even then the band still lists it.
    assert _band_macs(once.tags) == _band_macs(tags)
    # A key stays in alias spelling only beside a canonical one with another value.
    table = key_table()
    for k, v in once.tags:
        ck = table.canonical_key(k)
        assert not k.startswith("osmAG:WIFI:Frequency:"), "deprecated keys are removed"
        if ck != k:
            assert any(k2 == ck and v2 != v for k2, v2 in once.tags), (k, once.tags)
    dropped = sum(ev.kind in (Change.DROPPED, Change.REMOVED) for ev in once.events)
    added = [ev for ev in once.events if ev.kind is Change.LEVEL_ADDED]
    assert len(once.tags) == len(tags) - dropped + len(added)
    # An added level says what the model reads from the osmAG key; one already there is never changed.
    node = OsmAgMap.from_document(_doc_with_node(once.tags))
    for ev in added:
        assert [int(ev.value)] == [ap.level for ap in node.access_points]
    levels = {v for k, v in tags if k == "level"}
    if levels:
        assert not added and {v for k, v in once.tags if k == "level"} == levels
    keys = [k for k, _ in tags]
    if keys == sorted(keys):
        assert [k for k, _ in once.tags] == sorted(k for k, _ in once.tags)


def test_alias_values_get_their_canonical_value_reported_as_key_renames_are() -> None:
    ap = [("osmAG:WiFi:AP:level", "1"), ("osmAG:node:type", "ap"), ("level", "1")]
    r = normalize_tags(ap)
    assert ("osmAG:node:type", "AP") in r.tags and ("osmAG:node:type", "ap") not in r.tags
    assert kinds(ap) == {"values_renamed": 1}
    area = [("osmAG:type", "area"), ("osmAG:areatype", "stair")]
    assert normalize_tags(area, node=False).tags == [("osmAG:type", "area"), ("osmAG:areaType", "stairs")]
    assert kinds(area) == {"keys_renamed": 1, "values_renamed": 1}
    # A value the table has no alias for stays, whatever its case.
    assert normalize_tags([("osmAG:areaType", "Office")], node=False).changed is False
