"""Energies with a prescribed Delta theta near h0 (Proposition 4.2 and Figure 4)."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from cases import sleigh_for

from hydrosleigh import simulate
from hydrosleigh.analysis import (
    PlanarMotion,
    delta_theta,
    energies_with_rotation,
    energy_for_delta_theta,
    monodromy,
    state_at_energy,
)


@pytest.mark.parametrize("target", [-4 * math.pi, -11 * math.pi / 7, -math.e * math.pi / 2])
@pytest.mark.parametrize("L2", [0.0, 0.3])
def test_figure_4_energies_give_the_wanted_delta_theta(target, L2):
    sleigh = sleigh_for((1.0, -1.0, 1.0, L2))  # sign(rho alpha) P > 0: Delta theta < 0
    h = float(energy_for_delta_theta(sleigh, target))
    assert 0 < h < sleigh.h0
    assert float(delta_theta(sleigh, h)) == pytest.approx(target, rel=1e-12)
    state = state_at_energy(sleigh, h, 0.5)
    m = monodromy(sleigh, state)
    end = simulate(sleigh, state, (0.0, m.period), t_eval=[m.period])
    assert end.theta[0] == pytest.approx(target, rel=1e-9)
    expected = {-4 * math.pi: PlanarMotion.UNBOUNDED, -11 * math.pi / 7:
                PlanarMotion.ANNULUS_PERIODIC}.get(target, PlanarMotion.ANNULUS_DENSE)  # fmt: skip
    assert m.motion is expected


def test_wrong_sign_target_is_refused():
    sleigh = sleigh_for((1.0, -1.0, 1.0, 0.0))
    with pytest.raises(ValueError, match="sign"):
        energy_for_delta_theta(sleigh, 1.0)
    with pytest.raises(ValueError, match=r"P = 0|Delta theta = 0"):
        energy_for_delta_theta(sleigh_for((1.0, -1.0, 1.0, 0.0), L1=0.0), -1.0)


@pytest.mark.parametrize("rotation", [Fraction(2, 5), 0, math.sqrt(2) - 1])
@pytest.mark.parametrize("case", [(1.0, -1.0, 1.0, 0.0), (-1.0, 1.0, 1.0, 0.3)])
def test_energies_with_rotation(rotation, case):
    sleigh = sleigh_for(case)
    delta = 0.05 * sleigh.h0
    hs = energies_with_rotation(sleigh, rotation, delta=delta, count=6)
    assert np.all(np.diff(hs) > 0) and hs[0] > sleigh.h0 - delta and hs[-1] < sleigh.h0
    nu = delta_theta(sleigh, hs) / (2 * math.pi)
    frac = (nu - float(rotation)) % 1.0
    assert np.all(np.minimum(frac, 1 - frac) < 1e-9)
    assert np.all(np.abs(np.diff(np.round(nu - float(rotation)))) == 1)  # none skipped
    # the first one, checked by integration
    state = state_at_energy(sleigh, float(hs[0]), 1.0)
    m = monodromy(sleigh, state)
    end = simulate(sleigh, state, (0.0, m.period), t_eval=[m.period])
    assert end.theta[0] / (2 * math.pi) == pytest.approx(nu[0], rel=1e-9)
