"""Compiled loops of the shapes: point location (imported on first use by
:mod:`hydrosleigh.shapes._geometry`) and the NACA surface (by :mod:`hydrosleigh.shapes.foils`);
numba."""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, nogil=True, error_model="numpy")
def distance_to_polygon(z, polygon):
    """Distance from each point ``z`` to the closed polygon's edges (no temporaries: the
    interior point ranks hundreds of candidates against hundreds of edges)."""
    n = polygon.size
    ax, ay = polygon.real.copy(), polygon.imag.copy()
    ex, ey = np.empty(n), np.empty(n)
    for k in range(n):
        ex[k] = ax[(k + 1) % n] - ax[k]
        ey[k] = ay[(k + 1) % n] - ay[k]
    out = np.empty(z.size)
    for i in range(z.size):
        best = np.inf
        for k in range(n):
            dx, dy = z[i].real - ax[k], z[i].imag - ay[k]
            t = min(1.0, max(0.0, (dx * ex[k] + dy * ey[k]) / (ex[k] * ex[k] + ey[k] * ey[k])))
            dx, dy = dx - t * ex[k], dy - t * ey[k]
            best = min(best, dx * dx + dy * dy)
        out[i] = np.sqrt(best) if z[i] == z[i] else np.nan  # NaN stays NaN, as in numpy
    return out


@numba.njit(cache=True, nogil=True, error_model="numpy")
def inside_polygon(z, polygon):
    """Crossing-number test of the points ``z`` against the closed polygon."""
    n = polygon.size
    out = np.empty(z.size, np.bool_)
    for i in range(z.size):
        x, y = z[i].real, z[i].imag
        crossings = 0
        for k in range(n):
            a, b = polygon[k], polygon[(k + 1) % n]
            if (a.imag > y) != (b.imag > y):
                if x < a.real + (y - a.imag) * (b.real - a.real) / (b.imag - a.imag):
                    crossings += 1
        out[i] = crossings % 2 == 1
    return out


@numba.njit(cache=True, nogil=True, error_model="numpy")
def naca_surface(beta, eps, near_edge, upper, front, camber, position, thickness, coef):
    """A NACA four-digit surface and its first two derivatives in ``beta`` (unit chord),
    one pass over the points (:meth:`Naca4._surface`: its formulas, term by term); with
    ``near_edge`` the sines from ``eps = pi - beta``, without cancellation."""
    a0, a1, a2, a3, a4 = coef[0], coef[1], coef[2], coef[3], coef[4]
    sign = 1.0 if upper else -1.0
    k = 0.0
    if camber > 0.0:
        k = camber / position**2 if front else camber / (1.0 - position) ** 2
    n = beta.size
    z, z1, z2 = np.empty(n, np.complex128), np.empty(n, np.complex128), np.empty(n, np.complex128)
    for i in range(n):
        if near_edge:
            cos_b, sin_b = -np.cos(eps[i]), np.sin(eps[i])
            sin_h, cos_h = np.cos(0.5 * eps[i]), np.sin(0.5 * eps[i])
        else:
            cos_b, sin_b = np.cos(beta[i]), np.sin(beta[i])
            sin_h, cos_h = np.sin(0.5 * beta[i]), np.cos(0.5 * beta[i])
        x, x1, x2 = sin_h * sin_h, 0.5 * sin_b, 0.5 * cos_b
        r, r1, r2 = sin_h, 0.5 * cos_h, -0.25 * sin_h
        dpoly = a1 + 2 * a2 * x + 3 * a3 * x**2 + 4 * a4 * x**3
        d2poly = 2 * a2 + 6 * a3 * x + 12 * a4 * x**2
        yt = 5 * thickness * (a0 * (r - 1.0) + a1 * (x - 1.0) + a2 * (x**2 - 1.0)
                              + a3 * (x**3 - 1.0) + a4 * (x**4 - 1.0))  # fmt: skip
        yt1 = 5 * thickness * (a0 * r1 + dpoly * x1)
        yt2 = 5 * thickness * (a0 * r2 + d2poly * x1 * x1 + dpoly * x2)
        if front:
            yc, g = k * (x * (2.0 * position - x)), 2.0 * k * (position - x)
        else:
            yc, g = k * ((1.0 - x) * (x + 1.0 - 2.0 * position)), 2.0 * k * (position - x)
        g1 = -2.0 * k
        theta_x = g1 / (1 + g * g)
        theta_xx = -2 * g * g1 * g1 / (1 + g * g) ** 2
        th1 = theta_x * x1
        th2 = theta_xx * x1 * x1 + theta_x * x2
        normal = complex(-g, 1.0) / np.sqrt(1 + g * g)
        n1 = 1j * th1 * normal
        n2 = (1j * th2 - th1 * th1) * normal
        z[i] = x + 1j * yc + sign * yt * normal
        z1[i] = x1 + 1j * g * x1 + sign * (yt1 * normal + yt * n1)
        z2[i] = x2 + 1j * (g1 * x1 * x1 + g * x2) + sign * (yt2 * normal + 2 * yt1 * n1
                                                             + yt * n2)  # fmt: skip
    return z, z1, z2
