"""The contract under hostile input, continued (issue 13, part 3): the commands and API entry
points added since ``tests/test_contract.py`` was written (``added-mass``, ``flow``,
``reproduce``, ``animate``, ``ensemble``, ``sweep``, ``atlas``, the shapes and the analysis
functions), one class of failure at a time.

The classes: files that are not regular files (a FIFO, ``/dev/zero``, a folder); ``.npy``
files that are not arrays of real numbers (``.npz``, pickles, bool, complex, strings,
datetimes, structures); bodies the flow solver cannot converge and geometry it cannot resolve;
memory estimated before it is taken; work budgets (``--max-points``, ``--max-frames``);
strings where numbers belong; messages that name the key or the parameter; and two silent
acceptances. The contract is that of ``tests/test_contract.py`` (its helpers are reused):
one ``error:`` line on stderr, exit 1 (a failed run) or 2 (bad input), nothing on disk; the
API raises ``ValueError``/``TypeError`` naming the parameter.

The generated tests run ``HYDROSLEIGH_FUZZ_EXAMPLES`` examples each (default 30, as in
``tests/test_contract.py``; e.g. 1000 for the long profile).
"""

from __future__ import annotations

import copy
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path
from unittest import mock

import numpy as np
import pytest
from conftest import REFERENCE
from hypothesis import given
from hypothesis import strategies as st
from test_config import body_doc, to_toml
from test_contract import FUZZ, error_line, left_on_disk, outcome, runner, values

from hydrosleigh import Sleigh, State
from hydrosleigh import _validate as check
from hydrosleigh.analysis import (
    analyze,
    delta_theta,
    energies_with_rotation,
    energy_for_delta_theta,
    equilibria,
    exact_solution,
    limit_circles,
    linearization,
    monodromy,
    period,
    regime,
    region,
    region_labels,
    state_at_energy,
    state_energy,
    zero_circulation_distance,
)
from hydrosleigh.cli import app
from hydrosleigh.integrate import EnsembleError, WorkBudgetError, ensemble
from hydrosleigh.io import EXAMPLE, ConfigError, load_config_text
from hydrosleigh.model import Body, fluid_coefficients
from hydrosleigh.shapes import Ellipse, FourierCurve, JoukowskiFoil, Naca4, Polygon
from hydrosleigh.sweep import Axis
from hydrosleigh.sweep.spec import MAX_POINTS

SLEIGH = EXAMPLE.replace("t_final = 50.0", "t_final = 2.0").replace("= 2001", "= 21")
FIN = """
density = 1.0
[fin]
contact = [0.1, 0.0]
angle = 0.05
[fluid]
rho = 1.0
kappa = 0.5
[initial]
omega = 0.02
v1 = 0.3
[run]
t_final = 2.0
samples = 21
"""


def body(lines: str) -> str:
    """A configuration of the body ``[body] lines`` with a fin, a fluid and a short run."""
    return f"[body]\n{lines}\n{FIN}"


UNSOLVABLE = [[math.cos(2 * math.pi * k / 20_000), math.sin(2 * math.pi * k / 20_000)]
              for k in range(20_000)]  # fmt: skip
"""A polygon of 20 000 vertices: its coarsest mesh (two panels a side) is past the flow
solver's memory budget, so it is refused at once, before meshing. (The ten-pointed star that
was here converges now, to an estimate of 2.6e-11 at 1920 nodes; so does a polygon of 300
vertices, and one of 10 000, on the fast multipole path.)"""


@contextmanager
def deadline(seconds: int = 60):
    """Fail (instead of hanging) if the block takes longer than ``seconds``: a read of a FIFO
    waits in ``open`` until SIGALRM interrupts it."""

    def expire(signum, frame):
        raise TimeoutError(f"still running after {seconds} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def command_line(command: str, config: Path, work: Path) -> list[str]:
    """A cheap valid command line of ``command`` on ``config``, writing into ``work``."""
    out = str(work / "out")
    return {
        "simulate": ["simulate", str(config), "--out", out],
        "analyze": ["analyze", str(config)],
        "added-mass": ["added-mass", str(config)],
        "flow": ["flow", str(config), "--out", out, "--resolution", "20"],
        "animate": ["animate", str(config), "--out", str(work / "a.gif"), "--frames", "2"],
        "ensemble": ["ensemble", str(config), "--initial", str(work / "y0.npy"), "--out",
                     str(work / "y.npy")],
        "atlas": ["atlas", str(config), "--out", out, "--resolution", "3"],
        "reproduce": ["reproduce", str(config), "--out", out],
        "sweep": ["sweep", str(work / "sweep.toml"), "--out", out],
    }[command]  # fmt: skip


def sweep_text(config: str, grid: str = '"initial.energy_fraction" = [0.2, 0.4]') -> str:
    return (f'[sweep]\nconfig = "{config}"\nquantities = ["h0", "h"]\n[sweep.grid]\n'
            f'"initial.angle" = [0.5]\n{grid}\n')  # fmt: skip


COMMANDS = ["simulate", "analyze", "added-mass", "flow", "animate", "ensemble", "atlas",
            "reproduce", "sweep"]  # fmt: skip
BODY_COMMANDS = ["simulate", "analyze", "added-mass", "flow", "animate", "ensemble"]


def make_special(path: Path, kind: str) -> None:
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "device":
        path.symlink_to("/dev/zero")
    else:
        path.mkdir()


# ---- files that are not regular files ------------------------------------------------------
@FUZZ
@given(
    command=st.sampled_from(COMMANDS),
    kind=st.sampled_from(["fifo", "device", "folder"]),
    which=st.sampled_from(["config", "points", "initial", "sweep config"]),
)
def test_a_fifo_a_device_or_a_folder_is_refused_before_it_is_read(command, kind, which):
    if which == "points" and command not in BODY_COMMANDS:
        which = "config"
    if which == "initial" and command != "ensemble":
        which = "config"
    if which == "sweep config" and command != "sweep":
        which = "config"
    with tempfile.TemporaryDirectory() as work:
        work = Path(work)
        config = work / "c.toml"
        if which == "points":
            config.write_text(body('shape = "points"\nfile = "pts.csv"'))
            make_special(work / "pts.csv", kind)
        elif which == "config" and command != "sweep":
            make_special(config, kind)
        else:
            config.write_text(SLEIGH)
        np.save(work / "y0.npy", np.zeros((2, 5)))
        if which == "initial":
            (work / "y0.npy").unlink()
            make_special(work / "y0.npy", kind)
        if command == "sweep":
            if which == "config":
                make_special(work / "sweep.toml", kind)
            else:
                (work / "sweep.toml").write_text(sweep_text("c.toml"))
                config.unlink()
                make_special(config, kind)
        before = left_on_disk(work)
        with deadline():
            result = runner.invoke(app, command_line(command, config, work))
        outcome(result)
        line = error_line(result)
        assert result.exit_code == 2 and "not a regular file" in line, line
        assert left_on_disk(work) == before


# ---- ensemble --initial: only .npy arrays of real numbers ----------------------------------
DTYPES = ["f8", "f4", "f2", "i8", "i4", "u2", "?", "c16", "U3", "S2", "M8[s]", "m8[s]", "O",
          [("a", "f8", (5,))], [("a", "f8"), ("b", "i4")]]  # fmt: skip


class _Opens:
    """Pickled, its ``__reduce__`` opens a file: proof that a pickle was loaded."""

    def __init__(self, path: str) -> None:
        self.path = path

    def __reduce__(self):
        return (open, (self.path, "w"))


@FUZZ
@given(
    dtype=st.sampled_from(DTYPES),
    shape=st.one_of(st.tuples(st.integers(0, 3), st.sampled_from([5, 6])),
                    st.lists(st.integers(0, 4), max_size=3).map(tuple)),
    container=st.sampled_from(["npy", "npy", "npy", "npz", "truncated", "text", "empty"]),
)  # fmt: skip
def test_ensemble_initial_is_a_real_npy_array_or_one_error_line(dtype, shape, container):
    with tempfile.TemporaryDirectory() as work:
        work = Path(work)
        (work / "c.toml").write_text(SLEIGH)
        marker = work / "unpickled"
        dt = np.dtype(dtype)
        if dt.hasobject:
            array = np.empty(shape, dtype=object)
            array[...] = _Opens(str(marker))
        else:
            array = np.zeros(shape, dtype=dt)
        path = work / "y0.npy"
        if container == "npz":
            with open(path, "wb") as f:
                np.savez(f, array)
        elif container == "text":
            path.write_text("0,0,0,0,0\n")
        elif container == "empty":
            path.write_bytes(b"")
        else:
            np.save(path, array, allow_pickle=True)
            if container == "truncated":
                path.write_bytes(path.read_bytes()[:-3])
        result = runner.invoke(app, command_line("ensemble", work / "c.toml", work))
        outcome(result)
        valid = (container == "npy" and dt.kind in "iuf" and dt.fields is None
                 and len(shape) == 2 and shape[1] in (5, 6))  # fmt: skip
        if valid:
            assert result.exit_code == 0 and result.stderr == "", result.output
            assert np.load(work / "y.npy").shape == (shape[0], 5)
        else:
            line = error_line(result)
            assert result.exit_code == 2 and "--initial" in line, line
            assert "y.npy" not in left_on_disk(work)
        assert not marker.exists()


def test_ensemble_names_the_npz_and_the_pickle(tmp_path):
    (tmp_path / "c.toml").write_text(SLEIGH)
    np.savez(tmp_path / "y0.npz", np.zeros((2, 5)))
    argv = ["ensemble", str(tmp_path / "c.toml"), "--out", str(tmp_path / "y.npy"), "--initial"]
    line = error_line(runner.invoke(app, [*argv, str(tmp_path / "y0.npz")]))
    assert "a .npz archive" in line
    marker = tmp_path / "unpickled"
    np.save(tmp_path / "p.npy", np.array([_Opens(str(marker))] * 5, dtype=object)[None],
            allow_pickle=True)  # fmt: skip
    line = error_line(runner.invoke(app, [*argv, str(tmp_path / "p.npy")]))
    assert "pickle" in line and not marker.exists()


# ---- bodies the solver cannot converge, geometry it cannot resolve --------------------------
def _convergence_case(command):
    marks = () if command in ("added-mass", "simulate") else (pytest.mark.slow,)
    return pytest.param(command, marks=marks, id=command)


@pytest.mark.parametrize("command", [_convergence_case(c) for c in COMMANDS])
def test_a_body_that_does_not_converge_is_a_failed_run_naming_the_option(tmp_path, command):
    (tmp_path / "c.toml").write_text(body(f'shape = "polygon"\nvertices = {UNSOLVABLE}'))
    (tmp_path / "sweep.toml").write_text(sweep_text("c.toml"))
    np.save(tmp_path / "y0.npy", np.zeros((2, 5)))
    before = left_on_disk(tmp_path)
    result = runner.invoke(app, command_line(command, tmp_path / "c.toml", tmp_path))
    line = error_line(result)
    assert result.exit_code == 1 and all(
        f"[body] {key}" in line for key in ("tolerance", "max_nodes", "nodes")), line  # fmt: skip
    assert left_on_disk(tmp_path) == before


@pytest.mark.parametrize(
    ("shape", "code", "needle"),
    [
        pytest.param('shape = "polygon"\nvertices = [[0.0, 0.0], [1e-150, 0.0], [1e-150, 1e-150],'
                     ' [0.0, 1e-150]]', 2, "[body] vertices: the body's size", id="scale-1e-150"),
        pytest.param('shape = "polygon"\nvertices = [[0.0, 0.0], [1.0, 0.0], [1.0, 1e-9], '
                     '[0.0, 1e-9]]', 2, "[body] vertices: the body is a sliver", id="sliver"),
        pytest.param('shape = "naca"\ndigits = "0012"\ntolerance = 1e-16', 2,
                     "[body] tolerance must be in [1e-14, 1)", id="tol-1e-16"),
        pytest.param('shape = "naca"\ndigits = "0012"\nchord = 1e-300', 2,
                     "[body] chord must be in [1e-50, 1e+50]", id="chord-1e-300"),
        # the budget runs out before the tolerance is met: a failed run naming the options
        pytest.param('shape = "naca"\ndigits = "0012"\ntolerance = 1e-14\nmax_nodes = 512', 1,
                     "[body] max_nodes", id="budget"),
        pytest.param('shape = "naca"\ndigits = "0012"\nmax_nodes = 16', 2,
                     "[body] max_nodes must be >= 32, got 16", id="max-nodes-16"),
        # no fixed cap on the nodes: the memory estimate refuses them, before any allocation
        pytest.param('shape = "naca"\ndigits = "0012"\nnodes = 100000000', 2,
                     "[body] nodes=100000000 needs about 1.22e+03 GB", id="nodes-1e8"),
        pytest.param(f'shape = "polygon"\nvertices = {UNSOLVABLE}', 1, "[body] tolerance",
                     id="many-vertices"),
        pytest.param('shape = "fourier"\nmodes = [["1", "1.0", "0.0"]]', 2,
                     "[body] modes[0][0] must be a real number, got str '1'", id="string-modes"),
    ],
)  # fmt: skip
def test_the_reported_shapes_are_named_errors(tmp_path, shape, code, needle):
    (tmp_path / "c.toml").write_text(body(shape))
    result = runner.invoke(app, ["added-mass", str(tmp_path / "c.toml")])
    line = error_line(result)
    assert result.exit_code == code and needle in line, line


@pytest.mark.slow
def test_a_thin_naca_section_solves_at_the_defaults(tmp_path):
    """NACA 0001 (1% thick, a trailing edge of 0.024 rad) was a failed run at the default
    tolerance (issue 14); the failed runs keep their cases above (``budget``,
    ``many-vertices``)."""
    (tmp_path / "c.toml").write_text(body('shape = "naca"\ndigits = "0001"'))
    result = runner.invoke(app, ["added-mass", str(tmp_path / "c.toml")])
    assert result.exit_code == 0, result.output
    assert "boundary nodes" in result.output and "error estimate" in result.output


@pytest.mark.slow
class _Solved(Exception):
    """Raised in place of the flow solver: the configuration was accepted up to it."""


def _no_solver(*args, **kwargs):
    raise _Solved


def _rectangle(scale: float, aspect: float) -> list[list[float]]:
    return [[0.0, 0.0], [scale, 0.0], [scale, scale * aspect], [0.0, scale * aspect]]


@FUZZ
@given(exponent=st.integers(-200, 200), thickness=st.integers(-12, 0))
def test_a_body_is_solved_only_at_a_size_and_thickness_it_can_have(exponent, thickness):
    """A rectangle ``10^e x 10^(e+t)``: refused, naming ``[body] vertices``, exactly when its
    size leaves [1e-50, 1e50] or its area is below 1e-4 size^2."""
    vertices = _rectangle(10.0**exponent, 10.0**thickness)
    text = body(f'shape = "polygon"\nvertices = {vertices}')
    aspect = 10.0**thickness
    size = 0.5 * 10.0**exponent * math.hypot(1.0, aspect)
    area_ratio = 4.0 * aspect / (1.0 + aspect * aspect)  # area / size^2
    with mock.patch("hydrosleigh.io.config.PotentialFlow", _no_solver):
        try:
            load_config_text(text)
        except _Solved:
            accepted = True
        except ConfigError as exc:
            assert str(exc).startswith("[body] vertices"), exc
            accepted = False
    if accepted:
        assert 1e-50 <= size <= 1e50 and area_ratio >= check.SLIVER
    if 1e-49 <= size <= 1e49 and area_ratio >= 2 * check.SLIVER:
        assert accepted


# ---- memory estimated before it is taken ---------------------------------------------------
def _peak_kib(argv: list[str], cwd: Path) -> tuple[int, str, int]:
    """Exit code, stderr and peak resident memory (KiB, ``VmHWM``: of this process alone,
    unlike ``ru_maxrss``, which keeps the parent's across ``exec``) of the CLI run in a fresh
    process."""
    code = ("import re, sys\nfrom pathlib import Path\nfrom typer.testing import CliRunner\n"
            "from hydrosleigh.cli import app\nr = CliRunner().invoke(app, sys.argv[1:])\n"
            "peak = re.search(r'VmHWM:\\s*(\\d+)', Path('/proc/self/status').read_text())[1]\n"
            "print(r.exit_code, peak)\nprint(r.stderr, end='')\n")  # fmt: skip
    proc = subprocess.run([sys.executable, "-c", code, *argv], cwd=cwd, capture_output=True,
                          text=True, timeout=300, check=True)  # fmt: skip
    first, _, stderr = proc.stdout.partition("\n")
    exit_code, peak = map(int, first.split())
    return exit_code, stderr, peak


def test_a_sparse_npy_is_refused_from_its_header(tmp_path):
    """A sparse 2.4 GB file whose header says (60 000 000, 5): refused with the estimate,
    without reading it (peak memory well below its size)."""
    (tmp_path / "c.toml").write_text(SLEIGH)
    with open(tmp_path / "y0.npy", "wb") as f:
        np.lib.format.write_array_header_1_0(
            f, {"descr": "<f8", "fortran_order": False, "shape": (60_000_000, 5)}
        )
        f.truncate(f.tell() + 60_000_000 * 5 * 8)
    code, stderr, peak = _peak_kib(command_line("ensemble", tmp_path / "c.toml", tmp_path),
                                   tmp_path)  # fmt: skip
    assert code == 2 and "300000000 numbers (2.24 GiB)" in stderr and "--samples" in stderr
    assert peak < 1_000_000, peak  # KiB: the file's data alone is 2.3 GiB


def test_a_million_point_outline_is_refused_from_its_size(tmp_path):
    t = np.linspace(0.0, 2 * np.pi, 1_000_000, endpoint=False)
    np.savetxt(tmp_path / "pts.csv", np.column_stack([np.cos(t), 0.5 * np.sin(t)]),
               delimiter=",", fmt="%.17g")  # fmt: skip
    (tmp_path / "c.toml").write_text(body('shape = "points"\nfile = "pts.csv"'))
    start = time.monotonic()
    line = error_line(runner.invoke(app, ["added-mass", str(tmp_path / "c.toml")]))
    assert "[body] file" in line and "bytes, more than the 2000000 bytes" in line, line
    assert time.monotonic() - start < 30


def test_too_many_rows_of_points_are_refused(tmp_path):
    rows = "\n".join(["0,0", "1,0", "1,1"] * 7000)  # small enough in bytes, 21 000 points
    (tmp_path / "pts.csv").write_text(rows)
    (tmp_path / "c.toml").write_text(body('shape = "points"\nfile = "pts.csv"'))
    line = error_line(runner.invoke(app, ["added-mass", str(tmp_path / "c.toml")]))
    assert "21000 points, more than 20000" in line


def test_ensemble_refuses_a_result_too_large_before_taking_its_memory():
    sl = Sleigh(**REFERENCE)
    y0 = np.zeros((1_000_000, 5))
    with pytest.raises(WorkBudgetError, match=r"5000000000 numbers \(37.3 GiB\).*max_values"):
        ensemble(sl, y0, 1.0, t_eval=np.linspace(0.0, 1.0, 1000))


@FUZZ
@given(rows=st.integers(0, 10**8), samples=st.sampled_from([0, 2, 10, 1000, 10**6]))
def test_ensemble_refuses_from_the_header_exactly_past_the_budget(rows, samples):
    from hydrosleigh.integrate._ensemble import MAX_VALUES

    with tempfile.TemporaryDirectory() as work:
        work = Path(work)
        (work / "c.toml").write_text(SLEIGH)
        with open(work / "y0.npy", "wb") as f:
            np.lib.format.write_array_header_1_0(
                f, {"descr": "<f8", "fortran_order": False, "shape": (rows, 5)}
            )
            f.truncate(f.tell() + rows * 5 * 8)  # sparse: zeros, states at rest
        argv = [*command_line("ensemble", work / "c.toml", work), "--samples", str(samples)]
        if rows * max(samples, 1) * 5 <= MAX_VALUES and rows > 1000:
            return  # a real run of many states: not for a fast test
        result = runner.invoke(app, argv)
        outcome(result)
        if rows * max(samples, 1) * 5 > MAX_VALUES:
            line = error_line(result)
            assert "numbers" in line and "split --initial or lower --samples" in line, line
        else:
            assert result.exit_code == 0, result.output


# ---- work budgets --------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["sweep", "NUM"], "100000000 points, about"),
        (["sweep", "COUNT"], "1000000000 points, about"),
        (["atlas", "CONFIG", "--resolution", "400"], "--resolution 400: the atlas has"),
        (["animate", "CONFIG", "--frames", "5000"], "--frames 5000 is about 1750 s"),
    ],
    ids=["axis-num-1e8", "sample-count-1e9", "atlas-400", "animate-5000"],
)
def test_the_reported_budgets_refuse_up_front(tmp_path, argv, needle):
    (tmp_path / "c.toml").write_text(SLEIGH)
    (tmp_path / "num.toml").write_text(
        sweep_text(
            "c.toml", '"initial.energy_fraction" = { start = 0.01, stop = 0.9, num = 100000000 }'
        )
    )
    (tmp_path / "count.toml").write_text(
        '[sweep]\nconfig = "c.toml"\nquantities = ["h0", "period"]\n[sweep.sample]\n'
        'count = 1000000000\n"initial.energy_fraction" = [0.01, 0.9]\n"initial.angle" = [0, 1]\n'
    )  # fmt: skip
    subs = {"NUM": str(tmp_path / "num.toml"), "COUNT": str(tmp_path / "count.toml"),
            "CONFIG": str(tmp_path / "c.toml")}  # fmt: skip
    out = tmp_path / ("a.gif" if argv[0] == "animate" else "out")
    start = time.monotonic()
    line = error_line(runner.invoke(app, [*(subs.get(a, a) for a in argv), "--out", str(out)]))
    option = "--max-frames" if argv[0] == "animate" else "--max-points"
    assert needle in line and f"raise {option}" in line, line
    assert time.monotonic() - start < 60  # minutes, or memory exhausted, before
    assert not out.exists()


@FUZZ
@given(nums=st.lists(st.one_of(st.integers(1, 4), st.integers(1, 10**9)), min_size=1,
                     max_size=3), data=st.data())  # fmt: skip
def test_a_sweep_runs_within_its_budget_and_is_refused_past_it(nums, data):
    size = math.prod(nums)
    high = size - 1 if size > 8 else 2 * size
    max_points = data.draw(st.integers(1, max(high, 1)), label="max_points")
    names = ["initial.energy_fraction", "fin.angle", "fin.contact[0]"][: len(nums)]
    grid = "\n".join(
        f'"{name}" = {{ start = {lo}, stop = {hi}, num = {num} }}'
        for name, num, (lo, hi) in zip(names, nums, [(0.1, 0.9), (0.1, 0.5), (0.2, 0.6)],
                                       strict=False)
    )  # fmt: skip
    with tempfile.TemporaryDirectory() as work:
        work = Path(work)
        doc = body_doc()
        doc["initial"] = {"omega": 0.3, "v1": 0.8}
        (work / "c.toml").write_text(to_toml(doc))
        (work / "sweep.toml").write_text(
            f'[sweep]\nconfig = "c.toml"\nquantities = ["h0", "h"]\n[sweep.grid]\n{grid}\n'
        )
        argv = [*command_line("sweep", work / "c.toml", work), "--max-points", str(max_points)]
        result = runner.invoke(app, argv)
        outcome(result)
        if size > MAX_POINTS:  # the spec's own limit, before any budget
            assert f"has {size} points, more than {MAX_POINTS}" in error_line(result)
        elif size > max_points:
            line = error_line(result)
            assert f"has {size} points, about" in line and "raise --max-points" in line, line
            assert "out" not in left_on_disk(work)
        else:
            assert result.exit_code == 0, result.output


@FUZZ
@given(
    start=st.floats(-1e300, 1e300), gap=st.one_of(st.floats(0.0, 1e-10), st.floats(0.0, 10.0)),
    num=st.integers(2, 3000), log=st.booleans(),
)  # fmt: skip
def test_an_axis_is_checked_without_computing_it_and_its_points_are_distinct(start, gap, num,
                                                                              log):  # fmt: skip
    stop = start + gap * max(abs(start), 1.0)
    if log:
        start, stop = abs(start) or 1.0, abs(stop) or 2.0
    try:
        axis = Axis("fin.angle", start=start, stop=stop, num=num, log=log)
    except ValueError as exc:
        assert "axis fin.angle" in str(exc), exc
        return
    values_ = axis.array()
    assert values_.size == num and np.all(np.diff(values_) != 0.0)


# ---- strings, booleans and hostile numbers where numbers belong: named by key -------------
SHAPE_KEYS = {
    "ellipse": {"A": 2.0, "B": 1.0},
    "polygon": {"vertices": [[0.0, 0.0], [2.0, 0.0], [1.0, 1.0]]},
    "fourier": {"modes": [[1, 1.0, 0.0], [-1, 0.2, 0.0]]},
    "joukowski": {"centre": [-0.1, 0.1], "scale": 1.0},
    "naca": {"digits": "2412", "chord": 1.0},
}


def _in_toml(value) -> bool:
    """Whether ``to_toml`` writes ``value`` as valid TOML (its strings escape characters
    beyond the BMP as JSON surrogate pairs, which TOML refuses)."""
    return not isinstance(value, str) or all(ord(c) < 0xD800 for c in value)


@st.composite
def body_edits(draw):
    """A body configuration with one entry (a key, or a cell of its rows or pair) made hostile,
    and the name the refusal must carry."""
    shape = draw(st.sampled_from(sorted(SHAPE_KEYS)))
    doc = body_doc()
    doc["body"] = {"shape": shape, **copy.deepcopy(SHAPE_KEYS[shape]), "density": 1.0,
                   "tolerance": 1e-10, "max_nodes": 4096}  # fmt: skip
    table = draw(st.sampled_from(["body", "body", "body", "fin", "fluid"]))
    key = draw(st.sampled_from(sorted(k for k in doc[table] if k != "shape")))
    value = draw(st.one_of(st.text(max_size=3), st.booleans(), values).filter(_in_toml))
    current = doc[table][key]
    if isinstance(current, list):
        i = draw(st.integers(0, len(current) - 1))
        if isinstance(current[i], list):
            j = draw(st.integers(0, len(current[i]) - 1))
            current[i][j] = value
            return doc, (f"[{table}] {key}[{i}][{j}]", f"[{table}] {key}", key)
        current[i] = value
        return doc, (f"[{table}] {key}[{i}]", f"[{table}] {key}", key)
    doc[table][key] = value
    names = [f"[{table}] {key}", f"[body] {', '.join(SHAPE_KEYS[shape])}", key]
    if table == "body":  # the sleigh's tensor, refused, names what it comes from
        names += ["and the shape"]
    if key == "density":  # the body's mass and inertia come from it
        names += ["mass", "inertia"]
    if table == "fluid" and key == "rho":
        names += ["rho"]
    return doc, tuple(names)


@FUZZ
@given(edit=body_edits())
def test_a_hostile_entry_of_a_body_is_refused_by_its_key(edit):
    doc, names = edit
    with mock.patch("hydrosleigh.io.config.PotentialFlow", _no_solver):
        try:
            load_config_text(to_toml(doc))
        except _Solved:
            return  # a valid body, up to the flow solver
        except ConfigError as exc:
            assert any(n in str(exc) for n in names), (names, str(exc))
            return
    # an ellipse solved in closed form: accepted, so every entry was a valid number


def test_a_body_lighter_than_rounding_is_refused(tmp_path):
    text = to_toml({**body_doc(), "body": {"shape": "ellipse", "A": 2.0, "B": 1.0,
                                           "mass": 1e-300, "inertia": 1.0}})  # fmt: skip
    (tmp_path / "c.toml").write_text(text)
    line = error_line(runner.invoke(app, ["simulate", str(tmp_path / "c.toml"), "--out",
                                          str(tmp_path / "out")]))  # fmt: skip
    assert "the body's mass=1e-300 is below eps" in line and "give mass >=" in line
    assert left_on_disk(tmp_path) == ["c.toml"]


# ---- the API: each refusal names the parameter ---------------------------------------------
REF = Sleigh(**REFERENCE)


@pytest.mark.parametrize(
    ("call", "error", "needle"),
    [
        (lambda: Sleigh.ellipse(2.0, 1.0, density=1e300), ValueError, "density=1e+300"),
        (lambda: region(REF, State(1.0, 0.2, v2=0.5)), ValueError, "v2"),
        (lambda: regime(REF, "0.1"), TypeError, "h must be a real number"),
        (lambda: period(REF, 0.1j), TypeError, "h must be real"),
        (lambda: state_at_energy(REF, 0.1, math.inf), ValueError, "angle must be finite"),
        (lambda: linearization(REF, math.nan, 0.2), ValueError, "omega must be finite"),
        (lambda: region(REF, (1e300, 0.5)), ValueError, "omega, v1 are too large"),
        (lambda: region_labels(REF, [1e300], 0.2), ValueError, "omega, v1 must be finite"),
        (lambda: energy_for_delta_theta(REF, 1j), TypeError, "target must be real"),
        (lambda: energies_with_rotation(REF, 0.25, delta=0.01, count=3.0), TypeError,
         "count must be an integer"),
        (lambda: zero_circulation_distance(None), TypeError, "sleigh must be a hydrosleigh"),
        (lambda: Naca4("2412", 1e-300), ValueError, "chord must be in"),
        (lambda: JoukowskiFoil(10**400, 1.0), ValueError, "centre must be finite"),
        (lambda: FourierCurve([[1, 10**400, 0]]), TypeError, "modes"),
        (lambda: Sleigh.ellipse(2.0, 1.0, mass=1.0, inertia=1.0, centre_of_mass=(1e300, 0.0)),
         ValueError, "centre_of_mass="),
        (lambda: fluid_coefficients(Ellipse(2.0, 1.0), tol=1e-16), ValueError, "tol must be"),
        (lambda: fluid_coefficients(Ellipse(2.0, 1.0), nodes=10**400), ValueError, "nodes must"),
        (lambda: fluid_coefficients(Polygon(UNSOLVABLE), flow="solved"), TypeError, "flow must be"),
        (lambda: Body(Polygon(np.array(_rectangle(1e-150, 1.0))), 1.0, 1.0), ValueError,
         "shape: the body's size"),
    ],
    ids=["ellipse-density", "region-v2", "regime-str", "period-complex", "angle-inf",
         "linearization-nan", "region-huge", "labels-huge", "target-complex", "count-float",
         "sleigh-none", "chord-tiny", "centre-huge-int", "modes-huge-int", "com-huge",
         "tol-below-floor", "nodes-huge", "flow-str", "body-1e-150"],
)  # fmt: skip
def test_the_probed_api_cases_raise_the_right_kind_by_name(call, error, needle):
    with pytest.raises(error) as info:
        call()
    assert needle in str(info.value), info.value


ENTRY_POINTS = {
    "regime": (lambda v: regime(REF, v), ("h",)),
    "equilibria": (lambda v: equilibria(REF, v), ("h",)),
    "state_at_energy.h": (lambda v: state_at_energy(REF, v, 0.3), ("h",)),
    "state_at_energy.angle": (lambda v: state_at_energy(REF, 0.1, v), ("angle", "omega")),
    "state_energy": (lambda v: state_energy(REF, v, 0.3), ("omega",)),
    "linearization": (lambda v: linearization(REF, 0.2, v), ("v1",)),
    "period": (lambda v: period(REF, v), ("h",)),
    "delta_theta": (lambda v: delta_theta(REF, [0.1, v]), ("h",)),
    "region": (lambda v: region(REF, (v, 0.5)), ("omega",)),
    "region_labels": (lambda v: region_labels(REF, [0.1, v], 0.5), ("omega",)),
    "analyze": (lambda v: analyze(REF, (0.3, v)), ("v1", "h")),
    "monodromy": (lambda v: monodromy(REF, (v, 0.1)), ("omega", "h")),
    "limit_circles": (lambda v: limit_circles(REF, (v, 2.0)), ("omega", "h")),
    "exact_solution": (lambda v: exact_solution(REF, (0.1, v)), ("v1",)),
    "energy_for_delta_theta": (lambda v: energy_for_delta_theta(REF, v), ("target",)),
    "energies_with_rotation.delta": (lambda v: energies_with_rotation(REF, 0.25, delta=v),
                                     ("delta",)),
    "energies_with_rotation.count": (
        lambda v: energies_with_rotation(REF, 0.25, delta=0.01, count=v), ("count",)),
    "energies_with_rotation.rotation": (lambda v: energies_with_rotation(REF, v, delta=0.01),
                                        ("rotation",)),
    "ellipse.density": (lambda v: Sleigh.ellipse(2.0, 1.0, density=v), ("density",)),
    "ellipse.mass": (lambda v: Sleigh.ellipse(2.0, 1.0, mass=v, inertia=1.0), ("mass",)),
    "ellipse.inertia": (lambda v: Sleigh.ellipse(2.0, 1.0, mass=1.0, inertia=v), ("inertia",)),
    "naca.chord": (lambda v: Naca4("0012", v), ("chord",)),
    "joukowski.scale": (lambda v: JoukowskiFoil(-0.1 + 0.1j, v), ("scale",)),
    "joukowski.centre": (lambda v: JoukowskiFoil(v, 1.0), ("centre",)),
    "fourier.modes": (lambda v: FourierCurve([[1, 1.0, 0.0], [-1, v, 0.0]]), ("modes",)),
    "fluid_coefficients.tol": (lambda v: fluid_coefficients(Ellipse(2.0, 1.0), tol=v),
                               ("tol",)),
    "fluid_coefficients.nodes": (lambda v: fluid_coefficients(Ellipse(2.0, 1.0), nodes=v),
                                 ("nodes",)),
    "ensemble.t_final": (lambda v: ensemble(REF, np.zeros((1, 5)), v), ("t_final",)),
    "ensemble.max_values": (lambda v: ensemble(REF, np.zeros((1, 5)), 1.0, max_values=v),
                            ("max_values",)),
}  # fmt: skip


@FUZZ
@given(entry=st.sampled_from(sorted(ENTRY_POINTS)),
       value=st.one_of(values, st.none(), st.complex_numbers(max_magnitude=2.0)))  # fmt: skip
def test_generated_api_arguments_return_or_are_refused_by_name(entry, value):
    call, names = ENTRY_POINTS[entry]
    try:
        call(value)
    except (ValueError, TypeError) as exc:
        assert any(n in str(exc) for n in names), (entry, value, str(exc))
    except EnsembleError:  # a huge t_final: max_steps reached, a failed run
        assert entry == "ensemble.t_final", entry


# ---- every new command on generated command lines -----------------------------------------
TOKENS = ["--out", "-o", "OUT", "OUT", "CONFIG", "CONFIG", "--overwrite", "--json", "--solve",
          "--resolution", "--frames", "--fps", "--samples", "--initial", "Y0", "--system",
          "--max-points", "--max-frames", "--fraction", "--backend", "--format", "0", "-1",
          "2", "3", "20", "0.5", "1e9", "99999999999999999999999", "nan", "", "--", "-x",
          "--help"]  # fmt: skip


@pytest.mark.slow
@FUZZ
@given(command=st.sampled_from([c for c in COMMANDS if c != "reproduce"]),
       argv=st.lists(st.sampled_from(TOKENS), max_size=5), keep=st.booleans())  # fmt: skip
def test_generated_command_lines_of_the_new_commands_keep_the_contract(command, argv, keep):
    """A cheap valid command line (kept, with the generated tokens appended) or the tokens
    alone; ``reproduce`` is left out (every valid run draws all the paper's figures)."""
    with tempfile.TemporaryDirectory() as work:
        work = Path(work)
        config = work / "c.toml"
        config.write_text(body('shape = "ellipse"\nA = 2.0\nB = 1.0') if command in (
            "added-mass", "flow") else SLEIGH)  # fmt: skip
        (work / "sweep.toml").write_text(sweep_text("c.toml"))
        np.save(work / "y0.npy", np.zeros((2, 5)))
        subs = {"OUT": str(work / "out"), "CONFIG": str(config), "Y0": str(work / "y0.npy")}
        base = command_line(command, config, work) if keep else [command]
        before = set(left_on_disk(work))
        result = runner.invoke(app, [*base, *(subs.get(a, a) for a in argv)])
        outcome(result)
        if result.exit_code == 0:
            assert result.stderr == "", result.stderr
        else:
            error_line(result)
            assert set(left_on_disk(work)) == before
