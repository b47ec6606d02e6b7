"""``osmag-tool plot``: pictures of the map per level, with errors and predicted coverage."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

from osmag_wifi_spec.tools.main import app

pytest.importorskip("matplotlib")

BSSID = "02:5a:00:00:01:10"  # the first AP of samples/building.osm, level 1 at (11, 10)


def _image(path: Path) -> np.ndarray:
    from matplotlib.image import imread

    return imread(path)[..., :3]


def _colours(img: np.ndarray) -> int:
    return len(np.unique((img * 255).astype(np.uint8).reshape(-1, 3), axis=0))


def _near(img: np.ndarray, hex_colour: str, tol: float = 0.04) -> int:
    """Pixels of about this colour."""
    from matplotlib.colors import to_rgb

    return int((np.abs(img - np.array(to_rgb(hex_colour))).max(axis=-1) < tol).sum())


def _plot(runner: CliRunner, *args: str) -> Any:
    return runner.invoke(app, ["plot", *args])


@pytest.fixture
def building(samples: Path) -> Path:
    return samples / "building.osm"


@pytest.fixture
def plain(building: Path, runner: CliRunner, tmp_path: Path) -> np.ndarray:
    out = tmp_path / "plain.png"
    result = runner.invoke(app, ["plot", str(building), "-o", str(out)])
    assert result.exit_code == 0, result.output
    return _image(out)


def test_plot_draws_every_level_with_areas_walls_doors_and_aps(
    building: Path, runner: CliRunner, tmp_path: Path, plain: np.ndarray
) -> None:
    from osmag_wifi_spec.plotting import AP_COLOUR, AREA_STYLE, DOOR_COLOUR, WALL_COLOUR

    out = tmp_path / "plan.png"
    result = runner.invoke(app, ["plot", str(building), "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert result.stdout == f"{out}: levels 1, 2; 3 APs, 34 fingerprints\n"
    img = _image(out)
    h, w = img.shape[:2]
    assert w > 1000 and 250 < h < w / 2  # two panels of a long building, side by side
    assert (img.min(axis=-1) < 0.95).mean() > 0.3 and _colours(img) > 200
    # Rooms, corridor and stairs are filled in their colours; walls, doors and APs are there.
    for kind in ("room", "corridor", "stairs"):
        assert _near(img, AREA_STYLE[kind][0], 0.02) > 5000, kind
    assert _near(img, DOOR_COLOUR, 0.1) > 300
    assert _near(img, WALL_COLOUR, 0.1) > 4000  # text and ticks alone give about 1500
    assert _near(img, AP_COLOUR, 0.1) > 30


def test_one_level_is_one_panel(building: Path, runner: CliRunner, tmp_path: Path, plain: np.ndarray) -> None:
    out = tmp_path / "l2.png"
    result = _plot(runner, str(building), "-o", str(out), "--level", "2")
    assert result.exit_code == 0, result.output
    assert result.stdout == f"{out}: level 2; 1 AP, 17 fingerprints\n"
    img = _image(out)
    assert img.shape[1] < 0.75 * plain.shape[1]


@pytest.mark.slow
def test_bssid_draws_the_predicted_coverage(
    building: Path, runner: CliRunner, tmp_path: Path, plain: np.ndarray
) -> None:
    from matplotlib import colormaps

    from osmag_wifi_spec.plotting import AREA_STYLE

    out = tmp_path / "cov.png"
    result = _plot(runner, str(building), "-o", str(out), "--bssid", BSSID.upper())
    assert result.exit_code == 0, result.output
    assert result.stdout.endswith(f"34 fingerprints, coverage of {BSSID}\n")
    img = _image(out)
    assert _colours(img) > 2 * _colours(plain)
    # The heat map replaces the room fill, in the RSSI colours from weak (purple) to strong (green).
    assert _near(img, AREA_STYLE["room"][0], 0.02) < 0.05 * _near(plain, AREA_STYLE["room"][0], 0.02)
    viridis = colormaps["viridis"]
    lut = np.array(viridis(np.linspace(0, 1, 256))[:, :3])
    pixels = img.reshape(-1, 3)[::7]
    on_scale = np.abs(pixels[:, None, :] - lut[None, :, :]).max(axis=-1).min(axis=1) < 0.02
    assert on_scale.mean() > 0.25  # a quarter of the picture is heat map, not just the reading dots
    strong, weak = (np.array(viridis(v)[:3]) for v in (0.75, 0.05))
    assert (np.abs(img - strong).max(axis=-1) < 0.08).sum() > 200
    assert (np.abs(img - weak).max(axis=-1) < 0.08).sum() > 200


def test_coverage_is_what_the_localizer_predicts(building: Path) -> None:
    from osmag_wifi_spec.localization.coverage import access_point_of, predict_coverage, predicted_rssi
    from osmag_wifi_spec.localization.localizer import Localizer
    from osmag_wifi_spec.model.walls import grid_points
    from osmag_wifi_spec.tools.common import load_map

    m = load_map(building)
    loc = Localizer(m)
    ap, band = access_point_of(m, BSSID)
    i = next(k for k, a in enumerate(loc.aps) if a.id == ap.id)
    xy, level = grid_points(loc.walls, 1.0)
    ours = predicted_rssi(m, loc.walls, ap, band, xy, level)
    np.testing.assert_allclose(ours, loc.predicted_rssi(i, band), atol=1e-3)
    # On the heat map: strongest at the AP, weaker through walls and the floor.
    cover = predict_coverage(m, loc.walls, BSSID, [1, 2], spacing_m=0.5)
    one, two = cover.rasters[1], cover.rasters[2]
    assert np.nanmax(one.rssi) > np.nanmax(two.rssi) + 10
    row, col = np.unravel_index(np.nanargmax(one.rssi), one.rssi.shape)
    x0, _, y0, _ = one.centres
    assert abs(x0 + col * 0.5 - ap.x) < 1.0 and abs(y0 + row * 0.5 - ap.y) < 1.0


def test_errors_draw_arrows_coloured_by_error(building: Path, runner: CliRunner, tmp_path: Path) -> None:
    from matplotlib import colormaps

    from osmag_wifi_spec.plotting import ERROR_CMAP

    ev = runner.invoke(app, ["evaluate", "--map", str(building), "--test", str(building), "--format", "json"])
    assert ev.exit_code == 0, ev.output
    report = json.loads(ev.stdout)
    # One far-off estimate: the longest arrow, in the top colour of the scale.
    report["points"][0].update(x=40.0, y=15.0, x_true=5.0, y_true=5.0, error_m=36.4)
    errors = tmp_path / "eval.json"
    errors.write_text(json.dumps(report))
    out, ref = tmp_path / "err.png", tmp_path / "ref.png"
    result = _plot(runner, str(building), "-o", str(out), "--errors", str(errors))
    assert result.exit_code == 0, result.output
    assert result.stdout == f"{out}: levels 1, 2; 3 APs, 34 fingerprints, 34 error arrows\n"
    assert _plot(runner, str(building), "-o", str(ref)).exit_code == 0
    name, _, top = ERROR_CMAP
    hot = np.array(colormaps[name](top)[:3])
    img, before = _image(out), _image(ref)
    assert (np.abs(img - hot).max(axis=-1) < 0.06).sum() > 300 + (np.abs(before - hot).max(axis=-1) < 0.06).sum()


def test_errors_of_another_map_are_warned_about(building: Path, runner: CliRunner, tmp_path: Path) -> None:
    errors = tmp_path / "far.json"
    errors.write_text(json.dumps({"points": [
        {"id": 1, "x_true": 900.0, "y_true": 900.0, "level_true": 1, "x": 905.0, "y": 900.0, "error_m": 5.0}]}))
    result = _plot(runner, str(building), "-o", str(tmp_path / "far.png"), "--errors", str(errors))
    assert result.exit_code == 0, result.output
    assert "1 error arrow" in result.stdout and "another root node" in result.stderr


def test_sigma_circles_around_aps(building: Path, runner: CliRunner, tmp_path: Path, plain: np.ndarray) -> None:
    from osmag_wifi_spec.plotting import AP_COLOUR

    text = building.read_text(encoding="utf-8")
    marked = text.replace("    <tag k='osmAG:WiFi:BSSID:5G:2' v='02:5a:00:00:01:12' />\n",
                          "    <tag k='osmAG:WiFi:BSSID:5G:2' v='02:5a:00:00:01:12' />\n"
                          "    <tag k='osmAG:WiFi:AP:sigma_m' v='4.5' />\n", 1)
    assert marked != text
    src = tmp_path / "sigma.osm"
    src.write_text(marked, encoding="utf-8")
    out = tmp_path / "sigma.png"
    assert _plot(runner, str(src), "-o", str(out)).exit_code == 0
    img = _image(out)
    # A dashed circle of 4.5 m radius: many more pixels of the AP's colour.
    assert _near(img, AP_COLOUR, 0.15) > _near(plain, AP_COLOUR, 0.15) + 150


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--level", "7"], "level 7 is not on the map (its levels: 1, 2)"),
        (["--bssid", "aa:bb:cc:dd:ee:ff"], "no AP node has BSSID aa:bb:cc:dd:ee:ff (3 AP nodes with 15 BSSIDs)"),
    ],
)
def test_unknown_level_or_bssid(building: Path, runner: CliRunner, tmp_path: Path, args: list[str],
                                words: str) -> None:
    out = tmp_path / "x.png"
    result = _plot(runner, str(building), "-o", str(out), *args)
    assert result.exit_code == 2, result.output
    assert result.stderr.startswith("Error: ") and words in result.stderr
    assert result.stderr.count("\n") == 1 and "Traceback" not in result.output
    assert not out.exists()


@pytest.mark.parametrize(
    ("content", "words"),
    [
        ("{", "malformed JSON"),
        ('{"n": 3}', "not an evaluation's JSON report: expected an object with a list 'points'"),
        ('{"points": [{"id": 1, "x": 2, "y": 3}]}', "point 1 has no numeric 'x_true'"),
        ('{"points": [{"x_true": 1, "y_true": 2, "x": 3, "y": null}]}', "point 1 has only one of 'x' and 'y'"),
        ('{"points": [{"x_true": 1, "y_true": 2, "level_true": "2"}]}', "'level_true' that is not a level number"),
        ('{"points": [{"x_true": 1, "y_true": 2, "x": 1e300, "y": 3}]}', "x=1e+300 m, more than 100 km from the"),
        ('{"points": [{"x_true": 1, "y_true": -' + "9" * 5000 + '}]}', "is an integer of 5,000 digits"),
    ],
)
def test_bad_errors_file(building: Path, runner: CliRunner, tmp_path: Path, content: str, words: str) -> None:
    errors = tmp_path / "bad.json"
    errors.write_text(content)
    out = tmp_path / "x.png"
    result = _plot(runner, str(building), "-o", str(out), "--errors", str(errors))
    assert result.exit_code == 2, result.output
    assert result.stderr.startswith(f"Error: {errors}") and words in result.stderr
    assert result.stderr.count("\n") == 1 and not out.exists()


def test_refuses_to_overwrite(building: Path, runner: CliRunner, tmp_path: Path) -> None:
    out = tmp_path / "plan.png"
    out.write_bytes(b"keep me")
    result = _plot(runner, str(building), "-o", str(out))
    assert result.exit_code == 2 and "--overwrite" in result.stderr
    assert out.read_bytes() == b"keep me"
    result = _plot(runner, str(building), "-o", str(out), "--overwrite")
    assert result.exit_code == 0, result.output
    assert out.read_bytes().startswith(b"\x89PNG") and list(tmp_path.iterdir()) == [out]  # no temporary left


def test_svg_and_bad_suffix(building: Path, runner: CliRunner, tmp_path: Path) -> None:
    svg = tmp_path / "plan.svg"
    assert _plot(runner, str(building), "-o", str(svg)).exit_code == 0
    assert "<svg" in svg.read_text(encoding="utf-8")[:500]
    result = _plot(runner, str(building), "-o", str(tmp_path / "plan.jpg"))
    assert result.exit_code == 2 and "does not end in .png, .svg or .pdf" in result.output


def test_fingerprints_file_without_fingerprints(building: Path, runner: CliRunner, tmp_path: Path,
                                                osm_file: Any) -> None:
    empty = osm_file("")
    result = _plot(runner, str(building), "-o", str(tmp_path / "x.png"), "--fingerprints", str(empty))
    assert result.exit_code == 2 and f"Error: {empty}: has no fingerprint nodes" in result.stderr


def test_file_without_osmag_content(runner: CliRunner, tmp_path: Path, osm_file: Any) -> None:
    path = osm_file("", root=False)
    result = _plot(runner, str(path), "-o", str(tmp_path / "x.png"))
    assert result.exit_code == 2 and "not an osmAG map" in result.stderr


def test_missing_matplotlib_names_the_extra(
    building: Path, runner: CliRunner, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    for name in [n for n in sys.modules if n == "matplotlib" or n.startswith("matplotlib.")]:
        monkeypatch.setitem(sys.modules, name, None)
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    out = tmp_path / "x.png"
    result = _plot(runner, str(building), "-o", str(out))
    assert result.exit_code == 2, result.output
    assert result.stderr == ("Error: plot needs matplotlib: pip install matplotlib, or from a clone of osmag-wifi "
                             "pip install -e '.[plot]'\n")
    assert not out.exists()


def test_help_documents_options_and_exit_codes(runner: CliRunner) -> None:
    result = runner.invoke(app, ["plot", "--help"])
    assert result.exit_code == 0
    for words in ("--errors", "--bssid", "--level", "--fingerprints", "--overwrite", "Exit codes", "plot extra"):
        assert words in result.stdout, words


@pytest.mark.slow
@pytest.mark.realdata
def test_real_ap_map_with_coverage_and_errors(real_data: Path, runner: CliRunner, tmp_path: Path) -> None:
    ap_map, tests = real_data / "AP_MAP.osm", real_data / "FingerprintedAreas.osm"
    out = tmp_path / "cov.png"
    bssid = "a0:44:5c:9b:fd:b1"  # an AP on level 1 that 16 test scans heard
    result = _plot(runner, str(ap_map), "-o", str(out), "--bssid", bssid, "--fingerprints", str(tests))
    assert result.exit_code == 0, result.output
    assert result.stdout == f"{out}: levels 1, 2, 3; 48 APs, 66 fingerprints, coverage of {bssid}\n"
    img = _image(out)
    assert img.shape[1] > 1500 and _colours(img) > 2000
    assert out.stat().st_size < 600_000

    ev = runner.invoke(app, ["evaluate", "--map", str(ap_map), "--test", str(tests), "--format", "json"])
    assert ev.exit_code == 0, ev.output
    errors = tmp_path / "eval.json"
    errors.write_text(ev.stdout)
    out = tmp_path / "err.png"
    result = _plot(runner, str(ap_map), "-o", str(out), "--errors", str(errors), "--level", "1", "--level", "2")
    assert result.exit_code == 0, result.output
    assert result.stdout == f"{out}: levels 1, 2; 48 APs, 0 fingerprints, 66 error arrows\n"
    assert "another root node" not in result.stderr


def test_an_errors_file_that_is_a_device_is_refused_unread(building: Path, runner: CliRunner, tmp_path: Path) -> None:
    # /dev/zero never ends: it must be refused before it is read.
    out = tmp_path / "x.png"
    result = _plot(runner, str(building), "-o", str(out), "--errors", "/dev/zero")
    assert result.exit_code == 2, result.output
    assert result.stderr == "Error: /dev/zero: is a device, not a regular file (save the data to a file and give its path)\n"
    assert not out.exists()


def test_the_finest_grid_that_fits_is_the_bound_to_the_centimetre() -> None:
    from osmag_wifi_spec.localization.coverage import MAX_COVERAGE_CELLS, coverage_cells, finest_coverage_spacing

    boxes = [(-135.0, -138.1, 6.1, 22.3), (-139.6, -138.1, 6.1, 22.3)]
    finest = finest_coverage_spacing(boxes)
    assert coverage_cells(boxes, finest) <= MAX_COVERAGE_CELLS < coverage_cells(boxes, finest - 0.01)


@pytest.mark.realdata
def test_a_grid_too_fine_for_the_real_ap_map_says_which_fits(real_data: Path, runner: CliRunner,
                                                             tmp_path: Path) -> None:
    # 0.05 m, the smallest --grid, made 27.8 million cells there: over 8 GB before the bound.
    ap_map, out = real_data / "AP_MAP.osm", tmp_path / "cov.png"
    result = _plot(runner, str(ap_map), "-o", str(out), "--bssid", "a0:44:5c:9b:fd:b1", "--grid", "0.05")
    assert result.exit_code == 2, result.output
    assert result.stderr == (
        f"Error: {ap_map}: a 0.05 m coverage grid over levels 1, 2, 3 would have 27,781,055 cells, more than the "
        "1,000,000 a picture may have (give --grid 0.27 or more, or fewer levels with --level)\n")
    result = _plot(runner, str(ap_map), "-o", str(out), "--bssid", "a0:44:5c:9b:fd:b1", "--grid", "0.05", "-l", "1")
    assert result.stderr.endswith("over level 1 would have 9,061,830 cells, more than the 1,000,000 a picture may "
                                  "have (give --grid 0.16 or more)\n"), result.stderr
    assert not out.exists()


def test_plot_track_and_truth(building: Path, runner: CliRunner, tmp_path: Path) -> None:
    from osmag_wifi_spec.plotting import TRACK_COLOUR, TRUTH_COLOUR

    track, truth = tmp_path / "track.csv", tmp_path / "truth.csv"
    track.write_text("timestamp_ns,track,x,y,level,lat,lon,sigma_m\n"
                     + "".join(f"{k * 10**9},1,{5 + 2 * k:.1f},10.5,1,0,0,2.0\n" for k in range(15)))
    truth.write_text("timestamp_ns,x,y,level\n" + "".join(f"{k * 10**9},{5 + 2 * k:.1f},9.5,1\n" for k in range(15)))
    out = tmp_path / "track.png"
    result = _plot(runner, str(building), "-o", str(out), "--level", "1", "--track", str(track), "--truth", str(truth))
    assert result.exit_code == 0, result.output
    assert "track of 15 points, true path of 15 points" in result.stdout
    img = _image(out)
    assert _near(img, TRACK_COLOUR) > 200 and _near(img, TRUTH_COLOUR, tol=0.1) > 100
    on_level_2 = _plot(runner, str(building), "-o", str(tmp_path / "l2.png"), "--level", "2", "--track", str(track))
    assert "track of 0 points" in on_level_2.stdout


def test_plot_track_without_a_level_on_a_multi_level_map(building: Path, runner: CliRunner, tmp_path: Path) -> None:
    track = tmp_path / "track.csv"
    track.write_text("timestamp_ns,x,y\n0,5,10\n1000000000,6,10\n")
    result = _plot(runner, str(building), "-o", str(tmp_path / "t.png"), "--track", str(track))
    assert result.exit_code == 2 and "track.csv" in result.output and "level column" in result.output
