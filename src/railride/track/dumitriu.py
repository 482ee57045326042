"""The track spectrum of the reference paper, ``S(Omega) = A / (B + Omega)^3``.

References
----------
.. [1] M. Dumitriu, "Vertical suspension damping optimization on the running behaviour
   criterion of the railway vehicle", eqs. (16)-(18) and the numerical application
   (``A = 2.004e-6``, ``B = 0.36``, RMS 1.57 mm, "between QN1 and QN2").
"""

from __future__ import annotations

__all__ = ["DEFAULT_A", "DEFAULT_B", "DumitriuSpectrum"]

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError, check_finite_positive
from .base import TrackSpectrum, check_band
from .conventions import INTERNAL

#: ``A`` of the paper's numerical application [m^2 (rad/m)^2].
DEFAULT_A = 2.004e-6
#: ``B`` of the paper's numerical application [rad/m].
DEFAULT_B = 0.36


#: Plausible track irregularity RMS of eq. (18) [m]: ``A`` is judged with ``B`` through it.
RMS_RANGE = (1.0e-6, 0.2)
#: Plausible ``B`` [rad/m]: corner wavelengths ``2 pi / B`` from about 6 km to 6 cm.
B_RANGE = (1.0e-3, 100.0)


def _in_range(name: str, value: float, bounds: tuple[float, float], unit: str) -> float:
    v = check_finite_positive(name, value)
    if not bounds[0] <= v <= bounds[1]:
        raise InputError([(name, f"must be in the plausible range [{bounds[0]:g}, "
                                 f"{bounds[1]:g}] {unit}, got {value!r}")])
    return v


class DumitriuSpectrum(TrackSpectrum):
    """``S(Omega) = A / (B + Omega)^3`` [m^2 / (rad/m)], eq. (16) of [1]_.

    In the internal convention (two-sided, ``sigma^2 = (1/pi) int_0^inf S dOmega``), so
    that eq. (18) holds: ``sigma = sqrt(A) / (sqrt(2 pi) B)``. The paper states no
    wavelength range; ``valid_wavelength_range`` is ``(0, inf)``.

    Parameters
    ----------
    a : float
        ``A`` [m^2 (rad/m)^2], > 0.
    b : float
        ``B`` [rad/m], > 0.

    Examples
    --------
    >>> round(DumitriuSpectrum().rms() * 1e3, 3)   # mm, eq. (18)
    1.569
    """

    name = "dumitriu"
    native_convention = INTERNAL
    valid_wavelength_range = (0.0, math.inf)

    def __init__(self, a: float = DEFAULT_A, b: float = DEFAULT_B):
        self.b = _in_range("track_b", b, B_RANGE, "rad/m")
        self.a = check_finite_positive("track_a", a)
        sigma = math.sqrt(self.a) / (math.sqrt(2 * math.pi) * self.b)
        if not RMS_RANGE[0] <= sigma <= RMS_RANGE[1]:
            raise InputError([("track_a", f"gives a track RMS of {sigma:.3g} m with B = {self.b:g} "
                                          f"rad/m (eq. 18), outside the plausible "
                                          f"{RMS_RANGE[0]:g} to {RMS_RANGE[1]:g} m; got "
                                          f"{a!r}")])

    def psd(self, wavenumber: ArrayLike) -> NDArray[np.float64]:
        """``S(Omega) = A / (B + Omega)^3`` [m^2 / (rad/m)], eq. (16) of [1]_.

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
        omega_s = np.asarray(wavenumber, dtype=float)
        return self.a / (self.b + omega_s) ** 3

    def variance(self, wavenumber_min: float = 0.0, wavenumber_max: float = math.inf) -> float:
        """Closed form ``A / (2 pi) [(B + O1)^-2 - (B + O2)^-2]`` [m^2].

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
        wavenumber_min, wavenumber_max = check_band(wavenumber_min, wavenumber_max)
        upper = 0.0 if math.isinf(wavenumber_max) else (self.b + wavenumber_max) ** -2
        return self.a / (2 * math.pi) * ((self.b + wavenumber_min) ** -2 - upper)

    def describe(self) -> dict[str, float | str]:
        """Name and parameters, for result files.

        Returns
        -------
        dict
            ``name``, ``A`` [m^2 (rad/m)^2] and ``B`` [rad/m].
        """
        return {"name": self.name, "A": self.a, "B": self.b}
