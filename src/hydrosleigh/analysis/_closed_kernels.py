"""Compiled closed forms for many states: invariants, constants and the motion at many times.

The formulas are those of :mod:`hydrosleigh.analysis.exact` (``docs/theory.md``), written in a
*canonical* angle: ``psi~ = psi`` for ``rho alpha > 0`` and ``psi~ = pi - psi`` for
``rho alpha < 0``, so that ``sqrt(D) psi~' = |a| + c cos psi~`` always, the fast passage is at
``psi~ = 0`` and below ``h0``

.. math:: \\tan(\\tilde\\psi / 2) = K \\tan X, \\quad X = X_0 + \\nu t, \\quad
          K = \\sqrt{(|a| + c) / (|a| - c)} \\ge 1,

with ``X`` measured from the passage. Then ``s = sign(a) (|a| + c) / den``,
``den = cos^2 X + K^2 sin^2 X = 1 + (K^2 - 1) sin^2 X`` and ``psi~/2 = X + g``,
``g = atan((K - 1) sin X cos X / (cos^2 X + K sin^2 X))``.

Every row has its own parameters ``(J, M, L1, L2, Z, rho alpha)`` (one sleigh is a row
repeated); the differences that cancel, ``s0 = L1 omega + Z v1 + rho alpha`` near ``ell`` and
``a^2 - c^2 = 2 E (h0 - h) / D`` near ``h0``, are computed in double-double arithmetic, as
accurate as the exact rational arithmetic of :func:`~hydrosleigh.analysis.exact_solution`.

The loops over times call :mod:`~hydrosleigh.analysis._fastmath` only, so that LLVM
vectorises them. This module imports numba.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import prange

from hydrosleigh.analysis._fastmath import (
    OPTIONS,
    atan,
    atan_ratio,
    dd_add,
    dd_mul,
    expm1,
    inline,
    jit,
    log,
    log1p,
    out_of_range,
    sincos,
    two_prod,
    wide_vectors,
)

REST, EQUILIBRIUM, UNIFORM, HARMONIC, PERIODIC, HOMOCLINIC, HETEROCLINIC = range(7)
KINDS = ("rest", "equilibrium", "uniform", "harmonic", "periodic", "homoclinic", "heteroclinic")
"""Kinds of :class:`~hydrosleigh.analysis.ExactSolution`, by code."""
SUBCRITICAL, CRITICAL, SUPERCRITICAL = range(3)

parallel = numba.njit(**OPTIONS, parallel=True)
"""Kernels whose ``prange`` loops run on numba's threads (call them holding
:data:`hydrosleigh._threads.ONE_AT_A_TIME`)."""

BLOCK = 256
"""Rows a thread takes at a time in the parallel kernels (the results do not depend on it)."""
PARALLEL_BLOCKS = 16
"""Blocks from which the parallel kernels wake numba's threads: below, the blocks run in the
calling thread (a thread that waits for a busy core can cost milliseconds)."""

EPS = np.finfo(float).eps
_LN2 = math.log(2.0)
CRITICAL_RTOL = 16 * EPS  # analysis.energies.CRITICAL_RTOL
ON_LINE_RTOL = 16 * EPS  # analysis.exact.ON_LINE_RTOL

# columns of the constants: the state, the frame scaled by sqrt(2h), the primitives, then the
# regime's own constants
OMEGA0, V10, S0, SD, A, RU0, RU1, RW0, RW1, PX, PLOG, QX, QLOG = range(13)
COMMON = 13
SIG, K, KM, KM1, NU, X0, G0, LOGDEN0, EXC_T, EXC_G = range(COMMON, COMMON + 10)  # periodic
W0, LOG_W0, ATAN_W0 = range(COMMON + 1, COMMON + 4)  # homoclinic (and SIG)
KP, MU, Y0, ATAN_Q0, LOGCOSH0, BRANCH = range(COMMON, COMMON + 6)  # heteroclinic
PSI0, COS0, SIN0, SCALE = range(COMMON, COMMON + 4)  # harmonic
COLUMNS = COMMON + 10


@inline
def sum_of_products(a, b, c, d):
    """``a b + c d`` to rounding (a double-double sum), and exactly 0 where floating point,
    ``fl(a b) + fl(c d)`` as the scalar analysis evaluates it, gives 0 (``P = 0``: h0 = h1)."""
    ph, pl = two_prod(a, b)
    qh, ql = two_prod(c, d)
    return 0.0 if ph == -qh else dd_add(ph, pl, qh, ql)[0]


@inline
def design(J, M, L1, L2, Z, a):
    """The constants of one parameter set: the parameters, ``D`` and ``E`` as
    :class:`~hydrosleigh.Sleigh` computes them, and ``E / D`` and ``a^2`` as double-doubles."""
    D, E = J * M - L2 * L2, J * (Z * Z) + 2.0 * Z * L1 * L2 + M * (L1 * L1)
    dh, dl = two_prod(J, M)
    ph, pl = two_prod(L2, L2)
    dh, dl = dd_add(dh, dl, -ph, -pl)
    zh, zl = two_prod(Z, Z)
    eh, el = dd_mul(J, 0.0, zh, zl)
    ph, pl = two_prod(L1, L2)
    ph, pl = dd_mul(2.0 * Z, 0.0, ph, pl)
    eh, el = dd_add(eh, el, ph, pl)
    zh, zl = two_prod(L1, L1)
    ph, pl = dd_mul(M, 0.0, zh, zl)
    eh, el = dd_add(eh, el, ph, pl)
    q = eh / dh  # E / D: one correction of the quotient
    rh, rl = dd_mul(q, 0.0, dh, dl)
    rh, rl = dd_add(eh, el, -rh, -rl)
    qh, ql = dd_add(q, 0.0, (rh + rl) / dh, 0.0)
    ah, al = two_prod(a, a)
    return J, M, L1, L2, Z, a, D, E, qh, ql, ah, al


@inline
def invariants(d, omega, v1):
    """``(h, gap, s0, kind, regime)`` of one state of the parameter set ``d`` (:func:`design`),
    as :func:`~hydrosleigh.analysis.exact_solution` decides them.

    ``gap = a^2 - c^2 = a^2 - (E/D) 2h`` and ``s0`` in double-double arithmetic; ``kind`` and
    ``regime`` are codes (:data:`KINDS`; subcritical, critical, supercritical).
    """
    J, M, L1, L2, Z, a, _, E, qh, ql, ah, al = d
    h = 0.5 * (J * omega * omega + M * v1 * v1 - 2.0 * L2 * omega * v1)
    wh, wl = two_prod(omega, omega)
    vh, vl = two_prod(v1, v1)
    xh, xl = two_prod(omega, v1)
    th, tl = dd_mul(J, 0.0, wh, wl)
    ph, pl = dd_mul(M, 0.0, vh, vl)
    th, tl = dd_add(th, tl, ph, pl)
    ph, pl = dd_mul(-2.0 * L2, 0.0, xh, xl)
    th, tl = dd_add(th, tl, ph, pl)  # 2h
    ph, pl = dd_mul(qh, ql, th, tl)
    gh, gl = dd_add(ah, al, -ph, -pl)
    gap = gh + gl
    sh, sl = two_prod(L1, omega)
    ph, pl = two_prod(Z, v1)
    sh, sl = dd_add(sh, sl, ph, pl)
    sh, sl = dd_add(sh, sl, a, 0.0)
    s0 = sh + sl
    if E == 0.0 or a == 0.0:  # h0 = inf (every level subcritical) or 0
        regime = SUBCRITICAL if a != 0.0 else (CRITICAL if h == 0.0 else SUPERCRITICAL)
    elif abs(gap) <= CRITICAL_RTOL * a * a:
        regime = CRITICAL
    else:
        regime = SUBCRITICAL if gap > 0.0 else SUPERCRITICAL
    if E == 0.0 and a == 0.0:
        kind = UNIFORM
    elif abs(s0) <= ON_LINE_RTOL * (abs(L1 * omega) + abs(Z * v1) + abs(a)):
        kind = EQUILIBRIUM
    elif h == 0.0:
        kind = REST
    elif E == 0.0:
        kind = HARMONIC
    else:
        kind = PERIODIC + regime
    return h, gap, s0, kind, regime


@inline
def _design_of(p, r):
    return design(p[r, 0], p[r, 1], p[r, 2], p[r, 3], p[r, 4], p[r, 5])


@jit
def invariants_many(p, omega, v1, h, gap, s0, kind, regime):
    """:func:`invariants` of every row (``p``: ``(n, 6)`` parameters, or ``(1, 6)``)."""
    wide_vectors()
    if p.shape[0] == 1:
        d = _design_of(p, 0)
        for i in range(omega.size):
            h[i], gap[i], s0[i], kind[i], regime[i] = invariants(d, omega[i], v1[i])
    else:
        for i in range(omega.size):
            h[i], gap[i], s0[i], kind[i], regime[i] = invariants(_design_of(p, i), omega[i], v1[i])


@inline
def _period_turn(d, omega, v1):
    h, gap, _, kind, regime = invariants(d, omega, v1)
    _, M, L1, L2, Z, a, D, E = d[:8]
    P = sum_of_products(M, L1, L2, Z)
    root = math.sqrt(gap)
    inv = 1.0 / (root * (root + abs(a)))
    sd = math.sqrt(D)
    ok = regime == SUBCRITICAL and kind != UNIFORM and kind != EQUILIBRIUM
    period = 2.0 * math.pi * sd * (root + abs(a)) * inv
    turn = -2.0 * math.pi * math.copysign(1.0, a) * P * (2.0 * h) * inv / sd
    turn = 0.0 if kind == REST or P == 0.0 or E == 0.0 else turn
    return (period, turn) if ok else (np.nan, np.nan)


@jit
def period_turn(p, omega, v1, period, turn):
    """Period and ``Delta theta`` of every row (NaN unless subcritical), as ``monodromy``."""
    wide_vectors()
    if p.shape[0] == 1:
        d = _design_of(p, 0)
        for i in range(omega.size):
            period[i], turn[i] = _period_turn(d, omega[i], v1[i])
    else:
        for i in range(omega.size):
            period[i], turn[i] = _period_turn(_design_of(p, i), omega[i], v1[i])


@inline
def frame(J, M, L1, L2, Z, D, E):
    """``u, w`` of :class:`~hydrosleigh.analysis.level.LevelFrame` (unit radius)."""
    if E > 0.0:
        m = math.sqrt(E / D)
        sd = math.sqrt(D)
        u0, u1 = sum_of_products(M, L1, L2, Z) / (D * m), sum_of_products(L2, L1, J, Z) / (D * m)
        return u0, u1, -Z / (sd * m), L1 / (sd * m)
    root = math.sqrt(J * D)
    return 1.0 / math.sqrt(J), 0.0, L2 / root, J / root


@parallel
def constants(p, omega, v1, kind, gap, s0, h, C):
    """Row ``i`` of ``C``: the constants of the closed form through state ``i``; blocks of
    :data:`BLOCK` rows, on numba's threads from :data:`PARALLEL_BLOCKS` blocks on."""
    blocks = (omega.size + BLOCK - 1) // BLOCK
    if blocks < PARALLEL_BLOCKS:
        for b in range(blocks):
            lo = b * BLOCK
            _constant_rows(p, omega, v1, kind, gap, s0, h, C, lo, min(lo + BLOCK, omega.size))
    else:
        for b in prange(blocks):
            lo = b * BLOCK
            _constant_rows(p, omega, v1, kind, gap, s0, h, C, lo, min(lo + BLOCK, omega.size))


@jit
def _constant_rows(p, omega, v1, kind, gap, s0, h, C, lo, hi):
    """:func:`constants` of the rows ``lo <= i < hi``."""
    one = p.shape[0] == 1
    for i in range(lo, hi):
        r = 0 if one else i
        J, M, L1, L2, Z, a = p[r, 0], p[r, 1], p[r, 2], p[r, 3], p[r, 4], p[r, 5]
        D, E = J * M - L2 * L2, J * (Z * Z) + 2.0 * Z * L1 * L2 + M * (L1 * L1)
        c = C[i]
        c[:] = 0.0
        w, v = omega[i], v1[i]
        u0, u1, w0, w1 = frame(J, M, L1, L2, Z, D, E)
        rh = math.sqrt(2.0 * h[i])
        sd = math.sqrt(D)
        c[OMEGA0], c[V10], c[S0], c[SD], c[A] = w, v, s0[i], sd, a
        c[RU0], c[RU1], c[RW0], c[RW1] = rh * u0, rh * u1, rh * w0, rh * w1
        if E > 0.0:
            c[PX], c[PLOG] = sum_of_products(M, L1, L2, Z) / E, Z * D / E
            c[QX], c[QLOG] = sum_of_products(L1, L2, Z, J) / E, -L1 * D / E
        k = kind[i]
        if k < HARMONIC:
            continue
        # the angle psi on the level: (cos, sin) from the energy-frame components of I_c xi
        xi0, xi1 = J * w - L2 * v, -L2 * w + M * v
        cu, su = u0 * xi0 + u1 * xi1, w0 * xi0 + w1 * xi1
        psi0 = math.atan2(su, cu)
        norm = math.hypot(cu, su)
        cos0, sin0 = cu / norm, su / norm
        sig = math.copysign(1.0, a)
        cc = rh * math.sqrt(E / D)  # LevelFrame.c
        if k == HARMONIC:
            c[PSI0], c[COS0], c[SIN0], c[SCALE] = psi0, cos0, sin0, sd / a
        elif k == PERIODIC:
            root = math.sqrt(gap[i])
            big = abs(a) + cc
            small = gap[i] / big  # |a| - c without cancellation
            kk = big / root
            cpt = sig * cos0  # cos psi~0
            if cpt >= 0.0:  # (cos, sin) of psi~0 / 2, up to sign (X0 matters modulo pi)
                hc, hs = 1.0 + cpt, sin0
            else:  # hc >= 0: X0 in [-pi/2, pi/2], its full precision near the passage X = 0
                hc, hs = math.copysign(sin0, 1.0), math.copysign(1.0 - cpt, sin0)
            x0 = math.atan2(hs, kk * hc)
            nrm = math.hypot(kk * hc, hs)
            cx, sx = kk * hc / nrm, hs / nrm
            km1 = 2.0 * cc * big / (root * (big + root))  # K - 1
            km = 2.0 * cc / small  # K^2 - 1
            c[SIG], c[K], c[KM], c[KM1] = sig, kk, km, km1
            c[NU], c[X0] = root / (2.0 * sd), x0
            c[G0] = math.atan(km1 * sx * cx / (cx * cx + kk * sx * sx))
            c[LOGDEN0] = math.log1p(km * sx * sx)
            c[EXC_T], c[EXC_G] = -sig * cc * cc / (root + abs(a)), 2.0 * sig * sd
        elif k == HOMOCLINIC:  # chi = psi - psi*, cot(chi/2) = w0 - a t / sqrt(D)
            cchi, schi = -sig * cos0, -sig * sin0
            w0c = (1.0 + cchi) / schi if cchi >= 0.0 else schi / (1.0 - cchi)
            if abs(w0c) > 2.0:  # near the double equilibrium: from s0 = 2a / (1 + w0^2)
                w0c = math.copysign(math.sqrt(max(2.0 * a / s0[i] - 1.0, 0.0)), w0c)
            c[SIG], c[W0], c[LOG_W0], c[ATAN_W0] = sig, w0c, math.log1p(w0c * w0c), math.atan(w0c)
        else:  # heteroclinic: q = kp tanh Y (s > 0) or q = tanh(Y) / kp (s < 0), Y = Y0 + mu t
            g = -gap[i]
            root = math.sqrt(g)
            big = cc + abs(a)
            cpa, cma = (big, g / big) if a >= 0.0 else (g / big, big)
            kp = cpa / root
            if s0[i] > 0.0:  # tan(psi0 / 2)
                q0 = sin0 / (1.0 + cos0) if cos0 >= 0.0 else (1.0 - cos0) / sin0
                amp, ratio = cpa, q0 / kp
            else:  # cot(psi0 / 2)
                q0 = (1.0 + cos0) / sin0 if cos0 >= 0.0 else sin0 / (1.0 - cos0)
                amp, ratio = cma, kp * q0
            if abs(ratio) < 0.5:
                y0 = math.atanh(ratio)
            else:  # cosh(Y0)^2 = amp / (|s0| (1 + q0^2)), in logarithms
                half = 0.5 * (math.log(amp) - math.log(abs(s0[i])) - math.log1p(q0 * q0))
                y0 = half + math.log1p(math.sqrt(-math.expm1(-2.0 * max(half, 0.0))))
                y0 = math.copysign(y0, ratio)
            qc = kp * math.tanh(y0) if s0[i] > 0.0 else math.tanh(y0) / kp
            c[KP], c[MU], c[Y0], c[ATAN_Q0] = kp, root / (2.0 * sd), y0, math.atan(q0)
            c[LOGCOSH0] = 2.0 * _log_cosh_exact(y0) + math.log1p(qc * qc)
            c[BRANCH] = 1.0 if s0[i] > 0.0 else -1.0


@jit
def _log_cosh_exact(y):
    y = abs(y)
    return y + math.log1p(math.exp(-2.0 * y)) - math.log(2.0)


@inline
def frame_args(c):
    """The constants every kind uses, as scalars (loaded once, outside the loops)."""
    return c[RU0], c[RU1], c[RW0], c[RW1], c[PX], c[PLOG], c[QX], c[QLOG]


@inline
def _outputs(f, cos_psi, sin_psi, excess, log_ratio):
    """``(omega, v1, theta - theta0, int v1)`` from the angle and the primitives' parts."""
    return (
        f[0] * cos_psi + f[2] * sin_psi,
        f[1] * cos_psi + f[3] * sin_psi,
        f[4] * excess + f[5] * log_ratio,
        f[6] * excess + f[7] * log_ratio,
    )


@inline
def periodic_args(c):
    return frame_args(c), (c[SIG], c[K], c[KM], c[KM1], c[NU], c[X0], c[G0], c[LOGDEN0],
                           c[EXC_T], c[EXC_G])  # fmt: skip


@inline
def periodic_point(args, t):
    """``(omega, v1, theta - theta0, int v1, out of range)`` below ``h0``."""
    f, (sig, kk, km, km1, nu, x0, g0, logden0, exc_t, exc_g) = args
    x = x0 + nu * t
    sx, cx = sincos(x)
    u = km * sx * sx  # den - 1
    inv = 1.0 / (1.0 + u)
    cos_psi = sig * (cx * cx - kk * kk * sx * sx) * inv
    sin_psi = 2.0 * kk * sx * cx * inv
    g = atan_ratio(km1 * sx * cx, cx * cx + kk * sx * sx)
    excess = exc_t * t + exc_g * (g - g0)
    return (*_outputs(f, cos_psi, sin_psi, excess, logden0 - log1p(u)), out_of_range(x))


@inline
def homoclinic_args(c):
    return frame_args(c), (c[SIG], c[W0], c[A] / c[SD], c[SD], c[A], c[LOG_W0], c[ATAN_W0])


@inline
def homoclinic_point(args, t):
    """The same at ``h = h0``: ``cot(chi / 2) = w0 - a t / sqrt(D)``."""
    f, (sig, w0, rate, sd, a, log_w0, atan_w0) = args
    w = w0 - rate * t
    ww = w * w
    cos_chi = 1.0 - 2.0 / (ww + 1.0)
    sin_chi = 2.0 / (w + 1.0 / w) if w != 0.0 else 0.0
    log1p_ww = 2.0 * log(abs(w)) + log1p(1.0 / ww) if abs(w) > 1.0 else log1p(ww)
    excess = sd * 2.0 * (atan_w0 - atan(w)) - a * t
    return (*_outputs(f, -sig * cos_chi, -sig * sin_chi, excess, log_w0 - log1p_ww), False)


@inline
def heteroclinic_args(c):
    kp, near = c[KP], c[BRANCH] > 0.0
    return frame_args(c), (c[Y0], c[MU], kp if near else 1.0 / kp, near, c[ATAN_Q0], c[SD],
                           c[A], c[LOGCOSH0] + 2.0 * _LN2)  # fmt: skip


@inline
def heteroclinic_point(args, t):
    """The same above ``h0``: ``Y = Y0 + mu t``, ``q = kp tanh Y`` or ``tanh(Y) / kp``.

    ``2 log cosh Y + log(1 + q^2) = 2 |Y| - 2 ln 2 + log1p(x)`` with
    ``x = (1 + e)^2 (1 + q^2) - 1 = e (2 + e) + q^2 (1 + e)^2``, ``e = exp(-2 |Y|)``: one
    logarithm of a sum of positive terms, and ``e`` is the one of ``tanh``.
    """
    f, (y0, mu, q_scale, near, atan_q0, sd, a, logcosh0) = args
    y = y0 + mu * t
    em1 = expm1(-2.0 * abs(y))  # e - 1
    d = 2.0 + em1  # q = n / d: tanh Y = -em1 / d, with its sign
    n = math.copysign(q_scale * em1, y)
    nn, dd = n * n, d * d
    inv = 1.0 / (dd + nn)
    cos_psi = ((dd - nn) if near else (nn - dd)) * inv
    sin_psi = 2.0 * n * d * inv
    dq = atan_ratio(n, d) - atan_q0
    excess = sd * (2.0 * dq if near else -2.0 * dq) - a * t
    e = 1.0 + em1
    log_ratio = logcosh0 - 2.0 * abs(y) - log1p(e * (2.0 + e) + nn)  # q^2 (1 + e)^2 = n^2
    return (*_outputs(f, cos_psi, sin_psi, excess, log_ratio), False)


@inline
def harmonic_args(c):
    return frame_args(c), (c[PSI0], c[A] / c[SD], c[SIN0], c[COS0], c[SCALE])


@inline
def harmonic_point(args, t):
    """``Z = L1 = 0``: ``psi = psi0 + a t / sqrt(D)``, the primitives in closed form."""
    f, (psi0, rate, sin0, cos0, scale) = args
    x = psi0 + rate * t
    s, co = sincos(x)
    ds, dc = s - sin0, co - cos0
    return (
        f[0] * co + f[2] * s,
        f[1] * co + f[3] * s,
        scale * (f[0] * ds - f[2] * dc),
        scale * (f[1] * ds - f[3] * dc),
        out_of_range(x),
    )


@inline
def still_args(c):
    return c[OMEGA0], c[V10]


@inline
def still_point(args, t):
    """At rest or on ``ell``: constant velocities."""
    omega, v1 = args
    return omega, v1, omega * t, v1 * t, False


@inline
def point(kind, c, t):
    """The closed form of state ``kind, c`` at time ``t`` (one of the ``*_point`` above)."""
    if kind == PERIODIC:
        return periodic_point(periodic_args(c), t)
    if kind == HETEROCLINIC:
        return heteroclinic_point(heteroclinic_args(c), t)
    if kind == HOMOCLINIC:
        return homoclinic_point(homoclinic_args(c), t)
    if kind == HARMONIC:
        return harmonic_point(harmonic_args(c), t)
    return still_point(still_args(c), t)


def _rows(point_fn, args_fn):
    @inline
    def rows(c, t, omega, v1, turn):
        args = args_fn(c)
        bad = 0
        for j in range(t.size):
            omega[j], v1[j], turn[j], _, far = point_fn(args, t[j])
            bad += far
        return bad

    return rows


_periodic_rows = _rows(periodic_point, periodic_args)
_heteroclinic_rows = _rows(heteroclinic_point, heteroclinic_args)
_homoclinic_rows = _rows(homoclinic_point, homoclinic_args)
_harmonic_rows = _rows(harmonic_point, harmonic_args)
_still_rows = _rows(still_point, still_args)


@jit
def motion(kind, C, t, omega, v1, turn, bad):
    """``omega, v1, theta - theta0`` of state ``i`` at the times ``t[i]`` (or ``t[0]``).

    ``bad[i]`` counts the times whose angle :func:`sincos` cannot reduce.
    """
    wide_vectors()
    shared = t.shape[0] == 1
    for i in range(kind.size):
        ti = t[0] if shared else t[i]
        c = C[i]
        k = kind[i]
        if k == PERIODIC:
            bad[i] = _periodic_rows(c, ti, omega[i], v1[i], turn[i])
        elif k == HETEROCLINIC:
            bad[i] = _heteroclinic_rows(c, ti, omega[i], v1[i], turn[i])
        elif k == HOMOCLINIC:
            bad[i] = _homoclinic_rows(c, ti, omega[i], v1[i], turn[i])
        elif k == HARMONIC:
            bad[i] = _harmonic_rows(c, ti, omega[i], v1[i], turn[i])
        else:
            bad[i] = _still_rows(c, ti, omega[i], v1[i], turn[i])


@jit
def motion_pairs(kind, C, t, omega, v1, turn, bad):
    """Like :func:`motion` with one time per state: ``t[i]`` for state ``i``."""
    for i in range(kind.size):
        omega[i], v1[i], turn[i], _, far = point(kind[i], C[i], t[i])
        bad[i] = far
