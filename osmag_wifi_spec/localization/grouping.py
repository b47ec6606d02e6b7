"""Which BSSIDs belong to which access point.

Rules, checked on the ShanghaiTech survey:

* **Virtual interfaces of one radio share all but the last hex digit** of the
  BSSID (the *radio prefix*): ``5c:c0:a0:c0:15:10`` .. ``15:15`` are one radio.
  Their readings in one scan differ by about 1 dB (mean standard deviation
  0.9-1.4 dB over 865 groups in FingerprintedAreas.osm).
* **The other radio of the same AP sits at the radio prefix one below**: the
  5 GHz (channels 36-64) radio ``a0:44:5c:9b:e1:c*`` has its 5.8 GHz and
  2.4 GHz radio at ``a0:44:5c:9b:e1:b*``.  In the same scans the pair reads
  5.4 dB apart (median over 174 co-heard pairs, standard deviation 4.5 dB),
  and their RSSI profiles correlate (0.86-0.97 for the pairs heard together
  most).  Neighbouring prefixes are therefore merged into one AP only when
  their profiles agree: heard together in at least :data:`MIN_COMMON` scans,
  with a correlation of at least :data:`MIN_CORRELATION`.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable, Sequence

import numpy as np

from osmag_wifi_spec.model.wifi import AccessPoint, Fingerprint

#: Neighbouring radio prefixes are one AP only when heard together this often...
MIN_COMMON = 5
#: ...and their RSSI across those scans correlates at least this much.
MIN_CORRELATION = 0.7


def radio_prefix(bssid: str) -> str:
    """All but the last hex digit of a BSSID: what the virtual interfaces of one radio share.

    Examples
    --------
    >>> radio_prefix("5C:C0:A0:C0:15:12")
    '5c:c0:a0:c0:15:1'
    """
    return bssid.lower()[:-1]


def _prefix_int(prefix: str) -> int:
    return int(prefix.replace(":", ""), 16)


class APIndex:
    """Look up the access point a BSSID belongs to (exact, or by its radio prefix)."""

    def __init__(self, aps: Sequence[AccessPoint]) -> None:
        self.exact: dict[str, int] = {}
        radios: dict[str, set[int]] = defaultdict(set)
        for i, ap in enumerate(aps):
            for b in ap.all_bssids():
                self.exact.setdefault(b, i)
                radios[radio_prefix(b)].add(i)
        # A prefix shared by two AP nodes says nothing about which one a new BSSID is.
        self.radio = {p: next(iter(s)) for p, s in radios.items() if len(s) == 1}

    def lookup(self, bssid: str) -> int | None:
        """Index of the AP ``bssid`` belongs to, or None."""
        b = bssid.lower()
        hit = self.exact.get(b)
        return hit if hit is not None else self.radio.get(b[:-1])


def radio_profiles(fingerprints: Sequence[Fingerprint]) -> dict[str, dict[int, float]]:
    """Radio prefix -> {fingerprint index: strongest reading of that radio there}."""
    out: dict[str, dict[int, float]] = defaultdict(dict)
    for j, fp in enumerate(fingerprints):
        for b, r in zip(fp.bssids, fp.rssi.tolist(), strict=True):
            p = b[:-1]
            if r > out[p].get(j, -np.inf):
                out[p][j] = r
    return dict(out)


def group_radios(profiles: dict[str, dict[int, float]], known: Iterable[str] = ()) -> list[list[str]]:
    """Group radio prefixes into access points (see the module docstring).

    ``known`` prefixes (of APs given by the user) are left out.
    """
    skip = set(known)
    prefixes = sorted(p for p in profiles if p not in skip)
    by_int = {_prefix_int(p): p for p in prefixes}
    parent = {p: p for p in prefixes}

    def find(p: str) -> str:
        while parent[p] != p:
            parent[p] = parent[parent[p]]
            p = parent[p]
        return p

    for p in prefixes:
        q = by_int.get(_prefix_int(p) - 1)
        if q is None or not _co_located(profiles[p], profiles[q]):
            continue
        parent[find(p)] = find(q)
    groups: dict[str, list[str]] = defaultdict(list)
    for p in prefixes:
        groups[find(p)].append(p)
    return [sorted(g) for g in groups.values()]


def _co_located(a: dict[int, float], b: dict[int, float]) -> bool:
    common = sorted(a.keys() & b.keys())
    if len(common) < MIN_COMMON:
        return False
    x = np.array([a[k] for k in common])
    y = np.array([b[k] for k in common])
    if x.std() == 0 or y.std() == 0:
        return False
    return float(np.corrcoef(x, y)[0, 1]) >= MIN_CORRELATION
