"""The raw result of one run (:class:`RawResult`), its failure exception, and their assembly
from the compiled driver's buffers and STATE record."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .config import (
    FAIL_MAX_STEPS,
    FAIL_NONFINITE,
    FAIL_RUNAWAY,
    FAIL_UNDERFLOW,
    STAT_INTEGRAL,
    STAT_LAST,
    STAT_MAX,
    STAT_MIN,
)
from .observers import ObserverBuffers

__all__ = ["RawResult", "SimulationError"]


class SimulationError(RuntimeError):
    """A run failed (non-finite or runaway state, step-size underflow, step limit).

    Attributes
    ----------
    result : RawResult
        Everything the run produced up to the failure (``status == -1``).
    """

    def __init__(self, message: str, result: RawResult) -> None:
        super().__init__(message)
        self.result = result


@dataclass
class RawResult:
    """Raw arrays of one run, for the result object to wrap.

    Rows are samples (time-major): ``y[k, i]`` is state i at ``t[k]``.

    Attributes
    ----------
    t, y, out, angle : ndarray
        Decimated samples: times (n_s,), states (n_s, n), outputs (n_s, n_out) and the unwrapped
        angle outputs (n_s, n_angles), columns as ``angle_index``.
    y_min, y_max, y_mean, out_min, out_max, out_mean : ndarray
        Running extrema over the observation points and time averages (trapezoidal) over the
        observation window [t_window[0], t_window[1]].
    angle_index : tuple of int
        The output indices of the unwrapped angles (the kernel's ANGLE_OUTPUTS).
    angle_start, angle_end, angle_rate : ndarray
        Unwrapped angle at the window start and end, and the mean rate
        (end - start) / (window length), e.g. the mean whirl speed.
    poincare_t, poincare_y, poincare_out : ndarray
        Poincare samples (stroboscopic or section crossings).
    event_t, event_index, event_direction, event_y : ndarray
        Recorded switches: time, component of EVENT_NAMES, direction (+1: the function became
        positive) and the state at the switch (the old-side state for a located event).
    t_final, y_final : float, ndarray
        Where the run ended (the last accepted state; on failure the last good state).
    t_window : tuple of float
        The observation window actually covered.
    n_steps, n_rejected, n_rhs, n_events, n_located, n_zeno, n_nudge_failed : int
        Accepted steps, rejected steps, right-hand-side evaluations, switches seen (recorded or
        not), switches located, suspensions of location (rapid events), failed nudges.
    n_samples_dropped, n_poincare_dropped, n_events_dropped : int
        What did not fit in the buffers (storing stops when a buffer is full; counting goes on).
    status : int
        0: reached t_end; 1: stopped at a terminal event; -1: failed (see ``message``).
    failure : str
        On failure: "non-finite", "runaway", "step-size underflow" or "max_steps"; else "".
    message : str
        Human-readable status, naming the time and state on failure and any buffer overflow.
    t_fail, y_fail : float, ndarray
        On failure: the time and the offending state (for a step-size underflow, the state
        where the step could not be taken).
    method : str
    options : dict
        The options of the run (for the record).
    """

    t: np.ndarray
    y: np.ndarray
    out: np.ndarray
    angle: np.ndarray
    y_min: np.ndarray
    y_max: np.ndarray
    y_mean: np.ndarray
    out_min: np.ndarray
    out_max: np.ndarray
    out_mean: np.ndarray
    angle_index: tuple[int, ...]
    angle_start: np.ndarray
    angle_end: np.ndarray
    angle_rate: np.ndarray
    poincare_t: np.ndarray
    poincare_y: np.ndarray
    poincare_out: np.ndarray
    event_t: np.ndarray
    event_index: np.ndarray
    event_direction: np.ndarray
    event_y: np.ndarray
    t_final: float
    y_final: np.ndarray
    t_window: tuple[float, float]
    n_steps: int
    n_rejected: int
    n_rhs: int
    n_events: int
    n_located: int
    n_zeno: int
    n_nudge_failed: int
    n_samples_dropped: int
    n_poincare_dropped: int
    n_events_dropped: int
    status: int
    message: str
    failure: str = ""
    t_fail: float = math.nan
    y_fail: np.ndarray = field(default_factory=lambda: np.empty(0))
    method: str = ""
    options: dict = field(default_factory=dict)

    @property
    def success(self) -> bool:
        """True unless the run failed (status >= 0)."""
        return self.status >= 0



_FAILURES = {FAIL_NONFINITE: "non-finite", FAIL_RUNAWAY: "runaway",
             FAIL_UNDERFLOW: "step-size underflow", FAIL_MAX_STEPS: "max_steps"}


def fmt_state(names: Sequence[str], y: np.ndarray) -> str:
    """``name=value, ...`` for messages."""
    return ", ".join(f"{nm}={v:.6g}" for nm, v in zip(names, y, strict=False))


def _status_message(st: Any, yo: np.ndarray, names: Sequence[str], t_end: float,
                    limits: dict) -> str:
    """The run's status, naming the time and state on failure, then any buffer overflow."""
    status, fail = int(st["status"]), int(st["fail"])
    t_fin, t_fail = float(st["t"]), float(st["t_fail"])
    y_out, y_fail = yo[0], yo[1]
    if status == 0:
        msg = f"reached t_end = {t_end:.10g}"
    elif status == 1:
        msg = f"stopped by a terminal event at t = {t_fin:.17g}"
    elif fail == FAIL_NONFINITE:
        msg = (f"blow-up: non-finite state at t = {t_fail:.17g} (step from t = {t_fin:.17g}); "
               f"state: {fmt_state(names, y_fail)}; last finite state: "
               f"{fmt_state(names, y_out)}")
    elif fail == FAIL_RUNAWAY:
        msg = (f"blow-up: |y| exceeded the runaway bound {limits['runaway']:.3g} at t = "
               f"{t_fail:.17g}; state: {fmt_state(names, y_fail)}")
    elif fail == FAIL_UNDERFLOW:
        msg = (f"step-size underflow at t = {t_fail:.17g}: the required step "
               f"{float(st['h_fail']):.3g} is below max(h_min, 16 eps |t|) (blow-up or a "
               f"singularity?); state: {fmt_state(names, y_fail)}")
    elif fail == FAIL_MAX_STEPS:
        msg = (f"reached max_steps = {limits['max_steps']} at t = {t_fail:.17g} (the step "
               "size collapsed? a singularity, or sliding on a switching surface; pass a "
               f"larger max_steps= if the run needs more steps); state: "
               f"{fmt_state(names, y_fail)}")
    else:  # pragma: no cover - the driver sets a code whenever it fails
        msg = f"failed (status {status}, code {fail}) at t = {t_fin:.17g}"
    notes = []
    for field_name, what, cap in (("n_samples_dropped", "sample", "max_samples"),
                                  ("n_poincare_dropped", "Poincare", "max_poincare"),
                                  ("n_events_dropped", "event", "max_events")):
        if st[field_name]:
            kind = "events" if what == "event" else "samples"
            notes.append(f"{what} buffer full: {int(st[field_name])} {kind} not stored "
                         f"({cap} = {limits[cap]})")
    if st["n_zeno"]:
        notes.append(f"event location suspended {int(st['n_zeno'])} times (rapid switching)")
    return msg + ("; " + "; ".join(notes) if notes else "")


def _window_statistics(st: Any, stats: np.ndarray, ang: np.ndarray, n: int, n_out: int,
                       n_angles: int, outputs: bool) -> dict:
    """Extrema, time averages and angle rates over the observation window."""
    started = bool(st["started"])
    span = float(st["t_prev"] - st["t_start"]) if started else 0.0
    nan = np.full
    r: dict = {"t_window": (float(st["t_start"]), float(st["t_prev"])) if started
               else (math.nan, math.nan)}

    def block(sl: slice, size: int) -> tuple:
        if not started:
            v = nan(size, np.nan)
            return v, v, v
        a = stats[:, sl]
        mean = a[STAT_INTEGRAL] / span if span > 0 else a[STAT_LAST].copy()
        return a[STAT_MIN].copy(), a[STAT_MAX].copy(), mean

    r["y_min"], r["y_max"], r["y_mean"] = block(slice(0, n), n)
    if started and outputs:
        r["out_min"], r["out_max"], r["out_mean"] = block(slice(n, n + n_out), n_out)
        r["angle_start"], r["angle_end"] = ang["start"].copy(), ang["unwrapped"].copy()
        r["angle_rate"] = ((r["angle_end"] - r["angle_start"]) / span if span > 0
                           else nan(len(ang), np.nan))
    else:
        r["out_min"] = r["out_max"] = r["out_mean"] = nan(n_out, np.nan)
        r["angle_start"] = r["angle_end"] = r["angle_rate"] = nan(n_angles, np.nan)
    return r


def collect(st: Any, ob: ObserverBuffers, E: np.ndarray, yo: np.ndarray, *,
            state_names: Sequence[str], n_out: int, outputs: bool, angle_index: tuple[int, ...],
            t_end: float, limits: dict, method: str, options: dict) -> RawResult:
    """The :class:`RawResult` of a finished driver call (``st`` is the STATE record, ``ob``
    the observers' buffers, ``E`` the event record)."""
    S, Q = ob.S, ob.Q
    n = len(state_names)
    n_o = n_out if outputs else 0
    ns, nq = int(st["n_samples"]), int(st["n_poincare"])
    ne = int(st["n_events"] - st["n_events_dropped"])
    status = int(st["status"])
    stats = _window_statistics(st, ob.stats, ob.ang, n, n_out, len(angle_index), outputs)
    return RawResult(
        t=S[:ns, 0], y=S[:ns, 1:1 + n], out=S[:ns, 1 + n:1 + n + n_o],
        angle=S[:ns, 1 + n + n_o:], angle_index=angle_index,
        poincare_t=Q[:nq, 0], poincare_y=Q[:nq, 1:1 + n], poincare_out=Q[:nq, 1 + n:],
        event_t=E[:ne, 0], event_index=E[:ne, 1].astype(np.int64),
        event_direction=E[:ne, 2].astype(np.int64), event_y=E[:ne, 3:],
        t_final=float(st["t"]), y_final=yo[0],
        n_steps=int(st["n_steps"]), n_rejected=int(st["n_rejected"]), n_rhs=int(st["n_rhs"]),
        n_events=int(st["n_events"]), n_located=int(st["n_located"]),
        n_zeno=int(st["n_zeno"]), n_nudge_failed=int(st["n_nudge_failed"]),
        n_samples_dropped=int(st["n_samples_dropped"]),
        n_poincare_dropped=int(st["n_poincare_dropped"]),
        n_events_dropped=int(st["n_events_dropped"]),
        status=status, message=_status_message(st, yo, state_names, t_end, limits),
        t_fail=float(st["t_fail"]) if status == -1 else math.nan,
        failure=_FAILURES.get(int(st["fail"]), "") if status == -1 else "",
        y_fail=yo[1] if status == -1 else np.empty(0),
        method=method, options=options, **stats,
    )
