"""The closed forms for many states at once, compiled (numba, loaded on first use).

The same results as :func:`~hydrosleigh.analysis.exact_solution`,
:func:`~hydrosleigh.analysis.period`, :func:`~hydrosleigh.analysis.delta_theta` and
:func:`~hydrosleigh.analysis.monodromy`, without a Python loop over the states: the invariants
in double-double arithmetic, the motion through the kernels of
:mod:`~hydrosleigh.analysis._fastmath`, which LLVM vectorises, and ``Delta x, Delta y`` by one
Gauss-Legendre rule over the period (:mod:`~hydrosleigh.analysis._shift`).

Every function takes ``params``: one :class:`~hydrosleigh.Sleigh`, or an ``(n, 6)`` array of
``(J, M, L1, L2, Z, rho_alpha)`` (``Sleigh.reduced_args``), one parameter set per state, and
the initial velocities ``omega, v1`` as 1-D arrays of one length ``n``.

Rows the fast path cannot take to full precision go to the scalar analysis, and the result
says which (``scalar``): the motion at times whose angle is beyond
:data:`~hydrosleigh.analysis._fastmath.SINCOS_LIMIT` radians, and the shift of states so
close to ``h0`` (for the reference sleigh ``1 - h/h0 < 3e-4``) that the rounding of the
heading could reach ``1e-13`` of it. Where the scalar analysis refuses a row's shift
(:func:`monodromies`) or centre distance (:func:`centre_distances`), the row is NaN and
marked ``refused`` (:data:`REFUSALS`); the other rows are computed all the same.
"""

from __future__ import annotations

from functools import cache
from types import ModuleType
from typing import NamedTuple

import numpy as np

from hydrosleigh._threads import ONE_AT_A_TIME
from hydrosleigh.analysis.energies import CRITICAL_RTOL
from hydrosleigh.analysis.exact import exact_solution
from hydrosleigh.analysis.planar import classify
from hydrosleigh.model.sleigh import Sleigh

__all__ = [
    "KINDS",
    "MOTIONS",
    "CentreDistances",
    "ClosedFormMotion",
    "ContactPoints",
    "Invariants",
    "LimitRadii",
    "Monodromies",
    "centre_distances",
    "contact_points",
    "invariants",
    "limit_radii",
    "monodromies",
    "motion",
    "period_delta_theta",
    "region_numbers",
]

KINDS = ("rest", "equilibrium", "uniform", "harmonic", "periodic", "homoclinic", "heteroclinic")
"""``ExactSolution.kind`` by code (:attr:`Invariants.kind`)."""
REGIMES = ("subcritical", "critical", "supercritical")
"""``Regime`` values by code (:attr:`Invariants.regime`)."""
MOTIONS = ("periodic", "unbounded", "annulus-periodic", "annulus-dense")
"""``PlanarMotion`` values by code (:attr:`Monodromies.motion`; ``-1``: no period)."""


@cache
def _kernels() -> tuple[ModuleType, ModuleType]:
    from hydrosleigh.analysis import _closed_kernels, _shift  # loads numba

    return _closed_kernels, _shift


class Invariants(NamedTuple):
    """Energy and classification of each state (:func:`invariants`)."""

    h: np.ndarray
    kind: np.ndarray
    """Codes of :data:`KINDS`."""
    regime: np.ndarray
    """Codes of :data:`REGIMES`."""


class ClosedFormMotion(NamedTuple):
    """``omega, v1`` and ``theta - theta0`` of state ``i`` at time ``j`` (:func:`motion`)."""

    omega: np.ndarray
    v1: np.ndarray
    turn: np.ndarray
    scalar: np.ndarray
    """Rows computed by :meth:`~hydrosleigh.analysis.ExactSolution.motion` instead."""


class Monodromies(NamedTuple):
    """The monodromy of each state (:func:`monodromies`); NaN, or code ``-1``, unless
    ``h < h0``."""

    period: np.ndarray
    delta_theta: np.ndarray
    delta_x: np.ndarray
    delta_y: np.ndarray
    motion: np.ndarray
    """Codes of :data:`MOTIONS` (Theorem 3.1); ``-1`` without a period, or where refused."""
    scalar: np.ndarray
    """Rows whose shift came from the scalar analysis
    (:attr:`~hydrosleigh.analysis.ExactSolution.period_shift`, as in
    :func:`~hydrosleigh.analysis.monodromy`)."""
    refused: np.ndarray
    """Rows of :attr:`scalar` the scalar analysis refused (:data:`REFUSALS`): ``Delta x,
    Delta y`` NaN and ``motion`` ``-1``, the other rows computed all the same."""


REFUSALS = (ValueError, ArithmeticError)
"""What the scalar analysis raises where it cannot compute a row: its quadrature budget
(:data:`~hydrosleigh.analysis.path.MAX_PANELS`; near ``Z = L1 = 0``, where the heading is a
quadrature, the work grows with the span), a guiding-centre series that does not converge. A
fallback row that raises one is NaN and marked ``refused``; it never fails the other rows."""
MONODROMY_ROWS = 1 << 16
"""Rows :func:`monodromies` takes at a time, so that its work arrays (the constants, 23 floats
a row, and about 25 more) stay below 32 MiB beyond the results (35 bytes a state) however many
states (measured with tracemalloc: 22 MiB at every size)."""


def _scalar_rows(rows: np.ndarray, value, fill):
    """``value(i)`` for the fallback rows ``i``, ``fill`` where the scalar analysis refuses
    (:data:`REFUSALS`), and which it refused."""
    values, refused = [], np.zeros(rows.size, bool)
    for k, i in enumerate(rows):
        try:
            values.append(value(i))
        except REFUSALS:
            values.append(fill)
            refused[k] = True
    return values, refused


def _as_params(params, n: int) -> np.ndarray:
    """``params`` as a C-contiguous ``(1, 6)`` or ``(n, 6)`` float array, checked."""
    if isinstance(params, Sleigh):
        return np.array([params.reduced_args], dtype=float)
    p = np.asarray(params)
    if p.dtype.kind not in "fiu" or p.ndim != 2 or p.shape[1] != 6 or p.shape[0] not in (1, n):
        raise TypeError(
            "params must be a Sleigh or an (n, 6) real array of (J, M, L1, L2, Z, rho_alpha), "
            f"n = {n} states; got {type(params).__name__} of shape {np.shape(params)}"
        )
    p = np.ascontiguousarray(p, dtype=float)
    J, M, L2 = p[:, 0], p[:, 1], p[:, 3]
    L1, Z = p[:, 2], p[:, 4]
    with np.errstate(over="ignore", invalid="ignore"):
        D, E = J * M - L2 * L2, J * Z * Z + 2.0 * Z * L1 * L2 + M * L1 * L1
        bad = ~np.isfinite(p).all(axis=1) | ~(J > 0) | ~(M > 0) | ~(D > 0)
        bad |= ~np.isfinite(D) | ~np.isfinite(E)
    if bad.any():
        row = int(np.flatnonzero(bad)[0])
        raise ValueError(
            f"params row {row} = {p[row].tolist()} must be finite with J > 0, M > 0 and "
            "J M - L2^2 > 0 (a positive definite reduced inertia), D and E finite"
        )
    return p


def _as_states(omega, v1) -> tuple[np.ndarray, np.ndarray]:
    arrays = []
    for name, value in (("omega", omega), ("v1", v1)):
        a = np.asarray(value)
        if a.dtype.kind not in "fiu" or a.ndim != 1:
            raise TypeError(f"{name} must be a 1-D real array, got {a.dtype} of shape {a.shape}")
        a = np.ascontiguousarray(a, dtype=float)
        if not np.isfinite(a).all():
            raise ValueError(f"{name} must be finite: index {int(np.argmin(np.isfinite(a)))}")
        arrays.append(a)
    if arrays[0].shape != arrays[1].shape:
        sizes = f"{arrays[0].size} and {arrays[1].size}"
        raise ValueError(f"omega and v1 must have one length, got {sizes}")
    return arrays[0], arrays[1]


def _as_times(t, n: int) -> np.ndarray:
    """``t`` as a C-contiguous ``(1, m)`` or ``(n, m)`` float array of finite times."""
    times = np.asarray(t)
    if times.dtype.kind not in "fiu" or times.ndim not in (1, 2):
        raise TypeError(f"t must be a 1-D or 2-D real array, got {times.dtype} {times.shape}")
    times = np.ascontiguousarray(np.atleast_2d(times), dtype=float)
    if times.shape[0] not in (1, n):
        raise ValueError(f"t must have one row per state ({n}), got {times.shape}")
    if not np.isfinite(times).all():
        raise ValueError("t must be finite")
    return times


def _sleigh(p: np.ndarray, row: int) -> Sleigh:
    J, M, L1, L2, Z, a = p[row if p.shape[0] > 1 else 0]
    return Sleigh(J=J, M=M, L1=L1, L2=L2, Z=Z, rho=1.0, alpha=a)


def _classified(params, omega, v1, first: int = 0):
    """Checked input and the invariants of every row (``first``: the index of row 0 in the
    caller's arrays, for the message)."""
    kernels, _ = _kernels()
    omega, v1 = _as_states(omega, v1)
    p = _as_params(params, omega.size)
    n = omega.size
    h, gap, s0 = np.empty(n), np.empty(n), np.empty(n)
    kind, regime = np.empty(n, np.int64), np.empty(n, np.int64)
    kernels.invariants_many(p, omega, v1, h, gap, s0, kind, regime)
    if not np.isfinite(gap).all():  # 2h E/D overflows, and the closed forms with it
        i = first + int(np.argmin(np.isfinite(gap)))
        raise ValueError(f"omega and v1 at index {i} are too large: the energy overflows")
    return p, omega, v1, (h, gap, s0, kind, regime)


def invariants(params, omega, v1) -> Invariants:
    """Energy, kind of closed form and regime of each state (as :func:`exact_solution`)."""
    _, _, _, (h, _, _, kind, regime) = _classified(params, omega, v1)
    return Invariants(h, kind.astype(np.int8), regime.astype(np.int8))


def _constants(p, omega, v1, inv) -> np.ndarray:
    kernels, _ = _kernels()
    h, gap, s0, kind, _ = inv
    table = np.empty((omega.size, kernels.COLUMNS))
    with ONE_AT_A_TIME:  # the kernel runs on numba's threads
        kernels.constants(p, omega, v1, kind, gap, s0, h, table)
    return table


def _motion_out(out, shape: tuple[int, int], inputs) -> tuple[np.ndarray, ...]:
    """The arrays of ``out`` (:func:`motion`), checked: ``omega, v1, turn`` writeable
    C-contiguous float64 of ``shape``, ``scalar`` writeable bool of ``shape[0]``, no two of
    them, nor an input, sharing memory."""
    if not isinstance(out, tuple) or len(out) != 4:
        raise TypeError(
            "out must be a ClosedFormMotion (a tuple of the arrays omega, v1, turn, scalar), "
            f"got {type(out).__name__}"
        )
    for name, a, dtype, want in zip(ClosedFormMotion._fields, out, (float,) * 3 + (bool,),
                                    (shape,) * 3 + (shape[:1],), strict=True):  # fmt: skip
        if not isinstance(a, np.ndarray) or a.dtype != dtype:
            got = a.dtype if isinstance(a, np.ndarray) else type(a).__name__
            raise TypeError(f"out.{name} must be a numpy array of {np.dtype(dtype)}, got {got}")
        if a.shape != want or not a.flags.c_contiguous or not a.flags.writeable:
            raise ValueError(
                f"out.{name} must be writeable and C-contiguous, of shape {want}; got shape "
                f"{a.shape}, C-contiguous {a.flags.c_contiguous}, writeable {a.flags.writeable}"
            )
    for i, a in enumerate(out):
        if any(np.may_share_memory(a, b) for b in (*out[:i], *inputs)):
            name = ClosedFormMotion._fields[i]
            raise ValueError(f"out.{name} must not share memory with the inputs or out's arrays")
    return out


def motion(params, omega, v1, t, out: ClosedFormMotion | None = None) -> ClosedFormMotion:
    """``omega, v1, theta - theta0`` of every state at the times ``t`` (the exact solution).

    ``t`` is 1-D (the same times for every state) or ``(n, m)`` (times per state), measured
    from the initial instant; the results have shape ``(n, m)``. ``out``, a
    :class:`ClosedFormMotion` of preallocated arrays (float64 ``(n, m)``, C-contiguous, and
    bool ``(n,)``), receives the results and is returned: for a stream of calls, it spares
    the allocation and the first touch of fresh memory.
    """
    kernels, _ = _kernels()
    p, omega, v1, inv = _classified(params, omega, v1)
    times = _as_times(t, omega.size)
    kind = inv[3]
    shape = (omega.size, times.shape[1])
    if out is None:
        w, v, turn, scalar = np.empty(shape), np.empty(shape), np.empty(shape), None
    else:
        w, v, turn, scalar = _motion_out(out, shape, (omega, v1, times, p))
    bad = np.empty(omega.size, int)
    kernels.motion(kind, _constants(p, omega, v1, inv), times, w, v, turn, bad)
    scalar = np.greater(bad, 0, out=scalar)
    for i in np.flatnonzero(scalar):
        m = exact_solution(_sleigh(p, i), (omega[i], v1[i], 0.0, 0.0, 0.0))
        m = m.motion(times[0 if times.shape[0] == 1 else i])
        w[i], v[i], turn[i] = m.omega, m.v1, m.turn
    return ClosedFormMotion(w, v, turn, scalar)


def period_delta_theta(params, omega, v1) -> tuple[np.ndarray, np.ndarray]:
    """Period (E:Period) and ``Delta theta`` (E:Deltaphi) of every state; NaN unless
    ``h < h0`` (and NaN on the line of equilibria, whose states do not move)."""
    kernels, _ = _kernels()
    omega, v1 = _as_states(omega, v1)
    p = _as_params(params, omega.size)
    period, turn = np.empty(omega.size), np.empty(omega.size)
    kernels.period_turn(p, omega, v1, period, turn)
    return period, turn


def monodromies(params, omega, v1) -> Monodromies:
    """Period, ``Delta theta``, ``Delta x, Delta y`` and the planar motion of every state,
    as :func:`~hydrosleigh.analysis.monodromy` (without the annulus), in blocks of
    :data:`MONODROMY_ROWS` states (bounded work memory)."""
    omega, v1 = _as_states(omega, v1)
    p = _as_params(params, omega.size)
    n = omega.size
    out = Monodromies(*(np.empty(n) for _ in range(4)), np.empty(n, np.int8),
                      np.empty(n, bool), np.empty(n, bool))  # fmt: skip
    for lo in range(0, n, MONODROMY_ROWS):
        rows = slice(lo, min(lo + MONODROMY_ROWS, n))
        block = _monodromies(p[rows] if p.shape[0] > 1 else p, omega[rows], v1[rows], lo)
        for whole, part in zip(out, block, strict=True):
            whole[rows] = part
    return out


def _monodromies(p, omega, v1, first: int) -> Monodromies:
    """:func:`monodromies` of one block, whose row 0 is state ``first``."""
    kernels, shift = _kernels()
    p, omega, v1, inv = _classified(p, omega, v1, first)
    n = omega.size
    period, turn = period_delta_theta(p, omega, v1)
    dx, dy, done = np.empty(n), np.empty(n), np.empty(n, np.int64)
    table = _constants(p, omega, v1, inv)
    with ONE_AT_A_TIME:  # the kernel runs on numba's threads
        shift.shift(inv[3], table, dx, dy, done, *shift.rules())
    kind = inv[3]
    dz = np.where(kind == kernels.REST, 0.0, dx + 1j * dy)
    scalar = np.isfinite(period) & (done != shift.DONE) & (kind != kernels.REST)
    rows = np.flatnonzero(scalar)

    def shift_of(i):  # monodromy's Delta z, without its annulus
        return exact_solution(_sleigh(p, i), (omega[i], v1[i], 0.0, 0.0, 0.0)).period_shift

    nan = complex(np.nan, np.nan)
    dz[rows], refused = _scalar_rows(rows, shift_of, nan)
    dz[~np.isfinite(period)] = nan
    h, M = inv[0], p[:, 1]
    scale = period * np.maximum(np.maximum(abs(omega), abs(v1)), np.sqrt(2.0 * h / M))
    motion = _planar_motion(period, turn, dz, scale)
    motion[rows[refused]] = -1
    mask = np.zeros(n, bool)
    mask[rows[refused]] = True
    return Monodromies(period, turn, dz.real, dz.imag, motion, scalar, mask)


def _planar_motion(period, turn, dz, scale) -> np.ndarray:
    """Codes of :data:`MOTIONS` (Theorem 3.1): compiled, and by
    :func:`~hydrosleigh.analysis.planar.classify` where floating point could decide otherwise
    (:mod:`~hydrosleigh.analysis._rotation`)."""
    from hydrosleigh.analysis import _rotation

    codes = np.empty(period.size, np.int8)
    _rotation.planar_motion(period, turn, dz.real.copy(), dz.imag.copy(), scale, codes)
    wrapped = np.remainder(turn + np.pi, 2.0 * np.pi) - np.pi  # turn + pi would drop turn < eps
    residue = np.where(abs(turn) < np.pi, turn, wrapped)
    for i in np.flatnonzero(codes == _rotation.UNDECIDED):
        codes[i] = MOTIONS.index(classify(turn[i], residue[i], dz[i], scale[i])[0].value)
    return codes


class ContactPoints(NamedTuple):
    """``x, y`` of the contact point of state ``i`` at time ``j`` (:func:`contact_points`),
    from the initial pose ``theta = x = y = 0``."""

    x: np.ndarray
    y: np.ndarray
    scalar: np.ndarray
    """Rows computed by :meth:`~hydrosleigh.analysis.ExactSolution.contact_point` instead."""


def contact_points(params, omega, v1, t) -> ContactPoints:
    """The contact point ``(x, y)`` of every state at the times ``t`` (:func:`motion`'s ``t``,
    here sorted and ``>= 0``), from ``theta = x = y = 0``: the integral of
    ``v1 exp(i theta)`` along the exact solution (E:Reconstruction) by Chebyshev panels
    (:mod:`~hydrosleigh.analysis._contact`)."""
    from hydrosleigh.analysis import _contact  # loads numba

    p, omega, v1, inv = _classified(params, omega, v1)
    times = _as_times(t, omega.size)
    if (times < 0).any() or (np.diff(times, axis=1) < 0).any():
        raise ValueError("t must be sorted (non-decreasing along each row) and >= 0")
    shape = (omega.size, times.shape[1])
    x, y, status = np.empty(shape), np.empty(shape), np.empty(omega.size, np.int64)
    table, sign = _constants(p, omega, v1, inv), np.ones(omega.size)
    _contact.contact_points(inv[3], table, times, x, y, status, sign)
    scalar = status != _contact.DONE
    for i in np.flatnonzero(scalar):
        sol = exact_solution(_sleigh(p, i), (omega[i], v1[i], 0.0, 0.0, 0.0))
        x[i], y[i] = sol.contact_point(times[0 if times.shape[0] == 1 else i])
    return ContactPoints(x, y, scalar)


class LimitRadii(NamedTuple):
    """Signed radii ``v1 / omega`` of the limit circles (:func:`limit_radii`)."""

    r_plus: np.ndarray
    """As ``t -> +inf``; NaN for ``h < h0``, ``+-inf`` for a straight line."""
    r_minus: np.ndarray
    """As ``t -> -inf``."""
    scalar: np.ndarray
    """Rows computed by :func:`~hydrosleigh.analysis.region` instead."""


def _radius(omega: np.ndarray, v1: np.ndarray) -> np.ndarray:
    """``v1 / omega``, ``+-inf`` where ``omega = 0`` (0 at rest), as ``Equilibrium.radius``."""
    with np.errstate(divide="ignore", invalid="ignore"):
        r = v1 / omega
    return np.where(omega == 0.0, np.where(v1 == 0.0, 0.0, np.copysign(np.inf, v1)), r)


def _settled(p, omega, v1, table, rows):
    """Times ``(t+, t-)`` where the heteroclinic closed form of ``rows`` has settled
    (``Y = +-20``: ``tanh Y`` is 1 to rounding; ``t = 0`` if already beyond), and the motion
    there."""
    kernels, _ = _kernels()
    y0, mu = table[rows, kernels.Y0], table[rows, kernels.MU]
    ends = np.column_stack([np.maximum((20.0 - y0) / mu, 0.0), np.minimum((-20.0 - y0) / mu, 0.0)])
    return ends, motion(p[rows] if p.shape[0] > 1 else p, omega[rows], v1[rows], ends)


def _limit_radii(p, omega, v1, inv, table):
    """:func:`limit_radii` of checked input, with the rows taken from the closed form, their
    times and their motion there (:func:`_settled`)."""
    from hydrosleigh.analysis.regions import region

    kernels, _ = _kernels()
    h, kind = inv[0], inv[3]
    n = omega.size
    r_plus, r_minus = np.full(n, np.nan), np.full(n, np.nan)
    still = np.isin(kind, [kernels.EQUILIBRIUM, kernels.UNIFORM])
    r_still = _radius(omega[still], v1[still])  # region: +inf for a straight line on ell
    r_plus[still] = r_minus[still] = np.abs(r_still, where=np.isinf(r_still), out=r_still)
    M, J, L1, Z, a = (np.broadcast_to(p[:, k], (n,)) for k in (1, 0, 2, 4, 5))
    with np.errstate(divide="ignore", invalid="ignore"):
        levels = (0.5 * a * a * M / (Z * Z), 0.5 * a * a * J / (L1 * L1))  # h1, h2
    near = np.zeros(n, bool)
    for level in levels:
        near |= np.isfinite(level) & (np.abs(h - level) <= CRITICAL_RTOL * level)
    het = np.flatnonzero((kind == kernels.HETEROCLINIC) & ~near)
    ends, state = _settled(p, omega, v1, table, het)
    r_plus[het] = _radius(state.omega[:, 0], state.v1[:, 0])
    r_minus[het] = _radius(state.omega[:, 1], state.v1[:, 1])
    scalar = (kind == kernels.HOMOCLINIC) | ((kind == kernels.HETEROCLINIC) & near)
    for i in np.flatnonzero(scalar):
        reg = region(_sleigh(p, i), (omega[i], v1[i]))
        r_plus[i], r_minus[i] = reg.r_plus, reg.r_minus
    return LimitRadii(r_plus, r_minus, scalar), het, ends, state


def limit_radii(params, omega, v1) -> LimitRadii:
    """The radii of the circles the sleigh tends to as ``t -> +-inf`` (``h >= h0``), as
    :func:`~hydrosleigh.analysis.region` gives them: the limits of the heteroclinic closed
    form where it has settled (``Y = +-20``, ``tanh Y`` is 1 to rounding); a state on ``ell``
    has its own radius. The double equilibrium of ``h = h0`` and the levels within rounding
    of ``h1``, ``h2`` (where one limit lies on an axis exactly) go to :func:`region`."""
    p, omega, v1, inv = _classified(params, omega, v1)
    return _limit_radii(p, omega, v1, inv, _constants(p, omega, v1, inv))[0]


class CentreDistances(NamedTuple):
    """Distance between the centres of the two limit circles (:func:`centre_distances`)."""

    distance: np.ndarray
    """NaN for ``h < h0``, where a limit is a straight line (on ``ell`` too) and where
    refused; 0 on ``ell`` (one circle)."""
    scalar: np.ndarray
    """Rows computed by :func:`~hydrosleigh.analysis.limit_circles` instead."""
    refused: np.ndarray
    """Rows of :attr:`scalar` that ``limit_circles`` refused (:data:`REFUSALS`), NaN: e.g.
    its work budget, where the heading is a quadrature (``Z, L1`` near 0)."""


def centre_distances(params, omega, v1) -> CentreDistances:
    """The distance between the centres of the limit circles of every state (section 4), as
    :func:`~hydrosleigh.analysis.limit_circles` gives it: the osculating centres
    ``z + i (v1 / omega) exp(i theta)`` where the heteroclinic closed form has settled
    (``Y = +-20``, ``tanh Y = 1`` to rounding), ``z`` from :func:`contact_points` forwards
    and backwards. Rows :func:`limit_radii` leaves to ``region``, and rows whose contact
    point the compiled panels give up, go to ``limit_circles``; a row it refuses is NaN and
    marked ``refused``."""
    from hydrosleigh.analysis import _contact  # loads numba
    from hydrosleigh.analysis.planar import limit_circles

    kernels, _ = _kernels()
    p, omega, v1, inv = _classified(params, omega, v1)
    kind, n = inv[3], omega.size
    distance = np.full(n, np.nan)
    still = np.isin(kind, [kernels.EQUILIBRIUM, kernels.UNIFORM])
    distance[still & ~((omega == 0.0) & (v1 != 0.0))] = 0.0  # a circle; a line has no centre
    table = _constants(p, omega, v1, inv)
    radii, het, ends, state = _limit_radii(p, omega, v1, inv, table)
    curved = np.isfinite(radii.r_plus) & np.isfinite(radii.r_minus)
    keep = curved[het]  # the closed form's rows whose limits are circles
    rows, ends = het[keep], ends[keep]
    done = np.zeros(n, bool)
    if rows.size:
        table = table[rows]
        w, v, turn = state.omega[keep], state.v1[keep], state.turn[keep]
        centres = 1j * (v / w) * np.exp(1j * turn)
        ok = np.ones(rows.size, bool)
        for k, sign in ((0, 1.0), (1, -1.0)):
            x, y = np.zeros((rows.size, 1)), np.zeros((rows.size, 1))  # 0 where given up
            status = np.empty(rows.size, np.int64)
            times = np.ascontiguousarray(sign * ends[:, k : k + 1])
            _contact.contact_points(
                kind[rows], table, times, x, y, status, np.full(rows.size, sign)
            )
            centres[:, k] += x[:, 0]
            centres[:, k].imag += y[:, 0]
            ok &= status == _contact.DONE
        distance[rows[ok]] = np.abs(centres[ok, 0] - centres[ok, 1])
        done[rows[ok]] = True
    scalar = (
        np.isin(kind, [kernels.HOMOCLINIC, kernels.HETEROCLINIC]) & ~done & (curved | radii.scalar)
    )
    rows = np.flatnonzero(scalar)

    def distance_of(i):
        found = limit_circles(_sleigh(p, i), (omega[i], v1[i])).distance
        return np.nan if found is None else found

    distance[rows], refused = _scalar_rows(rows, distance_of, np.nan)
    mask = np.zeros(n, bool)
    mask[rows[refused]] = True
    return CentreDistances(distance, scalar, mask)


def region_numbers(params, omega, v1) -> np.ndarray:
    """:func:`~hydrosleigh.analysis.region_labels` of every state with its own parameter set:
    1 .. 7 for the regions I .. VII (section 3.1), 0 on a separatrix or on ``ell``. The states
    of one parameter set are labelled together (numpy), one call per distinct set."""
    from hydrosleigh.analysis.regions import region_labels

    omega, v1 = _as_states(omega, v1)
    p = _as_params(params, omega.size)
    labels = np.zeros(omega.size, np.int8)
    sets, index = np.unique(p, axis=0, return_inverse=True)
    order = np.argsort(index.ravel(), kind="stable")
    bounds = np.searchsorted(index.ravel()[order], np.arange(sets.shape[0] + 1))
    for k in range(sets.shape[0]):
        rows = order[bounds[k] : bounds[k + 1]] if p.shape[0] > 1 else slice(None)
        labels[rows] = region_labels(_sleigh(sets, k), omega[rows], v1[rows])
    return labels
