"""EN 12299 mean comfort, vertical direction, from a weighted RMS or a PSD.

EN 12299 ([1]_ 6.7.2, mean comfort standard method; 6.6.2-6.6.3) rates ride comfort by
``N_MV = 6 sqrt((a_XP95^Wd)^2 + (a_YP95^Wd)^2 + (a_ZP95^Wb)^2)`` with ``a_P95`` the 95th
percentile of the RMS values of the weighted acceleration [m/s^2] over consecutive 5-s
blocks. Its vertical part is ``N_VZ = 6 a_ZP95^Wb``. This module gives two estimates of
it, labelled as what they are:

* :func:`comfort_index_simplified`: ``6 a_wb`` with the overall Wb-weighted RMS in place of
  the 95th percentile, the common frequency-domain simplification. It is below the
  standard's value, since a 95th percentile of 5-s RMS values is above their mean;
* :func:`comfort_index_from_psd`: ``6 a_P95`` with ``a_P95`` estimated for a stationary
  Gaussian response from its Wb-weighted PSD (:func:`percentile_5s_rms`).

The Gaussian estimate. For a zero-mean stationary Gaussian ``x(t)`` with one-sided PSD
``P(f)`` [(m/s^2)^2/Hz] and autocovariance ``R(tau) = int_0^inf P(f) cos(2 pi f tau) df``,
the mean square over a block of length ``T``, ``m_T = (1/T) int_0^T x^2 dt``, has mean
``sigma^2 = R(0)`` and, because ``cov(x^2(t1), x^2(t2)) = 2 R(t1 - t2)^2`` for a Gaussian
process, variance ([3]_ ch. 8)::

    var[m_T] = (2 / T^2) int_0^T int_0^T R(t1 - t2)^2 dt1 dt2
             = (4 / T) int_0^T (1 - tau / T) R(tau)^2 dtau.

For ``T`` long against the correlation time this tends to ``(1/T) int_0^inf P(f)^2 df``
(the ``1 / (B_e T)`` law), which overestimates the variance of narrow-band responses (by
about 40 % for a 1 Hz resonance with 5 % damping and ``T = 5`` s); the exact form is used.
``m_T`` is a weighted sum of chi-square variables; it is approximated by the gamma
distribution with the same mean and variance (shape ``k = sigma^4 / var``, scale
``var / sigma^2``; Satterthwaite [4]_, Box [5]_), and ``a_P95 = sqrt(q-quantile of m_T)``.
Against Monte Carlo simulation of Gaussian records (tests) the estimate is within 0.3 % for
a broad-band response and about 1 % low for a lightly damped (5 %) mode, where the gamma
law's upper tail is slightly too light.
``R(tau)`` is computed by one FFT of ``P`` resampled (linearly) every ``1 / (60 T)`` Hz or
finer, a trapezoidal cosine transform with relative error ``(pi df tau)^2 / 6 < 5e-4`` at
the longest lag; the ``tau`` integral uses Simpson's rule on at least 32 points per period
of the highest frequency with nonzero PSD.

Comfort scale of ``N`` ([1]_ 6.7, as widely reproduced; the standard's text was not
reachable): ``N < 1`` very comfortable, ``1 <= N < 2`` comfortable, ``2 <= N < 4``
medium, ``4 <= N < 5`` uncomfortable, ``N >= 5`` very uncomfortable.

Weighting: ``wb=`` picks one of the two named parameter sets of Wb
(:data:`.iso8041.WB_VARIANTS`, :mod:`railride.comfort.iso8041`): ``"Wb"`` of ISO 8041 /
ISO 2631-4 ([2]_; the curve of ISO 8041-1 Annex B Table B.1), the default
(:data:`DEFAULT_WB`), or ``"Wb-en12299"`` (Q4 = 0.63, Q5 = Q6 = 0.8, K = 0.4 at DC), the set of
every public EN 12299 implementation found ([6]_). The EN 12299 text could not be read, so
which set it prints is not known here; ``"Wb"`` is the default because it is the one set
whose published table (Annex B) could be checked, it is the Wb of ISO 2631-4, the rail
part of ISO 2631, and the rest of railride (sweeps, designs, comfort maps) computes
``N = 6 a_wb`` with it. ``"Wb-en12299"`` reproduces comfpy and PyRidy; it is 0.922 to 1.133
times ``"Wb"`` between 4 and 16 Hz (``docs/comfort.md``). Both have K = 0.4 with the
upward step normalised to 1 at low frequency, ISO 8041's 1.024 at high frequency.

References
----------
.. [1] EN 12299:2009, Railway applications - Ride comfort for passengers - Measurement
   and evaluation, 6.6.2 (RMS values of weighted accelerations over 5-s blocks), 6.6.3
   (95th percentiles), 6.7.2 (mean comfort standard method), comfort scale of N.
   Superseded by EN 12299:2024 (not consulted).
.. [2] ISO 2631-4:2001, Annex A (Wb); ISO 8041-1:2017 (weighting parameters).
.. [3] J. S. Bendat, A. G. Piersol, Random Data: Analysis and Measurement Procedures,
   4th ed., Wiley, 2010, ch. 8 (variance of mean-square estimates).
.. [4] F. E. Satterthwaite, "An approximate distribution of estimates of variance
   components", Biometrics Bulletin 2 (1946) 110-114.
.. [5] G. E. P. Box, "Some theorems on quadratic forms applied in the study of analysis
   of variance problems, I", Annals of Mathematical Statistics 25 (1954) 290-302.
.. [6] tobias-bettinger/comfpy ``comfpy/filters.py``; ifs-rwth-aachen/PyRidy
   ``pyridy/processing/comfort.py``; janiex/SimulinkMatlab ``Matlab/env12299.m`` (ENV 12299).
"""

from __future__ import annotations

__all__ = [
    "BLOCK_DURATION",
    "COMFORT_CLASSES",
    "COMFORT_FACTOR",
    "DEFAULT_WB",
    "PERCENTILE",
    "RECORD_DURATION",
    "MeanComfort",
    "RmsPercentile",
    "TimeDomainComfort",
    "comfort_class",
    "comfort_index_from_psd",
    "comfort_index_simplified",
    "comfort_index_time_domain",
    "percentile_5s_rms",
]

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError, check_finite_positive
from .iso8041 import check_wb_variant, weighting_response

#: ``numpy.trapezoid`` (numpy >= 2.0), ``numpy.trapz`` before it (numpy 1.26).
_trapezoid = np.trapezoid if hasattr(np, "trapezoid") else np.trapz  # type: ignore[attr-defined]  # noqa: NPY201

COMFORT_FACTOR = 6.0
"""The factor 6 of ``N = 6 a_P95`` [-] (EN 12299:2009 6.7.2)."""

BLOCK_DURATION = 5.0
"""Length of the blocks whose RMS values are ranked [s] (EN 12299:2009 6.6.2)."""

PERCENTILE = 0.95
"""The percentile of the block RMS values used for mean comfort (EN 12299:2009 6.6.3)."""

DEFAULT_WB = "Wb"
"""The Wb parameter set of the EN 12299 indices unless ``wb=`` says otherwise: ISO 8041 /
ISO 2631-4 (module docstring; ``"Wb-en12299"`` is the set of public EN 12299 code)."""

COMFORT_CLASSES = (
    (1.0, "very comfortable"),
    (2.0, "comfortable"),
    (4.0, "medium"),
    (5.0, "uncomfortable"),
    (math.inf, "very uncomfortable"),
)
"""``(upper bound, class)``: ``N`` below the bound falls in the class (EN 12299:2009)."""

_POINTS_PER_PERIOD = 32


@dataclass(frozen=True)
class RmsPercentile:
    """Percentile of block RMS values of a stationary Gaussian process.

    Attributes
    ----------
    value : float
        The ``q`` quantile of the RMS over a block of ``duration`` [m/s^2].
    q : float
        The quantile (0.95 for EN 12299).
    duration : float
        Block length [s].
    mean_square : float
        Mean of the block mean square, the process variance [(m/s^2)^2].
    mean_square_variance : float
        Variance of the block mean square [(m/s^2)^4].
    gamma_shape : float
        Shape ``k`` of the gamma law fitted to the block mean square [-].
    label : str
        What the value is.
    """

    value: float
    q: float
    duration: float
    mean_square: float
    mean_square_variance: float
    gamma_shape: float
    label: str

    @property
    def rms(self) -> float:
        """Overall RMS, ``sqrt(mean_square)`` [m/s^2]."""
        return math.sqrt(self.mean_square)


@dataclass(frozen=True)
class MeanComfort:
    """EN 12299 vertical mean comfort ``N_VZ = 6 a_ZP95^Wb`` from a PSD.

    Attributes
    ----------
    value : float
        ``6 a_P95`` [-] with the Gaussian estimate of ``a_P95``.
    a_p95 : float
        Estimated 95th percentile of the 5-s RMS values of the Wb-weighted acceleration
        [m/s^2].
    a_wb_rms : float
        Overall RMS of the Wb-weighted acceleration [m/s^2].
    simplified : float
        ``6 a_wb_rms`` [-], the simplification of :func:`comfort_index_simplified`.
    label : str
        What ``value`` is.
    """

    value: float
    a_p95: float
    a_wb_rms: float
    simplified: float
    label: str

    @property
    def comfort_class(self) -> str:
        """EN 12299 class of ``value`` (:func:`comfort_class`)."""
        return comfort_class(self.value)


def comfort_index_simplified(awb_rms: float) -> float:
    """Simplified EN 12299 vertical mean comfort ``6 a_wb``.

    The overall RMS of the Wb-weighted vertical acceleration stands in for the 95th
    percentile of its 5-s RMS values, so the result is below the standard's ``N_VZ``.
    For Gaussian responses (:func:`comfort_index_from_psd`) the Gaussian estimate is 7 %
    higher for white acceleration over 0.2-40 Hz and 28-56 % higher for a single car body
    mode at 0.8-1.2 Hz with 5-30 % damping.

    Parameters
    ----------
    awb_rms : float
        Overall RMS of the Wb-weighted vertical acceleration [m/s^2], >= 0.

    Returns
    -------
    float
        ``6 awb_rms`` [-], labelled "simplified N_VZ" in reports.

    Examples
    --------
    >>> comfort_index_simplified(0.25)
    1.5
    """
    a = check_finite_positive("awb_rms", awb_rms, allow_zero=True)
    return COMFORT_FACTOR * a


def _grid(f: ArrayLike, psd: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    try:
        x = np.asarray(f, dtype=float)
    except (TypeError, ValueError):
        raise InputError([("f", f"must be frequencies [Hz], got {f!r}")]) from None
    if x.ndim != 1 or x.size < 2:
        raise InputError([("f", f"must be a 1-D grid of >= 2 frequencies [Hz], got {x!r}")])
    bad = ~(np.isfinite(x) & (x >= 0))
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        raise InputError([("f", f"must be finite and >= 0 [Hz], got {float(x[i])!r} at index {i}")])
    if np.any(np.diff(x) <= 0):
        i = int(np.flatnonzero(np.diff(x) <= 0)[0]) + 1
        raise InputError([("f", f"must be strictly increasing, got {float(x[i])!r} at index {i}")])
    try:
        p = np.asarray(psd, dtype=float)
    except (TypeError, ValueError):
        raise InputError([("psd", f"must be numbers, got {psd!r}")]) from None
    if p.shape != x.shape:
        raise InputError([("psd", f"must have the shape of f {x.shape}, got {p.shape}")])
    bad = ~(np.isfinite(p) & (p >= 0))
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        raise InputError([("psd", f"must be finite and >= 0, got {float(p[i])!r} at index {i}")])
    if not np.any(p > 0):
        raise InputError([("psd", "must not be zero everywhere")])
    return x, p


def _autocovariance_fft(
    f: NDArray[np.float64], p: NDArray[np.float64], duration: float, f_top: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``R(tau)`` on ``[0, duration]`` by FFT of ``P`` resampled on a uniform grid.

    ``P`` (linear between its grid points) is sampled every ``df`` (the finer of the
    grid's median spacing and ``1 / (60 T)``) and integrated by the trapezoidal rule, whose
    error at lag ``tau`` is of order ``(pi df tau)^2 / 6``, below 5e-4 for ``tau <= T``.
    The lags are spaced ``1 / (N df) <= 1 / (32 f_top)``.
    """
    df = min(float(np.median(np.diff(f))), 1.0 / (60.0 * duration))
    grid = np.arange(f[0], f[-1] + 0.5 * df, df)
    pg = np.interp(grid, f, p)
    pg[0] *= 0.5
    pg[-1] *= 0.5
    n = 1 << math.ceil(math.log2(max(grid.size, _POINTS_PER_PERIOD * f_top / df) + 1))
    dtau = 1.0 / (n * df)
    m = math.ceil(duration / dtau)
    m += m % 2  # Simpson: even number of intervals
    tau = np.arange(m + 1, dtype=np.float64) * dtau
    spec = np.fft.ifft(pg, n)[: m + 1] * n
    r = df * np.real(np.exp(2j * np.pi * grid[0] * tau) * spec)
    return tau, r


def _mean_square_variance(f: NDArray[np.float64], p: NDArray[np.float64], duration: float) -> float:
    """``var[m_T] = (4 / T) int_0^T (1 - tau / T) R(tau)^2 dtau``."""
    f_top = float(f[np.flatnonzero(p > 0)[-1]])
    tau, r = _autocovariance_fft(f, p, duration, f_top)
    w = 1.0 - tau / duration
    w[-1] = 0.0 if tau[-1] >= duration else w[-1]
    from scipy import integrate

    return float(4.0 / duration * integrate.simpson(np.clip(w, 0.0, None) * r * r, x=tau))


def percentile_5s_rms(
    f: ArrayLike, psd: ArrayLike, duration: float = BLOCK_DURATION, q: float = PERCENTILE
) -> RmsPercentile:
    """Quantile of block RMS values of a stationary Gaussian process with PSD ``psd``.

    EN 12299's ``a_P95``: the 95th percentile of the RMS values over consecutive 5-s
    blocks, estimated from the exact variance of the block mean square and a gamma fit
    (module docstring).

    Parameters
    ----------
    f : array_like
        Strictly increasing frequency grid [Hz], >= 0, fine enough to resolve ``psd``.
    psd : array_like
        One-sided PSD over Hz [(m/s^2)^2/Hz] of the (already weighted) acceleration,
        linear between grid points, zero outside the grid.
    duration : float
        Block length ``T`` [s].
    q : float
        Quantile, 0 < q < 1.

    Returns
    -------
    RmsPercentile
        ``.value`` is the estimate [m/s^2].

    References
    ----------
    EN 12299:2009 6.6; Bendat & Piersol (2010) ch. 8; Satterthwaite (1946) (module
    docstring).

    Examples
    --------
    Band-limited white noise, 1 (m/s^2)^2 over 0-10 Hz: ``B T = 50``, so the block mean
    square has a coefficient of variation of about ``1 / sqrt(50) = 0.14``:

    >>> r = percentile_5s_rms([0.0, 10.0], [0.1, 0.1])
    >>> round(r.rms, 3), round(math.sqrt(r.mean_square_variance) / r.mean_square, 3)
    (1.0, 0.141)
    >>> round(r.value, 3)
    1.115
    """
    x, p = _grid(f, psd)
    t = check_finite_positive("duration", duration)
    qq = check_finite_positive("q", q)
    if not qq < 1.0:
        raise InputError([("q", f"must be below 1, got {q!r}")])
    mean = float(_trapezoid(p, x))
    var = _mean_square_variance(x, p, t)
    shape = mean * mean / var
    from scipy import stats  # 0.7 s to import: only where the percentile is estimated

    quantile = float(stats.gamma.ppf(qq, shape, scale=var / mean))
    return RmsPercentile(
        value=math.sqrt(quantile),
        q=qq,
        duration=t,
        mean_square=mean,
        mean_square_variance=var,
        gamma_shape=shape,
        label=(
            f"{100 * qq:g}th percentile of {t:g}-s RMS values, Gaussian estimate "
            "(exact block mean-square variance, gamma fit)"
        ),
    )


def comfort_index_from_psd(
    f: ArrayLike,
    psd: ArrayLike,
    *,
    duration: float = BLOCK_DURATION,
    q: float = PERCENTILE,
    wb: str = DEFAULT_WB,
) -> MeanComfort:
    """EN 12299 vertical mean comfort ``N_VZ = 6 a_ZP95^Wb`` of a Gaussian response.

    Parameters
    ----------
    f : array_like
        Strictly increasing frequencies [Hz], > 0.
    psd : array_like
        One-sided PSD over Hz of the **unweighted** vertical acceleration
        [(m/s^2)^2/Hz]; Wb is applied here.
    duration, q : float
        Block length [s] and percentile of EN 12299 (5 s, 0.95).
    wb : {"Wb", "Wb-en12299"}
        Parameter set of Wb (module docstring); ``"Wb"`` (ISO 8041 / ISO 2631-4) by
        default.

    Returns
    -------
    MeanComfort
        ``.value`` with the Gaussian estimate of ``a_ZP95``, ``.simplified`` with the
        overall RMS.

    Examples
    --------
    >>> f = np.linspace(0.5, 20.0, 400)
    >>> psd = np.full(f.size, 0.01)
    >>> c = comfort_index_from_psd(f, psd)
    >>> round(c.a_wb_rms, 3), round(c.value, 2), c.comfort_class
    (0.379, 2.48, 'medium')
    >>> round(comfort_index_from_psd(f, psd, wb="Wb-en12299").a_wb_rms, 3)
    0.401
    """
    wb = check_wb_variant(wb)
    x, p = _grid(f, psd)
    w = np.abs(weighting_response(wb, x))
    pw = w * w * p
    r = percentile_5s_rms(x, pw, duration=duration, q=q)
    return MeanComfort(
        value=COMFORT_FACTOR * r.value,
        a_p95=r.value,
        a_wb_rms=r.rms,
        simplified=COMFORT_FACTOR * r.rms,
        label=f"N_VZ = 6 a_ZP95^Wb ({wb}) with a_ZP95 from {r.label}",
    )


def comfort_class(n: float) -> str:
    """EN 12299 comfort class of a comfort index ``n``.

    Parameters
    ----------
    n : float
        Mean comfort index ``N`` [-], finite and >= 0.

    Returns
    -------
    str
        The class of :data:`COMFORT_CLASSES` (``"very comfortable"`` below 1, ...,
        ``"very uncomfortable"`` from 5).

    Examples
    --------
    >>> [comfort_class(n) for n in (0.5, 1.0, 3.9, 4.0, 5.0)]
    ['very comfortable', 'comfortable', 'medium', 'uncomfortable', 'very uncomfortable']
    """
    x = check_finite_positive("n", n, allow_zero=True)
    for bound, name in COMFORT_CLASSES:
        if x < bound:
            return name
    return COMFORT_CLASSES[-1][1]


#: Length of a mean-comfort record [s] (EN 12299:2009 6.7.2: 5 min).
RECORD_DURATION = 300.0


@dataclass(frozen=True)
class TimeDomainComfort:
    """EN 12299 vertical mean comfort by the standard method, from a time history.

    Attributes
    ----------
    values : ndarray
        ``N_VZ = 6 a_ZP95^Wb`` of each complete 5-min record [-].
    block_rms : ndarray
        RMS of the Wb-weighted acceleration over each 5-s block [m/s^2].
    records : int
        Number of complete records.
    label : str
    """

    values: NDArray[np.float64]
    block_rms: NDArray[np.float64]
    records: int
    label: str

    @property
    def mean(self) -> float:
        """Mean of ``values`` over the records [-]."""
        return float(np.mean(self.values))


def comfort_index_time_domain(
    acceleration: ArrayLike,
    fs: float,
    *,
    periodic: bool = False,
    block: float = BLOCK_DURATION,
    record: float = RECORD_DURATION,
    q: float = PERCENTILE,
    wb: str = DEFAULT_WB,
) -> TimeDomainComfort:
    """EN 12299 vertical mean comfort ``N_VZ = 6 a_ZP95^Wb``, standard method.

    The vertical acceleration is Wb-weighted by the digital filter of
    :func:`.iso8041.apply_weighting`, cut into consecutive 5-s blocks whose RMS values
    are ranked within each 5-min record; ``a_ZP95`` is their 95th percentile (linear
    interpolation between order statistics, ``numpy.quantile``), one ``N`` per record.

    Parameters
    ----------
    acceleration : array_like
        Unweighted vertical acceleration [m/s^2], sampled at ``fs``.
    fs : float
        Sample rate [Hz]; the digital Wb needs more than 200 Hz.
    periodic : bool
        The record is one period of a periodic signal (a simulation on a periodic
        generated track): the filter is then started in its steady state by running it
        over the record's last 20 s first, so no start-up transient enters the blocks.
    block, record, q : float
        5 s, 300 s and 0.95 by the standard.
    wb : {"Wb", "Wb-en12299"}
        Parameter set of Wb (module docstring); ``"Wb"`` by default.

    Returns
    -------
    TimeDomainComfort
        ``N_VZ`` [-] of each complete record, the Wb-weighted RMS [m/s^2] of every
        5-s block, and the number of records.

    Raises
    ------
    InputError
        If the history is shorter than one record.
    """
    from .iso8041 import apply_weighting

    wb = check_wb_variant(wb)
    a = np.asarray(acceleration, dtype=float)
    fs = check_finite_positive("fs", fs)
    n_block = round(block * fs)
    per_record = round(record / block)
    n_rec = a.size // (n_block * per_record)
    if n_rec < 1:
        raise InputError(
            [("length", f"a history of {a.size / fs:g} s is shorter than one EN 12299 record "
              f"of {record:g} s")]
        )
    if periodic:
        lead = min(a.size, round(20.0 * fs))
        weighted = apply_weighting(wb, np.concatenate([a[-lead:], a]), fs)[lead:]
    else:
        weighted = apply_weighting(wb, a, fs)
    used = weighted[: n_rec * per_record * n_block].reshape(n_rec * per_record, n_block)
    block_rms = np.sqrt(np.mean(used**2, axis=1))
    p95 = np.quantile(block_rms.reshape(n_rec, per_record), q, axis=1)
    return TimeDomainComfort(
        values=COMFORT_FACTOR * p95,
        block_rms=block_rms,
        records=int(n_rec),
        label=(
            f"N_VZ = 6 a_ZP95^Wb ({wb}), standard method: {100 * q:g}th percentile of {block:g}-s "
            f"RMS values in each {record:g}-s record"
        ),
    )
