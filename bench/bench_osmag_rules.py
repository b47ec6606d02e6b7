"""The osmAG tooling's two checks we did not have, counted its way and ours, on a real map.

    python bench/bench_osmag_rules.py [MAP.osm]

jiajiezhang7/osmAG-from-cad (validations/test_compatibility_semantic.py) warns about
(a) a stairs or elevator area whose name is on one level only, and (b) a passage whose
``level`` differs from an area it connects, looking the area up by name in the whole file
(the first area of that name). This script restates both rules (our own code, from the
rules as they read) and prints their counts next to ``validate``'s VERTICAL_ONE_LEVEL and
PASSAGE_LEVEL_MISMATCH, and sorts (b)'s findings by what the passage really joins: an area
of its own level once the name is looked up on that level. Default map: the ShanghaiTech
base map (../shared/data/shanghaitech/base_map.osm).
"""

from __future__ import annotations

import os
import sys
from collections import Counter, defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))  # measure this checkout, not an installed copy

from osmag_wifi_spec.io import read_map_document  # noqa: E402
from osmag_wifi_spec.model.osmag import VERTICAL_AREA_TYPES, OsmAgMap  # noqa: E402
from osmag_wifi_spec.validators import validate_map  # noqa: E402

REAL_BASE = ROOT.parent / "shared" / "data" / "shanghaitech" / "base_map.osm"


def main() -> None:
    path = Path(sys.argv[1]) if len(sys.argv) > 1 else REAL_BASE
    m = OsmAgMap.from_document(read_map_document(path), warn=False)
    codes = Counter(f.code for f in validate_map(m, path=str(path)).findings)

    by_name: dict[str, list[int | None]] = defaultdict(list)
    for a in m.areas:
        if a.area_type in VERTICAL_AREA_TYPES and a.name:
            by_name[a.name].append(a.level)
    one_level = sorted(n for n, levels in by_name.items() if len(levels) < 2)

    first = {}
    for a in m.areas:
        if a.name is not None:
            first.setdefault(a.name, a)
    theirs: list[tuple[str, str]] = []
    own_level = Counter()
    for p in m.passages:
        if p.level is None or (p.from_ref is not None and p.from_ref == p.to_ref):
            continue  # their rule leaves passages without a level, and from == to (cross-level), out
        for ref, resolved in ((p.from_ref, p.from_area), (p.to_ref, p.to_area)):
            a = first.get(ref) if ref is not None else None
            if a is None or a.level == p.level:
                continue
            theirs.append((p.element.ref, ref or ""))
            if resolved is not None and resolved.level == p.level:
                own_level[resolved.area_type or "untyped"] += 1

    print(os.path.relpath(path))
    print(f"  vertical transport on one level: theirs {len(one_level)} ({', '.join(one_level)}), "
          f"ours VERTICAL_ONE_LEVEL {codes['VERTICAL_ONE_LEVEL']}")
    print(f"  passage level differs from an area's: theirs {len(theirs)}, "
          f"ours PASSAGE_LEVEL_MISMATCH {codes['PASSAGE_LEVEL_MISMATCH']}")
    kinds = ", ".join(f"{n} {kind}" for kind, n in own_level.most_common())
    print(f"    of theirs, joining an area of the passage's own level once looked up there: "
          f"{sum(own_level.values())} of {len(theirs)} ({kinds})")


if __name__ == "__main__":
    main()
