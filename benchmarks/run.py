"""Run every benchmark, each case in a fresh process: ``python benchmarks/run.py [--quick]``.

Sets ``OPENBLAS_NUM_THREADS=1`` for every case and runs the parallel cases of
``bench_ensemble.py`` with 1 and with 2 numba threads (``NUMBA_NUM_THREADS``). Before the
``cold`` case one run fills numba's cache, so that ``cold`` measures the import and the first
call with the cache warm. ``--only NAME`` runs the cases whose name contains NAME.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent

CASES = [  # (name, script arguments, numba threads or None)
    ("closed-forms", ["bench_closed_forms.py"], None),
    ("vectorised", ["bench_vectorised.py"], 2),
    ("simulate", ["bench_simulate.py"], None),
    ("budget", ["bench_budget.py"], None),
    ("planar", ["bench_planar.py"], None),
    ("flow", ["bench_flow.py"], None),
    ("sweep", ["bench_sweep.py"], None),
    ("one", ["bench_ensemble.py", "one"], 1),
    ("near", ["bench_ensemble.py", "near"], 1),
    *[("ensemble", ["bench_ensemble.py", "ensemble"], k) for k in (1, 2)],
    *[("constrained", ["bench_ensemble.py", "constrained"], k) for k in (1, 2)],
    *[("million", ["bench_ensemble.py", "million"], k) for k in (1, 2)],
    ("scaling", ["bench_ensemble.py", "scaling"], 2),
    ("cold", ["bench_ensemble.py", "cold"], None),
]


def run_case(name: str, argv: list[str], threads: int | None, quick: bool) -> int:
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
    if threads is not None:
        env["NUMBA_NUM_THREADS"] = str(threads)
    command = [sys.executable, str(HERE / argv[0]), *argv[1:], *(["--quick"] if quick else [])]
    label = f"{name}" + (f", {threads} numba thread(s)" if threads else "")
    print(f"\n### {label}: python benchmarks/{' '.join(argv)}{' --quick' if quick else ''}")
    sys.stdout.flush()
    t0 = time.perf_counter()
    code = subprocess.run(command, env=env, cwd=HERE.parent).returncode
    print(f"    ({time.perf_counter() - t0:.1f} s wall, exit {code})")
    return code


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smoke run of every case")
    parser.add_argument("--only", default="", help="run only the cases whose name has this")
    args = parser.parse_args()
    print(f"python {sys.version.split()[0]}, load average {os.getloadavg()}")
    failures = 0
    for name, argv, threads in CASES:
        if args.only not in name:
            continue
        if name == "cold":  # warm numba's cache in a process of its own first
            subprocess.run([sys.executable, str(HERE / argv[0]), "cold"], cwd=HERE.parent,
                           capture_output=True, check=False)  # fmt: skip
        failures += run_case(name, argv, threads, args.quick) != 0
    print(f"\nload average at the end {os.getloadavg()}")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
