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

from hydrosleigh.flow._kernels import far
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
class Periodic:
    """The solution on ``N`` nodes (scaled frame ``zeta = (z - centre)/scale``): ``zeta``,
    ``dzeta/ds``, the density ``mu`` and ``w = phi + i psi`` at the nodes (four columns:
    the data ``psi``), and ``defect``: the largest Fourier coefficient of the curve and of
    the density (relative to its largest value) in the top eighth of the band."""

    z: np.ndarray
    dz: np.ndarray
    mu: np.ndarray
    w: np.ndarray
    defect: float

    @property
    def size(self) -> int:
        return int(self.z.size)

    @property
    def weight(self) -> np.ndarray:
        return np.full(self.size, 1.0 / self.size)


def solve(shape: Shape, centre: complex, scale: float, n: int, data) -> Periodic:
    """The trapezoidal Nystrom solution on ``n`` nodes (even) of the one arc of ``shape`` for
    the stream functions ``data(zeta)`` (columns) on the body."""
    z, dz, d2z = shape.arcs[0].evaluate(np.arange(n) / n)
    z, dz, d2z = (z - centre) / scale, dz / scale, d2z / scale
    zero = np.zeros(n, complex)
    cauchy = far(z, zero, z, zero, dz / n, True, False)[0]  # Re: phi's kernel, Im: 2 pi K
    a = np.multiply(cauchy.imag, -2.0 / TWO_PI)
    np.fill_diagonal(a, -2.0 * (d2z / (2.0 * dz)).imag / (TWO_PI * n))
    arclength = np.abs(dz) / n
    a += 2.0 * arclength[None, :]
    a[np.diag_indices_from(a)] += 1.0
    psi = data(z)
    mu = lu_solve(lu_factor(a, overwrite_a=True, check_finite=False), 2.0 * psi,
                  check_finite=False)  # fmt: skip
    m = cauchy.real
    phi = m @ mu - m.sum(axis=1)[:, None] * mu + _derivative(mu) / n
    phi *= -1.0 / TWO_PI
    constant = -(arclength @ mu)
    defect = max(_tail(z), _tail(mu / np.abs(mu).max()))
    return Periodic(z, dz, mu, phi + 1j * (psi + constant[None, :]), defect)


def _tail(values: np.ndarray) -> float:
    """The largest Fourier coefficient of nodal values in the top eighth of the band (the
    interpolant's error where the coefficients fall geometrically)."""
    n = values.shape[0]
    top = np.abs(_frequencies(n)) >= 7 * n // 16
    return float(np.abs(np.fft.fft(values, axis=0)[top]).max() / n)
