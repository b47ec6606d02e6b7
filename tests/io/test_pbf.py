"""Read-only PBF access through pyosmium."""

from __future__ import annotations

from pathlib import Path

import osmium
import pytest

from osmag_wifi_spec.io import read_map_document
from osmag_wifi_spec.io.osm_reader import read_osm


def _to_pbf(src: Path, dst: Path) -> Path:
    with osmium.SimpleWriter(str(dst)) as writer:
        for obj in osmium.FileProcessor(str(src)):
            writer.add(obj)
    return dst


def test_pbf_reads_the_same_objects_and_is_read_only(samples: Path, tmp_path: Path) -> None:
    pbf = _to_pbf(samples / "building.osm", tmp_path / "building.osm.pbf")
    doc = read_map_document(pbf)
    xml = read_osm(samples / "building.osm")
    assert doc.read_only
    assert [(e.kind, e.id, e.tags, e.refs) for e in doc.elements()] == [
        (e.kind, e.id, e.tags, e.refs) for e in xml.elements()
    ]
    # pyosmium keeps 1e-7 degrees: positions agree to about a centimetre.
    for e in xml.elements("node"):
        assert abs(float(doc.nodes[e.id].attrs["lat"]) - float(e.attrs["lat"])) < 1e-7
    with pytest.raises(TypeError, match="read-only"):
        doc.to_bytes()
