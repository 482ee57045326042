"""Track irregularity spectra, by name.

Every spectrum returns its PSD in railride's internal convention
(:mod:`railride.track.conventions`, ``docs/conventions.md``): wave number in rad/m,
two-sided in the ``1/(2 pi)`` Fourier convention, ``sigma^2 = (1/pi) int_0^inf S dOmega``.
Each one also knows the convention its source states it in (``native_convention``,
``native_psd``) and the wavelengths its source gives it for (``valid_wavelength_range``).
``docs/track.md`` lists the formulas, constants, sources and the choices made where the
sources disagree.

Examples
--------
>>> list_spectra()[:4]
['dumitriu', 'fra-1', 'fra-2', 'fra-3']
>>> track = get_spectrum("ore-b176-high")
>>> track.describe()["A"]
1.08e-06
"""

from __future__ import annotations

__all__ = [
    "INTERNAL",
    "SPECTRA",
    "Convention",
    "DumitriuSpectrum",
    "FraSpectrum",
    "GermanSpectrum",
    "MeasuredSpectrum",
    "OreB176Spectrum",
    "SncfSpectrum",
    "TrackSpectrum",
    "conventions",
    "get_spectrum",
    "list_spectra",
    "paper_track",
]

import inspect
from typing import Any

from ..errors import InputError
from . import conventions
from .base import TrackSpectrum
from .conventions import INTERNAL, Convention
from .dumitriu import DumitriuSpectrum
from .fra import (
    FraClass1Spectrum,
    FraClass2Spectrum,
    FraClass3Spectrum,
    FraClass4Spectrum,
    FraClass5Spectrum,
    FraClass6Spectrum,
    FraSpectrum,
)
from .german import GermanHighSpectrum, GermanLowSpectrum, GermanSpectrum
from .measured import MeasuredSpectrum
from .ore_b176 import OreB176HighSpectrum, OreB176LowSpectrum, OreB176Spectrum
from .sncf import SncfSpectrum

_REGISTERED: tuple[type[TrackSpectrum], ...] = (
    DumitriuSpectrum,
    OreB176LowSpectrum,
    OreB176HighSpectrum,
    FraClass1Spectrum,
    FraClass2Spectrum,
    FraClass3Spectrum,
    FraClass4Spectrum,
    FraClass5Spectrum,
    FraClass6Spectrum,
    SncfSpectrum,
    GermanLowSpectrum,
    GermanHighSpectrum,
    MeasuredSpectrum,
)

#: Spectra by registry name (lower case, stable: used on the command line).
SPECTRA: dict[str, type[TrackSpectrum]] = {cls.name: cls for cls in _REGISTERED}


def list_spectra() -> list[str]:
    """The registered spectrum names, sorted.

    Returns
    -------
    list of str
        The names :func:`get_spectrum` takes (``"dumitriu"``, ``"fra-4"``, ...).
    """
    return sorted(SPECTRA)


def get_spectrum(name: str, **parameters: Any) -> TrackSpectrum:
    """The spectrum registered as ``name`` with the given parameters.

    Parameters
    ----------
    name : str
        A name from :func:`list_spectra`.
    **parameters
        Keyword arguments of that spectrum's class (e.g. ``a``, ``b`` for
        ``"dumitriu"``, ``quality`` for ``"sncf"``, ``path`` and ``sides`` for
        ``"measured"``).

    Returns
    -------
    TrackSpectrum
        A new instance of the registered class.

    Raises
    ------
    InputError
        For an unknown name (the known ones are listed), an unknown or missing
        parameter (named, with the accepted ones) or a bad parameter value (named by
        the spectrum).
    """
    try:
        cls = SPECTRA[name]
    except (KeyError, TypeError):
        raise InputError(
            [("track", f"unknown spectrum {name!r}; known: {', '.join(list_spectra())}")]
        ) from None
    signature = inspect.signature(cls.__init__)
    accepted = [p for p in signature.parameters.values() if p.name != "self"]
    names = [p.name for p in accepted]
    listed = ", ".join(names) if names else "none"
    problems = [
        (key, f"not a parameter of spectrum {name!r}; accepted: {listed}")
        for key in parameters
        if key not in names
    ]
    problems += [
        (p.name, f"required by spectrum {name!r}")
        for p in accepted
        if p.default is inspect.Parameter.empty and p.name not in parameters
    ]
    if problems:
        raise InputError(problems)
    return cls(**parameters)


def paper_track() -> TrackSpectrum:
    """The paper's track, ``A = 2.004e-6``, ``B = 0.36`` (RMS 1.57 mm).

    Returns
    -------
    DumitriuSpectrum
        ``S(Omega) = A / (B + Omega)^3`` with ``A = 2.004e-6 m^2 (rad/m)^2`` and
        ``B = 0.36 rad/m``, eq. (16) of the reference paper.
    """
    return DumitriuSpectrum()
