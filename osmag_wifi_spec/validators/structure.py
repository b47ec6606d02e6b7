"""Structural osmAG rules: root, areas, hierarchy, passages, references.

The rules follow the osmAG standard: exactly one root node; areas are closed
ways of at least 3 distinct nodes with an integer level and a known
``osmAG:areaType``; a child lies inside its parent and siblings do not
overlap; passages are 2-node segments on the wall two areas share, joining
areas of one level (stairs and elevators: adjacent levels).
"""

from __future__ import annotations

import re
from collections import defaultdict
from itertools import chain
from typing import Any

import numpy as np
import numpy.typing as npt
import shapely

from osmag_wifi_spec.errors import clip
from osmag_wifi_spec.io.osm_xml import MAX_TAG_LENGTH, MAX_WAY_NODES, OsmElement
from osmag_wifi_spec.model.osmag import AREA_TYPES, VERTICAL_AREA_TYPES, Area, OsmAgMap, Passage, position_text
from osmag_wifi_spec.model.walls import WALL_KIND_KEY, WALL_KINDS
from osmag_wifi_spec.model.wifi import MAX_LEVEL, is_integer_text, parse_level
from osmag_wifi_spec.spec.keys import KeyStatus, key_table
from osmag_wifi_spec.validators.findings import FURNITURE_KEYS, Finding, Severity

#: A passage node may be this far from an area's outline (metres).
BOUNDARY_TOLERANCE_M = 0.1
#: A child may stick out of its parent by this much area (m²) before it counts.
CONTAINMENT_TOLERANCE_M2 = 0.05
#: Siblings may overlap by this much (m²): shared walls drawn twice differ by rounding.
OVERLAP_TOLERANCE_M2 = 0.05


def check_structure(m: OsmAgMap) -> list[Finding]:
    """Every structural finding of map ``m``."""
    out: list[Finding] = []
    out += _check_root(m)
    out += _check_ids(m)
    out += _check_positions(m)
    out += _check_tags(m)
    out += _check_spelling(m)
    out += _check_ways(m)
    out += _check_areas(m)
    out += _check_hierarchy(m)
    out += _check_passages(m)
    return out


def _check_root(m: OsmAgMap) -> list[Finding]:
    if not m.roots:
        # Plain osmAG (the standard's own example) needs no root; the WiFi commands measure from it.
        wifi = bool(m.fingerprints or m.access_points or m.fixes or m.unplaced_fingerprints
                    or m.unplaced_access_points)
        return [Finding.of("ROOT_MISSING", "the map has no node tagged name=root" + (
            "" if wifi else " (no WiFi nodes either: only the WiFi commands need it)"),
            severity=None if wifi else Severity.WARNING)]
    if m.frame is None:
        r = m.roots[0]
        return [Finding.of("ROOT_POSITION_INVALID", f"root node position ({position_text(r)}) is not on Earth", r)]
    if len(m.roots) > 1:
        others = ", ".join(r.ref for r in m.roots[1:6])
        return [
            Finding.of("ROOT_MULTIPLE", f"{len(m.roots)} nodes are tagged name=root; also {others}", r)
            for r in m.roots[:1]
        ]
    return []


def _check_ids(m: OsmAgMap) -> list[Finding]:
    out = [Finding.of("ID_OUT_OF_RANGE", _id_problem(el), el) for el in m.ids_out_of_range]
    # Name both lines: what follows from a repeat (NODE_MISSING, a way drawn twice) misleads alone.
    out += [Finding.of("ID_DUPLICATE", f"{again.ref} is on line {first.line} and again on line {again.line}", again)
            for first, again in m.duplicates]
    return out


def _id_problem(el: OsmElement) -> str:
    text = el.attrs["id"]
    if el.id == 0:
        return f"id {text} is not allowed"
    # The element names a long id already (cut): say how long, not the digits again.
    return f"id {text} does not fit in 64 bits" if text == clip(text) else \
        f"an id of {len(text):,} characters does not fit in 64 bits"


def _check_positions(m: OsmAgMap) -> list[Finding]:
    if not m.unplaced:
        return []
    bad = {n.id for n in m.unplaced}
    users: dict[int, list[str]] = defaultdict(list)
    ways: list[Area | Passage] = [*m.areas, *m.passages]
    for w in ways:
        for i in dict.fromkeys(w.node_ids).keys() & bad:
            users[i].append(w.element.ref)
    out: list[Finding] = []
    for n in m.unplaced:
        used = users.get(n.id, [])
        kind = n.get("osmAG:node:type")
        if used:
            what = f"; {', '.join(used[:3])}{' and more' if len(used) > 3 else ''} lose their geometry"
        else:
            what = f"; the {'access point' if kind == 'AP' else kind} node is left out" if kind else ""
        out.append(Finding.of("NODE_POSITION_INVALID", f"node position ({position_text(n)}) is not on Earth{what}", n))
    return out


def _check_tags(m: OsmAgMap) -> list[Finding]:
    out: list[Finding] = []
    for el in m.document.elements():
        tags = el.tags
        if not tags:
            continue
        if _may_have_long_tag(el):
            for k, v in tags:
                if len(k) > MAX_TAG_LENGTH or len(v) > MAX_TAG_LENGTH:
                    what = "key" if len(k) > MAX_TAG_LENGTH else "value"
                    out.append(Finding.of(
                        "TAG_TOO_LONG",
                        f"{what} of tag {k[:40]!r} has {max(len(k), len(v))} characters", el,
                    ))
        # A dict for the moment, not el.tag_dict(), which would stay with every fingerprint.
        if len(tags) > 1 and len(dict(tags)) < len(tags):
            seen: set[str] = set()
            for k, _ in tags:
                if k in seen:
                    out.append(Finding.of("TAG_REPEATED", f"key {k!r} occurs more than once", el))
                seen.add(k)
    return out


# An attribute value of 256 bytes or more in the source; entities make the
# source longer than the value, so this finds every candidate and a few more.
_LONG_ATTRIBUTE = re.compile(rb"""=\s*(?:'[^']{256}|"[^"]{256})""")


def _may_have_long_tag(el: OsmElement) -> bool:
    if isinstance(el.raw, bytes | memoryview):  # not a FileSpan, whose bytes are not in memory
        return _LONG_ATTRIBUTE.search(el.raw) is not None
    return max(map(len, chain.from_iterable(el.tags))) > MAX_TAG_LENGTH


def _check_spelling(m: OsmAgMap) -> list[Finding]:
    table = key_table()
    out: list[Finding] = []
    objects: list[Area | Passage] = [*m.areas, *m.passages]
    for obj in objects:
        el = obj.element
        for k, v in el.tags:
            r = table.resolve(k)
            if r.status is KeyStatus.ALIAS:
                out.append(Finding.of("KEY_ALIAS", f"key {k!r} is spelled {r.canonical!r} canonically", el))
            elif r.status is KeyStatus.DEPRECATED:
                out.append(Finding.of("KEY_DEPRECATED", f"key {k!r} is deprecated", el))
            if r.canonical is not None:
                cv = table.canonical_value(r.canonical, v)
                if cv != v and "BSSID" not in r.canonical:
                    out.append(Finding.of("VALUE_ALIAS", f"{k}={v!r} is spelled {cv!r} canonically", el))
    return out


def _check_ways(m: OsmAgMap) -> list[Finding]:
    objects: list[Area | Passage] = [*m.areas, *m.passages]
    out = [Finding.of("WAY_TOO_MANY_NODES", f"way has {len(el.refs):,} nodes, more than the {MAX_WAY_NODES:,} the "
                      "OSM API takes (JOSM will not upload it); every command leaves out its geometry", el)
           for el in [*(o.element for o in objects), *m.other_ways] if len(el.refs) > MAX_WAY_NODES]
    furniture: list[OsmElement] = []
    for way in m.other_ways:
        kind = way.get("osmAG:type")
        if kind is None and any(way.get(k) is not None for k in FURNITURE_KEYS):
            furniture.append(way)
        elif kind is None:
            out.append(Finding.of("WAY_UNTYPED", "way has no osmAG:type tag", way))
        else:
            out.append(Finding.of("TYPE_UNKNOWN", f"osmAG:type={kind!r} is neither area nor passage", way))
    for obj in objects:
        el = obj.element
        if obj.missing_nodes:
            ids = ", ".join(f"node/{i}" for i in obj.missing_nodes[:5])
            out.append(Finding.of("NODE_MISSING", f"refers to {len(obj.missing_nodes)} missing node(s): {ids}", el))
        level_text = el.get("level")
        if level_text is None:
            out.append(Finding.of("LEVEL_MISSING", "has no level tag", el))
        elif obj.level is None:
            why = f"is outside {-MAX_LEVEL}..{MAX_LEVEL}" if is_integer_text(level_text) else "is not an integer"
            out.append(Finding.of("LEVEL_NOT_INTEGER", f"level={level_text[:40]!r} {why}", el))
    out += _check_furniture(m, furniture)
    # Duplicates: the same node set on the same level (the real maps stack
    # levels that share nodes, so geometry alone is not a duplicate).
    seen: dict[tuple[frozenset[int], int | None], OsmElement] = {}
    for obj in objects:
        key = (frozenset(obj.node_ids), obj.level)
        first = seen.get(key)
        if first is None:
            seen[key] = obj.element
        else:
            out.append(Finding.of(
                "WAY_DUPLICATE", f"uses the same nodes on level {obj.level} as {first.ref}", obj.element,
            ))
    return out


def _check_furniture(m: OsmAgMap, ways: list[OsmElement]) -> list[Finding]:
    """Furniture (the osmAG standard's ``osmAG:furniture_*`` ways): a parent area that holds it."""
    out: list[Finding] = []
    rows: list[tuple[OsmElement, Area, Any]] = []
    for way in ways:
        what = way.get("osmAG:furniture_name") or way.get("osmAG:furniture_type") or way.ref
        ref = way.get("osmAG:parent")
        if ref is None:
            out.append(Finding.of("FURNITURE_PARENT_MISSING", f"furniture {what!r} has no osmAG:parent", way))
            continue
        hits = m.areas_by_name.get(ref) or [a for a in m.areas if str(a.id) == ref]
        if not hits:
            out.append(Finding.of("FURNITURE_PARENT_MISSING", f"osmAG:parent={ref!r} of furniture {what!r} names no "
                                  "area", way))
            continue
        geom = _way_geometry(m, way)
        if geom is None:
            continue
        level = parse_level(way.get("level"))
        polys = [a for a in hits if a.valid_polygon is not None and (level is None or a.level in (None, level))]
        if polys:
            # Names repeat across levels: the candidate nearest to the furniture is its parent.
            near = shapely.distance([a.valid_polygon for a in polys], geom)
            rows.append((way, polys[int(np.argmin(near))], geom))
    if rows:
        parents = [shapely.buffer(p.valid_polygon, BOUNDARY_TOLERANCE_M) for _, p, _ in rows]
        inside = shapely.covers(parents, [g for _, _, g in rows])
        for (way, parent, _), ok in zip(rows, inside.tolist(), strict=True):
            if not ok:
                what = way.get("osmAG:furniture_name") or way.get("osmAG:furniture_type") or way.ref
                out.append(Finding.of("FURNITURE_OUTSIDE", f"furniture {what!r} sticks out of its parent area "
                                      f"{parent.label}", way))
    return out


def _way_geometry(m: OsmAgMap, way: OsmElement) -> Any:
    """A way's outline (closed) or line in local metres, or None without a position for every node."""
    rows = [m.node_index.get(int(r), -1) if is_integer_text(r) else -1 for r in way.refs]
    if len(rows) < 2 or min(rows) < 0:
        return None
    xy = m.node_xy[rows]
    if np.isnan(xy).any():
        return None
    if len(rows) >= 4 and way.refs[0] == way.refs[-1]:
        poly = shapely.Polygon(xy[:-1])
        return poly if poly.is_valid else shapely.LineString(xy)
    return shapely.LineString(xy)


def _check_areas(m: OsmAgMap) -> list[Finding]:
    out: list[Finding] = []
    names: dict[tuple[str, int | None], Area] = {}
    for a in m.areas:
        el = a.element
        if not a.is_closed:
            out.append(Finding.of("AREA_NOT_CLOSED", f"area {a.label} is not closed (first node != last node)", el))
        distinct = len(set(a.node_ids))
        if distinct < 3:
            out.append(Finding.of("AREA_TOO_FEW_NODES", f"area {a.label} has {distinct} distinct node(s)", el))
        elif a.is_closed and a.polygon is not None and a.valid_polygon is None:
            out.append(_self_intersection(m, a))
        if a.area_type is None:
            out.append(Finding.of("AREA_TYPE_MISSING", f"area {a.label} has no osmAG:areaType", el))
        elif a.area_type not in AREA_TYPES:
            out.append(Finding.of(
                "AREA_TYPE_UNKNOWN", f"osmAG:areaType={a.area_type!r} on area {a.label} is not one of "
                f"{', '.join(AREA_TYPES)}", el,
            ))
        wall = el.tag_dict().get(WALL_KIND_KEY)
        if wall is not None and wall not in WALL_KINDS:
            out.append(Finding.of(
                "WALL_KIND_UNKNOWN", f"{WALL_KIND_KEY}={wall!r} on area {a.label} is not one of "
                f"{', '.join(WALL_KINDS)}", el,
            ))
        if a.name is not None:
            first = names.setdefault((a.name, a.level), a)
            # An exact copy is reported once, as WAY_DUPLICATE.
            if first is not a and set(first.node_ids) != set(a.node_ids):
                out.append(Finding.of(
                    "AREA_NAME_AMBIGUOUS",
                    f"name {a.name!r} on level {a.level} is used by {el.ref} and by {first.element.ref}", el,
                ))
    return out + _vertical_one_level(m)


# GEOS names the spot in the polygon's coordinates: local metres here.
_GEOS_SPOT = re.compile(r"\[\s*(-?[0-9.eE+-]+)\s+(-?[0-9.eE+-]+)\s*\]")


def _self_intersection(m: OsmAgMap, a: Area) -> Finding:
    reason = shapely.is_valid_reason(a.polygon)
    spot = _GEOS_SPOT.search(reason)
    what = reason.split("[")[0].strip().lower() or "invalid outline"
    if spot is None or m.frame is None:
        return Finding.of("AREA_SELF_INTERSECTS", f"area {a.label}: {what}", a.element)
    x, y = float(spot[1]), float(spot[2])
    lat, lon = m.frame.to_latlon(x, y)
    return Finding.of("AREA_SELF_INTERSECTS", f"area {a.label}: {what} at lat {float(lat):.7f}, lon {float(lon):.7f}",
                      a.element, at=(x, y))


def _vertical_one_level(m: OsmAgMap) -> list[Finding]:
    """VERTICAL_ONE_LEVEL: a stairwell or lift mapped on one level only, by name, as osmAG-from-cad checks it."""
    out: list[Finding] = []
    # A stair flight (a passage across levels) joins stairwells of two names as well; one into a room does not.
    joined = {a.id for p in m.passages if _is_vertical(p)
              and all(x is not None and x.area_type in VERTICAL_AREA_TYPES for x in (p.from_area, p.to_area))
              for a in (p.from_area, p.to_area) if a is not None}
    for name, group in m.areas_by_name.items():
        vertical = [a for a in group if a.area_type in VERTICAL_AREA_TYPES]
        levels = {a.level for a in vertical}
        if not vertical or len(levels) > 1 or any(a.id in joined for a in vertical):
            continue
        others = [a for a in group if a.area_type not in VERTICAL_AREA_TYPES and a.level not in levels]
        also = "".join(f"; {o.element.ref} of that name on level {o.level} is tagged "
                       f"osmAG:areaType={o.area_type}" for o in others[:2])
        for a in vertical[:1]:
            out.append(Finding.of("VERTICAL_ONE_LEVEL", f"{a.area_type} area {name!r} is mapped on level {a.level} "
                                  f"only{also}", a.element))
    return out


def _area_text(m: OsmAgMap, a: Area, other: Area) -> str:
    """An area for a message about two: with its id when its name does not tell it from another on its level."""
    if a.name is None:
        return a.label
    shared = a.name == other.name or sum(1 for b in m.areas_by_name[a.name] if b.level == a.level) > 1
    return f"{a.label} ({a.element.ref})" if shared else a.label


def _check_hierarchy(m: OsmAgMap) -> list[Finding]:
    out: list[Finding] = []
    siblings: dict[int, list[Area]] = defaultdict(list)
    contained: list[Area] = []
    for a in m.areas:
        if a.parent_ref is None:
            continue
        if a.parent is None:
            out.append(Finding.of(
                "PARENT_MISSING", f"osmAG:parent={a.parent_ref!r} of area {a.label} names no area", a.element,
            ))
            continue
        p = a.parent
        siblings[p.id].append(a)
        if p.level is not None and a.level is not None and p.level != a.level:
            out.append(Finding.of(
                "PARENT_OTHER_LEVEL", f"area {a.label} is on level {a.level}, its parent {p.label} on level {p.level}",
                a.element,
            ))
        if a.valid_polygon is not None and p.valid_polygon is not None:
            contained.append(a)
    if contained:
        # One vectorised call for every child-parent pair.
        outside = shapely.area(shapely.difference(
            [a.valid_polygon for a in contained], [a.parent.valid_polygon for a in contained]  # type: ignore[union-attr]
        ))
        for a, area in zip(contained, outside.tolist(), strict=True):
            if area > CONTAINMENT_TOLERANCE_M2:
                out.append(Finding.of(
                    "PARENT_NOT_CONTAINING",
                    f"{area:.2f} m² of area {_area_text(m, a, a.parent)} lies outside its parent "  # type: ignore[arg-type]
                    f"{_area_text(m, a.parent, a)}",  # type: ignore[arg-type]
                    a.element,
                ))
    for group in siblings.values():
        out += _overlaps(m, group)
    return out


def _overlaps(m: OsmAgMap, group: list[Area]) -> list[Finding]:
    polys = [a for a in group if a.valid_polygon is not None]
    if len(polys) < 2:
        return []
    geoms = [a.valid_polygon for a in polys]
    left, right = shapely.STRtree(geoms).query(geoms, predicate="intersects")
    keep = left < right
    pairs = [
        (polys[i], polys[j]) for i, j in zip(left[keep].tolist(), right[keep].tolist(), strict=True)
        if set(polys[i].node_ids) != set(polys[j].node_ids)  # an exact copy is WAY_DUPLICATE
    ]
    if not pairs:
        return []
    shared = shapely.area(
        shapely.intersection([a.valid_polygon for a, _ in pairs], [b.valid_polygon for _, b in pairs])
    )
    return [
        Finding.of("SIBLINGS_OVERLAP", f"area {_area_text(m, a, b)} overlaps its sibling {_area_text(m, b, a)} by "
                   f"{overlap:.2f} m²", a.element)
        for (a, b), overlap in zip(pairs, shared.tolist(), strict=True)
        if overlap > OVERLAP_TOLERANCE_M2
    ]


def _check_passages(m: OsmAgMap) -> list[Finding]:
    out: list[Finding] = []
    ends: list[tuple[Passage, Area]] = []
    for p in m.passages:
        el = p.element
        if len(p.node_ids) != 2:
            out.append(Finding.of("PASSAGE_NODE_COUNT", f"passage has {len(p.node_ids)} nodes, not 2", el))
        for side, ref, area in (("osmAG:from", p.from_ref, p.from_area), ("osmAG:to", p.to_ref, p.to_area)):
            if ref is None:
                out.append(Finding.of("PASSAGE_REF_MISSING", f"passage has no {side} tag", el))
            elif area is None:
                out.append(Finding.of("PASSAGE_AREA_MISSING", f"{side}={ref!r} names no area", el))
            else:
                ends.append((p, area))
        if p.from_area is not None and p.to_area is not None:
            out += _passage_levels(p)
    out += _off_boundary(ends)
    return out


def _passage_levels(p: Passage) -> list[Finding]:
    a, b = p.from_area, p.to_area
    assert a is not None and b is not None
    if a.level is None or b.level is None:
        return []
    gap = abs(a.level - b.level)
    vertical = a.area_type in VERTICAL_AREA_TYPES or b.area_type in VERTICAL_AREA_TYPES
    if gap == 0 or (gap == 1 and vertical):
        if p.level is None or p.level in (a.level, b.level):
            return []
        msg = f"passage is on level {p.level} but joins levels {a.level} and {b.level}"
    elif gap == 1:
        msg = (f"joins {a.label} (level {a.level}) and {b.label} (level {b.level}); "
               "only stairs and elevators join levels")
    else:
        msg = f"joins {a.label} (level {a.level}) and {b.label} (level {b.level}), {gap} levels apart"
    return [Finding.of("PASSAGE_LEVEL_MISMATCH", msg, p.element)]


def _off_boundary(ends: list[tuple[Passage, Area]]) -> list[Finding]:
    """Door passages lie on the shared wall; stair flights (across levels) inside both areas."""
    rows = [(p, a) for p, a in ends if a.polygon is not None and len(p.xy) and not np.isnan(p.xy).any()]
    if not rows:
        return []
    # One vectorised distance call for every passage node against its area.
    pts = shapely.points(np.concatenate([p.xy for p, _ in rows]))
    targets: npt.NDArray[Any] = np.empty(len(rows), dtype=object)
    targets[:] = [a.polygon if _is_vertical(p) else a.polygon.exterior for p, a in rows]  # type: ignore[union-attr]
    owner = np.repeat(np.arange(len(rows)), [len(p.xy) for p, _ in rows])
    dist = shapely.distance(pts, targets[owner])
    worst = np.zeros(len(rows))
    np.maximum.at(worst, owner, dist)
    out: list[Finding] = []
    for (p, a), d in zip(rows, worst.tolist(), strict=True):
        if d > BOUNDARY_TOLERANCE_M:
            where = "outside" if _is_vertical(p) else "off the outline of"
            out.append(Finding.of(
                "PASSAGE_OFF_BOUNDARY", f"passage {p.name or p.element.ref} lies up to {d:.2f} m {where} {a.label}",
                p.element,
            ))
    return out


def _is_vertical(p: Passage) -> bool:
    a, b = p.from_area, p.to_area
    return a is not None and b is not None and a.level is not None and b.level is not None and a.level != b.level
