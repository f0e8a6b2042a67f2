"""``run_sweep``: run (or resume) a sweep on an executor, writing each point as it arrives."""

from __future__ import annotations

import concurrent.futures as cf
import sys
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ..validation import ParameterError
from .executors import Dask, Futures, Serial, make_executor
from .plan import Line, SweepPlan
from .point import run_chained, run_point, start_task, warmup
from .spec import Sweep
from .store import MemoryStore, ZarrStore

__all__ = ["run_sweep"]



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
    except BaseException:
        ex.cancel(list(in_flight))
        raise


def _run_dask(ex: Dask, plan: SweepPlan, active: list[Line], finish: Callable) -> None:
    """Every point submitted at once, each depending on the previous point of its line
    (``run_chained``): the scheduler starts the next point as soon as the previous one ends,
    on the worker that holds its result, without a round trip to this process, which writes
    the results as they arrive."""
    from distributed import as_completed

    futures: dict[Any, tuple[Line, tuple[int, ...]]] = {}
    for line in active:
        prev: Any = line.prev
        for k in range(line.pos, len(line.points)):
            index, spec = plan.spec(line, k)
            f = ex.submit2(run_chained, prev, spec)
            futures[f] = (line, index)
            prev = f
    try:
        for f in as_completed(list(futures)):
            line, index = futures.pop(f)
            finish(line, index, f.result())
            f.release()
    except BaseException:
        ex.cancel(list(futures))
        raise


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
        A tqdm progress bar with ETA on stderr.
    overwrite : bool
        Replace an existing store instead of resuming it.

    Returns
    -------
    xarray.Dataset
        Dimensions ``(direction, seed, *other axes, along)`` (continuation) or ``(seed, *axes)``;
        see :mod:`pipsym.sweep`; the family adds named variables (``Family.derived``).

    Raises
    ------
    ParameterError
        For an invalid sweep (naming the parameter and its allowed range), or a store made by
        another sweep or model.
    """
    from tqdm.auto import tqdm

    if not isinstance(sweep, Sweep):
        raise ParameterError(f"sweep = {sweep!r:.80} is not a pipsym.sweep.Sweep")
    plan = SweepPlan(sweep)
    st: MemoryStore | ZarrStore
    st = MemoryStore(plan) if store is None else ZarrStore(plan, Path(store), overwrite)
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
    n_todo = sum(len(li.points) - li.pos for li in active)
    if n_todo == 0:
        return st.dataset()
    variants = [sweep.variant]
    if executor is None and client is None and scheduler is None:
        warmup(variants)  # compile once here; workers then load numba's cache
    ex = make_executor(len(active), n_workers=n_workers, executor=executor,
                        scheduler=scheduler, client=client, variants=variants)
    bar = tqdm(total=plan.n_points, initial=n_skip, desc=sweep.name, unit="pt",
               file=sys.stderr, disable=not progress, dynamic_ncols=True, smoothing=0.05)
    failures: list[str] = []

    def finish(line: Line, index: tuple[int, ...], res: dict[str, Any]) -> None:
        st.write(index, res)
        if res["status"] < 0:
            failures.append(f"{plan.where(index)}: {res['message']}")
        bar.update(1)
        line.prev = res
        line.pos += 1

    try:
        if isinstance(ex, Dask):
            _run_dask(ex, plan, active, finish)
        else:
            _run_local(ex, plan, active, finish)
    finally:
        bar.close()
        ex.close()
        st.flush()
    if failures:
        warnings.warn(f"{len(failures)} sweep point(s) failed (status -1, stored with their "
                      f"status): {failures[0]}" + (" ..." if len(failures) > 1 else ""),
                      RuntimeWarning, stacklevel=2)
    return st.dataset()
