"""Which frame a survey's trajectory is in, and the check that its fingerprints land inside the map.

``import-fingerprints`` takes the trajectory as in the map's local frame, unless it is given
a transform, control points or asked to align (:mod:`.alignment`).  :func:`locate_track`
applies the one chosen; :func:`check_inside` then refuses a survey with more than
:data:`~.alignment.MAX_OUTSIDE_SHARE` of its fingerprints outside every area of their
level, and names the likely cause.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from osmag_wifi_spec.errors import FLAG, SurveyOutsideError
from osmag_wifi_spec.io.poses import ControlPoints
from osmag_wifi_spec.model.alignment import (
    MAX_OUTSIDE_SHARE,
    Alignment,
    ControlFit,
    LevelAreas,
    Transform2D,
    align_trajectory,
    fit_control_points,
)
from osmag_wifi_spec.model.frame import LocalFrame
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.survey_join import JoinOptions, SurveyFingerprints, Track, pose_levels, transformed

#: Root tags that record the transform an import used.
TRANSFORM_KEY = "osmAG:WiFi:survey:transform"
METHOD_KEY = "osmAG:WiFi:survey:transform_method"


@dataclass(frozen=True)
class SurveyFrame:
    """The transform a trajectory was moved by (None: taken as in the map's frame), and how it was found."""

    method: str | None = None
    transform: Transform2D | None = None
    control: ControlFit | None = None
    alignment: Alignment | None = None

    def tags(self) -> list[tuple[str, str]]:
        """The root tags that record it (none without a transform)."""
        if self.transform is None or self.method is None:
            return []
        return [(TRANSFORM_KEY, self.transform.to_tag()), (METHOD_KEY, self.method)]

    def to_json(self) -> dict[str, object] | None:
        """As in ``import-fingerprints --format json`` (None without a transform)."""
        if self.transform is None:
            return None
        t = self.transform
        out: dict[str, object] = {"method": self.method, "x": round(t.x, 3), "y": round(t.y, 3),
                                  "yaw_deg": round(t.yaw_deg, 4), "scale": t.scale}
        if self.control is not None:
            out["control_points"] = len(self.control.residuals_m)
            out["rms_m"], out["max_m"] = round(self.control.rms_m, 3), round(self.control.max_m, 3)
        if self.alignment is not None:
            a = self.alignment
            out.update(points=a.points, score=round(a.best.score, 4), inside=round(a.best.inside, 4),
                       crossings=a.best.crossings, ambiguous=a.ambiguous,
                       second=None if a.second is None else a.second.to_json())
        return out

    def lines(self) -> list[str]:
        """For people: what moved the trajectory, and how well it fits."""
        if self.transform is None:
            return []
        text = f"  trajectory {self.transform.describe()}"
        if self.control is not None:
            text += (f" (fitted to {len(self.control.residuals_m)} control points: residual rms "
                     f"{self.control.rms_m:.2f} m, max {self.control.max_m:.2f} m)")
        out = [text]
        a = self.alignment
        if a is not None:
            out[0] += (f" (aligned: {a.best.inside:.0%} of {a.points} path points in walkable areas, "
                       f"{a.best.crossings} walls crossed, score {a.best.score:.3f})")
            if a.second is not None:
                word = "ambiguous: a second answer fits nearly as well" if a.ambiguous else "next best answer"
                out.append(f"  {word}: {a.second.transform.describe()}, score {a.second.score:.3f}, "
                           f"{a.second.inside:.0%} inside (as a transform: {a.second.transform.to_tag()})")
        return out


def locate_track(m: OsmAgMap, track: Track, frame: LocalFrame, *, options: JoinOptions,
                 transform: Transform2D | None = None, control: ControlPoints | None = None,
                 similarity: bool = False, align: bool = False, areas: LevelAreas | None = None,
                 progress: Callable[[int], None] | None = None) -> tuple[Track, SurveyFrame]:
    """``track`` in the map's frame, by at most one of a transform, control points and alignment.

    Raises
    ------
    InsufficientDataError
        If the control points or the trajectory are too few to fit or align.
    OsmAgModelError
        If the levels of the poses cannot be known (for the alignment).
    """
    if transform is not None:
        return transformed(track, transform), SurveyFrame("transform", transform)
    if control is not None:
        if control.map_xy is not None:
            target = control.map_xy
        else:
            assert control.latlon is not None
            target = np.column_stack(frame.to_xy(control.latlon[:, 0], control.latlon[:, 1]))
        fit = fit_control_points(control.xy, target, similarity=similarity)
        return transformed(track, fit.transform), SurveyFrame("control-points", fit.transform, control=fit)
    if align:
        levels = {n: lv.elevation_m for n, lv in m.levels.items()}
        level, known = pose_levels(track, levels, options)
        alignment = align_trajectory(m, track.xy[known], level[known], areas=areas, progress=progress)
        t = alignment.best.transform
        return transformed(track, t), SurveyFrame("align", t, alignment=alignment)
    return track, SurveyFrame()


def check_inside(areas: LevelAreas, fps: SurveyFingerprints, frame: SurveyFrame, *,
                 levels: Mapping[int, object]) -> float:
    """The share of ``fps`` outside every area of their level (of those on levels with areas); an error above the limit.

    Raises
    ------
    SurveyOutsideError
        Naming the likely cause: the trajectory in its own frame, a wrong transform, or level numbers.
    """
    # As validate counts FINGERPRINT_OUTSIDE: only on levels that have areas.
    mapped = np.isin(fps.level, list(areas.any))
    xy = np.column_stack([fps.x, fps.y])[mapped]
    outside = ~areas.inside_any(xy, fps.level[mapped])
    share = float(outside.mean()) if len(outside) else 0.0
    if share <= MAX_OUTSIDE_SHARE:
        return share
    # Would they be inside on some other level? Then the level numbers are off, not the frame.
    other = np.zeros(len(xy), dtype=bool)
    for lv in levels:
        other |= areas.inside_any(xy, np.full(len(xy), lv, dtype=np.int64))
    wrong_level = int((outside & other).sum())
    n_out = int(outside.sum())
    message = (f"{n_out} of {len(outside)} fingerprints ({share:.0%}) fall outside every area of their level "
               f"(more than {MAX_OUTSIDE_SHARE:.0%})")
    if wrong_level >= n_out / 2:
        cause, why = "level", (f"{wrong_level} of them lie in areas of another level: the trajectory's level "
                               "numbers differ from the map's")
        hint = f"fix the level column; or {FLAG} to import them anyway"
    elif frame.transform is None:
        cause, why = "frame", "the trajectory is probably in its own frame (SLAM odometry), not the map's local frame"
        hint = f"place it by a transform, control points or an alignment; or {FLAG} to import it anyway"
    else:
        names = {"transform": "given transform", "control-points": "control-point fit"}
        what = names.get(frame.method or "", "alignment")
        cause, why = "transform", f"the {what} probably does not fit this map"
        hint = f"check it, or align the trajectory instead; or {FLAG} to import it anyway"
    raise SurveyOutsideError(f"{message}: {why}", cause=cause, hint=hint, param="allow_outside")
