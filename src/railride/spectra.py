"""Response PSD and RMS over an explicit band, with converged quadrature.

The acceleration PSD of an output with transfer ``H`` (displacement per unit track
amplitude) follows [1]_ eq. (19), ``G_a(omega) = omega^4 G(omega) |H(omega)|^2``, in the
paper's convention ``sigma^2 = (1/pi) int G_a domega`` (eq. 20). The one-sided PSD over Hz
is ``P(f) = 2 G_a(2 pi f)`` [(m/s^2)^2/Hz].

The integral is taken over a band that is always explicit (:class:`Band`). Quadrature is
of Filon type: ``|H|^2`` is a sum over pairs of axles of ``T_a conj(T_b) exp(i omega
(x_a - x_b) / V)``, the axle transfer functions ``T_a`` smooth but for the resonances, the
phase factors oscillatory; on panels that are a fixed fraction of the frequency (so that
they resolve the resonances, not the filter), the products ``T_a conj(T_b)`` are taken by
their interpolant on 8 Gauss-Legendre nodes and integrated exactly against ``omega^4 G``
and the phase factors (weights per speed, kept). The transfer functions come from their
pole-residue form (:func:`railride.response.modal_transfer`, checked against pivoted
dense solves; the sparse elimination where the form is refused). The panels are halved
until two successive results agree to ``rtol``, and the difference is the error
estimate (``docs/performance.md``, "One design").

References
----------
.. [1] M. Dumitriu, "Vertical suspension damping optimization on the running behaviour
   criterion of the railway vehicle", eqs. (17)-(20).
"""

from __future__ import annotations

__all__ = [
    "BANDS",
    "BOGIE_PITCH_NOTE",
    "DEFAULT_BAND",
    "MAX_FREQUENCY_HZ",
    "PAPER_BAND",
    "AccelerationPsd",
    "Band",
    "RmsResult",
    "acceleration_psd",
    "get_band",
    "quadrature_nodes",
    "rms",
    "validity_share",
]

import dataclasses
import functools
import math
import sys
import threading
import warnings
from collections import OrderedDict
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import response as _response
from .errors import (
    ConvergenceWarning,
    InputError,
    NonFiniteResultError,
    TrackValidityWarning,
    WorkLimitError,
    check_finite_positive,
    check_speed,
    check_work,
    resolve_speed,
)
from .model import LinearModel, _ResultMixin, build_model
from .response import (
    _GENERAL,
    MODAL_RTOL,
    _eigen_one,
    _flat_matrices,
    _rows_at,
    _sorted_unique,
    axle_inputs,
    axle_transfer_rows,
    check_filtering,
    check_positions,
    modal_transfer,
    pole_residue,
    scratch,
)
from .track import TrackSpectrum, paper_track
from .vehicle import Vehicle

if TYPE_CHECKING:
    from matplotlib.axes import Axes

#: A frequency weighting: ``W(f)`` at frequencies ``f`` [Hz].
Weighting = Callable[[NDArray[np.float64]], Any]

BOGIE_PITCH_NOTE = (
    "the bogie pitch acceleration has no finite RMS over an unbounded band: with a "
    "Kelvin-Voigt primary damper its PSD falls only like 1/f at high frequency, so its "
    "RMS grows like sqrt(ln f_max); the value holds for the stated band only"
)


def _optional(name: str, value: float | None) -> float | None:
    if value is None:
        return None
    return check_finite_positive(name, value)


#: Highest frequency of any band [Hz]. The rigid and beam models of railride have no
#: modes above a few tens of Hz; above 1 kHz wheelset and track dynamics that they leave
#: out govern the response (``docs/reliability.md``).
MAX_FREQUENCY_HZ = 1000.0


@dataclass(frozen=True)
class Band:
    """An integration band in frequency and/or wavelength.

    The band at speed ``V`` is ``[max(f_min, V / wavelength_max), min(f_max, V /
    wavelength_min)]`` [Hz]. An upper limit (``f_max`` or ``wavelength_min``) is required:
    the bogie pitch acceleration has no finite RMS without one.

    railride's default is :data:`DEFAULT_BAND`, 0.4-80 Hz; :data:`PAPER_BAND` is the band
    that reproduces the reference paper; :func:`get_band` gives every named band
    (``docs/band.md``).

    Parameters
    ----------
    f_min : float
        Lower frequency [Hz], >= 0.
    f_max : float, optional
        Upper frequency [Hz].
    wavelength_min : float, optional
        Shortest track wavelength [m].
    wavelength_max : float, optional
        Longest track wavelength [m].
    clip_to_validity : bool
        Intersect the band with the wavelength range that the track spectrum's source
        states (``TrackSpectrum.valid_wavelength_range``) instead of warning that it
        reaches outside it (:meth:`limits`).
    name : str, optional
        The band's name (``"default"``, ``"paper"``, ...), for result files; not compared.

    Examples
    --------
    >>> Band(f_max=20.0).limits(speed=50.0)
    (0.0, 20.0)
    >>> Band(wavelength_min=1.0, wavelength_max=100.0).limits(speed=50.0)
    (0.5, 50.0)
    >>> DEFAULT_BAND.limits(speed=120 / 3.6)
    (0.4, 80.0)
    """

    f_min: float = 0.0
    f_max: float | None = None
    wavelength_min: float | None = None
    wavelength_max: float | None = None
    clip_to_validity: bool = False
    name: str | None = dataclasses.field(default=None, compare=False)

    def __post_init__(self) -> None:
        problems: list[tuple[str, str]] = []
        for name in ("f_min", "f_max", "wavelength_min", "wavelength_max"):
            value = getattr(self, name)
            if value is None:
                continue
            try:
                check_finite_positive(name, value, allow_zero=(name == "f_min"))
            except InputError as err:
                problems.extend(err.problems)
        if not problems and self.f_max is not None and self.f_max > MAX_FREQUENCY_HZ:
            problems.append(("f_max", f"must be at most {MAX_FREQUENCY_HZ:g} Hz, the highest "
                             f"frequency railride integrates to, got {self.f_max!r}"))
        if not problems:
            if self.f_max is None and self.wavelength_min is None:
                problems.append(("f_max", "give an upper limit: f_max or wavelength_min"))
            if self.f_max is not None and self.f_min >= self.f_max:
                problems.append(
                    ("f_min", f"must be below f_max ({self.f_max!r} Hz), got {self.f_min!r}")
                )
            if (
                self.wavelength_min is not None
                and self.wavelength_max is not None
                and self.wavelength_min >= self.wavelength_max
            ):
                problems.append(
                    (
                        "wavelength_min",
                        f"must be below wavelength_max ({self.wavelength_max!r} m), "
                        f"got {self.wavelength_min!r}",
                    )
                )
        if problems:
            raise InputError(problems)

    def limits(self, speed: float, track: TrackSpectrum | None = None) -> tuple[float, float]:
        """``(f_lo, f_hi)`` [Hz] at speed ``speed`` [m/s].

        With ``track``, the band is checked against the wavelengths its source states
        (``track.valid_wavelength_range``): with ``clip_to_validity`` it is intersected
        with them; otherwise, where the band reaches outside them, the limits stand (the
        spectrum's formula is extended analytically) and a :class:`TrackValidityWarning`
        names the spectrum, the range and the share of the band's track variance that
        lies outside it (:func:`validity_share`).

        Parameters
        ----------
        speed : float
            Speed [m/s].
        track : TrackSpectrum, optional
            The track whose valid wavelengths the band is checked against.

        Returns
        -------
        tuple of float
            ``(f_lo, f_hi)`` [Hz].
        """
        return self.limits_at([speed], track)[0]

    def limits_at(
        self, speeds: ArrayLike, track: TrackSpectrum | None = None
    ) -> list[tuple[float, float]]:
        """:meth:`limits` at each of ``speeds`` [m/s], with at most one warning.

        The :class:`TrackValidityWarning`, if any, names the speed with the largest share
        of the track variance outside the valid range.

        Parameters
        ----------
        speeds : array_like
            Speeds [m/s].
        track : TrackSpectrum, optional
            The track whose valid wavelengths the band is checked against.

        Returns
        -------
        list of tuple of float
            ``(f_lo, f_hi)`` [Hz] at each speed.
        """
        vs = [check_speed(v) for v in np.atleast_1d(np.asarray(speeds))]
        out = [self._raw_limits(v) for v in vs]
        if track is None:
            return out
        lam_lo, lam_hi = track.valid_wavelength_range
        worst: tuple[float, float] | None = None
        for i, v in enumerate(vs):
            lo, hi = out[i]
            v_lo = 0.0 if math.isinf(lam_hi) else v / lam_hi
            v_hi = math.inf if lam_lo == 0 else v / lam_lo
            if self.clip_to_validity:
                lo, hi = max(lo, v_lo), min(hi, v_hi)
                if not lo < hi:
                    raise InputError([(
                        "band",
                        f"has no part inside the valid wavelengths of track {track.name!r} "
                        f"({_range_text(track)}) at {v * 3.6:g} km/h ({self})",
                    )])
                out[i] = (lo, hi)
            elif lo < v_lo or hi > v_hi:
                share = validity_share(track, (lo, hi), v)
                if share > 0 and (worst is None or share > worst[0]):
                    worst = (share, v)
        if worst is not None:
            speed = worst[1] if len(vs) > 1 else None
            warnings.warn(validity_message(track, worst[0], speed), TrackValidityWarning,
                          stacklevel=3)
        return out

    def _raw_limits(self, speed: float) -> tuple[float, float]:
        lo = float(self.f_min)
        if self.wavelength_max is not None:
            lo = max(lo, speed / self.wavelength_max)
        hi = math.inf if self.f_max is None else float(self.f_max)
        if self.wavelength_min is not None:
            hi = min(hi, speed / self.wavelength_min)
        if not lo < hi:
            raise InputError(
                [("band", f"is empty at {speed * 3.6:g} km/h: [{lo:g}, {hi:g}] Hz ({self})")]
            )
        if hi > MAX_FREQUENCY_HZ * (1 + 1e-12):
            raise InputError([(
                "band",
                f"reaches {hi:.4g} Hz at {speed * 3.6:g} km/h ({self}), above "
                f"{MAX_FREQUENCY_HZ:g} Hz, the highest frequency railride integrates to; "
                "raise the shortest wavelength (--lambda-min) or give --f-max",
            )])
        return lo, hi

    def with_upper_limit(self, f_hi: float) -> Band:
        """The same band with its upper limit replaced by ``f_max = f_hi`` [Hz].

        Parameters
        ----------
        f_hi : float
            The new upper limit [Hz]; the shortest wavelength is dropped.

        Returns
        -------
        Band
            An unnamed copy.
        """
        return dataclasses.replace(self, f_max=float(f_hi), wavelength_min=None, name=None)

    def describe(self) -> dict[str, float | str | bool | None]:
        """The name and the four limits, for result files.

        Returns
        -------
        dict
            ``name``, ``f_min_hz``, ``f_max_hz`` [Hz], ``wavelength_min_m``,
            ``wavelength_max_m`` [m] (``None`` where not set) and ``clip_to_validity``.
        """
        return {
            "name": self.name,
            "f_min_hz": self.f_min,
            "f_max_hz": self.f_max,
            "wavelength_min_m": self.wavelength_min,
            "wavelength_max_m": self.wavelength_max,
            "clip_to_validity": self.clip_to_validity,
        }

    def __str__(self) -> str:
        parts = []
        if self.f_max is not None:
            parts.append(f"{self.f_min:g}-{self.f_max:g} Hz")
        else:
            parts.append(f"f >= {self.f_min:g} Hz")
        lmin, lmax = self.wavelength_min, self.wavelength_max
        if lmin is not None and lmax is not None:
            parts.append(f"wavelength {lmin:g}-{lmax:g} m")
        elif lmin is not None:
            parts.append(f"wavelength >= {lmin:g} m")
        elif lmax is not None:
            parts.append(f"wavelength <= {lmax:g} m")
        text = ", ".join(parts)
        if self.clip_to_validity:
            text += ", clipped to the track's valid wavelengths"
        return f"{self.name} band ({text})" if self.name else text


def _range_text(track: TrackSpectrum) -> str:
    lam_lo, lam_hi = track.valid_wavelength_range
    hi = "inf" if math.isinf(lam_hi) else f"{lam_hi:g}"
    return f"wavelengths {lam_lo:g} to {hi} m"


def validity_share(track: TrackSpectrum, limits_hz: tuple[float, float], speed: float) -> float:
    """Share of the track variance in a band that lies outside the spectrum's valid range.

    ``1 - var(band ∩ valid) / var(band)``, the variances ``(1/pi) int S dOmega`` of the
    track profile over wave numbers ``Omega = 2 pi f / V`` for ``f`` in ``limits_hz``
    [Hz] at speed ``speed`` [m/s].

    Parameters
    ----------
    track : TrackSpectrum
        The spectrum, with its stated valid wave numbers.
    limits_hz : tuple of float
        The band ``(f_lo, f_hi)`` [Hz].
    speed : float
        Speed [m/s].

    Returns
    -------
    float
        The share, in [0, 1] (0 where the band's track variance is 0).
    """
    k_lo, k_hi = (2 * math.pi * f / speed for f in limits_hz)
    v_lo, v_hi = track.valid_wavenumber_range
    total = track.variance(k_lo, k_hi)
    if not total > 0:
        return 0.0
    a, b = max(k_lo, v_lo), min(k_hi, v_hi)
    inside = track.variance(a, b) if a < b else 0.0
    return float(min(max(1.0 - inside / total, 0.0), 1.0))


def validity_message(track: TrackSpectrum, share: float, speed: float | None = None) -> str:
    """The one-line text of a :class:`TrackValidityWarning`."""
    at = "" if speed is None else f" (worst at {speed * 3.6:g} km/h)"
    return (
        f"track {track.name!r}: the band{at} reaches outside the {_range_text(track)} "
        f"that its source states; {100 * share:.3g} % of the band's track variance lies "
        "there, on the formula's analytic extension (--strict-validity, or "
        "Band(clip_to_validity=True), clips the band instead)"
    )


#: railride's default band: 0.4-80 Hz. The lower edge is the band-limiting high-pass of
#: the ISO 8041 / EN 12299 weightings (f1 = 0.4 Hz); the upper edge is the top of ISO
#: 2631-1's range for comfort (80 Hz). See ``docs/band.md``.
DEFAULT_BAND = Band(f_min=0.4, f_max=80.0, name="default")

#: The band that reproduces the reference paper, which states none: f >= 0 and track
#: wavelengths >= 1.5 m (``docs/band.md`` shows the search). For the reproduction only.
PAPER_BAND = Band(f_min=0.0, wavelength_min=1.5, name="paper")

#: Named bands, by :func:`get_band` and the command line's ``--band``.
BANDS: Mapping[str, Band] = MappingProxyType({
    "default": DEFAULT_BAND,
    "paper": PAPER_BAND,
    # ISO 2631-1:1997, clause 1: 0.5 Hz to 80 Hz for health, comfort and perception
    "iso2631": Band(f_min=0.5, f_max=80.0, name="iso2631"),
    # the band-limiting filters of the Wb / Wd weightings, ISO 8041 / EN 12299
    "en12299": Band(f_min=0.4, f_max=100.0, name="en12299"),
    # the classic band of Sperling's ride index (docs/comfort.md)
    "sperling": Band(f_min=0.5, f_max=30.0, name="sperling"),
})


def get_band(name: str) -> Band:
    """The named band ``name`` (:data:`BANDS`), or :class:`InputError` listing them.

    Parameters
    ----------
    name : {"default", "paper", "iso2631", "en12299", "sperling"}
        The band's name.

    Returns
    -------
    Band
        The band.
    """
    try:
        return BANDS[name]
    except KeyError:
        raise InputError(
            [("band", f"must be one of {', '.join(BANDS)}, got {name!r}")]
        ) from None


_GAUSS_ORDER = 8
_REL_WIDTH = 0.04  # panel width / frequency in the resonance region, level 0
_MIN_WIDTH = 0.02  # Hz, level 0
_NO_FILTER_MAX_WIDTH = 1.0  # Hz, level 0


def quadrature_nodes(
    f_lo: float,
    f_hi: float,
    max_width: float,
    level: int = 0,
    breakpoints: ArrayLike = (),
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Gauss-Legendre nodes and weights on ``[f_lo, f_hi]`` [Hz].

    Panel width ``h(f) = clip(0.04 f, 0.02 Hz, max_width) / 2**level``: a fixed fraction
    of the frequency (resolving a resonance of damping ratio ``zeta`` with about
    ``zeta / 0.04 * 2**level * 8`` nodes over its half-power width), capped by
    ``max_width`` (a fraction of the filter period). Eight nodes per panel.

    ``breakpoints`` [Hz] are added as panel edges (so that an integrand cut off there,
    such as a band limit that differs between speeds, is still integrated panel by panel).

    Parameters
    ----------
    f_lo, f_hi : float
        The interval [Hz].
    max_width : float
        The widest panel at level 0 [Hz].
    level : int
        Each level halves the panels (may be negative).
    breakpoints : array_like
        Extra panel edges [Hz].

    Returns
    -------
    f, w : ndarray
        Nodes [Hz] and weights [Hz]; ``sum(w * g(f))`` approximates ``int g df``.
    """
    bp = np.asarray(breakpoints, dtype=float).ravel()
    if bp.size:
        return _gauss_nodes(panel_edges(f_lo, f_hi, max_width, level, bp))
    nodes, weights = _cached_nodes(float(f_lo), float(f_hi), float(max_width), int(level))
    return nodes.copy(), weights.copy()


_LEGENDRE = np.polynomial.legendre.leggauss(_GAUSS_ORDER)


def _gauss_nodes(e: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Gauss-Legendre nodes and weights on the panels between the edges ``e`` [Hz]."""
    x, w = _LEGENDRE
    half = 0.5 * np.diff(e)
    mid = 0.5 * (e[1:] + e[:-1])
    nodes = (mid[:, None] + half[:, None] * x[None, :]).ravel()
    weights = (half[:, None] * w[None, :]).ravel()
    return nodes, weights


@functools.lru_cache(maxsize=64)
def _cached_nodes(
    f_lo: float, f_hi: float, max_width: float, level: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """:func:`quadrature_nodes` without breakpoints, kept per arguments (read-only)."""
    nodes, weights = _gauss_nodes(panel_edges(f_lo, f_hi, max_width, level))
    nodes.flags.writeable = False
    weights.flags.writeable = False
    return nodes, weights


def panel_edges(
    f_lo: float,
    f_hi: float,
    max_width: float,
    level: int = 0,
    breakpoints: ArrayLike = (),
) -> NDArray[np.float64]:
    """Panel edges [Hz] of :func:`quadrature_nodes` (same arguments)."""
    scale = 2.0**-level
    rel, hmin, hmax = _REL_WIDTH * scale, _MIN_WIDTH * scale, min(max_width, 1e9) * scale
    hmax = max(hmax, hmin)
    f1 = hmin / rel  # below: uniform hmin
    f2 = hmax / rel  # above: uniform hmax
    edges = [np.arange(0.0, min(f1, f_hi) + hmin, hmin)]
    if f_hi > f1:
        n_geo = math.ceil(math.log(min(f2, f_hi) / f1) / math.log1p(rel)) + 1
        edges.append(f1 * (1.0 + rel) ** np.arange(n_geo))
    if f_hi > f2:
        edges.append(np.arange(f2, f_hi + hmax, hmax))
    e = np.concatenate([*edges, np.asarray(breakpoints, dtype=float).ravel()])
    e = _sorted_unique(np.concatenate([[f_lo, f_hi], e[(e > f_lo) & (e < f_hi)]]))
    # merge slivers left by the clipping into their neighbours
    keep = np.concatenate([[True], np.diff(e) > 1e-9 * max(f_hi, 1.0)])
    e = e[keep]
    e[-1] = f_hi
    return e


def node_count(f_lo: float, f_hi: float, max_width: float, level: int = 0) -> float:
    """An upper estimate of the nodes of :func:`quadrature_nodes`, without building them."""
    scale = 2.0**-level
    rel, hmin, hmax = _REL_WIDTH * scale, _MIN_WIDTH * scale, min(max_width, 1e9) * scale
    hmax = max(hmax, hmin)
    f1, f2 = hmin / rel, hmax / rel
    n = min(f1, f_hi) / hmin
    if f_hi > f1:
        n += math.log(min(f2, f_hi) / f1) / math.log1p(rel) + 1
    if f_hi > f2:
        n += (f_hi - f2) / hmax
    return _GAUSS_ORDER * (n + 2)


#: Estimated cost of one quadrature node per design and degree of freedom [s] (about
#: twice what ``bench/`` measures, so that the estimate errs on the safe side).
_SECONDS_PER_NODE_DOF = 1e-6
#: Working memory per quadrature node [bytes]: nodes, weights and their products.
_BYTES_PER_NODE = 160


def _check_quadrature_work(n_nodes: float, n_design: int, n_dof: int,
                           bytes_per_node: float = _BYTES_PER_NODE) -> None:
    check_work(
        f"the RMS quadrature over the band ({n_nodes:.3g} nodes"
        + (f" for {n_design} designs)" if n_design > 1 else ")"),
        n_bytes=n_nodes * bytes_per_node,
        seconds=n_nodes * n_design * n_dof * _SECONDS_PER_NODE_DOF,
        change="narrow the band (--f-max, --lambda-min) or lower the speed",
    )


def filter_period(speed: float, axle_positions: NDArray[np.float64]) -> float:
    """Shortest period in frequency of the geometric filter, ``V / L_max`` [Hz]."""
    span = float(np.ptp(axle_positions)) if axle_positions.size > 1 else 0.0
    return speed / span if span > 0 else math.inf


# -- Filon quadrature of the mean squares ---------------------------------------------------
#
# ``|H|^2`` at the output of a design is a sum over pairs of axles ``(a, b)`` of
# ``T_a conj(T_b) exp(i omega (x_a - x_b) / V)``: the axle transfer functions ``T_a`` carry
# the resonances and are smooth elsewhere; the phase factors are the geometric filter,
# oscillatory with periods ``V / (x_a - x_b)`` in frequency. On each panel the products
# ``T_a conj(T_b)`` are taken by their degree-7 interpolant on the panel's 8 Gauss-Legendre
# nodes, and that interpolant is integrated exactly against ``2 omega^4 G(omega)
# exp(i omega Delta / V)`` (Filon-type weights, built with 16-point Gauss-Legendre on
# sub-intervals of at most one period of the fastest phase factor). The nodes need follow
# the resonances only: panels of ``max(0.04 f, 0.02 Hz) / 2**level``.

#: Widest panel [Hz]: none, the panels carry the transfer functions, not the filter (a
#: resonance of damping ratio zeta is as wide, relative to its frequency, at any frequency).
_FILON_MAX_WIDTH = math.inf
#: First level of :func:`converged_mean_square` (panels 4 times those of level 0).
_START_LEVEL = -2
#: Gauss-Legendre nodes per sub-interval of the weights, and the longest sub-interval in
#: periods of the fastest phase factor.
_SUB_ORDER = 16
_SUB_CYCLES = 1.0
#: Relative rounding of the quadrature (products, sums): the smallest error reported.
_ROUNDING = 64 * float(np.finfo(float).eps)
#: Filon rules kept (per band limits, level, speed, axles and filtering mode), each of at
#: most _RULE_CACHE_MAX_BYTES (about 0.1-0.2 MB at the levels one design needs), at most
#: _RULE_CACHE_SIZE of them and _CACHE_TOTAL_BYTES in all (a study of 24 speeds on two
#: levels needs 48 rules; the plans, pairs of rules, take as much again).
_RULE_CACHE_SIZE = 128
_RULE_CACHE_MAX_BYTES = 1 << 20
_CACHE_TOTAL_BYTES = 32 << 20
_SUB_X, _SUB_W = np.polynomial.legendre.leggauss(_SUB_ORDER)
#: ``legvander(t, 7) @ _TO_LAGRANGE``: the Lagrange basis of the 8 Gauss nodes at ``t``.
_TO_LAGRANGE = np.linalg.inv(np.polynomial.legendre.legvander(_LEGENDRE[0], _GAUSS_ORDER - 1))


@dataclass(frozen=True)
class _Rule:
    """A Filon rule on one level (read-only arrays).

    ``hermitian[f]`` is the Hermitian matrix of weights of node ``f``: ``sum_f T(f)
    hermitian[f] T(f)^H`` is the mean square of an output whose axle transfer functions
    at the nodes are ``T(f)`` (a row over the axles). For the geometric filter its entry
    ``(a, b)`` integrates the Lagrange basis function of the node against ``2 omega^4
    G(omega) exp(i omega (x_a - x_b) / V)``; for the other filtering modes against ``2
    omega^4 G(omega) u_a conj(u_b)``. ``sub_psd`` is the track PSD at the sub-nodes
    ``sub_omega`` that the weights were built with (a rule is reused only for the same
    values). ``diagonal`` holds ``|hermitian[f, a, a]|``: the scale of a mean square
    without the cancellation between the axles (see :func:`_filon_mean_squares`).
    """

    f: NDArray[np.float64]
    omega: NDArray[np.float64]
    hermitian: NDArray[np.complex128]
    sub_omega: NDArray[np.float64]
    sub_psd: NDArray[np.float64]
    diagonal: NDArray[np.float64]


_RULES: OrderedDict[tuple[Any, ...], _Rule] = OrderedDict()
_RULES_LOCK = threading.Lock()


@functools.lru_cache(maxsize=16)
def _sub_basis(n_sub: int) -> tuple[NDArray[np.float64], NDArray[np.float64],
                                     NDArray[np.float64]]:
    """Sub-nodes ``t`` and weights on ``[-1, 1]`` cut in ``n_sub`` equal sub-intervals of
    :data:`_SUB_ORDER` Gauss-Legendre nodes, and the Lagrange basis of the panel's 8 nodes
    there, ``(n_sub * _SUB_ORDER, 8)``."""
    j = np.arange(n_sub)[:, None]
    t = (-1.0 + (2 * j + 1 + _SUB_X[None, :]) / n_sub).ravel()
    w = np.tile(_SUB_W / n_sub, n_sub)
    basis = np.polynomial.legendre.legvander(t, _GAUSS_ORDER - 1) @ _TO_LAGRANGE
    for a in (t, w, basis):
        a.flags.writeable = False
    return t, w, basis


#: Largest ``m n k`` of one matrix product of :func:`_small_products`: below the size
#: from which a multi-threaded BLAS hands a product to threads (which, on a loaded
#: machine, wait milliseconds for a processor).
_BLAS_MNK = 32768


def _small_products(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """``a @ b`` by blocks of rows, each product below :data:`_BLAS_MNK`."""
    rows = max(1, _BLAS_MNK // max(a.shape[1] * b.shape[1], 1))
    if a.shape[0] <= rows:
        return a @ b
    out = np.empty((a.shape[0], b.shape[1]))
    for i in range(0, a.shape[0], rows):
        np.matmul(a[i : i + rows], b, out=out[i : i + rows])
    return out


def _build_rule(f_lo: float, f_hi: float, level: int, speed: float,
                axles: tuple[float, ...], filtering: str, track: TrackSpectrum) -> _Rule:
    """The Filon rule of :func:`_filon_rule`, built."""
    edges = panel_edges(f_lo, f_hi, _FILON_MAX_WIDTH, level)
    half = 0.5 * np.diff(edges)
    mid = edges[:-1] + half
    f = (mid[:, None] + half[:, None] * _LEGENDRE[0][None, :]).ravel()
    x_a = np.asarray(axles, dtype=float)
    spacing = np.round(np.subtract.outer(x_a, x_a), 9)
    keys = (sorted({float(d) for d in spacing.ravel() if d > 0})
            if filtering == "geometric" else [])
    span = max(keys, default=0.0)
    # sub-intervals per panel: at most _SUB_CYCLES periods of the fastest phase factor, a
    # power of 2 (few distinct counts: the panels of each are done at once)
    cycles = np.maximum(2 * half * span / speed / _SUB_CYCLES, 1.0)
    n_sub = (2 ** np.ceil(np.log2(cycles) - 1e-9)).astype(int)
    # the phase factor of a spacing x_a - x_b is e_a conj(e_b), e_a = exp(i omega x_a / V):
    # a cosine and a sine per distinct |x_a| (e of -x is the conjugate of e of x)
    mags, which = np.unique(np.abs(x_a), return_inverse=True)
    pairs = [tuple(int(i) for i in np.argwhere(spacing == d)[0]) for d in keys]
    # the sub-nodes of all panels in one array, the panels taken by sub-interval count
    counts = _sorted_unique(n_sub)
    groups = [np.nonzero(n_sub == q)[0] for q in counts]
    order = np.concatenate(groups)  # panel of each block of sub-nodes
    subs = [_sub_basis(int(q)) for q in counts]
    per_panel = np.repeat([s[0].size for s in subs], [g.size for g in groups])
    t_all = np.concatenate([np.tile(s[0], g.size) for s, g in zip(subs, groups, strict=True)])
    w_all = np.concatenate([np.tile(s[1], g.size) for s, g in zip(subs, groups, strict=True)])
    panel = np.repeat(order, per_panel)
    om = 2 * np.pi * (mid[panel] + half[panel] * t_all)
    g = np.asarray(track.psd_angular_frequency(om, speed), dtype=float)
    # (1/pi) int ... domega = 2 int ... df
    factors = np.empty((1 + 2 * len(keys), om.size))
    base = factors[0]
    np.multiply(2.0 * half[panel] * w_all, om**4, out=base)
    base *= g
    if keys:
        theta = om[None] * (mags / speed)[:, None]  # (n_mag, Ns)
        e = np.empty(theta.shape, dtype=complex)
        e.real = np.cos(theta)
        e.imag = np.sin(theta)
        for k, (a, b) in enumerate(pairs):
            ea, eb = e[which[a]], e[which[b]]
            phase = (np.conj(ea) if x_a[a] < 0 else ea) * (eb if x_a[b] < 0 else np.conj(eb))
            np.multiply(base, phase.real, out=factors[1 + 2 * k])
            np.multiply(base, phase.imag, out=factors[2 + 2 * k])
    # the integrals against the Lagrange basis of each panel, group by group
    weights = np.zeros((1 + len(keys), mid.size, _GAUSS_ORDER), dtype=complex)
    s0 = 0
    for (_, _, basis), sel in zip(subs, groups, strict=True):
        n_s = basis.shape[0]
        block = factors[:, s0 : s0 + sel.size * n_s].reshape(-1, n_s)
        s0 += sel.size * n_s
        wq = _small_products(block, basis).reshape(factors.shape[0], sel.size, _GAUSS_ORDER)
        weights[0, sel] = wq[0]
        weights[1:, sel] = wq[1::2] + 1j * wq[2::2]
    sub_omega, sub_psd = om, g
    per_node = weights.reshape(1 + len(keys), -1)  # (1 + K, F)
    n_axle = x_a.size
    if filtering == "geometric":
        herm = np.empty((f.size, n_axle, n_axle), dtype=complex)
        for a in range(n_axle):
            for b in range(n_axle):
                d = float(spacing[a, b])
                if d > 0:
                    herm[:, a, b] = per_node[1 + keys.index(d)]
                elif d < 0:
                    herm[:, a, b] = np.conj(per_node[1 + keys.index(-d)])
                else:
                    herm[:, a, b] = per_node[0]
    else:
        u = axle_inputs(2 * np.pi * f, speed, x_a, filtering)  # speed-independent
        herm = per_node[0][:, None, None] * u[:, :, None] * np.conj(u[:, None, :])
    diagonal = np.ascontiguousarray(np.abs(np.diagonal(herm, axis1=1, axis2=2)))
    rule = _Rule(f=f, omega=2 * np.pi * f, hermitian=herm, sub_omega=sub_omega,
                 sub_psd=sub_psd, diagonal=diagonal)
    for arr in (rule.f, rule.omega, rule.hermitian, rule.sub_omega, rule.sub_psd,
                rule.diagonal):
        arr.flags.writeable = False
    return rule


def _filon_rule(f_lo: float, f_hi: float, level: int, speed: float,
                axles: tuple[float, ...], filtering: str, track: TrackSpectrum) -> _Rule:
    """The Filon rule of a band ``[f_lo, f_hi]`` [Hz] on ``level`` at speed ``speed``
    [m/s] for the axles at ``axles`` [m], the filtering mode ``filtering`` and the track
    ``track``; kept per (band, level, speed, axles, filtering) and reused while the
    track's PSD at its sub-nodes is the same (so that it never changes a result)."""
    key = (float(f_lo), float(f_hi), int(level), float(speed), axles, filtering)
    with _RULES_LOCK:
        rule = _RULES.get(key)
    if rule is not None:
        g = np.asarray(track.psd_angular_frequency(rule.sub_omega, speed), dtype=float)
        if np.array_equal(g, rule.sub_psd):
            with _RULES_LOCK:
                if key in _RULES:
                    _RULES.move_to_end(key)
            return rule
    rule = _build_rule(*key, track)
    if rule.hermitian.nbytes <= _RULE_CACHE_MAX_BYTES:
        with _RULES_LOCK:
            _RULES[key] = rule
            _bound(_RULES, _RULE_CACHE_SIZE)
    return rule


@dataclass(frozen=True)
class _Plan:
    """The rules of several levels side by side (read-only arrays): all their nodes
    ``omega`` and weight matrices ``hermitian``, level ``i`` at ``[starts[i]:starts[i +
    1]]``, the check nodes of the transfer functions (spread over the finest level, its
    highest included) and the sub-nodes and track PSD of every rule (for the reuse test
    of :func:`_filon_rule`)."""

    rules: tuple[_Rule, ...]
    omega: NDArray[np.float64]
    starts: tuple[int, ...]
    check: NDArray[np.intp]
    sub_omega: NDArray[np.float64]
    sub_psd: NDArray[np.float64]
    hermitian: NDArray[np.complex128]
    track_key: tuple[Any, ...] | None = None
    starts_array: NDArray[np.int64] = dataclasses.field(
        default_factory=lambda: np.zeros(0, dtype=np.int64))


_PLANS: OrderedDict[tuple[Any, ...], _Plan] = OrderedDict()
_PLAN_CACHE_SIZE = 64


def _bound(cache: OrderedDict[Any, Any], size: int) -> None:
    """Drop the least recently used rules or plans of ``cache`` beyond ``size`` entries
    or :data:`_CACHE_TOTAL_BYTES` of weight matrices (the caller holds the lock)."""
    total = sum(v.hermitian.nbytes for v in cache.values())
    while cache and (len(cache) > size or total > _CACHE_TOTAL_BYTES):
        _, old = cache.popitem(last=False)
        total -= old.hermitian.nbytes


def _track_key(track: TrackSpectrum) -> tuple[Any, ...] | None:
    """What fixes the PSD of ``track``, where that is known without evaluating it: the
    class, where it is one of :mod:`railride.track`'s own (whose PSD is a function of the
    instance's attributes), and the attributes, where all are numbers or strings; else
    ``None`` (the PSD at the sub-nodes is then compared to test the reuse of a plan)."""
    cls = type(track)
    if not cls.__module__.startswith("railride.track."):
        return None
    attributes = getattr(track, "__dict__", None)
    if attributes is None:
        return None
    items = tuple(attributes.items())
    if not all(type(v) in (float, int, str, bool) for _, v in items):
        return None
    return (cls, items)


def _plan(limits: tuple[float, float], levels: Sequence[int], speed: float,
          axles: tuple[float, ...], filtering: str, track: TrackSpectrum) -> _Plan:
    """The :class:`_Plan` of ``levels``, kept like the rules of :func:`_filon_rule` (one
    evaluation of the track PSD tests the reuse of all of them)."""
    key = (float(limits[0]), float(limits[1]), tuple(int(lv) for lv in levels),
           float(speed), axles, filtering)
    track_key = _track_key(track)
    with _RULES_LOCK:
        plan = _PLANS.get(key)
    if plan is not None:
        if track_key is not None and track_key == plan.track_key:
            same = True
        else:
            g = np.asarray(track.psd_angular_frequency(plan.sub_omega, speed), dtype=float)
            same = bool(np.array_equal(g, plan.sub_psd))
        if same:
            with _RULES_LOCK:
                if key in _PLANS:
                    _PLANS.move_to_end(key)
            return plan
    rules = tuple(_filon_rule(key[0], key[1], lv, key[3], axles, filtering, track)
                  for lv in key[2])
    starts = tuple(int(s) for s in np.cumsum([0] + [r.f.size for r in rules]))
    last = rules[-1].f.size
    check = starts[-2] + _sorted_unique(np.linspace(0, last - 1, 8).round().astype(np.intp))
    if len(rules) == 1:
        omega, sub_omega, sub_psd = rules[0].omega, rules[0].sub_omega, rules[0].sub_psd
        herm = rules[0].hermitian
    else:
        omega = np.concatenate([r.omega for r in rules])
        sub_omega = np.concatenate([r.sub_omega for r in rules])
        sub_psd = np.concatenate([r.sub_psd for r in rules])
        herm = np.concatenate([r.hermitian for r in rules])
    starts_array = np.asarray(starts, dtype=np.int64)
    check = check.astype(np.int64)
    plan = _Plan(rules=rules, omega=omega, starts=starts, check=check, sub_omega=sub_omega,
                 sub_psd=sub_psd, hermitian=herm, track_key=track_key,
                 starts_array=starts_array)
    for arr in (omega, check, sub_omega, sub_psd, herm, starts_array):
        arr.flags.writeable = False
    if herm.nbytes <= 2 * _RULE_CACHE_MAX_BYTES:
        with _RULES_LOCK:
            _PLANS[key] = plan
            _bound(_PLANS, _PLAN_CACHE_SIZE)
    return plan


#: Working memory of the Filon quadrature per node [bytes]: the weight matrices (16 bytes
#: per pair of axles), the sub-nodes of the weights and the transfer functions of a chunk
#: of designs (about twice what four axles need).
_FILON_BYTES_PER_NODE = 1024


def _check_levels(limits: tuple[float, float], levels: Sequence[int], n_design: int,
                  n_dof: int) -> None:
    """Refuse a level whose quadrature would exceed the work limits
    (:func:`railride.errors.check_work`), before anything is allocated."""
    for level in levels:
        _check_quadrature_work(node_count(limits[0], limits[1], _FILON_MAX_WIDTH, level),
                               n_design, n_dof, _FILON_BYTES_PER_NODE)


def _axle_transfer(model: LinearModel, rows: NDArray[np.float64], omega: NDArray[np.float64],
                   check: NDArray[np.intp], modal_rtol: float
                   ) -> tuple[NDArray[np.complex128], float]:
    """``T[d, f, o, a]`` and the relative deviation of the pole-residue form at the check
    nodes (:func:`railride.response.modal_transfer`), or, where that form is refused, by
    the sparse elimination (deviation 0)."""
    n_design = int(np.prod(model.batch_shape)) if model.batch_shape else 1
    out = scratch("transfer", (n_design, omega.size, rows.shape[0] * model.axle_positions.size))
    modal = modal_transfer(model, rows, omega, check, out=out, rtol=modal_rtol)
    if modal is not None:
        return modal
    return axle_transfer_rows(model, rows, omega).transpose(2, 3, 0, 1), 0.0


def _pivoted_solve(a: NDArray[np.complex128],
                   b: NDArray[np.complex128]) -> bool:  # pragma: no cover - compiled
    """``a x = b`` for the columns of ``b``, in place (``b`` becomes ``x``, ``a`` its LU
    factors): Gaussian elimination with partial pivoting, as loops for numba (called from
    :func:`_filon_sums` and :func:`_residues_one`, compiled with them). ``False`` where a
    pivot is zero or not finite (``b`` is not a solution then)."""
    n = a.shape[0]
    n_rhs = b.shape[1]
    for col in range(n):
        piv = col
        big = abs(a[col, col])
        for i in range(col + 1, n):
            if abs(a[i, col]) > big:
                big = abs(a[i, col])
                piv = i
        if not big > 0.0:
            return False
        if piv != col:
            for j in range(n):
                a[col, j], a[piv, j] = a[piv, j], a[col, j]
            for r in range(n_rhs):
                b[col, r], b[piv, r] = b[piv, r], b[col, r]
        inv_p = 1.0 / a[col, col]
        for i in range(col + 1, n):
            fac = a[i, col] * inv_p
            if fac != 0:
                for j in range(col + 1, n):
                    a[i, j] -= fac * a[col, j]
                for r in range(n_rhs):
                    b[i, r] -= fac * b[col, r]
    for i in range(n - 1, -1, -1):
        for r in range(n_rhs):
            acc = b[i, r]
            for j in range(i + 1, n):
                acc -= a[i, j] * b[j, r]
            b[i, r] = acc / a[i, i]
    return True


def _filon_sums(lam: NDArray[np.complex128], res: NDArray[np.complex128],
                direct: NDArray[np.complex128], omega: NDArray[np.float64],
                herm: NDArray[np.complex128], w2: NDArray[np.float64],
                starts: NDArray[np.int64], diag: NDArray[np.float64],
                check: NDArray[np.int64], k: NDArray[np.float64], m: NDArray[np.float64],
                c: NDArray[np.float64], ku: NDArray[np.float64], cu: NDArray[np.float64],
                rows: NDArray[np.float64], rtol: float, out: NDArray[np.float64],
                scales: NDArray[np.float64]) -> float:  # pragma: no cover - compiled
    """The sums of :func:`_filon_mean_squares` as loops for numba.

    From the pole-residue form ``lam (D, S)``, ``res (D, S, O A)``, ``direct (D, O A)``
    of :func:`railride.response.pole_residue`, at the nodes ``omega (F,)``: ``out[d, o,
    l]``, the sum of ``w2 Re(T H T^H)`` over the nodes of level ``l`` (from ``starts[l]``
    to ``starts[l + 1]``), and ``scales[d, o]``, that of ``w2 sum_a |T_a|^2 diag[., a]``
    over the finest level. A pair of complex conjugate poles (as LAPACK returns them,
    side by side) is taken as one real second-order term, ``(alpha + i omega beta) /
    ((i omega - lambda)(i omega - conj(lambda)))`` with ``alpha = -2 Re(R conj(lambda))``,
    ``beta = 2 Re(R)`` (``R`` the mean of the first residue and the conjugate of the
    second): half the operations of two poles. Per node ``y = T H`` and ``Re(y conj(T))``
    in the order of the numpy path (so that the cancellation of the filter stays exact).

    First, per design, ``T`` at the nodes ``check`` is compared with pivoted dense solves
    of ``(K - omega^2 M + i omega C) X = K_u + i omega C_u`` (``k, m, c (D, n, n)``, ``ku,
    cu (D, n, A)``, outputs ``rows (O, n)``), as
    :func:`railride.response._check_transfer` measures it. Returns the largest relative
    deviation found; where it exceeds ``rtol`` (or is not finite: ``inf``), at once,
    with ``out`` and ``scales`` not written in full.
    """
    n_design, n_out, n_level = out.shape
    n_state = lam.shape[1]
    n_axle = herm.shape[1]
    n_oa = n_out * n_axle
    n = k.shape[1]
    n_check = check.size
    tr = np.empty(n_oa)
    ti = np.empty(n_oa)
    alpha = np.empty((n_state, n_oa))
    beta = np.empty((n_state, n_oa))
    pair_re = np.empty(n_state)
    pair_m2 = np.empty(n_state)
    single = np.empty(n_state, dtype=np.complex128)
    single_res = np.empty((n_state, n_oa), dtype=np.complex128)
    t_check = np.empty((n_check, n_oa), dtype=np.complex128)
    z = np.empty((n, n), dtype=np.complex128)
    x = np.empty((n, n_axle), dtype=np.complex128)
    ref = np.empty((n_check, n_oa), dtype=np.complex128)
    scale = np.empty((n_check, n_out))
    deviation = 0.0
    for d in range(n_design):
        # the poles: conjugate pairs as one real term, the others one by one
        n_pair = 0
        n_single = 0
        r = 0
        while r < n_state:
            lr = lam[d, r].real
            li = lam[d, r].imag
            if (r + 1 < n_state and li > 0.0 and lam[d, r + 1].real == lr
                    and lam[d, r + 1].imag == -li):
                pair_re[n_pair] = lr
                pair_m2[n_pair] = lr * lr + li * li
                for q in range(n_oa):
                    a_r = 0.5 * (res[d, r, q].real + res[d, r + 1, q].real)
                    a_i = 0.5 * (res[d, r, q].imag - res[d, r + 1, q].imag)
                    alpha[n_pair, q] = -2.0 * (a_r * lr + a_i * li)
                    beta[n_pair, q] = 2.0 * a_r
                n_pair += 1
                r += 2
            else:
                single[n_single] = lam[d, r]
                for q in range(n_oa):
                    single_res[n_single, q] = res[d, r, q]
                n_single += 1
                r += 1
        for o in range(n_out):
            scales[d, o] = 0.0
            for lv in range(n_level):
                out[d, o, lv] = 0.0
        # pass 0: the check nodes, checked; pass 1: every node, summed
        for phase in range(2):
            lv = 0
            for idx in range(n_check if phase == 0 else omega.size):
                f = check[idx] if phase == 0 else idx
                w = omega[f]
                for q in range(n_oa):
                    tr[q] = direct[d, q].real
                    ti[q] = direct[d, q].imag
                for j in range(n_pair):
                    # 1 / ((i w)^2 - 2 Re(lambda) i w + |lambda|^2)
                    den_r = pair_m2[j] - w * w
                    den_i = -2.0 * pair_re[j] * w
                    inv = 1.0 / (den_r * den_r + den_i * den_i)
                    g_r = den_r * inv
                    g_i = -den_i * inv
                    wg_r = -w * g_i  # i w g
                    wg_i = w * g_r
                    for q in range(n_oa):
                        tr[q] += alpha[j, q] * g_r + beta[j, q] * wg_r
                        ti[q] += alpha[j, q] * g_i + beta[j, q] * wg_i
                for j in range(n_single):
                    dr = -single[j].real
                    di = w - single[j].imag
                    inv = 1.0 / (dr * dr + di * di)
                    p_r = dr * inv
                    p_i = -di * inv
                    for q in range(n_oa):
                        s_r = single_res[j, q].real
                        s_i = single_res[j, q].imag
                        tr[q] += p_r * s_r - p_i * s_i
                        ti[q] += p_r * s_i + p_i * s_r
                if phase == 0:
                    for q in range(n_oa):
                        t_check[idx, q] = tr[q] + 1j * ti[q]
                    continue
                while f >= starts[lv + 1]:
                    lv += 1
                finest = f >= starts[n_level - 1]
                for o in range(n_out):
                    acc = 0.0
                    base = o * n_axle
                    for b in range(n_axle):
                        y_r = 0.0
                        y_i = 0.0
                        for a in range(n_axle):
                            h = herm[f, a, b]
                            y_r += tr[base + a] * h.real - ti[base + a] * h.imag
                            y_i += tr[base + a] * h.imag + ti[base + a] * h.real
                        acc += y_r * tr[base + b] + y_i * ti[base + b]
                    out[d, o, lv] += acc * w2[f]
                    if finest:
                        power = 0.0
                        for a in range(n_axle):
                            power += ((tr[base + a] * tr[base + a]
                                       + ti[base + a] * ti[base + a])
                                      * diag[f - starts[n_level - 1], a])
                        scales[d, o] += power * w2[f]
            if phase == 1:
                break
            # the check: pivoted dense solves at the check nodes
            for jc in range(n_check):
                w = omega[check[jc]]
                for i in range(n):
                    for j in range(n):
                        z[i, j] = (k[d, i, j] - w * w * m[d, i, j]) + 1j * (w * c[d, i, j])
                    for a in range(n_axle):
                        x[i, a] = ku[d, i, a] + 1j * (w * cu[d, i, a])
                if not _pivoted_solve(z, x):
                    return np.inf  # a singular dynamic stiffness (or not finite)
                for o in range(n_out):
                    big = 0.0
                    for a in range(n_axle):
                        acc_c = 0j
                        for i in range(n):
                            acc_c += rows[o, i] * x[i, a]
                        ref[jc, o * n_axle + a] = acc_c
                        big = max(big, abs(acc_c))
                    scale[jc, o] = big
            for o in range(n_out):
                top = 0.0
                for jc in range(n_check):
                    top = max(top, scale[jc, o])
                for jc in range(n_check):
                    s_o = max(max(scale[jc, o], 1e-12 * top), 1e-300)
                    for a in range(n_axle):
                        q = o * n_axle + a
                        dev = abs(t_check[jc, q] - ref[jc, q]) / s_o
                        if not dev <= 1e300:
                            return np.inf
                        deviation = max(deviation, dev)
            if not deviation <= rtol:
                return deviation
    return deviation


def _residues_one(vec: NDArray[np.complex128], a_mat: NDArray[np.float64],
                  inv_m: NDArray[np.float64], ku: NDArray[np.float64], cu: NDArray[np.float64],
                  rows: NDArray[np.float64],
                  res: NDArray[np.complex128]) -> float:  # pragma: no cover - compiled
    """The steps of :func:`railride.response._pole_residue_one` after the eigen-
    decomposition ``A = V diag(lambda) V^-1``, as loops for numba: ``res[r, o A + a] = (C
    V)[o, r] (V^-1 (B_0 + A B_1))[r, a]`` with ``B_0 = [0; M^-1 K_u]``, ``B_1 = [0; M^-1
    C_u]`` (``vec (S, S)``, ``a_mat (S, S)``, ``inv_m (n, 1)``, ``ku, cu (n, A)``, ``rows
    (O, n)``). Returns the condition number (1-norm) of ``V``, which the caller compares
    with :data:`railride.response._MODAL_MAX_COND` (``inf`` for a singular ``V``)."""
    n_state = vec.shape[0]
    n = n_state // 2
    n_axle = ku.shape[1]
    n_out = rows.shape[0]
    # V^-1 by the elimination of _pivoted_solve (numba's own inverse would load LAPACK
    # through SciPy: 0.4 s at the first call of a process)
    work = vec.copy()
    vinv = np.zeros((n_state, n_state), dtype=np.complex128)
    for i in range(n_state):
        vinv[i, i] = 1.0
    if not _pivoted_solve(work, vinv):
        return np.inf  # singular (or not finite)
    norm_v = 0.0
    norm_vinv = 0.0
    for j in range(n_state):
        col_v = 0.0
        col_vinv = 0.0
        for i in range(n_state):
            col_v += abs(vec[i, j])
            col_vinv += abs(vinv[i, j])
        norm_v = max(norm_v, col_v)
        norm_vinv = max(norm_vinv, col_vinv)
    b = np.zeros((n_state, n_axle))
    for i in range(n):
        for a in range(n_axle):
            b[i, a] = cu[i, a] * inv_m[i, 0]
    for i in range(n):
        for a in range(n_axle):
            acc = ku[i, a] * inv_m[i, 0]
            for j in range(n):
                acc += a_mat[n + i, n + j] * b[j, a]
            b[n + i, a] = acc
    for r in range(n_state):
        for a in range(n_axle):
            bt = 0j
            for i in range(n_state):
                bt += vinv[r, i] * b[i, a]
            for o in range(n_out):
                cv = 0j
                for i in range(n):
                    cv += rows[o, i] * vec[i, r]
                res[r, o * n_axle + a] = cv * bt
    return norm_v * norm_vinv


#: Use the compiled :func:`_filon_sums` and :func:`_residues_one` for the quadrature of
#: :func:`rms` where numba is installed (``railride[fast]``): ``"auto"`` once numba is in
#: the process (imported by the sweep or by the caller) or from the
#: :data:`_NUMBA_AFTER_CALLS`-th quadrature of the process on; ``True`` from the first
#: call; ``False`` never. Importing numba and loading the kernels from its cache take about
#: 0.6 s in a new process (compiling them, once after installation, 5 s), which a single
#: call should not pay: 2000 calls at about 0.42 ms saved each pay for it. The two paths
#: agree to about 1e-12 of the largest output (``tests/test_rms_quadrature.py``).
_USE_NUMBA: bool | str = "auto"
_NUMBA_AFTER_CALLS = 2000
_FILON_KERNEL: list[Any] = []
_FILON_KERNEL_LOCK = threading.Lock()
_FILON_CALLS = [0]
#: The weights of no frequency weighting.
_ONES = np.ones(1 << 16)
_ONES.flags.writeable = False


def _filon_kernel() -> Any:
    """The compiled :func:`_filon_sums` and :func:`_residues_one` (cached on disk by
    numba), or ``None`` (see :data:`_USE_NUMBA`)."""
    if _USE_NUMBA is False:
        return None
    if _FILON_KERNEL:
        return _FILON_KERNEL[0]
    if _USE_NUMBA == "auto" and "numba" not in sys.modules:
        _FILON_CALLS[0] += 1
        if _FILON_CALLS[0] < _NUMBA_AFTER_CALLS:
            return None
    with _FILON_KERNEL_LOCK:
        if not _FILON_KERNEL:
            try:
                import numba
                import numba.extending
                from numba import types as nt

                def array(dtype: Any, ndim: int, readonly: bool = True) -> Any:
                    return nt.Array(dtype, ndim, "C", readonly=readonly)

                c2, c3 = array(nt.complex128, 2), array(nt.complex128, 3)
                f1, f2, f3 = (array(nt.float64, n) for n in (1, 2, 3))
                i1 = array(nt.int64, 1)
                sums = nt.float64(c2, c3, c2, f1, c3, f1, i1, f2, i1, f3, f3, f3, f3, f3, f2,
                                  nt.float64, array(nt.float64, 3, False),
                                  array(nt.float64, 2, False))
                residues = nt.float64(array(nt.complex128, 2), f2, f2, f2, f2, f2,
                                      array(nt.complex128, 2, False))
                # compiled here, for read-only inputs (writable ones are taken as such):
                # one version of each; a division by zero gives inf or nan, as in numpy
                # (refused by the checks)
                njit: Any = numba.njit
                options = {"cache": True, "nogil": True, "error_model": "numpy"}
                # the kernels' calls of _pivoted_solve compiled into them
                numba.extending.register_jitable(**options)(_pivoted_solve)
                _FILON_KERNEL.append((njit(sums, **options)(_filon_sums),
                                      njit(residues, **options)(_residues_one)))
            except Exception:  # no numba, no place for its cache, no compiler: numpy
                _FILON_KERNEL.append(None)
    return _FILON_KERNEL[0]


def _compiled_residues(residues_kernel: Any, model: LinearModel, rows: NDArray[np.float64]
                       ) -> tuple[NDArray[np.complex128], NDArray[np.complex128],
                                  NDArray[np.complex128]] | None:
    """``(poles, residues, direct)`` of :func:`railride.response.pole_residue`, C-contiguous,
    for one design with a diagonal mass matrix by :func:`_residues_one` compiled after
    numpy's eigen-decomposition, for any other model by
    :func:`~railride.response.pole_residue`; ``None`` where the form is refused."""
    eigen = (_eigen_one(model) if model.mass.ndim == 2 and model.stiffness.ndim == 2
             else _GENERAL)
    if eigen is None:
        return None
    if eigen is _GENERAL:
        pr = pole_residue(model, rows)
        if pr is None:
            return None
        contiguous = np.ascontiguousarray
        return contiguous(pr.poles), contiguous(pr.residues), contiguous(pr.direct)
    lam, vec, a_mat, inv_m = eigen
    n_axle = model.input_stiffness.shape[1]
    res = np.empty((1, lam.size, rows.shape[0] * n_axle), dtype=complex)
    contiguous = np.ascontiguousarray
    cond = residues_kernel(contiguous(vec), contiguous(a_mat), contiguous(inv_m),
                           contiguous(model.input_stiffness),
                           contiguous(model.input_damping), contiguous(rows), res[0])
    if not cond <= _response._MODAL_MAX_COND:  # also NaN
        return None
    return lam[None], res, np.zeros((1, res.shape[2]), dtype=complex)


def _compiled_chunk(kernel: Any, model: LinearModel, rows: NDArray[np.float64], plan: _Plan,
                    w2: NDArray[np.float64] | None, modal_rtol: float,
                    out: NDArray[np.float64], scales: NDArray[np.float64]) -> float | None:
    """The sums of :func:`_filon_mean_squares` for the designs of ``model`` by the compiled
    kernels, from the pole-residue form checked at the plan's check nodes as in
    :func:`railride.response.modal_transfer`; the deviation found, or ``None`` where the
    form is refused or the kernels cannot take the inputs (nothing is written then: the
    numpy path gives the result, or the error)."""
    n_f = plan.omega.size
    if n_f > _ONES.size or (w2 is not None and np.shape(w2) != (n_f,)):
        return None
    sums_kernel, residues_kernel = kernel
    try:
        form = _compiled_residues(residues_kernel, model, rows)
        if form is None:
            return None
        _, k, m, c, ku, cu = _flat_matrices(model)
        sums = np.empty(out.shape)
        finest = np.empty(out.shape[:2])
        contiguous = np.ascontiguousarray
        deviation = sums_kernel(
            *form, plan.omega, plan.hermitian,
            _ONES[:n_f] if w2 is None else contiguous(w2, dtype=float), plan.starts_array,
            plan.rules[-1].diagonal, plan.check, contiguous(k), contiguous(m), contiguous(c),
            contiguous(ku), contiguous(cu), contiguous(rows), float(modal_rtol), sums, finest)
    except Exception as exc:
        # numba that cannot compile the kernels: the numpy path from now on; anything
        # else: the numpy path for this call (which raises what it raises)
        if type(exc).__module__.startswith("numba"):
            with _FILON_KERNEL_LOCK:
                _FILON_KERNEL[:] = [None]
        return None
    if not deviation <= modal_rtol:
        return None
    out[:] = sums
    scales[:] = finest[..., None]
    return float(deviation)


def _filon_mean_squares(
    model: LinearModel,
    rows: NDArray[np.float64],
    speed: float,
    limits: tuple[float, float],
    track: TrackSpectrum,
    filtering: str,
    levels: Sequence[int],
    weighting: Weighting | None = None,
    max_chunk: int = 400_000,
    rtol: float | None = None,
    checked: bool = False,
) -> tuple[list[NDArray[np.float64]], list[NDArray[np.float64]], list[int], float]:
    """Mean squares ``(1/pi) int omega^4 G |W|^2 |H|^2 domega`` [(m/s^2)^2], shape
    ``(*B, n_out)``, on each of ``levels`` (the transfer functions at all their nodes at
    once); their scales, the same integrals of ``sum_a |T_a|^2`` on the finest level (no
    cancellation between the axles: the size of the rounding of a mean square that the
    filter cancels); the
    node count of each level; and the largest relative deviation of the transfer
    functions from pivoted dense solves at the check nodes. The pole-residue form of
    the transfer functions is used where it deviates from those solves by at most
    ``1e-3 rtol`` (and :data:`railride.response.MODAL_RTOL`), the sparse elimination
    elsewhere. ``checked``: the levels have passed :func:`_check_levels`."""
    batch = model.batch_shape
    n_design = int(np.prod(batch)) if batch else 1
    if not checked:
        _check_levels(limits, levels, n_design, len(model.dof_names))
    axles = tuple(float(x) for x in model.axle_positions)
    plan = _plan(limits, levels, speed, axles, filtering, track)
    omega, starts = plan.omega, plan.starts
    n_f = omega.size
    w2 = None
    if weighting is not None:
        w2 = np.abs(np.asarray(weighting(omega / (2 * np.pi)))) ** 2
    modal_rtol = MODAL_RTOL if rtol is None else min(MODAL_RTOL, 1e-3 * rtol)
    flat = model if len(batch) <= 1 else _flatten(model, n_design)
    out = np.empty((n_design, rows.shape[0], len(levels)))
    scales = np.empty_like(out)
    deviation = 0.0
    per = max(1, max_chunk // (4 * max(n_f, 1)))
    kernel = _filon_kernel()
    for d0 in range(0, n_design, per):
        sub = flat if per >= n_design else _slice(flat, d0, min(d0 + per, n_design))
        if kernel is not None:
            d1 = min(d0 + per, n_design)
            dev_c = _compiled_chunk(kernel, sub, rows, plan, w2, modal_rtol, out[d0:d1],
                                    scales[d0:d1])
            if dev_c is not None:
                deviation = max(deviation, dev_c)
                continue
        t, dev = _axle_transfer(sub, rows, omega, plan.check, modal_rtol)  # (D, F, O, A)
        deviation = max(deviation, dev)
        d1 = d0 + t.shape[0]
        # per node Re(T H T^H) for every output, all levels at once
        y = np.matmul(t, plan.hermitian, out=scratch("quadratic", t.shape))
        if w2 is not None:
            y *= w2[:, None, None]
        node = np.einsum("dfoa,dfoa->dof", y.real, t.real)
        node += np.einsum("dfoa,dfoa->dof", y.imag, t.imag)
        out[d0:d1] = np.add.reduceat(node, starts[:-1], axis=2)
        # the scales, on the finest level (the one of the convergence test) only
        sl = slice(starts[-2], starts[-1])
        ti = t[:, sl]
        power = np.square(ti.real, out=scratch("power", ti.shape, float))
        power += np.square(ti.imag, out=scratch("power2", ti.shape, float))
        if w2 is not None:
            power *= w2[sl, None, None]
        scales[d0:d1] = np.einsum("dfoa,fa->do", power, plan.rules[-1].diagonal)[..., None]
    np.maximum(out, 0.0, out=out)  # a mean square the filter cancels may round below 0
    shape = (*batch, rows.shape[0])
    values = [out[..., i].reshape(shape) for i in range(len(levels))]
    sizes = [scales[..., i].reshape(shape) for i in range(len(levels))]
    return values, sizes, [r.f.size for r in plan.rules], deviation


def mean_square(
    model: LinearModel,
    rows: NDArray[np.float64],
    speed: float,
    limits: tuple[float, float],
    track: TrackSpectrum,
    filtering: str,
    level: int,
    max_chunk: int = 400_000,
    weighting: Weighting | None = None,
) -> tuple[NDArray[np.float64], int]:
    """``(1/pi) int omega^4 G |W|^2 |H|^2 domega`` over ``limits`` on quadrature ``level``.

    Filon quadrature (the comment above :data:`_FILON_MAX_WIDTH`): panels of
    ``max(0.04 f, 0.02 Hz) / 2**level`` with 8 nodes each.

    Parameters
    ----------
    model : LinearModel
        One design or a batch (batch shape ``B``).
    rows : ndarray, shape (n_out, n)
        Output rows (:func:`railride.response.output_rows`) [m per coordinate].
    speed : float
        Speed [m/s].
    limits : tuple of float
        The band ``(f_lo, f_hi)`` [Hz].
    track : TrackSpectrum
        The track irregularity spectrum.
    filtering : {"geometric", "none", "in-phase"}
        The filtering mode.
    level : int
        Quadrature level (each level halves the panels; may be negative).
    max_chunk : int
        Designs are processed in chunks of about ``max_chunk / n_nodes``.
    weighting : callable, optional
        A frequency weighting ``W(f)`` (f in Hz, complex or real); ``None`` for ``W = 1``.

    Returns
    -------
    ms : ndarray, shape (*B, n_out)
        Mean squares [(m/s^2)^2].
    n_nodes : int
        Quadrature nodes.
    """
    values, _, counts, _ = _filon_mean_squares(model, rows, speed, limits, track, filtering,
                                               [level], weighting=weighting,
                                               max_chunk=max_chunk)
    return values[0], counts[0]


def _flatten(model: LinearModel, n_design: int) -> LinearModel:
    """The model with its batch flattened to one leading axis of ``n_design``."""
    _, k, m, c, ku, cu = _flat_matrices(model)
    return dataclasses.replace(model, mass=m, damping=c, stiffness=k, input_damping=cu,
                               input_stiffness=ku)


def _slice(model: LinearModel, i0: int, i1: int) -> LinearModel:
    return dataclasses.replace(
        model,
        mass=model.mass[i0:i1],
        damping=model.damping[i0:i1],
        stiffness=model.stiffness[i0:i1],
        input_damping=model.input_damping[i0:i1],
        input_stiffness=model.input_stiffness[i0:i1],
    )


def _not_finite() -> NonFiniteResultError:
    return NonFiniteResultError(
        "the RMS integral is not finite: the model or an input is outside the range "
        "where the arithmetic holds (check the magnitudes of masses, stiffnesses and "
        "damping)"
    )


def converged_mean_square(
    model: LinearModel,
    rows: NDArray[np.float64],
    speed: float,
    limits: tuple[float, float],
    track: TrackSpectrum,
    filtering: str,
    rtol: float = 1e-8,
    max_level: int = 7,
    start_level: int = _START_LEVEL,
    weighting: Weighting | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64], int, int, bool]:
    """Mean square on successively halved panels until the RMS changes by < ``rtol``.

    The Filon quadrature of :func:`mean_square` on levels ``start_level`` and
    ``start_level + 1`` (one elimination for both), then on one more level at a time.

    Parameters
    ----------
    model : LinearModel
        One design or a batch (batch shape ``B``).
    rows : ndarray, shape (n_out, n)
        Output rows [m per coordinate].
    speed : float
        Speed [m/s].
    limits : tuple of float
        The band ``(f_lo, f_hi)`` [Hz].
    track : TrackSpectrum
        The track irregularity spectrum.
    filtering : {"geometric", "none", "in-phase"}
        The filtering mode.
    rtol : float
        Relative tolerance on every RMS.
    max_level : int
        Finest level.
    start_level : int
        Coarsest level (default -2: panels of 16 % of the frequency, at least 0.08 Hz).
    weighting : callable, optional
        A frequency weighting ``W(f)`` (f in Hz); ``None`` for ``W = 1``.

    Returns
    -------
    mean_square : ndarray, shape (*B, n_out)
        On the finest level computed [(m/s^2)^2].
    rms_error : ndarray, shape (*B, n_out)
        The change of the RMS at the last halving [m/s^2] (an upper estimate of the error
        of the coarser result; the returned finer result is more accurate), at least the
        rounding of the sums (``64 eps`` of the RMS).
    level : int
        The level of ``mean_square``.
    n_nodes : int
        Its node count.
    converged : bool
        Whether ``rtol`` was met.

    Where the panels cannot be halved further (``max_level``, or the work limits of
    :func:`railride.errors.check_work`) before the tolerance is met, a
    :class:`railride.errors.ConvergenceWarning` gives the band-limited value and why, and
    ``converged`` is ``False``; where the work limits stopped the halving, ``rms_error`` is
    the value itself (no estimate).
    """
    batch = model.batch_shape
    n_design = int(np.prod(batch)) if batch else 1
    n_dof = len(model.dof_names)
    _check_levels(limits, [start_level], n_design, n_dof)  # refused: the caller is told
    levels = [start_level, start_level + 1]
    try:
        _check_levels(limits, levels[1:], n_design, n_dof)
    except WorkLimitError:
        levels = levels[:1]  # the halving below stops at the work limits
    values, sizes, counts, deviation = _filon_mean_squares(
        model, rows, speed, limits, track, filtering, levels, weighting=weighting, rtol=rtol,
        checked=True)
    prev = values[0]
    if not np.all(np.isfinite(prev)):
        raise _not_finite()
    pending = list(zip(values[1:], sizes[1:], counts[1:], strict=True))
    level = start_level
    while True:
        if pending:
            cur, size, n = pending.pop(0)
        else:
            try:
                more, more_sizes, n_more, dev = _filon_mean_squares(
                    model, rows, speed, limits, track, filtering, [level + 1],
                    weighting=weighting, rtol=rtol)
                deviation = max(deviation, dev)
            except WorkLimitError:
                _warn_not_converged(prev, None, rtol, level, limits, "the work limits")
                return prev, np.sqrt(prev), level, 0, False
            cur, size, n = more[0], more_sizes[0], n_more[0]
        level += 1
        if not np.all(np.isfinite(cur)):
            raise _not_finite()
        root = np.sqrt(cur)
        err = np.abs(root - np.sqrt(prev))
        # the rounding of the sums, relative to the RMS without the filter's cancellation
        # (an output the filter cancels, such as the bogie pitch of in-phase axles, is
        # zero to rounding), and the deviation of the transfer functions (a relative
        # deviation delta of T moves the RMS by at most a few delta)
        floor = (_ROUNDING + 32.0 * deviation) * np.maximum(root, np.sqrt(size))
        reported = np.maximum(err, floor)
        if np.all(err <= np.maximum(rtol * root, floor)) or np.max(err) <= 1e-300:
            return cur, reported, level, n, True
        if level >= max_level:
            _warn_not_converged(cur, err, rtol, level, limits, f"level {max_level}")
            return cur, reported, level, n, False
        prev = cur


def _warn_not_converged(ms: NDArray[np.float64], err: NDArray[np.float64] | None, rtol: float,
                        level: int, limits: tuple[float, float], stop: str) -> None:
    value = float(np.sqrt(np.max(ms)))
    change = "" if err is None else (
        f", changing by {float(np.max(err)) / max(value, 1e-300):.2g} (relative) at the "
        "last halving"
    )
    warnings.warn(
        f"the RMS integral over {limits[0]:g}-{limits[1]:g} Hz did not converge to "
        f"rtol={rtol:g} (stopped at {stop}); the band-limited value is {value:.6g} "
        f"m/s^2{change}. A resonance with zero or near-zero damping is too sharp for the "
        "quadrature, and with zero damping the integral diverges: give every damping "
        "ratio > 0 (0.01 or more)",
        ConvergenceWarning,
        stacklevel=3,
    )


@dataclass(frozen=True, repr=False)
class RmsResult(_ResultMixin):
    """RMS accelerations over a band.

    Attributes
    ----------
    speed : float
        Speed [m/s].
    x : ndarray, shape (n_x,)
        Car body positions [m].
    carbody : ndarray, shape (*B, n_x)
        Car body vertical acceleration RMS at each ``x`` [m/s^2].
    carbody_error : ndarray
        Quadrature error estimate of ``carbody`` [m/s^2].
    bogie_pitch : ndarray or None, shape (*B,)
        Leading bogie pitch acceleration above the axle ``a1 theta_b''`` RMS [m/s^2].
    bogie_pitch_error : ndarray or None
        Its error estimate [m/s^2].
    band : Band
        The band asked for.
    limits_hz : tuple of float
        The band at this speed [Hz].
    filtering : str
        Filtering mode.
    n_nodes : int
        Quadrature nodes used.
    notes : tuple of str
        Caveats (the bogie pitch band dependence).
    converged : bool
        The quadrature met ``rtol``. ``False`` (with a
        :class:`railride.errors.ConvergenceWarning`): the values are band-limited numbers
        of a near-divergent integral (zero or near-zero damping), not RMS values to rely on.
    """

    speed: float
    x: NDArray[np.float64]
    carbody: NDArray[np.float64]
    carbody_error: NDArray[np.float64]
    bogie_pitch: NDArray[np.float64] | None
    bogie_pitch_error: NDArray[np.float64] | None
    band: Band
    limits_hz: tuple[float, float]
    filtering: str
    n_nodes: int
    notes: tuple[str, ...] = ()
    converged: bool = True

    _summary_fields = ("speed", "x", "carbody", "bogie_pitch", "limits_hz", "filtering",
                       "n_nodes", "converged")

    def plot(self, ax: Axes | None = None, **kwargs: Any) -> Axes:
        """The car body RMS along ``x`` (one line of points per design), the band in the
        title.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on; a new figure's by default.
        **kwargs
            Passed to :func:`railride.plots.plot_rms`.

        Returns
        -------
        matplotlib.axes.Axes
            The axes drawn on.
        """
        from .plots import plot_rms

        return plot_rms(self, ax=ax, **kwargs)


def _as_model(vehicle: Vehicle | Sequence[Vehicle]) -> tuple[LinearModel, Vehicle]:
    model = build_model(vehicle)
    first = vehicle if isinstance(vehicle, Vehicle) else vehicle[0]
    return model, first


def rms(
    vehicle: Vehicle | Sequence[Vehicle],
    speed: float | None = None,
    x: ArrayLike = 0.0,
    *,
    speed_kmh: float | None = None,
    band: Band = DEFAULT_BAND,
    track: TrackSpectrum | None = None,
    filtering: str | bool = "geometric",
    bogie_pitch: bool = False,
    rtol: float = 1e-8,
    weighting: Weighting | None = None,
) -> RmsResult:
    """RMS vertical acceleration of the car body at ``x`` and of the bogie pitch.

    Parameters
    ----------
    vehicle : Vehicle or sequence of Vehicle
        One design or a batch sharing the geometry.
    speed : float
        Speed [m/s].
    x : float or array_like
        Car body positions [m] from the centre, positive towards the leading end.
    speed_kmh : float, optional
        The speed in km/h instead of ``speed`` (:func:`railride.errors.resolve_speed`).
    band : Band
        Integration band; default :data:`DEFAULT_BAND` (0.4-80 Hz). A
        :class:`TrackValidityWarning` says when it reaches outside the wavelengths the
        track spectrum is stated for (:meth:`Band.limits`).
    track : TrackSpectrum, optional
        Default: the paper's (``A = 2.004e-6``, ``B = 0.36``).
    filtering : {"geometric", "none", "in-phase"}
    bogie_pitch : bool
        Also compute the leading bogie's pitch acceleration above the axle.
    rtol : float
        Relative convergence tolerance of the quadrature.
    weighting : callable, optional
        Frequency weighting ``W(f)`` (f in Hz) applied to the acceleration, e.g.
        ``railride.comfort.weighting("Wb")``: the result is then the weighted RMS
        ``sqrt((1/pi) int omega^4 G |H|^2 |W|^2 domega``.

    Returns
    -------
    RmsResult
        The RMS values [m/s^2] with their quadrature error estimates, the band's limits
        at this speed [Hz], the node count and whether the quadrature converged.

    Notes
    -----
    With numba installed (``railride[fast]``), the quadrature runs compiled, about twice
    as fast (0.44 ms for two points and the bogie pitch at ``rtol=1e-6``), once numba is
    loaded in the process or from the 2000th call of the process on: numba's import and
    the kernels' loading take about 0.6 s, which a single call does not pay
    (``docs/performance.md``, "One design, compiled"). The two paths agree to about
    1e-12 of the largest output.

    Examples
    --------
    >>> from railride import paper_vehicle
    >>> r = rms(paper_vehicle(), 120 / 3.6, [0.0, 9.6], band=Band(f_max=20.0))
    >>> [round(float(v), 4) for v in r.carbody]
    [0.0614, 0.1462]
    """
    speed = check_speed(resolve_speed(speed, speed_kmh))
    if not isinstance(band, Band):
        raise InputError([("band", f"must be a Band, got {band!r}")])
    mode = check_filtering(filtering)
    first = vehicle if isinstance(vehicle, Vehicle) else vehicle[0]
    xs = check_positions(x, first)  # finite and on the car body, before any work
    if xs.size == 0 and not bogie_pitch:
        raise InputError([("x", "must hold at least one position [m] (or ask bogie_pitch)")])
    track = paper_track() if track is None else track
    limits = band.limits(speed, track)
    model, first = _as_model(vehicle)
    rows = _rows_at(model, first, xs, bogie_pitch)
    ms, err, _, n, converged = converged_mean_square(
        model, rows, speed, limits, track, mode, rtol, weighting=weighting
    )
    values = np.sqrt(ms)
    notes = (BOGIE_PITCH_NOTE,) if bogie_pitch else ()
    return RmsResult(
        speed=speed,
        x=xs,
        carbody=values[..., : xs.size],
        carbody_error=err[..., : xs.size],
        bogie_pitch=values[..., xs.size] if bogie_pitch else None,
        bogie_pitch_error=err[..., xs.size] if bogie_pitch else None,
        band=band,
        limits_hz=limits,
        filtering=mode,
        n_nodes=n,
        notes=notes,
        converged=converged,
    )


@dataclass(frozen=True, repr=False)
class AccelerationPsd(_ResultMixin):
    """Acceleration PSD of the car body at ``x`` (and the bogie pitch).

    Attributes
    ----------
    frequency : ndarray, shape (n_f,)
        [Hz].
    carbody : ndarray, shape (n_f, n_x)
        ``omega^4 G |H|^2`` [(m/s^2)^2 / (rad/s)], the convention of [1]_ eq. (19):
        variance ``(1/pi) int ... domega``.
    bogie_pitch : ndarray or None, shape (n_f,)
        Same for the bogie pitch above the axle.
    """

    frequency: NDArray[np.float64]
    speed: float
    x: NDArray[np.float64]
    carbody: NDArray[np.float64]
    bogie_pitch: NDArray[np.float64] | None

    @property
    def carbody_one_sided_hz(self) -> NDArray[np.float64]:
        """One-sided PSD over Hz, ``2 G_a(2 pi f)`` [(m/s^2)^2/Hz]."""
        return 2.0 * self.carbody

    def plot(self, ax: Axes | None = None, **kwargs: Any) -> Axes:
        """Plot the one-sided PSDs over Hz.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on; a new figure's by default.
        **kwargs
            Passed to :func:`railride.plots.plot_acceleration_psd`.

        Returns
        -------
        matplotlib.axes.Axes
            The axes drawn on.
        """
        from .plots import plot_acceleration_psd

        return plot_acceleration_psd(self, ax=ax, **kwargs)


def acceleration_psd(
    vehicle: Vehicle,
    frequency: ArrayLike,
    speed: float | None = None,
    x: ArrayLike = 0.0,
    *,
    speed_kmh: float | None = None,
    track: TrackSpectrum | None = None,
    filtering: str | bool = "geometric",
    bogie_pitch: bool = False,
) -> AccelerationPsd:
    """Acceleration PSD, [1]_ eq. (19), at the given frequencies [Hz].

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle (one design).
    frequency : array_like
        Frequencies [Hz].
    speed : float
        Speed [m/s].
    x : float or array_like
        Car body positions [m] from the centre, positive towards the leading end.
    speed_kmh : float, optional
        The speed in km/h instead of ``speed`` (:func:`railride.errors.resolve_speed`).
    track : TrackSpectrum, optional
        Track irregularity spectrum; default the paper's.
    filtering : {"geometric", "none", "in-phase"}
        Input filtering of the axles, as in :func:`rms`.
    bogie_pitch : bool
        Also the leading bogie's pitch acceleration above the axle.

    Returns
    -------
    AccelerationPsd
        The one-sided acceleration PSDs [(m/s^2)^2/Hz] at ``frequency``.
    """
    from .response import frequency_response

    r = frequency_response(
        vehicle, frequency, speed, x, speed_kmh=speed_kmh, bogie_pitch=bogie_pitch,
        filtering=filtering,
    )
    track = paper_track() if track is None else track
    omega = 2 * np.pi * r.frequency
    g = omega**4 * track.psd_angular_frequency(omega, r.speed)
    return AccelerationPsd(
        frequency=r.frequency,
        speed=r.speed,
        x=r.x,
        carbody=g[:, None] * np.abs(r.carbody) ** 2,
        bogie_pitch=None if r.bogie_pitch is None else g * np.abs(r.bogie_pitch) ** 2,
    )
