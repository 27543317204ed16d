"""``simulate``: one entry point for every system and method, with scipy's conventions."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
from scipy.integrate import solve_ivp

from hydrosleigh import _validate as check
from hydrosleigh.dynamics.reduced import reduced_rhs
from hydrosleigh.dynamics.unreduced import (
    chaplygin_lamb_rhs,
    constrained_rhs,
    fin_force,
    kirchhoff_rhs,
)
from hydrosleigh.integrate.state import State, as_state
from hydrosleigh.integrate.trajectory import Trajectory
from hydrosleigh.model.sleigh import Sleigh

__all__ = ["METHODS", "SYSTEMS", "simulate"]

SYSTEMS = ("reduced", "constrained", "chaplygin-lamb", "kirchhoff")
_SCIPY_METHODS = ("DOP853", "RK45", "RK23", "Radau", "BDF", "LSODA")
METHODS = (*_SCIPY_METHODS, "exact")
"""Solution methods: scipy's ``solve_ivp`` methods and the closed form."""


def _event(name: str, system: str, sleigh: Sleigh) -> Callable:
    """Built-in events: ``"v1_zero"`` (cusps of the path) and ``"omega_zero"``."""
    index = {"omega_zero": 0, "v1_zero": 1}
    if name not in index:
        raise ValueError(f"events: unknown event {name!r}; built-in events are {sorted(index)}")
    i = index[name]
    if system == "reduced":

        def fn(t, y):
            return y[i]
    else:
        Iinv = _inverse_tensor(sleigh)

        def fn(t, y):
            return Iinv[i] @ y[:3]

    fn.__name__ = name
    return fn


def simulate(
    sleigh: Sleigh,
    initial: State | Sequence[float] | dict,
    t_span: tuple[float, float],
    *,
    system: str = "reduced",
    method: str = "DOP853",
    t_eval: np.ndarray | None = None,
    rtol: float = 1e-12,
    atol: float = 1e-14,
    events: Sequence[str | Callable] = (),
    dense_output: bool = True,
    max_step: float = math.inf,
) -> Trajectory:
    """Integrate the sleigh from ``initial`` over ``t_span``.

    Parameters
    ----------
    sleigh
        The model.
    initial
        A :class:`State`, or ``(omega, v1, theta, x, y)``, or a dict of :class:`State` fields.
    t_span
        ``(t0, t1)``; ``t1 < t0`` integrates backwards.
    system
        ``"reduced"`` (E:Working_Hydro_Sleigh_Equations), ``"constrained"``
        (E:Constrained_2D_circulation), ``"chaplygin-lamb"`` (E:Kirchhoff_1_2D_circulation) or
        ``"kirchhoff"`` (E:Kirchhoff_2D); the last three integrate the impulses.
    method
        A :func:`scipy.integrate.solve_ivp` method, or ``"exact"`` for the closed-form
        solution of the reduced system (:mod:`hydrosleigh.analysis.exact`).
    t_eval, rtol, atol, dense_output, max_step
        As in :func:`scipy.integrate.solve_ivp`. Samples between steps come from the
        solver's dense output, whose error is not controlled by ``rtol``; on fast dynamics
        a ``max_step`` of about the sample spacing keeps them as accurate as the steps.
    events
        Built-in names ``"v1_zero"`` (cusps of the contact point's path), ``"omega_zero"``,
        or callables ``f(t, y)`` on the solver's state with scipy's ``terminal`` and
        ``direction`` attributes.

    Returns
    -------
    Trajectory
    """
    if system not in SYSTEMS:
        raise ValueError(f"system must be one of {SYSTEMS}, got {system!r}")
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    state = as_state(initial)
    t0, t1 = (check.real(f"t_span[{i}]", v) for i, v in enumerate(t_span))
    if t1 == t0:
        raise ValueError("t_span must have t_span[1] != t_span[0]")
    rtol = check.positive("rtol", rtol)
    atol = check.positive("atol", atol)
    if system in ("reduced", "constrained") and state.v2 != 0.0:
        raise ValueError(
            f"the {system} system needs v2 = 0 (the fin's constraint), got v2={state.v2}"
        )
    if method == "exact":
        if system != "reduced":
            raise ValueError("method='exact' solves the reduced system only")
        from hydrosleigh.analysis.exact import exact_trajectory

        return exact_trajectory(sleigh, state, (t0, t1), t_eval=t_eval, events=events)

    if system == "reduced":
        rhs, args = reduced_rhs, sleigh.reduced_args
        y0 = np.array([state.omega, state.v1, state.theta, state.x, state.y])
    elif system == "kirchhoff":
        rhs, args = kirchhoff_rhs, (_inverse_tensor(sleigh),)
    else:
        rhs = constrained_rhs if system == "constrained" else chaplygin_lamb_rhs
        args = sleigh.full_args
    if system != "reduced":
        xi = np.array([state.omega, state.v1, state.v2])
        y0 = np.concatenate([sleigh.tensor @ xi, state.pose])
    event_fns = [_event(e, system, sleigh) if isinstance(e, str) else e for e in events]
    sol = solve_ivp(
        lambda t, y: rhs(t, y, *args), (t0, t1), y0, method=method, t_eval=t_eval,
        rtol=rtol, atol=atol, events=event_fns or None, dense_output=dense_output,
        max_step=max_step,
    )  # fmt: skip
    if sol.status < 0:
        raise RuntimeError(f"integration failed at t={sol.t[-1]}: {sol.message}")
    stats = {"nfev": sol.nfev, "njev": sol.njev, "nlu": sol.nlu, "status": sol.status,
             "message": sol.message, "rtol": rtol, "atol": atol}  # fmt: skip
    names = [getattr(f, "__name__", f"event{i}") for i, f in enumerate(event_fns)]
    found = {n: te for n, te in zip(names, sol.t_events or [], strict=True)}
    to_rows = _velocity_rows(system, sleigh)
    dense = None
    if dense_output:

        def dense(t, _sol=sol.sol):
            return to_rows(_sol(t))[:5]

    rows = to_rows(sol.y)
    extra = {}
    if system != "reduced":
        extra = {"v2": rows[5], "fin_force": rows[6] if system == "constrained" else None}
    return Trajectory(
        t=sol.t, omega=rows[0], v1=rows[1], theta=rows[2], x=rows[3], y=rows[4],
        sleigh=sleigh, system=system, method=method, stats=stats, events=found,
        dense=dense, **extra,
    )  # fmt: skip


def _inverse_tensor(sleigh: Sleigh) -> np.ndarray:
    if sleigh.tensor is None:
        raise ValueError("the unreduced equations need N: give it to the Sleigh")
    return np.linalg.inv(sleigh.tensor)


def _velocity_rows(system: str, sleigh: Sleigh) -> Callable[[np.ndarray], np.ndarray]:
    """Map solver states to rows ``(omega, v1, theta, x, y[, v2, lambda])``."""
    if system == "reduced":
        return lambda y: y
    Iinv = _inverse_tensor(sleigh)
    forces = sleigh.full_args[1:] if system == "constrained" else None

    def rows(y):
        xi = Iinv @ y[:3]
        out = [xi[0], xi[1], y[3], y[4], y[5], xi[2]]
        if forces:
            out.append(np.atleast_1d(fin_force(y[:3], Iinv, *forces)))
        return np.vstack(out)

    return rows
