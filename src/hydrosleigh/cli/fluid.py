"""``hydrosleigh added-mass`` and ``hydrosleigh flow``: the fluid around a configuration's body."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer
from rich.table import Table
from rich.text import Text

from hydrosleigh.cli._common import (
    committed,
    out_option,
    print_json,
    print_table,
    reported,
    signals_as_exceptions,
    write_png,
)

__all__ = ["added_mass", "flow", "flow_state", "register"]

FLOW_FILES = ("streamlines.png", "pressure.png", "field.nc", "summary.json")
"""What ``hydrosleigh flow`` writes: all that ``--overwrite`` may replace."""


def _body_config(path: Path):
    from hydrosleigh.io import ConfigError, load_config

    cfg = load_config(path, require_initial=False)
    if cfg.body is None:
        raise ConfigError("this command needs a body: [body], [fin] and [fluid], not [sleigh]")
    return cfg


def added_mass_record(cfg, solve: bool = False) -> dict[str, Any]:
    """The added inertia (fin frame), ``alpha, beta`` and the geometry of ``cfg``'s body."""
    from hydrosleigh.flow import PotentialFlow
    from hydrosleigh.model import fluid_coefficients
    from hydrosleigh.se2 import change_of_frame

    body, s = cfg.body, cfg.sleigh
    flow = cfg.flow if cfg.flow is not None or not solve else PotentialFlow(body.shape)
    added, centre = fluid_coefficients(body.shape, flow=flow)
    alpha, beta = (
        (s.alpha, s.beta)
        if flow is None
        else flow.circulation_constants(s.kappa, body.contact, body.angle)
    )
    c = body.shape.centroid
    return {
        "shape": type(body.shape).__name__,
        "method": "closed form" if flow is None else "boundary integral (Nystrom)",
        "added_inertia": change_of_frame(s.rho * added, body.contact, body.angle).tolist(),
        "order": ["omega", "v1", "v2"],
        "frame": "fin frame (origin at the contact point, first axis along the fin)",
        "alpha": alpha,
        "beta": beta,
        "kappa": s.kappa,
        "rho": s.rho,
        "area": body.shape.area,
        "centroid": [c.real, c.imag],
        "centre_of_circulation": [centre.real, centre.imag],
        "nodes": None if flow is None else flow.nodes,
        "error_estimate": 0.0 if flow is None else flow.error,
        "notes": list(cfg.notes),
    }


def added_mass(
    config: Annotated[
        Path, typer.Argument(metavar="SHAPE", help="TOML: \\[body], \\[fin], \\[fluid].")
    ],
    json_output: Annotated[bool, typer.Option("--json", help="Print JSON instead.")] = False,
    solve: Annotated[
        bool, typer.Option("--solve", help="Use the flow solver for an ellipse too.")
    ] = False,
) -> None:
    """Added inertia (fin frame), circulation constants alpha, beta and area of a body."""
    with reported(), signals_as_exceptions():
        record = added_mass_record(_body_config(config), solve)
        committed()
    if json_output:
        print_json(record)
        return
    table = Table(title=f"hydrosleigh added-mass {config.name}", show_header=False)
    rows = [("shape", record["shape"]), ("method", record["method"])]
    for name, row in zip(record["order"], record["added_inertia"], strict=True):
        rows.append((f"added inertia, {name} row", "  ".join(f"{v:.10g}" for v in row)))
    rows += [(k, f"{record[k]:.10g}") for k in ("alpha", "beta", "area")]
    rows += [("centroid", "({:.10g}, {:.10g})".format(*record["centroid"])),
             ("centre of circulation", "({:.10g}, {:.10g})".format(
                 *record["centre_of_circulation"])),
             ("boundary nodes", str(record["nodes"] or "none (closed form)")),
             ("error estimate", f"{record['error_estimate']:.2g}")]  # fmt: skip
    rows += [("note", n) for n in record["notes"]]
    for key, value in rows:
        table.add_row(key, Text(value))
    print_table(table)


def flow_state(cfg) -> dict[str, Any]:
    """The body's velocity and acceleration (shape frame) at the initial state of ``cfg``,
    from the constrained equations (E:Constrained_2D_circulation), and the shape frame's pose.
    """
    from hydrosleigh.dynamics import constrained_rhs

    body, s, st = cfg.body, cfg.sleigh, cfg.initial
    xi_fin = np.array([st.omega, st.v1, st.v2])
    mu_dot = constrained_rhs(0.0, np.concatenate([s.tensor @ xi_fin, st.pose]), *s.full_args)
    xi_dot_fin = np.linalg.solve(s.tensor, mu_dot[:3])
    theta = st.theta - body.angle  # the shape frame is the fin frame turned back by upsilon
    origin = complex(st.x, st.y) - complex(math.cos(theta), math.sin(theta)) * complex(
        *body.contact
    )
    return {
        "xi": body.velocity_in_shape_frame(xi_fin),
        "xi_dot": body.velocity_in_shape_frame(xi_dot_fin),
        "pose": (theta, origin.real, origin.imag),
    }


def flow(
    config: Annotated[Path, typer.Argument(metavar="CONFIG", help="TOML run configuration.")],
    out: Annotated[Path, out_option("Output folder to create.")],
    resolution: Annotated[int, typer.Option(min=20, max=1000, help="Grid points per axis.")] = 200,
    overwrite: Annotated[
        bool, typer.Option("--overwrite", help="Replace the output of an earlier run in OUT.")
    ] = False,
) -> None:
    """Streamlines and pressure around the body at the initial state, in the body frame and
    in the space frame (PNG), and the field as netCDF (with the data extra)."""
    from matplotlib.figure import Figure

    from hydrosleigh.flow import PotentialFlow
    from hydrosleigh.io import jsonable, output_folder, write_json
    from hydrosleigh.plotting.flow import flow_grid, plot_pressure, plot_streamlines

    with reported(), signals_as_exceptions():
        cfg = _body_config(config)
        with output_folder(out, overwrite=overwrite, replaceable=FLOW_FILES) as folder:
            flow_ = cfg.flow if cfg.flow is not None else PotentialFlow(cfg.body.shape)
            state = flow_state(cfg)
            xi, xi_dot, pose, kappa, rho = (state["xi"], state["xi_dot"], state["pose"],
                                            cfg.sleigh.kappa, cfg.sleigh.rho)  # fmt: skip
            shape = cfg.body.shape
            body_field = flow_.field(flow_grid(shape, resolution=resolution), xi, kappa,
                                     xi_dot, rho)  # fmt: skip
            space_field = flow_.field(flow_grid(shape, pose, resolution=resolution), xi, kappa,
                                      xi_dot, rho, pose)  # fmt: skip
            lines = Figure(figsize=(12.0, 5.5), layout="constrained")
            left, right = lines.subplots(1, 2)
            plot_streamlines(shape, body_field, left, relative=True)
            left.set_title("relative to the body (body frame)")
            plot_streamlines(shape, space_field, right)
            right.set_title("the fluid's motion (space frame)")
            write_png(folder / "streamlines.png", lines)
            pressure = Figure(figsize=(12.0, 5.0), layout="constrained")
            left, right = pressure.subplots(1, 2)
            plot_pressure(shape, body_field, left)
            plot_pressure(shape, space_field, right)
            write_png(folder / "pressure.png", pressure)
            written = ["streamlines.png", "pressure.png"]
            try:
                import xarray  # noqa: F401
            except ImportError:
                pass
            else:
                _write_field(folder / "field.nc", body_field, cfg, flow_)
                written.append("field.nc")
            force = flow_.force(xi, xi_dot, kappa, rho)
            summary = {"xi (shape frame)": xi, "xi_dot (shape frame)": xi_dot,
                       "pose of the shape frame": pose, "kappa": kappa, "rho": rho,
                       "pressure force (torque, F1, F2), shape frame": force,
                       "boundary nodes": flow_.nodes, "error estimate": flow_.error,
                       "notes": list(cfg.notes)}  # fmt: skip
            write_json(folder / "summary.json", jsonable(summary))
            committed()
    table = Table(title=f"hydrosleigh flow → {out}", show_header=False)
    table.add_row("files", Text(", ".join([*written, "summary.json"])))
    table.add_row("boundary nodes", Text(str(flow_.nodes)))
    table.add_row("pressure force (torque, F1, F2)", Text("  ".join(f"{v:.6g}" for v in force)))
    print_table(table, written=out)


def _write_field(path: Path, field, cfg, flow_) -> None:
    """The body-frame field as netCDF, with units (SI, per unit depth) and long names."""
    import xarray as xr

    from hydrosleigh.io import write_netcdf

    data = {
        "u": (field.velocity.real, "m s-1", "fluid velocity, x component (body frame)"),
        "v": (field.velocity.imag, "m s-1", "fluid velocity, y component (body frame)"),
        "phi": (field.potential, "m2 s-1", "velocity potential"),
        "psi": (field.stream_function, "m2 s-1", "stream function"),
        "psi_relative": (field.relative_stream_function, "m2 s-1",
                         "stream function of the flow relative to the body"),
        "p": (field.pressure, "Pa", "pressure minus p_inf (unsteady Bernoulli)"),
    }  # fmt: skip
    z = field.z
    ds = xr.Dataset(
        {k: (("y", "x"), v, {"units": units, "long_name": name})
         for k, (v, units, name) in data.items()},
        coords={"x": ("x", z[0].real, {"units": "m"}), "y": ("y", z[:, 0].imag, {"units": "m"})},
        attrs={"frame": "body (shape) frame", "kappa": cfg.sleigh.kappa, "rho": cfg.sleigh.rho,
               "nodes": flow_.nodes},
    )  # fmt: skip
    write_netcdf(path, ds)


def register(app: typer.Typer) -> None:
    """Add the ``added-mass`` and ``flow`` commands to ``app``."""
    app.command("added-mass")(added_mass)
    app.command("flow")(flow)
