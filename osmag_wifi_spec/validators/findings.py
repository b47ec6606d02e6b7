"""Findings, the rules that produce them, and the report of one file."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from enum import StrEnum
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from osmag_wifi_spec.io.osm_xml import OsmElement


class Severity(StrEnum):
    """How bad a finding is.  Errors fail validation; warnings only with --strict."""

    ERROR = "error"
    WARNING = "warning"
    INFO = "info"


@dataclass(frozen=True)
class Rule:
    """One check the validator makes."""

    code: str
    severity: Severity
    title: str
    hint: str
    group: str


def _rules(group: str, rows: list[tuple[str, Severity, str, str]]) -> dict[str, Rule]:
    return {code: Rule(code, sev, title, hint, group) for code, sev, title, hint in rows}


E, W, INFO = Severity.ERROR, Severity.WARNING, Severity.INFO

#: Tags of the osmAG standard's furniture ways (which carry no osmAG:type, but an osmAG:parent).
FURNITURE_KEYS = ("osmAG:furniture_name", "osmAG:furniture_type", "osmAG:furniture_status")

#: Every rule, by code.  The README's rule table is tested against this.
RULES: dict[str, Rule] = {
    **_rules("osmAG structure", [
        ("ROOT_MISSING", E, "no node tagged name=root",
         "add one node tagged name=root at the map's origin: the WiFi commands measure from it (a map without "
         "WiFi nodes gets a warning only)"),
        ("ROOT_MULTIPLE", E, "more than one node tagged name=root",
         "keep one root node and remove the name=root tag from the others"),
        ("ROOT_POSITION_INVALID", E, "the root node has no valid latitude and longitude",
         "give the root node a position on Earth (lat within -90..90, lon within -180..180)"),
        ("NODE_POSITION_INVALID", E, "a node's lat/lon is not a position on Earth",
         "give the node a lat within -90..90 and a lon within -180..180 (move it in JOSM), or delete it"),
        ("ID_DUPLICATE", E, "two objects of one kind share an id",
         "give one of them another id (a new object: a negative id below the file's smallest); "
         "JOSM refuses the file"),
        ("ID_OUT_OF_RANGE", E, "object id is 0 or does not fit in 64 bits",
         "use a nonzero id within -9223372036854775808..9223372036854775807 (new objects: small negative ids); "
         "JOSM cannot read the file"),
        ("WAY_UNTYPED", W, "way without osmAG:type",
         "tag it osmAG:type=area or osmAG:type=passage (furniture: osmAG:furniture_type with osmAG:parent), "
         "or delete it"),
        ("TYPE_UNKNOWN", E, "unknown osmAG:type value",
         "use osmAG:type=area or osmAG:type=passage"),
        ("AREA_NOT_CLOSED", E, "area way is not closed",
         "make the first and last node the same (JOSM: select both ends, Combine/close way)"),
        ("AREA_TOO_FEW_NODES", E, "area has fewer than 3 distinct nodes",
         "draw the area with at least 3 corners"),
        ("AREA_SELF_INTERSECTS", E, "area outline crosses itself",
         "move the nodes so the outline does not cross itself (JOSM validator: self-intersecting way)"),
        ("AREA_TYPE_MISSING", E, "area without osmAG:areaType",
         "tag osmAG:areaType=room, corridor, structure, stairs or elevator"),
        ("AREA_TYPE_UNKNOWN", E, "unknown osmAG:areaType value",
         "use room, corridor, structure, stairs or elevator"),
        ("WALL_KIND_UNKNOWN", W, "unknown osmAG:WiFi:wall value",
         "use osmAG:WiFi:wall=outline (walls like the building's exterior) or inner, or delete the tag to let the "
         "map's geometry decide; the radio model ignores other values"),
        ("AREA_NAME_AMBIGUOUS", W, "two areas on one level share a name",
         "give each area a unique name; osmAG:parent/from/to refer to areas by name"),
        ("VERTICAL_ONE_LEVEL", W, "a stairs or elevator area on only one level",
         "a stairwell or lift shaft is mapped on each level it serves, under one name: add it on the next level, "
         "or fix its name or osmAG:areaType (an area of that name on another level may be tagged room)"),
        ("LEVEL_MISSING", E, "area or passage without level",
         "tag level=<integer>"),
        ("LEVEL_NOT_INTEGER", E, "level is not an integer from -999 to 999",
         "use one integer level per object (level=2)"),
        ("PARENT_MISSING", E, "osmAG:parent names no area",
         "fix the name, or add the parent area"),
        ("PARENT_OTHER_LEVEL", W, "parent is on another level",
         "parent and child should be on the same level"),
        ("PARENT_NOT_CONTAINING", E, "area sticks out of its parent",
         "move the nodes inside the parent, or fix osmAG:parent"),
        ("SIBLINGS_OVERLAP", E, "areas with the same parent overlap",
         "share the wall's nodes instead of overlapping the outlines"),
        ("PASSAGE_NODE_COUNT", E, "passage does not have exactly 2 nodes",
         "draw a passage as one segment of 2 nodes on the shared wall"),
        ("PASSAGE_REF_MISSING", E, "passage without osmAG:from or osmAG:to",
         "tag osmAG:from and osmAG:to with the names of the two areas"),
        ("PASSAGE_AREA_MISSING", E, "osmAG:from or osmAG:to names no area",
         "fix the name, or add the area"),
        ("PASSAGE_LEVEL_MISMATCH", E, "passage joins areas on levels it cannot join",
         "join areas of one level; only stairs and elevators join adjacent levels"),
        ("PASSAGE_OFF_BOUNDARY", E, "passage does not lie on the boundary of both areas",
         "put both passage nodes on the wall the two areas share"),
        ("FURNITURE_PARENT_MISSING", E, "furniture without an osmAG:parent that names an area",
         "tag osmAG:parent with the name of the area the furniture stands in"),
        ("FURNITURE_OUTSIDE", W, "furniture sticks out of its parent area",
         "move its nodes inside the parent area, or fix osmAG:parent"),
        ("NODE_MISSING", E, "way refers to a node that is not in the file",
         "download or restore the node, or remove it from the way"),
        ("WAY_TOO_MANY_NODES", E, "way with more than 2,000 nodes",
         "simplify it (JOSM: Tools > Simplify Way) or split it: the OSM API takes at most 2,000 nodes per way, "
         "and osmag-wifi leaves out the geometry of a longer one"),
        ("WAY_DUPLICATE", W, "two ways on one level use the same nodes",
         "delete one of them (JOSM validator: duplicated ways)"),
        ("TAG_TOO_LONG", E, "tag key or value longer than 255 characters",
         "shorten it: JOSM and the OSM API refuse longer tags"),
        ("TAG_REPEATED", W, "the same key twice on one object",
         "keep one value; JOSM keeps only the last"),
    ]),
    **_rules("tag spelling", [
        ("KEY_ALIAS", W, "key spelled in an accepted alias form",
         "rename the key to its canonical spelling (osmag-tool spec lists them)"),
        ("KEY_DEPRECATED", W, "deprecated key",
         "remove the key or use its replacement (osmag-tool spec lists them)"),
        ("VALUE_ALIAS", W, "value spelled in an accepted alias form",
         "use the canonical value"),
        ("KEY_CONFLICT", E, "one key given in two spellings with different values",
         "keep one of them: only the first is used"),
        ("BSSID_CASE", INFO, "BSSIDs in upper case",
         "lower case is canonical; matching ignores case, so this is cosmetic"),
    ]),
    **_rules("WiFi", [
        ("WIFI_TYPE_UNKNOWN", E, "unknown osmAG:node:type value",
         "use osmAG:node:type=fingerprint, AP (an access point) or fix"),
        ("WIFI_SCHEMA", E, "WiFi node does not match its schema",
         "see the spec page for the tag's format"),
        ("BSSID_INVALID", E, "BSSID is not a MAC address",
         "write it as six hex pairs separated by colons, like 5c:c0:a0:c0:15:12"),
        ("RSSI_INVALID", E, "RSSI is not a number", "write the RSSI in dBm, like -57.5"),
        ("RSSI_OUT_OF_RANGE", E, "RSSI outside [-120, 0] dBm",
         "a received WiFi signal lies between -120 and 0 dBm; fix or drop the reading"),
        ("RSSI_SUSPICIOUS", W, "RSSI above -20 dBm",
         "check the reading: only a receiver next to the antenna sees more than -20 dBm"),
        ("FREQ_INVALID", E, "frequency is not an integer number of MHz", "write it in MHz, like 5180"),
        ("FREQ_NOT_CHANNEL", E, "frequency is not a WiFi channel centre",
         "use the channel centre frequency in MHz (2412, 5180, ...)"),
        ("READING_INCOMPLETE", E, "BSSID/RSSI/Freq triplet incomplete",
         "every reading i needs osmAG:WiFi:BSSID:i, RSSI:i and Freq:i"),
        ("FINGERPRINT_EMPTY", W, "fingerprint without readings",
         "add its readings or delete the node"),
        ("BSSID_REPEATED", W, "the same BSSID twice on one node",
         "list each BSSID once per node"),
        ("BSSID_ON_SEVERAL_APS", E, "the same BSSID on more than one access point (AP) node",
         "a BSSID belongs to one access point: merge the nodes or remove it from one"),
        ("AP_NO_BSSID", W, "access point (AP) node without BSSIDs",
         "list its BSSIDs as osmAG:WiFi:BSSID:<band>:<k>"),
        ("AP_TX_OFFSET_RANGE", W, "access point (AP) transmit offset outside [-30, 30] dB",
         "rerun osmag-tool localize-aps, or delete osmAG:WiFi:AP:tx_offset: the localizer ignores it"),
        ("WIFI_LEVEL_UNKNOWN", E, "level of a WiFi node does not exist in the map",
         "use the level of an area of the map"),
        ("WIFI_LEVEL_MISMATCH", W, "a WiFi node's level tag differs from its osmAG level key",
         "set level=<the osmAG level>, or correct the osmAG key; osmag-tool normalize adds a missing level "
         "but never overwrites one"),
        ("FINGERPRINT_OUTSIDE", W, "fingerprint outside every mapped area of its level",
         "move it into the area it was taken in, or check its level"),
        ("AP_OUTSIDE", W, "access point (AP) node far outside the map's areas",
         "move it to where the access point hangs, or check its lat/lon (a flipped sign, another frame)"),
        ("AP_OUTSIDE_AREAS", W, "access point (AP) node outside every area of its level",
         "move it into the area where the access point hangs, or check its level and lat/lon"),
        ("MODEL_INVALID", E, "propagation-model tags on the root node are malformed",
         "rerun osmag-tool fit-model, or fix the value"),
        ("MODEL_SETTING_PER_BAND", W, "a model setting of the whole map (links, rx_offset, fix_sigma_scale, "
         "level_temperature) given for one band, where nothing reads it",
         "tag it without the band: osmAG:WiFi:model:<setting>"),
        ("SPEC_NEWER", W, "map written for a newer version of this spec",
         "update osmag-wifi"),
    ]),
}


@dataclass(frozen=True)
class Finding:
    """One problem found in a file."""

    code: str
    severity: Severity
    message: str
    element: str | None = None
    line: int | None = None
    hint: str | None = None
    #: Where on Earth, when the finding has a place (see :func:`~osmag_wifi_spec.validators.places.place`).
    lat: float | None = None
    lon: float | None = None
    #: A spot in the map's local frame (metres) more precise than the element's, e.g. where an outline crosses itself.
    at: tuple[float, float] | None = field(default=None, compare=False)

    @classmethod
    def of(
        cls,
        code: str,
        message: str,
        element: OsmElement | None = None,
        *,
        severity: Severity | None = None,
        hint: str | None = None,
        at: tuple[float, float] | None = None,
    ) -> Finding:
        """A finding of rule ``code`` about ``element``, with the rule's defaults."""
        rule = RULES[code]
        return cls(
            code=code,
            severity=severity or rule.severity,
            message=message,
            element=element.ref if element is not None else None,
            line=element.line if element is not None else None,
            hint=hint or rule.hint,
            at=at,
        )

    def to_json(self) -> dict[str, Any]:
        """The finding as the JSON object documented in the README."""
        return {
            "code": self.code,
            "severity": self.severity.value,
            "element": self.element,
            "line": self.line,
            "message": self.message,
            "hint": self.hint,
            "lat": self.lat,
            "lon": self.lon,
        }

    @property
    def key(self) -> tuple[str, str | None, str]:
        """What makes two findings the same one in two reports (a baseline): code, element and message."""
        return self.code, self.element, self.message


@dataclass
class Report:
    """What validating one file found."""

    path: str
    findings: list[Finding] = field(default_factory=list)
    #: Objects seen, for the summary line (areas, passages, APs...).
    counts: dict[str, int] = field(default_factory=dict)
    #: Set when the file could not be read at all.
    fatal: str | None = None
    #: Findings left out because a saved report (a baseline) has them; None without a baseline.
    known: int | None = None

    def by_severity(self) -> Counter[str]:
        """Number of findings per severity name."""
        c: Counter[str] = Counter({s.value: 0 for s in Severity})
        c.update(f.severity.value for f in self.findings)
        return c

    @property
    def errors(self) -> int:
        """Number of error findings."""
        return sum(1 for f in self.findings if f.severity is Severity.ERROR)

    @property
    def warnings(self) -> int:
        """Number of warning findings."""
        return sum(1 for f in self.findings if f.severity is Severity.WARNING)

    def codes(self) -> set[str]:
        """The distinct finding codes."""
        return {f.code for f in self.findings}

    def drop_known(self, known: Counter[tuple[str, str | None, str]]) -> int:
        """Leave out the findings a saved report has (each as often as it has it); return how many."""
        left = Counter(known)
        kept: list[Finding] = []
        for f in self.findings:
            if left[f.key] > 0:
                left[f.key] -= 1
            else:
                kept.append(f)
        dropped = len(self.findings) - len(kept)
        self.findings = kept
        return dropped

    def sort(self) -> None:
        """Order findings by line, then code, for stable output."""
        self.findings.sort(key=lambda f: (f.line if f.line is not None else 0, f.code, f.message))
