"""Geometry of AP-to-receiver links: 3-D distance, walls crossed and floors between.

Shared by the localizer (APs to candidate positions), the model fit and the
AP localizer (APs to survey positions).  Walls come from directional crossing
tables around each AP, so a link costs a binary search, not a ray cast.  A
link between levels counts each level's walls on the stretch of the ray that
runs through that level's storey, and one floor per level boundary crossed.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from osmag_wifi_spec.localization.raytables import CrossingTables
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.walls import WallMap

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]


class LinkGeometry:
    """Links from fixed AP positions to any receiver positions on a map.

    Parameters
    ----------
    m, walls
        The map and its walls.
    ap_xy, ap_level, ap_z
        AP positions (local metres), levels, and heights above the lowest floor.
    """

    def __init__(self, m: OsmAgMap, walls: WallMap, ap_xy: FloatArray, ap_level: IntArray, ap_z: FloatArray) -> None:
        self.map = m
        self.walls = walls
        self.ap_xy = np.asarray(ap_xy, dtype=float).reshape(-1, 2)
        self.ap_level = np.asarray(ap_level, dtype=np.int64)
        self.ap_z = np.asarray(ap_z, dtype=float)
        self.tables = CrossingTables(self.ap_xy, {lv: w.segments for lv, w in walls.levels.items()})
        self._storeys = sorted(
            (lv, walls.levels[lv].elevation_m, walls.levels[lv].elevation_m + walls.levels[lv].height_m)
            for lv in walls.levels
        )

    def links(self, ap: IntArray, xy: FloatArray, level: IntArray, z: FloatArray) -> tuple[FloatArray, ...]:
        """(3-D distance, horizontal distance, walls, floors) of each link ``ap[i]`` -> ``xy[i]``."""
        ap = np.asarray(ap, dtype=np.int64).ravel()
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        level = np.asarray(level, dtype=np.int64).ravel()
        z = np.asarray(z, dtype=float).ravel()
        a_xy, a_lv, a_z = self.ap_xy[ap], self.ap_level[ap], self.ap_z[ap]
        horiz = np.hypot(xy[:, 0] - a_xy[:, 0], xy[:, 1] - a_xy[:, 1])
        dist = np.sqrt(horiz ** 2 + (z - a_z) ** 2)
        walls = np.zeros(len(ap))
        same = level == a_lv
        if same.any():
            walls[same] = self.tables.count(ap[same], level[same], xy[same])
        other = ~same
        if other.any():
            idx = np.flatnonzero(other)
            zr, za = z[idx], a_z[idx]
            for lv, floor_z, top_z in self._storeys:
                # Stretch of the ray (0 at the AP, 1 at the receiver) inside this storey.
                with np.errstate(divide="ignore", invalid="ignore"):
                    t_a = (floor_z - za) / (zr - za)
                    t_b = (top_z - za) / (zr - za)
                t_lo = np.clip(np.minimum(t_a, t_b), 0.0, 1.0)
                t_hi = np.clip(np.maximum(t_a, t_b), 0.0, 1.0)
                inside = t_hi > t_lo
                if not inside.any():
                    continue
                sel = idx[inside]
                r = horiz[sel]
                walls[sel] += self.tables.count(ap[sel], np.full(len(sel), lv), xy[sel],
                                                t_lo[inside] * r, t_hi[inside] * r)
        floors = np.abs(level - a_lv).astype(float)
        return dist, horiz, walls, floors
