"""Figures of one trajectory: the contact point's path with the body, and the velocities."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import FancyArrow

from hydrosleigh import _validate as check
from hydrosleigh.plotting._axes import axes_or_current
from hydrosleigh.plotting.paths import plot_bodies

if TYPE_CHECKING:
    from hydrosleigh.dynamics import PointVortices
    from hydrosleigh.integrate import Trajectory
    from hydrosleigh.model import Body

__all__ = [
    "DRAWABLE",
    "check_drawable",
    "outline_indices",
    "plot_path",
    "plot_streamlines",
    "plot_velocities",
    "plot_vortices",
    "trajectory_figure",
    "vortex_style",
]


DRAWABLE = 1e300
"""The largest ``|value|`` a figure draws: beyond it matplotlib's axis limits overflow."""


def outline_indices(n_samples: int, n_outlines: int) -> np.ndarray:
    """Indices of ``n_outlines`` samples spread evenly from the first to the last."""
    n_samples = check.count("n_samples", n_samples, minimum=1)
    n_outlines = check.count("n_outlines", n_outlines, minimum=0)
    return np.linspace(0, n_samples - 1, n_outlines).round().astype(int)


def _drawable(trajectory: Trajectory, names: tuple[str, ...]) -> None:
    """Refuse a trajectory whose samples ``names`` a figure cannot place."""
    from hydrosleigh.integrate import Trajectory

    if not isinstance(trajectory, Trajectory):
        raise TypeError(f"trajectory must be a Trajectory, got {type(trajectory).__name__}")
    for name in names:
        values = getattr(trajectory, name)
        largest = float(np.max(np.abs(values))) if np.all(np.isfinite(values)) else math.inf
        if largest > DRAWABLE:
            raise ValueError(
                f"cannot draw the trajectory: |{name}| reaches {largest:.3g}, beyond the "
                f"{DRAWABLE:g} a figure can place"
            )


def plot_path(
    trajectory: Trajectory,
    ax: Axes | None = None,
    body: Body | None = None,
    n_outlines: int = 5,
) -> Axes:
    """The path of the contact point ``(x, y)``, with the sleigh drawn at ``n_outlines`` instants.

    At each instant an arrow ``gid="fin"`` marks the fin: it starts at the contact point and
    points along the heading ``theta``. With ``body``, its outline (a polygon,
    ``gid="body"``, :func:`~hydrosleigh.plotting.paths.plot_bodies`) is drawn too: the
    outline in the fin frame (:meth:`Body.outline`) placed by the pose ``(theta, x, y)``.

    Parameters
    ----------
    trajectory
        The trajectory to draw.
    ax
        Axes to draw on; the current axes if ``None``.
    body
        The body (``Config.body``), or ``None`` for the fin alone.
    n_outlines
        How many instants to draw, evenly spaced over the samples.

    Returns
    -------
    Axes
    """
    _drawable(trajectory, ("x", "y", "theta"))
    ax = axes_or_current(ax)
    x, y, theta = trajectory.x, trajectory.y, trajectory.theta
    indices = outline_indices(len(x), n_outlines)
    ax.plot(x, y, color="C0", lw=1.2, label="contact point")
    extent = max(float(np.ptp(x)), float(np.ptp(y)))
    length = 0.5 * body.shape.size if body is not None else 0.06 * extent if extent > 0 else 0.1
    if body is not None:
        plot_bodies(trajectory, body.outline(), ax, indices=indices)
    for i in indices:
        heading = math.remainder(theta[i], math.tau)  # exact, and drawable at any angle
        ax.add_patch(
            FancyArrow(
                x[i], y[i], length * math.cos(heading), length * math.sin(heading),
                width=0.08 * length, head_width=0.3 * length, head_length=0.3 * length,
                length_includes_head=True, color="C3", gid="fin", zorder=4,
            )
        )  # fmt: skip
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_title("path of the contact point")
    return ax


def plot_vortices(trajectory: Trajectory, vortices: PointVortices,
                  ax: Axes | None = None) -> Axes:  # fmt: skip
    """The vortices' paths (``trajectory.extra["vortex_x"]``, ``["vortex_y"]``), each drawn
    in the colour of its strength (``coolwarm``: counter-clockwise red, clockwise blue), its
    width and its end marker sized by ``|strength|``; the start (the first sample, or for a
    shed vortex its release: the first that is not ``NaN``) is a hollow circle. Every
    artist has ``gid="vortex"``."""
    born = check_drawable(trajectory, vortices)
    x, y = trajectory.extra["vortex_x"], trajectory.extra["vortex_y"]
    gam = np.asarray(vortices.strengths, dtype=float)
    ax = axes_or_current(ax)
    colour, width, marker = vortex_style(gam)
    for k, i in enumerate(born.tolist()):
        ax.plot(x[k, i:], y[k, i:], color=colour[k], lw=width[k], alpha=0.8, gid="vortex")
        ax.plot(x[k, i], y[k, i], "o", mfc="none", mec=colour[k], ms=marker[k], gid="vortex")
        ax.plot(x[k, -1], y[k, -1], "o", color=colour[k], ms=marker[k], gid="vortex")
    return ax


def check_drawable(trajectory: Trajectory, vortices: PointVortices) -> np.ndarray:
    """The sample at which each path of ``vortices`` starts (``0``, or a shed vortex's
    release: its samples before are ``NaN``); a ``ValueError`` unless ``trajectory``
    carries their paths, finite and drawable from there on."""
    if "vortex_x" not in trajectory.extra:
        raise ValueError("the trajectory has no vortices: simulate(..., vortices=...)")
    x, y = trajectory.extra["vortex_x"], trajectory.extra["vortex_y"]
    count = np.asarray(vortices.strengths).size
    if count != x.shape[0]:
        raise ValueError(f"vortices has {count} strengths for {x.shape[0]} paths")
    unborn = np.isnan(x) & np.isnan(y)
    born = np.argmin(unborn, axis=1) if x.shape[1] else np.zeros(count, int)
    after = np.arange(x.shape[1]) >= born[:, None]
    if np.any(unborn & after) or np.any(unborn.all(axis=1)):
        raise ValueError("cannot draw the vortices: a path has NaN after its start")
    xs, ys = x[after], y[after]
    if not (np.all(np.isfinite(xs)) and np.all(np.isfinite(ys))) or max(
        np.abs(xs).max(initial=0.0), np.abs(ys).max(initial=0.0)) > DRAWABLE:  # fmt: skip
        raise ValueError(f"cannot draw the vortices: a path goes beyond {DRAWABLE:g}")
    return born


def vortex_style(strengths) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(colours, line widths, marker sizes)`` of vortices of these ``strengths``: the colour
    of the strength in ``coolwarm`` (counter-clockwise red, clockwise blue, symmetric about
    zero), width and marker growing with ``|strength|``."""
    from matplotlib import colormaps
    from matplotlib.colors import Normalize

    gam = np.asarray(strengths, dtype=float)
    top = float(np.abs(gam).max(initial=0.0)) or 1.0
    size = np.abs(gam) / top
    return colormaps["coolwarm"](Normalize(-top, top)(gam)), 0.5 + 1.5 * size, 3.0 + 5.0 * size


def plot_velocities(trajectory: Trajectory, ax: Axes | None = None) -> Axes:
    """The angular velocity ``omega`` and the forward velocity ``v1`` against time."""
    _drawable(trajectory, ("t", "omega", "v1"))
    ax = axes_or_current(ax)
    ax.plot(trajectory.t, trajectory.omega, label=r"$\omega$")
    ax.plot(trajectory.t, trajectory.v1, label=r"$v_1$")
    ax.set_xlabel("t")
    ax.set_ylabel("velocity")
    ax.legend()
    return ax


def plot_streamlines(trajectory: Trajectory, vortices: PointVortices, times,
                     ax: Axes | None = None, levels: int = 16) -> Axes:  # fmt: skip
    """Streamlines of the flow seen from the body (:meth:`PointVortices.stream_function`)
    around it at the samples of ``trajectory`` nearest to ``times``, in the space frame, out
    to three times the body's size; each contour set has ``gid="streamlines"``. A shed
    vortex (``NaN`` before its release) counts from its release on, and the body's
    circulation then is the first sample's less the strengths shed by then."""
    born = check_drawable(trajectory, vortices)
    ax = axes_or_current(ax)
    radius, angle = np.meshgrid(1.0 + np.geomspace(1e-3, 2.0, 60), np.linspace(0, 2 * np.pi, 181))
    zeta = radius * np.exp(1j * angle)
    size = abs(vortices.boundary.coefficients[0])
    for t in np.atleast_1d(check.times("times", times)):
        k = int(np.argmin(np.abs(trajectory.t - t)))
        pose = (trajectory.theta[k], trajectory.x[k], trajectory.y[k])
        at, xi, kappa, vortex_zeta = _flow_at(trajectory, vortices, born, k)
        psi = at.stream_function(zeta, xi, kappa, vortex_zeta)
        z = complex(pose[1], pose[2]) + np.exp(1j * pose[0]) * at.boundary(zeta)
        near = np.abs(at.boundary(zeta) - at.boundary.coefficients[1]) < 3.0 * size
        psi = np.where(near, psi, np.nan)
        ax.contour(z.real, z.imag, psi, levels=levels, colors="0.5", linewidths=0.4,
                   alpha=0.7).set_gid("streamlines")  # fmt: skip
    return ax


def _flow_at(trajectory: Trajectory, vortices: PointVortices, born: np.ndarray,
             k: int) -> tuple[PointVortices, tuple, float, np.ndarray]:  # fmt: skip
    """``(present, xi, kappa, vortex_zeta)`` at sample ``k``: the vortices born by then
    (``born``, :func:`check_drawable`) at their positions, the body's velocity and
    circulation (a vortex born after the first sample was shed: its strength left the
    body's), the vortices' ``zeta``: ``present.stream_function(zeta, xi, kappa,
    vortex_zeta)`` is the flow's stream function then."""
    import dataclasses

    gam = np.asarray(vortices.strengths, dtype=float)
    alive = born <= k
    kappa = float(trajectory.sleigh.kappa or 0.0) - float(gam[alive & (born > 0)].sum())
    now = np.column_stack([trajectory.extra["vortex_x"][alive, k],
                           trajectory.extra["vortex_y"][alive, k]])  # fmt: skip
    present = dataclasses.replace(vortices, positions=now, strengths=gam[alive])
    pose = (trajectory.theta[k], trajectory.x[k], trajectory.y[k])
    xi = (trajectory.omega[k], trajectory.v1[k], trajectory.v2[k])
    return present, xi, kappa, present.circle_plane(pose)


def trajectory_figure(trajectory: Trajectory, body: Body | None = None,
                      vortices: PointVortices | None = None, streamlines=()) -> Figure:  # fmt: skip
    """A figure with :func:`plot_path` (left, with :func:`plot_vortices` when ``vortices``
    are given, and :func:`plot_streamlines` at the times ``streamlines``) and
    :func:`plot_velocities` (right).

    The figure is not registered with pyplot: save it with ``fig.savefig``.
    """
    fig = Figure(figsize=(11.0, 4.5), layout="constrained")
    path_ax, velocity_ax = fig.subplots(1, 2)
    plot_path(trajectory, ax=path_ax, body=body)
    if vortices is not None:
        plot_vortices(trajectory, vortices, ax=path_ax)
        path_ax.set_title("paths of the contact point and the vortices")
        if len(streamlines):
            plot_streamlines(trajectory, vortices, streamlines, ax=path_ax)
    plot_velocities(trajectory, ax=velocity_ax)
    return fig
