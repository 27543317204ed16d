"""Make the figures of docs/fluid.md: ``python docs/flow_figures.py`` (from the repository root).

``docs/images/flow-convergence.png``: error against the number of unknowns per shape,
against closed forms (ellipses; square and triangle by their Schwarz-Christoffel maps; the
Kutta circulation of a Karman-Trefftz foil) and a conformal map (Joukowski foil).
``docs/images/flow-foil-streamlines.png``: streamlines of the flow relative to a NACA 2412
section moving at 6 degrees of incidence with its Kutta circulation, from the close evaluation.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from scipy.special import gamma

from hydrosleigh.flow import PotentialFlow
from hydrosleigh.flow.potential import _periodic
from hydrosleigh.model import ellipse_added_inertia
from hydrosleigh.shapes import Ellipse, JoukowskiFoil, KarmanTrefftzFoil, Naca4, Polygon

ROOT = Path(__file__).resolve().parent
sys.path.insert(0, str(ROOT.parent / "tests"))
from conformal import ConformalBody  # noqa: E402  (the test suite's independent reference)


def rel(a, b):
    return float(np.abs(a - b).max() / np.abs(b).max())


def _joukowski_reference(zc, lam):
    r = abs(lam - zc)
    a = np.zeros(62, complex)
    a[0], a[1] = r, zc
    a[2:] = lam**2 * (-zc) ** np.arange(60) / r ** np.arange(1, 61)
    return ConformalBody(a).added_inertia()


def _regular(n, vertex):
    c = vertex * gamma(1 + 1 / n) / (gamma(1 - 1 / n) * gamma(1 + 2 / n))
    return 2 * math.pi * c * c - n / 2 * vertex**2 * math.sin(2 * math.pi / n)


def convergence() -> None:
    """Error against the number of unknowns (coarse nodes), ``nodes=N``, per shape."""
    fig, ax = plt.subplots(figsize=(8, 5))
    zc, lam = -0.08 + 0.1j, 1.0
    r = abs(lam - zc)
    kutta = 4 * math.pi * (1j * r / ((lam - zc) / r)).imag  # V = i
    cases = [
        ("ellipse 5:1 on panels, tensor vs closed form", Ellipse(3.0, 0.6),
         lambda f: rel(f.added_inertia(), ellipse_added_inertia(3.0, 0.6, 1.0)),
         [96, 128, 192, 256, 320, 384]),
        ("ellipse 100:1, tensor vs closed form", Ellipse(1.0, 0.01),
         lambda f: rel(f.added_inertia(), ellipse_added_inertia(1.0, 0.01, 1.0)),
         [None]),
        ("square, added mass vs Schwarz-Christoffel", Polygon([(1, 1), (-1, 1), (-1, -1), (1, -1)]),
         lambda f: abs(f.added_inertia()[1, 1] / _regular(4, math.sqrt(2)) - 1.0),
         [256, 320, 384, 512]),
        ("triangle, added mass vs Schwarz-Christoffel",
         Polygon(np.exp(2j * np.pi * np.arange(3) / 3)),
         lambda f: abs(f.added_inertia()[1, 1] - _regular(3, 1.0)) / _regular(3, 1.0),
         [192, 256, 320, 480]),
        ("Joukowski foil, tensor vs conformal map", JoukowskiFoil(zc, lam),
         lambda f: rel(f.added_inertia(), _joukowski_reference(zc, lam)),
         [320, 512, 768, 1024, 1536]),
        ("Karman-Trefftz 17 deg, Kutta circulation vs map", KarmanTrefftzFoil(zc, lam, 0.3),
         lambda f: abs(f.kutta_circulation((0, 0, 1)) - kutta) / abs(kutta),
         [768, 1024, 1536, 2048]),
    ]  # fmt: skip
    for (label, shape, error, counts), marker in zip(cases, "os^vDx", strict=True):
        ns, errs = [], []
        for n in counts:
            f = PotentialFlow(shape, nodes=n)
            ns.append(f.nodes)
            errs.append(max(error(f), 1e-16))
        ax.semilogy(ns, errs, marker + "-", label=label)
        print(f"{label}: " + ", ".join(f"{n}: {e:.1e}" for n, e in zip(ns, errs, strict=True)))
    # the default of smooth bodies: the trapezoidal rule on N nodes (PotentialFlow doubles N)
    for axes, marker in (((2.0, 1.0), "P"), ((3.0, 0.6), "*")):
        shape, want = Ellipse(*axes), ellipse_added_inertia(*axes, 1.0)
        ns = [16, 32, 48, 64, 96, 128, 192, 256]
        errs = [max(rel(_periodic(shape, shape.size, 0j, n)[0].tensor, want), 1e-16) for n in ns]
        label = f"ellipse {axes[0] / axes[1]:g}:1, trapezoidal rule (the default), tensor"
        ax.semilogy(ns, errs, marker + "--", label=label)
        print(f"{label}: " + ", ".join(f"{n}: {e:.1e}" for n, e in zip(ns, errs, strict=True)))
    ax.axhline(1e-10, color="0.6", lw=0.8, ls="--")
    ax.set_xlabel("unknowns (coarse boundary nodes)")
    ax.set_ylabel("relative error")
    ax.set_title("panels of 16 Gauss-Legendre nodes, corners compressed (RCIP); "
                 "trapezoidal rule", fontsize=9)  # fmt: skip
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(ROOT / "images" / "flow-convergence.png", dpi=120)


def streamlines() -> None:
    shape = Naca4("2412")
    flow = PotentialFlow(shape)
    incidence = math.radians(6.0)
    xi = (0.0, -math.cos(incidence), -math.sin(incidence))  # leading edge first, nose up
    kappa = flow.kutta_circulation(xi)
    x = np.linspace(-0.4, 1.4, 500)
    y = np.linspace(-0.45, 0.45, 250)
    z = x[None, :] + 1j * y[:, None]
    psi = flow.stream_function(z, xi, kappa, relative=True)
    fig, ax = plt.subplots(figsize=(9, 4.5))
    body = np.nanmax(np.abs(psi))
    ax.contour(
        x,
        y,
        psi,
        levels=np.linspace(-0.45, 0.45, 37),
        colors="tab:blue",
        linewidths=0.7,
        linestyles="solid",
    )
    outline = shape.outline(800)
    ax.fill(outline.real, outline.imag, color="0.8", zorder=3)
    ax.set_aspect("equal")
    ax.set_title(
        f"NACA 2412 at 6 deg, Kutta circulation {kappa:.4f}: streamlines relative to the body"
    )
    fig.tight_layout()
    fig.savefig(ROOT / "images" / "flow-foil-streamlines.png", dpi=120)
    print(f"NACA 2412 at 6 deg: kappa = {kappa:.6f}, |psi| <= {body:.3f}")


if __name__ == "__main__":
    convergence()
    streamlines()
