"""Bodies of every shape in a run configuration, and their refusals."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from hydrosleigh import Sleigh
from hydrosleigh.flow import PotentialFlow
from hydrosleigh.io import ConfigError, load_config, load_config_text
from hydrosleigh.model import Body
from hydrosleigh.shapes import JoukowskiFoil, Outline, Polygon

TAIL = """
[fin]
contact = [0.3, 0.05]
angle = 0.1
[fluid]
rho = 1.0
kappa = {kappa}
[initial]
omega = 0.0
v1 = 0.2
"""

BODIES = {
    "polygon": 'shape = "polygon"\nvertices = [[1, 0], [0.2, 0.6], [-1, 0.3], [-0.8, -0.5]]',
    "fourier": 'shape = "fourier"\nmodes = [[1, 1.0, 0.0], [-1, 0.3, 0.0], [2, 0.0, 0.1]]',
    "joukowski": 'shape = "joukowski"\ncentre = [-0.1, 0.05]',
    "karman-trefftz": 'shape = "karman-trefftz"\ncentre = [-0.1, 0.05]\ntrailing_edge_angle = 0.2',
    "naca": 'shape = "naca"\ndigits = "2412"\nchord = 2.0',
}


def config_text(body: str, kappa="-0.5", mass="density = 1.0") -> str:
    return f"[body]\n{body}\n{mass}\n" + TAIL.format(kappa=kappa)


@pytest.mark.parametrize("name", BODIES)
def test_every_shape_builds_the_sleigh_of_its_body(name):
    config = load_config_text(config_text(BODIES[name]))
    body = config.body
    assert body.contact == (0.3, 0.05) and body.angle == 0.1
    assert config.flow is not None and config.flow.shape is body.shape
    want = Sleigh.from_body(Body.uniform(body.shape, 1.0, (0.3, 0.05), 0.1), rho=1.0,
                            kappa=-0.5, flow=config.flow)  # fmt: skip
    np.testing.assert_array_equal(config.sleigh.tensor, want.tensor)
    assert (config.sleigh.alpha, config.sleigh.beta) == (want.alpha, want.beta)


def test_measured_outline_is_read_relative_to_the_config_file(tmp_path):
    t = np.linspace(0, 2 * np.pi, 60, endpoint=False)
    rows = "\n".join(f"{2 * math.cos(a)!r},{math.sin(a)!r}" for a in t)
    (tmp_path / "shapes").mkdir()
    (tmp_path / "shapes" / "outline.csv").write_text("x,y\n" + rows + "\n")
    path = tmp_path / "run.toml"
    path.write_text(config_text('shape = "points"\nfile = "shapes/outline.csv"'))
    config = load_config(path)
    assert isinstance(config.body.shape, Outline)
    assert config.body.shape.area == pytest.approx(2 * math.pi, rel=1e-4)  # the ellipse sampled
    with pytest.raises(OSError):
        load_config_text(path.read_text())  # relative to the current folder: not there


def test_clockwise_polygon_is_reoriented_and_said_so():
    cw = 'shape = "polygon"\nvertices = [[1, 0], [-0.8, -0.5], [-1, 0.3], [0.2, 0.6]]'
    config = load_config_text(config_text(cw))
    assert config.body.shape.reoriented
    assert any("clockwise" in note for note in config.notes)
    assert "clockwise" in " ".join(config.to_dict()["notes"])


def test_kutta_circulation_from_the_initial_velocity():
    config = load_config_text(config_text(BODIES["naca"], kappa='"kutta"'))
    body = config.body
    xi = body.velocity_in_shape_frame((0.0, 0.2, 0.0))
    flow = PotentialFlow(body.shape, tol=1e-7)
    assert config.sleigh.kappa == pytest.approx(flow.kutta_circulation(xi), rel=1e-12)
    assert config.sleigh.kappa != 0.0
    # the velocity at the trailing edge is finite with it: the singular coefficient vanishes
    te = body.shape.trailing_edge
    out = te.point + 1e-4 * te.direction
    speed = abs(config.flow.velocity(out, xi, config.sleigh.kappa))
    assert speed < 10 * 0.2
    assert any("Kutta" in note for note in config.notes)


@pytest.mark.parametrize(
    ("body", "kappa", "match"),
    [
        ('shape = "ellipse"\nA = 2.0\nB = 1.0', '"kutta"', "sharp trailing edge"),
        ('shape = "polygon"\nvertices = [[0, 0], [1, 0], [2, 0]]', "1.0", "zero area"),
        ('shape = "polygon"\nvertices = [[0, 0], [1, 0]]', "1.0", "vertices"),
        ('shape = "polygon"\nvertices = [[0, 0], [1, 1], [1, 0], [0, 1]]', "1.0", "itself"),
        ('shape = "polygon"\nvertices = [[0, 0], [0, 0], [1, 0], [0, 1]]', "1.0", "vertices"),
        ('shape = "polygon"\nvertices = [[0, 0], [1, 0], [0, 1]]', '"fast"', "kutta"),
        ('shape = "circle"\nA = 1.0', "1.0", "unknown shape"),
        ('shape = "naca"', "1.0", "missing key \\[body\\] digits"),
        ('shape = "naca"\ndigits = "24x2"', "1.0", "digits"),
        ('shape = "fourier"\nmodes = [1, 2]', "1.0", "modes"),
        ('shape = "points"\nfile = "nowhere.csv"', "1.0", "nowhere.csv"),
        ('shape = "ellipse"\nA = 2.0\nB = 1.0\nvertices = [[0, 0]]', "1.0", "unknown key"),
        ("A = 2.0", "1.0", "missing key \\[body\\] shape"),
    ],
)
def test_bad_bodies_are_refused_by_name(body, kappa, match):
    with pytest.raises((ConfigError, OSError), match=match):
        load_config_text(config_text(body, kappa=kappa))


@given(
    bad=st.sampled_from(["nan", "inf", "-inf", "1e400", '"one"', "true", "[]"]),
    key=st.sampled_from(["vertices", "centre", "chord", "trailing_edge_angle"]),
)
def test_non_finite_or_ill_typed_shape_parameters_are_refused(bad, key):
    bodies = {
        "vertices": f'shape = "polygon"\nvertices = [[1, 0], [0, 1], [-1, {bad}]]',
        "centre": f'shape = "joukowski"\ncentre = [-0.1, {bad}]',
        "chord": f'shape = "naca"\ndigits = "0012"\nchord = {bad}',
        "trailing_edge_angle": (f'shape = "karman-trefftz"\ncentre = [-0.1, 0.0]\n'
                                f"trailing_edge_angle = {bad}"),
    }  # fmt: skip
    try:
        text = config_text(bodies[key])
    except ValueError:
        return
    with pytest.raises(ConfigError, match=key):
        load_config_text(text)


def test_bad_points_files_are_refused(tmp_path):
    for content, match in [
        ("x,y\n0,0\n1,0\n", "at least 3"),
        ("x,y\n0,0\n1,zero\n0,1\n", "row 2"),
        ("0,0\n1,0\n0,1\n0,1\n", "repeated|coincid"),
        ("0,0\n1,nan\n0,1\n", "finite"),
    ]:
        (tmp_path / "o.csv").write_text(content)
        (tmp_path / "r.toml").write_text(config_text('shape = "points"\nfile = "o.csv"'))
        with pytest.raises(ConfigError, match=match):
            load_config(tmp_path / "r.toml")
    (tmp_path / "o.csv").write_bytes(b"\xff\xfe0,0\n")
    with pytest.raises(ConfigError, match="UTF-8"):
        load_config(tmp_path / "r.toml")


def test_mass_and_inertia_of_a_non_uniform_body_of_any_shape():
    text = config_text(BODIES["polygon"],
                       mass="mass = 2.0\ninertia = 0.7\ncentre_of_mass = [0.1, 0.0]")  # fmt: skip
    body = load_config_text(text).body
    assert isinstance(body.shape, Polygon)
    assert (body.mass, body.inertia, body.centre_of_mass) == (2.0, 0.7, (0.1, 0.0))


def test_solver_resolution_is_a_body_setting():
    text = config_text(BODIES["joukowski"] + "\nnodes = 1024")
    config = load_config_text(text)
    assert isinstance(config.body.shape, JoukowskiFoil) and config.flow.nodes == 1024
    with pytest.raises(ConfigError, match="nodes"):
        load_config_text(config_text(BODIES["joukowski"] + "\nnodes = 3"))


def test_configs_that_differ_only_in_fin_or_fluid_share_one_solved_flow():
    first = load_config_text(config_text(BODIES["naca"]))
    other = load_config_text(config_text(BODIES["naca"]).replace("angle = 0.1", "angle = -0.4")
                             .replace("kappa = -0.5", "kappa = 0.7"))  # fmt: skip
    assert other.flow is first.flow and other.body.shape is first.body.shape
    assert other.sleigh.kappa == 0.7 and other.body.angle == -0.4
    thinner = load_config_text(config_text(BODIES["naca"].replace("2412", "2410")))
    assert thinner.flow is not first.flow
