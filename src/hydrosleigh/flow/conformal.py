"""Exterior conformal maps ``z = f(zeta)`` from ``|zeta| > 1`` onto the fluid around a body.

A map is the fluid's geometry for point vortices: it carries the exterior's Green's function
(the images at ``1/conj(zeta)``) and Routh's correction of a vortex's own velocity.
"""

from __future__ import annotations

import numpy as np

__all__ = ["ConformalMap"]


class ConformalMap:
    """The map ``f(zeta) = c zeta + a0 + sum_{k>=1} a_k zeta^-k`` given by its Laurent
    coefficients ``coefficients = (c, a0, a_1, a_2, ...)``, ``c != 0``.

    ``|c|`` is the body's logarithmic capacity, ``a0`` its conformal centre.
    """

    def __init__(self, coefficients) -> None:
        a = np.asarray(coefficients, dtype=complex).ravel()
        if a.size < 2 or not np.all(np.isfinite(a)):
            raise ValueError(
                f"coefficients must be finite (c, a0, a_1, ...) with at least c and a0, got {a!r}"
            )
        if a[0] == 0:
            raise ValueError("coefficients: the leading coefficient c must be nonzero")
        self.coefficients = a
        self._powers = 1 - np.arange(a.size)

    @property
    def c(self) -> complex:
        """The leading coefficient: ``f(zeta) ~ c zeta`` at infinity."""
        return complex(self.coefficients[0])

    @property
    def a0(self) -> complex:
        """The conformal centre ``a0``."""
        return complex(self.coefficients[1])

    def __call__(self, zeta):
        """``f(zeta)``."""
        return self.derivative(zeta, 0)

    def derivative(self, zeta, order: int = 1):
        """The ``order``-th derivative of ``f`` at ``zeta`` (``order = 0``: ``f`` itself)."""
        zeta = np.asarray(zeta, dtype=complex)
        factor = np.ones(self.coefficients.size)
        for j in range(order):
            factor = factor * (self._powers - j)
        out = np.zeros(zeta.shape, dtype=complex)
        for a, f, p in zip(self.coefficients, factor, self._powers, strict=True):
            if f != 0.0:
                out = out + a * f * zeta ** (p - order)
        return out[()] if out.ndim == 0 else out

    @classmethod
    def circle(cls, radius: float, centre: complex = 0.0) -> ConformalMap:
        """The circle ``|z - centre| = radius``: ``f = radius zeta + centre``."""
        return cls([radius, centre])

    @classmethod
    def ellipse(cls, A: float, B: float, centre: complex = 0.0) -> ConformalMap:
        """The ellipse of semi-axes ``A`` (along x) and ``B``:
        ``f = (A + B)/2 zeta + centre + (A - B)/2 / zeta``."""
        return cls([(A + B) / 2, centre, (A - B) / 2])
