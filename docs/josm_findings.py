"""Print what JOSM's own validator reports on maps, with the osmAG files installed: a Markdown table.

What a mapper sees in JOSM 18646's Validation results after pressing Validate,
with Preferences > Data validator > Tests > *Show informational level* ticked:
every test enabled by default, JOSM's default presets, tag checker rules and
paint style, plus our three files (``osmag-tool josm export``). JOSM runs
headless in one JVM; the counts are findings (one per object and message),
grouped by message with numbers left out ("Numeric name: N."), and our own
rules' findings grouped by code.

    python docs/josm_findings.py [MAP.osm ...] [--without-ours]

Without maps it reads the three published files in ../shared/data/shanghaitech/.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # this checkout's package

from osmag_wifi_spec.josm.generate import export  # noqa: E402

DATA = ROOT.parent / "shared" / "data" / "shanghaitech"
REAL_FILES = ("base_map.osm", "AP_MAP.osm", "FingerprintedAreas.osm")
JOSM_JAR = "/usr/share/josm/josm.jar"

HARNESS = r"""
import java.io.InputStream;
import java.io.PrintWriter;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Paths;
import java.util.ArrayList;
import java.util.Collection;
import java.util.List;

import org.openstreetmap.josm.data.osm.DataSet;
import org.openstreetmap.josm.data.preferences.JosmBaseDirectories;
import org.openstreetmap.josm.data.preferences.JosmUrls;
import org.openstreetmap.josm.data.preferences.sources.MapPaintPrefHelper;
import org.openstreetmap.josm.data.preferences.sources.PresetPrefHelper;
import org.openstreetmap.josm.data.preferences.sources.SourceEntry;
import org.openstreetmap.josm.data.preferences.sources.SourceType;
import org.openstreetmap.josm.data.preferences.sources.ValidatorPrefHelper;
import org.openstreetmap.josm.data.projection.ProjectionRegistry;
import org.openstreetmap.josm.data.projection.Projections;
import org.openstreetmap.josm.data.validation.OsmValidator;
import org.openstreetmap.josm.data.validation.Test;
import org.openstreetmap.josm.data.validation.TestError;
import org.openstreetmap.josm.gui.mappaint.MapPaintStyles;
import org.openstreetmap.josm.gui.progress.NullProgressMonitor;
import org.openstreetmap.josm.gui.tagging.presets.TaggingPresets;
import org.openstreetmap.josm.io.NetworkManager;
import org.openstreetmap.josm.io.OnlineResource;
import org.openstreetmap.josm.io.OsmReader;
import org.openstreetmap.josm.spi.preferences.Config;
import org.openstreetmap.josm.spi.preferences.MemoryPreferences;

/** Args: folder of our three files ("-": none), output file, .osm files. Writes file, severity, test, message. */
public class JosmFindings {
    static SourceEntry ours(SourceType type, String url) {
        return new SourceEntry(type, url, null, "osmAG WiFi", true);
    }

    public static void main(String[] args) throws Exception {
        Config.setBaseDirectoriesProvider(JosmBaseDirectories.getInstance());
        Config.setPreferencesInstance(new MemoryPreferences());
        Config.setUrlsProvider(JosmUrls.getInstance());
        ProjectionRegistry.setProjection(Projections.getProjectionByCode("EPSG:3857"));
        NetworkManager.setOffline(OnlineResource.ALL);  // as josm --offline=all: no waiting for the network
        // JOSM's defaults, and ours added with the + buttons of Preferences.
        List<SourceEntry> presets = new ArrayList<>(PresetPrefHelper.INSTANCE.getDefault());
        List<SourceEntry> styles = new ArrayList<>(MapPaintPrefHelper.INSTANCE.getDefault());
        List<SourceEntry> rules = new ArrayList<>(ValidatorPrefHelper.INSTANCE.getDefault());
        if (!args[0].equals("-")) {
            presets.add(ours(SourceType.TAGGING_PRESET, args[0] + "/osmag-wifi.presets.xml"));
            styles.add(ours(SourceType.MAP_PAINT_STYLE, args[0] + "/osmag-wifi.mapcss"));
            rules.add(ours(SourceType.TAGCHECKER_RULE, args[0] + "/osmag-wifi.validator.mapcss"));
        }
        PresetPrefHelper.INSTANCE.put(presets);
        MapPaintPrefHelper.INSTANCE.put(styles);
        ValidatorPrefHelper.INSTANCE.put(rules);
        Config.getPref().putBoolean("validator.other", true);  // Show informational level
        TaggingPresets.readFromPreferences();
        MapPaintStyles.readFromPreferences();  // "Overlapping Areas" asks the style what it draws as an area
        OsmValidator.initialize();
        Collection<Test> tests = OsmValidator.getEnabledTests(false);
        OsmValidator.initializeTests(tests);
        try (PrintWriter out = new PrintWriter(Files.newBufferedWriter(Paths.get(args[1]), StandardCharsets.UTF_8))) {
            for (int f = 2; f < args.length; f++) {
                DataSet ds;
                try (InputStream in = Files.newInputStream(Paths.get(args[f]))) {
                    ds = OsmReader.parseDataSet(in, NullProgressMonitor.INSTANCE);
                }
                for (Test t : tests) {
                    t.setBeforeUpload(false);
                    t.setPartialSelection(false);
                    t.startTest(NullProgressMonitor.INSTANCE);
                    t.visit(ds.allPrimitives());
                    t.endTest();
                    for (TestError e : t.getErrors())
                        out.println(String.join("\t", args[f], e.getSeverity().name(), t.getName(),
                                                e.getMessage().replace('\t', ' ').replace('\n', ' ')));
                    t.clear();
                }
            }
        }
        System.exit(0);  // JOSM leaves a non-daemon thread running
    }
}
"""

SEVERITY = {"ERROR": "error", "WARNING": "warning", "OTHER": "info"}


def findings(maps: list[Path], *, ours: bool) -> dict[tuple[str, str, str], dict[Path, int]]:
    """(severity, JOSM test, message) -> map -> count."""
    import re

    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        export(d / "osmag-josm")
        (d / "JosmFindings.java").write_text(HARNESS, encoding="utf-8")
        # Java ignores $HOME: JOSM's folders go to the temporary one through these two properties.
        proc = subprocess.run(["java", "-Djava.awt.headless=true", f"-Djosm.home={d}", f"-Duser.home={d}",
                               "-cp", JOSM_JAR, str(d / "JosmFindings.java"), str(d / "osmag-josm") if ours else "-",
                               str(d / "findings.tsv"), *map(str, maps)], capture_output=True, text=True, check=False,
                              env={"HOME": tmp, "PATH": "/usr/bin:/bin"})
        if proc.returncode != 0:
            raise SystemExit(proc.stdout[-3000:] + proc.stderr[-3000:])
        lines = (d / "findings.tsv").read_text(encoding="utf-8").splitlines()
    out: dict[tuple[str, str, str], dict[Path, int]] = defaultdict(lambda: defaultdict(int))
    for line in lines:
        path, severity, test, message = line.split("\t")
        code = re.match(r"osmAG ([A-Z_]+):", message)
        message = f"osmAG {code.group(1)}" if code else re.sub(r"[0-9]+", "N", message)
        out[(SEVERITY[severity], test, message)][Path(path)] += 1
    return out


def main() -> None:
    """Run JOSM's validator on the maps and print the table, largest counts first."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("maps", nargs="*", type=Path)
    ap.add_argument("--without-ours", action="store_true", help="JOSM's defaults only, without our three files")
    args = ap.parse_args()
    maps = args.maps or [DATA / name for name in REAL_FILES]
    table = findings(maps, ours=not args.without_ours)
    print("| JOSM's message | severity | JOSM test | " + " | ".join(f"`{m.name}`" for m in maps) + " |")
    print("| --- | --- | --- | " + " | ".join("---:" for _ in maps) + " |")
    for (severity, test, message), counts in sorted(table.items(), key=lambda kv: -sum(kv[1].values())):
        cells = " | ".join(f"{counts.get(m, 0):,}" for m in maps)
        print(f"| {message} | {severity} | {test} | {cells} |")


if __name__ == "__main__":
    main()
