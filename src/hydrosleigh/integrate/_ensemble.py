"""``ensemble``: many trajectories at once with a compiled DOP853 (numba, loaded on first use).

The solver is scipy's DOP853 step for step (:mod:`hydrosleigh.integrate._dop853`); the
trajectories run in parallel on numba's threads (``numba.set_num_threads``) and in chunks, so
that the work memory stays bounded whatever the number of states.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from hydrosleigh import _validate as check
from hydrosleigh._threads import ONE_AT_A_TIME
from hydrosleigh.model.sleigh import Sleigh

__all__ = ["ENSEMBLE_SYSTEMS", "MAX_VALUES", "EnsembleError", "check_result_size", "ensemble"]

ENSEMBLE_SYSTEMS = ("reduced", "constrained")
"""Systems that :func:`ensemble` integrates."""

CHUNK = 1 << 14
"""Trajectories handed to the compiled kernel at a time."""

MAX_VALUES = 100_000_000
"""The most numbers (states x times x 5) a result may hold by default (800 MB)."""

_RTOL_MIN = 100 * np.finfo(float).eps  # scipy's floor for rtol
_FAILURES = {
    1: "step size underflow",
    2: "non-finite state (overflow)",
    3: "max_steps steps taken before t_final",
}


class EnsembleError(RuntimeError):
    """Some trajectories of an :func:`ensemble` failed; the others are in ``states``.

    Attributes
    ----------
    states
        The result ``ensemble`` would have returned, with NaN in the rows that failed.
    status
        Per trajectory: 0 done, 1 step size underflow, 2 non-finite state (overflow),
        3 ``max_steps`` reached.
    t_reached
        Per trajectory: the time it reached (``t_final`` where it succeeded).
    """

    def __init__(self, message: str, states: np.ndarray, status: np.ndarray, t_reached):
        super().__init__(message)
        self.states = states
        self.status = status
        self.t_reached = t_reached


def ensemble(
    sleigh: Sleigh,
    y0,
    t_final: float,
    *,
    rtol: float = 1e-10,
    atol: float = 1e-12,
    t_eval=None,
    system: str = "reduced",
    max_steps: int = 10_000_000,
    max_values: int = MAX_VALUES,
    actuation=None,
    drag=None,
) -> np.ndarray:
    """Integrate many initial states of the sleigh over ``[0, t_final]``.

    Each trajectory is integrated as ``solve_ivp(method="DOP853", rtol=rtol, atol=atol)``
    would: the same steps, the same number of evaluations, results equal to rounding.

    Parameters
    ----------
    sleigh
        The model (``system="constrained"`` needs ``N``, ``beta`` and ``kappa``).
    y0
        ``(n, 5)`` real array of states ``(omega, v1, theta, x, y)``; or ``(n, 6)`` with the
        column ``v2`` last (as in :class:`~hydrosleigh.State`), which must be 0.
    t_final
        End of the interval, > 0.
    rtol, atol
        Tolerances as in :func:`scipy.integrate.solve_ivp`: ``100 eps <= rtol < 1``,
        ``atol > 0``.
    t_eval
        Strictly increasing times in ``[0, t_final]``, or ``None`` for the final states only.
        Values between steps come from DOP853's dense output.
    system
        ``"reduced"`` (E:Working_Hydro_Sleigh_Equations, reconstruction included) or
        ``"constrained"`` (E:Constrained_2D_circulation on the impulses ``I (omega, v1, 0)``;
        the results are converted back to velocities).
    max_steps
        Steps one trajectory may take (the reference sleigh needs about 3 a time unit at
        ``rtol=1e-10``); a guard against states so large that their motion is too fast to
        follow.
    max_values
        The memory budget: the most numbers the result may hold (8 bytes each); a larger
        result is refused before any memory is taken.
    actuation, drag
        The actuated reduced system (``system="reduced"``), as in
        ``simulate(actuation=..., drag=...)``: an :class:`~hydrosleigh.Actuation` with a law
        ``"none"``, ``"sine"`` or ``"square"`` (no moving mass), or a sequence of them, one
        per state; a :class:`~hydrosleigh.Drag`. Its steps are not quite scipy's (the state
        holds the variational equations too), its results agree to the tolerance.

    Returns
    -------
    numpy.ndarray
        ``(n, 5)`` final states, or ``(n, len(t_eval), 5)`` states at ``t_eval``; with
        ``actuation``, 7 columns: the actuator's work and the dissipated energy follow.

    Raises
    ------
    EnsembleError
        If a trajectory fails (its step size underflows or its state overflows); the
        message names the first failed row and the error carries the other results.

    Notes
    -----
    The trajectories run on numba's threads (``numba.set_num_threads``), ``CHUNK`` states
    at a time, so the work memory does not grow with ``n``; only the result does. Calls from
    several Python threads take turns (each uses all of numba's threads). The first
    call in a process loads numba; the very first compiles the kernels (tens of seconds) into
    numba's cache.
    """
    run = _integrate(
        sleigh, y0, t_final, rtol=rtol, atol=atol, t_eval=t_eval, system=system,
        max_steps=max_steps, max_values=max_values, actuation=actuation, drag=drag,
    )  # fmt: skip
    failed = np.flatnonzero(run.status)
    if failed.size:
        first = failed[0]
        raise EnsembleError(
            f"{failed.size} of {run.status.size} trajectories failed; the first, row {first} "
            f"of y0, with {_FAILURES[int(run.status[first])]} at t={run.t_reached[first]}",
            run.states, run.status, run.t_reached,
        )  # fmt: skip
    return run.states if actuation is None else run.states[..., :7]


class _Run(NamedTuple):
    """What the kernel returns: states (NaN where failed), status, nfev, time reached."""

    states: np.ndarray
    status: np.ndarray
    nfev: np.ndarray
    t_reached: np.ndarray


def check_result_size(states: int, times: int, max_values: int, hint: str) -> None:
    """Refuse (:class:`~hydrosleigh.integrate.WorkBudgetError`) a result of ``states x
    max(times, 1) x 5`` numbers above ``max_values``, with its size and ``hint`` (what allows
    more), before its memory is taken."""
    from hydrosleigh.integrate.budget import WorkBudgetError

    values = states * max(times, 1) * 5
    if values > max_values:
        raise WorkBudgetError(
            f"the result would hold {values} numbers ({values * 8 / 2**30:.3g} GiB), more "
            f"than {max_values}: {hint}"
        )


def _integrate(
    sleigh,
    y0,
    t_final,
    *,
    rtol,
    atol,
    t_eval,
    system,
    max_steps,
    max_values=MAX_VALUES,
    actuation=None,
    drag=None,
    t_finals=None,
) -> _Run:
    """Validate everything, then run the compiled kernel chunk by chunk; ``t_finals`` (one
    per state, each <= ``t_final``) ends each trajectory at its own time. With
    ``actuation``, the rows are the actuated system's 12 entries (:mod:`._dop853`)."""
    if not isinstance(sleigh, Sleigh):
        raise TypeError(f"sleigh must be a hydrosleigh.Sleigh, got {type(sleigh).__name__}")
    if not isinstance(system, str) or system not in ENSEMBLE_SYSTEMS:
        raise ValueError(f"system must be one of {ENSEMBLE_SYSTEMS}, got {system!r}")
    states = _initial_states(y0)
    n = states.shape[0]
    if actuation is None and drag is None:
        params, laws, width = _parameters(sleigh, system), np.empty((n, 0)), 5
    else:
        if system != "reduced":
            raise ValueError(f"system must be 'reduced' with actuation or drag, got {system!r}")
        params, laws = _actuated_parameters(sleigh, actuation, drag, n)
        width = 12
    t_final = check.positive("t_final", t_final)
    ends = np.full(n, t_final) if t_finals is None else t_finals
    rtol = check.positive("rtol", rtol)
    if not _RTOL_MIN <= rtol < 1.0:
        raise ValueError(f"rtol must lie in [{_RTOL_MIN:.3g}, 1) (100 eps, as scipy), got {rtol}")
    atol = check.positive("atol", atol)
    times = _times(t_eval, t_final)
    if isinstance(max_steps, bool) or not isinstance(max_steps, int | np.integer):
        raise TypeError(f"max_steps must be an integer, got {max_steps!r}")
    if not 1 <= max_steps < 2**63:
        raise ValueError(f"max_steps must be >= 1 (and < 2**63), got {max_steps}")
    check_result_size(states.shape[0], times.size, check.count("max_values", max_values),
                      "integrate fewer states (y0) or times (t_eval) at a time, or raise "
                      "max_values")  # fmt: skip

    import numba

    from hydrosleigh.integrate import _dop853  # loads numba

    out = np.empty((n, max(times.size, 1), width))
    status = np.empty(n, dtype=np.int64)
    nfev = np.empty(n, dtype=np.int64)
    t_reached = np.empty(n)
    for start in range(0, n, CHUNK):
        part = slice(start, min(start + CHUNK, n))
        rows = np.ascontiguousarray(states[part, :5], dtype=float)
        with ONE_AT_A_TIME:  # no more threads than trajectories: idle ones cost their wake-up
            threads = numba.get_num_threads()
            numba.set_num_threads(min(threads, rows.shape[0]))
            try:
                _dop853.solve_many(
                    params, laws[part], rows, ends[part], rtol, atol, times, int(max_steps),
                    out[part], status[part], nfev[part], t_reached[part],
                )  # fmt: skip
            finally:
                numba.set_num_threads(threads)
    out[status != 0] = np.nan
    return _Run(out if t_eval is not None else out.reshape(n, width), status, nfev, t_reached)


def _parameters(sleigh: Sleigh, system: str) -> tuple[float, ...]:
    """The kernel's parameter tuple (see :mod:`hydrosleigh.integrate._dop853`)."""
    if system == "reduced":
        return tuple(float(v) for v in sleigh.reduced_args)
    Iinv, rho, kappa, alpha, beta = sleigh.full_args
    values = [*Iinv.ravel(), *sleigh.tensor.ravel(), rho, kappa, alpha, beta]
    return tuple(float(v) for v in values)


def _actuated_parameters(sleigh, actuation, drag, n: int):
    """The actuated system's parameter tuple and the laws (one row per state)."""
    from hydrosleigh.dynamics.actuation import Actuation
    from hydrosleigh.integrate._actuated import check_actuation
    from hydrosleigh.integrate._dop853 import LAW_CODES, LAW_PARAMETERS

    gaits = [actuation] * n if actuation is None or isinstance(actuation, Actuation) else (
        list(actuation))  # fmt: skip
    if len(gaits) != n:
        raise ValueError(f"actuation must be one Actuation or one per state ({n}), got "
                         f"{len(gaits)}")  # fmt: skip
    laws = np.empty((n, len(LAW_PARAMETERS)))
    for i, gait in enumerate(gaits):
        gait, drag = check_actuation(sleigh, gait, drag)
        if not isinstance(gait.law, str) or gait.law not in LAW_CODES or gait.moving_mass:
            raise ValueError(f"actuation: the compiled solver takes the laws "
                             f"{tuple(LAW_CODES)} without a moving mass, got law {gait.law!r}"
                             f"{' with a moving mass' if gait.moving_mass else ''}")  # fmt: skip
        a, w = gait.amplitude, 2.0 * math.pi * (gait.frequency or 0.0)
        if gait.law == "square":
            a = a / math.tanh(gait.sharpness)
        laws[i] = (LAW_CODES[gait.law], gait.rotor_inertia, gait.thrust, a, w, gait.skew,
                   gait.sharpness)  # fmt: skip
    terms = (drag.c_omega, drag.c_v, drag.c_omega2, drag.c_v2, drag.c_rotor)
    return tuple(float(v) for v in (*sleigh.reduced_args, *terms)), laws


def _initial_states(y0) -> np.ndarray:
    """``y0`` as a 2-D real array with 5 or 6 columns, finite, ``v2 = 0``; not copied."""
    states = _real_array("y0", y0)
    if states.ndim != 2 or states.shape[1] not in (5, 6):
        raise ValueError(
            f"y0 must have shape (n, 5) (omega, v1, theta, x, y) or (n, 6) with v2 last, "
            f"got shape {states.shape}; one state is y0[None, :]"
        )
    for start in range(0, states.shape[0], CHUNK):
        part = states[start : start + CHUNK]
        bad = ~np.isfinite(part).all(axis=1)
        if bad.any():
            row = start + int(np.argmax(bad))
            raise ValueError(f"y0 must be finite: row {row} is {states[row].tolist()}")
        if states.shape[1] == 6 and np.any(part[:, 5] != 0.0):
            row = start + int(np.argmax(part[:, 5] != 0.0))
            raise ValueError(
                f"y0: the fin's constraint needs v2 = 0, row {row} has v2={states[row, 5]}"
            )
    return states


def _times(t_eval, t_final: float) -> np.ndarray:
    """``t_eval`` as a float array checked against ``[0, t_final]``; empty for ``None``."""
    if t_eval is None:
        return np.empty(0)
    times = _real_array("t_eval", t_eval).astype(float)
    if times.ndim != 1 or times.size == 0:
        raise ValueError(f"t_eval must be a non-empty 1-D array, got shape {times.shape}")
    if not np.all(np.isfinite(times)):
        raise ValueError("t_eval must be finite")
    if np.any(np.diff(times) <= 0.0):
        raise ValueError("t_eval must be strictly increasing")
    if times[0] < 0.0 or times[-1] > t_final:
        raise ValueError(f"t_eval must lie in [0, t_final] = [0, {t_final}]")
    return times


def _real_array(name: str, value) -> np.ndarray:
    """``value`` as an array of integers or floats (not bool, complex or objects)."""
    try:
        array = np.asarray(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be an array of real numbers") from None
    kind = array.dtype.kind
    if kind not in "iuf":
        raise TypeError(f"{name} must be an array of real numbers, got dtype {array.dtype}")
    return array
