"""Ride-comfort standards: frequency weightings and comfort indices, one module each.

* :mod:`~railride.comfort.iso8041`: weightings Wb, Wc, Wd, Wk (ISO 8041, ISO 2631-1,
  ISO 2631-4) and the Wb of public EN 12299 code (``"Wb-en12299"``) as analogue responses
  and digital filters;
* :mod:`~railride.comfort.sperling`: Sperling's weighting and ride index Wz;
* :mod:`~railride.comfort.en12299`: EN 12299 vertical mean comfort from a weighted RMS
  or a PSD.

:func:`weighting` and :func:`weighting_response` pick a weighting by name, one of
:data:`WEIGHTING_NAMES`. Sources, formulas and the choices made between disagreeing
sources are in ``docs/comfort.md``.

Examples
--------
>>> names = WEIGHTING_NAMES
>>> names
('Wb', 'Wb-en12299', 'Wc', 'Wd', 'Wk', 'sperling-vertical', 'sperling-lateral')
>>> w = weighting("Wd")
>>> print(f"{abs(w(1.0)):.3f}")
1.011
"""

from __future__ import annotations

__all__ = [
    "WEIGHTING_NAMES",
    "en12299",
    "iso8041",
    "sperling",
    "vehicle",
    "weighting",
    "weighting_response",
]

from collections.abc import Callable
from functools import partial

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError
from . import en12299, iso8041, sperling

WEIGHTING_NAMES = (*iso8041.NAMES, "sperling-vertical", "sperling-lateral")
"""The names :func:`weighting` knows."""


def weighting(name: str) -> Callable[[ArrayLike], NDArray[np.complex128]]:
    """The frequency response ``f [Hz] -> complex`` of weighting ``name``.

    Parameters
    ----------
    name : str
        One of ``"Wb"``, ``"Wc"``, ``"Wd"``, ``"Wk"`` (ISO 8041), ``"Wb-en12299"`` (the Wb
        of public EN 12299 code, :mod:`.iso8041`), ``"sperling-vertical"``,
        ``"sperling-lateral"`` (Sperling's ``B(f)``).

    Returns
    -------
    callable
        ``h(f)`` returning the complex response at ``f`` [Hz] (> 0) as an array of the
        shape of ``f``.

    Raises
    ------
    InputError
        For an unknown name; the message lists the known ones.
    """
    if name in iso8041.NAMES:
        return partial(iso8041.weighting_response, name)
    if isinstance(name, str) and name.startswith("sperling-"):
        direction = name.removeprefix("sperling-")
        if direction in sperling.DIRECTIONS:
            return partial(sperling.weighting_response, direction)
    known = ", ".join(repr(n) for n in WEIGHTING_NAMES)
    raise InputError([("name", f"unknown weighting {name!r}; known: {known}")])


def weighting_response(name: str, f: ArrayLike) -> NDArray[np.complex128]:
    """Complex response of weighting ``name`` (see :func:`weighting`) at ``f`` [Hz].

    Parameters
    ----------
    name : str
        A name of :data:`WEIGHTING_NAMES` (``"Wb"``, ``"Wk"``, ``"sperling-vertical"``,
        ...).
    f : float or array_like
        Frequencies [Hz], finite and > 0.

    Returns
    -------
    ndarray, complex
        The weighting's response [-] at ``f``, the shape of ``f``.

    Examples
    --------
    >>> print(f"{abs(weighting_response('sperling-vertical', 4.0)):.4f}")
    0.7728
    """
    return weighting(name)(f)


from . import vehicle  # noqa: E402  (after weighting(), which it uses)
