"""Robust damping, Pareto fronts and Sobol indices."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

import railride
from railride import design
from railride.cli import main
from railride.design import pareto_front, robust_damping, sobol_indices
from railride.errors import InputError, RailrideWarning
from railride.sweep import SweepSpec, sweep_block
from railride.track import paper_track

BAND = railride.Band(wavelength_min=1.5)
SPEEDS = np.array([120.0, 160.0, 200.0, 240.0])


def _worst(z_p: float, z_s: float, x: float = 9.6) -> float:
    spec = SweepSpec(vehicle=railride.paper_vehicle(), speed_kmh=SPEEDS,
                     zeta_primary=np.array([z_p]), zeta_secondary=np.array([z_s]),
                     x=np.array([x]), band=BAND, track=paper_track())
    return float(np.sqrt(sweep_block(spec, [0])["ms"][0, :, 0]).max())


@pytest.fixture(scope="module")
def robust():
    return robust_damping(railride.paper_vehicle(), speed_kmh=SPEEDS, x=9.6, band=BAND, grid=(8, 8))


def test_robust_optimum_no_worse_than_single_speed_optima_at_their_worst(robust):
    assert robust.objective == pytest.approx(robust.per_speed.max(), rel=1e-12)
    for kmh in SPEEDS:
        single = robust_damping(railride.paper_vehicle(), speed_kmh=[kmh], x=9.6, band=BAND,
                                grid=(8, 8))
        assert robust.objective <= _worst(single.zeta_primary, single.zeta_secondary) + 1e-12


def test_robust_refinement_beats_the_grid(robust):
    assert robust.objective <= np.min(robust.grid_objective) + 1e-15


def test_weighted_mean_objective():
    w = [1.0, 0.0, 0.0, 0.0]  # all the weight on 120 km/h: the single-speed optimum
    r = robust_damping(railride.paper_vehicle(), speed_kmh=SPEEDS, x=9.6, band=BAND,
                       objective="mean",
                       weights=w, grid=(8, 8))
    single = robust_damping(railride.paper_vehicle(), speed_kmh=[120.0], x=9.6, band=BAND,
                            grid=(8, 8))
    assert r.objective == pytest.approx(single.objective, rel=1e-3)


def test_bogie_pitch_cap_is_honoured():
    cap = 3.0
    r = robust_damping(railride.paper_vehicle(), speed_kmh=SPEEDS, x=9.6, band=BAND, grid=(8, 8),
                       bogie_pitch_cap=cap)
    assert r.feasible
    assert np.all(r.bogie_pitch <= cap * (1 + 1e-9))
    free = robust_damping(railride.paper_vehicle(), speed_kmh=SPEEDS, x=9.6, band=BAND, grid=(8, 8))
    assert free.bogie_pitch.max() > cap  # the cap is active
    assert r.objective >= free.objective - 1e-12


def test_unreachable_cap_reported():
    r = robust_damping(railride.paper_vehicle(), speed_kmh=SPEEDS, x=9.6, band=BAND, grid=(6, 6),
                       bogie_pitch_cap=0.5)
    assert not r.feasible


@pytest.mark.parametrize(("kwargs", "field"), [
    ({"objective": "best"}, "objective"), ({"weights": [1, 2]}, "weights"),
    ({"criterion": "wz"}, "criterion"), ({"bounds_primary": (0.5, 0.1)}, "bounds_primary"),
])
def test_robust_bad_input(kwargs, field):
    with pytest.raises(InputError, match=field):
        robust_damping(railride.paper_vehicle(), speed_kmh=SPEEDS, band=BAND, **kwargs)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.floats(0, 10), st.floats(0, 10)), min_size=1, max_size=60))
def test_pareto_points_mutually_non_dominated_and_the_rest_dominated(points):
    a = np.array([p[0] for p in points])
    b = np.array([p[1] for p in points])
    idx = pareto_front(a, b)
    front = set(idx.tolist())
    for i in idx:
        for j in idx:
            if i != j:
                assert not (a[j] <= a[i] and b[j] <= b[i] and (a[j] < a[i] or b[j] < b[i]))
    for k in range(a.size):
        if k not in front:
            assert any(a[i] <= a[k] and b[i] <= b[k] for i in idx)


def test_sobol_ishigami_against_analytic():
    """Ishigami function (a = 7, b = 0.1) on [-pi, pi]^3: closed-form indices."""
    a, b = 7.0, 0.1

    def f(p):
        return np.sin(p[0]) + a * np.sin(p[1]) ** 2 + b * p[2] ** 4 * np.sin(p[0])

    var = a**2 / 8 + b * np.pi**4 / 5 + b**2 * np.pi**8 / 18 + 0.5
    s1 = [0.5 * (1 + b * np.pi**4 / 5) ** 2 / var, a**2 / 8 / var, 0.0]
    st3 = 8 * b**2 * np.pi**8 / 225 / var
    st_ = [s1[0] + st3, s1[1], st3]
    r = sobol_indices(f, [(-np.pi, np.pi)] * 3, n=4096, bootstrap=50)
    np.testing.assert_allclose(r.first_order, s1, atol=0.03)
    np.testing.assert_allclose(r.total, st_, atol=0.03)
    assert r.n_evaluations == 4096 * 5


def test_sobol_bad_bounds():
    with pytest.raises(InputError, match="bounds"):
        sobol_indices(lambda p: p[0], [(1.0, 0.0)])


def _run(*args):
    r = CliRunner().invoke(main, [str(a) for a in args])
    return r


def test_cli_robust_and_pareto_json(tmp_path):
    r = _run("robust", "--speed-kmh", "120:240:4", "--x", "9.6", "--json", "--out", tmp_path)
    assert r.exit_code == 0, r.output
    data = json.loads(r.output)
    assert data["objective"] == pytest.approx(max(data["per_speed"]), rel=1e-12)
    assert (tmp_path / "robust.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    r = _run("pareto", "--speed-kmh", "200", "--zeta-primary", "0.1:1:8",
             "--zeta-secondary", "0.05:0.5:8", "--json", "--out", tmp_path)
    assert r.exit_code == 0, r.output
    p = json.loads(r.output)
    c, b = np.array(p["carbody"]), np.array(p["bogie_pitch_rms_m_s2"])
    assert np.all(np.diff(c) >= 0) and np.all(np.diff(b) < 0)  # a front, sorted


@pytest.mark.parametrize(("args", "needle"), [
    (["robust", "--speed-kmh", "120:240:4", "--weights", "a,b"], "--weights"),
    (["robust", "--speed-kmh", "120:240:4", "--bogie-pitch-cap", "-1"], "--bogie-pitch-cap"),
    (["robust", "--speed-kmh", "240:120:4"], "--speed-kmh"),
    (["sensitivity", "--speed-kmh", "160", "--samples", "4"], "--samples"),
    (["pareto", "--speed-kmh", "0"], "--speed-kmh"),
])
def test_cli_bad_input(args, needle):
    r = _run(*args)
    assert r.exit_code == 1
    assert needle in r.output
    assert "Traceback" not in r.output


def test_nsga2_front_is_non_dominated_and_close_to_the_grid_front():
    pytest.importorskip("pymoo")
    from railride.design import pareto_nsga2
    from railride.sweep import parse_range, run_sweep

    v = railride.paper_vehicle()
    designs, obj = pareto_nsga2(v, speed_kmh=200.0, band=BAND, population=24, generations=12,
                                seed=3)
    assert designs.shape[1] == 2 and obj.shape == (designs.shape[0], 2)
    for i in range(len(obj)):
        for j in range(len(obj)):
            assert not (np.all(obj[j] <= obj[i]) and np.any(obj[j] < obj[i]))
    spec = SweepSpec(vehicle=v, speed_kmh=np.array([200.0]),
                     zeta_primary=parse_range("0.05:1:12"),
                     zeta_secondary=parse_range("0.02:0.6:12"), x=np.array([0.0]),
                     band=BAND, track=paper_track())
    ds = run_sweep(spec)
    a = ds.rms_m_s2.values[0, :, :, 0].ravel()
    b = ds.bogie_pitch_rms_m_s2.values[0].ravel()
    # no grid design beats an NSGA-II point by more than 2 % in both objectives
    for o in obj:
        assert not np.any((a < o[0] * 0.98) & (b < o[1] * 0.98))


def test_cli_sensitivity_explains_its_intervals_and_warns_on_few_samples():
    r = CliRunner().invoke(main, ["sensitivity", "--speed-kmh", "160", "--samples", "8"])
    assert r.exit_code == 0, r.output
    assert "95 % bootstrap interval" in r.stdout
    assert "S_i [-]" in r.stdout and "S_Ti [-]" in r.stdout  # the columns carry units
    assert "(30000 kg)" in r.stdout and "(1e+06 N/m)" in r.stdout  # so do the parameters
    warned = [line for line in r.stderr.splitlines() if line.startswith("warning:")]
    assert len(warned) == 1 and "8 samples are too few for stable Sobol indices" in warned[0]
    j = CliRunner().invoke(main, ["sensitivity", "--speed-kmh", "160", "--samples", "8",
                                  "--json"])
    data = json.loads(j.stdout)
    assert data["interval"]["kind"] == "bootstrap" and data["interval"]["level"] == 0.95
    assert data["interval"]["resamples"] == 200
    assert "1.96 standard deviations" in data["interval"]["half_width"]
    assert data["stable"] is False
    assert any("too few" in w for w in data["warnings"])
    # the flag follows the rule of SobolResult.instability: an interval wider than its index
    s1, c1 = np.array(data["first_order"]), np.array(data["first_order_conf95"])
    assert np.any(c1 > np.maximum(np.abs(s1), 0.05))


def _sobol(first, total, first_conf, total_conf):
    return design.SobolResult(names=("a", "b"), first_order=np.array(first),
                              total=np.array(total), first_order_conf=np.array(first_conf),
                              total_conf=np.array(total_conf), n_evaluations=64, n_samples=16,
                              bootstrap=100)


@pytest.mark.parametrize(("result", "needles"), [
    (_sobol([0.6, 0.3], [0.62, 0.31], [0.04, 0.03], [0.02, 0.02]), []),
    (_sobol([0.6, 0.001], [0.62, 0.002], [0.04, 0.01], [0.02, 0.001]), []),  # small, resolved
    (_sobol([0.6, 0.3], [0.62, 0.31], [0.9, 0.03], [0.02, 0.02]),
     ["first-order index of a (+-0.9) is wider than the index (0.600)"]),
    (_sobol([0.6, 0.01], [0.62, 0.01], [0.04, 0.03], [0.02, 0.08]),
     ["total index of b (+-0.08)"]),
    (_sobol([0.9, 0.3], [0.6, 0.31], [0.1, 0.03], [0.05, 0.02]),
     ["first-order index of a (0.900) is above its total index (0.600)"]),
])
def test_sobol_instability_rules(result, needles):
    reasons = result.instability()
    assert len(reasons) == len(needles) and result.stable is (not needles)
    for reason, needle in zip(reasons, needles, strict=True):
        assert needle in reason


def test_sobol_batch_gives_the_same_numbers_and_warns_once():
    def f(p):
        return np.sin(p[0]) + 7 * np.sin(p[1]) ** 2 + 0.1 * p[2] ** 4 * np.sin(p[0])

    bounds = [(-np.pi, np.pi)] * 3
    one = sobol_indices(f, bounds, n=512, seed=3, bootstrap=30)
    calls = []

    def batch(points):
        calls.append(points.shape)
        return np.array([f(p) for p in points])

    many = sobol_indices(batch, bounds, n=512, seed=3, bootstrap=30, batch=True)
    assert calls == [(512 * 5, 3)]
    for name in ("first_order", "total", "first_order_conf", "total_conf"):
        np.testing.assert_array_equal(getattr(many, name), getattr(one, name))
    with pytest.warns(RailrideWarning, match=r"^16 samples are too few") as rec:
        sobol_indices(f, bounds, n=16, seed=3)
    assert len(rec) == 1 and "\n" not in str(rec[0].message)
    with pytest.raises(InputError, match="func"):
        sobol_indices(lambda pts: np.zeros(3), bounds, n=16, batch=True)
    with pytest.raises(InputError, match="bootstrap"):
        sobol_indices(f, bounds, n=16, bootstrap=1)


def test_sobol_intervals_explained():
    r = sobol_indices(lambda p: p[0] + 0.5 * p[1], [(0, 1), (0, 1)], n=256, bootstrap=40)
    assert r.n_samples == 256 and r.bootstrap == 40
    assert "95 % bootstrap interval" in r.interval and "40 resamples" in r.interval
    assert "256 base samples" in r.interval


def test_robust_result_records_its_criterion(robust):
    assert robust.criterion == "rms"
    r = robust_damping(railride.paper_vehicle(), speed_kmh=[160.0], x=9.6, band=BAND, grid=(4, 4),
                       criterion="comfort")
    assert r.criterion == "comfort" and r.to_dict()["criterion"] == "comfort"
    # the comfort index is 6 a_wb: the same pair's Wb-weighted RMS, times 6
    spec = SweepSpec(vehicle=railride.paper_vehicle(), speed_kmh=np.array([160.0]),
                     zeta_primary=np.array([r.zeta_primary]),
                     zeta_secondary=np.array([r.zeta_secondary]), x=np.array([9.6]),
                     band=BAND, track=paper_track())
    awb = float(np.sqrt(sweep_block(spec, [0])["ms_wb"][0, 0, 0]))
    assert r.objective == pytest.approx(6.0 * awb, rel=1e-12)
    assert "criterion=comfort" in repr(r)


def test_cli_robust_table_carries_units():
    r = CliRunner().invoke(main, ["robust", "--speed-kmh", "120:240:3", "--x", "9.6"])
    assert r.exit_code == 0, r.output
    assert "speed [km/h]" in r.stdout and "car body RMS [m/s^2]" in r.stdout
    assert "bogie pitch RMS [m/s^2]" in r.stdout
    assert "zeta_b = " in r.stdout and "[m/s^2]" in r.stdout.split("optimum")[-1]
