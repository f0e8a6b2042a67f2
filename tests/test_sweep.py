"""Tests of pipsym.sweep: definitions and validation, carrying the state, the store (resume after
SIGKILL, bitwise), executors (local processes, Dask LocalCluster), progress bar, spectra."""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from pipsym import pip
from pipsym import sweep as S
from pipsym.integrate import integrate
from pipsym.kernels import load
from pipsym.params import ParameterError, paper_groups
from pipsym.pip import default_dt

QUICK = S.RunConfig(transient=3, window=3, first_transient=3, max_poincare=16, n_omega=101,
                    omega_max=20.0)


def small_sweep(**kw) -> S.Sweep:
    args = dict(fixed={"Ur": 6.0, "mu0": 0.2}, run=QUICK, name="small")
    args.update(kw)
    return S.continuation("pip_viv", "drive", [0.5, 1.5, 3.0, 4.0], **args)


def assert_same(a, b) -> None:
    """Every variable but the wall time (and the checksum, which covers it) bitwise equal
    (NaN == NaN)."""
    assert set(a.data_vars) == set(b.data_vars)
    for v in a.data_vars:
        if v in ("elapsed", "checksum"):
            continue
        x, y = np.asarray(a[v].values), np.asarray(b[v].values)
        assert x.shape == y.shape, v
        if x.dtype.kind in "OUS" or y.dtype.kind in "OUS":  # the messages
            assert np.array_equal(x.astype(str), y.astype(str)), f"{v} differs"
            continue
        assert np.array_equal(x, y, equal_nan=True), f"{v} differs"


@pytest.fixture(scope="module")
def reference():
    """The uninterrupted in-process run of ``small_sweep``."""
    return S.run_sweep(small_sweep(), n_workers=1, progress=False)


# ---------------------------------------------------------------------------------------------
# definitions and bad input
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(variant="pip_nope"), "variant"),
        (dict(axes=[("spin", [1, 2])]), "spin"),
        (dict(along="Ur"), "along"),
        (dict(axes=[("drive", [2.0, 1.0])]), "strictly increasing"),
        (dict(axes=[("drive", [1.0, 1.0])]), "repeated"),
        (dict(axes=[("drive", [1.0, np.nan])]), "non-finite"),
        (dict(directions=("sideways",)), "directions"),
        (dict(seeds=(-1,)), "seed"),
        (dict(start="somewhere"), "start"),
        (dict(start="state", y0=(0.0, 1.0)), "y0 has 2 entries"),
        (dict(fixed={"Ur": 6.0, "drive": 1.0}), "both swept and fixed"),
        (dict(fixed={"mu0": -0.1}), "mu0 = -0.1 is out of range"),
        (dict(fixed={"Ur": 0.0}), "Ur = 0 is out of range"),
        (dict(fixed={"gap_ratio": 1.0}), "R_id"),
    ],
)
def test_bad_sweeps_name_the_parameter(kwargs, match):
    args = dict(variant="pip_viv", axes=[("drive", [0.5, 1.0])], along="drive",
                fixed={"Ur": 6.0})
    args.update(kwargs)
    with pytest.raises(ParameterError, match=match):
        S.SweepPlan(S.Sweep(**args))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(window=0.0), "window = 0 is out of range"),
        (dict(transient=-1.0), "transient"),
        (dict(transient=math.inf), "must be finite"),
        (dict(method="euler"), "method"),
        (dict(poincare="sometimes"), "poincare"),
        (dict(section_direction=2), "section_direction"),
        (dict(max_samples=3), "max_samples"),
        (dict(n_omega=1), "n_omega"),
        (dict(options={"dt": 1.0}), "set by the sweep"),
    ],
)
def test_bad_run_config(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        S.RunConfig(**kwargs)


def test_step_too_large_and_bad_section_state():
    with pytest.raises(ParameterError, match="dt = 0.5 is too large for the contact stiffness"):
        S.SweepPlan(small_sweep(run=S.RunConfig(dt=0.5)))
    with pytest.raises(ParameterError, match="section_state"):
        small_sweep(run=S.RunConfig(section_state="dz"))
    with pytest.raises(ParameterError, match="needs a drive"):
        S.continuation("riser_viv", "Ur", [4, 5], builder="single_riser",
                       run=S.RunConfig(poincare="period"))


def test_sweep_roundtrip_and_key():
    s = small_sweep(seeds=(0, 3), start="random")
    t = S.Sweep.from_dict(s.to_dict())
    assert t == s and t.key() == s.key()
    assert small_sweep(run=S.RunConfig(window=4)).key() != s.key()


def test_plan_dims_lines_and_order():
    s = S.continuation("pip_viv", "drive", [0.5, 1.0, 2.0], others={"mu0": [0.05, 0.2]},
                       fixed={"Ur": 6.0}, seeds=(0, 1), run=QUICK)
    plan = S.SweepPlan(s)
    assert plan.dims == ("direction", "seed", "mu0", "drive")
    assert plan.shape == (2, 2, 2, 3)
    assert len(plan.lines) == 2 * 2 * 2
    up = [li for li in plan.lines if li.lid[0] == 0][0]
    down = [li for li in plan.lines if li.lid[0] == 1][0]
    assert [p[-1] for p in up.points] == [0, 1, 2]
    assert [p[-1] for p in down.points] == [2, 1, 0]
    m = S.SweepPlan(S.multistart("pip_viv", {"drive": [1.0, 2.0]}, seeds=(4, 5),
                                 fixed={"Ur": 6.0}, run=QUICK))
    assert m.dims == ("seed", "drive") and len(m.lines) == 4


# ---------------------------------------------------------------------------------------------
# initial conditions and carrying the state
# ---------------------------------------------------------------------------------------------


def test_random_state_reproducible_and_inside_the_gap():
    g = paper_groups("pip_viv", Ur=6, mu0=0.2, drive=2.0)
    names = load("pip_viv").state_names
    a = pip.random_state("pip_viv", g, np.random.default_rng(7))
    b = pip.random_state("pip_viv", g, np.random.default_rng(7))
    c = pip.random_state("pip_viv", g, np.random.default_rng(8))
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    for y in (a, c):
        rel = math.hypot(y[names.index("x_d")] - y[names.index("x_r")],
                         y[names.index("y_d")] - y[names.index("y_r")])
        assert rel <= g.R_0
        assert y[names.index("dpsi")] == g.Omega_0
        assert math.isclose(math.hypot(y[names.index("q")], y[names.index("dq")]), 2.0)


def test_carry_state_keeps_deformation_orientation_and_physical_rates():
    names = load("pip_viv").state_names
    ip, idp = names.index("psi"), names.index("dpsi")
    rng = np.random.default_rng(1)
    for om_old, om_new, ratio in [(0.4, 0.5, 1.0), (1.7, 0.3, 1.0), (0.8, 0.8, 0.9)]:
        y = rng.normal(size=len(names))
        t = 123.456
        y[ip] = om_old * t + 0.3
        y0, t0 = pip.carry("pip_viv", y, t, om_old, om_new, ratio)
        assert 0.0 <= t0 < 2 * math.pi / om_new
        theta_old, theta_new = y[ip] - om_old * t, y0[ip] - om_new * t0
        assert math.isclose(theta_new, theta_old, abs_tol=1e-12)
        assert math.isclose(math.sin(y0[ip]), math.sin(y[ip]), abs_tol=1e-12)
        assert math.isclose(math.cos(y0[ip]), math.cos(y[ip]), abs_tol=1e-12)
        assert math.isclose(y0[idp] - om_new, (y[idp] - om_old) * ratio, abs_tol=1e-12)
        vel = [i for i in range(len(names) // 2, len(names)) if i != idp]
        assert np.allclose(y0[vel], y[vel] * ratio)
        assert np.array_equal(y0[: len(names) // 2][[0, 1, 3, 4, 5]], y[[0, 1, 3, 4, 5]])
    y0, t0 = pip.carry("pip_viv", y, 50.0, 0.8, 0.0)
    assert t0 == 0.0 and math.isclose(y0[ip], y[ip] - 0.8 * 50.0)
    y6 = rng.normal(size=6)
    r0, tr = pip.carry("riser_viv", y6, 10.0, 0.0, 0.0, 0.5)
    assert tr == 0.0 and np.allclose(r0[3:], 0.5 * y6[3:]) and np.array_equal(r0[:3], y6[:3])


def test_continuation_at_an_unchanged_drive_continues_the_same_trajectory():
    """Restarting from carry_state at the same drive is the uninterrupted run (the kernel is
    autonomous in theta and psi mod 2 pi): a forward whirl at Ur = 2.5."""
    k = load("pip_viv")
    g = paper_groups("pip_viv", Ur=2.5, mu0=0.01, drive=8.0)
    p, dt = g.to_array(), default_dt(g)
    y0 = pip.whirl_state("pip_viv", g, "forward")
    t1, t2 = 5000 * dt, 5000 * dt  # whole steps: the same step grid up to rounding
    a = integrate(k, y0, p, (0.0, t1), dt=dt, max_samples=0)
    yc, tc = pip.carry("pip_viv", a.y_final, a.t_final, g.Omega_0, g.Omega_0)
    b = integrate(k, yc, p, (tc, tc + t2), dt=dt, max_samples=0)
    c = integrate(k, y0, p, (0.0, t1 + t2), dt=dt, max_samples=0)
    ip = k.state_names.index("psi")
    theta_b = b.y_final[ip] - g.Omega_0 * b.t_final
    theta_c = c.y_final[ip] - g.Omega_0 * c.t_final
    assert abs(theta_b - theta_c) < 1e-9
    others = [i for i in range(k.n_states) if i != ip]
    assert np.allclose(b.y_final[others], c.y_final[others], atol=1e-9, rtol=0)


# ---------------------------------------------------------------------------------------------
# point reduction
# ---------------------------------------------------------------------------------------------


def test_bin_spectrum_keeps_peaks():
    t = np.arange(0, 400, 0.05)
    x = 0.7 * np.cos(1.3 * t) + 0.2 * np.cos(4.1 * t)
    from pipsym.analysis import dominant_frequencies, spectrum

    s = spectrum(t, x)
    grid = S.bin_spectrum(s.omega, s.amplitude, 10.0, 201)
    om = np.linspace(0, 10, 201)
    assert abs(om[np.argmax(grid)] - 1.3) <= 0.05
    assert 0.6 < grid.max() <= 0.71
    f = dominant_frequencies(s, 2)
    assert abs(f[0] - 1.3) < 0.02 and abs(f[1] - 4.1) < 0.02


def test_point_outputs_are_consistent(reference):
    ds = reference
    assert int(ds["done"].sum()) == ds["done"].size
    assert (ds["status"] == 0).all()
    x = ds.sel(direction="up", seed=0)
    # following whirl at low drive (C5), backward whirl at drive 4 (C6)
    assert abs(float(x["whirl_ratio"].sel(drive=0.5))) < 0.5
    assert abs(float(x["whirl_ratio"].sel(drive=4.0)) + 5.0) < 0.5
    assert float(x["contact_fraction"].sel(drive=4.0)) > 0.9
    assert np.all(x["cf_amplitude"].values > 0.5)
    # spectra and peaks in units of Omega_ld; the riser's CF peak sits near Omega_c
    f = float(x["peaks"].sel(var="y_r", rank=1, peak="omega").sel(drive=1.5))
    assert 1.5 < f < 2.3
    assert ds["spectrum"].dtype == np.float32
    # the clock: every point after the first starts in [0, 2 pi / Omega_0)
    om = x["Omega_0"].values
    t0 = x["clock"].sel(clock_field="t_start").values
    assert t0[0] == 0.0 and np.all((t0[1:] >= 0) & (t0[1:] < 2 * np.pi / om[1:]))


# ---------------------------------------------------------------------------------------------
# store: resume, kill, refuse
# ---------------------------------------------------------------------------------------------


def test_zarr_store_equals_memory_and_resumes(reference, tmp_path):
    store = tmp_path / "s.zarr"
    ds = S.run_sweep(small_sweep(), store, n_workers=1, progress=False)
    assert_same(ds.load(), reference)
    # opening directly with xarray works and is labelled
    import xarray as xr

    raw = xr.open_zarr(store)
    assert raw["cf_amplitude" if "cf_amplitude" in raw else "y_stats"].dims[:3] == (
        "direction", "seed", "drive")
    assert list(raw["direction"].values) == ["up", "down"]
    # the chunks written as files (sweep/chunks.py) read back through Zarr and xarray the same
    assert_same(S.open_sweep(store).load(), reference)
    assert raw["y_stats"].encoding["compressors"] == ()
    # a second run finds everything done and returns at once
    t = time.perf_counter()
    again = S.run_sweep(small_sweep(), store, progress=False)
    assert time.perf_counter() - t < 5.0
    assert_same(again.load(), reference)
    # another definition is refused; overwrite replaces
    with pytest.raises(ParameterError, match="different sweep definition"):
        S.run_sweep(small_sweep(run=S.RunConfig(transient=2, window=2)), store, progress=False)
    S.run_sweep(small_sweep(directions=("up",)), store, overwrite=True, n_workers=1,
                progress=False)


def test_resume_from_partial_store_is_bitwise(reference, tmp_path):
    """Points missing in the middle of a line are recomputed from the last done point."""
    store = tmp_path / "p.zarr"
    S.run_sweep(small_sweep(), store, n_workers=1, progress=False)
    import zarr

    g = zarr.open_group(str(store), mode="r+")
    done = g["done"]
    done[0, 0, 2] = 0  # up line: forget drive 3.0 (and so 4.0 is recomputed too)
    done[1, 0, 3] = 0  # down line: forget its first point
    ds = S.run_sweep(small_sweep(), store, n_workers=1, progress=False)
    assert_same(ds.load(), reference)


_KILL_SCRIPT = textwrap.dedent(
    """
    import sys
    sys.path.insert(0, {tests!r})
    from test_sweep import small_sweep
    from pipsym.sweep import run_sweep
    if __name__ == "__main__":
        run_sweep(small_sweep(), {store!r}, n_workers={workers}, progress=False)
    """
)


def _done_count(store: Path) -> int:
    import zarr

    try:
        return int(np.asarray(zarr.open_group(str(store), mode="r")["done"][...]).sum())
    except Exception:  # noqa: BLE001 - store not created yet
        return 0


@pytest.mark.parametrize("workers", [1, 2])
def test_sigkill_and_resume_equals_uninterrupted(reference, tmp_path, workers):
    """Start a sweep in a subprocess, SIGKILL it (and its workers) mid-way, resume: the result
    equals the uninterrupted run bitwise (deterministic RK4)."""
    store = tmp_path / "k.zarr"
    script = tmp_path / "run.py"
    script.write_text(_KILL_SCRIPT.format(tests=str(Path(__file__).parent), store=str(store),
                                          workers=workers))
    proc = subprocess.Popen([sys.executable, str(script)], start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    n_total = reference["done"].size
    deadline = time.monotonic() + 300  # a cold numba cache compiles the driver first
    try:
        while time.monotonic() < deadline and proc.poll() is None:
            if _done_count(store) >= 2:
                break
            time.sleep(0.01)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    partial = _done_count(store)
    assert proc.returncode == -signal.SIGKILL, proc.stderr.read().decode()[-2000:]
    assert 1 <= partial < n_total, partial
    # the points on disk are already the final ones
    import xarray as xr

    part = xr.open_zarr(store).load()
    mask = part["done"].values.astype(bool)
    for v in ("y_final", "y_stats", "mean_whirl", "spectrum"):
        assert np.array_equal(part[v].values[mask], reference[v].values[mask], equal_nan=True)
    ds = S.run_sweep(small_sweep(), store, n_workers=1, progress=False)
    assert_same(ds.load(), reference)


def test_a_script_without_the_main_guard_gets_a_clear_error(tmp_path):
    """Local processes start with spawn and import the script again: without the
    ``__main__`` guard the workers die at start-up, and the sweep says what to do instead of
    a BrokenProcessPool traceback."""
    script = tmp_path / "unguarded.py"
    script.write_text(_KILL_SCRIPT.format(tests=str(Path(__file__).parent),
                                          store=str(tmp_path / "u.zarr"), workers=2)
                      .replace('if __name__ == "__main__":\n    ', ""))
    proc = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode != 0
    last = proc.stderr.strip().splitlines()[-1]
    assert last.startswith("pipsym.sweep.run.WorkerPoolError"), proc.stderr[-2000:]
    assert '__name__ == "__main__"' in last and "n_workers=1" in last


# ---------------------------------------------------------------------------------------------
# executors and progress
# ---------------------------------------------------------------------------------------------


def test_local_processes_equal_serial(reference):
    ds = S.run_sweep(small_sweep(), n_workers=2, progress=False)
    assert_same(ds, reference)


def test_dask_localcluster_equals_serial(reference):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            ds = S.run_sweep(small_sweep(), client=client, progress=False)
            assert_same(ds, reference)
            ds2 = S.run_sweep(small_sweep(), scheduler=cluster.scheduler_address,
                              progress=False)
            assert_same(ds2, reference)


def test_progress_bar_on_stderr(capsys):
    s = S.continuation("riser_viv", "Ur", [4.0, 5.0, 6.0], builder="single_riser",
                       start="default", directions=("up",),
                       run=S.RunConfig(transient=2, window=2, dt=0.05, max_poincare=0),
                       name="bar-test")
    S.run_sweep(s, n_workers=1, progress=True)
    err = capsys.readouterr().err
    assert "bar-test" in err and "3/3" in err
    S.run_sweep(s, n_workers=1, progress=False)
    assert capsys.readouterr().err == ""


def test_multistart_seeds_and_grid():
    s = S.multistart("pip_viv", {"drive": [1.0, 3.0]}, seeds=(0, 1), fixed={"Ur": 6.0},
                     run=QUICK)
    a = S.run_sweep(s, n_workers=1, progress=False)
    b = S.run_sweep(s, n_workers=1, progress=False)
    assert_same(a, b)
    y = a["clock"].sel(clock_field="t_start").values
    assert np.all(y == 0.0)  # every point starts afresh
    assert not np.array_equal(a["y_final"].sel(seed=0).values, a["y_final"].sel(seed=1).values)


def test_dask_resume_from_partial_store(reference, tmp_path):
    """The chained Dask path continues a line from a point stored by another run."""
    distributed = pytest.importorskip("distributed")
    import zarr

    store = tmp_path / "d.zarr"
    S.run_sweep(small_sweep(), store, n_workers=1, progress=False)
    g = zarr.open_group(str(store), mode="r+")
    g["done"][0, 0, 1] = 0
    g["done"][1, 0, 3] = 0
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            ds = S.run_sweep(small_sweep(), store, client=client, progress=False)
    assert_same(ds.load(), reference)


# ---------------------------------------------------------------------------------------------
# figures and report plumbing (no long runs)
# ---------------------------------------------------------------------------------------------


def test_plot_functions_return_figures(reference, tmp_path):
    from matplotlib.figure import Figure

    from pipsym.pip.paper import sweep_plots as F
    from pipsym.pip.paper.sweeps import lockin_range

    fig = F.plot_drive_sweep(reference, "test")
    assert isinstance(fig, Figure) and len(fig.axes) == 4
    fig = F.plot_waterfall(reference, omega_max=20.0)
    assert isinstance(fig, Figure)
    fig.savefig(tmp_path / "w.png")
    dry = S.run_sweep(S.continuation("pip_dry", "drive", [1.0, 2.0], fixed={"Ur": 0.0,
                                                                           "mu0": 0.02},
                                     run=S.RunConfig(transient=2, window=2, first_transient=2,
                                                     poincare="period", spectra=(),
                                                     max_poincare=8)),
                      n_workers=1, progress=False)
    assert isinstance(F.plot_fig5(dry), Figure)
    riser = S.run_sweep(S.continuation("riser_viv", "Ur", [4.0, 6.0, 8.0],
                                       builder="single_riser", start="default",
                                       run=S.RunConfig(transient=2, window=2, dt=0.05,
                                                       max_poincare=0)),
                        n_workers=1, progress=False)
    assert isinstance(F.plot_ur_sweep(riser, riser, ref_label="a", sys_label="b", title="t"),
                      Figure)
    assert isinstance(F.plot_wake({"x": riser}, {"x": "single riser: x"}), Figure)
    lo, hi, pk, amax = lockin_range(np.array([1, 2, 3, 4, 5.0]),
                                      np.array([0.1, 1.0, 2.0, 0.3, 0.6]))
    assert (lo, hi, pk, amax) == (2.0, 3.0, 3.0, 2.0)


def test_unknown_figure_is_a_clear_error(tmp_path):
    from pipsym.pip.paper import figures as F

    with pytest.raises(ParameterError, match="fig99"):
        F.figure("fig99", tmp_path)
    with pytest.raises(ParameterError, match="fig99"):
        F.run_figure_sweeps("fig99", tmp_path)
    # every figure is one registry entry: sweeps (quick and full, defined without running them)
    # or a single-run case, a plot and claims
    kinds = {"sweeps": 0, "case": 0}
    for name, entry in F.FIGURES.items():
        assert entry.name == name and callable(entry.plot) and callable(entry.claims)
        assert (entry.sweeps is None) != (entry.case is None)
        if entry.case is not None:
            kinds["case"] += 1
            continue
        kinds["sweeps"] += 1
        for quick in (True, False):
            for s in entry.sweeps(quick).values():
                assert isinstance(s, S.Sweep) and s.name.endswith("_quick") == quick
    assert kinds == {"sweeps": 9, "case": 7}


def test_report_tolerates_failing_cases(monkeypatch, tmp_path):
    from pipsym.pip.paper import reproduce as R

    def broken(name, *args, **kwargs):
        raise RuntimeError(f"no runs for {name}")

    monkeypatch.setattr(R, "make", broken)
    single, note = R._single_runs(tmp_path, True)
    assert single == {} and "fig9 failed" in note and "no runs for fig9" in note


def test_cli_sweep_runs_resumes_and_reports_bad_input(tmp_path, capsys):
    from pipsym.cli import main

    store = tmp_path / "c.zarr"
    argv = ["sweep", "--along", "drive", "--values", "1:3:3", "--fixed", "Ur=6",
            "--fixed", "mu0=0.2", "--transient", "2", "--window", "2", "--workers", "1",
            "--store", str(store), "--no-progress"]
    assert main(argv) == 0
    assert "6/6 points done" in capsys.readouterr().out
    assert main(argv) == 0  # resume: nothing left to do
    assert main(["sweep", "--along", "drive", "--values", "1:3:3", "--fixed", "Ur=0",
                 "--store", str(tmp_path / "x.zarr")]) == 2
    assert "Ur = 0 is out of range" in capsys.readouterr().err
    assert S.parse_values("0:1:step=0.25") == [0.0, 0.25, 0.5, 0.75, 1.0]
    assert S.parse_values("1,2.5") == [1.0, 2.5]
