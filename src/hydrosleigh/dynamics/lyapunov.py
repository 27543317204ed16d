"""The largest Lyapunov exponent of an orbit by Benettin's two-trajectory renormalisation.

Neighbours of the orbit at several initial separations are integrated with it in one system
(the same steps for all, so that their differences are not the solver's noise); every
``step`` each neighbour's gap (in chosen ``coordinates``) is measured, its logarithmic growth
summed and the gap scaled back to its separation. The running estimate
``sum log(growth) / T`` at a chaotic orbit settles to the exponent; at a regular one the gap
grows like a power of ``T`` and the estimate falls like ``log(T) / T``. Used on the circle with
the fin and one vortex in ``docs/vortices.md``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
from scipy.integrate import solve_ivp

from hydrosleigh import _validate as check

__all__ = ["largest_lyapunov"]


def largest_lyapunov(rhs: Callable, y0, args: tuple, t_final: float, *, step: float = 10.0,
                     separations: Sequence[float] = (1e-8, 1e-6),
                     coordinates: Sequence[int] | None = None, rtol: float = 1e-11,
                     atol: float = 1e-13) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """The running estimate of the largest Lyapunov exponent of the orbit of ``rhs`` from
    ``y0``.

    Parameters
    ----------
    rhs, args
        The vector field ``rhs(t, y, *args)`` (scipy's signature).
    y0
        The start.
    t_final
        The length of the orbit; a multiple of ``step`` (rounded down).
    step
        The time between renormalisations.
    separations
        The neighbours' initial separations (one neighbour each), along the diagonal of the
        ``coordinates``.
    coordinates
        Indices of the state in which the gap is measured and moved (default: all); leave out
        the coordinates that the field does not depend on (a pose).
    rtol, atol
        DOP853's tolerances.

    Returns
    -------
    times, estimates
        ``times = step, 2 step, ...``; ``estimates[i, j]``, the exponent from neighbour ``i``
        over ``[0, times[j]]``.
    """
    y = check.reals("y0", y0)
    if y.ndim != 1 or y.size == 0 or not np.all(np.isfinite(y)):
        raise ValueError(f"y0 must be a finite, non-empty 1-D state, got {y0!r}")
    step = check.positive("step", step)
    count = int(check.positive("t_final", t_final) / step + 1e-9)
    if count < 1:
        raise ValueError(f"t_final must be at least step={step:g}, got {t_final:g}")
    gaps = check.reals("separations", separations)
    if gaps.ndim != 1 or gaps.size == 0 or not np.all(np.isfinite(gaps) & (gaps > 0)):
        raise ValueError(f"separations must be a sequence of finite numbers > 0, got "
                         f"{separations!r}")  # fmt: skip
    idx = np.arange(y.size) if coordinates is None else np.asarray(coordinates, dtype=int)
    n, m = y.size, gaps.size + 1
    direction = np.zeros(n)
    direction[idx] = 1.0 / math.sqrt(idx.size)
    states = np.vstack([y, y + gaps[:, None] * direction])

    def joint(t, u):
        return np.concatenate([rhs(t, u[i * n : (i + 1) * n], *args) for i in range(m)])

    logs = np.zeros((gaps.size, count))
    for j in range(count):
        sol = solve_ivp(joint, (j * step, (j + 1) * step), states.ravel(), method="DOP853",
                        rtol=rtol, atol=atol)  # fmt: skip
        if sol.status != 0 or not np.all(np.isfinite(sol.y[:, -1])):
            raise RuntimeError(f"the orbit's integration failed at t = {sol.t[-1]:g}: "
                               f"{sol.message}")  # fmt: skip
        states = sol.y[:, -1].reshape(m, n)
        gap = states[1:, idx] - states[0, idx]
        size = np.linalg.norm(gap, axis=1)
        logs[:, j] = np.log(size / gaps)
        states[1:] = states[0]
        states[1:, idx] += gap * (gaps / size)[:, None]
    times = step * np.arange(1, count + 1)
    return times, np.cumsum(logs, axis=1) / times
