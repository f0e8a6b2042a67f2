"""Periodic orbits and their branches from a kernel name: the Python API and ``pipsym continue``.

:func:`find_orbit` settles a start state by a forward run (so Newton starts near an attracting
orbit; the kernel family's default state when none is given) and shoots the periodic orbit;
:func:`continue_branch` then continues it in a named parameter. Both accept the parameters as the
kernel family builds them (``pipsym.plugins``): a vector, a mapping of the kernel's parameters,
or a builder's inputs with ``builder=`` (the PIP layer's ``"paper"`` builder takes Ur, mu0,
drive, ...).

A forced orbit is settled over ``transient`` drive periods and, for the drive's angle states,
moved back by whole turns so that the start time is 0 again (the vector field is invariant
under t -> t + T, psi -> psi + 2 pi). An autonomous orbit needs a period guess.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from pipsym.dynamics.branches import plot_branch
from pipsym.dynamics.continuation import Branch, continue_orbit
from pipsym.dynamics.shooting import PeriodicOrbit, drive_of, shoot
from pipsym.integrate import integrate
from pipsym.kernels import load
from pipsym.plugins import family_of
from pipsym.validation import parse_assignments

__all__ = ["continue_branch", "find_orbit", "register_cli"]


def _params(k: Any, params: Any, builder: str | None) -> np.ndarray:
    fam = family_of(k)
    if builder is None:
        return fam.build_params(k, params)
    return fam.build_params(k, params, builder=builder)


def find_orbit(kernel: Any, params: Any = None, *, builder: str | None = None,
               y0: Any = None, period: float | None = None, transient: float = 100.0,
               segments: int = 1, **shoot_kw: Any) -> PeriodicOrbit:
    """Settle a start state by a forward run, then shoot the periodic orbit.

    Parameters
    ----------
    kernel : str, path or module
    params : array_like or mapping, optional
        Parameters (module notes); None: the family's defaults.
    builder : str, optional
        The family's parameter builder for ``params`` (e.g. "paper" for the PIP).
    y0 : array_like, optional
        Start state (default: the family's default state).
    period : float, optional
        Period guess (autonomous orbits; forced ones take T = 2 pi / Omega from the drive).
    transient : float
        Length of the settling run in periods (0: shoot from ``y0`` directly).
    segments : int
        Shooting segments.
    **shoot_kw
        Passed to :func:`pipsym.dynamics.shooting.shoot` (tangent, rtol, atol, tol, ...).
    """
    k = load(kernel)
    p = _params(k, params, builder)
    y = family_of(k).default_state(k, p) if y0 is None else k.check_state(y0)
    drive = drive_of(k)
    if drive is None:
        if period is None:
            raise ValueError("an autonomous orbit needs a period guess: give period=...")
        T = float(period)
    else:
        T = 2 * math.pi / float(p[k.param_names.index(drive["frequency"])])
    if transient > 0:
        n = max(int(round(transient)), 1)
        r = integrate(k.module, y, p, (0.0, n * T), method="dopri5", rtol=1e-8, atol=1e-10,
                      max_samples=0, outputs=False, raise_on_failure=True)
        y = r.y_final.copy()
        if drive is not None:
            for a in drive.get("angle_states", []):
                y[k.state_names.index(a)] -= n * 2 * math.pi
    return shoot(k, y, p, period=period, segments=segments, **shoot_kw)


def continue_branch(kernel: Any, param: str, params: Any = None, *, builder: str | None = None,
                    y0: Any = None, period: float | None = None, transient: float = 100.0,
                    segments: int = 1, to: float | None = None, shoot_kw: dict | None = None,
                    **continue_kw: Any) -> Branch:
    """:func:`find_orbit`, then :func:`pipsym.dynamics.continuation.continue_orbit` in ``param``.

    ``to`` is the parameter value where the continuation stops (the direction follows from it);
    other keywords (ds, ds_max, max_points, bounds, ...) go to ``continue_orbit``.
    """
    orb = find_orbit(kernel, params, builder=builder, y0=y0, period=period,
                     transient=transient, segments=segments, **(shoot_kw or {}))
    if param not in orb.kernel.param_names:
        continue_orbit(orb, param)  # raises the error naming the known parameters
    start = float(orb.p[orb.kernel.param_names.index(param)])
    if to is not None:
        lo, hi = sorted((start, float(to)))
        continue_kw.setdefault("bounds", (lo, hi))
        continue_kw.setdefault("direction", 1 if float(to) >= start else -1)
    return continue_orbit(orb, param, **continue_kw)




def _cmd_continue(args: Any) -> int:
    params = parse_assignments(args.param, "--param") or None
    br = continue_branch(args.kernel, args.continue_in, params, builder=args.builder,
                         period=args.period, transient=args.transient, segments=args.segments,
                         to=args.to, ds=args.ds, ds_min=min(args.ds, 1e-5),
                         ds_max=max(args.ds_max, args.ds), max_points=args.max_points)
    print(f"{br.kernel.name}: {len(br.points)} orbits in {br.param} from "
          f"{br.values[0]:.6g} to {br.values[-1]:.6g} ({br.message}); "
          f"{int(np.sum(br.stable))} stable")
    for sp in br.special:
        print(f"  {sp.kind:8s} {br.param} = {sp.value:.8g}  {sp.detail}")
    ds = br.to_xarray()
    if args.out:
        br.to_zarr(args.out)
        print(f"wrote {args.out}")
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        ax = plot_branch(ds, args.y)
        ax.figure.savefig(args.plot, dpi=150, bbox_inches="tight")
        print(f"wrote {args.plot}")
    return 0


def register_cli(sub: Any) -> None:
    """Add ``pipsym continue`` to the ``pipsym`` parser's subcommands."""
    c = sub.add_parser("continue", help="continue a branch of periodic orbits in a parameter "
                       "(shooting, Floquet multipliers, folds, period doublings, grazing)")
    c.add_argument("kernel", help="a variant name (pip_dry ...) or a kernel module's path")
    c.add_argument("--in", dest="continue_in", required=True, metavar="PARAM",
                   help="the kernel parameter to continue in (e.g. Omega_0)")
    c.add_argument("--to", type=float, default=None, help="stop at this parameter value")
    c.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                   help="a parameter or builder input (repeatable)")
    c.add_argument("--builder", default=None, help="the family's parameter builder (PIP: paper)")
    c.add_argument("--period", type=float, default=None, help="period guess (autonomous)")
    c.add_argument("--transient", type=float, default=100.0,
                   help="settling run before shooting, in periods")
    c.add_argument("--segments", type=int, default=1)
    c.add_argument("--ds", type=float, default=0.02)
    c.add_argument("--ds-max", type=float, default=0.2)
    c.add_argument("--max-points", type=int, default=200)
    c.add_argument("--out", default=None, help="write the branch as a Zarr store")
    c.add_argument("--plot", default=None, help="write a PNG of the branch")
    c.add_argument("--y", default="period",
                   help="plotted quantity: a variable or <output|state>_max/_min")
    c.set_defaults(func=_cmd_continue)
