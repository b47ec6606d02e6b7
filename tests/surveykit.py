"""Export a map's fingerprints as a robot survey (JSON-lines scans and CSV poses), for import round trips."""

from __future__ import annotations

import json
import math
from pathlib import Path

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.wifi import Fingerprint


def timed(m: OsmAgMap) -> list[Fingerprint]:
    """The fingerprints of ``m`` in time order (they must carry time_start_ns)."""
    return sorted(m.fingerprints, key=lambda fp: int(fp.tags["time_start_ns"]))


def export_survey(m: OsmAgMap, scans: Path, poses: Path) -> int:
    """One scan line and one pose row per fingerprint, at its time_start_ns; returns the count."""
    fps = timed(m)
    with scans.open("w", encoding="utf-8") as out:
        for fp in fps:
            readings = [{"bssid": b, "rssi": float(r), **({} if math.isnan(f) else {"freq": int(f)})}
                        for b, r, f in zip(fp.bssids, fp.rssi, fp.freq, strict=True)]
            out.write(json.dumps({"timestamp_ns": int(fp.tags["time_start_ns"]), "readings": readings}) + "\n")
    with poses.open("w", encoding="utf-8") as out:
        out.write("timestamp_ns,x,y,yaw,level\n")
        for fp in fps:
            out.write(f"{fp.tags['time_start_ns']},{fp.x!r},{fp.y!r},{fp.tags.get('osmAG:WiFi:Yaw', '0')},"
                      f"{fp.level}\n")
    return len(fps)


def strip_fingerprints(src: Path, dst: Path) -> Path:
    """``src`` without its fingerprint nodes."""
    doc = read_osm(src)
    for fp in OsmAgMap.from_document(doc).fingerprints:
        doc.remove(fp.element)
    doc.write(dst)
    return dst
