"""Ensembles in lockstep (pipsym.lanes, pipsym.sweep.lockstep): every lane is the scalar run."""

from __future__ import annotations

import inspect

import numba
import numpy as np
import pytest

from pipsym import lanes as LN
from pipsym import pip
from pipsym import sweep as S
from pipsym.kernels import load
from pipsym.sweep import lockstep
from pipsym.validation import ParameterError

KERNEL = load("pip_viv")
DRIVES = np.linspace(0.3, 9.0, 12)


@numba.njit
def _scalar_rk4(rhs, t0, y0, p, dt, n):
    """The classical RK4 of one trajectory, statement for statement the lane driver's."""
    y = y0.copy()
    m = y.size
    k1, k2, k3, k4, tmp = np.empty(m), np.empty(m), np.empty(m), np.empty(m), np.empty(m)
    for i in range(n):
        t = t0 + i * dt
        rhs(t, y, p, k1)
        tmp[:] = y + 0.5 * dt * k1
        rhs(t + 0.5 * dt, tmp, p, k2)
        tmp[:] = y + 0.5 * dt * k2
        rhs(t + 0.5 * dt, tmp, p, k3)
        tmp[:] = y + dt * k3
        rhs(t + dt, tmp, p, k4)
        for j in range(m):
            y[j] += dt / 6.0 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j])
    return y


def _fig8_inputs() -> tuple[np.ndarray, np.ndarray, float]:
    """Parameters and start states of the Fig. 8 case at 12 drive speeds; the default step."""
    groups = [pip.paper_groups("pip_viv", Ur=6.0, mu0=0.2, drive=d) for d in DRIVES]
    P = np.array([g.to_array() for g in groups], dtype=float)
    Y = np.array([pip.whirl_state("pip_viv", g) for g in groups], dtype=float)
    return P, Y, pip.default_dt(groups[0])


def test_lane_rhs_is_the_scalar_rhs_bit_for_bit():
    """Free flight, slip and stick states (random, and the whirl states in contact), a full and
    a padded block: every lane of the lane kernel equals the generated scalar rhs exactly."""
    lanes = 16
    P, Y, _ = _fig8_inputs()
    rng = np.random.default_rng(1)
    Y = np.vstack([Y, Y + rng.normal(0.0, 0.02, Y.shape)])[: 2 * lanes]
    P = np.vstack([P, P])[: Y.shape[0]]
    rhs = LN.lane_module(KERNEL, lanes).rhs_lanes
    for g in range(0, Y.shape[0], lanes):
        out = np.empty(KERNEL.n_states * lanes)
        rhs(0.7, LN.lane_block(Y[g:g + lanes], lanes), LN.lane_block(P[g:g + lanes], lanes), out)
        ref = np.array([KERNEL.eval_rhs(0.7, y, p) for y, p in zip(Y[g:g + lanes],
                                                                    P[g:g + lanes],
                                                                    strict=True)])
        got = out.reshape(KERNEL.n_states, lanes).T[: ref.shape[0]]  # padded block
        assert np.array_equal(got, ref)


def test_lockstep_rk4_is_the_scalar_rk4_bit_for_bit():
    """12 drive speeds (one padded block of 16) over 3000 steps from the whirl states, through
    contact switches: each lane equals the scalar RK4 of the same statements exactly."""
    P, Y, dt = _fig8_inputs()
    n = 3000
    got = LN.run_lanes(KERNEL, Y, P, 0.0, dt, n, lanes=16)
    ref = np.array([_scalar_rk4(KERNEL.rhs, 0.0, y, p, dt, n) for y, p in zip(Y, P,
                                                                               strict=True)])
    assert np.array_equal(got, ref)


def test_lanes_source_rewrites_only_constant_indices():
    src = inspect.getsource(KERNEL.rhs.py_func)
    text = LN.lanes_source(src, 8)
    assert "n_lanes = 8" in text and " and " not in text.split('"""')[-1]
    bad = "def rhs(t, y, p, out):\n    k = 0\n    out[k] = y[0]\n"
    with pytest.raises(ParameterError, match=r"out\[k\]"):
        LN.lanes_source(bad, 8)
    with pytest.raises(ParameterError, match="lanes = 5"):
        LN.lanes_source(src, 5)


def test_run_lanes_rejects_bad_input():
    P, Y, dt = _fig8_inputs()
    with pytest.raises(ParameterError, match=r"y0 must be \(k, 12\)"):
        LN.run_lanes(KERNEL, Y[:, :5], P, 0.0, dt, 10)
    with pytest.raises(ParameterError, match="dt = -0.1"):
        LN.run_lanes(KERNEL, Y, P, 0.0, -0.1, 10)


def _grid(drives) -> S.Sweep:
    return S.grid("pip_viv", {"drive": list(drives)}, fixed={"Ur": 6.0, "mu0": 0.2},
                  start="default",
                  run=S.RunConfig(transient=2.0, window=2.0, first_transient=4.0,
                                  n_omega=16, max_samples=256))


def test_sweep_lanes_match_the_scalar_sweep(monkeypatch):
    """A grid sweep of 8 drive speeds with lanes=16 (one padded block): each point's stored
    numbers equal, bit for bit, the scalar path with the same hand-off (scalar RK4 of the
    transient, then ``run_point`` of the window from there), the lockstep ran (once, 8 points)
    and its steps are counted; against the default executor (no hand-off: the fixed grid is not
    restarted) the statuses and step counts agree (the trajectories separate from rounding
    differences at the hand-off, as after any rounding perturbation of this nonsmooth
    system)."""
    calls = []
    real = lockstep.run_lanes
    monkeypatch.setattr(lockstep, "run_lanes",
                        lambda *a, **k: calls.append(len(a[1])) or real(*a, **k))
    sweep = _grid(np.linspace(0.5, 8.0, 8))
    got = S.run_sweep(sweep, progress=False, n_workers=1, lanes=16)
    assert calls == [8]
    plan = S.SweepPlan(sweep)
    for line in plan.lines:
        index, spec = plan.spec(line, 0)
        task = S.start_task(None, spec)
        n = lockstep._handoff_steps(task["t0"], task["t_obs"], task["dt"])
        y_h = _scalar_rk4(KERNEL.rhs, task["t0"], task["y0"], task["p"], task["dt"], n)
        ref = S.run_point(dict(task, y0=y_h, t0=task["t0"] + n * task["dt"]))
        for var in ("y_stats", "out_stats", "y_final", "poincare", "spectrum"):
            assert np.array_equal(got[var].values[index], ref[var], equal_nan=True), var
        assert got["clock"].values[index][2] == ref["clock"][2] + n
    default = S.run_sweep(sweep, progress=False, n_workers=1)
    assert np.array_equal(got["status"].values, default["status"].values)
    assert np.allclose(got["clock"].sel(clock_field="n_steps").values,
                       default["clock"].sel(clock_field="n_steps").values, atol=1)


def test_sweep_lanes_errors():
    sweep = _grid([1.0, 2.0])
    with pytest.raises(ParameterError, match="lanes = 3"):
        S.run_sweep(sweep, progress=False, n_workers=1, lanes=3)
    with pytest.raises(ParameterError, match="local executors only"):
        S.run_sweep(sweep, progress=False, scheduler="tcp://127.0.0.1:1", lanes=16)


def test_batch_reruns_a_blown_up_lane_on_the_scalar_path(monkeypatch):
    """A lane that ends its transient non-finite or beyond the runaway bound is rerun whole on
    the scalar path: its result is exactly the default executor's; the others are handed off."""
    real = lockstep.run_lanes

    def blow_up(*args, **kwargs):
        y = real(*args, **kwargs)
        y[0, 0], y[1, 3] = np.nan, 1e13
        return y

    monkeypatch.setattr(lockstep, "run_lanes", blow_up)
    plan = S.SweepPlan(_grid(np.linspace(0.5, 8.0, 8)))
    tasks = [S.start_task(None, plan.spec(line, 0)[1]) for line in plan.lines]
    got = lockstep.run_batch((tasks, 16))
    for k in (0, 1):
        ref = S.run_point(tasks[k])
        assert np.array_equal(got[k]["y_stats"], ref["y_stats"])
        assert got[k]["clock"][2] == ref["clock"][2]
    task = tasks[2]
    n = lockstep._handoff_steps(task["t0"], task["t_obs"], task["dt"])
    y_h = _scalar_rk4(KERNEL.rhs, task["t0"], task["y0"], task["p"], task["dt"], n)
    ref = S.run_point(dict(task, y0=y_h, t0=task["t0"] + n * task["dt"]))
    assert np.array_equal(got[2]["y_stats"], ref["y_stats"])
