<?xml version='1.0' encoding='UTF-8'?>
<!-- osmAG WiFi: JOSM tagging presets, generated from the osmag-wifi tag specification 1.0. Do not edit: regenerate with `osmag-tool josm export DIR`. -->
<presets xmlns="http://josm.openstreetmap.de/tagging-preset-1.0" author="osmag-wifi" version="1.0" shortdescription="osmAG WiFi" description="osmAG areas and passages, WiFi access points, fingerprints and fixes (osmag-wifi tag specification 1.0)">
  <group name="osmAG">
    <item name="Area" type="closedway" preset_name_label="true" icon="presets/landmark/building.svg">
      <label text="Closed way tagged osmAG:type=area."/>
      <key key="osmAG:type" value="area"/>
      <text key="name" text="Name (parents and passages refer to it)"/>
      <combo key="osmAG:areaType" text="Area type" values="room,corridor,structure,stairs,elevator" values_searchable="true"/>
      <combo key="osmAG:WiFi:wall" text="Kind of its walls (radio model; unset: from the map)" values="outline,inner" values_searchable="true"/>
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
      <text key="osmAG:passage_type" text="Passage type (handle: a door with a handle)"/>
      <combo key="osmAG:passage_status" text="Open or closed" values="open,closed" values_searchable="true"/>
    </item>
    <item name="Furniture" type="way,closedway" preset_name_label="true" icon="presets/shop/furniture.svg">
      <label text="Way tagged osmAG:furniture_type or osmAG:furniture_name and no osmAG:type: furniture of the osmAG standard, standing in its osmAG:parent area."/>
      <text key="osmAG:furniture_name" text="Name"/>
      <text key="osmAG:furniture_type" text="Type (oven, storage...)" match="key"/>
      <combo key="osmAG:furniture_status" text="Open or closed" values="open,closed" values_searchable="true"/>
      <text key="osmAG:parent" text="Parent area (name)"/>
    </item>
    <separator/>
    <item name="WiFi access point" type="node" preset_name_label="true" icon="presets/tower/antenna.svg" name_template="?{ 'AP L{osmAG:WiFi:AP:level} · 5G {osmAG:WiFi:BSSID:5G:0}' | 'AP L{osmAG:WiFi:AP:level} · 2G4 {osmAG:WiFi:BSSID:2G4:0}' | 'AP L{osmAG:WiFi:AP:level} · 6G {osmAG:WiFi:BSSID:6G:0}' | 'AP L{osmAG:WiFi:AP:level}' | 'AP L{level}' | 'AP' }">
      <label text="Node tagged osmAG:node:type=AP: one physical access point, with every BSSID it sends."/>
      <key key="osmAG:node:type" value="AP"/>
      <text key="osmAG:WiFi:AP:level" text="Level (an integer)" auto_increment="-1,+1"/>
      <text key="osmAG:WiFi:AP:height" text="Height above the floor (m)"/>
      <text key="osmAG:WiFi:AP:sigma_m" text="Position uncertainty, 1 sigma (m)"/>
      <text key="osmAG:WiFi:AP:evidence" text="Readings the position comes from"/>
      <text key="osmAG:WiFi:AP:tx_offset" text="Transmit offset over the model's RSSI0 (dB)"/>
      <combo key="osmAG:WiFi:AP:source" text="Position source (surveyed: a known position, for fit-model and localize-aps)" values="surveyed,estimated" values_searchable="true"/>
      <check key="osmAG:WiFi:AP:learn" text="Known position, used to fit the model" disable_off="true"/>
      <text key="level" text="Level (an integer)" auto_increment="-1,+1"/>
      <text key="osmAG:WiFi:BSSID:2G4:0" text="First 2.4 GHz BSSID"/>
      <text key="osmAG:WiFi:BSSID:5G:0" text="First 5 GHz BSSID"/>
      <text key="osmAG:WiFi:BSSID:6G:0" text="First 6 GHz BSSID"/>
      <label text="More BSSIDs, osmAG:WiFi:BSSID:&lt;band&gt;:1, :2, ... (2G4, 5G, 6G): Presets &gt; osmAG &gt; Every index &gt; WiFi access point: BSSIDs 0-15 per band"/>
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
      <text key="level" text="Level (an integer)" auto_increment="-1,+1"/>
      <text key="osmAG:WiFi:BSSID:1" text="BSSID of reading 1"/>
      <text key="osmAG:WiFi:RSSI:1" text="RSSI of reading 1 (dBm)"/>
      <text key="osmAG:WiFi:Freq:1" text="Frequency of reading 1 (MHz)"/>
      <label text="More readings, osmAG:WiFi:BSSID:i, RSSI:i and Freq:i for i = 2, 3, ... (osmag-tool import-fingerprints writes them): Presets &gt; osmAG &gt; Every index &gt; WiFi fingerprint: readings 0-127"/>
    </item>
    <item name="WiFi fix" type="node" preset_name_label="true" icon="presets/landmark/survey_point.svg" name_template="?{ 'Fix L{osmAG:WiFi:Fix:level} · {osmAG:WiFi:Fix:sigma_m} m · {osmAG:WiFi:Fix:aps} APs' | 'Fix L{osmAG:WiFi:Fix:level}' | 'Fix L{level}' | 'Fix' }">
      <label text="Node tagged osmAG:node:type=fix: a position computed from one WiFi scan (written by localize-scan --osm)."/>
      <key key="osmAG:node:type" value="fix"/>
      <text key="osmAG:WiFi:Fix:level" text="Level (an integer)" auto_increment="-1,+1"/>
      <text key="osmAG:WiFi:Fix:sigma_m" text="Position uncertainty, 1 sigma (m)"/>
      <text key="osmAG:WiFi:Fix:aps" text="Access points the position comes from"/>
      <text key="level" text="Level (an integer)" auto_increment="-1,+1"/>
    </item>
    <separator/>
    <item name="Map origin (root)" type="node" preset_name_label="true" icon="presets/landmark/boundary_marker.svg">
      <label text="The node tagged name=root: origin of the map's local metric frame; carries the propagation model."/>
      <key key="name" value="root"/>
      <text key="osmAG:WiFi:spec_version" text="WiFi spec version"/>
      <text key="osmAG:WiFi:model:method" text="How the model was fitted"/>
      <text key="osmAG:WiFi:survey:transform" text="The 2-D transform import-fingerprints moved the survey's trajectory by, from its own frame into the map's local frame: x,y,yaw,scale (metres, degrees counter-clockwise, a factor); map = scale * R(yaw) * p + (x, y)"/>
      <combo key="osmAG:WiFi:survey:transform_method" text="How that transform was found: given, fitted to control points, or estimated by aligning the trajectory with the map's walkable areas" values="transform,control-points,align" values_searchable="true"/>
      <text key="osmAG:WiFi:model:RSSI0" text="Model: RSSI0, dBm at 1 m"/>
      <text key="osmAG:WiFi:model:n" text="Model: n, path-loss exponent"/>
      <text key="osmAG:WiFi:model:wall_loss" text="Model: wall_loss, dB per wall"/>
      <text key="osmAG:WiFi:model:wall_loss:outline" text="Model: wall_loss:outline, dB per wall of the outline"/>
      <text key="osmAG:WiFi:model:floor_loss" text="Model: floor_loss, dB per floor"/>
      <text key="osmAG:WiFi:model:sigma" text="Model: sigma, residual dB"/>
      <text key="osmAG:WiFi:model:links" text="Model: links fitted"/>
      <text key="osmAG:WiFi:model:max_walls" text="Model: max_walls counted per link"/>
      <text key="osmAG:WiFi:model:sigma_slope" text="Model: sigma_slope, sigma growth per 10 dB"/>
      <text key="osmAG:WiFi:model:fix_sigma_scale" text="Model: fix_sigma_scale, uncertainty factor"/>
      <text key="osmAG:WiFi:model:rx_offset" text="Model: rx_offset, dB added to readings"/>
      <text key="osmAG:WiFi:model:level_temperature" text="Model: level_temperature, level uncertainty factor"/>
      <text key="osmAG:WiFi:simulation:RSSI0" text="Simulation: RSSI0"/>
      <text key="osmAG:WiFi:simulation:n" text="Simulation: n"/>
      <text key="osmAG:WiFi:simulation:wall_loss" text="Simulation: wall_loss"/>
      <text key="osmAG:WiFi:simulation:outline_wall_loss" text="Simulation: outline_wall_loss"/>
      <text key="osmAG:WiFi:simulation:wall_spread" text="Simulation: wall_spread"/>
      <text key="osmAG:WiFi:simulation:floor_loss" text="Simulation: floor_loss"/>
      <text key="osmAG:WiFi:simulation:tx_offset_sd" text="Simulation: tx_offset_sd"/>
      <text key="osmAG:WiFi:simulation:rx_offset" text="Simulation: rx_offset"/>
      <text key="osmAG:WiFi:simulation:sigma" text="Simulation: sigma"/>
      <text key="osmAG:WiFi:simulation:seed" text="Simulation: seed"/>
      <text key="osmAG:WiFi:simulation:points" text="Simulation: points"/>
      <text key="osmAG:WiFi:simulation:survey" text="Simulation: survey"/>
      <label text="Per-band model parameters, osmAG:WiFi:model:&lt;band&gt;:&lt;param&gt; (fit-model writes them): Presets &gt; osmAG &gt; Every index &gt; Map origin (root): per-band model"/>
    </item>
    <separator/>
    <group name="Every index">
      <item name="WiFi access point: BSSIDs 0-15 per band" type="node" preset_name_label="true" icon="presets/tower/antenna.svg">
        <label text="One field for each index the osmAG validator rules check: JOSM's tag checker knows a key only from a preset field."/>
        <key key="osmAG:node:type" value="AP"/>
        <text key="osmAG:WiFi:BSSID:2G4:0" text="2.4 GHz BSSID 0"/>
        <text key="osmAG:WiFi:BSSID:2G4:1" text="2.4 GHz BSSID 1"/>
        <text key="osmAG:WiFi:BSSID:2G4:2" text="2.4 GHz BSSID 2"/>
        <text key="osmAG:WiFi:BSSID:2G4:3" text="2.4 GHz BSSID 3"/>
        <text key="osmAG:WiFi:BSSID:2G4:4" text="2.4 GHz BSSID 4"/>
        <text key="osmAG:WiFi:BSSID:2G4:5" text="2.4 GHz BSSID 5"/>
        <text key="osmAG:WiFi:BSSID:2G4:6" text="2.4 GHz BSSID 6"/>
        <text key="osmAG:WiFi:BSSID:2G4:7" text="2.4 GHz BSSID 7"/>
        <text key="osmAG:WiFi:BSSID:2G4:8" text="2.4 GHz BSSID 8"/>
        <text key="osmAG:WiFi:BSSID:2G4:9" text="2.4 GHz BSSID 9"/>
        <text key="osmAG:WiFi:BSSID:2G4:10" text="2.4 GHz BSSID 10"/>
        <text key="osmAG:WiFi:BSSID:2G4:11" text="2.4 GHz BSSID 11"/>
        <text key="osmAG:WiFi:BSSID:2G4:12" text="2.4 GHz BSSID 12"/>
        <text key="osmAG:WiFi:BSSID:2G4:13" text="2.4 GHz BSSID 13"/>
        <text key="osmAG:WiFi:BSSID:2G4:14" text="2.4 GHz BSSID 14"/>
        <text key="osmAG:WiFi:BSSID:2G4:15" text="2.4 GHz BSSID 15"/>
        <text key="osmAG:WiFi:BSSID:5G:0" text="5 GHz BSSID 0"/>
        <text key="osmAG:WiFi:BSSID:5G:1" text="5 GHz BSSID 1"/>
        <text key="osmAG:WiFi:BSSID:5G:2" text="5 GHz BSSID 2"/>
        <text key="osmAG:WiFi:BSSID:5G:3" text="5 GHz BSSID 3"/>
        <text key="osmAG:WiFi:BSSID:5G:4" text="5 GHz BSSID 4"/>
        <text key="osmAG:WiFi:BSSID:5G:5" text="5 GHz BSSID 5"/>
        <text key="osmAG:WiFi:BSSID:5G:6" text="5 GHz BSSID 6"/>
        <text key="osmAG:WiFi:BSSID:5G:7" text="5 GHz BSSID 7"/>
        <text key="osmAG:WiFi:BSSID:5G:8" text="5 GHz BSSID 8"/>
        <text key="osmAG:WiFi:BSSID:5G:9" text="5 GHz BSSID 9"/>
        <text key="osmAG:WiFi:BSSID:5G:10" text="5 GHz BSSID 10"/>
        <text key="osmAG:WiFi:BSSID:5G:11" text="5 GHz BSSID 11"/>
        <text key="osmAG:WiFi:BSSID:5G:12" text="5 GHz BSSID 12"/>
        <text key="osmAG:WiFi:BSSID:5G:13" text="5 GHz BSSID 13"/>
        <text key="osmAG:WiFi:BSSID:5G:14" text="5 GHz BSSID 14"/>
        <text key="osmAG:WiFi:BSSID:5G:15" text="5 GHz BSSID 15"/>
        <text key="osmAG:WiFi:BSSID:6G:0" text="6 GHz BSSID 0"/>
        <text key="osmAG:WiFi:BSSID:6G:1" text="6 GHz BSSID 1"/>
        <text key="osmAG:WiFi:BSSID:6G:2" text="6 GHz BSSID 2"/>
        <text key="osmAG:WiFi:BSSID:6G:3" text="6 GHz BSSID 3"/>
        <text key="osmAG:WiFi:BSSID:6G:4" text="6 GHz BSSID 4"/>
        <text key="osmAG:WiFi:BSSID:6G:5" text="6 GHz BSSID 5"/>
        <text key="osmAG:WiFi:BSSID:6G:6" text="6 GHz BSSID 6"/>
        <text key="osmAG:WiFi:BSSID:6G:7" text="6 GHz BSSID 7"/>
        <text key="osmAG:WiFi:BSSID:6G:8" text="6 GHz BSSID 8"/>
        <text key="osmAG:WiFi:BSSID:6G:9" text="6 GHz BSSID 9"/>
        <text key="osmAG:WiFi:BSSID:6G:10" text="6 GHz BSSID 10"/>
        <text key="osmAG:WiFi:BSSID:6G:11" text="6 GHz BSSID 11"/>
        <text key="osmAG:WiFi:BSSID:6G:12" text="6 GHz BSSID 12"/>
        <text key="osmAG:WiFi:BSSID:6G:13" text="6 GHz BSSID 13"/>
        <text key="osmAG:WiFi:BSSID:6G:14" text="6 GHz BSSID 14"/>
        <text key="osmAG:WiFi:BSSID:6G:15" text="6 GHz BSSID 15"/>
      </item>
      <item name="WiFi fingerprint: readings 0-127" type="node" preset_name_label="true" icon="presets/telecom/connection_point.svg">
        <label text="One field for each index the osmAG validator rules check: JOSM's tag checker knows a key only from a preset field."/>
        <key key="osmAG:node:type" value="fingerprint"/>
        <text key="osmAG:WiFi:BSSID:0" text="BSSID of reading 0"/>
        <text key="osmAG:WiFi:RSSI:0" text="RSSI of reading 0 (dBm)"/>
        <text key="osmAG:WiFi:Freq:0" text="Frequency of reading 0 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:1" text="BSSID of reading 1"/>
        <text key="osmAG:WiFi:RSSI:1" text="RSSI of reading 1 (dBm)"/>
        <text key="osmAG:WiFi:Freq:1" text="Frequency of reading 1 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:2" text="BSSID of reading 2"/>
        <text key="osmAG:WiFi:RSSI:2" text="RSSI of reading 2 (dBm)"/>
        <text key="osmAG:WiFi:Freq:2" text="Frequency of reading 2 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:3" text="BSSID of reading 3"/>
        <text key="osmAG:WiFi:RSSI:3" text="RSSI of reading 3 (dBm)"/>
        <text key="osmAG:WiFi:Freq:3" text="Frequency of reading 3 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:4" text="BSSID of reading 4"/>
        <text key="osmAG:WiFi:RSSI:4" text="RSSI of reading 4 (dBm)"/>
        <text key="osmAG:WiFi:Freq:4" text="Frequency of reading 4 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:5" text="BSSID of reading 5"/>
        <text key="osmAG:WiFi:RSSI:5" text="RSSI of reading 5 (dBm)"/>
        <text key="osmAG:WiFi:Freq:5" text="Frequency of reading 5 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:6" text="BSSID of reading 6"/>
        <text key="osmAG:WiFi:RSSI:6" text="RSSI of reading 6 (dBm)"/>
        <text key="osmAG:WiFi:Freq:6" text="Frequency of reading 6 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:7" text="BSSID of reading 7"/>
        <text key="osmAG:WiFi:RSSI:7" text="RSSI of reading 7 (dBm)"/>
        <text key="osmAG:WiFi:Freq:7" text="Frequency of reading 7 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:8" text="BSSID of reading 8"/>
        <text key="osmAG:WiFi:RSSI:8" text="RSSI of reading 8 (dBm)"/>
        <text key="osmAG:WiFi:Freq:8" text="Frequency of reading 8 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:9" text="BSSID of reading 9"/>
        <text key="osmAG:WiFi:RSSI:9" text="RSSI of reading 9 (dBm)"/>
        <text key="osmAG:WiFi:Freq:9" text="Frequency of reading 9 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:10" text="BSSID of reading 10"/>
        <text key="osmAG:WiFi:RSSI:10" text="RSSI of reading 10 (dBm)"/>
        <text key="osmAG:WiFi:Freq:10" text="Frequency of reading 10 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:11" text="BSSID of reading 11"/>
        <text key="osmAG:WiFi:RSSI:11" text="RSSI of reading 11 (dBm)"/>
        <text key="osmAG:WiFi:Freq:11" text="Frequency of reading 11 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:12" text="BSSID of reading 12"/>
        <text key="osmAG:WiFi:RSSI:12" text="RSSI of reading 12 (dBm)"/>
        <text key="osmAG:WiFi:Freq:12" text="Frequency of reading 12 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:13" text="BSSID of reading 13"/>
        <text key="osmAG:WiFi:RSSI:13" text="RSSI of reading 13 (dBm)"/>
        <text key="osmAG:WiFi:Freq:13" text="Frequency of reading 13 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:14" text="BSSID of reading 14"/>
        <text key="osmAG:WiFi:RSSI:14" text="RSSI of reading 14 (dBm)"/>
        <text key="osmAG:WiFi:Freq:14" text="Frequency of reading 14 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:15" text="BSSID of reading 15"/>
        <text key="osmAG:WiFi:RSSI:15" text="RSSI of reading 15 (dBm)"/>
        <text key="osmAG:WiFi:Freq:15" text="Frequency of reading 15 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:16" text="BSSID of reading 16"/>
        <text key="osmAG:WiFi:RSSI:16" text="RSSI of reading 16 (dBm)"/>
        <text key="osmAG:WiFi:Freq:16" text="Frequency of reading 16 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:17" text="BSSID of reading 17"/>
        <text key="osmAG:WiFi:RSSI:17" text="RSSI of reading 17 (dBm)"/>
        <text key="osmAG:WiFi:Freq:17" text="Frequency of reading 17 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:18" text="BSSID of reading 18"/>
        <text key="osmAG:WiFi:RSSI:18" text="RSSI of reading 18 (dBm)"/>
        <text key="osmAG:WiFi:Freq:18" text="Frequency of reading 18 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:19" text="BSSID of reading 19"/>
        <text key="osmAG:WiFi:RSSI:19" text="RSSI of reading 19 (dBm)"/>
        <text key="osmAG:WiFi:Freq:19" text="Frequency of reading 19 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:20" text="BSSID of reading 20"/>
        <text key="osmAG:WiFi:RSSI:20" text="RSSI of reading 20 (dBm)"/>
        <text key="osmAG:WiFi:Freq:20" text="Frequency of reading 20 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:21" text="BSSID of reading 21"/>
        <text key="osmAG:WiFi:RSSI:21" text="RSSI of reading 21 (dBm)"/>
        <text key="osmAG:WiFi:Freq:21" text="Frequency of reading 21 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:22" text="BSSID of reading 22"/>
        <text key="osmAG:WiFi:RSSI:22" text="RSSI of reading 22 (dBm)"/>
        <text key="osmAG:WiFi:Freq:22" text="Frequency of reading 22 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:23" text="BSSID of reading 23"/>
        <text key="osmAG:WiFi:RSSI:23" text="RSSI of reading 23 (dBm)"/>
        <text key="osmAG:WiFi:Freq:23" text="Frequency of reading 23 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:24" text="BSSID of reading 24"/>
        <text key="osmAG:WiFi:RSSI:24" text="RSSI of reading 24 (dBm)"/>
        <text key="osmAG:WiFi:Freq:24" text="Frequency of reading 24 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:25" text="BSSID of reading 25"/>
        <text key="osmAG:WiFi:RSSI:25" text="RSSI of reading 25 (dBm)"/>
        <text key="osmAG:WiFi:Freq:25" text="Frequency of reading 25 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:26" text="BSSID of reading 26"/>
        <text key="osmAG:WiFi:RSSI:26" text="RSSI of reading 26 (dBm)"/>
        <text key="osmAG:WiFi:Freq:26" text="Frequency of reading 26 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:27" text="BSSID of reading 27"/>
        <text key="osmAG:WiFi:RSSI:27" text="RSSI of reading 27 (dBm)"/>
        <text key="osmAG:WiFi:Freq:27" text="Frequency of reading 27 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:28" text="BSSID of reading 28"/>
        <text key="osmAG:WiFi:RSSI:28" text="RSSI of reading 28 (dBm)"/>
        <text key="osmAG:WiFi:Freq:28" text="Frequency of reading 28 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:29" text="BSSID of reading 29"/>
        <text key="osmAG:WiFi:RSSI:29" text="RSSI of reading 29 (dBm)"/>
        <text key="osmAG:WiFi:Freq:29" text="Frequency of reading 29 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:30" text="BSSID of reading 30"/>
        <text key="osmAG:WiFi:RSSI:30" text="RSSI of reading 30 (dBm)"/>
        <text key="osmAG:WiFi:Freq:30" text="Frequency of reading 30 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:31" text="BSSID of reading 31"/>
        <text key="osmAG:WiFi:RSSI:31" text="RSSI of reading 31 (dBm)"/>
        <text key="osmAG:WiFi:Freq:31" text="Frequency of reading 31 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:32" text="BSSID of reading 32"/>
        <text key="osmAG:WiFi:RSSI:32" text="RSSI of reading 32 (dBm)"/>
        <text key="osmAG:WiFi:Freq:32" text="Frequency of reading 32 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:33" text="BSSID of reading 33"/>
        <text key="osmAG:WiFi:RSSI:33" text="RSSI of reading 33 (dBm)"/>
        <text key="osmAG:WiFi:Freq:33" text="Frequency of reading 33 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:34" text="BSSID of reading 34"/>
        <text key="osmAG:WiFi:RSSI:34" text="RSSI of reading 34 (dBm)"/>
        <text key="osmAG:WiFi:Freq:34" text="Frequency of reading 34 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:35" text="BSSID of reading 35"/>
        <text key="osmAG:WiFi:RSSI:35" text="RSSI of reading 35 (dBm)"/>
        <text key="osmAG:WiFi:Freq:35" text="Frequency of reading 35 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:36" text="BSSID of reading 36"/>
        <text key="osmAG:WiFi:RSSI:36" text="RSSI of reading 36 (dBm)"/>
        <text key="osmAG:WiFi:Freq:36" text="Frequency of reading 36 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:37" text="BSSID of reading 37"/>
        <text key="osmAG:WiFi:RSSI:37" text="RSSI of reading 37 (dBm)"/>
        <text key="osmAG:WiFi:Freq:37" text="Frequency of reading 37 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:38" text="BSSID of reading 38"/>
        <text key="osmAG:WiFi:RSSI:38" text="RSSI of reading 38 (dBm)"/>
        <text key="osmAG:WiFi:Freq:38" text="Frequency of reading 38 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:39" text="BSSID of reading 39"/>
        <text key="osmAG:WiFi:RSSI:39" text="RSSI of reading 39 (dBm)"/>
        <text key="osmAG:WiFi:Freq:39" text="Frequency of reading 39 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:40" text="BSSID of reading 40"/>
        <text key="osmAG:WiFi:RSSI:40" text="RSSI of reading 40 (dBm)"/>
        <text key="osmAG:WiFi:Freq:40" text="Frequency of reading 40 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:41" text="BSSID of reading 41"/>
        <text key="osmAG:WiFi:RSSI:41" text="RSSI of reading 41 (dBm)"/>
        <text key="osmAG:WiFi:Freq:41" text="Frequency of reading 41 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:42" text="BSSID of reading 42"/>
        <text key="osmAG:WiFi:RSSI:42" text="RSSI of reading 42 (dBm)"/>
        <text key="osmAG:WiFi:Freq:42" text="Frequency of reading 42 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:43" text="BSSID of reading 43"/>
        <text key="osmAG:WiFi:RSSI:43" text="RSSI of reading 43 (dBm)"/>
        <text key="osmAG:WiFi:Freq:43" text="Frequency of reading 43 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:44" text="BSSID of reading 44"/>
        <text key="osmAG:WiFi:RSSI:44" text="RSSI of reading 44 (dBm)"/>
        <text key="osmAG:WiFi:Freq:44" text="Frequency of reading 44 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:45" text="BSSID of reading 45"/>
        <text key="osmAG:WiFi:RSSI:45" text="RSSI of reading 45 (dBm)"/>
        <text key="osmAG:WiFi:Freq:45" text="Frequency of reading 45 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:46" text="BSSID of reading 46"/>
        <text key="osmAG:WiFi:RSSI:46" text="RSSI of reading 46 (dBm)"/>
        <text key="osmAG:WiFi:Freq:46" text="Frequency of reading 46 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:47" text="BSSID of reading 47"/>
        <text key="osmAG:WiFi:RSSI:47" text="RSSI of reading 47 (dBm)"/>
        <text key="osmAG:WiFi:Freq:47" text="Frequency of reading 47 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:48" text="BSSID of reading 48"/>
        <text key="osmAG:WiFi:RSSI:48" text="RSSI of reading 48 (dBm)"/>
        <text key="osmAG:WiFi:Freq:48" text="Frequency of reading 48 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:49" text="BSSID of reading 49"/>
        <text key="osmAG:WiFi:RSSI:49" text="RSSI of reading 49 (dBm)"/>
        <text key="osmAG:WiFi:Freq:49" text="Frequency of reading 49 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:50" text="BSSID of reading 50"/>
        <text key="osmAG:WiFi:RSSI:50" text="RSSI of reading 50 (dBm)"/>
        <text key="osmAG:WiFi:Freq:50" text="Frequency of reading 50 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:51" text="BSSID of reading 51"/>
        <text key="osmAG:WiFi:RSSI:51" text="RSSI of reading 51 (dBm)"/>
        <text key="osmAG:WiFi:Freq:51" text="Frequency of reading 51 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:52" text="BSSID of reading 52"/>
        <text key="osmAG:WiFi:RSSI:52" text="RSSI of reading 52 (dBm)"/>
        <text key="osmAG:WiFi:Freq:52" text="Frequency of reading 52 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:53" text="BSSID of reading 53"/>
        <text key="osmAG:WiFi:RSSI:53" text="RSSI of reading 53 (dBm)"/>
        <text key="osmAG:WiFi:Freq:53" text="Frequency of reading 53 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:54" text="BSSID of reading 54"/>
        <text key="osmAG:WiFi:RSSI:54" text="RSSI of reading 54 (dBm)"/>
        <text key="osmAG:WiFi:Freq:54" text="Frequency of reading 54 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:55" text="BSSID of reading 55"/>
        <text key="osmAG:WiFi:RSSI:55" text="RSSI of reading 55 (dBm)"/>
        <text key="osmAG:WiFi:Freq:55" text="Frequency of reading 55 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:56" text="BSSID of reading 56"/>
        <text key="osmAG:WiFi:RSSI:56" text="RSSI of reading 56 (dBm)"/>
        <text key="osmAG:WiFi:Freq:56" text="Frequency of reading 56 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:57" text="BSSID of reading 57"/>
        <text key="osmAG:WiFi:RSSI:57" text="RSSI of reading 57 (dBm)"/>
        <text key="osmAG:WiFi:Freq:57" text="Frequency of reading 57 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:58" text="BSSID of reading 58"/>
        <text key="osmAG:WiFi:RSSI:58" text="RSSI of reading 58 (dBm)"/>
        <text key="osmAG:WiFi:Freq:58" text="Frequency of reading 58 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:59" text="BSSID of reading 59"/>
        <text key="osmAG:WiFi:RSSI:59" text="RSSI of reading 59 (dBm)"/>
        <text key="osmAG:WiFi:Freq:59" text="Frequency of reading 59 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:60" text="BSSID of reading 60"/>
        <text key="osmAG:WiFi:RSSI:60" text="RSSI of reading 60 (dBm)"/>
        <text key="osmAG:WiFi:Freq:60" text="Frequency of reading 60 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:61" text="BSSID of reading 61"/>
        <text key="osmAG:WiFi:RSSI:61" text="RSSI of reading 61 (dBm)"/>
        <text key="osmAG:WiFi:Freq:61" text="Frequency of reading 61 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:62" text="BSSID of reading 62"/>
        <text key="osmAG:WiFi:RSSI:62" text="RSSI of reading 62 (dBm)"/>
        <text key="osmAG:WiFi:Freq:62" text="Frequency of reading 62 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:63" text="BSSID of reading 63"/>
        <text key="osmAG:WiFi:RSSI:63" text="RSSI of reading 63 (dBm)"/>
        <text key="osmAG:WiFi:Freq:63" text="Frequency of reading 63 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:64" text="BSSID of reading 64"/>
        <text key="osmAG:WiFi:RSSI:64" text="RSSI of reading 64 (dBm)"/>
        <text key="osmAG:WiFi:Freq:64" text="Frequency of reading 64 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:65" text="BSSID of reading 65"/>
        <text key="osmAG:WiFi:RSSI:65" text="RSSI of reading 65 (dBm)"/>
        <text key="osmAG:WiFi:Freq:65" text="Frequency of reading 65 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:66" text="BSSID of reading 66"/>
        <text key="osmAG:WiFi:RSSI:66" text="RSSI of reading 66 (dBm)"/>
        <text key="osmAG:WiFi:Freq:66" text="Frequency of reading 66 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:67" text="BSSID of reading 67"/>
        <text key="osmAG:WiFi:RSSI:67" text="RSSI of reading 67 (dBm)"/>
        <text key="osmAG:WiFi:Freq:67" text="Frequency of reading 67 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:68" text="BSSID of reading 68"/>
        <text key="osmAG:WiFi:RSSI:68" text="RSSI of reading 68 (dBm)"/>
        <text key="osmAG:WiFi:Freq:68" text="Frequency of reading 68 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:69" text="BSSID of reading 69"/>
        <text key="osmAG:WiFi:RSSI:69" text="RSSI of reading 69 (dBm)"/>
        <text key="osmAG:WiFi:Freq:69" text="Frequency of reading 69 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:70" text="BSSID of reading 70"/>
        <text key="osmAG:WiFi:RSSI:70" text="RSSI of reading 70 (dBm)"/>
        <text key="osmAG:WiFi:Freq:70" text="Frequency of reading 70 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:71" text="BSSID of reading 71"/>
        <text key="osmAG:WiFi:RSSI:71" text="RSSI of reading 71 (dBm)"/>
        <text key="osmAG:WiFi:Freq:71" text="Frequency of reading 71 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:72" text="BSSID of reading 72"/>
        <text key="osmAG:WiFi:RSSI:72" text="RSSI of reading 72 (dBm)"/>
        <text key="osmAG:WiFi:Freq:72" text="Frequency of reading 72 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:73" text="BSSID of reading 73"/>
        <text key="osmAG:WiFi:RSSI:73" text="RSSI of reading 73 (dBm)"/>
        <text key="osmAG:WiFi:Freq:73" text="Frequency of reading 73 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:74" text="BSSID of reading 74"/>
        <text key="osmAG:WiFi:RSSI:74" text="RSSI of reading 74 (dBm)"/>
        <text key="osmAG:WiFi:Freq:74" text="Frequency of reading 74 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:75" text="BSSID of reading 75"/>
        <text key="osmAG:WiFi:RSSI:75" text="RSSI of reading 75 (dBm)"/>
        <text key="osmAG:WiFi:Freq:75" text="Frequency of reading 75 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:76" text="BSSID of reading 76"/>
        <text key="osmAG:WiFi:RSSI:76" text="RSSI of reading 76 (dBm)"/>
        <text key="osmAG:WiFi:Freq:76" text="Frequency of reading 76 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:77" text="BSSID of reading 77"/>
        <text key="osmAG:WiFi:RSSI:77" text="RSSI of reading 77 (dBm)"/>
        <text key="osmAG:WiFi:Freq:77" text="Frequency of reading 77 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:78" text="BSSID of reading 78"/>
        <text key="osmAG:WiFi:RSSI:78" text="RSSI of reading 78 (dBm)"/>
        <text key="osmAG:WiFi:Freq:78" text="Frequency of reading 78 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:79" text="BSSID of reading 79"/>
        <text key="osmAG:WiFi:RSSI:79" text="RSSI of reading 79 (dBm)"/>
        <text key="osmAG:WiFi:Freq:79" text="Frequency of reading 79 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:80" text="BSSID of reading 80"/>
        <text key="osmAG:WiFi:RSSI:80" text="RSSI of reading 80 (dBm)"/>
        <text key="osmAG:WiFi:Freq:80" text="Frequency of reading 80 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:81" text="BSSID of reading 81"/>
        <text key="osmAG:WiFi:RSSI:81" text="RSSI of reading 81 (dBm)"/>
        <text key="osmAG:WiFi:Freq:81" text="Frequency of reading 81 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:82" text="BSSID of reading 82"/>
        <text key="osmAG:WiFi:RSSI:82" text="RSSI of reading 82 (dBm)"/>
        <text key="osmAG:WiFi:Freq:82" text="Frequency of reading 82 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:83" text="BSSID of reading 83"/>
        <text key="osmAG:WiFi:RSSI:83" text="RSSI of reading 83 (dBm)"/>
        <text key="osmAG:WiFi:Freq:83" text="Frequency of reading 83 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:84" text="BSSID of reading 84"/>
        <text key="osmAG:WiFi:RSSI:84" text="RSSI of reading 84 (dBm)"/>
        <text key="osmAG:WiFi:Freq:84" text="Frequency of reading 84 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:85" text="BSSID of reading 85"/>
        <text key="osmAG:WiFi:RSSI:85" text="RSSI of reading 85 (dBm)"/>
        <text key="osmAG:WiFi:Freq:85" text="Frequency of reading 85 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:86" text="BSSID of reading 86"/>
        <text key="osmAG:WiFi:RSSI:86" text="RSSI of reading 86 (dBm)"/>
        <text key="osmAG:WiFi:Freq:86" text="Frequency of reading 86 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:87" text="BSSID of reading 87"/>
        <text key="osmAG:WiFi:RSSI:87" text="RSSI of reading 87 (dBm)"/>
        <text key="osmAG:WiFi:Freq:87" text="Frequency of reading 87 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:88" text="BSSID of reading 88"/>
        <text key="osmAG:WiFi:RSSI:88" text="RSSI of reading 88 (dBm)"/>
        <text key="osmAG:WiFi:Freq:88" text="Frequency of reading 88 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:89" text="BSSID of reading 89"/>
        <text key="osmAG:WiFi:RSSI:89" text="RSSI of reading 89 (dBm)"/>
        <text key="osmAG:WiFi:Freq:89" text="Frequency of reading 89 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:90" text="BSSID of reading 90"/>
        <text key="osmAG:WiFi:RSSI:90" text="RSSI of reading 90 (dBm)"/>
        <text key="osmAG:WiFi:Freq:90" text="Frequency of reading 90 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:91" text="BSSID of reading 91"/>
        <text key="osmAG:WiFi:RSSI:91" text="RSSI of reading 91 (dBm)"/>
        <text key="osmAG:WiFi:Freq:91" text="Frequency of reading 91 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:92" text="BSSID of reading 92"/>
        <text key="osmAG:WiFi:RSSI:92" text="RSSI of reading 92 (dBm)"/>
        <text key="osmAG:WiFi:Freq:92" text="Frequency of reading 92 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:93" text="BSSID of reading 93"/>
        <text key="osmAG:WiFi:RSSI:93" text="RSSI of reading 93 (dBm)"/>
        <text key="osmAG:WiFi:Freq:93" text="Frequency of reading 93 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:94" text="BSSID of reading 94"/>
        <text key="osmAG:WiFi:RSSI:94" text="RSSI of reading 94 (dBm)"/>
        <text key="osmAG:WiFi:Freq:94" text="Frequency of reading 94 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:95" text="BSSID of reading 95"/>
        <text key="osmAG:WiFi:RSSI:95" text="RSSI of reading 95 (dBm)"/>
        <text key="osmAG:WiFi:Freq:95" text="Frequency of reading 95 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:96" text="BSSID of reading 96"/>
        <text key="osmAG:WiFi:RSSI:96" text="RSSI of reading 96 (dBm)"/>
        <text key="osmAG:WiFi:Freq:96" text="Frequency of reading 96 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:97" text="BSSID of reading 97"/>
        <text key="osmAG:WiFi:RSSI:97" text="RSSI of reading 97 (dBm)"/>
        <text key="osmAG:WiFi:Freq:97" text="Frequency of reading 97 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:98" text="BSSID of reading 98"/>
        <text key="osmAG:WiFi:RSSI:98" text="RSSI of reading 98 (dBm)"/>
        <text key="osmAG:WiFi:Freq:98" text="Frequency of reading 98 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:99" text="BSSID of reading 99"/>
        <text key="osmAG:WiFi:RSSI:99" text="RSSI of reading 99 (dBm)"/>
        <text key="osmAG:WiFi:Freq:99" text="Frequency of reading 99 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:100" text="BSSID of reading 100"/>
        <text key="osmAG:WiFi:RSSI:100" text="RSSI of reading 100 (dBm)"/>
        <text key="osmAG:WiFi:Freq:100" text="Frequency of reading 100 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:101" text="BSSID of reading 101"/>
        <text key="osmAG:WiFi:RSSI:101" text="RSSI of reading 101 (dBm)"/>
        <text key="osmAG:WiFi:Freq:101" text="Frequency of reading 101 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:102" text="BSSID of reading 102"/>
        <text key="osmAG:WiFi:RSSI:102" text="RSSI of reading 102 (dBm)"/>
        <text key="osmAG:WiFi:Freq:102" text="Frequency of reading 102 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:103" text="BSSID of reading 103"/>
        <text key="osmAG:WiFi:RSSI:103" text="RSSI of reading 103 (dBm)"/>
        <text key="osmAG:WiFi:Freq:103" text="Frequency of reading 103 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:104" text="BSSID of reading 104"/>
        <text key="osmAG:WiFi:RSSI:104" text="RSSI of reading 104 (dBm)"/>
        <text key="osmAG:WiFi:Freq:104" text="Frequency of reading 104 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:105" text="BSSID of reading 105"/>
        <text key="osmAG:WiFi:RSSI:105" text="RSSI of reading 105 (dBm)"/>
        <text key="osmAG:WiFi:Freq:105" text="Frequency of reading 105 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:106" text="BSSID of reading 106"/>
        <text key="osmAG:WiFi:RSSI:106" text="RSSI of reading 106 (dBm)"/>
        <text key="osmAG:WiFi:Freq:106" text="Frequency of reading 106 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:107" text="BSSID of reading 107"/>
        <text key="osmAG:WiFi:RSSI:107" text="RSSI of reading 107 (dBm)"/>
        <text key="osmAG:WiFi:Freq:107" text="Frequency of reading 107 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:108" text="BSSID of reading 108"/>
        <text key="osmAG:WiFi:RSSI:108" text="RSSI of reading 108 (dBm)"/>
        <text key="osmAG:WiFi:Freq:108" text="Frequency of reading 108 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:109" text="BSSID of reading 109"/>
        <text key="osmAG:WiFi:RSSI:109" text="RSSI of reading 109 (dBm)"/>
        <text key="osmAG:WiFi:Freq:109" text="Frequency of reading 109 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:110" text="BSSID of reading 110"/>
        <text key="osmAG:WiFi:RSSI:110" text="RSSI of reading 110 (dBm)"/>
        <text key="osmAG:WiFi:Freq:110" text="Frequency of reading 110 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:111" text="BSSID of reading 111"/>
        <text key="osmAG:WiFi:RSSI:111" text="RSSI of reading 111 (dBm)"/>
        <text key="osmAG:WiFi:Freq:111" text="Frequency of reading 111 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:112" text="BSSID of reading 112"/>
        <text key="osmAG:WiFi:RSSI:112" text="RSSI of reading 112 (dBm)"/>
        <text key="osmAG:WiFi:Freq:112" text="Frequency of reading 112 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:113" text="BSSID of reading 113"/>
        <text key="osmAG:WiFi:RSSI:113" text="RSSI of reading 113 (dBm)"/>
        <text key="osmAG:WiFi:Freq:113" text="Frequency of reading 113 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:114" text="BSSID of reading 114"/>
        <text key="osmAG:WiFi:RSSI:114" text="RSSI of reading 114 (dBm)"/>
        <text key="osmAG:WiFi:Freq:114" text="Frequency of reading 114 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:115" text="BSSID of reading 115"/>
        <text key="osmAG:WiFi:RSSI:115" text="RSSI of reading 115 (dBm)"/>
        <text key="osmAG:WiFi:Freq:115" text="Frequency of reading 115 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:116" text="BSSID of reading 116"/>
        <text key="osmAG:WiFi:RSSI:116" text="RSSI of reading 116 (dBm)"/>
        <text key="osmAG:WiFi:Freq:116" text="Frequency of reading 116 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:117" text="BSSID of reading 117"/>
        <text key="osmAG:WiFi:RSSI:117" text="RSSI of reading 117 (dBm)"/>
        <text key="osmAG:WiFi:Freq:117" text="Frequency of reading 117 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:118" text="BSSID of reading 118"/>
        <text key="osmAG:WiFi:RSSI:118" text="RSSI of reading 118 (dBm)"/>
        <text key="osmAG:WiFi:Freq:118" text="Frequency of reading 118 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:119" text="BSSID of reading 119"/>
        <text key="osmAG:WiFi:RSSI:119" text="RSSI of reading 119 (dBm)"/>
        <text key="osmAG:WiFi:Freq:119" text="Frequency of reading 119 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:120" text="BSSID of reading 120"/>
        <text key="osmAG:WiFi:RSSI:120" text="RSSI of reading 120 (dBm)"/>
        <text key="osmAG:WiFi:Freq:120" text="Frequency of reading 120 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:121" text="BSSID of reading 121"/>
        <text key="osmAG:WiFi:RSSI:121" text="RSSI of reading 121 (dBm)"/>
        <text key="osmAG:WiFi:Freq:121" text="Frequency of reading 121 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:122" text="BSSID of reading 122"/>
        <text key="osmAG:WiFi:RSSI:122" text="RSSI of reading 122 (dBm)"/>
        <text key="osmAG:WiFi:Freq:122" text="Frequency of reading 122 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:123" text="BSSID of reading 123"/>
        <text key="osmAG:WiFi:RSSI:123" text="RSSI of reading 123 (dBm)"/>
        <text key="osmAG:WiFi:Freq:123" text="Frequency of reading 123 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:124" text="BSSID of reading 124"/>
        <text key="osmAG:WiFi:RSSI:124" text="RSSI of reading 124 (dBm)"/>
        <text key="osmAG:WiFi:Freq:124" text="Frequency of reading 124 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:125" text="BSSID of reading 125"/>
        <text key="osmAG:WiFi:RSSI:125" text="RSSI of reading 125 (dBm)"/>
        <text key="osmAG:WiFi:Freq:125" text="Frequency of reading 125 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:126" text="BSSID of reading 126"/>
        <text key="osmAG:WiFi:RSSI:126" text="RSSI of reading 126 (dBm)"/>
        <text key="osmAG:WiFi:Freq:126" text="Frequency of reading 126 (MHz)"/>
        <text key="osmAG:WiFi:BSSID:127" text="BSSID of reading 127"/>
        <text key="osmAG:WiFi:RSSI:127" text="RSSI of reading 127 (dBm)"/>
        <text key="osmAG:WiFi:Freq:127" text="Frequency of reading 127 (MHz)"/>
      </item>
      <item name="Map origin (root): per-band model" type="node" preset_name_label="true" icon="presets/landmark/boundary_marker.svg">
        <label text="One field for each index the osmAG validator rules check: JOSM's tag checker knows a key only from a preset field."/>
        <key key="name" value="root"/>
        <text key="osmAG:WiFi:model:2G4:RSSI0" text="2.4 GHz model: RSSI0, dBm at 1 m"/>
        <text key="osmAG:WiFi:model:2G4:n" text="2.4 GHz model: n, path-loss exponent"/>
        <text key="osmAG:WiFi:model:2G4:wall_loss" text="2.4 GHz model: wall_loss, dB per wall"/>
        <text key="osmAG:WiFi:model:2G4:wall_loss:outline" text="2.4 GHz model: wall_loss:outline, dB per wall of the outline"/>
        <text key="osmAG:WiFi:model:2G4:floor_loss" text="2.4 GHz model: floor_loss, dB per floor"/>
        <text key="osmAG:WiFi:model:2G4:sigma" text="2.4 GHz model: sigma, residual dB"/>
        <text key="osmAG:WiFi:model:2G4:links" text="2.4 GHz model: links fitted"/>
        <text key="osmAG:WiFi:model:2G4:max_walls" text="2.4 GHz model: max_walls counted per link"/>
        <text key="osmAG:WiFi:model:2G4:sigma_slope" text="2.4 GHz model: sigma_slope, sigma growth per 10 dB"/>
        <text key="osmAG:WiFi:model:2G4:fix_sigma_scale" text="2.4 GHz model: fix_sigma_scale, uncertainty factor"/>
        <text key="osmAG:WiFi:model:2G4:rx_offset" text="2.4 GHz model: rx_offset, dB added to readings"/>
        <text key="osmAG:WiFi:model:2G4:level_temperature" text="2.4 GHz model: level_temperature, level uncertainty factor"/>
        <text key="osmAG:WiFi:model:5G:RSSI0" text="5 GHz model: RSSI0, dBm at 1 m"/>
        <text key="osmAG:WiFi:model:5G:n" text="5 GHz model: n, path-loss exponent"/>
        <text key="osmAG:WiFi:model:5G:wall_loss" text="5 GHz model: wall_loss, dB per wall"/>
        <text key="osmAG:WiFi:model:5G:wall_loss:outline" text="5 GHz model: wall_loss:outline, dB per wall of the outline"/>
        <text key="osmAG:WiFi:model:5G:floor_loss" text="5 GHz model: floor_loss, dB per floor"/>
        <text key="osmAG:WiFi:model:5G:sigma" text="5 GHz model: sigma, residual dB"/>
        <text key="osmAG:WiFi:model:5G:links" text="5 GHz model: links fitted"/>
        <text key="osmAG:WiFi:model:5G:max_walls" text="5 GHz model: max_walls counted per link"/>
        <text key="osmAG:WiFi:model:5G:sigma_slope" text="5 GHz model: sigma_slope, sigma growth per 10 dB"/>
        <text key="osmAG:WiFi:model:5G:fix_sigma_scale" text="5 GHz model: fix_sigma_scale, uncertainty factor"/>
        <text key="osmAG:WiFi:model:5G:rx_offset" text="5 GHz model: rx_offset, dB added to readings"/>
        <text key="osmAG:WiFi:model:5G:level_temperature" text="5 GHz model: level_temperature, level uncertainty factor"/>
        <text key="osmAG:WiFi:model:6G:RSSI0" text="6 GHz model: RSSI0, dBm at 1 m"/>
        <text key="osmAG:WiFi:model:6G:n" text="6 GHz model: n, path-loss exponent"/>
        <text key="osmAG:WiFi:model:6G:wall_loss" text="6 GHz model: wall_loss, dB per wall"/>
        <text key="osmAG:WiFi:model:6G:wall_loss:outline" text="6 GHz model: wall_loss:outline, dB per wall of the outline"/>
        <text key="osmAG:WiFi:model:6G:floor_loss" text="6 GHz model: floor_loss, dB per floor"/>
        <text key="osmAG:WiFi:model:6G:sigma" text="6 GHz model: sigma, residual dB"/>
        <text key="osmAG:WiFi:model:6G:links" text="6 GHz model: links fitted"/>
        <text key="osmAG:WiFi:model:6G:max_walls" text="6 GHz model: max_walls counted per link"/>
        <text key="osmAG:WiFi:model:6G:sigma_slope" text="6 GHz model: sigma_slope, sigma growth per 10 dB"/>
        <text key="osmAG:WiFi:model:6G:fix_sigma_scale" text="6 GHz model: fix_sigma_scale, uncertainty factor"/>
        <text key="osmAG:WiFi:model:6G:rx_offset" text="6 GHz model: rx_offset, dB added to readings"/>
        <text key="osmAG:WiFi:model:6G:level_temperature" text="6 GHz model: level_temperature, level uncertainty factor"/>
      </item>
    </group>
  </group>
</presets>
