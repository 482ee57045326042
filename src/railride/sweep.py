"""Design sweeps: RMS and comfort over a (speed x primary x secondary damping x point) cube.

Structure used ("speed from the structure"): the axle-to-output transfer
functions ``T_a(omega)`` of a design do not depend on speed; speed enters only through the
axle phases and the track PSD. With ``Delta_k`` the distinct positive differences of axle
positions,

    |H|^2 = sum_a |T_a|^2 + 2 Re sum_k Q_k e^{i omega Delta_k / V},
    Q_k = sum_{(a, b): x_a - x_b = Delta_k} T_a conj(T_b),

so the mean squares of a block of designs at all speeds are one real matrix product
``[Q_0 | Re Q_k | Im Q_k] @ [W ; 2 W cos ; -2 W sin]`` over the frequency axis, with
``W[f, s]`` the quadrature weight times ``omega^4 G(omega, V_s)`` and the band of speed
``s``. One frequency grid serves all speeds: its panels follow the shortest filter period
(the lowest speed) and have edges at every speed's band limits.

Designs are processed in blocks (memory bounded by ``block``), locally in threads or on a
Dask cluster; finished blocks are saved in ``FILE.parts/`` so that ``resume`` continues a
killed sweep; the result file is written atomically. The store's guarantees (what is ever
deleted, locking, damaged parts, interrupts, a full disk) are in ``docs/reliability.md``.
"""

from __future__ import annotations

__all__ = [
    "SweepInterrupted",
    "SweepSpec",
    "SweepStoreWarning",
    "default_block",
    "parse_range",
    "run_sweep",
    "sweep_block",
]

import contextvars
import dataclasses
import hashlib
import json
import math
import os
import re
import secrets
import shutil
import stat
import threading
import warnings
import zipfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import __version__
from .errors import (
    InputError,
    RailrideError,
    RailrideWarning,
    check_speed,
    check_work,
    resolve_speed,
)
from .linalg import solve_pattern
from .model import build_model
from .response import axle_inputs, axle_transfer, check_filtering, output_rows
from .spectra import DEFAULT_BAND, Band, panel_edges
from .track import TrackSpectrum, paper_track
from .vehicle import Vehicle

Progress = Callable[[int, int], None]


def parse_range(text: str, option: str = "range") -> NDArray[np.float64]:
    """The values of a range written ``"A:B:N"``, as ``--speeds`` and ``--zeta-*`` take it.

    ``N`` values from ``A`` to ``B`` inclusive (``N >= 1``, ``A <= B``; ``N = 1`` needs
    ``A == B``); a single number ``"A"`` is ``A:A:1``.

    Parameters
    ----------
    text : str
        ``"A:B:N"`` or ``"A"``; ``A`` and ``B`` in the unit of the quantity ranged over.
    option : str
        The field named in the message of a refused text (the command line's option).

    Returns
    -------
    ndarray, shape (N,)
        ``N`` equally spaced values from ``A`` to ``B``, in the unit of ``A`` and ``B``.

    Raises
    ------
    InputError
        Naming ``option``, for text of another form, non-finite ends, ``N < 1``,
        ``A > B``, or ``N = 1`` with ``A != B``.
    """
    parts = str(text).split(":")
    try:
        if len(parts) == 1:
            a = b = float(parts[0])
            n = 1
        elif len(parts) == 3:
            a, b, n = float(parts[0]), float(parts[1]), int(parts[2])
        else:
            raise ValueError
    except ValueError:
        raise InputError(
            [(option, f"must be A:B:N (N values from A to B inclusive), got {text!r}")]
        ) from None
    if not (math.isfinite(a) and math.isfinite(b)):
        raise InputError([(option, f"A and B must be finite, got {text!r}")])
    if n < 1:
        raise InputError([(option, f"N must be >= 1, got {text!r}")])
    if a > b:
        raise InputError([(option, f"A must not exceed B, got {text!r}")])
    if n == 1 and a != b:
        raise InputError([(option, f"N = 1 needs A == B, got {text!r}")])
    return np.linspace(a, b, n)


#: Memory per value of the cube [bytes]: the RMS, weighted RMS and comfort arrays, their
#: blocks and the netCDF buffer.
_BYTES_PER_VALUE = 64
#: Estimated time per design and speed at level 0 [s] (``docs/performance.md`` measures
#: about 5e-6 on 2 cores; the estimate errs on the safe side).
_SECONDS_PER_DESIGN_SPEED = 2e-5
#: Memory [bytes] and time [s] of the per-speed context (quadrature weights of the band
#: at that speed), measured at level 0 with 1000 speeds and one design: about 0.19 MB and
#: 1.3 ms per speed on 2 loaded cores (the weights are built in chunks of speeds).
_BYTES_PER_SPEED = 3e5
_SECONDS_PER_SPEED = 3e-3


class _Resolved(np.ndarray):
    """The speeds a :class:`SweepSpec` stored (both units): told apart from speeds a
    caller gives, so that ``dataclasses.replace(spec, speed=...)`` and
    ``replace(spec, speed_kmh=...)`` both take the new axis."""


@dataclass(frozen=True, kw_only=True)
class SweepSpec:
    """What a sweep computes.

    Attributes
    ----------
    vehicle : Vehicle
    speed_kmh, zeta_primary, zeta_secondary, x : ndarray
        The axes of the cube (speeds [km/h], damping ratios [-], car body points [m]).
    speed : ndarray
        The speeds in SI [m/s]. Give either ``speed`` or ``speed_kmh``
        (:func:`railride.errors.resolve_speed`); both are set from the one given, and the
        cube's axis is ``speed_kmh``. All fields are keywords.
    band : Band
        Default :data:`railride.spectra.DEFAULT_BAND` (0.4-80 Hz).
    track : TrackSpectrum
        Default: the paper's.
    filtering : str
    level : int
        Quadrature level (0: panels of 4 % of the frequency; each level halves them).
        :func:`converged_level` finds the level that meets a tolerance.
    """

    vehicle: Vehicle
    # both speeds are arrays after __post_init__, which sets them from the one given
    speed_kmh: NDArray[np.float64] = None  # type: ignore[assignment]
    zeta_primary: NDArray[np.float64]
    zeta_secondary: NDArray[np.float64]
    x: NDArray[np.float64]
    speed: NDArray[np.float64] = dataclasses.field(
        default=None, compare=False)  # type: ignore[arg-type]
    band: Band = DEFAULT_BAND
    track: TrackSpectrum = dataclasses.field(default_factory=paper_track)
    filtering: str = "geometric"
    level: int = 0

    def __post_init__(self) -> None:
        if self.speed is not None and self.speed_kmh is not None:
            # dataclasses.replace passes both back, the one it changes as given and the
            # other as this class stored it (_Resolved): the given one wins
            if isinstance(self.speed, _Resolved):  # km/h kept when neither changes
                object.__setattr__(self, "speed", None)
            elif isinstance(self.speed_kmh, _Resolved):
                object.__setattr__(self, "speed_kmh", None)
        resolve_speed(self.speed, self.speed_kmh, "speed")  # exactly one of the two
        name = "speed_kmh" if self.speed_kmh is not None else "speed"
        given = self.speed_kmh if self.speed_kmh is not None else self.speed
        try:
            kmh = np.atleast_1d(np.asarray(given, dtype=float))
        except (TypeError, ValueError):
            raise InputError([(name, f"must be numbers, got {given!r}")]) from None
        if self.speed_kmh is None:
            kmh = kmh * 3.6
        if kmh.ndim != 1 or kmh.size == 0:
            raise InputError([(name, f"must be a non-empty list of speeds, got shape "
                                     f"{kmh.shape}")])
        for v in kmh:
            check_speed(float(v) / 3.6, name)
        kmh = np.asarray(kmh).view(_Resolved)
        object.__setattr__(self, "speed_kmh", kmh)
        object.__setattr__(self, "speed", (np.asarray(kmh) / 3.6).view(_Resolved))
        n_speed = int(np.size(self.speed_kmh))
        n = n_speed * self.n_designs
        n_x = max(int(np.size(self.x)), 1)
        scale = 2.0 ** max(self.level, 0)
        check_work(
            f"a sweep of {n:.3g} design-speeds at {n_x} points",
            n_bytes=n * (n_x + 1) * _BYTES_PER_VALUE + n_speed * _BYTES_PER_SPEED * scale,
            seconds=(n * _SECONDS_PER_DESIGN_SPEED + n_speed * _SECONDS_PER_SPEED) * scale,
            change="fewer speeds or damping ratios (--speed-kmh, --zeta-primary, "
            "--zeta-secondary A:B:N)",
        )

    @property
    def n_designs(self) -> int:
        """Number of designs, the primary times the secondary damping ratios."""
        return int(np.size(self.zeta_primary)) * int(np.size(self.zeta_secondary))

    def fingerprint(self) -> str:
        """A hash of everything that changes a number (for resuming).

        Returns
        -------
        str
            16 hexadecimal digits of the SHA-256 of the vehicle, the axes, the band, the
            track, the filtering, the level and railride's version.
        """
        doc = {
            "vehicle": self.vehicle.to_dict(),
            "speed_kmh": self.speed_kmh.tolist(),
            "zeta_primary": self.zeta_primary.tolist(),
            "zeta_secondary": self.zeta_secondary.tolist(),
            "x": self.x.tolist(),
            "band": self.band.describe(),
            "track": {k: str(v) for k, v in self.track.describe().items()},
            "filtering": self.filtering,
            "level": self.level,
            "version": __version__,
        }
        return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()[:16]


#: Gauss-Legendre nodes per panel of the transfer functions, and per panel of the
#: oscillatory weights.
_ORDER = 8
_SUB_ORDER = 32
#: Widest panel of the transfer functions [Hz, level 0]: they carry resonances only.
_MAX_PANEL = 1.0


def _limits(spec: SweepSpec) -> NDArray[np.float64]:
    return np.array(spec.band.limits_at(spec.speed_kmh / 3.6, spec.track))


def _grid(spec: SweepSpec) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Panel edges [Hz] and the transfer-function nodes [Hz], ``(n_panel, _ORDER)``."""
    limits = _limits(spec)
    edges = panel_edges(float(limits[:, 0].min()), float(limits[:, 1].max()), _MAX_PANEL,
                        spec.level)
    x, _ = np.polynomial.legendre.leggauss(_ORDER)
    half = 0.5 * np.diff(edges)
    mid = 0.5 * (edges[1:] + edges[:-1])
    return edges, mid[:, None] + half[:, None] * x[None, :]


@dataclass(frozen=True)
class _Context:
    """The design-independent part of a sweep: the nodes and the weight matrices.

    ``kind`` ``"pairs"``: the weights of the three car body products and of the bogie
    pitch of :func:`_pairs_block` (``rhs``: plain and Wb-weighted side by side,
    ``(3 F, 2 S)``; ``rhs_pitch``: ``(F, S)``). ``kind`` ``"general"``: the weights of the
    ``1 + 2 K`` products of every axle pair of :func:`mean_squares` (``rhs`` and
    ``rhs_wb``, ``((1 + 2 K) F, S)``), or of ``|H|^2`` with the speed-independent axle
    inputs ``u`` of the non-geometric filtering modes.
    """

    omega: NDArray[np.float64]
    deltas: NDArray[np.float64]
    keys: tuple[float, ...]
    kind: str
    rhs: NDArray[np.float64]
    rhs_wb: NDArray[np.float64] | None
    rhs_pitch: NDArray[np.float64] | None
    u: NDArray[np.complex128] | None


_CONTEXTS: dict[str, _Context] = {}
_CONTEXT_LOCK = threading.Lock()
#: Values of one (panel, speed, sub-node) array held at once while the weights are built.
_CONTEXT_CHUNK = 2**19


def _context_key(spec: SweepSpec, kind: str) -> str:
    """What the context depends on: speeds, band, track, filtering, level, the axle
    positions and the kind, not the damping ratios (so the single-design evaluations of
    an optimiser share one context)."""
    doc = {
        "speed_kmh": spec.speed_kmh.tolist(),
        "axles": build_model(spec.vehicle).axle_positions.tolist(),
        "band": spec.band.describe(),
        "track": {k: str(v) for k, v in spec.track.describe().items()},
        "filtering": spec.filtering,
        "level": spec.level,
        "kind": kind,
    }
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()[:16]


def _lagrange(t: NDArray[np.float64], nodes: NDArray[np.float64]) -> NDArray[np.float64]:
    """Lagrange basis on ``nodes`` evaluated at ``t``: shape ``t.shape + (n,)``."""
    out = np.ones((*t.shape, nodes.size))
    for j, xj in enumerate(nodes):
        for i, xi in enumerate(nodes):
            if i != j:
                out[..., j] *= (t - xi) / (xj - xi)
    return out


def _context(spec: SweepSpec, kind: str = "general") -> _Context:
    """The context of ``spec``, built once per process and key (under the lock, so
    threads that need it at the same time wait for one build); keyed by what it depends
    on, so it never changes a result."""
    key = _context_key(spec, kind)
    with _CONTEXT_LOCK:
        ctx = _CONTEXTS.get(key)
        if ctx is None:
            ctx = _build_context(spec, kind)
            if len(_CONTEXTS) >= 8:
                _CONTEXTS.clear()
            _CONTEXTS[key] = ctx
    return ctx


def _pair_geometry(x_a: NDArray[np.float64]) -> tuple[float, float] | None:
    """``(h, b)`` of two two-axle bogies with axles at ``b_i +- h`` and ``b = b_1 - b_2``,
    or ``None`` for another layout."""
    if x_a.size != 4:
        return None
    h1, h2 = 0.5 * (x_a[0] - x_a[1]), 0.5 * (x_a[2] - x_a[3])
    if not (h1 > 0 and abs(h1 - h2) <= 1e-9 * max(abs(h1), 1.0)):
        return None
    return float(h1), float(0.5 * (x_a[0] + x_a[1]) - 0.5 * (x_a[2] + x_a[3]))


def _panel_weights(e: NDArray[np.float64], basis0: NDArray[np.float64],
                   clip: tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64]]
                   ) -> NDArray[np.float64]:
    """``(P, 8, s)``: the integral of each basis function of each panel times ``e``
    (``(P, s, M)``, weights included): ``basis0`` on the whole panels, ``clip = (panels,
    speeds, basis)`` on those clipped by a band limit."""
    pc, sc, basis_c = clip
    n_p, n_s, n_m = e.shape
    w = (e.reshape(-1, n_m) @ basis0).reshape(n_p, n_s, -1)
    w[pc, sc] = np.einsum("km,kmj->kj", e[pc, sc], basis_c)
    return w.transpose(0, 2, 1)


def _build_context(spec: SweepSpec, kind: str) -> _Context:
    """The nodes and the speed-dependent weight matrices.

    Filon-type quadrature: on each panel the (smooth) products of transfer functions are
    represented by their degree-7 interpolant on the panel's 8 Gauss-Legendre nodes, and
    that interpolant is integrated against the oscillatory, speed-dependent factor
    ``omega^4 G(omega, V) phi(omega / V)`` clipped to each speed's band with 32-point
    Gauss-Legendre: the nodes need resolve the resonances only, not the filter. The
    factors ``phi`` of the ``"general"`` kind are ``1, 2 cos(omega Delta_k / V),
    -2 sin(omega Delta_k / V)``; those of the ``"pairs"`` kind (two bogies with axles at
    ``b_i +- h``, ``b = b_1 - b_2``) are ``4 cos^2(omega h / V) (1, 2 cos(omega b / V),
    -2 sin(omega b / V))`` for the car body and ``4 sin^2(omega h / V)`` for the bogie
    pitch. Within a panel the Lagrange basis at the sub-nodes is the same for every speed
    except on the panels clipped by a band limit (at most two per speed), which get their
    own; speeds are taken in chunks, so the memory does not grow with their number.
    """
    from .comfort import weighting

    speeds = spec.speed_kmh / 3.6
    limits = _limits(spec)
    edges, nodes = _grid(spec)
    n_p = nodes.shape[0]
    x8, _ = np.polynomial.legendre.leggauss(_ORDER)
    xs, ws = np.polynomial.legendre.leggauss(_SUB_ORDER)
    basis0 = _lagrange(xs, x8)  # (M, 8): the unclipped panels
    half_p = 0.5 * np.diff(edges)
    mid_p = 0.5 * (edges[1:] + edges[:-1])
    f_full = mid_p[:, None] + half_p[:, None] * xs  # (P, M)
    wb = weighting("Wb")

    def wb2(f: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.abs(np.asarray(wb(np.maximum(f, 1e-9)))) ** 2

    wb2_full = wb2(f_full)
    x_a = build_model(spec.vehicle).axle_positions
    deltas = np.asarray(np.round(np.subtract.outer(x_a, x_a), 9), dtype=np.float64)
    keys = tuple(sorted({float(d) for d in deltas.ravel() if d > 0}))
    omega = 2 * np.pi * nodes.ravel()
    u = None
    geometry = _pair_geometry(x_a)
    if kind == "pairs" and (spec.filtering != "geometric" or geometry is None):
        raise ValueError("the pairs context needs the geometric filter and two "
                         "two-axle bogies")
    if spec.filtering != "geometric":
        u = axle_inputs(omega, float(speeds[0]), x_a, spec.filtering)  # speed-independent

    def factors(om: NDArray[np.float64], v: NDArray[np.float64]
                ) -> tuple[list[NDArray[np.float64]], list[NDArray[np.float64]]]:
        """The car body and bogie pitch factors ``phi`` on ``om`` (P, s, M)."""
        vv = v[None, :, None]
        if kind == "pairs":
            assert geometry is not None
            h, b = geometry
            c2 = 4.0 * np.cos(om * (h / vv)) ** 2
            arg = om * (b / vv)
            return ([c2, 2.0 * c2 * np.cos(arg), -2.0 * c2 * np.sin(arg)],
                    [4.0 * np.sin(om * (h / vv)) ** 2])
        out = [np.ones_like(om)]
        if u is None:
            for dk in keys:
                arg = om * (dk / vv)
                out += [2.0 * np.cos(arg), -2.0 * np.sin(arg)]
        return out, []

    n_car = 3 if kind == "pairs" else (1 + 2 * len(keys) if u is None else 1)
    n_pitch = 1 if kind == "pairs" else 0
    n_s = speeds.size
    w_car = np.zeros((n_car, n_p, _ORDER, n_s))
    w_wb = np.zeros((n_car, n_p, _ORDER, n_s))
    w_pitch = np.zeros((n_pitch, n_p, _ORDER, n_s))
    chunk = max(1, _CONTEXT_CHUNK // (n_p * _SUB_ORDER))
    for s0 in range(0, n_s, chunk):
        sl = slice(s0, min(s0 + chunk, n_s))
        lim = limits[sl]
        a = np.maximum(edges[:-1, None], lim[None, :, 0])
        b = np.minimum(edges[1:, None], lim[None, :, 1])
        inside = b > a  # (P, s)
        clipped = inside & ((a > edges[:-1, None]) | (b < edges[1:, None]))
        half_sub = np.where(inside, 0.5 * (b - a), 0.0)
        f_sub = 0.5 * (a + b)[..., None] + half_sub[..., None] * xs  # (P, s, M)
        f_sub = np.where(inside[..., None], f_sub, 1.0)
        om = 2 * np.pi * f_sub
        g = np.stack([spec.track.psd_angular_frequency(om[:, j], float(v))
                      for j, v in enumerate(speeds[sl])], axis=1)
        base = (2.0 * half_sub[..., None] * ws) * om**4 * g  # (1/pi) * 2 pi * weights
        pc, sc = np.nonzero(clipped)
        w2 = np.broadcast_to(wb2_full[:, None, :], om.shape).copy()
        if pc.size:
            w2[pc, sc] = wb2(f_sub[pc, sc])
        basis_c = _lagrange((f_sub[pc, sc] - mid_p[pc, None]) / half_p[pc, None], x8)
        car, pitch = factors(om, speeds[sl])
        clip = (pc, sc, basis_c)
        for i, fa in enumerate(car):
            w_car[i, ..., sl] = _panel_weights(base * fa, basis0, clip)
            w_wb[i, ..., sl] = _panel_weights(base * fa * w2, basis0, clip)
        for i, fa in enumerate(pitch):
            w_pitch[i, ..., sl] = _panel_weights(base * fa, basis0, clip)
    flat = (-1, n_s)
    if kind == "pairs":
        rhs = np.concatenate([w_car.reshape(flat), w_wb.reshape(flat)], axis=1)
        return _Context(omega=omega, deltas=deltas, keys=keys, kind=kind, rhs=rhs,
                        rhs_wb=None, rhs_pitch=w_pitch.reshape(flat), u=u)
    return _Context(omega=omega, deltas=deltas, keys=keys, kind=kind,
                    rhs=w_car.reshape(flat), rhs_wb=w_wb.reshape(flat), rhs_pitch=None, u=u)


def sweep_block(spec: SweepSpec, designs: Sequence[int]) -> dict[str, NDArray[np.float64]]:
    """Mean squares of designs ``designs`` at every speed and point.

    A pure function of its arguments.

    Parameters
    ----------
    spec : SweepSpec
        The sweep.
    designs : sequence of int
        Flat indices over ``zeta_primary x zeta_secondary`` (primary major), each in
        ``[0, spec.n_designs)``.

    Returns
    -------
    dict of str to ndarray
        ``"ms"``, shape ``(n_d, n_speed, n_x)``: car body mean square acceleration;
        ``"ms_bogie_pitch"``, shape ``(n_d, n_speed)``: of the bogie pitch above the axle;
        ``"ms_wb"``, shape ``(n_d, n_speed, n_x)``: the car body's Wb-weighted; all
        [(m/s^2)^2], with ``n_d = len(designs)``.
    """
    ip, is_ = np.divmod(np.asarray(designs, dtype=int), spec.zeta_secondary.size)
    omega = 2 * np.pi * _grid(spec)[1].ravel()
    el = _eliminate(spec, np.unique(ip), omega)
    if el is not None and spec.filtering == "geometric" and _has_pairs(el, spec):
        return _pairs_block(spec, ip, is_, el, _context(spec, "pairs"))
    ctx = _context(spec, "general")
    t = (_transfer_direct(spec, ip, is_, omega) if el is None
         else _woodbury_transfer(el, spec, ip, is_))
    return mean_squares(t, ctx, spec.x.size)


def mean_squares(t: NDArray[np.complex128], ctx: _Context,
                 n_x: int) -> dict[str, NDArray[np.float64]]:
    """Mean squares at every speed from the axle transfer functions ``t[d, f, o, a]`` on
    the nodes of ``ctx`` (a ``"general"`` context; outputs: ``n_x`` car body points, then
    the bogie pitch)."""
    if ctx.kind != "general" or ctx.rhs_wb is None:
        raise ValueError("mean_squares needs a general context")
    n_d, n_f, n_o, _ = t.shape
    if ctx.u is None:
        blocks = [np.sum(t.real**2 + t.imag**2, axis=3)]
        for dk in ctx.keys:
            q = np.zeros((n_d, n_f, n_o), dtype=complex)
            for a, b in zip(*np.nonzero(ctx.deltas == dk), strict=True):
                q += t[..., a] * np.conj(t[..., b])
            blocks += [q.real, q.imag]
        lhs = np.concatenate([b.transpose(0, 2, 1) for b in blocks], axis=2)
    else:
        h = np.einsum("dfoa,fa->dof", t, ctx.u)
        lhs = h.real**2 + h.imag**2
    lhs = np.ascontiguousarray(lhs)  # (D, O, blocks * F)
    ms = (lhs.reshape(n_d * n_o, -1) @ ctx.rhs).reshape(n_d, n_o, -1).transpose(0, 2, 1)
    # the Wb weighting is needed for the car body rows only
    car = np.ascontiguousarray(lhs[:, :n_x]).reshape(n_d * n_x, -1)
    ms_wb = (car @ ctx.rhs_wb).reshape(n_d, n_x, -1).transpose(0, 2, 1)
    return {"ms": np.ascontiguousarray(ms[..., :n_x]),
            "ms_bogie_pitch": np.ascontiguousarray(ms[..., n_x]),
            "ms_wb": np.ascontiguousarray(ms_wb)}


def _transfer_direct(spec: SweepSpec, ip: NDArray[np.int64], is_: NDArray[np.int64],
                     omega: NDArray[np.float64]) -> NDArray[np.complex128]:
    """``T[d, f, o, a]``: one sparse elimination per design and node."""
    vehicles = [spec.vehicle.with_damping_ratios(primary=float(spec.zeta_primary[i]),
                                                 secondary=float(spec.zeta_secondary[j]))
                for i, j in zip(ip, is_, strict=True)]
    model = build_model(vehicles)
    rows = output_rows(model, spec.vehicle, spec.x, bogie_pitch=True)
    return axle_transfer(model, rows, omega)


@dataclass(frozen=True)
class _Elimination:
    """``Z0^-1 [R | U]`` of the primary damping ratios ``primaries`` at the nodes
    ``omega``, on the output rows and the damper directions: ``x[p, f, i, j]`` with rows
    ``i`` the ``n_o`` outputs then the ``r`` directions ``U^T`` and columns ``j`` the
    ``n_a`` axles then the ``r`` directions (so ``P, Q, Y, S`` are its four corners)."""

    primaries: NDArray[np.int64]
    omega: NDArray[np.float64]
    x: NDArray[np.complex128]
    gains: NDArray[np.float64]
    n_o: int
    n_a: int
    axle_positions: NDArray[np.float64]


def _eliminate(spec: SweepSpec, primaries: NDArray[np.int64],
               omega: NDArray[np.float64]) -> _Elimination | None:
    """One batched elimination of ``Z0`` (the dynamic stiffness without the secondary
    dampers) for the primary damping ratios ``primaries`` (indices into
    ``spec.zeta_primary``), or ``None`` where the secondary dampers are not a low-rank
    change of the damping matrix alone.

    The secondary dampers enter the damping matrix as ``zeta_c dC`` with ``dC = U G U^T``
    of low rank (one term per damper; found from the model, not assumed), and not the
    axle inputs.
    """
    v0 = spec.vehicle.with_damping_ratios(secondary=0.0)
    v1 = spec.vehicle.with_damping_ratios(secondary=1.0)
    m0, m1 = build_model(v0), build_model(v1)
    dc = m1.damping - m0.damping
    if np.any(m1.input_damping != m0.input_damping) or not np.allclose(dc, dc.T):
        return None
    lam, vec = np.linalg.eigh(dc)
    keep = np.abs(lam) > 1e-12 * max(float(np.abs(lam).max()), 1e-300)
    u_mat, gains = vec[:, keep], lam[keep]  # dC = U diag(gains) U^T
    rows = np.vstack([output_rows(m0, spec.vehicle, spec.x, bogie_pitch=True), u_mat.T])
    n_o, n_a = rows.shape[0] - u_mat.shape[1], m0.axle_positions.size
    x = _solve_augmented(spec, v0, primaries, omega, u_mat, rows)
    if x is None:  # small pivots, or a damping not linear in the ratio: one model each
        base = build_model([v0.with_damping_ratios(primary=float(spec.zeta_primary[p]))
                            for p in primaries])
        u_b = np.broadcast_to(u_mat, (primaries.size, *u_mat.shape))
        aug = dataclasses.replace(
            base,
            input_stiffness=np.concatenate([base.input_stiffness, u_b], axis=-1),
            input_damping=np.concatenate([base.input_damping, np.zeros_like(u_b)], axis=-1),
            axle_positions=np.concatenate([base.axle_positions,
                                           np.full(u_mat.shape[1], np.nan)]),
        )
        x = axle_transfer(aug, rows, omega)  # (n_b, F, O + r, A + r)
    return _Elimination(primaries=primaries, omega=omega, x=x, gains=gains, n_o=n_o,
                        n_a=n_a, axle_positions=m0.axle_positions)


def _solve_augmented(spec: SweepSpec, v0: Vehicle, primaries: NDArray[np.int64],
                     omega: NDArray[np.float64], u_mat: NDArray[np.float64],
                     rows: NDArray[np.float64]) -> NDArray[np.complex128] | None:
    """``rows Z0^-1 [R | U]`` for every primary damping ratio and node in one
    :func:`railride.linalg.solve_pattern` call, ``(n_b, F, rows, A + r)``; the damping
    matrices ``C = C_0 + zeta_b (C_1 - C_0)`` from two models (checked against a third),
    the output rows as explicit row combinations. ``None`` where the damping is not
    linear in the ratio or a pivot is small."""
    lo, hi = (build_model(v0.with_damping_ratios(primary=z)) for z in (0.0, 1.0))
    zb = spec.zeta_primary[primaries]
    probe = build_model(v0.with_damping_ratios(primary=float(zb[0])))
    dc, dcu = hi.damping - lo.damping, hi.input_damping - lo.input_damping
    for got, c0, dcx in ((probe.damping, lo.damping, dc),
                         (probe.input_damping, lo.input_damping, dcu)):
        if not np.allclose(got, c0 + zb[0] * dcx, rtol=1e-13, atol=0.0):
            return None
    if np.any(probe.stiffness != lo.stiffness) or np.any(probe.mass != lo.mass):
        return None
    n, n_a, n_f, n_b = lo.mass.shape[0], lo.axle_positions.size, omega.size, zb.size
    iw = (1j * omega)[None, :]
    w2 = (omega**2)[None, :]
    zcol = zb[:, None]
    z = {}
    for i, j in zip(*np.nonzero((lo.stiffness != 0) | (lo.mass != 0) | (lo.damping != 0)
                                | (dc != 0)), strict=True):
        e = (lo.stiffness[i, j] - w2 * lo.mass[i, j]
             + iw * (lo.damping[i, j] + zcol * dc[i, j]))  # (n_b, F)
        z[(int(i), int(j))] = np.ascontiguousarray(np.broadcast_to(e, (n_b, n_f))).ravel()
    rhs = []
    for i in range(n):
        ru = (lo.input_stiffness[i, :, None, None]
              + iw[None] * (lo.input_damping[i, :, None, None] + zcol[None] * dcu[i, :, None,
                                                                                     None]))
        ru = np.broadcast_to(ru, (n_a, n_b, n_f)).reshape(n_a, -1)
        ud = np.broadcast_to(u_mat[i, :, None], (u_mat.shape[1], n_b * n_f))
        rhs.append(np.concatenate([ru, ud.astype(complex)], axis=0))
    sol, suspect = solve_pattern(z, rhs, n)
    if np.any(suspect):
        return None
    out = np.zeros((rows.shape[0], n_a + u_mat.shape[1], n_b * n_f), dtype=complex)
    for o in range(rows.shape[0]):
        for k in np.nonzero(rows[o])[0]:
            out[o] += rows[o, k] * sol[k]
    return np.ascontiguousarray(
        out.reshape(rows.shape[0], -1, n_b, n_f).transpose(2, 3, 0, 1))


#: Two transfer columns are taken as equal when they differ by less than this relative
#: to the largest of them: rounding (exactly zero on the rigid and flexible vehicles,
#: 1e-15 with Maxwell dampers, whose internal nodes are eliminated in axle order).
_SYMMETRY_RTOL = 1e-13


def _has_pairs(el: _Elimination, spec: SweepSpec) -> bool:
    """Whether the symmetries of two symmetric two-axle bogies hold, detected on the
    elimination itself (equality to rounding, :data:`_SYMMETRY_RTOL`, at every node and
    primary damping ratio):

    * the two axles of each bogie give the same car body transfer functions and the same
      damper-direction responses (``P`` and ``Y`` columns 0 = 1 and 2 = 3), so with
      ``B_1 = T_0``, ``B_2 = T_2`` three real products per car body row,
      ``|B_1|^2 + |B_2|^2, Re B_1 conj(B_2), Im B_1 conj(B_2)``, carry every mean square;
    * the leading bogie's pitch does not see the secondary dampers (``Q`` is zero on its
      row) and is antisymmetric in its two axles and blind to the others, so
      ``|H_pitch|^2 = 4 sin^2(omega h / V) |G|^2`` with ``G = P[pitch, 0]`` of the
      primary damping ratio alone.
    """
    if _pair_geometry(el.axle_positions) is None or el.n_a != 4 or el.gains.size > 2:
        return False
    n_x, n_o = spec.x.size, el.n_o
    x = el.x
    car, ydir, pitch = x[:, :, :n_x, :4], x[:, :, n_o:, :4], x[:, :, n_x]

    def small(a: NDArray[np.complex128], scale: NDArray[np.complex128]) -> bool:
        return bool(np.max(np.abs(a), initial=0.0)
                    <= _SYMMETRY_RTOL * np.max(np.abs(scale), initial=0.0))

    return (small(car[..., 0] - car[..., 1], car) and small(car[..., 2] - car[..., 3], car)
            and small(ydir[..., 0] - ydir[..., 1], ydir)
            and small(ydir[..., 2] - ydir[..., 3], ydir)
            and small(pitch[..., 4:], x[:, :, :n_x, 4:])
            and small(pitch[..., 2:4], pitch[..., :2])
            and small(pitch[..., 0] + pitch[..., 1], pitch[..., :2]))


def _woodbury_transfer(el: _Elimination, spec: SweepSpec, ip: NDArray[np.int64],
                       is_: NDArray[np.int64]) -> NDArray[np.complex128]:
    """``T[d, f, o, a]`` from one elimination per primary damping ratio and node.

    With ``Z0`` the dynamic stiffness without the secondary dampers and
    ``D = i omega zeta_c G``, Woodbury's identity gives

        rows Z^-1 R = P - Q D (I + S D)^-1 Y,
        P = rows Z0^-1 R, Q = rows Z0^-1 U, S = U^T Z0^-1 U, Y = U^T Z0^-1 R,

    so each secondary damping ratio costs a few small products per node.
    """
    n_o, n_a, omega = el.n_o, el.n_a, el.omega
    r = el.gains.size
    out = np.empty((ip.size, omega.size, n_o, n_a), dtype=complex)
    for k, p in enumerate(el.primaries):
        sel = np.nonzero(ip == p)[0]
        x = el.x[k]
        p_, q_ = x[:, :n_o, :n_a], x[:, :n_o, n_a:]
        y_, s_ = x[:, n_o:, :n_a], x[:, n_o:, n_a:]
        zc = spec.zeta_secondary[is_[sel]]  # (n_sel,)
        d = np.asarray(1j * omega[None, :, None] * zc[:, None, None] * el.gains[None, None, :],
                       dtype=np.complex128)
        dz = d[..., None] * _small_solve(s_, d, y_)  # D (I + S D)^-1 Y: (n, F, r, A)
        t = np.broadcast_to(p_[None], (sel.size, *p_.shape)).copy()
        for j in range(r):
            t -= q_[None, :, :, j, None] * dz[:, :, None, j, :]
        out[sel] = t
    return out


#: Rows of the left factor per matrix product in :func:`_pairs_block`.
_GEMM_ROWS = 256

_KEPT = threading.local()


def _kept_buffer(name: str, n: int) -> NDArray[np.float64]:
    """``n`` uninitialised floats in a buffer kept per worker thread and ``name``, grown as
    needed.

    A block's left factor (about 4 MB) allocated afresh in every block would, after the
    first is freed, be served from the thread's own malloc arena (glibc raises its
    threshold for returning large blocks to the system to the size last freed), so that
    each worker thread keeps its freed copies besides the live one; one kept buffer per
    thread holds the memory at what the work needs.
    """
    bufs: dict[str, NDArray[np.float64]] | None = getattr(_KEPT, "bufs", None)
    if bufs is None:
        bufs = _KEPT.bufs = {}
    buf = bufs.get(name)
    if buf is None or buf.size < n:
        bufs.pop(name, None)  # freed before the larger one is taken
        buf = bufs[name] = np.empty(n)
    return buf[:n]


def _pairs_block(spec: SweepSpec, ip: NDArray[np.int64], is_: NDArray[np.int64],
                 el: _Elimination, ctx: _Context) -> dict[str, NDArray[np.float64]]:
    """The mean squares of a block through the symmetries of :func:`_has_pairs`.

    Per design and node only the two car body columns ``B_1, B_2`` are updated by
    Woodbury's identity and reduced to the three products of each car body row, written
    straight into the left factor of one matrix product for the whole block (several
    primary damping ratios, the plain and Wb-weighted weights side by side); the bogie
    pitch takes one row per primary damping ratio.

    With two damper directions, ``K = S D_1`` (``D_1 = i omega G``) and ``D = zeta_c D_1``,
    the inverse of ``I + zeta_c K`` is ``(I + zeta_c adj K) / det`` with
    ``det = 1 + zeta_c tr K + zeta_c^2 det K`` (the adjugate of a 2 x 2 matrix is linear),
    so the Woodbury update of :func:`_woodbury_transfer` is rational in ``zeta_c``,

        T = P - (zeta_c N_1 + zeta_c^2 N_2) / det,  N_1 = Q D_1 Y,  N_2 = Q D_1 adj(K) Y,

    with ``N_1, N_2, tr K, det K`` once per primary damping ratio and node.
    """
    n_x, n_o, n_f, n_s = spec.x.size, el.n_o, el.omega.size, spec.speed_kmh.size
    n_d = ip.size
    # primary damping ratios in groups of at least _GEMM_ROWS rows of the left factor: it
    # stays small (about 4 MB per worker), and each product is large enough for BLAS to run near
    # its peak
    where = np.searchsorted(el.primaries, ip)
    counts = np.bincount(where, minlength=len(el.primaries)) * n_x
    groups: list[list[int]] = [[]]
    rows = 0
    for k, c in enumerate(counts):
        if rows >= _GEMM_ROWS:
            groups.append([])
            rows = 0
        groups[-1].append(k)
        rows += int(c)
    lhs_buf = _kept_buffer("lhs", max(int(counts[g].sum()) for g in groups) * 3 * n_f)
    ms = np.empty((2, n_d, n_s, n_x))
    kernel = _pair_kernel()
    r = el.gains.size
    d1 = 1j * el.omega[:, None] * np.pad(el.gains, (0, 2 - r))[None, :]  # (F, 2)
    for group in groups:
        sel_g = np.nonzero(np.isin(where, group))[0]
        lhs = lhs_buf[:sel_g.size * n_x * 3 * n_f].reshape(sel_g.size * n_x, 3 * n_f)
        for k in group:
            sel = np.nonzero(where[sel_g] == k)[0]  # rows of the group's left factor
            x = el.x[k]
            p_ = np.ascontiguousarray(x[:, :n_x, 0:4:2])  # (F, X, 2): B_1, B_2 at zeta_c = 0
            q_ = np.pad(x[:, :n_x, 4:], ((0, 0), (0, 0), (0, 2 - r)))  # (F, X, 2)
            y_ = np.pad(x[:, n_o:, 0:4:2], ((0, 0), (0, 2 - r), (0, 0)))  # (F, 2, 2)
            s_ = np.pad(x[:, n_o:, 4:], ((0, 0), (0, 2 - r), (0, 2 - r)))  # (F, 2, 2)
            km = s_ * d1[:, None, :]  # K = S D_1
            tau = km[:, 0, 0] + km[:, 1, 1]
            delta = km[:, 0, 0] * km[:, 1, 1] - km[:, 0, 1] * km[:, 1, 0]
            # adj(K) Y, row by row (explicit: the operands are 2 x 2)
            ay = np.stack([km[:, 1, 1, None] * y_[:, 0] - km[:, 0, 1, None] * y_[:, 1],
                           km[:, 0, 0, None] * y_[:, 1] - km[:, 1, 0, None] * y_[:, 0]],
                          axis=1)
            qd = q_ * d1[:, None, :]
            n1 = qd[:, :, 0, None] * y_[:, None, 0] + qd[:, :, 1, None] * y_[:, None, 1]
            n2 = qd[:, :, 0, None] * ay[:, None, 0] + qd[:, :, 1, None] * ay[:, None, 1]
            zc = np.ascontiguousarray(spec.zeta_secondary[is_[sel_g[sel]]])
            args = (zc, sel.astype(np.int64), tau, delta, p_, n1, n2, lhs)
            if kernel is not None:
                kernel(*args)
            else:
                _pair_products_numpy(*args)
        # (n X, 2 S) -> (2, n, S, X)
        ms[:, sel_g] = (lhs @ ctx.rhs).reshape(sel_g.size, n_x, 2, n_s).transpose(2, 0, 3, 1)
    assert ctx.rhs_pitch is not None
    g = el.x[:, :, n_x, 0]
    pitch = (g.real**2 + g.imag**2) @ ctx.rhs_pitch  # (n_primary, S)
    return {"ms": ms[0], "ms_bogie_pitch": pitch[where], "ms_wb": ms[1]}


def _pair_products_numpy(zc: NDArray[np.float64], sel: NDArray[np.int64],
                         tau: NDArray[np.complex128], delta: NDArray[np.complex128],
                         p_: NDArray[np.complex128], n1: NDArray[np.complex128],
                         n2: NDArray[np.complex128], lhs: NDArray[np.float64]) -> None:
    """Rows ``sel`` (designs) of the left factor of :func:`_pairs_block`, in numpy:
    ``B = P - (zeta_c N_1 + zeta_c^2 N_2) / det`` and the three products of each car body
    row; ``p_, n1, n2`` ``(F, X, 2)``, ``tau, delta`` ``(F,)``."""
    n_f, n_x = p_.shape[0], p_.shape[1]
    z = zc[:, None]
    a1 = z / (1.0 + z * tau[None] + z * z * delta[None])  # (n, F)
    a2 = z * a1
    t = p_[None] - a1[..., None, None] * n1[None] - a2[..., None, None] * n2[None]
    b1, b2 = t[..., 0], t[..., 1]  # (n, F, X)
    c = b1 * np.conj(b2)
    rows = np.concatenate([b1.real**2 + b1.imag**2 + b2.real**2 + b2.imag**2, c.real, c.imag],
                          axis=1)  # (n, 3F, X)
    lhs.reshape(-1, n_x, 3 * n_f)[sel] = rows.transpose(0, 2, 1)


def _pair_products(zc: NDArray[np.float64], sel: NDArray[np.int64],
                   tau: NDArray[np.complex128], delta: NDArray[np.complex128],
                   p_: NDArray[np.complex128], n1: NDArray[np.complex128],
                   n2: NDArray[np.complex128],
                   lhs: NDArray[np.float64]) -> None:  # pragma: no cover - compiled
    """:func:`_pair_products_numpy` as loops for numba: per design and node one complex
    division, the update of ``B_1, B_2`` and their three products, no temporary array."""
    n_f, n_x = p_.shape[0], p_.shape[1]
    for i in range(zc.size):
        row0 = sel[i] * n_x
        z = zc[i]
        for f in range(n_f):
            a1 = z / (1.0 + z * tau[f] + z * z * delta[f])
            a2 = z * a1
            for o in range(n_x):
                t1 = p_[f, o, 0] - a1 * n1[f, o, 0] - a2 * n2[f, o, 0]
                t2 = p_[f, o, 1] - a1 * n1[f, o, 1] - a2 * n2[f, o, 1]
                prod = t1 * (t2.real - 1j * t2.imag)
                lhs[row0 + o, f] = t1.real**2 + t1.imag**2 + t2.real**2 + t2.imag**2
                lhs[row0 + o, n_f + f] = prod.real
                lhs[row0 + o, 2 * n_f + f] = prod.imag


#: Use the compiled kernel when numba is installed (``railride[fast]``); the numpy path
#: gives the same numbers to rounding (``tests/test_sweep_fast.py``).
_USE_NUMBA = True
_KERNEL: list[Any] = []
_KERNEL_LOCK = threading.Lock()


def _pair_kernel() -> Any:
    """The compiled :func:`_pair_products` (cached on disk by numba), or ``None`` without
    numba or with ``_USE_NUMBA`` off."""
    if not _USE_NUMBA:
        return None
    with _KERNEL_LOCK:
        if not _KERNEL:
            try:
                import numba

                sig = ("void(f8[::1], i8[::1], c16[::1], c16[::1], c16[:, :, ::1], "
                       "c16[:, :, ::1], c16[:, :, ::1], f8[:, ::1])")
                _KERNEL.append(numba.njit(sig, cache=True, nogil=True)(_pair_products))
            except Exception:  # no numba, or no place for its cache: the numpy path
                _KERNEL.append(None)
    return _KERNEL[0]


def _small_solve(s: NDArray[np.complex128], d: NDArray[np.complex128],
                 y: NDArray[np.complex128]) -> NDArray[np.complex128]:
    """``(I + S diag(d))^-1 Y`` for every design and node: ``s`` (F, r, r), ``d`` (n, F, r),
    ``y`` (F, r, A); explicit for ``r <= 2`` (LAPACK's per-matrix cost dominates there)."""
    r = s.shape[-1]
    if r == 1:
        return y[None] / (1.0 + s[None, :, 0, 0, None, None] * d[..., 0, None, None])
    if r == 2:
        a = 1.0 + s[None, :, 0, 0] * d[..., 0]
        b = s[None, :, 0, 1] * d[..., 1]
        c = s[None, :, 1, 0] * d[..., 0]
        e = 1.0 + s[None, :, 1, 1] * d[..., 1]
        det = a * e - b * c
        y0, y1 = y[None, :, 0, :], y[None, :, 1, :]
        x0 = (e[..., None] * y0 - b[..., None] * y1) / det[..., None]
        x1 = (a[..., None] * y1 - c[..., None] * y0) / det[..., None]
        return np.stack([x0, x1], axis=2)
    m = np.eye(r)[None, None] + s[None] * d[:, :, None, :]
    return np.asarray(np.linalg.solve(m, np.broadcast_to(y[None], (d.shape[0], *y.shape))))


def converged_level(spec: SweepSpec, rtol: float = 1e-6, max_level: int = 5,
                    min_level: int = -2) -> int:
    """The lowest quadrature level from ``min_level`` up at which the least damped design
    (smallest damping ratios of the cube) changes by less than ``rtol`` (relative, every
    output and speed) when the panels are halved.

    Level 0 has panels of 4 % of the frequency (at most 1 Hz wide); each level halves
    them and each negative level doubles them. ``spec.level`` is not used.
    """
    probe = [0]  # zeta_primary[0], zeta_secondary[0]: the least damped design
    level = min_level
    prev = sweep_block(dataclasses.replace(spec, level=level), probe)
    while level < max_level:
        cur = sweep_block(dataclasses.replace(spec, level=level + 1), probe)
        change = max(float(np.max(np.abs(np.sqrt(cur[k]) / np.sqrt(prev[k]) - 1)))
                     for k in cur)
        if change < rtol:
            return level
        level, prev = level + 1, cur
    return level


#: Designs per block of :func:`run_sweep` by default: an eighth of the designs, from
#: :data:`BLOCK_MIN` to :data:`BLOCK_MAX`, and no more than :data:`BLOCK_BUDGET` allows.
BLOCK_MIN, BLOCK_MAX = 50, 500

#: The work memory [bytes] one default block may take on the general path (the one
#: elimination per design of :func:`sweep_block`, whose arrays grow with the block; the
#: path of the bogie symmetries needs a tenth of it).
BLOCK_BUDGET = 64 * 2**20

#: Work memory of the general path per design, node and output [bytes]: 97 MB for a
#: block of 500 designs at 608 nodes and 3 outputs (``tracemalloc``, docs/performance.md).
_BYTES_PER_DESIGN_NODE_OUTPUT = 110


def default_block(n_designs: int, n_nodes: int = 0, n_outputs: int = 0,
                  workers: int = 1) -> int:
    """Designs per block where :func:`run_sweep` is given none: an eighth of
    ``n_designs`` (a ``2 workers``-th, rounded down, where that is less), at least
    :data:`BLOCK_MIN` and at most :data:`BLOCK_MAX`, and fewer where a block of the
    general path on ``n_nodes`` nodes with ``n_outputs`` outputs would take more than
    :data:`BLOCK_BUDGET` of work memory.

    A block of a few hundred designs makes the matrix products large enough for BLAS to
    run near its peak: the 100 x 100 x 100 cube at two points takes about 2.5 times as
    long in blocks of 50 as in blocks of 250 to 1000, which take the same time to within
    about 10 % (docs/performance.md). From 400 designs on, an eighth gives eight blocks or
    more, and with more than four workers every worker two blocks or more as long as the
    blocks are above :data:`BLOCK_MIN`. A resumed sweep takes the block size of the parts
    it finds (:func:`run_sweep`), whatever the workers now.

    Parameters
    ----------
    n_designs : int
        Designs of the sweep.
    n_nodes, n_outputs : int, optional
        Frequency nodes and outputs (car body points and the bogie pitch) of the sweep;
        0: no memory cap.
    workers : int, optional
        Workers computing the blocks (the local threads of :func:`run_sweep`).

    Returns
    -------
    int
        Designs per block.

    Examples
    --------
    >>> default_block(100), default_block(2000), default_block(10_000)
    (50, 250, 500)
    >>> default_block(10_000, n_nodes=608, n_outputs=3)  # 200 kB of work per design
    334
    >>> default_block(4000, workers=2), default_block(4000, workers=16)
    (500, 125)
    """
    block = -(-n_designs // 8)
    if workers > 4:  # rounded down: 2 workers blocks or more
        block = min(block, n_designs // (2 * workers))
    block = min(BLOCK_MAX, max(BLOCK_MIN, block))
    per_design = n_nodes * n_outputs * _BYTES_PER_DESIGN_NODE_OUTPUT
    if per_design > 0:
        block = min(block, max(1, BLOCK_BUDGET // per_design))
    return block


def _saved_block(out: Path, fingerprint: str) -> int | None:
    """The block size of the parts of the sweep ``fingerprint`` kept in ``out.parts``
    (what :func:`run_sweep` resumes with where it is given no block), or ``None``."""
    try:
        names = sorted(os.listdir(f"{out}.parts"))
    except OSError:
        return None
    for name in names:
        m = _PART.fullmatch(name)
        if m is not None and m["key"] == fingerprint:
            return int(m["block"])
    return None


def _blocks(n: int, size: int) -> list[range]:
    """The designs of each block: ranges (a list of Python ints would take 36 bytes per
    design, 36 MB for a million)."""
    return [range(i, min(i + size, n)) for i in range(0, n, size)]


class SweepStoreWarning(RailrideWarning):
    """A note on the files a sweep keeps: a damaged part recomputed, files of others left."""


class SweepInterrupted(KeyboardInterrupt):
    """A sweep stopped by an interrupt (Ctrl-C); its finished blocks are kept for ``resume``.

    Attributes
    ----------
    done, total : int
        Blocks finished (saved, when there is a store) and blocks of the sweep.
    parts : Path or None
        The directory that holds the finished blocks (``None`` without ``out``).
    """

    def __init__(self, done: int, total: int, parts: Path | None):
        self.done, self.total, self.parts = done, total, parts
        kept = "" if parts is None else f"; they are kept in {parts} for resume"
        super().__init__(f"sweep interrupted after {done} of {total} blocks{kept}")


def run_sweep(
    spec: SweepSpec,
    out: str | Path | None = None,
    *,
    block: int | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    progress: Progress | None = None,
) -> Any:
    """Run the sweep; return an ``xarray.Dataset`` (and write it to ``out``, atomically).

    Parameters
    ----------
    spec : SweepSpec
    out : path, optional
        netCDF file. While the sweep runs, ``out + ".lock"`` keeps a second sweep from
        writing the same file and finished blocks are kept in ``out + ".parts"``
        (``docs/reliability.md``).
    block : int, optional
        Designs per block (the memory of the work grows with it); default: with
        ``resume``, the block size of the parts kept, else :func:`default_block` (an
        eighth of the designs, or a ``2 workers``-th where that is less, 50 to 500,
        within :data:`BLOCK_BUDGET` of work memory; with ``scheduler``, an eighth).
    workers : int, optional
        Local threads (default: one per core).
    scheduler : str, optional
        Address ``tcp://host:port`` or a scheduler JSON file (``*.json``) of a Dask cluster;
        reached (10 s at most) before any file is touched.
    resume : bool
        Reuse the blocks of an interrupted run of the same sweep (same fingerprint and
        ``block``) from ``out + ".parts"``; damaged ones are recomputed. If ``out`` already
        holds this sweep's result, it is returned without computing anything.
    progress : callable, optional
        ``progress(done, total)`` after each block.

    Returns
    -------
    xarray.Dataset
        Over ``speed_kmh`` [km/h], ``zeta_primary``, ``zeta_secondary`` [-] (and ``x_m``
        [m] for the car body): ``rms_m_s2`` and ``awb_rms_m_s2`` [m/s^2], the
        ``comfort_index_n`` [-] and the ``bogie_pitch_rms_m_s2`` [m/s^2], with CF
        attributes.

    Raises
    ------
    InputError
        Bad arguments, an unreachable scheduler or a bad scheduler file, or a
        ``.parts`` path that is a symbolic link or not a directory.
    RailrideError
        Another sweep is writing ``out``, or ``out`` cannot be written (no free space, a
        read-only directory); the message names ``out``, and nothing partial is left.
    SweepInterrupted
        On an interrupt (a :class:`KeyboardInterrupt`): queued blocks are cancelled and
        the finished ones kept.
    """
    workers = (os.cpu_count() or 1) if workers is None else workers
    if (block is not None and block < 1) or workers < 1:
        raise InputError([("block", f"block and workers must be >= 1, got {block}, {workers}")])
    check_filtering(spec.filtering)
    _limits(spec)  # validates the band at every speed before any work
    if block is None:  # the blocks of the parts being resumed, or the default
        saved = (_saved_block(Path(out), spec.fingerprint())
                 if resume and out is not None else None)
        # with a scheduler, the cluster's workers are not this machine's cores
        block = saved or default_block(spec.n_designs, _grid(spec)[1].size, spec.x.size + 1,
                                       workers if scheduler is None else 1)
    chunks = _blocks(spec.n_designs, block)
    if out is not None and Path(out).is_dir():
        raise InputError([("out", f"is a directory, not a file name: {str(out)!r}")])
    client = _connect(scheduler) if scheduler is not None else None
    try:
        if out is None:
            cube = _Cube(spec, chunks)
            _compute(spec, chunks, list(range(len(chunks))), cube, workers, client, None,
                     progress)
            return _dataset(spec, cube)
        with _Store(Path(out), spec.fingerprint(), block) as store:
            if resume:
                done = store.finished_result(spec)
                if done is not None:
                    store.clean()
                    return done
            cube = _Cube(spec, chunks)
            store.open(spec, chunks, resume, cube)
            todo = [i for i in range(len(chunks)) if i not in cube]
            store.check_space(_expected_bytes(spec, block, len(todo)))
            store.make_parts()
            _compute(spec, chunks, todo, cube, workers, client, store, progress)
            ds = _dataset(spec, cube)
            store.write(ds)
            store.clean()
            return ds
    finally:
        if client is not None:
            client.close()


Finished = Callable[[int, dict[str, NDArray[np.float64]]], None]


def _compute(spec: SweepSpec, chunks: list[range], todo: list[int], results: _Cube,
             workers: int, client: Any, store: _Store | None,
             progress: Progress | None) -> None:
    """Compute blocks ``todo`` into ``results`` (each saved in ``store`` before it counts),
    serially, in threads or on ``client``; on an interrupt cancel the queued blocks at once
    and raise :class:`SweepInterrupted`."""

    def finished(i: int, r: dict[str, NDArray[np.float64]]) -> None:
        if store is not None:
            store.save(i, r)
        results[i] = r
        if progress is not None:
            progress(len(results), len(chunks))

    try:
        if client is not None:
            _run_dask(spec, chunks, todo, client, finished)
        elif workers > 1 and len(todo) > 1:
            from concurrent.futures import ThreadPoolExecutor, as_completed

            from threadpoolctl import threadpool_limits

            pool = ThreadPoolExecutor(max_workers=workers)
            # BLAS threads share the cores with the workers: never more threads than cores
            limit = threadpool_limits(max(1, (os.cpu_count() or 1) // workers), "blas")
            try:
                # each block in a copy of this context: --force (allow_long_work) holds there
                futures = {pool.submit(contextvars.copy_context().run, sweep_block, spec,
                                       chunks[i]): i for i in todo}
                for fut in as_completed(futures):
                    # dropped at once: a kept future would keep its block beside the cube
                    finished(futures.pop(fut), fut.result())
            except BaseException:
                # leaving a `with` block would wait for every queued block
                pool.shutdown(wait=False, cancel_futures=True)
                raise
            finally:
                limit.restore_original_limits()
            pool.shutdown()
        else:
            for i in todo:
                finished(i, sweep_block(spec, chunks[i]))
    except KeyboardInterrupt:
        parts = None if store is None else store.parts
        raise SweepInterrupted(len(results), len(chunks), parts) from None


def _scheduler_address(scheduler: str) -> str:
    """The address of a scheduler: ``scheduler`` itself, or read from a scheduler file
    (``*.json``) that must exist now (distributed itself would wait for it forever)."""
    if not scheduler.endswith(".json"):
        return scheduler
    try:
        text = Path(scheduler).read_text(encoding="utf-8")
        doc = json.loads(text)
    except FileNotFoundError:
        raise InputError([("scheduler", f"no such scheduler file: {scheduler!r}")]) from None
    except OSError as err:
        raise InputError(
            [("scheduler", f"cannot read the scheduler file {scheduler!r}: {err.strerror}")]
        ) from None
    except ValueError as err:  # JSONDecodeError, UnicodeDecodeError
        raise InputError([("scheduler", f"{scheduler!r} is not a Dask scheduler file "
                                        f"(not JSON: {err})")]) from None
    address = doc.get("address") if isinstance(doc, dict) else None
    if not isinstance(address, str) or "://" not in address:
        raise InputError([("scheduler", f"{scheduler!r} is not a Dask scheduler file (it "
                                        "needs an \"address\" such as \"tcp://host:port\")")])
    return address


def _connect(scheduler: str) -> Any:
    """A ``distributed.Client`` of ``scheduler``, or :class:`InputError` within 10 s."""
    try:
        from distributed import Client
    except ImportError:  # pragma: no cover - an optional extra
        raise InputError(
            [("scheduler", "needs dask.distributed: pip install 'railride[dask]'")]
        ) from None
    address = _scheduler_address(scheduler)
    try:
        return Client(address=address, timeout="10s")
    except (OSError, TimeoutError, ValueError, TypeError) as err:
        raise InputError([("scheduler", f"cannot reach {scheduler!r}: {err}")]) from None


def _run_dask(spec: SweepSpec, chunks: list[range], todo: list[int], client: Any,
              finished: Finished) -> None:
    from distributed import as_completed

    spec_future = client.scatter(spec, broadcast=True)
    futures = {client.submit(sweep_block, spec_future, chunks[i], pure=True,
                             retries=3, key=f"railride-sweep-{spec.fingerprint()}-{i}"): i
               for i in todo}
    try:
        for fut, result in as_completed(list(futures), with_results=True):
            finished(futures.pop(fut), result)
            fut.release()
            del fut, result
    except BaseException:
        client.cancel(list(futures))
        raise


#: The only names railride deletes or replaces: in ``OUT.parts/`` a finished block
#: (``FINGERPRINT-bBLOCK-INDEX.npz``) and the temporary name it is written under; next to
#: ``OUT`` the temporary name of the result (both ``.NAME.PID.RANDOM.tmp``).
_PART = re.compile(r"(?P<key>[0-9a-f]{16})-b(?P<block>[1-9][0-9]*)-(?P<index>[0-9]+)\.npz")
_PART_TMP = re.compile(r"\.[0-9a-f]{16}-b[1-9][0-9]*-[0-9]+\.npz\.[0-9]+\.[0-9a-f]{8}\.tmp")
_PART_ARRAYS = ("ms", "ms_bogie_pitch", "ms_wb")


def _regular(path: Path) -> bool:
    """``path`` is a regular file (not a link, directory, FIFO, ...): the only kind that
    railride reads as a part or deletes."""
    try:
        return stat.S_ISREG(os.lstat(path).st_mode)
    except OSError:
        return False


def _tmp_name(name: str) -> str:
    return f".{name}.{os.getpid()}.{secrets.token_hex(4)}.tmp"


def _size(n: float) -> str:
    return f"{n / 2**20:.1f} MiB" if n >= 2**20 else f"{n / 1024:.1f} KiB"


def _expected_bytes(spec: SweepSpec, block: int, n_todo: int) -> int:
    """A lower bound of the bytes the remaining parts and the result file take."""
    n_v, n_x, n_d = spec.speed_kmh.size, spec.x.size, spec.n_designs
    result = 8 * n_v * n_d * (3 * n_x + 1)
    parts = n_todo * (8 * min(block, n_d) * n_v * (2 * n_x + 1) + 1024)
    return result + parts


def _read_part(path: Path, n_designs: int, spec: SweepSpec) -> dict[str, NDArray[np.float64]]:
    """A saved block, or ``ValueError`` saying why it is damaged."""
    try:
        with np.load(path, allow_pickle=False) as data:
            if sorted(data.files) != sorted(_PART_ARRAYS):
                raise ValueError(f"holds {sorted(data.files)}")
            r = {k: np.asarray(data[k]) for k in _PART_ARRAYS}
    except (OSError, EOFError, KeyError, ValueError, zipfile.BadZipFile) as err:
        raise ValueError(str(err) or type(err).__name__) from None
    n_v, n_x = spec.speed_kmh.size, spec.x.size
    shapes = {"ms": (n_designs, n_v, n_x), "ms_bogie_pitch": (n_designs, n_v),
              "ms_wb": (n_designs, n_v, n_x)}
    for k, shape in shapes.items():
        a = r[k]
        if a.shape != shape or a.dtype != np.float64 or not np.all(np.isfinite(a)):
            raise ValueError(f"{k!r} is not a finite float64 array of shape {shape}")
    return r


class _Store:
    """The files of one sweep writing ``out``: its lock, its parts and its result.

    Use as a context manager: entering takes the lock (or raises :class:`RailrideError`
    at once), leaving releases it.
    """

    def __init__(self, out: Path, key: str, block: int):
        self.out, self.key, self.block = out, key, block
        self.parts = Path(f"{out}.parts")
        self.lock = Path(f"{out}.lock")
        self._fd: int | None = None

    def __enter__(self) -> _Store:
        try:
            self.out.parent.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise RailrideError(f"cannot write {self.out}: {err.strerror or err}") from None
        self._fd = _lock(self.lock, self.out)
        return self

    def __exit__(self, *exc: object) -> None:
        if self._fd is not None:
            _unlock(self._fd, self.lock)
            self._fd = None

    def ours(self, name: str, any_block: bool = True) -> bool:
        """``name`` is a part of this sweep (of any block size, or of this one)."""
        m = _PART.fullmatch(name)
        return (m is not None and m["key"] == self.key
                and (any_block or int(m["block"]) == self.block))

    def _entries(self) -> list[str]:
        if self.parts.is_symlink():
            raise InputError([(str(self.parts), "is a symbolic link; railride keeps the "
                                                "blocks of a sweep in a directory of its own "
                                                "and does not follow it")])
        if not self.parts.exists():
            return []
        if not self.parts.is_dir():
            raise InputError([(str(self.parts), "exists and is not a directory")])
        return sorted(os.listdir(self.parts))

    def open(self, spec: SweepSpec, chunks: list[range], resume: bool,
             into: _Cube) -> None:
        """Check the parts directory, remove stale temporary files, and load this sweep's
        finished blocks into ``into`` (``resume``) or remove them (otherwise)."""
        names = self._entries()
        stale = re.escape(f".{self.out.name}") + r"\.[0-9]+\.[0-9a-f]{8}\.tmp"
        for name in os.listdir(self.out.parent):
            if re.fullmatch(stale, name) and _regular(self.out.parent / name):
                (self.out.parent / name).unlink(missing_ok=True)  # a killed run's result
        foreign, other_block = [], []
        for name in names:
            path = self.parts / name
            if not _regular(path):
                if self.ours(name):
                    raise InputError([(str(path), "is named like a part of this sweep but is "
                                                  "not a regular file; railride leaves it "
                                                  "alone (remove it or choose another out)")])
                foreign.append(name)
            elif _PART_TMP.fullmatch(name):
                path.unlink(missing_ok=True)  # stale: no other writer holds the lock
            elif not self.ours(name):
                foreign.append(name)
            elif not resume or not self.ours(name, any_block=False):
                if resume:
                    other_block.append(name)
                path.unlink(missing_ok=True)
            else:
                i = int(name[:-len(".npz")].rsplit("-", 1)[1])
                try:
                    if i >= len(chunks):
                        raise ValueError(f"block {i} of a sweep of {len(chunks)} blocks")
                    into[i] = _read_part(path, len(chunks[i]), spec)
                except ValueError as err:
                    warnings.warn(f"{path}: damaged part ({err}); its block is recomputed",
                                  SweepStoreWarning, stacklevel=3)
                    path.unlink(missing_ok=True)
        if other_block:
            warnings.warn(
                f"{len(other_block)} part(s) of this sweep in {self.parts} were saved with "
                f"another block size than {self.block} and are recomputed", SweepStoreWarning,
                stacklevel=3)
        if foreign:
            warnings.warn(
                f"{self.parts} holds {len(foreign)} file(s) that are not parts of this sweep "
                f"(such as {foreign[0]!r}); railride leaves them and the directory alone",
                SweepStoreWarning, stacklevel=3)

    def make_parts(self) -> None:
        """Create the parts directory (checked again: a real directory)."""
        try:
            self.parts.mkdir(exist_ok=True)
        except OSError as err:
            raise RailrideError(f"cannot write {self.out}: cannot create {self.parts}: "
                                f"{err.strerror or err}") from None
        self._entries()

    def check_space(self, need: int) -> None:
        """:class:`RailrideError` if the directory of ``out`` has fewer than ``need`` bytes
        free."""
        try:
            free = shutil.disk_usage(self.out.parent).free
        except OSError:
            return
        if free < need:
            kept = (f"; the finished blocks are kept in {self.parts} (resume writes the file "
                    "once there is room)" if self.parts.is_dir() and any(
                        self.ours(n) for n in os.listdir(self.parts)) else "")
            raise RailrideError(
                f"cannot write {self.out}: not enough free space in {self.out.parent} "
                f"({_size(need)} needed, {_size(free)} free){kept}")

    def save(self, i: int, r: dict[str, NDArray[np.float64]]) -> None:
        """Save block ``i`` under a unique temporary name, then rename it into place."""
        name = f"{self.key}-b{self.block}-{i}.npz"
        tmp = self.parts / _tmp_name(name)
        import io

        # the archive is built in memory first: an interrupt inside np.savez then leaves
        # an unfinished archive on a buffer, not on a file closed under it (whose
        # ZipFile would complain on stderr when collected at exit)
        buf = io.BytesIO()
        np.savez(buf, **r)  # type: ignore[arg-type]
        try:
            with open(tmp, "xb") as fh:
                fh.write(buf.getbuffer())
            os.replace(tmp, self.parts / name)
        except OSError as err:
            raise RailrideError(f"cannot save a finished block of {self.out} in "
                                f"{self.parts}: {err.strerror or err}") from None
        finally:
            tmp.unlink(missing_ok=True)

    def finished_result(self, spec: SweepSpec) -> Any:
        """The dataset in ``out`` if it is this sweep's whole result, else ``None``."""
        import xarray as xr

        if not self.out.is_file():
            return None
        sizes = {"speed_kmh": spec.speed_kmh.size, "zeta_primary": spec.zeta_primary.size,
                 "zeta_secondary": spec.zeta_secondary.size, "x_m": spec.x.size}
        try:
            with xr.open_dataset(self.out, engine="h5netcdf") as f:
                if (f.attrs.get("fingerprint") != self.key or dict(f.sizes) != sizes
                        or "rms_m_s2" not in f):
                    return None
                return f.load()
        except (OSError, KeyError, RuntimeError, ValueError):
            return None

    def write(self, ds: Any) -> None:
        """Write ``ds`` to ``out``: serialised in memory, checked against the free space,
        written to a temporary name in the same directory, synced and renamed."""
        from .io import netcdf_encoding

        try:
            data: bytes | None = ds.to_netcdf(engine="h5netcdf", encoding=netcdf_encoding(ds))
        except ValueError as err:
            if "creating bytes" not in str(err):  # xarray 2025.6 and earlier: no h5netcdf bytes
                raise RailrideError(f"cannot write {self.out}: {err}") from None
            data = None
        except (OSError, KeyError, RuntimeError) as err:
            raise RailrideError(f"cannot write {self.out}: {err}") from None
        try:
            self._write_file(ds, data)
        finally:
            _release(data)

    def _write_file(self, ds: Any, data: Any) -> None:
        """Write ``data`` (``ds`` serialised, or ``None`` where xarray cannot serialise it
        in memory: ``ds`` written by xarray then) to a temporary name in the same
        directory after checking the free space, sync it and rename it to ``out``."""
        from .io import netcdf_encoding

        # the free space is checked first, so that HDF5 never meets a full disk
        self.check_space(len(data) if data is not None else int(1.2 * ds.nbytes) + 2**16)
        tmp = self.out.with_name(_tmp_name(self.out.name))
        try:
            if data is None:
                ds.to_netcdf(tmp, engine="h5netcdf", encoding=netcdf_encoding(ds))
                fd = os.open(tmp, os.O_RDONLY)
                try:
                    os.fsync(fd)
                finally:
                    os.close(fd)
            else:
                fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
                try:
                    _write_all(fd, data)
                    os.fsync(fd)
                finally:
                    os.close(fd)
            os.replace(tmp, self.out)
        except OSError as err:
            raise RailrideError(
                f"cannot write {self.out}: {err.strerror or err}; nothing was written, the "
                f"finished blocks are kept in {self.parts} (resume writes the file)") from None
        finally:
            tmp.unlink(missing_ok=True)

    def clean(self) -> None:
        """Remove this sweep's parts, and the parts directory if nothing else is in it."""
        for name in self._entries():
            if (self.ours(name) or _PART_TMP.fullmatch(name)) and _regular(self.parts / name):
                (self.parts / name).unlink(missing_ok=True)
        try:
            self.parts.rmdir()
        except OSError:
            pass  # absent, or holding files of others


def _write_all(fd: int, data: Any) -> None:
    """Write all of ``data`` (bytes or a buffer) to the file descriptor ``fd``."""
    with memoryview(data) as whole, whole.cast("B") as view:
        done = 0
        while done < len(view):
            done += os.write(fd, view[done:])


def _release(data: Any) -> None:
    """Let go of ``data`` where it is a view of xarray's in-memory file (``to_netcdf``
    gives one of its ``BytesIO``): at once, not when the collector frees the traceback
    of an error that holds it, where Python 3.13 prints a ``BufferError`` of the
    ``BytesIO`` freed first."""
    if isinstance(data, memoryview):
        try:
            data.release()
        except BufferError:  # a view of it still held elsewhere: freed with that
            pass


def _lock(path: Path, out: Path) -> int:
    """Take the lock ``path`` of ``out`` (an empty file, ``flock``-ed), without waiting."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX: an exclusive create instead
        try:
            return os.open(path, os.O_RDWR | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:
            raise RailrideError(
                f"cannot write {out}: another sweep is writing it ({path} exists; remove it "
                "if no sweep is running)") from None
        except OSError as err:
            raise RailrideError(f"cannot write {out}: {err.strerror or err}") from None
    flags = os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_CLOEXEC", 0)
    for _ in range(10):
        try:
            fd = os.open(path, flags, 0o666)
        except OSError as err:
            raise RailrideError(f"cannot write {out}: {err.strerror or err} (the lock file "
                                f"{path})") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise RailrideError(
                f"cannot write {out}: another sweep is writing it (it holds {path}); wait "
                "for it to finish or choose another output file") from None
        except OSError as err:
            os.close(fd)
            raise RailrideError(f"cannot write {out}: cannot lock {path}: "
                                f"{err.strerror or err}") from None
        st = os.fstat(fd)
        try:
            current = os.stat(path, follow_symlinks=False)
        except FileNotFoundError:
            current = None
        if current is not None and os.path.samestat(st, current):
            if st.st_size or not stat.S_ISREG(st.st_mode):
                os.close(fd)
                raise RailrideError(
                    f"cannot write {out}: {path} exists and is not a railride lock file "
                    "(an empty file); railride leaves it alone")
            return fd
        os.close(fd)  # the holder removed it as we opened it: take the new one
    raise RailrideError(f"cannot write {out}: cannot take the lock {path}")


def _unlock(fd: int, path: Path) -> None:
    """Remove the lock file while holding it, then release it."""
    try:
        path.unlink(missing_ok=True)
    finally:
        os.close(fd)


#: The coordinates of the cube: name -> (units, long_name); CF section 3.1.
_COORDS = {
    "speed_kmh": ("km h-1", "vehicle speed"),
    "zeta_primary": ("1", "primary suspension damping ratio zeta_b = c1 / sqrt(k1 m_b)"),
    "zeta_secondary": ("1", "secondary suspension damping ratio zeta_c = c2 / sqrt(k2 m_c)"),
    "x_m": ("m", "position on the car body from its centre, positive towards the "
                 "leading bogie"),
}


class _Cube:
    """The cube's arrays, ``(speed, zeta_primary, zeta_secondary[, x])``, each block's RMS
    written in as the block finishes (``cube[i] = block``), so that the finished blocks
    are never held beside the cube; ``i in cube`` and ``len(cube)`` tell the blocks in."""

    def __init__(self, spec: SweepSpec, chunks: list[range]) -> None:
        n_p, n_s = spec.zeta_primary.size, spec.zeta_secondary.size
        n_v, n_x = spec.speed_kmh.size, spec.x.size
        self.n_s, self.chunks = n_s, chunks
        self.done: set[int] = set()
        shapes = {"ms": (n_v, n_p, n_s, n_x), "ms_bogie_pitch": (n_v, n_p, n_s),
                  "ms_wb": (n_v, n_p, n_s, n_x)}
        self.cubes = {k: np.empty(sh) for k, sh in shapes.items()}
        # indexed (design, speed, ...), as the blocks are
        self._views = {k: c.transpose(1, 2, 0, *range(3, c.ndim))
                       for k, c in self.cubes.items()}
        self._lock = threading.Lock()

    def __setitem__(self, i: int, block: dict[str, NDArray[np.float64]]) -> None:
        chunk = self.chunks[i]
        ip, is_ = np.divmod(np.arange(chunk.start, chunk.stop), self.n_s)
        with self._lock:
            for k, view in self._views.items():
                view[ip, is_] = np.sqrt(block[k])
            self.done.add(i)

    def __contains__(self, i: object) -> bool:
        return i in self.done

    def __len__(self) -> int:
        return len(self.done)


def _dataset(spec: SweepSpec, cube: _Cube) -> Any:
    """The cube as an ``xarray.Dataset`` with CF metadata (:mod:`railride.io`)."""
    import xarray as xr

    from .comfort.en12299 import COMFORT_FACTOR
    from .io import cf_attributes

    assert len(cube) == len(cube.chunks)
    cubes = cube.cubes
    rms_, bogie, awb = cubes["ms"], cubes["ms_bogie_pitch"], cubes["ms_wb"]
    dims = ("speed_kmh", "zeta_primary", "zeta_secondary", "x_m")

    def var(d: tuple[str, ...], data: NDArray[np.float64], units: str, name: str) -> Any:
        # fastpath: the arrays are plain float64; it also keeps xarray from importing
        # dask.array only to ask whether they are dask arrays
        return xr.Variable(d, data, {"units": units, "long_name": name}, fastpath=True)

    import pandas as pd  # xarray's own dependency

    # a pandas index as the data: xarray takes it as it is (an array would be checked
    # for being a dask collection, which imports dask)
    coords = {k: xr.IndexVariable(
        (k,), pd.Index(np.asarray(getattr(spec, k if k != "x_m" else "x"), dtype=float),
                       name=k), {"units": u, "long_name": n}, fastpath=True)
        for k, (u, n) in _COORDS.items()}
    ds = xr.Dataset(
        {
            "rms_m_s2": var(dims, rms_, "m s-2", "car body vertical acceleration, RMS"),
            "bogie_pitch_rms_m_s2": var(
                dims[:3], bogie, "m s-2",
                "leading bogie pitch acceleration above the axle, RMS (band-dependent: "
                "grows without bound with the band)"),
            "awb_rms_m_s2": var(dims, awb, "m s-2",
                                "Wb-weighted car body vertical acceleration, RMS"),
            "comfort_index_n": var(dims, COMFORT_FACTOR * awb, "1",
                                   "EN 12299 comfort index N = 6 a_wb (simplified)"),
        },
        coords=coords,
        attrs=cf_attributes(
            "railride sweep: RMS car body accelerations over speeds and damping ratios",
            command="railride.sweep.run_sweep",
            vehicle=json.dumps(spec.vehicle.to_dict()),
            track=json.dumps({k: str(v) for k, v in spec.track.describe().items()}),
            band=json.dumps(spec.band.describe()),
            filtering=spec.filtering,
            quadrature_level=spec.level,
            fingerprint=spec.fingerprint(),
        ),
    )
    return ds
