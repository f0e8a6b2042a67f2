"""Opt-in lockstep execution of a sweep: the transients of up to ``L`` lines in one SIMD block.

``run_sweep(..., lanes=16)`` groups the active lines ``lanes`` at a time. Each round a group's
current points (one per line, built by :func:`pipsym.sweep.point.start_task` as usual) are
sent to a worker as one batch (:func:`run_batch`): the points that share the kernel, the RK4
step, the start time and the observation start run their unobserved transient together with
:func:`pipsym.lanes.run_lanes` (the lane kernel ``pipsym derive`` emits next to the kernel, the
rhs vectorized across trajectories, about 2.8x the per-core throughput of the scalar loop,
``benchmarks/bench_lockstep.py``), and each point then runs its observation window with
:func:`pipsym.sweep.point.run_point` from its lane's state, so every stored reduction is
computed exactly as in the default executors.

What differs from the default executors:

* **Rounding, not bits.** The lockstep steps ``t0 + i dt`` and the window restarts the fixed
  grid at the hand-off time ``t0 + n dt`` (the last grid point before the observation start),
  so the trajectory agrees with the default run to rounding, not bit for bit; on a chaotic
  point the two are different (equally valid) samples of the attractor.
* **Where it pays.** Only points that run side by side: grid and multi-start sweeps (every
  point its own line) and continuations with several lines (directions, seeds, other axes).
  The Fig. 8 continuation has two lines (up and down): nothing to gain there. A group of fewer
  than ``lanes // 2`` compatible points, a non-RK4 method and a lane that ends its transient
  beyond ``integrate``'s runaway bound (or not finite) run the whole point on the scalar path,
  so a blow-up is stored with the default executors' status and message.
* **No lane kernel, no lockstep.** A kernel without a current lane module (hand-written, or
  emitted before lane modules existed) runs the whole sweep on the scalar path, one point per
  task, with a warning that says why (:func:`pipsym.lanes.lanes_unavailable`).
* **Accounting.** ``clock`` counts the lockstep steps too (its first field stays the point's
  start time) and ``elapsed`` adds the point's share of the batch's lockstep time.

Local executors only (in-process or processes); Dask keeps its chained one-point tasks.
"""

from __future__ import annotations

import inspect
import math
import time
import warnings
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from ..integrate import integrate
from ..lanes import LANE_COUNTS, lane_module, lanes_unavailable, run_lanes
from ..validation import ParameterError
from .kernel_ref import cached_kernel
from .plan import Line, SweepPlan
from .point import run_point, start_task

__all__ = ["check_lanes", "run_batch", "run_lockstep"]

_RUNAWAY = inspect.signature(integrate).parameters["runaway"].default
"""integrate's bound on |y| (a lane beyond it at the hand-off reruns on the scalar path)."""


def check_lanes(lanes: Any) -> int:
    """``lanes`` as an int of :data:`pipsym.lanes.LANE_COUNTS`, or a ParameterError naming it."""
    if isinstance(lanes, bool) or lanes not in LANE_COUNTS:
        raise ParameterError(f"lanes = {lanes!r}: must be one of {LANE_COUNTS} (or None for the "
                             "scalar executors)")
    return int(lanes)


def _handoff_steps(t0: float, t_obs: float, dt: float) -> int:
    """The number of fixed steps from ``t0`` that end at or before ``t_obs``."""
    n = max(int(math.floor((t_obs - t0) / dt)), 0)
    while n > 0 and t0 + n * dt > t_obs:
        n -= 1
    return n


def _group_key(task: Mapping[str, Any]) -> tuple | None:
    """Points with the same key can share a lane block; None: run on the scalar path."""
    if task.get("error") or task["method"] != "rk4" or task["dt"] is None:
        return None
    if lanes_unavailable(cached_kernel(task["variant"])):
        return None
    return (task["variant"], float(task["dt"]), float(task["t0"]), float(task["t_obs"]))


def _lockstep(tasks: list[dict], idx: list[int], lanes: int) -> dict[int, tuple[dict, int]]:
    """Run the transient of ``tasks[idx]`` in lockstep; the hand-off task and step count of
    every lane that stayed finite."""
    first = tasks[idx[0]]
    dt, t0, t_obs = float(first["dt"]), float(first["t0"]), float(first["t_obs"])
    n = _handoff_steps(t0, t_obs, dt)
    if n == 0:
        return {}
    y = run_lanes(cached_kernel(first["variant"]), np.array([tasks[i]["y0"] for i in idx]),
                  np.array([tasks[i]["p"] for i in idx]), t0, dt, n, lanes)
    out = {}
    for row, i in enumerate(idx):
        bound = tasks[i]["options"].get("runaway", _RUNAWAY)
        if np.all(np.abs(y[row]) <= (np.inf if bound is None else bound)):  # False for NaN
            out[i] = (dict(tasks[i], y0=y[row], t0=t0 + n * dt), n)
    return out


def run_batch(batch: tuple[Sequence[Mapping[str, Any]], int]) -> list[dict[str, Any]]:
    """Run a batch of sweep points (``(tasks, lanes)``), the compatible transients in lockstep.

    Returns the points' results in the order of the tasks, as :func:`run_point` returns them
    (never raises for a bad point).
    """
    tasks, lanes = [dict(t) for t in batch[0]], check_lanes(batch[1])
    groups: dict[tuple, list[int]] = {}
    for i, task in enumerate(tasks):
        key = _group_key(task)
        if key is not None:
            groups.setdefault(key, []).append(i)
    handed: dict[int, tuple[dict, int]] = {}
    share: dict[int, tuple[float, float]] = {}
    for idx in groups.values():
        if len(idx) < max(lanes // 2, 2):
            continue
        w0, c0 = time.perf_counter(), time.thread_time()
        handed.update(_lockstep(tasks, idx, lanes))
        w, c = (time.perf_counter() - w0) / len(idx), (time.thread_time() - c0) / len(idx)
        share.update({i: (w, c) for i in idx})
    results = []
    for i, task in enumerate(tasks):
        if i not in handed:
            results.append(run_point(task))
            continue
        sub, n = handed[i]
        res = run_point(sub)
        res["clock"] = np.array([task["t0"], res["clock"][1], res["clock"][2] + n])
        res["elapsed"] += share[i][0]
        res["cpu"] += share[i][1]
        results.append(res)
    return results


def run_lockstep(ex: Any, plan: SweepPlan, active: list[Line], finish: Callable,
                 lanes: int) -> None:
    """Run the active lines ``lanes`` at a time: each group of lines is one batch per round
    (:func:`run_batch`), resubmitted with the next points when it returns."""
    in_flight: dict[Any, tuple[list[Line], list[Line], list[tuple[int, ...]]]] = {}
    kernel = cached_kernel(plan.sweep.variant)
    reason = lanes_unavailable(kernel)
    if reason:
        warnings.warn(f"lanes={lanes}: {reason}. The sweep runs on the scalar path.",
                      RuntimeWarning, stacklevel=3)
        lanes_per_task = 1
    else:  # compile (or load numba's cache) here once: the workers then load the cache
        rk4 = getattr(lane_module(kernel), f"rk4_{lanes}")
        rk4(0.0, np.zeros(kernel.n_states * lanes), np.zeros(len(kernel.param_names) * lanes),
            1.0, 0)
        lanes_per_task = lanes

    def submit(group: list[Line]) -> None:
        live = [line for line in group if line.pos < len(line.points)]
        if not live:
            return
        specs = [plan.spec(line, line.pos) for line in live]
        tasks = [start_task(line.prev, spec) for line, (_, spec) in zip(live, specs,
                                                                        strict=True)]
        handle = ex.submit(run_batch, (tasks, lanes))
        in_flight[handle] = (group, live, [index for index, _ in specs])

    try:
        for k in range(0, len(active), lanes_per_task):
            submit(active[k:k + lanes_per_task])
        while in_flight:
            for h in ex.wait_any(list(in_flight)):
                group, live, indices = in_flight.pop(h)
                for line, index, res in zip(live, indices, h.result(), strict=True):
                    finish(line, index, res)
                submit(group)
    except BaseException:
        ex.cancel(list(in_flight))
        raise
