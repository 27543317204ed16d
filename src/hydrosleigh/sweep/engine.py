"""``run``: check everything, connect the backend, compute the pending chunks, write the result."""

from __future__ import annotations

import contextlib
import math
import os
import shutil
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np

from hydrosleigh import _validate as check
from hydrosleigh.io.files import remove, working_folder
from hydrosleigh.sweep.backends import BACKENDS, scheduler_address
from hydrosleigh.sweep.backends import backend as open_backend
from hydrosleigh.sweep.points import compute_chunk, preflight
from hydrosleigh.sweep.spec import SweepSpec
from hydrosleigh.sweep.store import (
    FINAL,
    SWEEP_FILES,
    SweepFolder,
    _require,
    estimate_bytes,
    to_dataset,
)

__all__ = ["run"]

ProgressCallback = Callable[[int, int], None]


def _count(name: str, value, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise TypeError(f"{name} must be an integer, got {value!r}")
    if value < low:
        raise ValueError(f"{name} must be >= {low}, got {value}")
    return int(value)


def _free_bytes(path: Path) -> int:
    probe = path
    while not probe.exists():
        probe = probe.parent
    return shutil.disk_usage(probe).free


def _gib(n: float) -> str:
    return f"{n / 2**30:.3g} GiB"


def _plan_folder(folder: SweepFolder, resume: bool) -> str:
    """``"new"``, ``"continue"`` or ``"complete"`` for a folder that passed the rule of
    :func:`~hydrosleigh.io.files.working_folder` (new, empty or a sweep's); refuses the rest."""
    path = folder.path
    empty = not path.exists() or not any(path.iterdir())
    digest = None if empty else folder.recorded_digest()
    if digest == folder.spec.digest:
        other = folder.other_final()
        if folder.is_complete():
            return "complete"
        if other is not None:
            raise FileExistsError(
                f"{path} holds this sweep's result as {other.name}; ask for that format, or "
                "pass overwrite=True (--overwrite) to start again"
            )
        return "continue" if folder.has_work() else "new"
    if resume:
        raise FileExistsError(f"nothing to resume: {path} holds no sweep with this spec")
    if digest is not None:
        raise FileExistsError(
            f"{path} holds a different sweep (spec digest {digest[:12]}, this one "
            f"{folder.spec.digest[:12]}); a sweep is only continued with the same spec: pass "
            "overwrite=True (--overwrite) to replace it"
        )
    if not empty:
        raise FileExistsError(
            f"output folder {path} exists and is not empty; pass overwrite=True (--overwrite) "
            "to replace it"
        )
    return "new"


def progress_bar(console):
    """The rich bar of a sweep's chunks, drawn on ``console``."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeRemainingColumn

    return Progress(
        "sweep", BarColumn(), MofNCompleteColumn(), "chunks", TimeRemainingColumn(),
        console=console, transient=True,
    )  # fmt: skip


@contextlib.contextmanager
def _reporter(progress, total: int) -> Iterator[ProgressCallback]:
    """A callback ``(done, total)``: the user's, a rich bar on stderr, or nothing."""
    console = None
    if progress is True:
        from rich.console import Console

        console = Console(stderr=True)
    if callable(progress):
        yield progress
    elif console is not None and console.is_terminal:
        bar = progress_bar(console)
        task = bar.add_task("sweep", total=total)
        with bar:
            yield lambda done, _total: bar.update(task, completed=done)
    else:
        yield lambda done, _total: None


def run(
    spec: SweepSpec | str | os.PathLike[str],
    out: str | os.PathLike[str] | None = None,
    *,
    backend: str = "serial",
    workers: int | None = None,
    scheduler: str | None = None,
    timeout: float = 10.0,
    progress: bool | ProgressCallback = False,
    overwrite: bool = False,
    resume: bool = False,
    format: str = "zarr",
    retries: int = 3,
    compute: Callable[[SweepSpec, int], dict] = compute_chunk,
):
    """Run a sweep; return its :class:`xarray.Dataset` (swept parameters as dimensions).

    Parameters
    ----------
    spec
        A :class:`~hydrosleigh.sweep.SweepSpec`, or the path of a SWEEP.toml file
        (:func:`~hydrosleigh.io.sweep_config.load_sweep`).
    out
        Output folder (see :mod:`hydrosleigh.sweep.store`): the result is written there and
        returned lazily, and an interrupted sweep continues from its finished chunks. It
        follows the rule of :func:`~hydrosleigh.io.files.working_folder` (new, empty or a
        sweep's; locked for the whole run). With ``None`` the sweep runs in memory and
        nothing is written.
    backend
        ``"serial"``, ``"processes"`` (local processes) or ``"dask"`` (dask.distributed: a
        ``LocalCluster`` of ``workers`` single-threaded processes, or the cluster of
        ``scheduler``).
    workers
        Worker processes (default: the number of cores).
    scheduler, timeout
        Address of an existing dask scheduler and how long to wait for it to answer (s).
    progress
        ``True`` for a progress bar on stderr (when it is a terminal), or a callable
        ``progress(done, total)`` in chunks; off by default.
    overwrite, resume
        Replace an earlier sweep in ``out`` (its files only); or insist on continuing one
        (an existing folder with the same spec is continued anyway, one with another spec
        is refused).
    format
        ``"zarr"`` (``sweep.zarr``) or ``"netcdf"`` (``sweep.nc``).
    retries
        How many times a chunk whose worker process died is computed again.
    compute
        ``compute(spec, index) -> {name: array}`` for one chunk: the seam for a faster path
        (default :func:`~hydrosleigh.sweep.points.compute_chunk`).

    Raises
    ------
    ValueError, TypeError, FileExistsError, ImportError
        Bad input, before any work: an unknown parameter or quantity, an empty grid, a design
        the model refuses, a sweep too large for the free disk space, a scheduler that does
        not answer, an output folder that holds something else.
    SweepPointError
        A point could not be computed (the message names it).
    WorkerLost
        A chunk's worker died more than ``retries`` times.
    """
    if isinstance(spec, str | os.PathLike):
        from hydrosleigh.io.sweep_config import load_sweep

        spec = load_sweep(spec)
    if not isinstance(spec, SweepSpec):
        raise TypeError(f"spec must be a SweepSpec or a SWEEP.toml path, got {spec!r}")
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {', '.join(BACKENDS)}, got {backend!r}")
    if workers is not None:
        workers = _count("workers", workers, 1)
    if scheduler is not None and backend != "dask":
        raise ValueError("scheduler is an address for the dask backend (backend='dask')")
    if scheduler is not None:
        scheduler_address(scheduler)
    timeout = check.positive("timeout", timeout)
    retries = _count("retries", retries, 0)
    if format not in FINAL:
        raise ValueError(f"format must be one of {', '.join(FINAL)}, got {format!r}")
    if overwrite and resume:
        raise ValueError("give overwrite or resume, not both")
    if resume and out is None:
        raise ValueError("resume needs the output folder (out)")
    if not (isinstance(progress, bool) or callable(progress)):
        raise TypeError("progress must be True, False or a callable progress(done, total)")
    _require("xarray")
    if out is not None:
        _require("zarr")
        _require("dask")
    preflight(spec)

    if out is None:
        flat = {name: np.full(spec.size, q.fill, q.dtype) for name, q in spec.outputs.items()}
        if spec.sample is not None:
            flat.update({p: np.empty(spec.size) for p in spec.parameters})

        def keep(index: int, result: dict) -> None:
            start, stop = spec.chunk_bounds(index)
            for name, arr in result.items():
                flat[name][start:stop] = arr

        with open_backend(backend, workers, scheduler, timeout, retries) as ex:
            _run_chunks(ex, spec, list(range(spec.n_chunks)), keep, progress, 0, compute)
        return to_dataset(spec, flat)

    # the folder is held (locked) for the whole run; it may be new, empty or a sweep's
    with working_folder(out, replaceable=SWEEP_FILES, marker="spec.json") as path:
        folder = SweepFolder(path, spec, format)
        plan = "new" if overwrite else _plan_folder(folder, resume)
        if plan == "complete":
            return folder.open()
        remaining = 1.0
        if plan == "continue":
            remaining = 1.0 - float(np.mean(folder.done())) / 2
        needed, free = math.ceil(remaining * estimate_bytes(spec)), _free_bytes(folder.path)
        if needed > free:
            raise ValueError(
                f"the sweep of {spec.size} points needs about {_gib(needed)} on disk, but "
                f"only {_gib(free)} is free at {folder.path}"
            )
        with open_backend(backend, workers, scheduler, timeout, retries) as ex:
            if plan == "new":
                for name in SWEEP_FILES if overwrite else ():  # an earlier sweep's only
                    remove(path / name)
                folder.create()
            done = folder.done()
            pending = [int(i) for i in np.flatnonzero(~done)]
            _run_chunks(ex, spec, pending, folder.writer(), progress, int(done.sum()), compute)
        folder.finish()
        return folder.open()


def _run_chunks(ex, spec, pending, on_result, progress, already: int, compute) -> None:
    total = spec.n_chunks
    with _reporter(progress, total) as report:
        report(already, total)
        count = already

        def record(index: int, result: dict) -> None:
            nonlocal count
            on_result(index, result)
            count += 1
            report(count, total)

        ex.run(compute, spec, pending, record)
