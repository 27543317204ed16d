"""Where the chunks are computed: in this process, in local processes, or on dask.distributed.

Every backend is a context manager (connecting happens on entry, before any work) whose
``run(compute, spec, pending, on_result)`` calls ``compute(spec, index)`` for each pending
chunk somewhere and hands each result to ``on_result(index, result)`` in this process, the
only writer. At most two chunks per worker are in flight, so memory stays bounded whatever
the number of chunks. A chunk whose worker process dies is computed again, up to
``retries`` times; an exception raised by ``compute`` is not retried (it would fail again)
and stops the sweep.
"""

from __future__ import annotations

import contextlib
import logging
import multiprocessing
import os
import re
import socket
import tempfile
from collections import Counter, deque
from collections.abc import Callable, Iterator, Sequence
from multiprocessing.connection import wait

__all__ = ["BACKENDS", "WorkerLost", "backend", "scheduler_address"]

BACKENDS = ("serial", "processes", "dask")

Compute = Callable[..., dict]
OnResult = Callable[[int, dict], None]


class WorkerLost(RuntimeError):
    """A chunk's worker died more than ``retries`` times."""


_ADDRESS = re.compile(r"(?:(tcp|tls)://)?(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9._-]+):(\d{1,5})")


def scheduler_address(address: str) -> tuple[str, int]:
    """``(host, port)`` of a dask scheduler's ``[tcp://|tls://]HOST:PORT``."""
    match = _ADDRESS.fullmatch(address) if isinstance(address, str) else None
    if match is None or not 0 < int(match[3]) < 65536:
        raise ValueError(
            f"scheduler must be an address tcp://HOST:PORT (or tls://), got {address!r}"
        )
    return match[2].strip("[]"), int(match[3])


class Serial:
    """Every chunk in this process, in order."""

    def run(self, compute: Compute, spec, pending: Sequence[int], on_result: OnResult) -> None:
        for index in pending:
            on_result(index, compute(spec, index))


def _worker_loop(conn, compute: Compute, spec, threads: int) -> None:
    """A worker process: compute the chunks it is sent until it is sent ``None``, its BLAS
    and OpenMP pools limited to ``threads`` (as dask's nanny does for its workers)."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=threads):
        while (index := conn.recv()) is not None:
            try:
                conn.send(("ok", index, compute(spec, index)))
            except Exception as exc:  # sent back to the client, which raises it
                conn.send(("error", index, exc))


class Processes:
    """A pool of ``workers`` local processes (spawned), each with one chunk at a time.

    Unlike :class:`concurrent.futures.ProcessPoolExecutor`, whose pool breaks for good when a
    worker dies, a dead worker is replaced and only its own chunk is sent again. Each worker's
    BLAS gets its share of the cores: a pool of a thread a core in every worker would
    oversubscribe them.
    """

    def __init__(self, workers: int, retries: int):
        self.workers, self.retries = workers, retries
        self.threads = max(1, (os.cpu_count() or 1) // workers)
        self._context = multiprocessing.get_context("spawn")

    def _start(self, compute: Compute, spec):
        parent, child = self._context.Pipe()
        process = self._context.Process(
            target=_worker_loop, args=(child, compute, spec, self.threads), daemon=True
        )
        process.start()
        child.close()
        return process, parent

    def run(self, compute: Compute, spec, pending: Sequence[int], on_result: OnResult) -> None:
        queue, lost = deque(pending), Counter()
        idle: list[tuple] = []
        busy: dict[tuple, int] = {}
        try:  # every worker started is stopped in the end, also one of an interrupted start
            for _ in range(min(self.workers, len(queue))):
                idle.append(self._start(compute, spec))
            while queue or busy:
                while idle and queue:
                    worker = idle.pop()
                    busy[worker] = queue.popleft()
                    worker[1].send(busy[worker])
                wait([w[1] for w in busy] + [w[0].sentinel for w in busy])
                for worker in list(busy):
                    process, conn = worker
                    message = None
                    if conn.poll():
                        with contextlib.suppress(EOFError, OSError):
                            message = conn.recv()
                    elif process.is_alive():
                        continue
                    index = busy.pop(worker)
                    if message is None:  # the process died with this chunk
                        process.join()
                        lost[index] += 1
                        if lost[index] > self.retries:
                            raise WorkerLost(
                                f"chunk {index} was lost {lost[index]} times: its worker "
                                f"process died (exit code {process.exitcode})"
                            )
                        queue.appendleft(index)
                        idle.append(self._start(compute, spec))
                        continue
                    idle.append(worker)
                    if message[0] == "error":
                        raise message[2]
                    on_result(index, message[2])
        finally:
            for process, conn in [*idle, *busy]:
                with contextlib.suppress(OSError):
                    conn.send(None)
                process.join(timeout=2)
                if process.is_alive():
                    process.terminate()
                    process.join()
                conn.close()


class Dask:
    """Chunks as tasks on a dask.distributed cluster (a client connected on entry)."""

    def __init__(self, client, workers: int, retries: int = 3):
        self.client, self.workers, self.retries = client, workers, retries

    def run(self, compute: Compute, spec, pending: Sequence[int], on_result: OnResult) -> None:
        from distributed import as_completed

        client = self.client
        queue = deque(pending)
        shared = client.scatter(spec, broadcast=True)
        key = f"hydrosleigh-sweep-{spec.digest[:16]}"
        lost: Counter[int] = Counter()

        def submit(index: int):
            return client.submit(compute, shared, index, key=f"{key}-{index}-{lost[index]}",
                                 pure=False)  # fmt: skip

        window = max(1, 2 * self.workers)
        first = [submit(queue.popleft()) for _ in range(min(window, len(queue)))]
        # results are fetched as soon as they exist: a result still held by a worker that
        # dies is lost with it (dask computes it again, or, if the fetch was under way,
        # cancels the future: then the chunk is submitted again, up to ``retries`` times)
        running = as_completed(first, loop=client.loop, with_results=True, raise_errors=False)
        for future, result in running:
            index = int(future.key.rsplit("-", 2)[1])
            if future.status == "cancelled":
                lost[index] += 1
                if lost[index] > self.retries:
                    raise WorkerLost(f"chunk {index} was lost {lost[index]} times ({result!r})")
                running.add(submit(index))
                continue
            try:
                if future.status == "error":
                    future.result()
            except Exception as exc:
                if type(exc).__name__ == "KilledWorker":
                    raise WorkerLost(f"chunk {index}: its worker died too often ({exc})") from None
                raise
            future.release()
            on_result(index, result)
            if queue:
                running.add(submit(queue.popleft()))


@contextlib.contextmanager
def _quiet_distributed() -> Iterator[None]:
    """distributed logs worker deaths and restarts to stderr; the sweep reports them."""
    names = [n for n in logging.root.manager.loggerDict if n.startswith("distributed.")]
    loggers = [logging.getLogger(n) for n in ("distributed", "tornado", "asyncio", *names)]
    levels = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.CRITICAL + 1)
    try:
        yield
    finally:
        for lg, level in zip(loggers, levels, strict=True):
            lg.setLevel(level)


@contextlib.contextmanager
def _dask(workers: int, scheduler: str | None, timeout: float, retries: int) -> Iterator[Dask]:
    try:
        import dask
        from distributed import Client, LocalCluster
    except ImportError:
        raise ImportError(
            "the dask backend needs dask.distributed: pip install 'hydrosleigh[sweep]'"
        ) from None
    with _quiet_distributed(), contextlib.ExitStack() as stack:
        if scheduler is not None:
            try:  # a plain connection first: an address that does not answer fails fast
                socket.create_connection(scheduler_address(scheduler), timeout).close()
                client = Client(scheduler, timeout=timeout, set_as_default=False)
            except (OSError, TimeoutError) as exc:
                raise ValueError(
                    f"no dask scheduler answers at {scheduler} within {timeout:g} s ({exc})"
                ) from None
            stack.callback(client.close)
            workers = max(1, len(client.scheduler_info(n_workers=-1)["workers"]))
        else:
            scratch = stack.enter_context(tempfile.TemporaryDirectory(prefix="hydrosleigh-"))
            stack.enter_context(dask.config.set({  # the workers' files go, with the cluster
                "distributed.scheduler.allowed-failures": retries,
                "temporary-directory": scratch,
            }))  # fmt: skip
            cluster = stack.enter_context(
                LocalCluster(
                    n_workers=workers, threads_per_worker=1, processes=True,
                    dashboard_address=None, silence_logs=logging.CRITICAL + 1,
                    local_directory=scratch,
                )
            )  # fmt: skip
            client = stack.enter_context(Client(cluster, set_as_default=False))
        yield Dask(client, workers, retries)


@contextlib.contextmanager
def backend(
    name: str,
    workers: int | None = None,
    scheduler: str | None = None,
    timeout: float = 10.0,
    retries: int = 3,
) -> Iterator[Serial | Processes | Dask]:
    """The backend ``name``, connected (``workers`` defaults to the number of cores)."""
    workers = workers or os.cpu_count() or 1
    if name == "serial":
        yield Serial()
    elif name == "processes":
        yield Processes(workers, retries)
    else:
        with _dask(workers, scheduler, timeout, retries) as ex:
            yield ex
