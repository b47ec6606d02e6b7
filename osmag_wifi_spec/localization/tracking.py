"""Tracking: follow a moving receiver over a sequence of scans on the osmAG.

A grid filter (a hidden Markov model) on the :class:`Localizer`'s candidate
positions.  The belief over the candidates is carried from scan to scan:

1. **Motion** spreads it along the map.  A sparse kernel links each candidate
   to the candidates within :data:`STEP_M` that a straight line reaches
   without crossing a wall (passages open walls, so doors are crossed), and
   candidates of ``stairs`` and ``elevator`` areas to those of the same
   shaft one level up or down: the only way between levels.  Applying it
   ``m`` times diffuses the belief along the corridors and rooms; ``m``
   grows with the time since the last scan so that the spread's RMS is the
   distance a receiver moving at up to ``max_speed`` covers
   (uniform speeds give an RMS of ``max_speed * dt / sqrt(3)``), up to
   :data:`MAX_STEPS` applications.
2. **Recovery**: a share ``mix`` of the predicted belief is spread evenly
   over every candidate (a jump anywhere), so the next scan's own
   likelihood, that is its global single-scan posterior, comes through and a
   lost or kidnapped track comes back.  Beyond the longest diffusion the
   share grows towards an even spread: after a long gap the scan decides.
3. **Update**: the belief is multiplied by the scan's likelihood, tempered
   by :data:`TEMPER`: a scan's readings share shadowing with the previous
   scan's, so successive likelihoods are not independent evidence.

The fix is the localizer's fix of the belief (level by mass, posterior mean,
covariance).  :meth:`Tracker.smooth` runs the backward pass of the
forward-backward algorithm over the stored beliefs and gives every scan's
fix given all the scans.  Optional odometry (relative steps in its own frame)
shifts the belief by the step rotated into the map, and narrows the diffusion
to the odometry's drift.  The rotation is unknown: the filter keeps a belief
per heading (a few, evenly spaced, then refined) and weighs each by how well
it predicted the scans.

The transition is never a dense candidate-by-candidate matrix: one sparse
kernel with about ``pi * STEP_M**2 / grid**2`` entries a row.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields
from itertools import pairwise

import numpy as np
import numpy.typing as npt
import scipy.sparse as sp
import shapely
from scipy.spatial import cKDTree

from osmag_wifi_spec.defaults import ODOMETRY_DRIFT as DEFAULT_ODOMETRY_DRIFT
from osmag_wifi_spec.defaults import ODOMETRY_NOISE_M as DEFAULT_ODOMETRY_NOISE_M
from osmag_wifi_spec.defaults import TRACK_MAX_SPEED
from osmag_wifi_spec.errors import OsmAgParameterError
from osmag_wifi_spec.localization.localizer import Evidence, Fix, Localizer, Scan
from osmag_wifi_spec.model.osmag import VERTICAL_AREA_TYPES

FloatArray = npt.NDArray[np.float64]

#: Default top speed of the receiver (m/s): a brisk walk.
DEFAULT_MAX_SPEED = TRACK_MAX_SPEED

#: Reach of one application of the motion kernel (m).
STEP_M = 3.0
#: Most kernel applications per scan; longer gaps spread the rest evenly.
MAX_STEPS = 40
#: Share of the belief spread evenly over all candidates at each scan.
DEFAULT_MIX = 0.02
#: Power applied to each scan's likelihood by the filter and by the smoother: successive scans
#: share shadowing, so they are not independent evidence (chosen on simulated walks, bench_track.py).
TEMPER = 1.0
SMOOTH_TEMPER = 0.7
#: Correlation of the position errors of a walk's neighbouring scans located alone: they hear the same
#: APs through the same walls, so the map's AP position and model errors are in all of them.  Fusing n
#: scans of error variance s² and correlation rho leaves s² (rho + (1 - rho) / n), not s² / n
#: (measured on real and simulated walks: bench/study_track.py correlation).
SHARED_ERROR = 0.5
#: Without odometry the belief moves by this share of the velocity of the recent fixes before it
#: spreads (a damped constant-velocity prior; chosen on simulated walks of seeds 3-4, bench/study_track.py).
VELOCITY_GAIN = 0.5
#: The recent fixes: those of the last this many seconds on the latest fix's level.
VELOCITY_WINDOW_S = 20.0
#: The odometry's declared noise: its error per metre travelled (m/m, along the step) and per step
#: (m, on each axis).  Wheel odometry drifts by a few per cent; both are settable.
ODOMETRY_DRIFT = DEFAULT_ODOMETRY_DRIFT
ODOMETRY_NOISE_M = DEFAULT_ODOMETRY_NOISE_M
#: The odometry path must spread this far (RMS about its centre, m) before its heading is estimated.
MIN_HEADING_SPREAD_M = 3.0
#: Odometry headings the filter weighs, evenly spaced: each has its own belief, moved by the odometry turned
#: by it and weighed by how well it predicts the scans (chosen on simulated walks of seeds 3-4,
#: bench/study_track.py).  0 fits the heading to the scans' own fixes instead (:meth:`Tracker._learn_heading`).
HEADING_HYPOTHESES = 12
#: The scans on each side of a fix whose own sigmas make the shared part of its sigma_m.
FUSED_SCANS = 30
#: A heading carrying this share of the weight wins: the others are dropped and its bin is split in three.
HEADING_COLLAPSE = 0.99
#: Bins are split until narrower than this (rad); the last winner is then followed alone.
HEADING_FINEST = math.radians(2.0)
#: A heading whose weight falls below this is dropped (its belief is no longer moved).
HEADING_PRUNE = 1e-4
#: Cell offsets whose neighbour lookups a map keeps (160 kB each on the real map): steps repeat them.
NEAR_CACHE = 64


@dataclass(frozen=True)
class TrackFix(Fix):
    """A :class:`Fix` of one scan of a track, with the scan's time ``t`` (s)."""

    t: float = 0.0

    @classmethod
    def at(cls, fix: Fix, t: float, sigma_m: float | None = None) -> TrackFix:
        """``fix`` at time ``t``, its covariance scaled to ``sigma_m`` (default: as it is)."""
        values = {f.name: getattr(fix, f.name) for f in fields(Fix)}
        sigma_scale = 1.0 if sigma_m is None or fix.sigma_m <= 0 else sigma_m / fix.sigma_m
        k = sigma_scale * sigma_scale
        values["cov"] = tuple(tuple(v * k for v in row) for row in fix.cov)
        values["sigma_m"] = fix.sigma_m * sigma_scale
        return cls(**values, t=t)


@dataclass(frozen=True)
class Odometry:
    """A relative step since the previous scan, in the odometry's own frame (m)."""

    dx: float
    dy: float


class MotionModel:
    """The sparse motion kernel on a localizer's candidates (build once per map)."""

    def __init__(self, localizer: Localizer, step_m: float = STEP_M) -> None:
        xy, level = localizer.candidate_xy, localizer.candidate_level
        n = len(xy)
        self.step_m = step_m
        pairs = [_level_pairs(localizer, lv, step_m) for lv in np.unique(level)]
        pairs.append(_vertical_pairs(localizer, step_m))
        pairs.append(_passage_pairs(localizer, step_m))
        both = np.sort(np.vstack(pairs), axis=1)
        key = np.unique(both[:, 0] * n + both[:, 1])  # each pair once (a 1-D sort: much faster than axis=0)
        ij = np.column_stack([key // n, key % n])
        deg = np.bincount(ij.ravel(), minlength=n)
        # Metropolis weights: symmetric and rows summing to one, so the belief
        # has no drift towards well-linked candidates (doors, open floor).
        w = 1.0 / np.maximum(deg[ij[:, 0]], deg[ij[:, 1]])
        off = sp.coo_matrix((np.concatenate([w, w]), (np.concatenate([ij[:, 0], ij[:, 1]]),
                                                       np.concatenate([ij[:, 1], ij[:, 0]]))), shape=(n, n))
        stay = 1.0 - np.asarray(off.sum(axis=1)).ravel()
        #: P[i, j] = P(j | i), symmetric: forward and backward passes both multiply by it.
        self.p = sp.csr_matrix(off + sp.diags(stay), dtype=np.float32)
        self.pt = self.p
        self.n = n
        #: Mean squared displacement per application (m²), measured over MAX_STEPS from spread-out
        #: starts: rooms and corridors confine the spread below the kernel's own step.
        self.step_ms = _confined_step(self.p, xy)
        self._levels, self._level_index = np.unique(level, return_inverse=True)  # the localizer's order of levels
        self._level_log_mass = localizer.level_log_mass
        rows = [np.flatnonzero(self._level_index == k) for k in range(len(self._levels))]
        # Per level, contiguous: x, y and x² + y² of its candidates (a weighted spread is then two dot products).
        self._rows = [(r, np.ascontiguousarray(xy[r].T), np.sum(xy[r] ** 2, axis=1)) for r in rows]
        self._cell_var = localizer.grid_m ** 2 / 12.0

    def shape_tempered(self, loglik: FloatArray, temper: float) -> npt.NDArray[np.float32]:
        """The likelihood with its shape on each level to the power ``temper`` and each level's mass kept."""
        lm = self._level_log_mass(loglik)
        t = temper * loglik
        shift = (lm - self._level_log_mass(t))[self._level_index]
        out = t + shift
        res: npt.NDArray[np.float32] = np.exp(out - out.max()).astype(np.float32)
        return res

    def own_fix(self, loglik: FloatArray, fix_sigma_scale: float) -> tuple[float, float, float]:
        """x, y and sigma_m of a scan located alone: as :meth:`Localizer.fix_of` gives them, without its extras.

        The level of most mass, the mean and spread on it (a grid cell's own
        spread included), the spread times the localizer's ``fix_sigma_scale``.
        """
        post = np.exp(loglik - loglik.max())
        rows, xy, r2 = self._rows[int(np.argmax(np.bincount(self._level_index, weights=post,
                                                            minlength=len(self._levels))))]
        w = post[rows]
        w /= w.sum()
        x, y = float(xy[0] @ w), float(xy[1] @ w)
        var = max(float(r2 @ w) - x * x - y * y, 0.0) + 2.0 * self._cell_var
        return x, y, math.sqrt(var) * fix_sigma_scale

    def steps(self, rms_m: float) -> tuple[int, float]:
        """Kernel applications for a spread of RMS ``rms_m``, and the share left to spread evenly."""
        want = rms_m * rms_m / max(self.step_ms, 1e-9)  # a kernel without links spreads by mixing only
        m = int(min(round(want), MAX_STEPS))
        rest = 0.0 if want <= MAX_STEPS else 1.0 - MAX_STEPS / want
        return m, rest


@dataclass
class _Step:
    """One scan of the track: its time, evidence, and the motion that led to it."""

    t: float
    evidence: Evidence
    #: The scan's own fix's sigma_m (located alone; None without a reading of a map AP).
    single_sigma: float | None
    m: int
    jump: float
    shift: _Shift | None
    #: The odometry step (its own frame) when headings are weighed in the filter: each heading's shift is its turn.
    odometry: tuple[float, float] | None = None
    #: The motion's spread (m², its mean squared displacement) summed over the track up to this scan.
    spread_m2: float = 0.0


@dataclass
class _Heading:
    """One hypothesis of the odometry frame's rotation to the map, with its own belief."""

    angle: float
    belief: npt.NDArray[np.float32]
    log_weight: float
    #: Its angle (or its ancestor's) at each step of the track it moved, by step index: what the smoother replays.
    path: dict[int, float]


class Tracker:
    """Follow one receiver over scans in time order.  Call :meth:`update` per scan.

    Parameters
    ----------
    localizer
        The single-scan localizer whose candidates, likelihood and fixes the tracker uses.
    max_speed
        Top speed of the receiver (m/s).
    mix
        Share of the belief spread over all candidates at each scan (recovery).
    motion
        A motion model to share between trackers on the same localizer.
    velocity_gain
        Without odometry, the share of the recent fixes' velocity the belief moves by before it
        spreads (0: it only spreads).
    odometry_drift, odometry_noise_m
        The odometry's declared error: per metre travelled (along the step) and per step (m, on
        each axis).  The belief spreads by these after an odometry step.
    odometry_temper
        The power on each scan's likelihood once odometry moves the belief (the filter keeps
        every scan then; their errors are correlated).
    heading_hypotheses
        Odometry headings weighed in the filter, evenly spaced, once the odometry path spreads
        :data:`MIN_HEADING_SPREAD_M` (0: fit the heading to the scans' own fixes instead).
    """

    #: Whether the odometry's discount (``odometry_temper``) spares the level odds (a study turns it off).
    keep_level_odds = True
    #: Whether an odometry step moves the belief by whole cells, the remainder carried (a study turns it on).
    whole_cells = False
    #: Reweighting rounds of the heading's fit that weigh down fixes far off the path (a study sets them).
    robust_heading_rounds = 0
    #: Whether a revised heading spreads the belief by how far it misplaced the path (a study turns it on).
    respread_on_heading_change = False
    #: The weight at which one of the headings weighed in the filter wins, and the finest bin (rad; a study sets them).
    heading_collapse = HEADING_COLLAPSE
    heading_finest = HEADING_FINEST
    heading_prune = HEADING_PRUNE
    #: Whether two neighbouring headings that carry the weight together are refined together (a study turns it off).
    heading_pairs = True
    #: Whether a weighed heading's doubt within its bin spreads by the path since odometry began (it turns the
    #: whole path), rather than by each step alone (a study turns it on).
    heading_spread_by_path = False
    #: The odometry path's spread (RMS, m) before the headings are weighed; until then odometry moves nothing
    #: and the belief spreads as without it, so that a wrong start is left as fast (a study sets it).
    heading_bank_wait_m = MIN_HEADING_SPREAD_M

    def __init__(self, localizer: Localizer, *, max_speed: float = DEFAULT_MAX_SPEED, mix: float = DEFAULT_MIX,
                 temper: float = TEMPER, smooth_temper: float = SMOOTH_TEMPER, motion: MotionModel | None = None,
                 history: bool = True, velocity_gain: float = VELOCITY_GAIN,
                 odometry_drift: float = ODOMETRY_DRIFT, odometry_noise_m: float = ODOMETRY_NOISE_M,
                 odometry_temper: float = 1.0 - SHARED_ERROR, heading_hypotheses: int = HEADING_HYPOTHESES) -> None:
        if not (math.isfinite(max_speed) and max_speed > 0):
            raise OsmAgParameterError(f"max_speed {max_speed:g} m/s: give a positive speed", param="max_speed")
        if not 0.0 <= mix < 1.0:
            raise OsmAgParameterError(f"mix {mix:g}: give 0 to below 1", param="mix")
        if not 0.0 <= velocity_gain <= 1.0:
            raise OsmAgParameterError(f"velocity_gain {velocity_gain:g}: give 0 to 1", param="velocity_gain")
        for name, v in (("odometry_drift", odometry_drift), ("odometry_noise_m", odometry_noise_m)):
            if not (math.isfinite(v) and v >= 0):
                raise OsmAgParameterError(f"{name} {v:g}: give 0 or more", param=name)
        if not 0.0 < odometry_temper <= 1.0:
            raise OsmAgParameterError(f"odometry_temper {odometry_temper:g}: give above 0 to 1",
                                      param="odometry_temper")
        if not 0 <= heading_hypotheses <= 360:
            raise OsmAgParameterError(f"heading_hypotheses {heading_hypotheses}: give 0 to 360",
                                      param="heading_hypotheses")
        self.heading_hypotheses = int(heading_hypotheses)
        self.odometry_drift = odometry_drift
        self.odometry_temper = odometry_temper
        self.odometry_noise_m = odometry_noise_m
        self.localizer = localizer
        self.max_speed = max_speed
        self.mix = mix
        self.temper = temper
        self.smooth_temper = smooth_temper
        self.history = history
        self.velocity_gain = velocity_gain
        self._recent: list[tuple[float, float, float, int]] = []  # (t, x, y, level) of the recent fixes
        self._last_t: float | None = None
        self.motion = motion if motion is not None else MotionModel(localizer)
        self._steps: list[_Step] = []
        #: The last scans the belief fused (:data:`FUSED_SCANS`), for the shared part of sigma_m.
        self._fused: deque[_Step] = deque(maxlen=FUSED_SCANS)
        self._belief: npt.NDArray[np.float32] | None = None
        self._odo_path: list[tuple[float, float]] = []  # the odometry's positions, in its frame
        self._fix_path: list[tuple[float, float, float]] = []  # (x, y, weight) of the scans' own fixes
        self._odo_at_fix: list[tuple[float, float]] = []  # the odometry's position at each of those
        self._heading: float | None = None
        self._heading_var = 0.0  # the heading estimate's variance (rad²)
        self._carry = np.zeros(2)  # the part of the odometry's path not yet moved on the grid (m)
        self._owed = 0.0  # the odometry's drift not yet spread by the kernel (mean squared displacement, m²)
        self._odo_length = 0.0  # the odometry path's length so far (m)
        self._cells: _Cells | None = None
        self._bank: list[_Heading] | None = None  # the headings weighed in the filter, once odometry came
        self._bank_width = 2.0 * math.pi  # the width of each heading's bin (rad)

    @property
    def heading_offset(self) -> float | None:
        """The estimated rotation (rad) from the odometry frame to the map, once odometry was given.

        With headings weighed in the filter: the heading of most weight.
        """
        if self._bank:
            return max(self._bank, key=lambda h: h.log_weight).angle
        return self._heading

    @property
    def heading_weights(self) -> list[tuple[float, float]]:
        """The headings the filter weighs (rad) and their weights, largest first (empty before odometry)."""
        if not self._bank:
            return []
        return sorted(((h.angle, float(v)) for h, v in zip(self._bank, self._weights(), strict=True)),
                      key=lambda p: -p[1])

    def reset(self) -> None:
        """Forget the track: the next scan starts a new one."""
        self._steps.clear()
        self._fused.clear()
        self._belief = None
        self._last_t = None
        self._recent.clear()
        self._odo_path.clear()
        self._fix_path.clear()
        self._odo_at_fix.clear()
        self._heading = None
        self._heading_var = 0.0
        self._carry = np.zeros(2)
        self._owed = 0.0
        self._odo_length = 0.0
        self._bank = None
        self._bank_width = 2.0 * math.pi

    def update(self, scan: Scan, t: float, odometry: Odometry | None = None) -> TrackFix:
        """The fix of ``scan``, taken at ``t`` seconds, from this and the earlier scans only.

        Times must not go backwards.  A scan without a reading of a map AP
        moves the belief and gives the prediction as its fix.
        """
        loc = self.localizer
        ev = loc.evidence(scan)
        m, jump, shift = 0, 1.0, None
        weighed = False  # whether the headings weighed in the filter move the belief this step
        if self._last_t is not None:
            dt = t - self._last_t
            if dt < 0:
                raise OsmAgParameterError(f"scan time {t:g} s is before the previous {self._last_t:g} s", param="t")
            m, rest = self.motion.steps(self.spread_rms(dt))
            if odometry is not None and self.heading_hypotheses > 0 and self._bank is None:
                # The bank starts once the odometry path spreads heading_bank_wait_m (RMS); until then, as the fit.
                last = self._odo_path[-1] if self._odo_path else (0.0, 0.0)
                self._odo_path.append((last[0] + odometry.dx, last[1] + odometry.dy))
                path = np.array([(0.0, 0.0), *self._odo_path])
                spread = math.sqrt(float(np.mean(np.sum((path - path.mean(axis=0)) ** 2, axis=1))))
                if spread >= self.heading_bank_wait_m:
                    self._start_bank()
            if odometry is not None and self._bank is not None:
                weighed = True
                m, rest = self._odometry_steps(odometry)
            elif odometry is not None:
                shift = self._odometry_shift(odometry)
                if shift is not None:
                    m, rest = self._odometry_steps(odometry)
            elif (d := self.drift(dt)) is not None:
                shift = self._shift_by(d)
            jump = 1.0 - (1.0 - self.mix) * (1.0 - rest)
        own = self.motion.own_fix(ev.loglik, loc.model.fix_sigma_scale) if ev.observations else None
        # With odometry the belief keeps every scan (nothing diffuses it away), so each is discounted by
        # the share of its error the others have too: its shape on each level, not the level odds, which
        # the localizer already tempers (level_temperature) and which must add up to leave a wrong level.
        moved = weighed or (shift is not None and odometry is not None)
        power = min(self.temper, self.odometry_temper) if moved else self.temper
        spread_m2 = (self._fused[-1].spread_m2 if self._fused else 0.0) + m * self.motion.step_ms
        step = _Step(t, ev, None if own is None else own[2], m, jump, shift,
                     (odometry.dx, odometry.dy) if weighed and odometry is not None else None, spread_m2)
        keep = self.keep_level_odds and moved
        if self._bank is not None:
            self._belief = self._weigh_headings(step, power, keep, len(self._steps))
        else:
            self._belief = self._filter(self._belief, step, power, keep)
        self._last_t = t
        if self.history:
            self._steps.append(step)
        self._fused.append(step)
        fix = self._tracked(self.fix_of(ev, _log(self._belief)), step, power, self._fused)
        if odometry is not None and self.heading_hypotheses == 0:
            self._learn_heading(odometry, own)
        self._recent = [r for r in self._recent if t - r[0] <= VELOCITY_WINDOW_S and r[3] == fix.level]
        self._recent.append((t, fix.x, fix.y, fix.level))
        return fix

    def smooth(self) -> list[TrackFix]:
        """The fixes of every scan so far given all of them (forward-backward).

        The smoother discounts each scan more than the filter
        (:data:`SMOOTH_TEMPER`): with scans on both sides its prior does not
        lag behind the receiver, so trusting the neighbours more costs nothing.

        Raises
        ------
        OsmAgParameterError
            If the tracker keeps no history (``history=False``).
        """
        if not self.history:
            raise OsmAgParameterError("this tracker keeps no history to smooth", param="history")
        if not self._steps:
            return []
        # With headings weighed in the filter, each surviving heading's own history, mixed by its weight.
        lineages: list[tuple[float, dict[int, float]]] = [(1.0, {})]
        if self._bank:
            kept = [(float(w), h.path) for h, w in zip(self._bank, self._weights(), strict=True) if w > 1e-3]
            total = sum(w for w, _ in kept)
            lineages = [(w / total, path) for w, path in kept]
        mixed = self._smoothed(lineages[0][1])
        if len(lineages) > 1:
            mixed = [lineages[0][0] * p for p in mixed]
            for w, path in lineages[1:]:
                mixed = [a + w * p for a, p in zip(mixed, self._smoothed(path), strict=True)]
        w = FUSED_SCANS
        return [self._tracked(self.fix_of(st.evidence, _log(p)), st, self.smooth_temper,
                              self._steps[max(k - w, 0):k + w + 1])
                for k, (st, p) in enumerate(zip(self._steps, mixed, strict=True))]

    def _smoothed(self, path: dict[int, float]) -> list[npt.NDArray[np.float32]]:
        """Each step's posterior given all the scans, the odometry turned by ``path``'s heading at each step."""
        shifts = [st.shift if st.odometry is None or k not in path else self._turned(path[k], st.odometry)
                  for k, st in enumerate(self._steps)]
        filtered: list[npt.NDArray[np.float32]] = []
        belief: npt.NDArray[np.float32] | None = None
        for st, sh in zip(self._steps, shifts, strict=True):
            belief = self._filter(belief, st, self.smooth_temper, shift=sh)
            filtered.append(belief)
        beta = np.ones(self.motion.n, dtype=np.float32)
        out: list[npt.NDArray[np.float32]] = []
        for k in range(len(self._steps) - 1, -1, -1):
            st = self._steps[k]
            post = filtered[k] * beta
            post /= post.sum()
            out.append(post)
            if k == 0:
                break
            # beta_{k-1} = T_k (lik_k * beta_k); T_k shifts by the odometry, then diffuses, or jumps anywhere.
            v = _likelihood(st.evidence, self.smooth_temper) * beta
            back = v
            for _ in range(st.m):
                back = self.motion.p @ back
            if (sh := shifts[k]) is not None:
                back = sh.backward(back)
            beta = ((1.0 - st.jump) * back + st.jump * float(v.mean())).astype(np.float32)
            beta /= beta.max()
        out.reverse()
        return out

    def spread_rms(self, dt: float) -> float:
        """The RMS (m) the motion step spreads the belief by after ``dt`` seconds without odometry.

        Speeds uniform between 0 and ``max_speed``; a study of other spreads overrides it
        (bench/study_track.py).
        """
        return self.max_speed * dt / math.sqrt(3.0)

    def drift(self, dt: float) -> FloatArray | None:
        """Where (m, in the map) the belief moves in ``dt`` seconds before it spreads, without odometry.

        ``velocity_gain`` times the velocity of the recent fixes (:data:`VELOCITY_WINDOW_S`, the
        latest fix's level), at most ``max_speed``: without it a receiver that keeps going is always
        behind its prior, which only spreads.  None before two fixes.
        """
        if self.velocity_gain <= 0.0 or len(self._recent) < 2:
            return None
        (t0, x0, y0, _), (t1, x1, y1, _) = self._recent[0], self._recent[-1]
        if t1 <= t0:
            return None
        d = self.velocity_gain * dt / (t1 - t0) * np.array([x1 - x0, y1 - y0])
        return d * min(1.0, self.max_speed * dt / max(float(np.hypot(d[0], d[1])), 1e-9))

    def fix_of(self, evidence: Evidence, log_posterior: FloatArray) -> Fix:
        """The fix of a belief: the localizer's (level by mass, mean and covariance on that level)."""
        return self.localizer.fix_of(evidence, log_posterior)

    # -- steps ----------------------------------------------------------------------

    @staticmethod
    def _tracked(fix: Fix, step: _Step, temper: float, fused: Sequence[_Step]) -> TrackFix:
        """``fix`` of the belief with an honest ``sigma_m``: the shared part of the scans' errors kept.

        The belief is the product of the scans' likelihoods (each to the power ``temper``): its
        spread, times ``sqrt(temper)``, is that of the scans' inverse-variance weighted mean (the
        localizer's ``fix_sigma_scale`` is in both).  Their errors are correlated by
        :data:`SHARED_ERROR`, so the mean's variance is that share of the squared weighted mean of
        the scans' own sigmas plus the rest of the belief's.  A scan of ``fused`` (those around
        ``step``) weighs by its own variance plus the motion's spread between it and ``step``:
        the belief has forgotten scans the receiver has moved far from.  Without a scan of
        readings, the belief's spread stands for them.
        """
        own = np.array([f.single_sigma for f in fused if f.single_sigma is not None])
        if len(own):
            apart = np.abs(np.array([f.spread_m2 for f in fused if f.single_sigma is not None]) - step.spread_m2)
            weight = 1.0 / (own ** 2 / temper + apart)
            shared = float(weight @ own / weight.sum())
        else:
            shared = fix.sigma_m
        var = (1.0 - SHARED_ERROR) * temper * fix.sigma_m ** 2 + SHARED_ERROR * shared ** 2
        return TrackFix.at(fix, step.t, math.sqrt(var))

    def _filter(self, belief: npt.NDArray[np.float32] | None, step: _Step,
                temper: float, keep_levels: bool = False, shift: _Shift | None = None) -> npt.NDArray[np.float32]:
        """The belief after ``step``'s motion and scan; ``keep_levels`` tempers the shape on each level only.

        ``shift`` replaces the step's own (a heading's turn of the odometry).
        """
        return self._advance(belief, self._lik(step, temper, keep_levels), step,
                             step.shift if shift is None else shift)[0]

    def _lik(self, step: _Step, temper: float, keep_levels: bool) -> npt.NDArray[np.float32]:
        if keep_levels:
            return self.motion.shape_tempered(step.evidence.loglik, temper)
        return _likelihood(step.evidence, temper)

    def _advance(self, belief: npt.NDArray[np.float32] | None, lik: npt.NDArray[np.float32], step: _Step,
                 shift: _Shift | None) -> tuple[npt.NDArray[np.float32], float]:
        """The belief after the step's motion (by ``shift``) and its scan, and the log of its normaliser."""
        post = lik if belief is None else self._predict(belief, step.m, step.jump, shift) * lik
        total = float(post.sum())
        if total > 0 and math.isfinite(total):
            return (post / total).astype(np.float32), math.log(total)
        # A scan that contradicts the whole belief restarts from the scan alone.
        return (lik / lik.sum()).astype(np.float32), -math.inf

    def _start_bank(self) -> None:
        """The headings to weigh, evenly spaced, each starting from the belief so far."""
        k = self.heading_hypotheses
        assert self._belief is not None
        self._bank_width = 2.0 * math.pi / k
        self._bank = [_Heading(math.remainder(j * self._bank_width, 2.0 * math.pi), self._belief.copy(), 0.0, {})
                      for j in range(k)]
        self._heading_var = self._bank_width ** 2 / 12.0

    def _weights(self) -> FloatArray:
        assert self._bank is not None
        lw = np.array([h.log_weight for h in self._bank])
        if not math.isfinite(float(lw.max())):
            return np.full(len(lw), 1.0 / len(lw))
        w = np.exp(lw - lw.max())
        out: FloatArray = w / w.sum()
        return out

    def _weigh_headings(self, step: _Step, power: float, keep_levels: bool, index: int) -> npt.NDArray[np.float32]:
        """Move each heading's belief by its turn of the odometry, weigh it by how well it predicted the scan.

        A heading's weight is the product of its normalisers (the scans' likelihood under its
        prediction): the marginal likelihood of the scans given the heading.  The belief is the
        mixture.  A heading of weight below :attr:`heading_prune` is dropped.  When one heading, or
        two neighbouring ones, carry :attr:`heading_collapse` of the weight, the others are dropped
        and each of those bins is split in three (each part starting from its bin's belief and
        weight), until the bins would be narrower than :attr:`heading_finest`: then the heading of
        most weight is followed alone, at the cost of one belief.
        """
        assert self._bank is not None
        lik = self._lik(step, power, keep_levels)
        for h in self._bank:
            shift = step.shift if step.odometry is None else self._turned(h.angle, step.odometry)
            h.belief, log_z = self._advance(h.belief, lik, step, shift)
            h.log_weight += log_z
            if self.history and step.odometry is not None:
                h.path[index] = h.angle
        w = self._weights()
        if self.heading_prune > 0 and (w < self.heading_prune).any():
            self._bank = [h for h, v in zip(self._bank, w, strict=True) if v >= self.heading_prune]
            w = self._weights()
        order = np.argsort(-w)
        group = [int(order[0])]
        if self.heading_pairs and len(self._bank) > 1 and w[group[0]] < self.heading_collapse:
            # The weight may sit on two neighbouring bins (a heading near their edge): refine both.
            second = int(order[1])
            apart = abs(math.remainder(self._bank[second].angle - self._bank[group[0]].angle, 2.0 * math.pi))
            if apart < 1.5 * self._bank_width:
                group.append(second)
        if len(self._bank) > 1 and float(w[group].sum()) >= self.heading_collapse:
            best = self._bank[group[0]]
            if self._bank_width / 3.0 >= self.heading_finest:
                self._bank_width /= 3.0
                self._bank = [_Heading(math.remainder(h.angle + j * self._bank_width, 2.0 * math.pi), h.belief.copy(),
                                       h.log_weight, dict(h.path))
                              for h in (self._bank[g] for g in group) for j in (-1, 0, 1)]
            else:
                best.log_weight = 0.0
                self._bank = [best]
            self._heading_var = self._bank_width ** 2 / 12.0
            w = self._weights()
        if len(self._bank) == 1:
            return self._bank[0].belief
        mix = np.zeros(self.motion.n, dtype=np.float64)
        for h, v in zip(self._bank, w, strict=True):
            mix += v * h.belief
        return mix.astype(np.float32)

    def _turned(self, angle: float, odo: tuple[float, float]) -> _Shift:
        c, s = math.cos(angle), math.sin(angle)
        return self._shift_by(np.array([c * odo[0] - s * odo[1], s * odo[0] + c * odo[1]]))

    def _predict(self, belief: npt.NDArray[np.float32], m: int, jump: float,
                 shift: _Shift | None) -> npt.NDArray[np.float32]:
        b = belief if shift is None else shift.forward(belief)
        for _ in range(m):
            b = self.motion.pt @ b
        return ((1.0 - jump) * b + jump / len(b)).astype(np.float32)

    def _odometry_shift(self, odo: Odometry) -> _Shift | None:
        """Where each candidate's mass goes by the odometry step in the map, once the heading is known.

        Split bilinearly between the four cells around each target.  Whole
        cells with the remainder carried (:attr:`whole_cells`) keep the
        belief's shape exactly, but were worse on simulated walks: the split's
        slight blur (up to a quarter cell² a step) takes up part of the
        heading's error, which the declared spread does not.
        """
        if self._heading is None:
            return None
        c, s = math.cos(self._heading), math.sin(self._heading)
        d = np.array([c * odo.dx - s * odo.dy, s * odo.dx + c * odo.dy])
        if not self.whole_cells:
            return self._shift_by(d)
        if self._cells is None:
            self._cells = _Cells(self.localizer)
        g = self._cells.grid_m
        total = self._carry + d
        cells = np.round(total / g)
        self._carry = total - cells * g
        return _Shift.whole(self._cells, cells.astype(np.int64))

    def _odometry_steps(self, odo: Odometry) -> tuple[int, float]:
        """Kernel applications owed to the odometry's drift over this step.

        The declared drift and noise and the heading's uncertainty add up to a
        mean squared displacement; the kernel is applied once each time that
        reaches one application's (the rest is carried), so the belief spreads
        as the odometry's error grows and no faster.  Returns the applications
        and the share of the belief spread evenly (above :data:`MAX_STEPS`).
        """
        d2 = odo.dx * odo.dx + odo.dy * odo.dy
        turned = d2
        if self._bank is not None and self.heading_spread_by_path:
            # A heading off by a fixed angle misplaces the end of the path by that angle times its length.
            step = math.sqrt(d2)
            turned = (self._odo_length + step) ** 2 - self._odo_length ** 2
            self._odo_length += step
        self._owed += self.odometry_drift ** 2 * d2 + self._heading_var * turned + 2.0 * self.odometry_noise_m ** 2
        ms = max(self.motion.step_ms, 1e-9)
        m = int(min(self._owed // ms, MAX_STEPS))
        # Beyond the longest diffusion the rest goes to the even spread, as without odometry: owed, it would
        # pile up and spread every later step whatever its length.
        rest = 0.0 if self._owed <= MAX_STEPS * ms else 1.0 - MAX_STEPS * ms / self._owed
        self._owed = min(self._owed - m * ms, ms)
        return m, rest

    def _shift_by(self, d: FloatArray) -> _Shift:
        if self._cells is None:
            self._cells = _Cells(self.localizer)
        return _Shift.of(self._cells, d)

    def _learn_heading(self, odo: Odometry, fix: tuple[float, float, float] | None) -> None:
        """Estimate the odometry's rotation: its path against the scans' own fixes (weighted 2-D Procrustes).

        Whole paths, not single steps: a step is shorter than a fix's error,
        a path of several steps is not.  The scans' own fixes, not the
        tracked ones: those already follow the estimated heading, so a wrong
        first estimate would confirm itself.  Each fix weighs by its 1/sigma².
        """
        last = self._odo_path[-1] if self._odo_path else (0.0, 0.0)
        here = (last[0] + odo.dx, last[1] + odo.dy)
        self._odo_path.append(here)
        if fix is None:
            return
        self._fix_path.append((fix[0], fix[1], max(fix[2], 0.1)))
        self._odo_at_fix.append(here)
        fx = np.array(self._fix_path)
        sigma = fx[:, 2]
        w = 1.0 / sigma ** 2
        o_all = np.array(self._odo_at_fix)
        for k in range(1 + self.robust_heading_rounds):
            w = w / w.sum()
            o = o_all - w @ o_all
            f = fx[:, :2] - w @ fx[:, :2]
            if k == 0 and (len(o) < 3 or math.sqrt(float(w @ np.sum(o * o, axis=1))) < MIN_HEADING_SPREAD_M):
                return
            cross = float(w @ (o[:, 0] * f[:, 1] - o[:, 1] * f[:, 0]))
            dot = float(w @ (o[:, 0] * f[:, 0] + o[:, 1] * f[:, 1]))
            heading = math.atan2(cross, dot)
            c, s = math.cos(heading), math.sin(heading)
            res = f - o @ np.array([[c, s], [-s, c]])
            if k < self.robust_heading_rounds:
                # A fix far off the turned path by its own sigma (a wrong room or level) weighs less (Cauchy).
                w = 1.0 / sigma ** 2 / (1.0 + np.sum(res * res, axis=1) / (2.0 * sigma) ** 2)
        if self.respread_on_heading_change and self._heading is not None:
            # The belief's past was moved with the old heading: misplaced by the change times the path's spread.
            turn = math.remainder(heading - self._heading, 2.0 * math.pi)
            self._owed += turn * turn * float(w @ np.sum(o * o, axis=1))
        self._heading = heading
        # Its variance: the fixes' scatter about the turned path (per axis) over the path's spread.
        n_eff = 1.0 / float(np.sum(w * w))
        self._heading_var = float(w @ np.sum(res * res, axis=1)) / 2.0 / n_eff / float(w @ np.sum(o * o, axis=1))


class _Cells:
    """Candidate index by grid cell and level, for moving mass by a step without a search."""

    def __init__(self, localizer: Localizer) -> None:
        self.xy, self.grid_m = localizer.candidate_xy, localizer.grid_m
        ij = np.round(self.xy / self.grid_m).astype(np.int64)
        self.lo = ij.min(axis=0)
        ij -= self.lo
        self.levels, self.lv = np.unique(localizer.candidate_level, return_inverse=True)
        self.table = np.full((len(self.levels), *(ij.max(axis=0) + 1)), -1, dtype=np.int64)
        self.table[self.lv, ij[:, 0], ij[:, 1]] = np.arange(len(self.xy))
        self.ij = ij + self.lo
        # On the localizer's grid every candidate sits at the same place in its cell, so a step moves
        # each by the same cells and fractions, and each cell offset's neighbours can be kept.
        place = self.xy / self.grid_m - self.ij
        aligned = len(place) > 0 and bool(np.allclose(place, place[0], atol=1e-9))
        self.place: FloatArray | None = place[0] if aligned else None
        self._near: dict[tuple[int, int], npt.NDArray[np.int64]] = {}
        self._corner: dict[tuple[int, int], _Corner] = {}

    def at(self, i: npt.NDArray[np.int64], j: npt.NDArray[np.int64]) -> npt.NDArray[np.int64]:
        """The candidate in cell (i, j) (grid units) on each candidate's own level, or -1."""
        i, j = i - self.lo[0], j - self.lo[1]
        ok = (i >= 0) & (j >= 0) & (i < self.table.shape[1]) & (j < self.table.shape[2])
        out = np.full(len(i), -1, dtype=np.int64)
        out[ok] = self.table[self.lv[ok], i[ok], j[ok]]
        return out

    def near(self, di: int, dj: int) -> npt.NDArray[np.int64]:
        """Each candidate's neighbour ``(di, dj)`` cells away on its level, or -1 (kept for the last offsets)."""
        hit = self._near.get((di, dj))
        if hit is None:
            if len(self._near) >= NEAR_CACHE:
                self._near.pop(next(iter(self._near)))
            hit = self._near[(di, dj)] = self.at(self.ij[:, 0] + di, self.ij[:, 1] + dj)
        return hit

    def corner(self, di: int, dj: int) -> _Corner:
        """The candidates with a neighbour ``(di, dj)`` cells away, those neighbours, and 1 or 0 per candidate.

        With the move from each candidate to that neighbour as a sparse matrix (target by source).
        """
        hit = self._corner.get((di, dj))
        if hit is None:
            if len(self._corner) >= NEAR_CACHE:
                self._corner.pop(next(iter(self._corner)))
            idx = self.near(di, dj)
            ok = np.flatnonzero(idx >= 0)
            n = len(idx)
            move = sp.csr_matrix((np.ones(len(ok), dtype=np.float32), (idx[ok], ok)), shape=(n, n))
            hit = self._corner[(di, dj)] = (ok, idx[ok], (idx >= 0).astype(np.float64), move)
        return hit


#: One corner of a bilinear step on an aligned grid: sources, targets, 1 or 0 per candidate, and the move as a matrix.
_Corner = tuple[npt.NDArray[np.int64], npt.NDArray[np.int64], FloatArray, sp.csr_matrix]


@dataclass(frozen=True)
class _Shift:
    """Each candidate's mass moved by a step: split between the grid cells around its target (bilinear).

    Rounding to the nearest candidate instead would lose up to half a cell
    every step, always the same way.  Held as parts ``(source, target,
    weight)``: candidate ``source[i]`` sends ``scale * weight[i]`` of its mass
    to ``target[i]``.  On an aligned grid each part is one corner of the
    cell, with a scalar weight, and its index arrays are kept per cell offset,
    so building a step costs a few vector operations.
    """

    parts: tuple[tuple[npt.NDArray[np.int64], npt.NDArray[np.int64], float | FloatArray], ...]
    #: Per source: one over the weight of its corners on the map (1 where none is: that mass stays).
    scale: FloatArray | None = None
    #: The aligned grid's corners as (weight, matrix), for a faster forward step; the stuck mass is the last part.
    moves: tuple[tuple[float, sp.csr_matrix], ...] = ()

    @classmethod
    def of(cls, cells: _Cells, d: FloatArray) -> _Shift:
        if cells.place is not None:
            return cls._aligned(cells, d, cells.place)
        p = (cells.xy + d) / cells.grid_m
        f = np.floor(p)
        u = p - f
        src, dst, wts = [], [], []
        for dx, dy in ((0, 0), (1, 0), (0, 1), (1, 1)):
            w = (u[:, 0] if dx else 1 - u[:, 0]) * (u[:, 1] if dy else 1 - u[:, 1])
            idx = cells.at(f[:, 0].astype(np.int64) + dx, f[:, 1].astype(np.int64) + dy)
            ok = (idx >= 0) & (w > 0)
            src.append(np.flatnonzero(ok))
            dst.append(idx[ok])
            wts.append(w[ok])
        source, target, weight = np.concatenate(src), np.concatenate(dst), np.concatenate(wts)
        xy = cells.xy
        total = np.bincount(source, weights=weight, minlength=len(xy))
        # Mass whose target is off the map stays where it is (a wall stops the robot).
        stuck = np.flatnonzero(total == 0)
        source = np.concatenate([source, stuck])
        target = np.concatenate([target, stuck])
        weight = np.concatenate([weight / np.maximum(total[source[:len(weight)]], 1e-12), np.ones(len(stuck))])
        return cls(((source, target, weight),))

    @classmethod
    def _aligned(cls, cells: _Cells, d: FloatArray, place: FloatArray) -> _Shift:
        """:meth:`of` where every candidate sits at ``place`` in its cell: four weights, four kept lookups."""
        p = place + d / cells.grid_m
        f = np.floor(p)
        ux, uy = (float(v) for v in p - f)
        fi, fj = int(f[0]), int(f[1])
        total = np.zeros(len(cells.xy))
        parts: list[tuple[npt.NDArray[np.int64], npt.NDArray[np.int64], float | FloatArray]] = []
        moves = []
        for dx, dy in ((0, 0), (1, 0), (0, 1), (1, 1)):
            w = (ux if dx else 1.0 - ux) * (uy if dy else 1.0 - uy)
            if not w > 0:
                continue
            ok, target, on, move = cells.corner(fi + dx, fj + dy)
            total += w * on
            parts.append((ok, target, w))
            moves.append((w, move))
        # Mass whose target is off the map stays where it is (a wall stops the robot).
        stuck = np.flatnonzero(total == 0)
        total[stuck] = 1.0
        parts.append((stuck, stuck, 1.0))
        return cls(tuple(parts), (1.0 / total).astype(np.float32), tuple(moves))

    @classmethod
    def whole(cls, cells: _Cells, step: npt.NDArray[np.int64]) -> _Shift:
        """Each candidate's mass moved by ``step`` whole cells; where that is off the map it stays."""
        ij = np.round(cells.xy / cells.grid_m).astype(np.int64)
        target = cells.at(ij[:, 0] + step[0], ij[:, 1] + step[1])
        source = np.arange(len(target))
        target = np.where(target >= 0, target, source)
        return cls(((source, target, 1.0),))

    def forward(self, b: npt.NDArray[np.float32]) -> npt.NDArray[np.float32]:
        v = b if self.scale is None else b * self.scale
        if self.moves:
            moved: npt.NDArray[np.float32] = np.zeros(len(b), dtype=np.float32)
            for w, move in self.moves:
                moved += np.float32(w) * (move @ v)
            stuck = self.parts[-1][0]
            moved[stuck] += v[stuck]
            return moved
        out = np.zeros(len(b))
        for source, target, weight in self.parts:
            out += np.bincount(target, weights=v[source] * weight, minlength=len(b))
        return out.astype(np.float32)

    def backward(self, v: npt.NDArray[np.float32]) -> npt.NDArray[np.float32]:
        out = np.zeros(len(v))
        for source, target, weight in self.parts:
            out += np.bincount(source, weights=v[target] * weight, minlength=len(v))
        if self.scale is not None:
            out *= self.scale
        return out.astype(np.float32)


def _confined_step(p: sp.csr_matrix, xy: FloatArray, probes: int = 64) -> float:
    """Mean squared displacement per kernel application after :data:`MAX_STEPS` applications."""
    n = len(xy)
    start = np.linspace(0, n - 1, min(probes, n)).astype(np.int64)
    b = np.zeros((n, len(start)), dtype=np.float32)
    b[start, np.arange(len(start))] = 1.0
    for _ in range(MAX_STEPS):
        b = p @ b
    d2 = ((xy[:, None, :] - xy[start][None, :, :]) ** 2).sum(axis=2)
    return float(np.mean((b * d2).sum(axis=0))) / MAX_STEPS


def _likelihood(ev: Evidence, temper: float) -> npt.NDArray[np.float32]:
    out: npt.NDArray[np.float32] = np.exp(temper * (ev.loglik - ev.loglik.max())).astype(np.float32)
    return out


def _log(p: npt.NDArray[np.float32]) -> FloatArray:
    with np.errstate(divide="ignore"):
        return np.log(p.astype(np.float64))


def _level_pairs(localizer: Localizer, level: int, step_m: float) -> npt.NDArray[np.int64]:
    """Candidate pairs of one level within ``step_m`` whose straight line crosses no wall."""
    idx = np.flatnonzero(localizer.candidate_level == level)
    xy = localizer.candidate_xy[idx]
    pairs = cKDTree(xy).query_pairs(step_m + 1e-9, output_type="ndarray")
    if len(pairs) == 0:
        return np.zeros((0, 2), dtype=np.int64)
    lw = localizer.walls.levels.get(int(level))
    if lw is not None and len(lw.segments):
        lines = shapely.linestrings(np.stack([xy[pairs[:, 0]], xy[pairs[:, 1]]], axis=1))
        hit = lw.tree.query(lines, predicate="intersects")[0]
        keep = np.ones(len(pairs), dtype=bool)
        keep[hit] = False
        pairs = pairs[keep]
    out: npt.NDArray[np.int64] = idx[pairs]
    return out


def _passage_pairs(localizer: Localizer, step_m: float) -> npt.NDArray[np.int64]:
    """Pairs of candidates near each passage, on its levels: a door links the two sides it joins.

    Grid lines through a door narrower than the grid often clip its jambs,
    so each passage links the candidates within ``step_m`` of its middle.
    """
    xy, level = localizer.candidate_xy, localizer.candidate_level
    tree = cKDTree(xy)
    out = [np.zeros((0, 2), dtype=np.int64)]
    for p in localizer.map.passages:
        if len(p.xy) != 2 or not np.isfinite(p.xy).all():
            continue
        levels = {a.level for a in (p.from_area, p.to_area) if a is not None and a.level is not None}
        if p.level is not None:
            levels.add(p.level)
        mid = p.xy.mean(axis=0)
        reach = max(step_m, float(np.hypot(*(p.xy[1] - p.xy[0]))) / 2.0)
        near = np.asarray(tree.query_ball_point(mid, reach), dtype=np.int64)
        near = near[np.isin(level[near], list(levels))]
        if len(near) > 1:
            i, j = np.triu_indices(len(near), 1)
            out.append(np.column_stack([near[i], near[j]]))
    return np.vstack(out)


def _vertical_pairs(localizer: Localizer, step_m: float) -> npt.NDArray[np.int64]:
    """Pairs of candidates in stairs or elevator areas on adjacent levels, within ``step_m`` in plan."""
    xy, level = localizer.candidate_xy, localizer.candidate_level
    vertical = np.zeros(len(xy), dtype=bool)
    levels = sorted(int(v) for v in np.unique(level))
    for lv in levels:
        polys = [a.valid_polygon for a in localizer.map.areas_on(lv)
                 if a.area_type in VERTICAL_AREA_TYPES and a.valid_polygon is not None]
        if polys:
            sel = level == lv
            shaft = shapely.union_all(polys)
            vertical[sel] = shapely.contains_xy(shaft, xy[sel, 0], xy[sel, 1])
    out = [np.zeros((0, 2), dtype=np.int64)]
    for lo, hi in pairwise(levels):
        a = np.flatnonzero(vertical & (level == lo))
        b = np.flatnonzero(vertical & (level == hi))
        if len(a) == 0 or len(b) == 0:
            continue
        near = cKDTree(xy[a]).query_ball_tree(cKDTree(xy[b]), step_m + 1e-9)
        ij = [(int(a[i]), int(b[j])) for i, js in enumerate(near) for j in js]
        if ij:
            out.append(np.array(ij, dtype=np.int64))
    return np.vstack(out)


@dataclass(frozen=True)
class TimedScans:
    """Scans in time order, one per time: what :func:`track_scans` needs, and what it did to get there."""

    time_ns: npt.NDArray[np.int64]
    scans: tuple[Scan, ...]
    #: Whether the input was out of time order (so it was sorted), and how many scans shared a time (merged).
    reordered: bool
    merged: int

    @classmethod
    def of(cls, time_ns: npt.ArrayLike, scans: Sequence[Scan]) -> TimedScans:
        """Sort by time (stable) and merge scans of the same time into one scan of several samples."""
        t = np.asarray(time_ns, dtype=np.int64)
        order = np.argsort(t, kind="stable")
        in_order = bool(np.all(np.diff(t) >= 0))
        times: list[int] = []
        out: list[Scan] = []
        for i in order:
            if times and times[-1] == int(t[i]):
                out[-1] = Scan(out[-1].samples + scans[int(i)].samples)
            else:
                times.append(int(t[i]))
                out.append(scans[int(i)])
        return cls(np.array(times, dtype=np.int64), tuple(out), not in_order, len(t) - len(times))


@dataclass(frozen=True)
class OdometryTrack:
    """Odometry positions in their own frame (m) at Unix times (ns), sorted by time."""

    time_ns: npt.NDArray[np.int64]
    xy: FloatArray

    def at(self, t_ns: npt.NDArray[np.int64]) -> FloatArray:
        """Positions at the times, linearly interpolated (clamped at the ends)."""
        t = (self.time_ns - self.time_ns[0]).astype(np.float64)
        q = (t_ns - self.time_ns[0]).astype(np.float64)
        return np.column_stack([np.interp(q, t, self.xy[:, 0]), np.interp(q, t, self.xy[:, 1])])

    def check_overlap(self, t_ns: npt.NDArray[np.int64]) -> None:
        """Refuse odometry that does not overlap the scans in time (it names both spans).

        Raises
        ------
        OsmAgParameterError
            With ``param`` "odometry".
        """
        lo, hi = int(self.time_ns[0]), int(self.time_ns[-1])
        if len(t_ns) and (int(t_ns[-1]) < lo or int(t_ns[0]) > hi):
            raise OsmAgParameterError(
                f"the odometry ({_span(lo, hi)}) does not overlap the scans ({_span(int(t_ns[0]), int(t_ns[-1]))})",
                param="odometry")


def _span(lo_ns: int, hi_ns: int) -> str:
    return f"{lo_ns / 1e9:.3f} to {hi_ns / 1e9:.3f} s Unix time"


@dataclass(frozen=True)
class Track:
    """The fixes of one run of scans without a gap longer than the limit."""

    time_ns: npt.NDArray[np.int64]
    fixes: tuple[TrackFix, ...]
    #: Scans that heard no AP of the map (their fixes are predictions).
    blind: int


def track_scans(
    localizer: Localizer, scans: TimedScans, *, max_gap_s: float, max_speed: float = DEFAULT_MAX_SPEED,
    smooth: bool = False, odometry: OdometryTrack | None = None, odometry_drift: float = ODOMETRY_DRIFT,
    odometry_noise_m: float = ODOMETRY_NOISE_M, progress: Callable[[], None] | None = None,
) -> list[Track]:
    """Track time-ordered scans: a new track after each gap longer than ``max_gap_s``.

    ``odometry`` gives each scan the odometry step since the previous scan
    (steps outside the odometry's time span are left out); ``odometry_drift``
    and ``odometry_noise_m`` are its declared error (see :class:`Tracker`).  ``progress`` is
    called once per scan.
    """
    t = scans.time_ns
    if odometry is not None:
        odometry.check_overlap(t)
    starts = np.concatenate(([0], np.flatnonzero(np.diff(t) > max_gap_s * 1e9) + 1, [len(t)]))
    motion = MotionModel(localizer)
    odo_xy = odometry.at(t) if odometry is not None else None
    covered = ((t >= odometry.time_ns[0]) & (t <= odometry.time_ns[-1])) if odometry is not None else None
    out = []
    for a, b in pairwise(starts.tolist()):
        tracker = Tracker(localizer, max_speed=max_speed, motion=motion, history=smooth,
                          odometry_drift=odometry_drift, odometry_noise_m=odometry_noise_m)
        fixes, blind = [], 0
        for i in range(a, b):
            step = None
            if odo_xy is not None and covered is not None and i > a and covered[i] and covered[i - 1]:
                step = Odometry(*(float(v) for v in odo_xy[i] - odo_xy[i - 1]))
            scan = scans.scans[i]
            fixes.append(tracker.update(scan, (int(t[i]) - int(t[a])) / 1e9, step))
            blind += not fixes[-1].aps_used
            if progress is not None:
                progress()
        if smooth:
            fixes = tracker.smooth()
        out.append(Track(t[a:b], tuple(fixes), blind))
    return out
