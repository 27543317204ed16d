"""Shedding from a sharp trailing edge: the Kutta condition after each release, the total
circulation and (without the fin) the impulses conserved, bodies without an edge refused."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hydrosleigh import Sleigh, State
from hydrosleigh.dynamics import PointVortices
from hydrosleigh.dynamics.shedding import edge_preimage, shed
from hydrosleigh.model import Body
from hydrosleigh.shapes import Ellipse, JoukowskiFoil

FOIL = Body.from_mass(JoukowskiFoil(complex(-0.1, 0.05)), density=1.0, angle=math.pi)
TIGHT = {"rtol": 1e-12, "atol": 1e-14}


@pytest.fixture(scope="module")
def sleigh():
    return Sleigh.from_body(FOIL, kappa=0.3)


def test_the_edge_is_where_the_map_is_singular():
    v = PointVortices.around(FOIL, np.empty((0, 2)), [])
    sigma = edge_preimage(v)
    assert abs(abs(sigma) - 1.0) < 1e-15
    edge = FOIL.to_fin_frame(FOIL.shape.trailing_edge.point)
    assert abs(v.boundary(sigma) - edge) < 1e-6 and abs(v.boundary.derivative(sigma)) < 1e-9


@pytest.mark.parametrize("system", ["constrained", "chaplygin-lamb"])
def test_kutta_condition_and_circulation(sleigh, system):
    start = State(0.2, 1.0, 0.0, 0.0, 0.0, v2=0.0 if system == "constrained" else 0.1)
    free = PointVortices.around(FOIL, [[-3.0, 1.5]], [0.4])
    run = shed(sleigh, start, (0.0, 1.2), free, 0.2, system=system, **TIGHT)
    assert run.strengths.size == 5 and len(run.segments) == 6
    assert np.all(run.kutta_residual < 1e-10)
    assert np.abs(run.strengths).min() > 1e-3  # the condition needs the releases
    total = run.kappa + np.cumsum(run.strengths) + 0.4
    np.testing.assert_allclose(total, 0.3 + 0.4, rtol=0, atol=1e-14)
    assert [s.extra["vortex_x"].shape[0] for s in run.segments] == [1, 2, 3, 4, 5, 6]
    np.testing.assert_array_equal(run.vortices.strengths, np.r_[0.4, run.strengths])
    if system == "constrained":
        assert max(np.abs(s.v2).max() for s in run.segments) < 1e-12
    else:  # the total impulse is the same just before and just after each release
        for name in ("impulse_x", "impulse_y", "angular_impulse"):
            jumps = [b.extra[name][0] - a.extra[name][-1]
                     for a, b in zip(run.segments, run.segments[1:], strict=False)]  # fmt: skip
            assert np.abs(jumps).max() < 1e-10 * abs(run.segments[0].extra[name][0]), name


def test_a_body_without_a_sharp_edge_is_refused():
    body = Body.from_mass(Ellipse(1.5, 0.8), density=1.0)
    v = PointVortices.around(body, np.empty((0, 2)), [])
    with pytest.raises(ValueError, match="sharp trailing edge"):
        shed(Sleigh.from_body(body), State(0.0, 1.0), (0.0, 1.0), v, 0.2)
    with pytest.raises(ValueError, match="interval"):
        shed(Sleigh.from_body(FOIL), State(0.0, 1.0), (0.0, 1.0), v, 0.0)


def test_unknown_system_is_refused(sleigh):
    v = PointVortices.around(FOIL, np.empty((0, 2)), [])
    with pytest.raises(ValueError, match="system must be"):
        shed(sleigh, State(0.0, 1.0), (0.0, 1.0), v, 0.2, system="reduced")


def test_the_trajectory_figure_draws_the_shed_vortices_from_their_release(tmp_path, monkeypatch):
    """``simulate`` with ``[shedding]``: trajectory.png draws every vortex, the free one from
    the start and each shed one from its release (its path the rows of vortices.csv)."""
    import importlib

    from typer.testing import CliRunner

    cli = importlib.import_module("hydrosleigh.cli.app")  # the module, not the Typer app

    config = tmp_path / "shed.toml"
    config.write_text('[body]\nshape = "joukowski"\ncentre = [-0.1, 0.05]\ndensity = 1.0\n'
                      "[fin]\ncontact = [0.0, 0.0]\nangle = 3.141592653589793\n"
                      "[fluid]\nrho = 1.0\nkappa = 0.3\n"
                      "[initial]\nomega = 0.2\nv1 = 1.0\n"
                      "[run]\nt_final = 0.6\nsamples = 13\nrtol = 1e-10\n"
                      "[shedding]\ninterval = 0.2\n"
                      "[[vortex]]\nposition = [-3.0, 1.5]\nstrength = 0.4\n")  # fmt: skip
    figures = []
    monkeypatch.setattr(cli, "write_png", lambda path, fig: figures.append(fig))
    result = CliRunner().invoke(cli.app, ["simulate", str(config), "--out", str(tmp_path / "o")])
    assert result.exit_code == 0, result.output
    lines = [a for a in figures[0].axes[0].lines if a.get_gid() == "vortex"]
    assert len(lines) == 3 * 3  # the free vortex and two shed: path, start, end each
    rows = np.loadtxt(tmp_path / "o" / "vortices.csv", delimiter=",", skiprows=1)
    for k, (path, born) in enumerate(zip(lines[::3], lines[1::3], strict=True)):
        mine = rows[rows[:, 1] == k]
        np.testing.assert_allclose(path.get_xdata(), mine[:, 2], rtol=0, atol=1e-12)
        np.testing.assert_allclose(path.get_ydata(), mine[:, 3], rtol=0, atol=1e-12)
        np.testing.assert_allclose([born.get_xdata()[0], born.get_ydata()[0]], mine[0, 2:],
                                   rtol=0, atol=1e-12)  # fmt: skip
    assert lines[3].get_linewidth() != lines[6].get_linewidth()  # sized by strength


def test_releases_are_at_multiples_of_the_interval(sleigh):
    """Ten intervals of 0.1 do not sum to 1.0: the releases are still 0.1, ..., 0.9 (none at
    the end of the run) and the run ends at 1.0; a backward ``t_span`` is refused."""
    v = PointVortices.around(FOIL, np.empty((0, 2)), [])
    run = shed(sleigh, State(0.2, 1.0), (0.0, 1.0), v, 0.1, rtol=1e-8, atol=1e-10)
    release = run.trajectory().events["release"]
    np.testing.assert_allclose(release, 0.1 * np.arange(1, 10), rtol=0, atol=1e-14)
    assert run.strengths.size == 9 and run.segments[-1].t[-1] == 1.0
    with pytest.raises(ValueError, match="t_span must run forward"):
        shed(sleigh, State(0.2, 1.0), (1.0, 0.0), v, 0.1)
