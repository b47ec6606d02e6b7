"""The propagation model: formula, inverse, tags, fallback."""

from __future__ import annotations

import logging

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from osmag_wifi_spec.errors import ModelRangeError, OsmAgModelError
from osmag_wifi_spec.localization import propagation
from osmag_wifi_spec.localization.propagation import BandModel, PropagationModel
from osmag_wifi_spec.spec.model_ranges import model_ranges, model_value_problem


def test_paper_values_and_inverse() -> None:
    m = PropagationModel.paper()
    assert (m.default.rssi0, m.default.n, m.default.wall_loss, m.default.max_walls) == (-28.79, 2.54, 10.77, 1)
    d = np.array([1.0, 3.0, 10.0, 40.0])
    for walls in (0, 1):
        assert m.distance(m.rssi(d, walls), walls) == pytest.approx(d)
    # The paper's wall loss goes with at most one wall per link.
    assert float(m.rssi(10.0, 3)) == pytest.approx(float(m.rssi(10.0, 1)))
    assert float(m.rssi(0.2)) == pytest.approx(-28.79), "closer than 1 m counts as 1 m"


def test_per_band_tags_round_trip() -> None:
    tags = {"osmAG:WiFi:model:RSSI0": "-35", "osmAG:WiFi:model:n": "2.2", "osmAG:WiFi:model:wall_loss": "4",
            "osmAG:WiFi:model:2G4:RSSI0": "-41", "osmAG:WiFi:model:links": "812"}
    m = PropagationModel.from_tags(tags)
    assert m is not None and m.source == "map" and m.links == 812
    assert m.for_band("5G").rssi0 == -35.0 and m.for_band("2G4").rssi0 == -41.0
    assert m.for_band("2G4").n == 2.2, "a band takes the all-band values it does not override"
    assert m.default.max_walls is None, "a fitted model counts every wall"
    again = PropagationModel.from_tags(dict(m.to_tags()))
    assert again == m


def test_localizer_noise_settings_round_trip_and_widen_weak_readings() -> None:
    m = PropagationModel.from_tags({"osmAG:WiFi:model:sigma": "6", "osmAG:WiFi:model:sigma_slope": "1.5",
                                    "osmAG:WiFi:model:fix_sigma_scale": "0.55", "osmAG:WiFi:model:rx_offset": "-4.5"})
    assert m is not None and m.fix_sigma_scale == 0.55 and m.default.sigma_slope == 1.5 and m.rx_offset == -4.5
    assert PropagationModel.from_tags(dict(m.to_tags())) == m
    b = m.default
    assert b.reading_sigma(-45.0, -45.0) == 6.0, "the strongest reading keeps the model's sigma"
    assert b.reading_sigma(-65.0, -45.0) == pytest.approx(6.0 * (1 + 1.5 * 2))
    # Without the tags nothing changes: no slope, no scale, and no tags written for them.
    plain = PropagationModel.paper()
    assert plain.default.reading_sigma(-80.0, -40.0) == plain.default.sigma and plain.fix_sigma_scale == 1.0
    assert plain.rx_offset == 0.0
    assert not any(w in k for k, _ in plain.to_tags() for w in ("slope", "scale", "offset"))
    assert PropagationModel.from_tags({"osmAG:WiFi:model:rx_offset": "3"}) is not None


def test_fallback_says_so(caplog: pytest.LogCaptureFixture) -> None:
    with caplog.at_level(logging.INFO):
        m = PropagationModel.for_map_root({"name": "root"})
    assert m.source == "paper" and "using the paper's model" in caplog.text
    assert PropagationModel.from_tags({"name": "root"}) is None


@pytest.mark.parametrize(
    ("key", "value", "words"),
    [
        ("RSSI0", "inf", "RSSI0=inf is not a finite number"),
        ("wall_loss", "nan", "wall_loss=nan is not a finite number"),
        ("n", "fast", "n=fast is not a finite number"),
        ("max_walls", "1.5", "max_walls=1.5 is not a whole number"),
        ("5G:sigma", "-1", "5G:sigma=-1 is outside 0.1..100"),
        ("floor_loss", "-3", "floor_loss=-3 is outside 0..100"),
        ("sigma_slope", "-0.5", "sigma_slope=-0.5 is outside 0..10"),
        ("fix_sigma_scale", "0", "fix_sigma_scale=0 is outside 0.001..1000"),
        ("n", "1e308", "n=1e308 is outside 0.5..10"),
        ("RSSI0", "1e308", "RSSI0=1e308 is outside -150..50"),
        ("links", "1e99", "links=1e99 is outside 0..1e\\+12"),
    ],
)
def test_bad_model_tags_name_the_tag(key: str, value: str, words: str) -> None:
    with pytest.raises(OsmAgModelError, match=words.replace("*", r"\*")) as info:
        PropagationModel.from_tags({"osmAG:WiFi:model:" + key: value})
    assert "fit-model" in str(info.value)


def test_a_bad_model_tag_names_the_file_and_the_root_line() -> None:
    with pytest.raises(OsmAgModelError) as info:
        PropagationModel.for_map_root({"osmAG:WiFi:model:n": "nan"}, path="map.osm", line=3)
    assert str(info.value).startswith("map.osm:3: root node tag osmAG:WiFi:model:n=nan is not a finite number")


def _in_range(param: str) -> st.SearchStrategy[float]:
    lo, hi = model_ranges()[param]
    return st.floats(lo, hi)


@given(rssi0=_in_range("RSSI0"), n=_in_range("n"), wall=_in_range("wall_loss"), floor=_in_range("floor_loss"),
       sigma=_in_range("sigma"), slope=_in_range("sigma_slope"), walls=st.none() | st.integers(0, 1000),
       scale=_in_range("fix_sigma_scale"), offset=_in_range("rx_offset"))
def test_every_model_that_can_be_built_loads_back_from_its_tags(
        rssi0: float, n: float, wall: float, floor: float, sigma: float, slope: float, walls: int | None,
        scale: float, offset: float) -> None:
    # fit-model and calibrate store what they built: a map they write must load.
    band = BandModel(rssi0, n, wall, floor, sigma, max_walls=walls, sigma_slope=slope)
    model = PropagationModel(band, {"5G": band}, links=12, fix_sigma_scale=scale, rx_offset=offset)
    back = PropagationModel.from_tags(dict(model.to_tags()))
    assert back is not None and back.default.n == pytest.approx(n, abs=1e-3)
    assert back.rx_offset == pytest.approx(offset, abs=0.01)


def test_out_of_range_models_cannot_be_built() -> None:
    with pytest.raises(ModelRangeError, match=r"n=0\.3 is outside 0\.5\.\.10"):
        BandModel(-30, 0.3, 5, 15)
    with pytest.raises(ModelRangeError, match="fix_sigma_scale=5000 is outside"):
        PropagationModel(BandModel(-30, 2, 5, 15), fix_sigma_scale=5000)


def test_every_model_parameter_has_a_range() -> None:
    assert set(model_ranges()) == set(propagation._PARAMS + propagation._GLOBAL + propagation._KIND_PARAMS)


@pytest.mark.parametrize("text", [" 2.5", "+2.5", "2_5", "\uff10.5", "2.5 ", "0x2", "inf", ""])
def test_only_plain_numbers_are_model_values(text: str) -> None:
    # validate's schema refuses these, and so must the loader, or the two disagree.
    assert model_value_problem("osmAG:WiFi:model:n", text) == f"osmAG:WiFi:model:n={text} is not a finite number"
    with pytest.raises(OsmAgModelError, match="is not a finite number"):
        PropagationModel.from_tags({"osmAG:WiFi:model:n": text})


def test_invalid_parameters() -> None:
    with pytest.raises(ValueError):
        BandModel(-30, 0, 5, 15)
    with pytest.raises(ValueError):
        BandModel(-30, 2, -1, 15)
