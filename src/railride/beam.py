"""Bending modes of a uniform free-free Euler-Bernoulli beam (the flexible car body).

For a uniform beam of length ``L``, mass per length ``rho A`` and bending stiffness ``EI``
the free-free modes are ``omega_n = (beta_n L)^2 sqrt(EI / (rho A L^4))`` with
``beta_n L`` the roots of ``cos(beta L) cosh(beta L) = 1`` (4.7300, 7.8532, 10.9956, ...),
and, with ``xi = x + L/2`` measured from one end,

    phi_n(xi) = cosh(beta xi) + cos(beta xi) - sigma_n (sinh(beta xi) + sin(beta xi)),
    sigma_n = (cosh(beta L) - cos(beta L)) / (sinh(beta L) - sin(beta L)).

Odd ``n`` (1st, 3rd, ...) are symmetric about the centre, even ``n`` antisymmetric. They
are evaluated in the equivalent centred form (``cosh(beta x)/cosh(beta L/2) + cos(beta
x)/cos(beta L/2)`` and its antisymmetric twin), which, unlike the form above, loses no
digits to cancellation at high orders. Here the
shapes are scaled to a unit mean square, ``(1/L) int phi_n^2 dx = 1``, so that the modal mass
of every mode equals the beam mass ``m``; they are orthogonal to each other and to the two
rigid motions (bounce and pitch).

References
----------
.. [1] W. T. Thomson, M. D. Dahleh, *Theory of Vibration with Applications*, 5th ed.,
   Appendix D, "Normal modes of uniform beams" (D.1, D.2: the free-free beam has the
   roots of the clamped-clamped beam, beta_j L = 4.7300, 7.8532, 10.9956, ...).
"""

from __future__ import annotations

__all__ = ["BendingMode", "bending_modes", "bending_stiffness", "free_free_roots"]

import functools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import InputError, check_finite_positive


def free_free_roots(n: int) -> NDArray[np.float64]:
    """The first ``n`` roots ``beta_k L`` of ``cos(x) cosh(x) = 1`` (x > 0).

    Solved as ``cos(x) - 1/cosh(x) = 0`` (well scaled) by Brent's method in the brackets
    ``[(k + 1/2) pi - 0.5, (k + 1/2) pi + 0.5]``, ``k = 1 .. n``.

    Parameters
    ----------
    n : int
        Number of roots, at least 1.

    Returns
    -------
    ndarray, shape (n,)
        The roots ``beta_k L`` [-], ascending.

    Examples
    --------
    >>> [round(float(r), 6) for r in free_free_roots(3)]
    [4.730041, 7.853205, 10.995608]
    """
    import scipy.optimize  # imported here: 0.7 s at start-up otherwise

    if not isinstance(n, int) or n < 1:
        raise InputError([("bending_modes", f"must be an integer >= 1, got {n!r}")])

    def g(x: float) -> float:
        return math.cos(x) - 1.0 / math.cosh(x)

    centres = (np.arange(1, n + 1) + 0.5) * math.pi
    return np.array(
        [scipy.optimize.brentq(g, c - 0.5, c + 0.5, xtol=1e-14, rtol=1e-15) for c in centres]
    )


def bending_stiffness(mass: float, length: float, first_frequency: float) -> float:
    """``EI`` of a uniform beam with a given first free-free bending frequency.

    Parameters
    ----------
    mass : float
        Beam mass [kg].
    length : float
        Beam length [m].
    first_frequency : float
        First free-free bending frequency [Hz].

    Returns
    -------
    float
        Bending stiffness ``EI`` [N m^2], ``(2 pi f_1)^2 (m / L) L^4 / (beta_1 L)^4``.
    """
    mass = check_finite_positive("mass_kg", mass)
    length = check_finite_positive("length_m", length)
    first_frequency = check_finite_positive("first_bending_frequency_hz", first_frequency)
    beta1 = float(free_free_roots(1)[0])
    omega = 2 * math.pi * first_frequency
    return omega**2 * (mass / length) * length**4 / beta1**4


@dataclass(frozen=True)
class BendingMode:
    """One free-free bending mode of a uniform beam centred at ``x = 0``.

    Attributes
    ----------
    order : int
        1 for the first (symmetric) mode, 2 for the first antisymmetric, ...
    root : float
        ``beta L`` [-].
    frequency : float
        Natural frequency of the free beam [Hz].
    length : float
        Beam length [m].
    damping_ratio : float
        Modal viscous damping ratio [-].
    """

    order: int
    root: float
    frequency: float
    length: float
    damping_ratio: float

    @property
    def symmetric(self) -> bool:
        """Symmetric about the beam centre (odd order)."""
        return self.order % 2 == 1

    def shape(self, x: ArrayLike) -> NDArray[np.float64]:
        """The mode shape ``phi(x)``, scaled to a unit mean square over the length.

        Parameters
        ----------
        x : float or array_like
            Positions [m] from the beam centre, within ``[-L/2, L/2]``.

        Returns
        -------
        ndarray
            ``phi(x)`` [-], the shape of ``x``.

        Raises
        ------
        InputError
            If a point lies outside ``[-L/2, L/2]``: the beam does not exist there.
        """
        xs = np.asarray(x, dtype=float)
        half = 0.5 * self.length
        if np.any(np.abs(xs) > half * (1 + 1e-12)):
            raise InputError(
                [("x", f"must lie on the car body, |x| <= {half:g} m, got {xs.tolist()}")]
            )
        return np.asarray(_centred_shape(self.root, self.order, xs / half)
                          / _rms_of_shape(self.root, self.order), dtype=float)


def _centred_shape(root: float, order: int, u: NDArray[np.float64]) -> NDArray[np.float64]:
    """Unscaled shape at ``u = x / (L/2)`` in the centred form, which does not cancel:
    symmetric ``cosh(b u)/cosh(b) + cos(b u)/cos(b)``, antisymmetric
    ``-(sinh(b u)/sinh(b) + sin(b u)/sin(b))`` with ``b = beta L / 2``; equal, up to scale,
    to the end-based form of the module docstring, and 2 at ``x = -L/2``."""
    b = 0.5 * root
    if order % 2 == 1:
        return np.cosh(b * u) / np.cosh(b) + np.cos(b * u) / np.cos(b)
    return -(np.sinh(b * u) / np.sinh(b) + np.sin(b * u) / np.sin(b))


@functools.lru_cache(maxsize=64)
def _rms_of_shape(root: float, order: int, nodes: int = 200) -> float:
    """Root mean square of the unscaled shape over the length (Gauss-Legendre)."""
    u, w = np.polynomial.legendre.leggauss(nodes)
    return math.sqrt(0.5 * float(np.sum(w * _centred_shape(root, order, u) ** 2)))


def bending_modes(
    length: float, first_frequency: float, damping_ratio: float, n: int = 1
) -> tuple[BendingMode, ...]:
    """The first ``n`` free-free bending modes of a uniform car body.

    Parameters
    ----------
    length : float
        Car body length [m].
    first_frequency : float
        First bending frequency of the free body [Hz]; ``EI`` follows for a uniform beam
        of the body's mass and length, and mode ``k`` is at ``first_frequency *
        (beta_k L / beta_1 L)^2``.
    damping_ratio : float
        Modal damping ratio of every bending mode [-].
    n : int
        Number of modes (symmetric and antisymmetric alternate).

    Returns
    -------
    tuple of BendingMode
        The modes, order 1 to ``n``.
    """
    length = check_finite_positive("length_m", length)
    first_frequency = check_finite_positive("first_bending_frequency_hz", first_frequency)
    damping_ratio = check_finite_positive("damping_ratio", damping_ratio, allow_zero=True)
    roots = free_free_roots(n)
    return tuple(
        BendingMode(
            order=k + 1,
            root=float(r),
            frequency=first_frequency * (float(r) / float(roots[0])) ** 2,
            length=length,
            damping_ratio=damping_ratio,
        )
        for k, r in enumerate(roots)
    )
