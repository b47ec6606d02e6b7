"""The osmAG map model: root, levels, areas, passages and WiFi nodes.

Built from an :class:`~osmag_wifi_spec.io.osm_xml.OsmDocument` by
:meth:`OsmAgMap.from_document`.  Building never fails on a defective map:
what cannot be resolved (a missing parent, a node reference to nowhere, a
level that is not an integer) is kept as None next to the raw value, for
the validator to report.  Deleted objects (``action='delete'``) are left out.
"""

from __future__ import annotations

import logging
import math
import statistics
from collections import defaultdict
from dataclasses import dataclass, field
from functools import cached_property
from itertools import chain
from pathlib import Path
from typing import Any, Literal

import numpy as np
import numpy.typing as npt
import shapely

from osmag_wifi_spec.errors import OsmAgModelError, OsmAgParseError
from osmag_wifi_spec.io.osm_xml import MAX_WAY_NODES, OsmDocument, OsmElement, bulk_allocation
from osmag_wifi_spec.model.frame import LocalFrame, on_earth
from osmag_wifi_spec.model.wifi import (
    NODE_TYPE_KEY,
    AccessPoint,
    Fingerprint,
    parse_level,
    read_access_point,
    read_fingerprint,
)
from osmag_wifi_spec.spec.keys import key_table

log = logging.getLogger(__name__)

#: Storey height used where a level has no ``height`` tag (osmAG tools' default).
DEFAULT_STOREY_HEIGHT_M = 3.2
#: ``height`` tags above this are not storey heights and are ignored.
MAX_STOREY_HEIGHT_M = 100.0

#: How to fix an id used twice (JOSM cannot open the file to do it).
_DUPLICATES_HINT = ("in a text editor, give each copy but the first a new negative id below the file's smallest; "
                    "osmag-tool validate lists them")

AREA_TYPES = ("room", "corridor", "structure", "stairs", "elevator")
#: Area types whose passages may join adjacent levels.
VERTICAL_AREA_TYPES = ("stairs", "elevator")


@dataclass(frozen=True)
class Level:
    """One level (floor) of the map."""

    number: int
    #: Floor-to-floor height, metres.
    height_m: float
    #: Height of this level's floor above the lowest level's floor, metres.
    elevation_m: float
    #: Whether the height came from ``height`` tags (else the default).
    height_tagged: bool


@dataclass(eq=False)
class Area:
    """A closed way tagged ``osmAG:type=area``."""

    element: OsmElement
    name: str | None
    level: int | None
    #: Raw ``level`` value (for messages when it is not an integer).
    level_text: str | None
    area_type: str | None
    parent_ref: str | None
    node_ids: list[int]
    #: Local x, y of the ring's vertices (closing vertex dropped); NaN for missing nodes.
    xy: npt.NDArray[np.float64]
    missing_nodes: list[int] = field(default_factory=list)
    parent: Area | None = None
    children: list[Area] = field(default_factory=list)

    @property
    def id(self) -> int:
        """The way id."""
        return self.element.id

    @property
    def is_closed(self) -> bool:
        """First node equals last node, with another between (as JOSM counts a way closed)."""
        return len(self.node_ids) > 2 and self.node_ids[0] == self.node_ids[-1]

    @property
    def label(self) -> str:
        """Name (or way reference) for messages."""
        return self.name or self.element.ref

    @cached_property
    def polygon(self) -> shapely.Polygon | None:
        """The area as a shapely polygon in local metres, or None if degenerate."""
        if len(self.xy) < 3 or np.isnan(self.xy).any():
            return None
        return shapely.Polygon(self.xy)

    @cached_property
    def valid_polygon(self) -> shapely.Polygon | None:
        """The polygon when it is valid (closed, not self-intersecting), else None."""
        poly = self.polygon
        return poly if poly is not None and poly.is_valid else None


@dataclass(eq=False)
class Passage:
    """A 2-node way tagged ``osmAG:type=passage`` (a door or opening)."""

    element: OsmElement
    name: str | None
    level: int | None
    from_ref: str | None
    to_ref: str | None
    node_ids: list[int]
    xy: npt.NDArray[np.float64]
    missing_nodes: list[int] = field(default_factory=list)
    from_area: Area | None = None
    to_area: Area | None = None

    @property
    def id(self) -> int:
        """The way id."""
        return self.element.id


@dataclass(eq=False)
class OsmAgMap:
    """An osmAG map with its local metric frame.

    Attributes
    ----------
    document
        The document it was built from (edit it, then rebuild the map).
    roots
        Every node tagged ``name=root`` (a valid map has exactly one).
    frame
        The local frame at the root, or None without a root.
    """

    document: OsmDocument
    roots: list[OsmElement]
    frame: LocalFrame | None
    levels: dict[int, Level]
    areas: list[Area]
    passages: list[Passage]
    fingerprints: list[Fingerprint]
    access_points: list[AccessPoint]
    #: Ways that are neither areas nor passages (kept for the validator).
    other_ways: list[OsmElement]
    #: Node id -> row in :attr:`node_xy`.
    node_index: dict[int, int]
    node_xy: npt.NDArray[np.float64]
    #: Nodes with a tag osmAG:node:type of an unknown value.
    unknown_wifi_nodes: list[OsmElement] = field(default_factory=list)
    #: Localization results (osmAG:node:type=fix), as written by localize-scan --osm.
    fixes: list[OsmElement] = field(default_factory=list)
    #: Nodes (but the root) whose lat/lon is no position on Earth.  They are in no
    #: area's or passage's geometry (NaN there), nor in :attr:`fingerprints` or :attr:`access_points`.
    unplaced: list[OsmElement] = field(default_factory=list)
    #: The fingerprints among :attr:`unplaced` (x, y NaN), for edits that remove or replace fingerprints.
    unplaced_fingerprints: list[Fingerprint] = field(default_factory=list)
    #: The AP nodes among :attr:`unplaced` (x, y NaN), for edits that match APs by BSSID.
    unplaced_access_points: list[AccessPoint] = field(default_factory=list)

    @property
    def root(self) -> OsmElement | None:
        """The root node when there is exactly one."""
        return self.roots[0] if len(self.roots) == 1 else None

    @property
    def has_osmag_content(self) -> bool:
        """Whether the file holds anything of osmAG: a root node, areas, passages or WiFi nodes."""
        return bool(self.roots or self.areas or self.passages or self.fingerprints or self.access_points
                    or self.fixes)

    def require_osmag_content(self) -> None:
        """Raise the one-line error for a file that is OSM but not osmAG."""
        if not self.has_osmag_content:
            raise OsmAgParseError(
                "not an osmAG map: no root node, no osmAG:type ways and no WiFi nodes",
                path=self.document.path, line=1, column=1,
                hint="give an osmAG map (osmAG:type=area/passage ways)",
            )

    def require_frame(self) -> LocalFrame:
        """The local frame, or an error naming the missing (or a second) root node."""
        if len(self.roots) > 1:
            raise OsmAgModelError(
                f"the map has {len(self.roots)} nodes tagged name=root; its local frame needs exactly one",
                path=self.document.path, hint="delete all but one in JOSM (osmag-tool validate lists them)",
            )
        if self.frame is None and self.roots:
            r = self.roots[0]
            raise OsmAgModelError(
                f"the root node {r.ref} is at no position on Earth ({position_text(r)}), so the map has no "
                "local frame", path=self.document.path, line=r.line,
                hint="give it a lat within -90..90 and a lon within -180..180 in JOSM",
            )
        if self.frame is None:
            raise OsmAgModelError(
                "the map has no node tagged name=root, so it has no local frame",
                path=self.document.path, hint="add the root node (name=root) at the origin",
            )
        return self.frame

    def areas_on(self, level: int) -> list[Area]:
        """Areas of one level."""
        return [a for a in self.areas if a.level == level]

    @cached_property
    def areas_by_name(self) -> dict[str, list[Area]]:
        """Areas grouped by name (names repeat across levels, e.g. stairwells)."""
        out: dict[str, list[Area]] = defaultdict(list)
        for a in self.areas:
            if a.name is not None:
                out[a.name].append(a)
        return dict(out)

    def elevation(self, level: int) -> float:
        """Floor elevation of ``level`` above the lowest level (default storeys where unmapped)."""
        lv = self.levels.get(level)
        if lv is not None:
            return lv.elevation_m
        below = [n for n in self.levels if n < level]
        if not below:
            lo = min(self.levels, default=level)
            return (level - lo) * DEFAULT_STOREY_HEIGHT_M
        base = self.levels[max(below)]
        return base.elevation_m + base.height_m + (level - base.number - 1) * DEFAULT_STOREY_HEIGHT_M

    # -- building --------------------------------------------------------------

    @classmethod
    def from_document(cls, doc: OsmDocument, *, warn: bool = True) -> OsmAgMap:
        """Build the model of ``doc`` (never raises on map defects).

        With ``warn``, the defects a command works around are named in one log
        warning each (see :meth:`log_warnings`); the validator reports them instead.
        """
        with bulk_allocation():
            m = cls._build(doc)
        if warn:
            m.log_warnings()
        return m

    def log_warnings(self) -> None:
        """Log one line each for the nodes left out (:attr:`unplaced`), ways too long, and ids the file repeats."""
        if self.unplaced:
            log.warning("%s", self.unplaced_summary())
        if self.oversized:
            log.warning("%s", self.oversized_summary())
        if self.duplicates:
            log.warning("%s", self.duplicates_summary())
        if self.ids_out_of_range:
            log.warning("%s", self.ids_out_of_range_summary())

    @cached_property
    def oversized(self) -> list[OsmElement]:
        """Areas and passages with more than :data:`MAX_WAY_NODES` nodes, which get no geometry (WAY_TOO_MANY_NODES)."""
        ways: list[Area | Passage] = [*self.areas, *self.passages]
        return [w.element for w in ways if len(w.node_ids) > MAX_WAY_NODES]

    def oversized_summary(self) -> str:
        """One line naming the first ways left out for their length."""
        shown = "; ".join(f"{el.ref} at line {el.line} ({len(el.refs):,} nodes)" for el in self.oversized[:3])
        more = f" and {len(self.oversized) - 3} more" if len(self.oversized) > 3 else ""
        return (f"{self.document.path}: left out the geometry of {shown}{more}: a way may have at most "
                f"{MAX_WAY_NODES:,} nodes (the OSM API's limit; simplify or split it in JOSM)")

    @cached_property
    def ids_out_of_range(self) -> list[OsmElement]:
        """Objects whose id JOSM cannot read: 0, or beyond 64 bits (validate reports ID_OUT_OF_RANGE)."""
        return self.document.ids_out_of_range()

    def ids_out_of_range_summary(self) -> str:
        """One line naming the first objects whose id JOSM cannot read."""
        bad = self.ids_out_of_range
        shown = "; ".join(f"{el.ref} at line {el.line}" for el in bad[:3])
        more = f" and {len(bad) - 3} more" if len(bad) > 3 else ""
        return (f"{self.document.path}: {shown}{more}: an id of 0 or beyond 64 bits, which JOSM cannot read; "
                "a file written with it is refused too (in a text editor, give it a new negative id below the "
                "file's smallest; osmag-tool validate lists them)")

    @cached_property
    def duplicates(self) -> list[tuple[OsmElement, OsmElement]]:
        """Objects repeating an earlier one's kind and id, as (first, again) pairs (JOSM refuses such a file)."""
        return self.document.duplicates()

    def duplicates_summary(self) -> str:
        """One line naming the first repeated ids and their lines, and how to fix them."""
        return (f"{self.document.path}: {self._duplicates_text()}, which JOSM refuses; each copy is read as an "
                f"object of its own ({_DUPLICATES_HINT})")

    def require_unique_ids(self) -> None:
        """Raise the one-line error for a map whose ids repeat, before writing it back (JOSM would refuse it)."""
        if self.duplicates:
            raise OsmAgParseError(f"{self._duplicates_text()}, so JOSM would refuse the file written",
                                  path=self.document.path, line=self.duplicates[0][1].line, hint=_DUPLICATES_HINT)

    def _duplicates_text(self) -> str:
        n = len(self.duplicates)
        shown = "; ".join(f"{a.ref} is on line {a.line} and again on line {b.line}" for a, b in self.duplicates[:3])
        return shown + (f" ({n} ids used twice)" if n > 1 else "")

    def require_placed(self, kind: Literal["fingerprint", "AP"]) -> None:
        """Raise the one-line error for a map whose every ``kind`` node is at no position on Earth.

        Without it, a command would warn of the nodes left out and then say the
        map has none, which sends the user to look for another file.
        """
        placed, unplaced = ((self.fingerprints, self.unplaced_fingerprints) if kind == "fingerprint"
                            else (self.access_points, self.unplaced_access_points))
        if placed or not unplaced:
            return
        shown = "; ".join(f"{n.element.ref} at line {n.element.line}, {position_text(n.element)}"
                          for n in unplaced[:3])
        more = f" and {len(unplaced) - 3} more" if len(unplaced) > 3 else ""
        what = f"the only {kind} node was" if len(unplaced) == 1 else f"all {len(unplaced)} {kind} nodes were"
        raise OsmAgModelError(
            f"{what} left out, at no position on Earth: {shown}{more}", path=self.document.path,
            line=unplaced[0].element.line,
            hint="give each a lat within -90..90 and a lon within -180..180 in JOSM; osmag-tool validate lists them",
        )

    def unplaced_summary(self) -> str:
        """One line naming the nodes without a valid position and what that costs."""
        shown = "; ".join(f"{n.ref} at line {n.line} ({position_text(n)})" for n in self.unplaced[:3])
        more = f" and {len(self.unplaced) - 3} more" if len(self.unplaced) > 3 else ""
        return (f"{self.document.path}: left out {len(self.unplaced)} node(s) at no position on Earth, and the "
                f"areas and passages through them: {shown}{more} (fix them in JOSM; osmag-tool validate lists them)")

    @classmethod
    def _build(cls, doc: OsmDocument) -> OsmAgMap:
        nodes = [n for n in doc.elements("node") if not n.is_deleted]
        roots: list[OsmElement] = []
        typed: list[tuple[OsmElement, str]] = []
        for n in nodes:
            if n.tags:
                # A dict for the moment: n.get() would keep one of every fingerprint's hundreds of tags.
                tags = dict(n.tags)
                if tags.get("name") == "root":
                    roots.append(n)
                if (kind := tags.get(NODE_TYPE_KEY)) is not None:
                    typed.append((n, kind))
        node_index = {n.id: i for i, n in enumerate(nodes)}
        lat, lon = _coordinates(nodes)
        placed = on_earth(lat, lon)
        frame = None
        if roots:
            r = node_index[roots[0].id]
            try:
                frame = LocalFrame(float(lat[r]), float(lon[r]))
            except ValueError:
                frame = None  # not a position on Earth: the validator says so
        if frame is not None:
            x, y = frame.to_xy(lat, lon)
            # NaN, like a missing node: areas and passages through it get no geometry.
            x[~placed] = y[~placed] = np.nan
        else:
            x = y = np.full(len(nodes), np.nan)
        node_xy = np.column_stack([x, y]) if nodes else np.zeros((0, 2))
        unplaced = [nodes[i] for i in np.flatnonzero(~placed).tolist() if not (roots and nodes[i] is roots[0])]

        areas, passages, other = _read_ways(doc, node_index, node_xy)
        _resolve_parents(areas)
        _resolve_passages(passages, areas)
        levels = _levels(areas)

        fingerprints: list[Fingerprint] = []
        aps: list[AccessPoint] = []
        # Kept apart: a scan or an AP nowhere would make every result NaN.
        unplaced_fps: list[Fingerprint] = []
        unplaced_aps: list[AccessPoint] = []
        unknown: list[OsmElement] = []
        fixes: list[OsmElement] = []
        for n, kind in typed:
            kind = key_table().canonical_value(NODE_TYPE_KEY, kind)
            i = node_index[n.id]
            args = (n, float(lat[i]), float(lon[i]), float(x[i]), float(y[i]))
            if kind == "fingerprint":
                (fingerprints if placed[i] else unplaced_fps).append(read_fingerprint(*args))
            elif kind == "AP":
                (aps if placed[i] else unplaced_aps).append(read_access_point(*args))
            elif kind == "fix":
                fixes.append(n)
            else:
                unknown.append(n)
        return cls(
            document=doc, roots=roots, frame=frame, levels=levels, areas=areas,
            passages=passages, fingerprints=fingerprints, access_points=aps,
            other_ways=other, node_index=node_index, node_xy=node_xy,
            unknown_wifi_nodes=unknown, fixes=fixes, unplaced=unplaced,
            unplaced_fingerprints=unplaced_fps, unplaced_access_points=unplaced_aps,
        )


def position_text(node: OsmElement) -> str:
    """A node's lat and lon as written, for messages (``lat='nan', lon='121.5'``, ``no lat``)."""
    return ", ".join(f"{k}={node.attrs[k]!r}" if k in node.attrs else f"no {k}" for k in ("lat", "lon"))


def _coordinates(nodes: list[OsmElement]) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    lat_s = [n.attrs.get("lat", "nan") for n in nodes]
    lon_s = [n.attrs.get("lon", "nan") for n in nodes]
    try:
        return np.asarray(lat_s, dtype=float), np.asarray(lon_s, dtype=float)
    except ValueError:
        def conv(values: list[str]) -> npt.NDArray[np.float64]:
            out = np.full(len(values), np.nan)
            for i, v in enumerate(values):
                try:
                    out[i] = float(v)
                except ValueError:
                    pass
            return out
        return conv(lat_s), conv(lon_s)


def _read_ways(
    doc: OsmDocument, node_index: dict[int, int], node_xy: npt.NDArray[np.float64]
) -> tuple[list[Area], list[Passage], list[OsmElement]]:
    table = key_table()
    areas: list[Area] = []
    passages: list[Passage] = []
    other: list[OsmElement] = []
    ways = [w for w in doc.elements("way") if not w.is_deleted]
    ids, rows, bounds = _way_nodes(ways, node_index)
    xy_all = node_xy[rows] if len(node_xy) else np.full((len(rows), 2), np.nan)
    xy_all[rows < 0] = np.nan
    for j, way in enumerate(ways):
        tags = {table.canonical_key(k): v for k, v in reversed(way.tags)}
        kind = tags.get("osmAG:type")
        if kind not in ("area", "passage"):
            other.append(way)
            continue
        a, b = int(bounds[j]), int(bounds[j + 1])
        node_ids: list[int] = ids[a:b].tolist()
        missing: list[int] = ids[a:b][rows[a:b] < 0].tolist()
        # Beyond JOSM's limit a way gets no geometry: validate names it, and no rule (GEOS
        # validity of a self-crossing ring grows with the square of its crossings) pays for it.
        xy = xy_all[a:b] if b - a <= MAX_WAY_NODES else np.zeros((0, 2))
        level_text = tags.get("level")
        if kind == "area":
            ring = xy[:-1] if len(xy) > 1 and node_ids[0] == node_ids[-1] else xy
            area_type = tags.get("osmAG:areaType")
            if area_type is not None:
                area_type = table.canonical_value("osmAG:areaType", area_type)
            areas.append(Area(
                element=way, name=tags.get("name"), level=parse_level(level_text),
                level_text=level_text, area_type=area_type,
                parent_ref=tags.get("osmAG:parent"), node_ids=node_ids, xy=ring,
                missing_nodes=missing,
            ))
        else:
            passages.append(Passage(
                element=way, name=tags.get("name"), level=parse_level(level_text),
                from_ref=tags.get("osmAG:from"), to_ref=tags.get("osmAG:to"),
                node_ids=node_ids, xy=xy, missing_nodes=missing,
            ))
    return areas, passages, other


def _way_nodes(
    ways: list[OsmElement], node_index: dict[int, int]
) -> tuple[npt.NDArray[Any], npt.NDArray[np.intp], npt.NDArray[np.intp]]:
    """The node ids of every way, flat, their rows in the node table (-1: missing), and where each way starts.

    One numpy pass over all references (a way may hold a million): no Python step per reference.
    """
    bounds = np.zeros(len(ways) + 1, dtype=np.intp)
    np.cumsum(np.fromiter(map(len, (w.refs for w in ways)), dtype=np.intp, count=len(ways)), out=bounds[1:])
    flat = list(chain.from_iterable(w.refs for w in ways))
    try:
        ids = np.array(flat, dtype=np.int64)
        keys = np.fromiter(node_index.keys(), dtype=np.int64, count=len(node_index))
    except OverflowError:
        # An id beyond 64 bits (validate reports it): Python's integers, one at a time.
        big = [int(r) for r in flat]
        return np.array(big, dtype=object), np.array([node_index.get(i, -1) for i in big], dtype=np.intp), bounds
    rows = np.full(len(ids), -1, dtype=np.intp)
    if len(keys) and len(ids):
        order = np.argsort(keys, kind="stable")
        values = np.fromiter(node_index.values(), dtype=np.intp, count=len(node_index))[order]
        keys = keys[order]
        at = np.minimum(np.searchsorted(keys, ids), len(keys) - 1)
        found = keys[at] == ids
        rows[found] = values[at[found]]
    return ids, rows, bounds


def _lookup(ref: str, by_name: dict[str, list[Area]], by_id: dict[int, Area]) -> list[Area]:
    """Areas a reference may mean: by name (semantic osmAG) or by way id."""
    hits = by_name.get(ref)
    if hits:
        return hits
    try:
        a = by_id.get(int(ref))
    except ValueError:
        return []
    return [a] if a is not None else []


def _by_name(areas: list[Area]) -> tuple[dict[str, list[Area]], dict[int, Area]]:
    by_name: dict[str, list[Area]] = defaultdict(list)
    for a in areas:
        if a.name is not None:
            by_name[a.name].append(a)
    return by_name, {a.id: a for a in areas}


def _distance(area: Area, xy: npt.NDArray[np.float64]) -> float:
    poly = area.polygon
    if poly is None or np.isnan(xy).any():
        return float("inf")
    return float(shapely.distance(poly, shapely.Point(xy)))


def _centre(xy: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    ok = np.isfinite(xy).all(axis=1)
    return xy[ok].mean(axis=0) if ok.any() else np.full(2, np.nan)


def _resolve_parents(areas: list[Area]) -> None:
    by_name, by_id = _by_name(areas)
    for a in areas:
        if a.parent_ref is None:
            continue
        hits = [h for h in _lookup(a.parent_ref, by_name, by_id) if h is not a]
        if not hits:
            continue
        centre = _centre(a.xy)
        # Names repeat across levels and now and then within one: prefer the
        # same level, then the candidate nearest to (ideally containing) the child.
        pick = min(
            hits,
            key=lambda h: (h.level != a.level, _distance(h, centre)),
        )
        a.parent = pick
        pick.children.append(a)


def _resolve_passages(passages: list[Passage], areas: list[Area]) -> None:
    by_name, by_id = _by_name(areas)

    def pick(p: Passage, ref: str | None, avoid: Area | None) -> Area | None:
        if ref is None:
            return None
        hits = [h for h in _lookup(ref, by_name, by_id) if h is not avoid]
        if not hits:
            return None
        mid = _centre(p.xy)

        def rank(h: Area) -> tuple[int, float]:
            dl = abs(h.level - p.level) if h.level is not None and p.level is not None else 99
            return dl, _distance(h, mid)

        return min(hits, key=rank)

    for p in passages:
        p.from_area = pick(p, p.from_ref, None)
        # A vertical passage names the same stairwell twice: take the other level.
        p.to_area = pick(p, p.to_ref, p.from_area if p.from_ref == p.to_ref else None)


def _levels(areas: list[Area]) -> dict[int, Level]:
    heights: dict[int, list[float]] = defaultdict(list)
    numbers = set()
    for a in areas:
        if a.level is None:
            continue
        numbers.add(a.level)
        text = a.element.get("height")
        if text is not None:
            try:
                value = float(text)
            except ValueError:
                continue
            if math.isfinite(value) and 0 < value <= MAX_STOREY_HEIGHT_M:
                heights[a.level].append(value)
    out: dict[int, Level] = {}
    elevation = 0.0
    previous: Level | None = None
    for n in sorted(numbers):
        if previous is not None:
            # Levels missing between two mapped ones get the default height.
            elevation = previous.elevation_m + previous.height_m + (n - previous.number - 1) * DEFAULT_STOREY_HEIGHT_M
        tagged = bool(heights.get(n))
        h = statistics.median(heights[n]) if tagged else DEFAULT_STOREY_HEIGHT_M
        previous = out[n] = Level(n, h, elevation, tagged)
    return out


def read_map(path: str | Path, *, warn: bool = True) -> OsmAgMap:
    """Read an osmAG map: .osm XML losslessly (it can be edited and written back), PBF/O5M/OPL read-only.

    Raises
    ------
    OsmAgFileError
        If the file is missing or unreadable.
    OsmAgParseError
        If it is not OSM data (with the line).
    """
    from osmag_wifi_spec.io import read_map_document

    return OsmAgMap.from_document(read_map_document(path), warn=warn)
