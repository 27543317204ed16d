"""``reproduce``: every figure of the paper as PNG and PDF, ``report.md``, ``index.html`` and
``explore.html``."""

from __future__ import annotations

import io
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from matplotlib.backends.backend_agg import FigureCanvasAgg

from hydrosleigh.io import Config, atomic_write
from hydrosleigh.model import Body
from hydrosleigh.report.document import FigureEntry, render_html, render_markdown
from hydrosleigh.report.errata import errata
from hydrosleigh.report.figures import (
    FigureResult,
    figure_1,
    figure_2,
    figure_3,
    figure_4,
    figure_5,
    figure_regions,
)

__all__ = ["FIGURES", "reproduce"]

TITLE = "The hydrodynamic Chaplygin sleigh with circulation: the paper's figures"


def _body(config: Config) -> Body:
    if config.body is None:
        raise ValueError("Figures 1, 3, 5, 6 and 7 draw the body: the config needs [body], "
                         "[fin] and [fluid] (not a [sleigh] tensor)")  # fmt: skip
    return config.body


FIGURES: dict[int, Callable[[Config], FigureResult]] = {
    1: lambda c: figure_1(_body(c).shape.outline(), complex(*_body(c).centre_of_mass)),
    2: lambda c: figure_2(),
    3: lambda c: figure_3(_body(c).shape.outline(), _body(c).contact, _body(c).angle),
    4: lambda c: figure_4(c.sleigh),
    5: lambda c: figure_5(c.sleigh, _body(c).outline()),
    6: lambda c: figure_regions(c.sleigh, _body(c).outline(), ("II", "III", "IV")),
    7: lambda c: figure_regions(c.sleigh, _body(c).outline(), ("V", "VI", "VII")),
}
"""Builders of the paper's figures, by number."""


def _save(figure, folder: Path, stem: str) -> bytes:
    FigureCanvasAgg(figure)
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=130)
    png = buffer.getvalue()
    with atomic_write(folder / f"{stem}.png", binary=True) as f:
        f.write(png)
    with atomic_write(folder / f"{stem}.pdf", binary=True) as f:
        figure.savefig(f, format="pdf")
    return png


def _summary(config: Config) -> dict[str, Any]:
    s = config.sleigh
    out: dict[str, Any] = {}
    if config.body is not None:
        b = config.body
        out["body"] = {"shape": repr(b.shape), "mass": b.mass, "inertia": b.inertia,
                       "contact (r, s)": b.contact, "fin angle υ": b.angle}  # fmt: skip
    out["sleigh"] = {n: getattr(s, n) for n in ("J", "M", "L1", "L2", "Z", "N", "rho", "alpha",
                                                 "beta", "kappa")}  # fmt: skip
    out["derived"] = {n: getattr(s, n) for n in ("D", "E", "h0", "h1", "h2")}
    return out


def reproduce(
    config: Config, folder: Path, progress: Callable[[str], None] | None = None
) -> dict[str, Any]:
    """Build every figure of the paper for ``config`` into ``folder``.

    Writes ``figure-N.png`` and ``figure-N.pdf`` for each figure, ``report.md``, a
    self-contained ``index.html`` and the interactive page it links to, ``explore.html``
    (:func:`hydrosleigh.plotting.explore.explore`). ``progress`` is called with the name of
    each step before it starts.

    Returns
    -------
    dict
        The numbers of each figure, by figure number, and the seconds each took.

    Raises
    ------
    ValueError
        If a figure cannot be drawn for ``config``; the message names what is missing.
    """
    folder = Path(folder)
    entries, images = [], {}
    for number, build in FIGURES.items():
        if progress is not None:
            progress(f"Figure {number}")
        start = time.perf_counter()
        result = build(config)
        stem = f"figure-{number}"
        images[f"{stem}.png"] = _save(result.figure, folder, stem)
        entries.append(FigureEntry(number, f"{stem}.png", f"{stem}.pdf", result.numbers,
                                   result.notes, time.perf_counter() - start))  # fmt: skip
    if progress is not None:
        progress("report")
    rows, summary = errata(), _summary(config)
    with atomic_write(folder / "report.md") as f:
        f.write(render_markdown(TITLE, summary, entries, rows))
    with atomic_write(folder / "index.html") as f:
        f.write(render_html(TITLE, summary, entries, rows, images))
    from hydrosleigh.plotting.explore import explore

    explore(config.sleigh, config.body, flow=config.flow, out=folder / "explore.html")
    return {e.number: {"numbers": e.numbers, "seconds": e.seconds} for e in entries}
