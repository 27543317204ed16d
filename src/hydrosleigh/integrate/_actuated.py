"""``simulate(actuation=..., drag=...)``: the reduced system with its further terms
(:mod:`hydrosleigh.dynamics.actuation`), integrated by
:func:`~hydrosleigh.integrate._simulate.solve`."""

from __future__ import annotations

import numpy as np

from hydrosleigh.dynamics.actuation import Actuation, Drag, actuated_rhs
from hydrosleigh.dynamics.reduced import energy
from hydrosleigh.integrate.state import State
from hydrosleigh.integrate.trajectory import Trajectory
from hydrosleigh.model.sleigh import Sleigh

__all__ = ["actuated_trajectory", "check_actuation", "kinetic_energy"]


def check_actuation(sleigh: Sleigh, actuation, drag) -> tuple[Actuation, Drag]:
    """``actuation`` and ``drag`` checked (``None`` for none) against the sleigh."""
    actuation = Actuation() if actuation is None else actuation
    drag = Drag() if drag is None else drag
    if not isinstance(actuation, Actuation):
        raise TypeError(f"actuation must be a hydrosleigh.Actuation or None, got "
                        f"{type(actuation).__name__}")  # fmt: skip
    if not isinstance(drag, Drag):
        raise TypeError(f"drag must be a hydrosleigh.Drag or None, got {type(drag).__name__}")
    limit = sleigh.D / sleigh.M
    if actuation.rotor_inertia > limit:
        raise ValueError(
            f"rotor_inertia={actuation.rotor_inertia:g} must be <= D/M = {limit:.6g}: the "
            "sleigh's J includes the rotor, and the body without it keeps a positive inertia"
        )
    return actuation, drag


def kinetic_energy(sleigh: Sleigh, actuation: Actuation, omega, v1, rotor_rate, t):
    """``T = H + J_r omega phi' + J_r phi'^2 / 2 + m |v_p|^2 / 2``: the sleigh's, fluid's,
    rotor's and moving mass's (``v_p = (v1 - omega b + a', omega a + b')``)."""
    jr = actuation.rotor_inertia
    h = energy(omega, v1, sleigh.J, sleigh.M, sleigh.L2)
    h = h + jr * rotor_rate * (omega + 0.5 * rotor_rate)
    mover = actuation.moving_mass
    if mover is not None:
        a, b, da, db = mover.path(t)[:4]
        px, py = v1 - omega * b + da, omega * a + db
        h = h + 0.5 * mover.mass * (px * px + py * py)
    return h


def actuated_trajectory(sleigh: Sleigh, state: State, t_span, actuation: Actuation, drag: Drag,
                        *, method, t_eval, events, dense_output, steps, notes,
                        **options) -> Trajectory:  # fmt: skip
    """Integrate the actuated system; a ``"waypoints"`` law runs one segment per waypoint."""
    from hydrosleigh.integrate._simulate import solve

    t0, t1 = t_span
    y0 = np.array([state.omega, state.v1, state.theta, state.x, state.y, 0, 0, 0, 0, 0.0])
    targets = list(actuation.waypoints) if actuation.law == "waypoints" else [None]
    if targets[0] is not None and t1 < t0:
        raise ValueError("the 'waypoints' law integrates forward in time: give t_span[1] > t0")
    pieces, arrivals, found, stats = [], [], {}, {}
    start, i = t0, 0
    while True:
        target = targets[i]
        args = (*sleigh.reduced_args, actuation, drag, target)
        last = i == len(targets) - 1
        fns = list(events)
        if target is not None:  # the last is the target to the end: its arrival is noted
            fns.append(_arrival(target, actuation.radius, terminal=not last))
        times = None if t_eval is None else t_eval[(t_eval - start) * (t1 - t0) >= 0]
        if times is not None and i > 0:
            times = times[times != start]
        nfev = stats.get("nfev", 0)
        sol, stats = solve(actuated_rhs, args, y0, (start, t1), method=method, t_eval=times,
                           events=fns, dense_output=dense_output, steps=steps, notes=notes,
                           **options)  # fmt: skip
        stats["nfev"] += nfev  # the counts of every segment
        pieces.append((sol, target, i > 0 and t_eval is None))
        for fn, te in zip(fns, sol.t_events or [], strict=True):
            name = getattr(fn, "__name__", "event")
            if name != "waypoint":
                found[name] = np.concatenate([found.get(name, np.empty(0)), te])
        reached = target is not None and len(sol.t_events[-1]) > 0
        if reached and last:
            arrivals.append(float(sol.t_events[-1][0]))
        if sol.status != 1 or not reached or last:
            break
        arrivals.append(float(sol.t_events[-1][0]))
        start, y0, i = arrivals[-1], sol.y_events[-1][0], i + 1
    if targets[0] is not None:
        found["waypoint"] = np.array(arrivals)
    t = np.concatenate([p[0].t[1:] if p[2] else p[0].t for p in pieces])
    rows = np.concatenate([p[0].y[:, 1:] if p[2] else p[0].y for p in pieces], axis=1)
    aims = np.concatenate([np.full(len(p[0].t) - p[2], j) for j, p in enumerate(pieces)])
    extra = _series(sleigh, actuation, drag, t, rows, aims, [p[1] for p in pieces])
    extra["energy_residual"] = extra["energy"] - extra["energy"][0] - rows[8] + rows[9]
    dense = _dense(pieces) if dense_output else None
    return Trajectory(t=t, omega=rows[0], v1=rows[1], theta=rows[2], x=rows[3], y=rows[4],
                      sleigh=sleigh, system="reduced", method=method, stats=stats, events=found,
                      dense=dense, extra=extra)  # fmt: skip


def _series(sleigh, actuation, drag, t, rows, aims, targets) -> dict:
    """The named series of the samples (``aims``: the index in ``targets`` of each one's
    waypoint): the rotor's angle, rate and torque, the powers, the works and the energy."""
    rate = np.empty_like(t)
    power = np.empty_like(t)
    torque = np.empty_like(t)
    for j in np.unique(aims):
        where = aims == j
        d = actuated_rhs(t[where], rows[:, where], *sleigh.reduced_args, actuation, drag,
                         targets[j])  # fmt: skip
        _, r, acc = actuation.time_law(t[where])
        rate[where] = r + rows[6, where]
        power[where] = d[8]
        torque[where] = actuation.rotor_inertia * (d[0] + acc + d[6]) + drag.c_rotor * rate[where]
    phi = actuation.time_law(t)[0] + rows[5]
    return {
        "rotor_angle": phi,
        "rotor_rate": rate,
        "rotor_torque": torque,
        "actuator_power": power,
        "dissipated_power": drag.power(rows[0], rows[1], rate),
        "actuator_work": rows[8],
        "dissipated_energy": rows[9],
        "energy": kinetic_energy(sleigh, actuation, rows[0], rows[1], rate, t),
    }


def _arrival(target, radius: float, terminal: bool):
    def waypoint(t, y):
        return np.hypot(y[3] - target[0], y[4] - target[1]) - radius

    waypoint.terminal, waypoint.direction = terminal, -1.0
    return waypoint


def _dense(pieces):
    starts = np.array([p[0].t[0] for p in pieces])
    sols = [p[0].sol for p in pieces]
    forward = len(pieces[0][0].t) < 2 or pieces[0][0].t[-1] >= pieces[0][0].t[0]

    def dense(t):
        t = np.asarray(t, dtype=float)
        flat = np.atleast_1d(t).ravel()
        which = np.clip(np.searchsorted(starts, flat, side="right") - 1, 0, len(sols) - 1)
        if not forward:
            which = np.zeros(flat.shape, dtype=int)
        out = np.empty((5, flat.size))
        for j in np.unique(which):
            out[:, which == j] = sols[j](flat[which == j])[:5]
        return out.reshape(5, *t.shape)

    return dense
