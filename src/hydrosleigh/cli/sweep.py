"""``hydrosleigh sweep`` and ``hydrosleigh atlas``; :func:`register` adds them to the app.

Like the other commands: bad input ends with one line ``error: <message>`` on stderr and
exit code 2, a failed computation with exit code 1, an interruption with 130 (SIGINT) or 143
(SIGTERM) (a sweep continues from its finished chunks when run again); no traceback, no
warnings.
"""

from __future__ import annotations

import contextlib
import enum
import math
import time
import tomllib
import warnings
from collections.abc import Iterator
from pathlib import Path
from typing import Annotated

import numpy as np
import typer
from rich.console import Console
from rich.table import Table
from rich.text import Text

from hydrosleigh.cli._common import (
    Terminated,
    committed,
    fail,
    out_option,
    print_table,
    reported,
    signals_as_exceptions,
    write_png,
)
from hydrosleigh.sweep.engine import progress_bar
from hydrosleigh.sweep.spec import DEFAULT_MAX_POINTS, check_budget

__all__ = ["ATLAS_FILES", "atlas", "register", "sweep"]

ATLAS_FILES = tuple(
    f"{name}.{ext}"
    for name in ("region-map", "rotation", "design", "circulation")
    for ext in ("png", "nc")
)
"""What ``hydrosleigh atlas`` writes: all that ``--overwrite`` may replace."""

Backend = enum.StrEnum("Backend", {n: n for n in ("serial", "processes", "dask")})
Format = enum.StrEnum("Format", {n: n for n in ("zarr", "netcdf")})

BackendOpt = Annotated[Backend, typer.Option(help="Where to compute the chunks.")]
WorkersOpt = Annotated[
    int | None, typer.Option(min=1, help="Worker processes (default: the number of cores).")
]
OverwriteOpt = Annotated[
    bool, typer.Option("--overwrite", help="Replace an existing output folder.")
]
MAP_SECONDS_PER_POINT = 2.5e-6
"""About the time of one point of the atlas's region map (measured: 3200^2 in 25 s)."""


@contextlib.contextmanager
def _reported(resumable: bool = False) -> Iterator[None]:
    """The common one-line errors; a point or worker that fails is a failed run (exit 1);
    warnings are not printed (a sweep records refused points in its ``status``). An
    interrupted ``resumable`` run says how to continue."""
    from hydrosleigh.sweep import SweepPointError, WorkerLost

    with reported(failures=(SweepPointError, WorkerLost)), signals_as_exceptions():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                yield
            except (KeyboardInterrupt, Terminated) as exc:
                if not resumable:
                    raise
                sig, code = ("SIGINT", 130) if isinstance(exc, KeyboardInterrupt) else (
                    "SIGTERM", 143)  # fmt: skip
                fail(f"interrupted ({sig}); a sweep keeps its finished chunks: run the same "
                     "command to continue", code)  # fmt: skip


class _Bar:
    """Counts the chunks done (and how many were done before this run); on a terminal, also
    a progress bar on stderr."""

    def __init__(self) -> None:
        self.already: int | None = None
        self.done = 0
        console = Console(stderr=True)
        self._bar = progress_bar(console) if console.is_terminal else None
        self._task = None

    def __call__(self, done: int, total: int) -> None:
        if self.already is None:
            self.already = done
            if self._bar is not None:
                self._task = self._bar.add_task("sweep", total=total, completed=done)
        self.done = done
        if self._bar is not None:
            self._bar.update(self._task, completed=done)

    def __enter__(self):
        if self._bar is not None:
            self._bar.start()
        return self

    def __exit__(self, *exc) -> None:
        if self._bar is not None:
            self._bar.stop()


def sweep(
    spec: Annotated[Path, typer.Argument(metavar="SWEEP", help="SWEEP.toml file.")],
    out: Annotated[Path, out_option("Output folder.")],
    backend: BackendOpt = Backend.serial,
    workers: WorkersOpt = None,
    scheduler: Annotated[
        str | None, typer.Option(help="Address of a running dask scheduler (with dask).")
    ] = None,
    timeout: Annotated[
        float, typer.Option(help="Seconds to wait for the dask scheduler to answer.")
    ] = 10.0,
    fmt: Annotated[Format, typer.Option("--format", help="Format of the result.")] = Format.zarr,
    overwrite: OverwriteOpt = False,
    resume: Annotated[
        bool, typer.Option("--resume", help="Continue the sweep in the output folder.")
    ] = False,
    max_points: Annotated[
        int, typer.Option(min=1, help="Work budget: the most points the sweep may have.")
    ] = DEFAULT_MAX_POINTS,
) -> None:
    """Run a parameter sweep; write the dataset (zarr or netCDF) into the output folder."""
    from hydrosleigh.io.sweep_config import load_sweep
    from hydrosleigh.sweep import run

    start = time.perf_counter()
    with _reported(resumable=True):
        spec_path, spec = spec, load_sweep(spec)
        check_budget(spec.size, spec.seconds(), max_points, "--max-points",
                     f"the sweep {spec_path.name}")  # fmt: skip
        with _Bar() as bar:
            ds = run(
                spec, out, backend=backend.value, workers=workers, scheduler=scheduler,
                timeout=timeout, progress=bar, overwrite=overwrite, resume=resume,
                format=fmt.value,
            )  # fmt: skip
        committed()
        points = int(ds.attrs["points"])
    table = Table(title=f"hydrosleigh sweep → {out}", show_header=False)
    computed = "none (the folder held the finished sweep)"
    if bar.already is not None:
        computed = f"{bar.done - bar.already} computed now, {bar.already} already done"
    for key, value in [
        ("points", f"{points} ({' x '.join(f'{d} {n}' for d, n in ds.sizes.items())})"),
        ("quantities", ", ".join(ds.data_vars)),
        ("chunks", computed),
        ("backend", backend.value),
        ("result", str(Path(out) / ("sweep.zarr" if fmt is Format.zarr else "sweep.nc"))),
        ("time", f"{time.perf_counter() - start:.1f} s"),
    ]:
        table.add_row(key, Text(value))
    print_table(table, written=out)


def _atlas_sweeps(doc: dict, resolution: int, fraction: float) -> dict:
    """The sweeps of the atlas for the run configuration ``doc``: name -> SweepSpec."""
    from hydrosleigh.io.config import load_config_document
    from hydrosleigh.sweep import Axis, SweepSpec

    cfg = load_config_document(doc)
    ini = cfg.initial
    angle = math.atan2(ini.v1, ini.omega) if (ini.omega, ini.v1) != (0.0, 0.0) else math.pi / 2
    at_energy = (Axis("initial.energy_fraction", values=(fraction,)),
                 Axis("initial.angle", values=(angle,)))  # fmt: skip
    design_q = ("h0", "h", "period", "delta_theta")
    specs = {
        "rotation": SweepSpec(doc, ("h", "h0", "delta_theta"), grid=(
            Axis("initial.energy_fraction", start=0.01, stop=0.98, num=4 * resolution),
            Axis("initial.angle", values=(angle,)),
        )),
    }  # fmt: skip
    if cfg.body is not None:  # the fin along the body's length, at every angle
        outline = cfg.body.shape.outline(256).real
        specs["design"] = SweepSpec(doc, design_q, grid=(
            Axis("fin.angle", start=-math.pi / 2, stop=math.pi / 2, num=resolution),
            Axis("fin.contact[0]", start=float(outline.min()), stop=float(outline.max()),
                 num=resolution),
            *at_energy,
        ))  # fmt: skip
        name, scale = "fluid.kappa", abs(cfg.sleigh.kappa or 0.0) or 1.0
    else:
        name, scale = "sleigh.alpha", abs(cfg.sleigh.alpha) or 1.0
    specs["circulation"] = SweepSpec(doc, design_q, grid=(
        Axis(name, start=-2 * scale, stop=2 * scale, num=2 * resolution + 1), *at_energy,
    ))  # fmt: skip
    return specs


def atlas(
    config: Annotated[Path, typer.Argument(metavar="CONFIG", help="TOML run configuration.")],
    out: Annotated[Path, out_option("Output folder to create.")],
    resolution: Annotated[
        int, typer.Option(min=3, max=400, help="Grid points along each design axis.")
    ] = 31,
    fraction: Annotated[
        float, typer.Option(help="Energy of the design maps, as a fraction of each h0 (< 1).")
    ] = 0.5,
    backend: BackendOpt = Backend.serial,
    workers: WorkersOpt = None,
    overwrite: OverwriteOpt = False,
    max_points: Annotated[
        int, typer.Option(min=1, help="Work budget: the most points of the atlas's sweeps.")
    ] = DEFAULT_MAX_POINTS,
) -> None:
    """The design atlas of a configuration: region map, rotation and design maps (PNG, netCDF)."""
    from matplotlib.figure import Figure

    from hydrosleigh.io import load_config, output_folder, write_netcdf
    from hydrosleigh.plotting import atlas as figures
    from hydrosleigh.plotting.phase import phase_window
    from hydrosleigh.sweep import region_map, run

    with _reported():
        if not 0.0 < fraction < 1.0:
            raise ValueError(f"--fraction must be in (0, 1) (below h0), got {fraction}")
        cfg = load_config(config)
        doc = tomllib.loads(config.read_text(encoding="utf-8"))
        specs = _atlas_sweeps(doc, resolution, fraction)
        n = 8 * resolution  # the region map is n x n
        points = n * n + sum(spec.size for spec in specs.values())
        seconds = n * n * MAP_SECONDS_PER_POINT + sum(spec.seconds() for spec in specs.values())
        check_budget(points, seconds, max_points, "--max-points",
                     f"--resolution {resolution}: the atlas")  # fmt: skip
        with output_folder(out, overwrite=overwrite, replaceable=ATLAS_FILES) as folder:
            wx, wy = phase_window(cfg.sleigh)
            data = {"region-map": region_map(cfg.sleigh, np.linspace(-wx, wx, n),
                                             np.linspace(-wy, wy, n))}  # fmt: skip
            for name, spec in specs.items():
                data[name] = run(spec, backend=backend.value, workers=workers, progress=True)
            for name, ds in data.items():
                if name in ("design", "circulation"):
                    fig = figures.design_figure(ds)
                else:
                    fig = Figure(figsize=(7, 5.5), layout="constrained")
                    draw = (
                        figures.plot_region_map if name == "region-map" else figures.plot_rotation
                    )
                    draw(ds, ax=fig.subplots())
                write_png(folder / f"{name}.png", fig)
                write_netcdf(folder / f"{name}.nc", ds)
            committed()
    table = Table(title=f"hydrosleigh atlas → {out}", show_header=False)
    for name in data:
        table.add_row(name, Text(f"{name}.png, {name}.nc"))
    print_table(table, written=out)


def register(app: typer.Typer) -> None:
    """Add the ``sweep`` and ``atlas`` commands to ``app``."""
    app.command("sweep")(sweep)
    app.command("atlas")(atlas)
