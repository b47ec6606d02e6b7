"""``osmag-tool simulate``: a synthetic survey on a real floor plan, with known APs as the truth."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from osmag_wifi_spec.defaults import SIMULATED_BANDS, SIMULATED_WALL_SPREAD
from osmag_wifi_spec.errors import clip
from osmag_wifi_spec.tools.common import number_in
from osmag_wifi_spec.tools.options import AllowUpload, MapFile, Output, Overwrite
from osmag_wifi_spec.words import plural

if TYPE_CHECKING:
    from osmag_wifi_spec.localization.simulate import Physics, SimulatedSurvey
    from osmag_wifi_spec.model.osmag import OsmAgMap
    from osmag_wifi_spec.model.wifi import AccessPoint

_R0, _N, _WALL, _FLOOR = SIMULATED_BANDS["5G"]
_R0_2, _N_2, _WALL_2, _FLOOR_2 = SIMULATED_BANDS["2G4"]
#: How 2.4 GHz follows 5 GHz when a 5 GHz value is given (Physics.of).
_RELATION = (f"RSSI0 {_R0_2 - _R0:g} dB stronger, n {_N - _N_2:g} lower, wall loss x{_WALL_2 / _WALL:g}, "
             f"floor loss x{_FLOOR_2 / _FLOOR:g}")

#: Indoor shadowing is 2-12 dB; the bound leaves room for stress tests and stops nonsense such as
#: 1e300, whose readings would not fit in a tag.
MAX_SIGMA_DB = 30.0


def simulate(
    map_file: MapFile,
    aps: Annotated[Path, typer.Option("--aps", help="File with the true AP nodes (positions, levels, BSSIDs).",
                                      show_default=False, readable=False)],
    output: Output,
    points: Annotated[int, typer.Option("--points", "-n", min=1, help="Number of survey positions.")] = 1500,
    sigma: Annotated[float, typer.Option("--sigma", callback=number_in(0.0, MAX_SIGMA_DB, "dB"),
                                         help="Shadowing standard deviation (dB).")] = 6.0,
    seed: Annotated[int, typer.Option("--seed", min=0,
                                      help="Random seed; the same seed gives the same survey.")] = 0,
    levels: Annotated[str | None, typer.Option(
        "--levels", help="Survey only these levels, e.g. 1,2 (default: every level).", show_default=False)] = None,
    truth_out: Annotated[Path | None, typer.Option(
        "--truth-out", help="Also write the APs as simulated: --aps with every BSSID the simulation gave them, "
        "on both bands (to compare an AP map with).", show_default=False)] = None,
    recording: Annotated[Path | None, typer.Option(
        "--recording", help="Also write the survey as a robot records it, to this folder: scans.jsonl (a scan "
        "per fingerprint, timed) and poses.csv (the path driven), for import-fingerprints.", show_default=False,
        file_okay=False)] = None,
    walks: Annotated[int, typer.Option(
        "--walks", min=0, help="Also write this many walks beside the output, for tracking: OUT.walk-K.jsonl "
        "(40 timed scans, 2 s apart, at 0.7 m/s along the robot path), OUT.walk-K.truth.csv (the true path) and "
        "OUT.walk-K.odometry.csv (the path with drift, in a frame of its own).")] = 0,
    rssi0: Annotated[float | None, typer.Option(
        "--rssi0", callback=number_in(-100.0, 0.0, "dBm"), show_default=False,
        help=f"5 GHz RSSI at 1 m (dBm; default {_R0:g}). 2.4 GHz keeps its default relation to 5 GHz in this "
        f"and the next three options: {_RELATION}.")] = None,
    exponent: Annotated[float | None, typer.Option(
        "--exponent", callback=number_in(1.0, 6.0, ""), show_default=False,
        help=f"5 GHz path-loss exponent n (default {_N:g}).")] = None,
    wall_loss: Annotated[float | None, typer.Option(
        "--wall-loss", callback=number_in(0.0, 40.0, "dB"), show_default=False,
        help=f"5 GHz mean loss per wall (dB; default {_WALL:g}).")] = None,
    outline_wall_loss: Annotated[float | None, typer.Option(
        "--outline-wall-loss", callback=number_in(0.0, 60.0, "dB"), show_default=False,
        help="5 GHz mean loss per wall of the building's outline (dB; default: --wall-loss), in the same "
        "relation to the other walls' on 2.4 GHz.")] = None,
    wall_spread: Annotated[float, typer.Option(
        "--wall-spread", callback=number_in(0.0, 2.0, ""),
        help="Spread of the loss from wall to wall, relative to the mean.")] = SIMULATED_WALL_SPREAD,
    floor_loss: Annotated[float | None, typer.Option(
        "--floor-loss", callback=number_in(0.0, 60.0, "dB"), show_default=False,
        help=f"5 GHz loss per floor (dB; default {_FLOOR:g}).")] = None,
    tx_offsets: Annotated[float, typer.Option(
        "--tx-offsets", callback=number_in(0.0, 15.0, "dB"),
        help="Standard deviation of a transmit offset drawn per AP (dB; zero mean over the APs).")] = 0.0,
    rx_offset: Annotated[float, typer.Option(
        "--rx-offset", callback=number_in(-30.0, 30.0, "dB"),
        help="dB added to every reading: the surveying receiver's gain against the model's.")] = 0.0,
    corridors_only: Annotated[bool, typer.Option(
        "--corridors-only", help="Drive the corridors only (osmAG:areaType=corridor, or rooms named as "
        "corridors, such as C1-F2-cor-1).")] = False,
    overwrite: Overwrite = False,
    allow_upload: AllowUpload = False,
) -> None:
    """Simulate a WiFi survey of MAP as a robot would record it, hearing the APs of --aps.

    Survey positions follow the paths a robot drives (through each area and its
    doors, about 1 m apart, on every level). Readings come from the multi-wall
    model with a random loss per wall, spatially correlated shadowing, a -90 dBm
    cut-off, and several BSSIDs per radio on 5 and 2.4 GHz. The radio world's
    options (--rssi0 to --rx-offset), --sigma, --seed, --points and
    --corridors-only are recorded as osmAG:WiFi:simulation:* tags on the root
    node. The output is MAP plus fingerprint nodes; it holds no AP, so the
    truth stays in --aps. Both outputs get upload='never' on <osm> (see
    --allow-upload).

    The robot stands 1 s at each position while it scans and drives 0.8 m/s
    between them (60 s for a change of level), so fingerprints carry
    time_start_ns and time_end_ns from 2025-10-09 on, and --recording writes
    what import-fingerprints reads back.
    """
    from osmag_wifi_spec.errors import InsufficientDataError, OsmAgFileError, OsmAgModelError
    from osmag_wifi_spec.io.atomic import (
        check_distinct_outputs,
        check_writable,
        write_files_atomic,
    )
    from osmag_wifi_spec.localization.simulate import (
        SIMULATION_PREFIX,
        Physics,
        apply_survey,
        record_radios,
        simulate_survey,
    )
    from osmag_wifi_spec.model.wifi_edit import keep_off_openstreetmap, set_prefixed
    from osmag_wifi_spec.tools.common import load_map, warn_about

    recorded: tuple[Path, ...] = (recording / "scans.jsonl", recording / "poses.csv") if recording is not None else ()
    if recording is not None:
        _make_folder(recording)
    for path in (output, truth_out, *recorded):
        if path is not None:
            # Both, before the work and before either is written.
            check_writable(path, overwrite=overwrite, inputs=[map_file, aps])
    if truth_out is not None:
        try:
            check_distinct_outputs([output, truth_out])
        except OsmAgFileError:
            raise typer.BadParameter(f"{truth_out} is also the survey's output (-o)",
                                     param_hint="--truth-out") from None
    wanted = _levels(levels)
    m = load_map(map_file, written=True, warn=False)
    if wanted is not None and m.levels and not wanted <= set(m.levels):
        missing = wanted - set(m.levels)
        raise typer.BadParameter(f"{_join(missing)} {'is' if len(missing) == 1 else 'are'} not a level of "
                                 f"{map_file} ({_join(set(m.levels))})", param_hint="--levels")
    truth_map = load_map(aps, written=truth_out is not None, needs="AP", warn=False)
    truth = truth_map.access_points
    if not truth:
        raise OsmAgModelError("has no AP nodes", path=aps, hint="give the AP nodes the survey should hear")
    m.require_frame()
    warn_about(m, truth_map)
    if outline_wall_loss is not None and wall_loss == 0 and outline_wall_loss > 0:
        raise typer.BadParameter("needs a --wall-loss above 0 to relate the outline walls' loss to",
                                 param_hint="--outline-wall-loss")
    physics = Physics.of(rssi0=rssi0, n=exponent, wall_loss=wall_loss, floor_loss=floor_loss,
                         outline_wall_loss=outline_wall_loss, wall_spread=wall_spread, tx_offset_sd=tx_offsets,
                         rx_offset=rx_offset)
    try:
        survey = simulate_survey(m, truth, points=points, sigma=sigma, seed=seed, levels=wanted, physics=physics,
                                 corridors_only=corridors_only)
    except InsufficientDataError as exc:
        exc.with_path(map_file).with_hint("check --levels against the map's levels" if wanted
                                          else "map corridors as osmAG:areaType=corridor, or leave out "
                                          "--corridors-only" if corridors_only
                                          else "the map needs areas to drive through")
        raise
    removed_aps, removed_fps = apply_survey(m, survey)  # the survey carries no AP truth
    assert m.root is not None  # require_frame found it
    set_prefixed(m.root, SIMULATION_PREFIX, [
        *physics.tags(), (SIMULATION_PREFIX + "sigma", f"{sigma:g}"), (SIMULATION_PREFIX + "seed", str(seed)),
        (SIMULATION_PREFIX + "points", str(points)),
        (SIMULATION_PREFIX + "survey", "corridors" if corridors_only else "all")])
    if not allow_upload:
        keep_off_openstreetmap(m.document)
    walk_files = (_walks(m, truth, walks, output, sigma, seed, wanted, survey.field_levels, physics, overwrite)
                  if walks else {})
    outputs = {output: m.document.to_bytes(), **walk_files}
    if truth_out is not None:
        record_radios(truth, survey)
        if not allow_upload:
            keep_off_openstreetmap(truth_map.document)
        outputs[truth_out] = truth_map.document.to_bytes()
    if recording is not None:
        from osmag_wifi_spec.io.recording import poses_csv, scans_jsonl
        from osmag_wifi_spec.localization.simulate import survey_recording

        raw = survey_recording(m, survey)
        outputs[recorded[0]] = scans_jsonl(raw).encode("utf-8")
        outputs[recorded[1]] = poses_csv(raw).encode("utf-8")
    write_files_atomic(outputs, overwrite=overwrite)  # all renamed only once all are staged
    typer.echo("\n".join(_summary(output, survey, len(truth), sigma, seed, points, removed_aps, removed_fps,
                                  truth_out)))
    if recording is not None:
        typer.echo(f"  wrote the recording to {recorded[0]} and {recorded[1]}")
    if walks:
        made = len(walk_files) // 3
        typer.echo(f"  {plural(made, 'walk')} written beside it ({output.stem}.walk-K.jsonl, .truth.csv, .odometry.csv)"
                   + (f"; the map's paths hold {made}, not {walks}" if made < walks else ""))


#: Simulated walks start at this Unix time (s), an hour apart.
WALK_EPOCH_S = 1_760_000_000


def _walks(m: OsmAgMap, truth: list[AccessPoint], count: int, output: Path, sigma: float, seed: int,
           levels: set[int] | None, field_levels: tuple[int, ...], physics: Physics,
           overwrite: bool) -> dict[Path, bytes]:
    """The files of ``count`` simulated walks beside ``output``: scans, truth and odometry of each."""
    import numpy as np

    from osmag_wifi_spec.io.atomic import check_writable
    from osmag_wifi_spec.io.recording import Recording, poses_csv, scans_jsonl
    from osmag_wifi_spec.io.tracks import odometry_csv
    from osmag_wifi_spec.localization.simulate import simulate_walks

    out: dict[Path, bytes] = {}
    walks = simulate_walks(m, truth, count, sigma=sigma, seed=seed, levels=levels,
                           field_levels=field_levels, physics=physics)
    for k, w in enumerate(walks, 1):
        t = np.array([int((WALK_EPOCH_S + 3600 * k + s) * 1e9) for s in w.time_s.tolist()], dtype=np.int64)
        readings = [[(b, r, float(f)) for b, r, f in fp.readings] if fp is not None else []
                    for fp in w.fingerprints]
        # The truth is a recording's trajectory: the poses at the scans' times, on their levels.
        walked = Recording(t, readings, t, w.xy, np.array([m.elevation(int(v)) for v in w.level]), w.level,
                           np.full(len(t), np.nan))
        stem = f"{output.stem}.walk-{k}"
        files = {output.with_name(f"{stem}.jsonl"): scans_jsonl(walked).encode("utf-8"),
                 output.with_name(f"{stem}.truth.csv"): poses_csv(walked).encode("utf-8"),
                 output.with_name(f"{stem}.odometry.csv"): odometry_csv(t.tolist(), w.odometry.tolist())}
        for path in files:
            check_writable(path, overwrite=overwrite)
        out |= files
    return out


def _summary(output: Path, survey: SimulatedSurvey, n_aps: int, sigma: float, seed: int, points: int,
             removed_aps: int, removed_fps: int, truth_out: Path | None) -> list[str]:
    from osmag_wifi_spec.localization.simulate import MIN_SPACING_M

    prints = survey.fingerprints
    heard = sum(len(fp.readings) for fp in prints)
    levels_heard = len({fp.level for fp in prints})
    lines = [f"{output}: {plural(len(prints), 'fingerprint', grouped=False)} on "
             f"{plural(levels_heard, 'level', grouped=False)}, {plural(heard, 'reading', grouped=False)} "
             f"({heard / max(len(prints), 1):.0f} per fingerprint) from {plural(n_aps, 'AP', grouped=False)}, "
             f"sigma {sigma:g} dB, seed {seed}"
             + (f"; {plural(removed_aps, 'AP node', grouped=False)} of the map left out" if removed_aps else "")
             + (f"; its {plural(removed_fps, 'fingerprint', grouped=False)} replaced" if removed_fps else "")]
    if survey.positions < points:
        lines.append(f"  note: the map's paths hold {survey.positions} positions at most ({MIN_SPACING_M:g} m "
                     f"apart), not the {points} asked for")
    if len(prints) < survey.positions:
        lines.append(f"  note: {survey.positions - len(prints)} of {survey.positions} positions heard no AP, "
                     "so they gave no fingerprint")
    if truth_out is not None:
        lines.append(f"  wrote the simulated APs to {truth_out}")
    return lines


def _make_folder(folder: Path) -> None:
    """The --recording folder, made if missing (its parent must exist)."""
    from osmag_wifi_spec.errors import OsmAgFileError

    try:
        folder.mkdir(exist_ok=True)
    except FileNotFoundError:
        raise OsmAgFileError(f"folder {folder.parent} does not exist (create it first)", path=folder) from None
    except OSError as exc:
        raise OsmAgFileError(f"cannot make the folder: {exc.strerror or exc}", path=folder) from None


def _levels(text: str | None) -> set[int] | None:
    if text is None:
        return None
    try:
        wanted = {int(part) for part in text.split(",") if part.strip()}
    except ValueError:
        wanted = set()
    if not wanted:
        raise typer.BadParameter(f"{clip(text, quote=True)} is not a list of level numbers such as 1,2",
                                 param_hint="--levels")
    return wanted


def _join(numbers: set[int]) -> str:
    return clip(", ".join(str(n) for n in sorted(numbers)))
