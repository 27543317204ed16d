"""The ``hydrosleigh`` command line: thin wrappers around :mod:`hydrosleigh.io` and friends.

Every failure ends the command with one line ``error: <message>`` on stderr and nothing else
there: bad input and usage errors exit 2, a failed run 1, an interrupt 130 (SIGINT) or 143
(SIGTERM); nothing is left on disk. Numerical warnings never reach stderr: those of a
simulation are notes in ``summary.json``, those of an analysis are errors.
"""

from __future__ import annotations

import dataclasses
import enum
import warnings
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.table import Table
from rich.text import Text

from hydrosleigh.cli import ensemble as ensemble_commands
from hydrosleigh.cli import explore as explore_commands
from hydrosleigh.cli import figures as figure_commands
from hydrosleigh.cli import fluid as fluid_commands
from hydrosleigh.cli import sweep as sweep_commands
from hydrosleigh.cli import swim as swim_commands
from hydrosleigh.cli._common import (
    OneLineErrors,
    can_encode,
    committed,
    out_option,
    print_json,
    print_table,
    print_text,
    progress_bar,
    reported,
    signals_as_exceptions,
    write_png,
)
from hydrosleigh.integrate import DEFAULT_MAX_SAMPLES, DEFAULT_MAX_STEPS, METHODS, SYSTEMS
from hydrosleigh.io import (
    EXAMPLE,
    OUTPUT_FILES,
    Config,
    ConfigError,
    load_config,
    load_config_text,
    output_folder,
    run_summary,
    vortex_columns,
    write_csv,
    write_json,
    write_netcdf,
)

__all__ = ["app"]

app = typer.Typer(
    name="hydrosleigh",
    help="The hydrodynamic Chaplygin sleigh with circulation: simulate and analyse.",
    cls=OneLineErrors,
    add_completion=False,
    pretty_exceptions_enable=False,
)

System = enum.StrEnum("System", {name: name for name in SYSTEMS})
Method = enum.StrEnum("Method", {name: name for name in METHODS})

ConfigArg = Annotated[
    Path | None,
    typer.Argument(metavar="CONFIG", help="TOML run configuration.", show_default=False),
]
ExampleOpt = Annotated[
    bool, typer.Option("--example", help="Use the built-in example configuration instead.")
]


def _config(path: Path | None, example: bool) -> Config:
    if example == (path is not None):
        raise ValueError("give either a CONFIG file or --example")
    return load_config_text(EXAMPLE) if example else load_config(path)


def _notes(caught: list[warnings.WarningMessage]) -> list[str]:
    return sorted({f"{w.category.__name__}: {w.message}" for w in caught})


@app.command()
def simulate(
    out: Annotated[Path, out_option("Output folder to create.")],
    config: ConfigArg = None,
    example: ExampleOpt = False,
    overwrite: Annotated[
        bool,
        typer.Option("--overwrite", help="Replace the output of an earlier run in FOLDER."),
    ] = False,
    system: Annotated[System, typer.Option(help="Equations to integrate.")] = System.reduced,
    method: Annotated[
        Method, typer.Option(help="A scipy solve_ivp method, or 'exact' (the closed form).")
    ] = Method.DOP853,
    netcdf: Annotated[bool, typer.Option("--netcdf", help="Also write trajectory.nc.")] = False,
    streamlines: Annotated[
        int,
        typer.Option(
            min=0,
            max=10,
            help="Draw the flow's streamlines around the body at this many instants in "
            "trajectory.png (needs \\[\\[vortex]] entries or \\[shedding]).",
        ),
    ] = 0,
    max_steps: Annotated[
        int, typer.Option(min=1, help="Work budget: the most solver steps a run may take.")
    ] = DEFAULT_MAX_STEPS,
    max_samples: Annotated[
        int, typer.Option(min=1, help="The most samples (\\[run] samples) a run may keep.")
    ] = DEFAULT_MAX_SAMPLES,
    progress: Annotated[
        bool | None,
        typer.Option(
            "--progress/--no-progress",
            help="Progress bar on stderr (default: when stderr is a terminal).",
            show_default=False,
        ),
    ] = None,
) -> None:
    """Integrate a configuration; write trajectory.csv, trajectory.png and summary.json
    (and vortices.csv with \\[\\[vortex]] entries or \\[shedding])."""
    with reported(), signals_as_exceptions(), warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        cfg = _config(config, example)
        if streamlines and cfg.vortices is None and cfg.shedding is None:
            raise ValueError("--streamlines needs [[vortex]] entries or [shedding] in the "
                             "configuration")  # fmt: skip
        run = None
        with output_folder(out, overwrite=overwrite, replaceable=OUTPUT_FILES) as folder:
            if cfg.shedding is not None:  # segments of their own: no progress bar
                run = cfg.shed(system.value, method.value, max_steps=max_steps,
                               max_samples=max_samples)  # fmt: skip
                trajectory = run.trajectory()
            else:
                with progress_bar(progress) as report:
                    trajectory = cfg.simulate(
                        system=system.value, method=method.value, max_steps=max_steps,
                        max_samples=max_samples, progress=report,
                    )  # fmt: skip
            write_csv(folder / "trajectory.csv", trajectory.columns())
            if "vortex_x" in trajectory.extra:
                write_csv(folder / "vortices.csv", vortex_columns(trajectory))
            from hydrosleigh.plotting import trajectory_figure

            t0, t1 = float(trajectory.t[0]), float(trajectory.t[-1])
            instants = [t0 + (t1 - t0) * k / max(streamlines - 1, 1) for k in range(streamlines)]
            drawn = cfg.vortices if run is None else run.vortices  # shed: from their release
            figure = trajectory_figure(trajectory, cfg.body, drawn, instants)
            write_png(folder / "trajectory.png", figure)
            if netcdf:
                write_netcdf(folder / "trajectory.nc", trajectory.to_xarray())
            summary = run_summary(cfg, trajectory, notes=_notes(caught), shedding=run)
            write_json(folder / "summary.json", summary)
            files = sorted(p.name for p in folder.iterdir())
            committed()
    arrow = "→" if can_encode("→") else "->"
    table = Table(title=Text(f"hydrosleigh simulate {arrow} {out}"), show_header=False)
    energy, run = summary["energy"], summary["integrator"]
    drift = energy["max_relative_drift"]
    drift = "undefined (H(0) = 0)" if drift is None else f"{drift:.3g}"
    rows = [
        ("system, method", f"{run['system']}, {run['method']}"),
        ("t", f"[{run['t_span'][0]:g}, {run['t_span'][1]:g}], {run['samples']} samples"),
        ("H(0)", f"{energy['initial']:.12g}"),
        ("max |H(t) - H(0)| / H(0)", drift),
        ("right-hand side evaluations", str(run.get("nfev", "none (closed form)"))),
        ("files", ", ".join(files)),
    ]
    drifts = {k: v for k, v in summary.get("vortices", {}).items() if k.endswith("drift")}
    rows += [
        (f"vortices: {k}", "undefined" if v is None else f"{v:.3g}") for k, v in drifts.items()
    ]
    rows += [("note", note) for note in summary["notes"]]
    for key, value in rows:
        table.add_row(key, Text(value))
    print_table(table, written=out)


def _rows(value: Any, prefix: str = "") -> Iterator[tuple[str, str]]:
    """``(dotted key, text)`` for each leaf of nested mappings and dataclasses."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        value = {f.name: getattr(value, f.name) for f in dataclasses.fields(value)}
    if isinstance(value, Mapping):
        for key, item in value.items():
            yield from _rows(item, f"{prefix}{key}.")
        return
    if isinstance(value, enum.Enum):
        value = value.value
    text = f"{value:.12g}" if isinstance(value, float) else str(value)
    yield prefix.rstrip("."), text


@app.command()
def analyze(
    config: ConfigArg = None,
    json_output: Annotated[bool, typer.Option("--json", help="Print JSON instead.")] = False,
    example: ExampleOpt = False,
) -> None:
    """Critical energies, regime, region, monodromy or limit circles of a configuration."""
    from hydrosleigh.analysis.summary import analyze as analyze_sleigh

    with reported(), signals_as_exceptions(), warnings.catch_warnings():
        warnings.simplefilter("error")  # a numerical warning makes the result doubtful
        cfg = _config(config, example)
        if cfg.initial.v2 != 0.0:
            raise ConfigError(
                f"[initial] v2 must be 0 for the analysis (the fin's constraint), "
                f"got {cfg.initial.v2}"
            )
        result = analyze_sleigh(cfg.sleigh, cfg.initial)
        committed()  # a signal lost while numba compiled still ends the command
    if json_output:
        print_json(result)
        return
    table = Table(title="hydrosleigh analyze")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    for key, text in _rows(result):
        table.add_row(Text(key), Text(text))
    print_table(table)


@app.command()
def cite() -> None:
    """BibTeX for the paper and for this package."""
    from hydrosleigh import cite as bibtex

    with reported():
        print_text(bibtex())


ensemble_commands.register(app)
explore_commands.register(app)
figure_commands.register(app)
fluid_commands.register(app)
sweep_commands.register(app)
swim_commands.register(app)
