"""Design sweeps: the cube against the single-design API, blocks, threads, Dask, resume."""

from __future__ import annotations

import dataclasses
import json
import os
import signal
from collections.abc import Sequence

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

import railride
from railride.cli import main
from railride.errors import InputError
from railride.sweep import (
    SweepSpec,
    SweepStoreWarning,
    converged_level,
    parse_range,
    run_sweep,
)
from railride.track import paper_track

BAND = railride.Band(wavelength_min=1.5)
API_RTOL = 1e-9  # cube entries against railride.rms at converged quadrature
SAME_RTOL = 1e-12  # the same arithmetic in another order (blocks, threads, workers)


def _spec(**kw) -> SweepSpec:
    args = {
        "vehicle": railride.paper_vehicle(),
        "speed_kmh": parse_range("60:220:4"),
        "zeta_primary": parse_range("0.15:0.45:3"),
        "zeta_secondary": parse_range("0.06:0.3:4"),
        "x": np.array([0.0, 9.6, -9.6]),
        "band": BAND,
        "track": paper_track(),
    }
    args.update(kw)
    return SweepSpec(**args)


@pytest.fixture(scope="module")
def serial() -> xr.Dataset:
    return run_sweep(_spec(), block=5)


def test_cube_entries_equal_single_design_api(serial):
    spec = _spec()
    v = spec.vehicle
    for i, kmh in enumerate(spec.speed_kmh):
        for j, zp in enumerate(spec.zeta_primary):
            for k, zs in enumerate(spec.zeta_secondary):
                d = v.with_damping_ratios(primary=float(zp), secondary=float(zs))
                r = railride.rms(d, kmh / 3.6, spec.x, band=BAND, bogie_pitch=True, rtol=1e-11)
                np.testing.assert_allclose(serial.rms_m_s2.values[i, j, k], r.carbody,
                                           rtol=API_RTOL)
                assert serial.bogie_pitch_rms_m_s2.values[i, j, k] == pytest.approx(
                    float(r.bogie_pitch), rel=API_RTOL)
    wb = railride.comfort.weighting("Wb")
    d = v.with_damping_ratios(primary=0.3, secondary=0.14)
    r = railride.rms(d, 166.66666666666666 / 3.6, spec.x, band=BAND, weighting=wb, rtol=1e-11)
    np.testing.assert_allclose(serial.awb_rms_m_s2.values[2, 1, 1], r.carbody, rtol=API_RTOL)
    np.testing.assert_allclose(serial.comfort_index_n.values, 6 * serial.awb_rms_m_s2.values,
                               rtol=1e-15)


def test_non_filtering_cube_equals_api():
    spec = _spec(filtering="none", speed_kmh=parse_range("80:160:2"))
    ds = run_sweep(spec, block=4)
    d = spec.vehicle.with_damping_ratios(primary=0.45, secondary=0.06)
    r = railride.rms(d, 160 / 3.6, spec.x, band=BAND, filtering="none", rtol=1e-11)
    np.testing.assert_allclose(ds.rms_m_s2.values[1, 2, 0], r.carbody, rtol=API_RTOL)


def test_chunked_equals_unchunked_and_threads_equal_serial(serial):
    one = run_sweep(_spec(), block=1)
    whole = run_sweep(_spec(), block=1000)
    threads = run_sweep(_spec(), block=2, workers=2)
    for ds in (one, whole, threads):
        np.testing.assert_allclose(ds.rms_m_s2.values, serial.rms_m_s2.values, rtol=SAME_RTOL)
        np.testing.assert_allclose(ds.bogie_pitch_rms_m_s2.values,
                                   serial.bogie_pitch_rms_m_s2.values, rtol=SAME_RTOL)


@pytest.mark.parametrize(("n", "block"), [(1, 50), (100, 50), (400, 50), (401, 51),
                                           (2000, 250), (4000, 500), (10**6, 500)])
def test_default_block_is_an_eighth_of_the_designs_from_50_to_500(n, block):
    from railride.sweep import default_block

    assert default_block(n) == block


@pytest.mark.parametrize(("n", "workers", "block"), [
    (4000, 2, 500), (4000, 4, 500), (4000, 5, 400), (4000, 16, 125), (400, 16, 50),
    (10**6, 64, 500), (6400, 32, 100), (2802, 28, 50), (5000, 6, 416)])
def test_default_block_gives_many_workers_two_blocks_each(n, workers, block):
    """Above four workers, a 2 workers-th of the designs (from 50 to 500): 4000 designs on
    16 workers in 32 blocks of 125, where an eighth would leave half of them idle."""
    from railride.sweep import BLOCK_MIN, default_block

    got = default_block(n, workers=workers)
    assert got == block
    if workers > 4 and BLOCK_MIN < got < 500:
        assert -(-n // got) >= 2 * workers


@pytest.mark.parametrize(("scheduler", "expected"), [(None, 16), ("tcp://x", 1)])
def test_run_sweep_sizes_its_default_blocks_for_its_workers(monkeypatch, scheduler, expected):
    """run_sweep hands its local workers to default_block, and 1 with a scheduler (whose
    workers are not this machine's cores)."""
    import railride.sweep as sweep

    seen = []

    def spy(n, nodes=0, outputs=0, workers=1):
        seen.append(workers)
        raise RuntimeError("stop")  # the block size is all this test needs

    monkeypatch.setattr(sweep, "default_block", spy)
    with pytest.raises(RuntimeError, match="stop"):
        run_sweep(_spec(), workers=16, scheduler=scheduler)
    assert seen == [expected]


@pytest.mark.parametrize(("nodes", "outputs", "block"), [
    (608, 3, 334),  # 200 kB a design: 64 MiB / 200 640 B
    (100, 2, 500),  # small: the eighth of the designs
    (10**5, 20, 1),  # 220 MB a design: one at a time
])
def test_default_block_keeps_the_general_paths_work_within_the_budget(nodes, outputs, block):
    from railride.sweep import _BYTES_PER_DESIGN_NODE_OUTPUT, BLOCK_BUDGET, default_block

    got = default_block(10**4, nodes, outputs)
    assert got == block
    assert got == 1 or got * nodes * outputs * _BYTES_PER_DESIGN_NODE_OUTPUT <= BLOCK_BUDGET


def test_resume_without_a_block_takes_the_block_of_the_parts(tmp_path, serial, monkeypatch):
    """A sweep killed in blocks of 2 and resumed without ``block`` goes on in blocks of 2
    (not the default): only the unfinished blocks are computed, with no warning."""
    import warnings

    import railride.sweep as sweep_module

    out = tmp_path / "cube.nc"

    def die(done: int, total: int) -> None:
        if done == 2:
            raise _Killed

    with pytest.raises(_Killed):
        run_sweep(_spec(), out, block=2, workers=1, progress=die)
    calls: list[Sequence[int]] = []
    original = sweep_module.sweep_block
    monkeypatch.setattr(sweep_module, "sweep_block",
                        lambda spec, designs: calls.append(designs) or original(spec, designs))
    with warnings.catch_warnings():
        warnings.simplefilter("error", sweep_module.SweepStoreWarning)
        ds = run_sweep(_spec(), out, workers=1, resume=True)
    assert sorted(c.start for c in calls) == [4, 6, 8, 10]  # 12 designs, blocks 0 and 1 kept
    assert all(len(c) == 2 for c in calls)
    np.testing.assert_allclose(ds.rms_m_s2.values, serial.rms_m_s2.values, rtol=SAME_RTOL)


def test_default_block_sweep_equals_the_serial_cube(serial, monkeypatch):
    import railride.sweep as sweep_module

    calls: list[Sequence[int]] = []
    original = sweep_module.sweep_block
    monkeypatch.setattr(sweep_module, "sweep_block",
                        lambda spec, designs: calls.append(designs) or original(spec, designs))
    ds = run_sweep(_spec())
    assert calls == [range(0, 12)]  # 12 designs: one block of at most 50
    np.testing.assert_allclose(ds.rms_m_s2.values, serial.rms_m_s2.values, rtol=SAME_RTOL)


def test_file_layout_and_attributes(tmp_path, serial):
    out = tmp_path / "cube.nc"
    run_sweep(_spec(), out, block=5)
    ds = xr.open_dataset(out, engine="h5netcdf")
    assert ds.rms_m_s2.dims == ("speed_kmh", "zeta_primary", "zeta_secondary", "x_m")
    assert ds.bogie_pitch_rms_m_s2.dims == ("speed_kmh", "zeta_primary", "zeta_secondary")
    for name in ("speed_kmh", "zeta_primary", "zeta_secondary", "x_m"):
        assert name in ds.coords
    np.testing.assert_allclose(ds.zeta_secondary.values, [0.06, 0.14, 0.22, 0.30], rtol=1e-12)
    assert json.loads(ds.attrs["vehicle"])["carbody"]["mass_kg"] == 30000.0
    assert json.loads(ds.attrs["track"])["name"] == "dumitriu"
    assert json.loads(ds.attrs["band"])["wavelength_min_m"] == 1.5
    assert ds.attrs["railride_version"] == railride.__version__
    np.testing.assert_allclose(ds.rms_m_s2.values, serial.rms_m_s2.values, rtol=SAME_RTOL)
    ds.close()
    assert not (tmp_path / "cube.nc.parts").exists()


class _Killed(RuntimeError):
    pass


def test_killed_sweep_leaves_no_file_and_resume_equals_uninterrupted(tmp_path, serial,
                                                                      monkeypatch):
    out = tmp_path / "cube.nc"

    def die(done: int, total: int) -> None:
        if done == 3:
            raise _Killed

    with pytest.raises(_Killed):
        run_sweep(_spec(), out, block=2, progress=die)
    assert not out.exists()  # nothing half-written
    assert len(list((tmp_path / "cube.nc.parts").glob("*.npz"))) == 3
    calls = []
    import railride.sweep as sweep_module

    original = sweep_module.sweep_block
    monkeypatch.setattr(sweep_module, "sweep_block",
                        lambda spec, designs: calls.append(designs) or original(spec, designs))
    ds = run_sweep(_spec(), out, block=2, resume=True)
    assert len(calls) == 6 - 3  # 12 designs in blocks of 2: only the 3 unfinished ones
    np.testing.assert_allclose(ds.rms_m_s2.values, serial.rms_m_s2.values, rtol=SAME_RTOL)
    assert out.exists()


def test_resume_ignores_blocks_of_another_sweep(tmp_path, serial):
    out = tmp_path / "cube.nc"

    def die(done: int, total: int) -> None:
        raise _Killed

    other = _spec(zeta_secondary=parse_range("0.1:0.4:4"))
    with pytest.raises(_Killed):
        run_sweep(other, out, block=2, progress=die)
    theirs = sorted((tmp_path / "cube.nc.parts").iterdir())
    assert len(theirs) == 1
    with pytest.warns(SweepStoreWarning, match="not parts of this sweep"):
        ds = run_sweep(_spec(), out, block=2, resume=True)
    np.testing.assert_allclose(ds.rms_m_s2.values, serial.rms_m_s2.values, rtol=SAME_RTOL)
    assert sorted((tmp_path / "cube.nc.parts").iterdir()) == theirs  # left for their resume


def test_dask_equals_serial_even_when_a_worker_is_lost(serial):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        ds = run_sweep(_spec(), block=3, scheduler=cluster.scheduler_address)
        np.testing.assert_allclose(ds.rms_m_s2.values, serial.rms_m_s2.values,
                                   rtol=SAME_RTOL)
        pids = [nanny.pid for nanny in cluster.workers.values()]
        killed = []

        def kill_one(done: int, total: int) -> None:
            if not killed:
                os.kill(pids[0], signal.SIGKILL)
                killed.append(pids[0])

        ds = run_sweep(_spec(), block=1, scheduler=cluster.scheduler_address,
                       progress=kill_one)
        assert killed
        np.testing.assert_allclose(ds.rms_m_s2.values, serial.rms_m_s2.values,
                                   rtol=SAME_RTOL)


def test_converged_level_rises_for_light_damping():
    assert converged_level(_spec()) == -1  # level 0 is over-resolved for these dampings
    light = _spec(zeta_primary=parse_range("0.01:0.4:3"), zeta_secondary=parse_range(
        "0.01:0.3:4"))
    assert converged_level(light) >= 1


@pytest.mark.parametrize(
    ("text", "needle"),
    [("1:2:0", "N must be >= 1"), ("2:1:3", "must not exceed"), ("a:b:c", "A:B:N"),
     ("1:2", "A:B:N"), ("1:nan:3", "finite"), ("1:2:1", "N = 1 needs A == B")],
)
def test_parse_range_refuses(text, needle):
    with pytest.raises(InputError, match=needle):
        parse_range(text, "--speed-kmh")


def test_parse_range_values():
    np.testing.assert_allclose(parse_range("0.1:0.5:5"), [0.1, 0.2, 0.3, 0.4, 0.5], rtol=1e-15)
    np.testing.assert_allclose(parse_range("120"), [120.0], rtol=0)


@pytest.mark.parametrize(
    ("args", "needle"),
    [(["--speed-kmh", "40:20:3"], "--speed-kmh"), (["--zeta-primary", "0.1:0.5:0"],
                                                    "--zeta-primary"),
     (["--zeta-secondary", "x:y:z"], "--zeta-secondary"), (["--workers", "0"], "--workers"),
     (["--zeta-secondary", "0:0.3:3"], "--zeta-secondary")],
)
def test_cli_bad_ranges_refused_and_nothing_written(tmp_path, args, needle):
    out = tmp_path / "cube.nc"
    base = {"--speed-kmh": "80:160:2", "--zeta-primary": "0.2:0.3:2",
            "--zeta-secondary": "0.1:0.2:2"}
    argv = ["sweep", "--out", str(out)]
    for k, v in base.items():
        if k not in args:
            argv += [k, v]
    argv += args
    r = CliRunner().invoke(main, argv)
    assert r.exit_code == 1, r.output
    assert needle in r.output
    assert "Traceback" not in r.output
    assert not out.exists()


def test_cli_sweep_writes_the_cube(tmp_path, serial):
    out = tmp_path / "cube.nc"
    r = CliRunner().invoke(main, ["sweep", "--speed-kmh", "60:220:4", "--zeta-primary",
                                  "0.15:0.45:3", "--zeta-secondary", "0.06:0.3:4", "--x", "0",
                                  "--x", "9.6", "--x", "-9.6", "--band", "paper", "--out",
                                  str(out), "--json"])
    assert r.exit_code == 0, r.output
    data = json.loads(r.output)
    assert data["dims"] == {"speed_kmh": 4, "zeta_primary": 3, "zeta_secondary": 4, "x_m": 3}
    ds = xr.open_dataset(out, engine="h5netcdf")
    level = int(ds.attrs["quadrature_level"])
    assert level == converged_level(_spec())
    same = serial if level == 0 else run_sweep(_spec(level=level), block=5)
    np.testing.assert_allclose(ds.rms_m_s2.values, same.rms_m_s2.values, rtol=SAME_RTOL)
    ds.close()


def test_flexible_vehicle_sweeps_too():
    v = railride.load_vehicle("examples/flexible_vehicle.toml")
    v = dataclasses.replace(v, secondary_series_stiffness=None)
    spec = _spec(vehicle=v, speed_kmh=parse_range("120"), zeta_primary=parse_range("0.3"),
                 zeta_secondary=parse_range("0.1:0.2:2"), x=np.array([0.0]))
    ds = run_sweep(spec)
    d = v.with_damping_ratios(primary=0.3, secondary=0.2)
    r = railride.rms(d, 120 / 3.6, [0.0], band=BAND, rtol=1e-11)
    assert float(ds.rms_m_s2.values[0, 0, 1, 0]) == pytest.approx(float(r.carbody[0]),
                                                                 rel=API_RTOL)
