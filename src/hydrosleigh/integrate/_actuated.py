"""``simulate(actuation=..., drag=...)``: the reduced system with its further terms
(:mod:`hydrosleigh.dynamics.actuation`), integrated by
:func:`~hydrosleigh.integrate._simulate.solve`."""

from __future__ import annotations

import numpy as np

from hydrosleigh.dynamics.actuation import (
    Actuation,
    Drag,
    actuated_rhs,
    rotor_energy,
    rotor_law,
    rotor_torque,
)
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
    h = energy(omega, v1, sleigh.J, sleigh.M, sleigh.L2)
    h = h + rotor_energy(omega, rotor_rate, actuation)
    mover = actuation.moving_mass
    if mover is not None:
        a, b, da, db = mover.path(t)[:4]
        px, py = v1 - omega * b + da, omega * a + db
        h = h + 0.5 * mover.mass * (px * px + py * py)
    return h


def actuated_trajectory(sleigh: Sleigh, state: State, t_span, actuation: Actuation, drag: Drag,
                        *, method, t_eval, events, dense_output, steps, notes, vortices=None,
                        fin: bool = True, **options) -> Trajectory:  # fmt: skip
    """Integrate the actuated system, the reduced one or with ``vortices`` the body-vortex
    system (with the fin or, ``fin=False``, without); a ``"waypoints"`` law runs one segment
    per waypoint."""
    from hydrosleigh.integrate._simulate import solve

    t0, t1 = t_span
    terms = _Reduced(sleigh, actuation, drag) if vortices is None else _Vortices(
        sleigh, actuation, drag, vortices, fin)  # fmt: skip
    y0 = np.concatenate([terms.initial(state), np.zeros(5)])
    targets = list(actuation.waypoints) if actuation.law == "waypoints" else [None]
    if targets[0] is not None and t1 < t0:
        raise ValueError("the 'waypoints' law integrates forward in time: give t_span[1] > t0")
    pieces, arrivals, found, stats = [], [], {}, {}
    start, i = t0, 0
    while True:
        target = targets[i]
        args = (*terms.args, actuation, drag, target)
        last = i == len(targets) - 1
        fns = list(events) + terms.events
        if target is not None:  # the last is the target to the end: its arrival is noted
            fns.append(_arrival(target, actuation.radius, terms.pose, terminal=not last))
        times = None if t_eval is None else t_eval[(t_eval - start) * (t1 - t0) >= 0]
        if times is not None and i > 0:
            times = times[times != start]
        nfev = stats.get("nfev", 0)
        sol, stats = solve(terms.rhs, args, y0, (start, t1), method=method, t_eval=times,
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
    motion, extra = _series(terms, t, rows, aims, [p[1] for p in pieces])
    extra["energy_residual"] = extra["energy"] - extra["energy"][0] - rows[-2] + rows[-1]
    dense = _dense(pieces, terms.motion) if dense_output else None
    return Trajectory(t=t, **motion, sleigh=sleigh, system=terms.system, method=method,
                      stats=stats, events=found, dense=dense, extra=extra)  # fmt: skip


class _Reduced:
    """The reduced system's terms: state :data:`STATE`, the pose ``(theta, x, y)`` at
    ``pose``."""

    system, pose, events = "reduced", slice(2, 5), []

    def __init__(self, sleigh: Sleigh, actuation: Actuation, drag: Drag) -> None:
        self.sleigh, self.actuation, self.drag = sleigh, actuation, drag
        self.rhs, self.args = actuated_rhs, sleigh.reduced_args

    def initial(self, state: State) -> np.ndarray:
        return np.array([state.omega, state.v1, state.theta, state.x, state.y])

    def motion(self, rows: np.ndarray) -> dict:
        """``omega, v1, theta, x, y`` (of :class:`Trajectory`) of the solver's rows."""
        return dict(zip(("omega", "v1", "theta", "x", "y"), rows[:5], strict=True))

    def rates(self, t, rows, target) -> tuple:
        """``omega'`` and the actuator's power at the samples, and the fin's force (not
        kept: 0)."""
        d = actuated_rhs(t, rows, *self.args, self.actuation, self.drag, target)
        return d[0], d[8], 0.0

    def energy(self, t, rows, rate) -> tuple[np.ndarray, dict]:
        """The energy ``T`` and the further series (none)."""
        return kinetic_energy(self.sleigh, self.actuation, rows[0], rows[1], rate, t), {}


class _Vortices:
    """The body-vortex system's terms (:func:`~hydrosleigh.dynamics.vortices.forced_field`):
    its state, then ``psi, psi', z, W, Q``."""

    pose = slice(3, 6)

    def __init__(self, sleigh, actuation, drag, vortices, fin: bool) -> None:
        from hydrosleigh.dynamics.vortices import actuated_vortex_rhs

        if actuation.moving_mass is not None:
            raise ValueError("actuation.moving_mass does not go with vortices: the moving mass "
                             "changes the body's inertia tensor, which the vortex system "
                             "holds fixed")  # fmt: skip
        self.sleigh, self.actuation, self.drag, self.vortices = sleigh, actuation, drag, vortices
        self.system = "constrained" if fin else "chaplygin-lamb"
        self.rhs, self.args = actuated_vortex_rhs, vortices.arguments(sleigh, fin)
        self.events = vortices.events(self.args)
        self.Iinv = self.args[0]  # the field's own inverse of the tensor

    def initial(self, state: State) -> np.ndarray:
        zeta = self.vortices.circle_plane(state.pose)
        mu = self.sleigh.tensor @ np.array([state.omega, state.v1, state.v2])
        return np.concatenate([mu, state.pose, np.column_stack([zeta.real, zeta.imag]).ravel()])

    def motion(self, rows: np.ndarray) -> dict:
        xi = self.Iinv @ rows[:3]
        return {"omega": xi[0], "v1": xi[1], "theta": rows[3], "x": rows[4], "y": rows[5],
                "v2": xi[2]}  # fmt: skip

    def rates(self, t, rows, target) -> tuple:
        """``omega'``, the actuator's power and the fin's multiplier."""
        from hydrosleigh.dynamics.vortices import forced_field

        out = np.empty((3, t.size))
        d = np.empty(rows.shape[0])
        for k in range(t.size):
            y = np.ascontiguousarray(rows[:, k])
            out[2, k] = forced_field(t[k], y, self.args, self.actuation, self.drag, target, d)
            out[0, k], out[1, k] = self.Iinv[0] @ d[:3], d[-2]
        return tuple(out)

    def energy(self, t, rows, rate) -> tuple[np.ndarray, dict]:
        """``T``: the body's, fluid's and vortices' energy with the rotor locked, plus
        ``J_r omega phi' + J_r phi'^2 / 2``; the vortices' series."""
        series = self.vortices.series(rows, self.args)
        del series["fin_force"]  # without the actuation's terms: rates() has it
        omega = self.Iinv[0] @ rows[:3]
        return series.pop("energy") + rotor_energy(omega, rate, self.actuation), series


def _series(terms, t, rows, aims, targets) -> tuple[dict, dict]:
    """The motion and the named series of the samples (``aims``: the index in ``targets`` of
    each one's waypoint): the rotor's angle, rate and torque, the powers, the works and the
    energy, and the system's own series."""
    actuation, drag = terms.actuation, terms.drag
    n = rows.shape[0] - 5  # the rotor's entries psi, psi', z, W, Q after the system's
    rate, power, torque, force = (np.empty_like(t) for _ in range(4))
    for j in np.unique(aims):
        where = aims == j
        d_omega, power[where], force[where] = terms.rates(t[where], rows[:, where], targets[j])
        rate[where], acc, _, _ = rotor_law(t[where], rows[terms.pose, where], rows[n + 1, where],
                                           rows[n + 2, where], actuation, targets[j])  # fmt: skip
        torque[where] = rotor_torque(d_omega, acc, rate[where], actuation, drag)
    motion = terms.motion(rows)
    if terms.system == "constrained":
        motion["fin_force"] = force
    energy, own = terms.energy(t, rows, rate)
    phi = actuation.time_law(t)[0] + rows[n]
    return motion, own | {
        "rotor_angle": phi,
        "rotor_rate": rate,
        "rotor_torque": torque,
        "actuator_power": power,
        "dissipated_power": drag.power(motion["omega"], motion["v1"], rate),
        "actuator_work": rows[n + 3],
        "dissipated_energy": rows[n + 4],
        "energy": energy,
    }


def _arrival(target, radius: float, pose: slice, terminal: bool):
    """The event of reaching ``target``: ``y[pose]`` is ``(theta, x, y)``."""
    at = pose.start + 1  # the contact point's x

    def waypoint(t, y):
        return np.hypot(y[at] - target[0], y[at + 1] - target[1]) - radius

    waypoint.terminal, waypoint.direction = terminal, -1.0
    return waypoint


def _dense(pieces, motion):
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
            m = motion(sols[j](flat[which == j]))
            out[:, which == j] = [m[k] for k in ("omega", "v1", "theta", "x", "y")]
        return out.reshape(5, *t.shape)

    return dense
