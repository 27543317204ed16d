"""``hydrosleigh ensemble``: many trajectories of one sleigh with the compiled DOP853."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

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
)

__all__ = ["MAX_VALUES", "ensemble", "register"]

MAX_VALUES = 100_000_000
"""The most numbers (states x samples x 5) one output file may hold (800 MB)."""


def ensemble(
    config: Annotated[Path, typer.Argument(metavar="CONFIG", help="TOML run configuration.")],
    initial: Annotated[
        Path, typer.Option("--initial", "-i", help="(n, 5) .npy of omega, v1, theta, x, y.")
    ],
    out: Annotated[Path, out_option("The .npy file to write.")],
    samples: Annotated[
        int, typer.Option(min=0, help="States at this many evenly spaced times (0: the end).")
    ] = 0,
    system: Annotated[str, typer.Option(help="reduced or constrained.")] = "reduced",
    overwrite: Annotated[
        bool, typer.Option("--overwrite", help="Replace an existing output file.")
    ] = False,
) -> None:
    """Integrate every initial state of IN.npy over [0, t_final] of the configuration
    (its [run] rtol, atol); write the final states, (n, 5), or with --samples K the states at
    K evenly spaced times, (n, K, 5)."""
    import time

    from hydrosleigh.integrate import EnsembleError
    from hydrosleigh.integrate import ensemble as run
    from hydrosleigh.io import load_config, output_file

    start = time.perf_counter()
    with reported(failures=(EnsembleError,)), signals_as_exceptions():
        if out.suffix != ".npy":
            raise ValueError(f"--out must be a .npy file, got {out.name!r}")
        cfg = load_config(config)
        try:
            states = np.load(initial, allow_pickle=False)
        except (ValueError, EOFError) as exc:
            raise ValueError(f"--initial {initial}: not a .npy array ({exc})") from None
        if samples == 1:
            raise ValueError("--samples must be 0 (the final states) or at least 2")
        rows = states.shape[0] if states.ndim else 0
        if rows * max(samples, 1) * 5 > MAX_VALUES:
            raise ValueError(f"the result would hold {rows * max(samples, 1) * 5} numbers, more "
                             f"than {MAX_VALUES}: split --initial or lower --samples")  # fmt: skip
        r = cfg.run
        rtol = max(r.rtol, 100 * np.finfo(float).eps)  # scipy's floor, as simulate
        t_eval = np.linspace(0.0, r.t_final, samples) if samples else None
        with output_file(out, overwrite=overwrite) as tmp:
            result = run(cfg.sleigh, states, r.t_final, rtol=rtol, atol=r.atol, t_eval=t_eval,
                         system=system)  # fmt: skip
            with open(tmp, "wb") as f:
                np.save(f, result)
            committed()
    table = Table(title=f"hydrosleigh ensemble → {out}", show_header=False)
    table.add_row("trajectories", Text(f"{rows}, {system} system, t in [0, {r.t_final:g}]"))
    table.add_row("result", Text(f"shape {result.shape}"))
    table.add_row(
        "rtol, atol",
        Text(
            f"{rtol:g}, {r.atol:g}"
            + (
                f" ([run] rtol={r.rtol:g} raised to scipy's floor 100 eps)"
                if rtol != r.rtol
                else ""
            )
        ),
    )
    table.add_row("time", Text(f"{time.perf_counter() - start:.2f} s"))
    print_table(table, written=out)


def register(app: typer.Typer) -> None:
    """Add the ``ensemble`` command to ``app``."""
    app.command("ensemble")(ensemble)
