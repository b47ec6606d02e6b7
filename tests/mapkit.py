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
