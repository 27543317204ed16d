"""``explore``: one self-contained HTML page of the phase plane that works offline.

The page holds the library's results for the sleigh it is written for (the energy levels, the
line ``ell``, the equilibria, the region grid of :func:`~hydrosleigh.analysis.region_labels`,
the stream functions of the body's unit motions from the flow solver, and the samples of a few
reference trajectories from :func:`~hydrosleigh.simulate`) and a script, ``explore.js`` beside
this module, that draws them, integrates the trajectories started by a click (Dormand-Prince
5(4) with its dense output, ``rtol = 1e-12``) and recomputes the model when a slider moves,
with the library's own formulas. It is plain HTML, canvas and JavaScript: no library, no
server and no network request (its content security policy forbids any).
"""

from __future__ import annotations

import base64
import html
import json
import math
import os
import re
from importlib import resources

import numpy as np

from hydrosleigh.analysis import LABELS, equilibria, region_labels
from hydrosleigh.analysis.level import LevelFrame
from hydrosleigh.flow import PotentialFlow
from hydrosleigh.integrate import State, simulate
from hydrosleigh.io import jsonable, output_file
from hydrosleigh.model import Body, Sleigh
from hydrosleigh.model.body import fluid_coefficients
from hydrosleigh.model.sleigh import as_sleigh
from hydrosleigh.plotting.phase import (
    REGION_COLOURS,
    _level_curve,
    _line_of_equilibria,
    phase_levels,
    phase_window,
    region_centres,
)

__all__ = ["explore", "page_data"]

GRID = 200
"""Cells of the region grid along each axis."""
FLOW_GRID = 80
"""Points of the flow's grid along each axis."""
REFERENCE_SAMPLES = 201
"""Samples of each reference trajectory."""
BACKWARD_REFERENCES = 2
"""How many of the reference states are also integrated backward in time."""


def explore(
    sleigh: Sleigh,
    body: Body | None = None,
    *,
    flow: PotentialFlow | None = None,
    out: str | os.PathLike[str] | None = None,
    overwrite: bool = False,
    title: str = "hydrosleigh explore",
) -> str:
    """The interactive page of the phase plane ``(omega, v1)`` of ``sleigh``, as HTML text.

    Parameters
    ----------
    sleigh
        The model the page starts from.
    body
        The body it was built from (:meth:`Sleigh.from_body`), for the sliders (the fin's
        angle, its contact point, ``kappa``), the body's outline and the flow; ``None`` (a
        sleigh given by its tensor) leaves them out and the page says so.
    flow
        The solved flow of ``body.shape`` the sleigh was built with, if it was
        (:class:`~hydrosleigh.flow.PotentialFlow`; a configuration's ``Config.flow``); an
        ellipse's sleigh uses the closed form. The streamlines come from it, or from a flow
        solved here (``tol = 1e-7``).
    out
        Also write the page to this file, by the output rule of every command
        (:func:`~hydrosleigh.io.output_file`): not a folder or a symbolic link, an existing
        file only with ``overwrite``.
    overwrite
        Replace an existing file ``out``.
    title
        The page's title.

    Returns
    -------
    str
        The page: one HTML file with everything inline.
    """
    if not isinstance(title, str):
        raise TypeError(f"title must be a str, got {type(title).__name__}")
    if out is not None:
        with output_file(out, overwrite=bool(overwrite)) as tmp:
            text = render_page(page_data(sleigh, body, flow), title)
            tmp.write_text(text, encoding="utf-8")
        return text
    return render_page(page_data(sleigh, body, flow), title)


def page_data(sleigh: Sleigh, body: Body | None = None, flow: PotentialFlow | None = None) -> dict:
    """What the page embeds: the library's results for ``sleigh`` (and ``body``, ``flow``:
    see :func:`explore`), as JSON data (non-finite numbers as ``null``)."""
    sleigh = as_sleigh(sleigh)
    if body is not None:
        _check_body(sleigh, body, flow)
    elif flow is not None:
        raise ValueError("flow: a flow needs the body it is the flow of")
    wx, wy = phase_window(sleigh)
    omega, v1 = np.meshgrid(np.linspace(-wx, wx, GRID), np.linspace(-wy, wy, GRID))
    labels = region_labels(sleigh, omega, v1)
    levels = phase_levels(sleigh)
    line = _line_of_equilibria(sleigh, (wx, wy))
    curves = [(name, h, *_level_curve(sleigh, h, 361)) for name, h in levels]
    eqs = [e for _, h in levels if h > 0 for e in equilibria(sleigh, h)]
    library = {
        "window": [wx, wy],
        "levels": [{"name": n, "h": h, "omega": om, "v1": v} for n, h, om, v in curves],
        "ell": None if line is None else [list(line[0]), list(line[1])],
        "equilibria": [{"omega": e.omega, "v1": e.v1, "stable": e.stable} for e in eqs],
        "regions": {"n": GRID, "labels": base64.b64encode(labels.astype(np.int8)).decode()},
        "note": regions_note(labels, sleigh),
    }
    names = ("J", "M", "L1", "L2", "Z", "N", "rho", "alpha", "beta", "kappa", "D", "E",
             "h0", "h1", "h2")  # fmt: skip
    data = {
        "sleigh": {n: getattr(sleigh, n) for n in names},
        "library": library,
        "colours": list(REGION_COLOURS),
        "references": _references(sleigh, omega, v1, labels),
        "body": None if body is None else _body(sleigh, body, flow),
        "flow": None if body is None else _flow(body, flow),
    }
    if body is None:
        data["flow_note"] = "the sleigh was given by its tensor, with no body"
    return jsonable(data)


def regions_note(labels: np.ndarray, sleigh: Sleigh) -> str:
    """What the region layer lacks, in words (empty if all seven regions are there)."""
    present = sorted(int(n) for n in np.unique(labels) if n > 0)
    if not present:
        return ("No regions: every state of this sleigh is a relative equilibrium "
                "(alpha = Z = L1 = 0), so the region layer is empty.")  # fmt: skip
    if len(present) == len(LABELS):
        return ""
    why = ""
    if sleigh.E == 0.0:
        why = " (Z = L1 = 0: no line of equilibria, h0 = ∞)"
    elif sleigh.rho_alpha == 0.0:
        why = " (alpha = 0: h0 = h1 = h2 = 0)"
    names = ", ".join(LABELS[n - 1] for n in present)
    return f"This sleigh has only region{'s' if len(present) > 1 else ''} {names}{why}."


def _check_body(sleigh: Sleigh, body: Body, flow: PotentialFlow | None) -> None:
    if not isinstance(body, Body):
        raise TypeError(f"body must be a hydrosleigh.model.Body or None, got "
                        f"{type(body).__name__}")  # fmt: skip
    if sleigh.kappa is None:
        raise ValueError("body: the sleigh has no kappa, so it was not built from a body")
    built = Sleigh.from_body(body, rho=sleigh.rho, kappa=sleigh.kappa, flow=flow)
    for name in ("J", "M", "L1", "L2", "Z", "alpha"):
        mine, theirs = getattr(sleigh, name), getattr(built, name)
        scale = max(abs(built.J), abs(built.M), abs(built.alpha), 1e-300)
        if not abs(mine - theirs) <= 1e-9 * scale:
            raise ValueError(f"body: the sleigh was not built from this body ({name}={mine!r}, "
                             f"the body gives {theirs!r})")  # fmt: skip


def _body(sleigh: Sleigh, body: Body, flow: PotentialFlow | None) -> dict:
    """The body in its shape frame: what the page needs to rebuild the sleigh's tensor and
    ``alpha`` for another fin (the changes of frame of :mod:`hydrosleigh.se2`)."""
    added, centre = fluid_coefficients(body.shape, flow=flow)
    outline = body.shape.outline(256)
    return {
        "outline": [outline.real.tolist(), outline.imag.tolist()],
        "mass": body.mass, "inertia": body.inertia, "com": list(body.centre_of_mass),
        "contact": list(body.contact), "angle": body.angle, "added": added.tolist(),
        "centre": [centre.real, centre.imag], "rho": sleigh.rho, "kappa": sleigh.kappa,
        "size": body.shape.size, "reach": float(np.abs(outline).max()),
    }  # fmt: skip


def _flow(body: Body, flow: PotentialFlow | None) -> dict:
    """The stream functions (shape frame) of the three unit motions and of the unit
    circulation on a grid around the body: the page adds them up for any state."""
    from hydrosleigh.plotting.flow import flow_grid

    flow = PotentialFlow(body.shape, tol=1e-7) if flow is None else flow
    z = flow_grid(body.shape, margin=1.0, resolution=FLOW_GRID)
    modes, _ = flow._modes(z)  # w of each unit motion (NaN inside): stream_function's terms
    fields = [np.where(np.isnan(w.real), np.nan, w.imag).reshape(z.shape) for w in modes.T]
    return {
        "n": FLOW_GRID, "x0": z[0, 0].real, "x1": z[0, -1].real, "y0": z[0, 0].imag,
        "y1": z[-1, 0].imag,
        "fields": [base64.b64encode(np.ascontiguousarray(f, dtype="<f8")).decode()
                   for f in fields],
    }  # fmt: skip


def _references(sleigh: Sleigh, omega, v1, labels) -> list[dict]:
    """The library's samples (scipy DOP853, ``rtol = 1e-12``) from the centre of each region:
    two periods below ``h0``, twelve e-folding times of the passage above; the first
    :data:`BACKWARD_REFERENCES` also backward in time."""
    out = []
    for k, (n, (i, j)) in enumerate(region_centres(labels).items()):
        om, v = float(omega[i, j]), float(v1[i, j])
        h = sleigh.J * om * om + sleigh.M * v * v - 2.0 * sleigh.L2 * om * v  # 2 H
        frame = LevelFrame(sleigh, 0.5 * h)
        gap = sleigh.rho_alpha**2 - frame.c**2
        if n == 1:
            root = abs(sleigh.rho_alpha) if sleigh.E == 0.0 else math.sqrt(gap)
            span = 2.0 * 2.0 * math.pi * frame.sqrt_d / root
        else:
            span = 12.0 * 2.0 * frame.sqrt_d / math.sqrt(-gap)
        for sign in (1.0, -1.0) if k < BACKWARD_REFERENCES else (1.0,):
            t = np.linspace(0.0, sign * span, REFERENCE_SAMPLES)
            tr = simulate(sleigh, State(om, v), (0.0, sign * span), t_eval=t)
            out.append({
                "region": LABELS[n - 1], "direction": "forward" if sign > 0 else "backward",
                "omega0": om, "v10": v, "t": tr.t.tolist(), "omega": tr.omega.tolist(),
                "v1": tr.v1.tolist(), "theta": tr.theta.tolist(), "x": tr.x.tolist(),
                "y": tr.y.tolist(),
            })  # fmt: skip
    return out


def render_page(data: dict, title: str) -> str:
    """The HTML page for :func:`page_data`'s ``data``: its style, its script and its data
    inline."""
    folder = resources.files("hydrosleigh.plotting")
    script = (folder / "explore.js").read_text(encoding="utf-8")
    style = (folder / "explore.css").read_text(encoding="utf-8")
    body = (folder / "explore.html").read_text(encoding="utf-8")
    blob = json.dumps(data, allow_nan=False, separators=(",", ":")).replace("</", "<\\/")
    note = data["library"]["note"]
    parts = {"title": html.escape(title), "style": style, "note": html.escape(note),
             "hidden": "" if note else " hidden", "data": blob, "script": script}  # fmt: skip
    return re.sub(r"\{\{(\w+)\}\}", lambda m: parts[m.group(1)], body)
