"""Helpers of the fuzz tests: value pools, a small TOML writer, bounded runs, the contract.

The contract every command must keep, whatever its input:

* exit status 0 and, with ``--json``, one JSON object whose numbers are all finite
  (``null`` only where the output documents an absent limit), no Python warning leaking;
* or exit status 1 (railride's refusal) or 2 (click's usage error) with one message on
  stderr, no traceback, and nothing written to the ``--out`` given.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import re
import resource
import signal
import subprocess
import sys
import time
import tomllib
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from click.testing import CliRunner

from railride.cli import main

REPO = Path(__file__).resolve().parents[1]
PAPER_TOML = REPO / "examples" / "paper_vehicle.toml"
FLEXIBLE_TOML = REPO / "examples" / "flexible_vehicle.toml"

#: An in-process run longer than this counts as a hang [s].
IN_PROCESS_TIMEOUT_S = 10.0
#: Address space an in-process run may add to the test process [bytes].
IN_PROCESS_EXTRA_MEMORY = 2 * 1024**3
#: Address-space limit of a bounded subprocess [bytes] (docs/reliability.md: 2 GB).
SUBPROCESS_MEMORY = 2 * 1024**3
#: A refusal of too much work must come within this [s], interpreter start included.
ANSWER_WITHIN_S = 5.0
#: A bounded subprocess is killed after this [s].
SUBPROCESS_TIMEOUT_S = 10.0

#: Extreme values of a float option, as typed on a command line.
EXTREME_FLOATS = ("nan", "inf", "-inf", "0", "-0.0", "-1", "1e-300", "1e300", "1e9", "-1e9")
#: Extreme values of a float field in a vehicle file.
EXTREME_FIELD_VALUES: tuple[Any, ...] = (
    0.0, -0.0, -1.0, 1e-300, 1e300, math.nan, math.inf, -math.inf, 10**30, -(10**30),
    2**63 - 1, 0, -1, True, False,
)
#: Values of the wrong type for a float field.
WRONG_TYPE_VALUES: tuple[Any, ...] = (
    "", "stiff", "1.0e6", "[bold]x[/bold]", [], [1.0, 2.0], ["a"], {}, {"value": 1.0},
)
#: Text with rich markup, separators and nothing at all.
MARKUP_TEXTS = (
    "[bold]", "[red]x[/red]", "[/]", "a:b:3", ":", "::", "", " ", "=", "a=b", "x=[bold]",
    "1:2", "1:2:3:4", "\\[x]", "1e309", "0x10", "[link=file:///etc/passwd]x[/link]",
)

#: Keys (dotted, ``*`` for a list index) where JSON ``null`` is documented: a band's limit
#: or name that is absent (``Band.describe``: ``f_max`` and the wavelengths may be
#: ``None``, ``name`` too for explicit limits), a track spectrum's unbounded valid
#: wavelength, a band check that had no band (``OptimumResult.band_optima``), and the
#: unbounded longest wavelength of ``track generate``.
NULLABLE = (
    "band.name", "band.f_max_hz", "band.wavelength_min_m", "band.wavelength_max_m",
    "track.wavelength_max", "band_optima.*.optimal_damping_ratio", "wavelength_band_m.1",
)

_WARNING_SOURCE = re.compile(r"\.py:\d+: \w*Warning")
_NUMPY_WARNING = re.compile(r"RuntimeWarning|overflow encountered|invalid value encountered|"
                            r"divide by zero")


# -- a small TOML writer ---------------------------------------------------------------


def _toml_key(key: str) -> str:
    return key if re.fullmatch(r"[A-Za-z0-9_-]+", key) else json.dumps(key)


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        text = repr(value)
        return text if any(c in text for c in ".en") else text + ".0"
    if isinstance(value, str):
        return json.dumps(value)  # JSON's escapes are TOML basic-string escapes
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_toml_key(k)} = {_toml_value(v)}"
                               for k, v in value.items()) + "}"
    raise TypeError(f"no TOML for {value!r}")


def dump_toml(data: dict[str, Any]) -> str:
    """TOML text of nested tables of scalars and arrays (tables become ``[a.b]`` headers).

    An empty table is written as a header of its own."""
    lines: list[str] = []

    def table(prefix: tuple[str, ...], d: dict[str, Any]) -> None:
        if prefix:
            lines.append("[" + ".".join(_toml_key(k) for k in prefix) + "]")
        for k, v in d.items():
            if not isinstance(v, dict):
                lines.append(f"{_toml_key(k)} = {_toml_value(v)}")
        for k, v in d.items():
            if isinstance(v, dict):
                table((*prefix, k), v)

    table((), data)
    return "\n".join(lines) + "\n"


def load_example(path: Path) -> dict[str, Any]:
    with path.open("rb") as fh:
        return tomllib.load(fh)


def leaves(data: dict[str, Any], prefix: tuple[str, ...] = ()) -> list[tuple[str, ...]]:
    """Dotted paths (as tuples) of every non-table value."""
    out: list[tuple[str, ...]] = []
    for k, v in data.items():
        out += leaves(v, (*prefix, k)) if isinstance(v, dict) else [(*prefix, k)]
    return out


def tables(data: dict[str, Any], prefix: tuple[str, ...] = ()) -> list[tuple[str, ...]]:
    """Paths of every table, the top level ``()`` first."""
    out = [prefix]
    for k, v in data.items():
        if isinstance(v, dict):
            out += tables(v, (*prefix, k))
    return out


def _parent(data: dict[str, Any], path: tuple[str, ...]) -> dict[str, Any]:
    d = data
    for k in path[:-1]:
        d = d[k]
    return d


def set_path(data: dict[str, Any], path: tuple[str, ...], value: Any) -> None:
    _parent(data, path)[path[-1]] = value


def delete_path(data: dict[str, Any], path: tuple[str, ...]) -> None:
    _parent(data, path).pop(path[-1], None)


# -- running a command ------------------------------------------------------------------


@dataclass
class Outcome:
    """What a command did."""

    args: list[str]
    exit_code: int
    stdout: str
    stderr: str
    seconds: float
    exception: BaseException | None = None  # an exception that escaped the command
    hung: bool = False
    cpu_seconds: float | None = None  # processor time of a subprocess (user + system)

    def describe(self) -> str:
        head = "railride " + " ".join(_quote(a) for a in self.args)
        err = "\n    ".join(self.stderr.strip().splitlines()[:6])
        out = "\n    ".join(self.stdout.strip().splitlines()[:4])
        extra = f"\n  exception: {self.exception!r}" if self.exception is not None else ""
        return (f"{head}\n  exit {self.exit_code} after {self.seconds:.2f} s"
                f"{' (HUNG)' if self.hung else ''}{extra}\n  stderr:\n    {err}"
                f"\n  stdout:\n    {out}")


def _quote(arg: str) -> str:
    return arg if re.fullmatch(r"[A-Za-z0-9_./:=+-]+", arg) else repr(arg)


class _Hang(BaseException):
    """Raised by the alarm of :func:`run_in_process`; not an ``Exception``, so that
    neither click nor railride catches it."""


@contextlib.contextmanager
def _bounded(seconds: float, extra_memory: int) -> Iterator[None]:
    def alarm(signum: int, frame: Any) -> None:
        raise _Hang

    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    with open("/proc/self/statm") as fh:
        used = int(fh.read().split()[0]) * resource.getpagesize()
    limit = used + extra_memory
    if hard != resource.RLIM_INFINITY:
        limit = min(limit, hard)
    old = signal.signal(signal.SIGALRM, alarm)
    resource.setrlimit(resource.RLIMIT_AS, (limit, hard))
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


def run_in_process(args: Sequence[object], timeout: float = IN_PROCESS_TIMEOUT_S) -> Outcome:
    """``railride ARGS`` through click's CliRunner, with an alarm and a memory limit."""
    argv = [str(a) for a in args]
    t0 = time.perf_counter()
    try:
        with _bounded(timeout, IN_PROCESS_EXTRA_MEMORY):
            result = CliRunner().invoke(main, argv)
    except _Hang:
        return Outcome(argv, -1, "", "", time.perf_counter() - t0, hung=True)
    seconds = time.perf_counter() - t0
    exc = result.exception
    escaped = None if exc is None or isinstance(exc, SystemExit) else exc
    return Outcome(argv, result.exit_code, result.stdout, result.stderr, seconds, escaped)


def _limit_memory() -> None:  # pragma: no cover - runs in the child
    resource.setrlimit(resource.RLIMIT_AS, (SUBPROCESS_MEMORY, SUBPROCESS_MEMORY))


def run_subprocess(args: Sequence[object], timeout: float = SUBPROCESS_TIMEOUT_S) -> Outcome:
    """``python -m railride.cli ARGS`` with a 2 GB address space and a timeout."""
    argv = [str(a) for a in args]
    env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
           "MKL_NUM_THREADS": "1", "MPLBACKEND": "Agg"}
    t0 = time.perf_counter()
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    proc = subprocess.Popen([sys.executable, "-m", "railride.cli", *argv],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_limit_memory, env=env)
    try:
        out, err = proc.communicate(timeout=timeout)
        hung = False
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
        hung = True
    seconds = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)  # the child has been reaped
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    code = -1 if hung else proc.returncode
    return Outcome(argv, code, out, err, seconds, hung=hung, cpu_seconds=cpu)


# -- the contract -----------------------------------------------------------------------


def bad_numbers(value: Any, path: str = "") -> list[str]:
    """Paths of non-finite numbers and of ``null`` outside :data:`NULLABLE`."""
    if value is None:
        return [] if _nullable(path) else [f"{path}: null"]
    if isinstance(value, bool) or isinstance(value, str):
        return []
    if isinstance(value, (int, float)):
        return [] if math.isfinite(value) else [f"{path}: {value!r}"]
    if isinstance(value, dict):
        return [p for k, v in value.items() for p in bad_numbers(v, f"{path}.{k}" if path
                                                                   else str(k))]
    if isinstance(value, list):
        return [p for i, v in enumerate(value) for p in bad_numbers(v, f"{path}.{i}")]
    return [f"{path}: unexpected {type(value).__name__}"]


def _nullable(path: str) -> bool:
    parts = path.split(".")
    for pattern in NULLABLE:
        pat = pattern.split(".")
        if len(pat) == len(parts) and all(p == q or (p == "*" and q.isdigit())
                                          for p, q in zip(pat, parts, strict=True)):
            return True
    return False


def _reject_nan(text: str) -> float:
    raise ValueError(f"non-standard JSON constant {text}")


def problems(o: Outcome, out: Path | None = None, *, as_json: bool = True) -> list[str]:
    """Every way ``o`` breaks the contract (empty if it keeps it)."""
    found: list[str] = []
    if o.hung:
        return [f"did not answer within {o.seconds:.0f} s"]
    if o.exception is not None:
        return [f"exception escaped: {type(o.exception).__name__}: {o.exception}"]
    if "Traceback" in o.stderr or "Traceback" in o.stdout:
        found.append("traceback in the output")
    if _WARNING_SOURCE.search(o.stderr):
        found.append("a Python warning with its source line on stderr")
    if o.exit_code == 0:
        if _NUMPY_WARNING.search(o.stderr):
            found.append("exit 0 with a numpy RuntimeWarning on stderr")
        if as_json:
            try:
                data = json.loads(o.stdout, parse_constant=_reject_nan)
            except ValueError as err:
                return [*found, f"stdout is not JSON: {err}"]
            found += [f"not a finite number: {p}" for p in bad_numbers(data)]
        return found
    if o.exit_code not in (1, 2):
        found.append(f"exit status {o.exit_code}, not 0, 1 or 2")
    found += _message_problems(o)
    if out is not None and out.exists() and any(out.iterdir()):
        found.append(f"refused but wrote {sorted(p.name for p in out.iterdir())}")
    return found


def _message_problems(o: Outcome) -> list[str]:
    lines = [ln for ln in o.stderr.splitlines() if ln.strip()]
    if o.exit_code == 2:
        if not lines or not lines[0].startswith("Usage:"):
            return ["exit 2 without click's usage message"]
        if sum(ln.startswith("Error:") for ln in lines) != 1:
            return ["click's usage message without one 'Error:' line"]
        return []
    message = [ln for ln in lines if not ln.startswith("warning: ")]
    if not message:
        return ["refused without a message on stderr"]
    if not message[0].startswith("Error:"):
        return [f"first line of the message does not start with 'Error:': {message[0]!r}"]
    found = []
    if "internal error" in message[0]:
        found.append("an internal error, not a message naming the input at fault")
    # InputError lists several problems as indented lines under a head ending in ':'
    rest = message[1:]
    if rest and not (message[0].endswith(":") and all(ln.startswith("  ") for ln in rest)):
        found.append(f"message of {len(message)} lines, not one")
    known = command_options(o.args)
    named = set(_OPTION.findall("\n".join(message)))
    if known is not None and named - known:
        found.append(f"the message names {', '.join(sorted(named - known))}, not options "
                     f"of this command")
    return found


_OPTION = re.compile(r"(?<![\w-])--[a-z][a-z0-9-]*")


def command_options(args: Sequence[str]) -> set[str] | None:
    """The options of the command that ``args`` runs (``None`` if there is none)."""
    import click

    cmd: Any = main
    for word in args:
        if not isinstance(cmd, click.Group) or word not in cmd.commands:
            break
        cmd = cmd.commands[word]
    if isinstance(cmd, click.Group):
        return None
    return {o for p in cmd.params for o in (*p.opts, *p.secondary_opts)} | {"--help"}


def check(o: Outcome, out: Path | None = None, *, as_json: bool = True) -> None:
    """Assert that ``o`` keeps the contract."""
    found = problems(o, out, as_json=as_json)
    assert not found, "; ".join(found) + "\n" + o.describe()

