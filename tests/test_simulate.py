"""simulate() and Trajectory: conservation laws, events, dense output, validation, motion."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import REFERENCE, rotation, sleighs, velocity
from hypothesis import given

from hydrosleigh import Sleigh, State, simulate
from hydrosleigh.dynamics import reduced_rhs

TIGHT = {"method": "DOP853", "rtol": 1e-12, "atol": 1e-14}


def full_energy(traj) -> np.ndarray:
    """H = xi^T I xi / 2 from the trajectory's (omega, v1, v2)."""
    xi = np.vstack([traj.omega, traj.v1, traj.v2])
    return 0.5 * np.einsum("in,ij,jn->n", xi, traj.sleigh.tensor, xi)


def impulses(traj) -> np.ndarray:
    return traj.sleigh.tensor @ np.vstack([traj.omega, traj.v1, traj.v2])


def rel_drift(q: np.ndarray) -> float:
    return float(np.abs(q - q[0]).max() / max(abs(q[0]), np.finfo(float).tiny))


# ---- conservation ----------------------------------------------------------------------------
@pytest.mark.parametrize("system", ["reduced", "constrained"])
def test_energy_conserved(reference_sleigh, system):
    tr = simulate(reference_sleigh, (0.0, 0.8), (0.0, 50.0), system=system, **TIGHT)
    assert tr.t[-1] == 50.0
    assert rel_drift(tr.energy) < 1e-11
    if system == "constrained":
        assert np.abs(tr.v2).max() < 1e-12
        assert tr.fin_force is not None and np.all(np.isfinite(tr.fin_force))
        assert np.abs(tr.fin_force).max() > 1e-3  # the fin does push


def test_kirchhoff_integrals(reference_sleigh):
    """Kirchhoff: H, |p| and the spatial impulse (R_theta p, k + x ^ R_theta p) conserved."""
    tr = simulate(
        reference_sleigh,
        State(0.3, 0.8, 0.4, 1.0, -0.5, v2=-0.6),
        (0, 50),
        system="kirchhoff",
        **TIGHT,
    )
    mu = impulses(tr)
    assert rel_drift(full_energy(tr)) < 1e-11
    assert rel_drift(np.hypot(mu[1], mu[2])) < 1e-11
    c, s = np.cos(tr.theta), np.sin(tr.theta)
    P = np.vstack([c * mu[1] - s * mu[2], s * mu[1] + c * mu[2]])
    K = mu[0] + tr.x * P[1] - tr.y * P[0]
    scale = np.abs(mu).max() * max(1.0, np.abs([tr.x, tr.y]).max())
    assert np.abs(P - P[:, :1]).max() < 1e-10 * scale
    assert np.abs(K - K[0]).max() < 1e-10 * scale


def chaplygin_lamb_integrals(tr) -> np.ndarray:
    """Spatial integrals with circulation (derived in docs/errata.md, E4):

    C = R_theta p - kappa rho J x + rho J R_theta (alpha, beta),
    K = k + x ^ R_theta p + rho x . R_theta (alpha, beta) - kappa rho |x|^2 / 2,
    with J the +90 degree rotation and a ^ b = a1 b2 - a2 b1.
    """
    sl = tr.sleigh
    mu = impulses(tr)
    c, s = np.cos(tr.theta), np.sin(tr.theta)
    P = np.vstack([c * mu[1] - s * mu[2], s * mu[1] + c * mu[2]])
    a = np.vstack([c * sl.alpha - s * sl.beta, s * sl.alpha + c * sl.beta])  # R_theta (alpha, beta)
    x = np.vstack([tr.x, tr.y])
    kr = sl.kappa * sl.rho
    C1 = P[0] + kr * x[1] - sl.rho * a[1]
    C2 = P[1] - kr * x[0] + sl.rho * a[0]
    K = mu[0] + x[0] * P[1] - x[1] * P[0] + sl.rho * (x * a).sum(0) - 0.5 * kr * (x * x).sum(0)
    return np.vstack([C1, C2, K]), P


def test_chaplygin_lamb_integrals(reference_sleigh):
    """Chaplygin-Lamb: H conserved; the spatial impulse R_theta p is NOT, but C and K are."""
    tr = simulate(
        reference_sleigh, State(0.3, 0.8, 0.4, 1.0, -0.5, v2=-0.6), (0, 50),
        system="chaplygin-lamb", **TIGHT,
    )  # fmt: skip
    assert rel_drift(full_energy(tr)) < 1e-11
    q, P = chaplygin_lamb_integrals(tr)
    scale = np.abs(q).max()
    assert np.abs(q - q[:, :1]).max() < 1e-10 * scale
    assert np.abs(P - P[:, :1]).max() > 0.1  # circulation changes the spatial momentum


@given(sl=sleighs())
def test_chaplygin_lamb_integrals_over_parameter_signs(sl):
    tr = simulate(
        sl, State(0.5, -0.4, 0.0, 0.2, 0.1, v2=0.3), (0, 5), system="chaplygin-lamb", **TIGHT
    )
    q, _ = chaplygin_lamb_integrals(tr)
    assert np.abs(q - q[:, :1]).max() < 1e-9 * max(1.0, np.abs(q).max())
    assert rel_drift(full_energy(tr)) < 1e-10


def test_trajectory_energy_is_total_energy_for_unconstrained_systems(reference_sleigh):
    tr = simulate(
        reference_sleigh, State(0.3, 0.8, v2=-0.6), (0, 10), system="chaplygin-lamb", **TIGHT
    )
    np.testing.assert_allclose(tr.energy, full_energy(tr), rtol=1e-12)


def test_constrained_and_reduced_simulations_agree(reference_sleigh):
    t = np.linspace(0, 50, 201)
    a = simulate(reference_sleigh, (0.0, 0.8, 0.3, 1.0, 2.0), (0, 50), t_eval=t, **TIGHT)
    b = simulate(
        reference_sleigh,
        (0.0, 0.8, 0.3, 1.0, 2.0),
        (0, 50),
        t_eval=t,
        system="constrained",
        **TIGHT,
    )
    for name in ("omega", "v1", "theta", "x", "y"):
        np.testing.assert_allclose(
            getattr(a, name), getattr(b, name), rtol=0, atol=1e-9, err_msg=name
        )


# ---- motion on the plane: relative equilibria ------------------------------------------------
@pytest.mark.parametrize("omega", [0.7, -0.7], ids=["omega>0", "omega<0"])
@pytest.mark.parametrize("alpha", [-0.9, 0.9], ids=["alpha<0", "alpha>0"])
def test_relative_equilibrium_circles_counterclockwise_iff_omega_positive(omega, alpha):
    """Points of ell are uniform circles of radius |v1/omega|, traversed COUNTER-clockwise
    when omega > 0 (theta' = omega, theta measured counter-clockwise)."""
    sl = Sleigh(**{**REFERENCE, "alpha": alpha})
    v1 = -(sl.L1 * omega + sl.rho_alpha) / sl.Z
    period = 2 * math.pi / abs(omega)
    t = np.linspace(0, period, 401)
    tr = simulate(sl, (omega, v1, 0.4, 0.0, 0.0), (0, period), t_eval=t, **TIGHT)
    np.testing.assert_allclose(tr.omega, omega, rtol=1e-12)
    np.testing.assert_allclose(tr.v1, v1, rtol=1e-12)
    # centre of the circle: x + (v1/omega) J e(theta) at t = 0
    centre = np.array([0.0, 0.0]) + v1 / omega * np.array([-math.sin(0.4), math.cos(0.4)])
    radius = np.hypot(tr.x - centre[0], tr.y - centre[1])
    np.testing.assert_allclose(radius, abs(v1 / omega), rtol=1e-10)
    # signed area (shoelace) > 0 <=> counter-clockwise; the samples are the vertices of a
    # regular n-gon inscribed in the circle, of area n R^2 sin(2 pi / n) / 2
    area = 0.5 * np.sum(tr.x[:-1] * tr.y[1:] - tr.x[1:] * tr.y[:-1])
    n = t.size - 1
    polygon = 0.5 * n * (v1 / omega) ** 2 * math.sin(2 * math.pi / n)
    assert area == pytest.approx(math.copysign(polygon, omega), rel=1e-9)


def test_initial_state_on_ell_stays_put(reference_sleigh):
    sl = reference_sleigh
    v1 = -(sl.L1 * 0.3 + sl.rho_alpha) / sl.Z
    tr = simulate(sl, (0.3, v1), (0, 50), **TIGHT)
    np.testing.assert_allclose(tr.omega, 0.3, rtol=0, atol=1e-13)
    np.testing.assert_allclose(tr.v1, v1, rtol=0, atol=1e-13)


def test_alpha_zero_and_degenerate_tensors_simulate(reference_sleigh):
    for change in ({"alpha": 0.0}, {"Z": 0.0}, {"L1": 0.0}, {"Z": 0.0, "L1": 0.0}):
        sl = Sleigh(**{**REFERENCE, **change})
        tr = simulate(sl, (0.2, 0.8), (0, 20), **TIGHT)
        assert rel_drift(tr.energy) < 1e-11
        con = simulate(sl, (0.2, 0.8), (0, 20), system="constrained", t_eval=tr.t, **TIGHT)
        np.testing.assert_allclose(con.v1, tr.v1, atol=1e-9)


# ---- Trajectory API --------------------------------------------------------------------------
@pytest.fixture
def traj(reference_sleigh):
    return simulate(reference_sleigh, (0.0, 0.8, 0.1, -1.0, 0.5), (0, 20), **TIGHT)


def test_dense_output_matches_t_eval_samples(reference_sleigh, traj):
    t = np.linspace(0, 20, 57)
    sampled = simulate(reference_sleigh, (0.0, 0.8, 0.1, -1.0, 0.5), (0, 20), t_eval=t, **TIGHT)
    np.testing.assert_array_equal(sampled.t, t)
    dense = traj.evaluate(t)
    assert dense.shape == (5, t.size)
    for i, name in enumerate(("omega", "v1", "theta", "x", "y")):
        np.testing.assert_allclose(dense[i], getattr(sampled, name), rtol=0, atol=1e-10)
    with pytest.raises(ValueError, match="span"):
        traj.evaluate([25.0])


def test_dense_output_of_unreduced_systems(reference_sleigh):
    tr = simulate(reference_sleigh, (0.2, 0.8), (0, 10), system="constrained", **TIGHT)
    np.testing.assert_allclose(tr.evaluate(tr.t)[1], tr.v1, rtol=0, atol=1e-12)
    nodense = simulate(reference_sleigh, (0.2, 0.8), (0, 10), dense_output=False, **TIGHT)
    with pytest.raises(ValueError, match="dense"):
        nodense.evaluate([1.0])


def test_trajectory_arrays_are_read_only(traj):
    for name in ("t", "omega", "v1", "theta", "x", "y"):
        arr = getattr(traj, name)
        assert not arr.flags.writeable
        with pytest.raises(ValueError):
            arr[0] = 1.0
    with pytest.raises(AttributeError):
        traj.omega = np.zeros(3)
    with pytest.raises(TypeError):
        traj.stats["nfev"] = 0


def test_to_xarray(traj):
    pytest.importorskip("xarray")
    ds = traj.to_xarray()
    np.testing.assert_array_equal(ds["t"].values, traj.t)
    np.testing.assert_array_equal(ds["v1"].values, traj.v1)
    np.testing.assert_array_equal(ds["energy"].values, traj.energy)
    assert ds.attrs["alpha"] == REFERENCE["alpha"] and ds.attrs["system"] == "reduced"


def test_backwards_integration_returns_to_start(traj, reference_sleigh):
    end = [traj.omega[-1], traj.v1[-1], traj.theta[-1], traj.x[-1], traj.y[-1]]
    back = simulate(reference_sleigh, end, (20, 0), **TIGHT)
    assert back.t[0] == 20 and back.t[-1] == 0 and np.all(np.diff(back.t) < 0)
    np.testing.assert_allclose(
        [back.omega[-1], back.v1[-1], back.theta[-1], back.x[-1], back.y[-1]],
        [0.0, 0.8, 0.1, -1.0, 0.5], rtol=0, atol=1e-9,
    )  # fmt: skip
    np.testing.assert_allclose(back.evaluate([10.0]), traj.evaluate([10.0]), atol=1e-9)


def test_reduced_trajectory_solves_the_reduced_system(traj, reference_sleigh):
    """Finite differences of the dense output reproduce reduced_rhs."""
    t, h = np.linspace(1, 19, 7), 1e-4
    deriv = (traj.evaluate(t + h) - traj.evaluate(t - h)) / (2 * h)
    rhs = reduced_rhs(t, traj.evaluate(t), *reference_sleigh.reduced_args)
    np.testing.assert_allclose(deriv, rhs, rtol=0, atol=1e-7)


@pytest.mark.parametrize("system", ["reduced", "constrained"])
def test_v1_zero_events_are_zeros_of_v1(reference_sleigh, system):
    """Region I orbit from (0, 0.8) crosses v1 = 0 periodically: event times are zeros."""
    tr = simulate(
        reference_sleigh,
        (0.0, 0.8),
        (0, 50),
        system=system,
        events=["v1_zero", "omega_zero"],
        **TIGHT,
    )
    te = tr.events["v1_zero"]
    changes = np.count_nonzero(np.diff(np.sign(tr.v1)) != 0)
    assert te.size >= 2 and te.size == changes
    np.testing.assert_allclose(tr.evaluate(te)[1], 0.0, atol=1e-10)
    np.testing.assert_allclose(tr.evaluate(tr.events["omega_zero"])[0], 0.0, atol=1e-10)


# ---- bad input -------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"system": "euler"}, "system"),
        ({"method": "Euler"}, "method"),
        ({"rtol": 0.0}, "rtol"),
        ({"rtol": -1e-8}, "rtol"),
        ({"atol": 0.0}, "atol"),
        ({"t_span": (0.0, 0.0)}, "t_span"),
        ({"t_span": (0.0, math.nan)}, "t_span"),
        ({"t_span": (0.0, math.inf)}, "t_span"),
        ({"initial": (math.nan, 0.8)}, "omega"),
        ({"initial": (0.0, math.inf)}, "v1"),
        ({"initial": State(0.0, 0.8, v2=0.1)}, "v2"),
        ({"initial": State(0.0, 0.8, v2=0.1), "system": "constrained"}, "v2"),
        ({"initial": {"omega": 0.0, "v1": 0.8, "theta": math.nan}}, "theta"),
    ],
)
def test_simulate_rejects_bad_input(reference_sleigh, kwargs, match):
    args = {"initial": (0.0, 0.8), "t_span": (0.0, 1.0)}
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        simulate(reference_sleigh, args.pop("initial"), args.pop("t_span"), **args)


def test_simulate_unreduced_needs_full_sleigh():
    sl = Sleigh(2.5, 1.2, 0.4, 0.2, -0.6, 1.0, -0.9)
    with pytest.raises(ValueError, match="N"):
        simulate(sl, (0.0, 0.8), (0, 1), system="constrained")


def test_unreduced_systems_accept_v2(reference_sleigh):
    tr = simulate(
        reference_sleigh, State(0.0, 0.8, v2=0.3), (0, 1), system="chaplygin-lamb", **TIGHT
    )
    assert tr.v2[0] == pytest.approx(0.3, rel=1e-14)
    assert tr.fin_force is None


@given(sl=sleighs(), om=velocity, u=velocity)
def test_reduced_energy_conserved_over_parameter_signs(sl, om, u):
    tr = simulate(sl, (om, u), (0, 10), **TIGHT)
    h = tr.energy
    assert np.abs(h - h[0]).max() <= 1e-11 * max(h[0], 1e-3)


def test_rotation_helper_is_counterclockwise():
    np.testing.assert_allclose(rotation(math.pi / 2) @ [1.0, 0.0], [0.0, 1.0], atol=1e-16)
