"""Symbolic check of the derivation behind the closed form (sympy), any L2.

On a level ``H = h`` the state is ``xi = sqrt(2h) (cos psi u + sin psi w)``; the reduced
equations must reduce to ``sqrt(D) psi' = s``, and the primitive of omega must differentiate
back to omega along the flow.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from hydrosleigh import Sleigh
from hydrosleigh.analysis import exact_solution, state_at_energy

J, M, L1, L2, Z, a, r, psi = sp.symbols("J M L1 L2 Z a r psi", real=True)
D = J * M - L2**2
E = J * Z**2 + 2 * Z * L1 * L2 + M * L1**2
m = sp.sqrt(E / D)
u = sp.Matrix([M * L1 + L2 * Z, L2 * L1 + J * Z]) / (D * m)
w = sp.Matrix([-Z, L1]) / (sp.sqrt(D) * m)
Ic = sp.Matrix([[J, -L2], [-L2, M]])
xi = r * (sp.cos(psi) * u + sp.sin(psi) * w)  # r = sqrt(2h)
s = L1 * xi[0] + Z * xi[1] + a
field = s / D * sp.Matrix([L2 * xi[0] - M * xi[1], J * xi[0] - L2 * xi[1]])


def _zero(expr) -> bool:
    """Exactly zero after simplification, checked also at random positive-definite values."""
    rng = np.random.default_rng(0)
    for _ in range(5):
        j, mm = rng.uniform(0.5, 3, 2)
        subs = {J: j, M: mm, L2: rng.uniform(-0.7, 0.7) * np.sqrt(j * mm), L1: rng.normal(),
                Z: rng.normal(), a: rng.normal(), r: rng.uniform(0.1, 2),
                psi: rng.uniform(-3, 3)}  # fmt: skip
        if abs(complex(expr.evalf(subs=subs))) > 1e-12:
            return False
    return sp.simplify(expr) == 0


def test_frame_is_energy_orthonormal():
    assert _zero((u.T * Ic * u)[0] - 1)
    assert _zero((w.T * Ic * w)[0] - 1)
    assert _zero((u.T * Ic * w)[0])


def test_reduced_field_is_rotation_of_the_angle():
    """(E:Working_Hydro_Sleigh_Equations) on the level is xi' = (s / sqrt(D)) d xi / d psi."""
    rate = s / sp.sqrt(D)
    for k in range(2):
        assert _zero(field[k] - rate * sp.diff(xi[k], psi))
    assert _zero(s - (a + r * m * sp.cos(psi)))  # s = a + c cos psi, c = sqrt(2hE/D)


def test_heading_primitive_differentiates_to_omega():
    """theta = (P/E)(sqrt(D) psi - a t) + (Z D / E) ln s  =>  theta' = omega."""
    P = M * L1 + L2 * Z
    psi_dot = s / sp.sqrt(D)
    s_dot = sp.diff(s, psi) * psi_dot
    theta_dot = (P / E) * (sp.sqrt(D) * psi_dot - a) + (Z * D / E) * s_dot / s
    assert _zero(theta_dot - xi[0])


@pytest.mark.parametrize("L2value", [0.0, 0.35])
def test_rotation_p_route_gives_the_same_velocities(L2value):
    """Section 4's route: P maps the L2 != 0 solution to the L2 = 0 one of the rotated sleigh."""
    sleigh = Sleigh(J=2.5, M=1.2, L1=0.4, L2=L2value, Z=-0.6, rho=1.0, alpha=-0.9)
    P, tilde = sleigh.diagonalizing_rotation()
    t = np.linspace(-10.0, 10.0, 81)
    for factor in (0.5, 1.0, 2.5):
        state = state_at_energy(sleigh, factor * sleigh.h0, 1.2)
        om, v1 = exact_solution(sleigh, state).velocities(t)
        rotated = P @ np.array([state.omega, state.v1])
        om_t, v1_t = exact_solution(tilde, tuple(rotated)).velocities(t)
        np.testing.assert_allclose(P @ np.vstack([om, v1]), np.vstack([om_t, v1_t]),
                                   rtol=1e-10, atol=1e-12)  # fmt: skip
