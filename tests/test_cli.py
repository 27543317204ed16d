"""The ``hydrosleigh`` command line: outputs, the issue's acceptance run and every refusal."""

from __future__ import annotations

import importlib
import json
import math
import subprocess
import sys
import types
from pathlib import Path

import numpy as np
import pytest
from test_config import BAD_CASES, bad_text
from typer.testing import CliRunner

import hydrosleigh
from hydrosleigh.cli import app
from hydrosleigh.integrate import COLUMNS
from hydrosleigh.io import EXAMPLE, load_config, load_config_text

runner = CliRunner()

SHORT = EXAMPLE.replace("t_final = 50.0", "t_final = 2.0").replace("samples = 2001", "samples = 21")


def run(*args: str):
    return runner.invoke(app, [str(a) for a in args])


def assert_refused(result, needle: str | None = None) -> str:
    """Exit 2 with exactly one line ``error: ...`` on stderr, nothing on stdout."""
    assert result.exit_code == 2, result.output
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error: ")
    assert "Traceback" not in result.output
    assert result.stdout == ""
    if needle is not None:
        assert needle in lines[0]
    return lines[0]


@pytest.fixture(scope="module")
def example_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "example"
    result = run("simulate", "--example", "--out", out)
    assert result.exit_code == 0, result.output
    return out, result


def test_help_lists_the_commands():
    result = run("--help")
    assert result.exit_code == 0
    for command in ("simulate", "analyze", "cite"):
        assert command in result.stdout


def test_example_writes_the_three_files(example_run):
    out, result = example_run
    assert sorted(p.name for p in out.iterdir()) == [
        "summary.json", "trajectory.csv", "trajectory.png",
    ]  # fmt: skip
    assert (out / "trajectory.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "max |H(t) - H(0)| / H(0)" in result.stdout


def test_csv_is_the_library_trajectory_to_the_last_bit(example_run):
    out, _ = example_run
    lines = (out / "trajectory.csv").read_text().splitlines()
    assert lines[0] == ",".join(COLUMNS) == "t,omega,v1,theta,x,y"
    data = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1)
    assert data.shape == (2001, 6)
    expected = load_config_text(EXAMPLE).simulate().columns()
    for j, name in enumerate(COLUMNS):
        np.testing.assert_array_equal(data[:, j], expected[name])


def test_acceptance_energy_drift_below_1e_11_over_0_50(example_run):
    """The issue: the [sleigh] example keeps max |H(t)-H(0)|/H(0) < 1e-11 over [0, 50]."""
    out, _ = example_run
    summary = json.loads((out / "summary.json").read_text())
    assert summary["integrator"]["t_span"] == [0.0, 50.0]
    assert summary["energy"]["max_relative_drift"] < 1e-11
    # recomputed from the CSV with H = (J w^2 + M v^2 - 2 L2 w v) / 2, written out here
    p = summary["parameters"]["sleigh"]
    t, w, v = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1, usecols=(0, 1, 2)).T
    assert (t[0], t[-1]) == (0.0, 50.0)
    h = 0.5 * (p["J"] * w**2 + p["M"] * v**2 - 2.0 * p["L2"] * w * v)
    drift = np.max(np.abs(h - h[0])) / h[0]
    assert drift < 1e-11
    assert drift == pytest.approx(summary["energy"]["max_relative_drift"], rel=1e-3, abs=1e-15)
    assert summary["energy"]["initial"] == pytest.approx(0.5 * 1.2 * 0.8**2, rel=1e-15)


def test_acceptance_agrees_with_an_independent_integration(example_run):
    """The issue: the example run agrees with an independent integration (Radau, a
    right-hand side written out here from (E:Working_Hydro_Sleigh_Equations))."""
    from scipy.integrate import solve_ivp

    out, _ = example_run
    J, M, L1, L2, Z, ra = 2.5, 1.2, 0.4, 0.2, -0.6, -0.9

    def rhs(t, y):
        w, v, th = y[0], y[1], y[2]
        s = (L1 * w + Z * v + ra) / (J * M - L2 * L2)
        return [s * (L2 * w - M * v), s * (J * w - L2 * v), w, v * np.cos(th), v * np.sin(th)]

    data = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1)
    ref = solve_ivp(rhs, (0.0, 50.0), [0.0, 0.8, 0.0, 0.0, 0.0], method="Radau",
                    t_eval=data[:, 0], rtol=1e-12, atol=1e-13)  # fmt: skip
    assert ref.success
    assert np.max(np.abs(data[:, 1:] - ref.y.T)) < 1e-8


def test_summary_contents(example_run):
    out, _ = example_run
    summary = json.loads((out / "summary.json").read_text())
    config = load_config_text(EXAMPLE)
    assert summary["parameters"] == json.loads(json.dumps(config.to_dict()))
    s = config.sleigh
    assert summary["derived"] == {"D": s.D, "E": s.E, "h0": s.h0, "h1": s.h1, "h2": s.h2}
    assert summary["integrator"]["system"] == "reduced"
    assert summary["integrator"]["method"] == "DOP853"
    assert summary["integrator"]["nfev"] > 0
    assert summary["versions"]["hydrosleigh"] == hydrosleigh.__version__
    assert set(summary["versions"]) >= {"python", "numpy", "scipy"}


def test_infinite_critical_energies_are_null(tmp_path):
    config = tmp_path / "z0.toml"
    config.write_text(SHORT.replace("Z = -0.6", "Z = 0.0"))
    result = run("simulate", config, "--out", tmp_path / "out")
    assert result.exit_code == 0, result.output
    derived = json.loads((tmp_path / "out" / "summary.json").read_text())["derived"]
    assert derived["h1"] is None
    assert derived["h2"] == pytest.approx(0.5 * 0.81 * 2.5 / 0.16)


def test_netcdf_option(tmp_path):
    xr = pytest.importorskip("xarray")
    config = tmp_path / "c.toml"
    config.write_text(SHORT)
    result = run("simulate", config, "--out", tmp_path / "out", "--netcdf")
    assert result.exit_code == 0, result.output
    data = np.loadtxt(tmp_path / "out" / "trajectory.csv", delimiter=",", skiprows=1)
    with xr.open_dataset(tmp_path / "out" / "trajectory.nc") as ds:
        np.testing.assert_array_equal(ds["t"].values, data[:, 0])
        np.testing.assert_array_equal(ds["x"].values, data[:, 4])


def test_system_option_runs_the_constrained_equations(tmp_path):
    config = tmp_path / "c.toml"
    config.write_text(SHORT.replace("N = 3.0", "N = 3.0\nbeta = 0.35\nkappa = 1.3"))
    result = run("simulate", config, "--out", tmp_path / "out", "--system", "constrained")
    assert result.exit_code == 0, result.output
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["integrator"]["system"] == "constrained"


def test_a_system_that_needs_more_parameters_is_refused(tmp_path):
    out = tmp_path / "out"
    result = run("simulate", "--example", "--out", out, "--system", "constrained")
    assert_refused(result, "beta")
    assert not out.exists()


def test_existing_non_empty_folder_is_refused_and_overwrite_replaces_only_a_run(tmp_path):
    out = tmp_path / "out"
    config = tmp_path / "c.toml"
    config.write_text(SHORT)
    assert run("simulate", config, "--out", out).exit_code == 0
    before = (out / "trajectory.csv").read_text()
    assert_refused(run("simulate", "--example", "--out", out), "not empty")
    assert (out / "trajectory.csv").read_text() == before
    assert run("simulate", "--example", "--out", out, "--overwrite").exit_code == 0
    assert sorted(p.name for p in out.iterdir()) == [
        "summary.json", "trajectory.csv", "trajectory.png",
    ]  # fmt: skip
    assert len((out / "trajectory.csv").read_text().splitlines()) == 2002
    (out / "mine.txt").write_text("keep")
    assert_refused(run("simulate", config, "--out", out, "--overwrite"), "mine.txt")
    assert (out / "mine.txt").read_text() == "keep"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml", "out"]


@pytest.mark.parametrize(
    ("base", "edit", "needles"),
    [pytest.param(b, e, n, id=i) for i, b, e, n in BAD_CASES],
)
def test_every_bad_config_is_one_line_exit_2_and_no_folder(tmp_path, base, edit, needles):
    config = tmp_path / "bad.toml"
    config.write_text(bad_text(base, edit))
    out = tmp_path / "out" / "run"
    line = assert_refused(run("simulate", config, "--out", out))
    for needle in needles:
        assert needle in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["simulate", "--out", "OUT"], "CONFIG file or --example"),
        (["simulate", "CONFIG", "--example", "--out", "OUT"], "CONFIG file or --example"),
        (["simulate", "missing.toml", "--out", "OUT"], "No such file"),
        (["analyze"], "CONFIG file or --example"),
    ],
    ids=["neither", "both", "missing-file", "analyze-neither"],
)
def test_bad_arguments_are_one_line(tmp_path, args, needle):
    config = tmp_path / "c.toml"
    config.write_text(SHORT)
    subs = {"OUT": str(tmp_path / "out"), "CONFIG": str(config), "missing.toml": "missing.toml"}
    assert_refused(run(*[subs.get(a, a) for a in args]), needle)
    assert not (tmp_path / "out").exists()


def test_a_failure_while_writing_leaves_no_folder(tmp_path, monkeypatch):
    def broken(path, obj):
        raise OSError("disk full")

    monkeypatch.setattr(importlib.import_module("hydrosleigh.cli.app"), "write_json", broken)
    out = tmp_path / "out"
    assert_refused(run("simulate", "--example", "--out", out), "disk full")
    assert list(tmp_path.iterdir()) == []


@pytest.fixture
def fake_analyze(monkeypatch):
    """Stand-in for ``hydrosleigh.analysis.summary.analyze``: the CLI only plumbs it."""
    calls = []

    def analyze(sleigh, state):
        calls.append((sleigh, state))
        return {"regime": "periodic", "h0": math.inf, "energy": 0.384, "nested": {"n": 2}}

    module = types.ModuleType("hydrosleigh.analysis.summary")
    module.analyze = analyze
    monkeypatch.setitem(sys.modules, "hydrosleigh.analysis.summary", module)
    return calls


def test_analyze_json_prints_the_dict_with_null_for_non_finite(fake_analyze):
    result = run("analyze", "--example", "--json")
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout) == {
        "regime": "periodic", "h0": None, "energy": 0.384, "nested": {"n": 2},
    }  # fmt: skip
    config = load_config_text(EXAMPLE)
    assert fake_analyze == [(config.sleigh, config.initial)]


def test_analyze_table_shows_the_same_keys(fake_analyze, tmp_path):
    config = tmp_path / "c.toml"
    config.write_text(EXAMPLE)
    result = run("analyze", config)
    assert result.exit_code == 0, result.output
    for text in ("regime", "periodic", "h0", "inf", "0.384", "nested.n"):
        assert text in result.stdout


def test_analyze_refuses_bad_config_in_one_line(fake_analyze, tmp_path):
    config = tmp_path / "c.toml"
    config.write_text(EXAMPLE.replace("rho = 1.0", "rho = -1.0"))
    assert_refused(run("analyze", config), "[sleigh] rho must be > 0")
    assert fake_analyze == []


ANALYZE_KEYS = {
    "D", "E", "h", "h0", "h1", "h2", "regime", "region", "period", "delta_theta", "delta_x",
    "delta_y", "planar_motion", "r_plus", "r_minus", "centre_distance", "same_direction",
    "cusps",
}  # fmt: skip


def test_simulate_with_the_exact_method(tmp_path):
    out = tmp_path / "out"
    assert run("simulate", "--example", "--out", out, "--method", "exact").exit_code == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["integrator"]["method"] == "exact"
    assert summary["energy"]["max_relative_drift"] < 1e-14
    rows = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1)
    config = load_config_text(EXAMPLE)
    num = config.simulate()
    assert np.max(np.abs(rows[:, 4] - num.x)) < 1e-9


def test_analyze_with_the_real_analysis_subcritical():
    result = run("analyze", "--example", "--json")
    assert result.exit_code == 0, result.output
    out = json.loads(result.stdout)
    assert ANALYZE_KEYS <= out.keys()
    assert out["regime"] == "subcritical" and out["region"] == "I"
    assert out["planar_motion"] in ("periodic", "unbounded", "annulus-periodic", "annulus-dense")
    assert out["r_plus"] is None and out["centre_distance"] is None
    # the period and the shift are what the integrator gives
    config = load_config_text(EXAMPLE)
    tr = hydrosleigh.simulate(config.sleigh, config.initial, (0.0, out["period"]),
                              t_eval=[out["period"]])  # fmt: skip
    assert (tr.theta[0], tr.x[0], tr.y[0]) == pytest.approx(
        (out["delta_theta"], out["delta_x"], out["delta_y"]), rel=1e-9, abs=1e-9
    )


def test_analyze_with_the_real_analysis_supercritical(tmp_path):
    config = tmp_path / "c.toml"
    config.write_text(
        EXAMPLE.replace("omega = 0.0", "omega = 0.3").replace("v1 = 0.8", "v1 = -2.0")
    )
    result = run("analyze", config, "--json")
    assert result.exit_code == 0, result.output
    out = json.loads(result.stdout)
    assert out["regime"] == "supercritical" and out["region"] in (
        "II",
        "III",
        "IV",
        "V",
        "VI",
        "VII",
    )
    assert out["period"] is None and out["planar_motion"] is None
    assert isinstance(out["cusps"], int) and isinstance(out["same_direction"], bool)
    from hydrosleigh.analysis import limit_circles

    loaded = load_config(config)
    lc = limit_circles(loaded.sleigh, loaded.initial)
    assert out["centre_distance"] == pytest.approx(lc.distance, rel=1e-12)
    assert (out["r_plus"], out["r_minus"]) == pytest.approx((lc.r_plus, lc.r_minus))


def test_cite_prints_the_bibtex():
    result = run("cite")
    assert result.exit_code == 0
    assert result.stdout == hydrosleigh.cite()


def test_installed_entry_point_refuses_bad_input_without_traceback(tmp_path):
    """A real process: ``python -m hydrosleigh`` (the same ``main`` as the console script)."""
    config = tmp_path / "bad.toml"
    config.write_text(EXAMPLE.replace("samples = 2001", "samples = 1"))
    out = tmp_path / "out"
    proc = subprocess.run(
        [sys.executable, "-m", "hydrosleigh", "simulate", str(config), "--out", str(out)],
        capture_output=True, text=True, timeout=60, check=False,
    )  # fmt: skip
    assert proc.returncode == 2
    assert proc.stderr == "error: [run] samples must be >= 2, got 1\n"
    assert proc.stdout == ""
    assert not out.exists()


def test_console_script_lists_the_commands():
    script = Path(sys.executable).with_name("hydrosleigh")
    if not script.exists():
        pytest.skip("the hydrosleigh console script is not installed next to this python")
    proc = subprocess.run(
        [str(script), "--help"], capture_output=True, text=True, timeout=60, check=False
    )
    assert proc.returncode == 0
    for command in ("simulate", "analyze", "cite"):
        assert command in proc.stdout


def test_analyze_of_a_state_next_to_an_equilibrium_prints_no_traceback(tmp_path):
    config = tmp_path / "c.toml"
    config.write_text(
        "[sleigh]\nJ = 1.0\nM = 1.0\nL1 = 0.0\nL2 = 0.0\nZ = 1.0\nrho = 1.0\nalpha = 0.0\n"
        "[initial]\nomega = 1.0\nv1 = 1e-309\n"
    )
    result = run("analyze", config, "--json")
    if result.exit_code == 0:
        assert json.loads(result.stdout)["regime"] == "supercritical"
    else:
        assert result.exit_code == 2 and "Traceback" not in result.output
        assert len(result.stderr.strip().splitlines()) == 1


def test_progress_bar_is_drawn_on_request_and_erased(tmp_path):
    config = tmp_path / "c.toml"
    config.write_text(SHORT.replace("t_final = 2.0", "t_final = 3000.0"))
    result = run("simulate", config, "--out", tmp_path / "out", "--progress")
    assert result.exit_code == 0, result.output
    assert "integrating" in result.stderr and "\x1b[2K" in result.stderr  # drawn, then erased
    quiet = run("simulate", config, "--out", tmp_path / "quiet")  # not a terminal: no bar
    assert quiet.exit_code == 0 and quiet.stderr == ""


@pytest.mark.parametrize(
    ("command", "tables"),
    [("simulate", ["[[vortex]]", "[shedding]"]), ("animate", ["[[vortex]]"]),
     ("swim", ["[actuation]", "[drag]"])],
)  # fmt: skip
def test_help_names_the_tables(command, tables):
    """The help is rich markup: a table's name left unescaped vanishes from it."""
    result = runner.invoke(app, [command, "--help"], env={"COLUMNS": "200"})
    assert result.exit_code == 0
    text = " ".join(result.output.split())
    assert all(t in text for t in tables), text
