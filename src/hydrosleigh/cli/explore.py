"""``hydrosleigh explore``: the interactive page of the phase plane, one offline HTML file."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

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
from hydrosleigh.cli.figures import OverwriteOpt

__all__ = ["explore", "register"]


def explore(
    out: Annotated[Path, out_option("The HTML file to write.")],
    config: Annotated[
        Path | None,
        typer.Argument(
            metavar="[CONFIG]",
            help="A run configuration (default: the built-in sleigh of 'reproduce').",
            show_default=False,
        ),
    ] = None,
    overwrite: OverwriteOpt = False,
) -> None:
    """One self-contained HTML page of the phase plane: click to start trajectories, move
    the fin and the circulation, see the flow; it works offline."""
    from hydrosleigh.io import load_config, load_config_text, output_file
    from hydrosleigh.plotting.explore import explore as write_page
    from hydrosleigh.report.defaults import REPRODUCE_EXAMPLE

    with reported(), signals_as_exceptions():
        cfg = load_config_text(REPRODUCE_EXAMPLE) if config is None else load_config(config)
        with output_file(out, overwrite=overwrite) as tmp:
            text = write_page(cfg.sleigh, cfg.body, flow=cfg.flow)
            tmp.write_text(text, encoding="utf-8")
            committed()
    s = cfg.sleigh
    table = Table(title=f"hydrosleigh explore → {out}", show_header=False)
    table.add_row("size", Text(f"{len(text.encode()) / 1e6:.2f} MB, one file, no network"))
    table.add_row("h0, h1, h2", Text(f"{s.h0:.6g}, {s.h1:.6g}, {s.h2:.6g}"))
    table.add_row("open", Text("in a web browser (Chromium, Firefox, Safari)"))
    print_table(table, written=out)


def register(app: typer.Typer) -> None:
    """Add the ``explore`` command to ``app``."""
    app.command("explore")(explore)
