"""Every number printed in Dumitriu's numerical application, reproduced by ``reproduce()``.

The published values are copied here from the paper
(/work/shared/paper/dumitriu-vertical-suspension-damping.md), not imported from railride,
so that a change of ``railride.reproduction.PUBLISHED`` cannot hide a regression.
``reproduce()`` is computed once per session (fixture ``reproduction`` in conftest.py).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

# -- the paper's numbers ---------------------------------------------------------------

#: "The RMS value of the defects is 1.57 mm"
TRACK_RMS_MM = 1.57
#: "the bounce low natural frequency is situated about 1 Hz", "circa 1 Hz"
BOUNCE_HZ = 1.0
#: "the low resonance of the car body pitch at 1.45 Hz"
PITCH_HZ = 1.45
#: "The high bounce and pitch natural frequencies influence ... at about 6.9 Hz"
BOGIE_HZ = 6.9
#: at 120 km/h: wheelbase filter minima every 12.82 Hz, the first at 6.41 Hz
WHEELBASE_FIRST_MINIMUM_HZ = 6.41
WHEELBASE_MINIMUM_SPACING_HZ = 12.82
#: at 120 km/h: bogie spacing filter minima every 1.74 Hz, the first at 0.87 Hz
BOGIE_SPACING_FIRST_MINIMUM_HZ = 0.87
BOGIE_SPACING_MINIMUM_SPACING_HZ = 1.74
#: Fig. 5: "The optimum values of the damping ratio are 0.365, 0.305 and 0.245"
PRIMARY = {120: 0.365, 180: 0.305, 240: 0.245}
#: Fig. 6: "0.165, 0.115 and 0.160 ... when the filtering effect is simulated and 0.195,
#: 0.165 and 0.145 for case of the non-filtering"
SECONDARY_CENTRE_FILTERING = {120: 0.165, 180: 0.115, 240: 0.160}
SECONDARY_CENTRE_NO_FILTERING = {120: 0.195, 180: 0.165, 240: 0.145}
#: Fig. 7: "the damping ratio has to be 0.240, 0.220 and 0.180 ... By overlooking the
#: filtering effect ... 0.135, 0.115 and 0.105"
SECONDARY_ABOVE_BOGIE_FILTERING = {120: 0.240, 180: 0.220, 240: 0.180}
SECONDARY_ABOVE_BOGIE_NO_FILTERING = {120: 0.135, 180: 0.115, 240: 0.105}
#: Fig. 8: "a particular velocity range around 90 km/h when the acceleration is higher"
FIGURE8_LOCAL_MAXIMUM_KMH = 90.0

# -- tolerances ------------------------------------------------------------------------

PRIMARY_TOL = 0.02  # the issue's tolerance for the 3 primary optima
SECONDARY_TOL = 0.005  # the issue's tolerance for the 12 secondary optima
TRACK_RMS_TOL_MM = 0.005  # printed to 0.01 mm
PITCH_TOL_HZ = 0.005  # printed to 0.01 Hz
ABOUT_1_HZ_TOL = 0.1  # "about 1 Hz"
ABOUT_6_9_HZ_TOL = 0.05  # "about 6.9 Hz", printed to 0.1 Hz
FILTER_TOL_HZ = 0.005  # printed to 0.01 Hz
AROUND_90_KMH_TOL = 10.0  # "a particular velocity range around 90 km/h"


def row(rep, key: str):
    rows = [r for r in rep.rows if r.key == key]
    assert len(rows) == 1, f"{key}: {len(rows)} rows"
    return rows[0]


def check_optimum(rep, group: str, kmh: int, published: float, tol: float) -> None:
    computed = rep.optimal_damping[group][kmh]
    assert abs(computed - published) <= tol, (group, kmh, computed, published)
    r = row(rep, f"{group}_{kmh}")
    assert r.computed == computed
    assert r.published == published


# -- track and natural frequencies -----------------------------------------------------


def test_dumitriu_track_rms(reproduction):
    assert abs(reproduction.track_rms_mm - TRACK_RMS_MM) <= TRACK_RMS_TOL_MM
    # eq. (18): sigma = sqrt(A) / (sqrt(2 pi) B) with A = 2.004e-6, B = 0.36
    exact_mm = math.sqrt(2.004e-6) / (math.sqrt(2 * math.pi) * 0.36) * 1e3
    assert math.isclose(reproduction.track_rms_mm, exact_mm, rel_tol=1e-9)


def test_dumitriu_natural_frequency_bounce_about_1_hz(reproduction):
    f = row(reproduction, "bounce_hz").computed
    assert abs(f - BOUNCE_HZ) <= ABOUT_1_HZ_TOL
    assert f == pytest.approx(reproduction.natural_frequencies_hz[0], rel=1e-12)


def test_dumitriu_natural_frequency_pitch_1_45_hz(reproduction):
    f = row(reproduction, "pitch_hz").computed
    assert abs(f - PITCH_HZ) <= PITCH_TOL_HZ
    assert f == pytest.approx(reproduction.natural_frequencies_hz[1], rel=1e-12)


def test_dumitriu_natural_frequency_bogie_bounce_about_6_9_hz(reproduction):
    fn = np.sort(reproduction.natural_frequencies_hz)
    # the symmetric and antisymmetric bogie bounce modes, the 3rd and 4th frequencies
    for f in fn[2:4]:
        assert abs(f - BOGIE_HZ) <= ABOUT_6_9_HZ_TOL, fn
    assert len(fn) == 6


# -- geometric filter at 120 km/h ------------------------------------------------------


def test_dumitriu_wheelbase_filter_first_minimum_6_41_hz(reproduction):
    f = row(reproduction, "wheelbase_first_minimum_hz").computed
    assert abs(f - WHEELBASE_FIRST_MINIMUM_HZ) <= FILTER_TOL_HZ
    assert f == pytest.approx((120 / 3.6) / (4 * 1.3), rel=1e-9)  # V / 4 a1


def test_dumitriu_wheelbase_filter_minimum_spacing_12_82_hz(reproduction):
    f = row(reproduction, "wheelbase_minimum_spacing_hz").computed
    assert abs(f - WHEELBASE_MINIMUM_SPACING_HZ) <= FILTER_TOL_HZ
    assert f == pytest.approx((120 / 3.6) / (2 * 1.3), rel=1e-9)  # V / 2 a1


def test_dumitriu_bogie_spacing_filter_first_minimum_0_87_hz(reproduction):
    f = row(reproduction, "bogie_spacing_first_minimum_hz").computed
    assert abs(f - BOGIE_SPACING_FIRST_MINIMUM_HZ) <= FILTER_TOL_HZ
    assert f == pytest.approx((120 / 3.6) / (4 * 9.6), rel=1e-9)  # V / 4 a2


def test_dumitriu_bogie_spacing_filter_minimum_spacing_1_74_hz(reproduction):
    f = row(reproduction, "bogie_spacing_minimum_spacing_hz").computed
    assert abs(f - BOGIE_SPACING_MINIMUM_SPACING_HZ) <= FILTER_TOL_HZ
    assert f == pytest.approx((120 / 3.6) / (2 * 9.6), rel=1e-9)  # V / 2 a2


# -- Figure 5: primary optima ----------------------------------------------------------


def test_dumitriu_primary_optimum_120_kmh(reproduction):
    check_optimum(reproduction, "primary", 120, PRIMARY[120], PRIMARY_TOL)


def test_dumitriu_primary_optimum_180_kmh(reproduction):
    check_optimum(reproduction, "primary", 180, PRIMARY[180], PRIMARY_TOL)


def test_dumitriu_primary_optimum_240_kmh(reproduction):
    check_optimum(reproduction, "primary", 240, PRIMARY[240], PRIMARY_TOL)


def test_dumitriu_primary_optimum_decreases_with_speed(reproduction):
    # conclusions: "The optimal values of the damping ratio ... decrease when the vehicle
    # velocity increases"
    opt = reproduction.optimal_damping["primary"]
    assert opt[120] > opt[180] > opt[240]


# -- Figure 6: secondary optima at the car body centre ---------------------------------


def test_dumitriu_secondary_optimum_centre_filtering_120_kmh(reproduction):
    check_optimum(reproduction, "secondary_centre_filtering", 120,
                  SECONDARY_CENTRE_FILTERING[120], SECONDARY_TOL)


def test_dumitriu_secondary_optimum_centre_filtering_180_kmh(reproduction):
    check_optimum(reproduction, "secondary_centre_filtering", 180,
                  SECONDARY_CENTRE_FILTERING[180], SECONDARY_TOL)


def test_dumitriu_secondary_optimum_centre_filtering_240_kmh(reproduction):
    check_optimum(reproduction, "secondary_centre_filtering", 240,
                  SECONDARY_CENTRE_FILTERING[240], SECONDARY_TOL)


def test_dumitriu_secondary_optimum_centre_no_filtering_120_kmh(reproduction):
    check_optimum(reproduction, "secondary_centre_no_filtering", 120,
                  SECONDARY_CENTRE_NO_FILTERING[120], SECONDARY_TOL)


def test_dumitriu_secondary_optimum_centre_no_filtering_180_kmh(reproduction):
    check_optimum(reproduction, "secondary_centre_no_filtering", 180,
                  SECONDARY_CENTRE_NO_FILTERING[180], SECONDARY_TOL)


def test_dumitriu_secondary_optimum_centre_no_filtering_240_kmh(reproduction):
    check_optimum(reproduction, "secondary_centre_no_filtering", 240,
                  SECONDARY_CENTRE_NO_FILTERING[240], SECONDARY_TOL)


# -- Figure 7: secondary optima above the bogie ----------------------------------------


def test_dumitriu_secondary_optimum_above_bogie_filtering_120_kmh(reproduction):
    check_optimum(reproduction, "secondary_above_bogie_filtering", 120,
                  SECONDARY_ABOVE_BOGIE_FILTERING[120], SECONDARY_TOL)


def test_dumitriu_secondary_optimum_above_bogie_filtering_180_kmh(reproduction):
    check_optimum(reproduction, "secondary_above_bogie_filtering", 180,
                  SECONDARY_ABOVE_BOGIE_FILTERING[180], SECONDARY_TOL)


def test_dumitriu_secondary_optimum_above_bogie_filtering_240_kmh(reproduction):
    check_optimum(reproduction, "secondary_above_bogie_filtering", 240,
                  SECONDARY_ABOVE_BOGIE_FILTERING[240], SECONDARY_TOL)


def test_dumitriu_secondary_optimum_above_bogie_no_filtering_120_kmh(reproduction):
    check_optimum(reproduction, "secondary_above_bogie_no_filtering", 120,
                  SECONDARY_ABOVE_BOGIE_NO_FILTERING[120], SECONDARY_TOL)


def test_dumitriu_secondary_optimum_above_bogie_no_filtering_180_kmh(reproduction):
    check_optimum(reproduction, "secondary_above_bogie_no_filtering", 180,
                  SECONDARY_ABOVE_BOGIE_NO_FILTERING[180], SECONDARY_TOL)


def test_dumitriu_secondary_optimum_above_bogie_no_filtering_240_kmh(reproduction):
    check_optimum(reproduction, "secondary_above_bogie_no_filtering", 240,
                  SECONDARY_ABOVE_BOGIE_NO_FILTERING[240], SECONDARY_TOL)


def test_dumitriu_secondary_optimum_above_bogie_decreases_with_speed(reproduction):
    for group in ("secondary_above_bogie_filtering", "secondary_above_bogie_no_filtering"):
        opt = reproduction.optimal_damping[group]
        assert opt[120] > opt[180] > opt[240], group


# -- Figures 6 and 7: curves -----------------------------------------------------------


@pytest.mark.parametrize("kmh", [120, 180, 240])
def test_dumitriu_figures6_7_no_filtering_overestimates(reproduction, kmh):
    # "the acceleration is overestimated if the filtering effect is neglected"; and above
    # the bogie "the acceleration is significantly higher" than at the centre
    c = reproduction.curves
    filt, none = c[f"fig67_geometric_{kmh}"], c[f"fig67_none_{kmh}"]
    assert filt.shape == (c["fig67_zeta"].size, 2)
    assert np.all(none > filt)
    assert np.all(filt[:, 1] > 1.5 * filt[:, 0])  # above the bogie / centre > 1.5


# -- Figure 8 --------------------------------------------------------------------------


def test_dumitriu_figure8_local_maximum_near_90_kmh(reproduction):
    vmax = row(reproduction, "figure8_local_maximum_kmh").computed
    assert abs(vmax - FIGURE8_LOCAL_MAXIMUM_KMH) <= AROUND_90_KMH_TOL
    # the curve itself: the centre RMS rises to a maximum and falls again around vmax
    c = reproduction.curves
    speeds, xs, table = c["fig8_speed_kmh"], c["fig8_x_m"], c["fig8_rms"]
    centre = table[:, int(np.argmin(np.abs(xs)))]
    assert xs[int(np.argmin(np.abs(xs)))] == 0.0
    near = (speeds >= vmax - 15) & (speeds <= vmax + 15)
    i = int(np.argmax(np.where(near, centre, -np.inf)))
    assert abs(speeds[i] - vmax) <= 5.0
    lower = centre[(speeds >= vmax - 25) & (speeds <= vmax - 15)]
    upper = centre[(speeds >= vmax + 15) & (speeds <= vmax + 25)]
    assert centre[i] > lower.max() and centre[i] > upper.max()


def test_dumitriu_figure8_ends_exceed_centre(reproduction):
    # "the acceleration increases ... from the car body centre to the car body ends"
    c = reproduction.curves
    speeds, xs, table = c["fig8_speed_kmh"], c["fig8_x_m"], c["fig8_rms"]
    assert speeds[0] == 40.0 and speeds[-1] == 240.0
    assert xs[0] == pytest.approx(-9.6) and xs[-1] == pytest.approx(9.6)
    centre = table[:, int(np.argmin(np.abs(xs)))]
    assert np.all(table[:, 0] > centre)
    assert np.all(table[:, -1] > centre)
    # an end is the roughest point of the car body at every speed
    assert np.all(np.maximum(table[:, 0], table[:, -1]) >= table.max(axis=1))


def test_dumitriu_figure8_acceleration_grows_with_speed(reproduction):
    # "Generally speaking, the acceleration increases along to the velocity"
    table = reproduction.curves["fig8_rms"]
    assert np.all(table[-1] > table[0])


# -- the comparison table --------------------------------------------------------------

PUBLISHED_TABLE = {
    "track_rms_mm": TRACK_RMS_MM,
    "bounce_hz": BOUNCE_HZ,
    "pitch_hz": PITCH_HZ,
    "bogie_hz": BOGIE_HZ,
    "wheelbase_first_minimum_hz": WHEELBASE_FIRST_MINIMUM_HZ,
    "wheelbase_minimum_spacing_hz": WHEELBASE_MINIMUM_SPACING_HZ,
    "bogie_spacing_first_minimum_hz": BOGIE_SPACING_FIRST_MINIMUM_HZ,
    "bogie_spacing_minimum_spacing_hz": BOGIE_SPACING_MINIMUM_SPACING_HZ,
    "figure8_local_maximum_kmh": FIGURE8_LOCAL_MAXIMUM_KMH,
    **{f"primary_{k}": v for k, v in PRIMARY.items()},
    **{f"secondary_centre_filtering_{k}": v for k, v in SECONDARY_CENTRE_FILTERING.items()},
    **{f"secondary_centre_no_filtering_{k}": v
       for k, v in SECONDARY_CENTRE_NO_FILTERING.items()},
    **{f"secondary_above_bogie_filtering_{k}": v
       for k, v in SECONDARY_ABOVE_BOGIE_FILTERING.items()},
    **{f"secondary_above_bogie_no_filtering_{k}": v
       for k, v in SECONDARY_ABOVE_BOGIE_NO_FILTERING.items()},
}


def test_table_has_every_published_number(reproduction):
    assert len(PUBLISHED_TABLE) == 24
    for key, published in PUBLISHED_TABLE.items():
        r = row(reproduction, key)
        assert r.published == published, key
        assert math.isclose(r.difference, r.computed - published, rel_tol=1e-12,
                            abs_tol=1e-15), key
        assert r.difference_text == f"{r.computed - published:+.4f}", key
        assert r.ok, (key, r.computed, published, r.tolerance)


def test_table_tolerances_are_the_issues(reproduction):
    for key in PUBLISHED_TABLE:
        r = row(reproduction, key)
        if key.startswith("primary_"):
            assert r.tolerance == PRIMARY_TOL, key
        elif key.startswith("secondary_"):
            assert r.tolerance == SECONDARY_TOL, key


def test_every_row_ok(reproduction):
    bad = [(r.key, r.computed, r.published) for r in reproduction.rows if not r.ok]
    assert bad == []
    assert all("ok" in r.verdict for r in reproduction.rows)


def test_to_json_is_json_serialisable(reproduction):
    data = reproduction.to_json()
    text = json.dumps(data, allow_nan=False)
    back = json.loads(text)
    assert back["track_rms_mm"] == reproduction.track_rms_mm
    assert back["optimal_damping"]["primary"]["120"] == reproduction.optimal_damping[
        "primary"][120]
    assert len(back["table"]) == len(reproduction.rows)
    assert np.asarray(back["figure8"]["rms_m_s2"]).shape == reproduction.curves["fig8_rms"].shape
    assert back["band"]["wavelength_min_m"] == 1.5
    assert back["band"]["f_min_hz"] == 0.0


@pytest.mark.parametrize("target", ["primary", "above-bogie"])
def test_band_study_shared_optima_equal_optimal_damping(target):
    """The band study shares the grid and the least damped design across bands: its
    optima are those of optimal_damping band by band, to 1e-9 (the same quadrature; only
    the order of the sums differs)."""
    from railride.optimize import optimal_damping
    from railride.reproduction import _optima_over_bands
    from railride.spectra import Band
    from railride.vehicle import paper_vehicle

    v = paper_vehicle().with_damping_ratios(primary=0.305)
    bands = {"f 0-30 Hz": Band(f_max=30.0),
             "1.5-100 m": Band(wavelength_min=1.5, wavelength_max=100.0)}
    shared = _optima_over_bands(v, 180 / 3.6, target, bands)
    for label, band in bands.items():
        one = optimal_damping(v, 180 / 3.6, target, band=band, band_sensitivity=False)
        assert shared[label] == pytest.approx(one.damping_ratio, abs=1e-9)


# -- the shared machinery against the definitions ---------------------------------------

#: Shared transfer functions (rational in the damping ratio, batched over speeds) against
#: one dense solve per design and node: rounding, relative.
SHARED_RTOL = 1e-11


def _dense_mean_squares(vehicles, x, speed, band, filtering="geometric", level=1,
                        bogie_pitch=False, weighting=None):
    """Mean squares ``(designs, outputs)`` from the definitions: the Gauss-Legendre nodes
    of railride.spectra.quadrature_nodes (panels of 4 % of the frequency, at most a quarter
    of the geometric filter's shortest period), weights ``2 w omega^4 G |W|^2`` and one
    pivoted dense solve (LAPACK) per design and node."""
    from railride.model import build_model
    from railride.response import axle_inputs, output_rows
    from railride.spectra import quadrature_nodes
    from railride.track import paper_track

    model = build_model(vehicles)
    track = paper_track()
    rows = output_rows(model, vehicles[0], x, bogie_pitch)
    lo, hi = band.limits(speed, track)
    span = float(np.ptp(model.axle_positions))
    width = min(0.25 * speed / span, 1.0) if filtering == "geometric" else 1.0
    f, w = quadrature_nodes(lo, hi, width, level)
    om = 2 * np.pi * f
    weight = 2.0 * w * om**4 * track.psd_angular_frequency(om, speed)
    if weighting is not None:
        weight = weight * np.abs(weighting(f)) ** 2
    u = axle_inputs(om, speed, model.axle_positions, filtering)
    z = (model.stiffness[:, None] - om[None, :, None, None] ** 2 * model.mass[:, None]
         + 1j * om[None, :, None, None] * model.damping[:, None])
    r = (model.input_stiffness[:, None]
         + 1j * om[None, :, None, None] * model.input_damping[:, None]) @ u[None, :, :, None]
    h = np.einsum("on,dfn->dfo", rows, np.linalg.solve(z, r)[..., 0])
    return np.einsum("dfo,f->do", h.real**2 + h.imag**2, weight)


def _dense_rms(vehicles, x, speed, band, rtol=1e-6, **kw):
    """The RMS on the first level from 1 up at which every value changes by less than
    ``rtol`` from the level below (railride.rms's test)."""
    level, prev = 0, np.sqrt(_dense_mean_squares(vehicles, x, speed, band, level=0, **kw))
    while True:
        level += 1
        cur = np.sqrt(_dense_mean_squares(vehicles, x, speed, band, level=level, **kw))
        if np.all(np.abs(cur - prev) <= rtol * cur):
            return cur
        prev = cur


@pytest.mark.parametrize("kmh", [120, 240])
def test_figure_curves_equal_dense_solves(reproduction, kmh):
    from railride.reproduction import PAPER_BAND, PUBLISHED
    from railride.vehicle import paper_vehicle

    c = reproduction.curves
    v = paper_vehicle()
    speed = kmh / 3.6
    fig5 = _dense_rms([v.with_damping_ratios(primary=float(z)) for z in c["fig5_zeta"]], [],
                      speed, PAPER_BAND, bogie_pitch=True)
    np.testing.assert_allclose(c[f"fig5_{kmh}"], fig5[:, 0], rtol=SHARED_RTOL, atol=0)
    base = v.with_damping_ratios(primary=PUBLISHED["primary"][kmh])
    designs = [base.with_damping_ratios(secondary=float(z)) for z in c["fig67_zeta"]]
    for filt in ("geometric", "none"):
        ref = _dense_rms(designs, [0.0, v.a2], speed, PAPER_BAND, filtering=filt)
        np.testing.assert_allclose(c[f"fig67_{filt}_{kmh}"], ref, rtol=SHARED_RTOL, atol=0)


def test_figure8_and_comfort_map_equal_dense_solves():
    from railride.comfort import en12299, sperling, weighting
    from railride.reproduction import COMFORT_SPEEDS_KMH, PAPER_BAND, _reproduce
    from railride.vehicle import paper_vehicle

    rep, cmap = _reproduce(PAPER_BAND, n_curve=5, comfort=True)
    c = rep.curves
    fig8 = paper_vehicle().with_damping_ratios(primary=0.245, secondary=0.180)
    xs = c["fig8_x_m"]
    for i in (0, 10, 40):  # 40, 90 and 240 km/h
        ref = _dense_rms([fig8], xs, c["fig8_speed_kmh"][i] / 3.6, PAPER_BAND)
        np.testing.assert_allclose(c["fig8_rms"][i], ref[0], rtol=SHARED_RTOL, atol=0)
    np.testing.assert_array_equal(cmap.speed_kmh, COMFORT_SPEEDS_KMH)
    np.testing.assert_array_equal(cmap.x, xs)
    assert (cmap.zeta_primary, cmap.zeta_secondary) == pytest.approx((0.245, 0.180),
                                                                      rel=1e-12)
    for i in (0, 5, 20):  # 40, 90 and 240 km/h
        speed = COMFORT_SPEEDS_KMH[i] / 3.6
        a_wb = _dense_rms([fig8], xs, speed, PAPER_BAND, weighting=weighting("Wb"))[0]
        a_sp = _dense_rms([fig8], xs, speed, PAPER_BAND,
                          weighting=weighting("sperling-vertical"))[0]
        n = [en12299.comfort_index_simplified(float(a)) for a in a_wb]
        wz = [sperling.ride_index(float(a)) for a in a_sp]
        np.testing.assert_allclose(cmap.comfort_index_n[i], n, rtol=SHARED_RTOL, atol=0)
        np.testing.assert_allclose(cmap.sperling_wz[i], wz, rtol=SHARED_RTOL, atol=0)


def test_natural_frequencies_equal_railride_modes(reproduction):
    from railride.model import build_model, modes
    from railride.vehicle import paper_vehicle

    m = modes(build_model(paper_vehicle()))
    np.testing.assert_allclose(reproduction.natural_frequencies_hz, m.natural_frequencies_hz,
                               rtol=1e-12, atol=0)
    label = dict(zip(m.labels, m.natural_frequencies_hz, strict=True))
    assert row(reproduction, "bounce_hz").computed == pytest.approx(
        label["carbody.bounce"], rel=1e-12)
    assert row(reproduction, "pitch_hz").computed == pytest.approx(
        label["carbody.pitch"], rel=1e-12)


def test_filter_minima_are_the_zeros_of_the_cosines(reproduction):
    # cos(2 pi f a / V) = 0 at f = (2k + 1) V / (4 a): the paper's V / 4a rule, to 1e-11 Hz
    from railride.vehicle import paper_vehicle

    v = paper_vehicle()
    speed = 120 / 3.6
    for a, first, spacing in ((v.a1, "wheelbase_first_minimum_hz", "wheelbase_minimum_spacing_hz"),
                              (v.a2, "bogie_spacing_first_minimum_hz",
                               "bogie_spacing_minimum_spacing_hz")):
        assert row(reproduction, first).computed == pytest.approx(speed / (4 * a), abs=1e-11)
        assert row(reproduction, spacing).computed == pytest.approx(speed / (2 * a), abs=1e-11)


# -- the paper command's figure processes ------------------------------------------------


def _figure_job(path, text):
    """A stand-in figure: writes ``text`` to ``path``."""
    from pathlib import Path

    Path(path).write_text(text)
    return Path(path)


def _failing_job(path):
    raise ValueError(f"no figure for {path}")


def _pid_job(path):
    """Writes the id of the process that runs it to ``path``."""
    import os

    return _figure_job(path, str(os.getpid()))


def _dying_job(path, here):
    """Dies without a word in any process but ``here`` (a process id); draws there."""
    import os

    if os.getpid() != here:
        os._exit(3)
    return _figure_job(path, "drawn here")


@pytest.fixture
def figure_processes(monkeypatch, tmp_path):
    """railride.cli.core._PaperFigures with stand-in jobs for the paper's figures."""
    import railride.paper_figures
    from railride.cli.core import _PaperFigures

    def jobs(rep, out):
        return [(_figure_job, (out / "a.txt", "independent")),
                (_figure_job, (out / "b.txt", rep))]

    monkeypatch.setattr(railride.paper_figures, "_jobs", jobs)
    return _PaperFigures, tmp_path


@pytest.mark.parametrize("workers", [1, 2, 3])
def test_paper_figures_drawn_in_other_processes_or_here(figure_processes, workers):
    import os

    cls, out = figure_processes
    parallel = workers > 1
    figures = cls(out, workers)
    for fn, args in figures._paper_jobs("railride.paper.pending"):
        if "railride.paper.pending" not in args:
            figures.submit(fn, args)
    figures.submit_reproduction("numbers")
    extra = figures.submit(_pid_job, (out / "c.txt",))
    done = figures.wait()
    figures.stop()
    assert sorted(p.name for paths in done.values() for p in paths) == ["a.txt", "b.txt",
                                                                         "c.txt"]
    assert (out / "a.txt").read_text() == "independent"
    assert (out / "b.txt").read_text() == "numbers"
    drawn_by = int((out / "c.txt").read_text())
    assert (drawn_by != os.getpid()) == parallel  # in a worker exactly when parallel
    assert done[extra] == [out / "c.txt"]


def _gc_job(path):
    """Writes the state of the garbage collector of the process that runs it."""
    import gc

    return _figure_job(path, f"{gc.isenabled()} {gc.get_freeze_count() > 0}")


def test_paper_figures_keep_shared_objects_out_of_the_collector(figure_processes):
    """Before it forks the drawing processes the command's process freezes its objects out
    of the garbage collector (a pass would copy every page they share) until stop(); the
    drawing processes run with the collector off, their import frozen, and collect after
    each figure."""
    import gc

    cls, out = figure_processes
    assert gc.get_freeze_count() == 0
    figures = cls(out, 3)
    assert gc.get_freeze_count() > 0
    jobs = [figures.submit(_gc_job, (out / f"gc{i}.txt",)) for i in range(4)]
    done = figures.wait()
    assert gc.get_freeze_count() > 0  # until stop()
    figures.stop()
    assert gc.get_freeze_count() == 0 and gc.isenabled()
    for j in jobs:
        assert done[j][0].read_text() == "False True"


def test_paper_figures_error_raised_here(figure_processes):
    cls, out = figure_processes
    figures = cls(out, 2)
    figures.submit(_failing_job, (out / "x.png",))
    with pytest.raises(ValueError, match="no figure for"):
        figures.wait()
    figures.stop()
    assert figures.process is None


def test_paper_figures_left_by_a_dead_process_are_drawn_here(figure_processes):
    import os

    cls, out = figure_processes
    figures = cls(out, 2)
    first = figures.submit(_dying_job, (out / "x.txt", os.getpid()))
    second = figures.submit(_dying_job, (out / "y.txt", os.getpid()))  # both processes die
    done = figures.wait()
    figures.stop()
    assert figures.process is None
    assert done == {first: [out / "x.txt"], second: [out / "y.txt"]}
    assert (out / "x.txt").read_text() == (out / "y.txt").read_text() == "drawn here"


def _slow_job(path, pid_file):
    """Writes its process id to ``pid_file``, then takes 30 s."""
    import os
    import time
    from pathlib import Path

    tmp = Path(f"{pid_file}.tmp")  # whole when it appears: the test reads it at once
    tmp.write_text(str(os.getpid()))
    os.replace(tmp, pid_file)
    time.sleep(30)
    return _figure_job(path, "late")


def test_paper_figures_stopped_on_an_error_end_both_processes(figure_processes):
    import os
    import time

    cls, out = figure_processes
    figures = cls(out, 2)
    for name in ("p1", "p2"):  # one for each process
        figures.submit(_slow_job, (out / f"{name}.txt", out / f"{name}.pid"))
    deadline = time.monotonic() + 20
    while not all((out / f"{n}.pid").exists() for n in ("p1", "p2")):
        assert time.monotonic() < deadline, "the jobs did not start"
        time.sleep(0.02)
    t0 = time.monotonic()
    figures.stop()  # as after an error in the command: no wait()
    assert time.monotonic() - t0 < 10.0  # not the 30 s of the jobs
    for n in ("p1", "p2"):
        pid = int((out / f"{n}.pid").read_text())
        with pytest.raises(ProcessLookupError):  # ended (and reaped)
            for _ in range(200):
                os.kill(pid, 0)
                time.sleep(0.01)
    assert not (out / "p1.txt").exists() and not (out / "p2.txt").exists()


def test_paper_figures_without_a_job_list_use_write_all(monkeypatch, tmp_path):
    import railride.paper_figures
    from railride.cli.core import _PaperFigures

    def write_all(rep, out, workers=None):
        return [_figure_job(out / f"fig{n}.txt", rep) for n in (2, 3)]

    monkeypatch.delattr(railride.paper_figures, "_jobs")
    monkeypatch.setattr(railride.paper_figures, "write_all", write_all)
    figures = _PaperFigures.start(tmp_path)
    assert figures.jobs == []  # nothing is drawn before the numbers
    figures.submit_reproduction("numbers")
    done = figures.wait()
    figures.stop()
    assert [p.name for paths in done.values() for p in paths] == ["fig2.txt", "fig3.txt"]
    assert (tmp_path / "fig3.txt").read_text() == "numbers"
