"""Generated vertical track profiles with the PSD of a spectrum over a wave-number band.

The profile is a periodic sum of harmonics ``Omega_k = 2 pi k / L`` with deterministic
amplitudes and seeded random phases (the "random phase" method)::

    eta(s) = sum_k A_k cos(Omega_k s + phi_k),   A_k^2 / 2 = (1/pi) int_{bin k} S dOmega

where bin ``k`` is ``[Omega_k - dOmega/2, Omega_k + dOmega/2]`` clipped to the band and
``S`` is the spectrum in railride's convention (``docs/conventions.md``), integrated over
each bin by 4-point Gauss-Legendre. Because the
amplitudes are not random, the sample variance over the length ``L`` equals the PSD
integral over the band exactly (to rounding), not only on average; only the phases are
random. The profile is evaluated on a uniform grid by an inverse real FFT, and at any
shifted grid ``s_n + x`` exactly by the shift theorem (``exp(i Omega_k x)``), which gives
each axle its own input without interpolation.

References
----------
.. [1] M. Shinozuka and C.-M. Jan, "Digital simulation of random processes and its
   applications", Journal of Sound and Vibration 25(1), 1972 (spectral representation
   with random phases).
"""

from __future__ import annotations

__all__ = ["MIN_HARMONICS", "TrackProfile", "generate_profile"]

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.fft
from numpy.typing import NDArray

from .errors import InputError, check_finite_positive, check_work
from .track import TrackSpectrum

if TYPE_CHECKING:
    from matplotlib.axes import Axes

#: Fewest harmonics a profile may hold in its band.
MIN_HARMONICS = 64

#: Working memory per grid point of a generated profile [bytes]: the spectrum, its FFT and
#: the elevation and slope.
_BYTES_PER_POINT = 64


@dataclass(frozen=True)
class TrackProfile:
    """A periodic vertical track profile on a uniform grid.

    Attributes
    ----------
    spacing : float
        Grid spacing ``ds`` [m].
    coefficients : ndarray, complex, shape (n // 2 + 1,)
        Real-FFT coefficients of the profile on ``n`` points.
    n : int
        Number of grid points; the length is ``n * spacing``.
    wavenumber_band : tuple of float
        The band of the harmonics actually present [rad/m].
    target_variance : float
        ``(1/pi) int S dOmega`` over that band [m^2].
    spectrum : TrackSpectrum
        The spectrum it follows.
    seed : int
    """

    spacing: float
    coefficients: NDArray[np.complex128]
    n: int
    wavenumber_band: tuple[float, float]
    target_variance: float
    spectrum: TrackSpectrum
    seed: int

    @property
    def length(self) -> float:
        """Length (one period) [m]."""
        return self.n * self.spacing

    @property
    def distance(self) -> NDArray[np.float64]:
        """Grid positions ``s_n`` [m]."""
        return np.arange(self.n, dtype=np.float64) * self.spacing

    @property
    def wavenumbers(self) -> NDArray[np.float64]:
        """``Omega_k = 2 pi k / L`` of the coefficients [rad/m]."""
        return np.arange(self.coefficients.size, dtype=np.float64) * (2 * np.pi / self.length)

    def elevation(self, offset: float = 0.0) -> NDArray[np.float64]:
        """The elevation ``eta(s_n + offset)`` on the grid, exact (shift theorem).

        Parameters
        ----------
        offset : float
            Shift [m] along the track (an axle ``offset`` ahead of the grid point).

        Returns
        -------
        ndarray, shape (n,)
            Elevation [m] at ``distance + offset``.
        """
        c = self.coefficients * np.exp(1j * self.wavenumbers * offset)
        return np.asarray(scipy.fft.irfft(c, n=self.n), dtype=float)

    def slope(self, offset: float = 0.0) -> NDArray[np.float64]:
        """The slope ``d eta / ds`` at ``s_n + offset``, exact (spectral derivative).

        Parameters
        ----------
        offset : float
            Shift [m] along the track.

        Returns
        -------
        ndarray, shape (n,)
            Slope [m/m] at ``distance + offset``.
        """
        k = self.wavenumbers
        c = self.coefficients * (1j * k) * np.exp(1j * k * offset)
        return np.asarray(scipy.fft.irfft(c, n=self.n), dtype=float)

    def welch(self, segment_length: float | None = None) -> tuple[NDArray[np.float64], ...]:
        """Welch estimate of the PSD in railride's convention.

        Parameters
        ----------
        segment_length : float, optional
            Length of the Welch segments [m]; default an eighth of the profile, at most
            2000 m.

        Returns
        -------
        omega : ndarray
            Wave numbers [rad/m].
        estimate : ndarray
            Welch estimate of the PSD [m^2/(rad/m)], two-sided, ``sigma^2 = (1/pi) int S
            dOmega``.
        target : ndarray
            The spectrum's PSD [m^2/(rad/m)] at the same wave numbers, NaN outside the
            profile's band.
        """
        import scipy.signal

        seg = segment_length or min(self.length / 8, 2000.0)
        nper = max(16, int(seg / self.spacing))
        n_cyc, p_cyc = scipy.signal.welch(
            self.elevation(), fs=1.0 / self.spacing, nperseg=min(nper, self.n)
        )  # one-sided per (cycle/m)
        omega = 2 * np.pi * n_cyc
        s_est = p_cyc / 2.0  # one-sided per cycle/m -> S (two-sided per rad/m): S = P/2
        s_tgt = np.where(
            (omega >= self.wavenumber_band[0]) & (omega <= self.wavenumber_band[1]),
            self.spectrum.psd(omega),
            np.nan,
        )
        return omega, s_est, s_tgt

    def to_csv(self, path: str | Path) -> Path:
        """Write ``distance_m,elevation_m`` (atomically).

        Parameters
        ----------
        path : str or Path
            The CSV file.

        Returns
        -------
        Path
            ``path``.
        """
        from .io import write_csv_atomic

        return write_csv_atomic(
            path, ["distance_m", "elevation_m"], np.column_stack([self.distance, self.elevation()])
        )

    def plot(self, ax: Axes | None = None, **kwargs: Any) -> Axes:
        """The Welch PSD of the profile against the target spectrum (log-log).

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on; a new figure by default.
        **kwargs
            Passed to ``ax.loglog`` for the estimate.

        Returns
        -------
        matplotlib.axes.Axes
            The axes drawn on.
        """
        from .plots import new_axes

        if ax is None:
            _, ax = new_axes(figsize=(7, 4.2))
        omega, est, tgt = self.welch()
        keep = omega > 0
        ax.loglog(omega[keep], est[keep], label="generated profile (Welch)", **kwargs)
        ax.loglog(omega[keep], tgt[keep], "k--", label=f"target: {self.spectrum.name}")
        finite = np.isfinite(tgt) & keep
        if np.any(finite):
            ax.set_xlim(omega[finite].min() / 2, omega[finite].max() * 2)
            ax.set_ylim(np.nanmin(tgt[finite]) / 100, np.nanmax(tgt[finite]) * 10)
        ax.set_xlabel("wave number $\\Omega$ [rad/m]")
        ax.set_ylabel("PSD $S(\\Omega)$ [m$^2$/(rad/m)], two-sided")
        ax.set_title(
            f"{self.length / 1000:g} km, seed {self.seed}, RMS "
            f"{np.std(self.elevation()) * 1e3:.3f} mm (target "
            f"{math.sqrt(self.target_variance) * 1e3:.3f} mm)"
        )
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
        return ax


def generate_profile(
    spectrum: TrackSpectrum,
    length: float,
    *,
    wavenumber_band: tuple[float, float],
    spacing: float,
    seed: int,
) -> TrackProfile:
    """A seeded profile with the PSD of ``spectrum`` over ``wavenumber_band``.

    Parameters
    ----------
    spectrum : TrackSpectrum
        The track spectrum the profile follows.
    length : float
        Requested length [m]; rounded up to a fast FFT size of grid points.
    wavenumber_band : (float, float)
        ``(Omega_lo, Omega_hi)`` [rad/m]; ``Omega_lo`` may be 0 (the profile then starts
        at its first harmonic ``2 pi / L``). ``Omega_hi`` must lie below the grid's Nyquist
        wave number ``pi / spacing``.
    spacing : float
        Grid spacing [m].
    seed : int
        Seed of the phases (numpy ``default_rng``); the same seed gives the same profile,
        bit for bit.

    Returns
    -------
    TrackProfile
        The profile: harmonics of deterministic amplitude and random phase, whose sample
        variance over the length is the PSD integral over the band.

    Raises
    ------
    InputError
        If the band holds fewer than ``MIN_HARMONICS`` harmonics at this length, or lies
        above the Nyquist wave number.
    """
    length = check_finite_positive("length", length)
    spacing = check_finite_positive("spacing", spacing)
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
        raise InputError([("seed", f"must be an integer >= 0, got {seed!r}")])
    lo, hi = (float(w) for w in wavenumber_band)
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo < 0 or hi <= lo:
        raise InputError([("wavenumber_band", f"need 0 <= lo < hi, got ({lo!r}, {hi!r})")])
    if hi > math.pi / spacing:
        raise InputError(
            [("spacing", f"{spacing:g} m is too coarse for wave numbers up to {hi:g} rad/m")]
        )
    points = length / spacing
    check_work(f"a track profile of {points:.3g} points", n_bytes=points * _BYTES_PER_POINT,
               seconds=points * 1e-7, change="shorten the length (--length-m) or raise the "
               "spacing (--spacing-m, or a lower upper frequency)")
    n = scipy.fft.next_fast_len(math.ceil(points), real=True)
    n += n % 2
    total = n * spacing
    d_omega = 2 * np.pi / total
    k = np.arange(n // 2 + 1)
    omega = k * d_omega
    edges_lo = np.clip(omega - d_omega / 2, lo, hi)
    edges_hi = np.clip(omega + d_omega / 2, lo, hi)
    inside = (edges_hi > edges_lo) & (k >= 1) & (k < n // 2)
    n_harm = int(np.count_nonzero(inside))
    if n_harm < MIN_HARMONICS:
        need = MIN_HARMONICS * 2 * np.pi / (hi - max(lo, 0.0))
        raise InputError(
            [
                (
                    "length",
                    f"{length:g} m is too short for the band [{lo:g}, {hi:g}] rad/m: it holds "
                    f"{n_harm} harmonics, at least {MIN_HARMONICS} are needed "
                    f"(use at least {need:.0f} m)",
                )
            ]
        )
    # variance of each bin, (1/pi) int S dOmega, by 4-point Gauss-Legendre (a bin is far
    # narrower than any feature of a track spectrum)
    var_bins = np.zeros(k.size)
    idx = np.nonzero(inside)[0]
    x, w = np.polynomial.legendre.leggauss(4)
    half = 0.5 * (edges_hi[idx] - edges_lo[idx])
    mid = 0.5 * (edges_hi[idx] + edges_lo[idx])
    nodes = mid[:, None] + half[:, None] * x[None, :]
    var_bins[idx] = (half[:, None] * w[None, :] * spectrum.psd(nodes)).sum(axis=1) / np.pi
    amplitude = np.sqrt(2.0 * var_bins)
    rng = np.random.default_rng(seed)
    phase = rng.uniform(0.0, 2 * np.pi, size=k.size)
    coefficients = (n / 2) * amplitude * np.exp(1j * phase)
    band = (float(edges_lo[idx].min()), float(edges_hi[idx].max()))
    return TrackProfile(
        spacing=spacing,
        coefficients=coefficients,
        n=n,
        wavenumber_band=band,
        target_variance=float(var_bins.sum()),
        spectrum=spectrum,
        seed=int(seed),
    )
