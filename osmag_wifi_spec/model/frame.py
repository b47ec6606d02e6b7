"""The local metric frame of an osmAG map.

Origin at the root node; x points east, y north, both in metres; z up from
the floor of the lowest level.  The projection is the local tangent plane
of the WGS84 ellipsoid at the origin:

    x = (lon - lon0) * N(lat0) * cos(lat0)
    y = (lat - lat0) * M(lat0)

with M and N the meridional and prime-vertical radii of curvature at the
origin (angles in radians).  Over a campus (a few hundred metres) its
distance error is below a centimetre; the sphere of radius 6378137 m that
some osmAG tools use is 0.4 % long in y at Shanghai's latitude (0.6 m over
150 m).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

#: WGS84 semi-major axis (m) and first eccentricity squared.
WGS84_A = 6378137.0
WGS84_E2 = 6.69437999014e-3

FloatArray = npt.NDArray[np.float64]


def on_earth(lat: npt.ArrayLike, lon: npt.ArrayLike) -> npt.NDArray[np.bool_]:
    """Whether each (lat, lon) in degrees is a position on Earth (NaN, inf, lat 95 are not)."""
    la, lo = np.asarray(lat, dtype=float), np.asarray(lon, dtype=float)
    out: npt.NDArray[np.bool_] = (np.abs(la) <= 90.0) & (np.abs(lo) <= 180.0)  # False for NaN
    return out


@dataclass(frozen=True)
class LocalFrame:
    """Local east-north frame in metres, centred on ``(lat0, lon0)`` degrees.

    Examples
    --------
    >>> f = LocalFrame(31.17947960453, 121.59139728492)
    >>> x, y = f.to_xy(31.17947960453, 121.59139728492)
    >>> float(x), float(y)
    (0.0, 0.0)
    >>> lat, lon = f.to_latlon(100.0, 0.0)
    >>> round(float(f.to_xy(lat, lon)[0]), 9)
    100.0
    """

    lat0: float
    lon0: float

    def __post_init__(self) -> None:
        if not (-90.0 < self.lat0 < 90.0) or not (-180.0 <= self.lon0 <= 180.0):
            raise ValueError(f"origin ({self.lat0}, {self.lon0}) is not a valid position")

    @property
    def metres_per_degree(self) -> tuple[float, float]:
        """(metres per degree of longitude, metres per degree of latitude) at the origin."""
        phi = math.radians(self.lat0)
        s2 = math.sin(phi) ** 2
        n = WGS84_A / math.sqrt(1.0 - WGS84_E2 * s2)
        m = WGS84_A * (1.0 - WGS84_E2) / (1.0 - WGS84_E2 * s2) ** 1.5
        rad = math.pi / 180.0
        return n * math.cos(phi) * rad, m * rad

    def to_xy(self, lat: npt.ArrayLike, lon: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Project degrees to local metres; takes scalars or arrays."""
        kx, ky = self.metres_per_degree
        x = (np.asarray(lon, dtype=float) - self.lon0) * kx
        y = (np.asarray(lat, dtype=float) - self.lat0) * ky
        return x, y

    def to_latlon(self, x: npt.ArrayLike, y: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Inverse of :meth:`to_xy`: local metres to (lat, lon) degrees."""
        kx, ky = self.metres_per_degree
        lat = np.asarray(y, dtype=float) / ky + self.lat0
        lon = np.asarray(x, dtype=float) / kx + self.lon0
        return lat, lon
