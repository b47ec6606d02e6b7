"""Positions for the WiFi nodes we write that no other node of the map holds.

JOSM's validator reports two nodes at one position, to OSM's precision of
1e-7 degrees (about a centimetre), as "Nodes at same position", and a
mapper who merges them (JOSM's Merge Nodes) makes the WiFi node a corner of
the wall.  It happens: the AP search keeps an AP inside the mapped areas by
moving it onto their outline, which can be a corner (3 of the 61 APs placed
on the published survey landed on one), and a survey pose can be a door's
node.

:class:`NodePlacer` knows the position of every node of a document, in the
cells of OSM's precision that JOSM compares, and gives a node that would
share one a position :data:`NUDGE_M` (5 cm) away instead: the first of
:data:`DIRECTIONS` directions, counter-clockwise from east, whose point is
free and lies inside the mapped areas of the node's level; when no direction
is inside, the first free one.  Should every point of that circle be taken,
the next circle is 5 cm further out.  The same input always gives the same
position.  5 cm is below anything WiFi can tell (an AP's estimate is good to
metres) and five cells of OSM's precision clear of the taken one.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt
import shapely

from osmag_wifi_spec.io.osm_xml import OsmDocument, OsmElement, format_coordinate
from osmag_wifi_spec.model.frame import LocalFrame

if TYPE_CHECKING:
    from osmag_wifi_spec.model.osmag import OsmAgMap

#: OSM's coordinate precision (degrees): JOSM rounds to it when it compares node positions.
OSM_PRECISION_DEG = 1e-7
#: How far a node is moved off a position another node holds (m).
NUDGE_M = 0.05
#: Directions tried on each circle, counter-clockwise from east.
DIRECTIONS = 16
#: Circles tried, each NUDGE_M further out, before the position is kept as it is.
CIRCLES = 8

Cell = tuple[int, int]
FloatArray = npt.NDArray[np.float64]


def osm_cell(lat: float | str, lon: float | str) -> Cell | None:
    """The cell of OSM's precision a position falls in, as JOSM rounds it; None for no position.

    Floats are taken as they will be written (:func:`format_coordinate`).

    Examples
    --------
    >>> osm_cell("31.17947960453", "121.59139728492") == osm_cell(31.1794796045, 121.5913972849)
    True
    >>> osm_cell("nan", "121.0") is None
    True
    """
    try:
        a = float(lat if isinstance(lat, str) else format_coordinate(lat))
        b = float(lon if isinstance(lon, str) else format_coordinate(lon))
    except ValueError:
        return None
    if not (math.isfinite(a) and math.isfinite(b)):
        return None
    # Java's Math.round (half up), as JOSM's LatLon.roundToOsmPrecision.
    return math.floor(a / OSM_PRECISION_DEG + 0.5), math.floor(b / OSM_PRECISION_DEG + 0.5)


class NodePlacer:
    """Hands out node positions that no node of ``doc`` holds (see the module docstring).

    Every position handed out is taken from then on, so new nodes never share
    one with each other either.  Deleted nodes hold no position.

    Parameters
    ----------
    doc
        The document the nodes go into.
    frame
        Its local metric frame (x east, y north from the root node).
    areas
        The mapped areas of a level (one geometry), or None; a nudged node
        stays inside them where it can.
    """

    def __init__(self, doc: OsmDocument, frame: LocalFrame,
                 areas: Callable[[int], shapely.Geometry | None] | None = None) -> None:
        self.frame = frame
        self._areas = areas or (lambda _level: None)
        self._taken: Counter[Cell] = Counter()
        for node in doc.elements("node"):
            if not node.is_deleted:
                self._take(node.attrs.get("lat", ""), node.attrs.get("lon", ""))
        #: Positions moved off a taken one so far.
        self.nudged = 0

    @classmethod
    def for_map(cls, m: OsmAgMap) -> NodePlacer:
        """A placer for ``m``'s document that keeps nudged nodes inside the areas of their level."""
        footprints: dict[int, shapely.Geometry | None] = {}

        def areas(level: int) -> shapely.Geometry | None:
            if level not in footprints:  # only levels where a node needs nudging
                polys = [a.valid_polygon for a in m.areas_on(level) if a.valid_polygon is not None]
                footprints[level] = shapely.union_all(polys) if polys else None
            return footprints[level]

        return cls(m.document, m.require_frame(), areas)

    def is_free(self, lat: float | str, lon: float | str) -> bool:
        """Whether no node holds the position (to OSM's precision)."""
        cell = osm_cell(lat, lon)
        return cell is None or self._taken[cell] == 0

    def release(self, node: OsmElement) -> None:
        """Give up the position ``node`` holds, before it moves."""
        cell = osm_cell(node.attrs.get("lat", ""), node.attrs.get("lon", ""))
        if cell is not None and self._taken[cell] > 0:
            self._taken[cell] -= 1

    def place(self, x: float, y: float, level: int | None = None) -> tuple[float, float]:
        """Latitude and longitude for a node at local (x, y) on ``level``, nudged if taken; now taken."""
        lat, lon = self.frame.to_latlon(x, y)
        return self._free(float(lat), float(lon), x, y, level)

    def place_all(self, x: FloatArray, y: FloatArray, levels: npt.NDArray[np.int64]) -> tuple[FloatArray, FloatArray]:
        """:meth:`place` for many nodes at once, in order (one projection for all)."""
        lat, lon = self.frame.to_latlon(x, y)
        lat, lon = np.array(lat, dtype=float), np.array(lon, dtype=float)
        for i in range(len(lat)):
            lat[i], lon[i] = self._free(float(lat[i]), float(lon[i]), float(x[i]), float(y[i]), int(levels[i]))
        return lat, lon

    def keep(self, lat: str, lon: str, level: int | None = None) -> tuple[str, str] | tuple[float, float]:
        """A position as written in another file: kept as it is when free, else nudged; now taken."""
        if self.is_free(lat, lon):
            self._take(lat, lon)
            return lat, lon
        x, y = self.frame.to_xy(float(lat), float(lon))
        return self._free(float(lat), float(lon), float(x), float(y), level)

    def _take(self, lat: float | str, lon: float | str) -> None:
        cell = osm_cell(lat, lon)
        if cell is not None:
            self._taken[cell] += 1

    def _free(self, lat: float, lon: float, x: float, y: float, level: int | None) -> tuple[float, float]:
        if self.is_free(lat, lon):
            self._take(lat, lon)
            return lat, lon
        areas = self._areas(level) if level is not None else None
        angles = np.arange(DIRECTIONS) * (2.0 * math.pi / DIRECTIONS)
        for circle in range(1, CIRCLES + 1):
            r = circle * NUDGE_M
            cx, cy = x + r * np.cos(angles), y + r * np.sin(angles)
            clat, clon = self.frame.to_latlon(cx, cy)
            free = [j for j in range(DIRECTIONS) if self.is_free(float(clat[j]), float(clon[j]))]
            if not free:
                continue
            inside = shapely.contains_xy(areas, cx[free], cy[free]) if areas is not None else np.zeros(len(free), bool)
            j = free[int(np.argmax(inside))]  # the first inside, else the first free
            self.nudged += 1
            self._take(float(clat[j]), float(clon[j]))
            return float(clat[j]), float(clon[j])
        self._take(lat, lon)  # every point around is taken: a cluster no survey makes
        return lat, lon
