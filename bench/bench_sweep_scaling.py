"""How the cost of a sweep grows with each dimension of the cube.

Run with ``.venv/bin/python bench/bench_sweep_scaling.py [--no-plot] [--no-large]``.
From a base cube (``BASE``: speeds x primary x secondary damping ratios x car body
points), one dimension at a time takes the values of ``VARY``; each cube is timed with
:func:`railride.sweep.run_sweep` in process (``out=None``, ``WORKERS`` threads, designs
in the default blocks, :func:`railride.sweep.default_block`) at the quadrature level
:func:`railride.sweep.converged_level` gives for 1e-6 on the base cube (the same for
every cube: the ranges of speeds and damping ratios do not change, only their number).
"warm": the per-speed context (the quadrature weights) built beforehand, as in a repeated
sweep over the same speeds; "cold": the context cache emptied before the run, so the
weights are built inside the timing (each repetition is a cold run followed by a warm
one). Every figure is the median of ``REPEATS`` runs; the compiled kernel is loaded by a
warm-up run first. Then the 200 x 200 x 200 x 2 cube against the 100 x 100 x 100 x 2
cube, in turn, ``REPEATS`` times, warm and cold (the issue's target: 200^3 in at most 8
times the 100^3 time).

Prints one JSON object with every figure and the least-squares slopes of log(time)
against log(size), over all sizes and over the largest three (where the fixed costs of a
call weigh least); writes docs/performance_scaling.png. Results: docs/performance.md.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

REPEATS = 3
WORKERS = 2
RTOL = 1e-6
#: speeds, primary, secondary damping ratios, points
BASE = (40, 40, 40, 2)
DIMS = ("speeds", "primary damping ratios", "secondary damping ratios", "car body points")
VARY = (
    (10, 20, 40, 80, 160, 320),
    (10, 20, 40, 80, 160, 320),
    (10, 20, 40, 80, 160, 320),
    (1, 2, 4, 8, 16),
)
LARGE = ((100, 100, 100, 2), (200, 200, 200, 2))
PNG = Path(__file__).resolve().parents[1] / "docs" / "performance_scaling.png"


def _spec(dims: tuple[int, int, int, int], level: int = 0):
    import railride
    from railride.sweep import SweepSpec, parse_range

    n_v, n_p, n_s, n_x = dims
    v = railride.paper_vehicle()
    return SweepSpec(vehicle=v, speed_kmh=parse_range(f"40:240:{n_v}"),
                     zeta_primary=parse_range(f"0.05:1:{n_p}"),
                     zeta_secondary=parse_range(f"0.05:0.5:{n_s}"),
                     x=np.linspace(0.0, v.a2, n_x) if n_x > 1 else np.array([0.0]),
                     band=railride.Band(wavelength_min=1.5), level=level)


def _run(spec) -> float:
    from railride.sweep import run_sweep

    t0 = time.perf_counter()
    run_sweep(spec, out=None, workers=WORKERS)
    return time.perf_counter() - t0


def _clear() -> None:
    """Empty the per-process cache of contexts, so the next sweep builds its own."""
    from railride import sweep

    with sweep._CONTEXT_LOCK:
        sweep._CONTEXTS.clear()


def _cold_warm(spec) -> tuple[float, float]:
    """One cold run (fresh context) and, right after it, one warm run (the context the
    cold run built)."""
    _clear()
    return _run(spec), _run(spec)


def _medians(spec) -> tuple[float, float]:
    cold, warm = zip(*(_cold_warm(spec) for _ in range(REPEATS)), strict=True)
    return float(np.median(cold)), float(np.median(warm))


def _slope(n: list[int], t: list[float]) -> float:
    return float(np.polyfit(np.log(n), np.log(t), 1)[0])


def _plot(result: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(9, 7), sharey=True)
    for ax, name in zip(axes.ravel(), DIMS, strict=True):
        r = result["vary"][name]
        n = np.array(r["sizes"], dtype=float)
        for kind, style in (("cold", "o-"), ("warm", "s-")):
            ax.loglog(n, r[kind], style, label=f"{kind} (slope {r['slope'][kind]:.2f}, "
                      f"largest three {r['slope_largest_three'][kind]:.2f})")
        ref = np.array(r["warm"])[-1] * n / n[-1]
        ax.loglog(n, ref, "k--", lw=0.8, label="slope 1")
        ax.set_xlabel(f"{name} [-]")
        ax.set_title(f"varying {name}", fontsize=10)
        ax.grid(True, which="both", lw=0.3)
        ax.legend(fontsize=8)
    for ax in axes[:, 0]:
        ax.set_ylabel("wall time [s]")
    base = " x ".join(str(b) for b in BASE)
    fig.suptitle(f"railride.sweep.run_sweep, base cube {base}, level {result['level']}, "
                 f"{WORKERS} threads on {result['cores']} cores\n"
                 f"medians of {REPEATS} runs, {result['date']}", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--no-plot", action="store_true")
    parser.add_argument("--no-large", action="store_true")
    args = parser.parse_args()

    import railride
    from railride.sweep import _grid, converged_level

    t_start = time.perf_counter()
    t0 = time.perf_counter()
    level = converged_level(_spec(BASE), rtol=RTOL)
    t_level = time.perf_counter() - t0
    base = _spec(BASE, level)
    _run(base)  # loads the compiled kernel
    result: dict = {
        "base": list(BASE), "level": level, "rtol": RTOL,
        "nodes": int(_grid(base)[1].size), "converged_level_seconds": t_level,
        "repeats": REPEATS, "statistic": "median", "workers": WORKERS, "block": "default_block",
        "cores": os.cpu_count(), "load_average_start": list(os.getloadavg()),
        "date": datetime.date.today().isoformat(), "python": platform.python_version(),
        "numpy": np.__version__, "railride_version": railride.__version__, "vary": {},
    }
    for k, (name, sizes) in enumerate(zip(DIMS, VARY, strict=True)):
        cold, warm = [], []
        for n in sizes:
            dims = list(BASE)
            dims[k] = n
            spec = _spec(tuple(dims), level)
            c, w = _medians(spec)
            cold.append(c)
            warm.append(w)
        result["vary"][name] = {
            "sizes": list(sizes), "cold": cold, "warm": warm,
            "slope": {"cold": _slope(list(sizes), cold), "warm": _slope(list(sizes), warm)},
            "slope_largest_three": {"cold": _slope(list(sizes)[-3:], cold[-3:]),
                                 "warm": _slope(list(sizes)[-3:], warm[-3:])},
        }
    if not args.no_large:
        # the two cubes in turn (A B A B ...), so that a change of the machine's load hits
        # both; the ratio is the median of the ratios of the pairs
        specs = [_spec(dims, level) for dims in LARGE]
        keys = ["x".join(str(d) for d in dims) for dims in LARGE]
        runs = {key: {"cold": [], "warm": []} for key in keys}
        for _ in range(REPEATS):
            for key, spec in zip(keys, specs, strict=True):
                cold, warm = _cold_warm(spec)
                runs[key]["cold"].append(cold)
                runs[key]["warm"].append(warm)
        _clear()  # the large contexts are not needed again
        large: dict = {key: {"cold": float(np.median(r["cold"])),
                             "warm": float(np.median(r["warm"])), "runs": r,
                             "nodes": int(_grid(spec)[1].size)}
                       for (key, r), spec in zip(runs.items(), specs, strict=True)}
        small, big = keys
        large["ratio"] = {kind: float(np.median(np.array(runs[big][kind])
                                                / np.array(runs[small][kind])))
                          for kind in ("cold", "warm")}
        large["ratio_runs"] = {kind: list(np.array(runs[big][kind])
                                          / np.array(runs[small][kind]))
                               for kind in ("cold", "warm")}
        large["target_ratio"] = 8.0
        result["large"] = large
    result["load_average_end"] = list(os.getloadavg())
    result["total_seconds"] = time.perf_counter() - t_start
    if not args.no_plot:
        _plot(result, PNG)
        result["plot"] = str(PNG.relative_to(PNG.parents[1]))
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
