"""The JOSM paint style (``osmag-wifi.mapcss``): areas by type, doors, APs and fingerprints.

Areas are filled by ``osmAG:areaType`` in every spelling the key table
accepts; passages are drawn as thick orange bars so doors stand out on the
walls; access points are blue hexagons labelled with their level and number
of BSSIDs; fingerprints are small dots coloured by how many BSSIDs they heard.
"""

from __future__ import annotations

from osmag_wifi_spec.josm.keys import any_index_pattern, keys_pattern, spellings
from osmag_wifi_spec.josm.mapcss import regex, string
from osmag_wifi_spec.josm.rules import kinds
from osmag_wifi_spec.spec.keys import key_table, spec_version

#: Fill colours of the area types (structure areas are containers: outline only).
AREA_COLOURS = {
    "room": "#9ecae1",
    "corridor": "#fdf0b4",
    "stairs": "#c9a3e0",
    "elevator": "#f4a582",
}
#: Label colours of the root and of fixes (JOSM's default label colour is white, unreadable on the white canvas).
ROOT_LABEL = "#252525"
FIX_LABEL = "#7a0177"
#: Fingerprint colour by number of BSSIDs heard (at least, colour), from few (red) to many (green).
FINGERPRINT_COLOURS = ((0, "#d73027"), (10, "#fc8d59"), (30, "#91cf60"), (60, "#1a9850"))


def _area_type(value: str) -> str:
    """Conditions selecting areas of one type, every key and value spelling included."""
    spec = key_table().spec_for("osmAG:areaType")
    values = [value, *(a for a, c in spec.value_aliases.items() if c == value)]
    pattern = regex(keys_pattern(values))
    return ",\n".join(f'area["osmAG:type"=area][{string(key)}=~{pattern}]' for key in (spec.key, *spec.aliases))


def _first_of(key: str, default: str) -> str:
    """An expression for the value of ``key`` in whichever spelling the object uses."""
    canonical, aliases = spellings(key_table().spec_for(key))
    return "any(" + ", ".join([*(f"tag({string(k)})" for k in (canonical, *aliases)), string(default)]) + ")"


def render() -> str:
    """The whole ``osmag-wifi.mapcss``."""
    t = key_table()
    ap_bssids = string(any_index_pattern(t.spec_for("osmAG:WiFi:BSSID:<band>:<k>")))
    fp_bssids = string(any_index_pattern(t.spec_for("osmAG:WiFi:BSSID:<i>")))
    k = kinds()
    fp, ap, fix = (f"node{k[name].condition}" for name in ("fingerprint", "AP", "fix"))
    level, floor = _first_of("osmAG:WiFi:AP:level", "?"), _first_of("osmAG:WiFi:Fingerprint:Floor", "?")
    parts = [f"""/*
 * osmAG WiFi: JOSM paint style, generated from the osmag-wifi tag specification {spec_version()}.
 * Do not edit: regenerate with `osmag-tool josm export DIR`.
 * Areas by osmAG:areaType, passages (doors) in orange, access points as blue hexagons labelled
 * "L<level> · <n> BSSIDs", fingerprints as dots coloured by the number of BSSIDs they heard:
 * red < 10, orange < 30, light green < 60, green from 60.
 */

meta {{
  title: "osmAG WiFi";
  version: "{spec_version()}";
  description: "osmAG areas by type, doors, WiFi access points and fingerprints";
  author: "osmag-wifi";
}}

/* A light background; no default drawing of untagged nodes and other ways */
canvas {{
  fill-color: #ffffff;
  default-points: false;
  default-lines: false;
}}

/* Areas: a thin outline and a label with name and level */
area["osmAG:type"=area] {{
  z-index: -10;
  color: #6b6b6b;
  width: 1;
  fill-color: #e0e0e0;
  fill-opacity: 0.45;
  text: eval(concat(any(tag("name"), ""), " · L", any(tag("level"), "?")));
  text-position: center;
  font-size: 11;
  text-color: #333333;
  text-halo-radius: 1.5;
  text-halo-color: #ffffff;
}}"""]
    for value, colour in AREA_COLOURS.items():
        parts.append(f"""{_area_type(value)} {{
  fill-color: {colour};
  fill-opacity: 0.55;
}}""")
    parts.append(f"""/* Structure areas (buildings, floors) are containers: outline only, drawn below the rooms */
{_area_type("structure")} {{
  z-index: -20;
  fill-opacity: 0;
  color: #404040;
  width: 2.5;
  dashes: 10,4;
  text: none;
}}

/* An area way that is not closed: red and dashed, osmag-tool validate reports AREA_NOT_CLOSED */
way["osmAG:type"=area]!:closed {{
  color: #e31a1c;
  width: 3;
  dashes: 6,4;
}}

/* Passages: doors and openings on the shared wall, drawn over the outlines */
way["osmAG:type"=passage] {{
  z-index: 10;
  color: #ff7f00;
  width: 6;
  linecap: round;
  casing-width: 1;
  casing-color: #7f3f00;
}}

/* The root node: the map's origin. A bare string after text: names a tag key in JOSM, so eval() */
node[name=root] {{
  symbol-shape: square;
  symbol-size: 10;
  symbol-stroke-color: #000000;
  symbol-stroke-width: 2;
  symbol-fill-opacity: 0;
  text: eval("root");
  text-anchor-horizontal: center;
  text-anchor-vertical: below;
  font-size: 11;
  font-weight: bold;
  text-color: {ROOT_LABEL};
  text-halo-radius: 1.5;
  text-halo-color: #ffffff;
}}

/* Access points: level and number of BSSIDs in the label */
{ap} {{
  z-index: 20;
  symbol-shape: hexagon;
  symbol-size: 16;
  symbol-fill-color: #2166ac;
  symbol-stroke-color: #ffffff;
  symbol-stroke-width: 2;
  text: eval(concat("L", {level}, " · ", count(tag_regex({ap_bssids})), " BSSIDs"));
  text-anchor-horizontal: center;
  text-anchor-vertical: below;
  text-offset: -2;
  font-size: 11;
  font-weight: bold;
  text-color: #08306b;
  text-halo-radius: 2;
  text-halo-color: #ffffff;
}}

/* Fingerprints: small dots coloured by the number of BSSIDs heard, level and count at close zoom */
{fp} {{
  z-index: 15;
  symbol-shape: circle;
  symbol-size: 8;
  symbol-fill-color: {FINGERPRINT_COLOURS[0][1]};
  symbol-stroke-color: #333333;
  symbol-stroke-width: 1;
}}""")
    for threshold, colour in FINGERPRINT_COLOURS[1:]:
        parts.append(f"""{fp}[count(tag_regex({fp_bssids})) >= {threshold}] {{
  symbol-fill-color: {colour};
}}""")
    parts.append(f"""node|z21-{k["fingerprint"].condition} {{
  text: eval(concat("L", {floor}, " · ", count(tag_regex({fp_bssids}))));
  text-anchor-horizontal: center;
  text-anchor-vertical: below;
  font-size: 10;
  text-color: #404040;
  text-halo-radius: 1.5;
  text-halo-color: #ffffff;
}}

/* WiFi fixes (osmag-tool localize-scan --osm): a magenta triangle */
{fix} {{
  z-index: 20;
  symbol-shape: triangle;
  symbol-size: 14;
  symbol-fill-color: #d01c8b;
  symbol-stroke-color: #ffffff;
  symbol-stroke-width: 1.5;
  text: eval(concat("fix L", {_first_of("osmAG:WiFi:Fix:level", "?")}));
  text-anchor-horizontal: center;
  text-anchor-vertical: below;
  font-size: 11;
  font-weight: bold;
  text-color: {FIX_LABEL};
  text-halo-radius: 2;
  text-halo-color: #ffffff;
}}""")
    return "\n\n".join(parts) + "\n"
