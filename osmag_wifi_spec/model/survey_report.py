"""What ``import-fingerprints`` did, as one object that renders itself as JSON and as text."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from osmag_wifi_spec.io.poses import Poses
from osmag_wifi_spec.io.scans import ScanLog, count_skipped
from osmag_wifi_spec.model.survey_frame import SurveyFrame
from osmag_wifi_spec.model.survey_join import JoinOptions, SurveyFingerprints
from osmag_wifi_spec.words import plural

_REASONS = {"outside_trajectory": "outside the trajectory", "too_fast": "too fast",
            "below_lowest_level": "below the lowest level"}


@dataclass(frozen=True)
class ImportReport:
    """A survey joined into fingerprint nodes: the files, what was read, kept, dropped and nudged."""

    map: str
    output: str
    scans_file: str
    poses_file: str
    log: ScanLog
    trajectory: Poses
    options: JoinOptions
    fingerprints: SurveyFingerprints
    nudged: int
    seconds: float
    frame: SurveyFrame = field(default_factory=SurveyFrame)

    def to_json(self) -> dict[str, Any]:
        """The report as in ``import-fingerprints --format json``."""
        log, trajectory, fps, options = self.log, self.trajectory, self.fingerprints, self.options
        bad_readings = sum(r.skipped == "reading" for r in log.bad_rows)
        return {
            "map": self.map, "output": self.output, "scans_file": self.scans_file, "poses_file": self.poses_file,
            "scan_format": log.format.value, "pose_format": trajectory.format.value,
            "fingerprints": len(fps), "scans": fps.scans, "scans_used": fps.used, "readings": len(fps.rssi),
            "window_s": options.window_s, "radius_m": options.radius_m, "max_speed_mps": options.max_speed,
            "levels": fps.levels, "dropped": fps.dropped,
            "bad_rows": {"scans": len(log.bad_rows) - bad_readings, "poses": len(trajectory.bad_rows)},
            "bad_readings": bad_readings,
            "bad_row_examples": [str(r) for r in (*log.bad_rows, *trajectory.bad_rows)][:20],
            "stale_readings": log.stale, "nudged": self.nudged, "seconds": round(self.seconds, 3),
            "transform": self.frame.to_json(),
        }

    def text(self) -> str:
        """One line for people: fingerprints from scans on which levels, and what was left out."""
        fps, levels = self.fingerprints, self.fingerprints.levels
        bad = (*self.log.bad_rows, *self.trajectory.bad_rows)
        text = (f"{self.output}: {plural(len(fps), 'fingerprint')} from {plural(fps.scans, 'scan')} "
                f"(window {self.options.window_s:g} s) "
                f"on level{'s' if len(levels) > 1 else ''} {', '.join(str(n) for n in levels)}")
        dropped = [f"{n:,} {_REASONS[k]}" for k, n in fps.dropped.items() if n]
        if dropped:
            text += "; dropped " + ", ".join(dropped)
        if bad:
            text += f"; skipped {count_skipped(bad)}"
        if self.log.stale:
            text += f"; left out {plural(self.log.stale, 'stale iw reading')}"
        return text
