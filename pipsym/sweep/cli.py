"""``pipsym sweep``: continuation sweeps from the command line into a resumable Zarr store."""

from __future__ import annotations

import json
import sys
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from ..validation import ParameterError, check_real, parse_assignments
from .run import run_sweep
from .spec import RunConfig, Sweep, continuation

__all__ = ["failure_summary", "parse_values", "register_cli", "sweep_from_args"]


def _number(name: str, text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise ParameterError(f"{name} = {text!r} is not a real number") from None


def _integer(name: str, text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise ParameterError(f"{name}: {text!r} is not an integer") from None



def parse_values(text: str) -> list[float]:
    """Axis values from the command line: ``"a:b:n"`` (n values from a to b, inclusive),
    ``"a:b:step=s"`` or a comma list ``"1,2,3.5"``."""
    t = str(text).strip()
    try:
        if ":" in t:
            a, b, c = t.split(":")
            lo, hi = float(a), float(b)
            if c.startswith("step="):
                step = float(c[5:])
                if not step > 0:
                    raise ValueError
                return [float(v) for v in np.round(np.arange(lo, hi + 0.5 * step, step), 10)]
            n = int(c)
            if n < 1:
                raise ValueError
            return [float(v) for v in np.round(np.linspace(lo, hi, n), 10)]
        return [float(v) for v in t.split(",") if v.strip()]
    except ValueError:
        raise ParameterError(f"values {text!r}: use 'a:b:n', 'a:b:step=s' or a comma list") \
            from None




def sweep_from_args(args: Any) -> Sweep:
    """The :class:`Sweep` of ``pipsym sweep`` arguments (a ``--spec`` JSON file, or the
    options)."""
    if getattr(args, "spec", None):
        path = Path(args.spec)
        try:
            d = json.loads(path.read_text())
        except OSError as err:
            raise ParameterError(f"--spec {path}: cannot read it ({err.strerror})") from None
        except (json.JSONDecodeError, UnicodeDecodeError) as err:
            raise ParameterError(f"--spec {path}: not a JSON file ({err})") from None
        return Sweep.from_dict(d)
    if not args.along or not args.values:
        raise ParameterError("pipsym sweep needs --spec FILE, or --along NAME and --values")
    fixed = {k: check_real(k, _number(k, v)) for k, v in
             parse_assignments(args.fixed, "--fixed", number=False).items()}
    grid = parse_assignments(args.grid, "--grid", number=False)
    others = {k: parse_values(v) for k, v in grid.items()}
    run_kw: dict[str, Any] = {"transient": args.transient, "window": args.window,
                              "poincare": args.poincare}
    if args.dt is not None:
        run_kw["dt"] = args.dt
    seeds = tuple(_integer("--seeds", s) for s in str(args.seeds).split(","))
    return continuation(
        args.variant, args.along, parse_values(args.values), fixed=fixed, others=others,
        directions=tuple(d.strip() for d in args.directions.split(",")), seeds=seeds,
        start=args.start, builder=args.builder, run=RunConfig(**run_kw),
        name=args.name or f"{args.variant}-{args.along}")


def failure_summary(ds: Any, limit: int = 10) -> tuple[int, int, list[str]]:
    """(points done, points failed among them, up to ``limit`` lines ``where: status, message``)
    of a sweep dataset."""
    done = np.asarray(ds["done"].values).astype(bool)
    status = np.asarray(ds["status"].values)
    failed = done & (status < 0)
    lines = []
    messages = np.asarray(ds["message"].values) if "message" in ds else None
    dims = ds["done"].dims
    for idx in np.argwhere(failed)[:limit]:
        where = ", ".join(f"{d}={ds[d].values[i]}" for d, i in zip(dims, idx, strict=True))
        msg = str(messages[tuple(idx)]) if messages is not None else ""
        lines.append(f"{where}: status {int(status[tuple(idx)])}, {msg}")
    return int(done.sum()), int(failed.sum()), lines


def _cmd_sweep(args: Any) -> int:
    s = sweep_from_args(args)
    if args.print_spec:
        print(json.dumps(s.to_dict(), indent=2))
        return 0
    store = Path(args.store) if args.store else Path(f"{s.name}.zarr")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # the summary below lists the failures
        ds = run_sweep(s, store, n_workers=args.workers, scheduler=args.scheduler,
                       progress=not args.no_progress, overwrite=args.overwrite)
    n, n_failed, lines = failure_summary(ds)
    print(f"{store}: {n}/{ds['done'].size} points done, {n - n_failed} succeeded, {n_failed} "
          f"failed (open with pipsym.sweep.open_sweep({str(store)!r}) or xarray.open_zarr)")
    if n_failed:
        print(f"failed points ({n_failed}; status -1: the integrator stopped, -2: invalid "
              "parameters, -3: an error in the run):")
        for line in lines:
            print(f"  {line}")
        if n_failed > len(lines):
            print(f"  ... and {n_failed - len(lines)} more (variables status and message)")
    if n and n_failed == n:
        print(f"pipsym sweep: every point failed ({n_failed}/{n})", file=sys.stderr)
        return 1
    return 0


def register_cli(sub: Any) -> None:
    """Add ``pipsym sweep`` to the ``pipsym`` argument parser (called by pipsym.commands)."""
    p = sub.add_parser(
        "sweep", help="run or resume a continuation sweep into a Zarr store",
        description="Continuation sweep (up/down) of one axis, optionally over a grid of "
                    "others; re-running the same command resumes the store. Example: pipsym "
                    "sweep --along drive --values 0.05:10:200 --fixed Ur=6 --fixed mu0=0.2 "
                    "--store fig8.zarr")
    p.add_argument("--spec", help="a JSON file with a Sweep definition (Sweep.to_dict())")
    p.add_argument("--variant", default="pip_viv",
                   help="kernel: a shipped variant (default pip_viv) or a kernel module path")
    p.add_argument("--builder", default=None,
                   help="how parameters are built (PIP kernels: paper (default), single_riser; "
                        "any kernel: params)")
    p.add_argument("--along", help="the continuation axis (drive, Ur, mu0, A, ...)")
    p.add_argument("--values", help="its values: a:b:n, a:b:step=s or a comma list")
    p.add_argument("--grid", action="append", metavar="NAME=VALUES",
                   help="another axis (a 2-D grid), repeatable")
    p.add_argument("--fixed", action="append", metavar="NAME=VALUE",
                   help="a fixed input (a builder input such as Ur, mu0, drive, or a parameter "
                        "of the kernel), repeatable")
    p.add_argument("--directions", default="up,down")
    p.add_argument("--seeds", default="0", help="comma list of initial-condition seeds")
    p.add_argument("--start", default="random", choices=("random", "default"))
    p.add_argument("--transient", type=float, default=30.0,
                   help="time units of the family (PIP: riser periods)")
    p.add_argument("--window", type=float, default=30.0, help="same units")
    p.add_argument("--poincare", default="section", choices=("section", "period", "none"))
    p.add_argument("--dt", type=float, default=None, help="RK4 step in kernel time")
    p.add_argument("--name", default=None)
    p.add_argument("--store", default=None, help="the .zarr directory (default NAME.zarr)")
    p.add_argument("--workers", type=int, default=None, help="local processes (default: all)")
    p.add_argument("--scheduler", default=None, help="Dask scheduler address (tcp://...)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing store")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--print-spec", action="store_true", help="print the Sweep as JSON and exit")
    p.set_defaults(func=_cmd_sweep)
