"""The netCDF files railride writes follow the CF conventions (railride.io), one style for
the sweep cube and the time histories, checked with cf-xarray and pint's unit parser."""

from __future__ import annotations

import pytest

import railride
from cli_helpers import run_json

xr = pytest.importorskip("xarray")
cf_xarray = pytest.importorskip("cf_xarray")
cf_units = pytest.importorskip("cf_xarray.units")


def _check_cf(ds, title_word: str) -> None:
    """Every coordinate and data variable has a UDUNITS unit (parsed by cf-xarray's
    registry) and a long name; the global attributes of CF section 2.6 are there; the data
    variables are compressed."""
    assert ds.attrs["Conventions"] == "CF-1.10"
    assert title_word in ds.attrs["title"]
    assert ds.attrs["source"].startswith(f"railride {railride.__version__}")
    assert ds.attrs["railride_version"] == railride.__version__
    assert "railride" in ds.attrs["history"]
    assert ds.attrs["references"]
    for name in [*ds.coords, *ds.data_vars]:
        attrs = ds[name].attrs
        assert attrs.get("long_name"), name
        unit = cf_units.units.Unit(attrs["units"])  # raises on a unit CF does not know
        assert unit is not None
    for name in ds.data_vars:
        enc = ds[name].encoding
        assert enc.get("compression") == "gzip" or enc.get("zlib") is True, (name, enc)
        assert enc.get("shuffle") is True, (name, enc)


def test_sweep_cube_is_cf(tmp_path) -> None:
    out = tmp_path / "cube.nc"
    run_json("sweep", "--speed-kmh", "80:160:3", "--zeta-primary", "0.2:0.4:2",
             "--zeta-secondary", "0.1:0.3:2", "--x", "0", "--x", "9.6", "--out", out)
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        _check_cf(ds, "sweep")
        assert ds["speed_kmh"].attrs["units"] == "km h-1"
        assert ds["zeta_primary"].attrs["units"] == "1"
        assert ds["rms_m_s2"].attrs["units"] == "m s-2"
        # pint reads km h-1 as a speed: 36 km/h is 10 m/s
        q = 36 * cf_units.units.Unit(ds["speed_kmh"].attrs["units"])
        assert q.to("m/s").magnitude == pytest.approx(10.0, rel=1e-12)
        # the values are the API's (the cube converges to 1e-6)
        v = railride.paper_vehicle().with_damping_ratios(0.2, 0.1)
        r = railride.rms(v, 80 / 3.6, [9.6], rtol=1e-9)
        cell = ds["rms_m_s2"].sel(speed_kmh=80.0, zeta_primary=0.2, zeta_secondary=0.1,
                                  x_m=9.6)
        assert float(cell) == pytest.approx(r.carbody[0], rel=1e-5)
        assert ds.sizes == {"speed_kmh": 3, "zeta_primary": 2, "zeta_secondary": 2, "x_m": 2}


def test_simulation_histories_are_cf(tmp_path) -> None:
    out = tmp_path / "sim"
    run_json("simulate", "--speed-kmh", "120", "--length-m", "500", "--seed", "3", "--x", "0",
             "--out", out, "--format", "netcdf")
    with xr.open_dataset(out / "histories.nc", engine="h5netcdf") as ds:
        _check_cf(ds, "simulate")
        # cf-xarray finds the time axis by its CF attributes
        assert ds.cf.axes["T"] == ["time"]
        assert ds.cf.standard_names["time"] == ["time"]
        assert ds["carbody_acceleration"].attrs["units"] == "m s-2"
        t = ds["time"].values
        assert t[0] == pytest.approx(0.0, abs=1e-12)
        assert t[-1] == pytest.approx(500 / (120 / 3.6), rel=1e-2)
