"""An animation of the sleigh moving on the plane: the body, the fin and the path so far, and
the free vortices with their paths."""

from __future__ import annotations

import cmath
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.animation import FuncAnimation
from matplotlib.figure import Figure
from matplotlib.patches import Polygon

from hydrosleigh.plotting.trajectory import check_drawable, vortex_style

if TYPE_CHECKING:
    from hydrosleigh.dynamics import PointVortices
    from hydrosleigh.integrate import Trajectory

__all__ = ["trajectory_animation"]


def trajectory_animation(
    trajectory: Trajectory,
    outline: np.ndarray | None = None,
    frames: int = 200,
    vortices: PointVortices | None = None,
) -> FuncAnimation:
    """The body moving along ``trajectory``, one frame per evenly spaced time.

    Parameters
    ----------
    trajectory
        A trajectory with dense output (any method).
    outline
        Complex points of the body's outline in the fin frame; ``None`` draws the fin alone.
    frames
        Number of frames, >= 2.
    vortices
        The run's :class:`~hydrosleigh.dynamics.PointVortices`: each frame then draws each
        vortex (``gid="vortex"``) and its path so far (``gid="vortex-path"``) in the style of
        :func:`~hydrosleigh.plotting.plot_vortices` (:func:`~hydrosleigh.plotting.vortex_style`),
        linear between the trajectory's samples; a shed vortex (``NaN`` before its release,
        :meth:`~hydrosleigh.dynamics.shedding.Shedding.trajectory`) from its release on.

    Returns
    -------
    matplotlib.animation.FuncAnimation
        Not yet saved: ``anim.save(path, writer=...)``. Each frame draws the path up to its
        time (``gid="path"``), the body (``gid="body"``) and the fin (``gid="fin"``).
    """
    if isinstance(frames, bool) or not isinstance(frames, int) or frames < 2:
        raise ValueError(f"frames must be an integer >= 2, got {frames!r}")
    t = np.linspace(trajectory.t[0], trajectory.t[-1], frames)
    dense = np.linspace(trajectory.t[0], trajectory.t[-1], max(20 * frames, 2001))
    x, y = trajectory.evaluate(dense)[3:]
    poses = trajectory.evaluate(t)[2:]
    body = np.zeros(1, dtype=complex) if outline is None else np.asarray(outline, dtype=complex)
    size = float(np.abs(body).max()) or 0.05 * max(float(np.ptp(x)), float(np.ptp(y)), 1.0)
    vx, vy = _vortex_paths(trajectory, vortices, dense)
    at_x, at_y = _vortex_paths(trajectory, vortices, t)  # NaN before a release
    fig = Figure(figsize=(6.0, 6.0), layout="constrained")
    ax = fig.subplots()
    ex, ey = (np.concatenate([a, b[~np.isnan(b)]]) for a, b in ((x, vx), (y, vy)))
    half = 0.5 * max(float(np.ptp(ex)), float(np.ptp(ey))) + 1.2 * size
    mid = (0.5 * (ex.max() + ex.min()), 0.5 * (ey.max() + ey.min()))
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    (path,) = ax.plot([], [], lw=1.0, color="C0", gid="path")
    hull = ax.add_patch(
        Polygon(
            np.zeros((len(body), 2)),
            closed=True,
            facecolor="0.85",
            edgecolor="0.3",
            gid="body",
            visible=outline is not None,
        )
    )
    (fin,) = ax.plot([], [], lw=3.0, color="C3", gid="fin")
    clock = ax.text(0.02, 0.97, "", transform=ax.transAxes, va="top")  # fmt: skip
    trails, points = [], []
    if vortices is not None:
        colour, width, marker = vortex_style(vortices.strengths)
        for k in range(vx.shape[0]):
            trails += ax.plot([], [], color=colour[k], lw=width[k], alpha=0.8, gid="vortex-path")
            points += ax.plot([], [], "o", color=colour[k], ms=marker[k], gid="vortex")

    def draw(k: int):
        theta_k, x_k, y_k = poses[:, k]
        upto = dense <= t[k]
        path.set_data(x[upto], y[upto])
        turn = cmath.exp(1j * theta_k)
        z = x_k + 1j * y_k + turn * body
        hull.set_xy(np.column_stack([z.real, z.imag]))
        tip = x_k + 1j * y_k + 0.5 * size * turn
        fin.set_data([x_k, tip.real], [y_k, tip.imag])
        clock.set_text(f"t = {t[k]:.2f}")
        for j, (trail, point) in enumerate(zip(trails, points, strict=True)):
            trail.set_data(vx[j, upto], vy[j, upto])
            point.set_data(at_x[j, k : k + 1], at_y[j, k : k + 1])
        return path, hull, fin, clock, *trails, *points

    return FuncAnimation(fig, draw, frames=frames, blit=False)


def _vortex_paths(trajectory: Trajectory, vortices: PointVortices | None,
                  t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """The vortices' ``(x, y)`` at times ``t`` (``(N, T)``), linear between the samples;
    empty without vortices. Refused as :func:`plot_vortices` refuses."""
    if vortices is None:
        return np.empty((0, t.size)), np.empty((0, t.size))
    check_drawable(trajectory, vortices)
    x, y = trajectory.extra["vortex_x"], trajectory.extra["vortex_y"]
    return (
        np.array([np.interp(t, trajectory.t, row) for row in x]).reshape(-1, t.size),
        np.array([np.interp(t, trajectory.t, row) for row in y]).reshape(-1, t.size),
    )
