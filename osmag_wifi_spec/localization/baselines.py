"""Simple localizers to compare against: they share the AP map and its BSSID matching."""

from __future__ import annotations

import numpy as np

from osmag_wifi_spec.localization.localizer import Fix, Localizer, NoFixError, Scan


class CentroidLocator:
    """Power-weighted centroid of the strongest access points heard.

    The position is the mean of the ``top`` strongest APs' positions,
    weighted by received power (mW), and the level is the strongest AP's.
    It ignores walls, floors and the path-loss model.
    """

    def __init__(self, localizer: Localizer, top: int = 3) -> None:
        self.localizer = localizer
        self.top = top

    def locate(self, scan: Scan) -> Fix:
        """Locate one scan (see the class docstring)."""
        loc = self.localizer
        obs, unknown, dropped = loc._observations(scan)
        per_ap: dict[int, float] = {}
        for o in obs:
            per_ap[o.ap] = max(per_ap.get(o.ap, -np.inf), o.rssi)
        if not per_ap:
            raise NoFixError("none of the BSSIDs heard is an access point of the map")
        best = sorted(per_ap.items(), key=lambda kv: -kv[1])[: self.top]
        idx = np.array([i for i, _ in best])
        w = 10.0 ** (np.array([r for _, r in best]) / 10.0)
        xy = (loc._ap_xy[idx] * w[:, None]).sum(axis=0) / w.sum()
        spread = float(np.sqrt(((loc._ap_xy[idx] - xy) ** 2).sum(axis=1) @ w / w.sum()))
        lat, lon = loc.frame.to_latlon(xy[0], xy[1])
        level = int(loc._ap_level[idx[0]])
        return Fix(
            x=float(xy[0]), y=float(xy[1]), lat=float(lat), lon=float(lon), level=level, level_probability=1.0,
            cov=((spread**2 / 2, 0.0), (0.0, spread**2 / 2)), sigma_m=spread,
            aps_used=tuple(loc.aps[i].id for i in idx), residual_db=float("nan"),
            unknown_bssids=unknown, dropped_readings=dropped, model_source="none",
        )
