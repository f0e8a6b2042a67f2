"""Compiled integrators with event location and in-loop observers, over the kernel contract.

The integrators know nothing about any model: they take a kernel module's compiled ``rhs``,
``jac``, ``events`` and ``outputs`` (``f(t, y, p, out)``, docs/ARCHITECTURE.md) and run
entirely in numba. The methods (registry :data:`METHODS`, :mod:`.methods`):

``"rk4"``
    Classical fixed-step Runge-Kutta (the paper's method). Event location is optional and off
    by default.
``"dopri5"``
    Dormand-Prince 5(4) with Hairer's PI step control, FSAL, the 4th-order continuous extension
    (dense output) and event location (on by default). ``adaptive=False`` runs it with a fixed
    step, which is how its order is measured.

Modules
-------
api
    :func:`integrate`: validation, memory planning, the call of the driver.
methods
    :class:`Method` records (tableau, orders, dense output) and the one compiled stage loop.
events
    Event location on switching surfaces (re-step to the surface, the nudge), Zeno guard.
observers
    Samples, extrema, means, angles, Poincare samples, computed in the loop.
driver
    The compiled loop, its variants and its content-hash cache key.
config
    The CONFIG/STATE records the compiled code reads and writes by field name.
raw
    :class:`RawResult`, :class:`SimulationError`.
"""

from .api import DEFAULT_MEMORY_BUDGET, MemoryBudgetError, integrate, kernel_module
from .driver import SOURCE_HASH, driver, warmup
from .raw import RawResult, SimulationError
from .tableaus import METHODS, Method

__all__ = [
    "DEFAULT_MEMORY_BUDGET",
    "METHODS",
    "MemoryBudgetError",
    "Method",
    "RawResult",
    "SOURCE_HASH",
    "SimulationError",
    "driver",
    "integrate",
    "kernel_module",
    "warmup",
]
