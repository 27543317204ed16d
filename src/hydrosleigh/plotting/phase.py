"""The reduced phase portrait (Figure 4 a) and the seven regions of the phase plane (Figure 4 b).

Both draw in the plane ``(omega, v1)`` from the library's results: the energy levels from the
energy-orthonormal frame of each level, the line of equilibria ``ell``, the equilibria and
their stability from :func:`~hydrosleigh.analysis.equilibria`, the regions from
:func:`~hydrosleigh.analysis.region_labels`. Artists carry a ``gid`` (``"ell"``,
``"level-h0"``, ``"equilibrium-stable"``, ``"region-IV"``, ...) so that what a figure shows can
be read back.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.axes import Axes
from matplotlib.colors import ListedColormap
from scipy.ndimage import distance_transform_edt

from hydrosleigh.analysis import LABELS, equilibria, region_labels
from hydrosleigh.analysis.level import LevelFrame
from hydrosleigh.dynamics.reduced import equilibrium_function, reduced_rhs
from hydrosleigh.model import Sleigh
from hydrosleigh.plotting._axes import axes_or_current

__all__ = ["REGION_COLOURS", "phase_levels", "phase_window", "plot_phase_portrait", "plot_regions"]

REGION_COLOURS = ("#fbe3a8", "#b9dcf2", "#d6ecc9", "#f6c6c0", "#dccdee", "#f9d5b4", "#c8e6e2")
"""Fill colours of regions I .. VII."""


def _critical_levels(sleigh: Sleigh) -> list[tuple[str, float]]:
    """The finite, positive critical energies ``h0, h1, h2`` by name, in increasing order."""
    named = [("h0", sleigh.h0), ("h1", sleigh.h1), ("h2", sleigh.h2)]
    return sorted(((n, h) for n, h in named if math.isfinite(h) and h > 0), key=lambda x: x[1])


def phase_levels(sleigh: Sleigh) -> list[tuple[str | None, float]]:
    """Energies drawn by :func:`plot_phase_portrait`: two below ``h0``, the critical levels,
    one between each pair of them and one above the highest (name ``None`` for the others)."""
    critical = _critical_levels(sleigh)
    if not critical:  # no finite critical energy (Z = L1 = 0, or alpha = 0)
        return [(None, h) for h in (0.25, 0.5, 1.0)]
    levels: list[tuple[str | None, float]] = []
    first = critical[0][1]
    if critical[0][0] == "h0":
        levels += [(None, 0.35 * first), (None, 0.7 * first)]
    for (name, h), nxt in zip(critical, [*critical[1:], None], strict=True):
        levels.append((name, h))
        upper = 1.6 * h if nxt is None else nxt[1]
        if upper > h * (1 + 1e-9):
            levels.append((None, 0.5 * (h + upper)))
    return levels


def phase_window(sleigh: Sleigh, margin: float = 1.15) -> tuple[float, float]:
    """Half-widths ``(omega_max, v1_max)`` of a box holding every level of :func:`phase_levels`."""
    top = max(h for _, h in phase_levels(sleigh))
    # extent of the ellipse H = top: omega^2 <= 2 top M / D, v1^2 <= 2 top J / D
    return (
        margin * math.sqrt(2.0 * top * sleigh.M / sleigh.D),
        margin * math.sqrt(2.0 * top * sleigh.J / sleigh.D),
    )


def _level_curve(sleigh: Sleigh, h: float, n: int = 721) -> tuple[np.ndarray, np.ndarray]:
    psi = np.linspace(-np.pi, np.pi, n)
    omega, v1 = LevelFrame(sleigh, h).point(np.cos(psi), np.sin(psi))
    return np.asarray(omega), np.asarray(v1)


def _line_of_equilibria(sleigh: Sleigh, window) -> tuple[np.ndarray, np.ndarray] | None:
    """The segment of ``ell`` inside the box ``|omega| <= wx, |v1| <= wy`` (None if none)."""
    n = np.array([sleigh.L1, sleigh.Z])
    if not n.any():
        return None
    p0 = -sleigh.rho_alpha * n / (n @ n)
    d = np.array([-n[1], n[0]]) / math.hypot(*n)
    lo, hi = -np.inf, np.inf
    for k, w in enumerate(window):
        if d[k] == 0.0:
            if abs(p0[k]) > w:
                return None
            continue
        a, b = sorted(((-w - p0[k]) / d[k], (w - p0[k]) / d[k]))
        lo, hi = max(lo, a), min(hi, b)
    if lo >= hi:
        return None
    t = np.array([lo, hi])
    return p0[0] + t * d[0], p0[1] + t * d[1]


def _arrows(ax: Axes, sleigh: Sleigh, omega: np.ndarray, v1: np.ndarray, colour) -> None:
    """One arrow of the flow's direction on each arc of a level cut by ``ell``."""
    s = equilibrium_function(omega, v1, sleigh.L1, sleigh.Z, sleigh.rho_alpha)
    for side in (1.0, -1.0):
        idx = np.flatnonzero(np.sign(s) == side)
        if idx.size < 3:
            continue
        i = idx[np.argmax(np.abs(s[idx]))]
        d = reduced_rhs(0.0, np.array([omega[i], v1[i]]), *sleigh.reduced_args)
        norm = math.hypot(*d)
        if norm == 0.0:
            continue
        span = 0.04 * max(np.ptp(omega), np.ptp(v1))
        tip = (omega[i] + span * d[0] / norm, v1[i] + span * d[1] / norm)
        ax.annotate(
            "", xy=tip, xytext=(omega[i], v1[i]), gid="direction",
            arrowprops={"arrowstyle": "-|>", "color": colour, "lw": 1.0, "shrinkA": 0,
                        "shrinkB": 0},
        )  # fmt: skip


def _draw_critical_levels(ax: Axes, sleigh: Sleigh, labels: bool) -> None:
    for name, h in _critical_levels(sleigh):
        omega, v1 = _level_curve(sleigh, h)
        ax.plot(omega, v1, color="k", lw=1.4, ls="--" if name != "h0" else "-", gid=f"level-{name}")
        if labels:
            top = int(np.argmax(v1))
            ax.annotate(
                f"$h_{name[1]}$", (omega[top], v1[top]), xytext=(3, 3),
                textcoords="offset points", fontsize=9, gid=f"label-{name}",
            )  # fmt: skip


def plot_phase_portrait(sleigh: Sleigh, ax: Axes | None = None) -> Axes:
    """The reduced phase portrait (Figure 4 a): energy levels, ``ell`` and the equilibria.

    The levels are those of :func:`phase_levels`; ``h0, h1, h2`` are drawn in black (``h0``
    solid, the others dashed) and labelled. On every level above ``h0`` the stable
    equilibrium is a filled dot and the unstable one an empty dot; the double equilibrium of
    ``h0`` is half filled. An arrow on each arc shows the direction of the flow.

    Parameters
    ----------
    sleigh
        The model.
    ax
        Axes to draw on; the current axes if ``None``.

    Returns
    -------
    Axes
    """
    ax = axes_or_current(ax)
    window = phase_window(sleigh)
    for name, h in phase_levels(sleigh):
        omega, v1 = _level_curve(sleigh, h)
        if name is None:
            ax.plot(omega, v1, color="C0", lw=1.0, gid="level")
        _arrows(ax, sleigh, omega, v1, "C0" if name is None else "k")
    _draw_critical_levels(ax, sleigh, labels=True)
    line = _line_of_equilibria(sleigh, window)
    if line is not None:
        ax.plot(*line, color="C3", lw=1.3, gid="ell", label=r"$\ell$")
    for _, h in phase_levels(sleigh):
        for eq in equilibria(sleigh, h) if h > 0 else ():
            style = {
                True: {"gid": "equilibrium-stable", "markerfacecolor": "C3"},
                False: {"gid": "equilibrium-unstable", "markerfacecolor": "white"},
                None: {"gid": "equilibrium-double", "markerfacecolor": "C3", "fillstyle": "left",
                       "markerfacecoloralt": "white"},
            }[eq.stable]  # fmt: skip
            ax.plot(eq.omega, eq.v1, "o", markersize=6, markeredgecolor="C3", zorder=5, **style)
    _finish(ax, window, "reduced phase portrait")
    return ax


def plot_regions(sleigh: Sleigh, ax: Axes | None = None, resolution: int = 400) -> Axes:
    """The seven regions of the reduced phase plane (Figure 4 b), shaded and labelled.

    Each region present is filled with its colour of :data:`REGION_COLOURS` and labelled
    ``I`` .. ``VII`` (text artists with ``gid="region-<label>"``) at its point farthest from the
    other regions; the separatrices ``h0, h1, h2`` and ``ell`` are drawn on top.

    Parameters
    ----------
    sleigh
        The model.
    ax
        Axes to draw on; the current axes if ``None``.
    resolution
        Grid points along each axis.

    Returns
    -------
    Axes
    """
    ax = axes_or_current(ax)
    wx, wy = phase_window(sleigh)
    omega, v1 = np.meshgrid(np.linspace(-wx, wx, resolution), np.linspace(-wy, wy, resolution))
    labels = region_labels(sleigh, omega, v1)
    cmap = ListedColormap(["white", *REGION_COLOURS])
    ax.pcolormesh(omega, v1, labels, cmap=cmap, vmin=-0.5, vmax=7.5, shading="nearest",
                  gid="regions", rasterized=True)  # fmt: skip
    label_regions(ax, omega, v1, labels)
    _draw_critical_levels(ax, sleigh, labels=False)
    line = _line_of_equilibria(sleigh, (wx, wy))
    if line is not None:
        ax.plot(*line, color="C3", lw=1.3, gid="ell")
    _finish(ax, (wx, wy), "regions of the phase plane")
    return ax


def label_regions(ax: Axes, omega: np.ndarray, v1: np.ndarray, labels: np.ndarray) -> None:
    """Write ``I`` .. ``VII`` (``gid="region-<label>"``) at the point of each region of the
    grid ``labels`` (codes of :func:`~hydrosleigh.analysis.region_labels`) farthest from the
    other regions."""
    for n, (i, j) in region_centres(labels).items():
        ax.text(omega[i, j], v1[i, j], LABELS[n - 1], ha="center", va="center", fontsize=10,
                fontweight="bold", gid=f"region-{LABELS[n - 1]}")  # fmt: skip


def region_centres(labels: np.ndarray) -> dict[int, tuple[int, int]]:
    """The grid index ``(i, j)`` of each region of ``labels`` (codes 1 .. 7 of
    :func:`~hydrosleigh.analysis.region_labels`) farthest from the other regions."""
    centres = {}
    for n in np.unique(labels[labels > 0]):
        inside = np.pad(labels == n, 1)  # the box's edge counts as the region's edge
        depth = distance_transform_edt(inside)[1:-1, 1:-1]
        i, j = np.unravel_index(np.argmax(depth), depth.shape)
        centres[int(n)] = (int(i), int(j))
    return centres


def _finish(ax: Axes, window, title: str) -> None:
    ax.set_xlim(-window[0], window[0])
    ax.set_ylim(-window[1], window[1])
    ax.axhline(0.0, color="0.6", lw=0.6, zorder=0)
    ax.axvline(0.0, color="0.6", lw=0.6, zorder=0)
    ax.set_xlabel(r"$\omega$")
    ax.set_ylabel(r"$v_1$")
    ax.set_title(title)
