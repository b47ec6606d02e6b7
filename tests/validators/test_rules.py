"""Individual rules on tiny maps, including their edge cases."""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path
from types import FrameType

import pytest

from osmag_wifi_spec.errors import OsmAgParseError
from osmag_wifi_spec.validators import validate_path
from osmag_wifi_spec.validators.reporters import render_text
from tests.mapkit import MapKit, two_rooms

MAC = "02:ab:00:00:00:01"


def codes(kit: MapKit, tmp_path: Path) -> list[str]:
    return sorted(f.code for f in validate_path(kit.write(tmp_path / "m.osm")).findings)


def test_two_rooms_are_clean(tmp_path: Path) -> None:
    assert codes(two_rooms(), tmp_path) == []


def test_the_summary_counts_one_of_a_kind_in_the_singular(tmp_path: Path) -> None:
    kit = two_rooms()
    kit.ap((3, 3), 1, {"5G": [MAC]})
    summary = render_text([validate_path(kit.write(tmp_path / "m.osm"))]).splitlines()[0]
    assert "(1 level, 3 areas, 1 passage, 1 access point, 0 fingerprints, 0 readings)" in summary


def test_touching_siblings_do_not_overlap_but_crossing_ones_do(tmp_path: Path) -> None:
    kit = two_rooms()
    kit.area("C1", [(3, 1), (7, 1), (7, 4), (3, 4)], parent="F1")
    assert codes(kit, tmp_path).count("SIBLINGS_OVERLAP") == 2


@pytest.mark.parametrize(("offset", "bad"), [(0.05, False), (0.5, True)])
def test_passage_must_lie_on_the_shared_wall(offset: float, bad: bool, tmp_path: Path) -> None:
    kit = two_rooms()
    kit.passage("D9", (5 + offset, 0.5), (5 + offset, 1.5), "A1", "B1")
    assert ("PASSAGE_OFF_BOUNDARY" in codes(kit, tmp_path)) is bad


def test_only_stairs_join_adjacent_levels(tmp_path: Path) -> None:
    kit = MapKit()
    two_rooms(kit, level=1)
    two_rooms(kit, level=2)
    two_rooms(kit, level=3)
    kit.area("S1", [(0, 6), (2, 6), (2, 8), (0, 8)], level=1, area_type="stairs")
    kit.area("S2", [(0, 6), (2, 6), (2, 8), (0, 8)], level=2, area_type="stairs")
    kit.passage("up", (0.5, 7), (1.5, 7), "S1", "S2", level=2)
    assert codes(kit, tmp_path) == []
    kit.passage("bad", (5, 2), (5, 3), "A1", "B2", level=2)
    kit.passage("far", (5, 2.2), (5, 2.8), "A1", "B3", level=3)
    assert codes(kit, tmp_path).count("PASSAGE_LEVEL_MISMATCH") == 2


@pytest.mark.parametrize(
    ("rssi", "code"),
    [("-120", None), ("-120.5", "RSSI_OUT_OF_RANGE"), ("-20", None), ("-19.5", "RSSI_SUSPICIOUS"),
     ("0", "RSSI_SUSPICIOUS"), ("0.5", "RSSI_OUT_OF_RANGE"), ("17.0", "RSSI_OUT_OF_RANGE"), ("-5x", "RSSI_INVALID")],
)
def test_rssi_range(rssi: str, code: str | None, tmp_path: Path) -> None:
    kit = two_rooms()
    kit.fingerprint((2, 2), 1, [(MAC, rssi, "5180")])
    assert codes(kit, tmp_path) == ([code] if code else [])


@pytest.mark.parametrize(
    ("freq", "ok"), [("2412", True), ("2484", True), ("5180", True), ("5745", True), ("6115", True),
                     ("5181", False), ("2400", False), ("900", False)],
)
def test_frequency_must_be_a_channel_centre(freq: str, ok: bool, tmp_path: Path) -> None:
    kit = two_rooms()
    kit.fingerprint((2, 2), 1, [(MAC, "-60", freq)])
    assert codes(kit, tmp_path) == ([] if ok else ["FREQ_NOT_CHANNEL"])


def test_bssids(tmp_path: Path) -> None:
    kit = two_rooms()
    kit.fingerprint((2, 2), 1, [(MAC.upper(), "-60", "5180"), (MAC, "-61", "5180")])
    kit.ap((3, 3), 1, {"5G": ["02:00:00:00:00:aa", "02:00:00:00:00:AA"]})
    kit.ap((7, 3), 1, {"5G": ["02:00:00:00:00:aa"], "2G4": ["02:00:00:00:00:bb"]})
    found = codes(kit, tmp_path)
    assert found.count("BSSID_REPEATED") == 2, "twice on the fingerprint and twice on the first AP"
    assert found.count("BSSID_ON_SEVERAL_APS") == 1
    assert found.count("BSSID_CASE") == 2


@pytest.mark.parametrize(("offset", "code"), [("-30", None), ("12.5", None), ("30.5", "AP_TX_OFFSET_RANGE"),
                                            ("-45", "AP_TX_OFFSET_RANGE"), ("loud", "WIFI_SCHEMA")])
def test_transmit_offset_range(offset: str, code: str | None, tmp_path: Path) -> None:
    kit = two_rooms()
    kit.ap((3, 3), 1, {"5G": ["02:00:00:00:00:aa"]}, [("osmAG:WiFi:AP:tx_offset", offset)])
    assert codes(kit, tmp_path) == ([code] if code else [])


def test_fingerprints_inside_their_level(tmp_path: Path) -> None:
    kit = two_rooms()
    kit.fingerprint((2, 2), 1, [(MAC, "-60", "5180")])
    kit.fingerprint((20, 2), 1, [(MAC, "-60", "5180")])
    kit.fingerprint((2, 2), 4, [(MAC, "-60", "5180")])
    assert codes(kit, tmp_path) == ["FINGERPRINT_OUTSIDE", "WIFI_LEVEL_UNKNOWN"]


def test_aps_the_localizer_leaves_out_for_their_distance_are_reported(tmp_path: Path) -> None:
    kit = two_rooms()
    kit.ap((3, 3), 1, {"5G": ["02:00:00:00:00:aa"]})
    kit.ap((30, 400), 1, {"5G": ["02:00:00:00:00:bb"]})  # outside the rooms, within the localizer's reach
    assert codes(kit, tmp_path) == ["AP_OUTSIDE_AREAS"]
    kit.ap((3, -2000), 1, {"5G": ["02:00:00:00:00:cc"]})  # a flipped sign of y, say: one finding, the worse
    assert codes(kit, tmp_path) == ["AP_OUTSIDE", "AP_OUTSIDE_AREAS"]


def test_model_tags_on_the_root(tmp_path: Path) -> None:
    kit = MapKit(root=False)
    kit.node((0, 0), [("name", "root"), ("osmAG:WiFi:model:n", "2.5"), ("osmAG:WiFi:model:5G:RSSI0", "-31.2"),
                      ("osmAG:WiFi:spec_version", "1.0")], shared=False)
    two_rooms(kit)
    assert codes(kit, tmp_path) == []
    kit.doc.nodes[-1].set_tag("osmAG:WiFi:model:wall_loss", "-3")
    kit.doc.nodes[-1].set_tag("osmAG:WiFi:spec_version", "2.0")
    assert codes(kit, tmp_path) == ["MODEL_INVALID", "SPEC_NEWER"]


def test_a_whole_model_setting_given_for_one_band_is_named(tmp_path: Path) -> None:
    # Nothing reads osmAG:WiFi:model:5G:fix_sigma_scale: a mapper who set it would see no effect.
    kit = MapKit(root=False)
    kit.node((0, 0), [("name", "root"), ("osmAG:WiFi:model:5G:fix_sigma_scale", "1.3"),
                      ("osmAG:WiFi:model:fix_sigma_scale", "1.1"), ("osmAG:WiFi:model:5G:sigma", "6")], shared=False)
    two_rooms(kit)
    found = validate_path(kit.write(tmp_path / "m.osm")).findings
    assert [f.code for f in found] == ["MODEL_SETTING_PER_BAND"]
    assert "osmAG:WiFi:model:5G:fix_sigma_scale" in found[0].message
    assert found[0].hint == "tag osmAG:WiFi:model:fix_sigma_scale instead"


def test_deprecated_and_alias_keys_on_aps(tmp_path: Path) -> None:
    kit = two_rooms()
    kit.node((3, 3), [("osmAG:node:type", "AP"), ("osmAG:WiFi:AP:level", "1"),
                      ("osmAG:WIFI:Frequency:2.4G", "2.4G"), ("osmAG:WIFI:BSSID:5G:0", MAC)], shared=False)
    assert codes(kit, tmp_path) == ["KEY_ALIAS", "KEY_DEPRECATED"]


def test_plain_osm_is_not_an_osmag_map(osm_file) -> None:  # type: ignore[no-untyped-def]
    path = osm_file("  <node id='-2' lat='1' lon='2'>\n    <tag k='amenity' v='cafe' />\n  </node>\n", root=False)
    with pytest.raises(OsmAgParseError, match="not an osmAG map"):
        validate_path(path)


def test_conflicting_spellings_are_reported(tmp_path: Path) -> None:
    kit = two_rooms()
    kit.fingerprint((2, 2), 1, [(MAC, "-50", "5180")], extra=[("osmAG:WIFI:RSSI:1", "-90")])
    found = codes(kit, tmp_path)
    assert "KEY_CONFLICT" in found and "KEY_ALIAS" in found


def test_root_off_the_earth_is_a_finding(tmp_path: Path) -> None:
    kit = two_rooms()
    kit.doc.nodes[-1].set_position("95.0", "121.0")
    assert "ROOT_POSITION_INVALID" in codes(kit, tmp_path)


def test_level_must_be_plain_digits(tmp_path: Path) -> None:
    kit = two_rooms()
    next(w for w in kit.doc.elements("way") if w.get("name") == "A1").set_tag("level", "1_0")
    assert "LEVEL_NOT_INTEGER" in codes(kit, tmp_path)


@pytest.mark.parametrize(
    ("level", "found"),
    [(None, []), ("1", []), ("01", []), ("2", ["WIFI_LEVEL_MISMATCH"]), ("1;2", ["WIFI_SCHEMA"])],
)
def test_a_wifi_nodes_level_tag_must_say_its_osmag_level(level: str | None, found: list[str],
                                                         tmp_path: Path) -> None:
    # JOSM's level filter reads level; the tools read the osmAG key. A missing level is no finding:
    # the published data has none.
    kit = two_rooms()
    two_rooms(kit, level=2)
    extra = [("level", level)] if level is not None else []
    kit.ap((3, 3), 1, {"5G": [MAC]}, extra=extra)
    kit.fingerprint((2, 2), 1, [(MAC, "-60", "5180")], extra=extra)
    kit.node((4, 4), [("osmAG:node:type", "fix"), ("osmAG:WiFi:Fix:level", "1"), *extra], shared=False)
    report = validate_path(kit.write(tmp_path / "m.osm"))
    assert sorted(f.code for f in report.findings) == sorted(found * 3)
    for f in report.findings:
        if f.code == "WIFI_LEVEL_MISMATCH":
            assert f.severity.value == "warning"
            assert "level=2 but osmAG:WiFi:" in f.message and f.hint is not None and "set level=1" in f.hint


def test_a_level_mismatch_is_read_through_the_alias_spelling(tmp_path: Path) -> None:
    kit = two_rooms()
    two_rooms(kit, level=2)
    kit.node((3, 3), [("osmAG:node:type", "AP"), ("osmAG:WIFI:AP:level", "2"), ("level", "1"),
                      ("osmAG:WiFi:BSSID:5G:0", MAC)], shared=False)
    findings = [f for f in validate_path(kit.write(tmp_path / "m.osm")).findings if f.code == "WIFI_LEVEL_MISMATCH"]
    assert [f.message.split(":")[0] for f in findings] == ["level=1 but osmAG"]
    assert "osmAG:WiFi:AP:level=2" in findings[0].message


def _crossing_area(kit: MapKit, n_nodes: int) -> str:
    """Add an area of ``n_nodes`` references (the closing one too) zig-zagging over 4 corners, crossing itself."""
    bowtie = [(1.0, 1.0), (4.0, 4.0), (4.0, 1.0), (1.0, 4.0)]
    return kit.area("Z1", [bowtie[i % 4] for i in range(n_nodes - 1)], parent="F1").ref


@pytest.mark.parametrize(("n_nodes", "too_many"), [(2000, False), (2001, True)])
def test_a_way_beyond_the_apis_2000_nodes_is_named_and_gets_no_geometry(
    n_nodes: int, too_many: bool, tmp_path: Path
) -> None:
    kit = two_rooms()
    way = _crossing_area(kit, n_nodes)
    found = {f.code: f for f in validate_path(kit.write(tmp_path / "m.osm")).findings if f.element == way}
    if too_many:
        assert found["WAY_TOO_MANY_NODES"].message.startswith("way has 2,001 nodes, more than the 2,000")
        assert "AREA_SELF_INTERSECTS" not in found, "no geometry is built for it, so none is checked"
    else:
        assert "WAY_TOO_MANY_NODES" not in found and "AREA_SELF_INTERSECTS" in found


def test_a_long_way_costs_no_python_step_per_node(tmp_path: Path) -> None:
    def traced_lines(n_nodes: int) -> int:
        kit = two_rooms()
        _crossing_area(kit, n_nodes)
        path = kit.write(tmp_path / f"m{n_nodes}.osm")
        lines = 0

        def trace(frame: FrameType, event: str, arg: object) -> Callable[..., object]:
            nonlocal lines
            lines += event == "line"
            return trace

        before = sys.gettrace()
        sys.settrace(trace)
        try:
            report = validate_path(path)
        finally:
            sys.settrace(before)
        assert "WAY_TOO_MANY_NODES" in {f.code for f in report.findings}
        return lines

    validate_path(two_rooms().write(tmp_path / "warm.osm"))  # load the key table and schemas untraced
    # Reading, the model and the rules take a way's references in C and numpy: 10,000 more
    # references run (almost) no more lines of Python; a loop over them would run 10,000 or more.
    assert traced_lines(20_000) - traced_lines(10_000) < 1_000
