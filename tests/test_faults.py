"""Nothing lost at scale (issue 13): shared stores (lock, stale lock, damaged chunks, readers),
distributed faults (a Dask worker killed, the scheduler gone), numerical faults (blow-ups and
invalid points stored, the sweep goes on; the CLI's summary and exit codes), progress off a
terminal. The sweeps use the hand-written forced Duffing kernel (fixed-step RK4, deterministic),
so every recovered run is compared bitwise with an uninterrupted one."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import zarr

from pipsym import sweep as S
from pipsym.cli import main
from pipsym.sweep.lock import StoreError, StoreLock, StoreLockedError
from pipsym.sweep.progress import LineProgress
from pipsym.sweep.run import SchedulerLostError
from pipsym.validation import ParameterError

TOY = Path(__file__).parent / "toy_kernels"
DUFFING = str(TOY / "duffing_forced.py")
RUN = S.RunConfig(transient=40, window=20, first_transient=60, max_poincare=4, n_omega=32,
                  omega_max=3.0)


def duffing_sweep(values=(0.6, 0.8, 1.0, 1.2), **kw) -> S.Sweep:
    args = dict(run=RUN, start="default", fixed={"beta": 0.5}, name="duffing-faults")
    args.update(kw)
    return S.continuation(DUFFING, "Omega", list(values), **args)


def same(a, b) -> None:
    for v in a.data_vars:
        if v in ("elapsed", "checksum"):
            continue
        x, y = np.asarray(a[v].values), np.asarray(b[v].values)
        if x.dtype.kind in "OUS":
            assert np.array_equal(x.astype(str), y.astype(str)), v
        else:
            assert np.array_equal(x, y, equal_nan=True), f"{v} differs"


@pytest.fixture(scope="module")
def reference():
    return S.run_sweep(duffing_sweep(), n_workers=1, progress=False)


def _done(store: Path) -> int:
    try:
        return int(np.asarray(zarr.open_group(str(store), mode="r")["done"][...]).sum())
    except Exception:  # noqa: BLE001 - not created yet
        return 0


# ---------------------------------------------------------------------------------------------
# stores
# ---------------------------------------------------------------------------------------------

_HOLDER = ("import sys, time; from pathlib import Path; from pipsym.sweep.lock import StoreLock;"
           "lock = StoreLock(Path(sys.argv[1])); print('locked', flush=True); time.sleep(60)")


def test_second_writer_is_refused_naming_the_holder_then_takes_over(reference, tmp_path):
    store = tmp_path / "s.zarr"
    holder = subprocess.Popen([sys.executable, "-c", _HOLDER, str(store)],
                              stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        with pytest.raises(StoreLockedError) as err:
            S.run_sweep(duffing_sweep(), store, n_workers=1, progress=False)
        msg = str(err.value)
        assert f"pid {holder.pid}" in msg and socket.gethostname() in msg and "since" in msg
        assert str(store) + ".lock" in msg
    finally:
        holder.kill()
        holder.wait()
    # the holder died without releasing: its lock is stale and taken over
    ds = S.run_sweep(duffing_sweep(), store, n_workers=1, progress=False)
    same(ds.load(), reference)
    assert not Path(str(store) + ".lock").exists()  # released at the end


def test_stale_lock_of_a_dead_pid_is_taken_over(tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    store = tmp_path / "d.zarr"
    lock = Path(str(store) + ".lock")
    lock.write_text(json.dumps({"host": socket.gethostname(), "pid": dead.pid,
                                "proc_start": "1", "started": "2026-01-01T00:00:00"}))
    taken = StoreLock(store)
    assert taken.took_over["pid"] == dead.pid and taken.holder()["pid"] == os.getpid()
    with pytest.raises(StoreLockedError, match=f"pid {os.getpid()}"):
        StoreLock(store)  # a live holder (this process) is not stale
    taken.release()
    assert not lock.exists()
    other = json.dumps({"host": "elsewhere.example", "pid": 1, "started": "x"})
    lock.write_text(other)  # another host's lock cannot be checked: never taken over
    with pytest.raises(StoreLockedError, match="host 'elsewhere.example'"):
        StoreLock(store)


def test_damaged_chunks_are_detected_on_resume_and_recomputed(reference, tmp_path):
    store = tmp_path / "c.zarr"
    S.run_sweep(duffing_sweep(), store, n_workers=1, progress=False)
    # a kill during a write: a truncated chunk (up line, Omega = 0.8)
    chunk = store / "y_stats" / "0.0.1.0.0"
    chunk.write_bytes(chunk.read_bytes()[:7])
    # silent corruption: a valid chunk with a wrong value (down line, Omega = 1.0)
    g = zarr.open_group(str(store), mode="r+")
    y = np.asarray(g["y_final"][1, 0, 2])
    g["y_final"][1, 0, 2] = y + 1e-9
    with pytest.warns(RuntimeWarning, match=r"2 point\(s\) damaged") as rec:
        ds = S.run_sweep(duffing_sweep(), store, n_workers=1, progress=False)
    text = str(rec[0].message)
    assert "direction=up, seed=0, Omega=0.8" in text and "direction=down, seed=0, Omega=1.0" in text
    same(ds.load(), reference)


def test_a_store_whose_chunks_cannot_be_written_as_files_is_refused(reference, tmp_path):
    """The writer writes chunks as files (sweep/chunks.py): an array that a Zarr tool has
    rewritten compressed would be corrupted by it, so it is refused, naming the variable."""
    store = tmp_path / "z.zarr"
    S.run_sweep(duffing_sweep(), store, n_workers=1, progress=False)
    meta = store / "y_final" / ".zarray"
    m = json.loads(meta.read_text())
    m["compressor"] = {"id": "zlib", "level": 1}
    meta.write_text(json.dumps(m))
    zarr.consolidate_metadata(str(store), zarr_format=2)
    with pytest.raises(StoreError, match="y_final: compressor"):
        S.run_sweep(duffing_sweep(), store, n_workers=1, progress=False)


def test_readers_never_see_half_written_points(reference, tmp_path):
    store = tmp_path / "r.zarr"
    S.run_sweep(duffing_sweep(), store, n_workers=1, progress=False)
    g = zarr.open_group(str(store), mode="r+")
    g["done"][0, 0, 3] = 0  # its values are on disk, its done flag is not: half-written
    ds = S.open_sweep(store)
    assert np.all(np.isnan(ds["y_final"].values[0, 0, 3]))
    assert np.all(np.isnan(ds["y_stats"].values[0, 0, 3]))
    np.testing.assert_array_equal(ds["y_final"].values[0, 0, :3],
                                  reference["y_final"].values[0, 0, :3])


# ---------------------------------------------------------------------------------------------
# numerical faults stay local
# ---------------------------------------------------------------------------------------------


def test_blow_ups_are_stored_with_their_message_and_the_sweep_goes_on():
    """RK4 at h = 1.5 from x0 = 3: stable for the linear oscillator (beta = 0), unstable for the
    stiff cubic one (beta = 10: omega_eff = sqrt(1 + 3 beta x0^2) = 16.5, h omega >> 2.8), which
    blows up: status -1 with the integrator's message; the other point is unaffected."""
    run = S.RunConfig(transient=10, window=10, first_transient=10, max_poincare=0, spectra=(),
                      dt=1.5)
    grid = S.grid(DUFFING, {"beta": [0.0, 10.0]}, run=run, start="state", y0=(3.0, 0.0),
                  fixed={"F": 0.0})
    with pytest.warns(RuntimeWarning, match="1 sweep point"):
        ds = S.run_sweep(grid, n_workers=1, progress=False)
    st = ds["status"].sel(seed=0).values
    assert int(ds["done"].sum()) == 2 and st[0] == 0 and st[1] == -1
    msg = str(ds["message"].sel(seed=0).values[1])
    assert "blow-up" in msg and "t = " in msg
    alone = S.run_sweep(S.grid(DUFFING, {"beta": [0.0]}, run=run, start="state", y0=(3.0, 0.0),
                               fixed={"F": 0.0}), n_workers=1, progress=False)
    np.testing.assert_array_equal(alone["y_final"].values[0, 0], ds["y_final"].values[0, 0])


def test_invalid_points_are_stored_as_failed_and_the_rest_runs():
    s = S.grid(DUFFING, {"beta": [1.0, 20.0]}, run=S.RunConfig(transient=1, window=1,
                                                               max_poincare=0, spectra=()))
    with pytest.warns(RuntimeWarning, match="1 sweep point"):
        ds = S.run_sweep(s, n_workers=1, progress=False)
    st = ds["status"].sel(seed=0).values
    assert st[0] == 0 and st[1] == -2
    assert "beta = 20 is out of range: allowed 0 <= beta <= 10" in str(
        ds["message"].sel(seed=0).values[1])
    with pytest.raises(ParameterError, match="beta = 20"):  # every point invalid: refused
        S.run_sweep(S.grid(DUFFING, {"beta": [20.0, 30.0]}), progress=False)


def test_cli_summarizes_failed_points_and_exits_by_outcome(tmp_path, capsys):
    base = ["sweep", "--variant", DUFFING, "--transient", "1", "--window", "1", "--workers",
            "1", "--no-progress"]
    ok = base + ["--along", "Omega", "--values", "0.5,1.0", "--start", "default", "--store",
                 str(tmp_path / "a.zarr")]
    assert main(ok) == 0
    assert "4/4 points done, 4 succeeded, 0 failed" in capsys.readouterr().out
    part = base + ["--along", "beta", "--values", "1,20", "--start", "default", "--store",
                   str(tmp_path / "b.zarr")]
    assert main(part) == 0  # some points succeed
    out = capsys.readouterr().out
    assert "2 succeeded, 2 failed" in out and "status -2" in out and "beta = 20" in out
    bad = base + ["--along", "Omega", "--values", "0.5,1.0", "--start", "random", "--fixed",
                  "beta=10", "--dt", "3.5", "--store", str(tmp_path / "c.zarr")]
    assert main(bad) == 1  # RK4 far beyond its stability limit: every point blows up
    cap = capsys.readouterr()
    assert "0 succeeded, 4 failed" in cap.out and "status -1" in cap.out
    assert "every point failed (4/4)" in cap.err


# ---------------------------------------------------------------------------------------------
# progress off a terminal
# ---------------------------------------------------------------------------------------------


def test_progress_off_a_terminal_is_a_few_complete_lines(capsys, monkeypatch):
    monkeypatch.setenv("PIPSYM_PROGRESS_INTERVAL", "3600")
    S.run_sweep(duffing_sweep(name="quiet"), n_workers=1, progress=True)
    err = capsys.readouterr().err
    assert "\r" not in err
    lines = [li for li in err.splitlines() if li.startswith("quiet")]
    assert lines == [lines[-1]] and "8/8 points (100%), 0 failed" in lines[-1]
    # with a short interval: complete lines, at most one per update, the last one final
    import io

    buf = io.StringIO()
    p = LineProgress(10, 2, "x", buf, interval=0.0)
    for _ in range(8):
        p.update(1, failed=0)
    p.close()
    out = buf.getvalue().splitlines()
    assert 1 <= len(out) <= 9 and out[-1].startswith("x: 10/10 points (100%)")
    assert all(li.startswith("x: ") and "points" in li for li in out)
    for cmd in (["figure", "fig8"], ["reproduce"], ["simulate"], ["sweep"]):
        args = main.__globals__["build_parser"]().parse_args([*cmd, "--no-progress"])
        assert args.no_progress


# ---------------------------------------------------------------------------------------------
# distributed faults (loopback only)
# ---------------------------------------------------------------------------------------------


def _kill_when(store: Path, n: int, action, timeout: float = 600.0) -> threading.Thread:
    def watch() -> None:
        t0 = time.monotonic()
        while time.monotonic() - t0 < timeout and _done(store) < n:
            time.sleep(0.02)
        action()

    th = threading.Thread(target=watch, daemon=True)
    th.start()
    return th


def _free_port() -> int:
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def _cluster(port: int, workers: int = 2) -> list[subprocess.Popen]:
    """A scheduler and ``workers`` worker processes (with nannies) on loopback."""
    addr = f"tcp://127.0.0.1:{port}"
    kw = dict(stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    return [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host",
                              "127.0.0.1", "--port", str(port), "--no-dashboard"], **kw),
            subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", addr,
                              "--nthreads", "1", "--nworkers", str(workers), "--no-dashboard",
                              "--death-timeout", "60"], **kw)]


def _stop(procs: list[subprocess.Popen]) -> None:
    for p in procs:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
        p.wait()


# long enough points (about 0.15 s each) that the faults land mid-sweep
LONG = S.RunConfig(transient=3e4, window=1e4, first_transient=3e4, max_poincare=4, n_omega=32,
                   omega_max=3.0)


def test_dask_worker_killed_and_scheduler_gone_lose_nothing(tmp_path):
    """One loopback cluster (scheduler + 2 workers). (1) SIGKILL a worker mid-sweep: the sweep
    completes and equals the serial run. (2) SIGKILL the scheduler mid-sweep: a clear
    SchedulerLostError; the finished points are in the store; with a new scheduler the same
    call resumes and the result equals the serial run."""
    distributed = pytest.importorskip("distributed")
    import dask

    sweep = duffing_sweep(run=LONG, name="dask-faults")
    reference = S.run_sweep(sweep, n_workers=1, progress=False)
    port = _free_port()
    addr = f"tcp://127.0.0.1:{port}"
    procs = _cluster(port)
    try:
        with distributed.Client(addr, timeout=60) as c:
            c.wait_for_workers(2, timeout=60)
            pids = list(c.run(os.getpid).values())
        store = tmp_path / "w.zarr"
        at_kill = []
        th = _kill_when(store, 1, lambda: (at_kill.append(_done(store)),
                                           os.kill(pids[0], signal.SIGKILL)))
        ds = S.run_sweep(sweep, store, scheduler=addr, progress=False)
        th.join(5)
        assert at_kill and at_kill[0] < 8  # killed mid-sweep
        same(ds.load(), reference)
        # (2) the scheduler goes away
        store = tmp_path / "g.zarr"
        th = _kill_when(store, 2, lambda: (at_kill.append(_done(store)),
                                           os.killpg(procs[0].pid, signal.SIGKILL)))
        t0 = time.monotonic()
        with dask.config.set({"distributed.comm.timeouts.connect": "3s"}):
            with pytest.raises(SchedulerLostError, match="rerun the same command"):
                S.run_sweep(sweep, store, scheduler=addr, progress=False)
        assert time.monotonic() - t0 < 60
        th.join(5)
        kept = _done(store)
        assert 2 <= kept < 8 and at_kill[1] < 8
        _stop(procs)  # workers do not outlive their scheduler: start a new cluster
        procs = _cluster(port)
        ds = S.run_sweep(sweep, store, scheduler=addr, progress=False)
    finally:
        _stop(procs)
    assert _done(store) == 8
    same(ds.load(), reference)
