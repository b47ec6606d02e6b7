"""Track files: the fixes of ``osmag-tool track`` as CSV, GeoJSON, or an .osm file for JOSM.

Each writer returns the file's bytes; the command writes them atomically.
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Callable, Sequence
from itertools import groupby
from typing import TYPE_CHECKING

from osmag_wifi_spec.io.osm_xml import OsmDocument

if TYPE_CHECKING:  # only the shape of a track: io does not depend on localization
    from osmag_wifi_spec.localization.tracking import Track

#: The CSV columns, one row per scan.
CSV_COLUMNS = ("timestamp_ns", "track", "x", "y", "level", "lat", "lon", "sigma_m")


def tracks_csv(tracks: Sequence[Track]) -> bytes:
    """One row per scan: its time, track number (from 1), local x, y (m), level, lat, lon, sigma_m (m)."""
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for k, track in enumerate(tracks, 1):
        for t, f in zip(track.time_ns.tolist(), track.fixes, strict=True):
            w.writerow([t, k, f"{f.x:.3f}", f"{f.y:.3f}", f.level, f"{f.lat:.9f}", f"{f.lon:.9f}",
                        f"{f.sigma_m:.3f}"])
    return out.getvalue().encode()


def tracks_geojson(tracks: Sequence[Track]) -> bytes:
    """A LineString per track and level (a run of fixes on one level), and a Point per fix with its sigma."""
    features: list[dict[str, object]] = []
    for k, track in enumerate(tracks, 1):
        fixes = list(zip(track.time_ns.tolist(), track.fixes, strict=True))
        for level, run in groupby(fixes, key=lambda tf: tf[1].level):
            pts = list(run)
            if len(pts) > 1:
                features.append({"type": "Feature", "properties": {"track": k, "level": level},
                                 "geometry": {"type": "LineString",
                                              "coordinates": [[round(f.lon, 9), round(f.lat, 9)] for _, f in pts]}})
        for t, f in fixes:
            features.append({"type": "Feature",
                             "properties": {"track": k, "timestamp_ns": t, "level": f.level,
                                            "sigma_m": round(f.sigma_m, 3)},
                             "geometry": {"type": "Point", "coordinates": [round(f.lon, 9), round(f.lat, 9)]}})
    return (json.dumps({"type": "FeatureCollection", "features": features}, indent=1) + "\n").encode()


def tracks_osm(tracks: Sequence[Track], root: tuple[str, str],
               place: Callable[[float, float, int], tuple[float, float]]) -> OsmDocument:
    """A new .osm document: the map's root node, a fix node per scan, a way per track and level.

    ``root`` is the map's root node (lat, lon) so that the file is an osmAG
    file of its own; ``place`` moves a position off the map's own nodes, so
    that the file opened over the map does not merge with it.  New objects
    get negative ids and ``action='modify'``, the file ``upload='never'``.
    """
    doc = OsmDocument.new()
    doc.add("node", [("name", "root")], lat=root[0], lon=root[1])
    for k, track in enumerate(tracks, 1):
        for level, run in groupby(track.fixes, key=lambda f: f.level):
            ids = []
            for f in run:
                lat, lon = place(f.x, f.y, f.level)
                node = doc.add("node", [
                    ("level", str(f.level)), ("osmAG:WiFi:Fix:aps", str(len(f.aps_used))),
                    ("osmAG:WiFi:Fix:level", str(f.level)), ("osmAG:WiFi:Fix:sigma_m", f"{f.sigma_m:.2f}"),
                    ("osmAG:node:type", "fix"),
                ], lat=lat, lon=lon)
                ids.append(node.id)
            if len(ids) > 1:
                doc.add("way", [("level", str(level)), ("name", f"track {k}")], refs=ids)
    return doc


def odometry_csv(time_ns: Sequence[int], xy: Sequence[Sequence[float]]) -> bytes:
    """Positions in a frame of their own, as ``track --odometry`` reads them: timestamp_ns, x, y (m)."""
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(["timestamp_ns", "x", "y"])
    for t, p in zip(time_ns, xy, strict=True):
        w.writerow([int(t), f"{p[0]:.3f}", f"{p[1]:.3f}"])
    return out.getvalue().encode()
