"""FRA (US Federal Railroad Administration) track classes 1-6, vertical profile.

Formula (one-sided over rad/m, [cm^2/(rad/m)])::

    S_v(Omega) = k A_v Omega_c^2 / (Omega^2 (Omega^2 + Omega_c^2)),   k = 0.25

========  ========================  ====================
class     ``A_v`` [cm^2 rad/m]      ``Omega_c`` [rad/m]
========  ========================  ====================
1         1.2107                    0.8245
2         1.0181                    0.8245
3         0.6816                    0.8245
4         0.5376                    0.8245
5         0.2095                    0.8245
6         0.0339                    0.8245
========  ========================  ====================

Class 6 is the best track. Native convention: wave number in rad/m, one-sided
(``sigma^2 = int_0^inf S_v dOmega``), **cm^2**. In railride's convention
``S = pi * 1e-4 * S_v`` [m^2/(rad/m)].

The PSD grows like ``1/Omega^2`` at long wavelengths, so the variance over a band that
reaches ``Omega = 0`` is infinite: :meth:`FraSpectrum.variance` needs
``wavenumber_min > 0``.

Sources and disagreements
-------------------------
* ``A_v``, ``Omega_c`` and ``k`` are those of Hamid and Yang [1]_ as tabulated in
  [2]_; TTB-2D [3]_ (after Berawi [4]_) and a public bridge-dynamics script in the code
  index give the same six ``A_v`` and ``Omega_c = 0.8245`` for every class. ROSE [5]_
  uses the class-5 value as ``A_v = 0.2095e-4 m^2 rad/m`` with ``Omega_c = 0.8242`` (an
  apparent typo), drops ``k`` and multiplies by ``2 pi``.
* Units: the US sources give cm^2/(rad/m); a SIMPACK user [6]_ reads the same formula as
  cm^2/(rad/m) and converts with ``1e-4``. TTB-2D instead evaluates the formula at
  wave numbers in cycle/m and multiplies by ``1e-4 / (2 pi)``. railride evaluates it in
  rad/m, the unit in which ``Omega_c`` is stated.
* Sidedness: railride reads it one-sided over rad/m, as do the profile generators that
  use amplitudes ``sqrt(2 S_v dOmega)``; ROSE generates with ``sqrt(4 S dOmega)``
  (two-sided), which doubles the variance.
* An older FRA fit (Fryba [7]_, TTB-2D "FRA"),
  ``S = A Omega_2^2 (Omega^2 + Omega_1^2) / (Omega^4 (Omega^2 + Omega_2^2))`` with
  ``A = 15.53e-8 ... 0.98e-8 m^3`` (classes 1-6), ``Omega_1 = 0.0233``,
  ``Omega_2 = 0.131`` [1/m], is a different model and is not implemented.
* Valid wavelengths: 1.524 m to 304.8 m (5 ft to 1000 ft), as in TTB-2D for both FRA
  forms.

No published RMS value for these classes was found to test against.

Examples
--------
>>> track = FraClass6Spectrum()
>>> lo, hi = track.valid_wavenumber_range
>>> round(track.rms(lo, hi) * 1e3, 3)      # mm over 1.524 m to 304.8 m
6.287

References
----------
.. [1] A. Hamid, T.-L. Yang, "Analytical descriptions of track geometry variations",
   Transportation Research Record 838 (1981) 19-26 (FRA track classes).
.. [2] V.K. Garg, R.V. Dukkipati, "Dynamics of Railway Vehicle Systems", Academic Press,
   1984, ch. 4 (track spectra, ``k = 0.25``).
.. [3] D. Cantero, TTB-2D train-track-bridge tool, ``A04_Options.m`` ("FRA version 2",
   ``k = 0.25``, ``A_v`` classes 1-6, ``Omega_c = 0.8245``, 1.524-304.8 m),
   SoftwareX 20 (2022) 101253.
.. [4] A.R.B. Berawi, "Improving railway track maintenance using power spectral density
   (PSD)", PhD thesis, University of Porto, 2013.
.. [5] ROSE (PlatypusBytes/ROSE), ``rose/model/irregularities.py``, after Zhang et al.
   (2001) and Podworna (2015).
.. [6] SIMPACK community question "Track irregularity input for SIMPACK" (3DEXPERIENCE
   SIMULIA community): FRA vertical formula output in cm^2/(rad/m).
.. [7] L. Fryba, "Dynamics of Railway Bridges", Academia, Praha, 1996.
"""

from __future__ import annotations

__all__ = [
    "A_V",
    "FRA_CLASSES",
    "OMEGA_C",
    "FraClass1Spectrum",
    "FraClass2Spectrum",
    "FraClass3Spectrum",
    "FraClass4Spectrum",
    "FraClass5Spectrum",
    "FraClass6Spectrum",
    "FraSpectrum",
    "K",
]

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError
from .base import NativeSpectrum, check_band, lorentz_integral
from .conventions import LENGTH_UNITS, Convention

#: ``k`` of the formula [-].
K = 0.25
#: ``A_v`` by class [cm^2 rad/m].
A_V = {1: 1.2107, 2: 1.0181, 3: 0.6816, 4: 0.5376, 5: 0.2095, 6: 0.0339}
#: ``Omega_c`` [rad/m] (the same for every class).
OMEGA_C = 0.8245
#: The track classes.
FRA_CLASSES = tuple(sorted(A_V))


class FraSpectrum(NativeSpectrum):
    """FRA vertical profile spectrum of one track class (module docstring).

    Parameters
    ----------
    track_class : int
        FRA track class, 1 (worst) to 6 (best).
    """

    name = "fra"
    native_convention = Convention("rad/m", "one-sided", "cm")
    valid_wavelength_range = (1.524, 304.8)

    def __init__(self, track_class: int = 6):
        if isinstance(track_class, bool) or track_class not in A_V:
            raise InputError(
                [("track_class", f"must be an integer 1 to 6, got {track_class!r}")]
            )
        self.track_class = int(track_class)
        self.a_v = A_V[self.track_class]
        self.omega_c = OMEGA_C
        self.k = K

    def native_psd(self, wavenumber: ArrayLike) -> NDArray[np.float64]:
        """``S_v(Omega)`` [cm^2/(rad/m)], one-sided, ``Omega`` [rad/m] (``inf`` at 0).

        Parameters
        ----------
        wavenumber : array_like
            Wave numbers in the native unit [rad/m].

        Returns
        -------
        ndarray
            The PSD [cm^2/(rad/m)], one-sided, as the source states it.
        """
        o2 = np.asarray(wavenumber, dtype=float) ** 2
        with np.errstate(divide="ignore"):
            return self.k * self.a_v * self.omega_c**2 / (o2 * (o2 + self.omega_c**2))

    def variance(self, wavenumber_min: float = 0.0, wavenumber_max: float = math.inf) -> float:
        """Closed form over the band [m^2]; ``wavenumber_min`` must be > 0.

        ``1e-4 k A_v [(1/O1 - 1/O2) - int_O1^O2 dOmega / (Omega^2 + Omega_c^2)]``, from
        ``Omega_c^2 / (Omega^2 (Omega^2 + Omega_c^2)) = 1/Omega^2 - 1/(Omega^2 + Omega_c^2)``.

        Parameters
        ----------
        wavenumber_min : float
            Lower end of the band [rad/m], > 0.
        wavenumber_max : float
            Upper end of the band [rad/m], ``inf`` for no limit.

        Returns
        -------
        float
            The variance of the profile over the band [m^2].

        Raises
        ------
        InputError
            If ``wavenumber_min`` is 0: the PSD grows like ``1/Omega^2`` there.
        """
        lo, hi = check_band(wavenumber_min, wavenumber_max)
        if lo == 0:
            raise InputError(
                [
                    (
                        "wavenumber_min",
                        "must be > 0 for an FRA spectrum: its PSD grows like 1/Omega^2, "
                        "so the variance down to Omega = 0 is infinite",
                    )
                ]
            )
        inverse = 1.0 / lo - (0.0 if math.isinf(hi) else 1.0 / hi)
        cm2 = self.k * self.a_v * (inverse - lorentz_integral(lo, hi, self.omega_c))
        return cm2 * LENGTH_UNITS["cm"] ** 2

    def describe(self) -> dict[str, float | str]:
        """Name and parameters, for result files.

        Returns
        -------
        dict
            ``name``, ``track_class``, ``A_v`` [cm^2 rad/m], ``Omega_c`` [rad/m], ``k``
            [-], the native convention and the stated wavelength range [m].
        """
        return self._describe(
            track_class=self.track_class, A_v=self.a_v, Omega_c=self.omega_c, k=self.k
        )


class FraClass1Spectrum(FraSpectrum):
    """FRA class 1, ``A_v = 1.2107 cm^2 rad/m`` (:class:`FraSpectrum`)."""

    name = "fra-1"

    def __init__(self) -> None:
        super().__init__(1)


class FraClass2Spectrum(FraSpectrum):
    """FRA class 2, ``A_v = 1.0181 cm^2 rad/m`` (:class:`FraSpectrum`)."""

    name = "fra-2"

    def __init__(self) -> None:
        super().__init__(2)


class FraClass3Spectrum(FraSpectrum):
    """FRA class 3, ``A_v = 0.6816 cm^2 rad/m`` (:class:`FraSpectrum`)."""

    name = "fra-3"

    def __init__(self) -> None:
        super().__init__(3)


class FraClass4Spectrum(FraSpectrum):
    """FRA class 4, ``A_v = 0.5376 cm^2 rad/m`` (:class:`FraSpectrum`)."""

    name = "fra-4"

    def __init__(self) -> None:
        super().__init__(4)


class FraClass5Spectrum(FraSpectrum):
    """FRA class 5, ``A_v = 0.2095 cm^2 rad/m`` (:class:`FraSpectrum`)."""

    name = "fra-5"

    def __init__(self) -> None:
        super().__init__(5)


class FraClass6Spectrum(FraSpectrum):
    """FRA class 6, ``A_v = 0.0339 cm^2 rad/m`` (:class:`FraSpectrum`)."""

    name = "fra-6"

    def __init__(self) -> None:
        super().__init__(6)
