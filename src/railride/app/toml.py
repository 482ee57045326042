"""The vehicle file written back: a :class:`~railride.vehicle.Vehicle` as TOML.

:meth:`Vehicle.to_dict <railride.vehicle.Vehicle.to_dict>` gives the mapping in the layout
of the file; :func:`dumps` writes such a mapping as TOML (tables, strings, booleans,
integers and floats; the floats in their shortest exact form), and :func:`vehicle_toml`
writes a vehicle, so that :func:`railride.load_vehicle` reads back the same vehicle.
"""

from __future__ import annotations

__all__ = ["dumps", "vehicle_toml"]

import json
import math
import re
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ..vehicle import Vehicle

_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


def _key(name: str) -> str:
    return name if _BARE_KEY.match(name) else _string(name)


def _string(text: str) -> str:
    # a JSON string is a TOML basic string: the same escapes (\" \\ \b \f \n \r \t \uXXXX)
    return json.dumps(text, ensure_ascii=False)


def _value(value: Any, where: str) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"{where}: a vehicle file holds finite numbers, got {value!r}")
        return repr(value)  # the shortest text that reads back as the same float
    if isinstance(value, str):
        return _string(value)
    raise TypeError(f"{where}: cannot write {type(value).__name__} {value!r} as TOML")


def dumps(data: Mapping[str, Any], header: Sequence[str] = ()) -> str:
    """A mapping of tables and scalars as TOML text.

    Parameters
    ----------
    data : mapping
        Keys to scalars (str, bool, int, float) or to nested mappings (tables); ``None``
        values are left out.
    header : sequence of str
        Comment lines put first (without the ``#``).

    Returns
    -------
    str
        The TOML document; :func:`tomllib.loads` of it equals ``data`` (without its
        ``None`` values).

    Raises
    ------
    ValueError
        For a non-finite float.
    TypeError
        For a value of another type (a list, for instance).

    Examples
    --------
    >>> print(dumps({"name": "car", "carbody": {"mass_kg": 30000.0}}), end="")
    name = "car"
    <BLANKLINE>
    [carbody]
    mass_kg = 30000.0
    """
    lines = [f"# {h}".rstrip() for h in header]
    _table(data, (), lines)
    return "\n".join(lines).lstrip("\n") + "\n"


def _table(data: Mapping[str, Any], path: tuple[str, ...], lines: list[str]) -> None:
    scalars = [(k, v) for k, v in data.items() if v is not None and not isinstance(v, Mapping)]
    tables = [(k, v) for k, v in data.items() if isinstance(v, Mapping)]
    if path:
        lines += ["", "[" + ".".join(_key(p) for p in path) + "]"]
    for k, v in scalars:
        lines.append(f"{_key(k)} = {_value(v, '.'.join((*path, k)))}")
    for k, v in tables:
        _table(v, (*path, k), lines)


def vehicle_toml(vehicle: Vehicle, header: Sequence[str] = ()) -> str:
    """The vehicle file of ``vehicle``: :func:`railride.load_vehicle` reads it back equal.

    Parameters
    ----------
    vehicle : Vehicle
        The design (SI units; dampings written in N s/m, ``damping_ns_per_m``).
    header : sequence of str
        Comment lines put first.

    Returns
    -------
    str
        TOML text in the layout of ``examples/paper_vehicle.toml``.

    Examples
    --------
    >>> import tomllib
    >>> from railride import paper_vehicle
    >>> text = vehicle_toml(paper_vehicle())
    >>> tomllib.loads(text)["geometry"]
    {'wheelbase_m': 2.6, 'bogie_distance_m': 19.2}
    """
    return dumps(vehicle.to_dict(), header)
