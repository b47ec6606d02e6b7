"""JOSM tagging presets (``osmag-wifi.presets.xml``): one form per osmAG object, fields from the key table.

Each preset sets the key that makes the object what it is (``osmAG:type=area``,
``osmAG:node:type=AP``...) and has a field for every canonical key the key
table gives that object: a combo where the spec lists the values, a check for
the keys that only need to be present, text otherwise. Templated keys get a
field for their first instance (``osmAG:WiFi:BSSID:5G:0``, ``osmAG:WiFi:RSSI:1``).
WiFi nodes get a ``name_template``, so that JOSM's lists name them
("AP L1 · 5G aa:bb:cc:dd:ee:01") instead of calling each one "node".

JOSM's tag checker counts a key as known only when some preset has a field
for exactly that key, so every other reading and list index would be an
informational "Presets do not contain property key" finding. The *Every
index* group holds one form per templated object with a field for each
index the validator rules cover (:data:`~osmag_wifi_spec.josm.keys.MAX_READING_INDEX`,
:data:`~osmag_wifi_spec.josm.keys.MAX_LIST_INDEX`), which keeps the main
forms short.
"""

from __future__ import annotations

from lxml import etree

from osmag_wifi_spec.josm.keys import MAX_LIST_INDEX, MAX_READING_INDEX, band_spellings, covered_params, fill
from osmag_wifi_spec.spec.keys import KeySpec, key_table, raw_spec, spec_version

NAMESPACE = "http://josm.openstreetmap.de/tagging-preset-1.0"

#: Short field labels; the key table's description is the fallback.
LABELS = {
    "name": "Name (parents and passages refer to it)",
    "osmAG:areaType": "Area type",
    "osmAG:WiFi:wall": "Kind of its walls (radio model; unset: from the map)",
    "osmAG:parent": "Parent area (name)",
    "osmAG:from": "From area (name)",
    "osmAG:to": "To area (name)",
    "level": "Level (an integer)",
    "height": "Storey height",
    "osmAG:passage_type": "Passage type (handle: a door with a handle)",
    "osmAG:passage_status": "Open or closed",
    "osmAG:furniture_name": "Name",
    "osmAG:furniture_type": "Type (oven, storage...)",
    "osmAG:furniture_status": "Open or closed",
    "osmAG:WiFi:AP:level": "Level (an integer)",
    "osmAG:WiFi:AP:height": "Height above the floor",
    "osmAG:WiFi:AP:sigma_m": "Position uncertainty, 1 sigma",
    "osmAG:WiFi:AP:evidence": "Readings the position comes from",
    "osmAG:WiFi:AP:tx_offset": "Transmit offset over the model's RSSI0",
    "osmAG:WiFi:AP:source": "Position source (surveyed: a known position, for fit-model and localize-aps)",
    "osmAG:WiFi:AP:learn": "Known position, used to fit the model",
    "osmAG:WiFi:Fix:level": "Level (an integer)",
    "osmAG:WiFi:Fix:sigma_m": "Position uncertainty, 1 sigma",
    "osmAG:WiFi:Fix:aps": "Access points the position comes from",
    "osmAG:WiFi:BSSID:<band>:<k>": "First {band} BSSID",
    "osmAG:WiFi:Fingerprint:Floor": "Level (an integer)",
    "osmAG:WiFi:Yaw": "Heading, counter-clockwise from east",
    "osmAG:WiFi:Learn": "Used to fit the propagation model",
    "time_start_ns": "Scan start, Unix time",
    "time_end_ns": "Scan end, Unix time",
    "osmAG:WiFi:Samples": "Scans averaged",
    "osmAG:WiFi:BSSID:<i>": "BSSID of reading {i}",
    "osmAG:WiFi:RSSI:<i>": "RSSI of reading {i}",
    "osmAG:WiFi:Freq:<i>": "Frequency of reading {i}",
    "osmAG:WiFi:spec_version": "WiFi spec version",
    "osmAG:WiFi:model:method": "How the model was fitted",
    "osmAG:WiFi:model:<param>": "Model: {param}",
    "osmAG:WiFi:model:<band>:<param>": "{band} model: {param}",
    "osmAG:WiFi:simulation:<setting>": "Simulation: {setting}",
}
#: Labels of the templated keys in the every-index forms, where the first-instance label does not fit.
EVERY_LABELS = {
    "osmAG:WiFi:BSSID:<band>:<k>": "{band} BSSID {k}",
}
#: The OSM indoor ``level`` on WiFi nodes: optional, beside the osmAG key that carries the level.
WIFI_LEVEL_LABEL = "OSM level (JOSM's level buttons filter by it)"

#: What the propagation-model parameters are, for their labels.
MODEL_PARAMETERS = {
    "RSSI0": "RSSI0, dBm at 1 m",
    "n": "n, path-loss exponent",
    "wall_loss": "wall_loss, dB per wall",
    "wall_loss:outline": "wall_loss:outline, dB per wall of the outline",
    "floor_loss": "floor_loss, dB per floor",
    "sigma": "sigma, residual dB",
    "links": "links fitted",
    "max_walls": "max_walls counted per link",
    "sigma_slope": "sigma_slope, sigma growth per 10 dB",
    "fix_sigma_scale": "fix_sigma_scale, uncertainty factor",
    "rx_offset": "rx_offset, dB added to readings",
    "level_temperature": "level_temperature, level uncertainty factor",
}

# Keys whose value only says "yes, this one": a check box.
_FLAGS = ("osmAG:WiFi:Learn", "osmAG:WiFi:AP:learn")
# Level fields step up and down with buttons.
_LEVELS = ("level", "osmAG:WiFi:AP:level", "osmAG:WiFi:Fingerprint:Floor", "osmAG:WiFi:Fix:level")

#: How JOSM names WiFi nodes in its lists (JOSM's name-template syntax: the first
#: alternative whose keys are all present wins). Canonical keys first, then ``level``.
NAME_TEMPLATES = {
    "AP": "?{ 'AP L{osmAG:WiFi:AP:level} · 5G {osmAG:WiFi:BSSID:5G:0}' "
          "| 'AP L{osmAG:WiFi:AP:level} · 2G4 {osmAG:WiFi:BSSID:2G4:0}' "
          "| 'AP L{osmAG:WiFi:AP:level} · 6G {osmAG:WiFi:BSSID:6G:0}' "
          "| 'AP L{osmAG:WiFi:AP:level}' | 'AP L{level}' | 'AP' }",
    "fingerprint": "?{ 'Fingerprint L{osmAG:WiFi:Fingerprint:Floor} · {osmAG:WiFi:Samples} scans' "
                   "| 'Fingerprint L{osmAG:WiFi:Fingerprint:Floor}' | 'Fingerprint L{level}' | 'Fingerprint' }",
    "fix": "?{ 'Fix L{osmAG:WiFi:Fix:level} · {osmAG:WiFi:Fix:sigma_m} m · {osmAG:WiFi:Fix:aps} APs' "
           "| 'Fix L{osmAG:WiFi:Fix:level}' | 'Fix L{level}' | 'Fix' }",
}


def _e(parent: etree._Element, tag: str, **attrs: str) -> etree._Element:
    return etree.SubElement(parent, f"{{{NAMESPACE}}}{tag}", attrs)


def _label(spec: KeySpec, params: dict[str, str], labels: dict[str, str] = LABELS) -> str:
    """The field label of ``spec`` filled with ``params``; ``labels`` first, then :data:`LABELS`."""
    text = labels.get(spec.key) or LABELS.get(spec.key, spec.description[:1].upper() + spec.description[1:])
    if "band" in params:
        params = {**params, "band": raw_spec()["bands"][params["band"]]["label"].split(" (")[0]}
    if "param" in params:
        params = {**params, "param": MODEL_PARAMETERS.get(params["param"], params["param"])}
    text = text.format(**params)
    return f"{text} ({spec.unit})" if spec.unit else text


def _field(item: etree._Element, spec: KeySpec, key: str, label: str) -> None:
    if spec.values:
        _e(item, "combo", key=key, text=label, values=",".join(spec.values), values_searchable="true")
    elif spec.key in _FLAGS:
        # Two states only: JOSM's third would write "no", which still counts as present.
        _e(item, "check", key=key, text=label, disable_off="true")
    elif spec.key in _LEVELS:
        _e(item, "text", key=key, text=label, auto_increment="-1,+1")
    else:
        _e(item, "text", key=key, text=label)


def _fields(item: etree._Element, kind: str, skip: tuple[str, ...], *, wifi_level: bool = False) -> None:
    """A field for every key of ``kind`` in the key table, templated keys last.

    ``wifi_level`` adds the optional OSM ``level`` field, unless the key table already lists it for ``kind``.
    """
    specs = [s for s in key_table().specs if kind in s.objects]
    for spec in sorted(specs, key=lambda s: "<" in s.key):
        if spec.key in skip:
            continue
        if "<band>" in spec.key and "<param>" in spec.key:
            continue  # per-band model overrides: fit-model writes them (the every-index form has them)
        instances: list[dict[str, str]] = [{}]
        if "<i>" in spec.key:
            instances = [{"i": "1"}]
        elif "<band>" in spec.key:
            instances = [{"band": band, "k": "0"} for band in band_spellings()]
        elif "<param>" in spec.key:
            instances = [{"param": p} for p in raw_spec()["placeholders"]["param"]["pattern"].split("|")]
        elif "<setting>" in spec.key:
            instances = [{"setting": p} for p in raw_spec()["placeholders"]["setting"]["pattern"].split("|")]
        for params in instances:
            _field(item, spec, fill(spec.key, params), _label(spec, params))
    if wifi_level and not any(s.key == "level" for s in specs):
        _e(item, "text", key="level", text=WIFI_LEVEL_LABEL, auto_increment="-1,+1")


def _every_index(item: etree._Element, kind: str) -> None:
    """A field for every index the validator rules cover, of every templated key of ``kind``."""
    specs = [s for s in key_table().specs
             if kind in s.objects and ("<i>" in s.key or "<k>" in s.key or "<band>:<param>" in s.key)]
    # Reading by reading (BSSID, RSSI, Freq of reading 0, then of 1...); AP lists band by band.
    rows = [(params, spec) for spec in specs for params in covered_params(spec)]
    rows.sort(key=lambda row: (row[0].get("band", ""), int(row[0].get("i") or row[0].get("k") or 0)))
    for params, spec in rows:
        _field(item, spec, fill(spec.key, params), _label(spec, params, EVERY_LABELS))


#: Icons from JOSM's own image set.
ICONS = {
    "AP": "presets/tower/antenna.svg",
    "fingerprint": "presets/telecom/connection_point.svg",
    "fix": "presets/landmark/survey_point.svg",
    "root": "presets/landmark/boundary_marker.svg",
}
EVERY_GROUP = "Every index"
EVERY_AP = f"WiFi access point: BSSIDs 0-{MAX_LIST_INDEX} per band"
EVERY_FINGERPRINT = f"WiFi fingerprint: readings 0-{MAX_READING_INDEX}"
EVERY_ROOT = "Map origin (root): per-band model"


def _sentence(text: str) -> str:
    return text[:1].upper() + text[1:] + "."


def render() -> str:
    """The whole ``osmag-wifi.presets.xml``."""
    version = spec_version()
    root = etree.Element(f"{{{NAMESPACE}}}presets", nsmap={None: NAMESPACE}, attrib={
        "author": "osmag-wifi", "version": version, "shortdescription": "osmAG WiFi",
        "description": "osmAG areas and passages, WiFi access points, fingerprints and fixes "
                       f"(osmag-wifi tag specification {version})",
    })
    root.addprevious(etree.Comment(
        f" osmAG WiFi: JOSM tagging presets, generated from the osmag-wifi tag specification {version}. "
        "Do not edit: regenerate with `osmag-tool josm export DIR`. "))
    group = _e(root, "group", name="osmAG")
    objects = raw_spec()["objects"]

    area = _e(group, "item", name="Area", type="closedway", preset_name_label="true",
              icon="presets/landmark/building.svg")
    _e(area, "label", text=_sentence(objects["area"]))
    _e(area, "key", key="osmAG:type", value="area")
    _e(area, "text", key="name", text=LABELS["name"])
    _fields(area, "area", skip=("osmAG:type",))

    passage = _e(group, "item", name="Passage (door)", type="way", preset_name_label="true",
                 icon="presets/barrier/entrance.svg")
    _e(passage, "label", text=_sentence(objects["passage"] + ", on the wall the two areas share"))
    _e(passage, "key", key="osmAG:type", value="passage")
    _e(passage, "text", key="name", text=LABELS["name"])
    _fields(passage, "passage", skip=("osmAG:type",))

    furniture = _e(group, "item", name="Furniture", type="way,closedway", preset_name_label="true",
                   icon="presets/shop/furniture.svg")
    _e(furniture, "label", text=_sentence(objects["furniture"]))
    _fields(furniture, "furniture", skip=())
    for field in furniture.iter(f"{{{NAMESPACE}}}text"):
        if field.get("key") == "osmAG:furniture_type":
            field.set("match", "key")  # no osmAG:type to match on: JOSM names such a way Furniture by this key

    _e(group, "separator")
    ap = _e(group, "item", name="WiFi access point", type="node", preset_name_label="true",
            icon=ICONS["AP"], name_template=NAME_TEMPLATES["AP"])
    _e(ap, "label", text=_sentence(objects["AP"]))
    _e(ap, "key", key="osmAG:node:type", value="AP")
    _fields(ap, "AP", skip=("osmAG:node:type",), wifi_level=True)
    _e(ap, "label", text="More BSSIDs, osmAG:WiFi:BSSID:<band>:1, :2, ... (2G4, 5G, 6G): "
                         f"Presets > osmAG > {EVERY_GROUP} > {EVERY_AP}")

    fp = _e(group, "item", name="WiFi fingerprint", type="node", preset_name_label="true",
            icon=ICONS["fingerprint"], name_template=NAME_TEMPLATES["fingerprint"])
    _e(fp, "label", text=_sentence(objects["fingerprint"]))
    _e(fp, "key", key="osmAG:node:type", value="fingerprint")
    _fields(fp, "fingerprint", skip=("osmAG:node:type",), wifi_level=True)
    _e(fp, "label", text="More readings, osmAG:WiFi:BSSID:i, RSSI:i and Freq:i for i = 2, 3, ... "
                         "(osmag-tool import-fingerprints writes them): "
                         f"Presets > osmAG > {EVERY_GROUP} > {EVERY_FINGERPRINT}")

    fix = _e(group, "item", name="WiFi fix", type="node", preset_name_label="true",
             icon=ICONS["fix"], name_template=NAME_TEMPLATES["fix"])
    _e(fix, "label", text=_sentence(objects["fix"]))
    _e(fix, "key", key="osmAG:node:type", value="fix")
    _fields(fix, "fix", skip=("osmAG:node:type",), wifi_level=True)

    _e(group, "separator")
    origin = _e(group, "item", name="Map origin (root)", type="node", preset_name_label="true",
                icon=ICONS["root"])
    _e(origin, "label", text=_sentence(objects["root"]))
    _e(origin, "key", key="name", value="root")
    _fields(origin, "root", skip=())
    _e(origin, "label", text="Per-band model parameters, osmAG:WiFi:model:<band>:<param> (fit-model writes them): "
                             f"Presets > osmAG > {EVERY_GROUP} > {EVERY_ROOT}")

    _e(group, "separator")
    every = _e(group, "group", name=EVERY_GROUP)
    for name, kind, match in ((EVERY_AP, "AP", ("osmAG:node:type", "AP")),
                              (EVERY_FINGERPRINT, "fingerprint", ("osmAG:node:type", "fingerprint")),
                              (EVERY_ROOT, "root", ("name", "root"))):
        item = _e(every, "item", name=name, type="node", preset_name_label="true", icon=ICONS[kind])
        _e(item, "label", text="One field for each index the osmAG validator rules check: JOSM's tag checker "
                               "knows a key only from a preset field.")
        _e(item, "key", key=match[0], value=match[1])
        _every_index(item, kind)
    text: str = etree.tostring(root.getroottree(), pretty_print=True, xml_declaration=True,
                               encoding="UTF-8").decode("utf-8")
    return text
