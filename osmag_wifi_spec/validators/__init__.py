"""Validation of osmAG maps: structural osmAG rules and the WiFi tag specification.

>>> from osmag_wifi_spec.validators import validate_path
>>> report = validate_path("samples/building.osm")  # doctest: +SKIP
>>> report.errors  # doctest: +SKIP
0
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

from osmag_wifi_spec.validators.findings import RULES, Finding, Report, Rule, Severity

if TYPE_CHECKING:
    from osmag_wifi_spec.model.osmag import OsmAgMap

__all__ = ["RULES", "Finding", "Report", "Rule", "Severity", "baseline_for", "validate_map", "validate_path"]


def validate_map(m: OsmAgMap, *, path: str = "<map>") -> Report:
    """Run every rule on a map model."""
    # Imported here: the rule table (findings) is read by josm/ and --help, which need no numpy or shapely.
    from osmag_wifi_spec.validators.places import place
    from osmag_wifi_spec.validators.structure import check_structure
    from osmag_wifi_spec.validators.wifi import check_wifi

    report = Report(path=path)
    report.findings = place(m, check_structure(m) + check_wifi(m))
    report.counts = {
        "levels": len(m.levels),
        "areas": len(m.areas),
        "passages": len(m.passages),
        "access_points": len(m.access_points),
        "fingerprints": len(m.fingerprints),
        "readings": sum(len(fp.bssids) for fp in m.fingerprints),
    }
    report.sort()
    return report


def baseline_for(path: str, baseline: Mapping[str, Counter[tuple[str, str | None, str]]]) -> Counter[
        tuple[str, str | None, str]]:
    """The findings a saved report has for the file ``path``: by its path, else its name, else the report's one file."""
    if path in baseline:
        return baseline[path]
    same_name = [v for k, v in baseline.items() if Path(k).name == Path(path).name]
    if len(same_name) == 1:
        return same_name[0]
    if len(baseline) == 1:
        return next(iter(baseline.values()))
    return Counter()


def validate_path(path: str | Path) -> Report:
    """Read and validate one file.

    Raises
    ------
    OsmAgError
        When the file cannot be read as an osmAG map at all (missing file,
        malformed XML, not an OSM file, no osmAG content); findings about a
        readable map are returned in the report instead.
    """
    from osmag_wifi_spec.io import read_map_document
    from osmag_wifi_spec.model.osmag import OsmAgMap

    doc = read_map_document(path, keep_bytes=False)  # nothing is written: no copy of the file
    m = OsmAgMap.from_document(doc, warn=False)  # the report names each unplaced node
    m.require_osmag_content()
    return validate_map(m, path=str(path))


