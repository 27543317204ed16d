"""A swimming sleigh among free vortices: the rotor, drag and thrust as terms of the
body-vortex equations. Zero amplitude is the vortex system, no vortices the actuated sleigh,
and the energy balance closes."""

from __future__ import annotations

import re

import numpy as np
import pytest
from hypothesis import event, example, given
from hypothesis import strategies as st
from test_contract import FUZZ, values

from hydrosleigh import Sleigh, State, simulate
from hydrosleigh.analysis.swimming import energy_balance
from hydrosleigh.dynamics import Actuation, Drag, MovingMass, PointVortices
from hydrosleigh.dynamics._vortex_kernels import rhs
from hydrosleigh.dynamics.actuation import LAWS
from hydrosleigh.dynamics.vortices import actuated_vortex_rhs
from hydrosleigh.integrate import IntegrationError, Trajectory
from hydrosleigh.model import Body
from hydrosleigh.shapes import Ellipse

TIGHT = {"rtol": 1e-12, "atol": 1e-14}
ELLIPSE = Body.from_mass(Ellipse(1.5, 0.8), density=1.0, contact=(0.3, 0.1), angle=0.2)
SLEIGH = Sleigh.from_body(ELLIPSE, kappa=0.7)
VORTICES = PointVortices.around(ELLIPSE, [[3.0, 1.0], [-2.0, 2.5]], [1.3, -0.8])
START = {"constrained": State(0.3, 0.8, 0.1, 0.2, -0.1),
         "chaplygin-lamb": State(0.3, 0.8, 0.1, 0.2, -0.1, v2=0.2)}  # fmt: skip
GAIT = Actuation(rotor_inertia=0.2, law="sine", amplitude=1.0, frequency=0.5, thrust=0.05)
DRAG = Drag(0.3, 0.8, c_v2=0.1, c_rotor=0.05)
STILL = Actuation(rotor_inertia=0.2, law="sine", amplitude=0.0, frequency=0.5, bias=1.0)
MOTION = ("omega", "v1", "theta", "x", "y")


def test_zero_amplitude_is_the_vortex_system():
    """The field at any state is the vortex system's to rounding; the runs agree to the
    tolerance (the rotor's further entries, all zero, enter scipy's error norm and so move
    its steps)."""
    args = VORTICES.arguments(SLEIGH, True)
    rng = np.random.default_rng(3)
    for _ in range(5):
        mu = SLEIGH.tensor @ np.r_[rng.normal(0, 1, 2), 0.0]
        zeta = VORTICES.circle_plane((0.1, 0.2, -0.1)) * (1 + 0.1 * rng.random(2))
        y = np.concatenate([mu, [0.1, 0.2, -0.1], np.column_stack([zeta.real, zeta.imag]).ravel()])
        plain = rhs(0.0, y, *args)
        forced = actuated_vortex_rhs(rng.random(), np.r_[y, 0, 0, 0, 0, 0], *args, STILL, Drag())
        np.testing.assert_allclose(forced[: y.size], plain, rtol=0,
                                   atol=4 * np.finfo(float).eps * np.abs(plain).max())  # fmt: skip
        assert np.all(forced[y.size :] == 0.0)
    t = np.linspace(0.0, 20.0, 101)
    a = simulate(SLEIGH, START["constrained"], (0.0, 20.0), system="constrained",
                 vortices=VORTICES, t_eval=t, **TIGHT)  # fmt: skip
    b = simulate(SLEIGH, START["constrained"], (0.0, 20.0), system="constrained",
                 vortices=VORTICES, t_eval=t, actuation=STILL, **TIGHT)  # fmt: skip
    for name in MOTION:
        np.testing.assert_allclose(getattr(b, name), getattr(a, name), rtol=0, atol=1e-10)
    for name in ("vortex_x", "vortex_y", "energy"):
        np.testing.assert_allclose(b.extra[name], a.extra[name], rtol=0, atol=1e-10)
    np.testing.assert_allclose(b.fin_force, a.fin_force, rtol=0, atol=1e-10)
    assert np.all(b.extra["actuator_work"] == 0.0)


PI = Actuation(rotor_inertia=0.2, law="feedback-heading", heading=1.0, kp=2.0, ki=0.5, servo=5.0)


@pytest.mark.parametrize("actuation", [GAIT, PI], ids=["sine", "feedback"])
def test_no_vortices_is_the_actuated_sleigh(actuation):
    """N = 0 on the body-vortex system with the fin: the reduced actuated system's run (two
    systems, two states: the two solvers at scipy's floor rtol = 100 eps agree to ~1e-14)."""
    t = np.linspace(0.0, 20.0, 101)
    none = PointVortices.around(ELLIPSE, np.empty((0, 2)), [])
    a = simulate(SLEIGH, START["constrained"], (0.0, 20.0), t_eval=t, actuation=actuation,
                 drag=DRAG, rtol=1e-14, atol=1e-16)  # fmt: skip
    b = simulate(SLEIGH, START["constrained"], (0.0, 20.0), system="constrained", vortices=none,
                 t_eval=t, actuation=actuation, drag=DRAG, rtol=1e-14, atol=1e-16)  # fmt: skip
    for name in MOTION:
        np.testing.assert_allclose(getattr(b, name), getattr(a, name), rtol=0, atol=1e-11,
                                   err_msg=name)  # fmt: skip
    for name in ("rotor_rate", "actuator_work", "dissipated_energy", "energy"):
        np.testing.assert_allclose(b.extra[name], a.extra[name], rtol=1e-11, atol=1e-11,
                                   err_msg=name)  # fmt: skip
    gain = 1.0 + actuation.servo * actuation.feedback  # psi'' = servo (command - psi')
    np.testing.assert_allclose(b.extra["rotor_torque"], a.extra["rotor_torque"], rtol=0,
                               atol=1e-11 * gain)  # fmt: skip
    assert np.abs(b.v2).max() < 1e-12 and b.extra["vortex_x"].shape == (0, t.size)


@pytest.mark.parametrize("system", ["constrained", "chaplygin-lamb"])
def test_the_energy_balance_closes_among_vortices(system):
    """d/dt T = tau phi' + F v1 - P_d along a driven, damped run with two vortices: the
    residual T - T(0) - W + Q stays at the tolerance while T, W and Q change by O(1)."""
    run = simulate(SLEIGH, START[system], (0.0, 20.0), system=system, vortices=VORTICES,
                   actuation=GAIT, drag=DRAG, **TIGHT)  # fmt: skip
    assert run.t[-1] == 20.0 and run.system == system
    balance = energy_balance(run)
    assert balance["max_relative_residual"] <= 1e-10
    assert abs(balance["actuator_work"]) > 0.1 and balance["dissipated_energy"] > 0.1
    assert np.ptp(run.extra["energy"]) > 0.1  # no conservation to hide behind
    z = run.extra["vortex_x"] + 1j * run.extra["vortex_y"]
    assert np.abs(z - z[:, :1]).max() > 0.5  # the vortices move (by 1.6 and 0.5 to 1)
    if system == "constrained":
        assert np.abs(run.v2).max() < 1e-12 and np.abs(run.fin_force).max() > 1e-2
    else:
        assert run.fin_force is None and np.abs(run.v2).max() > 1e-2


def test_a_moving_mass_with_vortices_is_refused():
    mover = Actuation(rotor_inertia=0.2, moving_mass=MovingMass(0.3, stroke=(0.1, 0.0)))
    with pytest.raises(ValueError, match="moving_mass does not go with vortices"):
        simulate(SLEIGH, START["constrained"], (0.0, 1.0), system="constrained",
                 vortices=VORTICES, actuation=mover)  # fmt: skip
    with pytest.raises(ValueError, match="with vortices on the constrained or chaplygin-lamb"):
        simulate(SLEIGH, START["constrained"], (0.0, 1.0), system="reduced", vortices=VORTICES,
                 actuation=GAIT)  # fmt: skip


NAMES = ("actuation", "drag", "vortices", "max_steps", "law", "moving_mass", "rotor_inertia",
         "amplitude", "frequency", "thrust", "heading", "kp", "ki", "servo", "samples",
         "waypoints")  # fmt: skip
SAMPLES = np.column_stack([np.linspace(0.0, 2.0, 9), np.sin(np.linspace(0.0, 2.0, 9) * np.pi)])
WAYPOINTS = [[1.0, 0.5]]
MOVER = MovingMass(0.3, stroke=(0.1, 0.0), frequency=0.5)


def _or_hostile(good):
    """``good``, or one time in eight a hostile value (``st.one_of`` would flatten ``values``'
    many branches and draw it most of the time)."""
    return st.integers(0, 7).flatmap(lambda k: values if k == 0 else good)


def _named(exc: Exception) -> bool:
    return any(re.search(rf"(?<![A-Za-z_]){n}(?![A-Za-z_])", str(exc)) for n in NAMES)


@FUZZ
@given(
    system=st.sampled_from(["constrained", "chaplygin-lamb"] * 4 + ["reduced", "kirchhoff"]),
    method=st.sampled_from(["DOP853"] * 5 + ["RK45", "compiled", "exact"]),
    law=_or_hostile(st.sampled_from(LAWS)),
    rotor_inertia=_or_hostile(st.one_of(st.floats(0.0, 1.0), st.floats(0.0, 6.0))),  # D/M 4.8
    gait=st.dictionaries(
        st.sampled_from(["amplitude", "frequency", "thrust", "heading", "kp",
                         "ki", "servo", "samples", "waypoints"]),
        _or_hostile(st.one_of(st.floats(0.0, 0.5), st.floats(-1.0, 6.0), st.just(SAMPLES),
                              st.just(WAYPOINTS))),
        max_size=3,
    ),
    mover=st.sampled_from([None, None, MOVER]),
    drag=_or_hostile(st.one_of(st.none(), st.just(DRAG), st.builds(Drag, c_v2=st.floats(0, 1)))),
    vortices=st.sampled_from([VORTICES] * 3 + [None, "vortices"]),
)  # fmt: skip
@example("chaplygin-lamb", "DOP853", "sine", 0.2, {"thrust": 0.05}, None, DRAG, VORTICES)  # runs
@example("constrained", "DOP853", "sine", 0.2, {}, MOVER, None, VORTICES)  # refused
@example("reduced", "DOP853", "sine", 0.2, {}, None, None, VORTICES)  # refused
def test_generated_actuation_among_vortices_runs_or_is_refused_by_name(
    system, method, law, rotor_inertia, gait, mover, drag, vortices
):
    """``simulate(..., vortices=, actuation=, drag=)`` on generated laws, values, systems and
    methods, with or without a moving mass: a finite trajectory whose energy balance closes,
    or a ValueError/TypeError naming the parameter (IntegrationError if the solver stops)."""
    try:
        given = {"samples": SAMPLES if law == "samples" else None,
                 "waypoints": WAYPOINTS if law == "waypoints" else None,
                 "frequency": 0.5, "moving_mass": mover}  # fmt: skip
        actuation = Actuation(law=law, rotor_inertia=rotor_inertia, **{**given, **gait})
        run = simulate(SLEIGH, START.get(system, START["constrained"]), (0.0, 0.2),
                       system=system, method=method, vortices=vortices, actuation=actuation,
                       drag=drag, max_steps=2000, rtol=1e-9, atol=1e-12)  # fmt: skip
    except (ValueError, TypeError) as exc:
        event(f"{type(exc).__name__} {str(exc)[:30]}")
        assert _named(exc), exc
        return
    except IntegrationError as exc:
        event("IntegrationError")
        assert str(exc).startswith("integration failed"), exc
        return
    event(f"ran {system} {actuation.law}")
    assert isinstance(run, Trajectory) and run.system == system
    for name in MOTION:
        assert np.all(np.isfinite(getattr(run, name))), name
    for name in ("rotor_rate", "rotor_torque", "actuator_work", "energy", "energy_residual"):
        assert np.all(np.isfinite(run.extra[name])), name
    # the balance closes to about rtol = 1e-9 of its scale; 1e-6 leaves room for large values
    scale = np.abs(run.extra["energy"]).max() + np.abs(run.extra["actuator_work"]).max() + 1.0
    assert np.abs(run.extra["energy_residual"]).max() <= 1e-6 * scale
