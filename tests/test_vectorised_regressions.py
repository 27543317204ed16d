"""Regressions of analysis.vectorised (issue 13, part 3): the exact reproducers, and searches
where the compiled paths went wrong.

* on ``ell`` with ``omega = 0`` (a straight line): no centre distance in ``limit_circles``
  either (it gave 0 with no centres);
* ``monodromies`` at small ``h/h0`` with small ``L1, Z``, where the heading swings by many
  radians a period: the rule size now bounds its growth off the real axis;
* ``limit_circles`` where the heading is a quadrature (``Z, L1`` near 0): computed over the
  tails, no longer refused; a row the scalar analysis refuses is NaN and marked ``refused``,
  never the batch's error;
* ``monodromies`` works in blocks: its work memory does not grow with the number of states.
"""

from __future__ import annotations

import math
import tracemalloc

import numpy as np
import pytest
from cases import SIGN_CASES, case_id, sleigh_for
from hypothesis import given, settings
from hypothesis import strategies as st
from test_vectorised import SHIFT_RTOL

from hydrosleigh import Sleigh
from hydrosleigh.analysis import (
    analyze,
    exact_solution,
    limit_circles,
    monodromy,
    state_at_energy,
)
from hydrosleigh.analysis import path as path_module
from hydrosleigh.analysis import vectorised as vec

REFERENCE = Sleigh(J=2.5, M=1.2, L1=0.4, L2=0.2, Z=-0.6, N=3.0, rho=1.0, alpha=-0.9)
ILL_CONDITIONED = (0.0983727511149758, 20.98888100127477, 0.0, -0.08224176957828147,
                   -0.042511619780455694, -0.07827487180899322)  # fmt: skip
"""``L1 = 0``, ``Z ~ 0.04``: the heading's closed form is ill-conditioned (a quadrature)."""
ILL_STATE = (-5.20845597621179, -1.8444697421980334)  # h/h0 = 1.067


def _sleigh(params) -> Sleigh:
    J, M, L1, L2, Z, a = params
    return Sleigh(J=J, M=M, L1=L1, L2=L2, Z=Z, rho=1.0, alpha=a)


def _one(values) -> np.ndarray:
    return np.array([float(values)])


@pytest.mark.parametrize("case", SIGN_CASES, ids=case_id)
def test_a_straight_equilibrium_has_no_centre_distance_in_any_path(case):
    """On ``ell`` at ``omega = 0`` the sleigh moves on a straight line, which has no centre:
    ``limit_circles`` gave distance 0 with centres ``None`` (the issue: the compiled path's
    NaN differed from it); now all three paths say no distance."""
    sleigh = sleigh_for(case)
    v1 = -sleigh.rho_alpha / sleigh.Z  # L1 omega + Z v1 + rho alpha = 0 at omega = 0
    lc = limit_circles(sleigh, (0.0, v1))
    assert lc.distance is None and lc.centre_plus is None and math.isinf(lc.r_plus)
    assert analyze(sleigh, (0.0, v1))["centre_distance"] is None
    got = vec.centre_distances(sleigh, _one(0.0), _one(v1))
    assert np.isnan(got.distance[0]) and not got.scalar[0] and not got.refused[0]
    circle = (0.3, -(sleigh.L1 * 0.3 + sleigh.rho_alpha) / sleigh.Z)  # on ell, a circle
    assert limit_circles(sleigh, circle).distance == 0.0
    assert vec.centre_distances(sleigh, _one(circle[0]), _one(circle[1])).distance[0] == 0.0


def test_the_reported_straight_equilibrium():
    assert limit_circles(REFERENCE, (0.0, -1.5)).distance is None
    assert np.isnan(vec.centre_distances(REFERENCE, _one(0.0), _one(-1.5)).distance[0])


def _compare_monodromies(params, states) -> float:
    """The worst ``|Delta z - Delta z_ref| / |Delta z_ref|`` over the rows, ``Delta z_ref``
    that of :func:`monodromy` (:attr:`~hydrosleigh.analysis.ExactSolution.period_shift`,
    without the annulus, whose search overflows on some of these rows)."""
    m = vec.monodromies(params, states[:, 0], states[:, 1])
    assert not m.refused.any()
    worst = 0.0
    for i, (w, v) in enumerate(states):
        want = exact_solution(_sleigh(params[i]), (w, v, 0.0, 0.0, 0.0)).period_shift
        worst = max(worst, abs(complex(m.delta_x[i], m.delta_y[i]) - want) / abs(want))
    return worst


def test_the_reported_small_energy_monodromy():
    """``h/h0 = 4.8e-4``, ``L1, Z ~ -0.05``: off by 2.7e-8 relative before (24 nodes where
    the heading's growth needed 40)."""
    params = np.array([[6.649943458213855, 11.834281034323956, -0.04571922257945776,
                        -4.585163783128544, -0.07630166351211723, 3.184130169755983]])  # fmt: skip
    states = np.array([[1.1442721070278503, 0.01569748424859807]])
    m = vec.monodromies(params, states[:, 0], states[:, 1])
    ref = monodromy(_sleigh(params[0]), tuple(states[0]))  # correct to 6e-15 (the issue)
    want = complex(ref.delta_x, ref.delta_y)
    assert abs(complex(m.delta_x[0], m.delta_y[0]) - want) <= SHIFT_RTOL * abs(want)
    assert vec.MOTIONS[m.motion[0]] == ref.motion.value and not m.scalar[0]


def _small_rows(draw, count: int):
    """``count`` rows with ``|L1|, |Z|`` 0 or in ``[1e-3, 0.2]`` (not both 0) and
    ``h/h0`` in ``[1e-6, 1e-2]``, each with its own parameters."""
    params, states = [], []
    for _ in range(count):
        J, M = (draw(st.floats(0.05, 30.0)) for _ in range(2))
        L2 = draw(st.floats(-0.99, 0.99)) * math.sqrt(J * M)
        L1, Z = (draw(st.sampled_from([0.0, 1.0, -1.0])) * draw(st.floats(1e-3, 0.2))
                 for _ in range(2))  # fmt: skip
        Z = Z if L1 != 0.0 or Z != 0.0 else 0.1
        alpha = draw(st.floats(0.05, 5.0)) * draw(st.sampled_from([1.0, -1.0]))
        sleigh = Sleigh(J=J, M=M, L1=L1, L2=L2, Z=Z, rho=1.0, alpha=alpha)
        fraction = 10.0 ** draw(st.floats(-6.0, -2.0))
        state = state_at_energy(sleigh, fraction * sleigh.h0, draw(st.floats(-math.pi, math.pi)))
        params.append(sleigh.reduced_args)
        states.append((state.omega, state.v1))
    return np.array(params), np.array(states)


@pytest.mark.slow
@settings(max_examples=20)
@given(st.data())
def test_hypothesis_small_energies_and_small_l1_z_match_monodromy(data):
    """Over 2000 such rows (seeded) 305 were off by more than 1e-12 before, the worst by 1e-6;
    now the worst is 3.8e-14 over 5000 (and 1.1e-13 over 3000 rows of any ``L1, Z`` and
    ``h/h0`` up to 0.999). The tolerance is the fast path's own (``SHIFT_RTOL`` of
    test_vectorised)."""
    params, states = _small_rows(data.draw, 10)
    assert _compare_monodromies(params, states) <= SHIFT_RTOL


def test_a_refused_monodromy_row_is_nan_and_the_others_computed(monkeypatch):
    """Rows near ``h0`` go to the scalar analysis; with no work budget it refuses them."""
    states = [state_at_energy(REFERENCE, f * REFERENCE.h0, 0.3) for f in (0.5, 1 - 1e-6)]
    w, v = np.array([s.omega for s in states]), np.array([s.v1 for s in states])
    before = vec.monodromies(REFERENCE, w, v)
    assert before.scalar.tolist() == [False, True] and not before.refused.any()
    monkeypatch.setattr(path_module, "MAX_PANELS", 1)
    with pytest.raises(ValueError, match="MAX_PANELS"):
        monodromy(REFERENCE, (w[1], v[1]))
    m = vec.monodromies(REFERENCE, w, v)
    assert m.refused.tolist() == [False, True]
    assert np.isnan([m.delta_x[1], m.delta_y[1]]).all() and m.motion[1] == -1
    assert m.period[1] == before.period[1]  # the closed forms are still there
    for a, b in zip(m[:5], before[:5], strict=True):
        assert a[0] == b[0]


def _with_the_ill_conditioned_row():
    """The issue's state between two states of the reference sleigh above ``h0``."""
    good = [state_at_energy(REFERENCE, f * REFERENCE.h0, 0.4) for f in (1.5, 2.5)]
    reference = np.array(REFERENCE.reduced_args)
    params = np.array([reference, ILL_CONDITIONED, reference])
    w = np.array([good[0].omega, ILL_STATE[0], good[1].omega])
    v = np.array([good[0].v1, ILL_STATE[1], good[1].v1])
    return params, w, v


@pytest.mark.slow
def test_the_centre_distance_where_the_heading_is_a_quadrature():
    """The issue's state: ``limit_circles`` refused it (the heading's closed form loses more
    than 1e-12 rad there, and the tails needed it); now the heading is a quadrature over the
    tails (5 s unloaded). DOP853 of the reduced system and the contact point at rtol 1e-13,
    settled at ``|Y| = 16`` and ``19``, gives 21.913799449398 and 21.913799449404 (the issue's
    two references 21.91379944940); the heading's rounding, ``1.1e-12`` rad, bounds the rest."""
    params, w, v = _with_the_ill_conditioned_row()
    got = vec.centre_distances(params, w, v)
    assert got.scalar[1] and not got.refused.any()
    assert abs(got.distance[1] - 21.91379944940) <= 1e-11 * 21.91379944940


def test_a_refused_centre_distance_is_nan_and_the_batch_goes_on(monkeypatch):
    """With a work budget the quadrature heading of the tails exceeds, ``limit_circles``
    refuses the issue's state: the row is NaN and ``refused``, the others computed."""
    params, w, v = _with_the_ill_conditioned_row()
    monkeypatch.setattr(path_module, "MAX_PANELS", 100_000)
    with pytest.raises(ValueError, match="MAX_PANELS = 100000"):
        limit_circles(_sleigh(ILL_CONDITIONED), ILL_STATE)
    got = vec.centre_distances(params, w, v)
    assert got.refused.tolist() == [False, True, False] and np.isnan(got.distance[1])
    for i in (0, 2):
        want = limit_circles(REFERENCE, (w[i], v[i])).distance
        assert abs(got.distance[i] - want) <= 1e-12 * want  # the tests' tolerance for it


def _level_states(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """``n`` states of the reference sleigh, ``h/h0`` uniform in ``[0.02, 0.98]``."""
    rng = np.random.default_rng(seed)
    s = REFERENCE
    angle = rng.uniform(-math.pi, math.pi, n)
    c, d = np.cos(angle), np.sin(angle)
    unit = 0.5 * (s.J * c * c + s.M * d * d - 2.0 * s.L2 * c * d)
    scale = np.sqrt(rng.uniform(0.02, 0.98, n) * s.h0 / unit)
    return scale * c, scale * d


def test_monodromies_work_memory_does_not_grow_with_the_states():
    """Peak traced memory beyond the results, over two and a half blocks: the bound of
    ``MONODROMY_ROWS`` (32 MiB; before the blocks it was 290 bytes a state, 2.9 GiB at 1e7)."""
    n = 5 * vec.MONODROMY_ROWS // 2
    w, v = _level_states(n, 1)
    vec.monodromies(REFERENCE, w[:3], v[:3])  # load the kernels first
    tracemalloc.start()
    try:
        start = tracemalloc.get_traced_memory()[0]
        m = vec.monodromies(REFERENCE, w, v)
        peak = tracemalloc.get_traced_memory()[1] - start
    finally:
        tracemalloc.stop()
    assert peak - sum(a.nbytes for a in m) < 32 * 2**20


def test_blocks_give_the_rows_of_one_call(monkeypatch):
    """Blocks of 7 rows, each row with its own parameters: the same rows as one block, and
    an overflowing state named by its index in the whole call."""
    w, v = _level_states(40, 2)
    params = np.repeat(np.array([REFERENCE.reduced_args]), 40, axis=0)
    params[::3, 2] *= 0.5  # other parameter sets on some rows
    whole = vec.monodromies(params, w, v)
    monkeypatch.setattr(vec, "MONODROMY_ROWS", 7)
    for a, b in zip(vec.monodromies(params, w, v), whole, strict=True):
        np.testing.assert_array_equal(a, b)
    w[30] = 1e200
    with pytest.raises(ValueError, match="index 30"):
        vec.monodromies(params, w, v)


def test_a_sweep_leaves_a_refused_state_to_its_point_by_point_status(monkeypatch):
    """The sweep's evaluator raises for a design with a refused state, so that the sweep
    computes that design point by point and gives the state status ``refused``."""
    from hydrosleigh.sweep.quantities import evaluate

    monkeypatch.setattr(path_module, "MAX_PANELS", 100_000)
    w, v = _one(ILL_STATE[0]), _one(ILL_STATE[1])
    with pytest.raises(ValueError, match="refused 1 state"):
        evaluate(_sleigh(ILL_CONDITIONED), w, v, ["centre_distance"])
