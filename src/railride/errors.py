"""Errors raised by railride for bad input.

Every error names the field or argument at fault and the value that was refused, so that
the command line can print it as one clear message.
"""

from __future__ import annotations

__all__ = [
    "MAX_SPEED_KMH",
    "MEMORY_LIMIT_BYTES",
    "MIN_SPEED_KMH",
    "TIME_LIMIT_SECONDS",
    "ConvergenceWarning",
    "InputError",
    "NonFiniteResultError",
    "RailrideError",
    "RailrideWarning",
    "TrackValidityWarning",
    "WorkLimitError",
    "allow_long_work",
    "check_finite_positive",
    "check_speed",
    "check_work",
    "resolve_speed",
    "speed_in_kmh",
]

import contextlib
import contextvars
import math
import os
from collections.abc import Iterator
from typing import Any


class RailrideError(ValueError):
    """Base class of railride's input errors (a :class:`ValueError`)."""


class RailrideWarning(UserWarning):
    """Base class of railride's warnings: a result was computed, with a caveat.

    The command line prints each distinct one as a single line ``warning: ...``.
    """


class TrackValidityWarning(RailrideWarning):
    """The band reaches wavelengths outside the range a track spectrum's source states."""


class ConvergenceWarning(RailrideWarning):
    """A quadrature or search did not reach its tolerance; the value is band-limited."""


class InputError(RailrideError):
    """One or more bad input values.

    Parameters
    ----------
    problems : list of (field, message)
        Each problem names the field (a dotted path for files, an argument or option
        name otherwise) and says what is wrong with its value.
    source : str, optional
        Where the input came from (a file name), printed before the problems.

    Notes
    -----
    The message lists the first ``MAX_LISTED`` (20) problems and then ``… and N more``;
    ``problems`` keeps them all.
    """

    MAX_LISTED = 20

    def __init__(self, problems: list[tuple[str, str]], source: str | None = None):
        self.problems = list(problems)
        self.source = source
        lines = [f"{field}: {message}" for field, message in self.problems[: self.MAX_LISTED]]
        if len(self.problems) > self.MAX_LISTED:
            lines.append(f"… and {len(self.problems) - self.MAX_LISTED} more")
        head = f"invalid input in {source}" if source else "invalid input"
        if len(lines) == 1:
            text = f"{head}: {lines[0]}"
        else:
            text = head + ":\n" + "\n".join("  " + line for line in lines)
        super().__init__(text)


def check_finite_positive(name: str, value: float, *, allow_zero: bool = False) -> float:
    """Return ``float(value)`` or raise :class:`InputError` naming ``name``.

    Parameters
    ----------
    name : str
        Argument name used in the message.
    value : float
        Value to check; must be finite and > 0 (or >= 0 with ``allow_zero``).
    allow_zero : bool
        Accept zero.

    Returns
    -------
    float
        ``float(value)``, in the unit of ``value``.

    Raises
    ------
    InputError
        If ``value`` is not a number, not finite, negative, or zero without
        ``allow_zero``.
    """
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError([(name, f"must be a number, got {value!r}")]) from None
    if not math.isfinite(x):
        raise InputError([(name, f"must be finite, got {value!r}")])
    if x < 0 or (x == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise InputError([(name, f"must be {bound}, got {value!r}")])
    return x


#: Highest speed accepted [km/h]: above the rail speed record (574.8 km/h, 2007).
MAX_SPEED_KMH = 600.0
#: Lowest speed accepted [km/h]: a running speed. Below it the band's frequencies map to
#: wavelengths far shorter than any track spectrum states, and the axle phase factors
#: oscillate so fast over the band that the quadrature's work grows without bound.
MIN_SPEED_KMH = 5.0


def check_speed(value: float, name: str = "speed") -> float:
    """Speed [m/s], finite, from :data:`MIN_SPEED_KMH` to :data:`MAX_SPEED_KMH`, or
    :class:`InputError`.

    Parameters
    ----------
    value : float
        Speed to check [m/s].
    name : str
        Argument name used in the message.

    Returns
    -------
    float
        ``float(value)`` [m/s].

    Raises
    ------
    InputError
        If ``value`` is not a finite number from ``MIN_SPEED_KMH / 3.6`` to
        ``MAX_SPEED_KMH / 3.6`` m/s.
    """
    if isinstance(value, (bool, str)):
        raise InputError([(name, f"must be a number [m/s], got {value!r}")])
    v = check_finite_positive(name, value)
    if v < MIN_SPEED_KMH / 3.6 * (1 - 1e-12):
        raise InputError([(
            name, f"must be at least {MIN_SPEED_KMH:g} km/h ({MIN_SPEED_KMH / 3.6:.4g} m/s), "
            f"got {value!r} m/s ({v * 3.6:.4g} km/h)"
        )])
    if v > MAX_SPEED_KMH / 3.6 * (1 + 1e-12):
        raise InputError([(
            name, f"must be at most {MAX_SPEED_KMH:g} km/h ({MAX_SPEED_KMH / 3.6:.4g} m/s), "
            f"got {value!r} m/s ({v * 3.6:.4g} km/h)"
        )])
    return v


def resolve_speed(speed: Any, speed_kmh: Any, name: str = "speed") -> Any:
    """The speed in m/s from exactly one of ``speed`` [m/s] and ``speed_kmh`` [km/h].

    railride's API takes speeds in SI, ``speed`` [m/s], everywhere; every function that
    takes a speed also accepts ``speed_kmh=`` [km/h] instead, for the unit railway
    engineers quote (``docs/conventions.md``).

    Parameters
    ----------
    speed : float or array_like or None
        Speed [m/s].
    speed_kmh : float or array_like or None
        The same in km/h.
    name : str
        Argument name used in the message.

    Returns
    -------
    float or ndarray
        The speed [m/s] (``speed_kmh / 3.6`` when it is given), not yet range-checked.

    Raises
    ------
    InputError
        If both or neither are given.
    """
    if speed is None and speed_kmh is None:
        raise InputError([(name, "give the speed: speed [m/s] or speed_kmh [km/h]")])
    if speed is not None and speed_kmh is not None:
        raise InputError([(name, f"give one of speed [m/s] and speed_kmh [km/h], not both "
                                 f"(got speed={speed!r}, speed_kmh={speed_kmh!r})")])
    for field, value in (("speed", speed), ("speed_kmh", speed_kmh)):
        if isinstance(value, (bool, str)):
            unit = "km/h" if field == "speed_kmh" else "m/s"
            label = name if field == "speed" else f"{name}_kmh"
            raise InputError([(label, f"must be a number [{unit}], got {value!r}")])
    if speed is not None:
        return speed
    try:
        import numpy as np

        kmh = np.asarray(speed_kmh, dtype=float)
    except (TypeError, ValueError):
        raise InputError([(f"{name}_kmh", f"must be a number [km/h], got {speed_kmh!r}")]) \
            from None
    return float(kmh) / 3.6 if kmh.ndim == 0 else kmh / 3.6


def speed_in_kmh(speed: Any, speed_kmh: Any, name: str = "speed") -> Any:
    """Like :func:`resolve_speed`, but in km/h: ``speed_kmh`` as given (no round trip
    through m/s), or ``speed * 3.6``; for the functions whose results are laid out over
    speeds in km/h (the sweep, the design studies).

    Parameters
    ----------
    speed : float or array_like or None
        Speed(s) [m/s].
    speed_kmh : float or array_like or None
        The same in km/h.
    name : str
        Argument name used in the message.

    Returns
    -------
    float or ndarray
        The speed(s) [km/h].

    Raises
    ------
    InputError
        If both or neither are given, or a value is not a number.
    """
    resolve_speed(speed, speed_kmh, name)
    import numpy as np

    given, unit = (speed_kmh, 1.0) if speed_kmh is not None else (speed, 3.6)
    try:
        arr = np.asarray(given, dtype=float) * unit
    except (TypeError, ValueError):
        field = f"{name}_kmh" if speed_kmh is not None else name
        raise InputError([(field, f"must be numbers, got {given!r}")]) from None
    return float(arr) if arr.ndim == 0 else arr


class NonFiniteResultError(RailrideError):
    """A computed result is not finite (NaN or infinite); it is never returned."""


class WorkLimitError(RailrideError):
    """A computation would need more memory or time than the documented limits.

    Raised before anything is allocated; the message says what it would take and which
    input to change (``docs/reliability.md``).
    """


#: Largest estimated working memory of one computation [bytes] (``docs/reliability.md``).
MEMORY_LIMIT_BYTES = 2 * 1024**3

#: Longest estimated run time of one computation [s]; :func:`allow_long_work` (the command
#: line's ``--force``) lifts it.
TIME_LIMIT_SECONDS = 600.0

_LONG_WORK: contextvars.ContextVar[bool] = contextvars.ContextVar("railride_long_work",
                                                                  default=False)


@contextlib.contextmanager
def allow_long_work() -> Iterator[None]:
    """Lift :data:`TIME_LIMIT_SECONDS` (not the memory limit) inside the ``with`` block."""
    token = _LONG_WORK.set(True)
    try:
        yield
    finally:
        _LONG_WORK.reset(token)


def _physical_memory() -> float:
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, ValueError, OSError):  # pragma: no cover - not POSIX
        return math.inf


def _size(n_bytes: float) -> str:
    for unit, scale in (("TB", 1024.0**4), ("GB", 1024.0**3), ("MB", 1024.0**2)):
        if n_bytes >= scale:
            return f"{n_bytes / scale:.3g} {unit}"
    return f"{n_bytes / 1024:.3g} kB"


def _duration(seconds: float) -> str:
    if seconds >= 86400 * 365:
        return f"{seconds / (86400 * 365):.3g} years"
    if seconds >= 3600:
        return f"{seconds / 3600:.3g} h"
    if seconds >= 60:
        return f"{seconds / 60:.3g} min"
    return f"{seconds:.3g} s"


def check_work(what: str, *, n_bytes: float = 0.0, seconds: float = 0.0,
               change: str = "") -> None:
    """Refuse a computation whose estimate exceeds the limits, before it starts.

    Parameters
    ----------
    what : str
        What would be computed, for the message (``"the RMS quadrature"``).
    n_bytes : float
        Estimated working memory [bytes]; refused above :data:`MEMORY_LIMIT_BYTES`
        (above the machine's physical memory under :func:`allow_long_work`).
    seconds : float
        Estimated run time [s]; refused above :data:`TIME_LIMIT_SECONDS` unless inside
        :func:`allow_long_work`.
    change : str
        Which input to change, for the message (``"narrow the band (--f-max)"``).

    Raises
    ------
    WorkLimitError
    """
    long_ok = _LONG_WORK.get()
    mem_limit = _physical_memory() if long_ok else MEMORY_LIMIT_BYTES
    hint = f"; {change}" if change else ""
    if not n_bytes <= mem_limit:  # also NaN
        raise WorkLimitError(
            f"{what} would need about {_size(n_bytes)} of memory, above the limit of "
            f"{_size(mem_limit)}{hint}"
        )
    if not long_ok and not seconds <= TIME_LIMIT_SECONDS:
        raise WorkLimitError(
            f"{what} would take about {_duration(seconds)}, above the limit of "
            f"{_duration(TIME_LIMIT_SECONDS)}{hint}, or give --force to run it anyway"
        )
