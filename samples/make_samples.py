"""Generate the synthetic sample building and the defective variants of it.

    python samples/make_samples.py [DIR]    # rewrites samples/*.osm (or writes to DIR)

The building is small and made up: two levels of a 40 m x 14 m block with a
corridor, seven rooms and a stairwell per level, doors as passages, a stair
passage between the levels, three access points and fingerprints along the
corridor and in the rooms.  Readings come from a log-distance model with
walls and a floor, plus seeded noise, so every run writes the same bytes.

``samples/scan.json`` is a scan of three samples taken at SCAN_SPOT (level 1,
x 26 m, y 10.5 m in the map's frame, 3 m from the root).  ``samples/invalid/``
holds copies with exactly one defect each;
``samples/invalid/EXPECTED.json`` names the finding each must produce.
"""

from __future__ import annotations

import json
import math
import random
import sys
from collections.abc import Callable
from pathlib import Path

from osmag_wifi_spec.io.osm_reader import parse_osm_bytes
from osmag_wifi_spec.io.osm_xml import OsmDocument, OsmElement
from osmag_wifi_spec.model.frame import LocalFrame
from osmag_wifi_spec.validators.findings import RULES

HERE = Path(__file__).resolve().parent
ORIGIN = LocalFrame(31.1750, 121.5950)
#: The root node stands 3 m south-west of the building's corner.
ROOT_OFFSET = (3.0, 3.0)
LEVELS = (1, 2)
STOREY_M = 3.0
SEED = 20250601

# Generating model (also stored on the root node, labelled synthetic).
RSSI0, N_EXP, WALL_DB, FLOOR_DB, SIGMA_DB, CUTOFF_DBM = -30.0, 2.5, 5.0, 15.0, 2.0, -92.0
#: The 2.4 GHz radios send 6 dB weaker than the 5 GHz ones.
BAND_2G4_DB = -6.0
#: Where samples/scan.json was taken: level 1, in the corridor in front of room R3 (building metres).
SCAN_SPOT = (1, 23.0, 7.5)

Point = tuple[float, float]

# Rooms south (y 0..5.5) and north (y 8.5..14) of the corridor (y 5.5..8.5).
SOUTH = [("R1", 0, 10, 5.0), ("R2", 10, 20, 15.0), ("R3", 20, 30, 25.0), ("R4", 30, 40, 35.0)]
NORTH = [("R5", 0, 12, 6.0), ("R6", 12, 24, 18.0), ("R7", 24, 34, 29.0)]
STAIRS_X = (34.0, 40.0)
STAIRS_DOOR_X = 37.0
DOOR_HALF = 0.5
Y_S, Y_N, TOP = 5.5, 8.5, 14.0

# (level, x, y, 5 GHz channel, 2.4 GHz channel, MAC prefix); locally administered MACs.
APS = [
    (1, 8.0, 7.2, 36, 1, "02:5a:00:00:01"),
    (1, 24.0, 3.0, 149, 6, "02:5a:00:00:02"),
    (2, 31.0, 7.2, 44, 11, "02:5a:00:00:03"),
]


class Builder:
    """Adds nodes once per position and ways through them, in local metres."""

    def __init__(self) -> None:
        self.doc = OsmDocument.new()
        self.nodes: dict[Point, OsmElement] = {}

    def node(self, p: Point, tags: list[tuple[str, str]] | None = None) -> OsmElement:
        if tags is None and p in self.nodes:
            return self.nodes[p]
        lat, lon = ORIGIN.to_latlon(p[0] + ROOT_OFFSET[0], p[1] + ROOT_OFFSET[1])
        el = self.doc.add("node", tags or [], lat=float(lat), lon=float(lon))
        if tags is None:
            self.nodes[p] = el
        return el

    def way(self, points: list[Point], tags: list[tuple[str, str]]) -> OsmElement:
        ids = [self.node(p).id for p in points]
        return self.doc.add("way", sorted(tags), refs=ids)


def ring(corners: list[Point], extra: list[Point]) -> list[Point]:
    """Closed ring through ``corners`` with ``extra`` points inserted on its edges."""
    out: list[Point] = []
    extra = list(dict.fromkeys(extra))
    for a, b in zip(corners, corners[1:] + corners[:1], strict=True):
        out.append(a)
        on_edge = [p for p in extra if _on_segment(p, a, b) and p not in (a, b)]
        on_edge.sort(key=lambda p: math.dist(a, p))
        out += on_edge
    return out + out[:1]


def _on_segment(p: Point, a: Point, b: Point) -> bool:
    cross = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
    within = min(a[0], b[0]) <= p[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= p[1] <= max(a[1], b[1])
    return abs(cross) < 1e-9 and within


def doors() -> list[tuple[str, float, float]]:
    """(room, door x, wall y) of every door onto the corridor."""
    out = [(name, x, Y_S) for name, _, _, x in SOUTH]
    out += [(name, x, Y_N) for name, _, _, x in NORTH]
    out.append(("ST", STAIRS_DOOR_X, Y_N))
    return out


def walls() -> list[tuple[Point, Point]]:
    """Wall segments of one level (doors cut out), for the sample's readings."""
    segs: list[tuple[Point, Point]] = []
    xs_south = [0.0] + [r[2] for r in SOUTH]
    xs_north = [0.0] + [r[2] for r in NORTH] + [STAIRS_X[1]]
    for xs, (y0, y1) in ((xs_south, (0.0, Y_S)), (xs_north, (Y_N, TOP))):
        for x in xs:
            segs.append(((x, y0), (x, y1)))
    for y, door_xs in ((Y_S, [x for _, _, _, x in SOUTH]), (Y_N, [x for _, _, _, x in NORTH] + [STAIRS_DOOR_X])):
        cuts = sorted(door_xs)
        x = 0.0
        for dx in cuts:
            segs.append(((x, y), (dx - DOOR_HALF, y)))
            x = dx + DOOR_HALF
        segs.append(((x, y), (40.0, y)))
    segs += [((0.0, 0.0), (40.0, 0.0)), ((0.0, TOP), (40.0, TOP))]
    return segs


def _crosses(p: Point, q: Point, a: Point, b: Point) -> bool:
    def orient(u: Point, v: Point, w: Point) -> float:
        return (v[0] - u[0]) * (w[1] - u[1]) - (v[1] - u[1]) * (w[0] - u[0])

    d1, d2 = orient(a, b, p), orient(a, b, q)
    d3, d4 = orient(p, q, a), orient(p, q, b)
    return d1 * d2 < 0 and d3 * d4 < 0


def build() -> OsmDocument:
    b = Builder()
    b.node((-ROOT_OFFSET[0], -ROOT_OFFSET[1]), [
        ("name", "root"),
        ("osmAG:WiFi:model:2G4:RSSI0", f"{RSSI0 + BAND_2G4_DB:g}"),
        ("osmAG:WiFi:model:RSSI0", f"{RSSI0:g}"),
        ("osmAG:WiFi:model:floor_loss", f"{FLOOR_DB:g}"),
        ("osmAG:WiFi:model:method", "synthetic (the values that generated this sample)"),
        ("osmAG:WiFi:model:n", f"{N_EXP:g}"),
        ("osmAG:WiFi:model:sigma", f"{SIGMA_DB:g}"),
        ("osmAG:WiFi:model:wall_loss", f"{WALL_DB:g}"),
        ("osmAG:WiFi:spec_version", "1.0"),
    ])
    door_pts = [(x + s, y) for _, x, y in doors() for s in (-DOOR_HALF, DOOR_HALF)]
    room_corners = [(x0, y) for _, x0, x1, _ in SOUTH for y in (0.0, Y_S)] + [
        (x1, y) for _, x0, x1, _ in SOUTH for y in (0.0, Y_S)
    ]
    room_corners += [(x, y) for _, x0, x1, _ in NORTH for x in (x0, x1) for y in (Y_N, TOP)]
    room_corners += [(x, y) for x in STAIRS_X for y in (Y_N, TOP)]
    for level in LEVELS:
        f = f"B-F{level}"
        common = [("indoor", "room"), ("level", str(level)), ("osmAG:type", "area")]
        outline = ring([(0.0, 0.0), (40.0, 0.0), (40.0, TOP), (0.0, TOP)],
                       [p for p in room_corners if p[0] in (0.0, 40.0) or p[1] in (0.0, TOP)]
                       + [(0.0, Y_S), (0.0, Y_N), (40.0, Y_S), (40.0, Y_N)])
        b.way(outline, [("height", f"{STOREY_M:g}"), ("indoor", "area"), ("level", str(level)),
                        ("name", f), ("osmAG:areaType", "structure"), ("osmAG:type", "area")])
        cor_extra = door_pts + [(x, Y_S) for _, _, x1, _ in SOUTH for x in (x1,)] + [
            (x, Y_N) for _, x0, x1, _ in NORTH for x in (x0, x1)] + [(STAIRS_X[0], Y_N)]
        b.way(ring([(0.0, Y_S), (40.0, Y_S), (40.0, Y_N), (0.0, Y_N)], cor_extra),
              [*common, ("name", f"{f}-COR"), ("osmAG:areaType", "corridor"), ("osmAG:parent", f)])
        for name, x0, x1, _dx in SOUTH:
            corners = [(x0, 0.0), (x1, 0.0), (x1, Y_S), (x0, Y_S)]
            b.way(ring(corners, door_pts), [*common, ("name", f"{f}-{name}"),
                                            ("osmAG:areaType", "room"), ("osmAG:parent", f)])
        for name, x0, x1, _dx in NORTH:
            corners = [(x0, Y_N), (x1, Y_N), (x1, TOP), (x0, TOP)]
            b.way(ring(corners, door_pts), [*common, ("name", f"{f}-{name}"),
                                            ("osmAG:areaType", "room"), ("osmAG:parent", f)])
        stairs = [(STAIRS_X[0], Y_N), (STAIRS_X[1], Y_N), (STAIRS_X[1], TOP), (STAIRS_X[0], TOP)]
        b.way(ring(stairs, door_pts), [*common, ("name", "B-ST-1"),
                                       ("osmAG:areaType", "stairs"), ("osmAG:parent", f)])
        for n, (room, x, y) in enumerate(doors(), 1):
            area = "B-ST-1" if room == "ST" else f"{f}-{room}"
            b.way([(x - DOOR_HALF, y), (x + DOOR_HALF, y)], [
                ("level", str(level)), ("name", f"{f}-D{n}"), ("osmAG:from", area),
                ("osmAG:to", f"{f}-COR"), ("osmAG:type", "passage")])
    # The stair flight: a passage inside the stairwell, from level 1 up to level 2.
    b.way([(36.5, 11.5), (37.5, 11.5)], [
        ("level", "2"), ("name", "B-ST-1-up"), ("osmAG:from", "B-ST-1"),
        ("osmAG:to", "B-ST-1"), ("osmAG:type", "passage")])
    add_wifi(b)
    return b.doc


def radios() -> list[tuple[int, float, float, int, str]]:
    """(level, x, y, channel centre MHz, BSSID) of every radio interface."""
    out = []
    for level, x, y, ch5, ch24, prefix in APS:
        out += [(level, x, y, 5000 + 5 * ch5, f"{prefix}:{0x10 + i:02x}") for i in range(3)]
        out += [(level, x, y, 2407 + 5 * ch24, f"{prefix}:{0x20 + i:02x}") for i in range(2)]
    return out


def readings_at(x: float, y: float, level: int, rng: random.Random) -> list[tuple[str, float, int]]:
    """What a receiver 1 m above the floor hears at (x, y) on ``level``: the model plus noise."""
    segs = walls()
    out = []
    for ap_level, ax, ay, freq, mac in radios():
        d = math.sqrt((x - ax) ** 2 + (y - ay) ** 2 + ((ap_level - level) * STOREY_M + 2.8 - 1.0) ** 2)
        n_walls = sum(_crosses((x, y), (ax, ay), a, c) for a, c in segs)
        band_offset = BAND_2G4_DB if freq < 3000 else 0.0
        rssi = (RSSI0 + band_offset - 10 * N_EXP * math.log10(max(d, 1.0)) - WALL_DB * n_walls
                - FLOOR_DB * abs(ap_level - level) + rng.gauss(0.0, SIGMA_DB))
        if rssi >= CUTOFF_DBM:
            out.append((mac, round(rssi * 2) / 2, freq))
    return out


def add_wifi(b: Builder) -> None:
    rng = random.Random(SEED)
    for level, x, y, _ch5, _ch24, prefix in APS:
        lists = {"5G": [f"{prefix}:{0x10 + i:02x}" for i in range(3)],
                 "2G4": [f"{prefix}:{0x20 + i:02x}" for i in range(2)]}
        tags = [("osmAG:WiFi:AP:height", "2.8"), ("osmAG:WiFi:AP:level", str(level)),
                ("osmAG:WiFi:AP:source", "surveyed"), ("osmAG:node:type", "AP")]
        tags += [(f"osmAG:WiFi:BSSID:{band}:{k}", mac) for band, macs in lists.items()
                 for k, mac in enumerate(macs)]
        b.node((x, y), sorted(tags))
    spots = [(x, 7.0) for x in (2.0, 6.0, 10.0, 14.0, 18.0, 22.0, 26.0, 30.0, 34.0, 38.0)]
    spots += [(dx, 2.5) for _, _, _, dx in SOUTH] + [(dx, 11.0) for _, _, _, dx in NORTH]
    t0 = 1_760_000_000_000_000_000
    for level in LEVELS:
        for n, (x0, y) in enumerate(spots):
            x = x0 + 0.5 * (level - 1)  # the survey of level 2 took other spots
            readings = readings_at(x, y, level, rng)
            tags = [("osmAG:WiFi:Fingerprint:Floor", str(level)), ("osmAG:node:type", "fingerprint"),
                    ("osmAG:WiFi:Yaw", "0.0"), ("time_start_ns", str(t0 + (level * 100 + n) * 5_000_000_000))]
            for i, (mac, rssi, freq) in enumerate(readings, 1):
                tags += [(f"osmAG:WiFi:BSSID:{i}", mac), (f"osmAG:WiFi:RSSI:{i}", f"{rssi:.1f}"),
                         (f"osmAG:WiFi:Freq:{i}", str(freq))]
            b.node((x, y), sorted(tags))


# -- defective copies ------------------------------------------------------------


def _first(doc: OsmDocument, pred: Callable[[OsmElement], bool]) -> OsmElement:
    return next(e for e in doc.elements() if pred(e))


def _area(name: str) -> Callable[[OsmElement], bool]:
    return lambda e: e.kind == "way" and e.get("name") == name


def _wifi(kind: str) -> Callable[[OsmElement], bool]:
    return lambda e: e.get("osmAG:node:type") == kind


def _set(doc: OsmDocument, pred: Callable[[OsmElement], bool], key: str, value: str) -> None:
    _first(doc, pred).set_tag(key, value)


def _unclose(doc: OsmDocument) -> None:
    w = _first(doc, _area("B-F1-R1"))
    w.refs = w.refs[:-1]
    w.mark_modified()


def _drop_node(doc: OsmDocument) -> None:
    w = _first(doc, _area("B-F1-R2"))
    doc.remove(doc.nodes[int(w.refs[1])])


def _three_node_passage(doc: OsmDocument) -> None:
    w = _first(doc, lambda e: e.get("name") == "B-F1-D1")
    w.refs = [*w.refs, w.refs[0]]
    w.mark_modified()


def _self_intersect(doc: OsmDocument) -> None:
    w = _first(doc, _area("B-F1-R3"))
    refs = w.refs
    refs[1], refs[2] = refs[2], refs[1]
    w.mark_modified()


def _duplicate_way(doc: OsmDocument) -> None:
    w = _first(doc, _area("B-F1-R4"))
    doc.add("way", w.tags, refs=w.refs)


def _child_outside(doc: OsmDocument) -> None:
    # Room R5 moved 57 m east, onto copies of its nodes: it leaves its building.
    w = _first(doc, _area("B-F1-R5"))
    for ref in w.refs[:-1]:
        n = doc.nodes[int(ref)]
        copy = doc.add("node", lat=n.attrs["lat"], lon=str(float(n.attrs["lon"]) + 0.0006))
        w.refs = [str(copy.id) if r == ref else r for r in w.refs]
    w.mark_modified()


def _overlap(doc: OsmDocument) -> None:
    # A second room over half of R6 and half of R5, same parent.
    w = _first(doc, _area("B-F1-R6"))
    refs = []
    for ref in w.refs[:-1]:
        n = doc.nodes[int(ref)]
        refs.append(str(doc.add("node", lat=n.attrs["lat"], lon=str(float(n.attrs["lon"]) - 0.00006)).id))
    tags = [(k, "B-F1-R6b" if k == "name" else v) for k, v in w.tags]
    doc.add("way", tags, refs=[*refs, refs[0]])


def _off_wall(doc: OsmDocument) -> None:
    w = _first(doc, lambda e: e.get("name") == "B-F1-D2")
    root = _first(doc, lambda e: e.get("name") == "root")
    far = doc.add("node", lat=str(float(root.attrs["lat"]) + 0.00004), lon=root.attrs["lon"])
    w.refs = [w.refs[0], str(far.id)]
    w.mark_modified()


def _bad_rssi(doc: OsmDocument) -> None:
    fp = _first(doc, _wifi("fingerprint"))
    fp.set_tag("osmAG:WiFi:RSSI:1", "12.5")


def _incomplete(doc: OsmDocument) -> None:
    fp = _first(doc, _wifi("fingerprint"))
    fp.remove_tag("osmAG:WiFi:Freq:2")


def _bssid_on_two_aps(doc: OsmDocument) -> None:
    aps = [e for e in doc.elements() if e.get("osmAG:node:type") == "AP"]
    aps[1].set_tag("osmAG:WiFi:BSSID:5G:0", aps[0].get("osmAG:WiFi:BSSID:5G:0") or "")


def _outside(doc: OsmDocument) -> None:
    fp = _first(doc, _wifi("fingerprint"))
    fp.set_position(float(fp.attrs["lat"]) - 0.0003, float(fp.attrs["lon"]))


def _ap_outside(doc: OsmDocument) -> None:
    ap = _first(doc, _wifi("AP"))
    ap.set_position(float(ap.attrs["lat"]) - 0.0003, float(ap.attrs["lon"]))  # about 33 m south, off the building


def _stairs_one_level(doc: OsmDocument) -> None:
    # The stairwell's upper floor tagged as a room: the flight leads into no stairwell.
    _set(doc, lambda e: e.get("name") == "B-ST-1" and e.get("level") == "2", "osmAG:areaType", "room")


def _alias(doc: OsmDocument) -> None:
    w = _first(doc, _area("B-F2-R1"))
    value = w.get("osmAG:areaType") or "room"
    w.replace_tags([("osmAG:areatype" if k == "osmAG:areaType" else k, value if k == "osmAG:areaType" else v)
                    for k, v in w.tags])


def _long_tag(doc: OsmDocument) -> None:
    # set_tag refuses what JOSM would refuse, so write the tag list directly.
    w = _first(doc, _area("B-F1-R5"))
    w.tags.append(("note", "x" * 300))
    w.mark_modified()


def _two_roots(doc: OsmDocument) -> None:
    root = _first(doc, lambda e: e.get("name") == "root")
    doc.add("node", [("name", "root")], lat=float(root.attrs["lat"]) + 0.0001, lon=root.attrs["lon"])


def _no_root(doc: OsmDocument) -> None:
    _first(doc, lambda e: e.get("name") == "root").remove_tag("name")


#: file -> (finding code it must produce, mutation)
DEFECTS: dict[str, tuple[str, Callable[[OsmDocument], None]]] = {
    "no_root.osm": ("ROOT_MISSING", _no_root),
    "two_roots.osm": ("ROOT_MULTIPLE", _two_roots),
    "unclosed_area.osm": ("AREA_NOT_CLOSED", _unclose),
    "self_intersecting_area.osm": ("AREA_SELF_INTERSECTS", _self_intersect),
    "level_not_integer.osm": ("LEVEL_NOT_INTEGER", lambda d: _set(d, _area("B-F1-R2"), "level", "1;2")),
    "unknown_area_type.osm": ("AREA_TYPE_UNKNOWN", lambda d: _set(d, _area("B-F1-R3"), "osmAG:areaType", "lobby")),
    "missing_parent.osm": ("PARENT_MISSING", lambda d: _set(d, _area("B-F1-R4"), "osmAG:parent", "B-F9")),
    "child_outside_parent.osm": ("PARENT_NOT_CONTAINING", _child_outside),
    "overlapping_siblings.osm": ("SIBLINGS_OVERLAP", _overlap),
    "passage_three_nodes.osm": ("PASSAGE_NODE_COUNT", _three_node_passage),
    "passage_unknown_area.osm": ("PASSAGE_AREA_MISSING",
                                 lambda d: _set(d, lambda e: e.get("name") == "B-F1-D3", "osmAG:from", "B-F1-R99")),
    "passage_off_wall.osm": ("PASSAGE_OFF_BOUNDARY", _off_wall),
    "passage_skips_levels.osm": ("PASSAGE_LEVEL_MISMATCH",
                                 lambda d: _set(d, lambda e: e.get("name") == "B-F2-D1", "osmAG:from", "B-F1-R1")),
    "missing_node.osm": ("NODE_MISSING", _drop_node),
    "duplicate_way.osm": ("WAY_DUPLICATE", _duplicate_way),
    "alias_key.osm": ("KEY_ALIAS", _alias),
    "tag_too_long.osm": ("TAG_TOO_LONG", _long_tag),
    "bad_bssid.osm": ("BSSID_INVALID", lambda d: _set(d, _wifi("fingerprint"), "osmAG:WiFi:BSSID:1", "02:5a:00:00:01")),
    "rssi_out_of_range.osm": ("RSSI_OUT_OF_RANGE", _bad_rssi),
    "freq_not_channel.osm": ("FREQ_NOT_CHANNEL", lambda d: _set(d, _wifi("fingerprint"), "osmAG:WiFi:Freq:1", "5181")),
    "incomplete_reading.osm": ("READING_INCOMPLETE", _incomplete),
    "bssid_on_two_aps.osm": ("BSSID_ON_SEVERAL_APS", _bssid_on_two_aps),
    "ap_unknown_level.osm": ("WIFI_LEVEL_UNKNOWN", lambda d: _set(d, _wifi("AP"), "osmAG:WiFi:AP:level", "7")),
    "wifi_level_mismatch.osm": ("WIFI_LEVEL_MISMATCH", lambda d: _set(d, _wifi("AP"), "level", "2")),
    "fingerprint_outside.osm": ("FINGERPRINT_OUTSIDE", _outside),
    "ap_outside_areas.osm": ("AP_OUTSIDE_AREAS", _ap_outside),
    "stairs_one_level.osm": ("VERTICAL_ONE_LEVEL", _stairs_one_level),
    "bad_model.osm": ("MODEL_INVALID",
                      lambda d: _set(d, lambda e: e.get("name") == "root", "osmAG:WiFi:model:n", "-2")),
    "unknown_wifi_type.osm": ("WIFI_TYPE_UNKNOWN", lambda d: _set(d, _wifi("AP"), "osmAG:node:type", "router")),
}

#: Files that cannot be read at all (exit code 2), with a word the error must contain.
UNREADABLE = {
    "malformed.osm": ("malformed XML", lambda text: text.replace("</osm>", "</osm")),
    "not_osm.osm": ("not an OSM file", lambda text: text.replace("<osm ", "<map ", 1).replace("</osm>", "</map>")),
}


def main(root: Path = HERE) -> None:
    """Write building.osm and invalid/ under ``root``."""
    doc = build()
    data = doc.to_bytes()
    (root / "building.osm").write_bytes(data)
    out = root / "invalid"
    out.mkdir(exist_ok=True)
    expected: dict[str, dict[str, str]] = {}
    for name, (code, mutate) in DEFECTS.items():
        copy = parse_osm_bytes(data)
        mutate(copy)
        (out / name).write_bytes(copy.to_bytes())
        expected[name] = {"code": code, "severity": RULES[code].severity.value}
    level, sx, sy = SCAN_SPOT
    rng = random.Random(SEED + 1)
    scans = [{"timestamp_ns": 1_760_000_600_000_000_000 + k * 1_000_000_000,
              "readings": [{"bssid": b, "rssi": r, "freq": f} for b, r, f in readings_at(sx, sy, level, rng)]}
             for k in range(3)]
    (root / "scan.json").write_text(json.dumps({"scans": scans}, indent=1) + "\n", encoding="utf-8")
    text = data.decode()
    for name, (words, corrupt) in UNREADABLE.items():
        (out / name).write_text(corrupt(text), encoding="utf-8")
        expected[name] = {"error": words}
    (out / "EXPECTED.json").write_text(json.dumps(expected, indent=2) + "\n", encoding="utf-8")
    print(f"wrote {root / 'building.osm'} and {len(expected)} files in {out}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else HERE)
