"""Sweeps over the shape: the NACA code ``body.digits``, its chunks and its preflight."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

import hydrosleigh
from hydrosleigh.io import ConfigError
from hydrosleigh.io import config as config_module
from hydrosleigh.io.config import load_config_document
from hydrosleigh.sweep import Axis, SweepSpec, preflight
from hydrosleigh.sweep.points import _digits
from hydrosleigh.sweep.spec import default_chunk

NACA = {
    "body": {"shape": "naca", "digits": "2412", "density": 1.0},
    "fin": {"contact": [0.8, 0.0], "angle": 0.0},
    "fluid": {"rho": 1.0, "kappa": 0.5},
    "initial": {"omega": 0.1, "v1": 1.0},
}


def codes(*values: float) -> SweepSpec:
    return SweepSpec(NACA, ("D", "h0"), grid=(Axis("body.digits", values=values),))


def test_a_sweep_over_naca_codes_gives_each_code_configured_alone(tmp_path):
    ds = hydrosleigh.sweep(codes(12, 2412, 1806), tmp_path / "out")
    for code, text in ((12, "0012"), (2412, "2412"), (1806, "1806")):
        doc = {**NACA, "body": {**NACA["body"], "digits": text}}
        sleigh = load_config_document(doc).sleigh
        point = ds.sel({"body.digits": code})
        # the same solve: equal to rounding
        assert float(point.h0) == pytest.approx(sleigh.h0, rel=1e-12)
        assert float(point.D) == pytest.approx(sleigh.D, rel=1e-12)


def test_chunks_of_new_shapes_hold_about_a_second_of_flow_solves():
    spec = codes(*range(6, 46))
    assert spec.chunk == 10 and spec.n_chunks == 4  # 0.1 s a design
    assert spec.seconds() == pytest.approx(4.0, rel=0.01)
    same_shape = SweepSpec(NACA, ("D", "h0"), grid=(Axis("fin.angle", start=0, stop=1, num=40),))
    assert same_shape.chunk == min(default_chunk(("D", "h0")), 40)


def test_preflight_checks_each_code_without_solving_its_flow(monkeypatch):
    solved = []
    real = config_module.PotentialFlow

    def counting(shape, **kwargs):
        solved.append(shape)
        return real(shape, **kwargs)

    monkeypatch.setattr(config_module, "PotentialFlow", counting)
    config_module._SOLVED.clear()
    preflight(codes(*range(6, 100)))  # 94 codes: beyond the preflight's budget of solves
    assert len(solved) == 1  # the base configuration's


@pytest.mark.parametrize(
    ("value", "message"),
    [(12.5, "body.digits = 12.5: body.digits must be an integer from 0 to 9999"),
     (10000, "must be an integer from 0 to 9999"), (-12, "must be an integer from 0 to 9999"),
     (1012, "body.digits = 1012.0: digits: a cambered section needs the camber position"),
     (2400, "thickness")],
)  # fmt: skip
def test_bad_codes_are_refused_before_any_work(value, message):
    with pytest.raises(ValueError, match=message):
        preflight(codes(value))


@given(st.one_of(st.floats(allow_nan=False, allow_infinity=False), st.integers(-10**6, 10**6)))
def test_a_code_is_four_digits_or_refused_by_name(value):
    try:
        text = _digits(value)
    except ConfigError as exc:
        assert str(exc).startswith("body.digits must be an integer from 0 to 9999")
        assert not (float(value).is_integer() and 0 <= value <= 9999)
    else:
        assert len(text) == 4 and text.isdigit() and int(text) == value
