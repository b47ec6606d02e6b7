"""Run JOSM's own reader and validator on files, headless, in one JVM."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

JOSM_JAR = Path(os.environ.get("JOSM_JAR", "/usr/share/josm/josm.jar"))


def available() -> bool:
    return JOSM_JAR.is_file() and shutil.which("java") is not None


@dataclass
class JosmResult:
    loaded: bool
    #: "Errors: <message>" / "Warnings: <message>" -> count
    findings: Counter[str]

    @property
    def errors(self) -> Counter[str]:
        return Counter({k: v for k, v in self.findings.items() if k.startswith("Errors")})

    def new_errors_over(self, before: JosmResult) -> Counter[str]:
        return self.errors - before.errors


def java(args: list[str], home: Path, timeout: int = 600) -> subprocess.CompletedProcess[str]:
    """Run headless Java with JOSM's folders in ``home``.

    Java takes its home folder from the system user, not ``$HOME``: without
    ``-Djosm.home`` and ``-Duser.home`` JOSM would write into the real user's
    preferences and caches.
    """
    home.mkdir(parents=True, exist_ok=True)
    return subprocess.run(["java", "-Djava.awt.headless=true", f"-Djosm.home={home}", f"-Duser.home={home}", *args],
                          env={**os.environ, "HOME": str(home)}, capture_output=True, text=True, timeout=timeout,
                          check=False)


def validate(paths: list[Path], workdir: Path) -> dict[Path, JosmResult]:
    """JOSM's verdict on each file (``java -jar josm.jar validate``)."""
    args = ["-jar", str(JOSM_JAR), "validate"]
    outputs = []
    for i, p in enumerate(paths):
        out = workdir / f"josm-{i}.geojson"
        outputs.append(out)
        args += ["-i", str(p.resolve()), "-o", str(out)]
    proc = java(args, workdir / "josm-home", timeout=900)
    results = {}
    for p, out in zip(paths, outputs, strict=True):
        if not out.exists():
            results[p] = JosmResult(False, Counter())
            continue
        found: Counter[str] = Counter()
        for line in out.read_text(encoding="utf-8").splitlines():
            line = line.strip().lstrip("\x1e")
            if not line:
                continue
            obj = json.loads(line)
            feats = obj.get("features", []) if obj.get("type") == "FeatureCollection" else [obj]
            for f in feats:
                props = f.get("properties") or {}
                if "severity" in props:
                    found[f"{props['severity']}: {props.get('message', '')}"] += 1
        results[p] = JosmResult(proc.returncode == 0, found)
    return results
