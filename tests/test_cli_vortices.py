"""``hydrosleigh simulate`` with ``[[vortex]]`` entries, ``[fin] constraint = false`` and
``[shedding]``."""

from __future__ import annotations

import cmath
import json
import math
import tomllib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from hydrosleigh.cli import app

runner = CliRunner()

CONFIG = """\
[body]
shape = "ellipse"
A = 1.5
B = 0.8
density = 1.0

[fin]
contact = [0.3, 0.1]
angle = 0.2

[fluid]
rho = 1.0
kappa = 0.7

[initial]
omega = 0.3
v1 = 0.8

[run]
t_final = 10.0
samples = 51

[[vortex]]
position = [3.0, 1.0]
strength = 1.3

[[vortex]]
position = [-2.0, 2.5]
strength = -0.8
"""
FREE = CONFIG.replace("angle = 0.2\n", "angle = 0.2\nconstraint = false\n")


def simulate(tmp_path, text: str, name: str = "run"):
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    out = tmp_path / name
    return runner.invoke(app, ["simulate", str(path), "--out", str(out)]), out


@pytest.mark.parametrize("text, system", [(CONFIG, "constrained"), (FREE, "chaplygin-lamb")])
def test_simulate_writes_the_vortices_and_their_drifts(tmp_path, text, system):
    result, out = simulate(tmp_path, text)
    assert result.exit_code == 0, result.output
    lines = (out / "vortices.csv").read_text().splitlines()
    assert lines[0] == "t,index,x,y" and len(lines) == 1 + 2 * 51
    rows = np.loadtxt(out / "vortices.csv", delimiter=",", skiprows=1)
    np.testing.assert_array_equal(rows[:2, :2], [[0, 0], [0, 1]])
    np.testing.assert_allclose(rows[:2, 2:], [[3.0, 1.0], [-2.0, 2.5]], atol=1e-14)
    assert rows[-1, 0] == 10.0 and np.abs(rows[-2:, 2:] - rows[:2, 2:]).max() > 0.05
    summary = json.loads((out / "summary.json").read_text())
    assert summary["integrator"]["system"] == system
    table = summary["vortices"]
    assert table["count"] == 2 and 0 <= table["energy_max_relative_drift"] < 1e-10
    assert ("impulse_max_relative_drift" in table) == (system == "chaplygin-lamb")
    if system == "chaplygin-lamb":
        assert 0 <= table["impulse_max_relative_drift"] < 1e-10
    assert summary["parameters"]["vortices"][1] == {"position": [-2.0, 2.5], "strength": -0.8}
    assert "vortices: energy_max_relative_drift" in result.stdout


ON = cmath.exp(-0.2j) * (1.5 - 0.3 - 0.1j)  # the tip of the ellipse, space frame at t = 0
BAD = [
    (CONFIG.replace("position = [-2.0, 2.5]", "position = [0.5, 0.1]"),
     "[[vortex]] 1 at [0.5, 0.1] is inside the body"),
    (CONFIG.replace("position = [-2.0, 2.5]", f"position = [{ON.real!r}, {ON.imag!r}]"),
     "[[vortex]] 1 at"),
    (CONFIG.replace("position = [-2.0, 2.5]", "position = [3.0, 1.0]"),
     "[[vortex]] 0 and 1 are within"),
    (CONFIG.replace("strength = -0.8", "strength = nan"), "[[vortex]] 1 strength must be finite"),
    (CONFIG.replace("strength = -0.8", "strength = inf"), "[[vortex]] 1 strength must be finite"),
    (CONFIG.replace("strength = -0.8", 'strength = "big"'), "[[vortex]] 1 strength must be a real"),
    (CONFIG.replace("strength = -0.8", ""), "missing key [[vortex]] 1 strength"),
    (CONFIG.replace("strength = -0.8", "strength = 1\nspin = 2"), "unknown key [[vortex]] 1 spin"),
    (CONFIG.replace("position = [-2.0, 2.5]", "position = [1.0]"), "[[vortex]] 1 position"),
    ("vortex = 3\n" + CONFIG, "invalid TOML"),
    ("vortex = [1, 2]\n" + CONFIG.split("[[vortex]]")[0], "[[vortex]] must be an array of tables"),
    (CONFIG.replace("angle = 0.2\n", "angle = 0.2\nconstraint = 0\n"),
     "[fin] constraint must be true or false"),
    ("[sleigh]\nJ = 2.5\nM = 1.2\nL1 = 0.4\nL2 = 0.2\nZ = -0.6\nN = 3.0\nrho = 1.0\nalpha = -0.9\n"
     "[initial]\nomega = 0.0\nv1 = 0.8\n[[vortex]]\nposition = [3.0, 1.0]\nstrength = 1.0\n",
     "[[vortex]] goes with [body]"),
    (CONFIG + "\n[actuation]\nrotor_inertia = 0.2\nmass = 0.3\nmass_stroke = [0.1, 0.0]\n",
     "[actuation] mass does not go with [[vortex]]"),
]  # fmt: skip
SWIM = (
    'actuation = {rotor_inertia = 0.2, law = "sine", amplitude = 1.0, frequency = 0.5, '
    "thrust = 0.05}\ndrag = {c_omega = 0.3, c_v = 0.8, c_rotor = 0.05}\n" + CONFIG
)


@pytest.mark.parametrize(
    "text, system",
    [
        (SWIM, "constrained"),
        (SWIM.replace("angle = 0.2\n", "angle = 0.2\nconstraint = false\n"), "chaplygin-lamb"),
    ],
)
def test_simulate_swims_among_the_vortices(tmp_path, text, system):
    """[actuation] and [drag] with [[vortex]] entries: vortices.csv, the rotor's columns and
    the energy balance; the energy changes, so the vortices table has no drift."""
    result, out = simulate(tmp_path, text)
    assert result.exit_code == 0, result.output
    rows = np.loadtxt(out / "vortices.csv", delimiter=",", skiprows=1)
    assert rows.shape == (2 * 51, 4) and np.abs(rows[-2:, 2:] - rows[:2, 2:]).max() > 0.05
    header = (out / "trajectory.csv").read_text().splitlines()[0].split(",")
    assert {"rotor_rate", "actuator_work", "energy_residual"} <= set(header)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["integrator"]["system"] == system
    assert summary["energy_balance"]["max_relative_residual"] < 1e-10
    assert summary["energy_balance"]["dissipated_energy"] > 0.1
    assert sorted(summary["vortices"]) == ["count", "energy_initial"]
    assert summary["parameters"]["actuation"]["amplitude"] == 1.0


SHEDDING = """\
[body]
shape = "joukowski"
centre = [-0.1, 0.05]
density = 1.0

[fin]
contact = [0.0, 0.0]
angle = 3.141592653589793

[fluid]
rho = 1.0
kappa = 0.3

[initial]
omega = 0.2
v1 = 1.0

[run]
t_final = 0.6
samples = 13
rtol = 1e-10
atol = 1e-12

[shedding]
interval = 0.2

[[vortex]]
position = [-3.0, 1.5]
strength = 0.4
"""


SHED_BAD = [
    (CONFIG + "\n[shedding]\ninterval = 0.2\n",
     "[shedding] interval needs a body with a sharp trailing edge"),
    (SHEDDING.replace("interval = 0.2", "interval = 0.0"), "[shedding] interval must be > 0"),
    (SHEDDING.replace("interval = 0.2", "interval = 0.2\noffset = -1"),
     "[shedding] offset must be > 0"),
    (SHEDDING.replace("interval = 0.2", "period = 0.2"), "unknown key [shedding] period"),
    (SHEDDING.replace("interval = 0.2", ""), "missing key [shedding] interval"),
    (SHEDDING + "\n[drag]\nc_v = 0.1\n", "[shedding] does not go with [drag]"),
    ("[sleigh]\nJ = 2.5\nM = 1.2\nL1 = 0.4\nL2 = 0.2\nZ = -0.6\nN = 3.0\nrho = 1.0\nalpha = -0.9\n"
     "[initial]\nomega = 0.0\nv1 = 0.8\n[shedding]\ninterval = 0.2\n",
     "[shedding] goes with [body]"),
]  # fmt: skip


@pytest.mark.parametrize("text, needle", BAD + SHED_BAD)
def test_bad_vortices_are_one_line_exit_2_and_nothing_written(tmp_path, text, needle):
    result, out = simulate(tmp_path, text)
    assert result.exit_code == 2, result.output
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and needle in lines[0], lines
    assert not out.exists()


def test_the_system_is_the_configuration_s(tmp_path):
    path = tmp_path / "free.toml"
    path.write_text(FREE)
    result = runner.invoke(app, ["simulate", str(path), "--out", str(tmp_path / "o"),
                                 "--system", "constrained"])  # fmt: skip
    assert result.exit_code == 2 and "runs the chaplygin-lamb system" in result.stderr
    assert not (tmp_path / "o").exists()


def test_animate_draws_the_vortices(tmp_path):
    """``animate`` on a config with [[vortex]] entries: a GIF whose last frame has the
    vortices' colours (counter-clockwise red, clockwise blue) where the body's run alone has
    none of the clockwise blue."""
    from PIL import Image

    from hydrosleigh.plotting import vortex_style

    path = tmp_path / "c.toml"
    path.write_text(CONFIG.replace("t_final = 10.0", "t_final = 2.0"))
    result = runner.invoke(app, ["animate", str(path), "--out", str(tmp_path / "a.gif"),
                                 "--frames", "3"])  # fmt: skip
    assert result.exit_code == 0, result.output
    with Image.open(tmp_path / "a.gif") as gif:
        assert gif.n_frames == 3
        gif.seek(2)
        pixels = np.asarray(gif.convert("RGB"), dtype=float).reshape(-1, 3)
    for colour in vortex_style([1.3, -0.8])[0]:
        near = np.abs(pixels - 255 * np.asarray(colour[:3])).max(axis=1) < 12
        assert np.count_nonzero(near) > 5


def test_simulate_draws_streamlines_on_request(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text(CONFIG.replace("t_final = 10.0", "t_final = 2.0"))
    plain = runner.invoke(app, ["simulate", str(path), "--out", str(tmp_path / "a")])
    lines = runner.invoke(app, ["simulate", str(path), "--out", str(tmp_path / "b"),
                                "--streamlines", "2"])  # fmt: skip
    assert plain.exit_code == 0 and lines.exit_code == 0, lines.output
    from PIL import Image

    def pixels(folder):
        with Image.open(tmp_path / folder / "trajectory.png") as png:
            return np.asarray(png.convert("RGB"), dtype=int)

    assert pixels("a").shape != pixels("b").shape or np.any(pixels("a") != pixels("b"))
    no_vortex = CONFIG.split("[[vortex]]")[0]
    path.write_text(no_vortex)
    refused = runner.invoke(app, ["simulate", str(path), "--out", str(tmp_path / "c"),
                                  "--streamlines", "2"])  # fmt: skip
    assert refused.exit_code == 2 and "--streamlines needs [[vortex]]" in refused.stderr
    assert not (tmp_path / "c").exists()


@pytest.mark.parametrize("free", [False, True])
def test_simulate_sheds_vortices_from_the_trailing_edge(tmp_path, free):
    """Two releases (t = 0.2, 0.4) in [0, 0.6]: vortices.csv has each shed vortex from its
    release on (no NaN rows), its last rows are the API's final vortices, the total
    circulation is conserved and the Kutta condition holds after each release."""
    from hydrosleigh.io import load_config_text

    text = SHEDDING.replace("angle = 3.1", "constraint = false\nangle = 3.1") if free else SHEDDING
    result, out = simulate(tmp_path, text)
    assert result.exit_code == 0, result.output
    assert (out / "vortices.csv").read_text().splitlines()[0] == "t,index,x,y"
    rows = np.loadtxt(out / "vortices.csv", delimiter=",", skiprows=1)
    assert np.all(np.isfinite(rows)) and len(rows) == 13 + 9 + 5
    for index, release in enumerate([0.0, 0.2, 0.4]):
        mine = rows[rows[:, 1] == index]
        np.testing.assert_allclose(mine[[0, -1], 0], [release, 0.6], atol=1e-12)
        assert np.all(np.diff(mine[:, 0]) > 0)
    t = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1)[:, 0]
    assert t.size == 13 and np.all(np.diff(t) > 0)
    run = load_config_text(text).shed()
    last = run.segments[-1].extra
    end = np.c_[last["vortex_x"][:, -1], last["vortex_y"][:, -1]]
    np.testing.assert_allclose(rows[-3:, 2:], end, rtol=0, atol=1e-12)
    born = rows[rows[:, 1] == 2][0, 2:]  # at the edge: the position of its release
    np.testing.assert_allclose(born, run.vortices.positions[2], rtol=0, atol=1e-12)
    table = json.loads((out / "summary.json").read_text())["vortices"]
    assert table["count"] == 3 and table["shed"] == 2
    assert 0 <= table["energy_max_relative_drift"] < 1e-8
    assert ("impulse_max_relative_drift" in table) == free
    if free:
        assert 0 <= table["impulse_max_relative_drift"] < 1e-8
    assert abs(table["circulation_total"] - 0.7) < 1e-14 and table["circulation_max_drift"] < 1e-14
    assert table["kutta_residual_max"] < 1e-10
    total = run.kappa[-1] + run.vortices.strengths.sum()
    np.testing.assert_allclose(table["circulation_total"], total, rtol=0, atol=1e-15)


@settings(max_examples=30, deadline=None)
@given(
    st.one_of(
        st.floats(max_value=0.0),
        st.sampled_from([math.inf, math.nan]),
        st.text(max_size=5),
        st.booleans(),
        st.lists(st.floats(), max_size=2),
    )
)
def test_hostile_intervals_are_refused_by_name(value):
    from hydrosleigh.io import ConfigError, load_config_document

    doc = tomllib.loads(SHEDDING)
    doc["shedding"]["interval"] = value
    with pytest.raises(ConfigError, match=r"^\[shedding\] interval "):
        load_config_document(doc)


def test_animate_draws_each_shed_vortex_from_its_release(tmp_path, monkeypatch):
    """Five frames over [0, 0.6] with releases at 0.2 and 0.4: each frame draws the vortices
    that exist by then (1, 1, 2, 3, 3), each where vortices.csv has it."""
    from PIL import Image

    from hydrosleigh.plotting import animation

    made = []
    draw = animation.trajectory_animation
    monkeypatch.setattr(animation, "trajectory_animation",
                        lambda *a, **k: made.append(draw(*a, **k)) or made[-1])  # fmt: skip
    result, out = simulate(tmp_path, SHEDDING)
    assert result.exit_code == 0, result.output
    rows = np.loadtxt(out / "vortices.csv", delimiter=",", skiprows=1)
    path = tmp_path / "run.toml"
    result = runner.invoke(app, ["animate", str(path), "--out", str(tmp_path / "a.gif"),
                                 "--frames", "5"])  # fmt: skip
    assert result.exit_code == 0, result.output
    with Image.open(tmp_path / "a.gif") as gif:
        assert gif.n_frames == 5
    (anim,) = made
    points = [a for a in anim._fig.axes[0].lines if a.get_gid() == "vortex"]
    assert len(points) == 3
    counts = []
    for k, t in enumerate(np.linspace(0.0, 0.6, 5)):
        anim._func(k)
        drawn = [p for p in points if np.all(np.isfinite(p.get_xdata()))]
        counts.append(len(drawn))
        now = rows[np.abs(rows[:, 0] - t) < 1e-9]  # 0, 0.15, 0.3, ... are samples
        assert len(drawn) == len(now)
        for point, (_, _, x, y) in zip(drawn, now, strict=True):
            np.testing.assert_allclose([point.get_xdata()[0], point.get_ydata()[0]], [x, y],
                                       rtol=0, atol=1e-9)  # fmt: skip
    assert counts == [1, 1, 2, 3, 3]


def test_streamlines_with_shedding_count_the_vortices_released_by_then(tmp_path, monkeypatch):
    """--streamlines 3 on [0, 0.6] (releases at 0.2, 0.4): at t = 0, 0.3, 0.6 the flow has
    the vortices of vortices.csv at that time (1, 2, 3), the body's circulation with them
    is the run's total, and the boundary is a streamline."""
    from hydrosleigh.plotting import trajectory as figures

    seen = []
    flow_at = figures._flow_at
    monkeypatch.setattr(figures, "_flow_at", lambda tr, v, born, k: seen.append(
        (float(tr.t[k]), *flow_at(tr, v, born, k))) or seen[-1][1:])  # fmt: skip
    path = tmp_path / "s.toml"
    path.write_text(SHEDDING)
    result = runner.invoke(app, ["simulate", str(path), "--out", str(tmp_path / "s"),
                                 "--streamlines", "3"])  # fmt: skip
    assert result.exit_code == 0, result.output
    rows = np.loadtxt(tmp_path / "s" / "vortices.csv", delimiter=",", skiprows=1)
    total = json.loads((tmp_path / "s" / "summary.json").read_text())["vortices"][
        "circulation_total"]  # fmt: skip
    assert [t for t, *_ in seen] == pytest.approx([0.0, 0.3, 0.6], abs=1e-12)
    circle = np.exp(1j * np.linspace(0.0, 2.0 * np.pi, 400))
    for (t, present, xi, kappa, zeta), count in zip(seen, [1, 2, 3], strict=True):
        now = rows[np.abs(rows[:, 0] - t) < 1e-9]
        assert present.count == len(now) == count
        np.testing.assert_allclose(present.positions, now[:, 2:], rtol=0, atol=1e-12)
        assert abs(kappa + present.strengths.sum() - total) < 1e-12
        on = present.stream_function(circle, xi, kappa, zeta)
        off = present.stream_function(1.5 * circle, xi, kappa, zeta)
        assert np.ptp(on) < 1e-12 and np.ptp(off) > 0.1
    assert seen[-1][3] != seen[0][3]  # the body's circulation changed with the releases
