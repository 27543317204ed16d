"""One output rule for every command that writes (issue 13): the same hostile ``--out`` for
``simulate``, ``flow``, ``reproduce``, ``sweep``, ``atlas``, ``swim`` (a folder) and
``animate``, ``ensemble``, ``explore`` (a file).

Each refusal is one ``error:`` line, exit 2, and leaves the disk as it was; a path the rule
protects (``.``, ``..``, ``/``, ``~``, a symbolic link) is refused before any code could
rename or delete anything. A signal ends a run with its error line and 130/143 and nothing
left (a sweep keeps its finished chunks), or, once the output is written, with success.
"""

from __future__ import annotations

import errno
import multiprocessing
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import matplotlib
import numpy as np
import pytest
import xarray as xr
from test_contract import error_line
from test_sweep import RUN_TOML, SWEEP_TOML
from typer.testing import CliRunner

import hydrosleigh.plotting.animation
import hydrosleigh.plotting.atlas
import hydrosleigh.report.build  # noqa: F401 - the commands' imports, made before HOME moves
from hydrosleigh.cli import app
from hydrosleigh.io import EXAMPLE
from hydrosleigh.io.files import _locked, _SiblingNames

runner = CliRunner()

SHORT = EXAMPLE.replace("t_final = 50.0", "t_final = 2.0").replace("samples = 2001", "samples = 21")
LONG = EXAMPLE.replace("t_final = 50.0", "t_final = 1e5")
LONG_SWEEP = """
[sweep]
config = "run.toml"
quantities = ["h0", "period", "delta_theta"]
chunk = 10
[sweep.grid]
"fin.angle" = { start = 0.2, stop = 0.6, num = 10 }
"initial.energy_fraction" = { start = 0.05, stop = 0.95, num = 100 }
"""
FOLDERS = ("simulate", "flow", "reproduce", "sweep", "atlas", "swim")
FILES = ("animate", "ensemble", "explore")
SLOW = ("flow", "reproduce", "atlas", "swim", "explore")
"""Commands whose full run takes seconds: their runs are marked slow."""
COMPUTE_FIRST = ("swim", "explore")
"""Commands that compute everything before they take the lock: no run is ever mid-write
long enough for the signal tests (their signals are those of every command:
``signals_as_exceptions``)."""


def commands(slow: tuple[str, ...] = (), but: tuple[str, ...] = ()) -> list:
    """Every command but those in ``but``; those in ``slow`` marked slow."""
    return [pytest.param(c, marks=pytest.mark.slow) if c in slow else c
            for c in FOLDERS + FILES if c not in but]  # fmt: skip


def argv(command: str, here: Path, out: str, long: bool = False) -> list[str]:
    """The command line of a small run of ``command`` to ``out`` (a long one with ``long``)."""
    config = str(here / ("long.toml" if long else "short.toml"))
    return {
        "simulate": ["simulate", config, "--out", out,
                     *(["--max-steps", "10000000"] if long else [])],
        "flow": ["flow", str(here / "run.toml"), "--out", out,
                 "--resolution", "1000" if long else "20"],
        "reproduce": ["reproduce", "--out", out],
        "sweep": ["sweep", str(here / ("long-sweep.toml" if long else "sweep.toml")),
                  "--out", out],
        "atlas": ["atlas", str(here / "short.toml"), "--out", out,
                  "--resolution", "100" if long else "3"],
        "animate": ["animate", str(here / ("example.toml" if long else "short.toml")),
                    "--out", out, "--frames", "3000" if long else "2",
                    *(["--max-frames", "5000"] if long else [])],
        "ensemble": ["ensemble", str(here / "short.toml"), "--out", out, "--initial",
                     str(here / ("many.npy" if long else "two.npy")),
                     *(["--samples", "400"] if long else [])],
        "swim": ["swim", "--example", "--out", out, "--sweep", "0"],
        "explore": ["explore", "--out", out],
    }[command]  # fmt: skip


def out_name(command: str) -> str:
    return {"animate": "out.gif", "ensemble": "out.npy", "explore": "out.html"}.get(command, "out")


def tree(root: Path) -> dict:
    """Every entry under ``root``: files with their bytes, folders, links with their target."""
    found = {}
    for folder, dirs, files in os.walk(root):
        for name in dirs + files:
            path = Path(folder, name)
            key = str(path.relative_to(root))
            if path.is_symlink():
                found[key] = ("link", os.readlink(path))
            else:
                found[key] = ("dir",) if path.is_dir() else ("file", path.read_bytes())
    return found


@pytest.fixture
def here(tmp_path, monkeypatch) -> Path:
    """The current folder, ``tmp_path / "here"``: every command's inputs and a file of the
    user's (the issue's reproducer: run.toml, a SWEEP.toml over it, precious.txt)."""
    here = tmp_path / "here"
    here.mkdir()
    (here / "short.toml").write_text(SHORT)
    (here / "long.toml").write_text(LONG)
    (here / "example.toml").write_text(EXAMPLE)
    (here / "run.toml").write_text(RUN_TOML)
    (here / "sweep.toml").write_text(SWEEP_TOML)
    (here / "long-sweep.toml").write_text(LONG_SWEEP)
    np.save(here / "two.npy", np.array([[0.0, 0.8, 0.0, 0.0, 0.0], [0.1, 0.5, 0.0, 0.0, 0.0]]))
    many = np.zeros((50_000, 5))
    many[:, 1] = np.linspace(0.1, 1.0, len(many))
    np.save(here / "many.npy", many)
    (here / "precious.txt").write_text("mine")
    monkeypatch.chdir(here)
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    (tmp_path / "home").mkdir()
    (tmp_path / "home" / "precious.txt").write_text("mine too")
    return here


@pytest.fixture
def nothing_moved(monkeypatch) -> list:
    """Every rename or delete refused and recorded (a protected path must be refused before)."""
    calls: list = []

    def refuse(name):
        def call(*args, **kwargs):
            calls.append((name, args))
            raise PermissionError(errno.EPERM, f"the test refuses {name}")

        return call

    for module, name in [(os, "rename"), (os, "replace"), (os, "unlink"), (os, "remove"),
                         (os, "rmdir"), (shutil, "rmtree")]:  # fmt: skip
        monkeypatch.setattr(module, name, refuse(name))
    return calls


# ---- refused by the rule, before anything is touched -------------------------------------
PROTECTED = {
    ".": "is the current folder",
    "..": "contains the current folder",
    "/": "is the root folder",
    "~": "is your home folder",
    "link": "is a symbolic link",
}


@pytest.mark.parametrize("case", list(PROTECTED))
@pytest.mark.parametrize("command", FOLDERS + FILES)
def test_protected_paths_are_refused_before_anything_moves(here, nothing_moved, command, case):
    """``sweep --out . --overwrite`` once deleted the configs and precious.txt; now every
    command refuses ``.``, ``..``, ``/``, ``~`` and a link with ``--overwrite`` by rule."""
    root = here.parent
    (root / "real").mkdir()
    (root / "real.gif").write_text("gif")
    link = root / ("link" + Path(out_name(command)).suffix)
    link.symlink_to(root / ("real.gif" if command in FILES else "real"))
    out = {"~": str(root / "home"), "link": str(link)}.get(case, case)
    before = tree(root)
    line = error_line(runner.invoke(app, [*argv(command, here, out), "--overwrite"]))
    if command in FOLDERS or case == "link":  # (a file command refuses a folder's suffix)
        assert PROTECTED[case] in line
    assert nothing_moved == [] and tree(root) == before


FOREIGN = {
    "foreign": ("holds precious.txt, which a run does not write", "is a folder"),
    "file": ("is not a folder", "exists"),
}


@pytest.mark.parametrize("case", list(FOREIGN))
@pytest.mark.parametrize("command", FOLDERS + FILES)
def test_what_the_command_did_not_write_is_never_replaced(here, command, case):
    """A folder of the user's files (even with --overwrite), a file where a folder is wanted;
    for a file command, a folder where the file is wanted and an existing file without
    --overwrite."""
    out = here / out_name(command)
    if case == "foreign":
        out.mkdir()
        (out / "precious.txt").write_text("mine")
    else:
        out.write_text("mine")
    overwrite = ["--overwrite"] if command in FOLDERS or case == "foreign" else []
    before = tree(here.parent)
    line = error_line(runner.invoke(app, [*argv(command, here, str(out)), *overwrite]))
    assert FOREIGN[case][command in FILES] in line
    assert tree(here.parent) == before


@pytest.mark.parametrize("command", FOLDERS + FILES)
def test_a_read_only_place_is_one_line_and_leaves_nothing(here, monkeypatch, command):
    """Nothing can be created under ``ro/`` (a read-only file system; chmod does not stop
    root)."""
    (here / "ro").mkdir()
    real_open, real_mkdir = os.open, os.mkdir

    def read_only(real):
        def call(path, *args, **kwargs):
            if Path(os.fsdecode(path)).is_relative_to(here / "ro"):
                raise OSError(errno.EROFS, os.strerror(errno.EROFS), os.fsdecode(path))
            return real(path, *args, **kwargs)

        return call

    monkeypatch.setattr(os, "open", read_only(real_open))
    monkeypatch.setattr(os, "mkdir", read_only(real_mkdir))
    before = tree(here.parent)
    line = error_line(runner.invoke(app, argv(command, here, str(here / "ro" / out_name(command)))))
    assert "Read-only file system" in line
    assert tree(here.parent) == before


@pytest.mark.parametrize("command", FOLDERS + FILES)
def test_a_second_writer_is_refused(here, command):
    """Another run holds the lock of ``--out``: refused, and nothing of it is touched."""
    target = here / out_name(command)
    before = tree(here.parent)
    with _locked(_SiblingNames(target).lock, target):
        line = error_line(runner.invoke(app, argv(command, here, str(target))))
    assert "being written by another run" in line
    assert tree(here.parent) == before


@pytest.mark.parametrize("command", FOLDERS + FILES)
def test_a_failed_run_leaves_no_parent_folder(here, monkeypatch, command):
    """``animate ... --out a/b/c/x.gif`` that failed left a/b/c; a failure inside the run
    (here: the disk, at the first step under the lock) leaves no folder it created."""

    def broken(self):
        raise OSError(errno.EIO, "the disk failed")

    monkeypatch.setattr(_SiblingNames, "remove_stale_temporaries", broken)
    before = tree(here.parent)
    line = error_line(runner.invoke(app, argv(command, here, f"a/b/c/{out_name(command)}")))
    assert "the disk failed" in line
    assert tree(here.parent) == before


@pytest.mark.parametrize("value", ["--json", "--overwrite", "--help"])
@pytest.mark.parametrize("command", FOLDERS + FILES)
def test_an_option_is_not_taken_as_the_output(here, command, value):
    """``--out --json`` took ``--json`` as the folder (the repository held ``--json/``)."""
    args = argv(command, here, value)
    args[args.index("--out")] = "-o" if value == "--help" else "--out"
    line = error_line(runner.invoke(app, args))
    assert "'--out' / '-o'" in line and f"--out=./{value}" in line
    assert sorted(os.listdir(here.parent)) == ["here", "home"]
    assert not any(name.startswith("-") for name in os.listdir(here))


@pytest.mark.parametrize("command", ["simulate", "animate"])
def test_a_name_that_begins_with_a_dash_is_given_as_a_path(here, command):
    name = "-" + out_name(command)
    args = argv(command, here, "")
    args[args.index("--out") : args.index("--out") + 2] = [f"--out=./{name}"]
    result = runner.invoke(app, args)
    assert result.exit_code == 0 and result.stderr == "", result.output
    assert (here / name).exists()


# ---- an earlier run's own output is replaced ---------------------------------------------
@pytest.fixture(scope="module")
def earlier(tmp_path_factory):
    """``earlier(command)``: a folder holding one finished run of ``command`` (made once)."""
    made: dict[str, Path] = {}
    root = tmp_path_factory.mktemp("earlier")

    def get(command: str) -> Path:
        if command not in made:
            work = root / command
            work.mkdir()
            (work / "short.toml").write_text(SHORT)
            (work / "run.toml").write_text(RUN_TOML)
            (work / "sweep.toml").write_text(SWEEP_TOML)
            np.save(work / "two.npy", np.array([[0.0, 0.8, 0.0, 0.0, 0.0]]))
            result = runner.invoke(app, argv(command, work, str(work / out_name(command))))
            assert result.exit_code == 0, result.output
            made[command] = work / out_name(command)
        return made[command]

    return get


@pytest.mark.parametrize("command", commands(slow=SLOW))
def test_overwrite_replaces_an_earlier_run_of_the_same_command(here, earlier, command):
    """(``atlas --overwrite`` refused its own earlier output.)"""
    first = earlier(command)
    out = here / first.name
    if first.is_dir():
        shutil.copytree(first, out, symlinks=True)
    else:
        shutil.copy(first, out)
    result = runner.invoke(app, [*argv(command, here, str(out)), "--overwrite"])
    assert result.exit_code == 0 and result.stderr == "", result.output
    if first.is_dir():
        assert sorted(os.listdir(out)) == sorted(os.listdir(first))
    assert sorted(os.listdir(here.parent)) == ["here", "home"]
    assert not [n for n in os.listdir(here) if n.startswith(".")]


# ---- real processes: signals, kills, concurrent sweeps -----------------------------------
MPLCONFIGDIR = matplotlib.get_cachedir()  # the real one, before ``here`` moves HOME


def start(command: str, here: Path, out: str, long: bool = True) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "hydrosleigh", *argv(command, here, out, long)],
                            cwd=here, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "MPLCONFIGDIR": MPLCONFIGDIR})  # fmt: skip


def wait_for_lock(proc: subprocess.Popen, lock: Path, deadline: float = 120.0) -> float:
    """Wait until the run holds its lock (it has begun to write); the time it took."""
    t0 = time.monotonic()
    while not lock.exists():
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() - t0 < deadline, "the run never took its lock"
        time.sleep(0.01)
    return time.monotonic() - t0


LEFT_BY_A_SWEEP = ({"spec.json", "work.zarr"}, {"spec.json"})
"""A sweep stopped after it began keeps its folder to continue (or an empty one goes)."""


@pytest.mark.parametrize(
    "command", commands(slow=(*SLOW, "ensemble", "animate", "sweep"), but=COMPUTE_FIRST)
)
def test_sigterm_mid_write_is_one_line_and_leaves_nothing(here, command):
    out = here / out_name(command)
    before = tree(here.parent)
    proc = start(command, here, out.name)
    try:
        wait_for_lock(proc, _SiblingNames(out).lock)
        time.sleep(0.3)
        proc.send_signal(signal.SIGTERM)
        stdout, stderr = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 143 and stdout == "", (proc.returncode, stderr)
    if command == "sweep":
        assert stderr.startswith("error: interrupted (SIGTERM); a sweep keeps its finished")
        if out.exists():
            assert set(os.listdir(out)) in LEFT_BY_A_SWEEP
            shutil.rmtree(out)
    else:
        assert stderr == "error: terminated (SIGTERM)\n"
    assert tree(here.parent) == before


# (reproduce's folder is built as flow's and atlas's are, and its run takes 20 s)
@pytest.mark.parametrize(
    "command",
    commands(slow=(*SLOW, "ensemble", "animate", "sweep"), but=("reproduce", *COMPUTE_FIRST)),
)
def test_the_run_after_a_kill_takes_over(here, command):
    """``kill -9`` leaves a lock and a hidden temporary (or a sweep's store); the next run
    to the same ``--out`` removes them and finishes (a sweep continues)."""
    out = here / out_name(command)
    chunks = out / "work.zarr" / "done" / "c"  # a sweep's finished chunks
    proc = start(command, here, out.name)
    try:
        wait_for_lock(proc, _SiblingNames(out).lock)
        time.sleep(0.5)
        while command == "sweep" and len(list(chunks.glob("*"))) < 2:
            assert proc.poll() is None, proc.communicate()
            time.sleep(0.01)
    finally:
        proc.kill()
        proc.communicate()
    assert _SiblingNames(out).lock.exists()
    result = runner.invoke(app, argv(command, here, out.name, long=command == "sweep"))
    assert result.exit_code == 0 and result.stderr == "", result.output
    assert not [n for n in os.listdir(here) if n.startswith(".")]
    if command == "sweep":  # continued, not started again
        assert re.search(r"computed now, ([2-9]|\d\d+) already done", result.stdout)
        assert sorted(os.listdir(out)) == ["spec.json", "sweep.zarr"]


@pytest.mark.slow
@pytest.mark.parametrize("command", ["simulate", "flow"])
def test_a_signal_at_any_moment_ends_with_the_error_line_or_success(here, command):
    """A SIGTERM or SIGINT near the end killed the process (-15, -2, no error line) in about
    half of 16 tries: now every try ends with the error line and 130/143 and nothing on
    disk, or with success and the whole folder. The delays are random around the end of a
    baseline run (from the moment it takes its lock), so they fall before, during and after
    the move into place and the printing."""
    out = here / "out"
    lock = _SiblingNames(out).lock
    proc = start(command, here, "out", long=False)
    wait_for_lock(proc, lock)
    t0 = time.monotonic()
    proc.communicate(timeout=300)
    baseline = time.monotonic() - t0
    assert proc.returncode == 0
    written = sorted(os.listdir(out))
    rng = random.Random(13)
    outcomes = []
    for i in range(6 if command == "simulate" else 3):  # flow's runs take longer
        shutil.rmtree(out)
        sig = (signal.SIGTERM, signal.SIGINT)[i % 2]
        proc = start(command, here, "out", long=False)
        try:
            wait_for_lock(proc, lock)
            time.sleep(rng.uniform(0.5, 1.3) * baseline)
            if proc.poll() is None:
                proc.send_signal(sig)
            stdout, stderr = proc.communicate(timeout=60 + 20 * baseline)
        finally:
            proc.kill()
        outcomes.append(proc.returncode)
        if proc.returncode == 0:
            assert stderr == "" and sorted(os.listdir(out)) == written
            continue
        code, word = (143, "terminated") if sig == signal.SIGTERM else (130, "interrupted")
        assert proc.returncode == code, (proc.returncode, stderr)
        assert stderr == f"error: {word} ({sig.name})\n" and stdout == ""
        assert not out.exists()
        out.mkdir()  # for the rmtree of the next try
    assert all(code in (0, 130, 143) for code in outcomes), outcomes
    assert not [n for n in os.listdir(here) if n.startswith(".")]


@pytest.mark.slow
def test_two_sweeps_to_one_folder_leave_a_readable_result(here):
    """Two sweeps at once to one ``--out``: the second is refused while the first writes (or
    finds it finished), and ``sweep.zarr`` opens."""
    procs = [start("sweep", here, "out", long=False) for _ in range(2)]
    results = [(p.communicate(timeout=300)[1], p.returncode) for p in procs]
    assert sorted(code for _, code in results) in ([0, 0], [0, 2]), results
    for stderr, code in results:
        assert stderr == "" if code == 0 else "being written by another run" in stderr
        assert len(stderr.splitlines()) == code // 2
    ds = xr.open_zarr(here / "out" / "sweep.zarr", consolidated=False).load()
    assert ds.sizes == {"fin.angle": 3, "initial.v1": 2}


# ---- the sweep's backends clean up ----------------------------------------------------------
@pytest.mark.slow
def test_processes_leave_no_worker_and_dask_no_temporary_files(here, monkeypatch):
    scratch = here.parent / "scratch"
    scratch.mkdir()
    monkeypatch.setenv("TMPDIR", str(scratch))
    monkeypatch.setattr("tempfile.tempdir", None)
    for backend in ("processes", "dask"):
        out = f"out-{backend}"
        result = runner.invoke(app, [*argv("sweep", here, out), "--backend", backend,
                                     "--workers", "2"])  # fmt: skip
        assert result.exit_code == 0 and result.stderr == "", result.output
        assert multiprocessing.active_children() == []
        assert os.listdir(scratch) == [], backend


def test_a_garbage_scheduler_address_is_one_line_at_once(here):
    t0 = time.monotonic()
    args = [*argv("sweep", here, "out"), "--backend", "dask", "--scheduler", "garbage"]
    line = error_line(runner.invoke(app, args))
    assert "scheduler must be an address tcp://HOST:PORT" in line
    assert time.monotonic() - t0 < 10 and not (here / "out").exists()


def test_a_signal_whose_exception_was_lost_still_ends_the_run(here, monkeypatch):
    """numba's compiler calls back into Python through ctypes: a SIGTERM's exception raised
    there is printed and dropped, and a sweep once finished with exit 0 (seen in CI). Here the
    exception is lost while the figure is written: the run still ends with the error line,
    143, and nothing on disk."""
    import hydrosleigh.cli._common as common

    cli_app = sys.modules["hydrosleigh.cli.app"]  # (the package's ``app`` is the Typer app)
    real = cli_app.write_png

    def lost(*args, **kwargs):
        try:
            common._raise(signal.SIGTERM)
        except common.Terminated:
            pass  # what the ctypes callback does with it
        return real(*args, **kwargs)

    monkeypatch.setattr(cli_app, "write_png", lost)
    before = tree(here.parent)
    result = runner.invoke(app, argv("simulate", here, "out"))
    assert (result.exit_code, result.stderr) == (143, "error: terminated (SIGTERM)\n")
    assert tree(here.parent) == before


@pytest.mark.parametrize(
    ("command", "module", "name"),
    [("analyze", "hydrosleigh.analysis.summary", "analyze"),
     ("explore", "hydrosleigh.plotting.explore", "explore"),
     ("added-mass", "hydrosleigh.cli.fluid", "added_mass_record")],
)
def test_a_lost_signal_ends_the_commands_that_compute_then_print_or_write(
    here, monkeypatch, command, module, name
):
    """The same for ``analyze`` and ``added-mass`` (nothing written: they must not print a
    result and exit 0) and ``explore`` (one file, computed before it is written)."""
    import importlib

    import hydrosleigh.cli._common as common

    target = importlib.import_module(module)
    real = getattr(target, name)

    def lost(*args, **kwargs):
        try:
            common._raise(signal.SIGTERM)
        except common.Terminated:
            pass
        return real(*args, **kwargs)

    monkeypatch.setattr(target, name, lost)
    before = tree(here.parent)
    args = [command, str(here / ("run.toml" if command == "added-mass" else "short.toml"))]
    args += ["--out", str(here / "page.html")] if command == "explore" else []
    result = runner.invoke(app, args)
    assert (result.exit_code, result.stderr) == (143, "error: terminated (SIGTERM)\n")
    assert result.stdout == ""
    assert tree(here.parent) == before
