"""Ensembles in lockstep (the emitted lane kernels, pipsym.lanes, pipsym.sweep.lockstep): every
lane is the scalar run, bit for bit."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import numba
import numpy as np
import pytest
from pipsym.derive.build import check_files, derive_files
from pipsym.derive.emit_lanes import LANE_COUNTS, lanes_path, lanes_stale

from pipsym import lanes as LN
from pipsym import pip
from pipsym import sweep as S
from pipsym.kernels import load
from pipsym.sweep import lockstep
from pipsym.validation import ParameterError

KERNEL = load("pip_viv")
DRIVES = np.linspace(0.3, 9.0, 12)
ROOT = Path(__file__).resolve().parent.parent
JEFFCOTT = ROOT / "examples" / "jeffcott_rub.py"


@numba.njit
def _scalar_rk4(rhs, events, t0, y0, p, dt, n, n_events):
    """The classical RK4 of one trajectory, statement for statement the lane driver's; also the
    number of sign changes of each switching function along the steps."""
    y = y0.copy()
    m = y.size
    k1, k2, k3, k4, tmp = np.empty(m), np.empty(m), np.empty(m), np.empty(m), np.empty(m)
    g, g_old = np.empty(n_events), np.empty(n_events)
    switches = np.zeros(n_events, dtype=np.int64)
    events(t0, y, p, g_old)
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
        events(t + dt, y, p, g)
        for e in range(n_events):
            switches[e] += (g[e] > 0.0) != (g_old[e] > 0.0)
            g_old[e] = g[e]
    return y, switches


def _scalar(kernel, t0, y0, p, dt, n):
    """(final states, switch counts per event) of the scalar RK4 of each row."""
    runs = [_scalar_rk4(kernel.rhs, kernel.events, t0, y, q, dt, n, kernel.n_events)
            for y, q in zip(np.atleast_2d(y0), np.atleast_2d(p), strict=True)]
    return np.array([r[0] for r in runs]), np.array([r[1] for r in runs])


def _fig8_inputs() -> tuple[np.ndarray, np.ndarray, float]:
    """Parameters and start states of the Fig. 8 case at 12 drive speeds; the default step."""
    groups = [pip.paper_groups("pip_viv", Ur=6.0, mu0=0.2, drive=d) for d in DRIVES]
    P = np.array([g.to_array() for g in groups], dtype=float)
    Y = np.array([pip.whirl_state("pip_viv", g) for g in groups], dtype=float)
    return P, Y, pip.default_dt(groups[0])


def test_lane_rhs_is_the_scalar_rhs_bit_for_bit():
    """In and out of contact, sticking and slipping (the whirl states and random ones near
    them), a full and a padded block: every lane of the emitted rhs_16 equals the scalar rhs
    exactly."""
    lanes = 16
    P, Y, _ = _fig8_inputs()
    rng = np.random.default_rng(1)
    Y = np.vstack([Y, Y + rng.normal(0.0, 0.02, Y.shape)])[: 2 * lanes]
    Y[-4:, 8] += np.array([-1.0, 1.0, 0.0, 1e-4]) * 0.5  # spin rates: slip either way, stick
    P = np.vstack([P, P])[: Y.shape[0]]
    g = np.array([KERNEL.eval_events(0.7, y, q) for y, q in zip(Y, P, strict=True)])
    assert (g[:, 0] > 0).any() and (g[:, 0] < 0).any()  # in and out of contact
    assert (g[:, 1] > 0).any() and (g[:, 1] < 0).any()  # slipping and sticking
    rhs = LN.lane_module(KERNEL).rhs_16
    for b in range(0, Y.shape[0], lanes):
        out = np.empty(KERNEL.n_states * lanes)
        rhs(0.7, LN.lane_block(Y[b:b + lanes], lanes), LN.lane_block(P[b:b + lanes], lanes), out)
        ref = np.array([KERNEL.eval_rhs(0.7, y, q) for y, q in zip(Y[b:b + lanes],
                                                                    P[b:b + lanes],
                                                                    strict=True)])
        got = out.reshape(KERNEL.n_states, lanes).T[: ref.shape[0]]  # padded block
        assert np.array_equal(got, ref)


def test_lockstep_rk4_is_the_scalar_rk4_bit_for_bit():
    """12 drive speeds (one padded block of 16) over 3000 steps from the whirl states, through
    contact and stick-slip switches (counted on the scalar runs): each lane equals the scalar
    RK4 of the same statements exactly."""
    P, Y, dt = _fig8_inputs()
    n = 3000
    got = LN.run_lanes(KERNEL, Y, P, 0.0, dt, n, lanes=16)
    ref, switches = _scalar(KERNEL, 0.0, Y, P, dt, n)
    assert switches.sum(axis=0).min() > 0, switches  # both switching functions change sign
    assert np.array_equal(got, ref)


@pytest.fixture(scope="module")
def user_kernels(tmp_path_factory) -> Path:
    """``pipsym derive --model examples/jeffcott_rub.py --out DIR`` (rub and Coulomb friction)."""
    out = tmp_path_factory.mktemp("user")
    derive_files([JEFFCOTT], out, verbose=False)
    return out


def test_user_model_lane_kernel_is_emitted_fresh_and_exact(user_kernels):
    """derive --model writes the lane module next to the kernel, byte for byte the committed
    one (deterministic, checked fresh), with every switch a select inside the one lane loop; its
    32 lanes (rub in and out, stick and slip) equal the scalar RK4 bit for bit over 4000 steps."""
    kernel_path = user_kernels / "jeffcott_rub.py"
    committed = lanes_path(ROOT / "examples" / "generated" / "jeffcott_rub.py")
    assert lanes_path(kernel_path).read_bytes() == committed.read_bytes()
    assert check_files([JEFFCOTT], user_kernels, strays=True) == []
    text = lanes_path(kernel_path).read_text()
    rhs_16 = text[text.index("def rhs_16"):text.index("def rk4_16")]
    assert " and " not in rhs_16 and " & " in rhs_16 and rhs_16.count("for ") == 1
    kernel = load(kernel_path)
    rng = np.random.default_rng(4)
    k = 40
    p = np.tile(kernel.check_params(np.array(list(kernel.default_params.values()))), (k, 1))
    p[:, 0] = rng.uniform(0.3, 3.0, k)  # Omega
    p[:, 6] = rng.uniform(0.005, 0.05, k)  # v_st
    y0 = rng.normal(0.0, 0.8, (k, kernel.n_states))
    got = LN.run_lanes(kernel, y0, p, 0.0, 0.01, 4000, lanes=32)
    ref, switches = _scalar(kernel, 0.0, y0, p, 0.01, 4000)
    assert switches.sum(axis=0).min() > 0, switches
    assert np.array_equal(got, ref)


def test_stale_or_missing_lane_modules_are_named(user_kernels, tmp_path):
    """derive --check names a missing, hand-edited or outdated lane module; the runtime refuses
    a missing or outdated one with a message saying what to run."""
    kernel_path = user_kernels / "jeffcott_rub.py"
    fp = load(kernel_path).module.MODEL_HASH
    bare = tmp_path / "bare"
    bare.mkdir()
    shutil.copy(kernel_path, bare / kernel_path.name)
    assert "(missing)" in lanes_stale(bare / kernel_path.name, fp)
    with pytest.raises(LN.LanesUnavailable, match=r"no lane kernel.*pipsym derive"):
        LN.run_lanes(load(bare / kernel_path.name), np.zeros((1, 4)), np.ones((1, 7)), 0.0,
                     0.01, 1)
    edited = tmp_path / "edited"
    shutil.copytree(user_kernels, edited)
    lane_file = lanes_path(edited / kernel_path.name)
    lane_file.write_text(lane_file.read_text().replace("c0 = 2.0*zeta", "c0 = 2.1*zeta"))
    assert "(edited by hand)" in lanes_stale(edited / kernel_path.name, fp)
    other = tmp_path / "other"
    shutil.copytree(user_kernels, other)
    kernel_file = other / kernel_path.name
    kernel_file.write_text(kernel_file.read_text().replace("out[0] = dX", "out[0] = 1.0*dX"))
    assert "(made for another version of jeffcott_rub.py)" in lanes_stale(kernel_file, fp)
    regenerated = tmp_path / "regenerated"  # a kernel re-emitted since its lane module
    shutil.copytree(user_kernels, regenerated)
    kernel_file = regenerated / kernel_path.name
    kernel_file.write_text(re.sub(r"(?m)^(Body hash: +)[0-9a-f]{64}$", r"\g<1>" + "0" * 64,
                                  kernel_file.read_text()))
    assert "was made for another version" in LN.lanes_unavailable(load(kernel_file))


def test_lane_counts_and_bad_input():
    assert LN.LANE_COUNTS == LANE_COUNTS  # the runtime's counts are the emitted ones
    P, Y, dt = _fig8_inputs()
    with pytest.raises(ParameterError, match=r"y0 must be \(k, 12\)"):
        LN.run_lanes(KERNEL, Y[:, :5], P, 0.0, dt, 10)
    with pytest.raises(ParameterError, match="dt = -0.1"):
        LN.run_lanes(KERNEL, Y, P, 0.0, -0.1, 10)
    with pytest.raises(ParameterError, match=r"lanes = 8: must be one of \(16, 32\)"):
        LN.run_lanes(KERNEL, Y, P, 0.0, dt, 10, lanes=8)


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
        y_h = _scalar(KERNEL, task["t0"], task["y0"], task["p"], task["dt"], n)[0][0]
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
    y_h = _scalar(KERNEL, task["t0"], task["y0"], task["p"], task["dt"], n)[0][0]
    ref = S.run_point(dict(task, y0=y_h, t0=task["t0"] + n * task["dt"]))
    assert np.array_equal(got[2]["y_stats"], ref["y_stats"])


def test_sweep_without_lane_kernel_runs_on_the_scalar_path(user_kernels, tmp_path):
    """lanes=16 on a kernel that has no lane module: a warning says why and what to run, and the
    sweep is exactly the default executor's."""
    shutil.copy(user_kernels / "jeffcott_rub.py", tmp_path / "jeffcott_rub.py")
    sweep = S.grid(str(tmp_path / "jeffcott_rub.py"), {"Omega": [0.5, 1.0, 2.0]},
                   start="default", run=S.RunConfig(transient=20.0, window=20.0, n_omega=8,
                                                    max_samples=64))
    with pytest.warns(RuntimeWarning, match=r"no lane kernel.*scalar path"):
        got = S.run_sweep(sweep, progress=False, n_workers=1, lanes=16)
    default = S.run_sweep(sweep, progress=False, n_workers=1)
    for var in ("status", "y_stats", "y_final", "clock"):
        assert np.array_equal(got[var].values, default[var].values, equal_nan=True), var
