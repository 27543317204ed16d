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
