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
    from osmag_wifi_spec.model.compact import CompactReport, compact_map
    from osmag_wifi_spec.model.wifi_edit import keep_off_openstreetmap
    from osmag_wifi_spec.tools.common import input_size, load_map

    check_writable(output, overwrite=overwrite, inputs=[map_file])
    # Most of a survey is fingerprints, which are not written: the rest is read from the file again.
    m = load_map(map_file, written=True, keep_bytes=False)
    before = input_size(map_file, m.document)
    compaction = compact_map(m)
    if not allow_upload:
        keep_off_openstreetmap(m.document)
    m.document.write(output, overwrite=overwrite)
    report = CompactReport(str(map_file), str(output), compaction, before, output.stat().st_size)
    if format is OutputFormat.json:
        typer.echo(json.dumps(report.to_json(), indent=2))
    else:
        typer.echo("\n".join(report.text_lines()))
