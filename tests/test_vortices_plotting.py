"""The trajectory figure with vortices: their paths, coloured and sized by strength."""

from __future__ import annotations

import numpy as np
import pytest

from hydrosleigh import Sleigh, simulate
from hydrosleigh.dynamics import PointVortices
from hydrosleigh.model import Body
from hydrosleigh.plotting import plot_vortices, trajectory_figure
from hydrosleigh.shapes import Ellipse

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
