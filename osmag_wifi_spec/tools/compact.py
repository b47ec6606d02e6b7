"""``osmag-tool compact``: the AP map a robot needs, without the survey's fingerprints."""

from __future__ import annotations

import typer

from osmag_wifi_spec.tools.options import AllowUpload, Format, MapFile, Output, OutputFormat, Overwrite


def compact(map_file: MapFile, output: Output, overwrite: Overwrite = False,
            format: Format = OutputFormat.text, allow_upload: AllowUpload = False) -> None:
    """Write MAP without its fingerprint nodes: the building, the AP nodes and the model tags stay.

    Every other element is written back byte for byte; an output holding WiFi
    tags gets upload='never' on <osm> (see --allow-upload). Reports the sizes
    before and after. Fingerprints a way or relation uses, or that JOSM marked
    deleted, are kept and counted. Exit code 2 when MAP cannot be read or the
    output exists.
    """
    import json

    from osmag_wifi_spec.io.atomic import check_writable
    from osmag_wifi_spec.model.wifi_edit import keep_off_openstreetmap, remove_fingerprints
    from osmag_wifi_spec.tools.common import input_size, load_map

    check_writable(output, overwrite=overwrite, inputs=[map_file])
    m = load_map(map_file, written=True)
    doc = m.document
    before = input_size(map_file, doc)
    # Nodes at no position on Earth are still fingerprint or AP nodes of the file.
    fingerprints = [fp.element for fp in (*m.fingerprints, *m.unplaced_fingerprints)]
    aps = [ap.element for ap in (*m.access_points, *m.unplaced_access_points)]
    fp_bytes = sum(doc.size_of(el) for el in fingerprints)
    ap_bytes = sum(doc.size_of(el) for el in aps)
    removed, kept = remove_fingerprints(doc, fingerprints)
    if not allow_upload:
        keep_off_openstreetmap(doc)
    doc.write(output, overwrite=overwrite)
    after = output.stat().st_size
    report = {"input": str(map_file), "output": str(output), "removed_fingerprints": removed,
              "kept_fingerprints": len(kept), "access_points": len(aps),
              "bytes_before": before, "bytes_after": after, "fingerprint_bytes": fp_bytes, "ap_bytes": ap_bytes,
              "ratio": round(before / after, 2) if after else None,
              "fingerprints_per_ap_data": round(fp_bytes / ap_bytes, 1) if ap_bytes else None}
    if format is OutputFormat.json:
        typer.echo(json.dumps(report, indent=2))
        return
    typer.echo(f"{map_file} -> {output}: removed {removed:,} fingerprint nodes, kept {len(aps)} AP nodes"
               + (f" ({len(kept)} fingerprints kept: used by a way or relation, or deleted)" if kept else ""))
    typer.echo(f"  {_kb(before)} -> {_kb(after)}" + (f" ({before / after:.1f}x smaller)" if after else ""))
    if ap_bytes:
        typer.echo(f"  WiFi data: fingerprints {_kb(fp_bytes)}, AP nodes {_kb(ap_bytes)}"
                   + (f": {fp_bytes / ap_bytes:.0f}x smaller" if fp_bytes else ""))
    elif not aps:
        typer.echo("  note: the map has no AP nodes; run osmag-tool localize-aps first to keep an AP map")
    if m.root is None:
        typer.echo("  note: the map has no root node (name=root), so localize-scan cannot use it; add one in JOSM")


def _kb(n: int) -> str:
    return f"{n / 1000:,.1f} kB"
