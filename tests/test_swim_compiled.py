"""The actuated reduced system on the compiled solver: against ``simulate``'s scipy run, and
the limit cycles of many gaits at once against :func:`limit_cycle`."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from conftest import REFERENCE

from hydrosleigh import Sleigh, State, simulate
from hydrosleigh.analysis.swimming import (
    SWEPT,
    CycleNotFoundError,
    gait_cycles,
    gait_sweep,
    limit_cycle,
)
from hydrosleigh.dynamics import Actuation, Drag, MovingMass
from hydrosleigh.integrate import ensemble
from hydrosleigh.sweep import Axis, SweepSpec

SLEIGH = Sleigh(**REFERENCE)
GAIT = Actuation(rotor_inertia=0.3, law="sine", amplitude=1.0, frequency=0.5)
DRAG = Drag(0.3, 0.8, c_omega2=0.1, c_v2=0.2, c_rotor=0.05)
GAITS = [  # every term: the skewed sine, the square, thrust, no law
    dataclasses.replace(GAIT, amplitude=0.5, skew=0.1),
    dataclasses.replace(GAIT, law="square", amplitude=0.7, frequency=0.8, sharpness=3.0),
    dataclasses.replace(GAIT, amplitude=2.0, frequency=0.25, thrust=0.05),
]


def test_compiled_actuated_runs_are_scipys():
    gaits = [*GAITS, Actuation(rotor_inertia=0.3, thrust=0.1)]
    y0 = np.array([[0.1, 0.2, 0.3, 1.0, -1.0]] * len(gaits))
    t = np.linspace(0.0, 10.0, 11)
    got = ensemble(SLEIGH, y0, 10.0, t_eval=t, actuation=gaits, drag=DRAG, rtol=1e-12,
                   atol=1e-14)  # fmt: skip
    assert got.shape == (len(gaits), t.size, 7)
    for row, gait, start in zip(got, gaits, y0, strict=True):
        ref = simulate(SLEIGH, State(*start), (0.0, 10.0), t_eval=t, actuation=gait, drag=DRAG,
                       rtol=1e-12, atol=1e-14)  # fmt: skip
        want = np.array([ref.omega, ref.v1, ref.theta, ref.x, ref.y,
                         ref.extra["actuator_work"], ref.extra["dissipated_energy"]]).T  # fmt: skip
        np.testing.assert_allclose(row, want, rtol=0, atol=1e-9 * np.abs(want).max())
    final = ensemble(SLEIGH, y0[:1], 10.0, actuation=GAITS[0], drag=DRAG, rtol=1e-12,
                     atol=1e-14)  # fmt: skip
    np.testing.assert_allclose(final[0], got[0, -1], atol=1e-13)


def test_compiled_cycles_are_limit_cycles():
    got = gait_cycles(SLEIGH, GAITS, DRAG)
    for i, gait in enumerate(GAITS):
        alone = limit_cycle(SLEIGH, gait, DRAG)
        np.testing.assert_allclose(got["state"][i], alone.state, rtol=1e-8, atol=1e-10)
        for name in SWEPT[:-1]:
            assert got[name][i] == pytest.approx(getattr(alone, name), rel=1e-8, abs=1e-11)
        assert got["multiplier"][i] == pytest.approx(np.max(np.abs(alone.multipliers)),
                                                     rel=1e-8)  # fmt: skip


def test_gait_sweep_compiled_is_the_scipy_sweep():
    amps, freqs = np.array([0.5, 1.5]), np.array([0.3, 0.6, 1.0])
    kw = {"amplitude": amps, "frequency": freqs}
    fast = gait_sweep(SLEIGH, GAIT, DRAG, method="compiled", **kw)
    slow = gait_sweep(SLEIGH, GAIT, DRAG, method="scipy", **kw)
    for name in SWEPT:  # the searches stop within tol = 1e-10 of the cycle, from other guesses
        assert fast[name].shape == (3, 2)
        np.testing.assert_allclose(fast[name], slow[name], rtol=0,
                                   atol=1e-8 * np.abs(slow[name]).max())  # fmt: skip


def test_compiled_refusals():
    with pytest.raises(CycleNotFoundError):  # too few steps: scipy's search fails too
        gait_cycles(SLEIGH, GAITS[:1], DRAG, settle=0, max_iterations=1)
    moved = dataclasses.replace(GAIT, moving_mass=MovingMass(0.1, frequency=0.5))
    for bad in (moved, dataclasses.replace(GAIT, law="feedback-heading")):
        with pytest.raises(ValueError, match="actuation"):
            ensemble(SLEIGH, np.zeros((1, 5)), 1.0, actuation=bad)
        with pytest.raises(ValueError, match="gaits"):
            gait_cycles(SLEIGH, [bad])
    with pytest.raises(ValueError, match="one per state"):
        ensemble(SLEIGH, np.zeros((3, 5)), 1.0, actuation=GAITS[:2])
    with pytest.raises(ValueError, match="system"):
        ensemble(SLEIGH, np.zeros((1, 5)), 1.0, drag=DRAG, system="constrained")
    with pytest.raises(ValueError, match="method"):
        gait_sweep(SLEIGH, GAIT, DRAG, method="fast")
    with pytest.raises(ValueError, match="rotor_inertia"):
        ensemble(SLEIGH, np.zeros((1, 5)), 1.0, actuation=Actuation(rotor_inertia=99.0))


TENSOR = {
    "sleigh": {"J": 2.5, "M": 1.2, "L1": 0.4, "L2": 0.2, "Z": -0.6, "rho": 1.0, "alpha": -0.9},
    "actuation": {"rotor_inertia": 0.3, "law": "sine", "amplitude": 1.0, "frequency": 0.5},
    "drag": {"c_omega": 0.3, "c_v": 0.8},
    "initial": {"omega": 0.0, "v1": 0.0},
}
SWIM = ("mean_speed", "mean_power", "cost_of_transport", "heading_drift")


def test_sweep_over_gait_parameters_is_the_limit_cycles():
    from hydrosleigh.sweep import run

    axes = (Axis("actuation.amplitude", values=(0.5, 1.5)),
            Axis("actuation.frequency", values=(0.4, 0.8)))  # fmt: skip
    spec = SweepSpec(TENSOR, SWIM, grid=axes)
    ds = run(spec)
    assert (ds.status == 0).all()
    sleigh = Sleigh(J=2.5, M=1.2, L1=0.4, L2=0.2, Z=-0.6, rho=1.0, alpha=-0.9)
    for a in (0.5, 1.5):
        for f in (0.4, 0.8):
            gait = Actuation(rotor_inertia=0.3, law="sine", amplitude=a, frequency=f)
            alone = limit_cycle(sleigh, gait, Drag(0.3, 0.8))
            point = ds.sel({"actuation.amplitude": a, "actuation.frequency": f})
            for name in SWIM:
                assert float(point[name]) == pytest.approx(getattr(alone, name), rel=1e-8)
    assert ds["mean_power"].attrs["units"] and ds["actuation.frequency"].attrs["long_name"]
    assert math.isfinite(float(ds["cost_of_transport"].min()))


def test_sweep_of_swimming_needs_a_periodic_gait():
    from hydrosleigh.sweep import run

    passive = {"sleigh": TENSOR["sleigh"], "initial": TENSOR["initial"]}
    with pytest.raises(ValueError, match=r"mean_speed needs a base \[actuation\]"):
        run(SweepSpec(passive, SWIM, grid=(Axis("sleigh.L2", values=(0.1, 0.2)),)))
    with pytest.raises(ValueError, match="frequency"):  # the design is refused before any work
        run(SweepSpec(TENSOR, SWIM, grid=(Axis("actuation.frequency", values=(0.5, -1.0)),)))


SWEEP_TOML = """
sleigh = {J = 2.5, M = 1.2, L1 = 0.4, L2 = 0.2, Z = -0.6, rho = 1.0, alpha = -0.9}
initial = {omega = 0.0, v1 = 0.0}
[sweep]
quantities = ["mean_speed", "mean_power", "cost_of_transport", "heading_drift"]
[sweep.grid]
"actuation.amplitude" = [0.5, 1.5]
"actuation.frequency" = {start = 0.4, stop = 0.8, num = 2}
[actuation]
rotor_inertia = 0.3
law = "sine"
amplitude = 1.0
frequency = 0.5
[drag]
c_omega = 0.3
c_v = 0.8
"""


def test_cli_sweep_over_gait_parameters(tmp_path, monkeypatch):
    import xarray as xr
    from test_cli import assert_refused, run

    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.toml").write_text(SWEEP_TOML)
    result = run("sweep", "s.toml", "--out", "o", "--format", "netcdf")
    assert result.exit_code == 0, result.output
    ds = xr.open_dataset(tmp_path / "o" / "sweep.nc").load()
    assert ds.sizes == {"actuation.amplitude": 2, "actuation.frequency": 2}
    gait = Actuation(rotor_inertia=0.3, law="sine", amplitude=1.5, frequency=0.8)
    alone = limit_cycle(Sleigh(J=2.5, M=1.2, L1=0.4, L2=0.2, Z=-0.6, rho=1.0, alpha=-0.9),
                        gait, Drag(0.3, 0.8))  # fmt: skip
    point = ds.sel({"actuation.amplitude": 1.5, "actuation.frequency": 0.8})
    assert float(point.mean_speed) == pytest.approx(alone.mean_speed, rel=1e-8)
    (tmp_path / "bad.toml").write_text(SWEEP_TOML.replace('law = "sine"', 'law = "none"'))
    assert_refused(run("sweep", "bad.toml", "--out", "p"), "needs a base [actuation]")
    assert not (tmp_path / "p").exists()
