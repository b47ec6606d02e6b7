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
from collections.abc import Mapping, Sequence

import numpy as np
import numpy.typing as npt

from osmag_wifi_spec.localization.readings import SurveyReadings
from osmag_wifi_spec.model.wifi import AccessPoint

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
    """Look up the access point a BSSID belongs to (exact, or by its radio prefix).

    ``extra_radios`` maps further radio prefixes to AP indices, such as the
    other radio of an AP found by :func:`sibling_radios`.
    """

    def __init__(self, aps: Sequence[AccessPoint], extra_radios: Mapping[str, int] | None = None) -> None:
        self.exact: dict[str, int] = {}
        radios: dict[str, set[int]] = defaultdict(set)
        for i, ap in enumerate(aps):
            for b in ap.all_bssids():
                self.exact.setdefault(b, i)
                radios[radio_prefix(b)].add(i)
        for prefix, i in (extra_radios or {}).items():
            radios[prefix].add(i)
        # A prefix shared by two AP nodes says nothing about which one a new BSSID is.
        self.radio = {p: next(iter(s)) for p, s in radios.items() if len(s) == 1}

    def lookup(self, bssid: str) -> int | None:
        """Index of the AP ``bssid`` belongs to, or None."""
        b = bssid.lower()
        hit = self.exact.get(b)
        return hit if hit is not None else self.radio.get(b[:-1])


def radio_profiles(readings: SurveyReadings) -> dict[str, dict[int, float]]:
    """Radio prefix -> {fingerprint index: strongest reading of that radio there}."""
    prefixes, radio = radio_codes(readings.bssids)
    who, fp, _, rssi = readings.strongest(radio, default_band="")
    # One profile per radio, whatever band its readings carry.
    order = np.lexsort((-rssi, fp, who))
    who, fp, rssi = who[order], fp[order], rssi[order]
    first = np.r_[True, (who[1:] != who[:-1]) | (fp[1:] != fp[:-1])] if len(who) else np.zeros(0, dtype=bool)
    who, fp, rssi = who[first], fp[first], rssi[first]
    bounds = np.searchsorted(who, np.arange(len(prefixes) + 1))
    return {
        prefixes[k]: dict(zip(fp[bounds[k]:bounds[k + 1]].tolist(), rssi[bounds[k]:bounds[k + 1]].tolist(),
                              strict=True))
        for k in range(len(prefixes)) if bounds[k + 1] > bounds[k]
    }


def radio_codes(bssids: Sequence[str]) -> tuple[list[str], npt.NDArray[np.int64]]:
    """The distinct radio prefixes of ``bssids``, and each BSSID's index among them."""
    if not bssids:
        return [], np.zeros(0, dtype=np.int64)
    prefixes, code = np.unique([radio_prefix(b) for b in bssids], return_inverse=True)
    return prefixes.tolist(), code.astype(np.int64)


def group_radios(profiles: dict[str, dict[int, float]]) -> list[list[str]]:
    """Group radio prefixes into access points (see the module docstring)."""
    prefixes = sorted(profiles)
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


def sibling_radios(aps: Sequence[AccessPoint], readings: SurveyReadings) -> dict[str, int]:
    """Radio prefixes the survey shows to belong to one of ``aps`` (index), beyond those the APs list.

    An AP node often lists one radio only (the ShanghaiTech APs list their
    5 GHz BSSIDs); its other radio is grouped with it by the rule above.
    """
    owner: dict[str, set[int]] = defaultdict(set)
    for i, ap in enumerate(aps):
        for b in ap.all_bssids():
            owner[radio_prefix(b)].add(i)
    out: dict[str, int] = {}
    for group in group_radios(radio_profiles(readings)):
        listed = set().union(*(owner.get(p, set()) for p in group))
        if len(listed) == 1:
            i = next(iter(listed))
            out.update({p: i for p in group if p not in owner})
    return out


def _co_located(a: dict[int, float], b: dict[int, float]) -> bool:
    common = sorted(a.keys() & b.keys())
    if len(common) < MIN_COMMON:
        return False
    x = np.array([a[k] for k in common])
    y = np.array([b[k] for k in common])
    if x.std() == 0 or y.std() == 0:
        return False
    return float(np.corrcoef(x, y)[0, 1]) >= MIN_CORRELATION
