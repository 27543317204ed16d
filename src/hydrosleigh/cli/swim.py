"""``hydrosleigh swim``: the limit cycle of a configuration's gait, its figures and swim.json."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer
from rich.table import Table
from rich.text import Text

from hydrosleigh.cli._common import (
    committed,
    out_option,
    print_table,
    reported,
    signals_as_exceptions,
    write_png,
)

__all__ = ["SWIM_EXAMPLE", "SWIM_FILES", "register", "swim", "swim_record"]

SWIM_FILES = ("swim.json", "cycle.png", "path.png", "gaits.png")
"""What ``hydrosleigh swim`` writes: all that ``--overwrite`` may replace."""

SWIM_EXAMPLE = """\
# hydrosleigh swim: an elliptical hull with a rotor, shaken sinusoidally, in a fluid with
# circulation; drag in the directions the fin allows.
[body]
shape = "ellipse"
A = 1.0
B = 0.3
density = 1.0

[fin]
contact = [-0.8, 0.0]
angle = 0.0

[fluid]
rho = 1.0
kappa = 0.5

[initial]
omega = 0.0
v1 = 0.0

[run]
t_final = 40.0
samples = 2001
rtol = 1e-11
atol = 1e-13

[actuation]
rotor_inertia = 0.2
law = "sine"
amplitude = 1.0
frequency = 0.5
bias = 0.0

[drag]
c_omega = 0.3
c_v = 0.8
"""
"""The configuration that ``hydrosleigh swim --example`` runs."""

SCALES = (0.25, 2.0)
"""The gait sweep of ``gaits.png``: amplitude and frequency from 0.25 to 2 times the given."""


def swim_record(cfg, sweep: int, max_iterations: int = 20) -> tuple[dict[str, Any], Any]:
    """The limit cycle of ``cfg``'s gait (at most ``max_iterations`` Newton steps) and, with
    ``sweep > 0``, its means over ``sweep`` amplitudes and frequencies (the others as given);
    and the cycle itself."""
    from hydrosleigh.analysis.swimming import gait_sweep, limit_cycle
    from hydrosleigh.io import ConfigError

    if cfg.actuation is None:
        raise ConfigError("swim needs [actuation]: a rotor_inertia and a periodic law")
    options = {"rtol": cfg.run.rtol, "atol": cfg.run.atol, "max_iterations": max_iterations}
    cycle = limit_cycle(cfg.sleigh, cfg.actuation, cfg.drag, **options)
    record = {
        "period": cycle.period,
        "state": cycle.state.tolist(),
        "mean_speed": cycle.mean_speed,
        "mean_v1": cycle.mean_v1,
        "mean_turning_rate": cycle.mean_turning_rate,
        "heading_drift": cycle.heading_drift,
        "mean_power": cycle.mean_power,
        "cost_of_transport": cycle.cost_of_transport,
        "floquet_multipliers": [[m.real, m.imag] for m in cycle.multipliers],
        "periodicity_residual": cycle.residual,
        "iterations": cycle.iterations,
        "parameters": cfg.to_dict(),
    }
    if sweep:
        scales = np.linspace(*SCALES, sweep)
        record["sweep"] = {"scales": scales.tolist()}
        for name in ("amplitude", "frequency"):
            values = scales * getattr(cfg.actuation, name)
            means = gait_sweep(cfg.sleigh, cfg.actuation, cfg.drag, **{name: values}, **options)
            record["sweep"][name] = {"values": values.tolist()} | {
                key: means[key].ravel().tolist() for key in ("mean_speed", "mean_power")
            }
    return record, cycle


def _figures(cfg, record: dict, cycle) -> dict[str, Any]:
    """``cycle.png`` (the reduced velocities from the initial state to the cycle),
    ``path.png`` (the run on the plane with the body) and ``gaits.png`` (the sweep)."""
    from matplotlib.figure import Figure

    from hydrosleigh import simulate
    from hydrosleigh.plotting import trajectory_figure

    run = cfg.simulate()
    orbit = simulate(cfg.sleigh, (*cycle.state, 0.0, 0.0, 0.0), (0.0, cycle.period),
                     actuation=cfg.actuation, drag=cfg.drag, rtol=cfg.run.rtol,
                     atol=cfg.run.atol, t_eval=np.linspace(0.0, cycle.period, 201))  # fmt: skip
    phase = Figure(figsize=(6.0, 5.0), layout="constrained")
    ax = phase.subplots()
    ax.plot(run.omega, run.v1, lw=0.8, color="0.6", label="from the initial state")
    ax.plot(orbit.omega, orbit.v1, lw=2.0, color="C3", label="limit cycle")
    ax.plot(*cycle.state, "o", color="C3")
    ax.set_xlabel("omega")
    ax.set_ylabel("v1")
    ax.legend()
    figures = {"cycle.png": phase, "path.png": trajectory_figure(run, body=cfg.body)}
    if "sweep" in record:
        gaits = Figure(figsize=(11.0, 4.5), layout="constrained")
        for ax, name in zip(gaits.subplots(1, 2), ("amplitude", "frequency"), strict=True):
            data = record["sweep"][name]
            ax.plot(data["values"], data["mean_speed"], "o-", color="C0", label="mean speed")
            ax.set_xlabel(name)
            ax.set_ylabel("mean speed", color="C0")
            twin = ax.twinx()
            twin.plot(data["values"], data["mean_power"], "s--", color="C1")
            twin.set_ylabel("mean power", color="C1")
        figures["gaits.png"] = gaits
    return figures


def swim(
    out: Annotated[Path, out_option("Output folder to create.")],
    config: Annotated[
        Path | None,
        typer.Argument(
            metavar="CONFIG", help="TOML with \\[actuation], \\[drag].", show_default=False
        ),
    ] = None,
    example: Annotated[
        bool, typer.Option("--example", help="Use the built-in swim configuration instead.")
    ] = False,
    sweep: Annotated[
        int, typer.Option(min=0, max=50, help="Gaits in the sweep of gaits.png (0: none).")
    ] = 6,
    max_iterations: Annotated[
        int, typer.Option(min=1, help="Newton steps of the cycle search before it gives up.")
    ] = 20,
    overwrite: Annotated[
        bool, typer.Option("--overwrite", help="Replace the output of an earlier run in OUT.")
    ] = False,
) -> None:
    """The limit cycle of a periodic gait (shooting): swim.json, cycle.png, path.png, gaits.png."""
    from hydrosleigh.analysis.swimming import CycleNotFoundError
    from hydrosleigh.io import jsonable, load_config, load_config_text, output_folder, write_json

    with reported(failures=(CycleNotFoundError,)), signals_as_exceptions():
        if example == (config is not None):
            raise ValueError("give either a CONFIG file or --example")
        cfg = load_config_text(SWIM_EXAMPLE) if example else load_config(config)
        record, cycle = swim_record(cfg, sweep, max_iterations)
        figures = _figures(cfg, record, cycle)
        with output_folder(out, overwrite=overwrite, replaceable=SWIM_FILES) as folder:
            write_json(folder / "swim.json", jsonable(record))
            for name, figure in figures.items():
                write_png(folder / name, figure)
            files = sorted(p.name for p in folder.iterdir())
            committed()
    table = Table(title=f"hydrosleigh swim → {out}", show_header=False)
    rows = [("period", f"{record['period']:.6g}"), ("mean speed", f"{record['mean_speed']:.6g}"),
            ("mean power", f"{record['mean_power']:.6g}"),
            ("cost of transport", f"{record['cost_of_transport']:.6g}"),
            ("Floquet multipliers", ", ".join(f"{complex(*m):.4g}"
                                              for m in record["floquet_multipliers"])),
            ("periodicity residual", f"{record['periodicity_residual']:.2g}"),
            ("files", ", ".join(files))]  # fmt: skip
    for key, value in rows:
        table.add_row(key, Text(value))
    print_table(table, written=out)


def register(app: typer.Typer) -> None:
    """Add the ``swim`` command to ``app``."""
    app.command("swim")(swim)
