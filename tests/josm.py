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


def home_options(home: Path) -> list[str]:
    """Java options that keep JOSM's preferences and caches in ``home``.

    Java takes the user's home from the system, not from $HOME, so without
    these JOSM would read and write the real ~/.josm (or ~/.config/JOSM).
    """
    return [f"-Djosm.home={home}", f"-Duser.home={home}"]


def validate(paths: list[Path], workdir: Path) -> dict[Path, JosmResult]:
    """JOSM's verdict on each file (``java -jar josm.jar validate``)."""
    home = workdir / "josm-home"
    home.mkdir(exist_ok=True)
    args = ["java", "-Djava.awt.headless=true", *home_options(home), "-jar", str(JOSM_JAR), "validate"]
    outputs = []
    for i, p in enumerate(paths):
        out = workdir / f"josm-{i}.geojson"
        outputs.append(out)
        args += ["-i", str(p.resolve()), "-o", str(out)]
    proc = subprocess.run(args, env={**os.environ, "HOME": str(home)}, capture_output=True, text=True,
                          timeout=900, check=False)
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
