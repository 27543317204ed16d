"""Swimming: the energy balance of an actuated run, the limit cycle of a periodic gait by
shooting, its Floquet multipliers and its means (speed, turning, power, cost of transport)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from hydrosleigh import _validate as check
from hydrosleigh.dynamics.actuation import Actuation, Drag, actuated_jacobian, actuated_rhs
from hydrosleigh.integrate._actuated import check_actuation
from hydrosleigh.integrate._simulate import solve
from hydrosleigh.integrate.budget import DEFAULT_MAX_STEPS
from hydrosleigh.integrate.trajectory import Trajectory
from hydrosleigh.model.sleigh import Sleigh, as_sleigh

__all__ = [
    "SWEPT",
    "CycleNotFoundError",
    "LimitCycle",
    "energy_balance",
    "gait_at_power",
    "gait_cycles",
    "gait_sweep",
    "limit_cycle",
    "pareto_front",
    "small_amplitude",
    "steering_gait",
]


def energy_balance(trajectory: Trajectory) -> dict:
    """The balance ``T(t) - T(0) = W(t) - Q(t)`` of an actuated run, checked.

    Returns
    -------
    dict
        ``max_residual`` (``max |T - T(0) - W + Q|``), ``scale`` (the largest of ``|T|``,
        ``|W|``, ``Q`` along the run) and ``max_relative_residual`` (their ratio; 0 at rest),
        and the final ``actuator_work`` and ``dissipated_energy``.
    """
    extra = trajectory.extra
    if "energy_residual" not in extra:
        raise ValueError("trajectory has no energy balance: simulate(actuation=..., drag=...)")
    residual = float(np.max(np.abs(extra["energy_residual"])))
    scale = max(float(np.max(np.abs(extra[k]))) for k in
                ("energy", "actuator_work", "dissipated_energy"))  # fmt: skip
    return {
        "max_residual": residual,
        "scale": scale,
        "max_relative_residual": residual / scale if scale > 0.0 else 0.0,
        "actuator_work": float(extra["actuator_work"][-1]),
        "dissipated_energy": float(extra["dissipated_energy"][-1]),
    }


class CycleNotFoundError(RuntimeError):
    """The shooting did not converge; ``residual`` is its last ``|P(y) - y|``."""

    def __init__(self, message: str, residual: float) -> None:
        super().__init__(message)
        self.residual = residual


@dataclass(frozen=True)
class LimitCycle:
    """The periodic orbit of a periodic gait and its means over one period.

    Attributes
    ----------
    period
        ``T``, the gait's.
    state
        ``(omega, v1)`` at ``t = 0 (mod T)`` on the orbit; the rotor's servo is unused.
    multipliers
        Floquet multipliers (eigenvalues of the monodromy matrix ``monodromy``).
    residual
        ``max |P(y) - y|`` of the period map at ``state``.
    iterations
        Newton steps taken.
    mean_v1, mean_turning_rate, heading_drift
        ``int v1 dt / T``, ``int omega dt / T`` and ``int omega dt`` over a period.
    displacement
        ``(dx, dy)`` of the contact point over one period, starting with heading 0.
    mean_speed
        ``|displacement| / T``: the net speed (the chord of one period).
    mean_power, mean_dissipation
        The actuator's work and the dissipated energy over a period, divided by ``T`` (equal
        on the orbit, up to the integration's error).
    cost_of_transport
        The actuator's work per period over the distance ``|displacement|`` (energy per
        distance; ``inf`` for a gait that goes nowhere).
    actuation
        The gait.
    """

    period: float
    state: np.ndarray
    multipliers: np.ndarray
    monodromy: np.ndarray
    residual: float
    iterations: int
    mean_v1: float
    mean_turning_rate: float
    heading_drift: float
    displacement: np.ndarray
    mean_speed: float
    mean_power: float
    mean_dissipation: float
    cost_of_transport: float
    actuation: Actuation


def limit_cycle(sleigh: Sleigh, actuation: Actuation, drag: Drag | None = None, *,
                guess=None, settle: int = 2, tol: float = 1e-10, max_iterations: int = 20,
                rtol: float = 1e-12, atol: float = 1e-14) -> LimitCycle:  # fmt: skip
    """The periodic orbit of the reduced system under a periodic law, by shooting.

    Newton's method on the period map ``P`` of ``(omega, v1)``, its Jacobian the monodromy
    matrix from the variational equations, from ``guess`` (default the state after
    ``settle`` periods from rest).

    Parameters
    ----------
    sleigh, actuation, drag
        The model, a periodic law of time (``sine``, ``square``, ``samples``, or a callable
        with a ``frequency``) and the drag.
    tol
        Converged when ``max |P(y) - y| <= tol max(1, |y|)``.
    rtol, atol
        Of the integrations.

    Raises
    ------
    CycleNotFoundError
        When ``max_iterations`` Newton steps do not converge (its ``residual`` the last).
    """
    actuation, drag = check_actuation(as_sleigh(sleigh), actuation, drag)
    period = actuation.period
    if period is None:
        raise ValueError(f"actuation: a limit cycle needs a periodic law of time, got law "
                         f"{actuation.law!r} with frequency={actuation.frequency}")  # fmt: skip
    settle = check.count("settle", settle, minimum=0)
    max_iterations = check.count("max_iterations", max_iterations)
    tol = check.positive("tol", tol)
    args = (*sleigh.reduced_args, actuation, drag)
    y = np.zeros(2) if guess is None else np.array(check.point("guess", guess, "(omega, v1)"))

    def orbit(y0, periods=1):
        state = np.concatenate([[y0[0], y0[1]], np.zeros(9), np.eye(2).ravel()])
        sol, _ = solve(_variational, args, state, (0.0, periods * period), method="DOP853",
                       t_eval=None, rtol=rtol, atol=atol, events=(), dense_output=False,
                       max_step=math.inf, max_steps=DEFAULT_MAX_STEPS, steps=0.0,
                       progress=None)  # fmt: skip
        return sol.y[:, -1]

    if settle:
        y = orbit(y, settle)[:2]
    residual = math.inf
    for iteration in range(max_iterations + 1):
        end = orbit(y)
        gap = end[:2] - y
        residual = float(np.max(np.abs(gap)))
        if residual <= tol * max(1.0, float(np.max(np.abs(y)))):
            break
        if iteration == max_iterations or not math.isfinite(residual):
            raise CycleNotFoundError(
                f"the cycle search did not converge in {max_iterations} Newton steps: "
                f"last residual max|P(y) - y| = {residual:.3g} at (omega, v1) = "
                f"({y[0]:.6g}, {y[1]:.6g})", residual)  # fmt: skip
        y = y - np.linalg.solve(end[11:].reshape(2, 2) - np.eye(2), gap)
    monodromy = end[11:].reshape(2, 2)
    theta, dx, dy, work, dissipated, travelled = end[2], end[3], end[4], end[8], end[9], end[10]
    distance = math.hypot(dx, dy)
    return LimitCycle(
        period=period, state=y, multipliers=np.linalg.eigvals(monodromy), monodromy=monodromy,
        residual=residual, iterations=iteration, mean_v1=travelled / period,
        mean_turning_rate=theta / period, heading_drift=theta, displacement=np.array([dx, dy]),
        mean_speed=distance / period, mean_power=work / period,
        mean_dissipation=dissipated / period,
        cost_of_transport=work / distance if distance > 0.0 else math.inf, actuation=actuation,
    )  # fmt: skip


def gait_sweep(sleigh: Sleigh, actuation: Actuation, drag: Drag | None = None, *,
               amplitude=None, frequency=None, method: str = "auto",
               **options) -> dict[str, np.ndarray]:  # fmt: skip
    """The limit cycles of the gaits ``amplitude x frequency`` (``actuation``'s other keys
    as given).

    Parameters
    ----------
    amplitude, frequency
        1-D arrays (default: ``actuation``'s value alone).
    method
        ``"compiled"``: every gait at once by :func:`gait_cycles` (laws ``sine`` and
        ``square``, no moving mass); ``"scipy"``: :func:`limit_cycle` gait by gait, each from
        its neighbour's state; ``"auto"``: the first where it applies.
    options
        Of :func:`limit_cycle` (``tol``, ``rtol``, ...).

    Returns
    -------
    dict
        ``amplitude``, ``frequency`` and arrays of shape ``(len(frequency), len(amplitude))``:
        ``mean_speed``, ``mean_v1``, ``mean_power``, ``cost_of_transport``,
        ``mean_turning_rate``, ``heading_drift`` and ``multiplier`` (the largest modulus).
    """
    amps = np.atleast_1d(check.reals("amplitude", [actuation.amplitude] if amplitude is None
                                     else amplitude))  # fmt: skip
    freqs = np.atleast_1d(check.reals("frequency", [actuation.frequency] if frequency is None
                                      else frequency))  # fmt: skip
    if method not in ("auto", "compiled", "scipy"):
        raise ValueError(f"method must be 'auto', 'compiled' or 'scipy', got {method!r}")
    if method == "auto":
        method = "compiled" if _compiles(actuation) else "scipy"
    gaits = [dataclasses.replace(actuation, amplitude=float(a), frequency=float(f))
             for f in freqs for a in amps]  # fmt: skip
    if method == "compiled":
        cycles = gait_cycles(sleigh, gaits, drag, **options)
        out = {name: cycles[name].reshape(freqs.size, amps.size) for name in SWEPT}
        return {"amplitude": amps, "frequency": freqs, **out}
    out = {name: np.empty(len(gaits)) for name in SWEPT}
    guess = None
    for i, gait in enumerate(gaits):
        if i % amps.size == 0:
            guess = None
        try:
            settle = 2 if guess is None else 0
            cycle = limit_cycle(sleigh, gait, drag, guess=guess, settle=settle, **options)
        except CycleNotFoundError:  # the neighbour's state was too far: settle first
            cycle = limit_cycle(sleigh, gait, drag, **options)
        guess = cycle.state
        for name in SWEPT[:-1]:
            out[name][i] = getattr(cycle, name)
        out["multiplier"][i] = np.max(np.abs(cycle.multipliers))
    return {"amplitude": amps, "frequency": freqs,
            **{name: v.reshape(freqs.size, amps.size) for name, v in out.items()}}  # fmt: skip


SWEPT = ("mean_speed", "mean_v1", "mean_power", "cost_of_transport", "mean_turning_rate",
         "heading_drift", "multiplier")  # fmt: skip
"""The means of a gait that :func:`gait_sweep` and :func:`gait_cycles` return."""


def _compiles(actuation: Actuation) -> bool:
    """Whether the compiled solver takes ``actuation``'s law."""
    return actuation.law in ("sine", "square") and actuation.moving_mass is None


def gait_cycles(sleigh: Sleigh, gaits, drag: Drag | None = None, *, settle: int = 2,
                tol: float = 1e-10, max_iterations: int = 20, rtol: float = 1e-12,
                atol: float = 1e-14) -> dict[str, np.ndarray]:  # fmt: skip
    """The limit cycles of many gaits at once: :func:`limit_cycle`'s shooting (from rest,
    ``settle`` periods, then Newton steps on the monodromy matrices) for all gaits together
    on the compiled solver (:func:`~hydrosleigh.integrate.ensemble`, numba's threads).

    Parameters
    ----------
    gaits
        A sequence of :class:`~hydrosleigh.Actuation` with a ``sine`` or ``square`` law.
    settle, tol, max_iterations, rtol, atol
        As in :func:`limit_cycle`. A gait that does not converge in ``max_iterations`` steps
        is searched again by :func:`limit_cycle`, which raises if it fails too.

    Returns
    -------
    dict
        Arrays of one entry per gait: :data:`SWEPT`, and ``state`` (``(n, 2)``).
    """
    from hydrosleigh.integrate._ensemble import _integrate

    sleigh = as_sleigh(sleigh)
    gaits = list(gaits)
    for gait in gaits:
        check_actuation(sleigh, gait, drag)
        if not _compiles(gait):
            raise ValueError(f"gaits: the compiled cycles take the periodic laws 'sine' and "
                             f"'square' without a moving mass, got {gait.law!r}")  # fmt: skip
    settle = check.count("settle", settle, minimum=0)
    max_iterations = check.count("max_iterations", max_iterations)
    tol = check.positive("tol", tol)
    n = len(gaits)
    periods = np.array([gait.period for gait in gaits])

    def orbits(which, y, count=1):
        rows = np.zeros((which.size, 5))
        rows[:, :2] = y
        return _integrate(sleigh, rows, count * float(periods[which].max()), rtol=rtol,
                          atol=atol, t_eval=None, system="reduced", max_steps=10_000_000,
                          actuation=[gaits[i] for i in which], drag=drag,
                          t_finals=count * periods[which]).states  # fmt: skip

    y = np.zeros((n, 2))
    if settle:
        y = orbits(np.arange(n), y, settle)[:, :2]
    end = np.full((n, 12), np.nan)  # the last orbit of each converged gait
    active = np.flatnonzero(np.isfinite(y).all(axis=1))
    for iteration in range(max_iterations + 1):
        if active.size == 0:
            break
        end[active] = orbits(active, y[active])
        gap = end[active, :2] - y[active]
        residual = np.max(np.abs(gap), axis=1)
        done = residual <= tol * np.maximum(1.0, np.max(np.abs(y[active]), axis=1))
        keep = ~done & np.isfinite(residual)
        moving = active[keep]
        jacobian = end[moving, 8:].reshape(-1, 2, 2) - np.eye(2)
        end[active[~done]] = np.nan
        if iteration == max_iterations:
            break
        y[moving] -= np.linalg.solve(jacobian, gap[keep][..., None])[..., 0]
        active = moving
    means = _means(end, periods)
    for i in np.flatnonzero(~np.isfinite(end[:, 0])):  # not converged: scipy's search
        cycle = limit_cycle(sleigh, gaits[i], drag, settle=settle, tol=tol,
                            max_iterations=max_iterations, rtol=rtol, atol=atol)  # fmt: skip
        for name in SWEPT[:-1]:
            means[name][i] = getattr(cycle, name)
        means["multiplier"][i] = np.max(np.abs(cycle.multipliers))
        y[i] = cycle.state
    return {**means, "state": y}


def _means(end: np.ndarray, periods: np.ndarray) -> dict[str, np.ndarray]:
    """:data:`SWEPT` of orbits ending at ``end`` (rows of the compiled actuated system)."""
    theta, dx, dy, work, travelled = end[:, 2], end[:, 3], end[:, 4], end[:, 5], end[:, 7]
    distance = np.hypot(dx, dy)
    with np.errstate(divide="ignore", invalid="ignore"):
        cost = np.where(distance > 0.0, work / distance, np.inf)
    finite = np.isfinite(end[:, 8:]).all(axis=1)
    multiplier = np.full(len(end), np.nan)
    monodromy = end[finite, 8:].reshape(-1, 2, 2)
    multiplier[finite] = np.max(np.abs(np.linalg.eigvals(monodromy)), axis=1)
    return {
        "mean_speed": distance / periods,
        "mean_v1": travelled / periods,
        "mean_power": work / periods,
        "cost_of_transport": cost,
        "mean_turning_rate": theta / periods,
        "heading_drift": theta,
        "multiplier": multiplier,
    }


def gait_at_power(
    sleigh: Sleigh,
    actuation: Actuation,
    drag: Drag | None,
    power: float,
    *,
    amplitude_max: float = 10.0,
    **options,
) -> LimitCycle:
    """The limit cycle of ``actuation``'s gait with the amplitude whose mean power is
    ``power`` (Brent's method on the amplitude in ``(0, amplitude_max]``; the mean power
    grows as the amplitude squared at small amplitudes).

    Raises
    ------
    ValueError
        If ``power`` is not > 0, or no amplitude up to ``amplitude_max`` reaches it.
    """
    from scipy.optimize import brentq

    power = check.positive("power", power)
    amplitude_max = check.positive("amplitude_max", amplitude_max)
    cycles = {}

    def excess(a: float) -> float:
        if a not in cycles:
            gait = dataclasses.replace(actuation, amplitude=a)
            cycles[a] = limit_cycle(sleigh, gait, drag, **options)
        return math.log(cycles[a].mean_power / power)

    if excess(amplitude_max) < 0.0:
        raise ValueError(
            f"power={power:g}: no gait of amplitude up to amplitude_max={amplitude_max:g} "
            f"reaches it (the largest gives {cycles[amplitude_max].mean_power:.6g}); raise "
            "amplitude_max or lower the power"
        )
    a = brentq(excess, 1e-6 * amplitude_max, amplitude_max, xtol=1e-12 * amplitude_max,
               rtol=1e-12)  # fmt: skip
    excess(a)
    return cycles[a]


def steering_gait(
    sleigh: Sleigh,
    actuation: Actuation,
    drag: Drag | None,
    drift: float,
    *,
    skew_max: float = 1.0,
    **options,
) -> LimitCycle:
    """The limit cycle of ``actuation``'s sine gait with the ``skew`` (its second harmonic)
    whose heading drift per period is ``drift`` radians (Brent's method on the skew in
    ``[-skew_max, skew_max]``).

    Raises
    ------
    ValueError
        If the law is not ``"sine"``, or no skew in the interval turns the path by ``drift``.
    """
    from scipy.optimize import brentq

    if actuation.law != "sine":
        raise ValueError(f"actuation: steering_gait skews a 'sine' law, got {actuation.law!r}")
    drift = check.real("drift", drift)
    skew_max = check.positive("skew_max", skew_max)
    cycles = {}

    def excess(k: float) -> float:
        if k not in cycles:
            gait = dataclasses.replace(actuation, skew=k)
            cycles[k] = limit_cycle(sleigh, gait, drag, **options)
        return cycles[k].heading_drift - drift

    low, high = excess(-skew_max), excess(skew_max)
    if low * high > 0.0:
        reach = sorted((low + drift, high + drift))
        raise ValueError(
            f"drift={drift:g}: no skew in [-{skew_max:g}, {skew_max:g}] turns the path by it "
            f"(the ends turn by {reach[0]:.6g} and {reach[1]:.6g} a period); raise skew_max"
        )
    k = brentq(excess, -skew_max, skew_max, xtol=1e-13, rtol=1e-12)
    excess(k)
    return cycles[k]


def pareto_front(speed, power) -> np.ndarray:
    """The indices of the gaits that no other beats in both speed (higher) and power (lower),
    by increasing power."""
    speed = check.reals("speed", speed).ravel()
    power = check.reals("power", power).ravel()
    if speed.shape != power.shape:
        raise ValueError(f"speed and power must have one shape, got {speed.shape} and "
                         f"{power.shape}")  # fmt: skip
    order = np.lexsort((-speed, power))  # by power, the fastest first among equals
    front, fastest = [], -math.inf
    for i in order:
        if speed[i] > fastest:
            front.append(i)
            fastest = speed[i]
    return np.array(front, dtype=int)


def _variational(t, y, *args):
    """The actuated system, ``int v1 dt`` and the variational equations of ``(omega, v1)``:
    state ``(STATE, int v1, Phi)``."""
    out = np.empty(15)
    out[:10] = actuated_rhs(t, y[:10], *args)
    out[10] = y[1]
    out[11:] = (actuated_jacobian(t, y, *args) @ y[11:].reshape(2, 2)).ravel()
    return out


def small_amplitude(sleigh: Sleigh, actuation: Actuation, drag: Drag) -> dict:
    """The orbit of a small sine gait to second order in its amplitude ``a``.

    With ``y = (omega, v1)``, ``y' = L y + N(y) + g phi''``: ``L = (rho alpha A - B C)/D``,
    ``N(y) = (l . y) A y / D``, ``g = -J_r (M, L2)/D``, ``A = [[L2, -M], [J, -L2]]``,
    ``B = [[M, L2], [L2, J]]``, ``C = diag(c_omega, c_v)``, ``l = (L1, Z)``. The first order
    is ``y1 = Re(Y e^{i W t})``, ``(i W - L) Y = i a W^2 g`` (``W = 2 pi f``); the mean of the
    second is ``-L^{-1} A m / D``, ``m_j = Re((l . Y) conj(Y_j)) / 2``. The orders alternate
    in their harmonics, so the mean's error is ``O(a^4)``.

    Returns
    -------
    dict
        ``Y`` (the first-order amplitudes), ``mean`` (of ``(omega, v1)``, order ``a^2``) and
        ``mean_power`` (the mean dissipated power, the bearing's ``c_rotor (a W)^2 / 2``
        with it, order ``a^2``).
    """
    actuation, drag = check_actuation(as_sleigh(sleigh), actuation, drag)
    if actuation.law != "sine" or actuation.thrust != 0.0 or drag.c_omega2 or drag.c_v2:
        raise ValueError("small_amplitude: a sine law, no thrust and linear drag only")
    J, M, L1, L2, Z, rho_alpha = sleigh.reduced_args
    D = sleigh.D
    A = np.array([[L2, -M], [J, -L2]])
    B = np.array([[M, L2], [L2, J]])
    L = (rho_alpha * A - B @ np.diag([drag.c_omega, drag.c_v])) / D
    g = -actuation.rotor_inertia * np.array([M, L2]) / D
    w = 2.0 * math.pi * actuation.frequency
    Y = np.linalg.solve(1j * w * np.eye(2) - L, 1j * actuation.amplitude * w * w * g)
    m = 0.5 * np.real((L1 * Y[0] + Z * Y[1]) * np.conj(Y))
    mean = -np.linalg.solve(L, A @ m) / D
    rotor = actuation.amplitude * w
    power = 0.5 * (drag.c_omega * abs(Y[0]) ** 2 + drag.c_v * abs(Y[1]) ** 2
                   + drag.c_rotor * rotor * rotor)  # fmt: skip
    return {"Y": Y, "mean": mean, "mean_power": power}
