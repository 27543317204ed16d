"""``hydrosleigh ensemble``: many trajectories of one sleigh with the compiled DOP853."""

from __future__ import annotations

import enum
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
from hydrosleigh.integrate import ENSEMBLE_SYSTEMS

__all__ = ["ensemble", "register"]

System = enum.StrEnum("System", {name: name for name in ENSEMBLE_SYSTEMS})


def _read_initial(path: Path, samples: int) -> np.ndarray:
    """The states of the ``.npy`` file ``path``, checked from its header before the data is
    read: a regular file, not a ``.npz`` archive nor a pickle, an array of real numbers (float
    or integer) of shape ``(n, 5)`` or ``(n, 6)``, as long as its header says, and a result of
    ``n x samples`` states within :data:`~hydrosleigh.integrate._ensemble.MAX_VALUES`."""
    from hydrosleigh import _validate as check
    from hydrosleigh.integrate._ensemble import MAX_VALUES, check_result_size

    name = f"--initial {path}"
    size = check.regular_file("--initial", path)
    fmt = np.lib.format
    with open(path, "rb") as f:
        if f.read(4) == b"PK\x03\x04":
            raise ValueError(f"{name}: a .npz archive; give one array as a .npy file "
                             "(numpy.save)")  # fmt: skip
        f.seek(0)
        try:
            version = fmt.read_magic(f)
            read = fmt.read_array_header_1_0 if version == (1, 0) else fmt.read_array_header_2_0
            shape, _, dtype = read(f)
        except ValueError as exc:
            raise ValueError(f"{name}: not a .npy array ({exc})") from None
        if dtype.hasobject:
            raise ValueError(f"{name}: holds Python objects (a pickle), which are never loaded")
        if dtype.kind not in "iuf" or dtype.fields is not None or dtype.subdtype is not None:
            raise ValueError(f"{name}: must hold real numbers (float or integer), got dtype "
                             f"{dtype}")  # fmt: skip
        if len(shape) != 2 or shape[1] not in (5, 6):
            raise ValueError(f"{name}: must have shape (n, 5) (omega, v1, theta, x, y) or "
                             f"(n, 6) with v2 last, got shape {shape}")  # fmt: skip
        check_result_size(shape[0], samples, MAX_VALUES, "split --initial or lower --samples")
        expected = f.tell() + shape[0] * shape[1] * dtype.itemsize
        if size != expected:
            raise ValueError(f"{name}: {size} bytes, but its header describes {expected}: "
                             "truncated or not written by numpy.save")  # fmt: skip
        f.seek(0)
        return fmt.read_array(f, allow_pickle=False)


def ensemble(
    config: Annotated[Path, typer.Argument(metavar="CONFIG", help="TOML run configuration.")],
    initial: Annotated[
        Path, typer.Option("--initial", "-i", help="(n, 5) .npy of omega, v1, theta, x, y.")
    ],
    out: Annotated[Path, out_option("The .npy file to write.")],
    samples: Annotated[
        int, typer.Option(min=0, help="States at this many evenly spaced times (0: the end).")
    ] = 0,
    system: Annotated[System, typer.Option(help="Equations to integrate.")] = System.reduced,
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
        if samples == 1:
            raise ValueError("--samples must be 0 (the final states) or at least 2")
        states = _read_initial(initial, samples)
        rows = states.shape[0]
        r = cfg.run
        rtol = max(r.rtol, 100 * np.finfo(float).eps)  # scipy's floor, as simulate
        t_eval = np.linspace(0.0, r.t_final, samples) if samples else None
        with output_file(out, overwrite=overwrite) as tmp:
            result = run(cfg.sleigh, states, r.t_final, rtol=rtol, atol=r.atol, t_eval=t_eval,
                         system=system.value)  # fmt: skip
            with open(tmp, "wb") as f:
                np.save(f, result)
            committed()
    table = Table(title=f"hydrosleigh ensemble → {out}", show_header=False)
    table.add_row("trajectories", Text(f"{rows}, {system.value} system, t in [0, {r.t_final:g}]"))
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
