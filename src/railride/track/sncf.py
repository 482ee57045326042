"""SNCF vertical track irregularity spectrum, good and poor track.

Formula (one-sided over cycle/m, [m^2/(cycle/m)])::

    G(n) = A / (1 + n / n_0)^3

with ``n_0 = 0.0489 cycle/m`` and ``A = 0.509 * 308e-6 m^3`` (good track) or
``1.790 * 308e-6 m^3`` (poor track). Native convention: wave number in cycle/m,
one-sided (``sigma^2 = int_0^inf G dn``), m^2. In railride's convention
``S(Omega) = G(Omega / (2 pi)) / 2``.

This is the reference paper's form: ``S = A' / (B + Omega)^3`` with ``B = 2 pi n_0``
(0.307 rad/m) and ``A' = (A / 2) B^3``; the good track is ``A' = 2.27e-6``, close to the
paper's ``A = 2.004e-6``, ``B = 0.36`` (:class:`~railride.track.dumitriu.DumitriuSpectrum`).
The variance has the closed form ``(A n_0 / 2) [(1 + n_1/n_0)^-2 - (1 + n_2/n_0)^-2]``.

Sources and disagreements
-------------------------
* Form and constants: TTB-2D [1]_, after Berawi [2]_ (``A / (1 + n/n0)^3``,
  ``n0 = 0.0489 [1/m]``, ``A = 0.509 * 308e-6`` good, ``1.790 * 308e-6`` poor, 2 m to
  40 m). The form ``A / (1 + (n/n0)^3)`` (cube of the ratio only) was not found in any
  source checked and is not used. **Only this one source could be checked**; the
  original SNCF publication was not available.
* Sidedness: TTB-2D halves the PSD to build its two-sided FFT spectrum, i.e. it reads
  ``G`` as one-sided over cycle/m; railride does the same. The resulting RMS of the good
  track over all wave numbers, ``sqrt(A n0 / 2) = 1.96 mm``, is of the order of the
  reference paper's 1.57 mm; a two-sided reading would give 2.77 mm.
* Valid wavelengths: 2 m to 40 m (TTB-2D).

Examples
--------
>>> round(SncfSpectrum("good").rms() * 1e3, 3)    # mm, all wave numbers
1.958

References
----------
.. [1] D. Cantero, TTB-2D train-track-bridge tool, ``A04_Options.m`` ("SNCF") and
   ``B19_GenerateProfile.m`` (one-sided PSD over cycle/m), SoftwareX 20 (2022) 101253.
.. [2] A.R.B. Berawi, "Improving railway track maintenance using power spectral density
   (PSD)", PhD thesis, University of Porto, 2013.
"""

from __future__ import annotations

__all__ = ["A_GOOD", "A_POOR", "N0", "SncfSpectrum"]

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError
from .base import NativeSpectrum, check_band
from .conventions import Convention

#: ``n_0`` [cycle/m].
N0 = 0.0489
#: ``A`` of good track [m^2/(cycle/m)].
A_GOOD = 0.509 * 308e-6
#: ``A`` of poor track [m^2/(cycle/m)].
A_POOR = 1.790 * 308e-6

_QUALITY = {"good": A_GOOD, "poor": A_POOR}


class SncfSpectrum(NativeSpectrum):
    """SNCF vertical spectrum (module docstring).

    Parameters
    ----------
    quality : {"good", "poor"}
        Track quality: ``A = 0.509 * 308e-6`` (good) or ``1.790 * 308e-6`` (poor) [m^3].
    """

    name = "sncf"
    native_convention = Convention("cycle/m", "one-sided", "m")
    valid_wavelength_range = (2.0, 40.0)

    def __init__(self, quality: str = "good"):
        if quality not in _QUALITY:
            raise InputError([("quality", f"must be 'good' or 'poor', got {quality!r}")])
        self.quality = quality
        self.a = _QUALITY[quality]
        self.n0 = N0

    def native_psd(self, wavenumber: ArrayLike) -> NDArray[np.float64]:
        """``G(n)`` [m^2/(cycle/m)], one-sided, ``n`` [cycle/m].

        Parameters
        ----------
        wavenumber : array_like
            Wave numbers in the native unit [cycle/m].

        Returns
        -------
        ndarray
            The PSD [m^2/(cycle/m)], one-sided, as the source states it.
        """
        n = np.asarray(wavenumber, dtype=float)
        return self.a / (1.0 + n / self.n0) ** 3

    def variance(self, wavenumber_min: float = 0.0, wavenumber_max: float = math.inf) -> float:
        """Closed form ``int G dn`` over the band (given in rad/m) [m^2].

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
        omega0 = 2 * math.pi * self.n0
        x_lo = 1.0 + lo / omega0
        if math.isinf(hi):
            bracket = x_lo**-2
        else:  # x_lo^-2 - x_hi^-2 written without cancellation for narrow bands
            d = (hi - lo) / omega0
            bracket = d * (2 * x_lo + d) / (x_lo**2 * (x_lo + d) ** 2)
        return self.a * self.n0 / 2.0 * bracket

    def describe(self) -> dict[str, float | str]:
        """Name and parameters, for result files.

        Returns
        -------
        dict
            ``name``, ``quality``, ``A`` [m^3], ``n0`` [cycle/m], the native
            convention and the stated wavelength range [m].
        """
        return self._describe(quality=self.quality, A=self.a, n0=self.n0)
