"""Counted progress bars of the long commands: shown on a terminal only, fed by the API's
``progress(done, total)`` callbacks."""

from __future__ import annotations

import io

import numpy as np
import pytest

from railride.cli import _common


def _console_on(buf: io.StringIO, terminal: bool):
    from rich.console import Console

    return lambda err=False: Console(file=buf, force_terminal=terminal, width=100)


def test_counted_bar_on_a_terminal(monkeypatch) -> None:
    buf = io.StringIO()
    monkeypatch.setattr(_common, "_console", _console_on(buf, True))
    with _common._counted("work: steps") as progress:
        assert progress is not None
        progress(1, 3)
        progress(3, 3)
    assert "work: steps" in buf.getvalue()
    assert "3/3" in buf.getvalue()


def test_no_bar_off_a_terminal(monkeypatch) -> None:
    buf = io.StringIO()
    monkeypatch.setattr(_common, "_console", _console_on(buf, False))
    with _common._counted("work") as progress:
        assert progress is None
    assert buf.getvalue() == ""


def test_nsga2_reports_every_generation() -> None:
    pytest.importorskip("pymoo")
    import railride
    from railride.design import pareto_nsga2

    seen: list[tuple[int, int]] = []
    designs, objectives = pareto_nsga2(railride.paper_vehicle(), speed_kmh=160.0,
                                       population=8, generations=4, seed=2,
                                       progress=lambda g, n: seen.append((g, n)))
    assert seen == [(1, 4), (2, 4), (3, 4), (4, 4)]
    assert designs.shape[1] == 2 and objectives.shape == (designs.shape[0], 2)
    # every design of the front is evaluated as the sweep engine evaluates it alone
    from railride.design import _values
    from railride.sweep import SweepSpec, sweep_block

    for (zp, zs), (a, b) in zip(designs, objectives, strict=True):
        s = SweepSpec(vehicle=railride.paper_vehicle(), speed_kmh=np.array([160.0]),
                      zeta_primary=np.array([zp]), zeta_secondary=np.array([zs]),
                      x=np.array([0.0]))
        r = sweep_block(s, [0])
        assert a == pytest.approx(float(_values(r, "rms", 0)[0, 0]), rel=1e-12)
        assert b == pytest.approx(float(np.sqrt(r["ms_bogie_pitch"][0, 0])), rel=1e-12)
