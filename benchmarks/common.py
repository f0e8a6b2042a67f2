"""Helpers shared by the benchmark scripts: the benchmark cases and the paper's parameters.

The parameter builders are looked up through the public PIP layer (``pipsym.pip``) and, for
older revisions (``bench_compare.py`` runs a base revision), ``pipsym.params``.
"""

from __future__ import annotations

import importlib
import os
import platform
import statistics
import time
from collections.abc import Callable

import numpy as np

__all__ = ["CASES", "case_inputs", "machine_info", "median_times", "paper_groups",
           "pip_function"]

#: The speed cases of issue 12: variant, paper groups, RK4 step, initial condition.
CASES = {
    # Fig. 9: following whirl, Ur = 6, mu0 = 0.2, Omega_0 = 1.04 Omega_ld.
    "fig9": {"variant": "pip_viv", "groups": {"Ur": 6.0, "mu0": 0.2, "drive": 1.04},
             "dt": 2e-3, "y0": {"x_d": 0.01, "y_r": 0.01, "q": 0.1}},
    # Fig. 10: backward whirl, Ur = 6, mu0 = 0.2, Omega_0 = 3.64 Omega_ld.
    "fig10": {"variant": "pip_viv", "groups": {"Ur": 6.0, "mu0": 0.2, "drive": 3.64},
              "dt": 2e-3, "y0": {"x_d": 0.01, "y_r": 0.01, "q": 0.1}},
    # Ur = 0 (no flow): the RK4 contact limit is 2.2e-3 there, so dt = 1e-3.
    "dry": {"variant": "pip_dry", "groups": {"Ur": 0.0, "mu0": 0.02, "drive": 1.04},
            "dt": 1e-3, "y0": {"x_d": 0.01}},
}


def pip_function(name: str) -> Callable:
    """A function of the PIP layer by name: ``pipsym.pip`` (this round's layout), else where an
    older revision kept it (``pipsym.params``, ``pipsym.sweep``)."""
    for where in ("pipsym.pip", "pipsym.params", "pipsym.sweep"):
        try:
            module = importlib.import_module(where)
        except ImportError:
            continue
        if hasattr(module, name):
            return getattr(module, name)
    raise ImportError(f"no {name} in pipsym.pip, pipsym.params or pipsym.sweep")


def paper_groups(variant: str, **groups):
    """The paper's dimensionless groups object for ``variant`` (``.to_array()`` gives ``p``)."""
    return pip_function("paper_groups")(variant, **groups)


def case_inputs(case: str) -> tuple[str, np.ndarray, np.ndarray, float]:
    """``(variant, p, y0, dt)`` of a benchmark case."""
    spec = CASES[case]
    module = importlib.import_module(f"pipsym.generated.{spec['variant']}")
    p = np.asarray(paper_groups(spec["variant"], **spec["groups"]).to_array(), dtype=float)
    y0 = np.zeros(module.N_STATES)
    for name, value in spec["y0"].items():
        y0[module.STATE_NAMES.index(name)] = value
    return spec["variant"], p, y0, spec["dt"]


def median_times(jobs: dict[str, Callable[[], object]], repeats: int) -> dict[str, dict]:
    """Round-robin timing: each job once per round; median and minimum seconds per job.

    Both the wall time (``time.perf_counter``) and the CPU time of this process
    (``time.process_time``) are recorded. The jobs are single-threaded compiled loops, so on a
    shared machine the CPU time is the robust measure: it does not count the time other jobs
    hold the core (it still includes their effect on caches and clock speed). Running the jobs in
    turn means a busy period hits all of them alike.

    Returns
    -------
    dict
        ``{job: {"cpu": (median, min), "wall": (median, min)}}`` in seconds.
    """
    cpu: dict[str, list[float]] = {k: [] for k in jobs}
    wall: dict[str, list[float]] = {k: [] for k in jobs}
    for _ in range(repeats):
        for key, job in jobs.items():
            w0, c0 = time.perf_counter(), time.process_time()
            job()
            cpu[key].append(time.process_time() - c0)
            wall[key].append(time.perf_counter() - w0)
    return {k: {"cpu": (statistics.median(cpu[k]), min(cpu[k])),
                "wall": (statistics.median(wall[k]), min(wall[k]))} for k in jobs}


def machine_info() -> dict:
    """CPU, core count, load average and library versions."""
    import numba
    import scipy

    cpu = platform.processor() or "unknown"
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return {"cpu": cpu, "nproc": os.cpu_count(),
            "loadavg_at_start": [round(x, 2) for x in os.getloadavg()],
            "python": platform.python_version(), "numba": numba.__version__,
            "numpy": np.__version__, "scipy": scipy.__version__}
