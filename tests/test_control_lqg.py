"""LQG design of a full-active secondary suspension (railride.control.lqg): the Wb filter's
state space, the Riccati solutions against python-control, stability, the exact-model
RMS against a time-domain run, the stroke limit and bad input."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from railride import load_vehicle, paper_vehicle
from railride.comfort.iso8041 import NAMES, weighting_response
from railride.control import lqg
from railride.control.lqg import (
    closed_loop_simulation,
    evaluate,
    lqg_design,
    weighting_statespace,
)
from railride.errors import InputError

REPO = Path(__file__).resolve().parents[1]
FLEXIBLE = REPO / "examples" / "flexible_vehicle.toml"
SPEED = 200 / 3.6


@pytest.fixture(scope="module")
def designs():
    return {
        "rigid": lqg_design(paper_vehicle(), SPEED),
        "flexible": lqg_design(load_vehicle(FLEXIBLE), SPEED),
    }


@pytest.mark.parametrize("name", NAMES)
def test_weighting_statespace_is_the_weighting(name):
    a, b, c, d = weighting_statespace(name)
    f = np.geomspace(0.05, 400.0, 120)
    s = 2j * np.pi * f
    h = (c @ np.linalg.solve(s[:, None, None] * np.eye(a.shape[0]) - a,
                             np.broadcast_to(b.astype(complex), (f.size, *b.shape))))[:, 0, 0]
    ref = weighting_response(name, f)
    assert np.max(np.abs(h + d[0, 0] - ref)) < 1e-12 * np.max(np.abs(ref))
    assert np.all(np.linalg.eigvals(a).real < 0)


def test_riccati_gains_equal_python_control():
    control = pytest.importorskip("control")
    plant = lqg._active_plant(paper_vehicle(), keep_damper=False)
    from railride.control.track import track_model

    tm = track_model(plant.ss.axle_positions, SPEED, pade_order=4, filter_order=3)
    ref = evaluate(paper_vehicle(), SPEED)
    refs = (float(ref.awb_rms.max()), float(ref.stroke_rms.max()), float(ref.force_rms.max()))
    dm = lqg._design_model(plant, tm, weighting_statespace("Wb"), (1.0, 0.01, 0.1), refs,
                           0.01)
    (ak, bk, ck), _, _ = lqg._design(plant, tm, weighting_statespace("Wb"), (1.0, 0.01, 0.1),
                                     refs, 0.01)
    k, _, _ = control.lqr(dm.a, dm.b, dm.q, dm.r)
    np.testing.assert_allclose(-ck, k, rtol=1e-6, atol=1e-9 * np.abs(k).max())
    lgain, _, _ = control.lqe(dm.a, dm.g, dm.c, np.eye(1), dm.v)
    np.testing.assert_allclose(bk, lgain, rtol=1e-6, atol=1e-9 * np.abs(lgain).max())
    # the compensator: x' = (A - B K - L C + L D K) x + L y, f = -K x
    np.testing.assert_allclose(ak, dm.a - dm.b @ k - lgain @ dm.c + lgain @ dm.d @ k,
                               rtol=1e-6, atol=1e-8 * np.abs(ak).max())


@pytest.mark.parametrize("which", ["rigid", "flexible"])
def test_closed_loop_is_stable_and_better_than_passive(which, designs):
    d = designs[which]
    assert d.max_real_pole < 0
    # the exact closed loop's poles, recomputed from the controller and the vehicle
    assert lqg._exact_poles(d._plant, (d.a, d.b, d.c)) == pytest.approx(d.max_real_pole)
    vehicle = paper_vehicle() if which == "rigid" else load_vehicle(FLEXIBLE)
    passive = evaluate(vehicle, SPEED)
    # the comfort term of the cost: the mean square of the three Wb-weighted RMS values
    assert np.mean(d.response.awb_rms**2) < 0.5 * np.mean(passive.awb_rms**2)
    assert np.all(np.isfinite(d.design_model_awb_rms)) and np.all(d.design_model_awb_rms > 0)
    np.testing.assert_allclose(d.response.comfort_index_n, 6 * d.response.awb_rms)


@pytest.mark.parametrize("which", ["rigid", "flexible"])
def test_time_domain_rms_equals_frequency_domain_rms(which, designs):
    sim = closed_loop_simulation(designs[which], 1500.0, seed=4)
    for td, fd in ((sim.rms, sim.frequency_domain_rms),
                   (sim.stroke_rms, sim.frequency_domain_stroke_rms),
                   (sim.force_rms, sim.frequency_domain_force_rms)):
        np.testing.assert_allclose(td, fd, rtol=0.02)
    assert np.all(np.isfinite(sim.carbody))


def test_passive_evaluation_equals_railride_rms_and_comfort():
    from railride import rms
    from railride.comfort.vehicle import comfort

    v = paper_vehicle()
    r = evaluate(v, SPEED)
    np.testing.assert_allclose(r.rms, rms(v, SPEED, [0.0, v.a2, -v.a2], rtol=1e-9).carbody,
                               rtol=1e-6)
    c = comfort(v, SPEED, [0.0, v.a2, -v.a2])
    np.testing.assert_allclose(r.comfort_index_n, c.comfort_index_n, rtol=1e-5)


def test_stroke_limit_is_met():
    v = paper_vehicle()
    free = lqg_design(v, SPEED, pade_order=4)
    limit = 0.8 * float(free.response.stroke_rms.max())
    held = lqg_design(v, SPEED, pade_order=4, stroke_limit=limit)
    assert held.stroke_limited and held.weights["stroke"] > free.weights["stroke"]
    assert held.response.stroke_rms.max() <= limit * (1 + 1e-3)
    # within 5 % of the weight that just meets it: the stroke is near the limit
    assert held.response.stroke_rms.max() > 0.9 * limit
    loose = lqg_design(v, SPEED, pade_order=4, stroke_limit=2 * limit)
    assert not loose.stroke_limited
    np.testing.assert_allclose(loose.response.comfort_index_n, free.response.comfort_index_n)


@pytest.mark.parametrize(("kwargs", "field", "needle"), [
    ({"comfort_weight": -1.0}, "comfort_weight", "-1.0"),
    ({"force_weight": 0.0}, "force_weight", "0.0"),
    ({"stroke_weight": math.nan}, "stroke_weight", "nan"),
    ({"measurement_noise": 0.0}, "measurement_noise", "0.0"),
    ({"pade_order": 0}, "pade_order", "0"),
    ({"stroke_limit": 1e-9}, "stroke_limit", "1e-09"),
])
def test_bad_input_is_refused(kwargs, field, needle):
    with pytest.raises(InputError) as err:
        lqg_design(paper_vehicle(), SPEED, **{"pade_order": 2, **kwargs})
    assert err.value.problems[0][0] == field
    assert needle in str(err.value)


def test_an_unstable_design_is_refused(monkeypatch):
    monkeypatch.setattr(lqg, "_exact_poles", lambda plant, ctrl: 0.5)
    with pytest.raises(InputError, match=r"unstable on the exact model.*0\.5"):
        lqg_design(paper_vehicle(), SPEED, pade_order=2)
