"""Runtime subcommands of the ``pipsym`` command line: simulate, figure, sweep, reproduce."""

from __future__ import annotations

import argparse
from pathlib import Path

__all__ = ["register"]


def _print_output(name: str, paths: list, claims: dict) -> None:
    for p in paths:
        print(f"  wrote {p}")
    for claim, m in claims.items():
        print(f"  {claim}: {m.get('verdict')} "
              + ", ".join(f"{k}={v:.4g}" for k, v in m.items() if isinstance(v, float)))


def _cmd_simulate(args: argparse.Namespace) -> int:
    from .pip.paper.figures import FIGURES, get, make

    cases = [n for n, e in FIGURES.items() if e.case is not None]
    names = cases if args.case == "all" else [args.case]
    for name in names:
        if get(name).case is None:
            raise ValueError(f"--case {name!r} is a sweep figure: use `pipsym figure {name}`; "
                             f"single-run cases: {', '.join(cases)}, all")
    for name in names:
        out = make(name, args.out, quick=args.quick)
        print(f"{name}: {FIGURES[name].description}")
        _print_output(name, out.paths, out.claims)
    return 0


def _cmd_figure(args: argparse.Namespace) -> int:
    from .pip.paper.figures import make

    out = make(args.name, Path(args.out), quick=args.quick, scheduler=args.scheduler,
               progress=not args.no_progress)
    _print_output(args.name, out.paths, out.claims)
    return 0


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from .pip.paper.reproduce import reproduce

    report = reproduce(Path(args.out), quick=args.quick, scheduler=args.scheduler,
                       progress=not args.no_progress)
    print(f"wrote {report}")
    return 0


def _cmd_warmup(args: argparse.Namespace) -> int:
    import time

    import numpy as np

    from .integrate import warmup
    from .kernels import available_variants, load

    t0 = time.perf_counter()
    warmup()
    print(f"compiled the integrator drivers in {time.perf_counter() - t0:.1f} s")
    for name in available_variants():
        t1 = time.perf_counter()
        k = load(name)
        y, p = np.full(k.n_states, 0.01), np.full(len(k.param_names), 0.5)
        k.eval_rhs(0.0, y, p)
        k.eval_jac(0.0, y, p)
        k.eval_outputs(0.0, y, p)
        k.events(0.0, y, p, np.empty(max(1, len(k.event_names))))
        print(f"compiled {name} in {time.perf_counter() - t1:.1f} s")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the runtime subcommands to the ``pipsym`` parser."""
    w = sub.add_parser("warmup", help="compile the integrators and kernels into numba's cache "
                       "(once after installing; later processes start in about a second)")
    w.set_defaults(func=_cmd_warmup)
    s = sub.add_parser("simulate", help="run a paper case (fig7, fig9, fig10, fig11, fig13, "
                       "fig15, fig17, all) and write data (NetCDF) and PNG figures")
    s.add_argument("--case", default="fig9")
    s.add_argument("--out", default="out")
    s.add_argument("--quick", action="store_true", help="shorter runs")
    s.add_argument("--no-progress", action="store_true",
                   help="accepted for symmetry: single runs show no progress bars")
    s.set_defaults(func=_cmd_simulate)

    f = sub.add_parser("figure", help="make one of the paper's figures (fig5 ... fig17, wake)")
    f.add_argument("name")
    f.add_argument("--out", default="out")
    f.add_argument("--quick", action="store_true", help="coarse grids, shorter runs")
    f.add_argument("--scheduler", default=None, help="Dask scheduler address (tcp://...)")
    f.add_argument("--no-progress", action="store_true", help="no progress bars")
    f.set_defaults(func=_cmd_figure)

    r = sub.add_parser("reproduce", help="every figure 5-17 and a claims report (markdown)")
    r.add_argument("--out", default="out/reproduce")
    r.add_argument("--quick", action="store_true", help="coarse grids, shorter runs (CI)")
    r.add_argument("--scheduler", default=None, help="Dask scheduler address (tcp://...)")
    r.add_argument("--no-progress", action="store_true", help="no progress bars")
    r.set_defaults(func=_cmd_reproduce)
    from .dynamics.lyapunov import register_cli as register_lyapunov

    register_lyapunov(sub)
    from .dynamics.periodic import register_cli as register_continue

    register_continue(sub)
    try:
        from .sweep import register_cli
    except ImportError:
        return
    register_cli(sub)
