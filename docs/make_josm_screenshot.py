"""Make docs/images/josm_style.png: JOSM's headless renderer with our paint style, on one level of the real data.

The real files stack their levels on the same coordinates, so the picture is
drawn from one file holding the root node, the areas, passages and APs of
one level of AP_MAP.osm and the fingerprints of that floor from
FingerprintedAreas.osm.

    python docs/make_josm_screenshot.py [--level 1]
"""

from __future__ import annotations

import argparse
import subprocess
import tempfile
from pathlib import Path
from xml.sax.saxutils import quoteattr

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.io.osm_xml import OsmElement
from osmag_wifi_spec.josm.generate import export
from osmag_wifi_spec.model.wifi import parse_level

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data" / "shanghaitech"
JOSM_JAR = "/usr/share/josm/josm.jar"
BOUNDS = "121.58985,31.17865,121.59100,31.17932"  # building C1, west wing


def one_level(level: int, sources: list[Path]) -> str:
    """One .osm file of everything on ``level`` in ``sources``, plus the root node."""
    nodes: dict[int, OsmElement] = {}
    keep: set[int] = set()
    ways: dict[int, OsmElement] = {}
    for src in sources:
        doc = read_osm(src)
        for n in doc.elements("node"):
            nodes[n.id] = n
            on_level = parse_level(n.get("osmAG:WiFi:AP:level") or n.get("osmAG:WiFi:Fingerprint:Floor")) == level
            if n.get("name") == "root" or (n.get("osmAG:node:type") and on_level):
                keep.add(n.id)
        for w in doc.elements("way") if src == sources[0] else ():  # the building from the first file only
            if parse_level(w.get("level")) == level:
                ways[w.id] = w
                keep.update(int(r) for r in w.refs)

    def tags(el: OsmElement) -> str:
        return "".join(f"<tag k={quoteattr(k)} v={quoteattr(v)} />" for k, v in el.tags)

    lines = ["<?xml version='1.0' encoding='UTF-8'?>", "<osm version='0.6' upload='never'>"]
    lines += [f"  <node id='{i}' lat='{nodes[i].attrs['lat']}' lon='{nodes[i].attrs['lon']}'>{tags(nodes[i])}</node>"
              for i in sorted(keep, reverse=True)]
    lines += [f"  <way id='{w.id}'>{''.join(f'<nd ref={quoteattr(r)} />' for r in w.refs)}{tags(w)}</way>"
              for w in ways.values()]
    return "\n".join([*lines, "</osm>", ""])


def main() -> None:
    """Export the style, extract the level, render it with JOSM."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--level", type=int, default=1)
    ap.add_argument("-o", "--output", type=Path, default=ROOT / "docs" / "images" / "josm_style.png")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        export(d)
        data = d / "level.osm"
        data.write_text(one_level(args.level, [DATA / "AP_MAP.osm", DATA / "FingerprintedAreas.osm"]),
                        encoding="utf-8")
        # Java ignores $HOME: JOSM's folders go to the temporary one through these two properties.
        subprocess.run(["java", "-Djava.awt.headless=true", f"-Djosm.home={d}", f"-Duser.home={d}",
                        "-jar", JOSM_JAR, "render", "-i", str(data),
                        "-s", str(d / "osmag-wifi.mapcss"), "-o", str(args.output), "--zoom", "20",
                        "--bounds", BOUNDS], check=True, capture_output=True, env={"HOME": tmp, "PATH": "/usr/bin"})
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
