"""``railride sweep``: a (speed x damping x point) cube to a netCDF file."""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path
from typing import NoReturn

import click

from ..errors import InputError
from ._common import (
    _band,
    _counted,
    _emit,
    _fail,
    _filtering,
    _finite_x,
    _table,
    _track,
    _vehicle,
    band_options,
    filter_options,
    json_option,
    main,
    track_options,
    vehicle_argument,
)


@main.command()
@vehicle_argument
@click.option("--speed-kmh", "speeds", required=True,
              help="Speeds [km/h]: A:B:N (N values from A to B) or one value.")
@click.option("--zeta-primary", "zp", required=True,
              help="Primary damping ratios [-]: A:B:N or one value.")
@click.option("--zeta-secondary", "zs", required=True,
              help="Secondary damping ratios [-]: A:B:N or one value.")
@click.option("--x", "xs", type=float, multiple=True, help="Car body position [m] (repeat).")
@filter_options
@band_options
@track_options
@click.option("--out", type=click.Path(dir_okay=False, path_type=Path), required=True,
              help="netCDF file (written atomically; FILE.lock and FILE.parts/ while the sweep "
              "runs, docs/reliability.md).")
@click.option("--workers", type=int, default=None,
              help="Local threads (default: one per core).")
@click.option("--scheduler", default=None,
              help="Dask scheduler address tcp://host:port, or a scheduler JSON file.")
@click.option("--resume", is_flag=True,
              help="Continue a killed sweep from its finished blocks (same --block); a "
              "finished FILE of the same sweep is read, not recomputed.")
@click.option("--block", type=int, default=None,
              help="Designs per block [default: an eighth of the designs (a 2 x workers-th "
              "where less), 50 to 500].")
@click.option("--rtol", type=float, default=1e-6, show_default=True,
              help="Convergence of the quadrature at the least damped design.")
@json_option
def sweep(vehicle: Path | None, speeds: str, zp: str, zs: str, xs: tuple[float, ...],
          no_filtering: bool, filtering: str | None, f_min: float, f_max: float | None,
          lambda_min: float | None, lambda_max: float | None, track_a: float | None,
          track_b: float | None, track_name: str, track_file: Path | None,
          track_params: tuple[str, ...], out: Path, workers: int | None, scheduler: str | None,
          resume: bool, block: int | None, rtol: float, as_json: bool) -> None:
    """RMS (car body at each --x, bogie pitch) and comfort over a speed x zeta_primary x
    zeta_secondary cube; A:B:N means N values from A to B inclusive."""
    import numpy as np

    from ..sweep import SweepSpec, converged_level, parse_range, run_sweep

    sp = parse_range(speeds, "--speed-kmh")
    if np.any(sp <= 0):
        raise InputError([("--speed-kmh", f"speeds must be > 0, got {speeds!r}")])
    zpa, zsa = parse_range(zp, "--zeta-primary"), parse_range(zs, "--zeta-secondary")
    for name, arr, text in (("--zeta-primary", zpa, zp), ("--zeta-secondary", zsa, zs)):
        if np.any(arr <= 0):
            raise InputError([(name, f"damping ratios must be > 0, got {text!r}")])
    for name, value in (("--workers", 1 if workers is None else workers),
                        ("--block", 1 if block is None else block)):
        if value < 1:
            raise InputError([(name, f"must be >= 1, got {value!r}")])
    if not 0 < rtol <= 0.1:
        raise InputError([("--rtol", f"must be a tolerance > 0 and at most 0.1, got {rtol!r}")])
    if out.suffix not in (".nc", ".nc4", ".netcdf"):
        raise InputError([("--out", f"must be a netCDF file name (.nc), got {str(out)!r}")])
    v = _vehicle(vehicle, None, None)
    band = _band(f_min, f_max, lambda_min, lambda_max)
    track = _track(track_a, track_b, track_name, track_file, track_params)
    spec = SweepSpec(vehicle=v, speed_kmh=sp, zeta_primary=zpa, zeta_secondary=zsa,
                     x=np.asarray(_finite_x(xs)), band=band, track=track,
                     filtering=_filtering(no_filtering, filtering))
    t0 = time.perf_counter()
    spec = dataclasses.replace(spec, level=converged_level(spec, rtol))
    try:
        with _counted("sweep: blocks") as progress:
            ds = run_sweep(spec, out, block=block, workers=workers, scheduler=scheduler,
                           resume=resume, progress=progress)
    except KeyboardInterrupt as err:
        _interrupted(err)
    seconds = time.perf_counter() - t0
    data = {
        "file": str(out),
        "dims": {k: int(n) for k, n in ds.sizes.items()},
        "designs": spec.n_designs,
        "quadrature_level": spec.level,
        "seconds": seconds,
        "rms_m_s2_min": float(ds.rms_m_s2.min()),
        "rms_m_s2_max": float(ds.rms_m_s2.max()),
    }
    if as_json:
        _emit(data)
        return
    _table(f"Sweep written to {out}", ["quantity", "value"],
           [["cube (speed x zeta_primary x zeta_secondary x x)",
             " x ".join(str(n) for n in ds.rms_m_s2.shape)],
            ["car body RMS range [m/s^2]",
             f"{data['rms_m_s2_min']:.4f} - {data['rms_m_s2_max']:.4f}"],
            ["quadrature level", str(spec.level)], ["time [s]", f"{seconds:.1f}"]])


def _interrupted(err: KeyboardInterrupt) -> NoReturn:
    """Ctrl-C: one line saying what is kept (and the error object under --json), exit
    status 130 (128 + SIGINT)."""
    from ..sweep import SweepInterrupted

    text = "interrupted"
    if isinstance(err, SweepInterrupted) and err.parts is not None:
        text = (f"interrupted after {err.done} of {err.total} blocks (kept in {err.parts}); "
                "the same command with --resume continues")
    _fail(text, code=130)
