"""Build small osmAG maps in local metres for tests (nodes shared by position)."""

from __future__ import annotations

from pathlib import Path

from osmag_wifi_spec.io.osm_xml import OsmDocument, OsmElement
from osmag_wifi_spec.model.frame import LocalFrame

Point = tuple[float, float]
FRAME = LocalFrame(31.0, 121.0)


class MapKit:
    def __init__(self, *, root: bool = True) -> None:
        self.doc = OsmDocument.new()
        self._nodes: dict[Point, OsmElement] = {}
        if root:
            self.node((0.0, 0.0), [("name", "root")], shared=False)

    def node(self, p: Point, tags: list[tuple[str, str]] | None = None, *, shared: bool = True) -> OsmElement:
        if shared and not tags and p in self._nodes:
            return self._nodes[p]
        lat, lon = FRAME.to_latlon(*p)
        el = self.doc.add("node", tags or [], lat=float(lat), lon=float(lon))
        if shared and not tags:
            self._nodes[p] = el
        return el

    def way(self, points: list[Point], tags: list[tuple[str, str]]) -> OsmElement:
        return self.doc.add("way", tags, refs=[self.node(p).id for p in points])

    def area(self, name: str, corners: list[Point], *, level: int | str = 1, area_type: str = "room",
             parent: str | None = None, extra: list[tuple[str, str]] = ()) -> OsmElement:
        tags = [("level", str(level)), ("name", name), ("osmAG:areaType", area_type), ("osmAG:type", "area")]
        if parent:
            tags.append(("osmAG:parent", parent))
        return self.way([*corners, corners[0]], tags + list(extra))

    def passage(self, name: str, a: Point, b: Point, frm: str, to: str, *, level: int = 1) -> OsmElement:
        return self.way([a, b], [("level", str(level)), ("name", name), ("osmAG:from", frm),
                                 ("osmAG:to", to), ("osmAG:type", "passage")])

    def fingerprint(self, p: Point, level: int, readings: list[tuple[str, str, str]],
                    extra: list[tuple[str, str]] = ()) -> OsmElement:
        tags = [("osmAG:node:type", "fingerprint"), ("osmAG:WiFi:Fingerprint:Floor", str(level))]
        for i, (b, r, f) in enumerate(readings, 1):
            tags += [(f"osmAG:WiFi:BSSID:{i}", b), (f"osmAG:WiFi:RSSI:{i}", r), (f"osmAG:WiFi:Freq:{i}", f)]
        return self.node(p, tags + list(extra), shared=False)

    def ap(self, p: Point, level: int, bssids: dict[str, list[str]], extra: list[tuple[str, str]] = ()) -> OsmElement:
        tags = [("osmAG:node:type", "AP"), ("osmAG:WiFi:AP:level", str(level))]
        for band, macs in bssids.items():
            tags += [(f"osmAG:WiFi:BSSID:{band}:{k}", m) for k, m in enumerate(macs)]
        return self.node(p, tags + list(extra), shared=False)

    def write(self, path: Path) -> Path:
        self.doc.write(path, overwrite=True)
        return path


def two_rooms(kit: MapKit | None = None, *, level: int = 1) -> MapKit:
    """A 10 m x 5 m floor with rooms A (west) and B (east) and a door between them."""
    kit = kit or MapKit()
    f = f"F{level}"
    kit.area(f, [(0, 0), (5, 0), (10, 0), (10, 5), (5, 5), (0, 5)], level=level, area_type="structure")
    kit.area(f"A{level}", [(0, 0), (5, 0), (5, 2), (5, 3), (5, 5), (0, 5)], level=level, parent=f)
    kit.area(f"B{level}", [(5, 0), (10, 0), (10, 5), (5, 5), (5, 3), (5, 2)], level=level, parent=f)
    kit.passage(f"D{level}", (5, 2), (5, 3), f"A{level}", f"B{level}", level=level)
    return kit


def two_buildings(kit: MapKit | None = None) -> MapKit:
    """Two buildings 40 m x 20 m, 8 m apart, of 4 x 2 rooms (10 m square, a door to the next in a row), 4 APs each.

    A link from one building to the other leaves through an outline wall and enters through another.
    """
    kit = kit or MapKit()
    macs = iter(f"02:00:00:00:{i:02x}:01" for i in range(1, 99))
    for b, x0 in (("W", 0.0), ("E", 48.0)):
        for r in range(4):
            for q in range(2):
                a, c, y0 = x0 + 10 * r, x0 + 10 * (r + 1), 10.0 * q
                kit.area(f"{b}{r}{q}", [(a, y0), (c, y0), (c, y0 + 4), (c, y0 + 5), (c, y0 + 10), (a, y0 + 10),
                                        (a, y0 + 5), (a, y0 + 4)])
        for r in range(3):
            for q in range(2):
                c = x0 + 10 * (r + 1)
                kit.passage(f"{b}d{r}{q}", (c, 10.0 * q + 4), (c, 10.0 * q + 5), f"{b}{r}{q}", f"{b}{r + 1}{q}")
        for x, y in ((5, 5), (15, 15), (25, 5), (35, 15)):
            kit.ap((x0 + x, y), 1, {"5G": [next(macs)], "2G4": [next(macs)]})
    return kit
