"""Benchmark: the start-up of the command line, ``railride --help`` and one ``railride rms``.

Run with ``make bench`` (or ``.venv/bin/python bench/bench_startup.py [--runs N] [--vs
DIR]``). Each command runs as a new process ``--runs`` times (after one run not counted,
which warms the file cache); the processor time of each run is the user and system time
of the finished child (``resource.getrusage(RUSAGE_CHILDREN)``), and the wall time is
taken around it. Prints one JSON object with the medians. ``--vs DIR`` times the ``src``
directory of another tree as well, in turn with this one (``git worktree add /tmp/old
HEAD~1``, ``make bytecode``'s ``compileall`` on its ``src``, then ``--vs /tmp/old/src``),
and the ratios of the medians.

The targets (docs/performance.md): at most 0.25 s of processor time for ``--help`` and
0.4 s for the ``rms``. railride's modules are read from their bytecode (``make
bytecode``, which ``make install`` and ``make bench`` run); without it, where
``PYTHONDONTWRITEBYTECODE`` is set, every process compiles them anew.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

COMMANDS = {
    "help": ["--help"],
    "rms": ["rms", "--speed-kmh", "120", "--x", "0"],
}


def _run(src: str, args: list[str]) -> tuple[float, float]:
    """Wall and processor time [s] of ``railride ARGS`` as a new process."""
    env = {**os.environ, "PYTHONPATH": src}
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "railride.cli", *args], env=env, check=True,
                   capture_output=True)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=9, help="counted runs of each command")
    parser.add_argument("--vs", help="the src directory of another tree, timed in turn")
    args = parser.parse_args()
    trees = {"this": str(Path(__file__).resolve().parents[1] / "src")}
    if args.vs:
        other = Path(args.vs).resolve()
        if not (other / "railride" / "__init__.py").is_file():
            parser.error(f"--vs {args.vs}: no railride/__init__.py there (give the tree's src)")
        trees["other"] = str(other)
    load_before = os.getloadavg()
    result: dict[str, object] = {}
    for name, argv in COMMANDS.items():
        times: dict[str, list[tuple[float, float]]] = {t: [] for t in trees}
        for src in trees.values():
            _run(src, argv)  # not counted: the file cache
        for k in range(args.runs):
            # in turn, each first every other run, so that the load touches both alike
            for tree, src in (list(trees.items())[::-1] if k % 2 else trees.items()):
                times[tree].append(_run(src, argv))
        entry: dict[str, object] = {}
        for tree, runs in times.items():
            entry[tree] = {"wall_seconds_median": statistics.median(w for w, _ in runs),
                           "cpu_seconds_median": statistics.median(c for _, c in runs),
                           "cpu_seconds_min": min(c for _, c in runs)}
        if args.vs:
            entry["cpu_ratio_this_to_other_median"] = statistics.median(
                a[1] / b[1] for a, b in zip(times["this"], times["other"], strict=True))
        result[name] = entry
    result["runs"] = args.runs
    result["statistic"] = "median"
    result["machine"] = {"cores": os.cpu_count(), "python": platform.python_version(),
                         "load_average_before": load_before,
                         "load_average_after": os.getloadavg(),
                         "PYTHONDONTWRITEBYTECODE": os.environ.get("PYTHONDONTWRITEBYTECODE")}
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
