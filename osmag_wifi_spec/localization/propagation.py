"""The multi-wall log-distance propagation model.

    RSSI = RSSI0 - 10 n log10(d) - sum_k N_k W_k - N_floors F      (d in metres, >= 1 m)

with one parameter set for all bands and, where fitted, one per band.  The
parameters live on the map's root node (``osmAG:WiFi:model:*``, see the spec);
where the map has none, the paper's fitted values are used.

Three further parameters serve the robot localizer, which calibrates them on
scans of known position (:mod:`~.calibrate`): ``rx_offset`` is added to
every reading (a receiver's gain against the model's), ``sigma_slope`` lets a
reading's spread grow with how far it lies below the scan's strongest
reading, and ``fix_sigma_scale`` scales the reported position uncertainty.
``level_temperature`` divides each level's log-likelihood mass before the level
probability is taken (above 1: less sure of the level).  ``fit-model`` learns
the last two from its own survey, held out (:mod:`~.holdout`).

The walls are summed by kind (:data:`~osmag_wifi_spec.model.walls.WALL_KINDS`):
``wall_loss`` is every wall's loss unless a kind has its own
(``osmAG:WiFi:model:<band>:wall_loss:outline``, kept by ``fit-model`` only
where it improves a held-out fit).

A wall loss only means something with the wall count it was fitted with.
The paper's published code counts at most one wall per link, so its
W = 10.77 dB goes with ``max_walls=1``; models fitted here count every wall.
"""

from __future__ import annotations

import logging
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from osmag_wifi_spec.defaults import PAPER_N, PAPER_RSSI0_DBM, PAPER_WALL_DB
from osmag_wifi_spec.errors import ModelRangeError, OsmAgModelError
from osmag_wifi_spec.model.walls import WALL_KINDS
from osmag_wifi_spec.spec.bands import BAND_TOKENS
from osmag_wifi_spec.spec.model_ranges import (
    MODEL_PREFIX,
    WHOLE_MODEL_SETTINGS,
    model_range_problem,
    model_value_problem,
)

#: Kinds of wall that may have a loss of their own (``inner`` walls take ``wall_loss``).
OWN_LOSS_KINDS = WALL_KINDS[1:]

if TYPE_CHECKING:
    from osmag_wifi_spec.model.osmag import OsmAgMap

log = logging.getLogger(__name__)

FloatArray = npt.NDArray[np.float64]

#: The paper fits no floor loss; ITU-R P.1238 gives about 16 dB for one floor at 5 GHz in offices.
DEFAULT_FLOOR_DB = 16.0
#: Shadowing spread assumed when the map stores none (dB).
DEFAULT_SIGMA_DB = 6.0
#: Distances below this are treated as this (the model's reference distance).
MIN_DISTANCE_M = 1.0

_PARAMS = ("RSSI0", "n", "wall_loss", "floor_loss", "sigma", "max_walls", "sigma_slope")
#: Each kind of wall's own loss, per band or for all.
_KIND_PARAMS = tuple(f"wall_loss:{k}" for k in OWN_LOSS_KINDS)
#: Parameters of the whole model, not per band.
_GLOBAL = WHOLE_MODEL_SETTINGS
_KEY = MODEL_PREFIX


@dataclass(frozen=True)
class BandModel:
    """Parameters of the model on one band (or on all)."""

    rssi0: float
    n: float
    wall_loss: float
    floor_loss: float
    sigma: float = DEFAULT_SIGMA_DB
    #: Walls counted per link at most (None: every wall crossed).
    max_walls: int | None = None
    #: A reading's sigma grows by this fraction of ``sigma`` per 10 dB below the scan's strongest reading.
    sigma_slope: float = 0.0
    #: (kind, dB per wall) of the kinds of wall with a loss of their own; the others take ``wall_loss``.
    kind_loss: tuple[tuple[str, float], ...] = ()

    def __post_init__(self) -> None:
        problem = _invalid(self)
        if problem:
            raise ModelRangeError(problem)

    def kind_losses(self) -> FloatArray:
        """The loss (dB per wall) of each kind of :data:`WALL_KINDS`, in that order."""
        own = dict(self.kind_loss)
        return np.array([own.get(k, self.wall_loss) for k in WALL_KINDS], dtype=float)

    def reading_sigma(self, rssi: float, strongest: float) -> float:
        """Spread (dB) of a reading ``rssi`` in a scan whose strongest reading is ``strongest``.

        Weaker readings come from farther APs through more clutter than the
        model resolves; relative to the strongest, the spread is also immune
        to a receiver's gain offset.
        """
        return self.sigma * (1.0 + self.sigma_slope * max(strongest - rssi, 0.0) / 10.0)

    def wall_term(self, walls: npt.ArrayLike) -> FloatArray:
        """Loss of the walls on a link (dB), with the count capped at ``max_walls``.

        ``walls`` is a count per link, or an (N, kinds) array of counts per kind of
        :data:`WALL_KINDS` (the kinds' losses then apply; a cap counts every kind at ``wall_loss``).
        """
        w = np.asarray(walls, dtype=float)
        if w.ndim == 2:
            if self.max_walls is None:
                by_kind: FloatArray = w @ self.kind_losses()
                return by_kind
            w = w.sum(axis=1)
        if self.max_walls is not None:
            w = np.minimum(w, self.max_walls)
        out: FloatArray = self.wall_loss * w
        return out


@dataclass(frozen=True)
class PropagationModel:
    """Model parameters for all bands, with optional per-band overrides.

    Examples
    --------
    >>> m = PropagationModel.paper()
    >>> round(float(m.rssi(10.0)), 2)
    -54.19
    >>> round(float(m.distance(-54.19)), 2)
    10.0
    """

    default: BandModel
    bands: Mapping[str, BandModel] = field(default_factory=dict)
    #: Where the values came from: "map" (root node tags) or "paper".
    source: str = "map"
    links: int | None = None
    #: Factor on the localizer's position covariance's square root (calibrated: 63 % of fixes within sigma_m).
    fix_sigma_scale: float = 1.0
    #: dB the localizer adds to every reading before comparing it with the model (the receiver's gain offset).
    rx_offset: float = 0.0
    #: Divides each level's log-likelihood mass before the level probability is taken (1: as it is).
    level_temperature: float = 1.0

    def __post_init__(self) -> None:
        for name in ("fix_sigma_scale", "rx_offset", "level_temperature"):
            problem = model_range_problem(name, getattr(self, name))
            if problem is not None:
                raise ModelRangeError(f"{name}={getattr(self, name):g} {problem}")

    @property
    def has_wall_kinds(self) -> bool:
        """Whether a kind of wall has a loss of its own on some band (links must then count walls per kind)."""
        return any(b.kind_loss and b.max_walls is None for b in (self.default, *self.bands.values()))

    # -- construction ----------------------------------------------------------

    @classmethod
    def paper(cls) -> PropagationModel:
        """The paper's values (RSSI0 -28.79 dBm, n 2.54, W 10.77 dB for at most one wall), 16 dB per floor."""
        return cls(BandModel(PAPER_RSSI0_DBM, PAPER_N, PAPER_WALL_DB, DEFAULT_FLOOR_DB, max_walls=1), source="paper")

    @classmethod
    def from_tags(cls, tags: Mapping[str, str], *, path: str | Path | None = None,
                  line: int | None = None) -> PropagationModel | None:
        """Read ``osmAG:WiFi:model:*`` tags (of the root node); None if there are none.

        Missing parameters take the paper's values (but every wall counts unless
        ``max_walls`` is given).  A value that is not a number, or outside the
        spec's range (:mod:`~osmag_wifi_spec.spec.model_ranges`, the bounds
        ``osmag-tool validate`` checks), raises :class:`OsmAgModelError` naming
        the tag, and the file ``path`` and ``line`` of the root node when given.
        """
        def number(key: str) -> float | None:
            text = tags.get(key)
            if text is None:
                return None
            problem = model_value_problem(key, text)
            if problem is not None:
                raise _bad_tag(problem, path, line)
            return float(text)

        base = replace(cls.paper().default, max_walls=None)
        values = {p: number(_KEY + p) for p in _PARAMS}
        values.update({p: number(_KEY + p) for p in _KIND_PARAMS})
        if all(v is None for v in values.values()) and not any(
            tags.get(f"{_KEY}{b}:{p}") is not None for b in BAND_TOKENS for p in _PARAMS + _KIND_PARAMS
        ) and not any(tags.get(_KEY + k) is not None for k in _GLOBAL):
            return None
        default = _band(base, values, _KEY, path, line)
        bands = {}
        for band in BAND_TOKENS:
            vals = {p: number(f"{_KEY}{band}:{p}") for p in _PARAMS}
            vals.update({p: number(f"{_KEY}{band}:{p}") for p in _KIND_PARAMS})
            if any(v is not None for v in vals.values()):
                bands[band] = _band(default, vals, f"{_KEY}{band}:", path, line)
        links, scale, offset, temperature = (number(_KEY + k) for k in _GLOBAL)
        return cls(default, bands, "map", int(links) if links is not None else None,
                   scale if scale is not None else 1.0, offset if offset is not None else 0.0,
                   temperature if temperature is not None else 1.0)

    @classmethod
    def for_map_root(cls, tags: Mapping[str, str] | None, *, path: str | Path | None = None,
                     line: int | None = None) -> PropagationModel:
        """The map's model, or the paper's (with a log message saying so); errors name ``path``:``line``."""
        model = cls.from_tags(tags or {}, path=path, line=line)
        if model is None:
            log.info("the map has no osmAG:WiFi:model:* tags on its root node; using the paper's model")
            return cls.paper()
        return model

    @classmethod
    def of_map(cls, m: OsmAgMap) -> PropagationModel:
        """The root-node model of map ``m``, else the paper's; errors name the file and the root's line."""
        root = m.root
        if root is None:
            return cls.for_map_root(None)
        return cls.for_map_root(root.tag_dict(), path=m.document.path, line=root.line)

    def to_tags(self) -> list[tuple[str, str]]:
        """The model as root-node tags in canonical spelling."""
        out = _band_tags(_KEY, self.default)
        for band, bm in sorted(self.bands.items()):
            out += _band_tags(f"{_KEY}{band}:", bm)
        if self.links is not None:
            out.append((_KEY + "links", str(self.links)))
        if self.fix_sigma_scale != 1.0:
            out.append((_KEY + "fix_sigma_scale", f"{self.fix_sigma_scale:.3f}"))
        if self.rx_offset:
            out.append((_KEY + "rx_offset", f"{self.rx_offset:.2f}"))
        if self.level_temperature != 1.0:
            out.append((_KEY + "level_temperature", f"{self.level_temperature:.3f}"))
        return out

    def with_localizer_settings(self, rx_offset: float, sigma_slope: float, fix_sigma_scale: float,
                                level_temperature: float | None = None) -> PropagationModel:
        """A copy with the localizer's calibrated settings (the slope on every band; None keeps the temperature)."""
        return replace(self, default=replace(self.default, sigma_slope=sigma_slope),
                       bands={b: replace(bm, sigma_slope=sigma_slope) for b, bm in self.bands.items()},
                       fix_sigma_scale=fix_sigma_scale, rx_offset=rx_offset,
                       level_temperature=self.level_temperature if level_temperature is None else level_temperature)

    def with_uncertainty(self, fix_sigma_scale: float, level_temperature: float) -> PropagationModel:
        """A copy with another factor on ``sigma_m`` and level temperature, the other settings kept."""
        return replace(self, fix_sigma_scale=fix_sigma_scale, level_temperature=level_temperature)

    def with_band(self, band: str, model: BandModel) -> PropagationModel:
        """A copy with ``model`` for ``band``."""
        return replace(self, bands={**self.bands, band: model})

    # -- evaluation --------------------------------------------------------------

    def for_band(self, band: str | None) -> BandModel:
        """Parameters that apply on ``band`` (the all-band ones where none were fitted)."""
        return self.bands.get(band or "", self.default)

    def arrays(self, bands: Iterable[str | None]) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        """(rssi0, n, wall_loss, floor_loss, sigma) arrays, one entry per band given."""
        rows = [self.for_band(b) for b in bands]
        cols = np.array([[r.rssi0, r.n, r.wall_loss, r.floor_loss, r.sigma] for r in rows], dtype=float).reshape(-1, 5)
        return cols[:, 0], cols[:, 1], cols[:, 2], cols[:, 3], cols[:, 4]

    def rssi(
        self,
        distance_m: npt.ArrayLike,
        walls: npt.ArrayLike = 0,
        floors: npt.ArrayLike = 0,
        band: str | None = None,
    ) -> FloatArray:
        """Expected RSSI (dBm) at the given distances, wall and floor counts."""
        b = self.for_band(band)
        d = np.maximum(np.asarray(distance_m, dtype=float), MIN_DISTANCE_M)
        out: FloatArray = b.rssi0 - 10.0 * b.n * np.log10(d) - b.wall_term(walls) - b.floor_loss * np.asarray(floors)
        return out

    def distance(
        self,
        rssi_dbm: npt.ArrayLike,
        walls: npt.ArrayLike = 0,
        floors: npt.ArrayLike = 0,
        band: str | None = None,
    ) -> FloatArray:
        """Distance (m) at which the model predicts ``rssi_dbm``, walls and floors compensated."""
        b = self.for_band(band)
        loss = b.rssi0 - (np.asarray(rssi_dbm, dtype=float) + b.wall_term(walls) + b.floor_loss * np.asarray(floors))
        out: FloatArray = np.maximum(10.0 ** (loss / (10.0 * b.n)), MIN_DISTANCE_M)
        return out


def _invalid(b: BandModel) -> str | None:
    """What is wrong with a parameter set, or None: the spec's ranges, as for the tags, so what is stored loads."""
    values = {"RSSI0": b.rssi0, "n": b.n, "wall_loss": b.wall_loss, "floor_loss": b.floor_loss, "sigma": b.sigma,
              "sigma_slope": b.sigma_slope, **({} if b.max_walls is None else {"max_walls": b.max_walls}),
              **{f"wall_loss:{k}": v for k, v in b.kind_loss}}
    unknown = [k for k, _ in b.kind_loss if k not in OWN_LOSS_KINDS]
    if unknown:
        return f"no kind of wall {unknown[0]!r} (kinds with a loss of their own: {', '.join(OWN_LOSS_KINDS)})"
    for name, v in values.items():
        problem = model_range_problem(name, float(v))
        if problem is not None:
            return f"{name}={v:g} {problem}"
    return None


def _bad_tag(what: str, path: str | Path | None = None, line: int | None = None) -> OsmAgModelError:
    return OsmAgModelError(
        f"root node tag {what}", path=path, line=line,
        hint="correct or delete the osmAG:WiFi:model:* tags in JOSM, or rerun osmag-tool fit-model",
    )


def _band(base: BandModel, values: Mapping[str, float | None], prefix: str, path: str | Path | None,
          line: int | None) -> BandModel:
    def pick(name: str, fallback: float) -> float:
        v = values.get(name)
        return fallback if v is None else v

    cap = values.get("max_walls")
    # A band's own kind losses; kinds it does not set keep the all-band model's.
    kinds = dict(base.kind_loss)
    kinds.update({k: v for k in OWN_LOSS_KINDS if (v := values.get(f"wall_loss:{k}")) is not None})
    try:
        return BandModel(
            rssi0=pick("RSSI0", base.rssi0), n=pick("n", base.n), wall_loss=pick("wall_loss", base.wall_loss),
            floor_loss=pick("floor_loss", base.floor_loss), sigma=pick("sigma", base.sigma),
            max_walls=int(cap) if cap is not None else base.max_walls,
            sigma_slope=pick("sigma_slope", base.sigma_slope),
            kind_loss=tuple(sorted(kinds.items())),
        )
    except ValueError as exc:
        raise _bad_tag(f"{prefix}*: {exc}", path, line) from None


def _band_tags(prefix: str, b: BandModel) -> list[tuple[str, str]]:
    out = [
        (prefix + "RSSI0", f"{b.rssi0:.2f}"), (prefix + "n", f"{b.n:.3f}"),
        (prefix + "wall_loss", f"{b.wall_loss:.2f}"), (prefix + "floor_loss", f"{b.floor_loss:.2f}"),
        (prefix + "sigma", f"{b.sigma:.2f}"),
    ]
    if b.max_walls is not None:
        out.append((prefix + "max_walls", str(b.max_walls)))
    if b.sigma_slope:
        out.append((prefix + "sigma_slope", f"{b.sigma_slope:.3f}"))
    out += [(f"{prefix}wall_loss:{k}", f"{v:.2f}") for k, v in b.kind_loss]
    return out
