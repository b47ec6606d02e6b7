"""Make the JOSM pictures of the docs (docs/guide/josm.md), on one level of a map.

docs/images/josm_style.png: JOSM's headless renderer with our paint style, on
one level of the real data. The real files stack their levels on the same
coordinates, so the picture is drawn from one file holding the root node, the
areas, passages and APs of one level of AP_MAP.osm and the fingerprints of
that floor from FingerprintedAreas.osm.

docs/images/josm_gui.png (``--gui``): JOSM's own window under Xvfb with our
presets, style and rules installed, on one level of samples/building.osm,
with an access point selected (the Selection list names it by our preset's
name template).

    python docs/make_josm_screenshot.py [--level 1] [--gui]
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from xml.sax.saxutils import quoteattr

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # this checkout's package, and the JOSM window driver of the tests

from osmag_wifi_spec.io.osm_reader import read_osm  # noqa: E402
from osmag_wifi_spec.io.osm_xml import OsmElement  # noqa: E402
from osmag_wifi_spec.josm.generate import export  # noqa: E402
from osmag_wifi_spec.model.wifi import parse_level  # noqa: E402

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


#: Our style's access-point blue, to find one to select, and JOSM's colour of the selection.
AP_BLUE = "#2166ac"
SELECTED = "#ff0000"


def gui(level: int, output: Path) -> None:
    """Open one level of the sample in JOSM's window, select an access point, take a screenshot."""
    import numpy as np

    from tests import josm

    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        export(d / "osmag-josm")
        data = d / f"building-level-{level}.osm"
        data.write_text(one_level(level, [ROOT / "samples" / "building.osm"]), encoding="utf-8")
        with josm.josm_window(data, d / "osmag-josm", d) as window:
            shot = window.wait_for(lambda rgb: josm.has_colour(rgb, AP_BLUE))
            target = [int(AP_BLUE[i:i + 2], 16) for i in (1, 3, 5)]
            ys, xs = np.nonzero((josm.pixels(shot) == target).all(axis=-1))
            if xs.size == 0:
                raise SystemExit(f"JOSM drew no access point: see {shot} and {window.log}")
            first = xs.argmin()  # the leftmost AP: the pixels of its hexagon around the leftmost blue one
            near = (abs(xs - xs[first]) < 10) & (abs(ys - ys[first]) < 10)
            for _ in range(3):  # a click while JOSM is still busy starting up can go unseen
                window.click(int(xs[near].mean()), int(ys[near].mean()))
                if josm.has_colour(josm.pixels(window.wait_for(lambda rgb: josm.has_colour(rgb, SELECTED),
                                                               timeout=10)), SELECTED):
                    break
            shutil.copyfile(window.settled(), output)


def main() -> None:
    """Export the files, extract the level, render it with JOSM (or show it in JOSM's window)."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--level", type=int, default=1)
    ap.add_argument("--gui", action="store_true", help="JOSM's window on the sample instead of the headless render")
    ap.add_argument("-o", "--output", type=Path)
    args = ap.parse_args()
    if args.gui:
        output = args.output or ROOT / "docs" / "images" / "josm_gui.png"
        gui(args.level, output)
        print(f"wrote {output}")
        return
    args.output = args.output or ROOT / "docs" / "images" / "josm_style.png"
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
