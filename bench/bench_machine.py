"""Benchmark: how fast this machine runs now, a yardstick for the other benchmarks' figures.

Run with ``make bench`` (first and last) or ``.venv/bin/python bench/bench_machine.py
[--samples N]``. A fixed piece of work of the kind railride's commands spend their time
on, a Python loop and numpy calls on small arrays (21-24 ms of processor time on the
machine of docs/performance.md when it runs fast), is timed ``--samples`` times in this process,
0.1 s apart, in processor time. Prints one JSON object: the median, least, quartiles and
largest, and the share of samples within 1.25 times the least.

The machines these benchmarks run on are virtual and shared: the same processor time of
work has been seen to take twice as long for seconds or minutes at a time while the load
average inside the machine stays low (another machine's work on the same physical
cores). The load average does not show it; this figure does. docs/performance.md quotes
it beside each run, and compares figures of different runs only where it is alike.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time

import numpy as np


def _work() -> float:
    """The fixed work: processor time [ms]."""
    a = np.linspace(0.0, 1.0, 64)
    c0 = time.process_time()
    s = 0
    for i in range(150_000):
        s += i * i
    for _ in range(5_000):
        a = np.sqrt(a * a + 1.0) - 1.0
    return 1e3 * (time.process_time() - c0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--samples", type=int, default=41, help="timed runs of the work")
    args = parser.parse_args()
    if args.samples < 4:
        parser.error(f"--samples {args.samples}: at least 4")
    _work()  # not counted
    load_before = os.getloadavg()
    ms = []
    for _ in range(args.samples):
        ms.append(_work())
        time.sleep(0.1)
    q1, _, q3 = statistics.quantiles(ms, n=4)
    least = min(ms)
    print(json.dumps({
        "work_cpu_ms_median": round(statistics.median(ms), 2),
        "work_cpu_ms_min": round(least, 2),
        "work_cpu_ms_quartiles": [round(q1, 2), round(q3, 2)],
        "work_cpu_ms_max": round(max(ms), 2),
        "share_within_1_25_of_min": round(sum(m <= 1.25 * least for m in ms) / len(ms), 3),
        "samples": args.samples,
        "statistic": "median",
        "machine": {"cores": os.cpu_count(),
                    "load_average_before": [round(x, 2) for x in load_before],
                    "load_average_after": [round(x, 2) for x in os.getloadavg()]},
    }, indent=2))


if __name__ == "__main__":
    main()
