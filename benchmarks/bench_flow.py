"""The potential-flow solver (:mod:`hydrosleigh.flow`): the default solve per shape, against
the solver of the ``main`` branch, in the same run.

Run ``python benchmarks/bench_flow.py [--quick] [--base main]``. For every shape the default
``PotentialFlow(shape)`` (panels, RCIP, ``tol=1e-10``) is timed and its error measured
against an independent reference where one exists (closed form, conformal map,
Schwarz-Christoffel map; for the Joukowski and Karman-Trefftz foils also the Kutta
circulation against its closed form); then the solver of ``--base`` (checked out by ``git
archive`` into a temporary folder and run in a subprocess, so that both are today's code and
machine) is timed with its defaults and with ``tol=1e-10, max_nodes=4096``. The full run (not
``--quick``) adds a regular polygon of 10 000 vertices (:data:`BIG`, timed once). A last section
times a series of NACA four-digit sections (the work of a sweep over the shape).

Timings are medians over repeats (``time.perf_counter``; with ``--cpu`` the process's CPU
time, ``time.process_time``, steadier when other jobs share the cores, for both solvers); set
``OPENBLAS_NUM_THREADS=1`` on a busy machine (printed below; with ``--cpu`` it is needed, or
the CPU time counts every BLAS thread).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tarfile
import tempfile
import time
from io import BytesIO
from pathlib import Path

import numpy as np
from _timing import timed

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

# the shapes, as source text, so that the old solver builds the same ones
SHAPES = {
    "ellipse 2:1": "Ellipse(2.0, 1.0)",
    "ellipse 100:1": "Ellipse(1.0, 0.01)",
    "Fourier curve": "FourierCurve({1: 1.0, 0: 0.3 - 0.2j, 2: 0.1j, -2: 0.12, 3: 0.03})",
    "triangle": "Polygon(np.exp(2j * np.pi * np.arange(3) / 3))",
    "quadrilateral": "Polygon([(0, 0), (2, 0), (1.5, 1), (0.3, 1.4)])",
    "square": "Polygon([(1, 1), (-1, 1), (-1, -1), (1, -1)])",
    "regular 65-gon": "Polygon(np.exp(2j * np.pi * np.arange(65) / 65))",
    "NACA 0012": "Naca4('0012')",
    "NACA 2412": "Naca4('2412')",
    "Karman-Trefftz 17 deg": "KarmanTrefftzFoil(-0.08 + 0.1j, 1.0, 0.3)",
    "Joukowski": "JoukowskiFoil(-0.1 + 0.12j, 1.0)",
    "outline, 1000 points": "Outline(np.c_[2 * np.cos(2 * np.pi * np.arange(1000) / 1000), "
    "np.sin(2 * np.pi * np.arange(1000) / 1000)])",
}
# only in the full run (not --quick), timed once: a minute (the fast multipole path)
BIG = {"regular 10000-gon": "Polygon(np.exp(2j * np.pi * np.arange(10000) / 10000))"}
_IMPORTS = (
    "import numpy as np\nfrom hydrosleigh.shapes import Ellipse, FourierCurve, JoukowskiFoil, "
    "KarmanTrefftzFoil, Naca4, Outline, Polygon\n"
)

_OLD = """
import json, statistics, sys, time
from hydrosleigh.flow import ConvergenceError, PotentialFlow
out = {}
clock = getattr(time, sys.argv[3])
for name, text in json.loads(sys.argv[1]).items():
    shape = eval(text)
    for label, kw in (("default", {}), ("1e-10", {"tol": 1e-10, "max_nodes": 4096})):
        times = []  # the default once, then the median of the repeats (warm, like the new)
        for _ in range(1 if label == "default" else int(sys.argv[2])):
            t0 = clock()
            try:
                f = PotentialFlow(shape, **kw)
                times.append(clock() - t0)
                out[name + "|" + label] = [statistics.median(times), f.nodes, f.error]
            except (ConvergenceError, ValueError) as exc:  # ValueError: max_nodes too small
                out[name + "|" + label] = [clock() - t0, None, str(exc)[:60]]
                break
print(json.dumps(out))
"""


def references() -> dict:
    """Independent references: the ellipse's closed form, conformal maps of the foils and
    the Schwarz-Christoffel map of the regular polygons (translational added mass)."""
    from conformal import ConformalBody
    from scipy.special import gamma

    from hydrosleigh.model import ellipse_added_inertia

    def joukowski(zc, lam=1.0, terms=60):
        r = abs(lam - zc)
        a = np.zeros(terms + 2, complex)
        a[0], a[1] = r, zc
        a[2:] = lam**2 * (-zc) ** np.arange(terms) / r ** np.arange(1, terms + 1)
        return ConformalBody(a).added_inertia()

    def regular(n, vertex):
        c = vertex * gamma(1 + 1 / n) / (gamma(1 - 1 / n) * gamma(1 + 2 / n))
        return 2 * math.pi * c * c - n / 2 * vertex**2 * math.sin(2 * math.pi / n)

    return {
        "ellipse 2:1": ("tensor", ellipse_added_inertia(2.0, 1.0, 1.0)),
        "ellipse 100:1": ("tensor", ellipse_added_inertia(1.0, 0.01, 1.0)),
        "Joukowski": ("tensor", joukowski(-0.1 + 0.12j)),
        "triangle": ("mass", regular(3, 1.0)),
        "square": ("mass", regular(4, math.sqrt(2.0))),
        "regular 65-gon": ("mass", regular(65, 1.0)),
        "regular 10000-gon": ("mass", regular(10000, 1.0)),
        "outline, 1000 points": ("tensor", ellipse_added_inertia(2.0, 1.0, 1.0)),
    }


def kutta_references() -> dict:
    """The Kutta circulation of a foil given by a map ``z ~ R eta`` at infinity, its trailing
    edge at ``eta_te = (lam - zc)/R``: ``4 pi Im(V R/eta_te)`` for the velocity ``V``
    (Milne-Thomson, *Theoretical Aerodynamics*, 5.31), per shape: ``(xi, kappa)``."""

    def kappa(velocity, zc, lam=1.0):
        r = abs(lam - zc)
        return 4 * math.pi * (velocity * r / ((lam - zc) / r)).imag

    return {
        "Karman-Trefftz 17 deg": ((0.0, 0.0, 1.0), kappa(1j, -0.08 + 0.1j)),
        "Joukowski": ((0.0, 1.0, 0.0), kappa(1.0, -0.1 + 0.12j)),
    }


def old_solver(base: str, names: list[str], repeat: int, clock: str) -> dict:
    """Times of the solver of the ``base`` revision, in a subprocess (``clock``: the name of
    the function of :mod:`time`)."""
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", base, "src"],
                             check=True, capture_output=True).stdout  # fmt: skip
    with tempfile.TemporaryDirectory() as folder:
        with tarfile.open(fileobj=BytesIO(archive)) as tar:
            tar.extractall(folder, filter="data")
        env = dict(os.environ, PYTHONPATH=str(Path(folder) / "src"))
        code = _IMPORTS + _OLD
        todo = json.dumps({n: {**SHAPES, **BIG}[n] for n in names})
        out = subprocess.run([sys.executable, "-c", code, todo, str(repeat), clock], env=env,
                             check=True, capture_output=True, text=True).stdout  # fmt: skip
    return json.loads(out)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats and foils")
    parser.add_argument("--base", default="main", help="revision of the solver compared with")
    parser.add_argument("--cpu", action="store_true", help="time by CPU time, not wall time")
    opts = parser.parse_args()
    repeat = 3 if opts.quick else 5
    clock = "process_time" if opts.cpu else "perf_counter"
    from hydrosleigh.flow import ConvergenceError, PotentialFlow

    namespace: dict = {}
    exec(_IMPORTS, namespace)
    print(f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', '(unset)')}, "
          f"clock time.{clock}, load average {os.getloadavg()[0]:.1f}")
    t0 = time.perf_counter()
    refs, kuttas = references(), kutta_references()
    print("\n== default solve, PotentialFlow(shape): this branch")
    print(f"   {'shape':24s} {'time':>9s} {'nodes':>6s} {'estimate':>9s} {'error':>9s} "
          f"{'Kutta':>9s}")
    mine = {}
    shapes = SHAPES if opts.quick else {**SHAPES, **BIG}
    for name, text in shapes.items():
        shape = eval(text, namespace)
        try:
            if name in BIG:  # one call
                start = getattr(time, clock)()
                f = PotentialFlow(shape)
                t = getattr(time, clock)() - start
            else:
                t, _, f = timed(lambda shape=shape: PotentialFlow(shape), repeat,
                                clock=getattr(time, clock))  # fmt: skip
        except ConvergenceError as exc:
            print(f"   {name:24s} ConvergenceError: {str(exc)[-90:]}")
            continue
        err = ""
        if name in refs:
            kind, want = refs[name]
            got = f.added_inertia()
            value = (np.abs(got - want).max() / np.abs(want).max() if kind == "tensor"
                     else abs(got[1, 1] - want) / want)  # fmt: skip
            err = f"{value:9.1e}"
        if name in kuttas:
            xi, want = kuttas[name]
            err = f"{err:>9s} {abs(f.kutta_circulation(xi) - want) / abs(want):9.1e}"
        mine[name] = t
        print(f"   {name:24s} {t * 1e3:7.1f}ms {f.nodes:6d} {f.error:9.1e} {err}")
    print(f"\n== the solver of {opts.base}, same shapes, same run")
    old = old_solver(opts.base, list(shapes), repeat, clock)
    for name in shapes:
        cells = []
        for label in ("default", "1e-10"):
            t, nodes, info = old[name + "|" + label]
            cells.append(f"{label}: {t * 1e3:7.0f}ms " + (f"N={nodes} est {info:.1e}"
                         if nodes is not None else f"refused: {info[:30]}"))  # fmt: skip
        ratio = ""
        t_old, n_old, _ = old[name + "|1e-10"]
        if name in mine and n_old is not None:
            ratio = f"  ratio old(1e-10)/new {t_old / mine[name]:.2g}"
        print(f"   {name:24s} " + " | ".join(cells) + ratio)
    count = 4 if opts.quick else 20
    cambers = [(0, 0), (1, 2), (2, 3), (4, 4), (6, 5)] * 8
    codes = [f"{m}{p}{t:02d}" for (m, p), t in zip(cambers, range(6, 46), strict=False)]
    codes = codes[:count]
    header = f"\n== {count} NACA four-digit sections, PotentialFlow(Naca4(code)) each"
    print(header)
    start = getattr(time, clock)()
    for code in codes:
        PotentialFlow(namespace["Naca4"](code))
    each = (getattr(time, clock)() - start) / count
    print(f"   {each * 1e3:.0f} ms a section (one core); 1000 sections would take about "
          f"{1000 * each / 60:.1f} min on one core, {500 * each / 60:.1f} min on two")
    print(f"\ntotal wall time {time.perf_counter() - t0:.1f} s, load average "
          f"{os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
