"""Writing AP nodes back into a map: what an updated or copied node keeps, and what it loses."""

from __future__ import annotations

from pathlib import Path

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.wifi_edit import APRecord, copy_node, merge_access_points, write_access_points
from tests.mapkit import FRAME, two_rooms

MAC, OTHER = "02:ab:00:00:00:01", "02:ab:00:00:00:02"
DEPRECATED = [("osmAG:WIFI:Frequency:2.4G", "2.4G"), ("osmAG:WiFi:Frequency:5.8G", "5.8G")]


def test_an_updated_ap_keeps_every_tag_the_estimate_does_not_set(tmp_path: Path) -> None:
    kit = two_rooms()
    node = kit.ap((3, 3), 1, {"5G": [MAC]}, [("name", "AP hall"), ("note", "behind the panel"),
                                              ("osmAG:WiFi:AP:learn", "yes"), ("osmAG:WiFi:AP:height", "2.5"),
                                              ("osmAG:WiFi:AP:sigma_m", "9"), ("osmAG:WiFi:level", "1"), *DEPRECATED])
    m = OsmAgMap.from_document(read_osm(kit.write(tmp_path / "m.osm")))
    written = write_access_points(m.document, FRAME, [APRecord(7.0, 3.0, 1, {"5G": [MAC, OTHER]}, sigma_m=1.25)],
                                  {MAC: m.access_points[0]})
    assert (written.added, written.updated, written.deprecated_removed) == (0, 1, 2)
    tags = m.document.nodes[node.id].tag_dict()
    assert {k: tags[k] for k in ("name", "note", "osmAG:WiFi:AP:learn", "osmAG:WiFi:AP:height")} == {
        "name": "AP hall", "note": "behind the panel", "osmAG:WiFi:AP:learn": "yes", "osmAG:WiFi:AP:height": "2.5"}
    # The estimate's own keys replace the old ones, in any spelling; both BSSIDs stay listed.
    assert tags["osmAG:WiFi:AP:sigma_m"] == "1.25" and "osmAG:WiFi:level" not in tags
    assert (tags["osmAG:WiFi:BSSID:5G:0"], tags["osmAG:WiFi:BSSID:5G:1"]) == (MAC, OTHER)
    assert not [k for k in tags if "Frequency" in k]


def test_a_copied_ap_leaves_out_the_deprecated_band_flags(tmp_path: Path) -> None:
    kit = two_rooms()
    known = kit.ap((3, 3), 1, {"5G": [MAC]}, [("name", "AP hall"), *DEPRECATED])
    target = OsmAgMap.from_document(read_osm(two_rooms().write(tmp_path / "t.osm")))
    copy, removed = copy_node(target.document, known)
    assert removed == 2
    assert copy.tag_dict() == {"name": "AP hall", "osmAG:node:type": "AP", "osmAG:WiFi:AP:level": "1",
                             "osmAG:WiFi:BSSID:5G:0": MAC, "level": "1"}


def test_merging_keeps_known_and_surveyed_aps_and_updates_the_rest(tmp_path: Path) -> None:
    kit = two_rooms()
    kit.ap((3, 3), 1, {"5G": [MAC]}, [("osmAG:WiFi:AP:source", "surveyed")])
    estimated = kit.ap((7, 3), 1, {"5G": [OTHER]}, [("name", "AP east"), *DEPRECATED])
    m = OsmAgMap.from_document(read_osm(kit.write(tmp_path / "m.osm")))
    other = two_rooms()
    other.ap((5, 2), 1, {"2.4G": ["02:ab:00:00:00:03"]}, DEPRECATED)
    known = OsmAgMap.from_document(read_osm(other.write(tmp_path / "known.osm"))).access_points
    records = [APRecord(6.0, 3.0, 1, {"5G": [OTHER]}), APRecord(4.0, 2.0, 1, {"5G": ["02:ab:00:00:00:04"]})]
    merged = merge_access_points(m, records, known)
    # The surveyed AP and the copied known one are kept; the estimate of OTHER moves its node, another is added.
    # The known AP stands where the door ends (5, 2): its copy is nudged off that node.
    assert merged.to_json() == {"added": 1, "updated": 1, "known_kept": 2, "nudged": 1, "deprecated_removed": 4}
    assert m.document.nodes[estimated.id].tag_dict()["name"] == "AP east"
    aps = [n for n in m.document.elements("node") if n.get("osmAG:node:type") == "AP"]
    assert len(aps) == 4
