<?xml version='1.0' encoding='UTF-8'?>
<!-- osmAG WiFi: JOSM tagging presets, generated from the osmag-wifi tag specification 1.0. Do not edit: regenerate with `osmag-tool josm export DIR`. -->
<presets xmlns="http://josm.openstreetmap.de/tagging-preset-1.0" author="osmag-wifi" version="1.0" shortdescription="osmAG WiFi" description="osmAG areas and passages, WiFi access points, fingerprints and fixes (osmag-wifi tag specification 1.0)">
  <group name="osmAG">
    <item name="Area" type="closedway" preset_name_label="true" icon="presets/landmark/building.svg">
      <label text="Closed way tagged osmAG:type=area."/>
      <key key="osmAG:type" value="area"/>
      <text key="name" text="Name (parents and passages refer to it)"/>
      <combo key="osmAG:areaType" text="Area type" values="room,corridor,structure,stairs,elevator" values_searchable="true"/>
      <text key="osmAG:parent" text="Parent area (name)"/>
      <text key="level" text="Level (an integer)" auto_increment="-1,+1"/>
      <text key="height" text="Storey height (m)"/>
    </item>
    <item name="Passage (door)" type="way" preset_name_label="true" icon="presets/barrier/entrance.svg">
      <label text="2-node way tagged osmAG:type=passage, on the wall the two areas share."/>
      <key key="osmAG:type" value="passage"/>
      <text key="name" text="Name (parents and passages refer to it)"/>
      <text key="osmAG:from" text="From area (name)"/>
      <text key="osmAG:to" text="To area (name)"/>
      <text key="level" text="Level (an integer)" auto_increment="-1,+1"/>
    </item>
    <separator/>
    <item name="WiFi access point" type="node" preset_name_label="true" icon="presets/tower/antenna.svg" name_template="?{ 'AP L{osmAG:WiFi:AP:level} · 5G {osmAG:WiFi:BSSID:5G:0}' | 'AP L{osmAG:WiFi:AP:level} · 2G4 {osmAG:WiFi:BSSID:2G4:0}' | 'AP L{osmAG:WiFi:AP:level} · 6G {osmAG:WiFi:BSSID:6G:0}' | 'AP L{osmAG:WiFi:AP:level}' | 'AP L{level}' | 'AP' }">
      <label text="Node tagged osmAG:node:type=AP: one physical access point, with every BSSID it sends."/>
      <key key="osmAG:node:type" value="AP"/>
      <text key="osmAG:WiFi:AP:level" text="Level (an integer)" auto_increment="-1,+1"/>
      <text key="osmAG:WiFi:AP:height" text="Height above the floor (m)"/>
      <text key="osmAG:WiFi:AP:sigma_m" text="Position uncertainty, 1 sigma (m)"/>
      <text key="osmAG:WiFi:AP:evidence" text="Readings the position comes from"/>
      <combo key="osmAG:WiFi:AP:source" text="Position source" values="surveyed,estimated" values_searchable="true"/>
      <check key="osmAG:WiFi:AP:learn" text="Known position, used to fit the model" disable_off="true"/>
      <text key="osmAG:WiFi:BSSID:2G4:0" text="First 2.4 GHz BSSID"/>
      <text key="osmAG:WiFi:BSSID:5G:0" text="First 5 GHz BSSID"/>
      <text key="osmAG:WiFi:BSSID:6G:0" text="First 6 GHz BSSID"/>
      <text key="level" text="OSM level (JOSM's level buttons filter by it)" auto_increment="-1,+1"/>
      <label text="More BSSIDs: osmAG:WiFi:BSSID:&lt;band&gt;:1, :2, ... (2G4, 5G, 6G)"/>
    </item>
    <item name="WiFi fingerprint" type="node" preset_name_label="true" icon="presets/telecom/connection_point.svg" name_template="?{ 'Fingerprint L{osmAG:WiFi:Fingerprint:Floor} · {osmAG:WiFi:Samples} scans' | 'Fingerprint L{osmAG:WiFi:Fingerprint:Floor}' | 'Fingerprint L{level}' | 'Fingerprint' }">
      <label text="Node tagged osmAG:node:type=fingerprint: one WiFi scan (or the mean of a few scans) taken at the node's position."/>
      <key key="osmAG:node:type" value="fingerprint"/>
      <text key="osmAG:WiFi:Fingerprint:Floor" text="Level (an integer)" auto_increment="-1,+1"/>
      <text key="osmAG:WiFi:Yaw" text="Heading, counter-clockwise from east (rad)"/>
      <check key="osmAG:WiFi:Learn" text="Used to fit the propagation model" disable_off="true"/>
      <text key="time_start_ns" text="Scan start, Unix time (ns)"/>
      <text key="time_end_ns" text="Scan end, Unix time (ns)"/>
      <text key="osmAG:WiFi:Samples" text="Scans averaged"/>
      <text key="osmAG:WiFi:BSSID:1" text="BSSID of reading 1"/>
      <text key="osmAG:WiFi:RSSI:1" text="RSSI of reading 1 (dBm)"/>
      <text key="osmAG:WiFi:Freq:1" text="Frequency of reading 1 (MHz)"/>
      <text key="level" text="OSM level (JOSM's level buttons filter by it)" auto_increment="-1,+1"/>
      <label text="More readings: osmAG:WiFi:BSSID:i, RSSI:i and Freq:i for i = 2, 3, ... (osmag-tool import-fingerprints writes them)"/>
    </item>
    <item name="WiFi fix" type="node" preset_name_label="true" icon="presets/landmark/survey_point.svg" name_template="?{ 'Fix L{osmAG:WiFi:Fix:level} · {osmAG:WiFi:Fix:sigma_m} m · {osmAG:WiFi:Fix:aps} APs' | 'Fix L{osmAG:WiFi:Fix:level}' | 'Fix L{level}' | 'Fix' }">
      <label text="Node tagged osmAG:node:type=fix: a position computed from one WiFi scan (written by localize-scan --osm)."/>
      <key key="osmAG:node:type" value="fix"/>
      <text key="osmAG:WiFi:Fix:level" text="Level (an integer)" auto_increment="-1,+1"/>
      <text key="osmAG:WiFi:Fix:sigma_m" text="Position uncertainty, 1 sigma (m)"/>
      <text key="osmAG:WiFi:Fix:aps" text="Access points the position comes from"/>
      <text key="level" text="OSM level (JOSM's level buttons filter by it)" auto_increment="-1,+1"/>
    </item>
    <separator/>
    <item name="Map origin (root)" type="node" preset_name_label="true" icon="presets/landmark/boundary_marker.svg">
      <label text="The node tagged name=root: origin of the map's local metric frame; carries the propagation model."/>
      <key key="name" value="root"/>
      <text key="osmAG:WiFi:spec_version" text="WiFi spec version"/>
      <text key="osmAG:WiFi:model:method" text="How the model was fitted"/>
      <text key="osmAG:WiFi:model:RSSI0" text="Model: RSSI0, dBm at 1 m"/>
      <text key="osmAG:WiFi:model:n" text="Model: n, path-loss exponent"/>
      <text key="osmAG:WiFi:model:wall_loss" text="Model: wall_loss, dB per wall"/>
      <text key="osmAG:WiFi:model:floor_loss" text="Model: floor_loss, dB per floor"/>
      <text key="osmAG:WiFi:model:sigma" text="Model: sigma, residual dB"/>
      <text key="osmAG:WiFi:model:links" text="Model: links fitted"/>
      <text key="osmAG:WiFi:model:max_walls" text="Model: max_walls counted per link"/>
      <text key="osmAG:WiFi:model:sigma_slope" text="Model: sigma_slope, sigma growth per 10 dB"/>
      <text key="osmAG:WiFi:model:fix_sigma_scale" text="Model: fix_sigma_scale, uncertainty factor"/>
      <text key="osmAG:WiFi:model:rx_offset" text="Model: rx_offset, dB added to readings"/>
    </item>
  </group>
</presets>
