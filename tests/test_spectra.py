"""RMS over a band against adaptive quadrature of eq. (19)-(20), the band, and the PSD."""

from __future__ import annotations

import cmath
import itertools
import math

import numpy as np
import pytest
from scipy.integrate import quad

import railride
from railride import Band, acceleration_psd, closed_form, paper_track, paper_vehicle, rms

# numpy.trapezoid from numpy 2.0; numpy.trapz at the declared floor (1.26)
trapezoid = np.trapezoid if hasattr(np, "trapezoid") else np.trapz  # noqa: NPY201

RMS_RTOL = 1e-8  # railride.rms vs scipy quad
PSD_TRAPZ_RTOL = 1e-4  # trapezoid of the one-sided PSD vs rms^2
QUAD_EPSREL = 1e-12  # per sub-interval

SPEEDS_KMH = (40.0, 120.0, 240.0)
BANDS = {
    "f_max=20": Band(f_max=20.0),
    "0.5-50Hz": Band(f_min=0.5, f_max=50.0),
    "1-100m": Band(wavelength_min=1.0, wavelength_max=100.0),
}


def scalar_transfer(v: railride.Vehicle, speed: float, output, filtering="geometric"):
    """|H(omega)| of eqs. (8), (9), (12 corrected), (13), for scalar omega, written out here.

    ``output`` is a car body position x [m] or ``"bogie_pitch"``.
    """
    p = closed_form.parameters(v)
    a1, a2 = p.a1, p.a2

    def h(w: float) -> complex:
        if output == "bogie_pitch":
            num = p.eps_b * complex(p.omega_b2, p.alpha_b * w)
            den = complex(p.eps_b * p.omega_b2 - w * w, p.eps_b * p.alpha_b * w)
            if filtering == "geometric":
                hpb = cmath.exp(1j * w * a2 / speed) * 1j * math.sin(w * a1 / speed)
            else:
                hpb = 1.0
            return num / den * hpb
        pc = complex(p.omega_c2, p.alpha_c * w)
        pb = complex(p.omega_b2, p.alpha_b * w)
        bog = complex(p.mu * p.omega_c2 + p.omega_b2 - w * w, (p.mu * p.alpha_c + p.alpha_b) * w)
        den_b = complex(p.omega_c2 - w * w, p.alpha_c * w) * bog - p.mu * pc * pc
        den_p = (
            complex(p.eps_c * p.omega_c2 - w * w, p.eps_c * p.alpha_c * w) * bog
            - p.mu * p.eps_c * pc * pc
        )
        if filtering == "geometric":
            hvp = math.cos(w * a1 / speed) * math.cos(w * a2 / speed)
            hvm = 1j * math.cos(w * a1 / speed) * math.sin(w * a2 / speed)
        else:  # documented "none": every filter factor set to one
            hvp = hvm = 1.0
        return pc * pb / den_b * hvp + output / a2 * p.eps_c * pc * pb / den_p * hvm

    return h


def quad_rms(v, speed, lo_hz, hi_hz, output, track=None, filtering="geometric") -> float:
    """sqrt((1/pi) int w^4 G |H|^2 dw) = sqrt(2 int w^4 G |H|^2 df), by scipy quad on
    sub-intervals split at every zero of the filter factors, the natural frequencies and
    a 0.5 Hz grid."""
    track = paper_track() if track is None else track
    a = track.a
    b = track.b
    h = scalar_transfer(v, speed, output, filtering)

    def integrand(f: float) -> float:
        w = 2 * math.pi * f
        g = a * speed**2 / (b * speed + w) ** 3  # eq. (17)
        return 2.0 * w**4 * g * abs(h(w)) ** 2

    pts = {lo_hz, hi_hz}
    for half in (v.a1, v.a2):
        step = speed / (4 * half)
        pts.update(np.arange(0.0, hi_hz + step, step).tolist())
    pts.update(np.arange(0.0, hi_hz + 0.5, 0.5).tolist())
    pts.update(railride.modes(railride.build_model(v)).natural_frequencies_hz.tolist())
    edges = np.array(sorted(x for x in pts if lo_hz <= x <= hi_hz))
    total = 0.0
    for x0, x1 in itertools.pairwise(edges):
        val, _ = quad(integrand, x0, x1, epsabs=0.0, epsrel=QUAD_EPSREL, limit=200)
        total += val
    return math.sqrt(total)


def test_scalar_transfer_matches_closed_form_module():
    """The integrand's own transfer agrees with railride.closed_form (1e-12)."""
    v = paper_vehicle()
    speed = 120 / 3.6
    w = np.linspace(0.0, 300.0, 97)
    expected = closed_form.carbody(w, v, speed, [0.0, 9.6, -4.0])
    for j, x in enumerate((0.0, 9.6, -4.0)):
        h = scalar_transfer(v, speed, x)
        np.testing.assert_allclose([h(wi) for wi in w], expected[:, j], rtol=1e-12, atol=1e-15)
    p = closed_form.parameters(v)
    hb = closed_form.bogie_pitch(w, p, closed_form.filter_bogie_pitch(w, speed, p.a1, p.a2))
    h = scalar_transfer(v, speed, "bogie_pitch")
    np.testing.assert_allclose([h(wi) for wi in w], hb, rtol=1e-12, atol=1e-15)


def _check_rms(v, speed, band, filtering="geometric"):
    r = rms(v, speed, [0.0, v.a2], band=band, bogie_pitch=True, filtering=filtering)
    lo, hi = band.limits(speed)
    assert r.limits_hz == pytest.approx((lo, hi), rel=1e-15)
    expected = [
        quad_rms(v, speed, lo, hi, 0.0, filtering=filtering),
        quad_rms(v, speed, lo, hi, v.a2, filtering=filtering),
        quad_rms(v, speed, lo, hi, "bogie_pitch", filtering=filtering),
    ]
    got = [*r.carbody.tolist(), float(r.bogie_pitch)]
    np.testing.assert_allclose(got, expected, rtol=RMS_RTOL)
    errors = np.array([*r.carbody_error.tolist(), float(r.bogie_pitch_error)])
    assert np.all(errors >= 0.0)
    assert np.all(errors <= RMS_RTOL * np.array(got))
    # the estimate bounds the true error (up to quad's own, QUAD_EPSREL per sub-interval)
    true = np.abs(np.array(got) - np.array(expected))
    np.testing.assert_array_less(true, errors + 10 * QUAD_EPSREL * np.array(expected))
    return r


@pytest.mark.parametrize("speed_kmh", SPEEDS_KMH)
@pytest.mark.parametrize("band_name", list(BANDS))
def test_rms_matches_quad(speed_kmh, band_name):
    _check_rms(paper_vehicle(), speed_kmh / 3.6, BANDS[band_name])


@pytest.mark.parametrize("speed_kmh", SPEEDS_KMH)
@pytest.mark.parametrize(("zeta_b", "zeta_c"), [(0.30, 0.02), (0.02, 0.10)])
def test_rms_matches_quad_low_damping(speed_kmh, zeta_b, zeta_c):
    v = paper_vehicle().with_damping_ratios(primary=zeta_b, secondary=zeta_c)
    _check_rms(v, speed_kmh / 3.6, Band(f_max=20.0))


def test_rms_matches_quad_without_filter():
    _check_rms(paper_vehicle(), 120 / 3.6, Band(f_max=20.0), filtering="none")


def test_rms_batch_equals_single_designs():
    v1 = paper_vehicle()
    v2 = v1.with_damping_ratios(primary=0.2, secondary=0.3)
    band = Band(f_max=20.0)
    batch = rms([v1, v2], 30.0, [0.0, 9.6], band=band, bogie_pitch=True)
    assert batch.carbody.shape == (2, 2)
    for i, v in enumerate((v1, v2)):
        single = rms(v, 30.0, [0.0, 9.6], band=band, bogie_pitch=True)
        np.testing.assert_allclose(batch.carbody[i], single.carbody, rtol=RMS_RTOL)
        np.testing.assert_allclose(batch.bogie_pitch[i], single.bogie_pitch, rtol=RMS_RTOL)


def test_rms_in_phase_matches_quad():
    """With filtering "in-phase" the centre RMS is the quad of eq. (8) with H_v+ = 1."""
    v = paper_vehicle()
    speed = 50.0
    r = rms(v, speed, 0.0, band=Band(f_max=15.0), filtering="in-phase")
    p = closed_form.parameters(v)
    track = paper_track()

    def integrand(f):
        w = 2 * math.pi * f
        h = complex(closed_form.carbody_bounce(np.array([w]), p)[0])
        return 2.0 * w**4 * float(track.psd_angular_frequency(w, speed)) * abs(h) ** 2

    val, _ = quad(integrand, 0.0, 15.0, points=[1.0, 1.06, 6.9, 9.0], limit=400, epsrel=1e-12)
    assert float(r.carbody[0]) == pytest.approx(math.sqrt(val), rel=RMS_RTOL)


# -- Band validation -----------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"f_min": 5.0, "f_max": 1.0}, "f_min"),
        ({"f_min": 2.0, "f_max": 2.0}, "f_min"),
        ({"wavelength_min": 50.0, "wavelength_max": 10.0}, "wavelength_min"),
        ({"f_max": math.nan}, "f_max"),
        ({"f_min": math.nan, "f_max": 10.0}, "f_min"),
        ({"f_max": math.inf}, "f_max"),
        ({"wavelength_min": math.nan}, "wavelength_min"),
        ({"f_min": -1.0, "f_max": 10.0}, "f_min"),
        ({"f_max": -10.0}, "f_max"),
        ({"f_max": 0.0}, "f_max"),
        ({"wavelength_min": -1.0}, "wavelength_min"),
        ({"f_max": 10.0, "wavelength_max": 0.0}, "wavelength_max"),
        ({}, "f_max"),
        ({"f_min": 1.0, "wavelength_max": 100.0}, "f_max"),
    ],
)
def test_band_validation(kwargs, field):
    with pytest.raises(railride.InputError, match=field) as info:
        Band(**kwargs)
    assert any(name == field for name, _ in info.value.problems)


def test_band_empty_at_speed():
    band = Band(f_min=10.0, wavelength_min=5.0)  # upper limit V / 5 m
    assert band.limits(100.0) == pytest.approx((10.0, 20.0), rel=1e-15)
    with pytest.raises(railride.InputError, match="band"):
        band.limits(25.0)
    with pytest.raises(railride.InputError, match="band"):
        rms(paper_vehicle(), 25.0, band=band)


def test_speed_above_600_kmh_refused():
    # above the rail speed record (574.8 km/h): a unit slip (km/h given as m/s), say
    with pytest.raises(railride.InputError, match="at most 600 km/h"):
        rms(paper_vehicle(), 200.0)
    assert rms(paper_vehicle(), 600 / 3.6).limits_hz == (0.4, 80.0)


def test_band_limits_wavelength():
    band = Band(f_min=0.2, f_max=30.0, wavelength_min=1.0, wavelength_max=100.0)
    # at 10 m/s: [max(0.2, 0.1), min(30, 10)]; at 50 m/s: [max(0.2, 0.5), min(30, 50)]
    assert band.limits(10.0) == pytest.approx((0.2, 10.0), rel=1e-15)
    assert band.limits(50.0) == pytest.approx((0.5, 30.0), rel=1e-15)


def test_rms_rejects_non_band():
    with pytest.raises(railride.InputError, match="band"):
        rms(paper_vehicle(), 30.0, band=(0.0, 20.0))


# -- acceleration PSD ----------------------------------------------------------------------


@pytest.mark.parametrize("speed_kmh", SPEEDS_KMH)
def test_acceleration_psd_integrates_to_rms_squared(speed_kmh):
    v = paper_vehicle()
    speed = speed_kmh / 3.6
    f = np.linspace(0.0, 20.0, 40001)
    psd = acceleration_psd(v, f, speed, [0.0, v.a2], bogie_pitch=True)
    r = rms(v, speed, [0.0, v.a2], band=Band(f_max=20.0), bogie_pitch=True)
    area = trapezoid(psd.carbody_one_sided_hz, f, axis=0)
    np.testing.assert_allclose(area, r.carbody**2, rtol=PSD_TRAPZ_RTOL)
    area_b = trapezoid(2.0 * psd.bogie_pitch, f)
    assert area_b == pytest.approx(float(r.bogie_pitch) ** 2, rel=PSD_TRAPZ_RTOL)


def test_acceleration_psd_is_eq19():
    """G_cm = w^4 G |H_c|^2 pointwise (eq. 19), 1e-12."""
    v = paper_vehicle()
    speed = 120 / 3.6
    f = np.array([0.5, 1.05, 1.45, 3.0, 6.9, 12.0])
    psd = acceleration_psd(v, f, speed, [0.0, v.a2])
    w = 2 * np.pi * f
    g = 2.004e-6 * speed**2 / (0.36 * speed + w) ** 3
    h = closed_form.carbody(w, v, speed, [0.0, v.a2])
    np.testing.assert_allclose(psd.carbody, (w**4 * g)[:, None] * np.abs(h) ** 2, rtol=1e-9)
    np.testing.assert_allclose(psd.carbody_one_sided_hz, 2.0 * psd.carbody, rtol=1e-15)
