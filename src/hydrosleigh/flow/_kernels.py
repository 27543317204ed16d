"""Compiled loops of the panel quadrature: the Gauss rule's Cauchy matrix in one pass, with
no ``N x N`` temporaries (numba, imported on first use by :func:`_panels.cauchy_matrix`)."""

from __future__ import annotations

import numba
import numpy as np

_OPTIONS = {"cache": True, "nogil": True, "error_model": "numpy"}  # IEEE division, as numpy


@numba.njit(**_OPTIONS)
def far(target_anchor, target_offset, anchor, offset, wz, own, derivative):
    """``M[i, j] = wz_j / d_ij`` (and ``M[i, j] / d_ij``), ``d_ij = (anchor_j -
    target_anchor_i) + (offset_j - target_offset_i)``; zero where ``own`` and ``i == j``.
    ``1/d`` by real arithmetic (vectorised; ``d = 0`` gives NaN, no exception)."""
    rows, cols = target_anchor.size, anchor.size
    m = np.empty((rows, cols), np.complex128)
    dm = np.empty((rows if derivative else 0, cols), np.complex128)
    ax, ay, ox, oy = anchor.real.copy(), anchor.imag.copy(), offset.real.copy(), offset.imag.copy()
    wx, wy = wz.real.copy(), wz.imag.copy()
    for i in range(rows):
        tax, tay = target_anchor[i].real, target_anchor[i].imag
        tox, toy = target_offset[i].real, target_offset[i].imag
        for j in range(cols):
            x = (ax[j] - tax) + (ox[j] - tox)
            y = (ay[j] - tay) + (oy[j] - toy)
            q = 1.0 / (x * x + y * y)
            rx, ry = x * q, -y * q
            mx, my = wx[j] * rx - wy[j] * ry, wx[j] * ry + wy[j] * rx
            m[i, j] = complex(mx, my)
            if derivative:
                dm[i, j] = complex(mx * rx - my * ry, mx * ry + my * rx)
        if own:
            m[i, i] = 0.0
            if derivative:
                dm[i, i] = 0.0
    return m, dm


@numba.njit(**_OPTIONS)
def _legendre(coef, u):
    """``sum_k coef_k P_k(u)`` and its derivative in ``u`` (forward recurrence, ``|u| <= 1``)."""
    p0, p1, d0, d1 = 1.0, u, 0.0, 1.0
    value = coef[0] + coef[1] * u
    slope = coef[1] + 0.0j
    for k in range(1, coef.size - 1):
        p2 = ((2 * k + 1) * u * p1 - k * p0) / (k + 1)
        d2 = d0 + (2 * k + 1) * p1
        value += coef[k + 1] * p2
        slope += coef[k + 1] * d2
        p0, p1, d0, d1 = p1, p2, d1, d2
    return value, slope


@numba.njit(**_OPTIONS)
def bulge(coef, goal):
    """``Im tau(u)`` where ``Re tau(u) = goal`` on each row's panel polynomial ``tau(u) =
    sum_k coef[i, k] P_k(u)``: Newton's method from ``u = goal``, kept in ``[-1, 1]``."""
    out = np.empty(goal.size)
    for i in range(goal.size):
        u = goal[i]
        for _ in range(30):
            value, slope = _legendre(coef[i], u)
            step = (value.real - goal[i]) / slope.real
            u = min(1.0, max(-1.0, u - step))
            if abs(step) < 1e-15:
                break
        out[i] = _legendre(coef[i], u)[0].imag
    return out


@numba.njit(**_OPTIONS)
def near(tau0, lens, vinv, panel, h, derivative):
    """Helsing-Ojala weights of each (target, panel) pair: the moments ``r_k = int P_k(tau)
    dtau/(tau - tau0)`` by Bonnet's recursion (``r_0`` on the branch ``lens``), times the
    panel's ``V^-1``; with ``derivative`` also those of ``1/(tau - tau0)^2`` over ``h``."""
    pairs, n = tau0.size, vinv.shape[1]
    w = np.zeros((pairs, n), np.complex128)
    dw = np.zeros((pairs if derivative else 0, n), np.complex128)
    r = np.empty(n, np.complex128)
    q = np.empty(n, np.complex128)
    for i in range(pairs):
        t = tau0[i]
        r[0] = np.log(1.0 - t) - np.log(-1.0 - t) + 2j * np.pi * lens[i]
        r[1] = t * r[0] + 2.0
        for k in range(1, n - 1):
            r[k + 1] = ((2 * k + 1) * t * r[k] - k * r[k - 1]) / (k + 1)
        v = vinv[panel[i]]
        for k in range(n):
            for j in range(n):
                w[i, j] += v[k, j] * r[k]
        if derivative:
            q[0] = -1.0 / (1.0 - t) + 1.0 / (-1.0 - t)
            q[1] = r[0] + t * q[0]
            for k in range(1, n - 1):
                q[k + 1] = ((2 * k + 1) * (r[k] + t * q[k]) - k * q[k - 1]) / (k + 1)
            scale = 1.0 / h[panel[i]]
            for k in range(n):
                for j in range(n):
                    dw[i, j] += v[k, j] * q[k] * scale
    return w, dw
