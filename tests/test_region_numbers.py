"""analysis.vectorised.region_numbers: each state labelled as region() labels it."""

from __future__ import annotations

import numpy as np
import pytest
from cases import SIGN_CASES, sleigh_for
from test_vectorised import DEGENERATE, spread_states

from hydrosleigh.analysis import LABELS, region
from hydrosleigh.analysis import vectorised as vec

SLEIGHS = [sleigh_for(c) for c in SIGN_CASES] + list(DEGENERATE.values())


def label_number(sleigh, state) -> int:
    label = region(sleigh, state).label
    return 0 if label is None else LABELS.index(label) + 1


def test_rows_with_their_own_parameters_match_region():
    rows, params = [], []
    for sleigh in SLEIGHS:
        for state in spread_states(sleigh, fractions=(0.5, 1.3, 3.0, 7.0)):
            rows.append(state)
            params.append(sleigh.reduced_args)
    rows, params = np.array(rows), np.array(params)
    shuffle = np.random.default_rng(3).permutation(len(rows))
    rows, params = rows[shuffle], params[shuffle]
    got = vec.region_numbers(params, rows[:, 0], rows[:, 1])
    want = [label_number(vec._sleigh(params, i), tuple(rows[i])) for i in range(len(rows))]
    assert got.tolist() == want
    assert set(got.tolist()) >= {1, 2, 3, 4, 5, 6, 7}  # every region is met


@pytest.mark.parametrize("params", [SLEIGHS[0], np.array([SLEIGHS[0].reduced_args])], ids=str)
def test_one_parameter_set(params):
    states = spread_states(SLEIGHS[0], fractions=(0.5, 1.3, 3.0))
    got = vec.region_numbers(params, states[:, 0], states[:, 1])
    assert got.tolist() == [label_number(SLEIGHS[0], tuple(s)) for s in states]
    assert vec.region_numbers(params, np.empty(0), np.empty(0)).shape == (0,)


def test_bad_input_is_refused_by_name():
    with pytest.raises(ValueError, match="omega must be finite"):
        vec.region_numbers(SLEIGHS[0], np.array([np.inf]), np.array([0.1]))
    with pytest.raises(TypeError, match="params"):
        vec.region_numbers(np.zeros((3, 6)), np.array([0.1]), np.array([0.1]))
