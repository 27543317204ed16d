"""Swimming: limit cycles by shooting, their Floquet rates, the dry sleigh against its
published equations, the small-amplitude approximation, heading control and waypoints."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from hydrosleigh import Sleigh, simulate
from hydrosleigh.analysis.swimming import (
    CycleNotFoundError,
    gait_at_power,
    gait_sweep,
    limit_cycle,
    pareto_front,
    small_amplitude,
    steering_gait,
)
from hydrosleigh.dynamics import Actuation, Drag, MovingMass

GAIT = Actuation(rotor_inertia=0.3, law="sine", amplitude=1.0, frequency=0.5)
DRAG = Drag(0.3, 0.8)


@pytest.fixture(scope="module")
def cycle():
    from conftest import REFERENCE

    return Sleigh(**REFERENCE), limit_cycle(Sleigh(**REFERENCE), GAIT, DRAG)


def _period_samples(sleigh, state, periods, actuation=GAIT, drag=DRAG):
    T = actuation.period
    times = np.arange(periods + 1) * T
    run = simulate(sleigh, (*state, 0.0, 0.0, 0.0), (0.0, periods * T), actuation=actuation,
                   drag=drag, t_eval=times, rtol=1e-12, atol=1e-14)  # fmt: skip
    return np.vstack([run.omega, run.v1]), run


def test_orbit_is_periodic(cycle):
    sleigh, orbit = cycle
    rows, run = _period_samples(sleigh, orbit.state, 1)
    assert np.max(np.abs(rows[:, 1] - rows[:, 0])) <= 1e-10
    assert orbit.residual <= 1e-10
    # its means, from the plain run over the period
    assert run.theta[-1] == pytest.approx(orbit.heading_drift, abs=1e-10)
    assert (run.x[-1], run.y[-1]) == pytest.approx(tuple(orbit.displacement), abs=1e-10)
    assert orbit.mean_power == pytest.approx(run.extra["actuator_work"][-1] / 2.0, rel=1e-9)
    assert orbit.mean_dissipation == pytest.approx(orbit.mean_power, rel=1e-8)
    assert orbit.cost_of_transport == pytest.approx(
        orbit.mean_power * orbit.period / np.hypot(run.x[-1], run.y[-1]), rel=1e-9
    )


def test_perturbed_start_converges_at_the_floquet_rate(cycle):
    sleigh, orbit = cycle
    rate = float(np.max(np.abs(orbit.multipliers)))
    assert rate < 1.0
    rows, _ = _period_samples(sleigh, orbit.state + np.array([2e-3, -1e-3]), 16)
    gaps = np.linalg.norm(rows - orbit.state[:, None], axis=0)
    measured = (gaps[16] / gaps[6]) ** (1 / 10)
    assert measured == pytest.approx(rate, rel=0.05)
    # the deviation is the monodromy's image, period by period
    deviation = rows[:, 1] - orbit.state
    np.testing.assert_allclose(deviation, orbit.monodromy @ np.array([2e-3, -1e-3]), atol=2e-5)


def test_dry_sleigh_against_its_published_equations():
    """Fedonyuk and Tallapragada (2018): mass m, centre of mass at a along the fin from the
    contact point, inertia I_c about it, a rotor J_r: ``m (u' - a w^2) = -c_u u``,
    ``(I_c + m a^2 + J_r) w' + m a u w = -c_w w - J_r phi''``."""
    m, a, Ic, Jr, cu, cw = 1.0, 0.4, 0.2, 0.1, 0.8, 0.3
    amp, f = 1.5, 0.7
    Jt = Ic + m * a * a + Jr
    dry = Sleigh(J=Jt, M=m, L1=m * a, L2=0.0, Z=0.0, rho=1.0, alpha=0.0)
    gait = Actuation(rotor_inertia=Jr, law="sine", amplitude=amp, frequency=f)
    orbit = limit_cycle(dry, gait, Drag(cw, cu))
    W = 2 * math.pi * f

    def published(t, y):
        u, w = y[0], y[1]
        acc = -amp * W * W * math.sin(W * t)
        return [a * w * w - cu * u / m, (-m * a * u * w - cw * w - Jr * acc) / Jt, u]

    periods = 60
    sol = solve_ivp(published, (0, periods / f), [0.0, 0.0, 0.0], method="DOP853",
                    rtol=1e-12, atol=1e-14, t_eval=[(periods - 1) / f, periods / f])  # fmt: skip
    np.testing.assert_allclose(sol.y[1::-1, -1], orbit.state, atol=1e-9)
    assert (sol.y[2, -1] - sol.y[2, 0]) * f == pytest.approx(orbit.mean_v1, rel=1e-8)
    assert orbit.heading_drift == pytest.approx(0.0, abs=1e-10)  # symmetric, no fluid
    assert orbit.mean_speed > 0.0


def test_small_amplitude_to_its_order(cycle):
    sleigh, _ = cycle
    errors = []
    for amp in (0.2, 0.1):
        gait = Actuation(rotor_inertia=0.3, law="sine", amplitude=amp, frequency=0.5)
        orbit, approx = limit_cycle(sleigh, gait, DRAG), small_amplitude(sleigh, gait, DRAG)
        got = np.array([orbit.mean_turning_rate, orbit.mean_v1, orbit.mean_power])
        want = np.array([*approx["mean"], approx["mean_power"]])
        assert np.all(np.abs(got - want) <= 2e-3 * np.abs(want) + 1e-13)
        errors.append(np.abs(got - want))
    ratio = errors[0] / errors[1]  # O(a^4): halving a divides the error by 16
    assert np.all((ratio > 11.0) & (ratio < 23.0)), ratio


def test_search_that_does_not_converge(cycle):
    sleigh, _ = cycle
    with pytest.raises(CycleNotFoundError, match="residual") as info:
        limit_cycle(sleigh, GAIT, DRAG, guess=(3.0, -2.0), settle=0, max_iterations=1)
    assert info.value.residual > 1e-10
    with pytest.raises(ValueError, match="periodic law"):
        limit_cycle(sleigh, Actuation(rotor_inertia=0.1, law="feedback-heading"), DRAG)


def _heading_run(sleigh, kp, ki):
    law = Actuation(rotor_inertia=0.3, law="feedback-heading", heading=1.0, kp=kp, ki=ki)
    return simulate(sleigh, (0, 0, 0, 0, 0), (0, 40), actuation=law, drag=DRAG, rtol=1e-9,
                    atol=1e-12, t_eval=np.linspace(0, 40, 81))  # fmt: skip


def test_heading_control(cycle):
    """PI on the rotor's rate reaches 1 rad within 1e-3 by t = 30; P alone stops short."""
    sleigh, _ = cycle
    pi = _heading_run(sleigh, 10.0, 3.0)
    assert np.all(np.abs(pi.theta[pi.t >= 30] - 1.0) < 1e-3)
    p = _heading_run(sleigh, 10.0, 0.0)
    assert 0.1 < 1.0 - p.theta[-1] < 0.5


def test_waypoints_in_order(cycle):
    sleigh, _ = cycle
    points = [(3.0, 0.0), (3.0, 3.0), (0.0, 3.0)]
    law = Actuation(rotor_inertia=0.3, law="waypoints", waypoints=points, radius=0.3, kp=10.0,
                    ki=3.0, thrust=0.1)  # fmt: skip
    run = simulate(sleigh, (0, 0, 0, 0, 0), (0, 80), actuation=law, drag=DRAG, rtol=1e-9,
                   atol=1e-12)  # fmt: skip
    arrivals = run.events["waypoint"]
    assert len(arrivals) == 3 and np.all(np.diff(arrivals) > 0)
    at = run.evaluate(arrivals)
    distances = np.hypot(at[3] - np.array(points)[:, 0], at[4] - np.array(points)[:, 1])
    np.testing.assert_allclose(distances, 0.3, atol=1e-6)
    assert np.all(np.diff(run.t) > 0)  # the segments joined without repeated times


def test_gait_sweep_is_the_cycles_one_by_one(cycle):
    sleigh, _ = cycle
    amps, freqs = np.array([0.5, 1.0]), np.array([0.4, 0.5])
    sweep = gait_sweep(sleigh, GAIT, DRAG, amplitude=amps, frequency=freqs)
    assert sweep["mean_speed"].shape == (2, 2)
    for i, f in enumerate(freqs):
        for j, a in enumerate(amps):
            gait = Actuation(rotor_inertia=0.3, law="sine", amplitude=a, frequency=f)
            alone = limit_cycle(sleigh, gait, DRAG)
            assert sweep["mean_speed"][i, j] == pytest.approx(alone.mean_speed, rel=1e-8)
            assert sweep["mean_power"][i, j] == pytest.approx(alone.mean_power, rel=1e-8)


def test_gait_at_a_power_budget(cycle):
    sleigh, _ = cycle
    found = gait_at_power(sleigh, GAIT, DRAG, 0.01)
    assert found.mean_power == pytest.approx(0.01, rel=1e-9)
    alone = limit_cycle(sleigh, found.actuation, DRAG)  # the gait it found, on its own
    assert alone.mean_power == pytest.approx(0.01, rel=1e-9)
    assert found.residual <= 1e-10
    with pytest.raises(ValueError, match="power=50: no gait"):
        gait_at_power(sleigh, GAIT, DRAG, 50.0, amplitude_max=2.0)
    with pytest.raises(ValueError, match="power"):
        gait_at_power(sleigh, GAIT, DRAG, -1.0)


@given(st.lists(st.tuples(st.floats(0, 10), st.floats(0, 10)), min_size=1, max_size=40))
def test_pareto_front(points):
    speed, power = np.array(points).T
    front = pareto_front(speed, power)

    def beaten(i):
        return np.any((speed >= speed[i]) & (power <= power[i])
                      & ((speed > speed[i]) | (power < power[i])))  # fmt: skip

    assert all(not beaten(i) for i in front)
    rest = set(range(len(points))) - set(front.tolist())
    assert all(beaten(i) or any((speed[j], power[j]) == (speed[i], power[i]) for j in front)
               for i in rest)  # fmt: skip
    assert np.all(np.diff(power[front]) > 0) and np.all(np.diff(speed[front]) > 0)


def test_steering_gait_turns_by_the_wanted_angle():
    """The dry sleigh's symmetric gait goes straight; its skew turns it. Mirrored and
    shifted by half a period, skew ``k`` is skew ``-k``: the opposite turn."""
    dry = Sleigh(J=0.36, M=1.0, L1=0.4, L2=0.0, Z=0.0, rho=1.0, alpha=0.0)
    gait = Actuation(rotor_inertia=0.1, law="sine", amplitude=1.0, frequency=0.7)
    assert limit_cycle(dry, gait, DRAG).heading_drift == pytest.approx(0.0, abs=1e-10)
    found = steering_gait(dry, gait, DRAG, 0.02)
    assert found.heading_drift == pytest.approx(0.02, abs=1e-10)
    T, skew = found.period, found.actuation.skew
    run = simulate(dry, (*found.state, 0, 0, 0), (0, T), actuation=found.actuation, drag=DRAG,
                   t_eval=[0, T], rtol=1e-12, atol=1e-14)  # fmt: skip
    assert run.theta[-1] == pytest.approx(0.02, abs=1e-9)
    mirrored = limit_cycle(dry, Actuation(rotor_inertia=0.1, law="sine", amplitude=1.0,
                                          frequency=0.7, skew=-skew), DRAG)  # fmt: skip
    assert mirrored.heading_drift == pytest.approx(-0.02, abs=1e-10)
    with pytest.raises(ValueError, match="drift=5: no skew"):
        steering_gait(dry, gait, DRAG, 5.0)


def test_cycle_of_a_moving_mass(cycle):
    """A mass shaken across the fin, no rotor: the cycle is periodic, and attracts."""
    sleigh, _ = cycle
    gait = Actuation(moving_mass=MovingMass(0.5, centre=(0.3, 0.1), stroke=(0.0, 0.4),
                                            frequency=0.5))  # fmt: skip
    orbit = limit_cycle(sleigh, gait, DRAG)
    rows, run = _period_samples(sleigh, orbit.state, 1, actuation=gait)
    assert np.max(np.abs(rows[:, 1] - rows[:, 0])) <= 1e-10
    assert np.max(np.abs(orbit.multipliers)) < 1.0
    assert orbit.mean_power == pytest.approx(run.extra["actuator_work"][-1] / 2.0, rel=1e-9)


def test_power_and_speed_grow_as_the_amplitude_squared(cycle):
    """What a search at a power budget relies on: along a frequency the mean power grows
    with the amplitude, and both it and the speed go as ``a^2`` at small amplitudes."""
    sleigh, _ = cycle
    amps = np.array([0.01, 0.02, 0.1, 0.3, 1.0, 2.0])
    sweep = gait_sweep(sleigh, GAIT, DRAG, amplitude=amps, frequency=[0.3, 1.0])
    power, speed = sweep["mean_power"], sweep["mean_speed"]
    assert np.all(np.diff(power, axis=1) > 0.0)
    # the a^4 terms: below 0.1% of the a^2 ones here
    assert power[:, 1] / power[:, 0] == pytest.approx([4.0, 4.0], rel=5e-3)
    assert speed[:, 1] / speed[:, 0] == pytest.approx([4.0, 4.0], rel=5e-3)
