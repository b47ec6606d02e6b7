import java.io.InputStream;
import java.io.PrintWriter;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.nio.file.Paths;
import java.util.ArrayList;
import java.util.HashMap;
import java.util.LinkedHashMap;
import java.util.List;
import java.util.Map;
import java.util.regex.Matcher;
import java.util.regex.Pattern;

import org.openstreetmap.josm.command.Command;
import org.openstreetmap.josm.data.osm.DataSet;
import org.openstreetmap.josm.data.osm.OsmPrimitive;
import org.openstreetmap.josm.data.osm.PrimitiveId;
import org.openstreetmap.josm.data.preferences.JosmBaseDirectories;
import org.openstreetmap.josm.data.preferences.JosmUrls;
import org.openstreetmap.josm.data.projection.ProjectionRegistry;
import org.openstreetmap.josm.data.projection.Projections;
import org.openstreetmap.josm.data.validation.TestError;
import org.openstreetmap.josm.data.validation.tests.MapCSSTagChecker;
import org.openstreetmap.josm.gui.progress.NullProgressMonitor;
import org.openstreetmap.josm.io.OsmReader;
import org.openstreetmap.josm.io.OsmWriter;
import org.openstreetmap.josm.io.OsmWriterFactory;
import org.openstreetmap.josm.spi.preferences.Config;
import org.openstreetmap.josm.spi.preferences.MemoryPreferences;

/**
 * Press JOSM's Fix button: for each file and each rule group with a fix, read the file, run the
 * tag checker with one rules file, apply every fix of that group as the validator panel's Fix does,
 * and save the result with JOSM's own writer.
 *
 * Usage: PressFix RULES.mapcss OUT_DIR FILE...
 * Writes OUT_DIR/N.osm and OUT_DIR/N.ids (file id -> written id) per fixed group, and
 * OUT_DIR/fixes.tsv: N, file, group code, findings of the group, fixes applied.
 */
public class PressFix {
    static final Pattern CODE = Pattern.compile("^osmAG ([A-Z_]+): ");

    static final class Reader extends OsmReader {
        DataSet read(String path) throws Exception {
            try (InputStream in = Files.newInputStream(Paths.get(path))) {
                return doParseDataSet(in, NullProgressMonitor.INSTANCE);
            }
        }
        Map<PrimitiveId, OsmPrimitive> ids() {
            return externalIdMap;
        }
    }

    static String code(TestError e) {
        Matcher m = CODE.matcher(e.getMessage());
        return m.find() ? m.group(1) : null;
    }

    static List<TestError> check(MapCSSTagChecker checker, DataSet ds) {
        checker.startTest(NullProgressMonitor.INSTANCE);
        checker.visit(ds.allPrimitives());
        checker.endTest();
        List<TestError> errors = new ArrayList<>(checker.getErrors());
        checker.clear();
        return errors;
    }

    public static void main(String[] args) throws Exception {
        Config.setBaseDirectoriesProvider(JosmBaseDirectories.getInstance());
        Config.setPreferencesInstance(new MemoryPreferences());
        Config.setUrlsProvider(JosmUrls.getInstance());
        ProjectionRegistry.setProjection(Projections.getProjectionByCode("EPSG:3857"));
        Map<String, String> entry = new HashMap<>(Map.of("url", args[0], "title", "osmAG WiFi", "active", "true"));
        Config.getPref().putListOfMaps(MapCSSTagChecker.ENTRIES_PREF_KEY, new ArrayList<>(List.of(entry)));
        Config.getPref().putBoolean("validator.other", true);
        MapCSSTagChecker checker = new MapCSSTagChecker();
        checker.initialize();
        Path outDir = Paths.get(args[1]);
        int n = 0;
        try (PrintWriter log = new PrintWriter(Files.newBufferedWriter(outDir.resolve("fixes.tsv"), StandardCharsets.UTF_8))) {
            for (int f = 2; f < args.length; f++) {
                String file = args[f];
                DataSet first;
                try {
                    first = new Reader().read(file);
                } catch (Exception e) {
                    continue;  // JOSM refuses the file; the other tests say which
                }
                Map<String, Boolean> groups = new LinkedHashMap<>();
                for (TestError e : check(checker, first)) {
                    if (e.isFixable() && code(e) != null) groups.put(code(e), true);
                }
                for (String group : groups.keySet()) {
                    Reader reader = new Reader();
                    DataSet ds = reader.read(file);
                    int found = 0, fixed = 0;
                    for (TestError e : check(checker, ds)) {
                        if (!group.equals(code(e))) continue;
                        found++;
                        // As the validator panel's Fix: skip findings whose objects are gone.
                        if (!e.isFixable() || e.getPrimitives().stream().anyMatch(p -> p.isDeleted() || p.getDataSet() == null)) continue;
                        Command fix = e.getFix();
                        if (fix != null && fix.executeCommand()) fixed++;
                    }
                    n++;
                    try (PrintWriter pw = new PrintWriter(Files.newBufferedWriter(outDir.resolve(n + ".osm"), StandardCharsets.UTF_8));
                         OsmWriter w = OsmWriterFactory.createOsmWriter(pw, false, "0.6")) {
                        w.write(ds);
                    }
                    try (PrintWriter pw = new PrintWriter(Files.newBufferedWriter(outDir.resolve(n + ".ids"), StandardCharsets.UTF_8))) {
                        reader.ids().forEach((id, p) -> pw.println(id.getType().getAPIName() + "/" + id.getUniqueId() + "\t"
                            + p.getType().getAPIName() + "/" + p.getUniqueId()));
                    }
                    log.println(String.join("\t", Integer.toString(n), file, group, Integer.toString(found), Integer.toString(fixed)));
                }
            }
        }
        System.exit(0);  // JOSM leaves a non-daemon thread running
    }
}
