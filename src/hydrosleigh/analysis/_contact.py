"""The contact point along the closed forms at many times (compiled).

``z(t) = x + i y = int_0^t v1 exp(i (theta - theta0)) dt`` from the initial pose
``theta = x = y = 0``. The times of a state, sorted, are covered by panels; on each the
integrand is interpolated at :data:`NODES` Chebyshev points, its Chebyshev series integrated
term by term and summed at the times inside by Clenshaw's recurrence, so that the work per time
is a few multiply-adds and the work per panel does not depend on how many times it holds.

A panel is accepted when the last two coefficients of the series are below
:data:`PANEL_RTOL` of the largest ``|v1|`` on the level, or below the heading's own rounding
(:data:`NOISE` ``|theta - theta0|``) where it has turned far (the series of an analytic
function decays geometrically: the next ones are smaller still); otherwise it is halved. An accepted
panel with a much smaller tail lets the next one double. A state whose panels would shrink
below :data:`MIN_PANEL` of its time scale, that needs more than :data:`MAX_PANELS`, or whose
heading exceeds
:data:`~hydrosleigh.analysis._fastmath.SINCOS_LIMIT`, is left to the scalar
:meth:`~hydrosleigh.analysis.ExactSolution.contact_point` (``status`` 0).

This module imports numba.
"""

from __future__ import annotations

import math

import numpy as np

from hydrosleigh.analysis._closed_kernels import (
    HARMONIC,
    HETEROCLINIC,
    HOMOCLINIC,
    MU,
    NU,
    PERIODIC,
    RU0,
    RU1,
    RW0,
    RW1,
    SD,
    V10,
    A,
    harmonic_args,
    harmonic_point,
    heteroclinic_args,
    heteroclinic_point,
    homoclinic_args,
    homoclinic_point,
    periodic_args,
    periodic_point,
    still_args,
    still_point,
)
from hydrosleigh.analysis._fastmath import inline, jit, out_of_range, sincos

NODES = 16
"""Chebyshev points of a panel."""
PANEL_RTOL = 1e-14
"""Last two Chebyshev coefficients of an accepted panel, relative to ``max |v1|``."""
NOISE = 8.0 * np.finfo(float).eps
"""Rounding of ``exp(i theta)``, per radian of ``|theta - theta0|``, in the panels' test."""
MIN_PANEL = 1e-9
"""Smallest panel, relative to the state's time scale, before the state is given up."""
MAX_PANELS = 1 << 16
"""Panels of one state at most (tried, accepted or not): long spans of times go to the scalar
path, whose work does not grow with ``t`` (the monodromy folds periodic orbits)."""
DONE, NOT_DONE = 1, 0

_X = np.cos(np.pi * (np.arange(NODES) + 0.5) / NODES)  # on [-1, 1], descending
_COS = np.cos(np.pi * np.outer(np.arange(NODES), np.arange(NODES) + 0.5) / NODES) * (2.0 / NODES)


@inline
def _series(b, u):
    """``sum_q b[q] T_q(u)``, ``q = 0 .. NODES`` (Clenshaw; the loop over ``q`` has a fixed
    length, so that LLVM unrolls it and vectorises the caller's loop over the times)."""
    b1, b2 = 0.0, 0.0
    for q in range(NODES, 0, -1):
        b1, b2 = 2.0 * u * b1 - b2 + b[q], b1
    return u * b1 - b2 + b[0]


@inline
def _antiderivative(c, b, h):
    """``b``: the Chebyshev series of ``int_a^t f dt`` on a panel of length ``h`` from the
    series ``c`` of ``f`` (``f = c_0 / 2 + sum c_q T_q``, ``c`` padded with two zeros)."""
    start = 0.0
    sign = -1.0
    for q in range(1, NODES + 1):
        b[q] = 0.25 * h * (c[q - 1] - c[q + 1]) / q
        start -= sign * b[q]  # so that the integral is 0 at the panel's start, T_q(-1) = (-1)^q
        sign = -sign
    b[0] = start
    total = 0.0
    for q in range(NODES + 1):
        total += b[q]
    return total  # at the panel's end, T_q(1) = 1


def _path(point_fn, args_fn):
    @inline
    def run(c, t, x, y, scale, horizon, f, cr, ci, br, bi, sign):
        """Fill ``x, y`` at the times ``sign t``, ``t >= 0`` sorted; ``False`` if the state is
        given up (``sign = -1``: backwards, ``z(-t) = -int_0^t f(-u) du``)."""
        args = args_fn(c)
        zr, zi, a, h, j, m = 0.0, 0.0, 0.0, horizon, 0, t.size
        smallest = MIN_PANEL * horizon
        for _ in range(MAX_PANELS):
            while j < m and t[j] <= a:
                x[j], y[j] = zr, zi
                j += 1
            if j == m:
                return True
            h = min(h, t[m - 1] - a)
            bad = False
            for k in range(NODES):  # vectorised
                _, v1, turn, _, far = point_fn(args, sign * (a + 0.5 * h * (1.0 + _X[k])))
                bad |= far | out_of_range(turn)
                cr[k] = turn  # scratch until the coefficients
                sn, cs = sincos(turn)
                f[k], f[NODES + k] = sign * v1 * cs, sign * v1 * sn
            if bad:
                return False
            winding = 0.0
            for k in range(NODES):  # apart: a reduction would keep the loop above scalar
                winding = max(winding, abs(cr[k]))
            for q in range(NODES):  # the Chebyshev coefficients
                sr, si = 0.0, 0.0
                for k in range(NODES):
                    sr += _COS[q, k] * f[k]
                    si += _COS[q, k] * f[NODES + k]
                cr[q], ci[q] = sr, si
            tail = (math.hypot(cr[NODES - 1], ci[NODES - 1])
                    + math.hypot(cr[NODES - 2], ci[NODES - 2]))  # fmt: skip
            # the heading's own rounding, eps |theta|, is noise in every coefficient
            if tail > max(PANEL_RTOL, NOISE * winding) * scale:
                if h < smallest:
                    return False
                h *= 0.5
                continue
            end_r, end_i = _antiderivative(cr, br, h), _antiderivative(ci, bi, h)
            end = a + h
            stop = j
            while stop < m and t[stop] <= end:
                stop += 1
            for k in range(j, stop):  # vectorised
                u = max(-1.0, min(1.0, 2.0 * (t[k] - a) / h - 1.0))
                x[k], y[k] = zr + _series(br, u), zi + _series(bi, u)
            j = stop
            zr, zi, a = zr + end_r, zi + end_i, end
            if tail < 1e-3 * PANEL_RTOL * scale:
                h *= 2.0
        return j == m

    return run


_periodic_path = _path(periodic_point, periodic_args)
_heteroclinic_path = _path(heteroclinic_point, heteroclinic_args)
_homoclinic_path = _path(homoclinic_point, homoclinic_args)
_harmonic_path = _path(harmonic_point, harmonic_args)
_still_path = _path(still_point, still_args)


@jit
def contact_points(kind, C, t, x, y, status, sign):
    """``x, y`` of state ``i`` at the times ``sign[i] t[i]`` (or ``t[0]``), ``t >= 0`` sorted."""
    shared = t.shape[0] == 1
    f = np.empty(2 * NODES)
    cr, ci = np.zeros(NODES + 2), np.zeros(NODES + 2)
    br, bi = np.empty(NODES + 1), np.empty(NODES + 1)
    for i in range(kind.size):
        ti = t[0] if shared else t[i]
        c = C[i]
        k = kind[i]
        scale = max(math.hypot(c[RU1], c[RW1]), abs(c[V10]), 1e-300)
        rate = max(math.hypot(c[RU0], c[RW0]), abs(c[A]) / c[SD])
        if k == PERIODIC:
            rate = max(rate, c[NU])
        elif k == HETEROCLINIC:
            rate = max(rate, c[MU])
        horizon = 1.0 / max(rate, 1e-300)
        if k == PERIODIC:
            ok = _periodic_path(c, ti, x[i], y[i], scale, horizon, f, cr, ci, br, bi, sign[i])
        elif k == HETEROCLINIC:
            ok = _heteroclinic_path(c, ti, x[i], y[i], scale, horizon, f, cr, ci, br, bi, sign[i])
        elif k == HOMOCLINIC:
            ok = _homoclinic_path(c, ti, x[i], y[i], scale, horizon, f, cr, ci, br, bi, sign[i])
        elif k == HARMONIC:
            ok = _harmonic_path(c, ti, x[i], y[i], scale, horizon, f, cr, ci, br, bi, sign[i])
        else:
            ok = _still_path(c, ti, x[i], y[i], scale, horizon, f, cr, ci, br, bi, sign[i])
        status[i] = DONE if ok else NOT_DONE
