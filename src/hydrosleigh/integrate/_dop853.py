"""Compiled DOP853 for ensembles: numba kernels with scipy's step control, step for step.

The integrator is :class:`scipy.integrate.DOP853` written again on plain arrays: the same
Butcher tableau (taken from scipy itself), the combined 5th/3rd-order error norm, the initial
step of ``select_initial_step``, the factor rules (``SAFETY``, ``MIN_FACTOR``,
``MAX_FACTOR``, exponent ``-1/8``), the clipped last step and the 7th-degree dense output on
the steps that hold requested times. On the same problem it takes the same steps as
``solve_ivp(method="DOP853")`` and makes the same number of right-hand-side evaluations.

The system is told by the parameter tuple ``p`` of plain floats:

* 6 floats ``(J, M, L1, L2, Z, rho_alpha)``: the reduced system
  (E:Working_Hydro_Sleigh_Equations) with the reconstruction, state ``(omega, v1, theta, x, y)``.
* 22 floats ``(Iinv (9, row-major), I (9), rho, kappa, alpha, beta)``: the constrained system
  (E:Constrained_2D_circulation) on the impulses with the reconstruction, state
  ``(k, p1, p2, theta, x, y)``.
* 11 floats ``(J, M, L1, L2, Z, rho_alpha, c_omega, c_v, c_omega2, c_v2, c_rotor)``: the
  actuated reduced system (:func:`hydrosleigh.dynamics.actuation.actuated_rhs`, a periodic
  rotor law of time) with the actuator's work, the dissipated energy, ``int v1 dt`` and the
  variational equations of ``(omega, v1)``, state ``(omega, v1, theta, x, y, W, Q, int v1,
  Phi (4, row-major))``. Each trajectory has its own law: the row ``q`` of
  :data:`LAW_PARAMETERS` floats (:data:`LAW_CODES`).

The passive systems have no law (``q`` of length 0).

Every kernel is compiled once per system, so its loops have fixed lengths.

This module imports numba: :func:`hydrosleigh.integrate.ensemble` loads it on first use.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from llvmlite import binding, ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic, overload
from scipy.integrate._ivp import dop853_coefficients as _coef

REDUCED_PARAMETERS, CONSTRAINED_PARAMETERS, ACTUATED_PARAMETERS = 6, 22, 11
"""Lengths of the parameter tuples ``p`` of the systems."""
ACTUATED_SIZE = 12
"""Size of the actuated system's state (and rows)."""
LAW_CODES = {"none": 0, "sine": 1, "square": 2}
LAW_PARAMETERS = ("law", "rotor_inertia", "thrust", "amplitude", "omega", "skew", "sharpness")
"""A trajectory's law ``q``: the code, ``J_r``, ``F``, the amplitude (``a / tanh k`` for the
square law), ``2 pi f``, the sine's skew and the square's sharpness ``k``."""
SUCCESS, STEP_UNDERFLOW, NON_FINITE, STEP_LIMIT = 0, 1, 2, 3
"""Status codes of one trajectory."""

_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0  # scipy.integrate._ivp.rk
_ORDER = 7  # DOP853.error_estimator_order
_EXPONENT = -1.0 / (_ORDER + 1)
_STAGES = _coef.N_STAGES  # 12; K holds them, f_new, and the 3 extra stages of the interpolant
_EXTENDED = _coef.N_STAGES_EXTENDED


def _sparse_rows(matrix: np.ndarray):
    """Row pointers, column indices and values of the nonzero entries, row by row in order.

    Skipping the exact zeros of the tableau leaves every sum in scipy's order of terms.
    """
    rows = [np.flatnonzero(r) for r in matrix]
    ptr = np.cumsum([0] + [len(r) for r in rows]).astype(np.int64)
    idx = np.concatenate(rows).astype(np.int64)
    return ptr, idx, np.concatenate([r[i] for r, i in zip(matrix, rows, strict=True)])


_A_PTR, _A_IDX, _A_VAL = _sparse_rows(_coef.A)
_C = _coef.C.copy()  # the stages' times t + C h (scipy's C, then C_EXTRA)
_B_IDX = np.flatnonzero(_coef.B).astype(np.int64)
_B_VAL = _coef.B[_B_IDX].copy()
_E_IDX = np.flatnonzero(_coef.E5 != 0.0).astype(np.int64)  # E3 has the same nonzero pattern
_E5_VAL = _coef.E5[_E_IDX].copy()
_E3_VAL = _coef.E3[_E_IDX].copy()
_D = _coef.D.copy()
assert np.array_equal(_E_IDX, np.flatnonzero(_coef.E3))

_OPTIONS = {"cache": True, "nogil": True, "error_model": "numpy"}  # IEEE division, as numpy
_jit = numba.njit(**_OPTIONS)

_inline = numba.njit(**_OPTIONS, inline="always")


@intrinsic
def _sincos(typingctx, x):
    """``(sin x, cos x)`` in one call of the C library's ``sincos`` where it has one.

    GNU libm's ``sincos`` gives the values of its ``sin`` and ``cos`` at about the cost of
    one; elsewhere this emits the two calls.
    """
    signature = types.UniTuple(types.float64, 2)(types.float64)

    def codegen(context, builder, sig, args):
        double = ir.DoubleType()
        if binding.address_of_symbol("sincos") is None:
            pair = [
                builder.call(builder.module.declare_intrinsic(f"llvm.{f}", [double]), args)
                for f in ("sin", "cos")
            ]
            return context.make_tuple(builder, sig.return_type, pair)
        fnty = ir.FunctionType(ir.VoidType(), [double, double.as_pointer(), double.as_pointer()])
        sincos = cgutils.get_or_insert_function(builder.module, fnty, "sincos")
        s, c = cgutils.alloca_once(builder, double), cgutils.alloca_once(builder, double)
        builder.call(sincos, [args[0], s, c])
        pair = [builder.load(s), builder.load(c)]
        return context.make_tuple(builder, sig.return_type, pair)

    return signature, codegen


def _reduced(p, q, t, y, out, r):
    """(E:Working_Hydro_Sleigh_Equations) with reconstruction, as ``dynamics.reduced_rhs``."""
    J, M, L1, L2, Z, rho_alpha = p
    omega, v1 = y[0], y[1]
    s = (L1 * omega + Z * v1 + rho_alpha) / (J * M - L2 * L2)
    out[r, 0] = s * (L2 * omega - M * v1)
    out[r, 1] = s * (J * omega - L2 * v1)
    out[r, 2] = omega
    sin, cos = _sincos(y[2])
    out[r, 3] = v1 * cos
    out[r, 4] = v1 * sin


def _constrained(p, q, t, y, out, r):
    """(E:Constrained_2D_circulation) on the impulses, as ``dynamics.constrained_rhs``."""
    rho, kappa, alpha, beta = p[18], p[19], p[20], p[21]
    k, p1, p2 = y[0], y[1], y[2]
    omega = p[0] * k + p[1] * p1 + p[2] * p2
    v1 = p[3] * k + p[4] * p1 + p[5] * p2
    v2 = p[6] * k + p[7] * p1 + p[8] * p2
    f0 = v2 * p1 - v1 * p2 - rho * (alpha * v1 + beta * v2)
    f1 = omega * p2 - kappa * rho * v2 + rho * alpha * omega
    f2 = -omega * p1 + kappa * rho * v1 + rho * beta * omega
    f2 -= (p[6] * f0 + p[7] * f1 + p[8] * f2) / p[8]  # the fin's multiplier keeps v2 = 0
    s, c = _sincos(y[3])
    out[r, 0] = f0
    out[r, 1] = f1
    out[r, 2] = f2
    out[r, 3] = omega
    out[r, 4] = v1 * c - v2 * s
    out[r, 5] = v1 * s + v2 * c


@_jit
def _rotor(q, t):
    """``(phi', phi'')`` of the law ``q`` at ``t``, as ``Actuation.time_law``."""
    a, w = q[3], q[4]
    if q[0] == 0.0:
        return 0.0, 0.0
    sin, cos = _sincos(w * t)
    if q[0] == 2.0:  # square: a / tanh(k) tanh(k sin)
        k = q[6]
        u = k * sin
        sech2 = 1.0 / math.cosh(u) ** 2
        return a * k * w * cos * sech2, a * k * w * w * sech2 * (-sin - 2.0 * k * cos * cos
                                                                  * math.tanh(u))  # fmt: skip
    k = q[5]
    if k == 0.0:
        return a * w * cos, -a * w * w * sin
    return (a * w * (cos - 4.0 * k * sin * cos),
            -a * w * w * (sin + 4.0 * k * (1.0 - 2.0 * sin * sin)))  # fmt: skip


def _actuated(p, q, t, y, out, r):
    """``actuated_rhs`` for a periodic law of time, the work, ``int v1`` and ``Phi' = A Phi``
    (``A``: ``actuated_jacobian``)."""
    J, M, L1, L2, Z, rho_alpha, c_omega, c_v, c_omega2, c_v2, c_rotor = p
    jr, thrust = q[1], q[2]
    omega, v1 = y[0], y[1]
    rate, acc = _rotor(q, t)
    s = L1 * omega + Z * v1 + rho_alpha
    c1 = c_omega + c_omega2 * abs(omega)
    c2 = c_v + c_v2 * abs(v1)
    torque, force = -c1 * omega, -c2 * v1
    r1 = torque - jr * acc - v1 * s
    r2 = force + thrust + omega * s
    D = J * M - L2 * L2
    d_omega = (M * r1 + L2 * r2) / D
    d_v1 = (L2 * r1 + J * r2) / D
    out[r, 0] = d_omega
    out[r, 1] = d_v1
    out[r, 2] = omega
    sin, cos = _sincos(y[2])
    out[r, 3] = v1 * cos
    out[r, 4] = v1 * sin
    out[r, 5] = (jr * (d_omega + acc) + c_rotor * rate) * rate + thrust * v1
    out[r, 6] = c_rotor * rate * rate - (torque * omega + force * v1)
    out[r, 7] = v1
    a10, a11 = -v1 * L1 - (c1 + c_omega2 * abs(omega)), -s - v1 * Z
    a20, a21 = s + omega * L1, omega * Z - (c2 + c_v2 * abs(v1))
    m00, m01 = (M * a10 + L2 * a20) / D, (M * a11 + L2 * a21) / D
    m10, m11 = (L2 * a10 + J * a20) / D, (L2 * a11 + J * a21) / D
    for j in range(2):
        out[r, 8 + j] = m00 * y[8 + j] + m01 * y[10 + j]
        out[r, 10 + j] = m10 * y[8 + j] + m11 * y[10 + j]


def _reduced_from_rows(p, row, y):
    y[:] = row


def _actuated_from_rows(p, row, y):
    """The row, no work yet, ``Phi = I``."""
    y[:5] = row[:5]
    y[5:] = 0.0
    y[8] = y[11] = 1.0


def _constrained_from_rows(p, row, y):
    """Impulses ``I (omega, v1, 0)`` and the pose."""
    for i in range(3):
        y[i] = p[9 + 3 * i] * row[0] + p[10 + 3 * i] * row[1] + p[11 + 3 * i] * 0.0
    y[3:] = row[2:]


def _reduced_to_rows(p, y, row):
    row[:] = y


def _constrained_to_rows(p, y, row):
    """Velocities ``(Iinv mu)_{0,1}`` and the pose."""
    row[0] = p[0] * y[0] + p[1] * y[1] + p[2] * y[2]
    row[1] = p[3] * y[0] + p[4] * y[1] + p[5] * y[2]
    row[2:] = y[3:]


# The length of the parameter tuple picks the system at compile time (numba's ``overload``),
# so each system gets its own machine code with loops of fixed length.
_KERNELS = {  # parameter count: (state size, vector field, rows -> state, state -> rows)
    REDUCED_PARAMETERS: (5, _reduced, _reduced_from_rows, _reduced_to_rows),
    CONSTRAINED_PARAMETERS: (6, _constrained, _constrained_from_rows, _constrained_to_rows),
    ACTUATED_PARAMETERS: (ACTUATED_SIZE, _actuated, _actuated_from_rows, _reduced_to_rows),
}


def _kernel(p, which: int):
    """Entry ``which`` of the system whose parameter tuple has the numba type ``p``."""
    if isinstance(p, types.UniTuple) and p.count in _KERNELS:
        return _KERNELS[p.count][which]
    return None


def _size(p):
    """Size of the solver's state for the parameters ``p``."""


def _rhs(p, q, t, y, out, r):
    """The vector field at ``(t, y)`` (law ``q``), written to ``out[r]``."""


def _from_rows(p, row, y):
    """Solver state ``y`` from a row ``(omega, v1, theta, x, y)``."""


def _to_rows(p, y, row):
    """A row ``(omega, v1, theta, x, y)`` from the solver state ``y``."""


@overload(_size, inline="always", jit_options=_OPTIONS)
def _size_of(p):
    n = _kernel(p, 0)
    return None if n is None else (lambda p: n)


@overload(_rhs, inline="always", jit_options=_OPTIONS)
def _rhs_of(p, q, t, y, out, r):
    return _kernel(p, 1)


@overload(_from_rows, inline="always", jit_options=_OPTIONS)
def _from_rows_of(p, row, y):
    return _kernel(p, 2)


@overload(_to_rows, inline="always", jit_options=_OPTIONS)
def _to_rows_of(p, y, row):
    return _kernel(p, 3)


@_jit
def _rms(x, scale):
    """``scipy.integrate._ivp.common.norm(x / scale)``."""
    total = 0.0
    for j in range(x.size):
        q = x[j] / scale[j]
        total += q * q
    return math.sqrt(total) / x.size**0.5


@_jit
def _all_finite(x):
    for v in x:
        if not math.isfinite(v):
            return False
    return True


@_inline
def _stage(p, q, t, K, s, y, h, tmp):
    """``K[s] = f(t + C[s] h, y + h sum_j A[s, j] K[j])``, the sum over the tableau's nonzeros
    in order."""
    n = y.size
    tmp[:] = 0.0
    for m in range(_A_PTR[s], _A_PTR[s + 1]):
        k, a = _A_IDX[m], _A_VAL[m]
        for j in range(n):
            tmp[j] += K[k, j] * a
    for j in range(n):
        tmp[j] = y[j] + tmp[j] * h
    _rhs(p, q, t + _C[s] * h, tmp, K, s)


@_jit
def _initial_step(p, q, t_bound, y0, K, rtol, atol, tmp):
    """``scipy.integrate._ivp.common.select_initial_step`` (forward, ``max_step = inf``).

    ``K[0]`` holds ``f(y0)``; ``K[1]`` is overwritten.
    """
    n = y0.size
    scale = np.empty(n)
    for j in range(n):
        scale[j] = atol + abs(y0[j]) * rtol
    f0 = K[0]
    d0 = _rms(y0, scale)
    d1 = _rms(f0, scale)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    if t_bound < h0:  # min(h0, interval_length), Python's min with NaN
        h0 = t_bound
    for j in range(n):
        tmp[j] = y0[j] + h0 * 1.0 * f0[j]
    _rhs(p, q, h0 * 1.0, tmp, K, 1)
    for j in range(n):
        tmp[j] = K[1, j] - f0[j]
    d2 = _rms(tmp, scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        biggest = d2 if d2 > d1 else d1  # Python's max(d1, d2)
        h1 = (0.01 / biggest) ** (1.0 / (_ORDER + 1))
    h = 100.0 * h0
    if h1 < h:
        h = h1
    if t_bound < h:
        h = t_bound
    return h


@_inline
def _error_norm(K, h, y, y_new, rtol, atol):
    """DOP853's error norm: the 5th-order estimate damped by the 3rd (``rk.DOP853``)."""
    n = y.size
    err5 = 0.0
    err3 = 0.0
    for j in range(n):
        scale = atol + max(abs(y[j]), abs(y_new[j])) * rtol
        e5 = 0.0
        e3 = 0.0
        for q in range(_E_IDX.size):
            e5 += K[_E_IDX[q], j] * _E5_VAL[q]
            e3 += K[_E_IDX[q], j] * _E3_VAL[q]
        e5 /= scale
        e3 /= scale
        err5 += e5 * e5
        err3 += e3 * e3
    err5 = math.sqrt(err5) ** 2
    err3 = math.sqrt(err3) ** 2
    if err5 == 0.0 and err3 == 0.0:
        return 0.0
    return abs(h) * err5 / math.sqrt((err5 + 0.01 * err3) * n)


@_jit
def _dense(p, q, t_old, K, h, y_old, y, F, tmp):
    """The coefficients ``F`` of scipy's ``Dop853DenseOutput`` on the step just taken."""
    for s in range(_STAGES + 1, _EXTENDED):
        _stage(p, q, t_old, K, s, y_old, h, tmp)
    for j in range(y.size):
        delta = y[j] - y_old[j]
        F[0, j] = delta
        F[1, j] = h * K[0, j] - delta
        F[2, j] = 2.0 * delta - h * (K[_STAGES, j] + K[0, j])
        for r in range(_D.shape[0]):
            acc = 0.0
            for s in range(_EXTENDED):
                acc += _D[r, s] * K[s, j]
            F[3 + r, j] = h * acc


@_jit
def _interpolate(F, t_old, h, y_old, t, out):
    """Evaluate the dense output at ``t`` (Horner's scheme in ``x`` and ``1 - x``)."""
    x = (t - t_old) / h
    for j in range(y_old.size):
        acc = 0.0
        for i in range(F.shape[0]):
            acc += F[F.shape[0] - 1 - i, j]
            acc *= x if i % 2 == 0 else 1.0 - x
        out[j] = acc + y_old[j]


@_jit
def solve(p, q, row0, t_bound, rtol, atol, t_eval, max_steps, out):
    """Integrate one trajectory on ``[0, t_bound]``; rows at ``t_eval`` or at the end.

    ``p`` is the parameter tuple of one of the systems, ``q`` the trajectory's law. ``out``
    has shape ``(len(t_eval), w)``, or ``(1, w)`` when ``t_eval`` is empty (the final state),
    ``w`` 5 (12 for the actuated system). After
    ``max_steps`` accepted steps it gives up (scipy has no such limit: fast dynamics from
    huge states would run for ever).
    Returns ``(status, nfev, t)`` with ``t`` where it stopped.
    """
    n = _size(p)
    K = np.empty((_EXTENDED, n))  # K[0] = f(t, y) at the start of every step
    F = np.empty((_coef.INTERPOLATOR_POWER, n))
    y, y_new, tmp = np.empty(n), np.empty(n), np.empty(n)
    _from_rows(p, row0, y)
    _rhs(p, q, 0.0, y, K, 0)
    nfev = 1
    t = 0.0
    if not (_all_finite(y) and _all_finite(K[0])):
        return NON_FINITE, nfev, t
    h_abs = _initial_step(p, q, t_bound, y, K, rtol, atol, tmp)
    nfev += 1
    n_eval = t_eval.size
    next_eval = 0
    steps = 0
    while True:
        if steps == max_steps:
            return STEP_LIMIT, nfev, t
        steps += 1
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        if h_abs < min_step:
            h_abs = min_step
        rejected = False
        while True:
            if not h_abs >= min_step:  # also a NaN step
                return STEP_UNDERFLOW, nfev, t
            t_new = t + h_abs
            if t_new - t_bound > 0.0:
                t_new = t_bound
            h = t_new - t
            h_abs = abs(h)
            for s in range(1, _STAGES):
                _stage(p, q, t, K, s, y, h, tmp)
            for j in range(n):
                acc = 0.0
                for m in range(_B_IDX.size):
                    acc += K[_B_IDX[m], j] * _B_VAL[m]
                y_new[j] = y[j] + h * acc
            _rhs(p, q, t + h, y_new, K, _STAGES)
            nfev += _STAGES
            error_norm = _error_norm(K, h, y, y_new, rtol, atol)
            if error_norm < 1.0:
                factor = _MAX_FACTOR
                if error_norm != 0.0:
                    factor = min(_MAX_FACTOR, _SAFETY * error_norm**_EXPONENT)
                if rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                break
            factor = _SAFETY * error_norm**_EXPONENT
            h_abs *= factor if factor > _MIN_FACTOR else _MIN_FACTOR  # Python's max with NaN
            rejected = True
        if not (_all_finite(y_new) and _all_finite(K[_STAGES])):
            return NON_FINITE, nfev, t
        if next_eval < n_eval and t_eval[next_eval] <= t_new:
            _dense(p, q, t, K, h, y, y_new, F, tmp)
            nfev += _EXTENDED - _STAGES - 1
            while next_eval < n_eval and t_eval[next_eval] <= t_new:
                _interpolate(F, t, h, y, t_eval[next_eval], tmp)
                _to_rows(p, tmp, out[next_eval])
                next_eval += 1
        t = t_new
        y[:] = y_new
        K[0] = K[_STAGES]
        if t - t_bound >= 0.0:
            break
    if n_eval == 0:
        _to_rows(p, y, out[0])
    return SUCCESS, nfev, t


@numba.njit(**_OPTIONS, parallel=True)
def solve_many(p, laws, rows0, t_bound, rtol, atol, t_eval, max_steps, out, status, nfev,
               t_stop):  # fmt: skip
    """:func:`solve` for every row of ``rows0`` (law ``laws[i]``, interval ``[0, t_bound[i]]``)
    in parallel (``prange``)."""
    for i in numba.prange(rows0.shape[0]):
        status[i], nfev[i], t_stop[i] = solve(
            p, laws[i], rows0[i], t_bound[i], rtol, atol, t_eval, max_steps, out[i]
        )
