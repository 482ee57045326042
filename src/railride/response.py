"""Frequency response of the matrix model to the track, with the geometric filter.

The engine solves ``(K - omega^2 M + i omega C) X = K_u + i omega C_u`` in batch over
frequency (and designs), giving the receptance ``X`` of every coordinate to each axle input;
the axle phase factors ``exp(i omega x_j / V)`` then sum the axles into the response to a
harmonic track of unit amplitude. Speed enters only through these factors.

Two ways to leave the geometric filter out are offered, because "non-filtering" means two
things in practice:

* ``filtering="none"``: the filter factors of [1]_ eq. (13) replaced by one
  (``H_v+ = H_v- = H_pb = 1``): bounce and pitch are each excited at full strength, in
  phase, at every frequency. This is what [1]_ calls "non-filtering" (its Figures 4, 6a,
  7a): only ``H_v- = 1`` reproduces its non-filtering optima above the bogie (``H_v- = i``,
  the phase of the filtered factor, misses them by 0.02; ``docs/discrepancies.md``).
* ``filtering="in-phase"``: all axles move together (``u_j = 1``), so neither the car body
  nor the bogies pitch; the response is the same at every ``x``.

References
----------
.. [1] M. Dumitriu, "Vertical suspension damping optimization on the running behaviour
   criterion of the railway vehicle", eqs. (6), (7), (13), (19).
"""

from __future__ import annotations

__all__ = [
    "FILTERING_MODES",
    "FrequencyResponse",
    "axle_inputs",
    "axle_receptance",
    "frequency_response",
    "output_rows",
]

import math
import threading
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import InputError, check_speed, check_work, resolve_speed
from .linalg import solve_pattern
from .model import LinearModel, _ResultMixin, build_model
from .vehicle import Vehicle

if TYPE_CHECKING:
    from matplotlib.axes import Axes

FILTERING_MODES = ("geometric", "none", "in-phase")


def check_filtering(filtering: str | bool) -> str:
    """Normalise a filtering mode (``True`` -> ``"geometric"``, ``False`` -> ``"none"``)."""
    if filtering is True:
        return "geometric"
    if filtering is False:
        return "none"
    if filtering not in FILTERING_MODES:
        raise InputError(
            [("filtering", f"must be one of {', '.join(FILTERING_MODES)}, got {filtering!r}")]
        )
    return str(filtering)


def axle_inputs(
    omega: ArrayLike,
    speed: float,
    axle_positions: ArrayLike,
    filtering: str | bool = "geometric",
) -> NDArray[np.complex128]:
    """Complex input of each axle per unit track amplitude.

    Parameters
    ----------
    omega : array_like, shape (n_f,)
        Angular frequency [rad/s].
    speed : float
        Vehicle speed [m/s].
    axle_positions : array_like, shape (n_axle,)
        ``x`` of each axle [m], leading first.
    filtering : {"geometric", "none", "in-phase"}
        See the module docstring. ``"none"`` needs the symmetric four-axle layout
        (two bogies of two axles, placed symmetrically).

    Returns
    -------
    ndarray, shape (n_f, n_axle)
        ``exp(i omega x_j / V)`` for ``"geometric"``.
    """
    mode = check_filtering(filtering)
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    x = np.asarray(axle_positions, dtype=float)
    if mode == "geometric":
        return _phase_factors(w, x, speed)
    if mode == "in-phase":
        return np.ones((w.size, x.size), dtype=complex)
    # eq. (13) with every factor set to 1: u = H_v+ s + H_v- a + H_pb1 p1 + H_pb2 p2 with
    # s = (1,1,1,1), a = (1,1,-1,-1), p1 = (1,-1,0,0), p2 = (0,0,1,-1)
    if x.size != 4 or not np.allclose(x, -x[::-1], atol=1e-9):
        raise InputError(
            [("filtering", "'none' needs two symmetric two-axle bogies; use 'in-phase'")]
        )
    pattern = (
        np.array([1, 1, 1, 1])
        + np.array([1, 1, -1, -1])
        + np.array([1, -1, 0, 0])
        + np.array([0, 0, 1, -1])
    ).astype(complex)
    return np.broadcast_to(pattern, (w.size, 4)).copy()


def _sorted_unique(x: ArrayLike) -> NDArray[Any]:
    """The distinct values of ``x`` in increasing order: ``np.unique(x)`` for arrays without
    NaN, without the import of ``numpy.ma`` that ``np.unique`` makes at its first call (a
    few hundredths of a second of each process's start-up)."""
    s = np.sort(np.ravel(x))
    if s.size < 2:
        return s
    keep = np.empty(s.size, dtype=bool)
    keep[0] = True
    np.not_equal(s[1:], s[:-1], out=keep[1:])
    return s[keep]


def _phase_factors(
    w: NDArray[np.float64], x: NDArray[np.float64], speed: float
) -> NDArray[np.complex128]:
    """``exp(i omega x / V)``, shape ``(n_f, n_axle)``: a cosine and a sine per distinct
    ``|x|``, the factor of ``-x`` being the conjugate of that of ``x``."""
    mags, where = np.unique(np.abs(x), return_inverse=True)
    theta = np.outer(w, mags) / speed
    e = np.empty(theta.shape, dtype=complex)
    e.real = np.cos(theta)
    e.imag = np.sin(theta)
    out = e[:, where.ravel()]
    neg = x < 0
    if np.any(neg):
        out[:, neg] = np.conj(out[:, neg])
    return out


def axle_receptance(model: LinearModel, omega: ArrayLike) -> NDArray[np.complex128]:
    """Receptance of every coordinate to each axle input.

    Parameters
    ----------
    model : LinearModel
        With batch shape ``B`` (``()`` for one design).
    omega : array_like, shape (n_f,)
        Angular frequency [rad/s].

    Returns
    -------
    ndarray, shape (*B, n_f, n, n_axle)
        ``X = (K - omega^2 M + i omega C)^-1 (K_u + i omega C_u)`` [m/m, rad/m].
    """
    w = np.atleast_1d(np.asarray(omega, dtype=float))[:, None, None]
    z = (
        model.stiffness[..., None, :, :]
        - w**2 * model.mass[..., None, :, :]
        + 1j * w * model.damping[..., None, :, :]
    )
    r = model.input_stiffness[..., None, :, :] + 1j * w * model.input_damping[..., None, :, :]
    return np.asarray(np.linalg.solve(z, r), dtype=complex)


#: Overhang of the car body beyond the bogie pivots assumed where the vehicle states no
#: car body length [m] (the reference paper's car: 24.5 m over pivots 19.2 m apart).
DEFAULT_OVERHANG_M = 2.65


def car_half_length(vehicle: Vehicle) -> float:
    """Half the car body length [m]: ``carbody_length / 2``, or ``a2 + DEFAULT_OVERHANG_M``."""
    if vehicle.carbody_length is not None:
        return 0.5 * float(vehicle.carbody_length)
    return float(vehicle.a2) + DEFAULT_OVERHANG_M


def check_positions(x: ArrayLike, vehicle: Vehicle) -> NDArray[np.float64]:
    """Car body positions [m] as an array, finite and on the car body.

    Positions beyond an end are accepted with a :class:`railride.errors.RailrideWarning`
    (the rigid-body kinematics extrapolated) up to 1.5 times the half-length where the
    vehicle states its ``carbody_length``, and up to twice the estimated half-length
    (:func:`car_half_length`) where it does not; farther ones are refused with
    :class:`railride.errors.InputError`.
    """
    import warnings

    from .errors import RailrideWarning

    xs = np.atleast_1d(np.asarray(x, dtype=float))
    if not np.all(np.isfinite(xs)):
        raise InputError([("x", f"must be finite positions [m], got {xs.tolist()}")])
    half = car_half_length(vehicle)
    # a stated length is trusted; an estimated one (the paper car's overhang) is given room
    reach = (1.5 if vehicle.carbody_length is not None else 2.0) * half
    far = xs[np.abs(xs) > reach]
    if far.size:
        raise InputError([("x", f"must lie on the car body, |x| <= {half:.4g} m (half its "
                                f"length; up to {reach:.4g} m with a warning), got "
                                f"{float(far[0])!r}")])
    out = xs[np.abs(xs) > half * (1 + 1e-12)]
    if out.size:
        warnings.warn(f"x = {float(out[0]):g} m lies beyond the end of the car body "
                      f"(|x| <= {half:.4g} m): the car body's motion is extrapolated there",
                      RailrideWarning, stacklevel=3)
    return xs


def output_rows(
    model: LinearModel, vehicle: Vehicle, x: ArrayLike, bogie_pitch: bool
) -> NDArray[np.float64]:
    """Output matrix: car body vertical displacement at each ``x`` [m], then, if asked,
    the leading bogie's pitch displacement above its axle ``a1 theta_b1`` [m].

    Parameters
    ----------
    model : LinearModel
        The model of ``vehicle``.
    vehicle : Vehicle
        The vehicle (its geometry places the positions and the bogie's axle).
    x : float or array_like
        Car body positions [m] from the centre, positive towards the leading end.
    bogie_pitch : bool
        Also the bogie pitch row.

    Returns
    -------
    ndarray, shape (n_out, n)
        One row per output [m per coordinate].
    """
    return _rows_at(model, vehicle, check_positions(x, vehicle), bogie_pitch)


def _rows_at(model: LinearModel, vehicle: Vehicle, xs: NDArray[np.float64],
             bogie_pitch: bool) -> NDArray[np.float64]:
    """:func:`output_rows` at positions ``xs`` [m] already checked."""
    rows = [model.point_row("carbody", float(xi)) for xi in xs]
    if bogie_pitch:
        rows.append(model.pitch_row("bogie1", vehicle.a1))
    return np.array(rows).reshape(len(rows), len(model.dof_names))


def transfer(
    model: LinearModel,
    rows: NDArray[np.float64],
    omega: NDArray[np.float64],
    speed: float,
    filtering: str | bool,
) -> NDArray[np.complex128]:
    """Output displacement per unit track amplitude, shape ``(*B, n_f, n_out)``.

    Solves ``(K - omega^2 M + i omega C) q = (K_u + i omega C_u) u(omega)`` for the axle
    inputs ``u`` of :func:`axle_inputs` with :func:`railride.linalg.solve_pattern`, then
    takes ``rows @ q``.
    """
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    u = axle_inputs(w, speed, model.axle_positions, filtering)  # (F, A)
    return transfer_inputs(model, rows, w, u)


def transfer_inputs(
    model: LinearModel,
    rows: NDArray[np.float64],
    omega: NDArray[np.float64],
    u: NDArray[np.complex128],
) -> NDArray[np.complex128]:
    """:func:`transfer` for given axle inputs ``u``, shape ``(n_f, n_axle)``.

    Every product with the few rows of ``K_u``, ``C_u`` and ``rows`` is written out as a
    sum over their non-zero entries: such products of a handful of rows by long arrays
    are slow through a multi-threaded BLAS on a loaded machine and gain nothing from it.
    """
    batch = model.batch_shape
    n = len(model.dof_names)
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    _, k, m, c, ku, cu = _flat_matrices(model)
    z = _dynamic_stiffness(k, m, c, w)
    ru = _input_rhs(ku, cu, w, u)  # n rows of (D*F,)
    q, suspect = solve_pattern(z, list(ru), n)
    if np.any(suspect):
        qa = np.stack(q)  # (n, D*F)
        idx = np.nonzero(suspect)[0]
        d_idx, f_idx = np.divmod(idx, w.size)
        zd = _dense_dynamic_stiffness(k, m, c, w, d_idx, f_idx)
        rd = np.stack([r[idx] for r in ru], axis=-1)  # (S, n)
        qa[:, idx] = np.linalg.solve(zd, rd[..., None])[..., 0].T
        q = list(qa)
    h = np.stack(_combine_rows(rows, q), axis=-1)  # (D*F, n_out)
    return h.reshape((*batch, w.size, rows.shape[0]))


def _input_rhs(
    ku: NDArray[np.float64], cu: NDArray[np.float64], w: NDArray[np.float64],
    u: NDArray[np.complex128],
) -> list[NDArray[np.complex128]]:
    """``(K_u + i omega C_u) u`` by coordinate, each flattened over (design, frequency)."""
    n_design, n, n_axle = ku.shape
    ut = np.ascontiguousarray(u.T)  # (A, F)
    iwu = (1j * w)[None, :] * ut
    out = []
    for i in range(n):
        r = np.zeros((n_design, w.size), dtype=complex)
        for a in range(n_axle):
            ka, ca = ku[:, i, a], cu[:, i, a]
            if n_design == 1:
                if ka[0] != 0:
                    r[0] += float(ka[0]) * ut[a]
                if ca[0] != 0:
                    r[0] += float(ca[0]) * iwu[a]
                continue
            if np.any(ka != 0):
                r += ka[:, None] * ut[None, a]
            if np.any(ca != 0):
                r += ca[:, None] * iwu[None, a]
        out.append(r.ravel())
    return out


def _combine_rows(
    rows: NDArray[np.float64], q: list[NDArray[np.complex128]]
) -> list[NDArray[np.complex128]]:
    """``rows @ q`` as sums over the non-zero entries of each row."""
    out = []
    for row in rows:
        h = np.zeros_like(q[0])
        for j in np.nonzero(row)[0]:
            h += float(row[j]) * q[j]
        out.append(h)
    return out


def axle_transfer(
    model: LinearModel, rows: NDArray[np.float64], omega: NDArray[np.float64]
) -> NDArray[np.complex128]:
    """Output displacement per unit input at each axle.

    The speed-independent part of :func:`transfer`: the response to any axle inputs
    ``u`` is ``sum_a T[..., a] u_a``.

    Parameters
    ----------
    model : LinearModel
        With batch shape ``B`` (``()`` for one design).
    rows : ndarray, shape (n_out, n)
        Output rows (:func:`output_rows`) [m per coordinate].
    omega : ndarray, shape (n_f,)
        Angular frequency [rad/s].

    Returns
    -------
    ndarray, shape (*B, n_f, n_out, n_axle)
        ``T = rows (K - omega^2 M + i omega C)^-1 (K_u + i omega C_u)`` [m/m].
    """
    batch = model.batch_shape
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    t = axle_transfer_rows(model, rows, w)  # (n_out, n_axle, D, F)
    return t.transpose(2, 3, 0, 1).reshape((*batch, w.size, rows.shape[0], t.shape[1]))


def axle_transfer_rows(
    model: LinearModel, rows: NDArray[np.float64], omega: NDArray[np.float64]
) -> NDArray[np.complex128]:
    """:func:`axle_transfer` laid out output and axle first, for sums over the axles.

    Parameters
    ----------
    model : LinearModel
        With any batch shape; the batch is flattened to ``D`` designs.
    rows : ndarray, shape (n_out, n)
        Output rows [m per coordinate].
    omega : ndarray, shape (n_f,)
        Angular frequency [rad/s].

    Returns
    -------
    ndarray, shape (n_out, n_axle, D, n_f)
        ``T`` [m/m]: one sparse elimination (:func:`railride.linalg.solve_pattern`) of
        every (design, frequency) pair with the axle inputs as right-hand sides; the
        systems that meet a small pivot are solved again with pivoting.
    """
    n = len(model.dof_names)
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    n_design, k, m, c, ku, cu = _flat_matrices(model)
    n_axle = ku.shape[-1]
    z = _dynamic_stiffness(k, m, c, w)
    # right-hand sides: (K_u + i omega C_u) e_a for each axle a -> n rows of (A, D*F)
    ru = np.empty((n, n_axle, n_design, w.size), dtype=complex)
    ru.real = ku.transpose(1, 2, 0)[..., None]
    ru.imag = cu.transpose(1, 2, 0)[..., None] * w
    rhs = list(ru.reshape(n, n_axle, -1))
    q, suspect = solve_pattern(z, rhs, n)
    if np.any(suspect):
        qa = np.stack(q)  # (n, A, D*F)
        idx = np.nonzero(suspect)[0]
        d_idx, f_idx = np.divmod(idx, w.size)
        zd = _dense_dynamic_stiffness(k, m, c, w, d_idx, f_idx)
        rd = ku[d_idx] + (1j * w[f_idx])[:, None, None] * cu[d_idx]
        qa[:, :, idx] = np.linalg.solve(zd, rd).transpose(1, 2, 0)
        q = list(qa)
    out = np.zeros((rows.shape[0], n_axle, n_design * w.size), dtype=complex)
    for o, row in enumerate(rows):
        for j in np.nonzero(row)[0]:
            if row[j] == 1.0:
                out[o] += q[j]
            else:
                out[o] += float(row[j]) * q[j]
    return out.reshape(rows.shape[0], n_axle, n_design, w.size)


#: Largest relative deviation from pivoted dense solves, at the check frequencies, that
#: :func:`modal_transfer` accepts.
MODAL_RTOL = 1e-11
#: Largest condition number (1-norm) of the eigenvector matrix that :func:`pole_residue`
#: accepts.
_MODAL_MAX_COND = 1e8
#: Check frequencies of :func:`modal_transfer`.
_MODAL_CHECKS = 8
#: Rows of one matrix product in :func:`evaluate_pole_residue` (small enough for one
#: thread of any BLAS).
_BLAS_ROWS = 256


_SCRATCH = threading.local()
#: Largest scratch buffer kept per thread and name [bytes].
_SCRATCH_MAX_BYTES = 1 << 22


def scratch(name: str, shape: tuple[int, ...], dtype: type = complex) -> NDArray[Any]:
    """An uninitialised array in a buffer kept per thread and name, for intermediate
    results that do not leave the function using them.

    Fresh memory costs a page fault per 4 kB the first time it is written (several
    microseconds each on a virtual machine); a kept buffer does not. Buffers above 4 MB
    are not kept. A later request of the same ``name`` in the same thread overwrites it.

    Parameters
    ----------
    name : str
        The buffer's name (one per use that may be alive at the same time).
    shape : tuple of int
        Shape of the array.
    dtype : type
        Its element type.

    Returns
    -------
    ndarray
        A view of the buffer (a new array above 4 MB).
    """
    dt = np.dtype(dtype)
    n = int(np.prod(shape))
    if n * dt.itemsize > _SCRATCH_MAX_BYTES:
        return np.empty(shape, dtype=dt)
    bufs: dict[str, NDArray[Any]] | None = getattr(_SCRATCH, "bufs", None)
    if bufs is None:
        bufs = _SCRATCH.bufs = {}
    buf = bufs.get(name)
    if buf is None or buf.dtype != dt or buf.size < n:
        buf = bufs[name] = np.empty(max(n, 1024), dtype=dt)
    return buf[:n].reshape(shape)


@dataclass(frozen=True)
class PoleResidue:
    """Axle transfer functions in pole-residue form, one set per design.

    ``T(omega) = direct + sum_r residues[r] / (i omega - poles[r])``, with ``T`` the
    output displacement per unit input at each axle (:func:`axle_transfer`).

    Attributes
    ----------
    poles : ndarray, shape (D, n_state)
        Eigenvalues of the first-order system [1/s].
    residues : ndarray, shape (D, n_state, n_out * n_axle)
        [m/m per second].
    direct : ndarray, shape (D, n_out * n_axle)
        The part that does not vanish at high frequency [m/m] (zero unless an output
        row reaches a massless coordinate driven through a damper by an axle).
    n_out, n_axle : int
    condition : ndarray, shape (D,)
        Condition number (1-norm) of each eigenvector matrix.
    """

    poles: NDArray[np.complex128]
    residues: NDArray[np.complex128]
    direct: NDArray[np.complex128]
    n_out: int
    n_axle: int
    condition: NDArray[np.float64]


def _first_order(
    k: NDArray[np.float64], m: NDArray[np.float64], c: NDArray[np.float64],
    ku: NDArray[np.float64], cu: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64],
           NDArray[np.intp], NDArray[np.intp]] | None:
    """``(A, B_0, B_1, i_m, i_l)`` of :func:`pole_residue` for any mass matrix: the
    coordinates ``i_m`` with inertia and the massless ``i_l``; ``None`` where a massless
    node has no damping or a matrix to invert is singular."""
    n_design = k.shape[0]
    mass_free = np.all(m == 0, axis=(0, 1)) & np.all(m == 0, axis=(0, 2))
    im, il = np.nonzero(~mass_free)[0], np.nonzero(mass_free)[0]
    nm, nl = im.size, il.size
    if nm == 0:
        return None
    ns, n_axle = 2 * nm + nl, ku.shape[-1]

    def block(a: NDArray[np.float64], r: NDArray[np.intp],
              cols: NDArray[np.intp]) -> NDArray[np.float64]:
        return a[:, r[:, None], cols[None, :]]

    a_mat = np.zeros((n_design, ns, ns))
    b0 = np.zeros((n_design, ns, n_axle))
    b1 = np.zeros((n_design, ns, n_axle))
    a_mat[:, :nm, nm : 2 * nm] = np.eye(nm)
    try:
        with np.errstate(all="ignore"):
            minv = np.linalg.inv(block(m, im, im))
            rm = np.concatenate([-block(k, im, im), -block(c, im, im), -block(k, im, il)],
                                axis=2)
            bm0, bm1 = ku[:, im], cu[:, im]
            if nl:
                # q_l' = C_ll^-1 (K_ul u + C_ul u' - K_lm q_m - C_lm q_m' - K_ll q_l)
                clinv = np.linalg.inv(block(c, il, il))
                ql = clinv @ np.concatenate(
                    [-block(k, il, im), -block(c, il, im), -block(k, il, il)], axis=2)
                a_mat[:, 2 * nm :] = ql
                b0[:, 2 * nm :] = clinv @ ku[:, il]
                b1[:, 2 * nm :] = clinv @ cu[:, il]
                cml = block(c, im, il)
                rm = rm - cml @ ql
                bm0 = bm0 - cml @ b0[:, 2 * nm :]
                bm1 = bm1 - cml @ b1[:, 2 * nm :]
            a_mat[:, nm : 2 * nm] = minv @ rm
            b0[:, nm : 2 * nm] = minv @ bm0
            b1[:, nm : 2 * nm] = minv @ bm1
    except np.linalg.LinAlgError:
        return None
    return a_mat, b0, b1, im, il


#: :func:`_pole_residue_one`'s answer where the general path is needed.
_GENERAL: Any = object()


def _eigen_one(model: LinearModel) -> tuple[NDArray[np.complex128], NDArray[np.complex128],
                                            NDArray[np.float64], NDArray[np.float64]] | None:
    """The eigen-decomposition ``A = V diag(lambda) V^-1`` of :func:`pole_residue` for one
    design with a diagonal mass matrix without massless coordinates: ``(lambda, V, A,
    M^-1)`` (``M^-1`` the inverse masses as a column), ``None`` where it does not exist,
    or :data:`_GENERAL` for any other model."""
    k, m, c = model.stiffness, model.mass, model.damping
    n = m.shape[0]
    diag = np.diagonal(m)
    if not (bool((diag > 0).all()) and np.count_nonzero(m) == n):
        return _GENERAL
    ns = 2 * n
    inv_m = (1.0 / diag)[:, None]
    a_mat = np.zeros((ns, ns))
    a_mat.ravel()[n : n * ns : ns + 1] = 1.0  # the identity block A[:n, n:]
    np.multiply(k, -inv_m, out=a_mat[n:, :n])
    np.multiply(c, -inv_m, out=a_mat[n:, n:])
    try:
        lam, vec = np.linalg.eig(a_mat)  # refuses a non-finite matrix
    except np.linalg.LinAlgError:
        return None
    return lam.astype(complex, copy=False), vec.astype(complex, copy=False), a_mat, inv_m


def _pole_residue_one(model: LinearModel, rows: NDArray[np.float64]) -> PoleResidue | None:
    """:func:`pole_residue` of one design with a diagonal mass matrix without massless
    coordinates (the same arithmetic on 2-D arrays, without the batch bookkeeping), or
    :data:`_GENERAL` for any other model."""
    eigen = _eigen_one(model)
    if eigen is None or eigen is _GENERAL:
        return eigen
    lam, vec, a_mat, inv_m = eigen
    n = inv_m.shape[0]
    ku, cu = model.input_stiffness, model.input_damping
    try:
        vinv = np.linalg.inv(vec)
    except np.linalg.LinAlgError:
        return None
    cond = float(np.abs(vec).sum(axis=0).max() * np.abs(vinv).sum(axis=0).max())
    if not cond <= _MODAL_MAX_COND:  # also NaN
        return None
    # B_0 + A B_1 with B_0 = [0; M^-1 K_u], B_1 = [0; M^-1 C_u]
    b1 = cu * inv_m
    bt = vinv @ np.concatenate([b1, ku * inv_m + a_mat[n:, n:] @ b1])  # (ns, A)
    cv = rows @ vec[:n]  # (O, ns)
    res = cv.T[:, :, None] * bt[:, None, :]  # (ns, O, A)
    n_axle = ku.shape[-1]
    return PoleResidue(poles=lam[None], residues=res.reshape(1, 2 * n, -1),
                       direct=np.zeros((1, rows.shape[0] * n_axle), dtype=complex),
                       n_out=rows.shape[0], n_axle=n_axle, condition=np.array([cond]))


def pole_residue(model: LinearModel, rows: NDArray[np.float64]) -> PoleResidue | None:
    """The pole-residue form of the axle transfer functions of ``model`` at ``rows``.

    The model is written as a first-order system in ``(q_m, q_m', q_l)`` (``q_m`` the
    coordinates with inertia, ``q_l`` the massless nodes of Maxwell elements, whose
    equations ``C_ll q_l' + ... = ...`` are solved for ``q_l'``), ``x' = A x + B_0 u +
    B_1 u'``, and ``A`` is diagonalised: ``A = V diag(lambda) V^-1``. Then ``T(s) = C B_1
    + sum_r (C V)_r (V^-1 (B_0 + A B_1))_r / (s - lambda_r)``.

    Parameters
    ----------
    model : LinearModel
        Any batch shape (flattened to ``D`` designs).
    rows : ndarray, shape (n_out, n)
        Output rows [m per coordinate].

    Returns
    -------
    PoleResidue or None
        ``None`` where the form does not exist or is not trustworthy: a massless node
        without damping, a singular mass or eigenvector matrix, or an eigenvector matrix
        with a condition number above 1e8 (near-defective eigenvalues, such as a mode
        damped at almost exactly its critical damping).
    """
    if model.mass.ndim == 2 and model.stiffness.ndim == 2:
        one = _pole_residue_one(model, rows)
        if one is not _GENERAL:
            return one
    n_design, k, m, c, ku, cu = _flat_matrices(model)
    n_axle = ku.shape[-1]
    diag = np.diagonal(m, axis1=1, axis2=2)
    if np.count_nonzero(m) == np.count_nonzero(diag) and np.all(diag > 0):
        # the common case: a diagonal mass matrix, no massless node
        nm, nl, ns = m.shape[-1], 0, 2 * m.shape[-1]
        inv_m = 1.0 / diag[:, :, None]
        a_mat = np.zeros((n_design, ns, ns))
        a_mat[:, :nm, nm:] = np.eye(nm)
        np.multiply(k, -inv_m, out=a_mat[:, nm:, :nm])
        np.multiply(c, -inv_m, out=a_mat[:, nm:, nm:])
        b0 = np.zeros((n_design, ns, n_axle))
        b1 = np.zeros((n_design, ns, n_axle))
        np.multiply(ku, inv_m, out=b0[:, nm:])
        np.multiply(cu, inv_m, out=b1[:, nm:])
        im, il = np.arange(nm), np.arange(0)
    else:
        first = _first_order(k, m, c, ku, cu)
        if first is None:
            return None
        a_mat, b0, b1, im, il = first
        nm, nl, ns = im.size, il.size, a_mat.shape[-1]
    try:
        lam, vec = np.linalg.eig(a_mat)  # refuses a non-finite matrix
        vinv = np.linalg.inv(vec)
    except np.linalg.LinAlgError:
        return None
    cond = np.abs(vec).sum(axis=1).max(axis=1) * np.abs(vinv).sum(axis=1).max(axis=1)
    if not np.all(cond <= _MODAL_MAX_COND):  # also NaN
        return None
    bt = vinv @ (b0 + a_mat @ b1)  # (D, ns, A)
    # the output rows on (q_m, q_m', q_l)
    cv = rows[:, im] @ vec[:, :nm]  # (D, O, ns)
    direct = np.zeros((n_design, rows.shape[0], n_axle), dtype=complex)
    if nl:
        cv += rows[:, il] @ vec[:, 2 * nm :]
        direct += rows[:, il] @ b1[:, 2 * nm :]
    res = cv.transpose(0, 2, 1)[:, :, :, None] * bt[:, :, None, :]  # (D, ns, O, A)
    return PoleResidue(poles=np.asarray(lam, dtype=complex),
                       residues=res.reshape(n_design, ns, -1),
                       direct=direct.reshape(n_design, -1), n_out=rows.shape[0],
                       n_axle=n_axle, condition=cond)


def modal_transfer(
    model: LinearModel, rows: NDArray[np.float64], omega: NDArray[np.float64],
    check: NDArray[np.intp] | None = None, out: NDArray[np.complex128] | None = None,
    rtol: float = MODAL_RTOL,
) -> tuple[NDArray[np.complex128], float] | None:
    """:func:`axle_transfer` from the pole-residue form (:func:`pole_residue`), checked.

    The sum over the poles cancels where the transfer functions fall faster than
    ``1 / omega``, so it loses accuracy far above the natural frequencies; the result is
    compared with pivoted dense solves (``numpy.linalg.solve``) at the frequencies
    ``omega[check]`` (default: eight spread over the sorted ``omega``, the highest
    included) and refused above ``rtol``.

    Parameters
    ----------
    model : LinearModel
        Any batch shape (flattened to ``D`` designs).
    rows : ndarray, shape (n_out, n)
        Output rows [m per coordinate].
    omega : ndarray, shape (n_f,)
        Angular frequency [rad/s].
    check : ndarray of int, optional
        Indices into ``omega`` of the check frequencies.
    out : ndarray, optional
        Where to write ``T``, ``D * n_f * n_out * n_axle`` values.
    rtol : float
        The largest deviation accepted (default :data:`MODAL_RTOL`).

    Returns
    -------
    (T, deviation) or None
        ``T`` shape ``(D, n_f, n_out, n_axle)`` [m/m]; ``deviation`` the largest relative
        deviation at the check frequencies (relative to the largest transfer function of
        each output at that frequency). ``None`` where :func:`pole_residue` gives no form
        or the deviation exceeds ``rtol``.
    """
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    pr = pole_residue(model, rows)
    if pr is None:
        return None
    if check is None:
        order = np.argsort(w)
        check = order[_sorted_unique(np.linspace(0, w.size - 1, _MODAL_CHECKS).round()
                                     .astype(int))]
    t = evaluate_pole_residue(pr, w, out)
    deviation = _check_transfer(model, rows, w[check], t[:, check])
    if not deviation <= rtol:
        return None
    return t, deviation


def evaluate_pole_residue(pr: PoleResidue, omega: NDArray[np.float64],
                          out: NDArray[np.complex128] | None = None
                          ) -> NDArray[np.complex128]:
    """``T`` of a :class:`PoleResidue` at ``omega``.

    Parameters
    ----------
    pr : PoleResidue
        The transfer functions of ``D`` designs.
    omega : ndarray, shape (n_f,)
        Angular frequency [rad/s].
    out : ndarray, optional
        Where to write the result, shape ``(D, n_f, n_out * n_axle)``.

    Returns
    -------
    ndarray, shape (D, n_f, n_out, n_axle)
        [m/m].
    """
    n_design, ns = pr.poles.shape
    p = scratch("poles", (n_design, omega.size, ns))
    np.subtract((1j * omega)[None, :, None], pr.poles[:, None, :], out=p)
    np.reciprocal(p, out=p)
    shape = (n_design, omega.size, pr.residues.shape[-1])
    t = np.empty(shape, dtype=complex) if out is None else out.reshape(shape)
    # products of at most _BLAS_ROWS rows: a multi-threaded BLAS would hand larger ones
    # to threads that, on a loaded machine, wait milliseconds for a processor
    for i in range(0, omega.size, _BLAS_ROWS):
        np.matmul(p[:, i : i + _BLAS_ROWS], pr.residues, out=t[:, i : i + _BLAS_ROWS])
    if np.any(pr.direct != 0):
        t += pr.direct[:, None, :]
    return t.reshape(n_design, omega.size, pr.n_out, pr.n_axle)


def _check_transfer(model: LinearModel, rows: NDArray[np.float64], w: NDArray[np.float64],
                    t: NDArray[np.complex128]) -> float:
    """Largest relative deviation of ``t`` ``(D, n_c, O, A)`` from pivoted dense solves at
    ``w`` [rad/s]."""
    _, k, m, c, ku, cu = _flat_matrices(model)
    wc = w[None, :, None, None]
    z = np.empty((k.shape[0], w.size, *k.shape[1:]), dtype=complex)
    z.real = k[:, None] - wc**2 * m[:, None]
    z.imag = wc * c[:, None]
    r = np.empty((k.shape[0], w.size, *ku.shape[1:]), dtype=complex)
    r.real = ku[:, None]
    r.imag = wc * cu[:, None]
    with np.errstate(all="ignore"):
        ref = rows @ np.linalg.solve(z, r)  # (D, n_c, O, A)
        mag = np.abs(ref)
        # relative to the largest axle of each output and frequency (1e-12 of the
        # output's largest over the check frequencies at least)
        scale = mag.max(axis=3, keepdims=True)
        scale = np.maximum(scale, 1e-12 * scale.max(axis=1, keepdims=True))
        dev = np.abs(t - ref) / np.maximum(scale, 1e-300)
    return float(np.max(dev)) if np.all(np.isfinite(dev)) else math.inf


_Matrices = tuple[int, NDArray[np.float64], NDArray[np.float64], NDArray[np.float64],
                  NDArray[np.float64], NDArray[np.float64]]


def _flat_matrices(model: LinearModel) -> _Matrices:
    """``(n_design, K, M, C, K_u, C_u)`` with the batch flattened to one leading axis."""
    arrays = (model.stiffness, model.mass, model.damping, model.input_stiffness,
              model.input_damping)
    if all(a.ndim == 2 for a in arrays):  # one design: views
        k, m, c, ku, cu = (a[None] for a in arrays)
        return 1, k, m, c, ku, cu
    batch = model.batch_shape
    n_design = int(np.prod(batch)) if batch else 1

    def flat(a: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.broadcast_to(a, batch + a.shape[-2:]).reshape((n_design, *a.shape[-2:]))

    return (n_design, flat(model.stiffness), flat(model.mass), flat(model.damping),
            flat(model.input_stiffness), flat(model.input_damping))


def _dense_dynamic_stiffness(
    k: NDArray[np.float64], m: NDArray[np.float64], c: NDArray[np.float64],
    w: NDArray[np.float64], d_idx: NDArray[np.int64], f_idx: NDArray[np.int64],
) -> NDArray[np.complex128]:
    """``K - omega^2 M + i omega C`` as dense matrices for chosen (design, node) pairs."""
    return np.asarray(
        k[d_idx] - (w[f_idx] ** 2)[:, None, None] * m[d_idx]
        + (1j * w[f_idx])[:, None, None] * c[d_idx], dtype=complex
    )


def _dynamic_stiffness(
    k: NDArray[np.float64], m: NDArray[np.float64], c: NDArray[np.float64],
    w: NDArray[np.float64],
) -> dict[tuple[int, int], NDArray[np.complex128]]:
    """Structural non-zeros of ``K - omega^2 M + i omega C``, each flattened over
    (design, frequency)."""
    nz = np.any(k != 0, axis=0) | np.any(m != 0, axis=0) | np.any(c != 0, axis=0)
    ii, jj = np.nonzero(nz)
    e = np.empty((ii.size, k.shape[0], w.size), dtype=complex)
    e.real = k[:, ii, jj].T[..., None] - m[:, ii, jj].T[..., None] * (w**2)
    e.imag = c[:, ii, jj].T[..., None] * w
    flat = e.reshape(ii.size, -1)
    return {(int(i), int(j)): flat[q] for q, (i, j) in enumerate(zip(ii, jj, strict=True))}


@dataclass(frozen=True, repr=False)
class FrequencyResponse(_ResultMixin):
    """Frequency response of car body points (and the bogie pitch) to a harmonic track.

    Attributes
    ----------
    frequency : ndarray, shape (n_f,)
        Frequency [Hz].
    speed : float
        Speed [m/s].
    x : ndarray, shape (n_x,)
        Car body positions [m] from the centre, positive towards the leading end.
    carbody : ndarray, shape (n_f, n_x)
        Complex displacement of the car body at each ``x`` per unit track amplitude
        [m/m]; equal to the acceleration magnification factor ``z''/eta''``.
    bogie_pitch : ndarray or None, shape (n_f,)
        Leading bogie ``a1 theta_b1`` per unit track amplitude [m/m].
    filtering : str
        The filtering mode.
    """

    frequency: NDArray[np.float64]
    speed: float
    x: NDArray[np.float64]
    carbody: NDArray[np.complex128]
    bogie_pitch: NDArray[np.complex128] | None
    filtering: str

    def plot(self, ax: Axes | None = None, **kwargs: Any) -> Axes:
        """Magnitude against frequency.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on; a new figure's by default.
        **kwargs
            Passed to :func:`railride.plots.plot_frequency_response`.

        Returns
        -------
        matplotlib.axes.Axes
            The axes drawn on.
        """
        from .plots import plot_frequency_response

        return plot_frequency_response(self, ax=ax, **kwargs)


#: Working memory of the frequency response per frequency and squared degree of freedom
#: [bytes]: the complex dynamic stiffness and its elimination.
_BYTES_PER_POINT_DOF2 = 64


def check_frequency_points(n_points: int, vehicle: Vehicle, option: str = "frequency") -> None:
    """Refuse a frequency response of ``n_points`` frequencies that would exhaust memory or
    time (:func:`railride.errors.check_work`), before the frequencies are allocated."""
    n_dof = 6 + 2 * (vehicle.flexibility.bending_modes if vehicle.flexibility else 0) + 4
    check_work(
        f"the frequency response at {n_points:.3g} frequencies",
        n_bytes=float(n_points) * n_dof**2 * _BYTES_PER_POINT_DOF2,
        seconds=float(n_points) * n_dof * 1e-6,
        change=f"lower {option}",
    )


def frequency_response(
    vehicle: Vehicle,
    frequency: ArrayLike,
    speed: float | None = None,
    x: ArrayLike = 0.0,
    *,
    speed_kmh: float | None = None,
    bogie_pitch: bool = False,
    filtering: str | bool = "geometric",
) -> FrequencyResponse:
    """Frequency response of the car body at ``x`` (and the bogie pitch) from the matrix model.

    Parameters
    ----------
    vehicle : Vehicle
    frequency : array_like
        Frequency [Hz], >= 0.
    speed : float
        Speed [m/s], > 0.
    x : float or array_like
        Car body positions [m] from the centre, positive towards the leading end.
    speed_kmh : float, optional
        The speed in km/h instead of ``speed`` (:func:`railride.errors.resolve_speed`).
    bogie_pitch : bool
        Also return the leading bogie's pitch above its axle.
    filtering : {"geometric", "none", "in-phase"}
        Geometric filter of the axle spacing, or one of the two non-filtering cases.

    Returns
    -------
    FrequencyResponse
        The complex transfer functions per unit track amplitude [m/m] at ``frequency``.

    Examples
    --------
    >>> from railride import paper_vehicle
    >>> r = frequency_response(paper_vehicle(), [0.0], speed=120 / 3.6)
    >>> round(float(abs(r.carbody[0, 0])), 12)
    1.0
    """
    speed = check_speed(resolve_speed(speed, speed_kmh))
    f = np.atleast_1d(np.asarray(frequency, dtype=float))
    if f.size == 0:
        raise InputError([("frequency", "is empty")])
    check_frequency_points(f.size, vehicle)
    if not np.all(np.isfinite(f)) or np.any(f < 0):
        raise InputError([("frequency", "must be finite and >= 0")])
    xs = np.atleast_1d(np.asarray(x, dtype=float))
    if not np.all(np.isfinite(xs)):
        raise InputError([("x", f"must be finite, got {xs.tolist()}")])
    mode = check_filtering(filtering)
    model = build_model(vehicle)
    rows = output_rows(model, vehicle, xs, bogie_pitch)
    h = transfer(model, rows, 2 * np.pi * f, speed, mode)
    return FrequencyResponse(
        frequency=f,
        speed=speed,
        x=xs,
        carbody=h[:, : xs.size],
        bogie_pitch=h[:, xs.size] if bogie_pitch else None,
        filtering=mode,
    )
