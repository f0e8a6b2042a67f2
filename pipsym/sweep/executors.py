"""Executors of sweep points: in-process, local processes, any ``concurrent.futures`` executor,
or a Dask cluster.

Points are pickle-safe plain data (a kernel reference, parameter and state arrays, options):
workers load the compiled kernel by reference. Locally the parent submits the next point of a
line when the previous one returns; on Dask every point is submitted at once as a task that
depends on the previous point of its line (:func:`pipsym.sweep.point.run_chained`), so the
scheduler starts it on the worker that holds the previous result without a round trip to the
client. Either way the parent writes the results as they arrive: the store has a single writer
and the workers need no access to it.

Scripts that use local processes must guard their entry point with
``if __name__ == "__main__":`` (the workers are started with ``spawn``).
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
import time
from collections.abc import Callable, Sequence
from typing import Any

from ..validation import check_int
from .point import warmup, worker_init

__all__ = ["Dask", "Futures", "Serial", "local_pool", "make_executor"]


class Done:
    """A completed handle of the serial executor."""

    def __init__(self, fn: Callable, arg: Any) -> None:
        try:
            self.value, self.error = fn(arg), None
        except Exception as err:  # noqa: BLE001 - re-raised by result()
            self.value, self.error = None, err

    def result(self) -> Any:
        if self.error is not None:
            raise self.error
        return self.value


class Serial:
    def submit(self, fn: Callable, arg: Any) -> Done:
        return Done(fn, arg)

    def wait_any(self, handles: list) -> list:
        return handles[:1]

    def cancel(self, handles: list) -> None:
        pass

    def close(self) -> None:
        pass


class Futures:
    """A concurrent.futures executor (ours, or one passed in)."""

    def __init__(self, executor: cf.Executor, own: bool, n_workers: int = 0) -> None:
        self.ex = executor
        self.own = own
        self.n_workers = n_workers

    def start(self) -> None:
        """Start the workers of an own process pool now (a no-op task per worker: the pool
        spawns a process per task while none is idle) instead of at the first point."""
        if self.own:
            for _ in range(self.n_workers):
                self.ex.submit(os.getpid)

    def submit(self, fn: Callable, arg: Any) -> cf.Future:
        return self.ex.submit(fn, arg)

    def wait_any(self, handles: list) -> list:
        return list(cf.wait(handles, return_when=cf.FIRST_COMPLETED).done)

    def cancel(self, handles: list) -> None:
        for h in handles:
            h.cancel()

    def close(self) -> None:
        """Shut an own pool down without waiting for its idle workers to exit (their
        interpreter teardown takes most of a second; every result is in by then)."""
        if self.own:
            self.ex.shutdown(wait=False, cancel_futures=True)


class Dask:
    def __init__(self, client: Any, own: bool) -> None:
        self.client = client
        self.own = own
        self.n = 0

    def submit(self, fn: Callable, arg: Any) -> Any:
        return self.submit2(fn, arg)

    def submit2(self, fn: Callable, *args: Any) -> Any:
        self.n += 1
        return self.client.submit(fn, *args, pure=False, key=f"pipsym-point-{os.getpid()}-"
                                  f"{time.monotonic_ns()}-{self.n}")

    def wait_any(self, handles: list) -> list:
        from distributed import wait

        return list(wait(handles, return_when="FIRST_COMPLETED").done)

    def cancel(self, handles: list) -> None:
        if handles and self.client.status == "running":
            self.client.cancel(handles)

    def close(self) -> None:
        if self.own:
            try:
                self.client.close(timeout=5)
            except Exception:  # noqa: BLE001 - a gone scheduler: nothing left to close
                pass


def make_executor(n_lines: int, *, n_workers: int | None,
                   executor: cf.Executor | None, scheduler: str | None, client: Any,
                   variants: Sequence[str]):
    if client is not None or scheduler is not None:
        if client is None:
            from distributed import Client

            client = Client(scheduler)
            own = True
        else:
            own = False
        # compile / load the kernels on every worker (an optimization: a worker that fails or
        # joins later compiles on its first task)
        client.run(warmup, list(variants), on_error="return")
        return Dask(client, own)
    if executor is not None:
        return Futures(executor, own=False)
    n = (os.cpu_count() or 1) if n_workers is None else check_int("n_workers", n_workers, 1)
    n = min(n, max(n_lines, 1))
    if n <= 1:
        return Serial()
    pool = cf.ProcessPoolExecutor(max_workers=n, mp_context=multiprocessing.get_context("spawn"),
                                  initializer=worker_init, initargs=(list(variants),))
    return Futures(pool, own=True, n_workers=n)


def local_pool(n_workers: int | None = None, variants: Sequence[str] = ("pip_viv",)
               ) -> cf.ProcessPoolExecutor:
    """A process pool with warm workers (kernels ``variants``: names or module paths),
    reusable over several :func:`pipsym.sweep.run_sweep` calls."""
    n = (os.cpu_count() or 1) if n_workers is None else check_int("n_workers", n_workers, 1)
    return cf.ProcessPoolExecutor(max_workers=n, mp_context=multiprocessing.get_context("spawn"),
                                  initializer=worker_init, initargs=(list(variants),))
