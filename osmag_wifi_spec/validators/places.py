"""Where on Earth a finding is: the lat/lon a mapper (or JOSM, from GeoJSON) goes to."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable

import numpy as np
import numpy.typing as npt

from osmag_wifi_spec.model.osmag import OsmAgMap
from osmag_wifi_spec.validators.findings import Finding


def place(m: OsmAgMap, findings: Iterable[Finding]) -> list[Finding]:
    """The findings with ``lat``/``lon`` set where they have a place.

    A finding about a node is at the node; one about a way at the mean of its
    nodes; one with a spot of its own (``at``, local metres) there. Findings
    about the whole file, or about objects with no position on Earth, keep
    ``lat = lon = None``. Positions come from the nodes' lat/lon, so a map
    without a root node gets them too.
    """
    findings = list(findings)
    wanted = {f.element for f in findings if f.element is not None}
    if not wanted and not any(f.at is not None for f in findings):
        return findings
    lat, lon = _node_positions(m)
    spots: dict[str, tuple[float, float]] = {}
    for el in m.document.elements():
        if el.ref not in wanted:
            continue
        if el.kind == "node":
            rows = [m.node_index.get(el.id, -1)]
        else:
            rows = [m.node_index.get(int(r), -1) for r in dict.fromkeys(el.refs) if _is_int(r)]
        rows = [r for r in rows if r >= 0 and np.isfinite(lat[r]) and np.isfinite(lon[r])]
        if rows:
            spots[el.ref] = float(lat[rows].mean()), float(lon[rows].mean())
    out = []
    for f in findings:
        spot = spots.get(f.element) if f.element is not None else None
        if f.at is not None and m.frame is not None:
            la, lo = m.frame.to_latlon(f.at[0], f.at[1])
            spot = float(la), float(lo)
        if spot is not None:
            f = dataclasses.replace(f, lat=round(spot[0], 8), lon=round(spot[1], 8))
        out.append(f)
    return out


def _node_positions(m: OsmAgMap) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Lat and lon of every node of the model, by row of ``m.node_index`` (NaN: not on Earth)."""
    if m.frame is not None:  # the model's metres already: no second pass over a survey's nodes
        return m.frame.to_latlon(m.node_xy[:, 0], m.node_xy[:, 1])
    lat = np.full(len(m.node_index), np.nan)
    lon = np.full(len(m.node_index), np.nan)
    for el in m.document.elements("node"):
        row = m.node_index.get(el.id)
        if row is None:
            continue
        try:
            la, lo = float(el.attrs.get("lat", "nan")), float(el.attrs.get("lon", "nan"))
        except ValueError:
            continue
        if -90 <= la <= 90 and -180 <= lo <= 180:
            lat[row], lon[row] = la, lo
    return lat, lon


def _is_int(text: str) -> bool:
    try:
        int(text)
    except ValueError:
        return False
    return True
