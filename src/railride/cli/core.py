"""Core commands: ``modes``, ``rms``, ``optimize``, ``frf``, ``paper``."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import click

from ..errors import InputError
from ._common import (
    _band,
    _console,
    _counted,
    _emit,
    _filtering,
    _finite_x,
    _make_out,
    _quiet,
    _speed,
    _table,
    _track,
    _vehicle,
    band_options,
    damping_options,
    filter_options,
    json_option,
    main,
    track_options,
    vehicle_argument,
)


@main.command()
@vehicle_argument
@damping_options
@click.option("--shapes", is_flag=True,
              help="Also the undamped mode shapes (largest component scaled to 1).")
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Directory for modes.png: the car body deflection of each mode along x.")
@json_option
def modes(vehicle: Path | None, zeta_primary: float | None, zeta_secondary: float | None,
          shapes: bool, out: Path | None, as_json: bool) -> None:
    """Natural frequencies (undamped) and damped modes of VEHICLE (default: the paper's),
    bending modes of a flexible car body included."""
    import numpy as np

    from ..model import build_model
    from ..model import modes as compute_modes

    v = _vehicle(vehicle, zeta_primary, zeta_secondary)
    model = build_model(v)
    m = compute_modes(model)
    scaled = m.mode_shapes / np.max(np.abs(m.mode_shapes), axis=0, keepdims=True)
    files = [] if out is None else [_plot_modes(v, model, m, scaled, out)]
    if as_json:
        data: dict[str, Any] = {
            "natural_frequencies_hz": m.natural_frequencies_hz.tolist(),
            "mode_labels": list(m.labels),
            "damped_frequencies_hz": m.damped_frequencies_hz.tolist(),
            "damping_ratios": m.damping_ratios.tolist(),
            "files": [str(p) for p in files],
        }
        if shapes:
            data["coordinates"] = list(m.coordinates)
            data["mode_shapes"] = scaled.T.tolist()
        _emit(data)
        return
    rows = [[lab, f"{f:.4f}"] for lab, f in zip(m.labels, m.natural_frequencies_hz, strict=True)]
    _table(f"Undamped natural frequencies: {v.name}", ["dominant coordinate", "f [Hz]"], rows,
           [f"wrote {p}" for p in files])
    if shapes:
        _table("Undamped mode shapes (columns: modes by frequency; largest component 1)",
               ["coordinate"] + [f"{f:.3f} Hz" for f in m.natural_frequencies_hz],
               [[c] + [f"{val:+.3f}" for val in scaled[i]] for i, c in enumerate(m.coordinates)])
    rows = [
        [f"{f:.4f}", f"{z:.4f}"]
        for f, z in zip(m.damped_frequencies_hz, m.damping_ratios, strict=True)
    ]
    _table(
        f"Damped modes (zeta_b = {v.primary_damping_ratio:.3f}, "
        f"zeta_c = {v.secondary_damping_ratio:.3f})",
        ["damped f [Hz]", "damping ratio [-]"],
        rows,
    )


@main.command()
@vehicle_argument
@click.option("--speed-kmh", type=float, required=True, help="Speed [km/h].")
@click.option("--x", "xs", type=float, multiple=True, help="Car body position [m] (repeat).")
@click.option("--bogie-pitch", is_flag=True, help="Also the bogie pitch above the axle.")
@filter_options
@damping_options
@band_options
@track_options
@json_option
def rms(vehicle: Path | None, speed_kmh: float, xs: tuple[float, ...], bogie_pitch: bool,
        no_filtering: bool, filtering: str | None, zeta_primary: float | None,
        zeta_secondary: float | None, f_min: float, f_max: float | None,
        lambda_min: float | None, lambda_max: float | None, track_a: float | None,
        track_b: float | None, track_name: str, track_file: Path | None,
        track_params: tuple[str, ...], as_json: bool) -> None:
    """RMS vertical acceleration of the car body at each --x (and the bogie pitch)."""
    from ..spectra import rms as compute_rms

    speed = _speed(speed_kmh)
    v = _vehicle(vehicle, zeta_primary, zeta_secondary)
    band = _band(f_min, f_max, lambda_min, lambda_max)
    track = _track(track_a, track_b, track_name, track_file, track_params)
    mode = _filtering(no_filtering, filtering)
    x = _finite_x(xs)
    r = compute_rms(v, speed, x, band=band, track=track, filtering=mode, bogie_pitch=bogie_pitch)
    data: dict[str, Any] = {
        "speed_kmh": speed_kmh,
        "x_m": x,
        "rms_m_s2": r.carbody.tolist(),
        "rms_error_m_s2": r.carbody_error.tolist(),
        "band_hz": list(r.limits_hz),
        "filtering": r.filtering,
        "zeta_primary": v.primary_damping_ratio,
        "zeta_secondary": v.secondary_damping_ratio,
        "track": track.describe(),
    }
    if bogie_pitch:
        assert r.bogie_pitch is not None and r.bogie_pitch_error is not None
        data["bogie_pitch_rms_m_s2"] = float(r.bogie_pitch)
        data["bogie_pitch_rms_error_m_s2"] = float(r.bogie_pitch_error)
        data["notes"] = list(r.notes)
    if as_json:
        _emit(data)
        return
    rows = [
        [f"car body, x = {xi:g} m", f"{val:.5f}", f"{e:.1e}"]
        for xi, val, e in zip(x, r.carbody, r.carbody_error, strict=True)
    ]
    if r.bogie_pitch is not None and r.bogie_pitch_error is not None:
        rows.append(["bogie pitch above axle", f"{float(r.bogie_pitch):.5f}",
                     f"{float(r.bogie_pitch_error):.1e}"])
    _table(
        f"RMS acceleration at {speed_kmh:g} km/h, band [{r.limits_hz[0]:g}, "
        f"{r.limits_hz[1]:g}] Hz, filtering {r.filtering}",
        ["output", "RMS [m/s^2]", "error estimate [m/s^2]"],
        rows,
        list(r.notes),
    )


@main.command()
@vehicle_argument
@click.option("--speed-kmh", type=float, required=True, help="Speed [km/h].")
@click.option(
    "--target", required=True,
    help="primary (bogie pitch), centre, above-bogie, or x=X (car body at X m).",
)
@click.option("--bounds", type=(float, float), default=(0.0, 1.0), show_default=True,
              help="Search interval LO HI of the damping ratio.")
@click.option("--criterion", type=click.Choice(["rms", "wb", "wk", "sperling", "comfort"]),
              default="rms", show_default=True,
              help="What to minimise at a car body target: RMS, Wb- or Wk-weighted RMS, "
              "Sperling's Wz or EN 12299's N.")
@click.option("--wb", type=click.Choice(["Wb", "Wb-en12299"]), default="Wb", show_default=True,
              help="Parameter set of Wb for --criterion wb/comfort (docs/comfort.md).")
@click.option("--sperling-form", type=click.Choice(["amplitude", "rms"]), default="amplitude",
              show_default=True,
              help="Sperling's Wz = 4.42 a^0.3 (amplitude) or 3.98 a^0.3 (rms), for "
              "--criterion sperling.")
@filter_options
@damping_options
@band_options
@track_options
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Directory for a PNG and CSV of the curve behind the optimum.")
@json_option
def optimize(vehicle: Path | None, speed_kmh: float, target: str,
             bounds: tuple[float, float], criterion: str, wb: str, sperling_form: str,
             no_filtering: bool,
             filtering: str | None,
             zeta_primary: float | None, zeta_secondary: float | None, f_min: float,
             f_max: float | None, lambda_min: float | None, lambda_max: float | None,
             track_a: float | None, track_b: float | None, track_name: str,
             track_file: Path | None, track_params: tuple[str, ...], out: Path | None,
             as_json: bool) -> None:
    """The damping ratio minimising an RMS acceleration (--target)."""
    from ..optimize import BAND_SENSITIVITY_TOLERANCE, optimal_damping, parse_target
    from ..spectra import BOGIE_PITCH_NOTE

    speed = _speed(speed_kmh)
    v = _vehicle(vehicle, zeta_primary, zeta_secondary)
    band = _band(f_min, f_max, lambda_min, lambda_max)
    track = _track(track_a, track_b, track_name, track_file, track_params)
    mode = _filtering(no_filtering, filtering)
    try:
        tgt = parse_target(target, v)
    except InputError as err:
        raise InputError([("--target", m) for _, m in err.problems]) from None
    try:
        r = optimal_damping(v, speed, tgt, band=band, track=track, filtering=mode, bounds=bounds,
                            criterion=criterion, wb=wb, sperling_form=sperling_form)
    except InputError as err:  # a position comes from --target x=X here, not from --x
        raise InputError([("--target" if f == "x" else f, m) for f, m in err.problems]) from None
    raw = r.rms
    if criterion != "rms":  # the unweighted RMS at the optimum, beside the criterion
        from ..spectra import rms as compute_rms

        best = (v.with_damping_ratios(primary=r.damping_ratio) if tgt.varies == "primary"
                else v.with_damping_ratios(secondary=r.damping_ratio))
        raw = float(compute_rms(best, speed, [tgt.x], band=band, track=track,
                                filtering=mode).carbody[0])
    other_end: float | None = None
    if tgt.kind == "carbody" and tgt.x != 0:  # the mirror point at the other end
        from ..spectra import rms as compute_rms

        best = v.with_damping_ratios(secondary=r.damping_ratio)
        other_end = float(compute_rms(best, speed, [-tgt.x], band=band, track=track,
                                      filtering=mode).carbody[0])
    written = []
    if out is not None:
        written = _write_curve(out, r, v)
    data: dict[str, Any] = {
        "target": target,
        "criterion": criterion,
        "wb": wb,
        "sperling_form": sperling_form,
        "criterion_value": r.rms,
        "varies": tgt.varies,
        "optimal_damping_ratio": r.damping_ratio,
        "rms_m_s2": raw,
        "at_bound": r.at_bound,
        "other_damping_ratio": r.other_damping_ratio,
        "speed_kmh": speed_kmh,
        "band_hz": list(r.limits_hz),
        "filtering": r.filtering,
        "curve": {
            "damping_ratio": r.curve_damping_ratio.tolist(),
            "criterion_value": r.curve_rms.tolist(),
        },
        "files": [str(p) for p in written],
    }
    if criterion == "rms":
        data["curve"]["rms_m_s2"] = r.curve_rms.tolist()
    if tgt.kind == "carbody":
        data["x_m"] = tgt.x
    if other_end is not None:
        data["rms_at_minus_x_m_s2"] = other_end
    data["band_optima"] = [
        {"band_upper_limit": k, "optimal_damping_ratio": z} for k, z in r.band_optima.items()
    ]
    data["band_dependent"] = r.band_dependent
    data["notes"] = ([BOGIE_PITCH_NOTE] if tgt.kind == "primary" else []) + list(r.notes)
    if as_json:
        _emit(data)
        return
    other = "zeta_c" if tgt.varies == "primary" else "zeta_b"
    from ..comfort.vehicle import CRITERIA

    rows = [[tgt.label, f"{'zeta_b' if tgt.varies == 'primary' else 'zeta_c'} = "
             f"{r.damping_ratio:.4f}", f"{r.rms:.5f}", f"{raw:.5f}",
             f"{other} = {r.other_damping_ratio:.4f}"]]
    notes = list(data["notes"])
    if tgt.kind == "carbody":
        notes.insert(0, f"optimised at x = {tgt.x:g} m")
    if other_end is not None:
        notes.insert(1, f"at the other end, x = {-tgt.x:g} m, the RMS at this optimum is "
                        f"{other_end:.5f} m/s^2 ({(other_end / raw - 1) * 100:+.1f} %)")
    if r.at_bound:
        notes.append("the optimum lies on a bound of --bounds; widen them")
    if not r.band_dependent:
        shown = ", ".join(f"{z:.4f} with {k}" for k, z in r.band_optima.items() if z is not None)
        notes.append(f"band check: {shown}; the optimum does not depend on the band "
                     f"(within {BAND_SENSITIVITY_TOLERANCE:g})")
    notes += [f"wrote {p}" for p in written]
    _table(
        f"Optimal damping at {speed_kmh:g} km/h, band [{r.limits_hz[0]:g}, {r.limits_hz[1]:g}] "
        f"Hz, filtering {r.filtering}",
        ["target", "optimum", f"minimised: {CRITERIA[criterion][2]}", "RMS [m/s^2]", "held"],
        rows,
        notes,
    )


def _plot_modes(v: Any, model: Any, m: Any, scaled: Any, out: Path) -> Path:
    import numpy as np

    from ..plots import new_axes, save

    half = 0.5 * v.carbody_length if v.carbody_length is not None else v.a2 + v.a1
    x = np.linspace(-half, half, 201)
    keep = [model.index(c) for c in m.coordinates]
    rows = np.array([model.point_row("carbody", float(xi)) for xi in x])[:, keep]
    fig, ax = new_axes(figsize=(8, 4.5))
    for j, f in enumerate(m.natural_frequencies_hz):
        if not m.labels[j].startswith("carbody."):
            continue  # bogie modes hardly move the car body
        w = rows @ scaled[:, j]
        ax.plot(x, w / np.max(np.abs(w)), label=f"{f:.2f} Hz ({m.labels[j]})")
    for xb in (v.a2, -v.a2):
        ax.axvline(xb, color="k", lw=0.5, ls=":")
    ax.set_xlabel("x [m] (> 0: leading end; dotted: bogie pivots)")
    ax.set_ylabel("car body deflection, largest 1 [-]")
    ax.set_title(f"Undamped modes: {v.name}")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    _make_out(out)
    return save(fig, out / "modes.png")


def _write_curve(out: Path, r: Any, v: Any) -> list[Path]:
    import numpy as np

    from ..io import write_csv_atomic
    from ..plots import new_axes, save

    _make_out(out)
    column = {"rms": "rms_m_s2", "wb": "awb_rms_m_s2", "wk": "awk_rms_m_s2",
              "sperling": "sperling_wz", "comfort": "comfort_index_n"}[r.criterion]
    csv = write_csv_atomic(
        out / "optimum_curve.csv",
        ["damping_ratio", column],
        np.column_stack([r.curve_damping_ratio, r.curve_rms]),
    )
    from ..plots import design_label

    fig, ax = new_axes(figsize=(7, 4.2))
    r.plot(ax=ax, design=design_label(v, damping=False))
    return [csv, save(fig, out / "optimum_curve.png")]


@main.command()
@vehicle_argument
@click.option("--speed-kmh", type=float, required=True, help="Speed [km/h].")
@click.option("--x", "xs", type=float, multiple=True, help="Car body position [m] (repeat).")
@click.option("--bogie-pitch", is_flag=True, help="Also the bogie pitch above the axle.")
@click.option("--f-max", type=float, default=20.0, show_default=True, help="Upper frequency [Hz].")
@click.option("--points", type=int, default=2001, show_default=True, help="Frequency points.")
@filter_options
@damping_options
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Directory for frf.csv and frf.png.")
@json_option
def frf(vehicle: Path | None, speed_kmh: float, xs: tuple[float, ...], bogie_pitch: bool,
        f_max: float, points: int, no_filtering: bool, filtering: str | None,
        zeta_primary: float | None, zeta_secondary: float | None, out: Path | None,
        as_json: bool) -> None:
    """Frequency response |H| (acceleration magnification) of the car body at each --x."""
    import numpy as np

    from ..response import frequency_response

    speed = _speed(speed_kmh)
    v = _vehicle(vehicle, zeta_primary, zeta_secondary)
    from ..response import check_frequency_points
    from ..spectra import MAX_FREQUENCY_HZ

    if not math.isfinite(f_max) or not 0 < f_max <= MAX_FREQUENCY_HZ:
        raise InputError([("--f-max", f"must be a frequency > 0 and at most "
                           f"{MAX_FREQUENCY_HZ:g} Hz, got {f_max!r}")])
    if points < 2:
        raise InputError([("--points", f"must be >= 2, got {points!r}")])
    check_frequency_points(points, v, option="--points")
    mode = _filtering(no_filtering, filtering)
    x = _finite_x(xs)
    f = np.linspace(0.0, f_max, points)
    r = frequency_response(v, f, speed, x, bogie_pitch=bogie_pitch, filtering=mode)
    written: list[Path] = []
    if out is not None:
        from ..io import write_csv_atomic
        from ..plots import new_axes, save

        cols = ["frequency_hz"]
        data_cols = [f]
        for j, xi in enumerate(x):
            cols += [f"abs_x{xi:g}", f"phase_deg_x{xi:g}"]
            data_cols += [np.abs(r.carbody[:, j]), np.degrees(np.angle(r.carbody[:, j]))]
        if r.bogie_pitch is not None:
            cols += ["abs_bogie_pitch", "phase_deg_bogie_pitch"]
            data_cols += [np.abs(r.bogie_pitch), np.degrees(np.angle(r.bogie_pitch))]
        _make_out(out)
        written.append(write_csv_atomic(out / "frf.csv", cols, np.column_stack(data_cols)))
        from ..plots import design_label

        fig, ax = new_axes(figsize=(8, 4.5))
        r.plot(ax=ax, design=design_label(v))
        written.append(save(fig, out / "frf.png"))
    peaks = [
        [f"x = {xi:g} m", f"{f[int(np.argmax(np.abs(r.carbody[:, j])))]:.3f}",
         f"{np.abs(r.carbody[:, j]).max():.4f}"]
        for j, xi in enumerate(x)
    ]
    if as_json:
        payload: dict[str, Any] = {
            "frequency_hz": f.tolist(),
            "x_m": x,
            "abs": [np.abs(r.carbody[:, j]).tolist() for j in range(len(x))],
            "files": [str(p) for p in written],
        }
        if r.bogie_pitch is not None:
            payload["abs_bogie_pitch"] = np.abs(r.bogie_pitch).tolist()
        _emit(payload)
        return
    _table(
        f"Frequency response at {speed_kmh:g} km/h, filtering {r.filtering}",
        ["output", "peak at [Hz]", "peak |H| [-]"],
        peaks,
        [f"wrote {p}" for p in written],
    )


@main.command()
@click.option("--out", type=click.Path(file_okay=False, path_type=Path),
              default=Path("out/paper"), show_default=True, help="Directory for the figures.")
@click.option("--no-figures", is_flag=True, help="Only the table (no PNG files).")
@click.option("--no-band-study", is_flag=True,
              help="Skip the table of how the optima move with the integration band.")
@json_option
def paper(out: Path, no_figures: bool, no_band_study: bool, as_json: bool) -> None:
    """Reproduce the reference paper: published numbers beside computed ones, Figures 2-8."""
    import time

    # the figures are drawn by other processes, started first: those that need no
    # number while the numbers are computed, the others as their numbers arrive
    figures = None if no_figures else _PaperFigures.start(_make_out(out))
    try:
        from ..reproduction import _reproduce, _write_data, band_study

        with _counted("paper: numbers") as progress:
            rep, cmap = _reproduce(comfort=True, progress=progress)
        ext_files: list[Path] = []
        if figures is not None:
            # the costliest first (two colour maps with contours), so that the short
            # figures fill in at the end
            ext = _make_out(out / "extension")
            comfort_png = figures.submit(_plot_comfort_map, (cmap, ext / "comfort_map.png"))
            figures.submit_reproduction(rep)
            ext_files = [cmap.to_csv(ext / "comfort_map.csv")]
        study: dict[str, Any] = {}
        t0 = time.perf_counter()
        if not no_band_study:
            with _counted("band study: optima") as progress:
                study = band_study(progress=progress)
        study_seconds = time.perf_counter() - t0
        files: list[Path] = []
        written = _write_data(rep, out) if figures is not None else []
        if not as_json:  # the tables while the figures are drawn
            _paper_tables(rep, cmap, study, study_seconds)
        if figures is not None:
            with _counted("paper: figures") as progress:
                drawn = figures.wait(progress)
            ext_files += drawn.pop(comfort_png)
            figs = [p for paths in drawn.values() for p in paths]
            files = [*sorted(figs, key=lambda p: p.name), *written]
    finally:
        if figures is not None:
            figures.stop()
    if as_json:
        data = rep.to_json()
        data["extension"] = {
            "comfort_map": {
                "speed_kmh": cmap.speed_kmh.tolist(),
                "x_m": cmap.x.tolist(),
                "comfort_index_n": cmap.comfort_index_n.tolist(),
                "sperling_wz": cmap.sperling_wz.tolist(),
                "note": "beyond the paper: EN 12299 N = 6 a_wb (simplified) and Sperling Wz "
                "with the damping of Figure 8",
            },
            "files": [str(p) for p in ext_files],
        }
        if study:
            data["band_study"] = {
                label: {g: {str(k): v for k, v in d.items()} for g, d in groups.items()}
                for label, groups in study.items()
            }
        data["files"] = [str(p) for p in files]
        _emit(data)
        return
    if files and not _quiet():
        _console().print(f"wrote {len(files)} files to {out}/: "
                         + ", ".join(p.name for p in files) + "; and to "
                         f"{out}/extension/: " + ", ".join(p.name for p in ext_files),
                         soft_wrap=True)


def _paper_tables(rep: Any, cmap: Any, study: dict[str, Any], study_seconds: float) -> None:
    """The tables of ``railride paper``: the published numbers beside the computed ones,
    the band study (where ``study`` holds it) and the comfort map's summary."""
    import numpy as np

    rows = [
        [r.quantity, r.published_text, r.computed_text, r.difference_text, r.verdict]
        for r in rep.rows
    ]
    n_ok = sum(r.ok for r in rep.rows)
    _table(
        "Reproduction of Dumitriu, vertical suspension damping optimisation",
        ["quantity", "paper", "railride", "difference", "check"],
        rows,
        [
            f"{n_ok} of {len(rep.rows)} published numbers reproduced within tolerance; "
            f"computed in {rep.seconds:.1f} s",
            *rep.notes,
        ],
    )
    if study:
        srows = [
            [label]
            + [" / ".join(f"{groups[g][k]:.3f}" for k in (120, 180, 240)) for g in groups]
            for label, groups in study.items()
        ]
        srows.append(["published", "0.365 / 0.305 / 0.245", "0.240 / 0.220 / 0.180"])
        _table(
            "How the optima move with the integration band (120 / 180 / 240 km/h)",
            ["band", "primary zeta_b", "secondary zeta_c above bogie, filtering"],
            srows,
            [f"computed in {study_seconds:.1f} s; see docs/band.md"],
        )
    i_max = np.unravel_index(np.argmax(cmap.comfort_index_n), cmap.comfort_index_n.shape)
    _table(
        "Beyond the paper: Figure 8 in comfort terms (zeta_b 0.245, zeta_c 0.180)",
        ["x [m]", "N = 6 a_wb at 40 / 90 / 160 / 240 km/h", "Sperling Wz at 40 / 90 / 160 / 240"],
        [[f"{xv:+.1f}",
          " / ".join(f"{cmap.comfort_index_n[list(cmap.speed_kmh).index(s), j]:.3f}"
                     for s in (40.0, 90.0, 160.0, 240.0)),
          " / ".join(f"{cmap.sperling_wz[list(cmap.speed_kmh).index(s), j]:.2f}"
                     for s in (40.0, 90.0, 160.0, 240.0))]
         for j, xv in enumerate(cmap.x) if j % 2 == 0],
        [f"largest N {cmap.comfort_index_n[i_max]:.3f} ({_class(cmap.comfort_index_n[i_max])}) "
         f"at {cmap.speed_kmh[i_max[0]]:g} km/h, x = {cmap.x[i_max[1]]:+.1f} m; "
         "more: railride comfort, railride study comfort-map, railride study flexible"],
    )


def _plot_comfort_map(cmap: Any, path: Path) -> Path:
    """The comfort map's figure (``cmap.plot(path)``, on a canvas of its own rather than
    through pyplot), written to ``path`` [PNG]; returns the path."""
    from typing import cast

    from matplotlib.figure import Figure

    from .. import plots

    with plots.style():
        ax = plots._comfort_map(cmap, None, None, pyplot=False)
        return plots.save(cast(Figure, ax.get_figure()), path)


#: Stands for the reproduction in the figure jobs listed before it exists.
_PENDING = "railride.paper.pending"


#: Most processes drawing the paper's figures (eight jobs of 0.2-1 s each).
_MAX_DRAWING = 4


class _PaperFigures:
    """The figures of ``railride paper`` drawn by other processes while the numbers are
    computed.

    :meth:`start` forks a worker at once, which imports matplotlib, forks the others
    (sharing that import: one process for each processor, 2 to :data:`_MAX_DRAWING`) and
    draws the figures that need no number (Figures 2-4); the others are drawn as
    :meth:`submit_reproduction` and :meth:`submit` hand them over; :meth:`wait` returns
    every file. A job that fails, or whose process dies, is drawn again in this process,
    so that its error is raised here. With one processor (``workers`` 1), or without
    ``fork``, every figure is drawn here, in :meth:`wait`.

    Parameters
    ----------
    out : Path
        The directory of the figures.
    workers : int
        Processes drawing; 1: none, all drawn in this one.
    """

    def __init__(self, out: Path, workers: int) -> None:
        self.out = out
        self.jobs: list[tuple[Any, tuple[Any, ...]]] = []
        self.done: dict[int, list[Path]] = {}
        self.process: Any = None
        self.workers = workers
        self._frozen = False
        if workers > 1:
            import importlib
            import multiprocessing
            import os
            import sys

            # what this process needs for the numbers and the jobs' arguments need to be
            # unpickled (NumPy, the numerical modules), imported before the fork: the
            # drawing processes share it instead of importing it each
            for name in ("railride.reproduction", "railride.studies",
                         "railride.paper_figures"):
                importlib.import_module(name)
            ctx = multiprocessing.get_context("fork")
            self.tasks: Any = ctx.Queue()  # put without waiting for the workers
            self.tasks.cancel_join_thread()
            self.results: Any = ctx.SimpleQueue()
            sys.stdout.flush()
            sys.stderr.flush()
            # the objects so far out of the garbage collector's passes, here and in the
            # drawing processes, until stop(): a pass writes into every object it visits,
            # which copies each page the processes share (the recipe of the gc module's
            # documentation: gc.freeze() right before fork())
            import gc

            gc.freeze()
            self._frozen = True
            self.process = ctx.Process(target=self._first_worker,
                                       args=(self.tasks, self.results, os.getpid(),
                                             workers - 1))
            self.process.start()

    @staticmethod
    def _first_worker(tasks: Any, results: Any, parent: int, others: int) -> None:
        """The first drawing process: matplotlib imported and made ready to draw (fonts
        loaded, mathtext's parser built: :func:`railride.plots._warm_up`) and the objects
        made so far frozen out of the garbage collector's passes, before
        :func:`_figure_worker` forks the others, which share all of it; then
        :func:`_figure_worker`. The collector is off from the start (the import makes
        objects that live as long as the process; its passes during the import were
        about 8 % of the import's instructions): :func:`_figure_worker` collects
        after each figure instead."""
        import gc
        import importlib
        import signal

        signal.signal(signal.SIGINT, signal.SIG_IGN)  # the command's process handles ^C
        gc.disable()
        import matplotlib

        matplotlib.use("Agg", force=False)
        importlib.import_module("railride.paper_figures")
        from .. import plots

        plots._import_for_files()
        plots._warm_up()
        gc.collect()
        gc.freeze()
        _figure_worker(tasks, results, parent, others)

    @classmethod
    def start(cls, out: Path) -> _PaperFigures:
        """Start drawing into the directory ``out``: the figures that need no number."""
        import multiprocessing
        import os

        workers = min(os.cpu_count() or 1, _MAX_DRAWING)
        if "fork" not in multiprocessing.get_all_start_methods():
            workers = 1
        self = cls(out, workers)
        for fn, args in self._paper_jobs(_PENDING):
            if not any(a is _PENDING for a in args):
                self.submit(fn, args)
        return self

    def _paper_jobs(self, rep: Any) -> list[tuple[Any, tuple[Any, ...]]]:
        """The figures of :mod:`railride.paper_figures` as ``(function, arguments)``, or
        one job of its ``write_all`` where it does not list them."""
        from .. import paper_figures

        jobs = getattr(paper_figures, "_jobs", None)
        if jobs is None:
            return [] if rep is _PENDING else [(_write_all, (rep, self.out))]
        return [(fn, tuple(args)) for fn, args in jobs(rep, self.out)]

    def submit(self, fn: Any, args: tuple[Any, ...]) -> int:
        """Draw ``fn(*args)`` (which returns a path or a list of paths); returns the
        job's number."""
        self.jobs.append((fn, args))
        if self.process is not None:
            self.tasks.put((len(self.jobs) - 1, fn, args))
        return len(self.jobs) - 1

    def submit_reproduction(self, rep: Any) -> None:
        """Draw the figures that need the reproduction ``rep``."""
        for fn, args in self._paper_jobs(rep):
            if any(a is rep for a in args):
                self.submit(fn, args)

    def wait(self, progress: Callable[[int, int], None] | None = None
             ) -> dict[int, list[Path]]:
        """Every job's files by job number; ``progress(done, total)`` as the jobs end."""

        def count() -> None:
            if progress is not None:
                progress(len(self.done), len(self.jobs))

        count()
        if self.process is not None:
            from multiprocessing.connection import wait

            for _ in range(self.workers):
                self.tasks.put(None)  # one stop for each drawing process
            while len(self.done) < len(self.jobs):
                if self.results.empty():
                    if not self.process.is_alive() and self.results.empty():
                        break  # the workers have gone: what they left is drawn here
                    # asleep until a result arrives or the first worker ends (the queue's
                    # reading end, as concurrent.futures.ProcessPoolExecutor waits on it)
                    wait([self.results._reader, self.process.sentinel])
                    continue
                i, paths = self.results.get()
                # failed there: drawn again here, to raise its error
                self.done[i] = paths if paths is not None else _run_figure(*self.jobs[i])
                count()
            self.process.join()
            self.process = None
        for i, (fn, args) in enumerate(self.jobs):
            if i not in self.done:
                self.done[i] = _run_figure(fn, args)
                count()
        return dict(self.done)

    def stop(self) -> None:
        """End the drawing processes where :meth:`wait` has not (an error here), and
        give the objects frozen at the start back to the garbage collector."""
        if self.process is not None:
            self.process.terminate()  # the first worker ends the others first
            self.process.join()
            self.process = None
        if self._frozen:
            import gc

            gc.unfreeze()
            self._frozen = False


def _run_figure(fn: Any, args: tuple[Any, ...]) -> list[Path]:
    """``fn(*args)``: the paths of the files it wrote."""
    result = fn(*args)
    if isinstance(result, list | tuple):
        return [Path(p) for p in result]
    return [Path(result)]


def _write_all(rep: Any, out: Path) -> list[Path]:
    from ..paper_figures import write_all

    return write_all(rep, out, workers=1)


def _figure_worker(tasks: Any, results: Any, parent: int, others: int) -> None:
    """Draw the jobs ``(number, function, arguments)`` of ``tasks`` until a ``None``,
    putting ``(number, paths)`` on ``results`` (``paths`` ``None`` where the job failed).

    With ``others`` > 0 (the first worker) import matplotlib, then fork ``others`` more
    workers, and end them when ended; every worker stops when its parent ``parent`` (a
    process id) has gone.
    """
    import gc
    import os
    import queue
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the command's process handles ^C
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    forked: list[Any] = []
    if others > 0:  # imported once, before the forks
        import importlib
        import multiprocessing

        import matplotlib

        matplotlib.use("Agg", force=False)
        # not pyplot: the paper's figures are drawn on canvases of their own
        importlib.import_module("railride.paper_figures")
        ctx = multiprocessing.get_context("fork")
        for _ in range(others):
            forked.append(ctx.Process(target=_figure_worker,
                                      args=(tasks, results, os.getpid(), 0), daemon=True))
            forked[-1].start()

        def end(*_: Any) -> None:
            for p in forked:
                p.terminate()
            for p in forked:
                p.join(5.0)
            os._exit(1)

        signal.signal(signal.SIGTERM, end)
    while True:
        try:
            task = tasks.get(timeout=0.5)
        except queue.Empty:
            if os.getppid() != parent:
                break
            continue
        if task is None:
            break
        i, fn, args = task
        try:
            paths: list[Path] | None = _run_figure(fn, args)
        except Exception:  # drawn again by the command's process, which reports it
            paths = None
        results.put((i, paths))
        if not gc.isenabled():  # the figure's cycles, with the collector off
            gc.collect()
    for p in forked:
        p.join()


def _class(n: float) -> str:
    from ..comfort.en12299 import comfort_class

    return comfort_class(float(n))


