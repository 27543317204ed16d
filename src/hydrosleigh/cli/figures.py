"""``hydrosleigh reproduce`` (the paper's figures and a report) and ``hydrosleigh animate``."""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table
from rich.text import Text

from hydrosleigh.cli._common import (
    committed,
    out_option,
    print_table,
    progress_bar,
    reported,
    signals_as_exceptions,
)

__all__ = ["REPORT_FILES", "animate", "register", "reproduce"]

REPORT_FILES = (
    *(f"figure-{n}.{ext}" for n in range(1, 8) for ext in ("png", "pdf")),
    "report.md",
    "index.html",
    "explore.html",
)
"""What ``hydrosleigh reproduce`` writes: all that ``--overwrite`` may replace."""

ProgressOpt = Annotated[
    bool | None,
    typer.Option(
        "--progress/--no-progress",
        help="Progress bar on stderr (default: when stderr is a terminal).",
        show_default=False,
    ),
]
MAX_FRAMES = 1000
"""The work budget of ``hydrosleigh animate`` (``--max-frames``)."""
SECONDS_PER_FRAME = 0.35
"""About the time to draw and encode one frame (measured: 200 frames of a GIF in 72 s on a
loaded two-core machine)."""

OverwriteOpt = Annotated[
    bool, typer.Option("--overwrite", help="Replace the output of an earlier run.")
]


def reproduce(
    out: Annotated[Path, out_option("Output folder to create.")],
    config: Annotated[
        Path | None,
        typer.Argument(
            metavar="[CONFIG]",
            help="A body config (default: the built-in one).",
            show_default=False,
        ),
    ] = None,
    overwrite: OverwriteOpt = False,
    progress: ProgressOpt = None,
) -> None:
    """Every figure of the paper (PNG and PDF), report.md, a self-contained index.html and
    the interactive explore.html it links to."""
    import time

    from hydrosleigh.io import load_config, load_config_text, output_folder
    from hydrosleigh.report.build import FIGURES
    from hydrosleigh.report.build import reproduce as build
    from hydrosleigh.report.defaults import REPRODUCE_EXAMPLE

    start = time.perf_counter()
    with reported(), signals_as_exceptions():
        cfg = load_config_text(REPRODUCE_EXAMPLE) if config is None else load_config(config)
        with output_folder(out, overwrite=overwrite, replaceable=REPORT_FILES) as folder:
            with progress_bar(progress, "reproducing") as report:
                done = iter(range(len(FIGURES) + 1))  # the figures, then the report

                def step(_: str) -> None:
                    if report is not None:
                        report(next(done) / (len(FIGURES) + 1))

                numbers = build(cfg, folder, progress=step)
            committed()
    table = Table(title=f"hydrosleigh reproduce → {out}", show_header=False)
    for number, entry in numbers.items():
        files = f"figure-{number}.png, .pdf ({entry['seconds']:.1f} s)"
        table.add_row(f"figure {number}", Text(files))
    table.add_row("report", Text("report.md, index.html, explore.html"))
    table.add_row("time", Text(f"{time.perf_counter() - start:.1f} s"))
    print_table(table, written=out)


def animate(
    config: Annotated[Path, typer.Argument(metavar="CONFIG", help="TOML run configuration.")],
    out: Annotated[Path, out_option("The file: .gif, or .mp4 (ffmpeg).")],
    frames: Annotated[int, typer.Option(min=2, max=5000, help="Number of frames.")] = 200,
    fps: Annotated[int, typer.Option(min=1, max=120, help="Frames per second.")] = 25,
    overwrite: OverwriteOpt = False,
    progress: ProgressOpt = None,
    max_frames: Annotated[
        int, typer.Option(min=2, help="Work budget: the most frames an animation may have.")
    ] = MAX_FRAMES,
) -> None:
    """The body moving on the plane with its path (and the \\[\\[vortex]] entries' vortices, or
    with \\[shedding] each shed vortex from its release, with theirs), as a GIF (Pillow) or an
    MP4 (ffmpeg)."""
    from matplotlib.animation import FFMpegWriter, PillowWriter

    from hydrosleigh.integrate import WorkBudgetError
    from hydrosleigh.io import load_config, output_file
    from hydrosleigh.plotting.animation import trajectory_animation

    with reported(), signals_as_exceptions(), warnings.catch_warnings():
        # matplotlib warns when an animation it never drew is deleted (after a refusal)
        warnings.simplefilter("ignore")
        if frames > max_frames:
            raise WorkBudgetError(
                f"--frames {frames} is about {frames * SECONDS_PER_FRAME:.0f} s of drawing "
                f"(about {SECONDS_PER_FRAME} s a frame): more than --max-frames={max_frames}; "
                "raise --max-frames"
            )
        suffix = out.suffix.lower()
        if suffix not in (".gif", ".mp4"):
            raise ValueError(f"--out must end in .gif or .mp4, got {out.name!r}")
        if suffix == ".mp4" and not FFMpegWriter.isAvailable():
            raise ValueError("an .mp4 needs ffmpeg, which is not installed: write a .gif")
        cfg = load_config(config)
        anim = None
        try:
            with output_file(out, overwrite=overwrite) as tmp:
                run = None if cfg.shedding is None else cfg.shed()
                trajectory = cfg.simulate() if run is None else run.trajectory()
                drawn = cfg.vortices if run is None else run.vortices  # shed: from their release
                outline = None if cfg.body is None else cfg.body.outline()
                anim = trajectory_animation(trajectory, outline, frames, drawn)
                writer = PillowWriter(fps=fps) if suffix == ".gif" else FFMpegWriter(fps=fps)
                with progress_bar(progress, "frames") as bar:
                    anim.save(tmp, writer=writer, progress_callback=None if bar is None else (
                        lambda i, n: bar((i + 1) / n)))  # fmt: skip
                committed()
        finally:
            del anim
    table = Table(title=f"hydrosleigh animate → {out}", show_header=False)
    table.add_row("frames", Text(f"{frames} at {fps} per second"))
    table.add_row("t", Text(f"[0, {cfg.run.t_final:g}]"))
    print_table(table, written=out)


def register(app: typer.Typer) -> None:
    """Add the ``reproduce`` and ``animate`` commands to ``app``."""
    app.command("reproduce")(reproduce)
    app.command("animate")(animate)
