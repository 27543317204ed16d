"""Chunk functions for the sweep tests, most misbehaving on purpose (importable by workers)."""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from pathlib import Path

from hydrosleigh.sweep import compute_chunk


@dataclass(frozen=True)
class DieOnce:
    """Kill the worker process on its first attempt at chunk ``chunk``; compute otherwise.

    The first attempt leaves a marker file in ``folder`` and exits the process at once, as a
    crash or the kernel's out-of-memory killer would; every other call computes normally and
    appends the chunk number to ``folder / "calls"``.
    """

    folder: str
    chunk: int

    def __call__(self, spec, index):
        marker = Path(self.folder) / f"died-{index}"
        if index == self.chunk and not marker.exists():
            marker.touch()
            os._exit(3)
        with open(Path(self.folder) / "calls", "a", encoding="utf-8") as f:
            f.write(f"{index}\n")
        return compute_chunk(spec, index)


@dataclass(frozen=True)
class AlwaysDie:
    """Kill the worker process every time it meets chunk ``chunk``."""

    chunk: int

    def __call__(self, spec, index):
        if index == self.chunk:
            os._exit(4)
        return compute_chunk(spec, index)


@dataclass(frozen=True)
class CancelOnce:
    """Cancel its own dask future on the first attempt at chunk ``chunk`` (what the client
    sees when the worker holding a result dies while the result is being fetched)."""

    folder: str
    chunk: int

    def __call__(self, spec, index):
        marker = Path(self.folder) / f"cancelled-{index}"
        if index == self.chunk and not marker.exists():
            from distributed import Future, get_client, get_worker

            marker.touch()
            client = get_client()
            client.cancel(Future(get_worker().get_current_task(), client), force=True)
            time.sleep(5.0)  # cancelled meanwhile: the result is never used
        return compute_chunk(spec, index)


def blas_threads(spec, index):
    """The threads of each BLAS and OpenMP pool loaded in the worker computing chunk
    ``index`` (numpy's among them), instead of the chunk's values."""
    import numpy  # noqa: F401  (its BLAS, if the worker has not loaded it yet)
    from threadpoolctl import threadpool_info

    return {"index": index, "pools": [pool["num_threads"] for pool in threadpool_info()]}
