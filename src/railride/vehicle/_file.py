"""The vehicle file: its TOML schema (pydantic models) and reader.

Kept apart from :mod:`railride.vehicle` so that building a :class:`~railride.vehicle.Vehicle`
in Python, or the paper's vehicle, does not load pydantic; the public entry points are
:func:`railride.vehicle.load_vehicle` and :func:`railride.vehicle.vehicle_from_mapping`.
The layout of the file is described in :mod:`railride.vehicle`.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any, ClassVar

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    ValidationInfo,
    field_validator,
    model_validator,
)

from ..errors import InputError
from . import (
    PLAUSIBLE_RANGES,
    Flexibility,
    RearBogie,
    Vehicle,
    _rigid_mount,
)

# -- the schema --------------------------------------------------------------------

_Finite = Field(allow_inf_nan=False)
_FiniteOptional = Field(default=None, allow_inf_nan=False)


class _Section(BaseModel):
    # strict: a number must be a TOML number (a quoted "30000" or a boolean is refused);
    # TOML integers are accepted where floats go
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)

    # file key -> key of PLAUSIBLE_RANGES; the ranges are checked after the types
    _ranges: ClassVar[dict[str, str]] = {}

    @field_validator("*", mode="after")
    @classmethod
    def _plausible(cls, value: Any, info: ValidationInfo) -> Any:
        key = cls._ranges.get(info.field_name or "")
        if key is not None and value is not None:
            msg = PLAUSIBLE_RANGES[key].problem(value)
            if msg is not None:
                raise ValueError(msg)
        return value


class _Flexibility(_Section):
    _ranges = {
        "first_bending_frequency_hz": "flexibility.first_bending_frequency",
        "damping_ratio": "flexibility.damping_ratio",
        "bending_modes": "flexibility.bending_modes",
    }
    first_bending_frequency_hz: float = _Finite
    damping_ratio: float = _Finite
    bending_modes: int = 1


class _BodyRear(_Section):
    _ranges = {"mass_kg": "bogie_mass", "radius_of_gyration_m": "bogie_radius_of_gyration"}
    mass_kg: float | None = _FiniteOptional
    radius_of_gyration_m: float | None = _FiniteOptional


class _CarBody(_Section):
    _ranges = {
        "mass_kg": "carbody_mass",
        "radius_of_gyration_m": "carbody_radius_of_gyration",
        "length_m": "carbody_length",
    }
    mass_kg: float = _Finite
    radius_of_gyration_m: float = _Finite
    length_m: float | None = _FiniteOptional
    flexibility: _Flexibility | None = None

    @model_validator(mode="after")
    def _length_for_flexibility(self) -> _CarBody:
        if self.flexibility is not None and self.length_m is None:
            raise ValueError("length_m is needed with [carbody.flexibility]")
        return self


class _Bogie(_Section):
    _ranges = _BodyRear._ranges
    mass_kg: float = _Finite
    radius_of_gyration_m: float = _Finite
    rear: _BodyRear | None = None


class _Geometry(_Section):
    _ranges = {"wheelbase_m": "wheelbase", "bogie_distance_m": "bogie_distance"}
    wheelbase_m: float = _Finite
    bogie_distance_m: float = _Finite

    @model_validator(mode="after")
    def _wheelbase_shorter(self) -> _Geometry:
        if self.wheelbase_m >= self.bogie_distance_m:
            raise ValueError(
                f"wheelbase_m ({self.wheelbase_m!r}) must be shorter than "
                f"bogie_distance_m ({self.bogie_distance_m!r})"
            )
        return self


class _SuspensionRear(_Section):
    # a damping in N s/m is checked through its ratio, against the masses (Vehicle)
    _ranges = {
        "stiffness_n_per_m": "primary_stiffness",
        "damping_ratio": "primary_damping_ratio",
        "series_stiffness_n_per_m": "primary_series_stiffness",
    }
    stiffness_n_per_m: float | None = _FiniteOptional
    damping_ratio: float | None = _FiniteOptional
    damping_ns_per_m: float | None = Field(default=None, ge=0, allow_inf_nan=False)
    series_stiffness_n_per_m: float | None = _FiniteOptional

    @model_validator(mode="after")
    def _at_most_one_damping(self) -> _SuspensionRear:
        if self.damping_ratio is not None and self.damping_ns_per_m is not None:
            raise ValueError("give at most one of damping_ratio and damping_ns_per_m")
        return self


class _Suspension(_Section):
    # the primary's ranges; the secondary's are the same (asserted below)
    _ranges = _SuspensionRear._ranges
    stiffness_n_per_m: float = _Finite
    damping_ratio: float | None = _FiniteOptional
    damping_ns_per_m: float | None = Field(default=None, ge=0, allow_inf_nan=False)
    series_stiffness_n_per_m: float | None = _FiniteOptional
    rear: _SuspensionRear | None = None

    @model_validator(mode="after")
    def _one_damping(self) -> _Suspension:
        if (self.damping_ratio is None) == (self.damping_ns_per_m is None):
            raise ValueError("give exactly one of damping_ratio and damping_ns_per_m")
        return self


assert all(
    PLAUSIBLE_RANGES[key] == PLAUSIBLE_RANGES[key.replace("primary", "secondary")]
    for key in _Suspension._ranges.values()
)

_Gain = Field(default=None, ge=0, allow_inf_nan=False)


class _SecondaryRear(_SuspensionRear):
    # the gains in N s/m are checked through their ratios, like a damping (Vehicle)
    skyhook_ns_per_m: float | None = _Gain
    groundhook_ns_per_m: float | None = _Gain


class _SecondarySuspension(_Suspension):
    skyhook_ns_per_m: float | None = _Gain
    groundhook_ns_per_m: float | None = _Gain
    rear: _SecondaryRear | None = None


class _VehicleFile(_Section):
    name: str = "vehicle"
    carbody: _CarBody
    bogie: _Bogie
    geometry: _Geometry
    primary: _Suspension
    secondary: _SecondarySuspension

    @model_validator(mode="after")
    def _body_longer_than_bogie_distance(self) -> _VehicleFile:
        length = self.carbody.length_m
        if length is not None and length <= self.geometry.bogie_distance_m:
            raise ValueError(
                f"carbody.length_m ({length!r}) must exceed geometry.bogie_distance_m "
                f"({self.geometry.bogie_distance_m!r})"
            )
        return self


def _format_pydantic(err: ValidationError) -> list[tuple[str, str]]:
    problems = []
    for e in err.errors():
        loc = ".".join(str(p) for p in e["loc"]) or "(file)"
        msg = e["msg"]
        if msg.startswith("Value error, "):
            msg = msg[len("Value error, ") :]
        if e["type"] == "extra_forbidden":
            msg = "unknown key"
        if "input" in e and e["type"] not in ("missing",) and not isinstance(e["input"], dict):
            got = repr(e["input"])
            if len(got) > _MAX_REPR:
                got = got[: _MAX_REPR - 1] + "…"
            msg = f"{msg} (got {got})"
        problems.append((loc, msg))
    return problems


_MAX_REPR = 80  # characters of a refused value shown in a message
_MAX_DEPTH = 8  # nesting of tables and arrays (a vehicle file has 3)
_MAX_BYTES = 1_000_000  # a vehicle file is about 1 kB

# Vehicle field -> dotted path in the file, to report the checks of Vehicle
_FILE_PATHS = {
    "carbody_mass": "carbody.mass_kg",
    "carbody_radius_of_gyration": "carbody.radius_of_gyration_m",
    "carbody_length": "carbody.length_m",
    "bogie_mass": "bogie.mass_kg",
    "bogie_radius_of_gyration": "bogie.radius_of_gyration_m",
    "wheelbase": "geometry.wheelbase_m",
    "bogie_distance": "geometry.bogie_distance_m",
    "rear.bogie_mass": "bogie.rear.mass_kg",
    "rear.bogie_radius_of_gyration": "bogie.rear.radius_of_gyration_m",
}
for _rear in ("", "rear."):
    for _gain in ("skyhook", "groundhook"):
        _FILE_PATHS[f"{_rear}secondary_{_gain}"] = f"secondary.{_rear}{_gain}_ns_per_m"
for _stage in ("primary", "secondary"):
    for _rear in ("", "rear."):
        _FILE_PATHS[f"{_rear}{_stage}_stiffness"] = f"{_stage}.{_rear}stiffness_n_per_m"
        _FILE_PATHS[f"{_rear}{_stage}_series_stiffness"] = (
            f"{_stage}.{_rear}series_stiffness_n_per_m"
        )


def _depth(data: Any) -> int:
    """Nesting depth of tables and arrays, counted up to ``_MAX_DEPTH + 1`` (no recursion)."""
    deepest, stack = 0, [(data, 1)]
    while stack and deepest <= _MAX_DEPTH:
        obj, level = stack.pop()
        if isinstance(obj, dict):
            children = list(obj.values())
        elif isinstance(obj, list):
            children = obj
        else:
            continue
        deepest = max(deepest, level)
        stack.extend((child, level + 1) for child in children)
    return deepest


def vehicle_from_mapping(data: dict[str, Any], source: str | None = None) -> Vehicle:
    """Build a :class:`Vehicle` from a mapping laid out like the vehicle file.

    Every bad value is reported at once in one :class:`~railride.errors.InputError`,
    each with its dotted path (``carbody.mass_kg``), the value and, for a value outside
    its plausible range (:data:`PLAUSIBLE_RANGES`), the range. A series stiffness above
    its range is taken as a rigid damper mounting, with a
    :class:`~railride.errors.RailrideWarning`.
    """
    if _depth(data) > _MAX_DEPTH:
        raise InputError(
            [("(file)", f"tables or arrays nested deeper than {_MAX_DEPTH} levels "
                        "(a vehicle file has 3)")],
            source=source,
        )
    try:
        doc = _VehicleFile.model_validate(data)
    except ValidationError as err:
        raise InputError(_format_pydantic(err), source=source) from None
    try:
        return _vehicle_from_document(doc, source)
    except InputError as err:
        raise InputError(
            [(_file_path(doc, f), m) for f, m in err.problems], source=source
        ) from None


def _file_path(doc: _VehicleFile, name: str) -> str:
    """The dotted path in the file of a field (or ``rear.`` field) of :class:`Vehicle`."""
    if name.endswith("_damping"):
        rear = name.startswith("rear.")
        stage = name.removeprefix("rear.").removesuffix("_damping")
        section = getattr(doc, stage)
        if rear and section.rear is not None and (
            section.rear.damping_ratio is not None or section.rear.damping_ns_per_m is not None
        ):
            section, stage = section.rear, f"{stage}.rear"
        key = "damping_ratio" if section.damping_ratio is not None else "damping_ns_per_m"
        return f"{stage}.{key}"
    return _FILE_PATHS.get(name, name)


def _vehicle_from_document(doc: _VehicleFile, source: str | None) -> Vehicle:
    """The :class:`Vehicle` of a validated file."""
    where = f"{source}: " if source else ""

    def series(stage: str, rear: str, value: float | None) -> float | None:
        path = f"{where}{stage}.{rear}series_stiffness_n_per_m"
        return _rigid_mount(path, value, f"{stage}_series_stiffness")

    def damping(stiffness: float, ratio: float | None, value: float | None,
                mass: float) -> float | None:
        if value is not None:
            return value
        if ratio is None:
            return None
        return ratio * math.sqrt(stiffness * mass)

    c, b, p, q = doc.carbody, doc.bogie, doc.primary, doc.secondary
    c1 = damping(p.stiffness_n_per_m, p.damping_ratio, p.damping_ns_per_m, b.mass_kg)
    c2 = damping(q.stiffness_n_per_m, q.damping_ratio, q.damping_ns_per_m, c.mass_kg)
    assert c1 is not None and c2 is not None
    rear = None
    if b.rear is not None or p.rear is not None or q.rear is not None:
        br = b.rear or _BodyRear()
        pr = p.rear or _SuspensionRear()
        qr = q.rear or _SecondaryRear()
        m_r = br.mass_kg if br.mass_kg is not None else b.mass_kg
        k1_r = pr.stiffness_n_per_m if pr.stiffness_n_per_m is not None else p.stiffness_n_per_m
        k2_r = qr.stiffness_n_per_m if qr.stiffness_n_per_m is not None else q.stiffness_n_per_m
        # a rear damping given as a ratio, or a front ratio applied to changed rear
        # parameters, is converted with the rear bogie's own stiffness and mass
        c1_r = damping(k1_r, pr.damping_ratio, pr.damping_ns_per_m, m_r)
        if c1_r is None and p.damping_ratio is not None and (
            br.mass_kg is not None or pr.stiffness_n_per_m is not None
        ):
            c1_r = damping(k1_r, p.damping_ratio, None, m_r)
        c2_r = damping(k2_r, qr.damping_ratio, qr.damping_ns_per_m, c.mass_kg)
        if c2_r is None and q.damping_ratio is not None and qr.stiffness_n_per_m is not None:
            c2_r = damping(k2_r, q.damping_ratio, None, c.mass_kg)
        rear = RearBogie(
            bogie_mass=br.mass_kg,
            bogie_radius_of_gyration=br.radius_of_gyration_m,
            primary_stiffness=pr.stiffness_n_per_m,
            primary_damping=c1_r,
            primary_series_stiffness=series("primary", "rear.", pr.series_stiffness_n_per_m),
            secondary_stiffness=qr.stiffness_n_per_m,
            secondary_damping=c2_r,
            secondary_series_stiffness=series("secondary", "rear.",
                                              qr.series_stiffness_n_per_m),
            secondary_skyhook=qr.skyhook_ns_per_m,
            secondary_groundhook=qr.groundhook_ns_per_m,
        )
    flex = None
    if c.flexibility is not None:
        flex = Flexibility(
            first_bending_frequency=c.flexibility.first_bending_frequency_hz,
            damping_ratio=c.flexibility.damping_ratio,
            bending_modes=c.flexibility.bending_modes,
        )
    return Vehicle(
        name=doc.name,
        carbody_mass=c.mass_kg,
        carbody_radius_of_gyration=c.radius_of_gyration_m,
        bogie_mass=b.mass_kg,
        bogie_radius_of_gyration=b.radius_of_gyration_m,
        wheelbase=doc.geometry.wheelbase_m,
        bogie_distance=doc.geometry.bogie_distance_m,
        primary_stiffness=p.stiffness_n_per_m,
        primary_damping=c1,
        secondary_stiffness=q.stiffness_n_per_m,
        secondary_damping=c2,
        carbody_length=c.length_m,
        flexibility=flex,
        rear=rear,
        primary_series_stiffness=series("primary", "", p.series_stiffness_n_per_m),
        secondary_series_stiffness=series("secondary", "", q.series_stiffness_n_per_m),
        secondary_skyhook=q.skyhook_ns_per_m or 0.0,
        secondary_groundhook=q.groundhook_ns_per_m or 0.0,
    )


def load_vehicle(path: str | Path) -> Vehicle:
    """Read and validate a vehicle TOML file.

    Parameters
    ----------
    path : str or Path
        The file.

    Raises
    ------
    InputError
        If the file is missing, is larger than 1 MB, is not TOML, is nested deeper than
        8 levels, or any value is bad or outside its plausible range (all reported at
        once).
    """
    p = Path(path)
    try:
        with p.open("rb") as fh:
            raw = fh.read(_MAX_BYTES + 1)
        if len(raw) > _MAX_BYTES:
            raise InputError(
                [("vehicle", f"larger than {_MAX_BYTES // 1_000_000} MB, not a vehicle file: "
                             f"{str(p)!r}")]
            )
        text = raw.decode("utf-8")
    except FileNotFoundError:
        raise InputError([("vehicle", f"file not found: {str(p)!r}")]) from None
    except IsADirectoryError:
        raise InputError([("vehicle", f"is a directory, not a file: {str(p)!r}")]) from None
    except UnicodeDecodeError:
        raise InputError([("vehicle", f"not a UTF-8 text file: {str(p)!r}")]) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise InputError([("(file)", f"broken TOML: {err}")], source=str(p)) from None
    except RecursionError:
        raise InputError(
            [("(file)", f"tables or arrays nested too deeply to read (a vehicle file has "
                        f"3 levels, at most {_MAX_DEPTH} are accepted)")],
            source=str(p),
        ) from None
    return vehicle_from_mapping(data, source=str(p))


