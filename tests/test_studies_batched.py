"""The design studies on whole populations: the same optima as one design at a time.

* ``_bounded_brent`` against ``scipy.optimize.minimize_scalar(method="bounded")``: the same
  points, to the last bit, on functions of known minimiser;
* the population's mean squares (Woodbury's identity on the quadrature of
  ``optimal_damping``) against ``railride.spectra.mean_square``, design by design;
* the population's optima against ``optimal_damping`` one at a time (rigid, flexible,
  Maxwell dampers, a different trailing bogie, two criteria, two speeds);
* the sensitivity and flexible studies against one-at-a-time references;
* the result contract of ``ComfortMap`` and ``FlexibleStudy``.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest
import scipy.optimize
from matplotlib.axes import Axes

import railride
from railride import design
from railride.comfort import weighting
from railride.errors import RailrideWarning
from railride.model import build_model
from railride.optimize import optimal_damping
from railride.response import output_rows
from railride.spectra import DEFAULT_BAND
from railride.studies import ComfortMap, FlexibleStudy, comfort_map, flexible_study
from railride.track import paper_track
from railride.vehicle import Flexibility

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
#: Relative agreement of an optimum and its value with optimal_damping's: the same search
#: on a quadrature converged to rtol = 1e-6 (the mean squares themselves are checked to
#: 1e-11 against LAPACK below); rounding alone moves Brent's last steps on a flat minimum
#: by up to about 1e-7 (relative) of the ratio.
OPTIMUM_RTOL = 1e-6


def _sample_vehicles(n: int, seed: int = 1) -> list[railride.Vehicle]:
    """Paper vehicles with masses and stiffnesses within +-10 %, damping ratios kept."""
    v = railride.paper_vehicle()
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        f = 1 + 0.1 * (2 * rng.random(4) - 1)
        w = dataclasses.replace(v, carbody_mass=v.carbody_mass * f[0],
                                bogie_mass=v.bogie_mass * f[1],
                                primary_stiffness=v.primary_stiffness * f[2],
                                secondary_stiffness=v.secondary_stiffness * f[3])
        out.append(w.with_damping_ratios(primary=v.primary_damping_ratio,
                                         secondary=v.secondary_damping_ratio))
    return out


def _flexible(f_hz: float = 10.0) -> railride.Vehicle:
    return dataclasses.replace(railride.paper_vehicle(), carbody_length=24.5,
                               flexibility=Flexibility(f_hz, 0.02, 2))


# -- the vectorised bounded Brent search --------------------------------------------------

FUNCTIONS = [
    (lambda x: (x - 0.3) ** 2, (0.0, 1.0)),
    (lambda x: np.cosh(4 * (x - 0.71)) + 0.1 * x, (0.05, 1.2)),
    (lambda x: np.abs(x - 0.25) ** 1.5, (0.0, 2.0)),  # not smooth at the minimum
    (lambda x: -np.exp(-((x - 0.5) / 0.01) ** 2), (0.0, 1.0)),  # a narrow well
    (lambda x: x, (0.2, 0.9)),  # the minimum on the lower bound
    (lambda x: -x**3, (0.2, 0.9)),  # on the upper bound
    (lambda x: np.sin(9 * x) + 0.5 * x, (0.0, 3.0)),  # several local minima
    (lambda x: 1.0 + 0.0 * x, (0.1, 0.6)),  # flat
]


@pytest.mark.parametrize("xatol", [1e-5, 1e-4, 1e-2])
def test_bounded_brent_takes_scipys_steps(xatol):
    lo = np.array([b[0] for _, b in FUNCTIONS])
    hi = np.array([b[1] for _, b in FUNCTIONS])
    calls = []

    def batch(idx, x):
        calls.append(idx.size)
        return np.array([FUNCTIONS[i][0](xi) for i, xi in zip(idx, x, strict=True)])

    x, fun, nfev = design._bounded_brent(batch, lo, hi, xatol)
    for k, (f, b) in enumerate(FUNCTIONS):
        ref = scipy.optimize.minimize_scalar(f, bounds=b, method="bounded",
                                             options={"xatol": xatol})
        assert x[k] == float(ref.x), k  # the same point, to the last bit
        assert fun[k] == float(ref.fun), k
        assert nfev[k] == ref.nfev, k
    assert max(calls) == len(FUNCTIONS) and sum(calls) == int(nfev.sum())


def test_bounded_brent_finds_known_minima():
    centres = np.linspace(0.1, 0.9, 17)
    x, _, _ = design._bounded_brent(lambda idx, z: (z - centres[idx]) ** 2,
                                    np.zeros(17), np.ones(17), 1e-6)
    np.testing.assert_allclose(x, centres, atol=1e-6)


def test_bounded_brent_stops_at_maxiter():
    x, _, nfev = design._bounded_brent(lambda idx, z: (z - 0.3) ** 2, np.zeros(3),
                                       np.ones(3), 1e-12, maxiter=4)
    ref = scipy.optimize.minimize_scalar(lambda z: (z - 0.3) ** 2, bounds=(0, 1),
                                         method="bounded",
                                         options={"xatol": 1e-12, "maxiter": 4})
    assert np.all(nfev == 4) and np.all(x == float(ref.x))


# -- the mean squares of the population ---------------------------------------------------

VEHICLES = {
    "paper": railride.paper_vehicle(),
    "flexible": _flexible(),
    "example-file": railride.load_vehicle(EXAMPLES / "flexible_vehicle.toml"),
}


@pytest.mark.parametrize("name", sorted(VEHICLES))
def test_woodbury_mean_square_against_a_dense_solve(name):
    """_Elimination.mean_square of three different designs in one elimination, at several
    ratios each, against LAPACK (partial pivoting) at every node of the same quadrature,
    Wb-weighted: 1e-11 relative."""
    from railride.response import axle_inputs
    from railride.spectra import filter_period, quadrature_nodes

    base = VEHICLES[name]
    zb, zc = base.primary_damping_ratio, base.secondary_damping_ratio
    batch = [dataclasses.replace(base, carbody_mass=base.carbody_mass * f,
                                 secondary_stiffness=base.secondary_stiffness / f
                                 ).with_damping_ratios(primary=zb, secondary=zc)
             for f in (0.9, 1.0, 1.1)]
    speed, level, z_ref = 120 / 3.6, 1, 0.3
    track = paper_track()
    lo, hi = DEFAULT_BAND.limits(speed, track)
    models = [[build_model(v.with_damping_ratios(secondary=s)) for v in batch]
              for s in (0.0, 1.0, z_ref)]
    stack = {k: np.stack([getattr(m, k) for m in models[0]]) for k in
             ("stiffness", "mass", "input_stiffness", "input_damping")}
    c_ref = np.stack([m.damping for m in models[2]])
    rows = np.stack([output_rows(m, v, [9.6], bogie_pitch=False)[0]
                     for m, v in zip(models[0], batch, strict=True)])
    dc = np.stack([m1.damping - m0.damping for m0, m1 in zip(*models[:2], strict=True)])
    lam, vec = np.linalg.eigh(dc)
    assert np.all(np.sum(np.abs(lam) > 1e-12 * np.abs(lam).max(), axis=1) == 2)  # 2 dampers
    order = np.argsort(-np.abs(lam), axis=1)[:, :2]
    u_mat = np.take_along_axis(vec, order[:, None, :], axis=2)
    gains = np.take_along_axis(lam, order, axis=1)
    axles = models[0][0].axle_positions
    width = min(0.25 * filter_period(speed, axles), 1.0)
    f, w = quadrature_nodes(lo, hi, width, level)
    om = 2 * np.pi * f
    u = axle_inputs(om, speed, axles, "geometric")
    weight = (2 * w * om**4 * track.psd_angular_frequency(om, speed)
              * np.abs(weighting("Wb")(f)) ** 2)
    parts = design._eliminate(stack["stiffness"], stack["mass"], c_ref,
                              stack["input_stiffness"], stack["input_damping"], rows, u_mat,
                              gains, om, u)
    el = design._Elimination(om, weight, *parts, z_ref=z_ref, level=level)
    which = np.array([0, 1, 2, 2, 1, 0, 1], dtype=np.int64)
    zs = np.array([0.02, 0.1, 0.3, 0.7, 1.0, 0.45, 0.05])
    got = el.mean_square(which, zs)
    for d, z, g in zip(which, zs, got, strict=True):
        m = build_model(batch[d].with_damping_ratios(secondary=float(z)))
        zz = (m.stiffness[None] - om[:, None, None] ** 2 * m.mass[None]
              + 1j * om[:, None, None] * m.damping[None])
        b = (m.input_stiffness[None] + 1j * om[:, None, None] * m.input_damping[None]
             ) @ u[..., None]
        h = np.linalg.solve(zz, b)[..., 0] @ rows[d]
        assert g == pytest.approx(float(np.sum(weight * np.abs(h) ** 2)), rel=1e-11)


# -- the optima of the population ---------------------------------------------------------

def _one_at_a_time(vehicles, speeds, x, **kwargs):
    rs = [optimal_damping(v, s, railride.optimize.Target("carbody", xi),
                          band_sensitivity=False, **kwargs)
          for v, s, xi in zip(vehicles, speeds, x, strict=True)]
    return np.array([r.damping_ratio for r in rs]), np.array([r.rms for r in rs])


def test_population_optima_equal_one_at_a_time_sensitivity_settings():
    vs = _sample_vehicles(10)
    x = [v.a2 for v in vs]
    z, val = design._population_optima(vs, 160 / 3.6, x, n_grid=12, xtol=1e-4)
    zr, vr = _one_at_a_time(vs, [160 / 3.6] * 10, x, n_grid=12, xtol=1e-4)
    np.testing.assert_allclose(z, zr, rtol=OPTIMUM_RTOL)
    np.testing.assert_allclose(val, vr, rtol=OPTIMUM_RTOL)


def test_population_optima_mixed_layouts_speeds_and_criteria():
    """Rigid and flexible bodies, Maxwell dampers and a heavier trailing bogie, two
    speeds, in one call: each optimum as optimal_damping gives it."""
    vs = [VEHICLES["paper"], _flexible(9.0), _flexible(12.0), VEHICLES["example-file"]] * 2
    speeds = [120 / 3.6] * 4 + [200 / 3.6] * 4
    x = [0.0, 0.0, 9.6, -5.0] * 2
    for criterion, bounds in (("comfort", (0.0, 0.6)), ("rms", (0.05, 0.8))):
        z, val = design._population_optima(vs, speeds, x, criterion=criterion, bounds=bounds)
        zr, vr = _one_at_a_time(vs, speeds, x, criterion=criterion, bounds=bounds)
        np.testing.assert_allclose(z, zr, rtol=OPTIMUM_RTOL)
        np.testing.assert_allclose(val, vr, rtol=OPTIMUM_RTOL)


def test_population_optimum_on_a_bound():
    """A search interval below the optimum: the optimum on its upper bound, as one at a
    time."""
    v = [railride.paper_vehicle()]
    z, _ = design._population_optima(v, 160 / 3.6, 9.6, bounds=(0.01, 0.05))
    zr, _ = _one_at_a_time(v, [160 / 3.6], [9.6], bounds=(0.01, 0.05))
    assert z[0] == pytest.approx(zr[0], rel=OPTIMUM_RTOL)
    assert z[0] == pytest.approx(0.05, abs=1e-4)


@pytest.mark.parametrize(("name", "value"), [("_MAX_LEVEL", 0), ("_MAX_KEPT_BYTES", 0)])
def test_designs_outside_the_structure_go_to_optimal_damping(monkeypatch, name, value):
    """Without a converged level in the fast path (none tried beyond level 0), or beyond
    its memory bound, each design is left to optimal_damping itself: the same numbers to
    the last bit."""
    vs = _sample_vehicles(3)
    monkeypatch.setattr(design, name, value)
    z, val = design._population_optima(vs, 160 / 3.6, 0.0, n_grid=12, xtol=1e-4)
    zr, vr = _one_at_a_time(vs, [160 / 3.6] * 3, [0.0] * 3, n_grid=12, xtol=1e-4)
    np.testing.assert_array_equal(z, zr)
    np.testing.assert_array_equal(val, vr)


def test_population_optima_bad_input():
    with pytest.raises(railride.InputError, match="bounds"):
        design._population_optima([railride.paper_vehicle()], 40.0, 0.0, bounds=(0.5, 0.1))
    with pytest.raises(railride.InputError, match="criterion"):
        design._population_optima([railride.paper_vehicle()], 40.0, 0.0, criterion="loud")
    with pytest.raises(railride.InputError, match="speed"):
        design._population_optima([railride.paper_vehicle()], -1.0, 0.0)


# -- the studies against one-at-a-time references -----------------------------------------

def test_sensitivity_equals_the_one_at_a_time_reference():
    """optimum_sensitivity (batched) against sobol_indices over optimal_damping called
    sample by sample, as the study was computed before: the same indices to 1e-6."""
    v = railride.paper_vehicle()
    zb, zc = v.primary_damping_ratio, v.secondary_damping_ratio
    names = design.SENSITIVITY_PARAMETERS

    def optimum(p):
        w = dataclasses.replace(v, **dict(zip(names, map(float, p), strict=True)))
        w = w.with_damping_ratios(primary=zb, secondary=zc)
        return optimal_damping(w, 200 / 3.6, "centre", n_grid=12, xtol=1e-4,
                               band_sensitivity=False).damping_ratio

    bounds = [(getattr(v, n) * 0.9, getattr(v, n) * 1.1) for n in names]
    with pytest.warns(RailrideWarning, match="too few"):
        ref = design.sobol_indices(optimum, bounds, names, n=8, seed=4)
    with pytest.warns(RailrideWarning, match="too few"):
        got = design.optimum_sensitivity(v, speed_kmh=200.0, target="centre", n=8, seed=4)
    np.testing.assert_allclose(got.first_order, ref.first_order, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(got.total, ref.total, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(got.first_order_conf, ref.first_order_conf, rtol=1e-6)
    assert got.n_evaluations == ref.n_evaluations == 8 * 6


def test_flexible_study_equals_the_one_at_a_time_reference():
    v = railride.paper_vehicle()
    freqs, speeds = np.array([9.0, 12.5]), np.array([120.0, 240.0])
    s = flexible_study(v, freqs, speed_kmh=speeds)
    for i, f in enumerate(freqs):
        for j, kmh in enumerate(speeds):
            r = optimal_damping(_flexible(float(f)), kmh / 3.6, "centre", criterion="comfort",
                                bounds=(0.0, 0.6), band_sensitivity=False)
            assert s.optimal_damping_ratio[i, j] == pytest.approx(r.damping_ratio,
                                                                  rel=OPTIMUM_RTOL)
            assert s.comfort_index_n[i, j] == pytest.approx(r.rms, rel=OPTIMUM_RTOL)
    for j, kmh in enumerate(speeds):
        r = optimal_damping(v, kmh / 3.6, "centre", criterion="comfort", bounds=(0.0, 0.6),
                            band_sensitivity=False)
        assert s.rigid_damping_ratio[j] == pytest.approx(r.damping_ratio, rel=OPTIMUM_RTOL)
        assert s.rigid_comfort_index_n[j] == pytest.approx(r.rms, rel=OPTIMUM_RTOL)


def test_flexible_study_bad_input_names_the_field():
    with pytest.raises(railride.InputError, match="damping_ratio"):
        flexible_study(railride.paper_vehicle(), [10.0], speed_kmh=[120.0],
                       bending_damping_ratio=-1.0)


# -- the result contract of the studies ---------------------------------------------------

@pytest.fixture(scope="module")
def studies():
    v = railride.paper_vehicle().with_damping_ratios(primary=0.245, secondary=0.18)
    m = comfort_map(v, speed_kmh=np.array([80.0, 160.0, 240.0]), x=np.array([-9.6, 0.0, 9.6]))
    s = flexible_study(railride.paper_vehicle(), np.array([9.0, 11.0, 13.0]),
                       speed_kmh=np.array([120.0, 240.0]))
    return {"ComfortMap": m, "FlexibleStudy": s}


KINDS = {"ComfortMap": ("index", ("n", "wz")), "FlexibleStudy": ("quantity",
                                                                ("damping", "comfort"))}


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_study_plot_returns_labelled_axes(studies, kind):
    r = studies[kind]
    try:
        ax = r.plot()
        assert isinstance(ax, Axes)
        for label in (ax.get_xlabel(), ax.get_ylabel()):
            assert "[" in label and "]" in label, label  # a unit
        name, choices = KINDS[kind]
        for choice in choices:
            fig, given = plt.subplots()
            assert r.plot(ax=given, **{name: choice}) is given
            assert "[" in given.get_ylabel()
            assert len(fig.axes) >= 1
        with pytest.raises(railride.InputError, match=name):
            r.plot(ax=given, **{name: "bogus"})
    finally:
        plt.close("all")


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_study_save_and_file_name_in_place_of_axes(studies, kind, tmp_path):
    r = studies[kind]
    for target, call in ((tmp_path / "a.png", r.save), (tmp_path / "b.png", r.plot)):
        assert call(target) == target
        assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(tmp_path.glob(".*part"))
    assert plt.get_fignums() == []  # saved figures are closed


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_study_to_dict_and_repr(studies, kind):
    r = studies[kind]
    d = r.to_dict()
    assert json.loads(json.dumps(d, allow_nan=False)) == d
    for f in dataclasses.fields(r):
        value = getattr(r, f.name)
        if isinstance(value, np.ndarray):
            np.testing.assert_allclose(np.array(d[f.name], dtype=float), value, rtol=0)
    text = repr(r)
    assert text.startswith(type(r).__name__) and len(text) < 400, text
    assert "<table" in r._repr_html_()


def test_study_classes_are_result_objects():
    from railride.model import _ResultMixin

    assert issubclass(ComfortMap, _ResultMixin) and issubclass(FlexibleStudy, _ResultMixin)
