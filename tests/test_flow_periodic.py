"""The trapezoidal rule on smooth periodic shapes (the default path of ``PotentialFlow`` for
ellipses and Fourier curves): its error estimate against the ellipse's closed form and
against the panel solver at high resolution, its fields against the panel solver's, and the
fall-back to panels where it would need too many nodes."""

from __future__ import annotations

import numpy as np
import pytest
from test_flow import rel

from hydrosleigh.flow import PotentialFlow
from hydrosleigh.flow._trapezoid import interpolate
from hydrosleigh.flow.potential import _PERIODIC, _hopeless
from hydrosleigh.model import ellipse_added_inertia
from hydrosleigh.shapes import Ellipse, FourierCurve

FOURIER = FourierCurve({1: 1.0, 0: 0.3 - 0.2j, 2: 0.1j, -2: 0.12, 3: 0.03})
_ROUNDING = 1e-14  # of the tensor's entries, relative to the largest


@pytest.mark.parametrize("axes", [(2.0, 1.0), (1.0, 1.0), (3.0, 0.5), (1.0, 0.1)])
@pytest.mark.parametrize("tol", [1e-4, 1e-7, 1e-10, 1e-13])
def test_the_estimate_bounds_the_error_against_the_closed_form(axes, tol):
    """Pessimistic at every tolerance: the estimate measures the coarser grid's error."""
    f = PotentialFlow(Ellipse(*axes), tol=tol)
    assert f.method == "trapezoidal" and f.nodes <= _PERIODIC
    err = rel(f.added_inertia(), ellipse_added_inertia(*axes, 1.0))
    assert f.error < tol
    assert err <= f.error + _ROUNDING, (f.nodes, err, f.error)
    assert abs(f.centre_of_circulation) <= f.error + _ROUNDING  # the centre, by symmetry


def test_a_fourier_curve_against_the_panel_solver():
    """Tensor and centre of circulation against panels of 2048 nodes (a different
    discretisation, its own estimate below 1e-13), within the trapezoidal estimate."""
    f, ref = PotentialFlow(FOURIER, tol=1e-8), PotentialFlow(FOURIER, nodes=2048)
    assert ref.error < 1e-13 and f.error < 1e-8
    assert f.method == "trapezoidal" and ref.method == "panels"
    assert rel(f.added_inertia(), ref.added_inertia()) <= f.error + ref.error + _ROUNDING
    size = FOURIER.size
    assert abs(f.centre_of_circulation - ref.centre_of_circulation) / size <= f.error + 1e-14
    g = PotentialFlow(FOURIER)  # the default, 1e-10
    assert rel(g.added_inertia(), ref.added_inertia()) <= g.error + ref.error + _ROUNDING


@pytest.mark.parametrize("shape", [Ellipse(2.0, 1.0), FOURIER], ids=["ellipse", "fourier"])
def test_fields_next_to_the_body_agree_with_the_panel_solver(shape):
    """Every field, the force and a point vortex's flow, from the trapezoidal density carried
    to panels, against the panel solver at 2048 nodes, from 1e-4 of the size off the body
    (where the velocity of the reference itself moves by 5e-9 from 512 to 2048 nodes)."""
    f, ref = PotentialFlow(shape), PotentialFlow(shape, nodes=2048)
    rim = shape.outline(64)
    xi, xi_dot, kappa = (0.3, 1.0, -0.5), (0.1, 0.2, 0.3), 0.7
    for ring, slope in [(1.0001, 1e-7), (1.01, 1e-9), (1.5, 1e-9)]:
        a, b = f.field(rim * ring, xi, kappa, xi_dot), ref.field(rim * ring, xi, kappa, xi_dot)
        for name, bound in [("potential", 1e-10), ("stream_function", 1e-10),
                            ("velocity", slope), ("pressure", slope)]:  # fmt: skip
            assert np.abs(getattr(a, name) - getattr(b, name)).max() < bound, (ring, name)
    assert f.inside(0.1 * rim).all() and np.isnan(f.potential(0.1 * rim, xi)).all()
    assert np.abs(f.force(xi, xi_dot, kappa) - ref.force(xi, xi_dot, kappa)).max() < 1e-10
    z = rim * 1.01
    (w, u), (w_ref, u_ref) = f.vortex_flow(z, 2.5 + 0.5j), ref.vortex_flow(z, 2.5 + 0.5j)
    assert np.abs(w - w_ref).max() < 1e-10 and np.abs(u - u_ref).max() < 1e-9


def test_a_thin_ellipse_falls_back_to_panels():
    """Ellipse(1, 0.01) would need thousands of trapezoidal nodes: the estimates do not fall
    yet at 128, and the panels, which grade towards the tips, take over."""
    f = PotentialFlow(Ellipse(1.0, 0.01))
    assert f.method == "panels" and f.nodes > _PERIODIC
    assert rel(f.added_inertia(), ellipse_added_inertia(1.0, 0.01, 1.0)) <= f.error + 1e-13


def test_the_extrapolation_gives_up_only_where_the_estimates_cannot_reach_tol():
    # falling geometrically in N: from 2.2e-2 and 3.6e-5 the next is about 1e-10
    assert not _hopeless([2.2e-2, 3.6e-5], 1e-10, 1)
    assert _hopeless([2.2e-2, 3.6e-5], 1e-12, 1)
    assert not _hopeless([2.2e-2, 3.6e-5], 1e-12, 2)
    assert _hopeless([0.38, 0.7], 1e-10, 3)  # not falling yet
    assert not _hopeless([0.38], 1e-10, 3)  # one estimate: no trend


def test_the_carrying_panels_stop_at_rounding_and_within_max_nodes():
    """At tol 1e-12 the Legendre tails of the panels that carry the density floor at rounding
    (1.5e-11 at 256 nodes, 4e-15 at 512, 1e-15 beyond): they stop there, not at the memory
    budget (4096), and ``max_nodes`` bounds them; the fields agree within the 256 panels'
    tail."""
    shape = Ellipse(2.0, 1.0)
    f, capped = PotentialFlow(shape, tol=1e-12), PotentialFlow(shape, tol=1e-12, max_nodes=256)
    assert f._density.solver.panels.size <= 1024
    assert capped._density.solver.panels.size <= 256
    z = shape.outline(32) * 1.5
    (w, u), (w_cap, u_cap) = f.vortex_flow(z, 2.5 + 0.5j), capped.vortex_flow(z, 2.5 + 0.5j)
    assert np.abs(w - w_cap).max() < 1e-9 and np.abs(u - u_cap).max() < 1e-9


def test_interpolate_splits_the_nyquist_mode_of_complex_values():
    """``(-1)^j`` is ``cos(pi N s)``: 1 at the nodes, 0 half way; a complex trigonometric
    polynomial with a Nyquist term, between the nodes (one column and two)."""
    n = 16
    s = np.arange(n) / n
    nyquist = interpolate((-1.0 + 0j) ** np.arange(n), np.array([0.0, 0.5 / n, 1.5 / n]))
    assert np.abs(nyquist - [1.0, 0.0, 0.0]).max() < 1e-14

    def f(s):
        return (
            np.exp(6j * np.pi * s)
            + 0.5j * np.exp(-10j * np.pi * s)
            + (0.3 - 0.4j) * np.cos(np.pi * n * s)
        )

    t = np.linspace(0.0, 1.0, 41) + 0.3 / n
    assert np.abs(interpolate(f(s), t) - f(t)).max() < 1e-13
    both = interpolate(np.column_stack([f(s), np.conj(f(s))]), t)
    assert np.abs(both - np.column_stack([f(t), np.conj(f(t))])).max() < 1e-13
