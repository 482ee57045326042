"""German high-speed vertical track spectra, low and high interference.

Formula (vertical profile, one-sided over rad/m, [m^2/(rad/m)])::

    S_v(Omega) = A_v Omega_c^2 / ((Omega^2 + Omega_r^2) (Omega^2 + Omega_c^2))

with ``Omega_c = 0.8246 rad/m``, ``Omega_r = 0.0206 rad/m``, ``A_v = 4.032e-7 m rad``
(low interference) or ``1.080e-6 m rad`` (high interference). Native convention: rad/m,
one-sided, m^2; in railride's convention ``S = pi S_v``.

Which is which
--------------
These are *the same numbers and the same formula* as the ORE B176 low and high levels
(:mod:`railride.track.ore_b176`). The Chinese vehicle-track literature (and papers that
follow it, e.g. Guo et al. [2]_ as used by TTB-2D [3]_) names them the "German
high-speed spectra" (low/high interference), and adds alignment
(``A_a = 2.119e-7 / 6.125e-7``) and cross-level (``A_g = 5.32e-8 / 1.032e-7``,
``Omega_s = 0.4380 rad/m``) spectra; European sources and tools (GENSYS [1]_) call the
vertical pair the ORE/ERRI B176 levels, and GENSYS' "ORE B176 high level" tables
reproduce both ``A_v = 1.080e-6`` and ``A_a = 6.125e-7``. The sources checked do not
say where the German name comes from (it is not a DB standard that railride could find).
railride keeps both names so that either citation finds its spectrum; the vertical PSDs
are identical (a test asserts it). The sidedness and the valid wavelength range (3 m to
150 m, TTB-2D [3]_) are chosen as for ORE B176, for the reasons given there.

Examples
--------
>>> import numpy as np
>>> from railride.track.ore_b176 import OreB176HighSpectrum
>>> omega = np.array([0.1, 1.0])
>>> bool(np.array_equal(GermanHighSpectrum().psd(omega), OreB176HighSpectrum().psd(omega)))
True

References
----------
.. [1] GENSYS reference manual, program TRC_IPSD, "ORE B176 high level"
   (gensys.se/doc_html/trc_ipsd.html).
.. [2] W.W. Guo, H. Xia, G. De Roeck, K. Liu, "Integral model for train-track-bridge
   interaction on the Sesia viaduct", Computers & Structures 112-113 (2012) 205-216
   ("German spectrum", low interference).
.. [3] D. Cantero, TTB-2D train-track-bridge tool, ``A04_Options.m`` ("German spectra
   for high-speed"), SoftwareX 20 (2022) 101253.
"""

from __future__ import annotations

__all__ = ["GermanHighSpectrum", "GermanLowSpectrum", "GermanSpectrum"]

from ..errors import InputError
from .ore_b176 import A_HIGH, A_LOW, OreB176Spectrum

_INTERFERENCE = {"low": A_LOW, "high": A_HIGH}


class GermanSpectrum(OreB176Spectrum):
    """German high-speed vertical spectrum (module docstring).

    Parameters
    ----------
    interference : {"low", "high"}
        ``A_v = 4.032e-7`` (low) or ``1.080e-6`` (high) [m rad].
    """

    name = "german"

    def __init__(self, interference: str = "low"):
        if interference not in _INTERFERENCE:
            raise InputError(
                [("interference", f"must be 'low' or 'high', got {interference!r}")]
            )
        super().__init__(interference)
        self.interference = interference

    def describe(self) -> dict[str, float | str]:
        """Name and parameters, for result files.

        Returns
        -------
        dict
            ``name``, ``interference``, ``A`` [m rad], ``Omega_c`` and ``Omega_r``
            [rad/m], the native convention and the stated wavelength range [m].
        """
        return self._describe(
            interference=self.interference, A=self.a, Omega_c=self.omega_c,
            Omega_r=self.omega_r,
        )


class GermanLowSpectrum(GermanSpectrum):
    """German high-speed, low interference, ``A_v = 4.032e-7 m rad``."""

    name = "german-low"

    def __init__(self) -> None:
        super().__init__("low")


class GermanHighSpectrum(GermanSpectrum):
    """German high-speed, high interference, ``A_v = 1.080e-6 m rad``."""

    name = "german-high"

    def __init__(self) -> None:
        super().__init__("high")
