"""The local metric frame: definition, inverse, and accuracy against the ellipsoid."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from osmag_wifi_spec.model.frame import WGS84_A, WGS84_E2, LocalFrame

FRAME = LocalFrame(31.17947960453, 121.59139728492)


def _meridian_arc(phi0: float, phi1: float, steps: int = 20000) -> float:
    """Length of the meridian between two latitudes (radians), by integrating M(phi)."""
    phi = np.linspace(phi0, phi1, steps)
    m = WGS84_A * (1 - WGS84_E2) / (1 - WGS84_E2 * np.sin(phi) ** 2) ** 1.5
    return float(np.trapezoid(m, phi))


def test_origin_axes_and_units() -> None:
    x, y = FRAME.to_xy(FRAME.lat0, FRAME.lon0)
    assert (float(x), float(y)) == (0.0, 0.0)
    # North is +y, east is +x.
    _, y_north = FRAME.to_xy(FRAME.lat0 + 1e-4, FRAME.lon0)
    x_east, _ = FRAME.to_xy(FRAME.lat0, FRAME.lon0 + 1e-4)
    assert y_north > 0 and x_east > 0


def test_north_distance_matches_the_ellipsoid_to_a_millimetre() -> None:
    lat, _ = FRAME.to_latlon(0.0, 200.0)
    arc = _meridian_arc(math.radians(FRAME.lat0), math.radians(float(lat)))
    assert arc == pytest.approx(200.0, abs=1e-3)


def test_east_distance_matches_the_parallel() -> None:
    _, lon = FRAME.to_latlon(150.0, 0.0)
    phi = math.radians(FRAME.lat0)
    n = WGS84_A / math.sqrt(1 - WGS84_E2 * math.sin(phi) ** 2)
    assert n * math.cos(phi) * math.radians(float(lon) - FRAME.lon0) == pytest.approx(150.0, abs=1e-9)


def test_sphere_would_be_wrong_by_decimetres() -> None:
    # The flat-sphere formula (R = 6378137 m) some osmAG tools use is 0.4 % long in y here.
    lat, _ = FRAME.to_latlon(0.0, 150.0)
    sphere_y = math.radians(float(lat) - FRAME.lat0) * 6378137.0
    assert 0.4 < sphere_y - 150.0 < 0.8


@given(st.floats(-500, 500), st.floats(-500, 500))
def test_inverse_round_trip(x: float, y: float) -> None:
    lat, lon = FRAME.to_latlon(x, y)
    x2, y2 = FRAME.to_xy(lat, lon)
    assert float(x2) == pytest.approx(x, abs=1e-7)
    assert float(y2) == pytest.approx(y, abs=1e-7)


def test_arrays_in_arrays_out() -> None:
    x, y = FRAME.to_xy([FRAME.lat0, FRAME.lat0 + 1e-5], [FRAME.lon0, FRAME.lon0])
    assert x.shape == (2,) and y[1] == pytest.approx(1.10869, abs=1e-3)


def test_invalid_origin() -> None:
    with pytest.raises(ValueError):
        LocalFrame(95.0, 0.0)
