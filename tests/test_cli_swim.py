"""``hydrosleigh swim`` and the ``[actuation]``, ``[drag]`` tables of ``simulate``."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest
from hypothesis import example as drawn
from hypothesis import given
from hypothesis import strategies as st
from test_cli import assert_refused, run

from hydrosleigh.analysis.swimming import limit_cycle
from hydrosleigh.cli.swim import SWIM_EXAMPLE, SWIM_FILES
from hydrosleigh.io import load_config_text

KEYS = ("period", "mean_speed", "mean_power", "cost_of_transport", "floquet_multipliers",
        "periodicity_residual")  # fmt: skip


@pytest.fixture(scope="module")
def example(tmp_path_factory):
    out = tmp_path_factory.mktemp("swim") / "example"
    result = run("swim", "--example", "--out", out, "--sweep", "3")
    assert result.exit_code == 0, result.output
    return out, json.loads((out / "swim.json").read_text())


def test_example_writes_its_cycle(example):
    out, record = example
    assert sorted(p.name for p in out.iterdir()) == sorted(SWIM_FILES)
    assert all(key in record for key in KEYS)
    assert record["periodicity_residual"] <= 1e-10
    cfg = load_config_text(SWIM_EXAMPLE)
    cycle = limit_cycle(cfg.sleigh, cfg.actuation, cfg.drag, rtol=cfg.run.rtol,
                        atol=cfg.run.atol)  # fmt: skip
    pairs = np.array(record["floquet_multipliers"])
    assert pairs.shape == (2, 2)
    np.testing.assert_allclose(np.sort_complex(pairs[:, 0] + 1j * pairs[:, 1]),
                               np.sort_complex(cycle.multipliers), atol=1e-9)  # fmt: skip
    assert np.all(np.hypot(*pairs.T) < 1.0)  # the cycle attracts
    assert record["mean_speed"] == pytest.approx(cycle.mean_speed, rel=1e-9)
    assert record["cost_of_transport"] == pytest.approx(
        record["mean_power"] * record["period"] / (record["mean_speed"] * record["period"]),
        rel=1e-12)  # fmt: skip
    sweep = record["sweep"]["amplitude"]
    assert sweep["values"][1] == pytest.approx(cfg.actuation.amplitude * 1.125)
    assert np.all(np.diff(sweep["mean_power"]) > 0)  # a larger stroke costs more


def test_simulate_reports_the_energy_balance(tmp_path):
    (tmp_path / "swim.toml").write_text(SWIM_EXAMPLE)
    out = tmp_path / "run"
    result = run("simulate", tmp_path / "swim.toml", "--out", out)
    assert result.exit_code == 0, result.output
    summary = json.loads((out / "summary.json").read_text())
    assert summary["energy_balance"]["max_relative_residual"] <= 1e-9
    header = (out / "trajectory.csv").read_text().splitlines()[0].split(",")
    assert {"rotor_angle", "rotor_rate", "actuator_power"} <= set(header)
    assert summary["parameters"]["actuation"]["law"] == "sine"


def test_moving_mass_from_the_configuration(tmp_path):
    text = SWIM_EXAMPLE.replace(
        "bias = 0.0\n",
        "bias = 0.0\nmass = 0.3\nmass_centre = [0.2, 0.0]\n"
        "mass_stroke = [0.0, 0.2]\nmass_frequency = 0.5\n",
    )
    (tmp_path / "mass.toml").write_text(text)
    result = run("swim", tmp_path / "mass.toml", "--out", tmp_path / "out", "--sweep", "0")
    assert result.exit_code == 0, result.output
    record = json.loads((tmp_path / "out" / "swim.json").read_text())
    mover = record["parameters"]["actuation"]["moving_mass"]
    assert mover["mass"] == 0.3 and mover["stroke"] == [0.0, 0.2]
    assert record["periodicity_residual"] <= 1e-10
    bad = text.replace("mass = 0.3\n", "")
    (tmp_path / "bad.toml").write_text(bad)
    assert_refused(
        run("swim", tmp_path / "bad.toml", "--out", tmp_path / "o2"), "needs [actuation] mass"
    )


def test_search_that_does_not_converge_exits_1(tmp_path):
    out = tmp_path / "out"
    result = run("swim", "--example", "--out", out, "--max-iterations", "1", "--sweep", "0")
    assert result.exit_code == 1, result.output
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "residual" in lines[0]
    assert not out.exists()


@pytest.mark.parametrize(("edit", "needle"), [
    (("[actuation]", "[run]"), "swim needs [actuation]"),
    (("rotor_inertia = 0.2", "rotor_inertia = -0.2"), "rotor_inertia"),
    (("frequency = 0.5", "frequency = 0.0"), "frequency"),
    (("law = \"sine\"", "law = \"feedback-heading\"\nkp = 1.0"), "periodic law"),
    (("c_v = 0.8", "c_v = -0.8"), "c_v"),
    (("c_v = 0.8", "c_x = 0.8"), "[drag] c_x"),
    (("law = \"sine\"", "law = 3"), "law"),
    (("rotor_inertia = 0.2", "rotor_inertia = 50.0"), "rotor_inertia"),
])  # fmt: skip
def test_bad_configurations(tmp_path, edit, needle):
    text = SWIM_EXAMPLE.replace(*edit)
    if edit[0] == "[actuation]":  # the table's keys go to [run]: drop them instead
        text = SWIM_EXAMPLE.split("[actuation]")[0] + "[drag]\nc_v = 0.8\n"
    (tmp_path / "bad.toml").write_text(text)
    out = tmp_path / "out"
    assert_refused(run("swim", tmp_path / "bad.toml", "--out", out, "--sweep", "0"), needle)
    assert not out.exists()


@given(st.sampled_from(["rotor_inertia", "frequency", "kp", "c_omega", "c_v"]),
       st.one_of(st.text(max_size=5), st.booleans(), st.floats(max_value=-1e-3),
                 st.just(math.nan), st.just(math.inf)))  # fmt: skip
@drawn("rotor_inertia", "\x7f")  # DEL, which a TOML string must escape
def test_hostile_values_are_refused(name, value):
    """Each of these must be a finite number >= 0 (frequency > 0): the message names it."""
    table = "drag" if name.startswith("c_") else "actuation"
    literal = (  # a TOML string escapes DEL too (json.dumps leaves it raw)
        json.dumps(value, ensure_ascii=False).replace("\x7f", "\\u007f")
        if isinstance(value, str | bool) else repr(value)
    )  # fmt: skip
    literal = {"nan": "nan", "inf": "inf"}.get(literal, literal)
    line = f"{name} = {literal}"
    if re.search(rf"^{name} = .*$", SWIM_EXAMPLE, flags=re.M):
        text = re.sub(rf"^{name} = .*$", lambda _: line, SWIM_EXAMPLE, flags=re.M)
    else:
        text = SWIM_EXAMPLE.replace(f"[{table}]\n", f"[{table}]\n{line}\n", 1)
    with pytest.raises(ValueError, match=rf"\[{table}\] {name}"):
        load_config_text(text)
