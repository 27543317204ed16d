"""The energy-orthonormal frame of a level of the reduced energy (see ``analysis/exact.py``)."""

from __future__ import annotations

import math

import numpy as np

from hydrosleigh.model.sleigh import Sleigh

__all__ = ["LevelFrame"]


class LevelFrame:
    """The energy-orthonormal frame ``(u, w)`` of a level ``H = h`` and its constants."""

    def __init__(self, sleigh: Sleigh, h: float) -> None:
        J, M, L1, L2, Z, a = sleigh.reduced_args
        D, E = sleigh.D, sleigh.E
        self.a, self.D, self.sqrt_d = a, D, math.sqrt(D)
        self.radius = math.sqrt(2.0 * h)
        if E > 0.0:
            m = math.sqrt(E / D)
            self.u = np.array([M * L1 + L2 * Z, L2 * L1 + J * Z]) / (D * m)
            self.w = np.array([-Z, L1]) / (self.sqrt_d * m)
        else:  # no line of equilibria: any energy-orthonormal, positively oriented pair
            self.u = np.array([1.0 / math.sqrt(J), 0.0])
            self.w = np.array([L2, J]) / math.sqrt(J * D)
        self.c = self.radius * math.sqrt(E / D)
        self.ic = sleigh.restricted_tensor()

    def point(self, cos_psi, sin_psi):
        """``(omega, v1)`` at the angle ``psi`` on the level."""
        r = self.radius
        return (
            r * (cos_psi * self.u[0] + sin_psi * self.w[0]),
            r * (cos_psi * self.u[1] + sin_psi * self.w[1]),
        )

    def angle(self, omega: float, v1: float) -> float:
        """The angle ``psi`` in ``(-pi, pi]`` of a point of the level."""
        xi = self.ic @ np.array([omega, v1])
        return math.atan2(self.w @ xi, self.u @ xi)
