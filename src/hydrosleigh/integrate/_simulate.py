"""``simulate``: one entry point for every system and method, with scipy's conventions."""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Callable, Sequence

import numpy as np
from scipy.integrate import solve_ivp

from hydrosleigh import _validate as check
from hydrosleigh.dynamics.actuation import Actuation, Drag
from hydrosleigh.dynamics.reduced import energy, reduced_rhs
from hydrosleigh.dynamics.unreduced import (
    chaplygin_lamb_rhs,
    constrained_rhs,
    fin_force,
    kirchhoff_rhs,
)
from hydrosleigh.dynamics.vortices import PointVortices
from hydrosleigh.integrate._actuated import actuated_trajectory, check_actuation
from hydrosleigh.integrate.budget import (
    DEFAULT_MAX_SAMPLES,
    DEFAULT_MAX_STEPS,
    EVALUATIONS_PER_STEP,
    RTOL_FLOOR,
    WorkBudgetError,
    estimate_steps,
)
from hydrosleigh.integrate.state import State, as_state
from hydrosleigh.integrate.trajectory import Trajectory
from hydrosleigh.model.sleigh import Sleigh

__all__ = ["METHODS", "SYSTEMS", "IntegrationError", "simulate", "solve"]

SYSTEMS = ("reduced", "constrained", "chaplygin-lamb", "kirchhoff")
_SCIPY_METHODS = ("DOP853", "RK45", "RK23", "Radau", "BDF", "LSODA")
METHODS = (*_SCIPY_METHODS, "compiled", "exact")
"""Solution methods: scipy's ``solve_ivp`` methods, scipy's DOP853 compiled with numba
(:func:`~hydrosleigh.integrate.ensemble`) and the closed form."""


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
    max_steps: int = DEFAULT_MAX_STEPS,
    max_samples: int = DEFAULT_MAX_SAMPLES,
    progress: Callable[[float], None] | None = None,
    actuation: Actuation | None = None,
    drag: Drag | None = None,
    vortices: PointVortices | None = None,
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
        A :func:`scipy.integrate.solve_ivp` method; ``"compiled"`` for the same steps as
        ``"DOP853"`` taken by the compiled solver of
        :func:`~hydrosleigh.integrate.ensemble` (reduced and constrained systems,
        forward in time, no events or ``max_step``; without ``t_eval`` it samples 1001 evenly
        spaced times; the first call compiles it); or ``"exact"`` for the closed-form solution
        of the reduced system (:mod:`hydrosleigh.analysis.exact`).
    t_eval, rtol, atol, dense_output, max_step
        As in :func:`scipy.integrate.solve_ivp`. Samples between steps come from the
        solver's dense output, whose error is not controlled by ``rtol``; on fast dynamics
        a ``max_step`` of about the sample spacing keeps them as accurate as the steps.
        An ``rtol`` below scipy's floor ``100 eps`` is raised to it; ``stats["rtol"]`` is the
        value used and ``stats["notes"]`` says so.
    events
        Built-in names ``"v1_zero"`` (cusps of the contact point's path), ``"omega_zero"``,
        or callables ``f(t, y)`` on the solver's state with scipy's ``terminal`` and
        ``direction`` attributes.
    max_steps
        The work budget: a run whose estimated steps
        (:func:`~hydrosleigh.integrate.budget.estimate_steps`) exceed it is refused, and one
        that uses more right-hand side evaluations than that many steps need is stopped.
    max_samples
        The largest ``t_eval`` accepted (memory).
    progress
        Called now and then with the fraction of ``t_span`` done (0 to 1), e.g. to draw a
        progress bar; ``None`` (the default) reports nothing.
    actuation, drag
        A rotor law and thrust (:class:`~hydrosleigh.dynamics.actuation.Actuation`) and drag
        (:class:`~hydrosleigh.dynamics.actuation.Drag`): terms of the reduced system, or with
        ``vortices`` of the body-vortex system (no moving mass; scipy methods). ``extra``
        then holds the rotor's angle, rate and torque, the actuator's and the dissipated
        power and work, the energy ``T`` and the balance's residual ``T - T(0) - W + Q``;
        callable events see the state :data:`~hydrosleigh.dynamics.actuation.STATE` (with
        vortices: the vortex system's, then ``STATE[5:]``).
    vortices
        Free point vortices around the body (:class:`~hydrosleigh.dynamics.PointVortices`),
        for the ``"constrained"`` system (with the fin) or ``"chaplygin-lamb"`` (the free
        body), with a scipy method. Their paths are ``extra["vortex_x"]``, ``["vortex_y"]``
        (``(N, len(t))``, space frame); ``extra`` also holds the total ``energy`` and, without
        the fin, the space-frame ``impulse_x``, ``impulse_y`` and ``angular_impulse``. The
        run stops at the terminal events ``"vortex_near_boundary"`` and ``"vortex_collision"``.

    Returns
    -------
    Trajectory
        ``stats`` holds the solver's counts, the tolerances used, ``steps_estimate`` and
        ``notes`` (numerical warnings raised during the integration, which are not re-raised).

    Raises
    ------
    ValueError, TypeError
        For a bad argument, named in the message; :class:`WorkBudgetError` (a ``ValueError``)
        for a run above its budget.
    IntegrationError
        If the solver stops early or the solution overflows.
    """
    if not isinstance(sleigh, Sleigh):
        raise TypeError(f"sleigh must be a Sleigh, got {type(sleigh).__name__}")
    if system not in SYSTEMS:
        raise ValueError(f"system must be one of {SYSTEMS}, got {system!r}")
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    state = as_state(initial)
    t0, t1 = check.point("t_span", t_span, form="(t0, t1)")
    if t1 == t0:
        raise ValueError("t_span must have t_span[1] != t_span[0]")
    rtol = check.positive("rtol", rtol)
    atol = check.positive("atol", atol)
    max_step = check.positive_or_inf("max_step", max_step)
    max_steps = check.count("max_steps", max_steps, minimum=1)
    max_samples = check.count("max_samples", max_samples, minimum=1)
    if not isinstance(dense_output, bool | np.bool_):
        raise TypeError(f"dense_output must be a bool, got {dense_output!r}")
    if progress is not None and not callable(progress):
        raise TypeError(f"progress must be a callable or None, got {progress!r}")
    if isinstance(events, str | bytes) or not isinstance(events, Sequence):
        raise TypeError(f"events must be a list of event names or callables, got {events!r}")
    if t_eval is not None:
        t_eval = _times("t_eval", t_eval, t0, t1, max_samples)
    if system in ("reduced", "constrained") and state.v2 != 0.0:
        raise ValueError(
            f"the {system} system needs v2 = 0 (the fin's constraint), got v2={state.v2}"
        )
    _check_energy(sleigh, state, system)
    forced = actuation is not None or drag is not None
    if forced:
        actuation, drag = check_actuation(sleigh, actuation, drag)
        systems = ("reduced",) if vortices is None else ("constrained", "chaplygin-lamb")
        if system not in systems or method not in _SCIPY_METHODS:
            raise ValueError("actuation and drag act on the reduced system (with vortices on "
                             "the constrained or chaplygin-lamb system), with a scipy method: "
                             f"got system={system!r}, method={method!r}")  # fmt: skip
    if vortices is not None:
        if not isinstance(vortices, PointVortices):
            raise TypeError(f"vortices must be PointVortices, got {type(vortices).__name__}")
        if system not in ("constrained", "chaplygin-lamb") or method in ("compiled", "exact"):
            raise ValueError("vortices: need system='constrained' or 'chaplygin-lamb' and a "
                             f"scipy method, got system={system!r}, method={method!r}")  # fmt: skip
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
    if vortices is not None:
        from hydrosleigh.dynamics._vortex_kernels import rhs

        zeta = vortices.circle_plane(state.pose)
        args = vortices.arguments(sleigh, fin=system == "constrained")
        y0 = np.concatenate([y0, np.column_stack([zeta.real, zeta.imag]).ravel()])
    steps = estimate_steps(
        sleigh, state, (t0, t1), system=system, method="DOP853" if method == "compiled" else
        method, rtol=rtol, max_step=max_step,
    )  # fmt: skip
    if forced and actuation.frequency is not None:  # about 50 steps a period
        steps = max(steps, 50.0 * actuation.frequency * abs(t1 - t0))
    if steps > max_steps:
        raise WorkBudgetError(
            f"the run needs about {steps:.3g} solver steps ({method}, {system} system over "
            f"t_span ({t0:g}, {t1:g}) at rtol={max(rtol, RTOL_FLOOR):g}), more than "
            f"max_steps={max_steps}; shorten t_span, loosen rtol or raise max_steps "
            "(--max-steps)"
        )
    notes = []
    if rtol < RTOL_FLOOR:
        notes.append(
            f"rtol={rtol:g} is below scipy's floor 100 eps; the solver used rtol={RTOL_FLOOR:.17g}"
        )
        rtol = RTOL_FLOOR
    if method == "compiled":
        return _compiled(sleigh, state, (t0, t1), system, t_eval, rtol, atol, events, max_step,
                         max_steps, steps, notes)  # fmt: skip
    event_fns = [_event(e, system, sleigh) if isinstance(e, str) else e for e in events]
    if forced:
        return actuated_trajectory(
            sleigh, state, (t0, t1), actuation, drag, method=method, t_eval=t_eval, rtol=rtol,
            atol=atol, events=event_fns, dense_output=dense_output, max_step=max_step,
            max_steps=max_steps, steps=steps, progress=progress, notes=notes,
            vortices=vortices, fin=system == "constrained",
        )  # fmt: skip
    if vortices is not None:
        event_fns += vortices.events(args)
    sol, stats = solve(
        rhs, args, y0, (t0, t1), method=method, t_eval=t_eval, rtol=rtol, atol=atol,
        events=event_fns, dense_output=dense_output, max_step=max_step, max_steps=max_steps,
        steps=steps, progress=progress, notes=notes,
    )  # fmt: skip
    names = [getattr(f, "__name__", f"event{i}") for i, f in enumerate(event_fns)]
    found = {n: te for n, te in zip(names, sol.t_events or [], strict=True)}
    to_rows = _velocity_rows(system if vortices is None else "chaplygin-lamb", sleigh)
    dense = None
    if dense_output:

        def dense(t, _sol=sol.sol):
            return to_rows(_sol(t))[:5]

    rows = to_rows(sol.y)
    extra = {}
    if system != "reduced":
        extra = {"v2": rows[5], "fin_force": rows[6] if len(rows) > 6 else None}
    if vortices is not None:
        series = vortices.series(sol.y, args)
        force = series.pop("fin_force")
        extra |= {"fin_force": force if system == "constrained" else None, "extra": series}
    return Trajectory(
        t=sol.t, omega=rows[0], v1=rows[1], theta=rows[2], x=rows[3], y=rows[4],
        sleigh=sleigh, system=system, method=method, stats=stats, events=found,
        dense=dense, **extra,
    )  # fmt: skip


def solve(rhs: Callable, args: tuple, y0: np.ndarray, t_span: tuple[float, float], *,
          method: str, t_eval: np.ndarray | None, rtol: float, atol: float,
          events: Sequence[Callable], dense_output: bool, max_step: float, max_steps: int,
          steps: float, progress: Callable[[float], None] | None,
          notes: Sequence[str] = ()):  # fmt: skip
    """The one integration path of :func:`simulate`: ``solve_ivp`` on ``rhs(t, y, *args)``
    with the work budget, the progress report and the checks of its result.

    Any system whose state is a plain array (the sleigh's, or one extended by further terms)
    is integrated here. ``rtol`` is used as given (:func:`simulate` raises it to the floor).

    Returns
    -------
    sol, stats
        scipy's solution and the statistics of :attr:`Trajectory.stats`.
    """
    t0, t1 = t_span
    notes = list(notes)
    meter = _Meter(rhs, args, (t0, t1), max_steps * EVALUATIONS_PER_STEP[method], progress)
    with warnings.catch_warnings(record=True) as caught, np.errstate(all="warn", under="ignore"):
        warnings.simplefilter("always")
        try:
            sol = solve_ivp(
                meter, (t0, t1), y0, method=method, t_eval=t_eval, rtol=rtol, atol=atol,
                events=list(events) or None, dense_output=dense_output, max_step=max_step,
            )  # fmt: skip
        except _OverBudget:
            raise WorkBudgetError(
                f"the run was stopped at t={meter.t:g} after {meter.evaluations} right-hand "
                f"side evaluations, the budget of max_steps={max_steps} {method} steps "
                f"(estimated {steps:.3g}); raise max_steps (--max-steps)"
            ) from None
    notes += sorted({f"{w.category.__name__}: {w.message}" for w in caught})
    if sol.status < 0:
        raise IntegrationError(f"integration failed at t={meter.t:g}: {sol.message}")
    if not np.all(np.isfinite(sol.y)):
        first = int(np.argmax(~np.all(np.isfinite(sol.y), axis=0)))
        raise IntegrationError(f"integration failed: the solution overflows at t={sol.t[first]:g}")
    if progress is not None:
        progress(1.0)
    stats = {
        "nfev": sol.nfev,
        "njev": sol.njev,
        "nlu": sol.nlu,
        "status": sol.status,
        "message": sol.message,
        "rtol": rtol,
        "atol": atol,
        "steps_estimate": steps,
        "notes": tuple(notes),
    }
    return sol, stats


def _compiled(sleigh, state, t_span, system, t_eval, rtol, atol, events, max_step, max_steps,
              steps, notes) -> Trajectory:  # fmt: skip
    """``simulate(method="compiled")``: one trajectory of the compiled DOP853."""
    from hydrosleigh.integrate._ensemble import ENSEMBLE_SYSTEMS, _integrate

    t0, t1 = t_span
    if system not in ENSEMBLE_SYSTEMS:
        raise ValueError(f"method='compiled' solves the {' and '.join(ENSEMBLE_SYSTEMS)} "
                         f"systems, not {system!r}")  # fmt: skip
    if events:
        raise ValueError("events are not available with method='compiled'; use 'DOP853'")
    if math.isfinite(max_step):
        raise ValueError("max_step is not available with method='compiled'; use 'DOP853'")
    if t1 < t0:
        raise ValueError("method='compiled' integrates forward in time: give t_span[1] > t0")
    ts = np.linspace(t0, t1, 1001) if t_eval is None else t_eval
    y0 = np.array([[state.omega, state.v1, state.theta, state.x, state.y]])

    def run(times: np.ndarray):
        """States at sorted ``times`` in ``[t0, t1]`` and the number of evaluations."""
        out = _integrate(sleigh, y0, t1 - t0, rtol=rtol, atol=atol, t_eval=times - t0,
                         system=system, max_steps=max_steps)  # fmt: skip
        if out.status[0]:
            raise IntegrationError(f"integration failed at t={t0 + out.t_reached[0]:g}: the "
                                   "compiled solver's step size underflowed or the state "
                                   "overflowed")  # fmt: skip
        return out.states[0].T, int(out.nfev[0])

    rows, nfev = run(ts)

    def dense(t):
        t = np.asarray(t, dtype=float)
        times, where = np.unique(t.ravel(), return_inverse=True)
        return run(np.clip(times, t0, t1))[0][:, where].reshape(5, *t.shape)

    stats = {"nfev": nfev, "rtol": rtol, "atol": atol, "steps_estimate": steps,
             "notes": tuple(notes)}  # fmt: skip
    extra = {}
    if system == "constrained":  # on v2 = 0 the impulses are I (omega, v1, 0)
        mu = sleigh.tensor[:, :2] @ rows[:2]
        extra = {"fin_force": fin_force(mu, *sleigh.full_args)}
    return Trajectory(
        t=ts, omega=rows[0], v1=rows[1], theta=rows[2], x=rows[3], y=rows[4], sleigh=sleigh,
        system=system, method="compiled", stats=stats, dense=dense, **extra,
    )  # fmt: skip


def _check_energy(sleigh: Sleigh, state: State, system: str) -> None:
    """Refuse velocities whose energy (E:Working_Hydro_Sleigh_Equations, or ``xi^T I xi / 2``
    for the impulse systems) or impulses overflow."""
    with np.errstate(over="ignore", invalid="ignore"):
        if system == "reduced" or sleigh.tensor is None:  # no N: refused below, by name
            finite = math.isfinite(energy(state.omega, state.v1, sleigh.J, sleigh.M, sleigh.L2))
        else:
            xi = np.array([state.omega, state.v1, state.v2])
            mu = sleigh.tensor @ xi
            finite = bool(np.all(np.isfinite(mu))) and math.isfinite(float(xi @ mu))
    if not finite:
        raise ValueError(
            f"initial: omega, v1, v2 are too large for this sleigh: the energy "
            f"overflows (omega={state.omega}, v1={state.v1}, v2={state.v2})"
        )


class IntegrationError(RuntimeError):
    """The solver stopped before the end of ``t_span``, or the solution overflowed."""


class _OverBudget(Exception):
    """Raised inside the solver when the right-hand side has been evaluated too often."""


class _Meter:
    """The right-hand side ``rhs(t, y, *args)``, counted, with the last ``t`` it saw, a cap
    on the evaluations and a progress report about every 0.1 s."""

    def __init__(self, rhs, args, t_span, limit: int, progress) -> None:
        self.rhs, self.args, self.limit, self.progress = rhs, args, limit, progress
        self.t0, self.span = t_span[0], t_span[1] - t_span[0]
        self.t, self.evaluations, self.reported = t_span[0], 0, time.monotonic()

    def __call__(self, t, y):
        self.t = t
        self.evaluations += 1
        if self.evaluations > self.limit:
            raise _OverBudget
        if self.progress is not None and self.evaluations % 256 == 0:
            now = time.monotonic()
            if now - self.reported > 0.1:
                self.reported = now
                self.progress(min(max((t - self.t0) / self.span, 0.0), 1.0))
        return self.rhs(t, y, *self.args)


def _times(name: str, t_eval, t0: float, t1: float, max_samples: int) -> np.ndarray:
    """``t_eval`` checked: finite, inside ``[t0, t1]``, strictly monotonic from ``t0`` to
    ``t1``, at most ``max_samples`` long."""
    size = np.size(t_eval) if not isinstance(t_eval, str | bytes) else 1
    if size > max_samples:
        raise WorkBudgetError(
            f"{name} has {size} times, more than max_samples={max_samples}; "
            "raise max_samples (--max-samples)"
        )
    t = check.times(name, t_eval)
    lo, hi = min(t0, t1), max(t0, t1)
    outside = t[(t < lo) | (t > hi)]
    if outside.size:
        raise ValueError(f"{name} must lie in t_span [{lo:g}, {hi:g}], got {outside[0]:g}")
    steps = np.diff(t) * (1.0 if t1 > t0 else -1.0)
    if np.any(steps <= 0.0):
        order = "increasing" if t1 > t0 else "decreasing (t_span runs backwards)"
        raise ValueError(f"{name} must be strictly {order}")
    return t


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
