"""The boundary integral equation of :mod:`hydrosleigh.flow._boundary` on a smooth periodic
arc, discretised by the trapezoidal rule (Nystrom, Kress 1999): on an analytic closed curve
it converges exponentially in the number of nodes, far faster than panels.

The nodes are ``s_j = j/N`` of the arc's parameter, all weights ``1/N``; the kernel's limit
on the diagonal is the panels' (``Im(z''/(2 z'))/(2 pi)``), and ``phi`` on the boundary has
the limit ``mu'(s_i)`` of its smooth integrand there, from the FFT. The density is a
trigonometric polynomial of degree ``N/2``: :func:`interpolate` gives it anywhere on the arc
(on a panel mesh, for the evaluation of fields).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import lu_factor, lu_solve

from hydrosleigh.flow._boundary import _phi, system
from hydrosleigh.shapes import Shape

__all__ = ["Periodic", "interpolate", "solve"]

TWO_PI = 2.0 * math.pi


def _frequencies(n: int) -> np.ndarray:
    return np.fft.fftfreq(n, 1.0 / n)


def interpolate(values: np.ndarray, s: np.ndarray) -> np.ndarray:
    """The trigonometric interpolant of ``values`` (first axis: the nodes ``j/N``, ``N``
    even) at parameters ``s``, the Nyquist mode split evenly between ``+-N/2``."""
    n = values.shape[0]
    coef = np.fft.fft(values, axis=0) / n
    k = _frequencies(n)
    coef[n // 2] *= 0.5
    basis = np.exp(TWO_PI * 1j * np.multiply.outer(s, k))
    # fftfreq puts the Nyquist mode at -N/2: its other half at +N/2
    out = basis @ coef + np.multiply.outer(np.exp(TWO_PI * 1j * (n // 2) * s), coef[n // 2])
    return out.real if np.isrealobj(values) else out


def _derivative(values: np.ndarray) -> np.ndarray:
    """``d/ds`` of real periodic nodal values (first axis) by the FFT."""
    n = values.shape[0]
    k = _frequencies(n)
    k[n // 2] = 0.0
    return np.fft.ifft(TWO_PI * 1j * k[:, None] * np.fft.fft(values, axis=0), axis=0).real


@dataclass(frozen=True, eq=False)
class Grid:
    """The ``N`` nodes ``j/N`` (scaled frame ``zeta = (z - centre)/scale``): ``zeta`` and its
    first two derivatives in ``s``."""

    z: np.ndarray
    dz: np.ndarray
    d2z: np.ndarray

    @property
    def size(self) -> int:
        return int(self.z.size)

    @property
    def weight(self) -> np.ndarray:
        return np.full(self.size, 1.0 / self.size)

    @property
    def arclength(self) -> np.ndarray:
        return np.abs(self.dz) / self.size


@dataclass(frozen=True, eq=False)
class Periodic(Grid):
    """The solution on a :class:`Grid`: the density ``mu`` and ``w = phi + i psi`` at the
    nodes (four columns: the data ``psi``), and ``defect``: the largest Fourier coefficient
    of the curve and of the density (relative to its largest value) in the top eighth of
    the band."""

    mu: np.ndarray
    w: np.ndarray
    defect: float


def solve(shape: Shape, centre: complex, scale: float, n: int, data) -> Periodic:
    """The trapezoidal Nystrom solution on ``n`` nodes (even) of the one arc of ``shape`` for
    the stream functions ``data(zeta)`` (columns) on the body."""
    from hydrosleigh.flow._kernels import far  # numba: not at ``import hydrosleigh``

    z, dz, d2z = shape.arcs[0].evaluate(np.arange(n) / n)
    grid = Grid((z - centre) / scale, dz / scale, d2z / scale)
    z, zero = grid.z, np.zeros(n, complex)
    cauchy = far(z, zero, z, zero, grid.dz / n, True, False)[0]
    psi = data(z)
    # the transpose: Fortran order, as LAPACK wants it (no copy)
    lu = lu_factor(system(grid, cauchy).T, overwrite_a=True, check_finite=False)
    mu = lu_solve(lu, 2.0 * psi, trans=1, check_finite=False)
    phi = (_phi(cauchy, mu, mu) + _derivative(mu) / n) * (-1.0 / TWO_PI)
    constant = -(grid.arclength @ mu)
    defect = max(_tail(z), _tail(mu / np.abs(mu).max()))
    return Periodic(z, grid.dz, grid.d2z, mu, phi + 1j * (psi + constant[None, :]), defect)


def _tail(values: np.ndarray) -> float:
    """The largest Fourier coefficient of nodal values in the top eighth of the band (the
    interpolant's error where the coefficients fall geometrically)."""
    n = values.shape[0]
    top = np.abs(_frequencies(n)) >= 7 * n // 16
    return float(np.abs(np.fft.fft(values, axis=0)[top]).max() / n)
