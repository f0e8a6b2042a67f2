"""The public entry point :func:`integrate`: argument validation, memory planning, the run.

Everything here is plain Python around one call of the compiled driver (driver.py): it checks
the kernel against the contract, validates every argument (errors name the argument, its value
and the allowed range), plans the buffers (:func:`plan_samples`, :func:`check_memory`), packs
the configuration into the CONFIG record and unpacks the driver's buffers into a
:class:`~pipsym.integrate.raw.RawResult`.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np

from .config import CONFIG, EPS, EV_DETECT, EV_LOCATE, EV_OFF, STATE
from .driver import driver
from .observers import allocate
from .raw import RawResult, SimulationError, collect, fmt_state
from .signatures import JAC_ARGS, RHS_OUT_ARGS
from .tableaus import METHODS, Method, RosenbrockMethod, step_budget
from .validate import (
    check_kernel_function,
    count,
    index_of,
    kernel_module,
    no_jac,
    no_rhs_outputs,
    pos_float,
    rosenbrock_jacobian,
)

__all__ = ["DEFAULT_MEMORY_BUDGET", "MemoryBudgetError", "integrate", "plan_samples"]

#: Default bound on the bytes the sample, Poincare and event buffers of one run may take.
DEFAULT_MEMORY_BUDGET = 2**30
#: Sample capacity of a run whose sample count is not known in advance.
DEFAULT_MAX_SAMPLES = 100_000


class MemoryBudgetError(ValueError):
    """A run's planned buffers exceed its ``memory_budget`` (raised before allocating)."""


def _initial_step(rhs: Any, t: float, y: np.ndarray, p: np.ndarray, t_end: float,
                  h_max: float, rtol: float, atol: np.ndarray, order: int) -> float:
    """Hairer's starting step for a method of the given order (dopri5.f, HINIT); two rhs
    calls."""
    f0 = np.empty_like(y)
    rhs(t, y, p, f0)
    sk = atol + rtol * np.abs(y)
    dnf = float(np.sum((f0 / sk) ** 2))
    dny = float(np.sum((y / sk) ** 2))
    h = 1e-6 if (dnf <= 1e-10 or dny <= 1e-10 or not math.isfinite(dnf)) else \
        math.sqrt(dny / dnf) * 0.01
    h = min(h, h_max, t_end - t)
    f1 = np.empty_like(y)
    rhs(t + h, y + h * f0, p, f1)
    der2 = math.sqrt(float(np.sum(((f1 - f0) / sk) ** 2))) / h
    der12 = max(der2, math.sqrt(dnf))
    if not math.isfinite(der12):
        return min(1e-6, t_end - t)
    h1 = max(1e-6, h * 1e-3) if der12 <= 1e-15 else (0.01 / der12) ** (1.0 / order)
    return min(100.0 * h, h1, h_max, t_end - t)


def _check_inputs(mod: Any, y0: Any, p: Any, t_span: Any) -> tuple:
    """``(y0, p, t0, t_end)`` validated against the kernel."""
    state_names = tuple(mod.STATE_NAMES)
    n = len(state_names)
    y0a = np.ascontiguousarray(y0, dtype=np.float64)
    if y0a.ndim != 1 or y0a.size != n:
        raise ValueError(f"y0 must have {n} entries ({', '.join(state_names)}), got shape "
                         f"{y0a.shape}")
    if not np.all(np.isfinite(y0a)):
        raise ValueError(f"y0 has non-finite entries: {fmt_state(state_names, y0a)}")
    pa = np.ascontiguousarray(p, dtype=np.float64)
    n_par = len(getattr(mod, "PARAM_NAMES", pa))
    if pa.ndim != 1 or pa.size != n_par:
        raise ValueError(f"p must have {n_par} entries, got shape {pa.shape}")
    if not np.all(np.isfinite(pa)):
        raise ValueError("p has non-finite entries")
    try:
        t0, t1 = (float(v) for v in t_span)
    except (TypeError, ValueError):
        raise ValueError(f"t_span must be (t0, t_end), got {t_span!r}") from None
    if not (math.isfinite(t0) and math.isfinite(t1) and t1 > t0):
        raise ValueError(f"t_span = {t_span!r}: need finite t0 < t_end")
    return y0a, pa, t0, t1


def _step_control(meth: Method, adaptive: bool, dt: Any, h0: Any, rtol: Any, atol: Any,
                  n: int) -> tuple[bool, float, float, np.ndarray]:
    """``(fixed, step, rtol, atol)``: a fixed step ``dt``, or the first step of the step
    control (0: automatic) with its tolerances."""
    fixed = not meth.embedded or not adaptive
    if fixed:
        if dt is None:
            raise ValueError(f"method {meth.name!r} with a fixed step needs dt")
        step = pos_float("dt", dt)
    else:
        step = 0.0 if h0 is None else pos_float("h0", h0)
    rtol_f = pos_float("rtol", rtol)
    atol_a = np.array(np.broadcast_to(np.asarray(atol, dtype=np.float64), (n,)))
    if not np.all(np.isfinite(atol_a)) or np.any(atol_a < 0):
        raise ValueError(f"atol = {atol!r} is out of range: allowed [0, inf) per component")
    if not fixed and rtol_f < 100 * EPS and np.any(atol_a == 0):
        raise ValueError("rtol and atol are too small together")
    return fixed, step, rtol_f, atol_a


def _window_start(t_transient: Any, t0: float, t1: float) -> float:
    """Where the observers start (after the transient)."""
    if t_transient is None:
        return t0
    t_obs = float(t_transient)
    if not (math.isfinite(t_obs) and t_obs < t1):
        raise ValueError(f"t_transient = {t_transient!r} must be finite and < t_end = {t1}")
    return max(t_obs, t0)


class _Layout(NamedTuple):
    """What a kernel module declares about its vectors."""

    state_names: tuple[str, ...]
    event_names: tuple[str, ...]
    n_out: int
    angle_index: tuple[int, ...]


def _layout(mod: Any) -> _Layout:
    """The kernel's names and angle outputs, checked."""
    n_out = len(getattr(mod, "OUTPUT_NAMES", ()))
    angle_index = tuple(int(a) for a in getattr(mod, "ANGLE_OUTPUTS", ()))
    for a in angle_index:
        if not 0 <= a < n_out:
            raise TypeError(f"ANGLE_OUTPUTS entry {a} is not an output index (0..{n_out - 1})")
    return _Layout(tuple(mod.STATE_NAMES), tuple(getattr(mod, "EVENT_NAMES", ())), n_out,
                   angle_index)


def _kernel_functions(mod: Any, meth: Method, outputs: bool) -> tuple[tuple, bool, int]:
    """Check rhs, events, outputs, jac and rhs_outputs against the contract. Returns them as
    the driver takes them (:class:`~pipsym.integrate.validate.KernelFunction`), in the
    driver's order ``(rhs, rhs_outputs, jac, events, outputs)``, with placeholders for what the
    kernel lacks; whether the driver takes the outputs at step ends from the fused
    ``rhs_outputs`` (outputs observed, an explicit method, a kernel with HAS_RHS_OUTPUTS); and
    CONFIG.jac_dt: 1 + the kernel's SECOND_ORDER_HALF when the jac slot holds its ``jac_dt``
    (a Rosenbrock method, a kernel with HAS_JAC_DT: J and f_t at once;
    validate.rosenbrock_jacobian), else 0."""
    rhs = check_kernel_function(mod.rhs, "rhs")
    events = check_kernel_function(mod.events, "events")
    outs = check_kernel_function(mod.outputs, "outputs")
    jac = getattr(mod, "jac", None)
    if jac is None:
        if isinstance(meth, RosenbrockMethod):
            raise ValueError(f"method = {meth.name!r} uses the kernel's Jacobian, and the kernel "
                             f"{getattr(mod, 'VARIANT', mod.__name__)!r} has no jac")
        jac = no_jac
    jac = check_kernel_function(jac, "jac", JAC_ARGS)
    jac_dt = 0
    if isinstance(meth, RosenbrockMethod):
        jac, jac_dt = rosenbrock_jacobian(mod, jac)
    fused = (outputs and not isinstance(meth, RosenbrockMethod)
             and bool(getattr(mod, "HAS_RHS_OUTPUTS", False)))
    rhs_out = check_kernel_function(mod.rhs_outputs if fused else no_rhs_outputs,
                                    "rhs_outputs", RHS_OUT_ARGS)
    return (rhs, rhs_out, jac, events, outs), fused, jac_dt


def _method(method: Any) -> Method:
    if method not in METHODS:
        raise ValueError(f"method = {method!r}: allowed {', '.join(METHODS)}")
    return METHODS[method]


def _event_mode(events: Any, meth: Method, terminal: Sequence, event_names: Sequence[str]
                ) -> tuple[int, np.ndarray]:
    """The event mode (config.EV_*) and the terminal flags per component."""
    if events is None:
        evmode = EV_LOCATE if meth.embedded else EV_OFF
    elif events == "detect":
        evmode = EV_DETECT
    elif events is True or events == "locate":
        evmode = EV_LOCATE
    elif events is False:
        evmode = EV_OFF
    else:
        raise ValueError(f"events = {events!r}: allowed True, False, 'detect', None")
    term = np.zeros(len(event_names), dtype=np.int64)
    for spec in terminal:
        term[index_of(spec, event_names, "terminal event")] = 1
    if np.any(term) and evmode == EV_OFF:
        evmode = EV_DETECT
    return evmode, term


def _poincare(poincare: Any, state_names: Sequence[str]) -> dict:
    """CONFIG fields of a ``poincare`` option."""
    f = {"strobe_period": 0.0, "strobe_phase": 0.0, "section_index": -1,
         "section_direction": 1, "section_value": 0.0}
    if poincare is None:
        return f
    usage = (f"poincare = {poincare!r}: use ('period', T[, phase]) or "
             "('section', index[, direction[, value]])")
    if not isinstance(poincare, tuple | list) or not poincare:
        raise ValueError(usage)
    kind = poincare[0]
    if kind == "period" and len(poincare) in (2, 3):
        f["strobe_period"] = pos_float("poincare period", poincare[1])
        if len(poincare) == 3:
            f["strobe_phase"] = float(poincare[2])
    elif kind == "section" and 2 <= len(poincare) <= 4:
        f["section_index"] = index_of(poincare[1], state_names, "poincare section state")
        if len(poincare) >= 3:
            f["section_direction"] = int(poincare[2])
            if f["section_direction"] not in (-1, 0, 1):
                raise ValueError(f"poincare section direction {poincare[2]!r}: allowed "
                                 "+1, -1, 0")
        if len(poincare) == 4:
            f["section_value"] = float(poincare[3])
    else:
        raise ValueError(usage)
    return f


def plan_samples(t_obs: float, t_end: float, *, dt_out: float | None, every: int | None,
                 max_samples: int | None, fixed_step: float | None) -> tuple[float, int, int]:
    """The sampling plan ``(dt_out, every, capacity)`` of a run.

    Samples on a ``dt_out`` grid, or every ``every``-th observation point (default every
    point). The capacity is ``max_samples`` if given, else what the grid needs, else (a fixed
    step without event location, ``fixed_step``) one per step, else
    :data:`DEFAULT_MAX_SAMPLES`.
    """
    if dt_out is not None and every is not None:
        raise ValueError("give dt_out or every, not both")
    dt_out_f = 0.0 if dt_out is None else pos_float("dt_out", dt_out)
    every_i = 0
    if dt_out is None:
        every_i = 1 if every is None else count("every", every)
        if every_i == 0:
            raise ValueError("every must be >= 1")
    if max_samples == 0:
        return 0.0, 0, 0
    if max_samples is not None:
        return dt_out_f, every_i, count("max_samples", max_samples)
    if dt_out is not None:
        # float() keeps a huge planned count from overflowing before check_memory sees it
        return dt_out_f, every_i, int(min(math.floor((t_end - t_obs) / dt_out_f * (1 + 1e-12))
                                          + 2, 2.0**62))
    if fixed_step is not None:
        return dt_out_f, every_i, int(min(math.ceil((t_end - t_obs) / fixed_step) // every_i
                                          + 3, 2.0**62))
    return dt_out_f, every_i, DEFAULT_MAX_SAMPLES


def check_memory(budget: int, *, t_span: tuple[float, float], step: float, samples: int,
                 sample_width: int, poincare: int, poincare_width: int, events: int,
                 event_width: int, outputs: bool) -> int:
    """Bytes of the planned buffers; :class:`MemoryBudgetError` if over ``budget``."""
    need = 8 * (samples * sample_width + poincare * poincare_width + events * event_width)
    if need <= budget:
        return need
    span = t_span[1] - t_span[0]
    fit = max(budget // (8 * sample_width) - 2, 1)
    raise MemoryBudgetError(
        f"this run would keep {samples:.4g} samples of {sample_width} values "
        f"({need / 2**30:.3g} GiB with the Poincare and event buffers) over t = "
        f"{t_span[0]:.6g} .. t_end = {t_span[1]:.6g} with step {step:.3g}, more than "
        f"memory_budget = {budget} bytes ({budget / 2**30:.3g} GiB). Pass dt_out= (at least "
        f"{span / fit:.3g} to fit), max_samples= (at most {fit}), max_samples=0 (statistics "
        f"only)" + ("" if not outputs else ", outputs=False (fewer values per sample)")
        + ", or a larger memory_budget=."
    )


def _config(meth: Method, *, t0: float, t_end: float, rtol: float, t_obs: float, fixed: bool,
            evmode: int, has_events: bool, dt_out: float, every: int, outputs: bool,
            poincare: dict, h_max: Any, h_min: Any, runaway: Any, event_tol: Any,
            min_event_gap: Any, max_rapid_events: Any, max_steps: Any) -> np.ndarray:
    """The CONFIG record of a run (one-element array), the remaining options validated. The
    step ``dt`` and ``fused`` are filled in by the caller."""
    cfg_a = np.zeros(1, dtype=CONFIG)
    cfg = cfg_a[0]
    cfg["t0"], cfg["t_end"], cfg["rtol"], cfg["t_obs"] = t0, t_end, rtol, t_obs
    cfg["h_max"] = pos_float("h_max", h_max, allow_inf=True)
    cfg["h_min"] = pos_float("h_min", h_min, allow_zero=True)
    cfg["runaway"] = sys.float_info.max if runaway is None else pos_float("runaway", runaway)
    cfg["ttol"] = pos_float("event_tol", event_tol, allow_zero=True)
    cfg["event_gap"] = pos_float("min_event_gap", min_event_gap, allow_zero=True)
    cfg["max_rapid"] = count("max_rapid_events", max_rapid_events)
    cfg["max_steps"] = 2**62 if max_steps is None else count("max_steps", max_steps)
    cfg["dt_out"], cfg["every"] = dt_out, every
    for k, v in poincare.items():
        cfg[k] = v
    cfg["err_exponent"] = meth.error_exponent
    cfg["n_stages"] = meth.stages
    cfg["adaptive"] = 0 if fixed else 1
    cfg["evmode"] = evmode if has_events else EV_OFF
    cfg["track_outputs"] = 1 if outputs else 0
    return cfg_a


def integrate(
    kernel: Any,
    y0: Any,
    p: Any,
    t_span: tuple[float, float],
    *,
    method: str = "rk4",
    dt: float | None = None,
    rtol: float = 1e-6,
    atol: float | Sequence[float] = 1e-9,
    h0: float | None = None,
    h_max: float = math.inf,
    h_min: float = 0.0,
    adaptive: bool = True,
    events: bool | str | None = None,
    terminal: Sequence[int | str] = (),
    event_tol: float = 0.0,
    min_event_gap: float = 1e-10,
    max_rapid_events: int = 20,
    max_events: int = 100_000,
    dt_out: float | None = None,
    every: int | None = None,
    max_samples: int | None = None,
    outputs: bool = True,
    t_transient: float | None = None,
    poincare: tuple | None = None,
    max_poincare: int = 100_000,
    runaway: float | None = 1e12,
    max_steps: int | None = None,
    raise_on_failure: bool = False,
    memory_budget: int = DEFAULT_MEMORY_BUDGET,
) -> RawResult:
    """Integrate a kernel from ``t_span[0]`` to ``t_span[1]`` in compiled code.

    Parameters
    ----------
    kernel : module or pipsym.kernels.Kernel
        A kernel module following the contract (``rhs``, ``events``, ``outputs``, names,
        ``ANGLE_OUTPUTS``), or an object with such a ``.module``.
    y0 : array_like
        Initial state (N_STATES,).
    p : array_like
        Parameters in PARAM_NAMES order (e.g. ``Groups.to_array()``).
    t_span : (float, float)
        Start and end time (dimensionless), t_span[1] > t_span[0].
    method : str
        A name in :data:`METHODS`: "rk4" (fixed-step classical RK4, the paper's method),
        "dopri5" (Dormand-Prince 5(4)) or "rodas4" (Hairer & Wanner's Rosenbrock method, order
        4(3), L-stable: it uses the kernel's ``jac``; for stiff phases such as stick).
    dt : float, optional
        The step of "rk4" (required) or of "dopri5" with ``adaptive=False``.
    rtol, atol : float (atol may be per component)
        Tolerances of the adaptive method (RMS norm, Hairer's scaling).
    h0 : float, optional
        First step of the adaptive method (default: Hairer's estimate).
    h_max, h_min : float
        Step bounds of the adaptive method. A required step below max(h_min, 16 eps |t|) ends
        the run (status -1, step-size underflow). Steps cut short by an event are exempt.
    adaptive : bool
        For "dopri5": step control on (default) or a fixed step ``dt``.
    events : bool or "detect", optional
        True: locate switches (default for "dopri5"); "detect": only record sign changes at
        step ends, times by linear interpolation (no extra cost but one events call per step);
        False: ignore them (default for "rk4", the paper's method).
    terminal : sequence of int or str
        Event components (indices or EVENT_NAMES) whose switch ends the run (status 1).
    event_tol : float
        Absolute time tolerance of the event and section root finders (default: 16 eps
        max(|t|, h), i.e. to rounding).
    min_event_gap, max_rapid_events : float, int
        Zeno guard: more than ``max_rapid_events`` consecutive located switches closer than
        ``min_event_gap`` suspend location for one step.
    max_events : int
        Capacity of the event record.
    dt_out : float, optional
        Store samples on the uniform grid t_window[0] + k dt_out (by dense output for "dopri5",
        cubic Hermite for "rk4").
    every : int, optional
        Store every k-th observation point (step ends, event and nudged points) instead.
        Default when neither is given: every point.
    max_samples : int, optional
        Sample capacity. Default: the number needed for a ``dt_out`` grid or for a fixed-step run
        without events, else 100_000. When full, storing stops and the overflow is counted
        (``n_samples_dropped``) and reported in ``message``. 0 stores nothing.
    memory_budget : int
        Bytes the sample, Poincare and event buffers may take together (default 1 GiB). A run
        whose buffers would need more fails at once with :class:`MemoryBudgetError`, naming
        the samples it would keep and what to pass instead (``dt_out``, ``max_samples``,
        ``outputs=False``), before anything is allocated or integrated.
    outputs : bool
        Evaluate the kernel's outputs (for output samples, extrema, means and angles).
    t_transient : float, optional
        Observers start here (default t_span[0]); the transient is integrated but not observed.
    poincare : tuple, optional
        ``("period", T)`` or ``("period", T, phase)``: samples at t = phase + k T (phase
        default 0, so synchronised with a drive of period T starting at t = 0);
        ``("section", i)``, ``("section", i, direction)`` or ``("section", i, direction,
        value)``: crossings of state i (index or STATE_NAMES entry) through ``value`` (default
        0) in ``direction`` +1 (upward, default), -1 or 0 (both), located on the dense output.
    max_poincare : int
        Capacity of the Poincare buffer.
    runaway : float or None
        A state component beyond this magnitude ends the run (status -1). None: no bound (a
        non-finite state always ends the run).
    max_steps : int, optional
        Limit on accepted steps (status -1 when reached). Default: a finite budget from the
        span and a floor on the mean step (:func:`pipsym.integrate.tableaus.step_budget`:
        10^8 steps adaptive, 10 times the grid's steps fixed).
    raise_on_failure : bool
        Raise :class:`SimulationError` instead of returning a result with status -1.

    Returns
    -------
    RawResult

    Raises
    ------
    ValueError
        For invalid arguments (naming the argument, its value and the allowed range).
    MemoryBudgetError
        (a ValueError) When the planned buffers exceed ``memory_budget``.
    TypeError
        For a kernel that does not follow the contract.
    SimulationError
        With ``raise_on_failure=True`` when the run fails.
    """
    mod = kernel_module(kernel)
    lay = _layout(mod)
    n = len(lay.state_names)
    y0a, pa, t0, t1 = _check_inputs(mod, y0, p, t_span)
    meth = _method(method)
    fixed, step, rtol_f, atol_a = _step_control(meth, adaptive, dt, h0, rtol, atol, n)
    evmode, term = _event_mode(events, meth, terminal, lay.event_names)
    t_obs = _window_start(t_transient, t0, t1)
    dt_out_f, every_i, ms = plan_samples(
        t_obs, t1, dt_out=dt_out, every=every, max_samples=max_samples,
        fixed_step=step if fixed and evmode != EV_LOCATE else None)
    mq = count("max_poincare", max_poincare) if poincare is not None else 0
    me = count("max_events", max_events) if evmode != EV_OFF else 0
    n_o, n_ang = (lay.n_out, len(lay.angle_index)) if outputs else (0, 0)
    check_memory(count("memory_budget", memory_budget), t_span=(t0, t1),
                 step=step if fixed else h0 or math.nan, samples=ms,
                 sample_width=1 + n + n_o + n_ang, poincare=mq, poincare_width=1 + n + n_o,
                 events=me, event_width=3 + n, outputs=outputs and lay.n_out > 0)
    cfg_a = _config(
        meth, t0=t0, t_end=t1, rtol=rtol_f, t_obs=t_obs, fixed=fixed, evmode=evmode,
        has_events=bool(lay.event_names), dt_out=dt_out_f, every=every_i, outputs=outputs,
        poincare=_poincare(poincare, lay.state_names), h_max=h_max, h_min=h_min,
        runaway=runaway, event_tol=event_tol, min_event_gap=min_event_gap,
        max_rapid_events=max_rapid_events, max_steps=max_steps)
    funcs, cfg_a[0]["fused"], cfg_a[0]["jac_dt"] = _kernel_functions(mod, meth, outputs)
    if not fixed and step == 0.0:
        step = _initial_step(mod.rhs, t0, y0a, pa, t1, float(cfg_a[0]["h_max"]), rtol_f, atol_a,
                             meth.order)
    cfg_a[0]["dt"] = step
    if max_steps is None:
        cfg_a[0]["max_steps"] = step_budget(t1 - t0, step if fixed else None, cfg_a[0]["h_min"])

    ob = allocate(n, lay.n_out, lay.angle_index, outputs=outputs, max_samples=ms,
                  max_poincare=mq)
    E = np.empty((me, 3 + n))
    st = np.zeros(1, dtype=STATE)
    yo = np.full((2, n), np.nan)
    driver(evmode == EV_LOCATE)(*funcs, y0a, pa, meth.packed(), cfg_a, atol_a, term, ob,
                                E, st, yo)

    res = collect(
        st[0], ob, E, yo, state_names=lay.state_names, n_out=lay.n_out, outputs=outputs,
        angle_index=lay.angle_index, t_end=t1, method=method,
        limits={"max_samples": ms, "max_poincare": mq, "max_events": me,
                "max_steps": int(cfg_a[0]["max_steps"]), "runaway": float(cfg_a[0]["runaway"])},
        options={"dt": dt, "rtol": rtol_f, "atol": atol, "adaptive": not fixed,
                 "events": ("off", "detect", "locate")[evmode], "dt_out": dt_out,
                 "every": every_i or None, "t_transient": t_obs, "poincare": poincare},
    )
    if res.status == -1 and raise_on_failure:
        raise SimulationError(res.message, res)
    return res
