"""JOSM's Fix button on our rules, pressed in JOSM's own code: nothing may be lost.

``tests/java/PressFix.java`` reads each file with JOSM's reader, runs the
exported tag-checker rules through JOSM's MapCSSTagChecker, applies every
fix of one rule group as the validator panel's Fix button does, and saves
the result with JOSM's writer. Each saved file is then read back here and
checked with ``osmag-tool validate``: the fixed rule's findings are gone,
no other finding is new, and every tag, reading and coordinate is still
there, in the canonical spelling the fix chose.
"""

from __future__ import annotations

import dataclasses
from collections import Counter
from pathlib import Path

import pytest

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.io.osm_xml import OsmDocument
from osmag_wifi_spec.josm import export
from osmag_wifi_spec.model.normalize import normalize_tags
from osmag_wifi_spec.spec.keys import key_table
from osmag_wifi_spec.validators import validate_path
from tests import josm
from tests.conftest import REAL_DATA, REAL_FILES, SAMPLES

PRESS_FIX = Path(__file__).parent / "java" / "PressFix.java"
MAC = "5c:c0:a0:c0:15:{:02x}"


def _every_fix(path: Path) -> Path:
    """A map with every kind of finding that has a fix, several on one object."""
    doc = OsmDocument.new()
    doc.add("node", [("name", "root")], lat=31.175, lon=121.595)
    readings = [(f"osmAG:WIFI:{part}:{i}", value) for i in (1, 2, 3, 104)
                for part, value in (("BSSID", MAC.format(i)), ("RSSI", f"-{50 + i % 40}"), ("Freq", "5180"))]
    doc.add("node", [("osmAG:node:type", "Fingerprint"), ("osmAG:WIFI:Fingerprint:Floor", "1"),
                     ("osmAG:WIFI:Yaw", "0.5"), *readings],
            lat=31.17501, lon=121.59501)
    # One reading in an alias spelling beside canonical ones.
    doc.add("node", [("osmAG:node:type", "fingerprint"), ("osmAG:WiFi:Fingerprint:Floor", "1"),
                     ("osmAG:WiFi:BSSID:1", MAC.format(1)), ("osmAG:WiFi:RSSI:1", "-61"),
                     ("osmAG:WiFi:Frequency:1", "2412")], lat=31.17502, lon=121.59502)
    doc.add("node", [("osmAG:node:type", "ap"), ("osmAG:WIFI:AP:level", "1"),
                     ("osmAG:WIFI:Frequency:2.4G", "2.4G"), ("osmAG:WIFI:Frequency:5.8G", "5.8G"),
                     ("osmAG:WiFi:Frequency:6E", "6E"), ("osmAG:WIFI:BSSID:2.4G:0", MAC.format(200)),
                     ("osmAG:WIFI:BSSID:5.8G:0", MAC.format(201)), ("osmAG:WiFi:BSSID:5.8G:1", MAC.format(202))],
            lat=31.17503, lon=121.59503)
    corners = [doc.add("node", [], lat=31.1751 + dy, lon=121.5951 + dx)
               for dy, dx in ((0, 0), (0, 0.0001), (0.0001, 0.0001), (0.0001, 0))]
    refs = [n.id for n in corners]
    doc.add("way", [("osmAG:type", "area"), ("osmAG:areatype", "stair"), ("level", "1"), ("name", "S1")],
            refs=[*refs, refs[0]])
    doc.add("way", [("osmAG:type", "area"), ("osmAG:area_type", "Room"), ("level", "1"), ("name", "R1")],
            refs=[*refs, refs[0]])
    doc.write(path)
    return path


@dataclasses.dataclass
class Pressed:
    source: Path
    code: str
    #: The group's findings in JOSM before, fixes applied, and the group's findings left after.
    found: int
    fixed: int
    output: Path
    #: Ids in the output by the source file's id (``node/-12``).
    ids: dict[str, str]


@pytest.fixture(scope="module")
def pressed(josm_installed: None, tmp_path_factory: pytest.TempPathFactory) -> list[Pressed]:
    work = tmp_path_factory.mktemp("josm-fix")
    export(work)
    files = [_every_fix(work / "every_fix.osm"), *sorted((SAMPLES / "invalid").glob("*.osm")), SAMPLES / "building.osm"]
    if all((REAL_DATA / f).is_file() for f in REAL_FILES):
        files += [REAL_DATA / f for f in REAL_FILES]
    out = work / "fixed"
    out.mkdir()
    proc = josm.java(["-cp", str(josm.JOSM_JAR), str(PRESS_FIX), str(work / "osmag-wifi.validator.mapcss"), str(out),
                      *map(str, files)], work / "home")
    assert proc.returncode == 0, proc.stderr[-3000:]
    runs = []
    for line in (out / "fixes.tsv").read_text("utf-8").splitlines():
        n, source, code, found, fixed = line.split("\t")
        ids = dict(row.split("\t") for row in (out / f"{n}.ids").read_text("utf-8").splitlines())
        runs.append(Pressed(Path(source), code, int(found), int(fixed), out / f"{n}.osm", ids))
    return runs


def _canonical(tags: list[tuple[str, str]]) -> list[tuple[str, str]]:
    """Tags as the spec spells them: what a fix may change, and nothing else."""
    table = key_table()
    return sorted((k, table.canonical_value(k, v)) for k, v in normalize_tags(tags).tags)


def _findings(path: Path, ids: dict[str, str] | None = None) -> Counter[tuple[str, str]]:
    back = {new: old for old, new in (ids or {}).items()}
    return Counter((f.code, back.get(f.element or "", f.element or "")) for f in validate_path(path).findings)


@pytest.mark.josm
def test_every_fix_offered_is_pressed(pressed: list[Pressed]) -> None:
    groups = {(p.source.name, p.code) for p in pressed}
    assert {("every_fix.osm", code) for code in ("KEY_ALIAS", "KEY_DEPRECATED", "VALUE_ALIAS")} <= groups
    assert ("alias_key.osm", "KEY_ALIAS") in groups
    if (REAL_DATA / "AP_MAP.osm").is_file():
        assert ("AP_MAP.osm", "KEY_DEPRECATED") in groups
    for p in pressed:
        assert p.fixed == p.found > 0, (p.source.name, p.code, p.found, p.fixed)


@pytest.mark.josm
def test_a_fix_removes_its_findings_and_adds_none(pressed: list[Pressed]) -> None:
    for p in pressed:
        before, after = _findings(p.source), _findings(p.output, p.ids)
        assert not after - before, (p.source.name, p.code, sorted(after - before)[:5])
        gone = sum(n for (code, _), n in (before - after).items() if code == p.code)
        assert gone == p.fixed, (p.source.name, p.code, gone, p.fixed)
        assert not [f for f in after if f[0] == p.code], (p.source.name, p.code)


@pytest.mark.josm
def test_a_fix_loses_no_reading_tag_or_coordinate(pressed: list[Pressed]) -> None:
    for p in pressed:
        before, after = read_osm(p.source), read_osm(p.output)
        fixed = {el.ref: el for el in after.elements()}
        for el in before.elements():
            new = fixed[p.ids[el.ref]]
            assert _canonical(new.tags) == _canonical(el.tags), (p.source.name, p.code, el.ref)
            if el.kind == "node":
                assert float(new.attrs["lat"]) == pytest.approx(float(el.attrs["lat"]), abs=1e-9)
                assert float(new.attrs["lon"]) == pytest.approx(float(el.attrs["lon"]), abs=1e-9)
            elif el.kind == "way":
                assert [p.ids[f"node/{r}"] for r in el.refs] == [f"node/{r}" for r in new.refs], (p.source.name, el.ref)
        assert len(fixed) == len(list(before.elements()))


@pytest.mark.josm
def test_the_every_fix_map_ends_canonical(pressed: list[Pressed]) -> None:
    # Pressing each group's Fix in turn leaves what osmag-tool normalize writes.
    by_code = {p.code: p for p in pressed if p.source.name == "every_fix.osm"}
    fp = next(el for el in read_osm(by_code["KEY_ALIAS"].output).elements("node")
              if el.get("osmAG:WiFi:Fingerprint:Floor") and el.get("osmAG:WiFi:Yaw"))
    assert fp.get("osmAG:WiFi:BSSID:104") == MAC.format(104) and fp.get("osmAG:WiFi:RSSI:104") == "-74"
    assert [k for k, _ in fp.tags if k.startswith("osmAG:WIFI:")] == []
