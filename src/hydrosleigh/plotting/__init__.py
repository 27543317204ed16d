"""Figures (matplotlib only). Every function takes ``ax=None`` and returns the Axes."""

from hydrosleigh.plotting.trajectory import (
    outline_indices,
    plot_path,
    plot_streamlines,
    plot_velocities,
    plot_vortices,
    trajectory_figure,
    vortex_style,
)

__all__ = [
    "outline_indices",
    "plot_path",
    "plot_streamlines",
    "plot_velocities",
    "plot_vortices",
    "trajectory_figure",
    "vortex_style",
]
