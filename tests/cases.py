"""Parameter cases for the analysis tests: every sign of alpha, Z, L1, with L2 = 0 and != 0."""

from __future__ import annotations

import itertools

import numpy as np

from hydrosleigh import Sleigh, simulate

SIGN_CASES = list(itertools.product((1.0, -1.0), (1.0, -1.0), (1.0, -1.0), (0.0, 0.3)))
"""``(sign alpha, sign Z, sign L1, L2)``."""


def case_id(case) -> str:
    sa, sz, sl, l2 = case
    return f"a{'+' if sa > 0 else '-'}Z{'+' if sz > 0 else '-'}L1{'+' if sl > 0 else '-'}L2={l2}"


def sleigh_for(case, J=2.5, M=1.2, L1=0.4, Z=0.6, alpha=0.9, rho=1.0) -> Sleigh:
    """The reference magnitudes with the signs and L2 of ``case``."""
    sa, sz, sl, l2 = case
    return Sleigh(J=J, M=M, L1=sl * L1, L2=l2, Z=sz * Z, rho=rho, alpha=sa * alpha)


def numerical(sleigh, state, t, rtol=1e-12, atol=1e-14, **kw):
    """DOP853 (default rtol 1e-12) through the samples ``t`` (which start at 0).

    Steps are at most half a sample interval: DOP853's dense output between steps is not
    error-controlled and can stray past 1e-9 on fast dynamics (checked against mpmath). And
    at most 4 over a bound on the reduced field's rates, ``((|L1| + |Z|) R + |rho alpha|)
    (J + M + 2|L2|) / D``, ``R`` the largest ``|omega| + |v1|`` at the state's energy and
    ``D = JM - L2^2``: with longer steps DOP853 sits at its stability limit next to the
    equilibria, where its error estimate missed errors of 6.5e-8 (J = M = 0.3125, L2 =
    -0.273, L1 = -Z = 1, alpha = 0, h = 1: steps of 0.1 failed, 0.01 held, the bound gives
    0.004; the closed form agrees with a 30-digit Taylor integration to 6e-17).
    """
    J, M, L2 = sleigh.J, sleigh.M, sleigh.L2
    D = J * M - L2 * L2
    omega, v1 = (state.omega, state.v1) if hasattr(state, "omega") else state[:2]
    energy = 0.5 * (J * omega**2 + M * v1**2 - 2.0 * L2 * omega * v1)
    smallest = 0.5 * (J + M - np.hypot(J - M, 2.0 * L2))  # of the energy's matrix
    reach = np.sqrt(4.0 * energy / smallest)
    s_bound = (abs(sleigh.L1) + abs(sleigh.Z)) * reach + abs(sleigh.rho_alpha)
    rate = s_bound * (J + M + 2.0 * abs(L2)) / D
    max_step = 0.5 * abs(float(t[-1] - t[0])) / max(len(t) - 1, 1)
    if rate > 0.0:
        max_step = min(max_step, 4.0 / rate)
    return simulate(sleigh, state, (0.0, float(t[-1])), t_eval=t, rtol=rtol, atol=atol,
                    max_step=max_step, **kw)  # fmt: skip


def tolerance_units(y, y_ref, rtol=1e-9, atol=1e-9) -> float:
    """``max |y - y_ref| / (atol + rtol |y_ref|)``: <= 1 means agreement within tolerance."""
    y, y_ref = np.asarray(y), np.asarray(y_ref)
    return float(np.max(np.abs(y - y_ref) / (atol + rtol * np.abs(y_ref))))
