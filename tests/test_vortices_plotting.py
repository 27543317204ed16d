"""The trajectory figure with vortices: their paths, coloured and sized by strength."""

from __future__ import annotations

import numpy as np
import pytest

from hydrosleigh import Sleigh, simulate
from hydrosleigh.dynamics import PointVortices
from hydrosleigh.model import Body
from hydrosleigh.plotting import plot_vortices, trajectory_figure
from hydrosleigh.shapes import Ellipse, JoukowskiFoil

BODY = Body.from_mass(Ellipse(1.5, 0.8), density=1.0, contact=(0.3, 0.1), angle=0.2)


@pytest.fixture(scope="module")
def run():
    v = PointVortices.around(BODY, [[3.0, 1.0], [-2.0, 2.5]], [1.3, -0.4])
    tr = simulate(Sleigh.from_body(BODY, kappa=0.7), (0.3, 0.8, 0.1, 0.2, -0.1), (0.0, 5.0),
                  system="constrained", vortices=v, t_eval=np.linspace(0.0, 5.0, 51))  # fmt: skip
    return tr, v


def test_the_figure_draws_each_vortex_path_in_the_colour_of_its_strength(run):
    tr, v = run
    fig = trajectory_figure(tr, BODY, v)
    ax = fig.axes[0]
    lines = [a for a in ax.lines if a.get_gid() == "vortex"]
    assert len(lines) == 3 * v.count
    paths = lines[::3]
    np.testing.assert_array_equal(paths[0].get_xdata(), tr.extra["vortex_x"][0])
    red, blue = (np.array(p.get_color()[:3]) for p in paths)
    assert red[0] > red[2] and blue[2] > blue[0]  # counter-clockwise red, clockwise blue
    assert paths[0].get_linewidth() > paths[1].get_linewidth()  # |1.3| > |-0.4|
    assert "vortices" in ax.get_title()


def test_plot_vortices_refuses_what_it_cannot_draw(run):
    tr, v = run
    with pytest.raises(ValueError, match="2 paths"):
        plot_vortices(tr, PointVortices.around(BODY, [[3.0, 1.0]], [1.0]))
    plain = simulate(Sleigh.from_body(BODY), (0.3, 0.8, 0.1, 0.2, -0.1), (0.0, 1.0),
                     system="constrained")  # fmt: skip
    with pytest.raises(ValueError, match="no vortices"):
        plot_vortices(plain, v)


def test_the_animation_draws_each_vortex_and_its_path(run, tmp_path):
    from matplotlib.animation import PillowWriter

    from hydrosleigh.plotting.animation import trajectory_animation

    tr, v = run
    anim = trajectory_animation(tr, BODY.outline(), frames=4, vortices=v)
    ax = anim._fig.axes[0]
    anim._func(3)
    points = [a for a in ax.lines if a.get_gid() == "vortex"]
    trails = [a for a in ax.lines if a.get_gid() == "vortex-path"]
    assert len(points) == len(trails) == v.count
    for k, point in enumerate(points):  # the last frame: each vortex where the run ends
        np.testing.assert_allclose(point.get_xdata(), tr.extra["vortex_x"][k, -1:], atol=1e-12)
        np.testing.assert_allclose(point.get_ydata(), tr.extra["vortex_y"][k, -1:], atol=1e-12)
        assert trails[k].get_xdata().size > 10
    red, blue = (np.array(p.get_color()[:3]) for p in points)
    assert red[0] > red[2] and blue[2] > blue[0]  # counter-clockwise red, clockwise blue
    assert points[0].get_markersize() > points[1].get_markersize()
    x0, x1 = ax.get_xlim()
    assert x0 < tr.extra["vortex_x"].min() and x1 > tr.extra["vortex_x"].max()
    anim.save(tmp_path / "a.gif", writer=PillowWriter(fps=4))
    with pytest.raises(ValueError, match="2 paths"):
        trajectory_animation(tr, None, 2, PointVortices.around(BODY, [[3.0, 1.0]], [1.0]))


@pytest.mark.parametrize("shape", [Ellipse(1.5, 0.8), JoukowskiFoil(complex(-0.1, 0.05))])
def test_the_boundary_is_a_streamline_of_the_relative_flow(shape):
    body = Body.from_mass(shape, density=1.0, contact=(0.3, 0.1), angle=0.2)
    v = PointVortices.around(body, [[3.0, 1.0], [-2.0, 2.5]], [1.3, -0.8])
    zv = v.circle_plane((0.0, 0.0, 0.0))
    circle = np.exp(1j * np.linspace(0.0, 2.0 * np.pi, 400))
    on = v.stream_function(circle, (0.3, 0.8, 0.2), 0.7, zv)
    off = v.stream_function(1.5 * circle, (0.3, 0.8, 0.2), 0.7, zv)
    assert np.ptp(on) < 1e-12 and np.ptp(off) > 0.1


def test_the_figure_draws_streamlines_at_the_chosen_times(run):
    tr, v = run
    fig = trajectory_figure(tr, BODY, v, streamlines=[0.0, 2.5, 5.0])
    sets = [c for c in fig.axes[0].collections if c.get_gid() == "streamlines"]
    assert len(sets) == 3 and all(len(c.get_paths()) > 0 for c in sets)
    assert not [c for c in trajectory_figure(tr, BODY, v).axes[0].collections
                if c.get_gid() == "streamlines"]  # fmt: skip


def test_a_shedding_run_animates_from_the_segments_dense_output(tmp_path):
    """The merged run's dense output is each segment's (at a release, the state after it)
    and the animation draws a shed vortex from its release on."""
    import math

    from matplotlib.animation import PillowWriter

    from hydrosleigh import State
    from hydrosleigh.dynamics.shedding import shed
    from hydrosleigh.plotting.animation import trajectory_animation

    foil = Body.from_mass(JoukowskiFoil(complex(-0.1, 0.05)), density=1.0, angle=math.pi)
    start = PointVortices.around(foil, [[-3.0, 1.5]], [0.4])
    run = shed(Sleigh.from_body(foil, kappa=0.3), State(0.2, 1.0), (0.0, 0.5), start, 0.2,
               system="constrained", samples=5)  # fmt: skip
    tr = run.trajectory()
    rows = np.array([tr.omega, tr.v1, tr.theta, tr.x, tr.y])
    np.testing.assert_allclose(tr.evaluate(tr.t), rows, rtol=0, atol=1e-12)
    after = run.segments[1].evaluate([0.2])[:, 0]  # the first release: the state after it
    np.testing.assert_allclose(tr.evaluate(0.2), after, rtol=0, atol=1e-14)
    assert np.abs(after - run.segments[0].evaluate([0.2])[:, 0]).max() > 1e-6
    anim = trajectory_animation(tr, foil.outline(), frames=6, vortices=run.vortices)
    points = [a for a in anim._fig.axes[0].lines if a.get_gid() == "vortex"]
    counts = []
    for k in range(6):  # t = 0, 0.1, ..., 0.5; releases at 0.2, 0.4
        anim._func(k)
        counts.append(sum(bool(np.all(np.isfinite(p.get_xdata()))) for p in points))
    assert counts == [1, 1, 2, 2, 3, 3]
    anim.save(tmp_path / "s.gif", writer=PillowWriter(fps=4))
