"""Benchmark: one update of every view of ``railride app``, without the browser.

Run with ``.venv/bin/python bench/bench_app.py [N]`` (needs ``railride[app]``). An update
is what a change of one control does on the server: the values checked
(``railride.app.form.read_form``), the views that the change touches computed
(``railride.app.compute.Engine``) and written into the plots' data sources and the readout
(``railride.app.page.Explorer.update``), timed around setting the widget's value. It
excludes sending the changes to the browser and drawing them there.

Three kinds of change of the rigid paper vehicle at 160 km/h, each ``N`` times (default
40) with a new value every time, so that no update finds its views cached:

* ``secondary_damping``: the secondary damping ratio (every view but the optimum of the
  secondary damping, which does not depend on it);
* ``secondary_stiffness``: every view computed again;
* ``speed``: every view but RMS against speed and the modes.

Prints one JSON object: the median and the quartiles of each [ms], the median processor
time of the process per update (``time.process_time``: what the update costs where it has a
core to itself; the wall time on a shared machine is longer), the median time of
each view in the ``secondary_stiffness`` updates [ms], the cores and the load averages
before and after (the machine is shared). Recorded in docs/app.md and docs/performance.md.
"""

from __future__ import annotations

import json
import os
import sys
import time
from typing import Any

import numpy as np


def _timed_views(compute: Any, inner: Any) -> dict[str, list[float]]:
    """Wrap ``compute.compute_view`` to time each view (by the name of its function)."""
    times: dict[str, list[float]] = {}

    def timed(fn: Any) -> Any:
        t0 = time.perf_counter()
        try:
            return inner(fn)
        finally:
            times.setdefault(getattr(fn, "__name__", "view"), []).append(
                time.perf_counter() - t0)

    compute.compute_view = timed
    return times


def main(n: int = 40) -> dict[str, Any]:
    import railride
    from railride.app import compute, form
    from railride.app.page import Explorer

    load_before = os.getloadavg()
    t0 = time.perf_counter()
    ex = Explorer(railride.paper_vehicle())
    first_page = time.perf_counter() - t0
    changes = {
        "secondary_damping": ("zeta_secondary", np.linspace(0.05, 0.45, n)),
        "secondary_stiffness": ("secondary.stiffness_n_per_m", np.linspace(3.0e5, 6.0e5, n)),
        "speed": ("speed_kmh", np.linspace(80.0, 280.0, n)),
    }
    out: dict[str, Any] = {"updates": {}}
    views: dict[str, list[float]] = {}
    for name, (key, values) in changes.items():
        ex.set_values(form.initial_values(railride.paper_vehicle()) | {"speed_kmh": 160.0})
        ex.widgets[key].value = float(values[0]) * 1.01  # warm: the first of this kind
        untimed = compute.compute_view
        if name == "secondary_stiffness":
            views = _timed_views(compute, untimed)
        times, cpu = [], []
        for v in values:
            t, c = time.perf_counter(), time.process_time()
            ex.widgets[key].value = float(v)
            times.append(time.perf_counter() - t)
            cpu.append(time.process_time() - c)
            assert not ex.problems, ex.problems
        compute.compute_view = untimed
        ms = np.array(times) * 1e3
        out["updates"][name] = {
            "median_ms": round(float(np.median(ms)), 1),
            "quartiles_ms": [round(float(q), 1) for q in np.percentile(ms, [25, 75])],
            "median_cpu_ms": round(float(np.median(cpu)) * 1e3, 1),
            "n": len(ms),
        }
    out["views_median_ms_secondary_stiffness"] = {
        k: round(float(np.median(v)) * 1e3, 1) for k, v in views.items()}
    out["first_page_s"] = round(first_page, 2)
    out["cores"] = os.cpu_count()
    out["load_average_before"] = [round(x, 2) for x in load_before]
    out["load_average_after"] = [round(x, 2) for x in os.getloadavg()]
    out["railride_version"] = railride.__version__
    return out


if __name__ == "__main__":
    print(json.dumps(main(int(sys.argv[1]) if len(sys.argv) > 1 else 40), indent=2))
