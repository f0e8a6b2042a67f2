"""The timed rows of the per-RK4-step table (issue 12), written against pipsym's public API.

Each builder returns ``(job, steps)``: a zero-argument callable that runs ``steps`` fixed RK4
steps of the benchmark case, warmed up (compiled, cache loaded). ``bench_speed.py`` times them
side by side; ``bench_compare.py`` runs the pipsym rows of the same module against a base
revision, so only public entry points are used here (``pipsym.integrate.integrate``,
``pipsym.simulate``, ``pipsym.sweep``'s continuation/run functions).
"""

from __future__ import annotations

import importlib
import time
from collections.abc import Callable

from common import CASES, case_inputs, paper_groups  # noqa: I001 - sibling module (sys.path)

__all__ = ["ROWS", "build_row", "sweep_point_ns"]

Job = Callable[[], object]


def _kernel(variant: str):
    return importlib.import_module(f"pipsym.generated.{variant}")


def c_anchor(case: str, steps: int) -> Job:
    """The C anchor (gcc -O3) of the generated equations in the same RK4 loop."""
    from c_anchor import load_anchor

    variant, p, y0, dt = case_inputs(case)
    anchor = load_anchor(variant)
    anchor.rk4(y0, p, 0.0, dt, 10)
    return lambda: anchor.rk4(y0, p, 0.0, dt, steps)


def bare_numba(case: str, steps: int) -> Job:
    """The generated ``rhs`` in the bare numba RK4 loop of benchmarks/loops.py."""
    from loops import rk4_loop

    variant, p, y0, dt = case_inputs(case)
    rhs = _kernel(variant).rhs
    rk4_loop(rhs, 0.0, y0, p, dt, 10)
    return lambda: rk4_loop(rhs, 0.0, y0, p, dt, steps)


def _integrate(case: str, steps: int, **kw) -> Job:
    from pipsym.integrate import integrate

    variant, p, y0, dt = case_inputs(case)
    module = _kernel(variant)
    integrate(module, y0, p, (0.0, 10 * dt), method="rk4", dt=dt, **kw)
    return lambda: integrate(module, y0, p, (0.0, steps * dt), method="rk4", dt=dt, **kw)


def integrate_observers(case: str, steps: int) -> Job:
    """``integrate(method="rk4", outputs=False, max_samples=0)``: the driver and the state
    observers (extrema, means), no outputs, no stored samples."""
    return _integrate(case, steps, outputs=False, max_samples=0)


def integrate_observers_outputs(case: str, steps: int) -> Job:
    """``integrate(method="rk4", max_samples=0)``: observers of the states and the outputs
    (the outputs evaluated at every step), no stored samples."""
    return _integrate(case, steps, max_samples=0)


def integrate_outputs_off(case: str, steps: int) -> Job:
    """``integrate(method="rk4", outputs=False)``: the driver with its observers, no outputs."""
    return _integrate(case, steps, outputs=False)


def integrate_defaults(case: str, steps: int) -> Job:
    """``integrate(method="rk4")`` with every default (outputs observed)."""
    return _integrate(case, steps)


def simulate_defaults(case: str, steps: int) -> Job:
    """``pipsym.simulate(variant, groups, t_end, dt)``: the user path with its defaults."""
    import pipsym

    spec = CASES[case]
    _, _, y0, dt = case_inputs(case)
    groups = paper_groups(spec["variant"], **spec["groups"])
    pipsym.simulate(spec["variant"], groups, t_end=10 * dt, dt=dt, y0=y0)
    return lambda: pipsym.simulate(spec["variant"], groups, t_end=steps * dt, dt=dt, y0=y0)


def _continuation(variant: str, drives, fixed: dict, periods: float):
    """A continuation sweep over the drive speed (public sweep API, old or new layout)."""
    from pipsym import sweep as S

    return S.continuation(variant, "drive", list(drives), fixed=fixed,
                          run=S.RunConfig(transient=periods, window=periods))


def run_sweep_in_memory(sweep, n_workers: int = 1):
    """Run a sweep in memory; return the dataset."""
    from pipsym import sweep as S

    return S.run_sweep(sweep, progress=False, n_workers=n_workers)


def sweep_point_ns(case: str, periods: float = 30.0) -> dict:
    """ns per RK4 step of one sweep point of the case, run in this process.

    A one-point continuation at the case's drive speed with the Fig. 8 sweep's run length
    (``periods`` riser periods of transient and as many observed, after a first transient): the
    sweep's own per-point clock (``elapsed``, wall time around the run) and the CPU time of the
    whole in-memory sweep call, each over the step count. Both include what a sweep point adds:
    the parameter builder, the default step, the observers and the per-point reductions; the
    CPU figure also the dataset assembly.
    """
    spec = CASES[case]
    groups = dict(spec["groups"])
    drive = groups.pop("drive")
    sweep = _continuation(spec["variant"], [drive], groups, periods)
    c0 = time.process_time()
    ds = run_sweep_in_memory(sweep)
    cpu = time.process_time() - c0
    steps = int(ds["clock"].sel(clock_field="n_steps").sum())
    return {"ns_elapsed": 1e9 * float(ds["elapsed"].sum()) / steps,
            "ns_cpu": 1e9 * cpu / steps, "steps": steps}


#: Row key -> (label, builder). The order is the table's order.
ROWS: dict[str, tuple[str, Callable[[str, int], Job]]] = {
    "c": ("C, gcc -O3 (anchor)", c_anchor),
    "bare": ("generated rhs in a bare numba RK4 loop", bare_numba),
    "observers": ("integrate: observers of the states only", integrate_observers),
    "observers_outputs": ("integrate: observers of states + outputs", integrate_observers_outputs),
    "integrate_off": ('integrate(method="rk4"), outputs off', integrate_outputs_off),
    "integrate": ('integrate(method="rk4") with defaults', integrate_defaults),
    "simulate": ("simulate() with defaults", simulate_defaults),
}


def build_row(key: str, case: str, steps: int) -> Job:
    """The warmed-up job of row ``key`` for ``case``."""
    return ROWS[key][1](case, steps)
