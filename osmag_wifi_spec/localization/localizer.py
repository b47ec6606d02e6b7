"""The robot localizer: one WiFi scan plus an AP map gives a position, level and uncertainty.

The paper trilaterates from the strongest APs and re-solves with wall
counts.  Wall losses make the likelihood jump at every wall, so a local
solver started at a few seeds lands in the wrong room often.  This
localizer searches globally instead, and cheaply:

1. At load, every level's mapped areas are covered by a grid of candidate
   positions (1 m): the robot stands inside a mapped area of some level.
2. For each access point heard, the model predicts its RSSI at every
   candidate: log-distance in 3-D (AP near the ceiling, receiver at robot
   height), walls from an angular sweep around the AP, floors between
   levels, plus the AP's own transmit offset where its node gives one
   (``osmAG:WiFi:AP:tx_offset``).  The geometry (distance, walls, floors) is computed once per AP and
   shared by its bands, the predictions once per AP and band; :meth:`Localizer.warm`
   does it for all at load, and keeps the geometry in an on-disk cache for the next load.
3. A scan's readings, shifted by the model's calibrated ``rx_offset``, give
   a robust (Student-t) likelihood over all candidates of all levels; a
   reading's spread grows with how far it lies below the scan's strongest
   one, by the calibrated ``sigma_slope``.  The level is the one holding
   most posterior mass; the position is the posterior mean on it, and its
   covariance (times the calibrated ``fix_sigma_scale`` squared) the
   uncertainty.  So the level comes from the scan alone, and a scan that
   fits two places says so in a large ``sigma_m``.  The calibrated
   ``level_temperature`` tempers each level's mass (not the position on it),
   so that the level probability is as often right as it says.

Readings are grouped per access point and band: each BSSID is averaged over
the samples of the scan, and an AP's virtual interfaces (BSSIDs of one radio)
give their strongest value.  BSSIDs not in the map are ignored and counted;
a BSSID sharing all but its last hex digit with exactly one AP's BSSID is a
virtual interface of that radio and is used.
"""

from __future__ import annotations

import copy
import itertools
import logging
import math
from collections import defaultdict
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt
import shapely

from osmag_wifi_spec.errors import NoFixError as NoFixError  # re-exported: it was defined here
from osmag_wifi_spec.errors import OsmAgModelError
from osmag_wifi_spec.localization.grouping import APIndex
from osmag_wifi_spec.localization.links import DEFAULT_RX_HEIGHT_M, LinkGeometry, ap_height, receiver_groups
from osmag_wifi_spec.localization.propagation import PropagationModel
from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.model.walls import WallMap, build_walls, grid_points
from osmag_wifi_spec.model.wifi import AP_OUTSIDE_LIMIT_M, AccessPoint
from osmag_wifi_spec.spec.bands import RSSI_VALID_DBM, band_of

if TYPE_CHECKING:
    from osmag_wifi_spec.io.scans import ScanLog

log = logging.getLogger(__name__)

FloatArray = npt.NDArray[np.float64]

#: Spacing of the candidate grid (metres).
DEFAULT_GRID_M = 1.0
#: Degrees of freedom of the Student-t likelihood: heavy tails for outlier readings.
STUDENT_NU = 4.0
#: Readings whose likelihood factors are multiplied before one log is taken (see ``_loglik``).
_LOG_BLOCK = 8


@dataclass(frozen=True)
class Reading:
    """One BSSID heard in one scan: its MAC address, RSSI (dBm) and frequency (MHz, optional).

    Examples
    --------
    >>> Reading("5c:c0:a0:c0:15:12", -57, 5180)
    Reading(bssid='5c:c0:a0:c0:15:12', rssi=-57.0, freq=5180.0)
    >>> Reading("5c:c0:a0:c0:15:12", "-57", 5180)
    Traceback (most recent call last):
    ...
    TypeError: Reading rssi must be a number (dBm), not the str '-57'; convert it with float()
    """

    bssid: str
    rssi: float
    freq: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.bssid, str):
            raise TypeError(f"Reading bssid must be a str such as '5c:c0:a0:c0:15:12', not the "
                            f"{type(self.bssid).__name__} {self.bssid!r}")
        object.__setattr__(self, "rssi", _number("rssi", self.rssi, "dBm"))
        if self.freq is not None:
            object.__setattr__(self, "freq", _number("freq", self.freq, "MHz"))


def _number(name: str, value: object, unit: str) -> float:
    """``value`` as a float; a TypeError naming the field for anything but a real number."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise TypeError(f"Reading {name} must be a number ({unit}), not the {type(value).__name__} {value!r}"
                        + ("; convert it with float()" if isinstance(value, str) else ""))
    return float(value)


@dataclass(frozen=True)
class Scan:
    """Readings taken at one spot: one scan, or several samples to be averaged."""

    samples: tuple[tuple[Reading, ...], ...]

    @classmethod
    def of(cls, readings: Iterable[Reading]) -> Scan:
        """A scan of a single sample."""
        return cls((tuple(readings),))

    @property
    def readings(self) -> tuple[Reading, ...]:
        """Every reading of every sample."""
        return tuple(r for s in self.samples for r in s)


@dataclass(frozen=True)
class Fix:
    """Where a scan was taken, as far as the AP map can tell.

    Attributes
    ----------
    x, y
        Local metres (east, north of the map's root node).
    lat, lon
        The same position in degrees.
    level
        The level, chosen from the scan alone.
    level_probability
        Posterior probability of that level.
    cov
        2x2 covariance of (x, y) in m²; ``sigma_m`` is sqrt of its trace.
    aps_used
        Node ids of the access points that contributed, strongest first.
    residual_db
        RMS difference between the readings and the model at the position.
    unknown_bssids, dropped_readings
        BSSIDs not in the map, and readings outside [-120, 0] dBm.
    """

    x: float
    y: float
    lat: float
    lon: float
    level: int
    level_probability: float
    cov: tuple[tuple[float, float], tuple[float, float]]
    sigma_m: float
    aps_used: tuple[int, ...]
    residual_db: float
    unknown_bssids: int
    dropped_readings: int
    model_source: str

    def to_json(self) -> dict[str, object]:
        """The fix as the JSON object ``localize-scan --format json`` prints."""
        return {
            "lat": round(self.lat, 9), "lon": round(self.lon, 9),
            "x": round(self.x, 3), "y": round(self.y, 3),
            "level": self.level, "level_probability": round(self.level_probability, 4),
            "sigma_m": round(self.sigma_m, 3),
            "cov": [[round(v, 4) for v in row] for row in self.cov],
            "aps_used": list(self.aps_used), "residual_db": round(self.residual_db, 2),
            "unknown_bssids": self.unknown_bssids, "dropped_readings": self.dropped_readings,
            "model": self.model_source,
        }


@dataclass(frozen=True)
class _Observation:
    ap: int
    band: str
    rssi: float


def scans_of_log(log: ScanLog) -> list[Scan]:
    """One single-sample :class:`Scan` per scan of a scan file, in file order."""
    order = np.argsort(log.reading_scan, kind="stable")
    bounds = np.searchsorted(log.reading_scan[order], np.arange(len(log) + 1))
    bssids, rssi, freq = log.bssids, log.rssi[order].tolist(), log.freq[order].tolist()
    names = [bssids[b] for b in log.bssid_id[order].tolist()]
    return [Scan.of(Reading(names[j], rssi[j], None if math.isnan(freq[j]) else freq[j])
                    for j in range(int(lo), int(hi)))
            for lo, hi in itertools.pairwise(bounds.tolist())]


@dataclass(frozen=True)
class Evidence:
    """What one scan says about every candidate position: its readings and their log-likelihood."""

    observations: tuple[_Observation, ...]
    loglik: FloatArray
    unknown: int
    dropped: int


#: The arrays a cache entry of link geometry holds, one row per AP and a column per candidate.
GEOMETRY_ARRAYS = ("dist", "walls", "floors")


def usable_access_points(m: OsmAgMap) -> list[AccessPoint]:
    """The map's APs that have a finite position near the map and a level.

    On a map with one level an AP without a level tag is on it.  Others
    are left out with a warning (``validate`` reports each of them).
    """
    levels = sorted(m.levels)
    areas = [a.valid_polygon for a in m.areas if a.valid_polygon is not None]
    box = shapely.envelope(shapely.union_all(areas)).buffer(AP_OUTSIDE_LIMIT_M) if areas else None
    out: list[AccessPoint] = []
    skipped: list[AccessPoint] = []
    for a in m.access_points:
        if a.level is None and len(levels) == 1:
            a = replace(a, level=levels[0])
        ok = (a.level is not None and math.isfinite(a.x) and math.isfinite(a.y)
              and (box is None or box.contains(shapely.Point(a.x, a.y))))
        (out if ok else skipped).append(a)
    if skipped:
        log.warning("left out %d access point node(s) without a level or a position near the map, such as node %s"
                    " (osmag-tool validate lists them)", len(skipped), skipped[0].id)
    return out


def average_scan(scan: Scan) -> tuple[dict[str, float], dict[str, float], int]:
    """Mean RSSI per lower-case BSSID over the samples, a frequency per BSSID, and the readings dropped.

    A BSSID listed twice in one sample counts once there, as its mean;
    readings outside :data:`RSSI_VALID_DBM` (or not numbers) are dropped.
    """
    per_bssid: dict[str, list[float]] = defaultdict(list)
    freq_of: dict[str, float] = {}
    dropped = 0
    lo, hi = RSSI_VALID_DBM
    for sample in scan.samples:
        seen: dict[str, list[float]] = defaultdict(list)
        for r in sample:
            if not (lo <= r.rssi <= hi) or not math.isfinite(r.rssi):
                dropped += 1
                continue
            b = r.bssid.lower()
            seen[b].append(r.rssi)
            if r.freq is not None:
                freq_of[b] = r.freq
        for b, values in seen.items():
            per_bssid[b].append(math.fsum(values) / len(values))
    return {b: math.fsum(v) / len(v) for b, v in per_bssid.items()}, freq_of, dropped


def _no_fix_reason(scan: Scan, unknown: int, dropped: int) -> tuple[str, str]:
    """Why a scan gives no fix, and what to do about it."""
    if not scan.readings:
        return "the scan has no readings", "give at least one {bssid, rssi, freq} reading"
    lo, hi = RSSI_VALID_DBM
    if dropped and not unknown:
        return (f"all {dropped} readings were dropped: RSSI not a number or outside {lo:g}..{hi:g} dBm",
                f"a received WiFi signal lies between {lo:g} and {hi:g} dBm; check the receiver's RSSI units")
    also = f", and {dropped} readings were dropped (RSSI outside {lo:g}..{hi:g} dBm)" if dropped else ""
    return (f"none of the {unknown} BSSIDs heard is an access point of the map{also}",
            "check the scan is from this building, or add its APs to the map (localize-aps)")


class Localizer:
    """Locate WiFi scans on one AP map.  Build once, then call :meth:`locate` per scan.

    Parameters
    ----------
    m
        The AP map: an osmAG map with access point nodes.
    model
        Propagation model; default: the map's root-node model, else the paper's.
    grid_m
        Spacing of the candidate positions.
    rx_height_m
        Receiver height above the floor.
    warm
        Compute every AP's predicted RSSI now rather than on first use.

    Raises
    ------
    OsmAgModelError
        If the map has no root node, no levels with areas, or no access points.
    """

    def __init__(
        self,
        m: OsmAgMap,
        *,
        model: PropagationModel | None = None,
        grid_m: float = DEFAULT_GRID_M,
        rx_height_m: float = DEFAULT_RX_HEIGHT_M,
        warm: bool = False,
        walls: WallMap | None = None,
    ) -> None:
        self.map = m
        self.frame = m.require_frame()
        self.aps = usable_access_points(m)
        if not self.aps:
            raise OsmAgModelError(
                "the map has no access point nodes (osmAG:node:type=AP) with a level",
                path=m.document.path, hint="give an AP map, for example one written by localize-aps",
            )
        self.model = model if model is not None else PropagationModel.of_map(m)
        self.walls = walls if walls is not None else build_walls(m)
        if not self.walls.levels:
            raise OsmAgModelError("the map has no levels with areas", path=m.document.path)
        self.rx_height_m = rx_height_m
        self.grid_m = grid_m
        self._index = APIndex(self.aps)
        self._ap_xy = np.array([[a.x, a.y] for a in self.aps])
        self._ap_level = np.array([a.level for a in self.aps], dtype=np.int64)
        self._ap_z = np.array([self._elevation(int(a.level or 0)) + ap_height(a.tags) for a in self.aps])
        self._ap_tx = [a.tx_offset_db for a in self.aps]
        self._cand_xy, self._cand_level = _candidates(self.walls, grid_m)
        self._cand_z = np.array([self._elevation(int(lv)) for lv in self._cand_level]) + rx_height_m
        self._levels = np.unique(self._cand_level)
        self._level_index = np.searchsorted(self._levels, self._cand_level)
        # Each level's candidates, for the fix on the chosen level: no mask over all candidates per scan.
        self._level_rows = {int(lv): np.flatnonzero(self._cand_level == lv) for lv in self._levels}
        self._level_xy = {lv: self._cand_xy[rows] for lv, rows in self._level_rows.items()}
        # Walls counted per kind only where the model gives a kind a loss of its own (a column more per AP).
        self._kinds = self.model.has_wall_kinds
        self._links = LinkGeometry(m, self.walls, self._ap_xy, self._ap_level, self._ap_z, kinds=self._kinds)
        self._cand_groups = receiver_groups(self._cand_level, self._cand_z)
        # Per AP, (distance, walls, floors) to every candidate: the same on every band.
        self._geometry: dict[int, tuple[FloatArray, FloatArray, FloatArray]] = {}
        self._pred: dict[tuple[int, str], npt.NDArray[np.float32]] = {}
        self._band_of_freq: dict[float, str] = {}
        if warm:
            self.warm()

    # -- public ---------------------------------------------------------------------

    @property
    def candidates(self) -> int:
        """Number of candidate positions on all levels."""
        return len(self._cand_xy)

    def locate(self, scan: Scan) -> Fix:
        """Locate one scan.

        Raises
        ------
        NoFixError
            If no reading belongs to an access point of the map.
        """
        obs, unknown, dropped = self._observations(scan)
        if not obs:
            reason, hint = _no_fix_reason(scan, unknown, dropped)
            raise NoFixError(reason, hint=hint)
        loglik = self._loglik(obs)
        return self._fix(obs, loglik, unknown, dropped)

    def warm(self, *, cache: bool = True) -> None:
        """Compute now every AP's predicted RSSI on each band it has, so that no fix waits for them.

        With ``cache``, the geometry of the links (seconds of work on a large map) is read from
        the on-disk cache when this map, grid and version computed it before, and stored there
        otherwise (:mod:`osmag_wifi_spec.io.cache`; the predictions themselves are recomputed,
        so a changed model needs no new entry).
        """
        from osmag_wifi_spec.io.cache import save_arrays

        key = self._geometry_key() if cache else None
        if key is not None:
            self.load_cached_geometry(key)
        computed = len(self._geometry) < len(self.aps)
        for i, a in enumerate(self.aps):
            for band in sorted(a.bssids) or ["5G"]:
                self._prediction(i, band)
        if key is not None and computed:
            rows = [self._geometry[i] for i in range(len(self.aps))]
            save_arrays(key, {"dist": np.stack([r[0] for r in rows]),
                              "walls": np.stack([r[1] for r in rows]).astype(np.float32),
                              "floors": np.stack([r[2] for r in rows]).astype(np.int16)})

    def load_cached_geometry(self, key: str | None = None) -> bool:
        """Take the link geometry from the on-disk cache if this map's is there (see :meth:`warm`); whether it was."""
        from osmag_wifi_spec.io.cache import load_arrays

        if len(self._geometry) == len(self.aps):
            return True
        stored = load_arrays(key or self._geometry_key())
        shape = (len(self.aps), len(self._cand_xy))
        if stored is None or any(name not in stored or stored[name].shape[:2] != shape for name in GEOMETRY_ARRAYS):
            return False
        if (stored["walls"].ndim == 3) != self._kinds:
            return False
        for i in range(len(self.aps)):
            self._geometry.setdefault(i, (stored["dist"][i], stored["walls"][i].astype(np.float64),
                                          stored["floors"][i].astype(np.float64)))
        return True

    def _geometry_key(self) -> str:
        """A name for this localizer's link geometry: a hash of all it is computed from."""
        import hashlib

        from osmag_wifi_spec import __version__
        from osmag_wifi_spec.localization.links import GEOMETRY_VERSION

        h = hashlib.sha256(f"localizer-geometry-{GEOMETRY_VERSION} {__version__} {self.grid_m!r} "
                           f"{self.rx_height_m!r} kinds={self._kinds}".encode())
        for a in (self._cand_xy, self._cand_level, self._cand_z, self._ap_xy, self._ap_level, self._ap_z):
            h.update(np.ascontiguousarray(a).tobytes())
        for lv in sorted(self.walls.levels):
            w = self.walls.levels[lv]
            h.update(f"{lv} {w.elevation_m!r} {w.height_m!r}".encode())
            h.update(np.ascontiguousarray(w.segments).tobytes())
            if self._kinds:
                h.update(np.ascontiguousarray(w.kind).tobytes())
        return h.hexdigest()[:32]

    @classmethod
    def from_file(cls, path: str | Path, *, warm: bool = True, **options: Any) -> Localizer:
        """A localizer on the AP map in ``path`` (as :func:`~osmag_wifi_spec.model.osmag.read_map` reads it).

        ``warm`` computes the predictions at load, so the first fix is as fast as the
        others; ``options`` go to the constructor (``model``, ``grid_m``, ``rx_height_m``).

        Raises
        ------
        OsmAgFileError, OsmAgParseError
            If the file cannot be read.
        OsmAgModelError
            If it is no AP map (see the class).
        """
        from osmag_wifi_spec.model.osmag import read_map

        return cls(read_map(path), warm=warm, **options)


    def evidence(self, scan: Scan) -> Evidence:
        """The scan's log-likelihood over every candidate, for filters that fuse scans (tracking).

        A scan with no reading of a map AP gives a flat log-likelihood and no observations.
        """
        obs, unknown, dropped = self._observations(scan)
        loglik = self._loglik(obs) if obs else np.zeros(len(self._cand_xy))
        return Evidence(tuple(obs), loglik, unknown, dropped)

    def fix_of(self, evidence: Evidence, log_posterior: FloatArray) -> Fix:
        """The fix a posterior over the candidates gives, with the residuals of ``evidence``'s readings."""
        return self._fix(evidence.observations, log_posterior, evidence.unknown, evidence.dropped)

    @property
    def candidate_xy(self) -> FloatArray:
        """(N, 2) local metres of the candidate positions."""
        return self._cand_xy

    @property
    def candidate_level(self) -> npt.NDArray[np.int64]:
        """Level of each candidate position."""
        return self._cand_level

    def tuned(self, rx_offset: float, sigma_slope: float, fix_sigma_scale: float,
              level_temperature: float | None = None) -> Localizer:
        """A localizer with other receiver and noise settings, sharing this one's geometry and predictions."""
        out = copy.copy(self)
        out.model = self.model.with_localizer_settings(rx_offset, sigma_slope, fix_sigma_scale, level_temperature)
        return out

    def predicted_rssi(self, ap_index: int, band: str = "5G") -> npt.NDArray[np.float32]:
        """Model RSSI of one AP at every candidate position (for plots and tests)."""
        return self._prediction(ap_index, band)

    # -- steps ----------------------------------------------------------------------

    def _elevation(self, level: int) -> float:
        return self.map.elevation(level)

    def _observations(self, scan: Scan) -> tuple[list[_Observation], int, int]:
        means, freq_of, dropped = average_scan(scan)
        unknown = 0
        best: dict[tuple[int, str], float] = {}
        for b, rssi in means.items():
            ap = self._index.lookup(b)
            if ap is None:
                unknown += 1
                continue
            f = freq_of.get(b)
            band = self._band(f) if f is not None else ""
            band = band or self._ap_band(ap, b)
            key = (ap, band)
            best[key] = max(best.get(key, -math.inf), rssi)  # virtual interfaces: strongest
        offset = self.model.rx_offset
        obs = [_Observation(ap, band, rssi + offset) for (ap, band), rssi in best.items()]
        obs.sort(key=lambda o: -o.rssi)
        return obs, unknown, dropped

    def _band(self, freq: float) -> str:
        band = self._band_of_freq.get(freq)
        if band is None:
            band = self._band_of_freq[freq] = str(band_of(freq))
        return band

    def _ap_band(self, ap: int, bssid: str) -> str:
        for band, macs in self.aps[ap].bssids.items():
            if bssid in macs:
                return band
        return "5G"

    def _prediction(self, ap: int, band: str) -> npt.NDArray[np.float32]:
        key = (ap, band)
        hit = self._pred.get(key)
        if hit is not None:
            return hit
        geometry = self._geometry.get(ap)
        if geometry is None:
            self._compute_geometry([ap])
            geometry = self._geometry[ap]
        pred = self.model.rssi(*geometry, band if band in self.model.bands else None) + self._ap_tx[ap]
        out = pred.astype(np.float32)
        self._pred[key] = out
        return out

    def _compute_geometry(self, aps: Sequence[int]) -> None:
        """The link geometry of those of ``aps`` that have none yet."""
        for a in dict.fromkeys(aps):
            if a not in self._geometry:
                dist, _, walls, floors = self._links.fan(a, self._cand_xy, self._cand_level, self._cand_z,
                                                         self._cand_groups)
                self._geometry[a] = (dist, walls, floors)

    def _loglik(self, obs: Sequence[_Observation]) -> FloatArray:
        """Log-likelihood (up to a constant) of the readings at every candidate."""
        ll = np.zeros(len(self._cand_xy))
        nu = STUDENT_NU
        strongest = max(o.rssi for o in obs)
        # In float32, as the predictions are: half the memory traffic of float64.
        rssi = np.array([o.rssi for o in obs], dtype=np.float32)
        # The t distribution's scale, so that its standard deviation is the reading's sigma; as 1 / (nu scale^2).
        scale = np.array([self.model.for_band(o.band).reading_sigma(o.rssi, strongest) for o in obs])
        inv = (1.0 / (nu * (scale * math.sqrt((nu - 2.0) / nu)) ** 2)).astype(np.float32)
        # The sum of log1p over readings as the log of a product of a few at a time: one log per block instead
        # of one per reading.
        self._compute_geometry([o.ap for o in obs])
        for lo in range(0, len(obs), _LOG_BLOCK):
            block = range(lo, min(lo + _LOG_BLOCK, len(obs)))
            pred = np.stack([self._prediction(obs[i].ap, obs[i].band) for i in block])
            d = rssi[lo:block.stop, None] - pred
            factors = 1.0 + d * d * inv[lo:block.stop, None]
            with np.errstate(over="ignore"):
                part = np.log(np.prod(factors, axis=0))
            if not np.isfinite(part).all():  # a product beyond float32 (readings far off the model): sum the logs
                part = np.log(factors).sum(axis=0)
            ll -= part
        ll *= 0.5 * (nu + 1.0)
        temperature = self.model.level_temperature
        if temperature != 1.0:
            # Each level's mass to the power 1 / T, its shape kept: the level is as likely as calibrated, the
            # position on it unchanged, and a tracker fusing this evidence fuses the tempered level odds.
            ll += (1.0 / temperature - 1.0) * self.level_log_mass(ll)[self._level_index]
        return ll

    def level_log_mass(self, loglik: FloatArray) -> FloatArray:
        """The log of each level's summed likelihood (in the order of :attr:`levels`), up to one constant."""
        top = float(loglik.max())
        mass = np.bincount(self._level_index, weights=np.exp(loglik - top), minlength=len(self._levels))
        with np.errstate(divide="ignore"):
            out: FloatArray = np.log(mass) + top
        return out

    @property
    def levels(self) -> npt.NDArray[np.int64]:
        """The levels of the candidate positions, ascending."""
        return self._levels

    def _fix(self, obs: Sequence[_Observation], ll: FloatArray, unknown: int, dropped: int) -> Fix:
        post = np.exp(ll - ll.max())
        per_level = np.bincount(self._level_index, weights=post, minlength=len(self._levels))
        mass = {int(lv): float(m) for lv, m in zip(self._levels, per_level, strict=True)}
        total = sum(mass.values())
        level = max(mass, key=lambda k: mass[k])
        rows, xy = self._level_rows[level], self._level_xy[level]
        w = post[rows]
        w /= w.sum()
        mean = w @ xy
        d = xy - mean
        cov = (d * w[:, None]).T @ d
        # A grid cell is a square of side g: its own spread adds g^2/12 per axis.
        cov = (cov + np.eye(2) * (self.grid_m ** 2 / 12.0)) * self.model.fix_sigma_scale ** 2
        x, y = float(mean[0]), float(mean[1])
        lat, lon = self.frame.to_latlon(x, y)
        best = rows[int(np.argmin(np.hypot(xy[:, 0] - x, xy[:, 1] - y)))]
        res = [o.rssi - float(self._prediction(o.ap, o.band)[best]) for o in obs] or [math.nan]
        aps = tuple(dict.fromkeys(self.aps[o.ap].id for o in obs))
        return Fix(
            x=x, y=y, lat=float(lat), lon=float(lon), level=level,
            level_probability=mass[level] / total if total > 0 else 1.0,
            cov=((float(cov[0, 0]), float(cov[0, 1])), (float(cov[1, 0]), float(cov[1, 1]))),
            sigma_m=float(math.sqrt(max(cov[0, 0] + cov[1, 1], 0.0))),
            aps_used=aps, residual_db=float(np.sqrt(np.mean(np.square(res)))),
            unknown_bssids=unknown, dropped_readings=dropped, model_source=self.model.source,
        )


def _candidates(walls: WallMap, grid_m: float) -> tuple[FloatArray, npt.NDArray[np.int64]]:
    xy, level = grid_points(walls, grid_m)
    if len(xy) == 0:
        raise OsmAgModelError("the map has no valid areas to stand in")
    return xy, level


