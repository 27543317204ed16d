"""The shift of the contact point over one period by one Gauss-Legendre rule (compiled).

``Delta z = int_0^T v1 exp(i theta) dt`` over one period is the integral of an analytic
function; one Gauss-Legendre rule of ``N`` nodes over the whole period converges like
``rho^(-2N)``, ``rho`` the largest Bernstein ellipse of the interval free of singularities.

**The angle.** In the canonical variables of :mod:`~hydrosleigh.analysis._closed_kernels`
(``tan(psi~/2) = K tan X``, ``X`` uniform in time, passage at ``X = 0``) the integrand has
poles at ``X = +-i atanh(1/K)``: near ``h0`` (``K`` large) the passage is a narrow spike in
``X``, while in ``psi~`` the slow ghost is. The angle ``chi`` with ``tan chi = lambda tan X``,
``1 <= lambda <= K``, shares the stretching: the poles move to ``chi = +-i atanh(lambda/K)``
(passage) and ``chi = pi/2 +- i atanh(1/lambda)`` (ghost), and the heading, which winds over
the ghost, turns up to ``lambda |omega|_max / nu`` radians per unit of ``chi``. In ``chi``

.. math:: \\frac{dt}{d\\chi} = \\frac{\\lambda}{\\nu n_1}, \\quad
          \\cos\\tilde\\psi = \\frac{c^2 - \\mu^2 s^2}{n_2}, \\quad
          \\sin\\tilde\\psi = \\frac{2\\mu s c}{n_2}, \\quad
          \\mathrm{den} = \\frac{\\lambda^2 n_2}{n_1},

with ``c, s = cos chi, sin chi``, ``mu = K / lambda``, ``n1 = lambda^2 c^2 + s^2``,
``n2 = c^2 + mu^2 s^2``, ``X = chi + gamma2`` and ``psi~/2 = chi + gamma1``,
``gamma1 = atan((mu - 1) s c / (c^2 + mu s^2))``,
``gamma2 = -atan((lambda - 1) s c / (lambda c^2 + s^2))``. For each of the stretches
``lambda = K^(0, 1/6, 1/3, 1/2)`` the kernel places the poles relative to the period
``[chi0, chi0 + pi]`` that starts at the initial state, finds the ellipse that balances their
distance against the growth of the integrand inside it,

.. math:: N = \\min_{\\rho' < \\rho_{pole}} \\frac{L + \\tfrac12 r \\sinh 2b + 2b}{2 \\ln \\rho'},
          \\qquad b = \\frac{\\pi}{4}(\\rho' - 1/\\rho'), \\quad
          r = \\lambda |\\omega|_{max}/\\nu,

(``L = 40``, ``b`` the ellipse's half-height, ``r`` the heading's largest rate in ``chi``) and
uses the stretch and the tabulated rule size (:data:`SIZES`) with the fewest nodes. The
growth is exact at ``K = 1``, where ``theta' = r cos(2 chi + phi)``: ``|Im theta|`` reaches
``r sinh(2b) / 2`` and ``|v1 dt/dchi|`` grows like ``cosh 2b``. (A bound linear in ``b``,
``b r``, holds for small ellipses only: at small ``h/h0`` with small ``L1, Z``, where the
heading swings by ``r/2 >> 1`` radians a period and no pole is near, it chose half the nodes
needed and lost up to ``1e-6`` of ``Delta z``; now the worst over 5000 random states with
``h/h0`` in ``[1e-6, 1e-2]`` and ``|L1|, |Z| <= 0.2`` is ``3.8e-14`` of ``|Delta z|``, and
``1.1e-13`` over 3000 with any ``L1, Z`` and ``h/h0 <= 0.999``, against
:func:`~hydrosleigh.analysis.monodromy`.) The ellipses tried are fractions
:data:`_SHRINK` of the poles' ``ln rho``, or of the heading's own best (a fit,
:func:`_heading_radius`) where that is smaller.

**Small energies.** ``Delta z = O(h)`` while ``v1 = O(sqrt h)``: the rule integrates
``v1 (exp(i (theta - theta0)) - 1)``, which is ``O(h)``, and adds the closed form of
``int v1 dt`` (as :class:`~hydrosleigh.analysis.path.ContactPath` does), so ``Delta z`` keeps
its relative precision at every energy.
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np
from numba import prange
from numba.extending import intrinsic

from hydrosleigh.analysis._closed_kernels import (
    BLOCK,
    EPS,
    EXC_G,
    EXC_T,
    KM1,
    NU,
    PARALLEL_BLOCKS,
    PERIODIC,
    PLOG,
    PX,
    QX,
    RU0,
    RU1,
    RW0,
    RW1,
    SIG,
    X0,
    K,
    parallel,
)
from hydrosleigh.analysis._fastmath import (
    _llvm_call,
    atan_ratio,
    dd_add,
    dd_mul,
    expm1,
    fma,
    inline,
    jit,
    log,
    log1p,
    sincos,
    two_sum,
    wide_vectors,
)

SIZES = np.array([16, 20, 24, 28, 32, 36, 40, 44, 48, 56, 64, 72, 80, 96, 112, 128, 160, 192,
                  256, 320, 384, 512])  # fmt: skip
"""The Gauss-Legendre rule sizes (:func:`legendre_rule`); more nodes are panels of the last.
Steps of 1/8 to 1/4 up to 128 nodes, where most rows fall, so that rounding the nodes needed
up to a size costs little."""
MAX_PANELS = 8
"""Panels of the largest rule per period at most: beyond (for the reference sleigh about
``1 - h/h0 < 1e-4``, where :data:`SHIFT_RTOL` has already sent it there) the row is left to
:func:`~hydrosleigh.analysis.monodromy`."""
SHIFT_RTOL = 1e-13
"""A row is left to :func:`~hydrosleigh.analysis.monodromy` where the rounding of the phases,
``eps (1 + |Delta theta|)`` times ``max |v1| T``, could exceed this fraction of ``|Delta z|``
(for the reference sleigh ``1 - h/h0 < 3e-4``). Measured against ``monodromy`` and mpmath
(``tests/test_vectorised.py``): within ``1e-13`` of ``|Delta z|``, except where
``Delta theta = 0`` (``M L1 + L2 Z = 0``), where the test does not send rows near ``h0`` back
and the error grows to ``3.4e-13`` at ``1 - h/h0 ~ 1e-5``; the tests allow ``1e-12``."""
DONE, NOT_DONE = 1, 0
_DECAY = 40.0  # ln(1 / tolerance), with room
_STRETCHES = (0.0, 1.0 / 6.0, 1.0 / 3.0, 0.5)
_SHRINK = (0.9, 0.7, 0.5, 0.3)  # ln rho' tried, over the poles' ln rho (or the heading's)
_MAX_HEIGHT = 20.0  # the half-heights beyond give more nodes than any rule has


@jit
def _legendre(n, xh, xl):
    """``(P_n, P_(n-1))`` at ``xh + xl`` in double-double arithmetic (the recurrence)."""
    ah, al, bh, bl = 1.0, 0.0, xh, xl
    for k in range(2, n + 1):
        th, tl = dd_mul(xh, xl, bh, bl)
        th, tl = dd_mul(th, tl, 2.0 * k - 1.0, 0.0)
        uh, ul = dd_mul(ah, al, k - 1.0, 0.0)
        th, tl = dd_add(th, tl, -uh, -ul)
        q = th / k
        ah, al = bh, bl
        bh, bl = two_sum(q, (fma(-q, float(k), th) + tl) / k)
    return bh + bl, ah + al


@jit
def legendre_rule(n, x, w):
    """The ``n``-point Gauss-Legendre rule on ``[0, 1]``: nodes ``x`` (ascending), weights ``w``.

    Newton's method on ``P_n(cos theta)`` in the angle ``theta`` (from Tricomi's estimates),
    ``P_n`` in double-double arithmetic at ``cos theta = 1 - 2 sin^2(theta/2)``, so that the
    weights ``2 sin^2(theta) / (n P_(n-1))^2`` keep their relative precision at the ends too
    (``numpy.polynomial.legendre.leggauss`` loses ``1e-12`` there at 64 nodes, scipy's
    ``roots_legendre`` ``1e-10`` at 256).
    """
    for k in range((n + 1) // 2):
        theta = math.pi * (4 * k + 3) / (4 * n + 2)  # the k-th root from x = 1
        for _ in range(8):
            half = math.sin(0.5 * theta)
            xh, xl = two_sum(1.0, -2.0 * half * half)
            p, q = _legendre(n, xh, xl)
            theta += p * math.sin(theta) / (n * (q - (xh + xl) * p))  # dP_n/dtheta
        half = math.sin(0.5 * theta)
        xh, xl = two_sum(1.0, -2.0 * half * half)
        q = _legendre(n, xh, xl)[1]
        weight = math.sin(theta) ** 2 / (n * q) ** 2  # half of 2 sin^2 / (n P_(n-1))^2
        x[n - 1 - k], w[n - 1 - k] = 0.5 * (2.0 - 2.0 * half * half), weight  # (1 + x) / 2
        x[k], w[k] = half * half, weight
    if n % 2:
        x[n // 2] = 0.5


@cache
def rules() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All the rules of :data:`SIZES` in one table: offsets, nodes and weights on ``[0, 1]``."""
    offsets = np.concatenate([[0], np.cumsum(SIZES)])
    nodes, weights = np.empty(offsets[-1]), np.empty(offsets[-1])
    for size, start in zip(SIZES, offsets[:-1], strict=True):
        legendre_rule(int(size), nodes[start : start + size], weights[start : start + size])
    return offsets, nodes, weights


@intrinsic
def _sqrt(typingctx, x):
    """``sqrt`` as ``llvm.sqrt`` (numba calls the C library's, which LLVM does not vectorise)."""
    return _llvm_call("sqrt", 1)(typingctx, x)


@inline
def _bernstein(re, im, start):
    """``rho`` of the Bernstein ellipse of ``[start, start + pi]`` through ``re + i im``."""
    x, y = (2.0 * (re - start) - math.pi) / math.pi, 2.0 * im / math.pi  # on [-1, 1]
    a = 0.5 * (_sqrt((x - 1.0) * (x - 1.0) + y * y) + _sqrt((x + 1.0) * (x + 1.0) + y * y))
    return a + _sqrt(a * a - 1.0)  # from the semi-major axis a


@inline
def _stretch(log_k, f):
    """``lambda = K^f``, ``lambda - 1`` and ``lambda^2 - 1`` without cancellation."""
    lam1 = expm1(f * log_k)
    return 1.0 + lam1, lam1, expm1(2.0 * f * log_k)


@inline
def _atanh(x):
    return 0.5 * log1p(2.0 * x / (1.0 - x))


@inline
def _angle_mod_pi(y, x):
    """The angle of ``(x, y)`` reduced to ``[0, pi)``."""
    flip = (y < 0.0) | ((y == 0.0) & (x < 0.0))
    x, y = (-x, -y) if flip else (x, y)
    angle = atan_ratio(y, abs(x))
    return angle if x > 0.0 else math.pi - angle


@inline
def _nodes_for(log_r, rate):
    """Nodes on the ellipse ``ln rho' = log_r`` for the heading's ``rate`` (radians per unit
    of ``chi`` at most on the real line): ``b`` the ellipse's half-height, the growth
    ``exp(rate sinh(2 b) / 2)`` of ``exp(i theta)`` and ``cosh(2 b)`` of ``v1 dt/dchi``."""
    e = expm1(log_r)  # r - 1
    b = min(0.25 * math.pi * e * (2.0 + e) / (1.0 + e), _MAX_HEIGHT)
    g = expm1(2.0 * b)
    sinh_2b = 0.5 * g * (2.0 + g) / (1.0 + g)
    return (_DECAY + 0.5 * rate * sinh_2b + 2.0 * b) / (2.0 * log_r)


@inline
def _heading_radius(rate):
    """``ln rho'`` of the fewest nodes for the heading alone (:func:`_nodes_for` without a
    pole): a fit of the minimiser, within 26% of it for every ``rate``."""
    cbrt = 1.0 + expm1(log(max(rate, 1e-300)) / 3.0)
    return 1.0 / (0.4 + 0.52 * cbrt)


@inline
def _nodes_needed(kk, lam, chi0, rate):
    """Nodes the stretch ``lambda`` needs on ``[chi0, chi0 + pi]``, ``chi0`` in ``[0, pi)``:
    the poles inside the period (the passage's at ``pi``, the ghost's at ``pi/2`` or
    ``3 pi/2``) against the growth of the integrand (:func:`_nodes_for`, the heading's rate
    ``lambda rate``). Branch-free: both poles are computed, and selected."""
    passage = _bernstein(math.pi, _atanh(lam / kk), chi0)
    ghost = _bernstein(0.5 * math.pi if chi0 <= 0.5 * math.pi else 1.5 * math.pi,
                       _atanh(1.0 / lam), chi0)  # fmt: skip
    rho = 1e300  # K = lambda = 1 (h = 0): no pole; the heading alone limits the ellipse
    rho = min(rho, passage) if kk > lam else rho
    rho = min(rho, ghost) if lam > 1.0 else rho
    log_rho = min(log1p(rho - 1.0), 4.0 * _DECAY)  # no pole (K = 1 in floating point): capped
    rate = rate * lam
    top = min(log_rho, _heading_radius(rate) / _SHRINK[1])  # the heading's best: 0.7 top
    fewer = min(_nodes_for(_SHRINK[0] * top, rate), _nodes_for(_SHRINK[1] * top, rate))
    return min(fewer, min(_nodes_for(_SHRINK[2] * top, rate),
                          _nodes_for(_SHRINK[3] * top, rate)))  # fmt: skip


@inline
def _integrand(args, u):
    """``v1 (exp(i (theta - theta0)) - 1) dt/dchi`` at ``chi = chi0 + u``, and the phase
    ``theta - theta0`` (``p0`` is ``p(chi0)``)."""
    sig, (lam, lam1, lam2, mu, mu1, mu2, nu), ru1, rw1, px, plog, exc_t, exc_g, beta, chi0, p0 = (
        args
    )
    sin_chi, cos_chi = sincos(chi0 + u)
    cc, ss, sc = cos_chi * cos_chi, sin_chi * sin_chi, sin_chi * cos_chi
    n1 = lam * lam * cc + ss
    n2 = cc + mu * mu * ss
    inv = 1.0 / (n1 * n2)  # one division for 1 / n1 = n2 inv and 1 / n2 = n1 inv
    gamma1 = atan_ratio(mu1 * sc, cc + mu * ss)  # psi~/2 - chi
    gamma2 = -atan_ratio(lam1 * sc, lam * cc + ss)  # X - chi
    log_ratio = log1p((mu2 * ss - lam2 * cc) * (n2 * inv))  # log(n2 / n1) = log(den / lam^2)
    p = px * (exc_t * gamma2 / nu + exc_g * (gamma1 - gamma2)) - plog * log_ratio
    phase = beta * u + (p - p0)
    half_s, half_c = sincos(0.5 * phase)
    v = (ru1 * sig * (cc - mu * mu * ss) + rw1 * 2.0 * mu * sc) * inv * (lam / nu)
    return -2.0 * v * half_s * half_s, 2.0 * v * half_s * half_c, phase, p


@jit
def _shift_rows(kind, C, out_re, out_im, status, offsets, nodes, weights, lo, hi):
    """:func:`shift` of the rows ``lo <= i < hi``: the stretch with the fewest nodes chosen
    for all of them at once (vectorised loops, one a stretch), then row by row."""
    wide_vectors()
    m = hi - lo
    kk, log_k, rate, sx0, cx0 = np.empty(m), np.empty(m), np.empty(m), np.empty(m), np.empty(m)
    for j in range(m):  # the columns, contiguous (LLVM vectorises no gathers of these)
        c = C[lo + j]
        kk[j], log_k[j], (sx0[j], cx0[j]) = c[K], log1p(c[KM1]), sincos(c[X0])
        rate[j] = _sqrt(c[RU0] * c[RU0] + c[RW0] * c[RW0]) / c[NU]  # max |omega| / nu
    need, f_best, chi_best = np.full(m, np.inf), np.zeros(m), np.zeros(m)
    for f in _STRETCHES:
        for j in range(m):  # vectorised
            lam = _stretch(log_k[j], f)[0]
            chi0 = _angle_mod_pi(lam * sx0[j], cx0[j])  # tan chi0 = lambda tan X0
            n = _nodes_needed(kk[j], lam, chi0, rate[j])
            better = n < need[j]
            need[j] = n if better else need[j]
            f_best[j] = f if better else f_best[j]
            chi_best[j] = chi0 if better else chi_best[j]
    h_re, h_im, phase = np.empty(SIZES[-1]), np.empty(SIZES[-1]), np.empty(SIZES[-1])
    nu, px, plog = np.empty(m), np.empty(m), np.empty(m)
    exc_t, exc_g = np.empty(m), np.empty(m)
    for j in range(m):
        c = C[lo + j]
        nu[j], px[j], plog[j], exc_t[j], exc_g[j] = c[NU], c[PX], c[PLOG], c[EXC_T], c[EXC_G]
    stretches, p0 = np.empty((m, 6)), np.empty(m)
    for j in range(m):  # vectorised: the stretch's constants and p(chi0)
        lam, lam1, lam2 = _stretch(log_k[j], f_best[j])
        mu, mu1, mu2 = _stretch(log_k[j], 1.0 - f_best[j])
        stretches[j, 0], stretches[j, 1], stretches[j, 2] = lam, lam1, lam2
        stretches[j, 3], stretches[j, 4], stretches[j, 5] = mu, mu1, mu2
        shape = (lam, lam1, lam2, mu, mu1, mu2, nu[j])
        args = (1.0, shape, 0.0, 0.0, px[j], plog[j], exc_t[j], exc_g[j], 0.0, chi_best[j], 0.0)
        p0[j] = _integrand(args, 0.0)[3]
    h_re, h_im, phase = np.empty(SIZES[-1]), np.empty(SIZES[-1]), np.empty(SIZES[-1])
    for i in range(lo, hi):
        status[i] = NOT_DONE
        out_re[i], out_im[i] = np.nan, np.nan
        j = i - lo
        if kind[i] != PERIODIC or not need[j] <= MAX_PANELS * SIZES[-1]:
            continue  # (need NaN too): no rule reads past the table
        c = C[i]
        beta = px[j] * exc_t[j] / nu[j]  # Delta theta / pi
        panels = max(1, math.ceil(need[j] / SIZES[-1]))
        rule = np.searchsorted(SIZES, need[j] / panels)
        st = stretches[j]
        shape = (st[0], st[1], st[2], st[3], st[4], st[5], nu[j])
        args = (c[SIG], shape, c[RU1], c[RW1], px[j], plog[j], exc_t[j], exc_g[j], beta,
                chi_best[j], p0[j])  # fmt: skip
        start, size = offsets[rule], offsets[rule + 1] - offsets[rule]
        width = math.pi / panels
        rule_nodes, rule_weights = nodes[start : start + size], weights[start : start + size]
        acc_re, acc_im, turns = 0.0, 0.0, 0.0
        for panel in range(panels):
            for q in range(size):  # vectorised
                u = width * (panel + rule_nodes[q])
                h_re[q], h_im[q], phase[q], _ = _integrand(args, u)
            for q in range(size):
                acc_re += rule_weights[q] * h_re[q]
                acc_im += rule_weights[q] * h_im[q]
                turns = max(turns, abs(phase[q]))
        drift = c[QX] * exc_t[j] * math.pi / nu[j]  # int_0^T v1 dt, in closed form
        out_re[i] = drift + width * acc_re
        out_im[i] = width * acc_im
        # the rounding of the phases, eps |theta - theta0|, over the integrand's size
        scale = math.hypot(c[RU1], c[RW1]) * math.pi / nu[j]  # max |v1| T
        if EPS * turns * scale > SHIFT_RTOL * math.hypot(out_re[i], out_im[i]):
            continue
        status[i] = DONE


@parallel
def shift(kind, C, out_re, out_im, status, offsets, nodes, weights):
    """``Delta x + i Delta y`` over one period for the periodic rows (``status`` 1 where done),
    with the rules of :func:`rules`; blocks of :data:`BLOCK` rows (on numba's threads from
    ``PARALLEL_BLOCKS`` on: the blocks, and the results, do not depend on the threads)."""
    blocks = (kind.size + BLOCK - 1) // BLOCK
    if blocks < PARALLEL_BLOCKS:
        for b in range(blocks):
            lo = b * BLOCK
            _shift_rows(kind, C, out_re, out_im, status, offsets, nodes, weights, lo,
                        min(lo + BLOCK, kind.size))  # fmt: skip
    else:
        for b in prange(blocks):
            lo = b * BLOCK
            _shift_rows(kind, C, out_re, out_im, status, offsets, nodes, weights, lo,
                        min(lo + BLOCK, kind.size))  # fmt: skip
