"""The track irregularity spectrum interface and railride's internal convention.

Internal convention (that of [1]_ eqs. (16)-(18)):

* wave number ``Omega`` in rad/m (``Omega = 2 pi / wavelength``);
* ``S(Omega)`` is the *two-sided* PSD of the vertical profile in the ``1/(2 pi)``
  Fourier convention, given for ``Omega >= 0`` so that the variance is
  ``sigma^2 = (1/pi) int_0^inf S(Omega) dOmega`` [m^2]. The one-sided PSD over rad/m is
  ``S / pi``; over cycle/m it is ``2 S``.
* In time at speed ``V``: ``omega = V Omega`` and ``G(omega) = S(omega / V) / V``
  [m^2 / (rad/s)], with ``sigma^2 = (1/pi) int_0^inf G(omega) domega`` (eq. 17).

References
----------
.. [1] M. Dumitriu, "Vertical suspension damping optimization on the running behaviour
   criterion of the railway vehicle", eqs. (16)-(18).
"""

from __future__ import annotations

__all__ = ["NativeSpectrum", "TrackSpectrum", "check_band", "lorentz_integral"]

import math
from abc import ABC, abstractmethod

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError
from .conventions import (
    INTERNAL,
    Convention,
    convert_wavenumber,
    from_internal,
    to_internal,
)


class TrackSpectrum(ABC):
    """A vertical track irregularity spectrum in the internal convention."""

    #: Registry name.
    name: str = ""
    #: The convention its source states it in (:mod:`railride.track.conventions`).
    native_convention: Convention = INTERNAL
    #: Wavelengths [m] its source states it for, ``(shortest, longest)``.
    valid_wavelength_range: tuple[float, float] = (0.0, math.inf)

    @abstractmethod
    def psd(self, wavenumber: ArrayLike) -> NDArray[np.float64]:
        """``S(Omega)`` [m^2 / (rad/m)] at wave number ``Omega`` [rad/m] (>= 0).

        Parameters
        ----------
        wavenumber : array_like
            Wave numbers ``Omega`` [rad/m], >= 0.

        Returns
        -------
        ndarray
            The PSD in the internal convention [m^2/(rad/m)], two-sided, ``sigma^2 =
            (1/pi) int S dOmega``, the shape of ``wavenumber``.
        """

    @property
    def valid_wavenumber_range(self) -> tuple[float, float]:
        """``valid_wavelength_range`` as wave numbers ``(Omega_min, Omega_max)`` [rad/m]."""
        lam_min, lam_max = self.valid_wavelength_range
        lo = 0.0 if math.isinf(lam_max) else 2 * math.pi / lam_max
        hi = math.inf if lam_min == 0 else 2 * math.pi / lam_min
        return (lo, hi)

    def native_psd(self, wavenumber: ArrayLike) -> NDArray[np.float64]:
        """The PSD in :attr:`native_convention` at wave numbers in its native unit.

        Parameters
        ----------
        wavenumber : array_like
            Wave numbers in the unit of :attr:`native_convention` (rad/m or cycle/m).

        Returns
        -------
        ndarray
            The PSD in the native convention (its sides and length unit), the shape of
            ``wavenumber``.
        """
        conv = self.native_convention
        omega = convert_wavenumber(wavenumber, conv.wavenumber_unit, "rad/m")
        return from_internal(self.psd(omega), conv)

    def psd_angular_frequency(self, omega: ArrayLike, speed: float) -> NDArray[np.float64]:
        """``G(omega) = S(omega / V) / V`` [m^2 / (rad/s)], eq. (17) of [1]_.

        Parameters
        ----------
        omega : array_like
            Angular frequency [rad/s].
        speed : float
            Speed [m/s].

        Returns
        -------
        ndarray
            ``G(omega)`` [m^2/(rad/s)], two-sided, the shape of ``omega``.
        """
        w = np.asarray(omega, dtype=float)
        return self.psd(w / speed) / speed

    def variance(self, wavenumber_min: float = 0.0, wavenumber_max: float = math.inf) -> float:
        """``(1/pi) int S dOmega`` over ``[wavenumber_min, wavenumber_max]`` [m^2].

        The default integrates numerically; spectra with a closed form override it.

        Parameters
        ----------
        wavenumber_min : float
            Lower end of the band [rad/m], >= 0.
        wavenumber_max : float
            Upper end of the band [rad/m], ``inf`` for no limit.

        Returns
        -------
        float
            The variance of the profile over the band [m^2].
        """
        import scipy.integrate

        val, _ = scipy.integrate.quad(
            lambda o: float(self.psd(np.array([o]))[0]), wavenumber_min, wavenumber_max,
            limit=500, epsabs=0.0, epsrel=1e-10,
        )
        return val / math.pi

    def rms(self, wavenumber_min: float = 0.0, wavenumber_max: float = math.inf) -> float:
        """RMS of the profile over a wave-number band [m].

        Parameters
        ----------
        wavenumber_min : float
            Lower end of the band [rad/m], >= 0.
        wavenumber_max : float
            Upper end of the band [rad/m], ``inf`` for no limit.

        Returns
        -------
        float
            ``sqrt(variance)`` [m].
        """
        return math.sqrt(self.variance(wavenumber_min, wavenumber_max))

    def describe(self) -> dict[str, float | str]:
        """Name and parameters, for result files.

        Returns
        -------
        dict
            ``name`` and the spectrum's parameters (numbers in SI units, or in the units
            of its source where the key says so), as text or numbers.
        """
        return {"name": self.name}


class NativeSpectrum(TrackSpectrum):
    """A spectrum defined by a formula in its source's own convention.

    Subclasses implement :meth:`native_psd` (the published formula, in
    :attr:`native_convention`); :meth:`psd` converts it to the internal convention.
    """

    @abstractmethod
    def native_psd(self, wavenumber: ArrayLike) -> NDArray[np.float64]:
        """The published PSD at wave numbers in the native unit.

        Parameters
        ----------
        wavenumber : array_like
            Wave numbers in the unit of :attr:`native_convention`.

        Returns
        -------
        ndarray
            The PSD as its source states it, the shape of ``wavenumber``.
        """

    def psd(self, wavenumber: ArrayLike) -> NDArray[np.float64]:
        """``S(Omega)`` [m^2 / (rad/m)] from :meth:`native_psd`, in the internal convention.

        Parameters
        ----------
        wavenumber : array_like
            Wave numbers ``Omega`` [rad/m], >= 0.

        Returns
        -------
        ndarray
            The PSD in the internal convention [m^2/(rad/m)], two-sided, ``sigma^2 =
            (1/pi) int S dOmega``, the shape of ``wavenumber``.
        """
        conv = self.native_convention
        k = convert_wavenumber(wavenumber, "rad/m", conv.wavenumber_unit)
        return to_internal(self.native_psd(k), conv)

    def _describe(self, **parameters: float | str) -> dict[str, float | str]:
        lam_min, lam_max = self.valid_wavelength_range
        return {
            "name": self.name,
            **parameters,
            "convention": str(self.native_convention),
            "wavelength_min": lam_min,
            "wavelength_max": lam_max,
        }


def lorentz_integral(lower: float, upper: float, c: float) -> float:
    """``int_lower^upper dx / (x^2 + c^2)`` for ``0 <= lower <= upper <= inf``, ``c > 0``.

    Evaluated as one ``atan2`` so that narrow bands keep their relative accuracy.

    Parameters
    ----------
    lower : float
        Lower limit, >= 0 (a wave number [rad/m] where used).
    upper : float
        Upper limit, >= ``lower``; ``inf`` allowed.
    c : float
        The constant, > 0, in the unit of ``x``.

    Returns
    -------
    float
        The integral, in the inverse unit of ``x``.
    """
    if math.isinf(upper):
        return math.atan2(c, lower) / c
    return math.atan2((upper - lower) * c, c * c + lower * upper) / c


def check_band(wavenumber_min: float, wavenumber_max: float) -> tuple[float, float]:
    """``(float(min), float(max))`` of a wave-number band, or :class:`InputError`.

    The band must satisfy ``0 <= wavenumber_min <= wavenumber_max <= inf`` (no NaN).

    Parameters
    ----------
    wavenumber_min : float
        Lower end [rad/m], finite and >= 0.
    wavenumber_max : float
        Upper end [rad/m], >= ``wavenumber_min``; ``inf`` allowed.

    Returns
    -------
    tuple of float
        ``(wavenumber_min, wavenumber_max)`` [rad/m] as floats.

    Raises
    ------
    InputError
        If the band is not as above.
    """
    lo, hi = float(wavenumber_min), float(wavenumber_max)
    if math.isnan(lo) or lo < 0 or math.isinf(lo):
        raise InputError([("wavenumber_min", f"must be finite and >= 0, got {wavenumber_min!r}")])
    if math.isnan(hi) or hi < lo:
        raise InputError(
            [("wavenumber_max", f"must be >= wavenumber_min ({lo:g}), got {wavenumber_max!r}")]
        )
    return lo, hi
