"""``ensemble``: the compiled DOP853 against scipy's, the closed form and the energy; bad input.

scipy's ``solve_ivp(method="DOP853")`` on ``dynamics.reduced_rhs`` / ``constrained_rhs`` is the
independent reference: the compiled solver must take the same steps (equal ``nfev``) and land
on the same states to rounding.
"""

from __future__ import annotations

import re
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from conftest import REFERENCE
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from scipy.integrate import solve_ivp

import hydrosleigh
from hydrosleigh import EnsembleError, Sleigh, ensemble, simulate
from hydrosleigh.dynamics import constrained_rhs, energy, reduced_rhs
from hydrosleigh.integrate import _ensemble as ensemble_module
from hydrosleigh.integrate._ensemble import _integrate

RTOL, ATOL = 1e-10, 1e-12
T_FINAL = 20.0
STATES = np.array(
    [
        [0.0, 0.8, 0.0, 0.0, 0.0],
        [0.45, -0.3, 1.0, -2.0, 0.5],
        [-0.7, 0.05, -2.5, 3.0, 1.0],
    ]
)


def sleigh_with(alpha: float, Z: float, L1: float, L2: float) -> Sleigh:
    """The reference sleigh with the signs (or zeros) of ``alpha, Z, L1, L2`` changed."""
    return Sleigh(**{**REFERENCE, "alpha": alpha, "Z": Z, "L1": L1, "L2": L2})


SIGNED = [
    pytest.param(a * 0.9, z * 0.6, l1 * 0.4, l2, id=f"a{a:+.0f}Z{z:+.0f}L1{l1:+.0f}L2{l2}")
    for a in (-1, 1)
    for z in (-1, 1)
    for l1 in (-1, 1)
    for l2 in (0.0, 0.2)
]
DEGENERATE = [
    pytest.param(0.0, -0.6, 0.4, 0.2, id="alpha0"),
    pytest.param(-0.9, 0.0, 0.4, 0.2, id="Z0"),
    pytest.param(-0.9, -0.6, 0.0, 0.2, id="L10"),
    pytest.param(-0.9, 0.0, 0.0, 0.0, id="Z0L10"),
]


def run(sleigh, y0, system="reduced", t_eval=None, rtol=RTOL, atol=ATOL, t_final=T_FINAL):
    return _integrate(
        sleigh, y0, t_final, rtol=rtol, atol=atol, t_eval=t_eval, system=system,
        max_steps=10**6,
    )  # fmt: skip


def scipy_run(sleigh, row, system, t_eval=None, rtol=RTOL, atol=ATOL, t_final=T_FINAL):
    """``solve_ivp(DOP853)`` from a row ``(omega, v1, theta, x, y)``; rows back and nfev."""
    if system == "reduced":
        rhs, args, y0 = reduced_rhs, sleigh.reduced_args, np.asarray(row, dtype=float)
    else:
        rhs, args = constrained_rhs, sleigh.full_args
        y0 = np.concatenate([sleigh.tensor @ np.array([row[0], row[1], 0.0]), row[2:]])
    sol = solve_ivp(
        lambda t, y: rhs(t, y, *args), (0.0, t_final), y0, method="DOP853",
        rtol=rtol, atol=atol, t_eval=t_eval,
    )  # fmt: skip
    assert sol.success
    ys = sol.y if t_eval is not None else sol.y[:, -1:]
    if system != "reduced":
        xi = np.linalg.inv(sleigh.tensor) @ ys[:3]
        ys = np.vstack([xi[:2], ys[3:]])
    return ys.T, sol.nfev


def assert_rounding_close(got, want, digits=2e-13):
    """Equal to rounding: the difference is within ``digits`` of the row's magnitude.

    The rounding of the two codes differs (sums in BLAS order in scipy) and the flow carries
    it on: 2e-13 is reached by the final states at rtol 1e-10; the dense output and rtol 1e-6
    (long steps) reach 1e-12.
    """
    scale = np.maximum(np.abs(want), 1.0)
    np.testing.assert_array_less(np.abs(got - want), digits * scale)


# ---- the same steps as scipy --------------------------------------------------------------
@pytest.mark.parametrize("system", ["reduced", "constrained"])
@pytest.mark.parametrize(("alpha", "Z", "L1", "L2"), SIGNED + DEGENERATE)
def test_same_steps_and_states_as_scipy(system, alpha, Z, L1, L2):
    sleigh = sleigh_with(alpha, Z, L1, L2)
    got = run(sleigh, STATES, system)
    assert np.all(got.status == 0)
    for i, row in enumerate(STATES):
        want, nfev = scipy_run(sleigh, row, system)
        assert got.nfev[i] == nfev, f"row {i}: {got.nfev[i]} evaluations, scipy {nfev}"
        assert_rounding_close(got.states[i], want[0])


@pytest.mark.parametrize("system", ["reduced", "constrained"])
def test_dense_output_at_t_eval_matches_scipy(reference_sleigh, system):
    t_eval = np.concatenate([[0.0], np.sort(np.random.default_rng(1).uniform(0, T_FINAL, 40))])
    t_eval = np.append(t_eval, T_FINAL)
    got = run(reference_sleigh, STATES, system, t_eval=t_eval)
    assert got.states.shape == (len(STATES), t_eval.size, 5)
    for i, row in enumerate(STATES):
        want, nfev = scipy_run(reference_sleigh, row, system, t_eval=t_eval)
        assert got.nfev[i] == nfev  # the 3 extra stages of the interpolant, on the same steps
        assert_rounding_close(got.states[i], want, digits=1e-12)
    np.testing.assert_allclose(got.states[:, 0], STATES, rtol=0, atol=1e-15)  # round trip I, Iinv


@pytest.mark.parametrize("rtol", [1e-6, 1e-13])
def test_same_steps_at_loose_and_tight_tolerances(reference_sleigh, rtol):
    got = run(reference_sleigh, STATES, rtol=rtol, atol=rtol * 1e-2)
    for i, row in enumerate(STATES):
        want, nfev = scipy_run(reference_sleigh, row, "reduced", rtol=rtol, atol=rtol * 1e-2)
        assert got.nfev[i] == nfev
        assert_rounding_close(got.states[i], want[0], digits=1e-12)


@pytest.mark.parametrize(
    "row",
    [
        pytest.param([0.0, 0.0, 0.3, 1.0, -1.0], id="rest"),
        pytest.param([0.0, 1.5, 0.0, 0.0, 0.0], id="on-the-line"),  # s = Z v1 + rho alpha = 0
    ],
)
def test_equilibria_stay_put_as_in_scipy(reference_sleigh, row):
    """On an equilibrium the motion is a straight line (or rest) and the error estimates are
    rounding alone, so the step count is whatever rounding makes it (on the line 6 or 7
    steps in either solver, as the CPU rounds): not compared exactly, but in a band (a
    handful of long steps; a moving state takes about 60), and the states to the tolerance
    (each of at most 10 steps keeps its local error within ``atol + rtol |y|``)."""
    row = np.array(row)
    if row[1] != 0.0:
        row[1] = -reference_sleigh.rho_alpha / reference_sleigh.Z  # omega = 0 on the line
    got = run(reference_sleigh, row[None, :])
    want, nfev = scipy_run(reference_sleigh, row, "reduced")
    steps = [(n - 2) // 12 for n in (got.nfev[0], nfev)]  # 12 evaluations a step, 2 to start
    assert max(steps) <= 10 and abs(steps[0] - steps[1]) <= 2, steps
    np.testing.assert_allclose(got.states[0], want[0], rtol=10 * RTOL, atol=10 * ATOL)
    np.testing.assert_allclose(got.states[0, :2], row[:2], atol=1e-12)


# ---- independent checks ---------------------------------------------------------------------
@pytest.mark.parametrize(("alpha", "Z", "L1", "L2"), SIGNED[::3] + DEGENERATE)
def test_agrees_with_the_closed_form(alpha, Z, L1, L2):
    sleigh = sleigh_with(alpha, Z, L1, L2)
    t_eval = np.linspace(0.0, T_FINAL, 21)
    got = ensemble(sleigh, STATES, T_FINAL, rtol=1e-12, atol=1e-14, t_eval=t_eval)
    for i, row in enumerate(STATES):
        exact = simulate(sleigh, row, (0.0, T_FINAL), method="exact", t_eval=t_eval)
        want = np.column_stack([exact.omega, exact.v1, exact.theta, exact.x, exact.y])
        np.testing.assert_allclose(got[i], want, rtol=0, atol=1e-10)  # seen: 1e-11


@pytest.mark.parametrize("system", ["reduced", "constrained"])
def test_energy_is_conserved(reference_sleigh, system):
    rng = np.random.default_rng(7)
    y0 = np.column_stack([rng.uniform(-1, 1, (200, 2)), rng.uniform(-3, 3, (200, 3))])
    final = ensemble(reference_sleigh, y0, 50.0, system=system)
    s = reference_sleigh
    h0, h1 = energy(y0[:, 0], y0[:, 1], s.J, s.M, s.L2), energy(*final[:, :2].T, s.J, s.M, s.L2)
    assert np.max(np.abs(h1 - h0) / h0) < 1e-8


def test_threads_and_chunks_do_not_change_results(reference_sleigh, monkeypatch):
    numba = pytest.importorskip("numba")
    rng = np.random.default_rng(3)
    y0 = np.column_stack([rng.uniform(-1, 1, (37, 2)), np.zeros((37, 3))])
    threads = numba.get_num_threads()
    whole = ensemble(reference_sleigh, y0, 5.0)
    numba.set_num_threads(1)
    try:
        monkeypatch.setattr(ensemble_module, "CHUNK", 5)
        chunked = ensemble(reference_sleigh, y0, 5.0)
    finally:
        numba.set_num_threads(threads)
    np.testing.assert_array_equal(chunked, whole)


def test_calls_from_several_threads_agree(reference_sleigh):
    rng = np.random.default_rng(4)
    y0 = np.column_stack([rng.uniform(-1, 1, (50, 2)), np.zeros((50, 3))])
    alone = ensemble(reference_sleigh, y0, 5.0)
    with ThreadPoolExecutor(4) as pool:
        together = list(pool.map(lambda _: ensemble(reference_sleigh, y0, 5.0), range(8)))
    for got in together:
        np.testing.assert_array_equal(got, alone)


def test_shapes_dtypes_and_the_v2_column(reference_sleigh):
    assert ensemble(reference_sleigh, np.empty((0, 5)), 1.0).shape == (0, 5)
    ints = np.array([[0, 1, 0, 0, 0], [1, 0, 2, 0, 0]])
    np.testing.assert_array_equal(
        ensemble(reference_sleigh, ints, 2.0),
        ensemble(reference_sleigh, ints.astype(float).tolist(), 2.0),
    )
    with_v2 = np.column_stack([STATES, np.zeros(len(STATES))])
    np.testing.assert_array_equal(
        ensemble(reference_sleigh, with_v2, 2.0), ensemble(reference_sleigh, STATES, 2.0)
    )


def test_import_does_not_load_numba():
    code = "import sys, hydrosleigh; print('numba' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
    assert hydrosleigh.ensemble is ensemble


# ---- failures -------------------------------------------------------------------------------
def test_overflowing_row_is_named_and_the_rest_kept(reference_sleigh):
    y0 = np.vstack([STATES, [[0.0, 1e200, 0.0, 0.0, 0.0]], STATES[:1]])
    with pytest.raises(
        EnsembleError, match=r"1 of 5 trajectories failed; the first, row 3 "
    ) as info:
        ensemble(reference_sleigh, y0, 2.0)
    assert info.value.status.tolist() == [0, 0, 0, 2, 0]
    assert np.all(np.isnan(info.value.states[3]))
    kept = info.value.states[[0, 1, 2, 4]]
    np.testing.assert_array_equal(kept, ensemble(reference_sleigh, y0[[0, 1, 2, 4]], 2.0))


def test_step_underflow_is_reported_where_scipy_fails(reference_sleigh):
    row = np.array([0.0, 1e100, 0.0, 0.0, 0.0])  # the step wanted is below 10 ulp of t = 0
    with pytest.warns(RuntimeWarning):  # scipy's overflow in the trial stages
        sol = solve_ivp(
            lambda t, y: reduced_rhs(t, y, *reference_sleigh.reduced_args), (0.0, 1.0), row,
            method="DOP853", rtol=RTOL, atol=ATOL,
        )  # fmt: skip
    assert sol.status == -1 and "less than spacing" in sol.message
    got = run(reference_sleigh, row[None, :], t_final=1.0)
    assert got.status.tolist() == [1] and got.nfev.tolist() == [sol.nfev]
    with pytest.raises(EnsembleError, match=re.escape("step size underflow at t=0.0")):
        ensemble(reference_sleigh, row[None, :], 1.0)


def test_tiny_atol_fails_as_in_scipy(reference_sleigh):
    row = np.array([0.0, 0.8, 0.0, 0.0, 0.0])
    with pytest.warns(RuntimeWarning):  # scipy's norm of f / atol overflows
        sol = solve_ivp(
            lambda t, y: reduced_rhs(t, y, *reference_sleigh.reduced_args), (0.0, 2.0), row,
            method="DOP853", rtol=RTOL, atol=1e-300,
        )  # fmt: skip
    got = run(reference_sleigh, row[None, :], atol=1e-300, t_final=2.0)
    assert sol.status == -1 and got.status.tolist() == [1] and got.nfev.tolist() == [sol.nfev]


def test_step_limit_is_reported(reference_sleigh):
    with pytest.raises(EnsembleError, match="max_steps steps taken before t_final"):
        ensemble(reference_sleigh, STATES, 50.0, max_steps=10)


# ---- bad input ------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"sleigh": "not a sleigh"}, TypeError, "sleigh must be"),
        ({"y0": STATES[0]}, ValueError, r"y0 must have shape \(n, 5\)"),
        ({"y0": np.zeros((3, 4))}, ValueError, r"y0 must have shape"),
        ({"y0": STATES.astype(complex)}, TypeError, "y0 must be an array of real numbers"),
        ({"y0": STATES > 0}, TypeError, "y0 must be an array of real numbers"),
        ({"y0": [[1, 2, 3, 4, 5], [1, 2]]}, TypeError, "y0 must be an array of real"),
        ({"y0": [["a"] * 5]}, TypeError, "y0 must be an array of real numbers"),
        ({"y0": [[0.0, np.nan, 0, 0, 0]]}, ValueError, "y0 must be finite: row 0"),
        ({"y0": [[0, 1, 0, 0, 0, 0.1]]}, ValueError, "v2 = 0, row 0 has v2=0.1"),
        ({"t_final": 0.0}, ValueError, "t_final must be > 0"),
        ({"t_final": -1.0}, ValueError, "t_final must be > 0"),
        ({"t_final": np.inf}, ValueError, "t_final must be finite"),
        ({"t_final": "1"}, TypeError, "t_final must be a real number"),
        ({"rtol": 1e-16}, ValueError, "rtol must lie in"),
        ({"rtol": 1.0}, ValueError, "rtol must lie in"),
        ({"rtol": np.nan}, ValueError, "rtol must be finite"),
        ({"atol": 0.0}, ValueError, "atol must be > 0"),
        ({"atol": [1e-12] * 5}, TypeError, "atol must be a real number"),
        ({"t_eval": []}, ValueError, "t_eval must be a non-empty 1-D array"),
        ({"t_eval": [[0.0, 1.0]]}, ValueError, "t_eval must be a non-empty 1-D array"),
        ({"t_eval": [0.0, 2.0, 1.0]}, ValueError, "t_eval must be strictly increasing"),
        ({"t_eval": [1.0, 1.0]}, ValueError, "t_eval must be strictly increasing"),
        ({"t_eval": [-0.1, 1.0]}, ValueError, r"t_eval must lie in \[0, t_final\]"),
        ({"t_eval": [0.0, 5.5]}, ValueError, r"t_eval must lie in \[0, t_final\]"),
        ({"t_eval": [0.0, np.nan]}, ValueError, "t_eval must be finite"),
        ({"t_eval": ["0"]}, TypeError, "t_eval must be an array of real numbers"),
        ({"system": "kirchhoff"}, ValueError, "system must be one of"),
        ({"system": ["reduced"]}, ValueError, "system must be one of"),
        ({"max_steps": 2**63}, ValueError, "max_steps must be >= 1"),
        ({"max_steps": 0}, ValueError, "max_steps must be >= 1"),
        ({"max_steps": 1.5}, TypeError, "max_steps must be an integer"),
    ],
)
def test_bad_input_is_refused_by_name(reference_sleigh, kwargs, error, match):
    call = {"sleigh": reference_sleigh, "y0": STATES, "t_final": 5.0, **kwargs}
    sleigh, y0, t_final = call.pop("sleigh"), call.pop("y0"), call.pop("t_final")
    with pytest.raises(error, match=match):
        ensemble(sleigh, y0, t_final, **call)


def test_constrained_needs_the_full_tensor():
    reduced_only = Sleigh(J=2.5, M=1.2, L1=0.4, L2=0.2, Z=-0.6, rho=1.0, alpha=-0.9)
    with pytest.raises(ValueError, match="the unreduced equations need N, beta, kappa"):
        ensemble(reduced_only, STATES, 1.0, system="constrained")


finite_rows = hnp.arrays(
    np.float64,
    st.tuples(st.integers(0, 4), st.just(5)),
    elements=st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False),
)


@given(
    y0=st.sampled_from([np.float64, np.float32, np.int64, np.complex128, np.bool_]).flatmap(
        lambda dtype: hnp.arrays(dtype, hnp.array_shapes(min_dims=1, max_dims=3, max_side=6))
    ),
    t_final=st.floats(allow_nan=True, allow_infinity=True) | st.integers(-3, 3),
    rtol=st.floats(allow_nan=True, allow_infinity=True),
)
def test_hostile_input_is_refused_or_integrated(y0, t_final, rtol):
    sleigh = Sleigh(**REFERENCE)
    try:
        got = ensemble(sleigh, y0, t_final, rtol=rtol, max_steps=20_000)
    except (TypeError, ValueError) as err:
        assert any(name in str(err) for name in ("y0", "t_final", "rtol"))
        return
    except EnsembleError as err:  # too fast to follow within max_steps, or overflow
        assert np.all(np.isnan(err.states[err.status != 0]))
        assert np.all(np.isfinite(err.states[err.status == 0]))
        return
    assert got.shape == (y0.shape[0], 5)
    assert np.all(np.isfinite(got))


@given(y0=finite_rows, t_final=st.floats(1e-9, 10.0), rtol=st.floats(1e-12, 1e-3))
def test_finite_states_give_finite_states(y0, t_final, rtol):
    sleigh = Sleigh(**REFERENCE)
    try:
        got = ensemble(sleigh, y0, t_final, rtol=rtol, max_steps=20_000)
    except EnsembleError as err:
        assert set(err.status.tolist()) <= {0, 3}  # fast motion from |v| ~ 1e3, never NaN
        return
    assert got.shape == y0.shape
    assert np.all(np.isfinite(got))


@given(
    t_eval=st.none()
    | hnp.arrays(np.float64, st.integers(0, 4), elements=st.floats(allow_nan=True, width=64))
    | st.lists(st.integers(-2, 3), max_size=4),
    atol=st.floats(allow_nan=True, allow_infinity=True) | st.text(max_size=2),
    system=st.sampled_from(["reduced", "constrained", "chaplygin-lamb", ""]),
)
def test_hostile_t_eval_atol_system_are_refused_or_integrated(t_eval, atol, system):
    sleigh = Sleigh(**REFERENCE)
    try:
        got = ensemble(sleigh, STATES, 2.0, atol=atol, t_eval=t_eval, system=system)
    except (TypeError, ValueError) as err:
        assert any(name in str(err) for name in ("t_eval", "atol", "system"))
        return
    except EnsembleError as err:
        # atol < 1e-150: (f / atol)^2 overflows, so does scipy's step (status 1). On the
        # impulses, omega = 0 comes back from I^-1 p as a rounding residue that drives the
        # pose (0 at the start): below eps rtol (2.2e-26 at the default rtol 1e-10; seen:
        # fails at 1e-26, not at 3e-26, native and generic x86-64) no step meets atol on it,
        # and max_steps is reached (status 3). 100 eps rtol: a margin for other roundings.
        status = set(err.status.tolist())
        residue = system == "constrained" and atol < 100 * np.finfo(float).eps * 1e-10
        assert (atol < 1e-150 and status <= {0, 1}) or (residue and status <= {0, 1, 3})
        assert np.all(np.isnan(err.states[err.status != 0]))
        return
    times = np.asarray(t_eval, dtype=float) if t_eval is not None else None
    assert got.shape == ((len(STATES), 5) if times is None else (len(STATES), times.size, 5))
    assert np.all(np.isfinite(got))
    if times is not None:
        assert np.all(np.diff(times) > 0) and 0.0 <= times[0] and times[-1] <= 2.0
