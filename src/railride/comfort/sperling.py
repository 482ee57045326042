"""Sperling's ride index Wz and its frequency weighting (vertical and lateral).

Two forms of the index are in use:

* the classic per-component form of Sperling for one sinusoidal component of peak
  amplitude ``a`` [cm/s^2] at frequency ``f`` [Hz] ([1]_, [2]_)::

      Wz = 0.896 (a^3 F(f) / f)^(1/10)

  with the frequency correction factor ``F(f)``: vertical ``0.325 f^2`` (0.5-5.9 Hz),
  ``400 / f^2`` (5.9-20 Hz), ``1`` (above 20 Hz); lateral ``0.8 f^2`` (0.5-5.4 Hz),
  ``650 / f^2`` (5.4-26 Hz), ``1`` (above 26 Hz). Components are combined as
  ``Wz = (sum Wz_i^10)^(1/10)``; the result depends on how a random record is split into
  components, hence on its length and analysis resolution;
* the RMS (spectral) form ([3]_ eq. 3.1)::

      Wz = 4.42 a_w^0.3

  with ``a_w`` [m/s^2] the RMS of the acceleration weighted by the Sperling-Betzhold
  filter ``B(f)`` ([2]_, [4]_ eqs. 7-8)::

      B_vertical(f) = 0.588 sqrt((1.911 f^2 + (0.25 f^2)^2)
                           / ((1 - 0.277 f^2)^2 + (1.563 f - 0.0368 f^3)^2)),
      B_lateral(f)  = 1.25 B_vertical(f).

  ``a_w^2 = int |B|^2 P df`` over a one-sided PSD ``P``: a property of the process, not
  of the record length. This is the form :func:`ride_index` and
  :func:`ride_index_from_psd` compute.

Two conventions of the RMS form are in use (:data:`RIDE_INDEX_FORMS`, ``form=``):

* ``"amplitude"`` (the default, :data:`DEFAULT_FORM`): ``Wz = 4.42 a_w^0.3`` ([3]_ eq.
  3.1), also written ``(int 2 |B|^2 P df)^(1/6.67)`` with ``P`` in (cm/s^2)^2/Hz ([6]_):
  the factor 2 turns the mean square into the squared amplitude ``a^2 = 2 a_w^2`` that
  Sperling's per-component form takes, so a sinusoid gets the classic value;
* ``"rms"``: ``Wz = 3.98 a_w^0.3 = (int |B|^2 P df)^(1/6.67)``, the same integral without
  the factor 2 (the RMS in place of the amplitude), ``2^0.15 = 1.110`` times, 10 % lower.

And two bands (:data:`BANDS`, ``band=``): the analysis band of the other indices
(``"analysis"``, the default, :data:`DEFAULT_BAND`) or that band cut to Sperling's classic
0.5-30 Hz (``"classic"``: the band of [6]_, which sums 0.49-30.0 Hz; ``F(f)`` of the classic
form starts at 0.5 Hz, [2]_).

The two forms agree for a sinusoid: ``4.42 = 0.896 (100 sqrt(2) / 0.69)^0.3`` since
``B(f) ~ 0.69 (F(f) / f)^(1/3)`` over 1-10 Hz; :func:`ride_index` and
:func:`ride_index_sinusoid` differ by less than 2.4 % (vertical) and 3.1 % (lateral)
from 1 to 10 Hz, by less than 3.8 % (vertical) and 5.6 % (lateral) from 0.5 to 15 Hz, and
more above 20 Hz, where ``F = 1`` and ``B`` keep falling differently. The RMS form is also
written ``(int 2 |B|^2 P df)^(1/6.67)`` with ``P`` in (cm/s^2)^2/Hz: the same, since
``(2 a_w^2)^0.15 = (100 sqrt(2) a_w)^0.3 = 4.42 a_w^0.3`` (``a_w`` in m/s^2). Without the
factor 2 it would be ``3.98 a_w^0.3``, 10 % low.

Sources give ``|B(f)|`` only. :func:`weighting_response` returns the stable rational
function of ``s' = i f`` with that magnitude:
``B(s') = K (1.3824 s' + 0.25 s'^2) / (1 + 1.563 s' + 0.277 s'^2 + 0.0368 s'^3)``
(``1.3824 = sqrt(1.911)``), whose phase is a choice of this module.

Interpretation (:func:`sperling_scale`, ride quality of the vehicle, [1]_, [2]_): 1 very
good, 2 good, 3 satisfactory, 4 acceptable for running, 4.5 not acceptable for running,
5 dangerous. Passenger perception (:func:`sperling_comfort_scale`, [5]_ Table 4): 1 just
noticeable, 2 clearly noticeable, 2.5 more pronounced but not unpleasant, 3 strong,
irregular, but still tolerable, 3.25 very irregular, 3.5 extremely irregular, unpleasant,
4 extremely unpleasant, prolonged exposure harmful.

References
----------
.. [1] E. Sperling, C. Betzhold, "Beitrag zur Beurteilung des Fahrkomforts in
   Schienenfahrzeugen", Glasers Annalen 80 (1956) 314-320 (the original; not consulted,
   its formulas are taken from [2]_).
.. [2] V. K. Garg, R. V. Dukkipati, Dynamics of Railway Vehicle Systems, Academic Press,
   1984 (ride index Wz, frequency correction factor F(f), weighting B(f), ride-quality
   scale).
.. [3] J. Förstberg, Ride comfort and motion sickness in tilting trains, doctoral thesis,
   KTH Stockholm, 2000 (TRITA-FKT 2000:28), eq. (3.1): Wz = 4.42 a_w^0.3.
.. [4] K. V. Gangadharan et al., "Experimental and analytical ride comfort evaluation of a
   railway coach", eqs. (7)-(8): B(f) for vertical and 1.25 B(f) for lateral vibration.
.. [5] Urban Rail Transit 1 (2015), doi:10.1007/s40864-015-0007-8, Table 4 "Ride index
   (Wz) and passenger perception".
.. [6] janiex/SimulinkMatlab, ``Matlab/sperling.m``: ``Wz = (sum 2 Pxx B^2 df 10^4)^(1/6.67)``
   over the bins 4-246 of a 1000/8192 Hz grid (0.49-30.0 Hz), with ``Pxx`` the one-sided
   Welch PSD [(m/s^2)^2/Hz].
"""

from __future__ import annotations

__all__ = [
    "BANDS",
    "CLASSIC_BAND_HZ",
    "COMFORT_SCALE",
    "DEFAULT_BAND",
    "DEFAULT_FORM",
    "DIRECTIONS",
    "PARAMETERS",
    "RIDE_INDEX_FORMS",
    "RIDE_QUALITY_SCALE",
    "RideIndexForm",
    "SperlingWeighting",
    "band_limits",
    "combine_ride_indices",
    "parameters",
    "ride_index",
    "ride_index_form",
    "ride_index_from_psd",
    "ride_index_sinusoid",
    "sperling_comfort_scale",
    "sperling_scale",
    "weighting_response",
]

import math
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError, check_finite_positive
from .iso8041 import as_frequencies

#: ``numpy.trapezoid`` (numpy >= 2.0), ``numpy.trapz`` before it (numpy 1.26).
_trapezoid = np.trapezoid if hasattr(np, "trapezoid") else np.trapz  # type: ignore[attr-defined]  # noqa: NPY201

DIRECTIONS = ("vertical", "lateral")
"""The directions Sperling's weighting is defined for."""

_CLASSIC_FACTOR = 0.896  # Wz = 0.896 (a^3 F / f)^(1/10), a [cm/s^2] (Garg & Dukkipati)


@dataclass(frozen=True)
class SperlingWeighting:
    """Sperling-Betzhold weighting ``B(f)`` for one direction.

    ``B(s') = gain (num[0] s' + num[1] s'^2) / (1 + den[0] s' + den[1] s'^2 + den[2] s'^3)``
    with ``s' = i f`` [Hz].

    Attributes
    ----------
    direction : str
        ``"vertical"`` or ``"lateral"``.
    gain : float
        ``0.588`` vertical, ``1.25 * 0.588`` lateral [-].
    numerator : tuple of float
        ``(sqrt(1.911), 0.25)``.
    denominator : tuple of float
        ``(1.563, 0.277, 0.0368)``.
    correction_factor : tuple of (float, float, float, float, float)
        Classic ``F(f)``: ``(low coefficient, f_a, mid coefficient, f_b, high value)``:
        ``F = low f^2`` below ``f_a``, ``mid / f^2`` up to ``f_b``, ``high`` above.
    source : str
        Where the numbers come from.
    """

    direction: str
    gain: float
    numerator: tuple[float, float]
    denominator: tuple[float, float, float]
    correction_factor: tuple[float, float, float, float, float]
    source: str


_NUM = (math.sqrt(1.911), 0.25)
_DEN = (1.563, 0.277, 0.0368)
_B_SOURCE = (
    "B(f): Garg & Dukkipati (1984); Gangadharan et al. eqs. (7)-(8); F(f): Garg & Dukkipati (1984)"
)

PARAMETERS = MappingProxyType(
    {
        "vertical": SperlingWeighting(
            "vertical", 0.588, _NUM, _DEN, (0.325, 5.9, 400.0, 20.0, 1.0), _B_SOURCE
        ),
        "lateral": SperlingWeighting(
            "lateral", 1.25 * 0.588, _NUM, _DEN, (0.8, 5.4, 650.0, 26.0, 1.0), _B_SOURCE
        ),
    }
)
"""Sperling's weighting and correction factor by direction (read-only mapping)."""

@dataclass(frozen=True)
class RideIndexForm:
    """One convention of the RMS form ``Wz = factor a_w^exponent`` (``a_w`` in m/s^2).

    Attributes
    ----------
    name : str
        ``"amplitude"`` or ``"rms"``.
    factor : float
        [-].
    exponent : float
        [-].
    formula : str
        The form as its sources write it.
    source : str
        Where it comes from.
    """

    name: str
    factor: float
    exponent: float
    formula: str
    source: str


RIDE_INDEX_FORMS = MappingProxyType(
    {
        "amplitude": RideIndexForm(
            "amplitude",
            4.42,
            0.3,
            "Wz = 4.42 a_w^0.3 = (int 2 |B|^2 P df)^(1/6.67), P in (cm/s^2)^2/Hz",
            "Förstberg (2000) eq. (3.1); janiex/SimulinkMatlab Matlab/sperling.m (factor 2)",
        ),
        "rms": RideIndexForm(
            "rms",
            3.98,
            0.3,
            "Wz = 3.98 a_w^0.3 = (int |B|^2 P df)^(1/6.67), P in (cm/s^2)^2/Hz",
            "the integral form without the factor 2: 3.98 = 100^0.3 (cm/s^2 from m/s^2)",
        ),
    }
)
"""The conventions of the RMS form by name (read-only mapping)."""

DEFAULT_FORM = "amplitude"
"""The form used unless ``form=`` says otherwise: ``Wz = 4.42 a_w^0.3`` (Förstberg 2000),
the one that rates a sinusoid as Sperling's per-component form does."""

CLASSIC_BAND_HZ = (0.5, 30.0)
"""Sperling's classic band [Hz] (janiex/SimulinkMatlab ``sperling.m``: 0.49-30.0 Hz)."""

BANDS = ("analysis", "classic")
"""``"analysis"``: the band of the other indices; ``"classic"``: it cut to 0.5-30 Hz."""

DEFAULT_BAND = "analysis"
"""The band used unless ``band=`` says otherwise: the analysis band, as for Wb and Wk."""


def ride_index_form(form: str) -> RideIndexForm:
    """The :class:`RideIndexForm` named ``form`` ("amplitude" or "rms").

    Parameters
    ----------
    form : {"amplitude", "rms"}
        The convention of Sperling's RMS form (factor 4.42 or 3.98).

    Returns
    -------
    RideIndexForm
        The form's factor and exponent (``Wz = factor a_w^exponent``) and its source.

    Raises
    ------
    InputError
        For an unknown name.

    Examples
    --------
    >>> ride_index_form("rms").factor
    3.98
    """
    try:
        return RIDE_INDEX_FORMS[form]
    except (KeyError, TypeError):
        known = ", ".join(repr(n) for n in RIDE_INDEX_FORMS)
        raise InputError([("form", f"must be one of {known}, got {form!r}")]) from None


def band_limits(band: str, limits_hz: tuple[float, float]) -> tuple[float, float]:
    """The limits [Hz] over which Sperling's ``a_w`` is taken.

    Parameters
    ----------
    band : {"analysis", "classic"}
        ``"analysis"``: ``limits_hz`` itself; ``"classic"``: ``limits_hz`` cut to
        :data:`CLASSIC_BAND_HZ` (0.5-30 Hz).
    limits_hz : tuple of float
        The analysis band ``(f_lo, f_hi)`` [Hz].

    Returns
    -------
    tuple of float
        ``(f_lo, f_hi)`` [Hz] of Sperling's ``a_w``.

    Raises
    ------
    InputError
        For an unknown ``band``, or if the analysis band and 0.5-30 Hz do not overlap.

    Examples
    --------
    >>> band_limits("classic", (0.0, 80.0)), band_limits("analysis", (0.0, 80.0))
    ((0.5, 30.0), (0.0, 80.0))
    """
    lo, hi = (float(v) for v in limits_hz)
    if band == "analysis":
        return lo, hi
    if band == "classic":
        a, b = max(lo, CLASSIC_BAND_HZ[0]), min(hi, CLASSIC_BAND_HZ[1])
        if not a < b:
            raise InputError(
                [("band", f"the analysis band [{lo:g}, {hi:g}] Hz does not overlap "
                  f"Sperling's {CLASSIC_BAND_HZ[0]:g}-{CLASSIC_BAND_HZ[1]:g} Hz")]
            )
        return a, b
    known = ", ".join(repr(n) for n in BANDS)
    raise InputError([("band", f"must be one of {known}, got {band!r}")])


RIDE_QUALITY_SCALE = (
    (1.0, "very good"),
    (2.0, "good"),
    (3.0, "satisfactory"),
    (4.0, "acceptable for running"),
    (4.5, "not acceptable for running"),
    (5.0, "dangerous"),
)
"""Sperling's ride-quality scale (Garg & Dukkipati 1984): ``(Wz, meaning)`` anchors."""

COMFORT_SCALE = (
    (1.0, "just noticeable"),
    (2.0, "clearly noticeable"),
    (2.5, "more pronounced but not unpleasant"),
    (3.0, "strong, irregular, but still tolerable"),
    (3.25, "very irregular"),
    (3.5, "extremely irregular, unpleasant"),
    (4.0, "extremely unpleasant, prolonged exposure harmful"),
)
"""Passenger perception of Wz (Urban Rail Transit 2015, Table 4): ``(Wz, meaning)``."""


def parameters(direction: str) -> SperlingWeighting:
    """The :class:`SperlingWeighting` of ``direction`` ("vertical" or "lateral").

    Parameters
    ----------
    direction : {"vertical", "lateral"}
        Direction of the vibration.

    Returns
    -------
    SperlingWeighting
        The weighting's constants for that direction.

    Raises
    ------
    InputError
        For an unknown direction.

    Examples
    --------
    >>> parameters("lateral").gain
    0.735
    """
    try:
        return PARAMETERS[direction]
    except (KeyError, TypeError):
        known = ", ".join(repr(d) for d in DIRECTIONS)
        raise InputError(
            [("direction", f"unknown Sperling direction {direction!r}; known: {known}")]
        ) from None


def weighting_response(direction: str, f: ArrayLike) -> NDArray[np.complex128]:
    """Complex response of Sperling's weighting ``B`` at ``f`` [Hz].

    Parameters
    ----------
    direction : {"vertical", "lateral"}
        Direction of the vibration.
    f : float or array_like
        Frequencies [Hz], finite and > 0.

    Returns
    -------
    ndarray of complex, shape of ``f``
        ``B(i f)`` [-]; ``abs`` of it is the published ``B(f)``.

    References
    ----------
    Garg & Dukkipati (1984); Gangadharan et al. eqs. (7)-(8) (module docstring).

    Examples
    --------
    >>> print(f"{abs(weighting_response('vertical', 4.0)):.4f}")
    0.7728
    >>> print(f"{abs(weighting_response('lateral', 4.0)):.4f}")
    0.9660
    """
    w = parameters(direction)
    x = as_frequencies(f)
    s = 1j * x
    num = w.numerator[0] * s + w.numerator[1] * s * s
    den = 1.0 + w.denominator[0] * s + w.denominator[1] * s * s + w.denominator[2] * s**3
    return np.asarray(w.gain * num / den, dtype=complex)


def ride_index(a_w_rms: float, form: str = DEFAULT_FORM) -> float:
    """Sperling's ride index from the RMS of the Sperling-weighted acceleration.

    ``Wz = 4.42 a_w^0.3`` (``form="amplitude"``) or ``3.98 a_w^0.3`` (``form="rms"``): the
    RMS form, independent of record length.

    Parameters
    ----------
    a_w_rms : float
        RMS of the acceleration weighted by ``B`` of its direction [m/s^2], >= 0.
    form : {"amplitude", "rms"}
        Convention (:data:`RIDE_INDEX_FORMS`, module docstring).

    Returns
    -------
    float
        Wz [-].

    References
    ----------
    Förstberg (2000) eq. (3.1) (module docstring).

    Examples
    --------
    >>> round(ride_index(0.1), 3), round(ride_index(0.1, form="rms"), 3)
    (2.215, 1.995)
    """
    w = ride_index_form(form)
    a = check_finite_positive("a_w_rms", a_w_rms, allow_zero=True)
    return w.factor * a**w.exponent


def _psd_grid(
    f: ArrayLike, psd: ArrayLike, f_name: str = "f"
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    x = as_frequencies(f, f_name)
    if x.ndim != 1 or x.size < 2 or np.any(np.diff(x) <= 0):
        raise InputError(
            [(f_name, f"must be a 1-D strictly increasing grid of >= 2 frequencies, got {x!r}")]
        )
    try:
        p = np.asarray(psd, dtype=float)
    except (TypeError, ValueError):
        raise InputError([("psd", f"must be numbers, got {psd!r}")]) from None
    if p.shape != x.shape:
        raise InputError([("psd", f"must have the shape of {f_name} {x.shape}, got {p.shape}")])
    bad = ~(np.isfinite(p) & (p >= 0))
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        raise InputError([("psd", f"must be finite and >= 0, got {float(p[i])!r} at index {i}")])
    return x, p


def ride_index_from_psd(
    f: ArrayLike,
    psd: ArrayLike,
    direction: str,
    *,
    form: str = DEFAULT_FORM,
    limits_hz: tuple[float, float] | None = None,
) -> float:
    """Sperling's ride index of a stationary acceleration with one-sided PSD ``psd``.

    ``a_w^2 = int |B(f)|^2 P(f) df`` (trapezoidal rule on the grid), then
    ``Wz = 4.42 a_w^0.3`` (:func:`ride_index`).

    Parameters
    ----------
    f : array_like
        Strictly increasing frequencies [Hz], > 0.
    psd : array_like
        One-sided acceleration PSD over Hz at ``f`` [(m/s^2)^2/Hz], unweighted.
    direction : {"vertical", "lateral"}
        Which ``B`` to apply.
    form : {"amplitude", "rms"}
        Convention of the RMS form (:func:`ride_index`).
    limits_hz : tuple of float, optional
        Integrate over ``[f_lo, f_hi]`` [Hz] only (``P`` linear between grid points), e.g.
        ``band_limits("classic", (f[0], f[-1]))`` for 0.5-30 Hz; the whole grid by default.

    Returns
    -------
    float
        Wz [-].

    Examples
    --------
    A 4 Hz sinusoid of amplitude 1 m/s^2 has a_w = 0.7728 / sqrt(2); a narrow band
    around 4 Hz with that mean square gives nearly the same Wz:

    >>> f = np.linspace(3.99, 4.01, 201)
    >>> psd = np.full(f.size, 0.5 / 0.02)
    >>> round(ride_index_from_psd(f, psd, "vertical"), 3)
    3.687
    """
    parameters(direction)
    ride_index_form(form)
    x, p = _psd_grid(f, psd)
    if limits_hz is not None:
        lo, hi = (float(v) for v in limits_hz)
        lo, hi = max(lo, float(x[0])), min(hi, float(x[-1]))
        if not lo < hi:
            raise InputError(
                [("limits_hz", f"must overlap the grid [{x[0]:g}, {x[-1]:g}] Hz, "
                  f"got {tuple(limits_hz)!r}")]
            )
        inner = (x > lo) & (x < hi)
        x, p = np.concatenate([[lo], x[inner], [hi]]), np.concatenate(
            [[np.interp(lo, x, p)], p[inner], [np.interp(hi, x, p)]]
        )
    b = np.abs(weighting_response(direction, x))
    a_w = math.sqrt(float(_trapezoid(b * b * p, x)))
    return ride_index(a_w, form)


def _correction_factor(w: SperlingWeighting, f: float) -> float:
    low, fa, mid, fb, high = w.correction_factor
    if f <= fa:
        return low * f * f
    if f <= fb:
        return mid / (f * f)
    return high


def ride_index_sinusoid(amplitude: float, f: float, direction: str) -> float:
    """Sperling's classic ride index of one sinusoidal acceleration component.

    ``Wz = 0.896 (a^3 F(f) / f)^(1/10)`` with ``a`` the amplitude in cm/s^2.

    Parameters
    ----------
    amplitude : float
        Peak amplitude of the acceleration [m/s^2], >= 0.
    f : float
        Frequency [Hz], >= 0.5 Hz (the lower limit of ``F(f)`` in the sources).
    direction : {"vertical", "lateral"}
        Which ``F(f)`` to apply.

    Returns
    -------
    float
        Wz [-] of this component; combine several with :func:`combine_ride_indices`.

    References
    ----------
    Sperling & Betzhold (1956); Garg & Dukkipati (1984) (module docstring).

    Examples
    --------
    1 m/s^2 (100 cm/s^2) at 4 Hz, vertical: ``F = 0.325 * 16 = 5.2``,
    ``Wz = 0.896 (1e6 * 5.2 / 4)^0.1 = 3.662``:

    >>> round(ride_index_sinusoid(1.0, 4.0, "vertical"), 3)
    3.662
    """
    w = parameters(direction)
    a = check_finite_positive("amplitude", amplitude, allow_zero=True)
    fr = check_finite_positive("f", f)
    if fr < 0.5:
        raise InputError([("f", f"must be >= 0.5 Hz (range of F(f)), got {f!r}")])
    a_cm = 100.0 * a
    return _CLASSIC_FACTOR * (a_cm**3 * _correction_factor(w, fr) / fr) ** 0.1


def combine_ride_indices(values: ArrayLike) -> float:
    """Combine component ride indices: ``Wz = (sum Wz_i^10)^(1/10)``.

    Parameters
    ----------
    values : array_like
        Ride indices ``Wz_i`` [-] of the components, finite and >= 0.

    Returns
    -------
    float
        The combined ride index ``Wz`` [-].

    Raises
    ------
    InputError
        If ``values`` is empty or holds a value that is not a finite number >= 0.

    Examples
    --------
    >>> round(combine_ride_indices([2.0, 2.0]), 4)
    2.1435
    """
    try:
        v = np.asarray(values, dtype=float).ravel()
    except (TypeError, ValueError):
        raise InputError([("values", f"must be numbers, got {values!r}")]) from None
    if v.size == 0 or not np.all(np.isfinite(v) & (v >= 0)):
        raise InputError([("values", f"must be finite ride indices >= 0, got {v.tolist()!r}")])
    return float(np.sum(v**10) ** 0.1)


def _scale(wz: float, table: tuple[tuple[float, str], ...]) -> str:
    x = check_finite_positive("wz", wz, allow_zero=True)
    for anchor, text in table:
        if x <= anchor:
            return text
    return table[-1][1]


def sperling_scale(wz: float) -> str:
    """Ride quality of the vehicle for ride index ``wz`` (Sperling's scale).

    The sources give anchor values (1 very good, 2 good, 3 satisfactory, 4 acceptable
    for running, 4.5 not acceptable for running, 5 dangerous); ``wz`` gets the meaning of
    the smallest anchor it does not exceed, and "dangerous" above 4.5.

    Parameters
    ----------
    wz : float
        Sperling's ride index ``Wz`` [-], finite and >= 0.

    Returns
    -------
    str
        The meaning on the ride-quality scale (:data:`RIDE_QUALITY_SCALE`).

    Examples
    --------
    >>> sperling_scale(0.9), sperling_scale(2.5), sperling_scale(4.2), sperling_scale(6.0)
    ('very good', 'satisfactory', 'not acceptable for running', 'dangerous')
    """
    return _scale(wz, RIDE_QUALITY_SCALE)


def sperling_comfort_scale(wz: float) -> str:
    """Passenger perception of ride index ``wz`` (anchor values as in :func:`sperling_scale`).

    Parameters
    ----------
    wz : float
        Sperling's ride index ``Wz`` [-], finite and >= 0.

    Returns
    -------
    str
        The meaning on the comfort scale (:data:`COMFORT_SCALE`).

    Examples
    --------
    >>> sperling_comfort_scale(1.0), sperling_comfort_scale(3.1)
    ('just noticeable', 'very irregular')
    """
    return _scale(wz, COMFORT_SCALE)
