"""Benchmark: the design studies of the README, as whole processes, and their agreement
with a one-design-at-a-time reference.

Run with ``make bench`` (or ``.venv/bin/python bench/bench_studies.py [RUNS]``). Prints one
JSON object:

* the wall and processor times [s] (medians over ``RUNS`` runs, default 5, after one
  warm-up run) of ``railride sensitivity --speed-kmh 160 --samples 32`` and of
  ``railride study flexible --out DIR``, each a new process (start-up, imports, numbers,
  table and figure), with the machine's load averages before and after;
* the agreement of the studies (every design's optimum searched together,
  ``railride.design._population_optima``) with the same studies computed one design at a
  time by ``railride.optimize.optimal_damping``: the largest relative difference of the
  optima and of the Sobol indices.

Results are recorded in docs/performance.md.
"""

from __future__ import annotations

import dataclasses
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
import warnings

import numpy as np

#: The two commands, as in the README.
SENSITIVITY = ["sensitivity", "--speed-kmh", "160", "--samples", "32"]
FLEXIBLE = ["study", "flexible", "--out"]


def _command(args: list[str], repeat: int) -> dict[str, float]:
    """Median wall and processor times [s] of ``railride ARGS`` as a new process."""
    walls, cpus = [], []
    with tempfile.TemporaryDirectory() as out:
        cmd = [sys.executable, "-m", "railride.cli", *args]
        if args[-1] == "--out":
            cmd.append(out)
        subprocess.run(cmd, check=True, capture_output=True)  # warm the file cache
        for _ in range(repeat):
            r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
            t0 = time.perf_counter()
            subprocess.run(cmd, check=True, capture_output=True)
            walls.append(time.perf_counter() - t0)
            r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpus.append(r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime)
    return {"wall_seconds_median": statistics.median(walls),
            "wall_seconds_min": min(walls), "wall_seconds_max": max(walls),
            "cpu_seconds_median": statistics.median(cpus), "runs": repeat}


def _relative(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b)) / np.abs(np.asarray(b))))


def _sensitivity_agreement() -> dict[str, float]:
    """The README's sensitivity study, batched and one optimisation at a time."""
    import railride
    from railride.design import SENSITIVITY_PARAMETERS, optimum_sensitivity, sobol_indices
    from railride.optimize import optimal_damping

    v = railride.paper_vehicle()
    zb, zc = v.primary_damping_ratio, v.secondary_damping_ratio
    bounds = [(getattr(v, p) * 0.9, getattr(v, p) * 1.1) for p in SENSITIVITY_PARAMETERS]
    optima: list[float] = []

    def one(p: np.ndarray) -> float:
        w = dataclasses.replace(v, **dict(zip(SENSITIVITY_PARAMETERS, map(float, p),
                                              strict=True)))
        w = w.with_damping_ratios(primary=zb, secondary=zc)
        z = optimal_damping(w, 160 / 3.6, "above-bogie", n_grid=12, xtol=1e-4,
                            band_sensitivity=False).damping_ratio
        optima.append(z)
        return z

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # 32 samples: the instability warning
        t0 = time.perf_counter()
        ref = sobol_indices(one, bounds, SENSITIVITY_PARAMETERS, n=32, seed=0)
        t_ref = time.perf_counter() - t0
        t0 = time.perf_counter()
        got = optimum_sensitivity(v, speed_kmh=160.0, n=32, seed=0)
        t_got = time.perf_counter() - t0
    return {
        "first_order_max_relative_difference": _relative(got.first_order, ref.first_order),
        "total_max_relative_difference": _relative(got.total, ref.total),
        "conf_max_relative_difference": max(_relative(got.first_order_conf,
                                                      ref.first_order_conf),
                                            _relative(got.total_conf, ref.total_conf)),
        "optimisations": len(optima),
        "in_process_seconds_batched": t_got,
        "in_process_seconds_one_at_a_time": t_ref,
    }


def _flexible_agreement() -> dict[str, float]:
    """The README's flexible study, batched and one optimisation at a time."""
    import railride
    from railride.optimize import optimal_damping
    from railride.studies import flexible_study
    from railride.vehicle import Flexibility

    v = railride.paper_vehicle()
    freqs, speeds = np.linspace(8.0, 14.0, 13), np.array([120.0, 180.0, 240.0])
    t0 = time.perf_counter()
    s = flexible_study(v, freqs, speed_kmh=speeds)
    t_got = time.perf_counter() - t0

    def best(w: railride.Vehicle, kmh: float) -> tuple[float, float]:
        r = optimal_damping(w, kmh / 3.6, "centre", criterion="comfort", bounds=(0.0, 0.6),
                            band_sensitivity=False)
        return r.damping_ratio, r.rms

    t0 = time.perf_counter()
    rigid = np.array([best(v, float(k)) for k in speeds])
    table = np.array([[best(dataclasses.replace(v, carbody_length=24.5,
                                                flexibility=Flexibility(float(f), 0.02, 2)),
                            float(k)) for k in speeds] for f in freqs])
    t_ref = time.perf_counter() - t0
    return {
        "optimum_max_relative_difference": max(
            _relative(s.optimal_damping_ratio, table[..., 0]),
            _relative(s.rigid_damping_ratio, rigid[:, 0])),
        "comfort_index_max_relative_difference": max(
            _relative(s.comfort_index_n, table[..., 1]),
            _relative(s.rigid_comfort_index_n, rigid[:, 1])),
        "optimisations": int(table[..., 0].size + rigid.shape[0]),
        "in_process_seconds_batched": t_got,
        "in_process_seconds_one_at_a_time": t_ref,
    }


def main() -> None:
    repeat = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    load_before = os.getloadavg()
    sensitivity = _command(SENSITIVITY, repeat)
    flexible = _command(FLEXIBLE, repeat)
    load_after = os.getloadavg()
    agreement = {"sensitivity": _sensitivity_agreement(), "flexible": _flexible_agreement()}
    cpu = "unknown"
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    print(json.dumps({
        "sensitivity_command": {"args": " ".join(SENSITIVITY), **sensitivity},
        "flexible_command": {"args": "study flexible --out DIR", **flexible},
        "agreement_with_one_at_a_time": agreement,
        "load_average_1_5_15_min": {"before": list(load_before), "after": list(load_after)},
        "machine": {"cpu": cpu, "cores": os.cpu_count(),
                    "python": platform.python_version(), "numpy": np.__version__},
    }, indent=2))


if __name__ == "__main__":
    main()
