"""Thomson's n-gon around a free circular cylinder (Kurakin-Ostrovskaya 2022): the relative
equilibrium and its domains of linear stability in the plane of the mass a and q = R^2/R0^2."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

from hydrosleigh.dynamics.thomson import thomson_polygon, thomson_spectrum, thomson_stable

Q = np.linspace(0.005, 0.995, 100)


def intervals(n: int, a: float, qs=Q) -> int:
    """The number of maximal runs of linearly stable samples along ``qs`` at mass ``a``."""
    stable = np.array([thomson_stable(n, q, a) for q in qs], dtype=int)
    return int(np.count_nonzero(np.diff(np.r_[0, stable]) == 1))


@pytest.mark.parametrize("n", [2, 3, 7])
def test_the_polygon_is_a_relative_equilibrium(n):
    """The field in the turning frame vanishes at the polygon, and not off it."""
    omega, u, g = thomson_polygon(n, 0.3, 5.0)
    assert omega != 0.0 and np.abs(g(u)).max() < 1e-15
    moved = u.copy()
    moved[2] *= 1.01
    assert np.abs(g(moved)).max() > 1e-5


def test_spectrum_is_hamiltonian():
    """The eigenvalues come in pairs lambda, -lambda (the system is Hamiltonian)."""
    ev = thomson_spectrum(4, 0.5, 2.0)
    # matched one to one by distance: sorting would order the real parts of about 1e-10 the
    # differences leave where the pairs are imaginary, which move with the rounding
    cost = np.abs(ev[:, None] + ev[None, :])
    assert cost[linear_sum_assignment(cost)].max() < 1e-6
    assert np.abs(ev.real).max() > 0.1  # this one is unstable


@pytest.mark.parametrize("n", range(2, 9))
def test_stability_domains(n):
    """Two domains for n = 2, 3, one for 4 <= n <= 6, none for n >= 7: a heavy cylinder
    (a = 1e4) has one interval of stable q for n <= 6; the band 1 <= a <= 10 is unstable for
    every n and q; below it, a second domain for n = 2 (a = 0.01) and n = 3 (a thin strip,
    crossed at a = 0.1), none for n >= 4."""
    assert intervals(n, 1e4) == (1 if n <= 6 else 0)
    for a in (1.0, 10.0):
        assert intervals(n, a) == 0
    if n == 2:
        assert intervals(n, 0.01) == 1
    elif n == 3:
        assert intervals(n, 0.1, np.linspace(0.15, 0.30, 76)) == 1
        assert intervals(n, 0.01) == 0
    else:
        for a in (0.01, 0.1, 0.3):
            assert intervals(n, a) == 0


def test_bad_parameters():
    for kwargs, match in (({"n": 1}, "n must be >= 2"), ({"q": 1.0}, "q = R"),
                          ({"a": -1.0}, "a")):  # fmt: skip
        args = {"n": 3, "q": 0.3, "a": 1.0} | kwargs
        with pytest.raises(ValueError, match=match):
            thomson_stable(**args)


def test_fixed_cylinder_is_havelocks_problem():
    """a = inf holds the cylinder: the polygon is stable from far away (small q) up to one
    critical q for 2 <= n <= 6 (Havelock 1931), and not for n = 7 away from the plane limit."""
    for n, critical in ((2, 0.1485), (3, 0.2737), (4, 0.3081), (5, 0.3346), (6, 0.296)):
        assert thomson_stable(n, 0.01, np.inf) and thomson_stable(n, critical - 2e-3, np.inf)
        assert not thomson_stable(n, critical + 2e-3, np.inf)
    assert intervals(7, np.inf, np.linspace(0.01, 0.99, 50)) == 0
