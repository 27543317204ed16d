"""Run configurations: the example, both sleigh forms, defaults and every refusal rule."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import hydrosleigh
from hydrosleigh import Sleigh, State
from hydrosleigh.io import (
    EXAMPLE,
    Config,
    ConfigError,
    RunSettings,
    jsonable,
    load_config,
    load_config_text,
    run_summary,
)
from hydrosleigh.shapes import Ellipse


def to_toml(doc: dict) -> str:
    """A tiny TOML writer for tables of scalars and arrays (enough for these tests)."""

    def value(v) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):  # DEL escaped too: TOML refuses it raw, json.dumps leaves it
            return json.dumps(v).replace("\x7f", "\\u007f")
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        if isinstance(v, float) and not math.isfinite(v):
            return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf")
        return repr(v)

    lines = []
    for name, table in doc.items():
        if not isinstance(table, dict):
            lines.append(f"{name} = {value(table)}")
    for name, table in doc.items():
        if isinstance(table, dict):
            lines.append(f"[{name}]")
            lines += [f"{k} = {value(v)}" for k, v in table.items()]
    return "\n".join(lines) + "\n"


def tensor_doc() -> dict:
    return {
        "sleigh": {"J": 2.5, "M": 1.2, "L1": 0.4, "L2": 0.2, "Z": -0.6, "N": 3.0,
                   "rho": 1.0, "alpha": -0.9},
        "initial": {"omega": 0.0, "v1": 0.8, "theta": 0.0, "x": 0.0, "y": 0.0},
        "run": {"t_final": 50.0, "samples": 2001, "rtol": 1e-12, "atol": 1e-14},
    }  # fmt: skip


def body_doc() -> dict:
    return {
        "body": {"shape": "ellipse", "A": 2.0, "B": 1.0, "density": 1.0},
        "fin": {"contact": [0.5, -0.3], "angle": 0.4},
        "fluid": {"rho": 1.0, "kappa": 2 * math.pi},
        "initial": {"omega": 0.0, "v1": 0.8},
    }


def _set(table, key, v):
    def edit(doc):
        doc[table][key] = v

    return edit


def _drop(table, key=None):
    def edit(doc):
        if key is None:
            del doc[table]
        else:
            del doc[table][key]

    return edit


def _add_table(table, content):
    def edit(doc):
        doc[table] = content

    return edit


# (id, base document, edit, substrings the message must contain)
BAD_CASES = [
    ("unknown-key", tensor_doc, _set("run", "tfinal", 3.0), ["unknown key [run] tfinal"]),
    ("unknown-table", tensor_doc, _add_table("solver", {"a": 1}), ["unknown table [solver]"]),
    ("missing-v1", tensor_doc, _drop("initial", "v1"), ["missing key [initial] v1"]),
    ("missing-M", tensor_doc, _drop("sleigh", "M"), ["missing key [sleigh] M"]),
    ("missing-initial", tensor_doc, _drop("initial"), ["missing table [initial]"]),
    ("string", tensor_doc, _set("sleigh", "J", "2.5"), ["[sleigh] J", "real number"]),
    ("bool", tensor_doc, _set("initial", "omega", True), ["[initial] omega", "real number"]),
    ("nan", tensor_doc, _set("sleigh", "L1", math.nan), ["[sleigh] L1", "finite"]),
    ("inf", tensor_doc, _set("initial", "v1", math.inf), ["[initial] v1", "finite"]),
    ("neg-inf-alpha", tensor_doc, _set("sleigh", "alpha", -math.inf), ["[sleigh] alpha"]),
    ("M-negative", tensor_doc, _set("sleigh", "M", -1.2), ["[sleigh]", "M", "positive definite"]),
    ("J-zero", tensor_doc, _set("sleigh", "J", 0.0), ["[sleigh]", "J", "positive definite"]),
    ("tensor-not-spd", tensor_doc, _set("sleigh", "N", 0.01),
     ["[sleigh] inertia tensor", "positive definite"]),
    ("rho-zero", tensor_doc, _set("sleigh", "rho", 0.0), ["[sleigh] rho must be > 0"]),
    ("rho-negative", body_doc, _set("fluid", "rho", -1.0), ["[fluid] rho must be > 0"]),
    ("kappa-nan", body_doc, _set("fluid", "kappa", math.nan), ["[fluid] kappa", "finite"]),
    ("A-less-than-B", body_doc, _set("body", "A", 0.5), ["[body] A must be >= B"]),
    ("A-zero", body_doc, _set("body", "A", 0.0), ["[body] A must be > 0"]),
    ("B-negative", body_doc, _set("body", "B", -1.0), ["[body] B must be > 0"]),
    ("density-zero", body_doc, _set("body", "density", 0.0), ["[body] density must be > 0"]),
    ("unknown-shape", body_doc, _set("body", "shape", "circle"),
     ["[body] shape", "unknown shape 'circle'"]),
    ("missing-shape", body_doc, _drop("body", "shape"), ["missing key [body] shape"]),
    ("no-density-no-mass", body_doc, _drop("body", "density"), ["[body]", "density", "mass"]),
    ("density-and-mass", body_doc, _set("body", "mass", 2.0), ["[body] give either density"]),
    ("centre-with-density", body_doc, _set("body", "centre_of_mass", [0.1, 0.0]),
     ["[body] centre_of_mass"]),
    ("contact-not-pair", body_doc, _set("fin", "contact", [0.5]), ["[fin] contact", "pair"]),
    ("contact-nan", body_doc, _set("fin", "contact", [0.5, math.nan]), ["[fin] contact[1]"]),
    ("missing-angle", body_doc, _drop("fin", "angle"), ["missing key [fin] angle"]),
    ("missing-fin", body_doc, _drop("fin"), ["missing table [fin]"]),
    ("fin-with-sleigh", tensor_doc, _add_table("fin", {"contact": [0, 0], "angle": 0.0}),
     ["[fin] goes with [body]"]),
    ("both-forms", tensor_doc, _add_table("body", body_doc()["body"]), ["exactly one of"]),
    ("no-form", tensor_doc, _drop("sleigh"), ["exactly one of"]),
    ("t_final-zero", tensor_doc, _set("run", "t_final", 0.0), ["[run] t_final must be > 0"]),
    ("t_final-negative", tensor_doc, _set("run", "t_final", -5), ["[run] t_final must be > 0"]),
    ("rtol-zero", tensor_doc, _set("run", "rtol", 0.0), ["[run] rtol must be > 0"]),
    ("atol-negative", tensor_doc, _set("run", "atol", -1e-14), ["[run] atol must be > 0"]),
    ("samples-one", tensor_doc, _set("run", "samples", 1), ["[run] samples must be >= 2"]),
    ("samples-float", tensor_doc, _set("run", "samples", 2001.0),
     ["[run] samples must be an integer"]),
    ("samples-bool", tensor_doc, _set("run", "samples", True), ["[run] samples", "integer"]),
    ("run-not-table", tensor_doc, _add_table("run", 3), ["[run] must be a table"]),
]  # fmt: skip


def bad_text(base, edit) -> str:
    doc = base()
    edit(doc)
    return to_toml(doc)


@pytest.mark.parametrize(
    ("base", "edit", "needles"),
    [pytest.param(b, e, n, id=i) for i, b, e, n in BAD_CASES],
)
def test_refusals_name_the_key_and_the_rule(base, edit, needles):
    with pytest.raises(ValueError) as info:
        load_config_text(bad_text(base, edit))
    assert isinstance(info.value, ConfigError)
    for needle in needles:
        assert needle in str(info.value)


def test_invalid_toml_is_a_config_error():
    with pytest.raises(ConfigError, match="invalid TOML"):
        load_config_text("[sleigh\nJ = 1")


def test_the_example_is_the_reference_sleigh():
    config = load_config_text(EXAMPLE)
    assert config.sleigh == Sleigh(J=2.5, M=1.2, L1=0.4, L2=0.2, Z=-0.6, N=3.0, rho=1.0,
                                   alpha=-0.9)  # fmt: skip
    assert config.initial == State(omega=0.0, v1=0.8)
    assert config.run == RunSettings(t_final=50.0, samples=2001, rtol=1e-12, atol=1e-14)
    assert config.body is None


def test_tiny_writer_round_trips_the_example():
    assert load_config_text(to_toml(tensor_doc())) == load_config_text(EXAMPLE)


def test_run_table_is_optional_and_defaults_apply():
    doc = tensor_doc()
    del doc["run"]
    assert load_config_text(to_toml(doc)).run == RunSettings()
    doc["run"] = {"samples": 11}
    assert load_config_text(to_toml(doc)).run == RunSettings(samples=11)


def test_optional_keys_default_and_integers_are_accepted():
    doc = tensor_doc()
    doc["initial"] = {"omega": 1, "v1": 0}
    doc["sleigh"] = {k: v for k, v in doc["sleigh"].items() if k != "N"}
    config = load_config_text(to_toml(doc))
    assert config.initial == State(omega=1.0, v1=0.0)
    assert isinstance(config.initial.omega, float)
    assert config.sleigh.N is None and config.sleigh.tensor is None


def test_body_form_builds_the_ellipse_sleigh():
    config = load_config_text(to_toml(body_doc()))
    expected = Sleigh.ellipse(
        2.0, 1.0, contact=(0.5, -0.3), angle=0.4, rho=1.0, kappa=2 * math.pi, density=1.0
    )
    assert config.sleigh == expected
    body = config.body
    assert isinstance(body.shape, Ellipse) and (body.shape.A, body.shape.B) == (2.0, 1.0)
    assert (body.contact, body.angle) == ((0.5, -0.3), 0.4)
    assert body.mass == pytest.approx(2 * math.pi) and body.centre_of_mass == (0.0, 0.0)
    assert config.flow is None  # the ellipse's closed form, no solver


def test_body_form_with_mass_inertia_and_centre_of_mass():
    doc = body_doc()
    doc["body"] = {"shape": "ellipse", "A": 2.0, "B": 1.0, "mass": 3.0, "inertia": 1.5,
                   "centre_of_mass": [0.2, 0.1]}  # fmt: skip
    expected = Sleigh.ellipse(2.0, 1.0, contact=(0.5, -0.3), angle=0.4, rho=1.0,
                              kappa=2 * math.pi, mass=3.0, inertia=1.5,
                              centre_of_mass=(0.2, 0.1))  # fmt: skip
    assert load_config_text(to_toml(doc)).sleigh == expected


def test_load_config_reads_a_file_and_is_reexported(tmp_path):
    path = tmp_path / "run.toml"
    path.write_text(EXAMPLE, encoding="utf-8")
    assert hydrosleigh.load_config is load_config
    assert "load_config" in hydrosleigh.__all__
    assert load_config(path) == load_config_text(EXAMPLE)
    assert load_config(str(path)) == load_config_text(EXAMPLE)
    with pytest.raises(FileNotFoundError):
        load_config(tmp_path / "missing.toml")


def test_to_dict_is_plain_data_that_rebuilds_the_sleigh():
    config = load_config_text(to_toml(body_doc()))
    d = config.to_dict()
    assert json.loads(json.dumps(d)) == jsonable(d)
    assert Sleigh(**d["sleigh"]) == config.sleigh
    assert State(**d["initial"]) == config.initial
    assert RunSettings(**d["run"]) == config.run
    body = d["body"]
    assert body["shape"] == "Ellipse" and body["parameters"] == {"A": 2.0, "B": 1.0}
    assert (body["contact"], body["angle"], body["centre_of_mass"]) == ((0.5, -0.3), 0.4, (0, 0))
    assert body["mass"] == pytest.approx(2 * math.pi)


def test_simulate_samples_the_run():
    doc = tensor_doc()
    doc["run"] = {"t_final": 2.0, "samples": 5}
    trajectory = load_config_text(to_toml(doc)).simulate()
    np.testing.assert_array_equal(trajectory.t, [0.0, 0.5, 1.0, 1.5, 2.0])
    assert trajectory.system == "reduced"
    assert trajectory.stats["rtol"] == 1e-12 and trajectory.stats["atol"] == 1e-14


def test_run_summary_reports_drift_and_infinite_critical_energies():
    doc = tensor_doc()
    doc["sleigh"]["Z"] = 0.0  # h1 = inf
    doc["run"] = {"t_final": 5.0, "samples": 51}
    config = load_config_text(to_toml(doc))
    trajectory = config.simulate()
    summary = run_summary(config, trajectory)
    assert summary["parameters"] == config.to_dict()
    assert summary["derived"]["h1"] == math.inf
    assert jsonable(summary)["derived"]["h1"] is None
    assert summary["derived"]["D"] == config.sleigh.D
    h = trajectory.energy
    assert summary["energy"]["initial"] == h[0] == pytest.approx(0.5 * 1.2 * 0.8**2)
    assert summary["energy"]["max_relative_drift"] == np.max(np.abs(h - h[0])) / h[0]
    assert summary["integrator"]["nfev"] == trajectory.stats["nfev"]
    assert summary["integrator"]["samples"] == 51
    assert summary["versions"]["hydrosleigh"] == hydrosleigh.__version__


def test_drift_of_a_sleigh_at_rest_is_undefined():
    doc = tensor_doc()
    doc["initial"] = {"omega": 0.0, "v1": 0.0}
    doc["run"] = {"t_final": 1.0, "samples": 3}
    config = load_config_text(to_toml(doc))
    assert run_summary(config, config.simulate())["energy"]["max_relative_drift"] is None


def test_config_is_frozen():
    config = load_config_text(EXAMPLE)
    assert isinstance(config, Config)
    with pytest.raises(AttributeError):
        config.run = RunSettings()  # type: ignore[misc]
