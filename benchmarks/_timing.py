"""Timing shared by the benchmarks: medians over repeats, like ``timeit``."""

from __future__ import annotations

import math
import statistics
import time


def timed(fn, repeat: int, min_time: float = 0.05, clock=time.perf_counter):
    """``(median, times, result)``: wall time (or ``clock``'s) of one call of ``fn`` over
    ``repeat`` repeats.

    Fast calls are looped inside a repeat until it lasts ``min_time``.
    """
    t0 = clock()
    result = fn()
    first = clock() - t0
    number = max(1, math.ceil(min_time / max(first, 1e-9))) if first < min_time else 1
    times = []
    for _ in range(repeat):
        t0 = clock()
        for _ in range(number):
            result = fn()
        times.append((clock() - t0) / number)
    return statistics.median(times), times, result
