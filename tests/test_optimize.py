"""``optimal_damping``: a true continuous minimum, bounds, targets, decoupled bogie pitch."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railride import InputError, optimal_damping, paper_vehicle, rms
from railride.optimize import Target, parse_target
from railride.reproduction import PAPER_BAND

STEP = 1e-3  # damping ratio offset around the optimum / brute-force grid step
GRID_TOL = 1e-3  # optimum vs brute-force grid minimum
XTOL = 1e-5  # optimal_damping's default tolerance on the damping ratio
RMS_RTOL = 1e-8  # optimum's RMS vs railride.rms at the same damping
DECOUPLED_TOL = 1e-6  # primary optimum with different secondary damping
BOUND_TOL = 1e-4  # an optimum on a bound lies on it to this

KMH = {120: 120 / 3.6, 180: 180 / 3.6, 240: 240 / 3.6}


def rms_of(vehicle, speed, target: Target, varies: str, z: float, filtering: str) -> float:
    """RMS of ``target`` with the varied damping ratio set to ``z`` (railride.rms)."""
    v = vehicle.with_damping_ratios(**{varies: z})
    if target.kind == "primary":
        r = rms(v, speed, [], band=PAPER_BAND, bogie_pitch=True, filtering=filtering,
                rtol=1e-10)
        return float(r.bogie_pitch)
    r = rms(v, speed, [target.x], band=PAPER_BAND, filtering=filtering, rtol=1e-10)
    return float(r.carbody[0])


CASES = [
    pytest.param("primary", 120, "geometric", 0.10, id="primary-120"),
    pytest.param("primary", 240, "geometric", 0.10, id="primary-240"),
    pytest.param("centre", 120, "geometric", 0.365, id="centre-filtering-120"),
    pytest.param("centre", 180, "none", 0.305, id="centre-no-filtering-180"),
    pytest.param("above-bogie", 240, "geometric", 0.245, id="above-bogie-filtering-240"),
    pytest.param("x=-4.8", 120, "geometric", 0.365, id="x-minus-4.8-120"),
]


@pytest.mark.parametrize(("target", "kmh", "filtering", "held"), CASES)
def test_optimum_is_a_continuous_minimum(target, kmh, filtering, held):
    base = paper_vehicle()
    t = parse_target(target, base)
    varies = t.varies
    held_kw = {"secondary": held} if varies == "primary" else {"primary": held}
    v = base.with_damping_ratios(**held_kw)
    opt = optimal_damping(v, KMH[kmh], t, band=PAPER_BAND, filtering=filtering)
    z = opt.damping_ratio
    assert not opt.at_bound
    at = rms_of(v, KMH[kmh], t, varies, z, filtering)
    below = rms_of(v, KMH[kmh], t, varies, z - STEP, filtering)
    above = rms_of(v, KMH[kmh], t, varies, z + STEP, filtering)
    assert below > at, (below, at)
    assert above > at, (above, at)
    # the RMS it reports is the RMS of that design
    assert math.isclose(opt.rms, at, rel_tol=RMS_RTOL)
    # and nothing on its own curve is lower
    assert opt.rms <= opt.curve_rms.min() * (1 + 1e-12)


def test_optimum_matches_brute_force_grid():
    # Fig. 7b, 120 km/h: car body above the bogie, filtering, zeta_b = 0.365
    v = paper_vehicle().with_damping_ratios(primary=0.365)
    speed = KMH[120]
    opt = optimal_damping(v, speed, "above-bogie", band=PAPER_BAND)
    zs = np.arange(0.150, 0.350 + STEP / 2, STEP)
    designs = [v.with_damping_ratios(secondary=float(z)) for z in zs]
    values = rms(designs, speed, [v.a2], band=PAPER_BAND).carbody[:, 0]
    i = int(np.argmin(values))
    assert 0 < i < zs.size - 1  # an interior grid minimum
    assert abs(zs[i] - opt.damping_ratio) <= GRID_TOL
    assert opt.rms <= values.min() * (1 + 1e-9)


def test_default_bounds_give_the_interior_optimum():
    opt = optimal_damping(paper_vehicle(), KMH[120], "centre", band=PAPER_BAND)
    assert opt.bounds == (0.0, 1.0)
    assert 0.0 < opt.damping_ratio < 1.0
    assert not opt.at_bound
    assert opt.curve_damping_ratio.size >= 10
    assert opt.curve_damping_ratio[-1] == 1.0
    assert opt.curve_damping_ratio[0] > 0.0  # no undamped design
    assert opt.curve_rms.shape == opt.curve_damping_ratio.shape


@pytest.mark.parametrize("bounds", [(0.05, 0.5), (0.1, 0.4), (0.12, 0.25)])
def test_bounds_containing_the_optimum_do_not_move_it(bounds):
    free = optimal_damping(paper_vehicle(), KMH[120], "centre", band=PAPER_BAND)
    opt = optimal_damping(paper_vehicle(), KMH[120], "centre", band=PAPER_BAND, bounds=bounds)
    assert bounds[0] <= opt.damping_ratio <= bounds[1]
    assert abs(opt.damping_ratio - free.damping_ratio) <= 10 * XTOL
    assert not opt.at_bound
    assert opt.bounds == bounds
    assert opt.curve_damping_ratio[0] == pytest.approx(bounds[0], rel=1e-12)
    assert opt.curve_damping_ratio[-1] == pytest.approx(bounds[1], rel=1e-12)


def test_at_bound_flagged_at_the_upper_bound():
    # the centre optimum at 120 km/h is about 0.17: bounds 0.01-0.05 exclude it
    opt = optimal_damping(paper_vehicle(), KMH[120], "centre", band=PAPER_BAND,
                          bounds=(0.01, 0.05))
    assert opt.at_bound
    assert abs(opt.damping_ratio - 0.05) <= BOUND_TOL
    assert 0.01 <= opt.damping_ratio <= 0.05


def test_at_bound_flagged_at_the_lower_bound():
    opt = optimal_damping(paper_vehicle(), KMH[120], "centre", band=PAPER_BAND,
                          bounds=(0.3, 0.6))
    assert opt.at_bound
    assert abs(opt.damping_ratio - 0.3) <= BOUND_TOL


def test_at_bound_flagged_for_primary():
    opt = optimal_damping(paper_vehicle(), KMH[120], "primary", band=PAPER_BAND,
                          bounds=(0.5, 0.9))
    assert opt.at_bound
    assert abs(opt.damping_ratio - 0.5) <= BOUND_TOL


def test_primary_optimum_does_not_depend_on_secondary_damping():
    # eq. (4): the bogie pitch is decoupled from the car body and the secondary suspension
    results = [
        optimal_damping(paper_vehicle().with_damping_ratios(secondary=zc), KMH[180], "primary",
                        band=PAPER_BAND)
        for zc in (0.02, 0.1, 0.45)
    ]
    for r in results[1:]:
        assert abs(r.damping_ratio - results[0].damping_ratio) <= DECOUPLED_TOL
        assert math.isclose(r.rms, results[0].rms, rel_tol=DECOUPLED_TOL)
    assert [r.other_damping_ratio for r in results] == pytest.approx([0.02, 0.1, 0.45],
                                                                     rel=1e-12)


def test_result_records_its_inputs():
    v = paper_vehicle().with_damping_ratios(primary=0.3, secondary=0.2)
    opt = optimal_damping(v, KMH[240], "x=3.5", band=PAPER_BAND, filtering="none",
                          bounds=(0.05, 0.6), n_grid=25)
    assert opt.target == Target("carbody", 3.5, "car body at x = 3.5 m")
    assert opt.speed == pytest.approx(KMH[240], rel=1e-15)
    assert opt.bounds == (0.05, 0.6)
    assert opt.filtering == "none"
    assert opt.other_damping_ratio == pytest.approx(0.3, rel=1e-12)
    assert opt.limits_hz == pytest.approx((0.0, KMH[240] / 1.5), rel=1e-12)
    assert opt.curve_damping_ratio.size == 25


# -- targets ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "kind", "x"),
    [
        ("primary", "primary", 0.0),
        ("centre", "carbody", 0.0),
        ("center", "carbody", 0.0),
        ("  Centre ", "carbody", 0.0),
        ("above-bogie", "carbody", 9.6),
        ("x=3.0", "carbody", 3.0),
        ("x=-7.25", "carbody", -7.25),
        ("X=1e-1", "carbody", 0.1),
    ],
)
def test_parse_target(text, kind, x):
    t = parse_target(text, paper_vehicle())
    assert t.kind == kind
    assert t.x == pytest.approx(x, rel=1e-12, abs=1e-15)
    assert t.varies == ("primary" if kind == "primary" else "secondary")
    assert t.label


@pytest.mark.parametrize(
    "text", ["bogus", "", "x=", "x=abc", "x=nan", "x=inf", "x=-inf", "above_bogie", "3.0"]
)
def test_parse_target_errors(text):
    with pytest.raises(InputError) as info:
        parse_target(text, paper_vehicle())
    assert info.value.problems[0][0] == "target"
    assert repr(text) in str(info.value)


def test_optimal_damping_refuses_bad_target_string():
    with pytest.raises(InputError, match="target"):
        optimal_damping(paper_vehicle(), KMH[120], "middle", band=PAPER_BAND)


@pytest.mark.parametrize(
    "bounds", [(0.5, 0.1), (0.2, 0.2), (-0.1, 0.5), (math.nan, 0.5), (0.1, math.inf)]
)
def test_optimal_damping_refuses_bad_bounds(bounds):
    with pytest.raises(InputError) as info:
        optimal_damping(paper_vehicle(), KMH[120], "centre", band=PAPER_BAND, bounds=bounds)
    assert info.value.problems[0][0] == "bounds"
    assert repr(bounds[0]) in str(info.value) and repr(bounds[1]) in str(info.value)


@pytest.mark.parametrize("speed", [0.0, -5.0, math.nan, math.inf])
def test_optimal_damping_refuses_bad_speed(speed):
    with pytest.raises(InputError) as info:
        optimal_damping(paper_vehicle(), speed, "centre", band=PAPER_BAND)
    assert info.value.problems[0][0] == "speed"


def test_optimal_damping_refuses_bad_filtering():
    with pytest.raises(InputError) as info:
        optimal_damping(paper_vehicle(), KMH[120], "centre", band=PAPER_BAND,
                        filtering="sometimes")
    assert info.value.problems[0][0] == "filtering"
    assert "'sometimes'" in str(info.value)


def test_comfort_criterion_takes_the_wb_parameter_set():
    # the criterion value at the optimum is N = 6 a_wb with the Wb set asked for
    from railride.comfort import weighting

    v = paper_vehicle()
    values = {}
    for wb in ("Wb", "Wb-en12299"):
        r = optimal_damping(v, 160 / 3.6, "centre", criterion="comfort", wb=wb,
                            band_sensitivity=False)
        best = v.with_damping_ratios(secondary=r.damping_ratio)
        a_wb = rms(best, 160 / 3.6, 0.0, weighting=weighting(wb)).carbody[0]
        assert r.rms == pytest.approx(6.0 * float(a_wb), rel=1e-6)
        values[wb] = r.rms
    # the two sets differ by -8 % to +13 % between 4 and 16 Hz (docs/comfort.md)
    assert values["Wb-en12299"] != pytest.approx(values["Wb"], rel=1e-3)


# -- the search's machinery: many damping ratios at once, Brent's bounded search ------------

#: The rational (Woodbury) form of a damping-ratio line against one dense solve per
#: design: rounding, relative, of the mean squares.
LINE_RTOL = 1e-12
#: The optima of the shared machinery against the reference search below [-].
SAME_OPTIMUM = 1e-9


def _dense_mean_square(vehicles, rows, speed, limits, filtering, level):
    """Mean squares ``(designs, outputs)`` on quadrature ``level``, written out from the
    definitions: the Gauss-Legendre nodes of railride.spectra.quadrature_nodes (panels of
    4 % of the frequency, at most a quarter of the geometric filter's shortest period),
    weights ``2 w omega^4 G(omega)``, and one pivoted dense solve (LAPACK) per design and
    node."""
    from railride.model import build_model
    from railride.response import axle_inputs
    from railride.spectra import quadrature_nodes
    from railride.track import paper_track

    model = build_model(vehicles)
    axles = model.axle_positions
    span = float(np.ptp(axles))
    width = min(0.25 * speed / span, 1.0) if filtering == "geometric" else 1.0
    f, w = quadrature_nodes(limits[0], limits[1], width, level)
    om = 2 * np.pi * f
    weight = 2.0 * w * om**4 * paper_track().psd_angular_frequency(om, speed)
    u = axle_inputs(om, speed, axles, filtering)
    z = (model.stiffness[:, None] - om[None, :, None, None] ** 2 * model.mass[:, None]
         + 1j * om[None, :, None, None] * model.damping[:, None])
    r = (model.input_stiffness[:, None]
         + 1j * om[None, :, None, None] * model.input_damping[:, None]) @ u[None, :, :, None]
    h = np.einsum("on,dfn->dfo", rows, np.linalg.solve(z, r)[..., 0])
    return np.einsum("dfo,f->do", h.real**2 + h.imag**2, weight)


def _reference_optimum(vehicle, speed, target, band, filtering="geometric", n_grid=20,
                       xtol=1e-5, rtol=1e-6):
    """optimal_damping written out one design at a time: the quadrature level of the least
    damped grid design (the RMS changing by less than rtol from the level below), the grid
    minimum refined by scipy's bounded Brent, every design solved on its own
    (:func:`_dense_mean_square`)."""
    import scipy.optimize

    from railride.model import build_model
    from railride.response import output_rows
    from railride.track import paper_track

    t = parse_target(target, vehicle)
    limits = band.limits(speed, paper_track())
    grid = np.linspace(1.0 / n_grid, 1.0, n_grid)

    def design(z):
        return vehicle.with_damping_ratios(**{t.varies: float(z)})

    rows = output_rows(build_model(vehicle), vehicle, [] if t.kind == "primary" else [t.x],
                       bogie_pitch=t.kind == "primary")

    def curve(zs, level):
        return np.sqrt(_dense_mean_square([design(z) for z in zs], rows, speed, limits,
                                          filtering, level)[:, 0])

    level, prev = 0, curve(grid[:1], 0)[0]
    while True:
        level += 1
        cur = curve(grid[:1], level)[0]
        if abs(cur - prev) <= rtol * cur:
            break
        prev = cur
    values = curve(grid, level)
    i = int(np.argmin(values))
    a = grid[i - 1] if i > 0 else 0.0
    b = grid[i + 1] if i < grid.size - 1 else 1.0
    res = scipy.optimize.minimize_scalar(lambda z: float(curve([z], level)[0]),
                                         bounds=(max(a, 1e-12), b), method="bounded",
                                         options={"xatol": xtol})
    return float(res.x) if res.fun <= values[i] else float(grid[i])


@pytest.mark.parametrize(("target", "kmh", "filtering", "held"), [
    pytest.param("primary", 180, "geometric", 0.10, id="primary-180"),
    pytest.param("centre", 240, "none", 0.245, id="centre-no-filtering-240"),
    pytest.param("above-bogie", 120, "geometric", 0.365, id="above-bogie-filtering-120"),
])
def test_optimum_equals_the_one_design_at_a_time_search(target, kmh, filtering, held):
    base = paper_vehicle()
    varies = parse_target(target, base).varies
    v = base.with_damping_ratios(**({"secondary": held} if varies == "primary"
                                    else {"primary": held}))
    opt = optimal_damping(v, KMH[kmh], target, band=PAPER_BAND, filtering=filtering,
                          band_sensitivity=False)
    ref = _reference_optimum(v, KMH[kmh], target, PAPER_BAND, filtering)
    assert opt.damping_ratio == pytest.approx(ref, abs=SAME_OPTIMUM)


def _vehicles():
    import dataclasses
    from pathlib import Path

    from railride import load_vehicle

    examples = Path(__file__).resolve().parents[1] / "examples"
    return {
        "paper": paper_vehicle(),
        "flexible": load_vehicle(examples / "flexible_vehicle.toml"),
        "maxwell": dataclasses.replace(paper_vehicle(), primary_series_stiffness=2.0e6,
                                       secondary_series_stiffness=5.0e5),
    }


@pytest.mark.parametrize("name", ["paper", "flexible", "maxwell"])
@pytest.mark.parametrize(("varies", "filtering"), [("primary", "geometric"),
                                                   ("secondary", "geometric"),
                                                   ("secondary", "none")])
def test_line_quadrature_equals_one_dense_solve_per_design(name, varies, filtering):
    from railride.model import build_model
    from railride.optimize import _LineQuadrature
    from railride.response import output_rows
    from railride.track import paper_track

    v = _vehicles()[name]
    speed, track = KMH[180], paper_track()
    bands = [PAPER_BAND.limits(speed, track), (0.4, 30.0)]
    rows = output_rows(build_model(v), v, [0.0, v.a2], bogie_pitch=True)
    quad = _LineQuadrature(v, varies, rows, speed, bands, track, filtering, None, 0.02)
    zs = np.array([0.02, 0.05, 0.13, 0.3, 0.77, 1.5])
    designs = [v.with_damping_ratios(**{varies: float(z)}) for z in zs]
    for level in (0, 1):
        got = quad.mean_square(zs, level)  # (Z, O, band)
        for k, lim in enumerate(bands):
            ref = _dense_mean_square(designs, rows, speed, lim, filtering, level)
            np.testing.assert_allclose(got[:, :, k], ref, rtol=LINE_RTOL, atol=0)


def test_line_uses_the_rational_form_for_the_paper_vehicle():
    # 4 primary dampers and 2 secondary ones: ranks 4 and 2, not the one-by-one solve
    from railride.optimize import _affine_damping

    v = paper_vehicle()
    assert _affine_damping(v, "primary", 0.05)[1].shape[1] == 4
    assert _affine_damping(v, "secondary", 0.05)[1].shape[1] == 2


def _test_functions():
    return {
        "quadratic": (lambda x: (x - 0.3) ** 2, (0.0, 1.0)),
        "quartic": (lambda x: (x - 0.123) ** 4 + 0.1 * x, (-1.0, 1.0)),
        "cosine": (lambda x: -math.cos(3 * x) + 0.05 * x * x, (-0.5, 1.7)),
        "edge": (lambda x: x, (0.2, 0.9)),  # the minimum on the bound
        "kink": (lambda x: abs(x - 0.61), (0.0, 1.0)),
    }


@pytest.mark.parametrize("name", list(_test_functions()))
@pytest.mark.parametrize("xatol", [1e-5, 1e-3])
def test_bounded_search_visits_the_points_of_scipys(name, xatol):
    import scipy.optimize

    from railride.optimize import _minimize_bounded

    fn, bounds = _test_functions()[name]
    seen_ours, seen_scipy = [], []
    x, fx = _minimize_bounded(lambda z: seen_ours.append(z) or fn(z), bounds, xatol)
    res = scipy.optimize.minimize_scalar(lambda z: seen_scipy.append(float(z)) or fn(z),
                                         bounds=bounds, method="bounded",
                                         options={"xatol": xatol})
    assert seen_ours == seen_scipy  # the same points, in the same order, exactly
    assert (x, fx) == (float(res.x), float(res.fun))


def test_searches_run_in_step_give_each_ones_result():
    from railride.optimize import _bounded_search, _minimize_bounded, _run_searches

    fns = list(_test_functions().values())
    batches = []

    def evaluate(indices, xs):
        batches.append(len(indices))
        return [fns[i][0](x) for i, x in zip(indices, xs, strict=True)]

    together = _run_searches([_bounded_search(b[0], b[1], 1e-5) for _, b in fns], evaluate)
    alone = [_minimize_bounded(f, b, 1e-5) for f, b in fns]
    assert together == alone
    assert batches[0] == len(fns)  # the first evaluations in one batch


def test_line_in_node_chunks_and_solved_design_by_design_give_the_same_values(monkeypatch):
    import railride.optimize as opt_module
    from railride.model import build_model
    from railride.response import axle_inputs, output_rows

    v = paper_vehicle()
    model = build_model(v)
    rows = output_rows(model, v, [0.0, v.a2], bogie_pitch=True)
    omega = 2 * np.pi * np.linspace(0.1, 40.0, 5003)
    u = axle_inputs(omega, KMH[180], model.axle_positions)
    zs = np.array([0.05, 0.2, 0.9])
    for varies in ("primary", "secondary"):
        whole = opt_module._line(v, varies, rows, omega, u, 0.05).power(zs)
        with monkeypatch.context() as mp:
            mp.setattr(opt_module, "_LINE_NODES", 1000)  # 6 eliminations of <= 1000 nodes
            chunked = opt_module._line(v, varies, rows, omega, u, 0.05).power(zs)
        np.testing.assert_array_equal(chunked, whole)  # node by node: the same arithmetic
        with monkeypatch.context() as mp:  # no rational form: one solve per design
            mp.setattr(opt_module, "_affine_damping", lambda *a: None)
            direct = opt_module._line(v, varies, rows, omega, u, 0.05)
            assert direct.num is None
            # |h|^2 node by node, to rounding of the largest (near a filter zero the
            # values are 1e-12 of it)
            np.testing.assert_allclose(direct.power(zs), whole, rtol=LINE_RTOL,
                                       atol=LINE_RTOL * float(whole.max()))
