"""Parameter sweeps: values against direct analysis calls, backends, resumption, hostile input."""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from hypothesis import given
from hypothesis import strategies as st
from sweep_faults import AlwaysDie, CancelOnce, DieOnce, blas_threads
from typer.testing import CliRunner

import hydrosleigh
from hydrosleigh import Sleigh, State
from hydrosleigh.analysis import analyze, region_labels, state_energy
from hydrosleigh.io import ConfigError
from hydrosleigh.io.sweep_config import load_sweep, load_sweep_text
from hydrosleigh.sweep import (
    PARAMETERS,
    QUANTITIES,
    Axis,
    Sample,
    SweepPointError,
    SweepSpec,
    WorkerLost,
    region_map,
)
from hydrosleigh.sweep.spec import parse_parameter

BODY = {
    "body": {"shape": "ellipse", "A": 2.0, "B": 1.0, "density": 1.0},
    "fin": {"contact": [1.0, 0.3], "angle": 0.4},
    "fluid": {"rho": 1.0, "kappa": -1.5},
    "initial": {"omega": 0.0, "v1": 0.1},
}
TENSOR = {
    "sleigh": {"J": 2.5, "M": 1.2, "L1": 0.4, "L2": 0.2, "Z": -0.6, "rho": 1.0, "alpha": -0.9},
    "initial": {"omega": 0.0, "v1": 0.8},
}
ALL = tuple(q for q in QUANTITIES if QUANTITIES[q].group != "swim")  # swim: a gait's


def small_spec(chunk: int = 3) -> SweepSpec:
    """12 points over a design and an initial parameter, every quantity, 4 chunks."""
    return SweepSpec(
        BODY, ALL, chunk=chunk,
        grid=(Axis("fin.angle", start=0.2, stop=0.6, num=3),
              Axis("initial.energy_fraction", values=(0.3, 0.9, 1.0, 2.5))),
    )  # fmt: skip


def ellipse(angle: float) -> Sleigh:
    return Sleigh.ellipse(2.0, 1.0, contact=(1.0, 0.3), angle=angle, kappa=-1.5, density=1.0)


# ---- values ------------------------------------------------------------------------------
def test_values_match_analysis_called_point_by_point():
    ds = hydrosleigh.sweep(small_spec())
    for angle in ds["fin.angle"].values:
        s = ellipse(float(angle))
        for f in ds["initial.energy_fraction"].values:
            point = ds.sel({"fin.angle": angle, "initial.energy_fraction": f})
            st_ = State(float(point.omega), float(point.v1))
            # the state lies along the base direction (omega = 0, v1 > 0) at energy f h0
            assert st_.omega == 0.0 and st_.v1 > 0
            assert state_energy(s, st_.omega, st_.v1) == pytest.approx(f * s.h0, rel=1e-14)
            want = analyze(s, st_)
            for name in ("D", "E", "h0", "h1", "h2", "h"):
                assert float(point[name]) == want[name]
            for name in ("period", "delta_theta", "delta_x", "delta_y", "r_plus", "r_minus",
                         "centre_distance"):  # fmt: skip
                got = float(point[name])  # compiled closed forms: the same to rounding
                scale = abs(complex(want["delta_x"] or 0.0, want["delta_y"] or 0.0))
                tol = 1e-12 * scale if name in ("delta_x", "delta_y") else 1e-15  # of |dz|
                assert (math.isnan(got) and want[name] is None) or got == pytest.approx(
                    want[name], rel=1e-13, abs=tol
                )
            flags = QUANTITIES["region"].flags
            label = want["region"] or "none"
            assert flags[int(point.region)] == label
            assert QUANTITIES["regime"].flags[int(point.regime)] == want["regime"]
            motion = want["planar_motion"] or "none"
            assert QUANTITIES["planar_motion"].flags[int(point.planar_motion)] == motion
            assert int(point.cusps) == want["cusps"]


def test_every_variable_and_coordinate_has_units_and_long_name():
    ds = hydrosleigh.sweep(small_spec())
    assert (ds.status == 0).all()
    for name in [*ds.data_vars, *ds.coords]:
        assert ds[name].attrs["units"], name
        assert ds[name].attrs["long_name"], name
    assert "per unit depth" in ds.attrs["units_convention"]
    assert ds["region"].attrs["flag_meanings"].split()[1:] == ["none", "I", "II", "III", "IV",
                                                               "V", "VI", "VII"]  # fmt: skip


def test_energy_fraction_with_no_line_of_equilibria_is_undefined_not_a_crash():
    # Z = L1 = 0: h0 = inf, so a fraction of h0 is no state; alpha = 0: h0 = 0, the rest state
    doc = {"sleigh": {"J": 2.0, "M": 1.0, "L1": 0.0, "L2": 0.1, "Z": 0.0, "rho": 1.0,
                      "alpha": -0.9}, "initial": {"omega": 0.0, "v1": 0.8}}  # fmt: skip
    spec = SweepSpec(
        doc,
        ("h0", "h", "region", "period"),
        grid=(Axis("sleigh.L1", values=(0.0, 0.4)), Axis("initial.energy_fraction", values=(0.5,))),
    )
    ds = hydrosleigh.sweep(spec).squeeze()
    assert math.isinf(float(ds.h0[0])) and math.isnan(float(ds.h[0]))
    assert int(ds.region[0]) == -1 and math.isnan(float(ds.period[0]))
    assert ds.status.values.tolist() == [1, 0]
    assert int(ds.region[1]) == 1 and float(ds.period[1]) > 0
    zero = SweepSpec(doc, ("h0", "h", "region"), grid=(Axis("sleigh.alpha", values=(0.0,)),
                     Axis("initial.energy_fraction", values=(0.5,))))  # fmt: skip
    ds0 = hydrosleigh.sweep(zero).squeeze()
    assert float(ds0.h0) == 0.0 and float(ds0.h) == 0.0


def test_region_map_agrees_with_per_point_regions():
    s = ellipse(0.4)
    omega, v1 = np.linspace(-0.3, 0.3, 7), np.linspace(-0.4, 0.4, 9)
    fast = region_map(s, omega, v1)
    axes = (Axis("initial.omega", values=tuple(omega)), Axis("initial.v1", values=tuple(v1)))
    spec = SweepSpec(BODY, ("region", "h"), grid=axes)
    slow = hydrosleigh.sweep(spec)
    np.testing.assert_array_equal(fast.region.values, slow.region.values)
    np.testing.assert_array_equal(fast.h.values, slow.h.values)
    om, vv = np.meshgrid(omega, v1, indexing="ij")
    np.testing.assert_array_equal(fast.region.values, region_labels(s, om, vv))


def test_random_sample_is_reproducible_and_independent_of_the_chunk_size():
    sample = Sample(count=50, seed=11, ranges=(("fluid.kappa", -2.0, -0.5),
                                                ("initial.v1", 0.05, 0.4)))  # fmt: skip
    whole = sample.draw(0, 50)
    np.testing.assert_array_equal(np.vstack([sample.draw(0, 17), sample.draw(17, 50)]), whole)
    assert whole[:, 0].min() >= -2.0 and whole[:, 0].max() < -0.5
    a = hydrosleigh.sweep(SweepSpec(BODY, ("h0", "h"), sample=sample, chunk=7))
    b = hydrosleigh.sweep(SweepSpec(BODY, ("h0", "h"), sample=sample, chunk=50))
    np.testing.assert_array_equal(a.h0.values, b.h0.values)
    np.testing.assert_array_equal(a["fluid.kappa"].values, whole[:, 0])
    s = Sleigh.ellipse(2.0, 1.0, contact=(1.0, 0.3), angle=0.4, kappa=whole[3, 0], density=1.0)
    assert float(a.h0[3]) == s.h0


def test_points_the_analysis_refuses_are_marked_and_the_others_computed():
    # fin at the centre: Z, L1 ~ 1e-16, a period of ~1e17 s that the quadrature refuses
    spec = SweepSpec(BODY, ("h0", "period"), grid=(
        Axis("fin.angle", values=(0.0,)), Axis("fin.contact[0]", values=(-2.220446049250313e-16,
                                                                          1.0)),
        Axis("fin.contact[1]", values=(0.0,)), Axis("initial.energy_fraction", values=(0.5,)),
    ))  # fmt: skip
    ds = hydrosleigh.sweep(spec).squeeze()
    assert ds.status.values.tolist() == [2, 0]
    assert math.isnan(float(ds.period[0])) and float(ds.period[1]) > 0
    assert "refused" in ds.status.attrs["flag_meanings"]


# ---- backends, stores, resumption -------------------------------------------------------
@pytest.mark.slow
def test_serial_processes_and_dask_give_identical_datasets(tmp_path):
    spec = small_spec()
    memory = hydrosleigh.sweep(spec)
    for backend, fmt in (("serial", "zarr"), ("processes", "netcdf"), ("dask", "zarr")):
        got = hydrosleigh.sweep(spec, tmp_path / backend, backend=backend, workers=2, format=fmt)
        xr.testing.assert_identical(got.load(), memory)
        assert not (tmp_path / backend / "work.zarr").exists()


def test_finished_sweep_is_returned_again_and_other_specs_are_refused(tmp_path):
    spec = small_spec()
    first = hydrosleigh.sweep(spec, tmp_path / "o").load()
    calls = []
    again = hydrosleigh.sweep(spec, tmp_path / "o", progress=lambda d, t: calls.append(d))
    xr.testing.assert_identical(again.load(), first)
    assert calls == []  # nothing computed
    other = SweepSpec(BODY, ("h0",), grid=(Axis("fin.angle", values=(0.1,)),))
    with pytest.raises(FileExistsError, match="different sweep"):
        hydrosleigh.sweep(other, tmp_path / "o")
    with pytest.raises(FileExistsError, match=r"sweep\.zarr"):
        hydrosleigh.sweep(spec, tmp_path / "o", format="netcdf")
    replaced = hydrosleigh.sweep(other, tmp_path / "o", overwrite=True)
    assert replaced.sizes == {"fin.angle": 1}


def test_output_folder_rules(tmp_path):
    spec = small_spec()
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "notes.txt").write_text("mine")
    with pytest.raises(FileExistsError, match=r"holds notes\.txt, which a run does not write"):
        hydrosleigh.sweep(spec, tmp_path / "full")
    assert (tmp_path / "full" / "notes.txt").read_text() == "mine"
    with pytest.raises(FileExistsError, match="nothing to resume"):
        hydrosleigh.sweep(spec, tmp_path / "new", resume=True)
    (tmp_path / "file").write_text("x")
    with pytest.raises(FileExistsError, match="not a folder"):
        hydrosleigh.sweep(spec, tmp_path / "file")
    with pytest.raises(ValueError, match="not both"):
        hydrosleigh.sweep(spec, tmp_path / "o", overwrite=True, resume=True)


def test_interrupted_store_continues_with_only_the_missing_chunks(tmp_path):
    spec = small_spec()
    calls = tmp_path / "calls"
    with pytest.raises(SweepPointError, match="stop"):  # stop after two chunks
        hydrosleigh.sweep(spec, tmp_path / "o", compute=_stop_after_two(calls))
    assert (tmp_path / "o" / "work.zarr").exists()
    seen = []
    got = hydrosleigh.sweep(spec, tmp_path / "o", resume=True,
                            progress=lambda d, t: seen.append((d, t)))  # fmt: skip
    assert seen[0] == (2, 4) and seen[-1] == (4, 4)
    xr.testing.assert_identical(got.load(), hydrosleigh.sweep(spec))


def _stop_after_two(path: Path):
    from hydrosleigh.sweep import compute_chunk

    def compute(spec, index):
        if index >= 2:
            raise SweepPointError("stop")
        return compute_chunk(spec, index)

    return compute


@pytest.mark.slow
def test_sigkill_mid_sweep_then_rerun_loses_nothing(tmp_path):
    """A CLI sweep killed with SIGKILL part-way continues from its finished chunks, and the
    result equals an uninterrupted run."""
    (tmp_path / "sweep.toml").write_text(textwrap.dedent("""
        [sweep]
        quantities = ["h0", "h", "region", "period", "delta_theta", "delta_x", "planar_motion"]
        chunk = 20
        [sweep.grid]
        "fin.angle" = { start = 0.2, stop = 0.6, num = 8 }
        "initial.energy_fraction" = { start = 0.05, stop = 0.95, num = 60 }
    """) + RUN_TOML)  # fmt: skip
    out = tmp_path / "out"
    command = [sys.executable, "-c", CLI, "sweep", "sweep.toml", "--out", "out"]
    proc = subprocess.Popen(
        command, cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    chunk_files = out / "work.zarr" / "done" / "c"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(list(chunk_files.glob("*"))) < 3:
        assert proc.poll() is None, "the sweep finished before it could be killed"
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL
    finished = len(list(chunk_files.glob("*")))
    assert 3 <= finished < 24 and not (out / "sweep.zarr").exists()
    rerun = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert rerun.returncode == 0, rerun.stderr
    assert rerun.stderr == ""
    assert f"{24 - finished} computed now, {finished} already done" in rerun.stdout
    got = xr.open_zarr(out / "sweep.zarr", consolidated=False).load()
    xr.testing.assert_identical(got, hydrosleigh.sweep(load_sweep(tmp_path / "sweep.toml")))


CLI = (
    "import typer\nfrom hydrosleigh.cli.sweep import register\n"
    "app = typer.Typer(add_completion=False)\nregister(app)\napp()\n"
)


@pytest.mark.slow
@pytest.mark.parametrize("backend", ["processes", "dask"])
def test_a_dying_worker_loses_only_its_chunk(tmp_path, backend):
    spec = small_spec()
    got = hydrosleigh.sweep(spec, tmp_path / "o", backend=backend, workers=2,
                            compute=DieOnce(str(tmp_path), 2))  # fmt: skip
    xr.testing.assert_identical(got.load(), hydrosleigh.sweep(spec))
    assert (tmp_path / "died-2").exists()
    calls = sorted(int(c) for c in (tmp_path / "calls").read_text().split())
    assert calls.count(2) == 1 and set(calls) == {0, 1, 2, 3}  # chunk 2 retried once
    if backend == "processes":
        assert calls == [0, 1, 2, 3]  # no other chunk computed twice
    # (dask also recomputes a finished chunk whose result was still on the dead worker)


@pytest.mark.slow
def test_a_cancelled_dask_future_is_submitted_again(tmp_path):
    """A future that dask cancels (its result lost while being fetched) comes back from
    ``as_completed`` holding the error: its chunk is computed again, never written as data."""
    spec = small_spec()
    got = hydrosleigh.sweep(spec, tmp_path / "o", backend="dask", workers=2,
                            compute=CancelOnce(str(tmp_path), 2))  # fmt: skip
    assert (tmp_path / "cancelled-2").exists()
    xr.testing.assert_identical(got.load(), hydrosleigh.sweep(spec))


@pytest.mark.parametrize("workers", [1, 2, 3])
def test_each_worker_process_gets_its_share_of_the_cores_for_blas(workers):
    """A pool of a thread a core in each of several workers would oversubscribe the cores."""
    from hydrosleigh.sweep.backends import Processes

    got = {}
    pool = Processes(workers, retries=0)
    pool.run(blas_threads, None, range(2 * workers), lambda i, r: got.update({i: r["pools"]}))
    share = max(1, (os.cpu_count() or 1) // workers)
    assert sorted(got) == list(range(2 * workers))
    assert all(pools and max(pools) <= share for pools in got.values()), (share, got)


@pytest.mark.slow
def test_a_chunk_that_always_kills_its_worker_stops_the_sweep(tmp_path):
    with pytest.raises(WorkerLost, match="chunk 1 was lost 2 times"):
        hydrosleigh.sweep(small_spec(), tmp_path / "o", backend="processes", workers=2,
                          retries=1, compute=AlwaysDie(1))  # fmt: skip
    assert (tmp_path / "o" / "work.zarr").exists()  # the finished chunks are kept


@pytest.mark.slow
def test_ten_million_points_stream_in_bounded_memory(tmp_path):
    code = textwrap.dedent(f"""
        import re, sys
        from pathlib import Path
        import hydrosleigh
        from hydrosleigh.sweep import Axis, SweepSpec
        base = {TENSOR!r}
        spec = SweepSpec(base, ("h", "h0", "D"), grid=(
            Axis("initial.omega", start=-1, stop=1, num=4000),
            Axis("initial.v1", start=-1, stop=1, num=2500)))
        ds = hydrosleigh.sweep(spec, "out")
        print(ds.sizes["initial.omega"] * ds.sizes["initial.v1"], float(ds.h[123, 456]))
        # VmHWM: this process's own peak (ru_maxrss keeps the parent's across exec)
        print(re.search(r"VmHWM:\\s*(\\d+)", Path("/proc/self/status").read_text())[1])
    """)
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                         text=True, timeout=600)  # fmt: skip
    assert out.returncode == 0, out.stderr
    lines = out.stdout.split()
    assert int(lines[0]) == 10_000_000
    omega, v1 = np.linspace(-1, 1, 4000)[123], np.linspace(-1, 1, 2500)[456]
    assert float(lines[1]) == state_energy(Sleigh(**TENSOR["sleigh"]), omega, v1)
    peak_kib = int(lines[2])
    assert peak_kib < 2 * 2**20, f"peak resident memory {peak_kib / 2**20:.2f} GiB"


# ---- hostile input -----------------------------------------------------------------------
@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"grid": (Axis("fin.angle", values=(0.1,)),), "quantities": ()}, "quantities is empty"),
        ({"grid": (Axis("fin.angle", values=(0.1,)),), "quantities": ("h9",)}, "unknown quantity"),
        ({"grid": (), "quantities": ("h0",)}, "exactly one"),
        ({"grid": (Axis("initial.energy_fraction", values=(0.1,)),
                   Axis("initial.v1", values=(0.1,))), "quantities": ("h0",)}, "energy_fraction"),
        ({"grid": (Axis("fin.angle", values=(0.1,)), Axis("fin.angle", values=(0.2,))),
          "quantities": ("h0",)}, "swept twice"),
        ({"grid": (Axis("fin.angle", values=(0.1,)),), "quantities": ("h0",), "chunk": 0},
         "chunk must be >= 1"),
    ],
)  # fmt: skip
def test_bad_specs_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        SweepSpec(BODY, **kwargs)


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("fin.anglee", "unknown parameter"),
        ("fin.contact", r"fin.contact\[0\]"),
        ("run.t_final", "do not change"),
        ("initial.v2", "v2 = 0"),
        ("initial.x", "pose"),
        ("fin angle", "not of the form"),
        ("body.shape", "numbers"),
    ],
)
def test_unknown_or_meaningless_parameters_are_refused(name, message):
    with pytest.raises(ValueError, match=message):
        parse_parameter(name)


@pytest.mark.parametrize(
    ("axis", "message"),
    [
        ({"values": ()}, "empty"),
        ({"start": 0.0, "stop": 1.0, "num": 0}, "num must be >= 1"),
        ({"values": (0.1, 0.1)}, "distinct"),
        ({"start": 0.0, "stop": 1.0, "num": 5, "log": True}, "start, stop > 0"),
        ({"start": float("nan"), "stop": 1.0, "num": 3}, "finite"),
        ({"values": (0.1,), "num": 3}, "not both"),
        ({"start": 0.0, "stop": 1.0}, "all of start, stop, num"),
    ],
)
def test_bad_axes_are_refused(axis, message):
    with pytest.raises(ValueError, match=message):
        Axis("fin.angle", **axis)


@given(st.one_of(st.text(max_size=20), st.integers(), st.none(), st.lists(st.floats())))
def test_hypothesis_parameter_names_are_refused_or_known(name):
    try:
        parse_parameter(name)
    except (ValueError, TypeError) as exc:
        assert str(exc)
    else:
        assert name in PARAMETERS


@given(
    values=st.lists(st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.booleans(),
                              st.text(max_size=3), st.none()), max_size=4),
)  # fmt: skip
def test_hypothesis_axis_values_are_checked(values):
    try:
        axis = Axis("fin.angle", values=tuple(values))
    except (ValueError, TypeError) as exc:
        assert "fin.angle" in str(exc)
    else:
        assert all(math.isfinite(v) for v in axis.array()) and len(axis) == len(values) > 0


@given(st.dictionaries(st.sampled_from(["fin.angle", "body.B", "fluid.kappa", "initial.v1",
                                        "fin.contact[1]", "sleigh.Z"]),
                       st.floats(-1e300, 1e300), min_size=1, max_size=3))  # fmt: skip
def test_hypothesis_designs_are_refused_before_any_work_or_computed(values):
    spec = SweepSpec(BODY, ("h0", "region"), grid=tuple(Axis(k, values=(v,)) for k, v in
                                                        values.items()))  # fmt: skip
    calls = []
    try:
        ds = hydrosleigh.sweep(spec, progress=lambda d, t: calls.append(d))
    except (ValueError, TypeError) as exc:
        assert calls == [] and str(exc)
    except SweepPointError as exc:  # a value the model accepts but the analysis cannot do
        assert "sweep point 0" in str(exc)
    else:
        assert ds.region.dtype == np.int8 and int(ds.region.squeeze()) >= -1


def test_designs_the_model_refuses_are_named_before_any_work():
    spec = SweepSpec(BODY, ("h0",), grid=(Axis("body.B", values=(0.5, 3.0)),))
    with pytest.raises(ValueError, match=r"body.B = 3.0: \[body\] A must be >= B"):
        hydrosleigh.sweep(spec)
    combo = SweepSpec(BODY, ("h0",), grid=(Axis("body.A", values=(1.5, 3.0)),
                                           Axis("body.B", values=(1.0, 2.0))))  # fmt: skip
    with pytest.raises(ValueError, match=r"body.A = 1.5, body.B = 2.0"):
        hydrosleigh.sweep(combo)
    tensor = SweepSpec(BODY, ("h0",), grid=(Axis("sleigh.J", values=(1.0,)),))
    with pytest.raises(ValueError, match=r"\[sleigh\] goes with|give exactly one"):
        hydrosleigh.sweep(tensor)


def test_a_grid_too_large_for_the_disk_is_refused_before_any_work(tmp_path):
    huge = (Axis("initial.omega", start=-1, stop=1, num=10**7),
            Axis("initial.v1", start=-1, stop=1, num=10**7))  # fmt: skip
    spec = SweepSpec(TENSOR, ALL, grid=huge)
    with pytest.raises(ValueError, match=r"needs about .* GiB on disk"):
        hydrosleigh.sweep(spec, tmp_path / "o")
    assert not (tmp_path / "o").exists()


def test_a_scheduler_that_does_not_answer_is_refused(tmp_path):
    t0 = time.monotonic()
    with pytest.raises(ValueError, match=r"no dask scheduler answers at tcp://127\.0\.0\.1:9"):
        hydrosleigh.sweep(small_spec(), tmp_path / "o", backend="dask",
                          scheduler="tcp://127.0.0.1:9", timeout=1.0)  # fmt: skip
    assert time.monotonic() - t0 < 30
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    ("kwargs", "error"),
    [
        ({"backend": "threads"}, ValueError),
        ({"workers": 0}, ValueError),
        ({"workers": 1.5}, TypeError),
        ({"scheduler": "tcp://x:1"}, ValueError),
        ({"timeout": -1.0}, ValueError),
        ({"format": "csv"}, ValueError),
        ({"progress": "yes"}, TypeError),
        ({"resume": True}, ValueError),
    ],
)
def test_bad_run_options_are_refused(kwargs, error):
    with pytest.raises(error):
        hydrosleigh.sweep(small_spec(), **kwargs)


# ---- SWEEP.toml --------------------------------------------------------------------------
SWEEP_TOML = """
[sweep]
config = "run.toml"
quantities = ["h0", "region"]
[sweep.grid]
"fin.angle" = { start = 0.0, stop = 1.0, num = 3 }
"initial.v1" = [0.1, 0.3]
"""
RUN_TOML = """
[body]
shape = "ellipse"
A = 2.0
B = 1.0
density = 1.0
[fin]
contact = [1.0, 0.3]
angle = 0.4
[fluid]
rho = 1.0
kappa = -1.5
[initial]
omega = 0.0
v1 = 0.1
"""


def test_sweep_toml_reads_a_grid_over_a_config_file(tmp_path):
    (tmp_path / "run.toml").write_text(RUN_TOML)
    (tmp_path / "s.toml").write_text(SWEEP_TOML)
    spec = load_sweep(tmp_path / "s.toml")
    assert spec.parameters == ("fin.angle", "initial.v1") and spec.shape == (3, 2)
    np.testing.assert_array_equal(spec.grid[0].array(), np.linspace(0.0, 1.0, 3))
    inline = load_sweep_text(SWEEP_TOML.replace('config = "run.toml"\n', "") + RUN_TOML)
    assert inline.digest == spec.digest


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[sweep]\nquantities = ['h0']\n", "exactly one of"),
        ("[body]\nA = 1\n", r"missing table \[sweep\]"),
        ("[sweep]\nquantities = ['h0']\nfoo = 1\n[sweep.grid]\n'fin.angle' = [0.1]\n",
         r"unknown key \[sweep\] foo"),
        ("[sweep]\nquantities = ['h0']\n[sweep.grid]\n", "empty"),
        ("[sweep]\nquantities = ['h0']\n[sweep.grid]\n'fin.angle' = 0.1\n", "list of values"),
        ("[sweep]\nquantities = ['h0']\n[sweep.grid]\n'fin.angle' = {start=0, stop=1, n=3}\n",
         "unknown key"),
        ("[sweep]\nquantities = ['h0']\n[sweep.sample]\n'fin.angle' = [0, 1]\n", "count"),
        ("[sweep]\nquantities = ['h0']\n[sweep.sample]\ncount = 5\n'fin.angle' = [1, 0]\n",
         "low < high"),
        ("[sweep]\nquantities = 'h0'\n[sweep.grid]\n'fin.angle' = [0.1]\n", "list of names"),
        ("[sweep\n", "invalid TOML"),
    ],
)  # fmt: skip
def test_bad_sweep_toml_is_refused_naming_the_key(text, message):
    with pytest.raises(ConfigError, match=message):
        load_sweep_text(text)


# ---- command line ------------------------------------------------------------------------
def _app():
    import typer

    from hydrosleigh.cli.sweep import register

    app = typer.Typer(add_completion=False)
    register(app)
    return app


def test_cli_sweep_writes_the_dataset_and_reports_chunks(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("run.toml").write_text(RUN_TOML)
    Path("s.toml").write_text(SWEEP_TOML)
    result = CliRunner().invoke(_app(), ["sweep", "s.toml", "--out", "o", "--format", "netcdf"])
    assert result.exit_code == 0, result.output
    assert "1 computed now, 0 already done" in result.output
    ds = xr.open_dataset(tmp_path / "o" / "sweep.nc").load()
    assert ds.sizes == {"fin.angle": 3, "initial.v1": 2}


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["missing.toml", "--out", "o"], "No such file"),
        (["s.toml", "--out", "o", "--scheduler", "tcp://127.0.0.1:9"], "dask backend"),
        (["s.toml", "--out", "o", "--backend", "dask", "--scheduler", "tcp://127.0.0.1:9",
          "--timeout", "0.5"], "no dask scheduler answers"),
        (["s.toml", "--out", "o", "--resume"], "nothing to resume"),
        (["bad.toml", "--out", "o"], "unknown quantity"),
    ],
)  # fmt: skip
def test_cli_sweep_refusals_are_one_line_exit_2(tmp_path, monkeypatch, args, message):
    monkeypatch.chdir(tmp_path)
    Path("run.toml").write_text(RUN_TOML)
    Path("s.toml").write_text(SWEEP_TOML)
    Path("bad.toml").write_text(SWEEP_TOML.replace('"region"', '"regionn"'))
    result = CliRunner().invoke(_app(), ["sweep", *args])
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and message in lines[0]
    assert not (tmp_path / "o").exists()


def test_core_imports_no_sweep_dependency_and_the_package_is_callable():
    code = (
        "import sys, hydrosleigh, hydrosleigh.analysis, hydrosleigh.io\n"
        "print([m for m in ('xarray', 'dask', 'distributed', 'zarr') if m in sys.modules])\n"
        "import hydrosleigh.sweep\nprint(callable(hydrosleigh.sweep))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, env={**os.environ, "PYTHONWARNINGS": "error"})  # fmt: skip
    assert out.stdout.split("\n")[:2] == ["[]", "True"]
