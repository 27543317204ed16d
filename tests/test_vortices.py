"""Free point vortices with the body: N = 0, Foppl's equilibrium, conservation, reversibility,
events and bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from hydrosleigh import Sleigh, State, simulate
from hydrosleigh.dynamics import PointVortices
from hydrosleigh.dynamics._vortex_kernels import invariants, rhs
from hydrosleigh.flow.conformal import ConformalMap
from hydrosleigh.model import Body
from hydrosleigh.shapes import Ellipse, FourierCurve, JoukowskiFoil

TIGHT = {"rtol": 1e-12, "atol": 1e-14}
ELLIPSE = Body.from_mass(Ellipse(1.5, 0.8), density=1.0, contact=(0.3, 0.1), angle=0.2)
CIRCLE = Body.from_mass(Ellipse(1.0, 1.0), density=1.0)
START = {"constrained": (0.3, 0.8, 0.1, 0.2, -0.1),
         "chaplygin-lamb": State(0.3, 0.8, 0.1, 0.2, -0.1, v2=0.2)}  # fmt: skip


def drift(q: np.ndarray) -> float:
    return float(np.abs(q - q[0]).max() / abs(q[0]))


def state_of(sleigh, vortices, velocity, pose=(0.0, 0.0, 0.0)) -> np.ndarray:
    """The solver's state: impulses, pose, vortices in the circle plane."""
    zeta = vortices.circle_plane(pose)
    mu = sleigh.tensor @ np.asarray(velocity, float)
    return np.concatenate([mu, pose, np.column_stack([zeta.real, zeta.imag]).ravel()])


FOIL = Body.from_mass(JoukowskiFoil(complex(-0.1, 0.05)), density=1.0, contact=(0.2, 0.0),
                     angle=0.1)  # fmt: skip


@pytest.mark.parametrize("body", [ELLIPSE, FOIL], ids=["ellipse", "foil"])
@pytest.mark.parametrize("system", ["constrained", "chaplygin-lamb"])
def test_no_vortices_is_the_sleigh(system, body):
    """N = 0: the same trajectory as the library's equations, to 1e-11."""
    s = Sleigh.from_body(body, kappa=0.7)
    t = np.linspace(0.0, 30.0, 301)
    none = PointVortices.around(body, np.empty((0, 2)), [])
    a = simulate(s, START[system], (0.0, 30.0), system=system, t_eval=t, **TIGHT)
    b = simulate(s, START[system], (0.0, 30.0), system=system, t_eval=t, vortices=none, **TIGHT)
    for name in ("omega", "v1", "v2", "theta", "x", "y"):
        np.testing.assert_allclose(getattr(b, name), getattr(a, name), rtol=0, atol=1e-11)
    if system == "constrained":
        np.testing.assert_allclose(b.fin_force, a.fin_force, rtol=0, atol=1e-11)
    assert b.extra["vortex_x"].shape == (0, t.size)


@pytest.mark.parametrize("fin", [False, True])
def test_foppl_pair_is_a_relative_equilibrium(fin):
    """The Foppl pair behind a cylinder in a stream U, r^2 - a^2 = 2 r y,
    Gamma = -4 pi U y (1 - a^4/r^4), rides with the free cylinder moving at -U: the
    impulses and the vortices' circle-plane positions are at rest, the body moves at -U."""
    a, U = 1.0, 0.7
    s = Sleigh.from_body(Body.from_mass(Ellipse(a, a), density=2.0))
    for r in (1.3, 2.0, 4.0):
        y = (r * r - a * a) / (2 * r)
        x, gamma = math.sqrt(r * r - y * y), -4 * math.pi * U * y * (1 - a**4 / r**4)
        v = PointVortices.around(CIRCLE, [[x, y], [x, -y]], [gamma, -gamma])
        dy = rhs(0.0, state_of(s, v, (0.0, -U, 0.0)), *v.arguments(s, fin))
        expected = np.zeros_like(dy)
        expected[4] = -U
        assert np.abs(dy - expected).max() < 8 * np.finfo(float).eps * U * abs(s.tensor).max()
        # off the curve it is no equilibrium: the test can fail
        v = PointVortices.around(CIRCLE, [[x, 1.1 * y], [x, -1.1 * y]], [gamma, -gamma])
        moved = rhs(0.0, state_of(s, v, (0.0, -U, 0.0)), *v.arguments(s, fin))
        assert np.abs(moved[6:]).max() > 1e-3


def test_circle_and_one_vortex_is_integrable():
    """A circle with one vortex and no fin: the impulses and the energy stay constant, the
    spin is constant (no torque about the centre), and the vortex's motion relative to the
    body is periodic: with the spin, two frequencies."""
    s = Sleigh.from_body(CIRCLE, kappa=0.5)
    v = PointVortices.around(CIRCLE, [[1.6, 0.3]], [4.0])
    args = v.arguments(s, False)

    def farthest(t, y):  # d|zeta|^2/dt: zero where the vortex is farthest from the centre
        dz = rhs(t, y, *args)
        return y[6] * dz[6] + y[7] * dz[7]

    farthest.direction = -1
    tr = simulate(s, State(0.2, 0.3, 0.0, 0.0, 0.0, v2=-0.1), (0.0, 100.0), system="chaplygin-lamb",
                  vortices=v, events=[farthest], rtol=1e-14, atol=1e-15)  # fmt: skip
    for name in ("energy", "impulse_x", "impulse_y", "angular_impulse"):
        assert drift(tr.extra[name]) < 1e-12, name
    assert np.ptp(tr.omega) < 1e-12
    periods = np.diff(tr.events["farthest"])
    assert periods.size >= 4 and np.ptp(periods) < 1e-9 * periods.mean()


@pytest.mark.parametrize("system", ["constrained", "chaplygin-lamb"])
def test_conservation_any_body(system):
    """An off-centre, turned fin on an ellipse with circulation and three vortices: energy
    conserved with and without the fin, the impulses without it, v2 = 0 with it."""
    s = Sleigh.from_body(ELLIPSE, kappa=0.7)
    v = PointVortices.around(ELLIPSE, [[3.0, 1.0], [-2.0, 2.5], [0.5, -2.2]], [1.3, -0.8, 0.5])
    tr = simulate(s, START[system], (0.0, 40.0), system=system, vortices=v, **TIGHT)
    assert tr.t[-1] == 40.0 and not any(t.size for t in tr.events.values())
    assert drift(tr.extra["energy"]) < 1e-10
    if system == "constrained":
        assert np.abs(tr.v2).max() < 1e-12 and np.abs(tr.fin_force).max() > 1e-2
        assert "impulse_x" not in tr.extra
    else:
        for name in ("impulse_x", "impulse_y", "angular_impulse"):
            assert drift(tr.extra[name]) < 1e-10, name
    assert np.abs(tr.extra["vortex_x"][:, -1] - v.positions[:, 0]).max() > 0.1  # they move


def test_the_ellipse_by_its_closed_form_and_by_the_general_map_moves_alike():
    """The ellipse's closed-form map and Wegmann's map of the same curve given as a Fourier
    series (hydrosleigh.flow.conformal) give the same motion."""
    s = Sleigh.from_body(ELLIPSE, kappa=0.7)
    curve = FourierCurve([[1, 1.15, 0.0], [-1, 0.35, 0.0]])  # x = 1.5 cos t, y = 0.8 sin t
    runs = []
    for boundary in (ConformalMap.ellipse(1.5, 0.8), ConformalMap.from_shape(curve)):
        v = PointVortices.around(ELLIPSE, [[3.0, 1.0], [-2.0, 2.5]], [1.3, -0.8],
                                 boundary=boundary)  # fmt: skip
        runs.append(simulate(s, START["constrained"], (0.0, 20.0), system="constrained",
                             vortices=v, t_eval=np.linspace(0.0, 20.0, 41), **TIGHT))  # fmt: skip
    a, b = runs
    for name in ("omega", "v1", "theta", "x", "y"):
        np.testing.assert_allclose(getattr(b, name), getattr(a, name), rtol=0, atol=1e-10)
    np.testing.assert_allclose(b.extra["vortex_x"], a.extra["vortex_x"], rtol=0, atol=1e-10)


def test_conservation_around_a_foil():
    """A Joukowski foil (its map a Laurent series of hundreds of terms) with an off-centre
    fin, circulation and a vortex, without the fin: energy and impulses conserved."""
    body = FOIL
    v = PointVortices.around(body, [[2.5, 1.0]], [1.0])
    assert v.boundary.coefficients.size > 100
    tr = simulate(Sleigh.from_body(body, kappa=0.3), State(0.2, 0.5, 0.0, 0.0, 0.0, v2=0.1),
                  (0.0, 20.0), system="chaplygin-lamb", vortices=v, **TIGHT)  # fmt: skip
    for name in ("energy", "impulse_x", "impulse_y", "angular_impulse"):
        assert drift(tr.extra[name]) < 1e-10, name


def test_energy_over_a_thousand_time_units():
    s = Sleigh.from_body(ELLIPSE, kappa=0.7)
    v = PointVortices.around(ELLIPSE, [[3.0, 1.0], [-2.0, 2.5]], [1.3, -0.8])
    tr = simulate(s, START["constrained"], (0.0, 1000.0), system="constrained", vortices=v,
                  t_eval=np.linspace(0.0, 1000.0, 2001), **TIGHT)  # fmt: skip
    assert tr.t[-1] == 1000.0
    assert drift(tr.extra["energy"]) <= 1e-10


@pytest.mark.parametrize("system", ["constrained", "chaplygin-lamb"])
def test_time_reversal_returns_to_the_start(system):
    s = Sleigh.from_body(ELLIPSE, kappa=0.7)
    v = PointVortices.around(ELLIPSE, [[3.0, 1.0], [-2.0, 2.5]], [1.3, -0.8])
    there = simulate(s, START[system], (0.0, 20.0), system=system, vortices=v, **TIGHT)
    end = State(there.omega[-1], there.v1[-1], there.theta[-1], there.x[-1], there.y[-1],
                v2=there.v2[-1] if system == "chaplygin-lamb" else 0.0)  # fmt: skip
    back_v = PointVortices.around(
        ELLIPSE, np.column_stack([there.extra["vortex_x"][:, -1], there.extra["vortex_y"][:, -1]]),
        v.strengths)  # fmt: skip
    back = simulate(s, end, (20.0, 0.0), system=system, vortices=back_v, **TIGHT)
    start = State(*START[system]) if system == "constrained" else START[system]
    got = [back.omega[-1], back.v1[-1], back.theta[-1], back.x[-1], back.y[-1]]
    np.testing.assert_allclose(got, [start.omega, start.v1, start.theta, start.x, start.y],
                               atol=1e-8)  # fmt: skip
    np.testing.assert_allclose(back.extra["vortex_x"][:, -1], v.positions[:, 0], atol=1e-8)
    np.testing.assert_allclose(back.extra["vortex_y"][:, -1], v.positions[:, 1], atol=1e-8)


def test_a_vortex_at_the_wall_stops_the_run_with_an_event():
    """A vortex pair driven into a heavy cylinder at rest comes within half its width of the
    wall: the run stops at the named event, the samples are finite."""
    s = Sleigh.from_body(Body.from_mass(Ellipse(1.0, 1.0), density=100.0))
    v = PointVortices.around(CIRCLE, [[3.0, 0.15], [3.0, -0.15]], [-3.0, 3.0], min_distance=0.25)
    tr = simulate(s, State(0.0, 0.0, 0.0, 0.0, 0.0, v2=0.0), (0.0, 50.0), system="chaplygin-lamb",
                  vortices=v, **TIGHT)  # fmt: skip
    assert tr.events["vortex_near_boundary"].size == 1 and tr.t[-1] < 50.0
    gap = np.hypot(tr.extra["vortex_x"][:, -1] - tr.x[-1], tr.extra["vortex_y"][:, -1] - tr.y[-1])
    np.testing.assert_allclose(gap.min(), 1.25, rtol=1e-6)
    assert all(np.all(np.isfinite(a)) for a in (tr.omega, tr.v1, tr.extra["vortex_x"]))


def test_two_vortices_meeting_stop_the_run_with_an_event():
    s = Sleigh.from_body(CIRCLE)
    v = PointVortices.around(CIRCLE, [[3.0, 0.0], [3.5, 0.0], [3.25, 2.0]], [1.0, 1.0, -6.0],
                             min_distance=0.45)  # fmt: skip
    tr = simulate(s, State(0.0, 0.0, 0.0, 0.0, 0.0, v2=0.0), (0.0, 50.0), system="chaplygin-lamb",
                  vortices=v, **TIGHT)  # fmt: skip
    assert tr.events["vortex_collision"].size == 1 and tr.t[-1] < 50.0
    z = tr.extra["vortex_x"][:, -1] + 1j * tr.extra["vortex_y"][:, -1]
    assert abs(min(abs(z[0] - z[1]), abs(z[0] - z[2]), abs(z[1] - z[2])) - 0.45) < 1e-6


# ---- bad input ----------------------------------------------------------------------------
inside = st.tuples(st.floats(0.0, 1.0), st.floats(-math.pi, math.pi))


@given(inside)
def test_a_vortex_inside_or_on_the_body_is_refused(where):
    radius, angle = where
    p = [1.5 * radius * math.cos(angle), 0.8 * radius * math.sin(angle)]
    v = PointVortices.around(Body.from_mass(Ellipse(1.5, 0.8), density=1.0), [[5.0, 0.0], p],
                             [1.0, 2.0])  # fmt: skip
    with pytest.raises(ValueError, match=r"positions: vortex 1 .* (inside the body|boundary)"):
        v.circle_plane((0.0, 0.0, 0.0))
    s = Sleigh.from_body(ELLIPSE)
    with pytest.raises(ValueError, match="positions: vortex 1"):
        simulate(s, (0.0, 1.0, 0.0, 0.0, 0.0), (0.0, 1.0), system="constrained", vortices=v)


@given(st.floats(-10, 10), st.floats(-10, 10))
def test_two_vortices_at_one_point_are_refused(x, y):
    with pytest.raises(ValueError, match="positions: vortices 0 and 2"):
        PointVortices.around(CIRCLE, [[x, y], [x + 5, y], [x, y]], [1.0, 1.0, 1.0])


@given(st.sampled_from([math.nan, math.inf, -math.inf]))
def test_a_non_finite_strength_or_position_is_refused(bad):
    with pytest.raises(ValueError, match="strengths: vortex 1"):
        PointVortices.around(CIRCLE, [[3.0, 0.0], [0.0, 3.0]], [1.0, bad])
    with pytest.raises(ValueError, match="positions: vortex 0"):
        PointVortices.around(CIRCLE, [[bad, 0.0], [0.0, 3.0]], [1.0, 1.0])


@given(st.one_of(st.none(), st.floats(), st.text(max_size=3), st.sampled_from([CIRCLE.shape])))
def test_around_wants_a_body(value):
    """A shape, a number or nothing where the body belongs: a TypeError that names it."""
    with pytest.raises(TypeError, match=r"body must be a hydrosleigh\.model\.Body"):
        PointVortices.around(value, [[3.0, 0.0]], [1.0])


def test_shapes_and_systems_are_checked():
    with pytest.raises(ValueError, match="positions must have shape"):
        PointVortices.around(CIRCLE, [[3.0, 0.0]], [1.0, 2.0])
    with pytest.raises(TypeError, match="strengths"):
        PointVortices.around(CIRCLE, [[3.0, 0.0]], ["a"])
    with pytest.raises(ValueError, match="min_distance"):
        PointVortices.around(CIRCLE, [[3.0, 0.0]], [1.0], min_distance=-1.0)
    with pytest.raises(TypeError, match="boundary must be an ExteriorMap"):
        PointVortices.around(CIRCLE, [[3.0, 0.0]], [1.0], boundary=[1.0, 0.0])
    v = PointVortices(ConformalMap.circle(1.0), [[3.0, 0.0]], [1.0])
    s = Sleigh.from_body(CIRCLE)
    for system, method in (("reduced", "DOP853"), ("kirchhoff", "DOP853"),
                           ("constrained", "compiled")):  # fmt: skip
        with pytest.raises(ValueError, match="vortices: need system"):
            simulate(s, (0.0, 1.0, 0.0, 0.0, 0.0), (0.0, 1.0), system=system, method=method,
                     vortices=v)  # fmt: skip
    with pytest.raises(TypeError, match="vortices must be PointVortices"):
        simulate(s, (0.0, 1.0, 0.0, 0.0, 0.0), (0.0, 1.0), system="constrained", vortices=[1])


def test_the_strengths_scale_out():
    """Every circulation times ``s`` (the vortices' and ``kappa``) and the velocities times
    ``s``: the same motion ``s`` times faster (the field is homogeneous), the energy times
    ``s^2``; so a map over energies and strengths is one over ``E / Gamma^2``."""
    fields, energies = [], []
    for scale in (1.0, 2.5):
        s = Sleigh.from_body(ELLIPSE, kappa=0.7 * scale)
        v = PointVortices.around(ELLIPSE, [[3.0, 1.0], [-2.0, 2.5]], [1.3 * scale, -0.8 * scale])
        y = state_of(s, v, scale * np.array([0.3, 0.8, 0.1]), pose=(0.2, 0.5, -0.3))
        args = v.arguments(s, True)
        fields.append(rhs(0.0, y, *args))
        energies.append(invariants(y[:, None], *args)[0, 0])
    a, b = fields
    np.testing.assert_allclose(b[:3], 2.5**2 * a[:3], rtol=1e-13, atol=0)
    np.testing.assert_allclose(b[3:], 2.5 * a[3:], rtol=1e-13, atol=1e-15)
    assert abs(energies[1] - 2.5**2 * energies[0]) < 1e-13 * abs(energies[1])


def _lorenz(t, u):
    return np.array([10.0 * (u[1] - u[0]), u[0] * (28.0 - u[2]) - u[1],
                     u[0] * u[1] - 8.0 / 3.0 * u[2]])  # fmt: skip


def test_the_lyapunov_estimate_on_known_cases():
    """Benettin's estimate: the Lorenz attractor's largest exponent 0.9056 (within the
    finite-time spread at T = 100), the same from both separations; a pendulum's (regular,
    exponent 0) falls below log(T) / T."""
    from hydrosleigh.dynamics.lyapunov import largest_lyapunov

    times, est = largest_lyapunov(_lorenz, [1.0, 1.0, 20.0], (), 100.0, step=1.0,
                                  rtol=1e-10, atol=1e-10)  # fmt: skip
    assert np.all(np.abs(est[:, -1] - 0.9056) < 0.1) and np.ptp(est[:, -1]) < 1e-3
    pendulum = lambda t, u: np.array([u[1], -math.sin(u[0])])  # noqa: E731
    times, est = largest_lyapunov(pendulum, [1.0, 0.0], (), 500.0)
    assert times[-1] == 500.0 and np.all(est[:, -1] < math.log(500.0) / 500.0)
    assert np.all(est[:, -1] < est[:, 9] / 2.5)  # T = 100 to 500: falling like log(T) / T
    with pytest.raises(ValueError, match="t_final must be at least step"):
        largest_lyapunov(pendulum, [1.0, 0.0], (), 5.0)


def test_the_fin_off_the_centre_makes_circle_and_vortex_chaotic():
    """docs/vortex_sections.py: the unit circle with one vortex (6 at 1.9 from the centre,
    E = -0.6). The fin at (0.5, 0): the exponent's estimate stays near 0.05 from T = 250 to
    500 and the gap grows by e^12 over [250, 500]; the fin at the centre (integrable): the
    estimate falls like log(T) / T and the gap grows by about 2 there (a power of t)."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "docs" / "vortex_sections.py"
    spec = importlib.util.spec_from_file_location("vortex_sections", path)
    sections = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(sections)
    growth = {}
    for d in (0.5, 0.0):
        times, est = sections.lyapunov(1.9 - d, -0.6, 500.0, (d, 0.0))
        assert times[24] == 250.0  # both separations agree:
        assert np.ptp(est[:, -1]) < 0.01 * est[:, -1].max()
        growth[d] = est[0, -1] * 500.0 - est[0, 24] * 250.0  # log of the gap's growth
        if d:
            assert est[0, -1] > 0.03 and abs(est[0, -1] / est[0, 24] - 1.0) < 0.25
        else:
            assert est[0, -1] < 0.4 * est[0, 9]  # T = 100 to 500
    assert growth[0.5] > 8.0 and growth[0.0] < 3.0


@given(name=st.sampled_from(["y0", "t_final", "step", "separations"]),
       value=st.one_of(st.floats(max_value=0.0), st.sampled_from([math.inf, math.nan]),
                       st.text(max_size=3), st.just([])))  # fmt: skip
def test_hostile_lyapunov_input_is_refused_by_name(name, value):
    """Non-finite, non-positive, empty or non-numeric: an error naming the parameter."""
    from hydrosleigh.dynamics.lyapunov import largest_lyapunov

    if name == "y0" and isinstance(value, float) and math.isfinite(value):
        value = [value, math.nan]  # a finite start is valid, whatever its sign
    kwargs = {"y0": [1.0, 0.0], "t_final": 20.0, "step": 10.0, "separations": (1e-8,)}
    kwargs[name] = value
    with pytest.raises((ValueError, TypeError), match=name):
        largest_lyapunov(lambda t, u: -u, kwargs.pop("y0"), (), kwargs.pop("t_final"), **kwargs)
