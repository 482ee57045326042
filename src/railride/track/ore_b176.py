"""ORE B176 / ERRI B176 vertical track irregularity spectra, low and high level.

Formula (vertical level, one-sided over rad/m, [m^2/(rad/m)])::

    S_v(Omega) = A_v Omega_c^2 / ((Omega^2 + Omega_r^2) (Omega^2 + Omega_c^2))

with ``Omega_c = 0.8246 rad/m``, ``Omega_r = 0.0206 rad/m`` and ``A_v = 4.032e-7 m rad``
(low level) or ``1.080e-6 m rad`` (high level).

Native convention: wave number in rad/m, **one-sided** (``sigma^2 = int_0^inf S_v dOmega``),
m^2. In railride's convention ``S = pi S_v``, so that ``sigma^2 = (1/pi) int S dOmega``.

Sources and checks
------------------
* The constants are those of ORE B176 [1]_ as reported by [2]_ and [3]_, and by the
  Chinese literature, which calls the same numbers the "German high-speed low/high
  interference" spectra (:mod:`railride.track.german`).
* Sidedness: GENSYS [2]_ tabulates "ORE B176 high level" in m^2/(1/m), one-sided over
  cycle/m (its white-noise example ``1e-6 m^2/(1/m)`` over ``0..1`` cycle/m is "1 mm").
  Its vertical values (8.2268e-3 at 314.16 m, 4.0897e-4 at 50 m, 1.0863e-5 at 10 m,
  1.2931e-6 at 5 m, 2.9605e-17 at 0.01 m) are ``2 pi S_v(2 pi n)`` with
  ``A_v = 1.080e-6`` to five digits, i.e. the formula is one-sided over rad/m. Its
  lateral values give ``A_a = 6.125e-7``, the "German high interference" alignment
  coefficient. Profile generators built on this formula use amplitudes
  ``sqrt(2 S_v dOmega)``, also one-sided.
* Valid wavelengths: the sources differ. GENSYS tabulates 0.01 m to 314.16 m (flat below
  ``Omega = 0.02 rad/m``); TTB-2D [3]_ applies the same formula (after Guo et al.
  [4]_) from 3 m to 150 m. railride states 3 m to 150 m, which is also the span of the
  EN 13848-1 wavebands D1-D3 for the longitudinal level. ``psd`` is defined at every
  wave number; the range is information for choosing a band.

Examples
--------
>>> track = OreB176LowSpectrum()
>>> lo, hi = track.valid_wavenumber_range
>>> round(track.rms(lo, hi) * 1e3, 3)      # mm over 3 m to 150 m
2.863

References
----------
.. [1] ORE B176, "Bogies with steered or steering wheelsets", Report No. 1,
   Specifications and preliminary studies, Vol. 2, Utrecht, 1989 (ERRI B176/DT 290).
.. [2] GENSYS reference manual, program TRC_IPSD, example "ORE B176 high level"
   (gensys.se/doc_html/trc_ipsd.html); program TRC_PSDPL draws the "ERRI B 176/DT 290"
   high and low levels.
.. [3] D. Cantero, TTB-2D train-track-bridge tool, ``A04_Options.m`` ("German spectra
   for high-speed", ``Omega_c = 0.8246``, ``Omega_r = 0.0206``, ``A_v = 4.032e-7``),
   SoftwareX 20 (2022) 101253.
.. [4] W.W. Guo, H. Xia, G. De Roeck, K. Liu, "Integral model for train-track-bridge
   interaction on the Sesia viaduct", Computers & Structures 112-113 (2012) 205-216.
"""

from __future__ import annotations

__all__ = [
    "A_HIGH",
    "A_LOW",
    "OMEGA_C",
    "OMEGA_R",
    "OreB176HighSpectrum",
    "OreB176LowSpectrum",
    "OreB176Spectrum",
    "roll_off_integral",
    "roll_off_psd",
]

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError
from .base import NativeSpectrum, check_band, lorentz_integral
from .conventions import Convention

#: Cut-off wave number ``Omega_c`` [rad/m].
OMEGA_C = 0.8246
#: Roll-off wave number ``Omega_r`` [rad/m].
OMEGA_R = 0.0206
#: ``A_v`` of the low level [m rad].
A_LOW = 4.032e-7
#: ``A_v`` of the high level [m rad].
A_HIGH = 1.080e-6

_LEVELS = {"low": A_LOW, "high": A_HIGH}


def roll_off_psd(
    omega: ArrayLike, a: float, omega_c: float = OMEGA_C, omega_r: float = OMEGA_R
) -> NDArray[np.float64]:
    """``A Omega_c^2 / ((Omega^2 + Omega_r^2)(Omega^2 + Omega_c^2))`` [m^2/(rad/m)].

    Parameters
    ----------
    omega : array_like
        Wave numbers ``Omega`` [rad/m].
    a : float
        ``A`` [m rad] (``A_v`` of the level).
    omega_c : float
        ``Omega_c`` [rad/m].
    omega_r : float
        ``Omega_r`` [rad/m].

    Returns
    -------
    ndarray
        The one-sided PSD [m^2/(rad/m)], the shape of ``omega``.
    """
    o2 = np.asarray(omega, dtype=float) ** 2
    return a * omega_c**2 / ((o2 + omega_r**2) * (o2 + omega_c**2))


def roll_off_integral(
    lower: float, upper: float, a: float, omega_c: float = OMEGA_C, omega_r: float = OMEGA_R
) -> float:
    """``int_lower^upper`` of :func:`roll_off_psd` dOmega, closed form [m^2].

    By partial fractions, ``A Omega_c^2 / (Omega_c^2 - Omega_r^2)`` times
    ``int dOmega / (Omega^2 + Omega_r^2) - int dOmega / (Omega^2 + Omega_c^2)``.

    Parameters
    ----------
    lower : float
        Lower wave number [rad/m], >= 0.
    upper : float
        Upper wave number [rad/m], >= ``lower``; ``inf`` allowed.
    a : float
        ``A`` [m rad].
    omega_c : float
        ``Omega_c`` [rad/m].
    omega_r : float
        ``Omega_r`` [rad/m], different from ``omega_c``.

    Returns
    -------
    float
        The integral [m^2]: the variance over the band of the one-sided PSD.
    """
    scale = a * omega_c**2 / (omega_c**2 - omega_r**2)
    return scale * (
        lorentz_integral(lower, upper, omega_r) - lorentz_integral(lower, upper, omega_c)
    )


class OreB176Spectrum(NativeSpectrum):
    """ORE B176 vertical level spectrum (module docstring for formula and sources).

    Parameters
    ----------
    level : {"low", "high"}
        ``A_v = 4.032e-7`` (low) or ``1.080e-6`` (high) [m rad].
    """

    name = "ore-b176"
    native_convention = Convention("rad/m", "one-sided", "m")
    valid_wavelength_range = (3.0, 150.0)

    def __init__(self, level: str = "low"):
        if level not in _LEVELS:
            raise InputError([("level", f"must be 'low' or 'high', got {level!r}")])
        self.level = level
        self.a = _LEVELS[level]
        self.omega_c = OMEGA_C
        self.omega_r = OMEGA_R

    def native_psd(self, wavenumber: ArrayLike) -> NDArray[np.float64]:
        """``S_v(Omega)`` [m^2/(rad/m)], one-sided, ``Omega`` [rad/m].

        Parameters
        ----------
        wavenumber : array_like
            Wave numbers in the native unit [rad/m].

        Returns
        -------
        ndarray
            The PSD [m^2/(rad/m)], one-sided, as the source states it.
        """
        return roll_off_psd(wavenumber, self.a, self.omega_c, self.omega_r)

    def variance(self, wavenumber_min: float = 0.0, wavenumber_max: float = math.inf) -> float:
        """Closed form ``int S_v dOmega`` over the band [m^2] (:func:`roll_off_integral`).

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
        lo, hi = check_band(wavenumber_min, wavenumber_max)
        return roll_off_integral(lo, hi, self.a, self.omega_c, self.omega_r)

    def describe(self) -> dict[str, float | str]:
        """Name and parameters, for result files.

        Returns
        -------
        dict
            ``name``, ``level``, ``A`` [m rad], ``Omega_c`` and ``Omega_r`` [rad/m], the
            native convention and the stated wavelength range [m].
        """
        return self._describe(
            level=self.level, A=self.a, Omega_c=self.omega_c, Omega_r=self.omega_r
        )


class OreB176LowSpectrum(OreB176Spectrum):
    """ORE B176 low level, ``A_v = 4.032e-7 m rad`` (:class:`OreB176Spectrum`)."""

    name = "ore-b176-low"

    def __init__(self) -> None:
        super().__init__("low")


class OreB176HighSpectrum(OreB176Spectrum):
    """ORE B176 high level, ``A_v = 1.080e-6 m rad`` (:class:`OreB176Spectrum`)."""

    name = "ore-b176-high"

    def __init__(self) -> None:
        super().__init__("high")
