"""WiFi rules from the specification: schemas, readings, BSSIDs, levels.

Readings of all fingerprints are checked together on flat numpy arrays, so
a survey of 100k readings costs milliseconds.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Iterator, Sequence
from itertools import chain
from typing import TypeVar

import numpy as np
import numpy.typing as npt
import shapely

from osmag_wifi_spec.io.osm_xml import OsmElement
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.wifi import (
    AP_OUTSIDE_LIMIT_M,
    OSM_LEVEL_KEY,
    TX_OFFSET_KEY,
    TX_OFFSET_LIMIT_DB,
    AccessPoint,
    Fingerprint,
    WifiNode,
    level_mirror,
    parse_level,
    reading_blocks,
)
from osmag_wifi_spec.spec.bands import BAND_TOKENS, RSSI_MAX_DBM, RSSI_MIN_DBM, RSSI_WARN_DBM, is_channel_centre
from osmag_wifi_spec.spec.keys import KeyStatus, key_table, spec_version
from osmag_wifi_spec.spec.model_ranges import MODEL_PREFIX, WHOLE_MODEL_SETTINGS, model_value_problem
from osmag_wifi_spec.spec.schemas import TagSchema, tag_schema
from osmag_wifi_spec.validators.findings import Finding, Severity

_Placed = TypeVar("_Placed", bound=WifiNode)

#: An AP this close to an area (metres) is in it: mounted on a wall, or placed on one by hand.
AP_WALL_TOLERANCE_M = 0.5

# Schema violations on these key templates get their own finding codes.
_CODE_BY_TEMPLATE = {
    "osmAG:WiFi:BSSID:<i>": "BSSID_INVALID",
    "osmAG:WiFi:BSSID:<band>:<k>": "BSSID_INVALID",
    "osmAG:WiFi:RSSI:<i>": "RSSI_INVALID",
    "osmAG:WiFi:Freq:<i>": "FREQ_INVALID",
}


def check_wifi(m: OsmAgMap) -> list[Finding]:
    """Every WiFi finding of map ``m``."""
    out: list[Finding] = []
    for el in m.unknown_wifi_nodes:
        value = el.get("osmAG:node:type")
        out.append(Finding.of("WIFI_TYPE_UNKNOWN",
                              f"osmAG:node:type={value!r} is not fingerprint, AP (access point) or fix", el))
    fix_schema = tag_schema("fix-node")
    for el in m.fixes:
        tags = {key_table().canonical_key(k): v for k, v in el.tags}
        out += [Finding.of("WIFI_SCHEMA", v.message, el) for v in fix_schema.violations(tags)]
    out += _check_schema_and_spelling(m.fingerprints, "fingerprint-node")
    out += _check_schema_and_spelling(m.access_points, "ap-node")
    out += _check_readings(m.fingerprints)
    out += _check_access_points(m.access_points)
    out += _check_levels(m)
    out += _check_level_mirrors(m)
    out += _check_inside(m)
    far = _check_far_aps(m)
    out += far + _check_aps_in_areas(m, far)
    out += _check_root_model(m)
    return out


def _check_far_aps(m: OsmAgMap) -> list[Finding]:
    areas = [a.valid_polygon for a in m.areas if a.valid_polygon is not None]
    aps = [ap for ap in m.access_points if np.isfinite(ap.x)]
    if not areas or not aps:
        return []
    box = shapely.envelope(shapely.union_all(areas))  # as the localizer draws it
    dist = shapely.distance(box, shapely.points([(ap.x, ap.y) for ap in aps]))
    return [Finding.of("AP_OUTSIDE", f"access point node lies {d:,.0f} m outside the box around the map's areas "
                       f"(more than {AP_OUTSIDE_LIMIT_M:g} m), so the localizer leaves it out", ap.element)
            for ap, d in zip(aps, dist.tolist(), strict=True) if d > AP_OUTSIDE_LIMIT_M]


def _check_aps_in_areas(m: OsmAgMap, far: list[Finding]) -> list[Finding]:
    """AP_OUTSIDE_AREAS: an AP in no area of its level (one far off the map is AP_OUTSIDE already)."""
    reported = {f.element for f in far}
    aps = [ap for ap in m.access_points if ap.element.ref not in reported]
    out: list[Finding] = []
    # An AP on the wall between two areas is in both: allow the wall's thickness.
    for level, outside, pts, polys in _outside_level_areas(m, aps, tolerance_m=AP_WALL_TOLERANCE_M):
        near = shapely.distance(pts, shapely.union_all(polys))
        out += [Finding.of("AP_OUTSIDE_AREAS", f"access point node lies {d:,.1f} m outside every area of "
                           f"level {level}", ap.element) for ap, d in zip(outside, near.tolist(), strict=True)]
    return out


def _outside_level_areas(
    m: OsmAgMap, nodes: Sequence[_Placed], *, tolerance_m: float = 0.0
) -> Iterator[tuple[int, list[_Placed], npt.NDArray[np.object_], list[shapely.Polygon]]]:
    """Per level with areas: its nodes in none of them (beyond ``tolerance_m``), their points, and the areas.

    Nodes without a level of the map or without a position are left out.
    """
    by_level: dict[int, list[_Placed]] = defaultdict(list)
    for node in nodes:
        if node.level is not None and node.level in m.levels and np.isfinite(node.x):
            by_level[node.level].append(node)
    for level, on in by_level.items():
        polys = [a.valid_polygon for a in m.areas_on(level) if a.valid_polygon is not None]
        if not polys:
            continue
        tree = shapely.STRtree(polys)
        pts = shapely.points([(n.x, n.y) for n in on])
        hit = (tree.query_nearest(pts, max_distance=tolerance_m) if tolerance_m > 0
               else tree.query(pts, predicate="intersects"))
        inside = np.zeros(len(on), dtype=bool)
        inside[hit[0]] = True
        gone = np.flatnonzero(~inside)
        if len(gone):
            yield level, [on[j] for j in gone.tolist()], pts[gone], polys


def _check_schema_and_spelling(nodes: list[Fingerprint] | list[AccessPoint], schema: str) -> list[Finding]:
    ts = tag_schema(schema)
    out: list[Finding] = []
    for node in nodes:
        # Fingerprint tags exclude the reading triplets, checked in bulk below;
        # patternProperties subschemas apply per value, so the verdict is the same.
        tags = node.tags
        kind = tags.get("osmAG:node:type")
        if kind is not None and (canonical := key_table().canonical_value("osmAG:node:type", kind)) != kind:
            tags = {**tags, "osmAG:node:type": canonical}  # an alias value is VALUE_ALIAS alone, not a schema error
        out += [Finding.of(_code(v.key), v.message, node.element) for v in ts.violations(tags)]
        out += spelling_findings(node)
    fps = [n for n in nodes if isinstance(n, Fingerprint)]
    if fps:
        out += _check_reading_values(fps, ts)
    return out


def _code(key: str | None) -> str:
    if key is None:
        return "WIFI_SCHEMA"
    spec = key_table().resolve(key).spec
    return _CODE_BY_TEMPLATE.get(spec.key, "WIFI_SCHEMA") if spec is not None else "WIFI_SCHEMA"


def _check_reading_values(fps: list[Fingerprint], ts: TagSchema) -> list[Finding]:
    """Check every reading value of a survey against the schema, once per distinct value."""
    out: list[Finding] = []
    for slot, name in enumerate(("BSSID", "RSSI", "Freq")):
        key = f"osmAG:WiFi:{name}:0"
        ok = ts.value_predicate(key)
        values = set(chain.from_iterable(fp.as_written[slot][1] for fp in fps))
        bad = {v for v in values if not ok(v)}
        if not bad:
            continue
        for fp in fps:
            for i, v in zip(*fp.as_written[slot], strict=True):
                if v in bad:
                    k = f"osmAG:WiFi:{name}:{i}"
                    for viol in ts.violations({**fp.tags, k: v}):
                        if viol.key == k:
                            out.append(Finding.of(_code(k), viol.message, fp.element))
    return out


def spelling_findings(node: WifiNode) -> list[Finding]:
    """KEY_ALIAS / KEY_DEPRECATED / VALUE_ALIAS / BSSID_CASE findings of one WiFi node."""
    out: list[Finding] = []
    el = node.element
    aliases = [r for r in node.aliased if r.status is KeyStatus.ALIAS]
    deprecated = [r for r in node.aliased if r.status is KeyStatus.DEPRECATED]
    # One finding per key, as JOSM's tag checker reports and fixes them.
    for r in aliases:
        out.append(Finding.of("KEY_ALIAS", f"key {r.key!r} is spelled {r.canonical!r} canonically", el))
    for r in deprecated:
        out.append(Finding.of("KEY_DEPRECATED", f"key {r.key!r} is deprecated", el,
                              hint=r.deprecation.why if r.deprecation else None))
    conflicts = [(k, kept, dropped) for k, kept, dropped in node.repeated if kept != dropped]
    for k, kept, dropped in conflicts[:4]:
        out.append(Finding.of("KEY_CONFLICT", f"{k} is given twice (in two spellings) with different values: "
                              f"{kept!r} (used) and {dropped!r} (ignored)", el))
    kind = node.tags.get("osmAG:node:type")
    if kind is not None and key_table().canonical_value("osmAG:node:type", kind) != kind:
        out.append(Finding.of("VALUE_ALIAS", f"osmAG:node:type={kind!r} is spelled "
                              f"{key_table().canonical_value('osmAG:node:type', kind)!r} canonically", el))
    if isinstance(node, Fingerprint):
        written = node.as_written[0][1]
    else:
        written = [v for k, v in node.tags.items() if "BSSID" in k]
    raw = "".join(written)
    if raw != raw.lower():
        n = sum(1 for v in written if v != v.lower())
        out.append(Finding.of("BSSID_CASE", f"{n} BSSID(s) in upper case", el))
    return out


def _check_readings(fps: list[Fingerprint]) -> list[Finding]:
    out: list[Finding] = []
    for fp in fps:
        el = fp.element
        for i, present in sorted(fp.incomplete.items(), key=lambda kv: (int(kv[0]), kv[0])):
            missing = [p for p in ("BSSID", "RSSI", "Freq") if p not in present]
            out.append(Finding.of(
                "READING_INCOMPLETE", f"reading {i} has {', '.join(present)} but no {', '.join(missing)}", el,
            ))
        if not fp.bssids and not fp.incomplete:
            out.append(Finding.of("FINGERPRINT_EMPTY", "fingerprint has no readings", el))
        if len(set(fp.bssids)) < len(fp.bssids):
            dup = sorted({b for b in fp.bssids if fp.bssids.count(b) > 1})
            out.append(Finding.of("BSSID_REPEATED", f"BSSID(s) read twice: {', '.join(dup[:4])}", el))
    for block in reading_blocks(fps):
        out += _check_reading_numbers(block)
    return out


def _check_reading_numbers(fps: Sequence[Fingerprint]) -> list[Finding]:
    out: list[Finding] = []
    rssi = np.concatenate([fp.rssi for fp in fps])
    freq = np.concatenate([fp.freq for fp in fps])
    bad_range = (rssi < RSSI_MIN_DBM) | (rssi > RSSI_MAX_DBM)
    suspicious = (rssi > RSSI_WARN_DBM) & ~bad_range
    bad_freq = np.isfinite(freq) & ~is_channel_centre(freq)
    flagged = np.flatnonzero(bad_range | suspicious | bad_freq)
    if not len(flagged):
        return out
    ends = np.cumsum([len(fp.rssi) for fp in fps])
    owners = np.searchsorted(ends, flagged, side="right").tolist()
    for j, owner in zip(flagged.tolist(), owners, strict=True):
        fp = fps[owner]
        i = fp.index[j - int(ends[owner]) + len(fp.rssi)]
        el = fp.element
        # The value as the tag writes it (7.0 stays 7.0), as JOSM shows it.
        if bad_range[j]:
            out.append(Finding.of("RSSI_OUT_OF_RANGE", f"osmAG:WiFi:RSSI:{i}={fp.raw_readings[1][i]} dBm is outside "
                                  f"[{RSSI_MIN_DBM:g}, {RSSI_MAX_DBM:g}]", el))
        elif suspicious[j]:
            out.append(Finding.of("RSSI_SUSPICIOUS", f"osmAG:WiFi:RSSI:{i}={fp.raw_readings[1][i]} dBm is above "
                                  f"{RSSI_WARN_DBM:g} dBm", el))
        if bad_freq[j]:
            out.append(Finding.of("FREQ_NOT_CHANNEL", f"osmAG:WiFi:Freq:{i}={fp.raw_readings[2][i]} MHz is not a "
                                  "WiFi channel centre frequency", el))
    return out


def _check_access_points(aps: list[AccessPoint]) -> list[Finding]:
    out: list[Finding] = []
    owners: dict[str, list[OsmElement]] = defaultdict(list)
    for ap in aps:
        el = ap.element
        every = [b for band in ap.bssids.values() for b in band]
        if not every:
            out.append(Finding.of("AP_NO_BSSID", "access point node lists no BSSID", el))
        dup = sorted({b for b in every if every.count(b) > 1})
        if dup:
            out.append(Finding.of("BSSID_REPEATED", f"BSSID(s) listed twice: {', '.join(dup[:4])}", el))
        for b in dict.fromkeys(every):
            owners[b].append(el)
        tx = ap.tags.get(TX_OFFSET_KEY)
        if tx is not None and abs(_number(tx)) > TX_OFFSET_LIMIT_DB:
            out.append(Finding.of("AP_TX_OFFSET_RANGE", f"{TX_OFFSET_KEY}={tx} dB is outside "
                                  f"[{-TX_OFFSET_LIMIT_DB:g}, {TX_OFFSET_LIMIT_DB:g}]", el))
    for b, els in owners.items():
        if len(els) > 1:
            others = ", ".join(e.ref for e in els[1:4])
            out.append(Finding.of("BSSID_ON_SEVERAL_APS", f"BSSID {b} is also listed on {others}", els[0]))
    return out


def _number(text: str) -> float:
    """``text`` as a number, NaN if it is none (the schema reports those)."""
    try:
        return float(text)
    except ValueError:
        return math.nan


def _check_levels(m: OsmAgMap) -> list[Finding]:
    out: list[Finding] = []
    if not m.levels:
        return out
    known = ", ".join(map(str, sorted(m.levels)))
    nodes: list[WifiNode] = [*m.fingerprints, *m.access_points]
    for node in nodes:
        if node.level is not None and node.level not in m.levels:
            out.append(Finding.of("WIFI_LEVEL_UNKNOWN", f"level {node.level} is not a level of the map ({known})",
                                  node.element))
    return out


def _check_level_mirrors(m: OsmAgMap) -> list[Finding]:
    """WIFI_LEVEL_MISMATCH: a ``level`` tag that says another level than the osmAG key.

    A missing ``level`` is no finding: it only mirrors the osmAG key, for JOSM's
    level filter, and the published data has none (normalize adds it).
    """
    out: list[Finding] = []
    nodes: list[WifiNode] = [*m.fingerprints, *m.access_points]
    # Most nodes have no level tag: look at the others only.
    elements = [n.element for n in nodes if OSM_LEVEL_KEY in n.tags]
    elements += [el for el in m.fixes if el.get(OSM_LEVEL_KEY) is not None]
    for el in elements:
        mirror = level_mirror(el.tags)
        if mirror is None or not mirror.mismatch:
            continue
        out.append(Finding.of(
            "WIFI_LEVEL_MISMATCH", f"level={mirror.written} but {mirror.key}={mirror.value}: JOSM's level filter "
            f"shows the node on level {parse_level(mirror.written)}, osmag-tool puts it on level {mirror.level}", el,
            hint=f"set level={mirror.level}, or {mirror.key}={parse_level(mirror.written)} if the node is on that "
            "level"))
    return out


def _check_inside(m: OsmAgMap) -> list[Finding]:
    return [Finding.of("FINGERPRINT_OUTSIDE", f"fingerprint lies in no mapped area of level {level}", fp.element)
            for level, outside, _, _ in _outside_level_areas(m, m.fingerprints) for fp in outside]


def _check_root_model(m: OsmAgMap) -> list[Finding]:
    root = m.root
    if root is None:
        return []
    tags = {key_table().canonical_key(k): v for k, v in root.tags}
    relevant = {k: v for k, v in tags.items() if k == "name" or k.startswith("osmAG:WiFi:")}
    violations = tag_schema("root-node").violations(relevant)
    out = [Finding.of("MODEL_INVALID", v.message, root) for v in violations]
    # The loader's bounds too (a well-formed 1e308 is no path-loss exponent); once per tag.
    reported = {v.key for v in violations}
    out += [Finding.of("MODEL_INVALID", problem, root) for k, v in relevant.items()
            if k not in reported and (problem := model_value_problem(k, v)) is not None]
    for k in relevant:
        band, _, setting = k.removeprefix(MODEL_PREFIX).partition(":")
        if k.startswith(MODEL_PREFIX) and band in BAND_TOKENS and setting in WHOLE_MODEL_SETTINGS:
            out.append(Finding.of("MODEL_SETTING_PER_BAND", f"{k}: {setting} is a setting of the whole model, and "
                                  "no band's is read", root, hint=f"tag {MODEL_PREFIX}{setting} instead"))
    version = tags.get("osmAG:WiFi:spec_version")
    if version is not None and _major(version) > _major(spec_version()):
        out.append(Finding.of("SPEC_NEWER", f"map follows spec {version}; this osmag-wifi knows "
                              f"{spec_version()}", root, severity=Severity.WARNING))
    return out


def _major(version: str) -> int:
    try:
        return int(version.split(".")[0])
    except ValueError:
        return 0
