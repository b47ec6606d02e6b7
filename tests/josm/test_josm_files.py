"""The JOSM files: generated from the spec, shipped, exported, and checked in JOSM itself.

JOSM 18646's ``validate`` command keeps its preferences in memory: it reads
no preferences.xml, and its hidden ``--load-preferences`` option fails before
it applies anything. So our rules run on data through a small Java program
(:data:`HARNESS`) that does what the GUI does: it stores our file as the only
entry of the preference behind Preferences > Data Validator > Tag checker
rules, lets JOSM's MapCSSTagChecker load it from there, reads each file with
JOSM's OsmReader and runs the checker on every object. The rules' own
assertions run through the real ``java -jar josm.jar validate -i FILE``.
Our presets load the same way (:data:`PRESETS_HARNESS`): as the entry after
JOSM's internal preset in ``taggingpreset.entries``, for JOSM's own tag
checker (which keys it knows) and name formatter (how its lists name nodes).
"""

from __future__ import annotations

import dataclasses
import doctest
import errno
import json
import os
import re
import struct
import subprocess
import sys
import zipfile
from collections import Counter, defaultdict
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from lxml import etree
from typer.testing import CliRunner

from osmag_wifi_spec.io.osm_reader import read_osm
from osmag_wifi_spec.io.osm_xml import OsmDocument
from osmag_wifi_spec.josm import export, generated, rules, shipped, style
from osmag_wifi_spec.josm.keys import MAX_LIST_INDEX, MAX_READING_INDEX, band_spellings, fill
from osmag_wifi_spec.josm.mapcss import alternation
from osmag_wifi_spec.josm.presets import NAMESPACE
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.spec.keys import KeyStatus, key_table
from osmag_wifi_spec.tools.main import app
from osmag_wifi_spec.validators import RULES, validate_map, validate_path
from tests import josm
from tests.conftest import REAL_DATA, REAL_FILES, ROOT, SAMPLES

REGENERATE = "regenerate them with: python -m osmag_wifi_spec.josm.generate"
INVALID = SAMPLES / "invalid"
EXPECTED = {name: spec["code"] for name, spec in json.loads((INVALID / "EXPECTED.json").read_text("utf-8")).items()
            if "code" in spec}
GROUP = re.compile(r"osmAG ([A-Z_]+): ")


# -- generation ---------------------------------------------------------------------------------


def test_shipped_files_are_what_the_spec_generates() -> None:
    assert list(shipped()) == ["osmag-wifi.presets.xml", "osmag-wifi.mapcss", "osmag-wifi.validator.mapcss"]
    for name, text in generated().items():
        assert shipped()[name] == text, f"osmag_wifi_spec/josm/data/{name} is stale; {REGENERATE}"


def test_every_rule_of_the_python_validator_is_in_mapcss_or_listed_as_python_only() -> None:
    covered = set(rules.covered_codes())
    assert covered.isdisjoint(rules.PYTHON_ONLY)
    assert covered | set(rules.PYTHON_ONLY) == set(RULES), "classify every new rule"
    assert set(rules.PARTLY) <= covered
    assert {"AREA_NOT_CLOSED", "LEVEL_NOT_INTEGER", "AREA_TYPE_UNKNOWN", "BSSID_INVALID", "RSSI_OUT_OF_RANGE",
            "READING_INCOMPLETE", "KEY_ALIAS"} <= covered


def test_placeholders_point_at_plain_key_conditions() -> None:
    checks = rules.checks()
    # Placeholders must point at plain key (or key=value) conditions: JOSM would put a regex there.
    for check in checks:
        for selector in check.selectors:
            conditions = re.findall(r'\[(?:[^\]"/]|"(?:[^"\\]|\\.)*"|/(?:[^/\\]|\\.)*/)*\]', selector)
            if "." in selector.split("[", 1)[0]:
                conditions.insert(0, "the class")  # a class is condition 0
            for n in map(int, re.findall(r"\{(\d+)\.(?:key|value)\}", check.message + "".join(check.fixes))):
                assert re.fullmatch(r'\[!?"[^"]+"(?:="[^"]*")?\]', conditions[n]), (check.code, selector, n)


def _alias_keys() -> dict[str, str]:
    """Every alias key the key table resolves, over the covered indices, by the Python resolver."""
    t = key_table()
    out = {}
    templates = {a for s in t.specs for a in (s.key, *s.aliases)}
    for template in templates:
        for band in [b for names in band_spellings().values() for b in names] if "<band>" in template else [""]:
            for i in ("0", "1", str(MAX_READING_INDEX)) if "<i>" in template else [""]:
                for k in ("0", str(MAX_LIST_INDEX)) if "<k>" in template else [""]:
                    key = fill(template, {"band": band, "i": i, "k": k})
                    r = t.resolve(key)
                    objects = set(r.spec.objects) if r.spec else set()
                    if r.status is KeyStatus.ALIAS and objects & {"fingerprint", "AP", "area", "passage"}:
                        assert r.canonical is not None
                        out[key] = r.canonical
    return out


def test_every_alias_has_a_rule_renaming_it_to_its_canonical_key() -> None:
    fixed: dict[str, str] = {}
    for check in rules.checks():
        if check.code == "KEY_ALIAS":
            assert check.fixes == ('fixChangeKey: "{1.key} => {2.key}"',)
            for selector in check.selectors:
                alias, canonical = re.findall(r'\[!?"([^"]+)"\]', selector)[:2]
                fixed[alias] = canonical
    aliases = _alias_keys()
    assert len(aliases) > 30 and "osmAG:WIFI:RSSI:1" in aliases and "osmAG:areatype" in aliases
    for alias, canonical in aliases.items():
        assert fixed.get(alias) == canonical, alias


def _python_codes(example: rules.Example) -> set[str]:
    """The codes osmag-tool validate reports on the example object, in a map with a root node."""
    doc = OsmDocument.new()
    doc.add("node", [("name", "root")], lat=31.0, lon=121.0)
    if example.osm_type == "node":
        el = doc.add("node", example.tags, lat=31.0001, lon=121.0001)
    else:
        # JOSM's assertion ways are open 2-node ways.
        a = doc.add("node", [], lat=31.0001, lon=121.0001)
        b = doc.add("node", [], lat=31.0002, lon=121.0001)
        el = doc.add("way", example.tags, refs=[a.id, b.id])
    return {f.code for f in validate_map(OsmAgMap.from_document(doc)).findings if f.element == el.ref}


def test_the_python_validator_agrees_with_every_rule_example() -> None:
    for check in rules.checks():
        for example in check.matches:
            assert check.code in _python_codes(example), (check.code, example.assertion())
        for example in check.misses:
            assert check.code not in _python_codes(example), (check.code, example.assertion())
        for example in check.gaps:
            assert check.code in _python_codes(example), (check.code, example.assertion())


def test_the_examples_in_the_generator_docs_hold() -> None:
    from osmag_wifi_spec.josm import keys, mapcss

    for module in (mapcss, keys):
        assert doctest.testmod(module).failed == 0, module.__name__


@settings(max_examples=200, deadline=None)
@given(st.sets(st.text(alphabet="ab.:()[]|?*+1\\-", max_size=6), min_size=1, max_size=12),
       st.lists(st.text(alphabet="ab.:()[]|?*+1\\-", max_size=6), max_size=10))
def test_alternation_matches_exactly_its_words(words: set[str], others: list[str]) -> None:
    pattern = re.compile(alternation(words))
    for w in [*words, *others]:
        assert bool(pattern.fullmatch(w)) == (w in words), (sorted(words), w, pattern.pattern)


def _preset_items() -> dict[str, etree._Element]:
    root = etree.fromstring(generated()["osmag-wifi.presets.xml"].encode("utf-8"))
    return {item.get("name"): item for item in root.iter(f"{{{NAMESPACE}}}item")}


def test_presets_use_canonical_keys_and_the_spec_values() -> None:
    items = _preset_items()
    every_index = {"WiFi access point: BSSIDs 0-15 per band", "WiFi fingerprint: readings 0-127",
                   "Map origin (root): per-band model"}
    assert set(items) == {"Area", "Passage (door)", "Furniture", "WiFi access point", "WiFi fingerprint", "WiFi fix",
                          "Map origin (root)", *every_index}
    t = key_table()
    for name, item in items.items():
        for field in item:
            key = field.get("key")
            if key is None or key == "name":
                continue
            r = t.resolve(key)
            assert r.status is KeyStatus.CANONICAL, (name, key)
            if field.tag == f"{{{NAMESPACE}}}combo":
                assert field.get("values").split(",") == list(r.spec.values), key
    ns = {"p": NAMESPACE}
    area = items["Area"]
    assert area.get("type") == "closedway"
    assert area.find("p:key", ns).attrib == {"key": "osmAG:type", "value": "area"}
    assert area.find("p:combo[@key='osmAG:areaType']", ns).get("values") == "room,corridor,structure,stairs,elevator"
    assert area.find("p:text[@key='level']", ns).get("auto_increment") == "-1,+1"
    passage = items["Passage (door)"]
    assert {f.get("key") for f in passage} >= {"osmAG:type", "osmAG:from", "osmAG:to", "level",
                                               "osmAG:passage_type", "osmAG:passage_status"}
    # The osmAG standard's furniture: no osmAG:type, so JOSM knows it by its type key.
    furniture = items["Furniture"]
    assert furniture.find("p:text[@key='osmAG:furniture_type']", ns).get("match") == "key"
    assert {f.get("key") for f in furniture} - {None} == {"osmAG:furniture_name", "osmAG:furniture_type",
                                                 "osmAG:furniture_status", "osmAG:parent"}
    ap = items["WiFi access point"]
    assert ap.find("p:key", ns).attrib == {"key": "osmAG:node:type", "value": "AP"}
    assert {f.get("key") for f in ap} >= {"osmAG:WiFi:AP:level", "osmAG:WiFi:BSSID:5G:0", "osmAG:WiFi:BSSID:2G4:0"}
    fp = items["WiFi fingerprint"]
    assert {f.get("key") for f in fp} >= {"osmAG:WiFi:Fingerprint:Floor", "osmAG:WiFi:RSSI:1", "osmAG:WiFi:Freq:1"}
    assert fp.find("p:check", ns).get("key") == "osmAG:WiFi:Learn"
    fix = items["WiFi fix"]
    assert fix.get("type") == "node"
    assert fix.find("p:key", ns).attrib == {"key": "osmAG:node:type", "value": "fix"}
    assert [f.get("key") for f in fix.iterfind("p:text", ns)][:3] == [
        "osmAG:WiFi:Fix:level", "osmAG:WiFi:Fix:sigma_m", "osmAG:WiFi:Fix:aps"]
    # The OSM level that JOSM's level buttons read, once on each WiFi form.
    for item in (ap, fp, fix):
        assert [f.get("key") for f in item].count("level") == 1, item.get("name")
    # Every index of the templated keys, in forms of their own (a group) so that the main ones stay short.
    every = {name: [f.get("key") for f in items[name].iterfind("p:text", ns)] for name in every_index}
    assert every["WiFi fingerprint: readings 0-127"] == [
        f"osmAG:WiFi:{k}:{i}" for i in range(MAX_READING_INDEX + 1) for k in ("BSSID", "RSSI", "Freq")]
    assert every["WiFi access point: BSSIDs 0-15 per band"] == [
        f"osmAG:WiFi:BSSID:{band}:{k}" for band in ("2G4", "5G", "6G") for k in range(MAX_LIST_INDEX + 1)]
    assert len(every["Map origin (root): per-band model"]) == 3 * 12
    for name in every_index:
        # Free text without a default: JOSM checks no values of these keys against the presets.
        assert all(set(f.attrib) == {"key", "text"} for f in items[name].iterfind("p:text", ns)), name
        assert items[name].getparent().get("name") == "Every index"


# -- the command --------------------------------------------------------------------------------


def test_export_writes_the_three_files_and_keeps_existing_ones(runner: CliRunner, tmp_path: Path) -> None:
    folder = tmp_path / "osmag-josm"
    result = runner.invoke(app, ["josm", "export", str(folder)])
    assert result.exit_code == 0, result.output
    assert result.stdout.startswith("Wrote 3 JOSM files for the osmAG WiFi tag specification 1.0:")
    for name, text in shipped().items():
        assert (folder / name).read_text("utf-8") == text
        assert str(folder / name) in result.stdout
    # The tabs of JOSM 18646's Preferences: it has no "Map Settings" page.
    for line, where in zip(result.stdout.splitlines()[1:], ("tagging presets: Preferences > Tagging Presets",
                                                            "paint style: Preferences > Map Paint Styles",
                                                            "validator rules: Preferences > Data validator > "
                                                            "Tag checker rules"), strict=True):
        assert line.endswith(where), line
    assert "Map Settings" not in result.stdout
    (folder / "osmag-wifi.mapcss").write_text("edited", encoding="utf-8")
    again = runner.invoke(app, ["josm", "export", str(folder)])
    assert again.exit_code == 2, again.output
    assert "output file exists (pass --overwrite to replace it)" in again.stderr
    assert (folder / "osmag-wifi.mapcss").read_text("utf-8") == "edited"
    forced = runner.invoke(app, ["josm", "export", str(folder), "--overwrite"])
    assert forced.exit_code == 0, forced.output
    assert (folder / "osmag-wifi.mapcss").read_text("utf-8") == shipped()["osmag-wifi.mapcss"]
    assert sorted(p.name for p in folder.iterdir()) == sorted(shipped())  # no temporary files left


def test_export_writes_the_three_files_or_none(runner: CliRunner, tmp_path: Path,
                                              monkeypatch: pytest.MonkeyPatch) -> None:
    synced: list[int] = []
    real_fsync = os.fsync

    def fsync(fd: int) -> None:  # the disk fills up at the third file
        synced.append(fd)
        if len(synced) == 3:
            raise OSError(errno.ENOSPC, "No space left on device")
        real_fsync(fd)

    monkeypatch.setattr(os, "fsync", fsync)
    result = runner.invoke(app, ["josm", "export", str(tmp_path)])
    assert result.exit_code == 2, result.output
    assert result.stderr == f"Error: {tmp_path / 'osmag-wifi.validator.mapcss'}: cannot write: No space left on device\n"
    assert os.listdir(tmp_path) == [], "none of the three, and no temporary file"


def test_export_into_a_file_is_a_usage_error(runner: CliRunner, tmp_path: Path) -> None:
    (tmp_path / "f").write_text("x", encoding="utf-8")
    result = runner.invoke(app, ["josm", "export", str(tmp_path / "f")])
    assert result.exit_code == 2
    assert "is a file, not a folder" in result.stderr and "Traceback" not in result.output
    help_text = runner.invoke(app, ["josm", "export", "--help"])
    assert help_text.exit_code == 0 and "Tag checker rules" in help_text.stdout and "Exit codes" in help_text.stdout
    assert "Map Settings" not in help_text.stdout


def test_export_into_a_link_to_a_missing_folder_says_so(runner: CliRunner, tmp_path: Path) -> None:
    link = tmp_path / "presets"
    link.symlink_to(tmp_path / "gone")
    result = runner.invoke(app, ["josm", "export", str(link)])
    assert result.exit_code == 2
    assert result.stderr == (f"Error: {link}: is a symbolic link to {tmp_path / 'gone'}, which does not exist "
                             "(create that folder first, or give another)\n")


def test_export_into_an_empty_name_is_a_usage_error(runner: CliRunner, tmp_path: Path,
                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)  # "" once meant the current folder
    result = runner.invoke(app, ["josm", "export", ""])
    assert result.exit_code == 2, result.output
    assert "Invalid value for DIR: the folder name is empty" in " ".join(result.output.replace("│", " ").split())
    assert list(tmp_path.iterdir()) == []


def test_josm_files_ship_in_the_wheel(wheel: Path) -> None:
    names = zipfile.ZipFile(wheel).namelist()
    for name in shipped():
        assert f"osmag_wifi_spec/josm/data/{name}" in names


# -- in JOSM ------------------------------------------------------------------------------------

HARNESS = r"""
import java.io.InputStream;
import java.io.PrintWriter;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Paths;
import java.util.ArrayList;
import java.util.HashMap;
import java.util.List;
import java.util.Map;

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
import org.openstreetmap.josm.spi.preferences.Config;
import org.openstreetmap.josm.spi.preferences.MemoryPreferences;

/** Run JOSM's tag checker with one rules file on .osm files: file, severity, element (file id), message, text. */
public class TagCheck {
    static final class Reader extends OsmReader {
        DataSet read(String path) throws Exception {
            try (InputStream in = Files.newInputStream(Paths.get(path))) {
                return doParseDataSet(in, NullProgressMonitor.INSTANCE);
            }
        }
        // JOSM renumbers negative ids on reading; report the ids the file has.
        Map<OsmPrimitive, PrimitiveId> fileIds() {
            Map<OsmPrimitive, PrimitiveId> out = new HashMap<>();
            externalIdMap.forEach((id, p) -> out.put(p, id));
            return out;
        }
    }

    static String clean(String s) {
        return s == null ? "" : s.replace('\t', ' ').replace('\n', ' ');
    }

    public static void main(String[] args) throws Exception {
        Config.setBaseDirectoriesProvider(JosmBaseDirectories.getInstance());
        Config.setPreferencesInstance(new MemoryPreferences());
        Config.setUrlsProvider(JosmUrls.getInstance());
        ProjectionRegistry.setProjection(Projections.getProjectionByCode("EPSG:3857"));
        // Preferences > Data Validator > Tag checker rules, with our file as the only active entry.
        Map<String, String> entry = new HashMap<>(Map.of("url", args[0], "title", "osmAG WiFi", "active", "true"));
        Config.getPref().putListOfMaps(MapCSSTagChecker.ENTRIES_PREF_KEY, new ArrayList<>(List.of(entry)));
        // Preferences > Data Validator > Show informational level: BSSID_CASE is one.
        Config.getPref().putBoolean("validator.other", true);
        MapCSSTagChecker checker = new MapCSSTagChecker();
        checker.initialize();
        try (PrintWriter out = new PrintWriter(Files.newBufferedWriter(Paths.get(args[1]), StandardCharsets.UTF_8))) {
            for (int f = 2; f < args.length; f++) {
                Reader reader = new Reader();
                DataSet ds;
                try {
                    ds = reader.read(args[f]);
                } catch (Exception e) {
                    out.println(String.join("\t", args[f], "UNREADABLE", "", clean(e.getMessage()), ""));
                    continue;
                }
                Map<OsmPrimitive, PrimitiveId> ids = reader.fileIds();
                checker.startTest(NullProgressMonitor.INSTANCE);
                checker.visit(ds.allPrimitives());
                checker.endTest();
                for (TestError e : checker.getErrors()) {
                    for (OsmPrimitive p : e.getPrimitives()) {
                        PrimitiveId id = ids.get(p);
                        out.println(String.join("\t", args[f], e.getSeverity().name(),
                                id.getType().getAPIName() + "/" + id.getUniqueId(),
                                clean(e.getMessage()), clean(e.getDescription())));
                    }
                }
                checker.clear();
            }
        }
        System.exit(0);  // JOSM leaves a non-daemon thread running
    }
}
"""


def _java(args: list[str], home: Path, timeout: int = 600) -> subprocess.CompletedProcess[str]:
    return josm.java(args, home, timeout)


@dataclasses.dataclass
class CliRun:
    returncode: int
    log: str


@pytest.fixture(scope="module")
def josm_cli(josm_installed: None, tmp_path_factory: pytest.TempPathFactory) -> CliRun:
    """One ``josm validate`` run: our rules, our style, then a deliberately broken rules file."""
    work = tmp_path_factory.mktemp("josm-cli")
    export(work)
    (check,) = [c for c in rules.checks() if c.code == "RSSI_OUT_OF_RANGE"]
    # The upper bound raised to 50 dBm: the rule no longer matches its own example of 12.5 dBm.
    broken = dataclasses.replace(check, selectors=tuple(s.replace(" > 0]", " > 50]") for s in check.selectors))
    assert broken.selectors != check.selectors
    (work / "broken.validator.mapcss").write_text("\n".join(rules.class_rules()) + "\n" + broken.render() + "\n",
                                                  encoding="utf-8")
    # validate stops at the first file with errors, so the broken one goes last.
    args = ["-jar", str(josm.JOSM_JAR), "validate"]
    for name in ("osmag-wifi.validator.mapcss", "osmag-wifi.mapcss", "broken.validator.mapcss"):
        args += ["-i", str(work / name)]
    proc = _java(args, work / "home")
    return CliRun(proc.returncode, proc.stdout + proc.stderr)


def _before(log: str, marker: str) -> str:
    assert marker in log, log[-3000:]
    return log.split(marker, 1)[0]


@pytest.mark.josm
def test_josm_parses_our_rules_and_their_assertions_hold(josm_cli: CliRun) -> None:
    head = _before(josm_cli.log, "osmag-wifi.validator.mapcss had no errors")
    assert "SEVERE" not in head, head[-3000:]


@pytest.mark.josm
def test_josm_parses_our_paint_style(josm_cli: CliRun) -> None:
    head = _before(josm_cli.log, "osmag-wifi.mapcss had no errors")
    assert "SEVERE" not in head, head[-3000:]


@pytest.mark.josm
def test_a_broken_rule_fails_in_josm(josm_cli: CliRun) -> None:
    assert josm_cli.returncode == 1
    assert "broken.validator.mapcss had 1 error" in josm_cli.log
    # The one example of 12.5 dBm failed; the other, -120.5 dBm, still matches.
    assert re.search(r"Expecting test '\{1\.key\}=\{1\.value\}: a received WiFi signal .* to match node "
                     r"[^\n]*osmAG:WiFi:RSSI:1=12\.5 ", josm_cli.log), josm_cli.log[-3000:]


@pytest.mark.josm
def test_the_presets_validate_against_josms_schema(josm_installed: None) -> None:
    xsd = etree.XMLSchema(etree.fromstring(zipfile.ZipFile(josm.JOSM_JAR).read("data/tagging-preset.xsd")))
    doc = etree.fromstring(shipped()["osmag-wifi.presets.xml"].encode("utf-8"))
    assert xsd.validate(doc), xsd.error_log
    # The icons are JOSM's own.
    names = set(zipfile.ZipFile(josm.JOSM_JAR).namelist())
    icons = [item.get("icon") for item in doc.iter(f"{{{NAMESPACE}}}item")]
    assert icons and all(f"images/{icon}" in names for icon in icons), icons
    # A preset missing its name is what the schema is for.
    del doc[0][0].attrib["name"]
    assert not xsd.validate(doc)


PRESETS_HARNESS = r"""
import java.io.InputStream;
import java.io.PrintWriter;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Paths;
import java.util.ArrayList;
import java.util.HashMap;
import java.util.List;
import java.util.Map;

import org.openstreetmap.josm.data.osm.DataSet;
import org.openstreetmap.josm.data.osm.DefaultNameFormatter;
import org.openstreetmap.josm.data.osm.Node;
import org.openstreetmap.josm.data.osm.OsmPrimitive;
import org.openstreetmap.josm.data.osm.PrimitiveId;
import org.openstreetmap.josm.data.preferences.JosmBaseDirectories;
import org.openstreetmap.josm.data.preferences.JosmUrls;
import org.openstreetmap.josm.data.preferences.sources.PresetPrefHelper;
import org.openstreetmap.josm.data.preferences.sources.SourceEntry;
import org.openstreetmap.josm.data.preferences.sources.SourceType;
import org.openstreetmap.josm.data.projection.ProjectionRegistry;
import org.openstreetmap.josm.data.projection.Projections;
import org.openstreetmap.josm.data.validation.TestError;
import org.openstreetmap.josm.data.validation.tests.TagChecker;
import org.openstreetmap.josm.gui.progress.NullProgressMonitor;
import org.openstreetmap.josm.gui.tagging.presets.TaggingPresets;
import org.openstreetmap.josm.io.OsmReader;
import org.openstreetmap.josm.spi.preferences.Config;
import org.openstreetmap.josm.spi.preferences.MemoryPreferences;

/**
 * JOSM's own tag checker and name formatter with JOSM's default presets plus ours ("-": none):
 * FINDING file severity element message description, and NAME file element name for tagged nodes.
 */
public class PresetCheck {
    static final class Reader extends OsmReader {
        DataSet read(String path) throws Exception {
            try (InputStream in = Files.newInputStream(Paths.get(path))) {
                return doParseDataSet(in, NullProgressMonitor.INSTANCE);
            }
        }
        Map<OsmPrimitive, PrimitiveId> fileIds() {
            Map<OsmPrimitive, PrimitiveId> out = new HashMap<>();
            externalIdMap.forEach((id, p) -> out.put(p, id));
            return out;
        }
    }

    static String clean(String s) {
        return s == null ? "" : s.replace('\t', ' ').replace('\n', ' ');
    }

    static String ref(Map<OsmPrimitive, PrimitiveId> ids, OsmPrimitive p) {
        PrimitiveId id = ids.get(p);
        return id.getType().getAPIName() + "/" + id.getUniqueId();
    }

    public static void main(String[] args) throws Exception {
        Config.setBaseDirectoriesProvider(JosmBaseDirectories.getInstance());
        Config.setPreferencesInstance(new MemoryPreferences());
        Config.setUrlsProvider(JosmUrls.getInstance());
        ProjectionRegistry.setProjection(Projections.getProjectionByCode("EPSG:3857"));
        // Preferences > Tagging Presets: JOSM's internal preset, then ours, as after pressing + there.
        List<SourceEntry> entries = new ArrayList<>(PresetPrefHelper.INSTANCE.getDefault());
        if (!args[0].equals("-"))
            entries.add(new SourceEntry(SourceType.TAGGING_PRESET, args[0], null, "osmAG WiFi", true));
        PresetPrefHelper.INSTANCE.put(entries);
        // Preferences > Data Validator > Show informational level.
        Config.getPref().putBoolean("validator.other", true);
        TaggingPresets.readFromPreferences();
        TagChecker checker = new TagChecker();
        checker.initialize();
        try (PrintWriter out = new PrintWriter(Files.newBufferedWriter(Paths.get(args[1]), StandardCharsets.UTF_8))) {
            for (int f = 2; f < args.length; f++) {
                Reader reader = new Reader();
                DataSet ds = reader.read(args[f]);
                Map<OsmPrimitive, PrimitiveId> ids = reader.fileIds();
                checker.startTest(NullProgressMonitor.INSTANCE);
                checker.visit(ds.allPrimitives());
                checker.endTest();
                for (TestError e : checker.getErrors())
                    for (OsmPrimitive p : e.getPrimitives())
                        out.println(String.join("\t", "FINDING", args[f], e.getSeverity().name(), ref(ids, p),
                                                clean(e.getMessage()), clean(e.getDescription())));
                checker.clear();
                for (Node n : ds.getNodes())
                    if (n.isTagged())
                        out.println(String.join("\t", "NAME", args[f], ref(ids, n),
                                                clean(DefaultNameFormatter.getInstance().format(n))));
            }
        }
        System.exit(0);  // JOSM leaves a non-daemon thread running
    }
}
"""


@dataclasses.dataclass
class PresetRun:
    #: file -> (severity, message) -> count, of JOSM's own tag checker
    findings: dict[Path, Counter[tuple[str, str]]]
    #: file -> descriptions of the informational "not in presets" findings, by key
    unknown_keys: dict[Path, Counter[str]]
    #: file -> element -> the name JOSM shows in its lists
    names: dict[Path, dict[str, str]]


def _preset_check(presets: Path | None, files: list[Path], work: Path) -> PresetRun:
    harness = work / "PresetCheck.java"
    harness.write_text(PRESETS_HARNESS, encoding="utf-8")
    out = work / f"presets-{'ours' if presets else 'none'}.tsv"
    proc = _java(["-cp", str(josm.JOSM_JAR), str(harness), str(presets or "-"), str(out), *map(str, files)],
                 work / "home")
    assert proc.returncode == 0, proc.stderr[-3000:]
    run = PresetRun(defaultdict(Counter), defaultdict(Counter), defaultdict(dict))
    for line in out.read_text(encoding="utf-8").splitlines():
        kind, path, *rest = line.split("\t")
        if kind == "NAME":
            element, name = rest
            run.names[Path(path)][element] = name
            continue
        severity, _element, message, description = rest
        run.findings[Path(path)][(severity, message)] += 1
        if message == "Presets do not contain property key":
            key = re.fullmatch(r"Key '(.*)' not in presets\.", description)
            assert key, description
            run.unknown_keys[Path(path)][key.group(1)] += 1
    return run


def _real_files() -> list[Path]:
    return [REAL_DATA / f for f in REAL_FILES if (REAL_DATA / f).is_file()]


@pytest.fixture(scope="module")
def josm_presets(josm_installed: None, tmp_path_factory: pytest.TempPathFactory) -> PresetRun:
    """JOSM's tag checker and name formatter with our presets loaded, on the samples, a fix and the real data."""
    work = tmp_path_factory.mktemp("josm-presets")
    export(work)
    # One reading past the indices the presets (and the rules) spell out.
    beyond = MAX_READING_INDEX + 1
    (work / "beyond.osm").write_text(
        "<?xml version='1.0' encoding='UTF-8'?>\n<osm version='0.6'>\n  <node id='-1' lat='31.175' lon='121.595'>"
        "<tag k='osmAG:node:type' v='fingerprint' /><tag k='osmAG:WiFi:Fingerprint:Floor' v='1' />"
        f"<tag k='osmAG:WiFi:BSSID:{beyond}' v='aa:bb:cc:dd:ee:01' /><tag k='osmAG:WiFi:RSSI:{beyond}' v='-60' />"
        f"<tag k='osmAG:WiFi:Freq:{beyond}' v='2412' /></node>\n</osm>\n", encoding="utf-8")
    # A fix, as localize-scan --osm writes it.
    (work / "fix.osm").write_text(
        "<?xml version='1.0' encoding='UTF-8'?>\n<osm version='0.6'>\n"
        "  <node id='-1' lat='31.175' lon='121.595'><tag k='osmAG:node:type' v='fix' />"
        "<tag k='osmAG:WiFi:Fix:level' v='2' /><tag k='osmAG:WiFi:Fix:sigma_m' v='0.9' />"
        "<tag k='osmAG:WiFi:Fix:aps' v='3' /></node>\n</osm>\n", encoding="utf-8")
    # One JVM for all of them: JOSM's start is most of the time.
    return _preset_check(work / "osmag-wifi.presets.xml",
                         [SAMPLES / "building.osm", work / "beyond.osm", work / "fix.osm", *_real_files()], work)


@pytest.mark.josm
def test_josm_names_wifi_nodes_by_kind_and_level(josm_presets: PresetRun) -> None:
    names = josm_presets.names[SAMPLES / "building.osm"]
    doc = read_osm(SAMPLES / "building.osm")
    for node in doc.elements("node"):
        kind = node.get("osmAG:node:type")
        if kind == "AP":
            assert names[node.ref] == (f"AP L{node.get('osmAG:WiFi:AP:level')} · 5G "
                                       f"{node.get('osmAG:WiFi:BSSID:5G:0')}"), node.ref
        elif kind == "fingerprint":
            assert names[node.ref] == f"Fingerprint L{node.get('osmAG:WiFi:Fingerprint:Floor')}", node.ref
    assert names["node/-1"] == "root"  # the root keeps its name
    # A fix, as localize-scan --osm writes it.
    fix = next(p for p in josm_presets.names if p.name == "fix.osm")
    assert josm_presets.names[fix] == {"node/-1": "Fix L2 · 0.9 m · 3 APs"}


@pytest.mark.josm
def test_josm_knows_every_reading_and_bssid_key_from_our_presets(josm_presets: PresetRun) -> None:
    # Preferences > Data Validator > Show informational level: JOSM's tag checker reports each key
    # no preset has. Every index the rules cover is in our presets...
    assert josm_presets.unknown_keys[SAMPLES / "building.osm"] == {}
    # ...and the check still runs: a reading past them is reported, key by key.
    beyond = next(p for p in josm_presets.findings if p.name == "beyond.osm")
    assert sorted(josm_presets.unknown_keys[beyond]) == [f"osmAG:WiFi:{k}:{MAX_READING_INDEX + 1}"
                                                         for k in ("BSSID", "Freq", "RSSI")]


@pytest.mark.josm
@pytest.mark.realdata
def test_on_the_real_data_only_deprecated_keys_are_unknown_to_josm(josm_presets: PresetRun, real_data: Path) -> None:
    unknown = josm_presets.unknown_keys
    # Without our presets' every-index forms: 336 on AP_MAP.osm, 9,567 on FingerprintedAreas.osm.
    assert unknown[real_data / "FingerprintedAreas.osm"] == {}
    assert unknown[real_data / "base_map.osm"] == {}
    # Left: the band flags osmag-tool validate reports as KEY_DEPRECATED, three on each of the 48 APs.
    aps = unknown[real_data / "AP_MAP.osm"]
    assert set(aps) == {"osmAG:WIFI:Frequency:2.4G", "osmAG:WIFI:Frequency:5.8G", "osmAG:WIFI:Frequency:5G"}
    assert set(aps.values()) == {48}
    # Knowing the keys adds no warning or error of JOSM's tag checker.
    for name in REAL_FILES:
        assert {s for s, _ in josm_presets.findings[real_data / name]} <= {"OTHER"}, name


Findings = dict[Path, set[tuple[str, str]]]


@dataclasses.dataclass
class Checked:
    findings: Findings
    #: Findings per file and code, with their multiplicity (one per reading, key...).
    counts: dict[Path, Counter[str]]
    unreadable: set[Path]
    texts: list[str]


def _invalid_samples() -> list[Path]:
    return sorted(INVALID.glob("*.osm"))


@pytest.fixture(scope="module")
def josm_checked(josm_installed: None, tmp_path_factory: pytest.TempPathFactory) -> Checked:
    """Our rules run by JOSM's tag checker on the samples and (when present) the real data, in one JVM."""
    work = tmp_path_factory.mktemp("josm-check")
    export(work)
    harness = work / "TagCheck.java"
    harness.write_text(HARNESS, encoding="utf-8")
    files = [*_invalid_samples(), SAMPLES / "building.osm"]
    if all((REAL_DATA / f).is_file() for f in REAL_FILES):
        files += [REAL_DATA / f for f in REAL_FILES]
    out = work / "findings.tsv"
    proc = _java(["-cp", str(josm.JOSM_JAR), str(harness), str(work / "osmag-wifi.validator.mapcss"), str(out),
                  *map(str, files)], work / "home")
    assert proc.returncode == 0, proc.stderr[-3000:]
    findings: Findings = defaultdict(set)
    counts: dict[Path, Counter[str]] = defaultdict(Counter)
    unreadable: set[Path] = set()
    texts = []
    for line in out.read_text(encoding="utf-8").splitlines():
        path, severity, element, message, text = line.split("\t")
        if severity == "UNREADABLE":
            unreadable.add(Path(path))
            continue
        code = GROUP.match(message)
        assert code, message
        findings[Path(path)].add((code.group(1), element))
        counts[Path(path)][code.group(1)] += 1
        texts.append(text)
    return Checked(findings, counts, unreadable, texts)


def _python(path: Path) -> set[tuple[str, str]]:
    return {(f.code, f.element or "") for f in validate_path(path).findings}


@pytest.mark.josm
def test_josm_reports_each_samples_defect_with_the_python_code(josm_checked: Checked) -> None:
    covered = set(rules.covered_codes())
    # What JOSM refuses to read: malformed XML, and a way whose node is missing (NODE_MISSING).
    assert {p.name for p in josm_checked.unreadable} == {"malformed.osm", "missing_node.osm"}
    expected_in_josm = {name for name, code in EXPECTED.items() if code in covered}
    assert expected_in_josm == {"unclosed_area.osm", "level_not_integer.osm", "unknown_area_type.osm", "alias_key.osm",
                                "bad_bssid.osm", "rssi_out_of_range.osm", "freq_not_channel.osm",
                                "incomplete_reading.osm", "unknown_wifi_type.osm"}
    for name in expected_in_josm:
        codes = {code for code, _ in josm_checked.findings[INVALID / name]}
        assert EXPECTED[name] in codes, (name, codes)


@pytest.mark.josm
def test_josm_findings_are_python_findings_on_the_same_object(josm_checked: Checked) -> None:
    for path in [INVALID / name for name in EXPECTED if INVALID / name not in josm_checked.unreadable]:
        extra = josm_checked.findings[path] - _python(path)
        assert not extra, (path.name, sorted(extra))
    assert josm_checked.findings[SAMPLES / "building.osm"] == set()
    # JOSM filled every placeholder of the messages.
    assert josm_checked.texts and not any(re.search(r"\{\d\.|\(\?:|\^", t) for t in josm_checked.texts)


@pytest.mark.josm
@pytest.mark.realdata
def test_on_the_real_data_josm_finds_what_python_finds(josm_checked: Checked, real_data: Path) -> None:
    complete = set(rules.covered_codes()) - set(rules.PARTLY)
    for name in REAL_FILES:
        josm_found = josm_checked.findings[real_data / name]
        python_found = _python(real_data / name)
        assert not josm_found - python_found, (name, sorted(josm_found - python_found)[:10])
        missed = {f for f in python_found if f[0] in complete} - josm_found
        assert not missed, (name, sorted(missed)[:10])
    # The published data's known quirks (README), seen in JOSM: per reading on the test scans...
    scans = josm_checked.counts[real_data / "FingerprintedAreas.osm"]
    assert (scans["RSSI_OUT_OF_RANGE"], scans["RSSI_SUSPICIOUS"]) == (2, 5)
    # JOSM's panel shows the value as the tag writes it, as validate does.
    assert "osmAG:WiFi:RSSI:1=7.0: a received WiFi signal lies between -120 and 0 dBm; fix or drop the reading" \
        in josm_checked.texts
    # ...and on every one of the 48 APs, the three deprecated band flags once each.
    aps = josm_checked.counts[real_data / "AP_MAP.osm"]
    assert (aps["KEY_DEPRECATED"], aps["BSSID_CASE"], aps["BSSID_REPEATED"]) == (3 * 48, 48, 48)


def _png_pixels(path: Path) -> set[tuple[int, int, int]]:
    from matplotlib import image

    data = image.imread(str(path))
    rgb = (data[..., :3] * 255).round().astype(int).reshape(-1, 3)
    return {tuple(p) for p in rgb.tolist()}


@pytest.mark.josm
def test_the_style_draws_doors_access_points_and_fingerprints(josm_installed: None, tmp_path: Path) -> None:
    export(tmp_path)
    doc = read_osm(SAMPLES / "building.osm")
    lat = [float(n.attrs["lat"]) for n in doc.elements("node")]
    lon = [float(n.attrs["lon"]) for n in doc.elements("node")]
    out = tmp_path / "building.png"
    proc = _java(["-jar", str(josm.JOSM_JAR), "render", "-i", str(SAMPLES / "building.osm"),
                  "-s", str(tmp_path / "osmag-wifi.mapcss"), "-o", str(out), "--zoom", "20",
                  "--bounds", f"{min(lon)},{min(lat)},{max(lon)},{max(lat)}"], tmp_path / "home")
    assert proc.returncode == 0 and out.is_file(), proc.stderr[-2000:]
    assert struct.unpack(">II", out.read_bytes()[16:24])[0] > 200
    pixels = _png_pixels(out)
    # Doors, access points, and the sample's fingerprints, which hear 11 to 15 BSSIDs.
    for colour in ("#ff7f00", "#2166ac", "#fc8d59"):
        assert tuple(int(colour[i:i + 2], 16) for i in (1, 3, 5)) in pixels, colour


def _rgb(colour: str) -> tuple[int, int, int]:
    r, g, b = (int(colour[i:i + 2], 16) for i in (1, 3, 5))
    return r, g, b


@pytest.mark.josm
def test_the_root_and_fix_labels_are_drawn_and_readable(josm_installed: None, tmp_path: Path) -> None:
    export(tmp_path)
    data = tmp_path / "labels.osm"
    data.write_text("<?xml version='1.0' encoding='UTF-8'?>\n<osm version='0.6' upload='never'>\n"
                    "  <node id='-1' lat='31.175' lon='121.595'><tag k='name' v='root' /></node>\n"
                    "  <node id='-2' lat='31.175' lon='121.5952'><tag k='osmAG:node:type' v='fix' />"
                    "<tag k='osmAG:WiFi:Fix:level' v='1' /></node>\n</osm>\n", encoding="utf-8")
    out = tmp_path / "labels.png"
    proc = _java(["-jar", str(josm.JOSM_JAR), "render", "-i", str(data), "-s", str(tmp_path / "osmag-wifi.mapcss"),
                  "-o", str(out), "--zoom", "20", "--bounds", "121.5949,31.17495,121.5953,31.17505"],
                 tmp_path / "home")
    assert proc.returncode == 0 and out.is_file(), proc.stderr[-2000:]
    pixels = _png_pixels(out)
    # The labels' own colours: "root" (JOSM reads a bare string as a tag key) and "fix L1" (white by default).
    assert _rgb(style.ROOT_LABEL) in pixels
    assert _rgb(style.FIX_LABEL) in pixels


def test_reading_rules_cover_the_published_indices() -> None:
    # The published scans use readings 1..104 and AP lists 0..4.
    assert MAX_READING_INDEX >= 104 and MAX_LIST_INDEX >= 4
    assert '"osmAG:WiFi:RSSI:104"' in rules.render()


def test_export_into_something_that_is_not_a_folder(runner: CliRunner, tmp_path: Path) -> None:
    blocker = tmp_path / "a-file"
    blocker.write_text("x")
    result = runner.invoke(app, ["josm", "export", str(blocker / "sub")])
    assert result.exit_code == 2 and "cannot create the folder" in result.output
    (tmp_path / "d" / "osmag-wifi.mapcss").mkdir(parents=True)
    result = runner.invoke(app, ["josm", "export", str(tmp_path / "d"), "--overwrite"])
    assert result.exit_code == 2 and "is a folder" in result.output
    assert sorted(p.name for p in (tmp_path / "d").iterdir()) == ["osmag-wifi.mapcss"]  # nothing half-written


@pytest.mark.josm
def test_josm_counts_each_rule_as_often_as_validate(josm_checked: Checked) -> None:
    # The README promises the same findings: the count under each JOSM group is validate's count.
    covered = set(rules.covered_codes())
    samples = [INVALID / name for name in EXPECTED if INVALID / name not in josm_checked.unreadable]
    files = [*samples, SAMPLES / "building.osm", *(p for p in (REAL_DATA / f for f in REAL_FILES) if p.is_file())]
    assert len(samples) > 20
    for path in files:
        python = Counter(f.code for f in validate_path(path).findings if f.code in covered)
        assert josm_checked.counts[path] == python, (path.name, josm_checked.counts[path], python)


def test_each_example_matches_exactly_one_selector_of_its_rule() -> None:
    # Two selectors of one rule matching one reading would make JOSM report it twice (and, with a fix,
    # repeat the fix); the matcher reads every condition but functions, comparisons and :closed.
    checked = 0
    for check in rules.checks():
        for example in check.matches:
            try:
                found = rules.matching_selectors(check, example)
            except ValueError:
                continue
            assert len(found) == 1, (check.code, example.assertion(), [check.selectors[n] for n in found])
            checked += 1
    assert checked > 50


def test_a_rule_with_a_fix_is_one_block_per_selector() -> None:
    (check,) = [c for c in rules.checks() if c.code == "KEY_DEPRECATED"]
    blocks = check.blocks()
    assert len(blocks) == len(check.selectors) > 1 and all(len(sel) == 1 for sel, _, _ in blocks)
    text = check.render()
    assert text.count('fixRemove: "{1.key}"') == len(check.selectors)
    # Each example is asserted on the block that matches it.
    for example in check.matches:
        (owner,) = [sel for sel, hits, _ in blocks if example in hits]
        assert rules.matching_selectors(dataclasses.replace(check, selectors=owner), example) == [0]
    # A rule whose two selectors match one example cannot be rendered.
    doubled = dataclasses.replace(check, selectors=(check.selectors[0], check.selectors[0]))
    with pytest.raises(ValueError, match="matches 2 selectors"):
        doubled.render()


def test_the_josm_rules_need_neither_the_map_model_nor_shapely() -> None:
    # The rule table and the RSSI bounds come from validators.findings and spec.bands, not from the validators.
    code = ("import sys, osmag_wifi_spec.josm.rules, osmag_wifi_spec.josm.style, osmag_wifi_spec.josm.presets; "
            "print(sorted(m for m in ('shapely', 'osmag_wifi_spec.model.osmag', 'osmag_wifi_spec.validators.wifi') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         cwd=ROOT)
    assert out.stdout.strip() == "[]", out.stdout
