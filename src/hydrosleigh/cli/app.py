"""The ``hydrosleigh`` command line: thin wrappers around :mod:`hydrosleigh.io` and friends.

Bad input (a config that breaks a rule, an existing output folder, ...) ends the command with
one line ``error: <message>`` on stderr and exit code 2; nothing is left on disk.
"""

from __future__ import annotations

import contextlib
import dataclasses
import enum
import json
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Annotated, Any, NoReturn

import typer
from rich.console import Console
from rich.table import Table
from rich.text import Text

from hydrosleigh.integrate import METHODS, SYSTEMS
from hydrosleigh.io import (
    EXAMPLE,
    Config,
    atomic_write,
    jsonable,
    load_config,
    load_config_text,
    output_folder,
    run_summary,
    write_csv,
    write_json,
    write_netcdf,
)

__all__ = ["app"]

app = typer.Typer(
    name="hydrosleigh",
    help="The hydrodynamic Chaplygin sleigh with circulation: simulate and analyse.",
    no_args_is_help=True,
    add_completion=False,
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


def _fail(message: str, code: int = 2) -> NoReturn:
    typer.echo(f"error: {' '.join(message.split())}", err=True)
    raise typer.Exit(code)


@contextlib.contextmanager
def _reported() -> Iterator[None]:
    """Turn refusals into one line on stderr: bad input exits 2, a failed integration 1."""
    try:
        yield
    except (ValueError, OSError, ImportError, ArithmeticError) as exc:
        _fail(str(exc))
    except RuntimeError as exc:
        _fail(str(exc), code=1)


def _config(path: Path | None, example: bool) -> Config:
    if example == (path is not None):
        raise ValueError("give either a CONFIG file or --example")
    return load_config_text(EXAMPLE) if example else load_config(path)


def _write_png(path: Path, figure) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(figure)
    with atomic_write(path, binary=True) as f:
        figure.savefig(f, format="png", dpi=120)


@app.command()
def simulate(
    out: Annotated[Path, typer.Option("--out", "-o", help="Output folder to create.")],
    config: ConfigArg = None,
    example: ExampleOpt = False,
    overwrite: Annotated[
        bool, typer.Option("--overwrite", help="Replace an existing non-empty output folder.")
    ] = False,
    system: Annotated[System, typer.Option(help="Equations to integrate.")] = System.reduced,
    method: Annotated[
        Method, typer.Option(help="A scipy solve_ivp method, or 'exact' (the closed form).")
    ] = Method.DOP853,
    netcdf: Annotated[bool, typer.Option("--netcdf", help="Also write trajectory.nc.")] = False,
) -> None:
    """Integrate a configuration; write trajectory.csv, trajectory.png and summary.json."""
    with _reported():
        cfg = _config(config, example)
        with output_folder(out, overwrite=overwrite) as folder:
            trajectory = cfg.simulate(system=system.value, method=method.value)
            summary = run_summary(cfg, trajectory)
            write_csv(folder / "trajectory.csv", trajectory.columns())
            from hydrosleigh.plotting import trajectory_figure

            _write_png(folder / "trajectory.png", trajectory_figure(trajectory, body=cfg.body))
            if netcdf:
                write_netcdf(folder / "trajectory.nc", trajectory.to_xarray())
            write_json(folder / "summary.json", summary)
    table = Table(title=f"hydrosleigh simulate → {out}", show_header=False)
    energy, run = summary["energy"], summary["integrator"]
    drift = energy["max_relative_drift"]
    drift = "undefined (H(0) = 0)" if drift is None else f"{drift:.3g}"
    for key, value in [
        ("system, method", f"{run['system']}, {run['method']}"),
        ("t", f"[{run['t_span'][0]:g}, {run['t_span'][1]:g}], {run['samples']} samples"),
        ("H(0)", f"{energy['initial']:.12g}"),
        ("max |H(t) - H(0)| / H(0)", drift),
        ("right-hand side evaluations", str(run.get("nfev", "none (closed form)"))),
        ("files", ", ".join(sorted(p.name for p in Path(out).iterdir()))),
    ]:
        table.add_row(key, Text(value))
    Console().print(table)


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

    with _reported():
        cfg = _config(config, example)
        result = analyze_sleigh(cfg.sleigh, cfg.initial)
    if json_output:
        typer.echo(json.dumps(jsonable(result), indent=2, allow_nan=False))
        return
    table = Table(title="hydrosleigh analyze")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    for key, text in _rows(result):
        table.add_row(Text(key), Text(text))
    Console().print(table)


@app.command()
def cite() -> None:
    """BibTeX for the paper and for this package."""
    from hydrosleigh import cite as bibtex

    typer.echo(bibtex(), nl=False)
