"""``railride export`` (the state-space system) and ``railride study control``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from ..errors import InputError
from ._common import (
    _band,
    _emit,
    _speed,
    _status,
    _table,
    _track,
    _vehicle,
    band_options,
    damping_options,
    json_option,
    main,
    track_options,
    vehicle_argument,
)

#: ``railride.control.statespace.OUTPUT_KINDS`` and ``FORMATS``, written out so that
#: building the command line imports no numerical module.
OUTPUT_KINDS = ("acceleration", "bogie_pitch", "deflection", "damper_force")
FORMATS = ("mat", "npz", "json")


def _renamed(err: InputError, names: dict[str, str]) -> InputError:
    return InputError([(names.get(f, f), m) for f, m in err.problems])


@main.command("export")
@vehicle_argument
@click.option("--out", type=click.Path(dir_okay=False, path_type=Path), required=True,
              help="The file to write (.mat, .npz or .json).")
@click.option("--format", "fmt", type=click.Choice(FORMATS), default=None,
              help="File format: mat (MATLAB, scipy.io.savemat), npz or json (default: "
              "from the suffix of --out).")
@click.option("--outputs", default=",".join(OUTPUT_KINDS), show_default=True,
              help="Kinds of output, comma separated: acceleration (car body at each --x), "
              "bogie_pitch, deflection, damper_force.")
@click.option("--x", "xs", type=float, multiple=True,
              help="Car body position [m] of an acceleration output (repeat; default: the "
              "centre and above both bogies).")
@click.option("--actuators", is_flag=True,
              help="Add an actuator force input in parallel with each secondary suspension.")
@click.option("--speed-kmh", type=float, default=None,
              help="Also write the track at this speed as a state-space model (shaping "
              "filter and Padé delays) and report its RMS errors [km/h].")
@click.option("--pade-order", type=int, default=6, show_default=True,
              help="Order of the Padé approximant of each axle delay (with --speed-kmh).")
@click.option("--filter-order", type=int, default=4, show_default=True,
              help="Poles of the shaping filter fitted to the track PSD (with --speed-kmh).")
@damping_options
@band_options
@track_options
@json_option
def export_command(vehicle: Path | None, out: Path, fmt: str | None, outputs: str,
                   xs: tuple[float, ...], actuators: bool, speed_kmh: float | None,
                   pade_order: int, filter_order: int, zeta_primary: float | None,
                   zeta_secondary: float | None, f_min: float, f_max: float | None,
                   lambda_min: float | None, lambda_max: float | None,
                   track_a: float | None, track_b: float | None, track_name: str,
                   track_file: Path | None, track_params: tuple[str, ...],
                   as_json: bool) -> None:
    """Write VEHICLE's state-space matrices A, B, C, D with the names and units of its
    states, inputs and outputs (python-control's conventions; docs/control.md)."""
    from ..control.statespace import statespace
    from ..control.track import pade_error, track_model

    v = _vehicle(vehicle, zeta_primary, zeta_secondary)
    kinds = [k.strip() for k in outputs.split(",") if k.strip()]
    fmt = fmt or out.suffix.lstrip(".").lower()
    if fmt not in FORMATS:
        raise InputError([("--format", f"give one of {', '.join(FORMATS)} (or a suffix "
                                       f".mat, .npz, .json on --out), got {fmt!r}")])
    band = _band(f_min, f_max, lambda_min, lambda_max)
    track = _track(track_a, track_b, track_name, track_file, track_params)
    x = list(xs) if xs else [0.0, v.a2, -v.a2]
    try:
        ss = statespace(v, kinds, x=x, actuators=actuators)
    except InputError as err:
        raise _renamed(err, {"outputs": "--outputs", "x": "--x"}) from None
    tm = None
    data: dict[str, Any] = {
        "file": str(out), "format": fmt, "states": list(ss.states),
        "inputs": list(ss.inputs), "outputs": list(ss.outputs),
        "output_units": list(ss.output_units),
    }
    rows = [["states", str(len(ss.states))], ["inputs", ", ".join(ss.inputs)],
            ["outputs", str(len(ss.outputs))]]
    if speed_kmh is not None:
        speed = _speed(speed_kmh)
        names = {"pade_order": "--pade-order", "filter_order": "--filter-order",
                 "orders": "--pade-order"}
        with _status("the track model and its Padé errors"):
            try:
                tm = track_model(ss.axle_positions, speed, track=track,
                                 pade_order=pade_order, filter_order=filter_order, band=band)
                orders = sorted({o for o in (1, 2, 4, 8, 16) if o < pade_order}
                                | {pade_order})
                pe = pade_error(ss, speed, orders, band=band, track=track)
            except InputError as err:
                raise _renamed(err, names) from None
        k = list(pe.orders).index(pade_order)
        data |= {
            "speed_kmh": speed_kmh, "pade_order": pade_order,
            "track_states": int(tm.a.shape[0]),
            "shaping_fit_error_db": tm.shaping.fit_error_db,
            "shaping_variance_error": tm.shaping.variance_error,
            "pade_orders": pe.orders.tolist(),
            "exact_rms": pe.exact_rms.tolist(),
            "pade_rms_error": pe.rms_error.tolist(),
            "pade_difference_rms": pe.difference_rms.tolist(),
        }
        rows += [["track model states", str(tm.a.shape[0])],
                 ["shaping filter fit error", f"{tm.shaping.fit_error_db:.3g} dB RMS, "
                  f"variance {100 * tm.shaping.variance_error:+.3g} %"]]
        acc = [i for i, u in enumerate(ss.output_units) if u == "m/s^2"]
        for i in acc:
            rows.append([f"Padé {pade_order}: RMS of {ss.outputs[i]}",
                         f"{pe.pade_rms[k, i]:.5g} m/s^2 against {pe.exact_rms[i]:.5g} "
                         f"exact ({100 * pe.rms_error[k, i]:+.3g} %)"])
    with _status(f"writing {out}"):
        ss.save(out, fmt, track=tm)
    if as_json:
        _emit(data)
        return
    _table(f"State space of {v.name}", ["quantity", "value"], rows, [f"wrote {out}"])
