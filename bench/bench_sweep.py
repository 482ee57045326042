"""Benchmark: railride's sweep against three peers on the issue's cube, cold and warm.

Run with ``make bench`` (or ``.venv/bin/python bench/bench_sweep.py [N_P N_S N_V]``; the
default is the cube 100 speeds x 100 x 100 damping ratios x 2 points plus the bogie
pitch, at the quadrature level that meets 1e-6). Prints one JSON object. Every figure is
the median of ``REPEATS`` timings, the same for railride and the peers. railride's "cold"
is the first ``run_sweep`` in a new interpreter that has imported railride, xarray and
numba and loaded the compiled kernel (a subprocess each): every per-sweep cost (the
context of weights, the eliminations, the threads, the dataset) is inside it. "first
call" is the same run without those imports done beforehand; "warm" a repeated call in
one process. Memory: the peak of the allocations made by the cube (``tracemalloc``, which
sees numpy's) and the process's peak resident size, with the part of the resident set
after the imports that is pages of the libraries' files (``RssFile``: about 100 MB, 27 MB
more where the kernel's file cache holds the whole of numba's LLVM library, as just after
an installation). The sweep runs in the default blocks
(:func:`railride.sweep.default_block`); ``block`` compares cold runs in blocks of 50 (the
default before), the default and 1000, in turn. The peers run with one BLAS thread, as
railride's workers do; they are timed on a sample and extrapolated to the cube:

* ``naive``: python-control, ``ss`` + ``frequency_response`` per design and speed on a
  2000-point uniform grid over that speed's band, the trapezoidal rule;
* ``control_nodes``: python-control at railride's nodes, each design's response reused
  for every speed with railride's weights (``railride.sweep.mean_squares``);
* ``closed_form``: the paper's closed-form car body factors (``railride.closed_form``)
  batched in numpy over designs and nodes, per speed, with the same weights.

Each speed-up is printed with the agreement of the peer's RMS with railride's cube.
Results are recorded in docs/performance.md.
"""

from __future__ import annotations

import dataclasses
import json
import os
import statistics
import subprocess
import sys
import time

import numpy as np

REPEATS = 3
COLD = r"""
import sys, time, json, resource, tracemalloc, numpy as np, railride
from railride.sweep import SweepSpec, parse_range, run_sweep
n_p, n_s, n_v, level = (int(a) for a in sys.argv[1:5])
mode = sys.argv[5]
block = None if len(sys.argv) < 7 else int(sys.argv[6])
v = railride.paper_vehicle()
spec = SweepSpec(vehicle=v, speed_kmh=parse_range(f"40:240:{n_v}"),
                 zeta_primary=parse_range(f"0.05:1:{n_p}"),
                 zeta_secondary=parse_range(f"0.05:0.5:{n_s}"), x=np.array([0.0, v.a2]),
                 band=railride.Band(wavelength_min=1.5), level=level)
t0 = time.perf_counter()
if mode != "first":  # the libraries and the compiled kernel loaded, no context built
    import xarray, numba
    from railride.sweep import _pair_kernel
    _pair_kernel()
libs = time.perf_counter() - t0
def status_mb(*keys):
    # fields of /proc/self/status [MB]: VmHWM, the peak resident set of this process's
    # own memory (ru_maxrss also counts the parent's resident set at the fork before the
    # exec, which Linux keeps across it); RssAnon and RssFile, the resident set now split
    # into the process's own memory and the pages of files it maps (the libraries' code,
    # shared with every process that maps them; how many count depends on which pages
    # the kernel's file cache holds)
    out = {}
    try:
        with open("/proc/self/status") as f:
            for line in f:
                key = line.split(":")[0]
                if key in keys:
                    out[key] = int(line.split()[1]) / 1024
    except OSError:
        pass
    return out
def peak_rss_mb():
    return status_mb("VmHWM").get(
        "VmHWM", resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
rss_libs = peak_rss_mb()
split_libs = status_mb("RssAnon", "RssFile")
if mode == "memory":
    tracemalloc.start()
t0 = time.perf_counter()
run_sweep(spec, block=block, workers=2)
t = time.perf_counter() - t0
peak = tracemalloc.get_traced_memory()[1] / 2**20 if mode == "memory" else None
print(json.dumps({"seconds": t, "libraries_seconds": libs, "rss_libraries_mb": rss_libs,
                  "rss_peak_mb": peak_rss_mb(),
                  "rss_split_libraries_mb": split_libs,
                  "allocated_peak_mb": peak}))
"""


def _spec(n_p: int, n_s: int, n_v: int, level: int = 0):
    import railride
    from railride.sweep import SweepSpec, parse_range

    v = railride.paper_vehicle()
    return SweepSpec(vehicle=v, speed_kmh=parse_range(f"40:240:{n_v}"),
                     zeta_primary=parse_range(f"0.05:1:{n_p}"),
                     zeta_secondary=parse_range(f"0.05:0.5:{n_s}"), x=np.array([0.0, v.a2]),
                     band=railride.Band(wavelength_min=1.5), level=level)


def _median(f, n: int = REPEATS) -> float:
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def main() -> None:
    import control

    import railride
    from railride.closed_form import carbody_bounce, carbody_pitch_at_bogie, parameters
    from railride.model import build_model
    from railride.response import output_rows
    from railride.simulate import _state_space
    from railride.sweep import _context, converged_level, mean_squares, run_sweep

    n_p, n_s, n_v = (int(a) for a in sys.argv[1:4]) if len(sys.argv) >= 4 else (100, 100, 100)
    t0 = time.perf_counter()
    level = converged_level(_spec(n_p, n_s, n_v))
    t_level = time.perf_counter() - t0
    spec = _spec(n_p, n_s, n_v, level)
    v = spec.vehicle
    def fresh(mode: str, *block: int) -> dict:
        return json.loads(subprocess.run(
            [sys.executable, "-c", COLD, str(n_p), str(n_s), str(n_v), str(level), mode,
             *map(str, block)], check=True, capture_output=True, text=True).stdout)

    # in turn, so that a change of the machine's load touches both alike
    runs = [(fresh("cold"), fresh("first")) for _ in range(REPEATS)]
    cold = [c["seconds"] for c, _ in runs]
    first = [f["seconds"] for _, f in runs]
    mem = fresh("memory")
    # block sizes, cold, in turn with each other: the old default, the default, 1000
    from railride.sweep import _grid, default_block

    def ctx_nodes(spec) -> int:
        return int(_grid(spec)[1].size)

    default = default_block(spec.n_designs, ctx_nodes(spec), spec.x.size + 1)
    sizes = {"50": 50, "default": default, "1000": 1000}
    by_block = [[fresh("cold", b) for b in sizes.values()] for _ in range(REPEATS)]
    blocks = {label: {"block": b,
                      "cold_seconds": statistics.median(r[k]["seconds"] for r in by_block),
                      "process_rss_peak_mb": statistics.median(r[k]["rss_peak_mb"]
                                                               for r in by_block),
                      "time_against_the_default": statistics.median(
                          r[k]["seconds"] / r[1]["seconds"] for r in by_block)}
              for k, (label, b) in enumerate(sizes.items())}
    # one block's work memory (tracemalloc peak) and time, in this process, on the path of
    # the bogie symmetries and on the general path (filtering "none"), as default_block's
    # budget assumes (railride.sweep._BYTES_PER_DESIGN_NODE_OUTPUT)
    import tracemalloc

    from railride.sweep import sweep_block

    one_block = {}
    for path, filt in (("pairs", "geometric"), ("general", "none")):
        s_ = dataclasses.replace(spec, filtering=filt)
        sweep_block(s_, range(10))  # its contexts built
        for b in (50, 500):
            tracemalloc.start()
            t0 = time.perf_counter()
            sweep_block(s_, range(1000, 1000 + b))
            one_block[f"{path}_{b}"] = {
                "seconds": time.perf_counter() - t0,
                "allocated_peak_mb": tracemalloc.get_traced_memory()[1] / 2**20}
            tracemalloc.stop()
    ds = run_sweep(spec, workers=2)
    warm = _median(lambda: run_sweep(spec, workers=2))
    cube = ds.rms_m_s2.values.transpose(1, 2, 0, 3).reshape(spec.n_designs, n_v, -1)
    speeds = spec.speed_kmh / 3.6
    ctx = _context(spec, "general")
    rng = np.random.default_rng(1)
    sample = rng.choice(spec.n_designs, 6, replace=False)

    def system(d: int):
        i, j = divmod(int(d), spec.zeta_secondary.size)
        vd = v.with_damping_ratios(primary=float(spec.zeta_primary[i]),
                                   secondary=float(spec.zeta_secondary[j]))
        model = build_model(vd)
        rows = output_rows(model, vd, spec.x, bogie_pitch=True)
        a, b, *_ = _state_space(model, rows)
        c = np.hstack([rows, np.zeros((rows.shape[0], a.shape[0] - rows.shape[1]))])
        return control.ss(a, b, c, np.zeros((rows.shape[0], b.shape[1]))), model

    # The peers do one design at a time: their small matrix products run with one BLAS
    # thread, as railride's workers do (threads of a multi-threaded BLAS that wait for a
    # processor would make them many times slower on a loaded machine, which is not the
    # peers' cost)
    from threadpoolctl import threadpool_limits

    one_thread = threadpool_limits(1, "blas")

    # control_nodes: per design, reused for every speed
    diff_nodes = []

    def control_nodes(d: int) -> None:
        sys_d, _ = system(d)
        t = np.asarray(control.frequency_response(sys_d, ctx.omega).complex)
        ms = mean_squares(t.transpose(2, 0, 1)[None], ctx, spec.x.size)["ms"][0]
        diff_nodes.append(float(np.max(np.abs(np.sqrt(ms) / cube[d] - 1))))

    per_design = [_median(lambda d=d: control_nodes(d)) for d in sample]
    nodes_warm = float(np.median(per_design)) * spec.n_designs
    t0 = time.perf_counter()
    control_nodes(int(sample[0]) + 1)
    nodes_cold = (time.perf_counter() - t0) * spec.n_designs

    # naive: per design and speed, 2000 points over that speed's band, trapezoid
    limits = np.array(spec.band.limits_at(speeds, spec.track))
    diff_naive = []

    def naive(d: int, s: int) -> None:
        sys_d, model = system(d)
        f = np.linspace(limits[s, 0], limits[s, 1], 2000)
        w = 2 * np.pi * f
        t = np.asarray(control.frequency_response(sys_d, w).complex)  # (O, A, F)
        u = np.exp(1j * np.outer(w, model.axle_positions) / speeds[s])
        h = np.einsum("oaf,fa->of", t, u)[: spec.x.size]
        g = spec.track.psd_angular_frequency(w, float(speeds[s]))
        ms = np.trapezoid(np.abs(h) ** 2 * w**4 * g, w, axis=1) / np.pi
        diff_naive.append(float(np.max(np.abs(np.sqrt(ms) / cube[d, s] - 1))))

    pairs = [(int(d), int(s)) for d, s in zip(sample[:3], (0, n_v // 2, n_v - 1), strict=True)]
    naive_warm = float(np.median([_median(lambda p=p: naive(*p)) for p in pairs]))
    naive_warm *= spec.n_designs * n_v
    t0 = time.perf_counter()
    naive(int(sample[3]), 1)
    naive_cold = (time.perf_counter() - t0) * spec.n_designs * n_v

    # closed_form: the paper's car body factors, batched over designs and nodes
    zp, zs = np.meshgrid(spec.zeta_primary, spec.zeta_secondary, indexing="ij")
    par = [parameters(v.with_damping_ratios(primary=float(a), secondary=float(b)))
           for a, b in zip(zp.ravel(), zs.ravel(), strict=True)]
    w = ctx.omega
    x_a = build_model(v).axle_positions
    rhs0 = ctx.rhs[: w.size]  # the weights of |H|^2 (factor 1)
    diff_closed = []

    def closed_form(rows: slice) -> None:
        from railride.closed_form import Parameters

        group = par[rows]
        p = Parameters(**{k: np.array([getattr(q, k) for q in group])[:, None]
                          for k in Parameters.__dataclass_fields__})
        hc, hs = carbody_bounce(w, p), carbody_pitch_at_bogie(w, p)  # (D, F) at H = 1
        out = np.empty((len(group), n_v, spec.x.size))
        for s, vs in enumerate(speeds):
            u = np.exp(1j * np.outer(w, x_a) / vs)
            hp = 0.25 * u.sum(axis=1)  # H_v+ of eq. (13)
            hm = 0.25 * (u[:, 0] + u[:, 1] - u[:, 2] - u[:, 3])  # H_v-
            for k, xk in enumerate(spec.x):
                h = hc * hp + hs * hm * (xk / v.a2)
                out[:, s, k] = (h.real**2 + h.imag**2) @ rhs0[:, s]
        d0 = rows.start
        diff_closed.append(float(np.max(np.abs(np.sqrt(out) / cube[d0:d0 + len(group)] - 1))))

    m = max(1, min(200, spec.n_designs // 2))  # designs per timed batch
    closed_warm = _median(lambda: closed_form(slice(0, m))) * spec.n_designs / m
    t0 = time.perf_counter()
    closed_form(slice(m, 2 * m))
    closed_cold = (time.perf_counter() - t0) * spec.n_designs / m
    one_thread.restore_original_limits()
    rr_cold = float(np.median(cold))
    peers = {
        "naive": (naive_cold, naive_warm, max(diff_naive)),
        "control_nodes": (nodes_cold, nodes_warm, max(diff_nodes)),
        "closed_form": (closed_cold, closed_warm, max(diff_closed)),
    }
    print(json.dumps({
        "cube": [n_v, n_p, n_s, int(spec.x.size)],
        "quadrature_level": level,
        "nodes": int(ctx.omega.size),
        "converged_level_seconds": t_level,
        "railride_seconds": {"cold": rr_cold, "warm": warm, "cold_runs": cold,
                             "first_call_in_new_interpreter": float(np.median(first)),
                             "first_call_runs": first},
        # resident sets of the timed runs (no tracemalloc there): the libraries and the
        # compiled kernel loaded first ("cold"), or everything imported as the sweep
        # needs it (the first call in a new interpreter)
        "memory_mb": {"allocated_peak_of_the_cube": mem["allocated_peak_mb"],
                      "process_rss_peak_cold": statistics.median(
                          c["rss_peak_mb"] for c, _ in runs),
                      "process_rss_peak_first_call": statistics.median(
                          f["rss_peak_mb"] for _, f in runs),
                      "process_rss_after_imports": statistics.median(
                          c["rss_libraries_mb"] for c, _ in runs),
                      # of the resident set after the imports, the pages of mapped
                      # files (the libraries' code), which vary with the file cache
                      "process_rss_file_after_imports": statistics.median(
                          c["rss_split_libraries_mb"].get("RssFile", float("nan"))
                          for c, _ in runs),
                      "process_rss_anon_after_imports": statistics.median(
                          c["rss_split_libraries_mb"].get("RssAnon", float("nan"))
                          for c, _ in runs)},
        "block": {"default": default, "cold_by_block": blocks, "one_block": one_block},
        "peers_seconds_extrapolated": {k: {"cold": c, "warm": w_} for k, (c, w_, _) in
                                       peers.items()},
        "speedup": {k: {"cold": c / rr_cold, "warm": w_ / warm} for k, (c, w_, _) in
                    peers.items()},
        "max_relative_difference": {k: d for k, (*_, d) in peers.items()},
        "repeats": REPEATS,
        "peers_blas_threads": 1,
        "statistic": "median",
        "cores": os.cpu_count(),
        "control_version": control.__version__,
        "railride_version": railride.__version__,
    }, indent=2))


if __name__ == "__main__":
    main()
