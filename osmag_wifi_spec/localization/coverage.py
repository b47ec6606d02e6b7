"""Predicted coverage of one BSSID on a grid, and the points of an evaluation: the numbers behind ``osmag-tool plot``.

Plain numpy and shapely, no matplotlib: :mod:`osmag_wifi_spec.plotting` draws
what is computed here.

* :func:`predict_coverage` predicts the RSSI of one BSSID over each level's
  areas, on a regular grid (:class:`LevelRaster`), and at the fingerprints
  that heard it (:class:`Coverage`), exactly as the
  :class:`~osmag_wifi_spec.localization.localizer.Localizer` predicts it;
* :func:`check_coverage_grid` refuses, before a cell is allocated, a grid
  of more than :data:`MAX_COVERAGE_CELLS` cells;
* :func:`error_points` checks the parsed JSON of
  ``osmag-tool evaluate --format json`` and returns one :class:`ErrorPoint` a point.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import shapely

from osmag_wifi_spec.errors import OsmAgModelError, OsmAgParseError
from osmag_wifi_spec.localization.grouping import APIndex
from osmag_wifi_spec.localization.links import DEFAULT_RX_HEIGHT_M, LinkGeometry, ap_height
from osmag_wifi_spec.localization.localizer import usable_access_points
from osmag_wifi_spec.localization.propagation import PropagationModel
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.walls import WallMap
from osmag_wifi_spec.model.wifi import AccessPoint, Fingerprint

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

#: The coverage grid aims at this many cells along the longer side of the map.
COVERAGE_CELLS = 400
#: At most this many cells in the coverage grids of all levels drawn: the model takes some 600 bytes
#: a cell (1 million: about 0.6 GB), and a picture shows no more than its pixels.
MAX_COVERAGE_CELLS = 1_000_000


class CoverageGridTooFine(OsmAgModelError):
    """A coverage grid of more than :data:`MAX_COVERAGE_CELLS` cells; ``finest_m`` is the finest that fits."""

    def __init__(self, message: str, *, finest_m: float, levels: int, hint: str,
                 path: str | Path | None = None) -> None:
        super().__init__(message, path=path, hint=hint)
        self.finest_m, self.levels = finest_m, levels


# -- evaluation points -------------------------------------------------------------------


@dataclass(frozen=True)
class ErrorPoint:
    """One point of ``osmag-tool evaluate --format json``: truth and estimate, local metres of the evaluated map."""

    id: int | None
    x_true: float
    y_true: float
    level_true: int | None
    #: The estimate, or None where the scan was not located.
    x: float | None = None
    y: float | None = None
    level_est: int | None = None
    error_m: float | None = None

    @property
    def located(self) -> bool:
        """Whether the scan got a position."""
        return self.x is not None and self.y is not None


def _bad_errors(what: str, path: str | Path | None) -> OsmAgParseError:
    return OsmAgParseError(
        f"not an evaluation's JSON report: {what}", path=path,
        hint="make it with osmag-tool evaluate, its output as JSON",
    )


#: Positions farther than this from the root (m) are no evaluation of this map: a plot would shrink it to a dot.
MAX_POSITION_M = 100_000.0


def error_points(data: object, *, path: str | Path | None = None) -> list[ErrorPoint]:
    """The points of an evaluation (the parsed JSON of ``evaluate --format json``), checked.

    Raises
    ------
    OsmAgParseError
        Naming the first point that lacks a field or has a wrong one.

    Examples
    --------
    >>> p, = error_points({"points": [{"id": 7, "x_true": 1, "y_true": 2, "level_true": 1, "x": 4, "y": 6,
    ...                                "level_est": 1, "error_m": 5.0}]})
    >>> p.located, p.error_m
    (True, 5.0)
    """
    if not isinstance(data, Mapping) or not isinstance(data.get("points"), list):
        raise _bad_errors("expected an object with a list 'points'", path)

    def number(p: Mapping[str, Any], key: str, i: int) -> float | None:
        """The value, None when absent or null."""
        v = p.get(key)
        if v is None:
            return None
        # bool is an int to Python, never a coordinate to us.
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise _bad_errors(f"point {i + 1} has no numeric {key!r} (found {v!r})", path)
        if key.startswith(("x", "y")) and abs(v) > MAX_POSITION_M:
            raise _bad_errors(f"point {i + 1} has {key}={v:g} m, more than {MAX_POSITION_M / 1000:g} km from the "
                              "map's root node", path)
        return float(v)

    def required(p: Mapping[str, Any], key: str, i: int) -> float:
        v = number(p, key, i)
        if v is None:
            raise _bad_errors(f"point {i + 1} has no numeric {key!r}", path)
        return v

    def integer(p: Mapping[str, Any], key: str, i: int) -> int | None:
        v = p.get(key)
        if v is None:
            return None
        if isinstance(v, bool) or not isinstance(v, int):
            raise _bad_errors(f"point {i + 1} has a {key!r} that is not a level number (found {v!r})", path)
        return v

    out: list[ErrorPoint] = []
    for i, p in enumerate(data["points"]):
        if not isinstance(p, Mapping):
            raise _bad_errors(f"point {i + 1} is not an object", path)
        x_true, y_true = required(p, "x_true", i), required(p, "y_true", i)
        x, y = number(p, "x", i), number(p, "y", i)
        if (x is None) != (y is None):
            raise _bad_errors(f"point {i + 1} has only one of 'x' and 'y'", path)
        out.append(ErrorPoint(
            id=integer(p, "id", i), x_true=x_true, y_true=y_true, level_true=integer(p, "level_true", i),
            x=x, y=y, level_est=integer(p, "level_est", i), error_m=number(p, "error_m", i),
        ))
    return out


# -- coverage -----------------------------------------------------------------------------


def access_point_of(m: OsmAgMap, bssid: str) -> tuple[AccessPoint, str]:
    """The access point that sends ``bssid``, and the band the localizer predicts it on.

    The BSSID is looked up as the localizer does: on the AP nodes' lists, or
    as a virtual interface of exactly one listed radio (all but its last hex
    digit the same).

    Raises
    ------
    OsmAgModelError
        If no usable AP node (with a level and a position) has that BSSID.
    """
    b = bssid.strip().lower()
    aps = usable_access_points(m)
    i = APIndex(aps).lookup(b)
    if i is None:
        listed = [a for a in m.access_points if b in a.all_bssids()]
        if listed:
            raise OsmAgModelError(f"the AP node {listed[0].id} with BSSID {b} has no level or no position "
                                  "near the map", path=m.document.path, hint="osmag-tool validate says more")
        count = sum(len(a.all_bssids()) for a in m.access_points)
        raise OsmAgModelError(
            f"no AP node has BSSID {b} ({len(m.access_points)} AP nodes with {count} BSSIDs)",
            path=m.document.path, hint="give one listed in an AP node's osmAG:WiFi:BSSID:<band>:<k> tags",
        )
    ap = aps[i]
    # As Localizer._ap_band: the list the BSSID is on, else the 5 GHz model.
    band = next((band for band, macs in ap.bssids.items() if b in macs), "5G")
    return ap, band


def predicted_rssi(
    m: OsmAgMap,
    walls: WallMap,
    ap: AccessPoint,
    band: str,
    xy: FloatArray,
    level: IntArray,
    *,
    model: PropagationModel | None = None,
    rx_height_m: float = DEFAULT_RX_HEIGHT_M,
) -> FloatArray:
    """RSSI (dBm) the localizer's model predicts from ``ap`` at receivers ``xy`` on ``level``, in one batch.

    The same geometry and model as
    :meth:`~osmag_wifi_spec.localization.localizer.Localizer.predicted_rssi`:
    the AP at its height above its floor, the receiver at ``rx_height_m``,
    walls counted by one batched sweep, floors between the levels, the AP's
    transmit offset added.  The model
    defaults to the map's root-node model, else the paper's.
    """
    if model is None:
        model = model_of(m)
    if ap.level is None:
        raise OsmAgModelError(f"the AP node {ap.id} has no level", path=m.document.path)
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    level = np.asarray(level, dtype=np.int64).ravel()
    ap_z = np.array([m.elevation(ap.level) + ap_height(ap.tags)])
    links = LinkGeometry(m, walls, np.array([[ap.x, ap.y]]), np.array([ap.level], dtype=np.int64), ap_z,
                         kinds=model.has_wall_kinds)
    floor = {lv: m.elevation(lv) for lv in np.unique(level).tolist()}
    z = np.array([floor[lv] for lv in level.tolist()], dtype=float) + rx_height_m
    dist, _, n_walls, n_floors = links.links(np.zeros(len(xy), dtype=np.int64), xy, level, z)
    out: FloatArray = model.rssi(dist, n_walls, n_floors, band if band in model.bands else None) + ap.tx_offset_db
    return out


def model_of(m: OsmAgMap) -> PropagationModel:
    """The map's root-node model, else the paper's (as the localizer picks it)."""
    return PropagationModel.of_map(m)


@dataclass(frozen=True)
class LevelRaster:
    """Predicted RSSI on a regular grid over one level, NaN outside its mapped areas."""

    level: int
    #: Cell centres of the first and last column and row: x0, x1, y0, y1 (metres).
    centres: tuple[float, float, float, float]
    spacing_m: float
    #: (rows, columns) in dBm; row 0 is the southern edge.
    rssi: FloatArray

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """Outer edges of the grid (left, right, bottom, top), for ``imshow``."""
        x0, x1, y0, y1 = self.centres
        h = self.spacing_m / 2
        return x0 - h, x1 + h, y0 - h, y1 + h


@dataclass(frozen=True)
class Coverage:
    """The predicted coverage of one BSSID on some levels, and its readings."""

    bssid: str
    ap: AccessPoint
    band: str
    model: PropagationModel
    rasters: dict[int, LevelRaster]
    #: Fingerprints that heard the BSSID: positions in the map's frame, level, measured and predicted dBm.
    heard_xy: FloatArray = field(default_factory=lambda: np.zeros((0, 2)))
    heard_level: IntArray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    measured: FloatArray = field(default_factory=lambda: np.zeros(0))
    predicted: FloatArray = field(default_factory=lambda: np.zeros(0))

    @property
    def residual_db(self) -> FloatArray:
        """Measured minus predicted RSSI at the fingerprints that heard the BSSID."""
        out: FloatArray = self.measured - self.predicted
        return out


def footprint_bounds(walls: WallMap, levels: Sequence[int]) -> list[tuple[float, float, float, float]]:
    """Bounds (x0, y0, x1, y1) of the mapped areas of each of ``levels`` that has any, in the walls' frame."""
    out: list[tuple[float, float, float, float]] = []
    for lv in levels:
        f = walls.levels[lv].footprint if lv in walls.levels else None
        if f is not None and not f.is_empty:
            x0, y0, x1, y1 = (float(v) for v in f.bounds)
            out.append((x0, y0, x1, y1))
    return out


def coverage_spacing(walls: WallMap, levels: Sequence[int]) -> float:
    """Grid spacing (metres) that gives about :data:`COVERAGE_CELLS` cells along the map's longer side.

    Coarser on a map so large that this would be over :data:`MAX_COVERAGE_CELLS` cells.
    """
    boxes = footprint_bounds(walls, levels)
    if not boxes:
        return 1.0
    b = np.array(boxes)
    side = max(b[:, 2].max() - b[:, 0].min(), b[:, 3].max() - b[:, 1].min())
    return max(float(np.clip(round(side / COVERAGE_CELLS, 2), 0.05, 2.0)), finest_coverage_spacing(boxes))


def _grid_axes(box: tuple[float, float, float, float], spacing: float) -> tuple[FloatArray, FloatArray]:
    x0, y0, x1, y1 = box
    xs = np.arange(math.floor(x0 / spacing), math.ceil(x1 / spacing) + 1, dtype=np.float64) * spacing
    ys = np.arange(math.floor(y0 / spacing), math.ceil(y1 / spacing) + 1, dtype=np.float64) * spacing
    return xs, ys


def coverage_cells(boxes: Sequence[tuple[float, float, float, float]], spacing: float) -> int:
    """Cells of the coverage grids over these footprints (x0, y0, x1, y1) at ``spacing``, counted, not made."""
    return sum((math.ceil(x1 / spacing) - math.floor(x0 / spacing) + 1)
               * (math.ceil(y1 / spacing) - math.floor(y0 / spacing) + 1) for x0, y0, x1, y1 in boxes)


def finest_coverage_spacing(boxes: Sequence[tuple[float, float, float, float]]) -> float:
    """The finest spacing, in whole centimetres, whose grids over ``boxes`` have at most :data:`MAX_COVERAGE_CELLS`."""
    area = sum((x1 - x0) * (y1 - y0) for x0, y0, x1, y1 in boxes)
    cm = max(1, math.ceil(100 * math.sqrt(area / MAX_COVERAGE_CELLS)))  # the area alone is a lower bound
    while coverage_cells(boxes, cm / 100) > MAX_COVERAGE_CELLS:
        cm += 1
    return cm / 100


def check_coverage_grid(walls: WallMap, levels: Sequence[int], spacing: float) -> None:
    """Refuse a grid spacing that would make more than :data:`MAX_COVERAGE_CELLS` cells, before any is made.

    Raises
    ------
    CoverageGridTooFine
        Saying how many cells it would be, and the finest spacing that fits.
    """
    boxes = footprint_bounds(walls, levels)
    cells = coverage_cells(boxes, spacing)
    if cells <= MAX_COVERAGE_CELLS:
        return
    finest = finest_coverage_spacing(boxes)
    drawn = f"level {levels[0]}" if len(levels) == 1 else "levels " + ", ".join(map(str, levels))
    raise CoverageGridTooFine(
        f"a {spacing:g} m coverage grid over {drawn} would have {cells:,} cells, more than the "
        f"{MAX_COVERAGE_CELLS:,} a picture may have", finest_m=finest, levels=len(levels),
        hint=f"use a grid of {finest:g} m or more on this map" + (", or fewer levels" if len(levels) > 1 else ""))


def predict_coverage(
    m: OsmAgMap,
    walls: WallMap,
    bssid: str,
    levels: Sequence[int],
    *,
    fingerprints: Sequence[tuple[Fingerprint, float, float, int]] = (),
    spacing_m: float | None = None,
) -> Coverage:
    """Predicted RSSI of ``bssid`` over ``levels``, and at the fingerprints that heard it.

    Every grid cell inside a level's areas and every fingerprint go to the
    model in one batch (one wall count for all of them).

    Parameters
    ----------
    fingerprints
        (fingerprint, x, y, level) in the map's frame: those that heard the BSSID are compared.
    spacing_m
        Grid spacing; default from :func:`coverage_spacing`.

    Raises
    ------
    CoverageGridTooFine
        If the grids would have more than :data:`MAX_COVERAGE_CELLS` cells.
    """
    ap, band = access_point_of(m, bssid)
    b = bssid.strip().lower()
    spacing = spacing_m if spacing_m is not None else coverage_spacing(walls, levels)
    check_coverage_grid(walls, levels, spacing)  # before a cell is allocated: memory grows 4x per halving
    grids: list[tuple[int, FloatArray, FloatArray, npt.NDArray[np.bool_]]] = []
    points: list[FloatArray] = [np.zeros((0, 2))]
    point_level: list[IntArray] = [np.zeros(0, dtype=np.int64)]
    for lv in levels:
        lw = walls.levels.get(lv)
        if lw is None or lw.footprint is None or lw.footprint.is_empty:
            continue
        xs, ys = _grid_axes(lw.footprint.bounds, spacing)
        gx, gy = np.meshgrid(xs, ys)
        inside = shapely.contains_xy(lw.footprint, gx, gy)
        grids.append((lv, xs, ys, inside))
        points.append(np.column_stack([gx[inside], gy[inside]]))
        point_level.append(np.full(int(inside.sum()), lv, dtype=np.int64))
    heard = [(fp, x, y, lv, float(fp.rssi[fp.bssids.index(b)])) for fp, x, y, lv in fingerprints if b in fp.bssids]
    heard_xy = np.array([[h[1], h[2]] for h in heard], dtype=float).reshape(-1, 2)
    heard_level = np.array([h[3] for h in heard], dtype=np.int64)
    n_grid = sum(len(p) for p in points)
    model = model_of(m)
    pred = predicted_rssi(m, walls, ap, band, np.vstack([*points, heard_xy]),
                          np.concatenate([*point_level, heard_level]), model=model)
    rasters: dict[int, LevelRaster] = {}
    start = 0
    for lv, xs, ys, inside in grids:
        grid = np.full(inside.shape, np.nan)
        k = int(inside.sum())
        grid[inside] = pred[start:start + k]
        start += k
        rasters[lv] = LevelRaster(lv, (float(xs[0]), float(xs[-1]), float(ys[0]), float(ys[-1])), spacing, grid)
    return Coverage(b, ap, band, model, rasters, heard_xy, heard_level,
                    np.array([h[4] for h in heard], dtype=float), pred[n_grid:])
