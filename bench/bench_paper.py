"""Benchmark: the whole reproduction of the reference paper, and the RMS engine.

Run with ``make bench`` (or ``.venv/bin/python bench/bench_paper.py``). Prints one JSON
object:

* ``railride.reproduction.reproduce()`` (every curve behind Figures 5-8 and every
  optimum; no figures drawn) and ``band_study()``: wall and processor time in this
  process once warm (``*_seconds_*``, ``*_cpu_seconds_*``), and cold: the first call in a
  new process, with the import of the package (``*_cold_*``);
* the whole ``railride paper`` command (a new process each run: start-up, numbers, band
  study, comfort map and all figures), and the same with ``--no-figures`` (the numbers
  alone): wall and processor time of the process and its children, medians; and the
  command under load (``paper_command_under_load``): in turn without and with one process
  spinning on each processor beside it, 5 pairs;
* each figure of ``railride paper`` (Figures 2-8 and the comfort map) drawn and saved in
  this process once matplotlib is imported: processor time, the least of three
  (``figure_cpu_seconds``), their sum, and the import of matplotlib and the figures'
  module in a new process (``import_figures_cpu_seconds_median``);
* ``railride.rms`` for one design and the throughput of the batched RMS engine;
* the machine, and its load average before and after.

Results are recorded in docs/performance.md. ``--only command`` runs the command and the
figures alone (the rows of ``railride paper`` in docs/performance.md).
"""

from __future__ import annotations

import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

#: A new process: the import of railride.reproduction and the first reproduce() and
#: band_study(), each timed in wall and processor time.
_COLD = """
import json, time
w, c = time.perf_counter(), time.process_time()
import railride.reproduction as r
w1, c1 = time.perf_counter(), time.process_time()
r.reproduce()
w2, c2 = time.perf_counter(), time.process_time()
r.band_study()
w3, c3 = time.perf_counter(), time.process_time()
print(json.dumps({"import": [w1 - w, c1 - c], "reproduce": [w2 - w1, c2 - c1],
                  "band_study": [w3 - w2, c3 - c2]}))
"""


def _timed(fn, repeat: int) -> tuple[list[float], list[float]]:
    """Wall and processor times [s] of ``repeat`` calls of ``fn``."""
    walls, cpus = [], []
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    return walls, cpus


def _run_once(cmd: list[str]) -> tuple[float, float]:
    """Wall and processor time [s] of ``cmd`` as a new process (processor time: the
    command and the processes it starts, reaped meanwhile)."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime


def _command(repeat: int, *extra: str) -> tuple[list[float], list[float]]:
    """Wall and processor times [s] of ``railride paper`` as a new process, each run."""
    with tempfile.TemporaryDirectory() as out:
        cmd = [sys.executable, "-m", "railride.cli", "paper", "--out", out, *extra]
        subprocess.run(cmd, check=True, capture_output=True)  # warm the file cache
        runs = [_run_once(cmd) for _ in range(repeat)]
    return [w for w, _ in runs], [c for _, c in runs]


#: A process that keeps one processor busy: the other load of a shared machine.
_SPIN = "while True:\n    pass"


def _under_load(pairs: int) -> dict[str, float]:
    """``railride paper`` in turn without and with one spinning process per processor
    beside it, ``pairs`` times: medians of wall and processor time [s] of each, and the
    median of the pairs' ratios of processor time (loaded / alone)."""
    alone: list[tuple[float, float]] = []
    loaded: list[tuple[float, float]] = []
    with tempfile.TemporaryDirectory() as out:
        cmd = [sys.executable, "-m", "railride.cli", "paper", "--out", out]
        subprocess.run(cmd, check=True, capture_output=True)  # warm the file cache
        for _ in range(pairs):
            alone.append(_run_once(cmd))
            spinners = [subprocess.Popen([sys.executable, "-c", _SPIN])
                        for _ in range(os.cpu_count() or 1)]
            try:
                time.sleep(0.3)  # the spinners started
                # not reaped until killed below: the command's time alone is counted
                loaded.append(_run_once(cmd))
            finally:
                for p in spinners:
                    p.kill()
                    p.wait()
            time.sleep(0.3)
    return {
        "alone_wall_seconds_median": _median([w for w, _ in alone]),
        "alone_cpu_seconds_median": _median([c for _, c in alone]),
        "loaded_wall_seconds_median": _median([w for w, _ in loaded]),
        "loaded_cpu_seconds_median": _median([c for _, c in loaded]),
        "cpu_ratio_loaded_to_alone_median": _median(
            [b[1] / a[1] for a, b in zip(alone, loaded, strict=True)]),
        "pairs": pairs,
        "spinning_processes": os.cpu_count() or 1,
    }


def _cold(repeat: int) -> dict[str, list[list[float]]]:
    """``_COLD`` in ``repeat`` new processes: ``{step: [[wall, cpu], ...]}``."""
    runs: dict[str, list[list[float]]] = {}
    for _ in range(repeat):
        out = subprocess.run([sys.executable, "-c", _COLD], check=True, capture_output=True,
                             text=True).stdout
        for step, pair in json.loads(out).items():
            runs.setdefault(step, []).append(pair)
    return runs


#: A new process: the import of matplotlib (Agg) and of railride.paper_figures, as the
#: first drawing process of ``railride paper`` does it, in processor time.
_IMPORT_FIGURES = """
import time
import railride.cli
c = time.process_time()
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot
import railride.paper_figures
print(time.process_time() - c)
"""


def _figures(repeat: int) -> dict[str, float]:
    """Processor time [s] of each figure of ``railride paper`` drawn and saved in this
    process (matplotlib imported, one figure drawn first), the least of ``repeat``."""
    from pathlib import Path

    import matplotlib

    matplotlib.use("Agg")
    from railride import paper_figures
    from railride.reproduction import _reproduce

    rep, cmap = _reproduce(comfort=True)
    best: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        jobs = [(cmap.plot, (out / "comfort_map.png",)), *paper_figures._jobs(rep, out)]
        jobs[0][0](*jobs[0][1])  # matplotlib's first figure: fonts and caches
        for _ in range(repeat):
            for fn, args in jobs:
                name = next(a.name for a in args if isinstance(a, Path))
                c0 = time.process_time()
                fn(*args)
                best[name] = min(best.get(name, np.inf), time.process_time() - c0)
    return dict(sorted(best.items()))


def _import_figures(repeat: int) -> list[float]:
    """``_IMPORT_FIGURES`` in ``repeat`` new processes: processor time [s] of each."""
    return [float(subprocess.run([sys.executable, "-c", _IMPORT_FIGURES], check=True,
                                 capture_output=True, text=True).stdout)
            for _ in range(repeat)]


def _machine(load_before: tuple[float, float, float]) -> dict[str, object]:
    cpu = "unknown"
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "load_average_before": [round(x, 2) for x in load_before],
        "load_average_after": [round(x, 2) for x in os.getloadavg()],
    }


def _paper_rows(repeat: int) -> dict[str, object]:
    """The rows of ``railride paper``: the command with and without figures, each figure."""
    t_cmd, cpu_cmd = _command(repeat)
    t_num, cpu_num = _command(repeat, "--no-figures")
    figures = _figures(3)
    return {
        "paper_command_wall_seconds_median": _median(t_cmd),
        "paper_command_cpu_seconds_median": _median(cpu_cmd),
        "paper_command_no_figures_wall_seconds_median": _median(t_num),
        "paper_command_no_figures_cpu_seconds_median": _median(cpu_num),
        "figure_cpu_seconds": {k: round(v, 4) for k, v in figures.items()},
        "figures_cpu_seconds_sum": round(sum(figures.values()), 4),
        "import_figures_cpu_seconds_median": _median(_import_figures(3)),
        "paper_command_under_load": _under_load(5),
    }


def _median(values: list[float]) -> float:
    return float(statistics.median(values))


def main() -> None:
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--only", choices=["all", "command"], default="all",
                        help="command: the railride paper command and its figures alone")
    only = parser.parse_args().only
    load_before = os.getloadavg()
    if only == "command":
        rows = _paper_rows(5)
        print(json.dumps({**rows, "machine": _machine(load_before)}, indent=2))
        return
    import railride
    from railride.reproduction import band_study, reproduce

    v = railride.paper_vehicle()
    band = railride.Band(wavelength_min=1.5)
    designs = [v.with_damping_ratios(secondary=float(z)) for z in np.linspace(0.01, 0.5, 100)]

    def batch() -> None:
        railride.rms(designs, 120 / 3.6, [0.0, v.a2], band=band, rtol=1e-6)

    from railride.model import build_model
    from railride.response import axle_inputs, axle_receptance, output_rows, transfer

    model = build_model(designs)
    rows = output_rows(model, v, [0.0, v.a2], bogie_pitch=False)
    omega = 2 * np.pi * np.linspace(0.01, 30.0, 2000)
    speed = 120 / 3.6

    def engine() -> None:
        transfer(model, rows, omega, speed, "geometric")

    def lapack() -> None:  # the same responses by one LAPACK solve per matrix
        x = axle_receptance(model, omega)
        u = axle_inputs(omega, speed, model.axle_positions)
        np.einsum("on,dfna,fa->dfo", rows, x, u)

    h1 = transfer(model, rows, omega, speed, "geometric")
    x = axle_receptance(model, omega)
    h2 = np.einsum("on,dfna,fa->dfo", rows, x, axle_inputs(omega, speed, model.axle_positions))
    agreement = float(np.max(np.abs(h1 - h2)) / np.max(np.abs(h2)))
    t_engine, _ = _timed(engine, 5)
    t_lapack, _ = _timed(lapack, 3)

    cold = _cold(3)
    reproduce()  # warm up imports and caches
    t_rep, c_rep = _timed(reproduce, 5)
    t_study, c_study = _timed(band_study, 3)
    t_batch, _ = _timed(batch, 5)

    def one_design() -> None:
        railride.rms(v, 120 / 3.6, [0.0, v.a2], bogie_pitch=True, rtol=1e-6)

    one_design()
    t_one, _ = _timed(one_design, 51)
    rows = _paper_rows(5)
    r = railride.rms(designs[:1], 120 / 3.6, [0.0], band=band, rtol=1e-6)

    def cold_median(step: str, i: int) -> float:
        return _median([pair[i] for pair in cold[step]])

    print(
        json.dumps(
            {
                "reproduce_seconds_min": min(t_rep),
                "reproduce_seconds_median": _median(t_rep),
                "reproduce_cpu_seconds_median": _median(c_rep),
                "reproduce_cold_seconds_median": cold_median("reproduce", 0),
                "reproduce_cold_cpu_seconds_median": cold_median("reproduce", 1),
                "import_reproduction_cold_seconds_median": cold_median("import", 0),
                "band_study_seconds_min": min(t_study),
                "band_study_seconds_median": _median(t_study),
                "band_study_cpu_seconds_median": _median(c_study),
                "band_study_cold_seconds_median": cold_median("band_study", 0),
                **rows,
                "rms_one_design_milliseconds_median": 1e3 * _median(t_one),
                "rms_batch_100_designs_seconds_min": min(t_batch),
                "rms_batch_designs_per_second": 100 / min(t_batch),
                "quadrature_nodes_per_design": r.n_nodes,
                "frf_100_designs_2000_freqs_seconds": min(t_engine),
                "frf_lapack_route_seconds": min(t_lapack),
                "frf_speedup_over_lapack": min(t_lapack) / min(t_engine),
                "frf_max_relative_difference": agreement,
                "machine": _machine(load_before),
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
