"""What ``fit-model`` prints about a self-calibration: the model, the APs placed, and how the fit went."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from osmag_wifi_spec.localization.aps import APEstimate
from osmag_wifi_spec.localization.fitting import TX_BOUND_DB, BandFit
from osmag_wifi_spec.localization.selfcal import SelfCalibration
from osmag_wifi_spec.model.frame import LocalFrame
from osmag_wifi_spec.words import plural


def _r(v: float, digits: int = 3) -> float | None:
    return None if not math.isfinite(v) else round(float(v), digits)


def _name(e: APEstimate) -> str:
    """An AP by its first BSSID (the survey names APs by nothing else)."""
    return min(e.group.all)


def report_json(r: SelfCalibration, frame: LocalFrame) -> dict[str, object]:
    """The self-calibration as ``fit-model --format json`` prints it (beside survey, output and stored)."""
    n_known = len(r.anchors)
    lat, lon = frame.to_latlon([e.x for e in r.estimates], [e.y for e in r.estimates])
    aps = [{"bssid": _name(e), "bssids": len(e.group.all), "lat": round(float(la), 8), "lon": round(float(lo), 8),
            "level": e.level, "sigma_m": _r(e.sigma_m, 2), "fingerprints": e.fingerprints,
            "tx_offset_db": _r(float(r.tx_offset[n_known + k]), 2), "tx_se_db": _r(float(r.tx_se[n_known + k]), 2)}
           for k, (e, la, lo) in enumerate(zip(r.estimates, lat.tolist(), lon.tolist(), strict=True))]
    return {
        "links": r.links, "los_links": r.los_links, "walled_links": r.walled_links, "floor_links": r.floor_links,
        "censored_links": r.censored_links,
        "joint": {band: b.to_json() for band, b in sorted(r.bands.items())},
        "self_calibration": {
            "aps_placed": len(r.estimates), "aps_known": n_known, "median_sigma_m": _r(r.median_sigma_m, 2),
            "tx_offset_sd_db": _r(float(np.std(r.tx_offset)) if len(r.tx_offset) else math.nan, 2),
            "rounds": len(r.rounds), "converged": r.converged, "loss": _r(r.loss, 5),
            "newton_iterations": r.iterations, "starts": list(r.starts),
            "disagreeing_starts": [{"n": n, "RSSI0_5G": _r(rssi0, 2), "loss": _r(loss, 5)}
                                   for n, rssi0, loss in r.disagreeing_starts],
            "one_sided": sorted(_name(e) for e in r.one_sided),
            "tx_offset_at_bound": sorted(_name(e) for e in r.offsets_at_bound),
            "wall_kinds": [t.to_json() for t in r.wall_kinds],
            "contradicting_known_aps": [{"node": c.anchor.id, "distance_m": _r(c.distance_m, 2), "level": c.level,
                                         "sigma_m": _r(c.sigma_m, 2)} for c in r.contradictions],
            "aps": aps,
        },
    }


def report_lines(survey: Path, output: Path, r: SelfCalibration) -> list[str]:
    """The self-calibration as text."""
    lines = [f"{survey}: {plural(len(r.estimates), 'AP', grouped=False)} placed from the survey alone"
             + (f", {len(r.anchors)} known held fixed" if r.anchors else "")
             + (f" (median 1-sigma {r.median_sigma_m:.1f} m)" if r.estimates else "")
             + f"; {r.links:,} links heard "
             f"({r.los_links:,} line of sight, {r.walled_links:,} through walls, {r.floor_links:,} between levels), "
             f"{r.censored_links:,} not heard",
             "  band  links  RSSI0 (dBm)     n              wall (dB)      floor (dB)     sigma (dB)"]
    for band, b in sorted(r.bands.items()):
        lines.append(f"  {band:<4} {b.links:>6}  {_pm(b, 'RSSI0', b.rssi0, 2):<15} {_pm(b, 'n', b.n, 3):<14} "
                     f"{_pm(b, 'wall_loss', b.wall_loss, 2):<14} {_pm(b, 'floor_loss', b.floor_loss, 2):<14} "
                     f"{b.sigma:.2f}")
    lines += [f"  {t.describe(r.bands)}" for t in r.wall_kinds]
    if len(r.tx_offset):
        known_se = r.tx_se[np.isfinite(r.tx_se)]  # all NaN where the curvature could not be inverted
        se = f", median standard error {np.median(known_se):.1f} dB" if len(known_se) else ""
        lines.append(f"  transmit offsets: spread {np.std(r.tx_offset):.1f} dB over {len(r.tx_offset)} APs "
                     f"(zero mean: RSSI0 is the mean AP's){se}")
    lines.append(f"  convergence: {plural(len(r.rounds), 'round', grouped=False)} from the start with n = "
                 f"{r.rounds[0].start:g} (of {', '.join(f'{s:g}' for s in r.starts)}), "
                 + ("settled" if r.converged else "not settled: the best round is kept")
                 + f"; final loss {r.loss:.4f} per link heard")
    for n, rssi0, loss in r.disagreeing_starts:
        lines.append(f"  the start with n = {n:g} disagreed: 5 GHz RSSI0 {rssi0:.1f} dBm, loss {loss:.4f} per "
                     "link heard (worse, left)")
    if r.one_sided:
        lines.append(f"  heard from one side only, so their distance is less sure: "
                     f"{plural(len(r.one_sided), 'AP', grouped=False)} ({', '.join(sorted(map(_name, r.one_sided)))})")
    pinned = [f"{', '.join(b.at_bound)} ({band})" for band, b in sorted(r.bands.items()) if b.at_bound]
    pinned += [f"the transmit offset of {_name(e)} (±{TX_BOUND_DB:g} dB)" for e in r.offsets_at_bound]
    if pinned:
        lines.append(f"  note: {'; '.join(pinned)} stopped at the fit's bounds, so the survey does not determine "
                     "them: check the survey's positions and levels")
    lines.append(f"  stored the self-calibrated model on the root node of {output}; localize-aps places the APs "
                 "with it")
    return lines


def _pm(b: BandFit, name: str, value: float, digits: int) -> str:
    err = b.se.get(name, math.nan)
    text = "-" if not math.isfinite(value) else f"{value:.{digits}f}"
    return text + (f" ± {err:.{digits}f}" if math.isfinite(err) and math.isfinite(value) else "")
