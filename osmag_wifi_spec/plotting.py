"""Pictures of an osmAG map: the plan, access points, fingerprints, localization errors and predicted coverage.

One panel per level, in the map's local frame (metres, x east, y north of
the root node).  A panel shows

* the areas, filled by ``osmAG:areaType``; the walls as the localizer
  counts them (:func:`~osmag_wifi_spec.model.walls.build_walls`: shared
  edges merged, doors cut out) and the doors (passages);
* the access points, with a circle of radius ``osmAG:WiFi:AP:sigma_m`` where
  the node has one, and the fingerprints as small dots;
* optionally the errors of ``osmag-tool evaluate --format json``: an arrow
  from each true position to its estimate, coloured by the error;
* optionally the predicted RSSI of one BSSID as a heat map under the plan,
  exactly as the :class:`~osmag_wifi_spec.localization.localizer.Localizer`
  predicts it, with the readings of that BSSID on the same colour scale.

matplotlib is an optional extra, imported only when drawing, and drawn on
the Agg canvas, so no display is needed.  What is not drawing (the errors
file's shape, the coverage grid and its bound) is plain numpy in
:mod:`osmag_wifi_spec.localization.coverage` and needs no matplotlib.
"""

from __future__ import annotations

import io
import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from osmag_wifi_spec.errors import OsmAgError, OsmAgModelError
from osmag_wifi_spec.localization.coverage import (
    Coverage,
    ErrorPoint,
    footprint_bounds,
    predict_coverage,
)
from osmag_wifi_spec.localization.localizer import usable_access_points
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.walls import LevelWalls, WallMap, build_walls
from osmag_wifi_spec.model.wifi import AccessPoint, Fingerprint

if TYPE_CHECKING:
    from matplotlib.artist import Artist
    from matplotlib.axes import Axes
    from matplotlib.cm import ScalarMappable
    from matplotlib.collections import PathCollection
    from matplotlib.figure import Figure
    from matplotlib.image import AxesImage
    from matplotlib.quiver import Quiver

log = logging.getLogger(__name__)

FloatArray = npt.NDArray[np.float64]

#: Face colour and legend label per area type, drawn in this order (outlines first, rooms over them).
AREA_STYLE: dict[str, tuple[str, str]] = {
    "structure": ("#ebebeb", "structure"),
    "corridor": ("#dce7f3", "corridor"),
    "room": ("#f7e9c6", "room"),
    "stairs": ("#c6e2bb", "stairs"),
    "elevator": ("#dac8ea", "elevator"),
}
#: Areas whose type is missing or unknown.
OTHER_AREA_STYLE = ("#f3f3f3", "other area")
#: Hatching that keeps stairs and elevators apart when a heat map replaces the fills.
AREA_HATCH = {"stairs": "////", "elevator": "xxxx"}
WALL_COLOUR = "#262626"
HEAT_WALL_COLOUR = "#e6e6e6"
DOOR_COLOUR = "#f07f13"
AP_COLOUR = "#c0282d"
FINGERPRINT_COLOUR = "#2f4f8f"
HEAT_FINGERPRINT_COLOUR = "#ffffff"
#: Colour scale of RSSI (dBm): the same for every plot, so pictures compare.
RSSI_SCALE_DBM = (-95.0, -30.0)
RSSI_CMAP = "viridis"
#: Error colours: plasma without its pale yellow end, which vanishes on the room fill.
ERROR_CMAP = ("plasma", 0.0, 0.85)
DEFAULT_DPI = 110
MAX_PANELS_PER_ROW = 3
FORMATS = ("png", "svg", "pdf")

# osmag-wifi is on no package index: the extra installs from a clone (or a built wheel), matplotlib alone from PyPI.
MISSING_MATPLOTLIB = ("plot needs matplotlib: pip install matplotlib, or from a clone of osmag-wifi "
                      "pip install -e '.[plot]'")


class PlotDependencyError(OsmAgError):
    """matplotlib, the ``plot`` extra, is not installed."""

    exit_code = 2


def _matplotlib() -> None:
    """Fail with one line naming the extra when matplotlib is missing."""
    try:
        import matplotlib  # noqa: F401
        from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: F401
    except ImportError:
        raise PlotDependencyError(MISSING_MATPLOTLIB) from None


# -- what goes on the panels --------------------------------------------------------------


def check_levels(m: OsmAgMap, wanted: Sequence[int] | None) -> tuple[int, ...]:
    """The levels to draw: ``wanted`` (each must be on the map) or every level.

    Raises
    ------
    OsmAgModelError
        If the map has no levels, or a wanted level is not one of them (the message lists them).
    """
    levels = tuple(sorted(m.levels))
    if not levels:
        raise OsmAgModelError("the map has no areas with a level, so there is nothing to draw",
                              path=m.document.path)
    if wanted is None:
        return levels
    unknown = [lv for lv in wanted if lv not in m.levels]
    if unknown:
        raise OsmAgModelError(
            f"level {unknown[0]} is not on the map (its levels: {', '.join(map(str, levels))})",
            path=m.document.path,
        )
    return tuple(sorted(set(wanted)))


# -- coverage -----------------------------------------------------------------------------




# -- what goes on the panels --------------------------------------------------------------


@dataclass(frozen=True)
class PlotSummary:
    """What a picture shows, for the command's one line."""

    levels: tuple[int, ...]
    aps: int
    fingerprints: int
    arrows: int | None = None
    bssid: str | None = None
    #: Points drawn of each path (a track, a true path): its kind and how many.
    track_points: tuple[tuple[str, int], ...] = ()

    def describe(self) -> str:
        """``levels 1, 2; 48 APs, 66 fingerprints, 66 error arrows, coverage of aa:bb:..``."""
        word = "level" if len(self.levels) == 1 else "levels"
        parts = [f"{self.aps} AP{'s' * (self.aps != 1)}",
                 f"{self.fingerprints} fingerprint{'s' * (self.fingerprints != 1)}"]
        if self.arrows is not None:
            parts.append(f"{self.arrows} error arrow{'s' * (self.arrows != 1)}")
        if self.bssid is not None:
            parts.append(f"coverage of {self.bssid}")
        parts += [f"{kind} of {n} point{'s' * (n != 1)}" for kind, n in self.track_points]
        return f"{word} {', '.join(map(str, self.levels))}; " + ", ".join(parts)


@dataclass(frozen=True)
class TrackPath:
    """A path to draw: positions in the map's local frame (m) and their levels, in time order."""

    label: str
    xy: npt.NDArray[np.float64]
    level: npt.NDArray[np.int64]
    #: A dashed line (the truth) or a solid one with dots (a track).
    truth: bool = False


#: Colours of the track and the true path.
TRACK_COLOUR, TRUTH_COLOUR = "#d62728", "#2b2b2b"


def _draw_path(ax: Axes, t: TrackPath, level: int) -> None:
    """The path's runs on ``level`` as lines (a run ends where the path leaves the level)."""
    on = t.level == level
    if not on.any():
        return
    xy = np.where(on[:, None], t.xy, np.nan)  # NaN breaks the line where the path is on another level
    colour = TRUTH_COLOUR if t.truth else TRACK_COLOUR
    if t.truth:
        ax.plot(xy[:, 0], xy[:, 1], ls="--", lw=1.0, color=colour, zorder=5)
    else:
        ax.plot(xy[:, 0], xy[:, 1], ls="-", lw=1.2, color=colour, marker="o", ms=2.2, zorder=6)


def _path_handles(paths: Sequence[TrackPath]) -> list[Artist]:
    from matplotlib.lines import Line2D

    return [Line2D([], [], color=TRUTH_COLOUR if t.truth else TRACK_COLOUR, ls="--" if t.truth else "-",
                   marker=None if t.truth else "o", ms=2.2, label=t.label) for t in paths]


def _placed_fingerprints(
    m: OsmAgMap, fingerprints: Sequence[Fingerprint], levels: Sequence[int]
) -> list[tuple[Fingerprint, float, float, int]]:
    """(fingerprint, x, y, level) in ``m``'s frame, for those on a drawn level.

    Positions come from latitude and longitude, so fingerprints of a file
    with another root node still land in the right place.
    """
    frame = m.require_frame()
    only = next(iter(m.levels)) if len(m.levels) == 1 else None
    keep = [(fp, fp.level if fp.level is not None else only) for fp in fingerprints]
    keep = [(fp, lv) for fp, lv in keep if lv in levels]
    if not keep:
        return []
    x, y = frame.to_xy(np.array([fp.lat for fp, _ in keep]), np.array([fp.lon for fp, _ in keep]))
    return [(fp, float(a), float(b), int(lv)) for (fp, lv), a, b in zip(keep, x.tolist(), y.tolist(), strict=True)
            if math.isfinite(a) and math.isfinite(b) and lv is not None]


def _ap_sigma(ap: AccessPoint) -> float | None:
    text = ap.tags.get("osmAG:WiFi:AP:sigma_m")
    try:
        value = float(text) if text is not None else math.nan
    except ValueError:
        return None
    return value if math.isfinite(value) and value > 0 else None


def _ap_label(ap: AccessPoint) -> str:
    name = ap.tags.get("name")
    if name:
        return name
    macs = ap.all_bssids()
    # The last three octets tell the APs of one vendor apart and are what a mapper reads off the label.
    return macs[0][-8:] if macs else f"n{ap.id}"


def _nice_length(span: float) -> float:
    """A round scale bar length near a fifth of ``span``: 1, 2 or 5 times a power of ten."""
    target = max(span / 5.0, 1e-6)
    power = 10.0 ** math.floor(math.log10(target))
    return float(max(s * power for s in (1.0, 2.0, 5.0) if s * power <= target))


def _bounds(walls: WallMap, levels: Sequence[int], extra: FloatArray) -> tuple[float, float, float, float]:
    boxes = footprint_bounds(walls, levels)
    pts = extra[np.isfinite(extra).all(axis=1)] if len(extra) else extra
    xs = [b[0] for b in boxes] + [b[2] for b in boxes] + pts[:, 0].tolist()
    ys = [b[1] for b in boxes] + [b[3] for b in boxes] + pts[:, 1].tolist()
    if not xs:
        return -10.0, 10.0, -10.0, 10.0
    x0, x1, y0, y1 = min(xs), max(xs), min(ys), max(ys)
    pad = 0.03 * max(x1 - x0, y1 - y0, 1.0)
    return x0 - pad, x1 + pad, y0 - pad, y1 + pad


# -- drawing ------------------------------------------------------------------------------


def render(
    m: OsmAgMap,
    *,
    title: str,
    levels: Sequence[int] | None = None,
    errors: Sequence[ErrorPoint] | None = None,
    bssid: str | None = None,
    fingerprints: Sequence[Fingerprint] = (),
    grid_m: float | None = None,
    dpi: int = DEFAULT_DPI,
    fmt: str = "png",
    paths: Sequence[TrackPath] = (),
) -> tuple[bytes, PlotSummary]:
    """Draw ``m``, one panel per level, and return the image (``fmt``: png, svg or pdf) with a summary.

    Parameters
    ----------
    m
        The map (with a root node: everything is drawn in its local frame).
    title
        Figure title, usually the map's file name.
    levels
        Levels to draw (default: every level).
    errors
        Points of ``evaluate --format json`` made with this map: coordinates
        are in its local frame.  Each is drawn on the panel of its true level.
    bssid
        Draw the predicted coverage of this BSSID under the plan.
    fingerprints
        Further fingerprints (from another file) drawn with the map's own.
    grid_m
        Spacing of the coverage grid (default: about 400 cells across the map).
    paths
        Tracks (``osmag-tool track`` output) and true paths, in the map's local frame, drawn as lines
        on the panels of their levels.

    Raises
    ------
    PlotDependencyError
        Without matplotlib.
    ~osmag_wifi_spec.localization.coverage.CoverageGridTooFine
        For a ``grid_m`` that makes more than
        :data:`~osmag_wifi_spec.localization.coverage.MAX_COVERAGE_CELLS` cells over the levels drawn.
    OsmAgModelError
        Without a root node, for an unknown level or BSSID.
    """
    if fmt not in FORMATS:
        raise ValueError(f"format {fmt!r} is not one of {', '.join(FORMATS)}")
    _matplotlib()
    m.require_frame()
    drawn = check_levels(m, levels)
    walls = build_walls(m)
    # On a one-level map, a point without a level is on it (as the localizer has it).
    only = drawn[0] if len(m.levels) == 1 else None
    aps = [a for a in usable_access_points(m) if a.level in drawn]
    prints = _placed_fingerprints(m, [*m.fingerprints, *fingerprints], drawn)
    cover = predict_coverage(m, walls, bssid, drawn, fingerprints=prints, spacing_m=grid_m) if bssid else None
    arrows = [e for e in errors or () if _true_level(e, only) in drawn]
    if arrows:
        _check_frame(m, walls, drawn, arrows)

    extra = np.array([[a.x, a.y] for a in aps] + [[e.x_true, e.y_true] for e in arrows]
                     + [[e.x, e.y] for e in arrows if e.located]
                     + [list(p) for t in paths for p, v in zip(t.xy.tolist(), t.level.tolist(), strict=True)
                        if v in drawn], dtype=float).reshape(-1, 2)
    box = _bounds(walls, drawn, extra)
    handles = _legend_handles(m, drawn, aps, prints, cover, errors, arrows) + _path_handles(paths)
    fig, ncol, grid = _figure(len(drawn), box, dpi, colourbars=(cover is not None) + (errors is not None),
                              legend_items=len(handles), title_lines=2 if cover is not None else 0)
    cells = fig.subplots(*grid, squeeze=False, sharex=True, sharey=True).ravel()
    for spare in cells[len(drawn):]:
        spare.set_visible(False)
    axes = list(cells[:len(drawn)])
    rssi_image: ScalarMappable | None = None
    err_image: ScalarMappable | None = None
    for ax, lv in zip(axes, drawn, strict=True):
        lw = walls.levels.get(lv)
        _draw_areas(ax, m, lv, heat=cover is not None)
        if cover is not None and lv in cover.rasters:
            rssi_image = _draw_coverage(ax, cover, lv)
        if lw is not None:
            _draw_walls(ax, lw, heat=cover is not None)
        _draw_doors(ax, m, lv)
        _draw_fingerprints(ax, [p for p in prints if p[3] == lv], cover)
        if cover is not None:
            heard = _draw_readings(ax, cover, lv)
            rssi_image = rssi_image if rssi_image is not None else heard
        _draw_aps(ax, [a for a in aps if a.level == lv], cover)
        for t in paths:
            _draw_path(ax, t, lv)
        if errors is not None:
            drew = _draw_errors(ax, [e for e in arrows if _true_level(e, only) == lv], errors)
            err_image = drew if drew is not None else err_image
        ax.set_xlim(box[0], box[1])
        ax.set_ylim(box[2], box[3])
        ax.set_aspect("equal", adjustable="box")
        ax.set_title(f"{title}: level {lv}", fontsize=10)
        ax.tick_params(labelsize=7)
        _scale_bar(ax, box[1] - box[0])
    for ax in cells[-grid[1]:]:
        ax.set_xlabel("x east (m)", fontsize=8)
    for ax in cells[::grid[1]]:
        ax.set_ylabel("y north (m)", fontsize=8)
    if cover is not None:
        fig.suptitle(_coverage_title(cover), fontsize=9)
    # One colour scale per quantity, over all panels, so levels compare.
    if rssi_image is not None:
        bar = fig.colorbar(rssi_image, ax=axes, shrink=0.85, extend="both", pad=0.01, aspect=30)
        bar.set_label("RSSI (dBm): predicted (map), measured (dots)", fontsize=8)
        bar.ax.tick_params(labelsize=7)
    if err_image is not None:
        bar = fig.colorbar(err_image, ax=axes, shrink=0.85, pad=0.01, aspect=30)
        e = np.array([x.error_m for x in arrows if x.error_m is not None])
        stats = f": mean {e.mean():.1f}, max {e.max():.1f} over {len(e)} points" if len(e) else ""
        bar.set_label(f"localization error (m){stats}", fontsize=8)
        bar.ax.tick_params(labelsize=7)
    fig.legend(handles=handles, loc="outside lower center", ncol=ncol, fontsize=7, frameon=False,
               handlelength=1.6, columnspacing=1.4)
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=dpi, facecolor="white")
    summary = PlotSummary(drawn, len(aps), len(prints), len(arrows) if errors is not None else None,
                          cover.bssid if cover is not None else None,
                          tuple(("true path" if t.truth else "track", int(np.isin(t.level, drawn).sum()))
                                for t in paths))
    return buf.getvalue(), summary


def _figure(panels: int, box: tuple[float, float, float, float], dpi: int, *, colourbars: int,
            legend_items: int, title_lines: int) -> tuple[Figure, int, tuple[int, int]]:
    """An empty figure sized so that the panels fill it at the map's aspect; the legend's columns; the panel grid."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    aspect = float(np.clip((box[3] - box[2]) / max(box[1] - box[0], 1e-9), 0.25, 2.5))
    # Up to three panels side by side (a building's levels compare best in a row), more in rows of three.
    cols = min(panels, MAX_PANELS_PER_ROW)
    rows = math.ceil(panels / cols)
    panel_w = 6.4 if panels == 1 else 5.0
    width = panel_w * cols + 0.8 * colourbars + 0.5
    ncol = max(1, min(legend_items, int(width / 1.55)))
    legend_rows = math.ceil(legend_items / ncol)
    # The axes' width is what is left of the panels after tick labels and colour bars; above and below
    # each: a title and x ticks. Sized so, the equal aspect leaves no empty band (and clips no title).
    axes_w = (width - 0.8 * colourbars - 0.7) / cols - 0.12
    height = (axes_w * aspect + 0.9) * rows + 0.15 + 0.17 * legend_rows + 0.19 * title_lines
    fig = Figure(figsize=(width, height), dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)  # headless: the Agg canvas, whatever pyplot's backend
    return fig, ncol, (rows, cols)


def _true_level(e: ErrorPoint, only: int | None) -> int | None:
    return e.level_true if e.level_true is not None else only


#: Most true positions farther than this outside the map mean the errors come from another map.
FRAME_CHECK_M = 50.0


def _check_frame(m: OsmAgMap, walls: WallMap, levels: Sequence[int], points: Sequence[ErrorPoint]) -> None:
    boxes = footprint_bounds(walls, levels)
    if not boxes:
        return
    b = np.array(boxes)
    t = np.array([[e.x_true, e.y_true] for e in points])
    d = FRAME_CHECK_M
    inside = ((t[:, 0] >= b[:, 0].min() - d) & (t[:, 0] <= b[:, 2].max() + d)
              & (t[:, 1] >= b[:, 1].min() - d) & (t[:, 1] <= b[:, 3].max() + d))
    if inside.mean() < 0.5:
        log.warning("%d of %d true positions of the errors file lie more than %g m outside %s: was it made with "
                    "evaluate --map on a map with another root node?", int((~inside).sum()), len(t), d,
                    m.document.path or "the map")


def _coverage_title(cover: Coverage) -> str:
    ap = cover.ap
    text = (f"predicted coverage of {cover.bssid} (AP node {ap.id}, level {ap.level}, {cover.band}, "
            f"{cover.model.source} model)")
    if len(cover.measured):
        r = cover.residual_db
        text += (f"\n{len(r)} readings, measured minus predicted: median {float(np.median(r)):+.1f} dB, "
                 f"RMS {float(np.sqrt(np.mean(r * r))):.1f} dB")
    else:
        text += "\nno fingerprint heard it"
    return text


def _area_rings(m: OsmAgMap, level: int) -> dict[str | None, list[FloatArray]]:
    out: dict[str | None, list[FloatArray]] = {}
    for a in m.areas_on(level):
        if len(a.xy) >= 3 and np.isfinite(a.xy).all():
            kind = a.area_type if a.area_type in AREA_STYLE else None
            out.setdefault(kind, []).append(a.xy)
    return out


def _draw_areas(ax: Axes, m: OsmAgMap, level: int, *, heat: bool) -> None:
    from matplotlib.collections import PolyCollection

    rings = _area_rings(m, level)
    for z, kind in enumerate([*AREA_STYLE, None]):
        if kind not in rings:
            continue
        face = AREA_STYLE[kind][0] if kind is not None else OTHER_AREA_STYLE[0]
        hatch = AREA_HATCH.get(kind or "")
        if heat:
            # The heat map is the fill: keep only what tells stairs and lifts apart.
            if hatch is None:
                continue
            coll = PolyCollection(rings[kind], facecolors="none", edgecolors="#ffffffaa", linewidths=0.0,
                                  hatch=hatch, zorder=2.5)
        else:
            coll = PolyCollection(rings[kind], facecolors=face, edgecolors="none", zorder=1 + z * 0.01)
        ax.add_collection(coll)


def _draw_coverage(ax: Axes, cover: Coverage, level: int) -> AxesImage:
    r = cover.rasters[level]
    return ax.imshow(r.rssi, origin="lower", extent=r.extent, cmap=RSSI_CMAP, vmin=RSSI_SCALE_DBM[0],
                     vmax=RSSI_SCALE_DBM[1], interpolation="nearest", zorder=2)


def _draw_walls(ax: Axes, lw: LevelWalls, *, heat: bool) -> None:
    from matplotlib.collections import LineCollection

    if len(lw.segments):
        # Light walls over a heat map: its weak end is dark.
        ax.add_collection(LineCollection(list(lw.segments.reshape(-1, 2, 2)), colors=HEAT_WALL_COLOUR if heat
                                         else WALL_COLOUR, linewidths=0.6, capstyle="round", zorder=3))


def _doors(m: OsmAgMap, level: int) -> FloatArray:
    segs = [p.xy.ravel() for p in m.passages
            if len(p.xy) == 2 and np.isfinite(p.xy).all()
            and (p.level if p.level is not None else (p.from_area.level if p.from_area else None)) == level]
    return np.array(segs, dtype=float).reshape(-1, 4)


def _draw_doors(ax: Axes, m: OsmAgMap, level: int) -> None:
    from matplotlib.collections import LineCollection

    segs = _doors(m, level)
    if len(segs):
        ax.add_collection(LineCollection(list(segs.reshape(-1, 2, 2)), colors=DOOR_COLOUR, linewidths=2.0,
                                         capstyle="butt", zorder=4))


def _draw_fingerprints(ax: Axes, prints: Sequence[tuple[Fingerprint, float, float, int]],
                       cover: Coverage | None) -> None:
    if not prints:
        return
    xy = np.array([[p[1], p[2]] for p in prints])
    # Under a heat map the dots only say where someone measured; the readings are drawn on top.
    colour = HEAT_FINGERPRINT_COLOUR if cover is not None else FINGERPRINT_COLOUR
    ax.scatter(xy[:, 0], xy[:, 1], s=5, c=colour, linewidths=0, alpha=0.9, zorder=5)


def _draw_readings(ax: Axes, cover: Coverage, level: int) -> PathCollection | None:
    sel = cover.heard_level == level
    if not sel.any():
        return None
    xy = cover.heard_xy[sel]
    # A white halo and a thin black ring: the dot stays a dot where it matches the map's colour.
    ax.scatter(xy[:, 0], xy[:, 1], s=100, c="white", linewidths=0, zorder=6)
    return ax.scatter(xy[:, 0], xy[:, 1], c=cover.measured[sel], cmap=RSSI_CMAP, vmin=RSSI_SCALE_DBM[0],
                      vmax=RSSI_SCALE_DBM[1], s=58, edgecolors="black", linewidths=0.6, zorder=6.1)


def _draw_aps(ax: Axes, aps: Sequence[AccessPoint], cover: Coverage | None) -> None:
    from matplotlib.collections import EllipseCollection

    if not aps:
        return
    xy = np.array([[a.x, a.y] for a in aps])
    sigma = np.array([_ap_sigma(a) or 0.0 for a in aps])
    has = sigma > 0
    if has.any():
        d = 2 * sigma[has]
        ax.add_collection(EllipseCollection(d, d, np.zeros(len(d)), units="xy", offsets=xy[has],
                                            offset_transform=ax.transData, facecolors=AP_COLOUR + "14",
                                            edgecolors=AP_COLOUR, linewidths=0.7, linestyles="--", zorder=6))
    chosen = np.array([cover is not None and a.id == cover.ap.id for a in aps])
    edge = "white" if cover is None else "black"
    ax.scatter(xy[~chosen, 0], xy[~chosen, 1], s=22, marker="o", c=AP_COLOUR, edgecolors=edge, linewidths=0.7,
               zorder=7)
    if chosen.any():
        ax.scatter(xy[chosen, 0], xy[chosen, 1], s=170, marker="*", c=AP_COLOUR, edgecolors="white",
                   linewidths=1.0, zorder=8)
    from matplotlib import patheffects

    text_colour = "#4d4d4d" if cover is None else "#f0f0f0"
    for a, is_chosen in zip(aps, chosen.tolist(), strict=True):
        if is_chosen and cover is not None:
            # On the brightest part of the heat map: white text needs a dark outline.
            ax.annotate(cover.bssid, (a.x, a.y), xytext=(6, 5), textcoords="offset points", fontsize=7.5,
                        color="white", fontweight="bold", zorder=9,
                        path_effects=[patheffects.withStroke(linewidth=2.2, foreground="black")])
        else:
            ax.annotate(_ap_label(a), (a.x, a.y), xytext=(3, 3), textcoords="offset points", fontsize=5,
                        color=text_colour, zorder=8)


def _draw_errors(ax: Axes, points: Sequence[ErrorPoint], everything: Sequence[ErrorPoint]) -> Quiver | None:
    from matplotlib import colormaps
    from matplotlib.colors import ListedColormap, Normalize

    name, lo, hi = ERROR_CMAP
    cmap = ListedColormap(colormaps[name](np.linspace(lo, hi, 256)))
    top = max((e.error_m for e in everything if e.error_m is not None), default=1.0)
    norm = Normalize(0.0, max(math.ceil(top), 1.0))
    located = [e for e in points if e.located]
    failed = [e for e in points if not e.located]
    image = None
    if located:
        t = np.array([[e.x_true, e.y_true] for e in located])
        est = np.array([[e.x, e.y] for e in located], dtype=float)
        err = np.array([e.error_m if e.error_m is not None else math.hypot(*(q - p))
                        for e, p, q in zip(located, t, est, strict=True)])
        ax.scatter(t[:, 0], t[:, 1], s=9, c="black", linewidths=0, zorder=8)
        image = ax.quiver(t[:, 0], t[:, 1], est[:, 0] - t[:, 0], est[:, 1] - t[:, 1], err, cmap=cmap,
                          norm=norm, angles="xy", scale_units="xy", scale=1.0, width=0.004, headwidth=4,
                          headlength=5, headaxislength=4.5, zorder=9)
        wrong = np.array([e.level_est is not None and e.level_true is not None and e.level_est != e.level_true
                          for e in located])
        if wrong.any():
            ax.scatter(t[wrong, 0], t[wrong, 1], s=40, marker="s", facecolors="none", edgecolors="black",
                       linewidths=0.9, zorder=9)
    if failed:
        f = np.array([[e.x_true, e.y_true] for e in failed])
        ax.scatter(f[:, 0], f[:, 1], s=30, marker="x", c="black", linewidths=1.1, zorder=9)
    return image


def _scale_bar(ax: Axes, span: float) -> None:
    from matplotlib.offsetbox import AnchoredOffsetbox, AuxTransformBox, TextArea, VPacker
    from matplotlib.patches import Rectangle

    length = _nice_length(span)
    bar = AuxTransformBox(ax.transData)
    half = length / 2
    # Two halves, black and white, as on printed plans: the length reads at a glance.
    thick = span * 0.007
    bar.add_artist(Rectangle((0, 0), half, thick, facecolor="black", edgecolor="black", linewidth=0.6))
    bar.add_artist(Rectangle((half, 0), half, thick, facecolor="white", edgecolor="black", linewidth=0.6))
    label = TextArea(f"{length:g} m", textprops={"fontsize": 7})
    box = AnchoredOffsetbox("lower right", child=VPacker(children=[label, bar], align="center", pad=0, sep=2),
                            pad=0.35, borderpad=0.5, frameon=True)
    box.patch.set_facecolor("white")
    box.patch.set_alpha(0.85)
    box.patch.set_edgecolor("#bbbbbb")
    box.set_zorder(10)
    ax.add_artist(box)


def _legend_handles(
    m: OsmAgMap,
    levels: Sequence[int],
    aps: Sequence[AccessPoint],
    prints: Sequence[tuple[Fingerprint, float, float, int]],
    cover: Coverage | None,
    errors: Sequence[ErrorPoint] | None,
    arrows: Sequence[ErrorPoint],
) -> list[Artist]:
    from matplotlib import patheffects
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles: list[Artist] = []
    kinds = {k for lv in levels for k in _area_rings(m, lv)}
    for kind in [*AREA_STYLE, None]:
        if kind not in kinds:
            continue
        face, label = AREA_STYLE[kind] if kind is not None else OTHER_AREA_STYLE
        if cover is None:
            handles.append(Patch(facecolor=face, edgecolor="#999999", linewidth=0.4, label=label))
        elif kind in AREA_HATCH:
            handles.append(Patch(facecolor="#3b528b", edgecolor="white", hatch=AREA_HATCH[kind], label=label))
    if cover is None:
        handles.append(Line2D([], [], color=WALL_COLOUR, linewidth=1.0, label="wall"))
    else:
        handles.append(Line2D([], [], color=HEAT_WALL_COLOUR, linewidth=1.0, label="wall",
                              path_effects=[patheffects.withStroke(linewidth=2.4, foreground="#3b528b")]))
    if any(len(_doors(m, lv)) for lv in levels):
        handles.append(Line2D([], [], color=DOOR_COLOUR, linewidth=2.5, label="door (passage)"))
    if aps:
        handles.append(Line2D([], [], marker="o", linestyle="none", markerfacecolor=AP_COLOUR,
                              markeredgecolor="white" if cover is None else "black", markersize=5,
                              label="access point"))
    if any(_ap_sigma(a) for a in aps):
        handles.append(Line2D([], [], marker="o", linestyle="none", markerfacecolor=AP_COLOUR + "14",
                              markeredgecolor=AP_COLOUR, markersize=11, label="AP sigma_m"))
    if cover is not None:
        handles.append(Line2D([], [], marker="*", linestyle="none", markerfacecolor=AP_COLOUR,
                              markeredgecolor="white", markersize=11, label=f"AP of {cover.bssid}"))
    if prints:
        handles.append(Line2D([], [], marker="o", linestyle="none", markersize=3,
                              markeredgewidth=0.5 if cover is not None else 0,
                              markerfacecolor=HEAT_FINGERPRINT_COLOUR if cover is not None else FINGERPRINT_COLOUR,
                              markeredgecolor="#888888" if cover is not None else FINGERPRINT_COLOUR,
                              label="fingerprint"))
    if cover is not None and len(cover.measured):
        handles.append(Line2D([], [], marker="o", linestyle="none", markersize=7, markerfacecolor="#5ec962",
                              markeredgecolor="black", markeredgewidth=0.6,
                              label=f"reading of {cover.bssid} (measured)"))
    if errors is not None:
        handles.append(Line2D([], [], marker="o", linestyle="none", markersize=3, markeredgewidth=0,
                              markerfacecolor="black", label="true position"))
        handles.append(Line2D([], [], color="#cc4778", linewidth=1.2, marker=">", markersize=4,
                              label="to estimate"))
        if any(e.located and e.level_est != e.level_true and e.level_est is not None and e.level_true is not None
               for e in arrows):
            handles.append(Line2D([], [], marker="s", linestyle="none", markerfacecolor="none",
                                  markeredgecolor="black", label="wrong level"))
        if any(not e.located for e in arrows):
            handles.append(Line2D([], [], marker="x", linestyle="none", color="black", label="not located"))
    return handles
