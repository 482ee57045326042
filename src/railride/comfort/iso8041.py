"""Frequency weightings Wb, Wc, Wd and Wk of ISO 8041 as analogue and digital filters.

Each weighting is the product of four analogue factors in ``s = i 2 pi f`` ([1]_, clause on
the frequency weightings and its parameter table; the same form as [2]_ Annex A):

* band-limiting high-pass ``H_h = s^2 / (s^2 + w1 s / Q1 + w1^2)``,
* band-limiting low-pass ``H_l = w2^2 / (s^2 + w2 s / Q2 + w2^2)``,
* acceleration-velocity transition ``H_t = (1 + s / w3) / (1 + s / (Q4 w4) + s^2 / w4^2)``,
* upward step ``H_s = (s^2 + w5 s / Q5 + w5^2) / (s^2 + w6 s / Q6 + w6^2)``,

times the gain ``K``, with ``w_i = 2 pi f_i``. A factor whose frequencies are infinite is 1.
``H_s`` tends to ``(f5 / f6)^2`` at low frequency and to 1 at high frequency, so ``K`` is
the high-frequency gain of the step. BS 6841 writes the same step normalised to 1 at low
frequency with ``K = 0.4`` for Wb ([4]_); ``1.024 (2.5 / 4)^2 = 0.4`` exactly, so the two
conventions give the same filter.

Parameters (Wb, Wc, Wd, Wk: the ISO 8041 parameter table as reproduced in [5]_ and [6]_,
which agree; Wb-en12299: below. Q1 = Q2 = 1/sqrt(2) exactly, ISO 2631-4 rounds Q1 of Wb to
0.71, [5]_ Note 1):

==========  ====  =====  ====  ====  ====  ====  ====  ====  ====  =====
name        f1    f2     f3    f4    Q4    f5    Q5    f6    Q6    K
==========  ====  =====  ====  ====  ====  ====  ====  ====  ====  =====
Wb          0.4   100    16    16    0.55  2.5   0.90  4.0   0.95  1.024
Wb-en12299  0.4   100    16    16    0.63  2.5   0.80  4.0   0.80  1.024
Wc          0.4   100    8     8     0.63  inf   -     inf   -     1
Wd          0.4   100    2     2     0.63  inf   -     inf   -     1
Wk          0.4   100    12.5  12.5  0.63  2.37  0.91  3.35  0.91  1
==========  ====  =====  ====  ====  ====  ====  ====  ====  ====  =====

Frequencies in Hz; ``f1 = 0.4`` Hz exactly (not 10^-0.4): with it the factors agree with the
tabulated factors of ISO 2631-1 Tables 3 and 4 ([2]_) to within 0.75 unit of their last
printed figure (one apparent misprint apart, ``docs/comfort.md``), and Wb, Wc, Wd and Wk
agree with the design-goal tables B.1, B.2, B.3 and B.8 of ISO 8041-1 Annex B ([1]_, four
figures, 0.1-400 Hz) within 0.005 dB and 0.05 degrees.

Wb comes in two named parameter sets (:data:`WB_VARIANTS`):

* ``"Wb"``: ISO 8041 / ISO 2631-4 / BS 6841 ([1]_, [3]_, [4]_, [5]_, [6]_); the curve that
  ISO 8041-1 Annex B Table B.1 tabulates;
* ``"Wb-en12299"``: Q4 = 0.63, Q5 = Q6 = 0.80, K = 0.4 with the step normalised at low
  frequency (1.024 here), the set of the public EN 12299 implementations comfpy and PyRidy
  and of a public ENV 12299 implementation that calls it the prestandard's ([8]_). The
  EN 12299 text was not reachable. Against ``"Wb"`` it is 0.922 to 1.133 times as large
  between 4 and 16 Hz (0.922 at 4.3 Hz, 1.133 at 16 Hz; 0.9215 to 1.1339 over all
  frequencies) and misses Table B.1 by up to 1.08 dB.

Digital filters (:func:`digital_weighting`) use the bilinear transform of each second-order
section with every break frequency pre-warped, ``f -> (fs / pi) tan(pi f / fs)``, so the
break frequencies of every section map exactly. The remaining error is the warping of the
frequency axis away from them. It grows like ``(f / fs)^2``: at ``fs = 1000`` Hz the digital
magnitude is within 0.13 % of the analogue one up to 20 Hz, 0.8 % up to 63 Hz and 1.5 % at
80 Hz; at ``fs = 2000`` Hz within 0.4 % up to 80 Hz; at ``fs = 500`` Hz 0.5 %, 3.3 % and
5.8 %. ``fs`` must be above ``2 f2 = 200`` Hz (the pre-warping of the 100 Hz band limit),
and 1000 Hz or more is advised.

References
----------
.. [1] ISO 8041-1:2017, Human response to vibration - Measuring instrumentation - Part 1:
   General purpose vibration meters (frequency weighting parameters; Annex B design
   goals, Tables B.1-B.9); ISO 8041:2005 has the same parameters. The text itself was not
   reachable; its parameter table is quoted from [5]_ and [6]_, its Annex B tables from
   the public transcription in jmrplens/phonometry, ``tests/reference_data/vibration.py``
   (``tests/data/iso8041_annex_b.csv``).
.. [2] ISO 2631-1:1997, Mechanical vibration and shock - Evaluation of human exposure to
   whole-body vibration - Part 1: General requirements, Annex A (transfer functions) and
   Tables 3 (Wk, Wd) and 4 (Wc).
.. [3] ISO 2631-4:2001, Part 4: Guidelines for the evaluation of the effects of vibration
   and rotational motion on passenger and crew comfort in fixed-guideway transport
   systems, Annex A (Wb).
.. [4] BS 6841:1987, Guide to measurement and evaluation of human exposure to whole-body
   mechanical vibration and repeated shock (Wb: Q = 0.71, 0.55, 0.90, 0.95, K = 0.4 with
   the step normalised to 1 at low frequency).
.. [5] Larson Davis, HVM200 Reference Manual, Table 3.1 "Parameters and transfer functions
   of the frequency weightings (source: ISO 8041)".
.. [6] SV SLA-PA201 vibration level meter manual, Appendix 3, Table 1 "Parameters of the
   transfer functions of frequency weightings" (ISO 2631 / ISO 8041).
.. [7] A. N. Rimell, N. J. Mansfield, "Design of digital filters for frequency weightings
   required for risk assessments of workers exposed to vibration", Industrial Health 45
   (2007) 512-519 (bilinear transform of the ISO weightings).
.. [8] Wb of the public EN 12299 code: tobias-bettinger/comfpy, ``comfpy/filters.py``
   (``Wb``); ifs-rwth-aachen/PyRidy, ``pyridy/processing/comfort.py``
   (``ComfortProcessor.Wb``); janiex/SimulinkMatlab, ``Matlab/env12299.m`` (type 1, "Wab",
   "defined in the env12299 standard", with Q1 = 0.71).
"""

from __future__ import annotations

__all__ = [
    "ISO8041_NAMES",
    "NAMES",
    "PARAMETERS",
    "WB_VARIANTS",
    "WeightingParameters",
    "apply_weighting",
    "check_wb_variant",
    "digital_weighting",
    "parameters",
    "weighting_response",
]

import math
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError, check_finite_positive

_Q_BUTTERWORTH = 1.0 / math.sqrt(2.0)
_ISO8041 = (
    "ISO 8041:2005 / ISO 8041-1:2017 parameter table "
    "(as quoted in the HVM200 manual Table 3.1 and the SLA-PA201 manual Table 1)"
)
_EN12299_CODE = (
    "public EN 12299 code: tobias-bettinger/comfpy comfpy/filters.py (Wb); "
    "ifs-rwth-aachen/PyRidy pyridy/processing/comfort.py (ComfortProcessor.Wb); "
    "janiex/SimulinkMatlab Matlab/env12299.m (ENV 12299, Q1 = 0.71); "
    "Q4 = 0.63, Q5 = Q6 = 0.8, K = 0.4 with the step normalised to 1 at DC"
)


@dataclass(frozen=True)
class WeightingParameters:
    """Parameters of one ISO 8041 frequency weighting.

    Attributes
    ----------
    name : str
        ``"Wb"``, ``"Wb-en12299"``, ``"Wc"``, ``"Wd"`` or ``"Wk"``.
    f1, q1 : float
        Band-limiting high-pass corner [Hz] and its Q [-].
    f2, q2 : float
        Band-limiting low-pass corner [Hz] and its Q [-].
    f3, f4, q4 : float
        Acceleration-velocity transition: zero [Hz], pole [Hz] and pole Q [-]
        (``inf`` when absent).
    f5, q5, f6, q6 : float
        Upward step: zero pair [Hz] and Q, pole pair [Hz] and Q (``inf`` when absent).
    k : float
        Gain [-] (high-frequency gain of the upward step, ISO 8041 convention).
    use : str
        What the weighting is for.
    source : str
        Where the parameters come from.
    """

    name: str
    f1: float
    q1: float
    f2: float
    q2: float
    f3: float
    f4: float
    q4: float
    f5: float
    q5: float
    f6: float
    q6: float
    k: float
    use: str
    source: str


def _params(
    name: str,
    *,
    f3: float,
    f4: float,
    q4: float,
    f5: float,
    q5: float,
    f6: float,
    q6: float,
    k: float,
    use: str,
    source: str,
) -> WeightingParameters:
    return WeightingParameters(
        name=name,
        f1=0.4,
        q1=_Q_BUTTERWORTH,
        f2=100.0,
        q2=_Q_BUTTERWORTH,
        f3=f3,
        f4=f4,
        q4=q4,
        f5=f5,
        q5=q5,
        f6=f6,
        q6=q6,
        k=k,
        use=use,
        source=source,
    )


_INF = math.inf

PARAMETERS = MappingProxyType(
    {
        "Wb": _params(
            "Wb",
            f3=16.0,
            f4=16.0,
            q4=0.55,
            f5=2.5,
            q5=0.90,
            f6=4.0,
            q6=0.95,
            k=1.024,
            use="vertical (z) comfort of seated, standing and recumbent passengers in rail "
            "vehicles (ISO 2631-4, EN 12299)",
            source=f"{_ISO8041}; ISO 2631-4:2001 Annex A; BS 6841:1987 (K = 0.4 normalised at DC)",
        ),
        "Wb-en12299": _params(
            "Wb-en12299",
            f3=16.0,
            f4=16.0,
            q4=0.63,
            f5=2.5,
            q5=0.80,
            f6=4.0,
            q6=0.80,
            k=1.024,  # 0.4 (4 / 2.5)^2: K = 0.4 of the sources, with the step normalised at DC
            use="vertical (z) comfort in rail vehicles, the Wb of public EN 12299 code",
            source=_EN12299_CODE,
        ),
        "Wc": _params(
            "Wc",
            f3=8.0,
            f4=8.0,
            q4=0.63,
            f5=_INF,
            q5=1.0,
            f6=_INF,
            q6=1.0,
            k=1.0,
            use="seat-back, x direction (ISO 2631-1, EN 12299)",
            source=f"{_ISO8041}; ISO 2631-1:1997 Table A.1 and Table 4",
        ),
        "Wd": _params(
            "Wd",
            f3=2.0,
            f4=2.0,
            q4=0.63,
            f5=_INF,
            q5=1.0,
            f6=_INF,
            q6=1.0,
            k=1.0,
            use="horizontal (x, y) comfort, seated, standing, recumbent (ISO 2631-1, EN 12299)",
            source=f"{_ISO8041}; ISO 2631-1:1997 Table A.1 and Table 3",
        ),
        "Wk": _params(
            "Wk",
            f3=12.5,
            f4=12.5,
            q4=0.63,
            f5=2.37,
            q5=0.91,
            f6=3.35,
            q6=0.91,
            k=1.0,
            use="vertical (z) health and comfort, seated and standing (ISO 2631-1)",
            source=f"{_ISO8041}; ISO 2631-1:1997 Table A.1 and Table 3",
        ),
    }
)
"""The parameters by name (read-only mapping)."""

ISO8041_NAMES = ("Wb", "Wc", "Wd", "Wk")
"""The weightings of ISO 8041 (ISO 2631-1, ISO 2631-4 parameters)."""

WB_VARIANTS = ("Wb", "Wb-en12299")
"""The two named parameter sets of Wb: ISO 8041 / ISO 2631-4, and public EN 12299 code."""

NAMES = tuple(PARAMETERS)
"""Every name this module knows: ``("Wb", "Wb-en12299", "Wc", "Wd", "Wk")``."""


def parameters(name: str) -> WeightingParameters:
    """The :class:`WeightingParameters` of weighting ``name``.

    Parameters
    ----------
    name : str
        An ISO 8041 weighting of :data:`NAMES` (``"Wb"``, ``"Wb-en12299"``, ``"Wc"``,
        ``"Wd"``, ``"Wk"``).

    Returns
    -------
    WeightingParameters
        Its corner frequencies [Hz], quality factors [-] and gain [-].

    Raises
    ------
    InputError
        For an unknown name; the message lists the known ones.

    Examples
    --------
    >>> p = parameters("Wb")
    >>> p.f3, p.q4, p.q5, p.q6, p.k
    (16.0, 0.55, 0.9, 0.95, 1.024)
    >>> p = parameters("Wb-en12299")
    >>> p.q4, p.q5, p.q6, round(p.k * (p.f5 / p.f6) ** 2, 12)
    (0.63, 0.8, 0.8, 0.4)
    """
    try:
        return PARAMETERS[name]
    except (KeyError, TypeError):
        known = ", ".join(repr(n) for n in NAMES)
        raise InputError(
            [("name", f"unknown ISO 8041 weighting {name!r}; known: {known}")]
        ) from None


def check_wb_variant(wb: str, name: str = "wb") -> str:
    """``wb`` if it names a Wb parameter set (:data:`WB_VARIANTS`), else :class:`InputError`.

    Parameters
    ----------
    wb : str
        The name to check (``"Wb"`` or ``"Wb-en12299"``).
    name : str
        Argument name used in the message.

    Returns
    -------
    str
        ``wb``.

    Raises
    ------
    InputError
        If ``wb`` is not a name of :data:`WB_VARIANTS`.

    Examples
    --------
    >>> check_wb_variant("Wb-en12299")
    'Wb-en12299'
    """
    if isinstance(wb, str) and wb in WB_VARIANTS:
        return wb
    known = ", ".join(repr(n) for n in WB_VARIANTS)
    raise InputError([(name, f"must be one of {known}, got {wb!r}")])


def as_frequencies(f: ArrayLike, name: str = "f") -> NDArray[np.float64]:
    """``f`` as a float array of finite frequencies > 0 [Hz], or :class:`InputError`.

    Empty input and any NaN, infinite, zero or negative value are refused; the message
    names ``name`` and the first bad value.
    """
    try:
        x = np.asarray(f, dtype=float)
    except (TypeError, ValueError):
        raise InputError([(name, f"must be frequencies [Hz], got {f!r}")]) from None
    if x.size == 0:
        raise InputError([(name, f"must not be empty, got {x.tolist()!r}")])
    bad = ~(np.isfinite(x) & (x > 0))
    if np.any(bad):
        flat = x.ravel()
        i = int(np.flatnonzero(bad.ravel())[0])
        where = "" if x.ndim == 0 else f" at index {i}" if x.ndim == 1 else f" at flat index {i}"
        raise InputError(
            [(name, f"frequencies must be finite and > 0 [Hz], got {float(flat[i])!r}{where}")]
        )
    return x


def _second_order(s: NDArray[np.complex128], f: float, q: float) -> NDArray[np.complex128]:
    """``1 + s / (q w) + s^2 / w^2`` with ``w = 2 pi f`` (1 for infinite ``f``)."""
    if math.isinf(f):
        return np.ones_like(s)
    x = s / (2 * math.pi * f)
    return 1.0 + x / q + x * x


def _response(p: WeightingParameters, f: NDArray[np.float64]) -> NDArray[np.complex128]:
    s: NDArray[np.complex128] = np.asarray(2j * np.pi * f, dtype=np.complex128)
    x1 = s / (2 * math.pi * p.f1)
    h = x1 * x1 / _second_order(s, p.f1, p.q1)  # high-pass
    h = h / _second_order(s, p.f2, p.q2)  # low-pass
    num = np.ones_like(s) if math.isinf(p.f3) else 1.0 + s / (2 * math.pi * p.f3)
    h = h * num / _second_order(s, p.f4, p.q4)  # a-v transition
    if not (math.isinf(p.f5) and math.isinf(p.f6)):
        step = _second_order(s, p.f5, p.q5) / _second_order(s, p.f6, p.q6)
        h = h * step * (p.f5 / p.f6) ** 2  # upward step, -> (f5/f6)^2 at DC, 1 at HF
    return p.k * h


def weighting_response(name: str, f: ArrayLike) -> NDArray[np.complex128]:
    """Complex analogue frequency response of weighting ``name`` at ``f`` [Hz].

    Parameters
    ----------
    name : {"Wb", "Wb-en12299", "Wc", "Wd", "Wk"}
        Weighting.
    f : float or array_like
        Frequencies [Hz], finite and > 0.

    Returns
    -------
    ndarray of complex, shape of ``f``
        ``K H_h H_l H_t H_s`` at ``s = i 2 pi f`` [-] (acceleration in, weighted
        acceleration out).

    References
    ----------
    ISO 8041-1:2017 parameter table; ISO 2631-1:1997 Annex A (module docstring).

    Examples
    --------
    Factors at the reference frequency 100 rad/s as quoted from ISO 8041 (ZETLAB
    weighting-filter documentation): Wb 0.8126, Wd 0.1261.

    >>> f_ref = 100 / (2 * np.pi)
    >>> print(f"{abs(weighting_response('Wb', f_ref)):.4f}")
    0.8126
    >>> print(f"{abs(weighting_response('Wd', f_ref)):.4f}")
    0.1261
    >>> np.round(abs(weighting_response("Wk", [1.0, 4.0, 8.0])), 3)
    array([0.482, 0.967, 1.036])
    """
    p = parameters(name)
    return _response(p, as_frequencies(f))


def _prewarp(f: float, fs: float) -> float:
    """Angular frequency [rad/s] pre-warped for the bilinear transform at ``fs``."""
    return 2.0 * fs * math.tan(math.pi * f / fs)


def digital_weighting(name: str, fs: float) -> NDArray[np.float64]:
    """Digital IIR filter of weighting ``name`` at sampling rate ``fs``, as SOS.

    Each analogue second-order factor is mapped by the bilinear transform after
    pre-warping its break frequencies, so each section is exact at its own break
    frequencies; the gain ``K`` is in the first section.

    Parameters
    ----------
    name : {"Wb", "Wb-en12299", "Wc", "Wd", "Wk"}
        Weighting.
    fs : float
        Sampling rate [Hz]; must exceed ``2 f2 = 200`` Hz. Accuracy against the analogue
        magnitude: 1.5 % at 80 Hz and 0.13 % up to 20 Hz for ``fs = 1000`` Hz; the error
        scales as ``(f / fs)^2`` (module docstring).

    Returns
    -------
    ndarray, shape (n_sections, 6)
        Second-order sections for :func:`scipy.signal.sosfilt`.

    References
    ----------
    Rimell & Mansfield (2007), bilinear transform of the ISO weightings (module
    docstring, [7]).

    Examples
    --------
    >>> from scipy.signal import sosfreqz
    >>> sos = digital_weighting("Wk", 1000.0)
    >>> sos.shape
    (4, 6)
    >>> _, h = sosfreqz(sos, worN=[4.0], fs=1000.0)
    >>> print(f"{abs(h[0]):.4f} {abs(weighting_response('Wk', 4.0)):.4f}")
    0.9672 0.9672
    """
    p = parameters(name)
    fs = check_finite_positive("fs", fs)
    highest = max(v for v in (p.f1, p.f2, p.f3, p.f4, p.f5, p.f6) if math.isfinite(v))
    if not fs > 2.0 * highest:
        raise InputError(
            [
                (
                    "fs",
                    f"must exceed twice the highest break frequency of {name} "
                    f"({highest:g} Hz), got {fs!r}",
                )
            ]
        )
    w1, w2 = _prewarp(p.f1, fs), _prewarp(p.f2, fs)
    analog: list[tuple[list[float], list[float]]] = [
        ([1.0, 0.0, 0.0], [1.0, w1 / p.q1, w1 * w1]),
        ([w2 * w2], [1.0, w2 / p.q2, w2 * w2]),
    ]
    if math.isfinite(p.f4):
        w4 = _prewarp(p.f4, fs)
        if math.isfinite(p.f3):
            w3 = _prewarp(p.f3, fs)
            num = [w4 * w4 / w3, w4 * w4]
        else:
            num = [w4 * w4]
        analog.append((num, [1.0, w4 / p.q4, w4 * w4]))
    if math.isfinite(p.f5) and math.isfinite(p.f6):
        w5, w6 = _prewarp(p.f5, fs), _prewarp(p.f6, fs)
        analog.append(([1.0, w5 / p.q5, w5 * w5], [1.0, w6 / p.q6, w6 * w6]))
    rows = []
    for b, a in analog:
        from scipy import signal as _signal

        bz, az = _signal.bilinear(b, a, fs)
        bz = np.concatenate([np.zeros(3 - bz.size), bz])
        rows.append(np.concatenate([bz, az]) / az[0])
    sos = np.array(rows)
    sos[0, :3] *= p.k
    return sos


def apply_weighting(name: str, signal: ArrayLike, fs: float, axis: int = -1) -> NDArray[np.float64]:
    """Weighted time series: ``signal`` filtered by :func:`digital_weighting`.

    The filter is causal and starts from rest (as a measuring instrument): discard the
    first few seconds (the 0.4 Hz band limit settles in about 5 s) before taking an RMS.

    Parameters
    ----------
    name : {"Wb", "Wb-en12299", "Wc", "Wd", "Wk"}
        Weighting.
    signal : array_like
        Acceleration samples [m/s^2], finite, not empty along ``axis``.
    fs : float
        Sampling rate [Hz], > 200 Hz (1000 Hz or more advised).
    axis : int
        Time axis of ``signal``.

    Returns
    -------
    ndarray
        Weighted acceleration [m/s^2], same shape as ``signal``.

    Examples
    --------
    A 4 Hz sine through Wk comes out scaled by |Wk(4 Hz)| = 0.967:

    >>> t = np.arange(0.0, 20.0, 1e-3)
    >>> y = apply_weighting("Wk", np.sin(2 * np.pi * 4.0 * t), 1000.0)
    >>> print(f"{np.sqrt(2 * np.mean(y[10000:] ** 2)):.3f}")
    0.967
    """
    sos = digital_weighting(name, fs)
    try:
        x = np.asarray(signal, dtype=float)
    except (TypeError, ValueError):
        raise InputError([("signal", f"must be numbers, got {signal!r}")]) from None
    if x.ndim == 0 or not -x.ndim <= axis < x.ndim:
        raise InputError([("axis", f"must be an axis of signal (shape {x.shape}), got {axis!r}")])
    if x.shape[axis] == 0:
        raise InputError([("signal", f"must have samples along axis {axis}, got shape {x.shape}")])
    if not np.all(np.isfinite(x)):
        i = int(np.flatnonzero(~np.isfinite(x.ravel()))[0])
        raise InputError(
            [("signal", f"must be finite, got {float(x.ravel()[i])!r} at flat index {i}")]
        )
    from scipy import signal as _signal

    return np.asarray(_signal.sosfilt(sos, x, axis=axis), dtype=float)
