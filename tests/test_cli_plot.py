"""``railride plot``: a heat map of a sweep cube, against the cube's own numbers."""

from __future__ import annotations

import json

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

import railride
from cli_helpers import assert_nothing_written, assert_refused, invoke
from railride.sweep import SweepSpec, parse_range, run_sweep

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def cube(tmp_path_factory):
    path = tmp_path_factory.mktemp("cube") / "small.nc"
    spec = SweepSpec(vehicle=railride.paper_vehicle(), speed_kmh=parse_range("80:160:3"),
                     zeta_primary=parse_range("0.2:0.4:3"),
                     zeta_secondary=parse_range("0.05:0.4:8"), x=np.array([0.0, 9.6]))
    ds = run_sweep(spec, path, block=50)
    return path, ds


def test_heatmap_draws_the_slice_and_its_optimum_line(cube):
    import matplotlib.pyplot as plt

    from railride.plots import plot_sweep_heatmap

    _, ds = cube
    da = ds["rms_m_s2"].sel(zeta_primary=0.3, x_m=9.6, method="nearest").transpose(
        "speed_kmh", "zeta_secondary")
    ax = plot_sweep_heatmap(da)
    assert ax.get_xlabel() == "speed [km/h]"
    assert "zeta_c" in ax.get_ylabel() and "[-]" in ax.get_ylabel()
    line = ax.get_lines()[0]
    # the optimum line: the minimising zeta_c of the cube at every speed
    want = da["zeta_secondary"].values[np.argmin(da.values, axis=1)]
    np.testing.assert_allclose(line.get_ydata(), want, rtol=0, atol=0)
    np.testing.assert_allclose(line.get_xdata(), da["speed_kmh"].values)
    assert "x = 9.6 m" in ax.get_title()
    colorbar = ax.figure.axes[-1]
    assert "RMS acceleration" in colorbar.get_ylabel() and "m/s" in colorbar.get_ylabel()
    plt.close("all")


def test_heatmap_is_smooth_through_the_cube_values(cube):
    import matplotlib.pyplot as plt
    from matplotlib.contour import ContourSet

    from railride.plots import FINE_POINTS, plot_sweep_heatmap

    _, ds = cube
    da = ds["rms_m_s2"].sel(zeta_primary=0.3, x_m=9.6, method="nearest").transpose(
        "speed_kmh", "zeta_secondary")
    ax = plot_sweep_heatmap(da)
    image = ax.images[0].get_array()  # (vertical, horizontal) on the fine display grid
    assert image.shape == (FINE_POINTS, FINE_POINTS)
    # its corners are the cube's corner values, and it stays within the cube's range
    z = da.values
    np.testing.assert_allclose([image[0, 0], image[0, -1], image[-1, 0], image[-1, -1]],
                               [z[0, 0], z[-1, 0], z[0, -1], z[-1, -1]], rtol=1e-12)
    assert image.min() >= z.min() * (1 - 1e-12) and image.max() <= z.max() * (1 + 1e-12)
    contours = [c for c in ax.collections if isinstance(c, ContourSet)]
    assert contours and all(len(c.levels) >= 1 for c in contours)
    plt.close("all")


def test_cli_plot_writes_a_png(cube, tmp_path):
    path, _ = cube
    out = tmp_path / "map.png"
    r = invoke("plot", path, "--x", "9.6", "--fix", "zeta_primary=0.3", "--out", out, "--json")
    assert r.exit_code == 0, r.output
    data = json.loads(r.stdout)
    assert data["axes"] == ["speed_kmh", "zeta_secondary"]
    assert data["fixed"] == pytest.approx({"zeta_primary": 0.3, "x_m": 9.6}, rel=1e-12)
    assert out.read_bytes()[:8] == PNG_MAGIC
    swapped = invoke("plot", path, "--x", "0", "--fix", "speed_kmh=120", "--axes",
                     "zeta_secondary", "zeta_primary", "--out", tmp_path / "b.png", "--json")
    assert json.loads(swapped.stdout)["axes"] == ["zeta_secondary", "zeta_primary"]


@pytest.mark.parametrize(("args", "needles"), [
    (["--x", "9.6"], ["--fix", "two coordinates must stay free", "3"]),
    (["--fix", "zeta_primary=0.3"], ["--x", "is needed"]),
    (["--x", "9.6", "--fix", "bogus=1"], ["--fix", "bogus"]),
    (["--x", "9.6", "--fix", "zeta_primary=abc"], ["--fix", "number"]),
    (["--x", "9.6", "--fix", "zeta_primary=0.3", "--var", "nope"], ["--var", "nope"]),
    (["--x", "9.6", "--fix", "zeta_primary=0.3", "--axes", "x_m", "speed_kmh"], ["--axes"]),
])
def test_cli_plot_bad_input(cube, tmp_path, args, needles):
    path, _ = cube
    out = tmp_path / "o"
    r = invoke("plot", path, *args, "--out", out / "map.png")
    assert_refused(r, *needles, exit_code=1)
    assert_nothing_written(out)


def test_cli_plot_refuses_to_overwrite_the_cube(cube):
    path, _ = cube
    before = path.read_bytes()
    r = invoke("plot", path, "--x", "9.6", "--fix", "zeta_primary=0.3", "--out", path)
    assert_refused(r, "--out", "cube itself", exit_code=1)
    assert path.read_bytes() == before


def test_cli_plot_missing_or_foreign_file(tmp_path):
    assert_refused(invoke("plot", tmp_path / "none.nc"), "CUBE", "not found", exit_code=1)
    junk = tmp_path / "junk.nc"
    junk.write_text("not netCDF")
    assert_refused(invoke("plot", junk), "CUBE", "not a netCDF", exit_code=1)


def test_a_name_fixed_twice_is_refused(tmp_path, cube) -> None:
    from cli_helpers import invoke

    r = invoke("plot", cube[0], "--x", "9.6", "--fix", "zeta_primary=0.2", "--fix",
               "zeta_primary=0.3", "--out", tmp_path / "m.png")
    assert r.exit_code == 1
    assert "zeta_primary is fixed twice" in r.stderr
    assert not (tmp_path / "m.png").exists()
