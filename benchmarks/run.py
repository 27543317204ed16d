"""Run every benchmark, each case in a fresh process: ``python benchmarks/run.py [--quick]``.

Sets ``OPENBLAS_NUM_THREADS=1`` for every case and runs the parallel cases of
``bench_ensemble.py`` with 1 and with 2 numba threads (``NUMBA_NUM_THREADS``). Before the
``cold`` case one run fills numba's cache, so that ``cold`` measures the import and the first
call with the cache warm. ``--only NAME`` runs the cases whose name contains NAME.
It first prints the machine as a line for ``RESULTS.md``: the CPU, its vector extensions and
the instruction sets numpy, numba and OpenBLAS use (``NUMBA_CPU_NAME``,
``NPY_DISABLE_CPU_FEATURES`` and ``OPENBLAS_CORETYPE`` change them: ``.ci/run`` and
``RESULTS.md`` compare the native target with ``NUMBA_CPU_NAME=generic``).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import platform
import re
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
    ("thin-foils", ["bench_thin_foils.py"], None),
    ("conformal", ["bench_conformal.py"], None),
    ("vortices", ["bench_vortices.py"], None),
    ("sweep", ["bench_sweep.py"], None),
    ("swim", ["bench_swim.py"], None),
    ("one", ["bench_ensemble.py", "one"], 1),
    ("near", ["bench_ensemble.py", "near"], 1),
    *[("ensemble", ["bench_ensemble.py", "ensemble"], k) for k in (1, 2)],
    *[("constrained", ["bench_ensemble.py", "constrained"], k) for k in (1, 2)],
    *[("million", ["bench_ensemble.py", "million"], k) for k in (1, 2)],
    ("scaling", ["bench_ensemble.py", "scaling"], 2),
    ("cold", ["bench_ensemble.py", "cold"], None),
]


VECTOR = re.compile(r"sse4_2|avx\w*|fma\w*|asimd\w*|sve\w*|neon")
"""The vector extensions worth naming among the CPU's flags (x86-64 and aarch64)."""


def machine() -> str:
    """The CPU, its vector extensions and the targets of numpy, numba and OpenBLAS, one line."""
    import llvmlite.binding as llvm
    import numpy as np

    info = {}  # the first core's /proc/cpuinfo (Linux); elsewhere numba's view of the host
    with contextlib.suppress(OSError):
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            key, _, value = (part.strip() for part in line.partition(":"))
            info.setdefault(key, value)
    model = info.get("model name") or platform.processor() or platform.machine()
    flags = info.get("flags", info.get("Features", "")).split() or [
        name for name, on in llvm.get_host_cpu_features().items() if on
    ]
    vector = " ".join(sorted(f for f in flags if VECTOR.fullmatch(f))) or "none named"
    if platform.machine() in ("x86_64", "AMD64"):
        vector += "" if any(f.startswith("avx512") for f in flags) else ", no AVX-512"
    umath = (getattr(np, "_core", None) or np.core)._multiarray_umath
    found = [f for f in umath.__cpu_dispatch__ if umath.__cpu_features__.get(f)]
    numba_cpu = os.environ.get("NUMBA_CPU_NAME") or f"{llvm.get_host_cpu_name()} (host)"
    return (
        f"- **CPU:** {model} ({platform.machine()}, {os.cpu_count()} cores); vector extensions "
        f"{vector}; numpy SIMD {' '.join(umath.__cpu_baseline__)} + "
        f"{' '.join(found) or 'nothing'}; numba target {numba_cpu}; OpenBLAS core "
        f"{os.environ.get('OPENBLAS_CORETYPE', 'detected')}"
    )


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
    print(machine())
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
