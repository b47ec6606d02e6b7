"""WiFi nodes at no position on Earth are still the file's nodes: localize-aps, simulate and compact edit them too."""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.io.osm_xml import OsmElement
from osmag_wifi_spec.model.frame import on_earth
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.tools.main import app


def _unplace(samples: Path, out: Path, **count: int) -> list[int]:
    """Write the sample with its first nodes of each kind (``AP=1``) at lat 'nan'; their ids."""
    doc = read_osm(samples / "building.osm")
    nodes = [n for kind, k in count.items() for n in
             [n for n in doc.elements("node") if n.get("osmAG:node:type") == kind][:k]]
    for n in nodes:
        n.set_position("nan", n.attrs["lon"])
    doc.write(out)
    return [n.id for n in nodes]


def _ap_nodes(path: Path) -> list[OsmElement]:
    return [n for n in read_osm(path).elements("node") if n.get("osmAG:node:type") == "AP"]


def _bssids(node: OsmElement) -> frozenset[str]:
    return frozenset(v for k, v in node.tags if k.startswith("osmAG:WiFi:BSSID:"))


def test_the_model_keeps_unplaced_wifi_nodes_apart(samples: Path, tmp_path: Path) -> None:
    (ap,) = _unplace(samples, tmp_path / "x.osm", AP=1)
    m = OsmAgMap.from_document(read_osm(tmp_path / "x.osm"), warn=False)
    assert [a.id for a in m.unplaced_access_points] == [ap] and ap not in {a.id for a in m.access_points}
    assert len(m.unplaced_access_points[0].all_bssids()) == 5, "its BSSIDs are read as a placed AP's are"


def test_localize_aps_moves_an_unplaced_ap_node_instead_of_adding_a_second(samples: Path, tmp_path: Path,
                                                                          runner: CliRunner) -> None:
    src, out = tmp_path / "x.osm", tmp_path / "out.osm"
    (ap,) = _unplace(samples, src, AP=1)
    result = runner.invoke(app, ["localize-aps", str(src), "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert "1 AP placed (0 added, 1 updated, 2 known kept)" in result.stdout
    nodes = _ap_nodes(out)
    assert len(nodes) == 3 and max(Counter(b for n in nodes for b in _bssids(n)).values()) == 1, \
        "no BSSID on two AP nodes"
    node = read_osm(out).nodes[ap]
    assert on_earth(float(node.attrs["lat"]), float(node.attrs["lon"])) and node.attrs["action"] == "modify"
    assert node.get("osmAG:WiFi:AP:source") == "estimated"


def test_a_known_ap_moves_its_unplaced_node_instead_of_being_copied(samples: Path, tmp_path: Path,
                                                                   runner: CliRunner) -> None:
    src, out = tmp_path / "x.osm", tmp_path / "out.osm"
    (ap,) = _unplace(samples, src, AP=1)
    result = runner.invoke(app, ["localize-aps", str(src), "-o", str(out), "--known", str(samples / "building.osm"),
                                 "-f", "json"])
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    assert (report["placed"], report["added"], report["known_kept"]) == (0, 0, 3)
    assert len(_ap_nodes(out)) == 3
    known = read_osm(samples / "building.osm").nodes[ap]
    node = read_osm(out).nodes[ap]
    assert (node.attrs["lat"], node.attrs["lon"]) == (known.attrs["lat"], known.attrs["lon"])
    assert node.attrs["action"] == "modify"


def test_simulate_leaves_out_unplaced_ap_and_fingerprint_nodes(samples: Path, tmp_path: Path,
                                                               runner: CliRunner) -> None:
    src, out = tmp_path / "x.osm", tmp_path / "survey.osm"
    _unplace(samples, src, AP=1, fingerprint=1)
    result = runner.invoke(app, ["simulate", str(src), "--aps", str(samples / "building.osm"), "-o", str(out),
                                 "-n", "50"])
    assert result.exit_code == 0, result.output
    assert "; 3 AP nodes of the map left out; its 34 fingerprints replaced" in result.stdout
    before = {n.id for n in read_osm(src).elements("node") if n.get("osmAG:node:type") in ("AP", "fingerprint")}
    after = {n.id for n in read_osm(out).elements("node")}
    assert not before & after, "no AP or fingerprint node of the input is in the survey"
    assert not _ap_nodes(out)


@pytest.mark.parametrize("fmt", ["text", "json"])
def test_compact_removes_and_counts_unplaced_fingerprints(samples: Path, tmp_path: Path, runner: CliRunner,
                                                         fmt: str) -> None:
    src, out = tmp_path / "x.osm", tmp_path / "apmap.osm"
    _unplace(samples, src, fingerprint=2)
    result = runner.invoke(app, ["compact", str(src), "-o", str(out), "--format", fmt])
    assert result.exit_code == 0, result.output
    if fmt == "json":
        assert json.loads(result.stdout)["removed_fingerprints"] == 34
    else:
        assert "removed 34 fingerprint nodes, kept 3 AP nodes" in result.stdout
    assert not [n for n in read_osm(out).elements("node") if n.get("osmAG:node:type") == "fingerprint"]
