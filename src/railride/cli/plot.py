"""``railride plot``: a picture of a sweep cube (``railride sweep --out CUBE.nc``)."""

from __future__ import annotations

import json
from pathlib import Path

import click

from ..errors import InputError
from ._common import _emit, _make_out, _table, json_option, main

#: The cube's coordinates, in the order ``railride sweep`` writes them.
_DIMS = ("speed_kmh", "zeta_primary", "zeta_secondary", "x_m")


@main.command()
@click.argument("cube", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--var", "variable", default="rms_m_s2", show_default=True,
              help="Variable to draw: rms_m_s2, awb_rms_m_s2, comfort_index_n or "
              "bogie_pitch_rms_m_s2.")
@click.option("--x", "x", type=float, default=None,
              help="Car body position [m] (the nearest in the cube); needed where the cube "
              "holds several.")
@click.option("--fix", "fixes", multiple=True, metavar="NAME=VALUE",
              help="Hold a coordinate at its value nearest VALUE (repeat): speed_kmh, "
              "zeta_primary, zeta_secondary. Two coordinates must stay free.")
@click.option("--axes", "axes", nargs=2, default=None, metavar="H V",
              help="The free coordinates on the horizontal and vertical axes (default: in "
              "the cube's order).")
@click.option("--out", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="PNG file (default: CUBE's name with _VAR.png, beside it).")
@json_option
def plot(cube: Path, variable: str, x: float | None, fixes: tuple[str, ...],
         axes: tuple[str, str] | None, out: Path | None, as_json: bool) -> None:
    """A heat map of any two coordinates of a sweep cube, with the optimum line marked."""
    import numpy as np
    import xarray as xr

    from ..plots import new_axes, plot_sweep_heatmap, save

    if not cube.is_file():
        raise InputError([("CUBE", f"file not found: {str(cube)!r}")])
    try:
        ds = xr.open_dataset(cube, engine="h5netcdf")
    except (OSError, ValueError) as err:
        raise InputError([("CUBE", f"not a netCDF file of railride sweep: {str(cube)!r} "
                                   f"({err})")]) from None
    with ds:
        try:
            vehicle = json.loads(ds.attrs.get("vehicle", "{}")).get("name")
        except (TypeError, ValueError, AttributeError):
            vehicle = None
        if variable not in ds.data_vars:
            raise InputError([("--var", f"must be one of {', '.join(map(str, ds.data_vars))}, "
                                        f"got {variable!r}")])
        da = ds[variable]
        dims = [str(d) for d in da.dims]
        chosen: dict[str, float] = {}
        for text in fixes:
            name, sep, value = text.partition("=")
            name = name.strip()
            if not sep or name not in dims or name == "x_m":
                raise InputError([("--fix", f"must be NAME=VALUE with NAME one of "
                                            f"{', '.join(d for d in dims if d != 'x_m')}, "
                                            f"got {text!r}")])
            if name in chosen:
                raise InputError([("--fix", f"{name} is fixed twice, got {text!r} after "
                                            f"{name}={chosen[name]:g}")])
            try:
                chosen[name] = float(value)
            except ValueError:
                raise InputError([("--fix", f"VALUE must be a number, got {text!r}")]) from None
        if "x_m" in da.dims:
            if x is None and da.sizes["x_m"] > 1:
                raise InputError([("--x", "is needed: the cube holds the points "
                                          f"{da['x_m'].values.tolist()} m")])
            chosen["x_m"] = float(da["x_m"].values[0]) if x is None else x
        for key, pos in chosen.items():
            if not np.isfinite(pos):
                raise InputError([("--x" if key == "x_m" else "--fix",
                                   f"must be finite, got {pos!r}")])
        da = da.sel(chosen, method="nearest")
        free = [str(d) for d in da.dims if da.sizes[d] > 1]
        if axes is not None:
            if sorted(axes) != sorted(free):
                raise InputError([("--axes", f"must name the free coordinates {free}, "
                                             f"got {list(axes)}")])
            free = list(axes)
        if len(free) != 2:
            raise InputError([("--fix", f"two coordinates must stay free, not {len(free)} "
                                        f"({', '.join(free) or 'none'}): fix the others with "
                                        "--fix NAME=VALUE")])
        da = da.squeeze().transpose(*free).load()
    target = out if out is not None else cube.with_name(f"{cube.stem}_{variable}.png")
    if target.resolve() == cube.resolve():
        raise InputError([("--out", f"must not be the cube itself: {str(target)!r}")])
    _make_out(target.parent)
    fig, ax = new_axes(figsize=(7, 4.5))
    plot_sweep_heatmap(da, ax=ax, design=vehicle)
    save(fig, target)
    held = {str(k): float(v.values) for k, v in da.coords.items() if v.ndim == 0}
    data = {"cube": str(cube), "variable": variable, "axes": free, "fixed": held,
            "files": [str(target)]}
    if as_json:
        _emit(data)
        return
    _table(f"Heat map of {variable}", ["quantity", "value"],
           [["horizontal", free[0]], ["vertical", free[1]],
            *[[f"held {k}", f"{v:g}"] for k, v in held.items()]],
           [f"wrote {target}"], results=False)
