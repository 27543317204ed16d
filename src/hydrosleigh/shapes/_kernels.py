"""Compiled loops of the shapes' point location (numba, imported on first use by
:mod:`hydrosleigh.shapes._geometry`)."""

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
