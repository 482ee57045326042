"""Closed-form frequency-response factors of the rigid vehicle, eqs. (8)-(14) of [1]_.

These are the paper's decoupled solutions (bounce: car body and symmetric bogie bounce;
pitch: car body pitch and antisymmetric bogie bounce; bogie pitch alone), kept as an
independent check of the matrix engine in :mod:`railride.response`.

All factors are complex displacement amplitudes per unit track amplitude ``eta0`` [m/m]
at angular frequency ``omega`` [rad/s] and speed ``V`` [m/s]; multiply by ``-omega^2`` for
acceleration per unit track displacement.

One printed formula disagrees with the equations of motion: eq. (12), the bogie pitch
above the axle, prints the numerator ``-omega^2 + i eps_b alpha_b omega``; eq. (4) gives
``eps_b (omega_b^2 + i alpha_b omega)``. :func:`bogie_pitch` follows eq. (4);
:func:`bogie_pitch_as_printed` keeps the printed form for comparison. The derivation is in
``docs/discrepancies.md``.

References
----------
.. [1] M. Dumitriu, "Vertical suspension damping optimization on the running behaviour
   criterion of the railway vehicle", eqs. (5)-(15).
"""

from __future__ import annotations

__all__ = [
    "Parameters",
    "bogie_bounce_antisymmetric",
    "bogie_bounce_symmetric",
    "bogie_pitch",
    "bogie_pitch_as_printed",
    "carbody",
    "carbody_bounce",
    "carbody_pitch_at_bogie",
    "filter_bogie_pitch",
    "filter_bounce",
    "filter_pitch",
    "parameters",
]

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .vehicle import Vehicle

Complex = NDArray[np.complex128]


@dataclass(frozen=True)
class Parameters:
    """The reduced parameters of eq. (14) [SI: rad^2/s^2, rad/s, -]."""

    omega_c2: float
    alpha_c: float
    omega_b2: float
    alpha_b: float
    mu: float
    eps_c: float
    eps_b: float
    a1: float
    a2: float


def parameters(vehicle: Vehicle) -> Parameters:
    """Eq. (14) of [1]_ for a vehicle.

    Parameters
    ----------
    vehicle : Vehicle
        A vehicle of the paper's layout (rigid, symmetric).

    Returns
    -------
    Parameters
        ``omega_c2 = 4 k2 / m_c``, ``alpha_c = 4 c2 / m_c``, ``omega_b2 = 4 k1 / m_b``,
        ``alpha_b = 4 c1 / m_b`` [rad^2/s^2, rad/s], ``mu = m_c / (2 m_b)``,
        ``eps_c = a2^2 / i_c^2``, ``eps_b = a1^2 / i_b^2`` [-], and ``a1``, ``a2`` [m].
    """
    v = vehicle
    return Parameters(
        omega_c2=4 * v.secondary_stiffness / v.carbody_mass,
        alpha_c=4 * v.secondary_damping / v.carbody_mass,
        omega_b2=4 * v.primary_stiffness / v.bogie_mass,
        alpha_b=4 * v.primary_damping / v.bogie_mass,
        mu=v.carbody_mass / (2 * v.bogie_mass),
        eps_c=v.a2**2 / v.carbody_radius_of_gyration**2,
        eps_b=v.a1**2 / v.bogie_radius_of_gyration**2,
        a1=v.a1,
        a2=v.a2,
    )


def filter_bounce(omega: ArrayLike, speed: float, a1: float, a2: float) -> NDArray[np.float64]:
    """``H_v+ = cos(omega a1 / V) cos(omega a2 / V)``, eq. (13).

    Parameters
    ----------
    omega : array_like
        Angular frequencies [rad/s].
    speed : float
        Speed ``V`` [m/s].
    a1 : float
        Half the wheelbase [m].
    a2 : float
        Half the distance between the bogie pivots [m].

    Returns
    -------
    ndarray
        The bounce filter factor ``H_v+`` [-], the shape of ``omega``.
    """
    w = np.asarray(omega, dtype=float)
    return np.cos(w * a1 / speed) * np.cos(w * a2 / speed)


def filter_pitch(omega: ArrayLike, speed: float, a1: float, a2: float) -> Complex:
    """``H_v- = i cos(omega a1 / V) sin(omega a2 / V)``, eq. (13).

    Parameters
    ----------
    omega : array_like
        Angular frequencies [rad/s].
    speed : float
        Speed ``V`` [m/s].
    a1 : float
        Half the wheelbase [m].
    a2 : float
        Half the distance between the bogie pivots [m].

    Returns
    -------
    ndarray, complex
        The pitch filter factor ``H_v-`` [-], the shape of ``omega``.
    """
    w = np.asarray(omega, dtype=float)
    return 1j * np.cos(w * a1 / speed) * np.sin(w * a2 / speed)


def filter_bogie_pitch(
    omega: ArrayLike, speed: float, a1: float, a2: float, bogie: int = 1
) -> Complex:
    """``H_pb1,2 = exp(+-i omega a2 / V) i sin(omega a1 / V)``, eq. (13).

    Parameters
    ----------
    omega : array_like
        Angular frequencies [rad/s].
    speed : float
        Speed ``V`` [m/s].
    a1 : float
        Half the wheelbase [m].
    a2 : float
        Half the distance between the bogie pivots [m].
    bogie : {1, 2}
        The leading (1, sign +) or trailing (2, sign -) bogie.

    Returns
    -------
    ndarray, complex
        The bogie pitch filter factor ``H_pb`` [-], the shape of ``omega``.
    """
    w = np.asarray(omega, dtype=float)
    sign = 1.0 if bogie == 1 else -1.0
    return np.exp(sign * 1j * w * a2 / speed) * 1j * np.sin(w * a1 / speed)


def _bounce_mechanical(w: NDArray[np.float64], p: Parameters, eps: float) -> tuple[Any, ...]:
    pc = p.omega_c2 + 1j * p.alpha_c * w
    pb = p.omega_b2 + 1j * p.alpha_b * w
    body = eps * p.omega_c2 - w**2 + 1j * eps * p.alpha_c * w
    bog = p.mu * p.omega_c2 + p.omega_b2 - w**2 + 1j * (p.mu * p.alpha_c + p.alpha_b) * w
    den = body * bog - p.mu * eps * pc**2
    return pc, pb, body, den


def carbody_bounce(omega: ArrayLike, p: Parameters, hv_plus: ArrayLike = 1.0) -> Complex:
    """``H_c``, car body bounce at the centre, eq. (8).

    Parameters
    ----------
    omega : array_like
        Angular frequencies [rad/s].
    p : Parameters
        The reduced parameters of eq. (14) (:func:`parameters`).
    hv_plus : array_like
        The input filter factor ``H_v+`` of eq. (13) [-], broadcast against ``omega``;
        1 for the non-filtering case.

    Returns
    -------
    ndarray, complex
        Car body bounce per unit track amplitude [m/m], the shape of ``omega``.
    """
    w = np.asarray(omega, dtype=float)
    pc, pb, _, den = _bounce_mechanical(w, p, 1.0)
    return pc * pb / den * np.asarray(hv_plus)


def carbody_pitch_at_bogie(omega: ArrayLike, p: Parameters, hv_minus: ArrayLike = 1.0) -> Complex:
    """``H_c^* = a2 theta_c / eta0``, car body pitch effect above the bogie, eq. (9).

    Parameters
    ----------
    omega : array_like
        Angular frequencies [rad/s].
    p : Parameters
        The reduced parameters of eq. (14) (:func:`parameters`).
    hv_minus : array_like
        The input filter factor ``H_v-`` of eq. (13) [-], broadcast against ``omega``;
        1 for the non-filtering case.

    Returns
    -------
    ndarray, complex
        ``a2 theta_c`` per unit track amplitude [m/m], the shape of ``omega``.
    """
    w = np.asarray(omega, dtype=float)
    pc, pb, _, den = _bounce_mechanical(w, p, p.eps_c)
    return p.eps_c * pc * pb / den * np.asarray(hv_minus)


def bogie_bounce_symmetric(omega: ArrayLike, p: Parameters, hv_plus: ArrayLike = 1.0) -> Complex:
    """``H_b+``, symmetric bogie bounce ``(z_b1 + z_b2) / 2``, eq. (10).

    Parameters
    ----------
    omega : array_like
        Angular frequencies [rad/s].
    p : Parameters
        The reduced parameters of eq. (14) (:func:`parameters`).
    hv_plus : array_like
        The input filter factor ``H_v+`` of eq. (13) [-], broadcast against ``omega``;
        1 for the non-filtering case.

    Returns
    -------
    ndarray, complex
        Symmetric bogie bounce per unit track amplitude [m/m], the shape of ``omega``.
    """
    w = np.asarray(omega, dtype=float)
    _, pb, body, den = _bounce_mechanical(w, p, 1.0)
    return body * pb / den * np.asarray(hv_plus)


def bogie_bounce_antisymmetric(
    omega: ArrayLike, p: Parameters, hv_minus: ArrayLike = 1.0
) -> Complex:
    """``H_b-``, antisymmetric bogie bounce ``(z_b1 - z_b2) / 2``, eq. (11).

    Parameters
    ----------
    omega : array_like
        Angular frequencies [rad/s].
    p : Parameters
        The reduced parameters of eq. (14) (:func:`parameters`).
    hv_minus : array_like
        The input filter factor ``H_v-`` of eq. (13) [-], broadcast against ``omega``;
        1 for the non-filtering case.

    Returns
    -------
    ndarray, complex
        Antisymmetric bogie bounce per unit track amplitude [m/m], the shape of ``omega``.
    """
    w = np.asarray(omega, dtype=float)
    _, pb, body, den = _bounce_mechanical(w, p, p.eps_c)
    return body * pb / den * np.asarray(hv_minus)


def bogie_pitch(omega: ArrayLike, p: Parameters, hpb: ArrayLike = 1.0) -> Complex:
    """``H_b^* = a1 theta_b / eta0``, bogie pitch above the axle, from eq. (4).

    ``eps_b (omega_b^2 + i alpha_b omega) / (eps_b omega_b^2 - omega^2 + i eps_b alpha_b
    omega) * H_pb``: the corrected eq. (12).

    Parameters
    ----------
    omega : array_like
        Angular frequencies [rad/s].
    p : Parameters
        The reduced parameters of eq. (14) (:func:`parameters`).
    hpb : array_like
        The input filter factor ``H_pb`` of eq. (13) [-], broadcast against ``omega``;
        1 for the non-filtering case.

    Returns
    -------
    ndarray, complex
        ``a1 theta_b`` per unit track amplitude [m/m], the shape of ``omega``.
    """
    w = np.asarray(omega, dtype=float)
    den = p.eps_b * p.omega_b2 - w**2 + 1j * p.eps_b * p.alpha_b * w
    return p.eps_b * (p.omega_b2 + 1j * p.alpha_b * w) / den * np.asarray(hpb)


def bogie_pitch_as_printed(omega: ArrayLike, p: Parameters, hpb: ArrayLike = 1.0) -> Complex:
    """Eq. (12) exactly as printed in [1]_ (not a solution of eq. (4)); for comparison.

    Parameters
    ----------
    omega : array_like
        Angular frequencies [rad/s].
    p : Parameters
        The reduced parameters of eq. (14) (:func:`parameters`).
    hpb : array_like
        The input filter factor ``H_pb`` of eq. (13) [-], broadcast against ``omega``;
        1 for the non-filtering case.

    Returns
    -------
    ndarray, complex
        The printed ``a1 theta_b`` per unit track amplitude [m/m], the shape of ``omega``.
    """
    w = np.asarray(omega, dtype=float)
    den = p.eps_b * p.omega_b2 - w**2 + 1j * p.eps_b * p.alpha_b * w
    return (-(w**2) + 1j * p.eps_b * p.alpha_b * w) / den * np.asarray(hpb)


def carbody(
    omega: ArrayLike, vehicle: Vehicle, speed: float, x: ArrayLike, filtering: bool = True
) -> Complex:
    """Car body displacement at ``x`` [m] per unit track amplitude, from eqs. (8), (9), (13).

    ``H(x) = H_c + (x / a2) H_c^*``; with ``filtering=False`` the filter factors of
    eq. (13) are set to one, ``H_v+ = H_v- = 1`` (the paper's "non-filtering" case).

    Parameters
    ----------
    omega : array_like, shape (n_omega,)
        Angular frequencies [rad/s].
    vehicle : Vehicle
        A vehicle of the paper's layout (rigid, symmetric).
    speed : float
        Speed [m/s].
    x : float or array_like, shape (n_x,)
        Car body positions [m] from the centre, positive towards the leading end.
    filtering : bool
        Apply the geometric filter of eq. (13); ``False`` for the non-filtering case.

    Returns
    -------
    ndarray, complex, shape (n_omega, n_x)
        Car body displacement at each ``x`` per unit track amplitude [m/m].
    """
    p = parameters(vehicle)
    w = np.asarray(omega, dtype=float)
    xs = np.atleast_1d(np.asarray(x, dtype=float))
    if filtering:
        hp: ArrayLike = filter_bounce(w, speed, p.a1, p.a2)
        hm: ArrayLike = filter_pitch(w, speed, p.a1, p.a2)
    else:
        hp, hm = 1.0, 1.0
    hc = carbody_bounce(w, p, hp)
    hs = carbody_pitch_at_bogie(w, p, hm)
    return np.asarray(hc[:, None] + hs[:, None] * (xs[None, :] / p.a2), dtype=complex)
