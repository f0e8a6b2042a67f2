"""``run_sweep``: run (or resume) a sweep on an executor, writing each point as it arrives."""

from __future__ import annotations

import concurrent.futures as cf
import sys
import time
import warnings
from collections.abc import Callable
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any

from ..validation import ParameterError
from .executors import Dask, Futures, Serial, make_executor
from .lockstep import check_lanes, run_lockstep
from .plan import Line, SweepPlan
from .point import run_chained, run_point, start_task, warmup
from .progress import make_progress
from .spec import Sweep
from .store import MemoryStore, ZarrStore

__all__ = ["SchedulerLostError", "WorkerPoolError", "run_sweep"]



def _run_local(ex: Serial | Futures, plan: SweepPlan, active: list[Line],
               finish: Callable) -> None:
    """One point per line in flight; the parent builds the next task when a point returns."""
    in_flight: dict[Any, tuple[Line, tuple[int, ...]]] = {}

    def submit(line: Line) -> None:
        index, spec = plan.spec(line, line.pos)
        in_flight[ex.submit(run_point, start_task(line.prev, spec))] = (line, index)

    try:
        for line in active:
            submit(line)
        while in_flight:
            for h in ex.wait_any(list(in_flight)):
                line, index = in_flight.pop(h)
                finish(line, index, h.result())
                if line.pos < len(line.points):
                    submit(line)
    except BrokenProcessPool as err:
        ex.cancel(list(in_flight))
        raise WorkerPoolError(
            "the sweep's worker processes died before returning their points (the points "
            "already finished are stored; rerunning resumes). A script that runs a sweep on "
            "local processes must call it under `if __name__ == \"__main__\":` (the workers "
            "are started with spawn and import the script's main module), or pass "
            "n_workers=1 to run in this process; otherwise a worker was killed, e.g. out of "
            "memory") from err
    except BaseException:
        ex.cancel(list(in_flight))
        raise


class WorkerPoolError(RuntimeError):
    """The local worker processes of a sweep died (a script without the ``__main__`` guard,
    or a killed worker); the finished points are in the store."""


class SchedulerLostError(RuntimeError):
    """The Dask scheduler went away (or the cluster failed) during a sweep; the finished points
    are in the store."""


_DASK_LOST = ("closed", "closing", "failed")


def _run_dask(ex: Dask, plan: SweepPlan, active: list[Line], finish: Callable,
              grace: float = 20.0) -> None:
    """Every point submitted at once, each depending on the previous point of its line
    (``run_chained``): the scheduler starts the next point as soon as the previous one ends,
    on the worker that holds its result, without a round trip to this process, which writes
    the results as they arrive.

    A worker that dies costs nothing but time: the scheduler reruns its tasks elsewhere (the
    chain recomputes a lost predecessor; every task is deterministic). If the scheduler itself
    goes away (the client is not running for ``grace`` seconds, or the futures are cancelled
    or lost), :class:`SchedulerLostError` says so; the finished points are already stored.
    """
    from distributed import wait

    futures: dict[Any, tuple[Line, tuple[int, ...]]] = {}
    for line in active:
        prev: Any = line.prev
        for k in range(line.pos, len(line.points)):
            index, spec = plan.spec(line, k)
            f = ex.submit2(run_chained, prev, spec)
            futures[f] = (line, index)
            prev = f
    lost_since: float | None = None
    idle_since: float | None = None
    try:
        while futures:
            try:
                done = wait(list(futures), timeout=1.0, return_when="FIRST_COMPLETED").done
            except TimeoutError:
                done = set()
            except Exception as err:  # noqa: BLE001 - the connection itself failed
                raise _lost(ex, futures, err) from None
            for f in done:
                line, index = futures.pop(f)
                try:  # run_point never raises: an error here is the cluster's
                    res = f.result()
                except Exception as err:  # noqa: BLE001 - named in the SchedulerLostError
                    futures[f] = (line, index)
                    raise _lost(ex, futures, f"{type(err).__name__}: {err}") from None
                finish(line, index, res)
                f.release()
            if ex.client.status in _DASK_LOST or (not done and ex.client.status != "running"):
                lost_since = lost_since or time.monotonic()
                if time.monotonic() - lost_since > grace or ex.client.status in _DASK_LOST:
                    raise _lost(ex, futures, f"client status {ex.client.status!r}")
            else:
                lost_since = None
            idle_since = _check_workers(ex, bool(done), idle_since, 3 * grace)
    except SchedulerLostError:
        raise  # nothing to cancel on a gone scheduler
    except BaseException:
        try:
            ex.cancel(list(futures))
        except Exception:  # noqa: BLE001 - a gone scheduler cannot cancel anything
            pass
        raise


def _check_workers(ex: Dask, progressed: bool, idle_since: float | None, limit: float
                   ) -> float | None:
    """Raise if the scheduler has had no worker for ``limit`` seconds (the sweep would wait
    forever); returns when the idle spell began."""
    if progressed:
        return None
    now = time.monotonic()
    if idle_since is None:
        return now
    if now - idle_since > limit:
        try:
            n = len(ex.client.scheduler_info().get("workers", {}))
        except Exception:  # noqa: BLE001 - no answer: the status check handles it
            return now
        if n == 0:
            addr = getattr(getattr(ex.client, "scheduler", None), "address", None) or "?"
            raise SchedulerLostError(
                f"the Dask scheduler {addr} has had no workers for {limit:.0f} s; the finished "
                "points are in the store: start workers (dask worker ...) and rerun to resume")
        return now
    return idle_since


def _lost(ex: Dask, futures: dict, why: Any) -> SchedulerLostError:
    addr = getattr(getattr(ex.client, "scheduler", None), "address", None) or "?"
    return SchedulerLostError(
        f"the Dask cluster at {addr} failed, its scheduler is gone or unreachable ({why}); "
        f"{len(futures)} point(s) were not finished. Every finished point is in the store: "
        "start the scheduler (and workers) again and rerun the same command (or run_sweep "
        "call) to resume.")


def run_sweep(
    sweep: Sweep,
    store: str | Path | None = None,
    *,
    n_workers: int | None = None,
    executor: cf.Executor | None = None,
    scheduler: str | None = None,
    client: Any = None,
    progress: bool = True,
    overwrite: bool = False,
    lanes: int | None = None,
):
    """Run (or resume) a sweep and return its results as an ``xarray.Dataset``.

    Parameters
    ----------
    sweep : Sweep
        What to run (:func:`continuation`, :func:`grid`, :func:`multistart` build one).
    store : str or Path, optional
        A ``.zarr`` directory: finished points are written there as they arrive, and points
        already done there are skipped (resume). None: keep the results in memory.
    n_workers : int, optional
        Local worker processes (default: all cores, at most one per line); 1 runs in-process.
    executor : concurrent.futures.Executor, optional
        Run the points there instead (e.g. :func:`local_pool`, reused across sweeps).
    scheduler : str, optional
        Address of a Dask scheduler (``"tcp://host:8786"``): run the points on that cluster.
    client : distributed.Client, optional
        A Dask client to run the points with.
    progress : bool
        Progress on stderr: a tqdm bar on a terminal, a few periodic lines otherwise
        (:mod:`pipsym.sweep.progress`).
    overwrite : bool
        Replace an existing store instead of resuming it.
    lanes : {16, 32}, optional
        Opt-in: run the RK4 transients of up to ``lanes`` lines together, vectorized across
        trajectories with the lane kernel emitted next to the kernel (:mod:`pipsym.sweep.lockstep`;
        local executors only; without one, the scalar path and a warning). Equal to the default
        to rounding, not bit for bit. None (default): one point per task.

    Returns
    -------
    xarray.Dataset
        Dimensions ``(direction, seed, *other axes, along)`` (continuation) or ``(seed, *axes)``;
        see :mod:`pipsym.sweep`; the family adds named variables (``Family.derived``).

    Raises
    ------
    ParameterError
        For an invalid sweep (naming the parameter and its allowed range; when only some
        points are invalid, those are stored as failed, status -2, and the rest runs).
    StoreError
        A store made by another sweep or model, or written by another live process
        (:class:`pipsym.sweep.lock.StoreLockedError`, naming it).
    SchedulerLostError
        The Dask scheduler went away; rerunning resumes.
    WorkerPoolError
        The local worker processes died (a script without ``if __name__ == "__main__":``, or
        a killed worker); rerunning resumes.

    Points that fail (a blow-up: status -1 with the integrator's message; an exception in the
    point: status -3) are stored with their status and message, and the sweep goes on; a
    warning lists them.
    """
    if not isinstance(sweep, Sweep):
        raise ParameterError(f"sweep = {sweep!r:.80} is not a pipsym.sweep.Sweep")
    plan = SweepPlan(sweep)
    if lanes is not None:
        lanes = check_lanes(lanes)
        if client is not None or scheduler is not None:
            raise ParameterError("lanes: the lockstep executor runs on local executors only "
                                 "(drop scheduler/client, or lanes)")
    ex = _start_executor(plan, n_workers=n_workers, executor=executor, scheduler=scheduler,
                         client=client, lanes=lanes)
    try:
        st: MemoryStore | ZarrStore  # opened while the workers start
        st = MemoryStore(plan) if store is None else ZarrStore(plan, Path(store), overwrite)
        try:
            failures = _run(plan, st, ex, progress=progress, lanes=lanes)
            if failures:
                warnings.warn(f"{len(failures)} sweep point(s) failed (stored with their "
                              f"status and message): {failures[0]}"
                              + (" ..." if len(failures) > 1 else ""), RuntimeWarning,
                              stacklevel=2)
            return st.dataset()
        finally:
            st.close()
    finally:
        ex.close()


def _start_executor(plan: SweepPlan, *, n_workers: int | None, executor: cf.Executor | None,
                    scheduler: str | None, client: Any, lanes: int | None
                    ) -> Serial | Futures | Dask:
    """The executor of the sweep, its workers starting (before the store is opened: local
    processes take a second or more to import and load the compiled kernels, which then
    overlaps the store's creation). Sized for every line (a resumed sweep may need fewer)."""
    variants = [plan.sweep.variant]
    if executor is None and client is None and scheduler is None:
        warmup(variants)  # compile once here; workers then load numba's cache
    n_lines = len(plan.lines)
    n_tasks = n_lines if lanes is None else -(-n_lines // lanes)
    ex = make_executor(n_tasks, n_workers=n_workers, executor=executor,
                       scheduler=scheduler, client=client, variants=variants)
    if isinstance(ex, Futures):
        ex.start()
    return ex


def _resume(plan: SweepPlan, st: MemoryStore | ZarrStore) -> tuple[list[Line], int]:
    """The lines with points left (positioned after their last done point) and the number of
    points already done."""
    done = st.done()
    active: list[Line] = []
    n_skip = 0
    for line in plan.lines:
        flags = [bool(done[p]) for p in line.points]
        k = flags.index(False) if False in flags else len(flags)
        n_skip += k
        if k == len(flags):
            continue
        line.pos = k
        if k > 0:
            line.prev = st.carry(line.points[k - 1])
        active.append(line)
    return active, n_skip


def _run(plan: SweepPlan, st: MemoryStore | ZarrStore, ex: Serial | Futures | Dask, *,
         progress: bool, lanes: int | None = None) -> list[str]:
    """Run the points left on ``ex``; returns the failures (``where: message``)."""
    active, n_skip = _resume(plan, st)
    if not active:
        return []
    bar = make_progress(plan.n_points, n_skip, plan.sweep.name, progress, sys.stderr)
    failures: list[str] = []

    def finish(line: Line, index: tuple[int, ...], res: dict[str, Any]) -> None:
        st.write(index, res)
        failed = res["status"] < 0
        if failed:
            failures.append(f"{plan.where(index)}: {res['message']}")
        bar.update(1, failed=int(failed))
        line.prev = res
        line.pos += 1

    try:
        if isinstance(ex, Dask):
            _run_dask(ex, plan, active, finish)
        elif lanes is not None:
            run_lockstep(ex, plan, active, finish, lanes)
        else:
            _run_local(ex, plan, active, finish)
    finally:
        bar.close()
    return failures
