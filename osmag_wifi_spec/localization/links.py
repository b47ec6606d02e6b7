"""Geometry of AP-to-receiver links: 3-D distance, walls crossed and floors between.

Shared by the localizer (APs to candidate positions), the model fit and the
AP localizer (APs to survey positions).  Walls are counted by an angular
sweep around each AP (:mod:`.sweep`), not by casting rays one by one.  A
link between levels counts each level's walls on the stretch of the ray that
runs through that level's storey, and one floor per level boundary crossed.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import numpy.typing as npt

from osmag_wifi_spec.localization.sweep import SweepCounter
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.walls import WALL_KINDS, WallMap

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

#: Version of how link geometry is computed (here, in .sweep and in model.walls): part of the
#: on-disk cache's key, so bump it with any change that moves a distance, wall or floor count.
GEOMETRY_VERSION = 3
#: Height of an access point above its level's floor when the map gives none (ceiling mount).
DEFAULT_AP_HEIGHT_M = 3.0
#: Links whose walls are counted at once (a few heard APs to every candidate of a large map).
LINK_CHUNK = 100_000
#: Height of the receiver above the floor (a robot's WiFi antenna, or a phone in hand).
DEFAULT_RX_HEIGHT_M = 1.0


def ap_height(tags: Mapping[str, str]) -> float:
    """An AP node's height above its floor (``osmAG:WiFi:AP:height``), or the default."""
    text = tags.get("osmAG:WiFi:AP:height")
    try:
        value = float(text) if text is not None else DEFAULT_AP_HEIGHT_M
    except ValueError:
        return DEFAULT_AP_HEIGHT_M
    return value if math.isfinite(value) and 0.0 <= value <= 20.0 else DEFAULT_AP_HEIGHT_M


class LinkGeometry:
    """Links from fixed AP positions to any receiver positions on a map.

    Parameters
    ----------
    m, walls
        The map and its walls.
    ap_xy, ap_level, ap_z
        AP positions (local metres), levels, and heights above the lowest floor.
    wall_weights
        Per level, a weight per wall: walls then count by their weight (the
        simulator's per-wall losses).
    kinds
        Count the walls of each kind (:data:`~osmag_wifi_spec.model.walls.WALL_KINDS`) apart: the
        walls :meth:`links` and :meth:`fan` return are then an (N, kinds) array, a column per kind.
    """

    def __init__(self, m: OsmAgMap, walls: WallMap, ap_xy: FloatArray, ap_level: IntArray, ap_z: FloatArray,
                 *, wall_weights: dict[int, FloatArray] | None = None, kinds: bool = False) -> None:
        self.map = m
        self.walls = walls
        self.ap_xy = np.asarray(ap_xy, dtype=float).reshape(-1, 2)
        self.ap_level = np.asarray(ap_level, dtype=np.int64)
        self.ap_z = np.asarray(ap_z, dtype=float)
        self.counter = SweepCounter(self.ap_xy, {lv: w.segments for lv, w in walls.levels.items()}, wall_weights,
                                    {lv: w.tree for lv, w in walls.levels.items()},
                                    {lv: w.kind for lv, w in walls.levels.items()} if kinds else None,
                                    len(WALL_KINDS))
        self._storeys = sorted(
            (lv, walls.levels[lv].elevation_m, walls.levels[lv].elevation_m + walls.levels[lv].height_m)
            for lv in walls.levels
        )

    def links(self, ap: IntArray, xy: FloatArray, level: IntArray, z: FloatArray) -> tuple[FloatArray, ...]:
        """(3-D distance, horizontal distance, walls, floors) of each link ``ap[i]`` -> ``xy[i]``.

        With ``kinds``, the walls are an (N, kinds) array of the walls of each kind crossed.
        """
        ap = np.asarray(ap, dtype=np.int64).ravel()
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        level = np.asarray(level, dtype=np.int64).ravel()
        z = np.asarray(z, dtype=float).ravel()
        if len(ap) > LINK_CHUNK:
            # In slices: the wall count's working arrays (some 100s of bytes a link) grow with the links asked at
            # once.  Each slice's values go straight into the result.
            out: tuple[FloatArray, ...] | None = None
            for k in range(0, len(ap), LINK_CHUNK):
                part = self.links(ap[k:k + LINK_CHUNK], xy[k:k + LINK_CHUNK], level[k:k + LINK_CHUNK],
                                  z[k:k + LINK_CHUNK])
                if out is None:
                    out = tuple(np.empty((len(ap), *p.shape[1:])) for p in part)
                for whole, p in zip(out, part, strict=True):
                    whole[k:k + LINK_CHUNK] = p
            assert out is not None
            return out
        a_xy, a_lv, a_z = np.take(self.ap_xy, ap, axis=0), np.take(self.ap_level, ap), np.take(self.ap_z, ap)
        horiz = np.hypot(xy[:, 0] - a_xy[:, 0], xy[:, 1] - a_xy[:, 1])
        dist = np.sqrt(horiz ** 2 + (z - a_z) ** 2)
        # One query per link and storey it runs through: the whole ray on its own
        # level, and between levels the stretch inside each storey.
        same = np.flatnonzero(level == a_lv)
        link, q_level = [same], [level[same]]
        lo, hi = [np.zeros(len(same))], [horiz[same]]
        other = np.flatnonzero(level != a_lv)
        if len(other):
            zr, za = z[other], a_z[other]
            for lv, floor_z, top_z in self._storeys:
                t_lo, t_hi = _storey_stretch(floor_z, top_z, za, zr)
                inside = t_hi > t_lo
                sel = other[inside]
                link.append(sel)
                q_level.append(np.full(len(sel), lv))
                lo.append(t_lo[inside] * horiz[sel])
                hi.append(t_hi[inside] * horiz[sel])
        li = np.concatenate(link)
        counted = self.counter.count(ap[li], np.concatenate(q_level), xy[li], np.concatenate(lo), np.concatenate(hi))
        if counted.ndim == 1:
            walls = np.bincount(li, weights=counted, minlength=len(ap)).astype(float)
        else:
            walls = np.column_stack([np.bincount(li, weights=c, minlength=len(ap)) for c in counted.T])
        floors = np.abs(level - a_lv).astype(float)
        return dist, horiz, walls, floors

    def fan(self, ap: int, xy: FloatArray, level: IntArray, z: FloatArray,
            groups: list[tuple[int, float, IntArray]] | None = None) -> tuple[FloatArray, ...]:
        """:meth:`links` from one AP to every one of ``xy``: the same values, found faster.

        Receivers of one level and height share the stretch of their rays inside each storey, so the
        stretches are found once a group (``groups``: :func:`receiver_groups` of ``level`` and ``z``,
        found here unless given), and the wall counter sorts the rays by direction once for all
        levels (:meth:`.SweepCounter.fan`).
        """
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        level = np.asarray(level, dtype=np.int64).ravel()
        z = np.asarray(z, dtype=float).ravel()
        a_xy, a_lv, a_z = self.ap_xy[ap], int(self.ap_level[ap]), self.ap_z[ap]
        horiz = np.hypot(xy[:, 0] - a_xy[0], xy[:, 1] - a_xy[1])
        dist = np.sqrt(horiz ** 2 + (z - a_z) ** 2)
        # Per storey, the stretch of each ray inside it (f0, f1), as links() finds it.
        stretches = {lv: (np.zeros(len(xy)), np.zeros(len(xy))) for lv, _, _ in self._storeys}
        for lv, zr, members in groups if groups is not None else receiver_groups(level, z):
            if lv == a_lv:
                if a_lv in stretches:  # a level with walls
                    stretches[a_lv][1][members] = 1.0
                continue
            za, zr_ = np.full(1, a_z), np.full(1, zr)  # arrays, so that a receiver at the AP's height gives inf
            for s_lv, floor_z, top_z in self._storeys:
                t_lo, t_hi = _storey_stretch(floor_z, top_z, za, zr_)
                f0, f1 = stretches[s_lv]
                f0[members], f1[members] = t_lo[0], t_hi[0]
        walls = self.counter.fan(ap, xy, stretches)
        floors = np.abs(level - a_lv).astype(float)
        return dist, horiz, walls, floors


def _storey_stretch(floor_z: float, top_z: float, za: FloatArray, zr: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The stretch [t_lo, t_hi] of each ray (0 at the AP at height ``za``, 1 at the receiver at ``zr``) in a storey."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t_a = (floor_z - za) / (zr - za)
        t_b = (top_z - za) / (zr - za)
    return np.clip(np.minimum(t_a, t_b), 0.0, 1.0), np.clip(np.maximum(t_a, t_b), 0.0, 1.0)


def receiver_groups(level: IntArray, z: FloatArray) -> list[tuple[int, float, IntArray]]:
    """The receivers of each (level, height), as (level, height, rows); most maps have one height a level."""
    out = []
    for lv in np.unique(level).tolist():
        rows = np.flatnonzero(level == lv)
        heights, inverse = np.unique(z[rows], return_inverse=True)
        out += [(int(lv), float(h), rows[inverse.ravel() == k]) for k, h in enumerate(heights.tolist())]
    return out
