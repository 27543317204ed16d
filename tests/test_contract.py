"""The contract under hostile input (issue 9): generated configurations, command lines and
API calls, each class of failure asserted as a class.

The contract: a command exits 0 with its output and nothing on stderr, or exits 1 (a failed
run) or 2 (bad input, usage) with exactly one line ``error: ...`` on stderr, no traceback,
no ``internal error`` and nothing left on disk; an API call returns a valid result or raises
``ValueError``/``TypeError`` naming a parameter (or ``IntegrationError``); no warning escapes
(pytest turns warnings into errors).

The generated tests run ``HYDROSLEIGH_FUZZ_EXAMPLES`` examples each (default 30;
derandomised when ``CI`` is set, like every hypothesis test here); set it to e.g. 1000 for a
long local run. ``--hypothesis-show-statistics`` prints what ran.
"""

from __future__ import annotations

import json
import math
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import REFERENCE, sleighs
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from test_config import body_doc, tensor_doc, to_toml
from typer.testing import CliRunner

from hydrosleigh import Sleigh, State, simulate
from hydrosleigh.cli import app
from hydrosleigh.integrate import IntegrationError, Trajectory
from hydrosleigh.io import EXAMPLE, ConfigError, load_config_text, output_folder

FUZZ = settings(
    max_examples=int(os.environ.get("HYDROSLEIGH_FUZZ_EXAMPLES", "30")),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
BOUNDS = ["--max-steps", "5000", "--max-samples", "5000"]
"""Every generated simulation runs under a small budget, so that none takes long."""

RUN_FILES = ["summary.json", "trajectory.csv", "trajectory.png"]
runner = CliRunner()

# ---- hostile values ----------------------------------------------------------------------
SPECIAL = [
    0.0, -0.0, 1.0, -1.0, 0.5, 5e-324, 1e-310, 2.2250738585072014e-308, 1e-200, 1e-154,
    1e-20, 1e-12, 1e12, 1e150, -9e149, 1e154, 1e200, 1e300, 1.7976931348623157e308,
    math.inf, -math.inf, math.nan,
]  # fmt: skip
numbers = st.one_of(
    st.sampled_from(SPECIAL),
    st.floats(-3.0, 3.0),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-(2**70), 2**70),
    st.sampled_from([10**400, 2**63 - 1, 10**12, 2, 1]),
)
junk = st.one_of(st.text(max_size=4), st.booleans(), st.lists(st.floats(-2.0, 2.0), max_size=3))
values = st.one_of(numbers, numbers, numbers, junk)
KEYS = {
    "sleigh": ["J", "M", "L1", "L2", "Z", "rho", "alpha", "N", "beta", "kappa"],
    "body": ["shape", "A", "B", "density", "mass", "inertia", "centre_of_mass"],
    "fin": ["contact", "angle"],
    "fluid": ["rho", "kappa"],
    "initial": ["omega", "v1", "theta", "x", "y", "v2"],
    "run": ["t_final", "samples", "rtol", "atol"],
}
PARAMETERS = sorted({k for keys in KEYS.values() for k in keys} | {
    "sleigh", "initial", "t_span", "t_eval", "rtol", "atol", "max_step", "max_steps",
    "max_samples", "system", "method", "events", "dense_output", "progress", "text",
    "tensor", "D", "E", "h0", "h1", "h2", "energy",
})  # fmt: skip


@st.composite
def documents(draw) -> dict:
    """A valid short configuration (either form) with up to three hostile edits."""
    doc = draw(st.sampled_from([tensor_doc, body_doc]))()
    doc["run"] = {"t_final": 2.0, "samples": 21}
    for _ in range(draw(st.sampled_from([0, 0, 1, 1, 2, 3]))):
        kind = draw(st.sampled_from(["set", "set", "set", "set", "drop", "unknown", "table"]))
        table = draw(st.sampled_from(sorted(doc)))
        if kind == "set" and isinstance(doc[table], dict):
            doc[table][draw(st.sampled_from(KEYS.get(table, ["x"])))] = draw(values)
        elif kind == "drop" and isinstance(doc[table], dict) and doc[table]:
            del doc[table][draw(st.sampled_from(sorted(doc[table])))]
        elif kind == "unknown" and isinstance(doc[table], dict):
            doc[table][draw(st.sampled_from(["tfinal", "j", "speed"]))] = draw(values)
        elif kind == "table":
            name = draw(st.sampled_from([*KEYS, "solver"]))
            doc[name] = draw(st.sampled_from([{}, {"a": 1.0}, 3.0]))
    return doc


def error_line(result) -> str:
    """The contract of a failure: exit 1 or 2, one ``error:`` line, nothing on stdout."""
    assert result.exit_code in (1, 2), (result.exit_code, result.output, result.exception)
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error: ") and "internal error" not in lines[0], lines[0]
    assert "Traceback" not in result.output
    assert result.stdout == ""
    return lines[0]


def outcome(result) -> None:
    """Count the outcome for ``--hypothesis-show-statistics``: exit code and error kind."""
    kind = ""
    if result.exit_code:
        kind = re.sub(r"[-+]?\d[\d.e+-]*|'[^']*'|/\S+|\[\w+\] ", "", result.stderr)[7:40]
    event(f"exit {result.exit_code} {kind}".strip())


def left_on_disk(folder: Path) -> list[str]:
    return sorted(os.listdir(folder))


# ---- configurations through the CLI (in-process) -----------------------------------------
@FUZZ
@given(doc=documents(), method=st.sampled_from(["DOP853", "RK45", "exact", "LSODA"]))
def test_generated_configs_keep_the_simulate_contract(doc, method):
    with tempfile.TemporaryDirectory() as work:
        work = Path(work)
        (work / "c.toml").write_text(to_toml(doc))
        out = work / "out"
        result = runner.invoke(
            app, ["simulate", str(work / "c.toml"), "--out", str(out), "--method", method, *BOUNDS]
        )
        outcome(result)
        if result.exit_code == 0:
            assert result.stderr == "", result.stderr
            assert left_on_disk(out) == RUN_FILES
            summary = json.loads((out / "summary.json").read_text())
            assert summary["integrator"]["method"] == method
            data = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1, ndmin=2)
            assert data.shape[1] == 6 and np.all(np.isfinite(data))
            assert left_on_disk(work) == ["c.toml", "out"]
        else:
            error_line(result)
            assert left_on_disk(work) == ["c.toml"]


@FUZZ
@given(doc=documents())
def test_generated_configs_keep_the_analyze_contract(doc):
    with tempfile.TemporaryDirectory() as work:
        path = Path(work) / "c.toml"
        path.write_text(to_toml(doc))
        result = runner.invoke(app, ["analyze", str(path), "--json"])
        outcome(result)
        if result.exit_code == 0:
            assert result.stderr == ""
            assert isinstance(json.loads(result.stdout), dict)
        else:
            error_line(result)
        assert left_on_disk(Path(work)) == ["c.toml"]


COMMANDS = ["simulate", "simulate", "simulate", "analyze", "analyze", "cite", "swim", "swim",
            "explore", "bogus", "--help"]  # fmt: skip
TOKENS = [
    "--example", "--example", "--out", "-o", "OUT", "OUT", "OUT", "--overwrite", "--system",
    "--method", "--netcdf", "--json", "--max-steps", "--max-samples", "--no-progress", "CONFIG",
    "CONFIG", "CONFIG", "reduced", "constrained", "exact", "RK45", "foo", "0", "-1", "1.5",
    "99999999999999999999999", "--", "-x", "", "--help", "--sweep", "--max-iterations", "51",
]  # fmt: skip
WRITES = {"swim": ["cycle.png", "path.png", "swim.json"], "explore": None}
"""What a successful run leaves in OUT (``None``: OUT is one file), beside ``RUN_FILES``."""


@FUZZ
@given(
    command=st.sampled_from(COMMANDS),
    argv=st.lists(st.sampled_from(TOKENS), max_size=6),
)
def test_generated_command_lines_keep_the_contract(command, argv):
    with tempfile.TemporaryDirectory() as work:
        work = Path(work)
        config = work / "c.toml"
        config.write_text(EXAMPLE.replace("t_final = 50.0", "t_final = 2.0"))
        subs = {"OUT": str(work / "out"), "CONFIG": str(config)}
        result = runner.invoke(app, [command, *(subs.get(a, a) for a in argv)])
        outcome(result)
        if result.exit_code == 0:
            assert result.stderr == "", result.stderr
        else:
            error_line(result)
        made = [n for n in left_on_disk(work) if n != "c.toml"]
        assert made in ([], ["out"])
        if made:
            assert result.exit_code == 0
            files = WRITES.get(command, RUN_FILES)
            if files is None:
                assert (work / "out").is_file()
            else:
                assert set(files) <= set(left_on_disk(work / "out"))


# ---- the API -----------------------------------------------------------------------------
def names_a_parameter(exc: Exception) -> bool:
    return any(re.search(rf"(?<![A-Za-z_]){re.escape(n)}(?![A-Za-z_])", str(exc))
               for n in PARAMETERS)  # fmt: skip


@FUZZ
@given(
    params=st.fixed_dictionaries({k: st.one_of(st.just(v), values) for k, v in REFERENCE.items()})
)
def test_sleigh_is_built_valid_or_refused_by_name(params):
    try:
        sl = Sleigh(**params)
    except (ValueError, TypeError) as exc:
        assert names_a_parameter(exc), exc
        return
    assert math.isfinite(sl.D) and sl.D >= np.finfo(float).tiny
    for name in ("E", "h0", "h1", "h2"):
        value = getattr(sl, name)
        assert value == math.inf or (math.isfinite(value) and value >= 0.0)


@FUZZ
@given(
    A=st.one_of(st.just(2.0), values), B=st.one_of(st.just(1.0), values),
    angle=st.one_of(st.just(0.4), values), rho=st.one_of(st.just(1.0), values),
    kappa=st.one_of(st.just(-1.5), values), density=st.one_of(st.just(1.0), values),
    contact=st.one_of(st.just((1.0, 0.3)), st.tuples(values, values), values),
)  # fmt: skip
def test_ellipse_is_built_valid_or_refused_by_name(A, B, angle, rho, kappa, density, contact):
    try:
        sl = Sleigh.ellipse(A, B, contact=contact, angle=angle, rho=rho, kappa=kappa,
                            density=density)  # fmt: skip
    except (ValueError, TypeError) as exc:
        assert names_a_parameter(exc), exc
        return
    assert np.all(np.isfinite(sl.tensor)) and math.isfinite(sl.alpha + sl.beta)


@FUZZ
@given(
    sl=sleighs(),
    changes=st.dictionaries(
        st.sampled_from(["initial", "t_span", "t_eval", "rtol", "atol", "max_step", "system",
                         "method", "events", "dense_output", "max_steps", "max_samples"]),
        values, max_size=2,
    ),
    omega=st.one_of(st.floats(-1, 1), values),
    method=st.sampled_from(["DOP853", "exact", "RK45"]),
)  # fmt: skip
def test_simulate_returns_a_valid_trajectory_or_refuses_by_name(sl, changes, omega, method):
    kwargs = {"initial": (omega, 0.5), "t_span": (0.0, 3.0), "max_steps": 3000,
              "method": method, **changes}  # fmt: skip
    if isinstance(kwargs["max_steps"], int) and kwargs["max_steps"] > 3000:
        kwargs["max_steps"] = 3000  # keep every run short
    try:
        tr = simulate(sl, kwargs.pop("initial"), kwargs.pop("t_span"), **kwargs)
    except (ValueError, TypeError) as exc:
        assert names_a_parameter(exc), exc
        return
    except IntegrationError as exc:
        assert str(exc).startswith("integration failed"), exc
        return
    assert isinstance(tr, Trajectory)
    for name in ("t", "omega", "v1", "theta", "x", "y"):
        assert np.all(np.isfinite(getattr(tr, name))), name
    assert np.all(np.isfinite(tr.energy))


@pytest.fixture(scope="module")
def trajectory() -> Trajectory:
    return simulate(Sleigh(**REFERENCE), (0.0, 0.8), (0.0, 5.0))


@FUZZ
@given(t=st.one_of(values, st.lists(values, max_size=3), st.just([]), st.just(np.array([1j]))))
def test_evaluate_returns_finite_rows_or_refuses_t(trajectory, t):
    try:
        rows = trajectory.evaluate(t)
    except (ValueError, TypeError) as exc:
        assert re.search(r"\bt\b", str(exc)), exc
        return
    assert np.all(np.isfinite(rows))


@FUZZ
@given(text=st.one_of(st.text(max_size=200), st.binary(max_size=20), st.none(), numbers))
def test_load_config_text_refuses_garbage_by_kind(text):
    with pytest.raises((ConfigError, TypeError)):
        load_config_text(text)


@pytest.mark.parametrize(
    ("call", "error", "needle"),
    [
        (lambda: Sleigh(J=10**400, M=1.0, L1=0.0, L2=0.0, Z=1.0, rho=1.0, alpha=1.0),
         ValueError, "J must be finite"),
        (lambda: Sleigh.ellipse(1e150, 1.0, density=1.0), ValueError, "A, B"),
        (lambda: simulate(None, (0.0, 0.8), (0, 1)), TypeError, "sleigh must be a Sleigh"),
        (lambda: simulate(Sleigh(**REFERENCE), (0.0, 0.8), (0, 1), t_eval=[]), ValueError,
         "t_eval must hold at least one time"),
        (lambda: simulate(Sleigh(**REFERENCE), (0.0, 0.8), None), TypeError, "t_span"),
        (lambda: simulate(Sleigh(**REFERENCE), (0.0, 0.8), (0, 1), max_step=math.nan),
         ValueError, "max_step"),
        (lambda: simulate(Sleigh(**REFERENCE), (0.0, 0.8), (0, 1), method="exact",
                          t_eval=[math.nan]), ValueError, "t_eval must be finite"),
        (lambda: simulate(Sleigh(**REFERENCE), (0.0, 0.8), (0, 1), method="exact",
                          t_eval=[0.5, 2.0]), ValueError, "t_eval must lie in t_span"),
        (lambda: simulate(Sleigh(**REFERENCE), (0.0, 0.8), (0, 1), t_eval=[0.5, 0.2]),
         ValueError, "strictly increasing"),
        (lambda: Sleigh.from_tensor(np.eye(3) * (1 + 1j), rho=1.0, alpha=1.0), TypeError,
         "tensor[0, 0] must be a real number"),
        (lambda: State(1 + 2j, 0.0), TypeError, "omega"),
        (lambda: simulate(Sleigh(**REFERENCE), (1e200, 0.8), (0, 1), method="exact"),
         ValueError, "initial: omega, v1, v2 are too large"),
    ],
    ids=["huge-int", "huge-ellipse", "no-sleigh", "empty-t_eval", "no-t_span", "nan-max_step",
         "exact-nan", "exact-outside", "unsorted", "complex-tensor", "complex-state",
         "exact-huge-omega"],
)  # fmt: skip
def test_the_reported_api_cases_raise_the_right_kind_by_name(call, error, needle):
    with pytest.raises(error) as info:
        call()
    assert needle in str(info.value)


def test_a_large_but_valid_body_is_accepted_and_a_singular_one_says_why():
    big = Sleigh.ellipse(1e5, 1.0, density=1.0)  # J/M ~ 1e14: refused by the old SPD test
    assert big.J > 1e19 and big.M > 3e5
    with pytest.raises(ValueError, match="singular within rounding"):
        Sleigh.ellipse(2.0, 1.0, contact=(0.0, 1e9), density=1.0)


@pytest.mark.parametrize(
    ("params", "needle"),
    [
        ({"J": 1e-200, "M": 1e-200, "L1": 1e-200, "L2": 0.0, "Z": 1e-200}, "D = J M - L2^2"),
        ({"Z": 1e-170, "L1": 0.0}, "E = J Z^2"),
        ({"alpha": 1e-170}, "(rho alpha)^2 underflows"),
        ({"rho": 1e308}, "(rho alpha)^2 overflows"),
        ({"J": 1e200, "M": 1e200}, "D = J M - L2^2 overflows"),
    ],
)
def test_unrepresentable_models_are_refused_with_the_parameters(params, needle):
    with pytest.raises(ValueError) as info:
        Sleigh(**{**REFERENCE, **params})
    assert needle in str(info.value) and "rescale" in str(info.value)


def test_the_effective_rtol_is_recorded(tmp_path):
    config = tmp_path / "c.toml"
    config.write_text(EXAMPLE.replace("rtol = 1e-12", "rtol = 1e-20"))
    result = runner.invoke(app, ["simulate", str(config), "--out", str(tmp_path / "out")])
    assert result.exit_code == 0 and result.stderr == ""
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["parameters"]["run"]["rtol"] == 1e-20  # as given
    assert summary["integrator"]["rtol"] == 100 * np.finfo(float).eps  # as used
    assert any("rtol=1e-20" in note for note in summary["notes"])


def test_analyze_refuses_v2_like_simulate(tmp_path):
    config = tmp_path / "c.toml"
    config.write_text(EXAMPLE.replace("y = 0.0\n", "y = 0.0\nv2 = 0.5\n", 1))
    for argv in (["analyze", str(config)], ["simulate", str(config), "--out", str(tmp_path / "o")]):
        assert "v2" in error_line(runner.invoke(app, argv))


# ---- the output folder -------------------------------------------------------------------
def test_a_second_writer_to_the_same_folder_is_refused(tmp_path):
    out = tmp_path / "run"
    with output_folder(out) as folder:
        (folder / "x.txt").write_text("first")
        line = error_line(runner.invoke(app, ["simulate", "--example", "--out", str(out)]))
        assert "being written by another run" in line
    assert left_on_disk(out) == ["x.txt"] and left_on_disk(tmp_path) == ["run"]


def test_symbolic_links_and_the_current_folder_are_refused(tmp_path, monkeypatch):
    (tmp_path / "real").mkdir()
    (tmp_path / "link").symlink_to(tmp_path / "real")
    (tmp_path / "dangling").symlink_to(tmp_path / "nowhere")
    monkeypatch.chdir(tmp_path / "real")
    cases = {"link": "symbolic link", "dangling": "symbolic link", ".": "current folder",
             "..": "current folder", "/": "root folder", "": "current folder"}  # fmt: skip
    for name, needle in cases.items():
        path = name if name in (".", "/", "") else str(tmp_path / name)
        assert needle in error_line(runner.invoke(app, ["simulate", "--example", "--out", path]))
    assert left_on_disk(tmp_path / "real") == []
    assert left_on_disk(tmp_path) == ["dangling", "link", "real"]


@pytest.mark.parametrize("name", ["n" * 255, "é" * 127, "a" * 240])
def test_the_longest_legal_names_work(tmp_path, name):
    result = runner.invoke(app, ["simulate", "--example", "--out", str(tmp_path / name)])
    assert result.exit_code == 0, result.output
    assert left_on_disk(tmp_path) == [name] and left_on_disk(tmp_path / name) == RUN_FILES


@pytest.mark.parametrize("failing", ["install", "move-aside"])
def test_overwrite_that_cannot_replace_keeps_the_old_folder(tmp_path, monkeypatch, failing):
    """The new folder cannot be moved in (a busy mount point), or an old file cannot be moved
    aside (no permission, as in a folder that cannot be deleted): the old folder stays whole
    and nothing new is left."""
    out = tmp_path / "run"
    assert runner.invoke(app, ["simulate", "--example", "--out", str(out)]).exit_code == 0
    before = {n: (out / n).read_bytes() for n in left_on_disk(out)}
    real_rename = os.rename

    def rename(src, dst):
        src, dst = Path(src), Path(dst)
        if failing == "install" and src.name.endswith(".tmp") and dst == out:
            raise OSError(16, "Device or resource busy")
        if failing == "move-aside" and src.parent == out and src.name == "trajectory.png":
            raise PermissionError(13, "Permission denied")
        real_rename(src, dst)

    monkeypatch.setattr(os, "rename", rename)
    line = error_line(runner.invoke(app, ["simulate", "--example", "--out", str(out),
                                          "--overwrite"]))  # fmt: skip
    assert ("busy" if failing == "install" else "Permission denied") in line
    assert {n: (out / n).read_bytes() for n in left_on_disk(out)} == before
    assert left_on_disk(tmp_path) == ["run"]


def test_overwrite_never_deletes_files_it_did_not_write(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "trajectory.csv").write_text("mine")
    (out / "notes.md").write_text("mine too")
    (out / "sub").mkdir()
    line = error_line(runner.invoke(app, ["simulate", "--example", "--out", str(out),
                                          "--overwrite"]))  # fmt: skip
    assert "notes.md, sub" in line
    assert left_on_disk(out) == ["notes.md", "sub", "trajectory.csv"]


def test_temporaries_of_a_killed_run_are_removed_by_the_next(tmp_path):
    stale = tmp_path / ".run.0123456789ab.tmp"
    stale.mkdir()
    (stale / "trajectory.csv").write_text("half")
    (tmp_path / ".run.hydrosleigh-lock").write_text("")  # left by a killed run: no holder
    result = runner.invoke(app, ["simulate", "--example", "--out", str(tmp_path / "run")])
    assert result.exit_code == 0
    assert left_on_disk(tmp_path) == ["run"]


def test_signals_wait_for_the_folder_to_be_moved_in_place():
    from hydrosleigh.io.files import _signals_deferred

    seen = []
    previous = signal.signal(signal.SIGTERM, lambda *args: seen.append("term"))
    try:
        with _signals_deferred():
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(0.01)
            assert seen == []
        assert seen == ["term"]
    finally:
        signal.signal(signal.SIGTERM, previous)


def test_an_ascii_terminal_gets_an_ascii_table(tmp_path):
    ascii_runner = CliRunner(charset="ascii")
    result = ascii_runner.invoke(app, ["simulate", "--example", "--out", str(tmp_path / "é")])
    assert result.exit_code == 0 and result.stderr == ""
    assert result.stdout.isascii() and "->" in result.stdout and "+---" in result.stdout


# ---- real processes: stderr, signals, encodings ------------------------------------------
CHECK = (
    "[sleigh] J=2.5 M=1.2 L1=0.4 L2=0.2 Z=-0.6 rho=1.0 alpha=-0.9 / [initial] omega=0.0 v1=0.8 / "
    "[run] t_final=5.0 atol=1e-308 samples=51"
)
"""The configuration of the lead's final check, as the brief writes it."""
CHECK_CONFIG = "\n".join(p.strip().replace(" ", "\n").replace("=", " = ") for p in CHECK.split("/"))


def hydrosleigh(*args: str, cwd: Path, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "hydrosleigh", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=120, check=False,
                          **kwargs)  # fmt: skip


def test_the_check_config_fails_in_one_line(tmp_path):
    """The configuration the lead's final check feeds: the solver's own message, exit 1."""
    (tmp_path / "c.toml").write_text(CHECK_CONFIG)
    proc = hydrosleigh("simulate", "c.toml", "--out", "out", cwd=tmp_path)
    assert proc.returncode == 1, proc.stderr
    assert re.fullmatch(r"error: integration failed at t=\S+: Required step size is less "
                        r"than spacing between numbers\.\n", proc.stderr)  # fmt: skip
    assert proc.stdout == "" and left_on_disk(tmp_path) == ["c.toml"]
    proc = hydrosleigh("simulate", "--example", cwd=tmp_path)
    assert proc.returncode == 2
    hint = "(see 'hydrosleigh simulate --help')"
    assert proc.stderr == f"error: Missing option '--out' / '-o'. {hint}\n"


@pytest.mark.parametrize(
    ("sig", "code", "word"),
    [(signal.SIGTERM, 143, "terminated"), (signal.SIGINT, 130, "interrupted")],
)
def test_a_signal_stops_the_run_and_leaves_nothing(tmp_path, sig, code, word):
    (tmp_path / "c.toml").write_text(EXAMPLE.replace("t_final = 50.0", "t_final = 1e5"))
    argv = [sys.executable, "-m", "hydrosleigh", "simulate", "c.toml", "--out", "out",
            "--max-steps", "10000000"]  # a run of minutes  # fmt: skip
    # A job started in the background (nohup, `&` in a script) has SIGINT ignored, and its
    # children inherit that: the CLI keeps an ignored signal ignored, as it should, so the
    # signal would never arrive. The child is started with the signal at its default.
    ignored = signal.getsignal(sig) is signal.SIG_IGN
    if ignored:
        signal.signal(sig, signal.SIG_DFL)
    try:
        proc = subprocess.Popen(argv, cwd=tmp_path, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)  # fmt: skip
    finally:
        if ignored:
            signal.signal(sig, signal.SIG_IGN)
    with proc:
        try:
            # The contract is what a signal does, not how fast: the start (importing numpy,
            # scipy) and the clean-up get 5 minutes each, which a loaded machine needs (60 s
            # was too little with the whole suite beside other jobs on 2 cores).
            deadline = time.monotonic() + 300
            while not (tmp_path / ".out.hydrosleigh-lock").exists():  # the run has started
                assert time.monotonic() < deadline and proc.poll() is None, proc.stderr.read()
                time.sleep(0.05)
            time.sleep(0.5)
            proc.send_signal(sig)
            stdout, stderr = proc.communicate(timeout=300)
        finally:
            proc.kill()
    assert proc.returncode == code, stderr
    assert stderr == f"error: {word} ({sig.name})\n" and stdout == ""
    assert left_on_disk(tmp_path) == ["c.toml"]


def test_ascii_and_full_stdout_in_a_real_process(tmp_path):
    env = {**os.environ, "PYTHONIOENCODING": "ascii"}
    proc = hydrosleigh("simulate", "--example", "--out", "é-run", cwd=tmp_path, env=env)
    assert proc.returncode == 0 and proc.stderr == ""
    assert proc.stdout.isascii() and "max |H(t) - H(0)| / H(0)" in proc.stdout
    with open("/dev/full", "w") as full:
        proc = subprocess.run([sys.executable, "-m", "hydrosleigh", "simulate", "--example",
                               "--out", "run"], cwd=tmp_path, stdout=full, stderr=subprocess.PIPE,
                              text=True, timeout=120, check=False)  # fmt: skip
    assert proc.returncode == 1
    assert re.fullmatch(r"error: cannot write to standard output: \[Errno 28\] No space left "
                        r"on device; the output folder run is complete\n", proc.stderr)  # fmt: skip
    assert left_on_disk(tmp_path / "run") == RUN_FILES
