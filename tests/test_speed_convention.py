"""One speed convention in the API: SI ``speed`` [m/s], ``speed_kmh=`` [km/h] instead
(railride.errors.resolve_speed)."""

from __future__ import annotations

import numpy as np
import pytest

import railride
from railride.errors import InputError, resolve_speed
from railride.sweep import SweepSpec


def test_resolve_speed() -> None:
    assert resolve_speed(20.0, None) == 20.0
    assert resolve_speed(None, 72.0) == pytest.approx(20.0, rel=1e-15)
    np.testing.assert_allclose(resolve_speed(None, [36.0, 72.0]), [10.0, 20.0], rtol=1e-15)
    with pytest.raises(InputError, match="not both"):
        resolve_speed(20.0, 72.0)
    with pytest.raises(InputError, match="give the speed"):
        resolve_speed(None, None)
    with pytest.raises(InputError, match="speed_kmh: must be a number"):
        resolve_speed(None, "fast")


def _spec(**speed: object) -> SweepSpec:
    return SweepSpec(vehicle=railride.paper_vehicle(), zeta_primary=np.array([0.3]),
                     zeta_secondary=np.array([0.1]), x=np.array([0.0]), **speed)


def test_sweep_spec_takes_either_speed() -> None:
    a, b = _spec(speed_kmh=[72.0, 144.0]), _spec(speed=[20.0, 40.0])
    np.testing.assert_allclose(a.speed, [20.0, 40.0], rtol=1e-15)
    np.testing.assert_allclose(b.speed_kmh, [72.0, 144.0], rtol=1e-15)
    assert a.fingerprint() == b.fingerprint()
    with pytest.raises(InputError, match="not both"):
        _spec(speed=[20.0], speed_kmh=[80.0])
    with pytest.raises(InputError, match="give the speed"):
        _spec()


def test_comfort_and_simulate_take_speed_kmh() -> None:
    v = railride.paper_vehicle()
    a = railride.comfort.vehicle.comfort(v, 160 / 3.6, [0.0, 9.6])
    b = railride.comfort.vehicle.comfort(v, x=[0.0, 9.6], speed_kmh=160.0)
    np.testing.assert_allclose(b.comfort_index_n, a.comfort_index_n, rtol=1e-12)
    s1 = railride.simulate.simulate(v, 120 / 3.6, 300.0, seed=2)
    s2 = railride.simulate.simulate(v, length=300.0, seed=2, speed_kmh=120.0)
    np.testing.assert_allclose(s2.carbody, s1.carbody, rtol=1e-12, atol=1e-15)
    with pytest.raises(InputError, match="length"):
        railride.simulate.simulate(v, speed_kmh=120.0, seed=2)


def test_every_speed_taking_function_takes_speed_kmh() -> None:
    v = railride.paper_vehicle()
    a = railride.rms(v, 120 / 3.6, [0.0, 9.6], bogie_pitch=True)
    b = railride.rms(v, x=[0.0, 9.6], speed_kmh=120.0, bogie_pitch=True)
    np.testing.assert_allclose(b.carbody, a.carbody, rtol=1e-12)
    f = np.linspace(0.5, 20.0, 40)
    h1 = railride.frequency_response(v, f, 120 / 3.6, [9.6])
    h2 = railride.frequency_response(v, f, x=[9.6], speed_kmh=120.0)
    np.testing.assert_allclose(h2.carbody, h1.carbody, rtol=1e-12)
    p1 = railride.acceleration_psd(v, f, 120 / 3.6, [0.0])
    p2 = railride.acceleration_psd(v, f, speed_kmh=120.0)
    np.testing.assert_allclose(p2.carbody, p1.carbody, rtol=1e-12)
    from railride.studies import comfort_map

    m1 = comfort_map(v, x=[0.0, 9.6], speed_kmh=[80.0, 160.0])
    m2 = comfort_map(v, x=[0.0, 9.6], speed=[80 / 3.6, 160 / 3.6])
    np.testing.assert_allclose(m2.comfort_index_n, m1.comfort_index_n, rtol=1e-12)
    np.testing.assert_allclose(m2.speed_kmh, [80.0, 160.0], rtol=1e-15)


def test_km_h_studies_refuse_a_positional_speed() -> None:
    # they took km/h positionally before; a positional speed now fails loudly instead of
    # being read in m/s
    from railride.design import robust_damping
    from railride.studies import flexible_study

    with pytest.raises(TypeError):
        robust_damping(railride.paper_vehicle(), [120.0])  # type: ignore[misc]
    with pytest.raises(TypeError):
        flexible_study(railride.paper_vehicle(), [10.0], [120.0])  # type: ignore[misc]
    with pytest.raises(InputError, match="give the speed"):
        robust_damping(railride.paper_vehicle())


def test_sweep_spec_replace_and_checks() -> None:
    import dataclasses

    a = _spec(speed_kmh=[80.0, 160.0])
    same = dataclasses.replace(a, level=1)
    np.testing.assert_array_equal(same.speed_kmh, a.speed_kmh)  # no round trip via m/s
    b = dataclasses.replace(a, speed_kmh=np.array([200.0]))
    np.testing.assert_allclose(b.speed, [200 / 3.6], rtol=1e-15)
    c = dataclasses.replace(a, speed=np.array([50.0]))
    np.testing.assert_allclose(c.speed_kmh, [180.0], rtol=1e-15)
    for bad, needle in ((float("nan"), "finite"), (-1.0, "speed"), (0.0, "speed"),
                        (1e9, "at most 600 km/h"), (1.0, "at least 5 km/h")):
        with pytest.raises(InputError, match=needle):
            _spec(speed_kmh=[bad])
    with pytest.raises(InputError, match="non-empty"):
        _spec(speed_kmh=[])
    with pytest.raises(InputError, match="non-empty"):
        _spec(speed_kmh=[[80.0, 160.0]])


def test_speed_is_a_number_and_a_running_speed() -> None:
    v = railride.paper_vehicle()
    for bad in ("160", True):
        with pytest.raises(InputError, match="must be a number"):
            railride.rms(v, x=[0.0], speed_kmh=bad)
        with pytest.raises(InputError, match="must be a number"):
            railride.rms(v, bad, [0.0])
    with pytest.raises(InputError, match="at least 5 km/h"):
        railride.rms(v, x=[0.0], speed_kmh=1e-6)


def test_optimal_damping_takes_speed_kmh() -> None:
    v = railride.paper_vehicle()
    a = railride.optimal_damping(v, 180 / 3.6, "above-bogie", band_sensitivity=False)
    b = railride.optimal_damping(v, target="above-bogie", speed_kmh=180.0,
                                 band_sensitivity=False)
    assert b.damping_ratio == pytest.approx(a.damping_ratio, rel=1e-12)
    with pytest.raises(InputError, match="give the target"):
        railride.optimal_damping(v, speed_kmh=180.0)
