"""``osmag-tool info``: what a map holds, read first."""

from __future__ import annotations

import typer

from osmag_wifi_spec.tools.options import Format, MapFile, OutputFormat


def info(map_file: MapFile, format: Format = OutputFormat.text) -> None:
    """Summarise MAP, the first thing to read about a map.

    Levels, areas by type, passages, APs and fingerprints per level, BSSIDs
    per band, the model tags on the root node, and how much of the file is
    WiFi data. Exit code 2 when MAP cannot be read as an osmAG map.
    """
    import json

    from osmag_wifi_spec.io import read_map_document
    from osmag_wifi_spec.model.osmag import OsmAgMap
    from osmag_wifi_spec.model.summary import summarize
    from osmag_wifi_spec.tools.common import input_size
    from osmag_wifi_spec.words import plural

    m = OsmAgMap.from_document(read_map_document(map_file, keep_bytes=False))  # no copy of the file
    m.require_osmag_content()
    s = summarize(m, input_size(map_file, m.document))
    if format is OutputFormat.json:
        typer.echo(json.dumps({"file": str(map_file), **s.to_json()}, indent=2))
        return
    share = f"{s.wifi_bytes / s.file_bytes:.0%}" if s.file_bytes else "-"
    typer.echo(f"{map_file}: {s.file_bytes / 1000:,.0f} kB, {plural(len(s.levels), 'level')}"
               + ("" if s.has_root else "; no root node (name=root): localization needs one"))
    typer.echo("  areas     " + (", ".join(f"{t} {n}" for t, n in s.areas_by_type.items()) or "none"))
    typer.echo("  level  floor (m)  height (m)  areas  passages  APs  fingerprints")
    for lv in s.levels:
        typer.echo(f"  {lv.level:<6} {lv.elevation_m:<10.1f} {lv.height_m:<11.1f} {lv.areas:<6} {lv.passages:<9} "
                   f"{lv.access_points:<4} {lv.fingerprints}")
    if s.unplaced:
        what = ", ".join(f"{n} {w.replace('_', ' ')}" for w, n in s.unplaced.items())
        typer.echo(f"  without a mapped level: {what}")
    bands = ", ".join(f"{b or 'no band'} {n}" for b, n in s.bssids_by_band.items())
    typer.echo(f"  WiFi      {s.access_points} APs, {s.fingerprints:,} fingerprints with {s.readings:,} readings; "
               f"{s.bssids:,} BSSIDs" + (f" ({bands})" if bands else "")
               + (f"; {s.bssids_on_two_bands} heard on two bands" if s.bssids_on_two_bands else ""))
    if s.model:
        method = s.model.get("method", "unknown method")
        bands_fitted = sorted({k.split(":")[0] for k in s.model if ":" in k})
        typer.echo(f"  model     {method} fit on the root node" + (f", bands {', '.join(bands_fitted)}"
                                                                    if bands_fitted else ""))
    else:
        typer.echo("  model     no osmAG:WiFi:model:* tags: the paper's parameters apply (osmag-tool fit-model)")
    typer.echo(f"  size      WiFi data {s.wifi_bytes / 1000:,.1f} kB of {s.file_bytes / 1000:,.1f} kB ({share}): "
               f"fingerprints {s.fingerprint_bytes / 1000:,.1f} kB, AP nodes {s.ap_bytes / 1000:,.1f} kB")
