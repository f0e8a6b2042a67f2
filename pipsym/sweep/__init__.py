"""Parameter sweeps of any kernel: continuation lines, multi-start and grid sweeps, executors,
a resumable store.

A study's results are sweeps (for the PIP model: the paper's Figs. 5, 6, 8, 12, 14, 16, the
drive speed swept up and down at a fixed reduced velocity, or Ur at a fixed drive). This
package runs such sweeps fast (all local cores, or a Dask cluster), writes every finished point
to an on-disk store at once and resumes a sweep that was interrupted. It knows no model: the
kernel's family (:mod:`pipsym.plugins`) builds the parameters, carries the state from point to
point and adds its own per-point numbers.

Vocabulary
----------
*axis*
    A swept input: a builder input of the family (``drive``, ``Ur``, ``mu0`` for the PIP) or
    any parameter of the kernel (``A``, ``eps``, or a user kernel's ``PARAM_NAMES``); its values
    are a coordinate of the result.
*line*
    A sequence of points run one after the other (:mod:`pipsym.sweep.plan`). In a
    **continuation** sweep (``along=`` an axis) each point starts from the final state of the
    previous point of its line, carried by the family's ``carry_state``; in an **independent**
    (multi-start) sweep (``along=None``) every point starts from its own initial condition.
*seed*
    Initial conditions are drawn from ``numpy.random.default_rng(SeedSequence([seed, ...line
    index]))``, so a sweep is reproducible point for point, whatever the execution order.

Run length
----------
Times of :class:`RunConfig` are counted in the family's time unit (riser periods 2 pi / w_lr
for the PIP: the same physical duration at every Ur; kernel time otherwise). Each point
integrates a transient (not observed) and then an observation window; the first point of a
line gets a longer transient (``first_transient``).

The package
-----------
:mod:`~pipsym.sweep.spec` (definitions), :mod:`~pipsym.sweep.plan` (lines and points),
:mod:`~pipsym.sweep.point` (one point in a worker), :mod:`~pipsym.sweep.store` (memory and Zarr
stores, :func:`open_sweep`), :mod:`~pipsym.sweep.executors`, :mod:`~pipsym.sweep.run`
(:func:`run_sweep`), :mod:`~pipsym.sweep.cli` (``pipsym sweep``).
"""

from __future__ import annotations

from .cli import parse_values, register_cli, sweep_from_args
from .executors import local_pool
from .kernel_ref import cached_kernel, kernel_ref
from .plan import Line, SweepPlan
from .point import bin_spectrum, run_chained, run_point, start_task, warmup
from .run import SchedulerLostError, WorkerPoolError, run_sweep
from .spec import RunConfig, Sweep, continuation, grid, multistart
from .store import open_sweep

__all__ = [
    "Line",
    "RunConfig",
    "SchedulerLostError",
    "Sweep",
    "SweepPlan",
    "bin_spectrum",
    "cached_kernel",
    "continuation",
    "grid",
    "kernel_ref",
    "local_pool",
    "multistart",
    "open_sweep",
    "parse_values",
    "register_cli",
    "run_chained",
    "run_point",
    "run_sweep",
    "start_task",
    "sweep_from_args",
    "warmup",
    "WorkerPoolError",
]
