"""Time-domain simulation of the matrix model on a generated track.

The model ``M q'' + C q' + K q = C_u u' + K_u u`` is written in first order without
derivatives of the input, using ``x1 = q`` and ``x2 = M q' - C_u u``::

    x1' = M^-1 x2 + M^-1 C_u u
    x2' = -K x1 - C M^-1 x2 + (K_u - C M^-1 C_u) u

Each axle ``j`` is driven by the profile at its own position, ``u_j(t) = eta(V t + x_j)``,
evaluated exactly on the time grid by the FFT shift theorem (:mod:`railride.profile`): the
delays between axles are exact, with no Pade approximation. The state equation is solved in
its modal form: each mode ``xi' = lambda xi + g(t)`` is advanced exactly for an input that
is linear between samples (first-order hold), as a first-order recursive filter
(``scipy.signal.lfilter``), and started in its exact periodic steady state (the profile is
periodic), so the record has no transient to discard.

Outputs are accelerations: the car body at chosen ``x``, ``R q''`` with ``R`` the point
row, and the leading bogie's pitch above its axle, ``a1 theta_b1''``; the latter has a
direct term in ``u'`` (the primary damper), taken from the exact profile slope.
"""

from __future__ import annotations

__all__ = ["SimulationResult", "sampling_spacing", "simulate"]

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import (
    InputError,
    TrackValidityWarning,
    check_finite_positive,
    check_speed,
    check_work,
    resolve_speed,
)
from .model import LinearModel, _ResultMixin, build_model
from .profile import TrackProfile, generate_profile
from .response import check_positions, output_rows
from .spectra import DEFAULT_BAND, Band, acceleration_psd, rms
from .track import TrackSpectrum, paper_track
from .vehicle import Vehicle

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from .comfort.en12299 import TimeDomainComfort

#: Time samples per period of the highest frequency in the band.
SAMPLES_PER_PERIOD = 20

Progress = Callable[[str, float], None]


def sampling_spacing(speed: float, f_max: float) -> float:
    """Profile grid spacing giving ``SAMPLES_PER_PERIOD`` samples per period of ``f_max``.

    Parameters
    ----------
    speed : float
        Speed [m/s].
    f_max : float
        Highest frequency of the excitation [Hz].

    Returns
    -------
    float
        Grid spacing [m], ``speed / (SAMPLES_PER_PERIOD f_max)``; the time step is
        ``spacing / speed``.
    """
    return speed / (SAMPLES_PER_PERIOD * f_max)


@dataclass(frozen=True, repr=False)
class SimulationResult(_ResultMixin):
    """Time histories of a run over a generated track.

    Attributes
    ----------
    time : ndarray, shape (n_t,)
        [s].
    speed : float
        [m/s].
    x : ndarray, shape (n_x,)
        Car body positions [m].
    carbody : ndarray, shape (n_t, n_x)
        Car body vertical acceleration [m/s^2].
    bogie_pitch : ndarray, shape (n_t,)
        Leading bogie pitch acceleration above its axle ``a1 theta_b1''`` [m/s^2].
    profile : TrackProfile
    limits_hz : tuple of float
        The band of the excitation [Hz].
    rms : ndarray, shape (n_x,)
        Time-domain RMS of ``carbody`` over the record [m/s^2].
    bogie_pitch_rms : float
    frequency_domain_rms : ndarray, shape (n_x,)
        The same points from :func:`railride.rms` over the same band [m/s^2].
    frequency_domain_bogie_pitch_rms : float
    psd_frequency : ndarray
        Frequencies [Hz] of ``frequency_domain_psd``.
    frequency_domain_psd : ndarray, shape (n_f, n_x)
        One-sided car body acceleration PSD from the frequency domain [(m/s^2)^2/Hz].
    """

    time: NDArray[np.float64]
    speed: float
    x: NDArray[np.float64]
    carbody: NDArray[np.float64]
    bogie_pitch: NDArray[np.float64]
    profile: TrackProfile
    limits_hz: tuple[float, float]
    rms: NDArray[np.float64]
    bogie_pitch_rms: float
    frequency_domain_rms: NDArray[np.float64]
    frequency_domain_bogie_pitch_rms: float
    psd_frequency: NDArray[np.float64]
    frequency_domain_psd: NDArray[np.float64]

    @property
    def sample_rate(self) -> float:
        """[Hz]."""
        return 1.0 / (self.time[1] - self.time[0])

    def comfort_en12299(self) -> list[TimeDomainComfort]:
        """EN 12299 vertical mean comfort by the standard method at each ``x``.

        By :func:`railride.comfort.en12299.comfort_index_time_domain`; the history is one
        period of a periodic signal, so the Wb filter starts in its steady state.

        Returns
        -------
        list of TimeDomainComfort
            One per car body position ``x``: ``N_VZ`` [-] of each complete 5-min record
            and the Wb-weighted RMS [m/s^2] of each 5-s block.
        """
        from .comfort.en12299 import comfort_index_time_domain

        return [
            comfort_index_time_domain(self.carbody[:, j], self.sample_rate, periodic=True)
            for j in range(self.x.size)
        ]

    def to_csv(self, path: str | Path) -> Path:
        """Write ``time_s``, the car body accelerations and the bogie pitch (atomically).

        Parameters
        ----------
        path : str or Path
            The CSV file; columns ``time_s``, ``carbody_xX_m_s2`` for each ``x`` and
            ``bogie_pitch_m_s2`` [s, m/s^2].

        Returns
        -------
        Path
            ``path``.
        """
        from .io import write_csv_atomic

        cols = ["time_s"] + [f"carbody_x{x:g}_m_s2" for x in self.x] + ["bogie_pitch_m_s2"]
        data = np.column_stack([self.time, self.carbody, self.bogie_pitch])
        return write_csv_atomic(path, cols, data)

    _summary_fields = ("speed", "x", "time", "limits_hz", "rms", "frequency_domain_rms",
                       "bogie_pitch_rms", "frequency_domain_bogie_pitch_rms")

    def plot(self, ax: Axes | None = None, seconds: float = 20.0, **kwargs: Any) -> Axes:
        """The first ``seconds`` of the histories, and their PSDs (Welch) against the
        frequency-domain PSDs.

        Without ``ax``, a figure of two panels (histories above, PSDs below) is drawn and
        the Axes of the first panel (the histories) returned; ``ax.get_figure()`` gives the
        figure. With ``ax``, only the histories are drawn on it.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes for the histories alone; a new figure of two panels by default.
        seconds : float
            Length of history shown [s].
        **kwargs
            Passed to ``ax.plot`` for the history lines.

        Returns
        -------
        matplotlib.axes.Axes
            The axes of the histories (railride 0.1.0 returned the figure).
        """
        from .plots import plot_simulation

        return plot_simulation(self, ax=ax, seconds=seconds, **kwargs)


def _state_space(
    model: LinearModel, rows: NDArray[np.float64]
) -> tuple[NDArray[np.float64], ...]:
    """``x' = A x + B u``, ``R q'' = Cy x + Dy u + Ey u'`` for the model, with no input
    derivative in the state equation.

    Massive coordinates ``q_m`` give ``x1 = q_m``, ``x2 = M q_m' - C~_u u``; massless ones
    (the nodes of Maxwell elements, ``C_00 y' + C_0m q_m' + K_00 y + K_0m q_m = C_0u u' +
    K_0u u``) give ``x3 = w = y - C_00^-1 C_0u u``. Eliminating ``y'`` from the massive
    equations leaves ``M q_m'' + C~ q_m' + K~ q_m + K' w = C~_u u' + K~_u u`` with

        C~ = C_mm - C_m0 C_00^-1 C_0m,      K~ = K_mm - C_m0 C_00^-1 K_0m,
        K' = K_m0 - C_m0 C_00^-1 K_00,      C~_u = C_mu - C_m0 C_00^-1 C_0u,
        K~_u = K_mu - C_m0 C_00^-1 K_0u - K' C_00^-1 C_0u.

    Returns ``(A, B, Cy, Dy, Ey)``.
    """
    free = model.massless
    mm = ~free
    m = model.mass[np.ix_(mm, mm)]
    m_inv = np.asarray(np.linalg.inv(m), dtype=np.float64)
    k, c = model.stiffness, model.damping
    ku, cu = model.input_stiffness, model.input_damping
    r = rows[:, mm]
    if np.any(rows[:, free] != 0):
        raise InputError([("x", "outputs must be points of bodies, not of massless nodes")])
    nm, n0 = int(mm.sum()), int(free.sum())
    if n0:
        c00 = c[np.ix_(free, free)]
        if np.linalg.cond(c00) > 1e12:
            raise InputError([("vehicle", "a massless node without a damper: give the damper "
                               "of every series stiffness a damping > 0")])
        c00i = np.linalg.inv(c00)
        cm0, c0m = c[np.ix_(mm, free)], c[np.ix_(free, mm)]
        km0, k0m, k00 = k[np.ix_(mm, free)], k[np.ix_(free, mm)], k[np.ix_(free, free)]
        c0u, k0u = cu[free], ku[free]
        ct = c[np.ix_(mm, mm)] - cm0 @ c00i @ c0m
        kt = k[np.ix_(mm, mm)] - cm0 @ c00i @ k0m
        kp = km0 - cm0 @ c00i @ k00
        ctu = cu[mm] - cm0 @ c00i @ c0u
        ktu = ku[mm] - cm0 @ c00i @ k0u - kp @ c00i @ c0u
    else:
        ct, kt, ctu, ktu = c, k, cu, ku
        kp = np.zeros((nm, 0))
    a = np.zeros((2 * nm + n0, 2 * nm + n0))
    b = np.zeros((2 * nm + n0, ku.shape[1]))
    a[:nm, nm : 2 * nm] = m_inv
    b[:nm] = m_inv @ ctu
    a[nm : 2 * nm, :nm] = -kt
    a[nm : 2 * nm, nm : 2 * nm] = -ct @ m_inv
    a[nm : 2 * nm, 2 * nm :] = -kp
    b[nm : 2 * nm] = ktu - ct @ m_inv @ ctu
    if n0:
        a[2 * nm :, :nm] = -c00i @ k0m
        a[2 * nm :, nm : 2 * nm] = -c00i @ c0m @ m_inv
        a[2 * nm :, 2 * nm :] = -c00i @ k00
        b[2 * nm :] = c00i @ (k0u - k00 @ c00i @ c0u - c0m @ m_inv @ ctu)
    rm = r @ m_inv
    cy = np.hstack([-rm @ kt, -rm @ ct @ m_inv, -rm @ kp])
    dy = rm @ (ktu - ct @ m_inv @ ctu)
    ey = rm @ ctu
    return a, b, cy, dy, ey


def _modal_periodic_response(
    a: NDArray[np.float64],
    b: NDArray[np.float64],
    cy: NDArray[np.float64],
    u: NDArray[np.float64],
    dt: float,
    progress: Progress | None,
) -> NDArray[np.float64]:
    """``cy @ x(t_n)`` for the periodic steady state of ``x' = a x + b u`` (FOH input).

    ``u`` has shape ``(n_in, n_t)`` and is one period of a periodic input.
    """
    # here, not at the module's import: scipy.signal takes about a second to import, which a
    # refused or a checked-only run must not pay
    import scipy.linalg
    import scipy.signal

    lam, vec = scipy.linalg.eig(a)
    if np.linalg.cond(vec) > 1e10:
        raise InputError(
            [("damping", "a mode is (nearly) critically damped; the modal simulation is "
              "ill-conditioned: change a damping ratio by 1e-3")]
        )
    g = np.linalg.solve(vec, b.astype(complex)) @ u  # (n_state, n_t) modal inputs
    out_map = cy @ vec  # (n_out, n_state)
    h = lam * dt
    e = np.exp(h)
    em1 = np.expm1(h)
    phi1 = em1 / lam
    phi2 = (em1 - h) / (lam * h)
    n_t = u.shape[1]
    y = np.zeros((cy.shape[0], n_t))
    # conjugate pairs give conjugate modal responses: integrate one of each pair only
    done = np.zeros(lam.size, dtype=bool)
    for i in range(lam.size):
        if done[i]:
            continue
        partner = np.nonzero(~done & np.isclose(lam, np.conj(lam[i]), rtol=1e-12, atol=0.0))[0]
        partner = partner[partner != i]
        pair = partner.size > 0 and abs(lam[i].imag) > 0
        if pair:
            done[partner[0]] = True
        done[i] = True
        # xi_n = e xi_{n-1} + phi2 g_n + (phi1 - phi2) g_{n-1}
        r = scipy.signal.lfilter([phi2[i], phi1[i] - phi2[i]], [1.0, -e[i]], g[i])
        # periodic steady state: the input before n = 0 is g_{N-1} (lfilter took it as
        # zero) and the state before n = 0 is the state at N - 1:
        # xi_n = r_n + e^n first + e^(n+1) c,  c = xi_{N-1} = (r_{N-1} + e^(N-1) first) / (1 - e^N)
        first = (phi1[i] - phi2[i]) * g[i, -1]
        power = np.exp(h[i] * np.arange(n_t))  # e^n
        e_last = power[-1] * e[i]  # e^N
        c = (r[-1] + power[-1] * first) / (1.0 - e_last)
        r = r + power * (first + e[i] * c)
        contrib = np.outer(out_map[:, i], r)
        y += 2.0 * contrib.real if pair else contrib.real
        if progress is not None:
            progress("modes", float(np.count_nonzero(done)) / lam.size)
    return y


def simulate(
    vehicle: Vehicle,
    speed: float | None = None,
    length: float | None = None,
    *,
    speed_kmh: float | None = None,
    seed: int | None = None,
    x: ArrayLike = 0.0,
    band: Band = DEFAULT_BAND,
    track: TrackSpectrum | None = None,
    progress: Progress | None = None,
    profile: TrackProfile | None = None,
) -> SimulationResult:
    """Run ``vehicle`` at ``speed`` over a seeded track of ``length`` with the PSD of
    ``track`` restricted to ``band``, or over a given ``profile`` (a measured one).

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle (one design).
    speed : float
        Speed [m/s].
    length : float
        Track length [m] (rounded up to a fast FFT size); required without ``profile``.
    speed_kmh : float, optional
        The speed in km/h instead of ``speed`` (:func:`railride.errors.resolve_speed`).
    seed : int
        Seed of the track phases; the same seed gives the same histories bit for bit.
        Required without ``profile``.
    x : float or array_like
        Car body positions [m].
    band : Band
        Excitation band (default :data:`railride.spectra.DEFAULT_BAND`, 0.4-80 Hz); the
        profile holds only wave numbers ``2 pi f / V`` with ``f`` in
        the band at this speed, from its first harmonic ``V / L`` up, so that the
        frequency-domain RMS over the same band is the comparable number.
    track : TrackSpectrum, optional
        Default: the paper's.
    progress : callable, optional
        ``progress(stage, fraction)`` called as the work proceeds.
    profile : TrackProfile, optional
        A profile to run over instead of a generated one, such as a measured record
        (:meth:`railride.measure.track.LevelRecord.to_profile`); then ``length`` and
        ``seed`` are not given. Its harmonics outside the band at this speed are set to
        zero and it is resampled exactly (zero-padded FFT) to the time step of the band;
        ``track`` defaults to ``profile.spectrum``, the spectrum of the frequency-domain
        comparison.

    Returns
    -------
    SimulationResult
        The time histories of the car body accelerations [m/s^2] at each ``x`` and of
        the leading bogie's pitch acceleration, their RMS values beside the
        frequency-domain ones over the same band, and the profile.

    Raises
    ------
    InputError
        Bad arguments (speed, length, seed, positions), a band without a finite upper
        frequency, or a model whose modal simulation would be ill-conditioned.
    WorkLimitError
        If the run would need more memory or time than the limits of
        :mod:`railride.errors`.
    """
    speed = check_speed(resolve_speed(speed, speed_kmh))
    if profile is not None:
        if length is not None or seed is not None:
            given = "length" if length is not None else "seed"
            raise InputError([(given, "is not given with a profile: the profile sets the "
                               "track")])
        length = profile.length
    if length is None:
        raise InputError([("length", "give the track length [m]")])
    length = check_finite_positive("length", length)
    if profile is None and (
            not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0):
        raise InputError([("seed", f"must be an integer >= 0, got {seed!r}")])
    xs = check_positions(x, vehicle)  # finite and on the car body, before any work
    if xs.size == 0:
        raise InputError([("x", "must hold at least one position [m]")])
    if track is None:
        track = paper_track() if profile is None else profile.spectrum
    f_lo, f_hi = band.limits(speed, track)
    if math.isinf(f_hi):
        raise InputError([("band", "needs a finite upper frequency for a simulation")])
    spacing = sampling_spacing(speed, f_hi)
    samples = length / spacing
    n_out = xs.size + 1
    check_work(f"a simulation of {samples:.3g} time steps",
               n_bytes=samples * 8 * (4 * n_out + 40), seconds=samples * 2e-6,
               change="shorten --length-m or lower the band's upper frequency")
    omega_band = (2 * np.pi * f_lo / speed, 2 * np.pi * f_hi / speed)
    if progress is not None:
        progress("track", 0.0)
    if profile is None:
        assert seed is not None
        profile = generate_profile(
            track, length, wavenumber_band=omega_band, spacing=spacing, seed=int(seed)
        )
    else:
        profile = _band_limited(profile, omega_band, spacing)
    if progress is not None:
        progress("track", 1.0)
    model = build_model(vehicle)
    rows = output_rows(model, vehicle, xs, bogie_pitch=True)
    a, b, cy, dy, ey = _state_space(model, rows)
    dt = profile.spacing / speed  # the spacing asked for, or a measured profile's refined one
    u = np.stack([profile.elevation(float(xa)) for xa in model.axle_positions])
    du = np.stack([speed * profile.slope(float(xa)) for xa in model.axle_positions])
    y = _modal_periodic_response(a, b, cy, u, dt, progress)
    y += dy @ u + ey @ du
    # the band actually excited: the profile's harmonics
    limits = (profile.wavenumber_band[0] * speed / (2 * np.pi),
              profile.wavenumber_band[1] * speed / (2 * np.pi))
    with warnings.catch_warnings():  # already said for the band asked for
        warnings.simplefilter("ignore", TrackValidityWarning)
        fd = rms(vehicle, speed, xs, band=Band(f_min=limits[0], f_max=limits[1]), track=track,
                 bogie_pitch=True, rtol=1e-8)
    td = np.sqrt(np.mean(y**2, axis=1))
    assert fd.bogie_pitch is not None
    psd_f = np.linspace(limits[0], limits[1], 2001)
    psd = acceleration_psd(vehicle, psd_f, speed, xs, track=track).carbody_one_sided_hz
    return SimulationResult(
        time=np.arange(profile.n, dtype=np.float64) * dt,
        speed=speed,
        x=xs,
        carbody=y[: xs.size].T.copy(),
        bogie_pitch=y[xs.size].copy(),
        profile=profile,
        limits_hz=limits,
        rms=td[: xs.size],
        bogie_pitch_rms=float(td[xs.size]),
        frequency_domain_rms=np.asarray(fd.carbody, dtype=float),
        frequency_domain_bogie_pitch_rms=float(fd.bogie_pitch),
        psd_frequency=psd_f,
        frequency_domain_psd=psd,
    )


def _band_limited(profile: TrackProfile, omega_band: tuple[float, float],
                  spacing: float) -> TrackProfile:
    """``profile`` with its harmonics outside ``omega_band`` [rad/m] set to zero, on a grid
    refined by an integer factor to at most ``spacing`` [m] (zero-padded coefficients: the
    same trigonometric profile, sampled more finely)."""
    import dataclasses

    k = profile.wavenumbers
    inside = (k >= omega_band[0]) & (k <= omega_band[1]) & (k > 0)
    if profile.n % 2 == 0:
        inside[-1] = False  # the Nyquist harmonic has no phase: left out
    if np.count_nonzero(inside) < 2:
        raise InputError([("band", f"holds {int(np.count_nonzero(inside))} harmonics of the "
                           f"profile ({profile.length:g} m at {profile.spacing:g} m) at this "
                           "speed; widen the band or give a longer profile")])
    factor = max(1, math.ceil(profile.spacing / spacing * (1 - 1e-12)))
    n = profile.n * factor
    coefficients = np.zeros(n // 2 + 1, dtype=complex)
    coefficients[: k.size][inside] = profile.coefficients[inside] * factor
    amplitude = 2.0 * np.abs(profile.coefficients[inside]) / profile.n
    band = (float(k[inside].min()), float(k[inside].max()))
    return dataclasses.replace(profile, spacing=profile.spacing / factor,
                               coefficients=coefficients, n=n, wavenumber_band=band,
                               target_variance=float(np.sum(amplitude**2) / 2))
