"""Comfort indices of a vehicle in the frequency domain, at points of the car body.

For each point ``x`` the weighted RMS ``a_w = sqrt((1/pi) int omega^4 G |H|^2 |W|^2
domega)`` is computed with the core's converged quadrature (:func:`railride.rms` with a
``weighting``) for Wb (EN 12299), Wk (ISO 2631-1, vertical, seated) and Sperling's
vertical weighting, and from them:

* ``comfort_index_n``: EN 12299 ``N = 6 a_wb`` with the overall Wb-weighted RMS in place of
  the 95th percentile of 5-s RMS values (the common frequency-domain simplification);
* ``comfort_index_n_p95``: EN 12299 ``N = 6 a_ZP95^Wb`` with the percentile estimated for a
  stationary Gaussian response from its PSD (:func:`.en12299.comfort_index_from_psd`);
* ``sperling_wz``: Sperling's ``Wz = 4.42 a_w^0.3`` (the RMS form, independent of record
  length; :func:`.sperling.ride_index`).

The variants are arguments (``docs/comfort.md``): ``wb=`` the parameter set of Wb for the
EN 12299 indices (``"Wb"``, ISO 8041 / ISO 2631-4, by default, or ``"Wb-en12299"``, that of
public EN 12299 code; :data:`.en12299.DEFAULT_WB`), ``sperling_form=`` the convention of
Sperling's RMS form (``"amplitude"``, 4.42, by default, or ``"rms"``, 3.98) and
``sperling_band=`` its band (``"analysis"``, the band of the other indices, by default, or
``"classic"``, that band cut to 0.5-30 Hz).

The criteria of :func:`railride.optimize.optimal_damping` (``criterion=``) use the same
weightings; :func:`criterion` takes ``wb=`` and ``sperling_form=`` (its band is the
analysis band).
"""

from __future__ import annotations

__all__ = ["CRITERIA", "ComfortResult", "comfort", "criterion"]

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError
from ..model import _ResultMixin
from ..spectra import DEFAULT_BAND, Band, Weighting, acceleration_psd, rms
from ..track import TrackSpectrum, paper_track
from ..vehicle import Vehicle
from . import en12299, sperling, weighting

if TYPE_CHECKING:
    from matplotlib.axes import Axes

#: Optimisation criteria: name -> (weighting name or None, map from weighted RMS to value).
CRITERIA: dict[str, tuple[str | None, Callable[[float], float], str]] = {
    "rms": (None, lambda a: a, "RMS acceleration [m/s^2]"),
    "wb": ("Wb", lambda a: a, "Wb-weighted RMS acceleration [m/s^2]"),
    "wk": ("Wk", lambda a: a, "Wk-weighted RMS acceleration [m/s^2]"),
    "sperling": ("sperling-vertical", sperling.ride_index, "Sperling's Wz [-]"),
    "comfort": ("Wb", en12299.comfort_index_simplified, "EN 12299 N = 6 a_wb [-]"),
}

#: Points of the PSD grid for the Gaussian percentile estimate.
PSD_POINTS = 8001


def criterion(
    name: str,
    *,
    wb: str = en12299.DEFAULT_WB,
    sperling_form: str = sperling.DEFAULT_FORM,
) -> tuple[Weighting | None, Callable[[float], float], str]:
    """``(weighting, transform, label)`` of an optimisation criterion.

    The transform is increasing, so minimising the weighted RMS minimises the criterion.

    Parameters
    ----------
    name : {"rms", "wb", "wk", "sperling", "comfort"}
        Criterion (:data:`CRITERIA`).
    wb : {"Wb", "Wb-en12299"}
        Parameter set of Wb for ``"wb"`` and ``"comfort"`` (:mod:`.iso8041`).
    sperling_form : {"amplitude", "rms"}
        Convention of Sperling's RMS form for ``"sperling"`` (:mod:`.sperling`).

    Returns
    -------
    weighting : callable or None
        The frequency weighting ``W(f)`` (f in Hz) of the criterion; ``None`` for
        ``"rms"``.
    transform : callable
        The increasing map from the weighted RMS [m/s^2] to the criterion's value.
    label : str
        The criterion's name with its unit, for tables and plots.

    Raises
    ------
    InputError
        For an unknown criterion, Wb parameter set or Sperling form.

    Examples
    --------
    >>> w, t, label = criterion("sperling", sperling_form="rms")
    >>> round(t(1.0), 2), label
    (3.98, "Sperling's Wz [-]")
    """
    from functools import partial

    from .iso8041 import check_wb_variant

    wb = check_wb_variant(wb)
    sperling.ride_index_form(sperling_form)
    try:
        wname, transform, label = CRITERIA[name]
    except KeyError:
        raise InputError(
            [("criterion", f"must be one of {', '.join(CRITERIA)}, got {name!r}")]
        ) from None
    if wname == "Wb":
        wname = wb
    if name == "sperling":
        transform = partial(sperling.ride_index, form=sperling_form)
    return (None if wname is None else weighting(wname)), transform, label


@dataclass(frozen=True, repr=False)
class ComfortResult(_ResultMixin):
    """Comfort indices at car body points, one value per ``x``.

    Attributes
    ----------
    speed : float
        [m/s].
    x : ndarray
        [m].
    awb_rms, awk_rms, sperling_aw_rms : ndarray
        Wb-, Wk- and Sperling-weighted RMS accelerations [m/s^2].
    sperling_wz : ndarray
        Sperling's Wz [-] (RMS form).
    comfort_index_n : ndarray
        EN 12299 ``6 a_wb`` (simplified) [-].
    comfort_index_n_p95 : ndarray
        EN 12299 ``6 a_ZP95^Wb``, Gaussian estimate of the percentile [-].
    limits_hz : tuple of float
        The band [Hz].
    wb : str
        Parameter set of Wb behind ``awb_rms`` and the EN 12299 indices.
    sperling_form : str
        Convention of ``sperling_wz`` (:data:`.sperling.RIDE_INDEX_FORMS`).
    sperling_band : str
        ``"analysis"`` or ``"classic"``.
    sperling_limits_hz : tuple of float
        The band of ``sperling_aw_rms`` [Hz].
    """

    speed: float
    x: NDArray[np.float64]
    awb_rms: NDArray[np.float64]
    awk_rms: NDArray[np.float64]
    sperling_aw_rms: NDArray[np.float64]
    sperling_wz: NDArray[np.float64]
    comfort_index_n: NDArray[np.float64]
    comfort_index_n_p95: NDArray[np.float64]
    limits_hz: tuple[float, float]
    wb: str
    sperling_form: str
    sperling_band: str
    sperling_limits_hz: tuple[float, float]

    @property
    def comfort_classes(self) -> list[str]:
        """EN 12299 class of each ``comfort_index_n`` (simplified)."""
        return [en12299.comfort_class(float(n)) for n in self.comfort_index_n]

    @property
    def comfort_classes_p95(self) -> list[str]:
        """EN 12299 class of each ``comfort_index_n_p95``."""
        return [en12299.comfort_class(float(n)) for n in self.comfort_index_n_p95]

    @property
    def sperling_scale(self) -> list[str]:
        """Sperling's ride-quality text of each ``sperling_wz``."""
        return [sperling.sperling_scale(float(w)) for w in self.sperling_wz]

    _summary_fields = ("speed", "x", "awb_rms", "comfort_index_n", "comfort_index_n_p95",
                       "sperling_wz", "limits_hz", "wb", "sperling_form")

    def to_dict(self) -> dict[str, Any]:
        """Every field as plain Python types, with the EN 12299 classes and Sperling's scale.

        Returns
        -------
        dict
            The fields (as :meth:`railride.model._ResultMixin.to_dict`), and
            ``comfort_classes``, ``comfort_classes_p95`` and ``sperling_scale`` as text.
        """
        return {**super().to_dict(), "comfort_classes": self.comfort_classes,
                "comfort_classes_p95": self.comfort_classes_p95,
                "sperling_scale": self.sperling_scale}

    def plot(self, ax: Axes | None = None, **kwargs: Any) -> Axes:
        """EN 12299 ``N``, ``N_P95`` and Sperling's ``Wz`` along ``x``.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on; a new figure by default.
        **kwargs
            Passed to :func:`railride.plots.plot_comfort`.

        Returns
        -------
        matplotlib.axes.Axes
            The axes drawn on.
        """
        from ..plots import plot_comfort

        return plot_comfort(self, ax=ax, **kwargs)


def comfort(
    vehicle: Vehicle,
    speed: float | None = None,
    x: ArrayLike = 0.0,
    *,
    speed_kmh: float | None = None,
    band: Band = DEFAULT_BAND,
    track: TrackSpectrum | None = None,
    filtering: str | bool = "geometric",
    wb: str = en12299.DEFAULT_WB,
    sperling_form: str = sperling.DEFAULT_FORM,
    sperling_band: str = sperling.DEFAULT_BAND,
) -> ComfortResult:
    """Comfort indices of the car body at ``x`` [m] at ``speed`` [m/s] over ``band``.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle (one design).
    speed : float
        Speed [m/s].
    x : float or array_like
        Car body positions [m] from the centre, positive towards the leading end.
    speed_kmh : float, optional
        The speed in km/h instead of ``speed`` (:func:`railride.errors.resolve_speed`).
    band : Band
        Band of the weighted RMS values; default :data:`railride.spectra.DEFAULT_BAND`
        (0.4-80 Hz).
    track : TrackSpectrum, optional
        Track irregularity spectrum; default the paper's.
    filtering : {"geometric", "none", "in-phase"}
        Input filtering of the axles, as in :func:`railride.rms`.
    wb : {"Wb", "Wb-en12299"}
        Parameter set of Wb for ``awb_rms`` and the EN 12299 indices (:mod:`.en12299`).
    sperling_form : {"amplitude", "rms"}
        ``Wz = 4.42 a_w^0.3`` or ``3.98 a_w^0.3`` (:mod:`.sperling`).
    sperling_band : {"analysis", "classic"}
        Sperling's ``a_w`` over ``band`` or over ``band`` cut to 0.5-30 Hz.

    Returns
    -------
    ComfortResult
        The weighted RMS accelerations [m/s^2] and the comfort indices [-], one value
        per ``x``.

    Examples
    --------
    >>> from railride import Band, paper_vehicle
    >>> c = comfort(paper_vehicle(), 160 / 3.6, [0.0, 9.6], band=Band(wavelength_min=1.5))
    >>> [round(float(n), 2) for n in c.comfort_index_n]
    [0.17, 0.5]
    """
    from ..errors import resolve_speed
    from .iso8041 import check_wb_variant

    speed = resolve_speed(speed, speed_kmh)
    wb = check_wb_variant(wb)
    sperling.ride_index_form(sperling_form)
    if sperling_band not in sperling.BANDS:
        sperling.band_limits(sperling_band, (0.0, 1.0))  # raises, naming the known bands
    track = paper_track() if track is None else track
    xs = np.atleast_1d(np.asarray(x, dtype=float))
    common = {"band": band, "track": track, "filtering": filtering}
    awb = rms(vehicle, speed, xs, weighting=weighting(wb), **common)  # type: ignore[arg-type]
    wk = rms(vehicle, speed, xs, weighting=weighting("Wk"), **common)  # type: ignore[arg-type]
    sp_limits = sperling.band_limits(sperling_band, awb.limits_hz)
    if sp_limits != awb.limits_hz:
        common["band"] = Band(f_min=sp_limits[0], f_max=sp_limits[1])
    sp = rms(vehicle, speed, xs, weighting=weighting("sperling-vertical"),
             **common)  # type: ignore[arg-type]
    lo, hi = awb.limits_hz
    f = np.linspace(max(lo, hi * 1e-5), hi, PSD_POINTS)
    psd = acceleration_psd(vehicle, f, speed, xs, track=track,
                           filtering=filtering).carbody_one_sided_hz
    p95 = np.array([en12299.comfort_index_from_psd(f, psd[:, j], wb=wb).value
                    for j in range(xs.size)])
    return ComfortResult(
        speed=awb.speed,
        x=xs,
        awb_rms=awb.carbody,
        awk_rms=wk.carbody,
        sperling_aw_rms=sp.carbody,
        sperling_wz=np.array([sperling.ride_index(float(a), sperling_form)
                              for a in sp.carbody]),
        comfort_index_n=np.array(
            [en12299.comfort_index_simplified(float(a)) for a in awb.carbody]
        ),
        comfort_index_n_p95=p95,
        limits_hz=awb.limits_hz,
        wb=wb,
        sperling_form=sperling_form,
        sperling_band=sperling_band,
        sperling_limits_hz=sp.limits_hz,
    )
