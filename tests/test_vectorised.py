"""analysis.vectorised against the scalar analysis, DOP853 and hostile input.

The vectorised functions must reproduce :func:`~hydrosleigh.analysis.exact_solution`
(kind, regime, h, the motion) and :func:`~hydrosleigh.analysis.monodromy` row by row, over
every sign case, every degenerate sleigh and states from ``1e-12 h0`` to above ``h0``, on the
line of equilibria and at rest; and the motion and the shift over one period must agree with
an independent integration (DOP853, rtol 1e-12).
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from cases import SIGN_CASES, case_id, numerical, sleigh_for, tolerance_units
from conftest import sleighs
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from hydrosleigh import Sleigh
from hydrosleigh.analysis import exact_solution, monodromy, state_at_energy
from hydrosleigh.analysis import vectorised as vec
from hydrosleigh.analysis._fastmath import SINCOS_LIMIT
from hydrosleigh.analysis.vectorised import KINDS, MOTIONS, REGIMES

# the worst differences from the scalar analysis over this file's states are a few times
# below these (measured: h 3.5e-16, omega/v1 1.1e-14 of the row's largest velocity, turn
# 4.7e-15 of max(1, |turn|), period 3.3e-16, Delta theta 4.2e-16, Delta z 3.3e-13)
RTOL = {"h": 2e-15, "velocity": 5e-14, "turn": 3e-14, "period": 2e-15, "delta_theta": 5e-15}
SHIFT_RTOL = 1e-12
"""``|Delta z - Delta z_scalar| / |Delta z|`` of the fast rows (worst 3.3e-13 for the
``Delta theta = 0`` sleighs L1 = L2 = 0 and h0 = h1 at ``1 - h/h0 ~ 1e-5``)."""

FRACTIONS = (1e-12, 0.3, 0.9, 1 - 1e-5, 1 - 1e-12, 1.0, 1.7)
"""Energies, as fractions of ``h0`` (of 1 where ``h0`` is 0 or inf)."""
ANGLES = np.linspace(0.0, 2.0 * np.pi, 7)[:-1] + 0.1
TIMES = np.linspace(0.0, 30.0, 200)

H0_H1 = Sleigh(J=2.5, M=1.2, L1=0.15, L2=0.3, Z=-0.6, rho=1.0, alpha=-0.9)  # M L1 + L2 Z = 0
H0_H2 = Sleigh(J=2.5, M=1.2, L1=0.4, L2=0.3, Z=-0.048, rho=1.0, alpha=-0.9)  # L1 L2 + J Z = 0
DEGENERATE = {
    **{f"alpha=0,{case_id(c)}": sleigh_for(c, alpha=0.0) for c in SIGN_CASES[::5]},
    **{f"Z=0,{case_id(c)}": sleigh_for(c, Z=0.0) for c in SIGN_CASES[::3]},
    **{f"L1=0,{case_id(c)}": sleigh_for(c, L1=0.0) for c in SIGN_CASES[1::3]},
    **{f"harmonic,{case_id(c)}": sleigh_for(c, Z=0.0, L1=0.0) for c in SIGN_CASES[::4]},
    "uniform": sleigh_for(SIGN_CASES[1], alpha=0.0, Z=0.0, L1=0.0),
    "h0=h1": H0_H1,
    "h0=h2": H0_H2,
}
"""h0 = h1 = h2 at once needs ``D = 0`` (it forces ``L2 = +-sqrt(J M)``): only pairs."""


def on_level(sleigh: Sleigh, h: float, angle: float) -> tuple[float, float]:
    state = state_at_energy(sleigh, h, angle)
    return state.omega, state.v1


def line_states(sleigh: Sleigh) -> list[tuple[float, float]]:
    """Points of the line of equilibria ``L1 omega + Z v1 + rho alpha = 0``."""
    L1, Z, a = sleigh.L1, sleigh.Z, sleigh.rho_alpha
    n2 = L1 * L1 + Z * Z
    if n2 == 0.0:
        return []
    foot = (-a * L1 / n2, -a * Z / n2)
    return [(foot[0] - lam * Z, foot[1] + lam * L1) for lam in (0.0, 0.3, -0.7, 2.0)]


def spread_states(sleigh: Sleigh, fractions=FRACTIONS, angles=ANGLES) -> np.ndarray:
    """``(omega, v1)`` rows over the energies and angles, the line of equilibria and rest."""
    h0 = sleigh.h0
    unit = h0 if 0.0 < h0 < math.inf else 1.0
    rows = [on_level(sleigh, f * unit, angle) for f in fractions for angle in angles]
    return np.array([*rows, *line_states(sleigh), (0.0, 0.0)])


def worst_differences(sleighs_, states, result_inv, result_motion, result_mono, times):
    """The largest differences of each quantity from the scalar analysis (row ``i`` is state
    ``states[i]`` of ``sleighs_[i]``); the codes must agree exactly."""
    worst = dict.fromkeys([*RTOL, "shift"], 0.0)
    for i, (sleigh, (w, v)) in enumerate(zip(sleighs_, states, strict=True)):
        sol = exact_solution(sleigh, (w, v, 0.0, 0.0, 0.0))
        assert KINDS[result_inv.kind[i]] == sol.kind, (i, w, v)
        assert REGIMES[result_inv.regime[i]] == sol.regime.value, (i, w, v)
        worst["h"] = max(worst["h"], abs(result_inv.h[i] - sol.h) / max(sol.h, 1e-300))
        t = times if times.ndim == 1 else times[i]
        ref = sol.motion(t)
        size = max(np.max(np.abs(ref.omega)), np.max(np.abs(ref.v1)), 1e-300)
        for got, want in ((result_motion.omega[i], ref.omega), (result_motion.v1[i], ref.v1)):
            worst["velocity"] = max(worst["velocity"], np.max(np.abs(got - want)) / size)
        turn_size = max(1.0, np.max(np.abs(ref.turn)))
        dturn = np.max(np.abs(result_motion.turn[i] - ref.turn)) / turn_size
        worst["turn"] = max(worst["turn"], dturn)
        worst = _monodromy_difference(worst, sleigh, w, v, result_mono, i)
    return worst


def _monodromy_difference(worst, sleigh, w, v, mono, i):
    try:
        ref = monodromy(sleigh, (w, v))
    except ValueError:  # h >= h0, or every state an equilibrium: no period
        assert np.isnan([mono.period[i], mono.delta_theta[i]]).all()
        assert np.isnan([mono.delta_x[i], mono.delta_y[i]]).all()
        assert mono.motion[i] == -1 and not mono.scalar[i]
        return worst
    assert MOTIONS[mono.motion[i]] == ref.motion.value, (i, w, v)
    worst["period"] = max(worst["period"], abs(mono.period[i] / ref.period - 1.0))
    dth = abs(mono.delta_theta[i] - ref.delta_theta)
    assert dth == 0.0 or ref.delta_theta != 0.0  # zero where the scalar's is zero
    worst["delta_theta"] = max(worst["delta_theta"], dth / max(abs(ref.delta_theta), 1e-300))
    dz, got = complex(ref.delta_x, ref.delta_y), complex(mono.delta_x[i], mono.delta_y[i])
    if mono.scalar[i]:
        assert got == dz  # the row is the scalar analysis itself
    else:
        worst["shift"] = max(worst["shift"], abs(got - dz) / max(abs(dz), 1e-300))
    return worst


def assert_within(worst):
    for key, tol in RTOL.items():
        assert worst[key] <= tol, (key, worst[key])
    assert worst["shift"] <= SHIFT_RTOL, ("shift", worst["shift"])


def run_all(params, states, times=TIMES):
    w, v = states[:, 0], states[:, 1]
    return (
        vec.invariants(params, w, v),
        vec.motion(params, w, v, times),
        vec.monodromies(params, w, v),
    )


# ---- against the scalar analysis ---------------------------------------------------------
@pytest.mark.parametrize(
    "sleigh",
    [sleigh_for(c) for c in SIGN_CASES] + list(DEGENERATE.values()),
    ids=[case_id(c) for c in SIGN_CASES] + list(DEGENERATE),
)
def test_one_sleigh_matches_the_scalar_analysis(sleigh):
    states = spread_states(sleigh)
    inv, mot, mono = run_all(sleigh, states)
    assert inv.h.shape == (len(states),) and mot.omega.shape == (len(states), TIMES.size)
    assert_within(worst_differences([sleigh] * len(states), states, inv, mot, mono, TIMES))
    kinds = {KINDS[k] for k in inv.kind}
    assert KINDS[inv.kind[-1]] in ("rest", "equilibrium", "uniform")  # omega = v1 = 0
    if sleigh.E > 0.0 and sleigh.rho_alpha != 0.0:  # every closed form met
        assert {"equilibrium", "periodic", "homoclinic", "heteroclinic"} <= kinds


@pytest.mark.parametrize("case", SIGN_CASES[::4], ids=case_id)
def test_tiny_energies_match_the_scalar_analysis(case):
    """Down to K = 1 in floating point (h < 1e-32 h0) and rotations below 1e-290."""
    sleigh = sleigh_for(case)
    states = spread_states(sleigh, fractions=(1e-20, 1e-36, 1e-200, 1e-300), angles=ANGLES[:3])
    inv, mot, mono = run_all(sleigh, states)
    assert_within(worst_differences([sleigh] * len(states), states, inv, mot, mono, TIMES))
    assert not mono.scalar.any()


def test_rows_with_their_own_parameters_and_times():
    """An (n, 6) params array of different sleighs, and (n, m) times: each row against its
    own Sleigh at its own times."""
    pool = [sleigh_for(c) for c in SIGN_CASES[::2]] + list(DEGENERATE.values())[::2]
    rows, states = [], []
    for k, sleigh in enumerate(pool):
        s = spread_states(sleigh, angles=ANGLES[k % 3 :: 3])
        rows += [sleigh] * len(s)
        states.append(s)
    states = np.concatenate(states)
    order = np.random.default_rng(7).permutation(len(states))  # neighbours differ
    rows, states = [rows[i] for i in order], states[order]
    params = np.array([s.reduced_args for s in rows])
    times = np.linspace(0.0, 30.0, 50)[None, :] * np.linspace(0.2, 1.5, len(states))[:, None]
    times[1::2] = -times[1::2]  # backwards too
    inv, mot, mono = run_all(params, states, times)
    assert_within(worst_differences(rows, states, inv, mot, mono, times))
    assert len({r.reduced_args for r in rows}) == len(pool)


def test_shared_parameters_as_one_row():
    """A (1, 6) params array is the Sleigh itself."""
    sleigh = sleigh_for(SIGN_CASES[6])
    states = spread_states(sleigh, angles=ANGLES[:2])
    for a, b in zip(
        run_all(sleigh, states), run_all(np.array([sleigh.reduced_args]), states), strict=True
    ):
        for x, y in zip(a, b, strict=True):
            np.testing.assert_array_equal(x, y)


# ---- numba's threads ---------------------------------------------------------------------
@functools.cache
def many_rows(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """``n`` states of sleighs of every sign case (``(n, 6)`` params), energies below and
    above ``h0``, more rows than a block of the parallel kernels."""
    rng = np.random.default_rng(seed)
    rows, states = [], []
    for i in range(n):
        sleigh = sleigh_for(SIGN_CASES[i % len(SIGN_CASES)])
        rows.append(sleigh.reduced_args)
        states.append(on_level(sleigh, rng.uniform(0.01, 1.5) * sleigh.h0, rng.uniform(0, 7)))
    return np.array(rows, dtype=float), np.array(states)


def test_threads_give_the_results_of_one_thread_bit_for_bit():
    """The parallel kernels (the constants, the shift) split the rows into blocks that do not
    depend on the number of threads: one thread and all give identical bits (and the blocks
    run in the calling thread below PARALLEL_BLOCKS, where the other test's rows are)."""
    import numba

    from hydrosleigh.analysis._closed_kernels import BLOCK, PARALLEL_BLOCKS

    params, states = many_rows(PARALLEL_BLOCKS * BLOCK + 17, seed=11)  # on the threads
    results = {}
    before = numba.get_num_threads()
    try:
        for threads in sorted({1, numba.config.NUMBA_NUM_THREADS}):
            numba.set_num_threads(threads)
            results[threads] = run_all(params, states)[1:]
    finally:
        numba.set_num_threads(before)
    one, *others = results.values()
    assert np.isfinite(one[1].delta_x).any()  # periodic rows were computed, not all NaN
    for other in others:
        for a, b in zip(one, other, strict=True):
            for x, y in zip(a, b, strict=True):
                np.testing.assert_array_equal(x, y)


def test_calls_from_many_python_threads_at_once():
    """Concurrent calls (a threaded sweep) queue on the lock around numba's parallel kernels
    and give each caller its own, correct results."""
    from concurrent.futures import ThreadPoolExecutor

    from hydrosleigh.analysis._closed_kernels import BLOCK, PARALLEL_BLOCKS

    params, states = many_rows(PARALLEL_BLOCKS * BLOCK + 17, seed=11)  # on the threads
    expected = vec.monodromies(params, states[:, 0], states[:, 1])
    parts = [slice(k, None) for k in range(4)]
    with ThreadPoolExecutor(4) as pool:
        got = list(pool.map(lambda s: vec.monodromies(params[s], *states[s].T), parts))
    for s, mono in zip(parts, got, strict=True):
        np.testing.assert_array_equal(mono.delta_x, expected.delta_x[s])
        np.testing.assert_array_equal(mono.delta_y, expected.delta_y[s])
        np.testing.assert_array_equal(mono.motion, expected.motion[s])


# ---- the scalar fallback -----------------------------------------------------------------
@pytest.mark.parametrize("case", SIGN_CASES[::3], ids=case_id)
def test_rows_near_h0_fall_back_to_monodromy(case):
    sleigh = sleigh_for(case)
    angles = ANGLES[:3]
    states = spread_states(sleigh, fractions=(0.3, 1 - 1e-5, 1 - 1e-12), angles=angles)
    mono = vec.monodromies(sleigh, states[:, 0], states[:, 1])
    expected = np.zeros(len(states), bool)
    expected[len(angles) : 3 * len(angles)] = True  # the two energies near h0 only
    np.testing.assert_array_equal(mono.scalar, expected)
    for i in np.flatnonzero(mono.scalar):
        m = monodromy(sleigh, states[i])
        assert (mono.delta_x[i], mono.delta_y[i]) == (m.delta_x, m.delta_y)
        assert mono.period[i] == pytest.approx(m.period, rel=RTOL["period"])
        assert mono.delta_theta[i] == pytest.approx(m.delta_theta, rel=RTOL["delta_theta"])
        assert MOTIONS[mono.motion[i]] == m.motion.value


def test_motion_beyond_the_reduced_angle_falls_back():
    """Angles beyond SINCOS_LIMIT (t = 1e10) go to ExactSolution.motion, row by row."""
    periodic = sleigh_for(SIGN_CASES[3])
    harmonic = sleigh_for(SIGN_CASES[3], Z=0.0, L1=0.0)
    rows = [periodic, harmonic, periodic]
    states = np.array([on_level(s, 0.4 * min(s.h0, 1.0), 1.0) for s in rows])
    params = np.array([s.reduced_args for s in rows])
    times = np.array([[0.0, 1.0, 1e10], [0.0, 2.0, 1e10], [0.0, 1.0, 2.0]])
    mot = vec.motion(params, states[:, 0], states[:, 1], times)
    np.testing.assert_array_equal(mot.scalar, [True, True, False])
    for i, s in enumerate(rows):
        sol = exact_solution(s, (*states[i], 0.0, 0.0, 0.0))
        rate = sol.consts["nu"] if "nu" in sol.consts else abs(s.rho_alpha) / math.sqrt(s.D)
        assert (rate * times[i, -1] > SINCOS_LIMIT) == mot.scalar[i]  # of X or psi
        ref = sol.motion(times[i])
        for got, want in ((mot.omega[i], ref.omega), (mot.v1[i], ref.v1), (mot.turn[i], ref.turn)):
            if mot.scalar[i]:
                np.testing.assert_array_equal(got, want)
            else:
                np.testing.assert_allclose(got, want, rtol=0, atol=RTOL["velocity"])


# ---- against DOP853 ------------------------------------------------------------------------
@pytest.mark.parametrize("case", SIGN_CASES, ids=case_id)
def test_motion_matches_dop853(case):
    """omega, v1, theta on [0, 30]: periodic, homoclinic (exactly h0), heteroclinic."""
    sleigh = sleigh_for(case)
    states = np.array([on_level(sleigh, f * sleigh.h0, 2.0) for f in (0.5, 1.0, 1.6)])
    mot = vec.motion(sleigh, states[:, 0], states[:, 1], TIMES)
    kinds = [KINDS[k] for k in vec.invariants(sleigh, states[:, 0], states[:, 1]).kind]
    assert kinds == ["periodic", "homoclinic", "heteroclinic"]
    for i, (w, v) in enumerate(states):
        tr = numerical(sleigh, (w, v, 0.0, 0.0, 0.0), TIMES)
        for got, want in ((mot.omega[i], tr.omega), (mot.v1[i], tr.v1), (mot.turn[i], tr.theta)):
            assert tolerance_units(got, want, rtol=1e-9, atol=1e-10) <= 1.0


@pytest.mark.parametrize("case", SIGN_CASES, ids=case_id)
def test_monodromy_matches_one_period_of_dop853(case):
    """The state after one period is the initial one; theta, x, y there are the shift."""
    sleigh = sleigh_for(case)
    states = np.array([on_level(sleigh, f * sleigh.h0, 0.7) for f in (0.05, 0.5)])
    mono = vec.monodromies(sleigh, states[:, 0], states[:, 1])
    assert not mono.scalar.any()
    for i, (w, v) in enumerate(states):
        t = np.linspace(0.0, mono.period[i], 401)
        end = numerical(sleigh, (w, v, 0.0, 0.0, 0.0), t)
        assert (end.omega[-1], end.v1[-1]) == pytest.approx((w, v), abs=1e-10)
        assert end.theta[-1] == pytest.approx(mono.delta_theta[i], rel=1e-9, abs=1e-10)
        shift = (end.x[-1], end.y[-1])
        assert shift == pytest.approx((mono.delta_x[i], mono.delta_y[i]), rel=1e-9, abs=1e-10)


# ---- hypothesis: random sleighs and states --------------------------------------------------
@given(
    sleighs(),
    st.lists(st.tuples(st.floats(0.0, 2.0), st.floats(-np.pi, np.pi)), min_size=1, max_size=6),
)
def test_random_sleighs_and_states_match_the_scalar_analysis(sleigh, levels):
    h0 = sleigh.h0
    unit = h0 if 0.0 < h0 < math.inf else 1.0
    states = np.array([on_level(sleigh, f * unit, a) for f, a in levels])
    times = np.linspace(0.0, 20.0, 40)
    inv, mot, mono = run_all(sleigh, states, times)
    assert_within(worst_differences([sleigh] * len(states), states, inv, mot, mono, times))


# ---- hostile input ---------------------------------------------------------------------------
SLEIGH = sleigh_for(SIGN_CASES[0])
GOOD = np.array([0.3, -0.2, 0.5])


def call(fn, params=SLEIGH, omega=GOOD, v1=GOOD, t=TIMES[:5]):
    return fn(params, omega, v1, t) if fn is vec.motion else fn(params, omega, v1)


ENTRY_POINTS = pytest.mark.parametrize(
    "fn", [vec.invariants, vec.motion, vec.monodromies], ids=lambda f: f.__name__
)
PD = list(SLEIGH.reduced_args)


@ENTRY_POINTS
@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"omega": GOOD[None, :]}, TypeError, "omega must be a 1-D"),
        ({"v1": 0.3}, TypeError, "v1 must be a 1-D"),
        ({"v1": GOOD[:2]}, ValueError, "omega and v1 must have one length, got 3 and 2"),
        ({"omega": [0.1, 0.2], "v1": [0.3]}, ValueError, "omega and v1 must have one length"),
        ({"omega": np.array([0.1, np.nan, 0.2])}, ValueError, "omega must be finite: index 1"),
        ({"v1": np.array([0.1, 0.2, np.inf])}, ValueError, "v1 must be finite: index 2"),
        ({"v1": np.array([0.1, 0.2, -np.inf])}, ValueError, "v1 must be finite"),
        ({"omega": np.array(["0.1", "0.2", "0.3"])}, TypeError, "omega must be a 1-D real"),
        ({"omega": GOOD + 0j}, TypeError, "omega must be a 1-D real"),
        ({"v1": GOOD.astype(object)}, TypeError, "v1 must be a 1-D real"),
        ({"v1": np.array([True, False, True])}, TypeError, "v1 must be a 1-D real"),
        ({"omega": np.array([1e160, 0.0, 0.0])}, ValueError, "omega and v1 at index 0 .*overflow"),
        ({"params": np.ones((3, 5))}, TypeError, r"params must be .*\(n, 6\)"),
        ({"params": np.array([PD, PD])}, TypeError, r"params must be .*n = 3"),
        ({"params": np.array(PD)}, TypeError, "params must be"),
        ({"params": "sleigh"}, TypeError, "params must be"),
        ({"params": np.array([PD] * 3, dtype=object)}, TypeError, "params must be"),
        ({"params": np.array([PD] * 3) + 0j}, TypeError, "params must be"),
        ({"params": np.array([PD, PD, [np.nan, *PD[1:]]])}, ValueError, "params row 2 .*finite"),
        ({"params": np.array([PD, [*PD[:5], np.inf], PD])}, ValueError, "params row 1"),
        ({"params": np.array([[0.0, *PD[1:]]] * 3)}, ValueError, "params row 0 .*J > 0"),
        ({"params": np.array([[PD[0], -1.0, *PD[2:]]] * 3)}, ValueError, "params row 0 .*M > 0"),
        ({"params": np.array([[1.0, 1.0, 0.0, 1.0, 0.5, 0.9]] * 3)}, ValueError, "J M - L2"),
        ({"params": np.array([[1.0, 1.0, 0.0, -2.0, 0.5, 0.9]] * 3)}, ValueError, "definite"),
    ],
)
def test_hostile_input_is_refused_by_name(fn, kwargs, error, match):
    with pytest.raises(error, match=match):
        call(fn, **kwargs)


@pytest.mark.parametrize(
    ("t", "error", "match"),
    [
        (np.zeros((3, 2, 2)), TypeError, "t must be a 1-D or 2-D"),
        (0.5, TypeError, "t must be a 1-D or 2-D"),
        (np.zeros((2, 4)), ValueError, r"t must have one row per state \(3\)"),
        (np.array([0.0, np.nan]), ValueError, "t must be finite"),
        (np.array([[0.0, 1.0]] * 2 + [[np.inf, 1.0]]), ValueError, "t must be finite"),
        (np.array(["0", "1"]), TypeError, "t must be a 1-D or 2-D real"),
        (np.array([0.0, 1.0j]), TypeError, "t must be a 1-D or 2-D real"),
        (np.array([0.0, 1.0], dtype=object), TypeError, "t must be a 1-D or 2-D real"),
    ],
)
def test_hostile_times_are_refused_by_name(t, error, match):
    with pytest.raises(error, match=match):
        vec.motion(SLEIGH, GOOD, GOOD, t)


@ENTRY_POINTS
@pytest.mark.parametrize("params", [SLEIGH, np.empty((0, 6)), np.array([PD])], ids=str)
def test_empty_arrays_give_empty_results(fn, params):
    result = call(fn, params=params, omega=np.empty(0), v1=[])
    for field in result:
        assert field.shape[0] == 0
    if fn is vec.motion:
        assert result.omega.shape == (0, 5)


def test_no_times_give_empty_rows():
    mot = vec.motion(SLEIGH, GOOD, GOOD, np.empty(0))
    assert mot.omega.shape == (3, 0) and not mot.scalar.any()
    assert vec.motion(SLEIGH, GOOD, GOOD, np.empty((3, 0))).turn.shape == (3, 0)


FLOATS = st.floats(allow_nan=True, allow_infinity=True, width=64)
HOSTILE_ARRAYS = st.one_of(
    hnp.arrays(np.float64, hnp.array_shapes(min_dims=0, max_dims=3, max_side=4), elements=FLOATS),
    hnp.arrays(
        st.sampled_from([np.complex128, np.int64, np.bool_, np.dtype("U3")]),
        hnp.array_shapes(min_dims=1, max_dims=2, max_side=3),
    ),
)


@given(omega=HOSTILE_ARRAYS, v1=HOSTILE_ARRAYS, t=HOSTILE_ARRAYS, params=HOSTILE_ARRAYS)
def test_hypothesis_hostile_arrays(omega, v1, t, params):
    """Any arrays: a named TypeError/ValueError, or (valid input) finite results."""
    for fn in (vec.invariants, vec.motion, vec.monodromies):
        for p in (SLEIGH, params):
            try:
                result = call(fn, params=p, omega=omega, v1=v1, t=t)
            except (TypeError, ValueError) as error:
                assert any(name in str(error) for name in ("omega", "v1", "params", "t must"))
                continue
            valid_states = omega.ndim == 1 and omega.dtype.kind in "fiu"
            assert valid_states and np.isfinite(omega).all() and np.isfinite(v1).all()
            assert omega.dtype.kind in "fiu" and v1.shape == omega.shape
            if fn is vec.invariants:
                assert np.isfinite(result.h).all()
            elif fn is vec.motion:
                assert t.dtype.kind in "fiu" and np.isfinite(t).all()
                assert np.isfinite(result.omega).all() and np.isfinite(result.turn).all()


# ---- motion into preallocated arrays -----------------------------------------------------
def fresh_out(n: int, m: int) -> vec.ClosedFormMotion:
    full = np.full((n, m), np.nan)
    return vec.ClosedFormMotion(full.copy(), full.copy(), full.copy(), np.ones(n, bool))


def test_motion_into_out_is_the_fresh_result_in_the_given_arrays():
    """``out`` is filled with the bits of a fresh call (fallback rows included) and returned."""
    periodic = sleigh_for(SIGN_CASES[3])
    rows = [periodic, sleigh_for(SIGN_CASES[5]), periodic]
    levels = zip(rows, (0.4, 1.3, 0.7), strict=True)
    states = np.array([on_level(s, f * s.h0, 1.0) for s, f in levels])
    params = np.array([s.reduced_args for s in rows])
    times = np.array([[0.0, 1.0, 1e10], [0.0, 2.0, 5.0], [0.0, 1.0, 2.0]])  # 1e10: numpy
    fresh = vec.motion(params, states[:, 0], states[:, 1], times)
    out = fresh_out(len(states), 3)
    got = vec.motion(params, states[:, 0], states[:, 1], times, out=out)
    assert all(a is b for a, b in zip(got, out, strict=True))
    np.testing.assert_array_equal(fresh.scalar, [True, False, False])
    for a, b in zip(fresh, got, strict=True):
        np.testing.assert_array_equal(a, b)


def test_motion_into_out_refuses_hostile_arrays_by_name():
    n, m = GOOD.size, 5
    good = fresh_out(n, m)
    frozen = fresh_out(n, m)
    frozen.turn.flags.writeable = False
    wide = np.empty((n, 2 * m))
    cases = [
        (list(good), TypeError, "out must be a ClosedFormMotion"),
        (good[:3], TypeError, "out must be a ClosedFormMotion"),
        (good._replace(v1=good.v1.astype(np.float32)), TypeError, "out.v1 .* float64"),
        (good._replace(omega=good.omega.tolist()), TypeError, "out.omega .* got list"),
        (good._replace(scalar=np.zeros(n)), TypeError, "out.scalar .* bool"),
        (good._replace(turn=np.empty((m, n))), ValueError, r"out.turn .* shape \(3, 5\)"),
        (good._replace(turn=np.asfortranarray(good.turn)[:, :0]), ValueError, "out.turn"),
        (good._replace(omega=wide[:, ::2]), ValueError, "out.omega .* C-contiguous False"),
        (good._replace(scalar=np.ones(n + 1, bool)), ValueError, r"out.scalar .* \(3,\)"),
        (frozen, ValueError, "out.turn .* writeable False"),
        (good._replace(v1=good.omega), ValueError, "out.v1 must not share memory"),
        (good._replace(scalar=good.omega.view(bool)[0, :n]), ValueError, "out.scalar must not"),
    ]
    for out, error, match in cases:
        with pytest.raises(error, match=match):
            vec.motion(SLEIGH, GOOD, GOOD, TIMES[:m], out=out)


def test_motion_into_out_refuses_arrays_that_alias_the_inputs():
    times = np.ascontiguousarray(np.tile(TIMES[:4], (3, 1)))
    out = fresh_out(3, 4)._replace(omega=times)
    with pytest.raises(ValueError, match=r"out\.omega must not share memory"):
        vec.motion(SLEIGH, GOOD, GOOD, times, out=out)
    omega = np.empty((3, 3))
    out = fresh_out(3, 3)._replace(turn=omega)
    with pytest.raises(ValueError, match=r"out\.turn must not share memory"):
        vec.motion(SLEIGH, omega[0], GOOD, TIMES[:3], out=out)


@given(
    arrays=st.tuples(*[HOSTILE_ARRAYS] * 4),
    shape=st.tuples(st.integers(0, 4), st.integers(0, 4)),
)
def test_hypothesis_hostile_out(arrays, shape):
    """Any ``out``: a TypeError/ValueError naming ``out``, or the results of a fresh call."""
    n, m = shape
    omega, v1 = np.linspace(-0.5, 0.7, n), np.linspace(0.3, -0.2, n)
    out = vec.ClosedFormMotion(*arrays)
    try:
        got = vec.motion(SLEIGH, omega, v1, TIMES[:m], out=out)
    except (TypeError, ValueError) as error:
        assert "out" in str(error)
        return
    fresh = vec.motion(SLEIGH, omega, v1, TIMES[:m])
    for a, b in zip(fresh, got, strict=True):
        np.testing.assert_array_equal(a, b)
