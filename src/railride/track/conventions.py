"""PSD conventions of track spectra and conversions between them.

A PSD ``P(k)`` of the vertical profile is given for ``k >= 0`` in one of:

* wave-number unit ``"rad/m"`` (``Omega = 2 pi / wavelength``) or ``"cycle/m"``
  (``n = 1 / wavelength = Omega / (2 pi)``);
* sidedness

  - ``"one-sided"``: ``sigma^2 = int_0^inf P dk``;
  - ``"two-sided"``: a density over ``(-inf, inf)``, ``sigma^2 = 2 int_0^inf P dk``;
  - ``"fourier"``: two-sided in the ``1/(2 pi)`` Fourier convention, ``P(k)`` is the
    Fourier transform of the autocorrelation ``int R(x) exp(-i Omega x) dx`` at
    ``Omega = k`` (rad/m) or ``Omega = 2 pi k`` (cycle/m). Over rad/m
    ``sigma^2 = (1/pi) int_0^inf P dOmega``; over cycle/m it is the same as
    ``"two-sided"``;

* length unit of the profile ``"m"``, ``"cm"`` or ``"mm"`` (the PSD is in
  ``unit^2 / (wave-number unit)``).

railride's internal convention (:data:`INTERNAL`, see ``docs/conventions.md``) is
``Convention("rad/m", "fourier", "m")``: ``sigma^2 = (1/pi) int_0^inf S dOmega``; the
one-sided PSD over rad/m is ``S / pi``, over cycle/m it is ``2 S``.

Every convention has a *variance factor* ``c`` with ``sigma^2 = c int_0^inf P dk`` [m^2],
``k`` in its own unit. Converting keeps the variance of every band: with
``dOmega/dk = 1`` (rad/m) or ``2 pi`` (cycle/m),
``P_B = P_A * (c_A / (dOmega/dk)_A) / (c_B / (dOmega/dk)_B)``. Conversions are plain
multiplications by one factor, so a round trip is exact to rounding.

Examples
--------
>>> one_cycle = Convention("cycle/m", "one-sided", "m")
>>> float(from_internal(1.0, one_cycle))   # the one-sided PSD over cycle/m is 2 S
2.0
>>> float(to_internal(1.0, Convention("rad/m", "one-sided", "m")))  # S = pi * (S / pi)
3.141592653589793
"""

from __future__ import annotations

__all__ = [
    "INTERNAL",
    "LENGTH_UNITS",
    "SIDES",
    "WAVENUMBER_UNITS",
    "Convention",
    "convert_psd",
    "convert_wavenumber",
    "from_internal",
    "psd_factor",
    "to_internal",
    "wavelength_to_wavenumber",
]

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError

#: Wave-number units.
WAVENUMBER_UNITS = ("rad/m", "cycle/m")
#: Sidedness and normalisation names.
SIDES = ("one-sided", "two-sided", "fourier")
#: Length units of the profile and their size in metres.
LENGTH_UNITS = {"m": 1.0, "cm": 1.0e-2, "mm": 1.0e-3}

_DOMEGA_DK = {"rad/m": 1.0, "cycle/m": 2.0 * math.pi}


def _check(field: str, value: object, allowed: tuple[str, ...]) -> str:
    if not isinstance(value, str) or value not in allowed:
        raise InputError([(field, f"must be one of {', '.join(allowed)}; got {value!r}")])
    return value


@dataclass(frozen=True)
class Convention:
    """How a PSD of the vertical profile is stated.

    Parameters
    ----------
    wavenumber_unit : {"rad/m", "cycle/m"}
        Unit of the wave number ``k``.
    sides : {"one-sided", "two-sided", "fourier"}
        Sidedness and normalisation (module docstring).
    length_unit : {"m", "cm", "mm"}
        Unit of the profile; the PSD is in ``length_unit^2 / wavenumber_unit``.
    """

    wavenumber_unit: str = "rad/m"
    sides: str = "one-sided"
    length_unit: str = "m"

    def __post_init__(self) -> None:
        _check("wavenumber_unit", self.wavenumber_unit, WAVENUMBER_UNITS)
        _check("sides", self.sides, SIDES)
        _check("length_unit", self.length_unit, tuple(LENGTH_UNITS))

    @property
    def variance_factor(self) -> float:
        """``c`` with ``sigma^2 = c int_0^inf P dk`` [m^2], ``k`` in this unit."""
        if self.sides == "one-sided":
            sided = 1.0
        elif self.sides == "two-sided":
            sided = 2.0
        else:  # fourier: (1/2pi) int_-inf^inf P dOmega, dOmega = (dOmega/dk) dk
            sided = _DOMEGA_DK[self.wavenumber_unit] / math.pi
        return sided * LENGTH_UNITS[self.length_unit] ** 2

    @property
    def omega_weight(self) -> float:
        """``w`` with ``sigma^2 = w int_0^inf P dOmega``, ``Omega`` in rad/m [m^2 / unit^2]."""
        return self.variance_factor / _DOMEGA_DK[self.wavenumber_unit]

    def __str__(self) -> str:
        return f"{self.sides}, {self.length_unit}^2/({self.wavenumber_unit})"


#: railride's internal convention: rad/m, two-sided 1/(2 pi) Fourier, m^2.
INTERNAL = Convention("rad/m", "fourier", "m")


def psd_factor(source: Convention, target: Convention) -> float:
    """The factor ``f`` with ``P_target(k_target) = f * P_source(k_source)``.

    ``k_source`` and ``k_target`` are the same wave number in each convention's unit
    (:func:`convert_wavenumber`).

    Parameters
    ----------
    source : Convention
        The convention of ``P_source``.
    target : Convention
        The convention of ``P_target``.

    Returns
    -------
    float
        The factor ``f`` [-]: length units, wave-number unit and sides together.
    """
    return source.omega_weight / target.omega_weight


def convert_psd(psd: ArrayLike, source: Convention, target: Convention) -> NDArray[np.float64]:
    """A PSD array from convention ``source`` to ``target`` (same wave numbers).

    Parameters
    ----------
    psd : array_like
        PSD values in convention ``source``.
    source : Convention
        Their convention (wave-number unit, sides, length unit).
    target : Convention
        The convention wanted.

    Returns
    -------
    ndarray
        The PSD in convention ``target``, the shape of ``psd``.

    Examples
    --------
    >>> a = Convention("rad/m", "one-sided", "cm")
    >>> b = Convention("cycle/m", "two-sided", "mm")
    >>> round(float(convert_psd(1.0, a, b)), 9)   # 100 mm^2/cm^2, 2 pi per rad, 1/2 per side
    314.159265359
    """
    return np.asarray(psd, dtype=float) * psd_factor(source, target)


def to_internal(psd: ArrayLike, source: Convention) -> NDArray[np.float64]:
    """A PSD in convention ``source`` converted to railride's internal convention.

    Parameters
    ----------
    psd : array_like
        PSD values in convention ``source``.
    source : Convention
        Their convention.

    Returns
    -------
    ndarray
        The PSD in :data:`INTERNAL` [m^2/(rad/m)], the shape of ``psd``.
    """
    return convert_psd(psd, source, INTERNAL)


def from_internal(psd: ArrayLike, target: Convention) -> NDArray[np.float64]:
    """An internal PSD ``S`` converted to convention ``target``.

    Parameters
    ----------
    psd : array_like
        PSD values in :data:`INTERNAL` [m^2/(rad/m)].
    target : Convention
        The convention wanted.

    Returns
    -------
    ndarray
        The PSD in convention ``target``, the shape of ``psd``.
    """
    return convert_psd(psd, INTERNAL, target)


def convert_wavenumber(wavenumber: ArrayLike, source: str, target: str) -> NDArray[np.float64]:
    """Wave numbers from unit ``source`` to ``target`` (``Omega = 2 pi n``).

    Parameters
    ----------
    wavenumber : array_like
        Wave numbers in unit ``source``.
    source : {"rad/m", "cycle/m"}
        Their unit.
    target : {"rad/m", "cycle/m"}
        The unit wanted.

    Returns
    -------
    ndarray
        The wave numbers in unit ``target``, the shape of ``wavenumber``.

    Raises
    ------
    InputError
        For an unknown unit.

    Examples
    --------
    >>> float(convert_wavenumber(1.0, "cycle/m", "rad/m"))
    6.283185307179586
    """
    _check("source", source, WAVENUMBER_UNITS)
    _check("target", target, WAVENUMBER_UNITS)
    k = np.asarray(wavenumber, dtype=float)
    if source == target:
        return k
    return k * (_DOMEGA_DK[source] / _DOMEGA_DK[target])


def wavelength_to_wavenumber(wavelength: ArrayLike) -> NDArray[np.float64]:
    """``Omega = 2 pi / wavelength`` [rad/m] for wavelengths [m] (``inf`` gives 0).

    Parameters
    ----------
    wavelength : array_like
        Wavelengths [m], > 0; ``inf`` allowed.

    Returns
    -------
    ndarray
        Wave numbers [rad/m], the shape of ``wavelength``.
    """
    lam = np.asarray(wavelength, dtype=float)
    with np.errstate(divide="ignore"):
        return 2.0 * np.pi / lam
