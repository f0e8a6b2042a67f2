"""Parameter sweeps: continuation lines, multi-start and grid sweeps, executors, resumable store.

The paper's results are sweeps (Figs. 5, 6, 8, 12, 14, 16): the drive speed Omega_0 (as a
multiple of Omega_ld) swept up and down at a fixed reduced velocity, or Ur swept at a fixed
drive. This module runs such sweeps fast (all local cores, or a Dask cluster), writes every
finished point to an on-disk store at once and resumes a sweep that was interrupted.

Vocabulary
----------
*axis*
    A swept builder input (``drive``, ``Ur``, ``mu0``, ``gap_ratio``, ... or any dimensionless
    group such as ``A`` or ``eps``); its values are a coordinate of the result.
*line*
    A sequence of points run one after the other. In a **continuation** sweep (``along=`` an
    axis) each point starts from the final state of the previous point of its line (the paper's
    "sweeping up and down"); the lines are the combinations of direction ("up": increasing
    values, "down": decreasing), seed and the values of the other axes, and they run in
    parallel. In an **independent** (multi-start) sweep (``along=None``) every point is its own
    line and starts from its own initial condition.
*seed*
    Initial conditions are drawn from ``numpy.random.default_rng(SeedSequence([seed, ...line
    index]))``, so a sweep is reproducible point for point, whatever the execution order
    (``start="default"`` uses :func:`pipsym.result.default_state` instead).

Run length
----------
Times of :class:`RunConfig` are counted in **riser periods** 2 pi / w_lr (physical time; in
tau that is 2 pi St Ur for Ur > 0 and 2 pi / w_lr for the Ur = 0 convention w_s = 1), so the
same configuration means the same physical duration at every Ur. Each point integrates a
transient (not observed) and then an observation window; the first point of a line gets a
longer transient (``first_transient``).

Carrying the state from one point to the next
---------------------------------------------
The kernels are autonomous except for the drive: the torsion row contains the deformation
``theta = psi - Omega_0 tau`` and its rate ``psi' - Omega_0``, while ``psi`` itself (the
orientation of the eccentric mass) enters only through sin/cos. Restarting the next point with a
new Omega_0 at the old time would turn the drive change into a torsional deformation jump of
(Omega_new - Omega_old) t_final (several radians), and restarting at tau = 0 with the old psi
would do the same. :func:`carry_state` keeps the *physical* state continuous instead:

- positions, and every velocity in physical units (d/dt = w_s d/dtau: when Ur changes, w_s
  changes and the dimensionless velocities are multiplied by w_s_old / w_s_new);
- the torsional deformation theta and its physical rate (the drive speed changes
  quasi-statically, so the string's spin follows the drive: psi'_new = theta'_new + Omega_new);
- the orientation psi modulo 2 pi: with the drive angle phi = Omega_old t_final, the next point
  starts at tau_0 = (phi mod 2 pi) / Omega_new with psi_new = psi_old - 2 pi floor(phi / 2 pi),
  so that psi_new - Omega_new tau_0 = theta exactly and sin/cos psi are unchanged. tau_0 lies in
  [0, 2 pi / Omega_new), so the clock never grows along a line, and a stroboscopic Poincare
  section at t = k 2 pi / Omega_new always samples the same drive phase (0 mod 2 pi). Only at
  Omega_new = 0 (no drive) is this impossible; then tau_0 = 0 and psi_new = theta (the eccentric
  mass turns by phi mod 2 pi, a small kick).

The wake variable q and dq/dt are carried the same way (physical time derivative).

Per point (compiled observers of :func:`pipsym.integrate.integrate`)
--------------------------------------------------------------------
running extrema and time means of every state and output (``y_stats``, ``out_stats``: CF/IL
amplitudes, Gamma/R_0, contact fraction), the mean whirl speed chi' (``mean_whirl``), Poincare
samples (stroboscopic at the drive period, or a section such as dy_r = 0 upward), the maximum
riser radial displacement (``rr_max``), and, from a fixed number of decimated samples (so the
memory per point is O(1) in the run length), amplitude spectra of x_d, y_d, psi - Omega_0 tau,
x_r, y_r resampled on a fixed grid of omega / Omega_ld (``spectrum``: the maximum of the FFT
bins that fall in each grid cell, so peaks survive) and their strongest peaks (``peaks``).
Frequencies are in units of Omega_ld = w_ld / w_s (a physical normalization, the same at every
Ur; the paper's axes).

Store
-----
A Zarr directory store (format 2, so any Zarr reader opens it), one chunk per sweep point and
variable; :func:`open_sweep` (or ``xarray.open_zarr``) reads it. Each finished point is written
into its region as soon as it arrives, and the ``done`` mask last, every chunk atomically (Zarr
writes a temporary file and renames it), so a process killed at any moment loses only the
points in flight. Running the same sweep again skips the done points and continues each line
from its last done point's stored final state (``y_final``, ``clock``), which gives the same
numbers as an uninterrupted run (bitwise for fixed-step RK4). A store made by a different sweep
definition or model is refused unless ``overwrite=True``.

Executors
---------
Points are pickle-safe plain data (variant name, parameter and state arrays, options): workers
load the compiled kernel by name. ``run_sweep`` runs them in-process (``n_workers=1``), on local
processes (default: all cores, at most one per line), on a Dask cluster (``scheduler=
"tcp://..."`` or ``client=``), or on any ``concurrent.futures.Executor`` passed in. Locally the
parent submits the next point of a line when the previous one returns; on Dask every point is
submitted at once as a task that depends on the previous point of its line (:func:`run_chained`),
so the scheduler starts it on the worker that holds the previous result without a round trip to
the client. Either way the parent writes the results as they arrive: the store has a single writer
and the workers need no access to it. Both paths derive a point's start with the same function
(:func:`start_task`), so every executor gives the same numbers (bitwise for RK4).

Scripts that use local processes must guard their entry point with
``if __name__ == "__main__":`` (the workers are started with ``spawn``).
"""

from __future__ import annotations

import concurrent.futures as cf
import dataclasses
import hashlib
import json
import math
import multiprocessing
import os
import shutil
import sys
import time
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import analysis
from .integrate import METHODS, integrate
from .kernels import available_variants, load
from .params import (
    PARAM_NAMES,
    STATE_NAMES,
    ParameterError,
    base_variant,
    check_rk4_step,
    paper_groups,
    single_riser_groups,
    table1,
)
from .result import default_dt

__all__ = [
    "BUILDERS",
    "RunConfig",
    "Sweep",
    "SweepPlan",
    "add_derived",
    "carry_state",
    "continuation",
    "grid",
    "local_pool",
    "multistart",
    "omega_unit",
    "open_sweep",
    "parse_values",
    "random_state",
    "register_cli",
    "riser_period",
    "run_chained",
    "run_point",
    "run_sweep",
    "start_task",
    "sweep_from_args",
    "warmup",
    "whirl_state",
]

_T1 = table1()
W_LD = _T1.w_ld
W_LR = _T1.w_lr
_TWO_PI = 2.0 * math.pi
_STORE_FORMAT = 1  # bump when the store layout changes

BUILDERS: Mapping[str, tuple[str, ...]] = {
    "paper": ("Ur", "mu0", "drive", "gap_ratio", "eccentricity", "St", "R_ir"),
    "single_riser": ("Ur", "St"),
}
"""Builder name -> its keyword inputs (besides overrides of the variant's groups):
``"paper"`` is :func:`pipsym.params.paper_groups`, ``"single_riser"`` is
:func:`pipsym.params.single_riser_groups` (Fig. 14's riser tuned to Omega_c)."""

_BUILDER_DEFAULTS = {"Ur": 6.0, "St": 0.2}
_SPECTRUM_VARS = ("x_d", "y_d", "psi", "x_r", "y_r")


# ----------------------------------------------------------------------------------------------
# configuration
# ----------------------------------------------------------------------------------------------


def _err(msg: str) -> ParameterError:
    return ParameterError(msg)


def _finite(name: str, value: Any, *, low: float = -math.inf, low_inclusive: bool = True,
            high: float = math.inf) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise _err(f"{name} = {value!r} is not a real number") from None
    ok = math.isfinite(v) and (v >= low if low_inclusive else v > low) and v <= high
    if not ok:
        lo = "<=" if low_inclusive else "<"
        raise _err(f"{name} = {v:.10g} is out of range: allowed {low:g} {lo} {name} <= {high:g}"
                   + (" (must be finite)" if not math.isfinite(v) else ""))
    return v


def _int(name: str, value: Any, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < low:
        raise _err(f"{name} = {value!r} is out of range: allowed integers >= {low}")
    return int(value)


@dataclass(frozen=True)
class RunConfig:
    """How each sweep point is integrated and observed.

    Parameters
    ----------
    transient : float
        Unobserved transient of every point after the first of a line, in riser periods
        2 pi / w_lr (module docstring); >= 0.
    window : float
        Observation window, riser periods; > 0.
    first_transient : float, optional
        Transient of the first point of a line (default 2 * transient; at least 10 periods).
    method : {"rk4", "dopri5"}
        Integrator (fixed-step RK4 is the paper's; bitwise reproducible).
    dt : float, optional
        RK4 step in tau (default: :func:`pipsym.result.default_dt`, 30 % of the contact
        stability limit, per point). Checked against the stability limit.
    poincare : {"section", "period", "none"}
        Poincare samples at a section (``section_state`` crossing 0 in ``section_direction``),
        stroboscopic at the drive period 2 pi / Omega_0 (drive phase 0; falls back to the
        section when Omega_0 = 0), or none.
    section_state : str
        State of the section (default ``"dy_r"``: the riser's cross-flow velocity).
    section_direction : {1, -1, 0}
        Upward, downward or both crossings.
    max_poincare : int
        Poincare samples kept per point (the first ones of the window); >= 0.
    spectra : tuple of str, optional
        States whose spectra are stored (``psi`` means psi - Omega_0 tau). Default: those of
        x_d, y_d, psi, x_r, y_r the variant has. ``()`` stores none.
    samples_per_period : int
        Decimated samples per riser period (for spectra and ``rr_max``); 64 resolves up to 32
        w_lr = 64 w_ld, above the backward whirl 5 Omega_0 at Omega_0 = 10 Omega_ld.
    max_samples : int
        Sample buffer per point (the first ``max_samples`` of the window): keeps the memory
        per point O(1) in the run length.
    omega_max, n_omega : float, int
        The fixed spectrum grid: n_omega points on [0, omega_max] in units of Omega_ld.
    n_peaks : int
        Strongest spectral peaks kept per spectrum.
    restart_on_failure : bool
        After a failed point (blow-up), start the line's next point from a fresh initial
        condition instead of the failed state.
    options : dict
        Further keywords for :func:`pipsym.integrate.integrate` (``rtol``, ``atol``, ...).
    """

    transient: float = 30.0
    window: float = 30.0
    first_transient: float | None = None
    method: str = "rk4"
    dt: float | None = None
    poincare: str = "section"
    section_state: str = "dy_r"
    section_direction: int = 1
    max_poincare: int = 128
    spectra: tuple[str, ...] | None = None
    samples_per_period: int = 64
    max_samples: int = 4096
    omega_max: float = 60.0
    n_omega: int = 1201
    n_peaks: int = 3
    restart_on_failure: bool = True
    options: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        _finite("transient", self.transient, low=0.0)
        _finite("window", self.window, low=0.0, low_inclusive=False)
        if self.first_transient is not None:
            _finite("first_transient", self.first_transient, low=0.0)
        if self.method not in METHODS:
            raise _err(f"method = {self.method!r}: allowed {', '.join(METHODS)}")
        if self.dt is not None:
            _finite("dt", self.dt, low=0.0, low_inclusive=False)
        if self.poincare not in ("section", "period", "none"):
            raise _err(f"poincare = {self.poincare!r}: allowed 'section', 'period', 'none'")
        if self.section_direction not in (-1, 0, 1):
            raise _err(f"section_direction = {self.section_direction!r}: allowed 1, -1, 0")
        _int("max_poincare", self.max_poincare, 0)
        _int("samples_per_period", self.samples_per_period, 4)
        _int("max_samples", self.max_samples, 16)
        _finite("omega_max", self.omega_max, low=0.0, low_inclusive=False)
        _int("n_omega", self.n_omega, 2)
        _int("n_peaks", self.n_peaks, 1)
        if self.spectra is not None:
            object.__setattr__(self, "spectra", tuple(str(s) for s in self.spectra))
        object.__setattr__(self, "options", dict(self.options))
        bad = [k for k in self.options if k in _RESERVED_OPTIONS]
        if bad:
            raise _err(f"options {', '.join(bad)} are set by the sweep (use the RunConfig fields)")

    @property
    def first(self) -> float:
        """The first point's transient, riser periods."""
        if self.first_transient is not None:
            return float(self.first_transient)
        return max(2.0 * self.transient, 10.0)

    def to_dict(self) -> dict[str, Any]:
        """JSON-able form."""
        d = dataclasses.asdict(self)
        d["spectra"] = None if self.spectra is None else list(self.spectra)
        d["options"] = dict(self.options)
        return d


_RESERVED_OPTIONS = ("method", "dt", "t_transient", "dt_out", "every", "max_samples",
                     "poincare", "max_poincare", "outputs", "raise_on_failure")


def _as_axes(axes: Mapping[str, Iterable[float]] | Sequence[tuple[str, Iterable[float]]]
             ) -> tuple[tuple[str, tuple[float, ...]], ...]:
    items = axes.items() if isinstance(axes, Mapping) else axes
    out = []
    for name, values in items:
        vals = np.atleast_1d(np.asarray(values, dtype=float))
        if vals.ndim != 1 or vals.size == 0:
            raise _err(f"axis {name!r} needs a non-empty 1-D list of values")
        if not np.all(np.isfinite(vals)):
            raise _err(f"axis {name!r} has non-finite values")
        if np.unique(vals).size != vals.size:
            raise _err(f"axis {name!r} has repeated values")
        out.append((str(name), tuple(float(v) for v in vals)))
    return tuple(out)


@dataclass(frozen=True)
class Sweep:
    """The definition of a sweep (hashable, JSON-able; the store records it).

    Parameters
    ----------
    variant : str
        Kernel: ``"pip_viv"``, ``"pip_dry"``, ``"riser_viv"`` or an option variant
        (``"pip_viv_e9"``, ...).
    axes : mapping or sequence of (name, values)
        The swept inputs and their values, in dimension order. Names: the builder's inputs
        (:data:`BUILDERS`) or groups of the variant (``A``, ``eps``, ``Omega_0``, ...).
    along : str, optional
        The continuation axis (its values strictly increasing; "up" runs them in order,
        "down" in reverse). None: every point independent (multi-start).
    fixed : mapping
        Builder inputs / group overrides held fixed (e.g. ``{"Ur": 6, "mu0": 0.2}``).
    builder : {"paper", "single_riser"}
        How groups are built from the inputs.
    directions : tuple of {"up", "down"}
        Continuation directions (ignored when ``along`` is None).
    seeds : tuple of int
        Initial-condition seeds (a dimension of the result).
    start : {"random", "default", "state"}
        Initial condition of each line: seeded random (:func:`random_state`),
        :func:`pipsym.result.default_state` (then use a single seed), or ``y0``.
    y0 : sequence of float, optional
        The initial state of every line for ``start="state"``.
    run : RunConfig
    name : str
        Label (progress bar, store attributes).
    """

    variant: str
    axes: tuple[tuple[str, tuple[float, ...]], ...]
    along: str | None = None
    fixed: Mapping[str, float] = field(default_factory=dict)
    builder: str = "paper"
    directions: tuple[str, ...] = ("up", "down")
    seeds: tuple[int, ...] = (0,)
    start: str = "random"
    y0: tuple[float, ...] | None = None
    run: RunConfig = field(default_factory=RunConfig)
    name: str = "sweep"

    def __post_init__(self) -> None:
        known = available_variants()
        if self.variant not in known:
            raise _err(f"variant = {self.variant!r} is not known: allowed {', '.join(known)}")
        if self.builder not in BUILDERS:
            raise _err(f"builder = {self.builder!r}: allowed {', '.join(BUILDERS)}")
        base = base_variant(self.variant)
        if self.builder == "single_riser" and base != "riser_viv":
            raise _err(f"builder 'single_riser' builds 'riser_viv' groups, not {self.variant!r}")
        object.__setattr__(self, "axes", _as_axes(self.axes))
        object.__setattr__(self, "fixed", {str(k): float(_finite(k, v))
                                           for k, v in dict(self.fixed).items()})
        allowed = set(BUILDERS[self.builder]) | set(PARAM_NAMES[base])
        names = [a for a, _ in self.axes]
        for n in [*names, *self.fixed]:
            if n not in allowed:
                raise _err(f"{n!r} is not a sweep input of builder {self.builder!r} for "
                           f"{self.variant!r}: allowed {', '.join(sorted(allowed))}")
        if len(set(names)) != len(names):
            raise _err(f"repeated axis names: {names}")
        both = set(names) & set(self.fixed)
        if both:
            raise _err(f"{', '.join(sorted(both))} both swept and fixed")
        if not self.axes:
            raise _err("a sweep needs at least one axis")
        if self.along is not None:
            if self.along not in names:
                raise _err(f"along = {self.along!r} is not an axis: allowed {', '.join(names)}")
            vals = np.asarray(dict(self.axes)[self.along])
            if vals.size > 1 and not np.all(np.diff(vals) > 0):
                raise _err(f"the continuation axis {self.along!r} must be strictly increasing")
            dirs = tuple(str(d) for d in self.directions)
            bad = not dirs or any(d not in ("up", "down") for d in dirs)
            if bad or len(set(dirs)) != len(dirs):
                raise _err(f"directions = {self.directions!r}: allowed a non-empty subset of "
                           "('up', 'down')")
            object.__setattr__(self, "directions", dirs)
        else:
            object.__setattr__(self, "directions", ())
        seeds = tuple(self.seeds)
        if not seeds or len(set(seeds)) != len(seeds):
            raise _err(f"seeds = {self.seeds!r}: need distinct integers >= 0")
        object.__setattr__(self, "seeds", tuple(_int("seed", s, 0) for s in seeds))
        if self.start not in ("random", "default", "state"):
            raise _err(f"start = {self.start!r}: allowed 'random', 'default', 'state'")
        states = STATE_NAMES[base]
        if self.start == "state":
            if self.y0 is None:
                raise _err("start = 'state' needs y0 (the initial state)")
            y0 = tuple(_finite(f"y0[{i}]", v) for i, v in enumerate(self.y0))
            if len(y0) != len(states):
                raise _err(f"y0 has {len(y0)} entries; {self.variant!r} needs {len(states)} "
                           f"({', '.join(states)})")
            object.__setattr__(self, "y0", y0)
        elif self.y0 is not None:
            raise _err("y0 is used only with start = 'state'")
        if not isinstance(self.run, RunConfig):
            raise _err(f"run = {self.run!r} is not a RunConfig")
        if self.run.poincare != "none" and self.run.section_state not in states:
            raise _err(f"section_state = {self.run.section_state!r}: allowed {', '.join(states)}")
        if self.run.poincare == "period" and "psi" not in states:
            raise _err(f"poincare = 'period' needs a drive: {self.variant!r} has none")
        if self.run.spectra is not None:
            bad = [s for s in self.run.spectra if s not in states]
            if bad:
                raise _err(f"spectra {', '.join(bad)} are not states of {self.variant!r}: "
                           f"allowed {', '.join(states)}")

    # -- derived -------------------------------------------------------------------------------
    @property
    def axis_names(self) -> tuple[str, ...]:
        return tuple(a for a, _ in self.axes)

    def axis(self, name: str) -> np.ndarray:
        """The values of an axis."""
        return np.asarray(dict(self.axes)[name])

    @property
    def spectra(self) -> tuple[str, ...]:
        states = STATE_NAMES[base_variant(self.variant)]
        if self.run.spectra is not None:
            return self.run.spectra
        return tuple(s for s in _SPECTRUM_VARS if s in states)

    def inputs(self, values: Mapping[str, float]) -> dict[str, float]:
        """Builder inputs of one point: the fixed ones and the axis values."""
        d = dict(self.fixed)
        d.update({k: float(v) for k, v in values.items()})
        return d

    def groups(self, values: Mapping[str, float]):
        """The :class:`pipsym.params.Groups` of one point (raises ParameterError)."""
        kw = self.inputs(values)
        base = base_variant(self.variant)
        try:
            if self.builder == "single_riser":
                return single_riser_groups(**kw)
            return paper_groups(base, **kw)
        except ParameterError as err:
            where = ", ".join(f"{k} = {v:g}" for k, v in values.items())
            raise ParameterError(f"sweep point {where}: {err}") from None

    def to_dict(self) -> dict[str, Any]:
        """JSON-able form (recorded in the store; :meth:`from_dict` inverts it)."""
        return {
            "variant": self.variant, "axes": [[a, list(v)] for a, v in self.axes],
            "along": self.along, "fixed": dict(self.fixed), "builder": self.builder,
            "directions": list(self.directions), "seeds": list(self.seeds),
            "start": self.start, "y0": None if self.y0 is None else list(self.y0),
            "run": self.run.to_dict(), "name": self.name,
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Sweep:
        """Inverse of :meth:`to_dict` (e.g. from a JSON file)."""
        d = dict(d)
        run = RunConfig(**{k: (tuple(v) if k == "spectra" and v is not None else v)
                           for k, v in dict(d.pop("run", {})).items()})
        axes = [(a, v) for a, v in d.pop("axes")]
        conv = ("directions", "seeds", "y0")
        return cls(axes=axes, run=run, **{k: (tuple(v) if k in conv and v is not None else v)
                                          for k, v in d.items()})

    def key(self) -> str:
        """A hash of the definition (name excluded)."""
        d = self.to_dict()
        d.pop("name")
        return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()[:16]


def continuation(
    variant: str,
    along: str,
    values: Iterable[float],
    *,
    fixed: Mapping[str, float] | None = None,
    others: Mapping[str, Iterable[float]] | None = None,
    directions: Sequence[str] = ("up", "down"),
    seeds: Sequence[int] = (0,),
    start: str = "random",
    y0: Sequence[float] | None = None,
    builder: str = "paper",
    run: RunConfig | None = None,
    name: str = "continuation",
) -> Sweep:
    """A continuation sweep: lines along ``along``, up and/or down, one per seed and per
    combination of the ``others`` axes (a 2-D grid such as Ur x Omega_0 or mu0 x Omega_0).

    Examples
    --------
    >>> s = continuation("pip_viv", "drive", np.linspace(0.1, 10, 200),
    ...                  fixed={"Ur": 6, "mu0": 0.2})                       # Fig. 8
    >>> s = continuation("pip_viv", "drive", np.linspace(0.1, 10, 50),
    ...                  others={"mu0": [0.05, 0.1, 0.2]}, fixed={"Ur": 6})  # mu0 x Omega_0
    """
    axes = [*(dict(others or {}).items()), (along, list(values))]
    return Sweep(variant=variant, axes=axes, along=along, fixed=dict(fixed or {}),
                 builder=builder, directions=tuple(directions), seeds=tuple(seeds), start=start,
                 y0=None if y0 is None else tuple(y0), run=run or RunConfig(), name=name)


def grid(
    variant: str,
    axes: Mapping[str, Iterable[float]],
    *,
    along: str | None = None,
    fixed: Mapping[str, float] | None = None,
    **kwargs: Any,
) -> Sweep:
    """A grid sweep over several axes (``along``: continuation along one of them)."""
    return Sweep(variant=variant, axes=list(axes.items()), along=along, fixed=dict(fixed or {}),
                 **kwargs)


def multistart(
    variant: str,
    axes: Mapping[str, Iterable[float]],
    seeds: Sequence[int],
    *,
    fixed: Mapping[str, float] | None = None,
    **kwargs: Any,
) -> Sweep:
    """Independent points, each from its own seeded random initial condition."""
    return Sweep(variant=variant, axes=list(axes.items()), along=None, fixed=dict(fixed or {}),
                 seeds=tuple(seeds), start="random", **kwargs)


# ----------------------------------------------------------------------------------------------
# units, initial conditions, carrying the state
# ----------------------------------------------------------------------------------------------


def _w_s(inputs: Mapping[str, float]) -> float:
    Ur = float(inputs.get("Ur", _BUILDER_DEFAULTS["Ur"]))
    St = float(inputs.get("St", _BUILDER_DEFAULTS["St"]))
    return St * W_LR * Ur if Ur > 0 else 1.0


def riser_period(inputs: Mapping[str, float]) -> float:
    """One riser period 2 pi / w_lr (Table 1) in tau: 2 pi St Ur, or 2 pi / w_lr at Ur = 0."""
    return _TWO_PI * _w_s(inputs) / W_LR


def omega_unit(inputs: Mapping[str, float]) -> float:
    """Omega_ld = w_ld / w_s at these inputs: the frequency unit of the stored spectra."""
    return W_LD / _w_s(inputs)


def random_state(variant: str, groups, rng: np.random.Generator) -> np.ndarray:
    """A random initial condition (the paper's "random initial conditions", our choice).

    PIP variants: the drill-string centre uniform in the clearance disk |O_d - O_r| <= R_0,
    its velocity relative to the riser uniform in the disk of radius 2 Omega_0 R_0 (so either
    whirl direction can be seeded), psi uniform in [0, 2 pi), psi' = Omega_0; the riser
    uniform in [-0.05, 0.05]^2 (d_or units; 0.2 R_0 without flow) at rest; the wake
    variable on its limit cycle (amplitude 2, random phase). ``riser_viv``: riser as above,
    wake likewise.
    """
    base = base_variant(variant)
    names = STATE_NAMES[base]
    y = np.zeros(len(names))
    d = groups.as_dict()

    def disk(radius: float) -> tuple[float, float]:
        r = radius * math.sqrt(rng.uniform())
        a = rng.uniform(0.0, _TWO_PI)
        return r * math.cos(a), r * math.sin(a)

    a_r = 0.05 if base != "pip_dry" else 0.2 * d["R_0"]
    y[names.index("x_r")] = rng.uniform(-a_r, a_r)
    y[names.index("y_r")] = rng.uniform(-a_r, a_r)
    if "x_d" in names:
        R0, Om = d["R_0"], d["Omega_0"]
        dx, dy = disk(R0)
        y[names.index("x_d")] = y[names.index("x_r")] + dx
        y[names.index("y_d")] = y[names.index("y_r")] + dy
        vx, vy = disk(2.0 * max(Om, 1e-3) * R0)
        y[names.index("dx_d")] = vx
        y[names.index("dy_d")] = vy
        y[names.index("psi")] = rng.uniform(0.0, _TWO_PI)
        y[names.index("dpsi")] = Om
    if "q" in names:
        ph = rng.uniform(0.0, _TWO_PI)
        y[names.index("q")] = 2.0 * math.cos(ph)
        y[names.index("dq")] = -2.0 * math.sin(ph)
    return y


def whirl_state(variant: str, groups, kind: str = "backward") -> np.ndarray:
    """A state on a whirl orbit: the drill string touching the riser wall (Gamma = R_0, at
    chi = 0) and moving along it at the rolling-without-slip backward whirl speed
    chi' = -Omega_0 R_od / R_0 (E7), or at chi' = Omega_0 (``kind="forward"``); psi' =
    Omega_0, riser at rest, wake at amplitude 2. Use it with ``start="state"``."""
    base = base_variant(variant)
    names = STATE_NAMES[base]
    if "x_d" not in names:
        raise _err(f"whirl_state needs a PIP variant, not {variant!r}")
    if kind not in ("backward", "forward"):
        raise _err(f"kind = {kind!r}: allowed 'backward', 'forward'")
    d = groups.as_dict()
    y = np.zeros(len(names))
    om = d["Omega_0"]
    rate = -om * d["R_od"] / d["R_0"] if kind == "backward" else om
    y[names.index("x_d")] = d["R_0"]
    y[names.index("dy_d")] = rate * d["R_0"]
    y[names.index("dpsi")] = om
    if "q" in names:
        y[names.index("q")] = 2.0
    return y


def _initial_state(sweep: Sweep, groups, entropy: Sequence[int]) -> np.ndarray:
    if sweep.start == "state":
        return np.array(sweep.y0, dtype=float)
    if sweep.start == "default":
        from .result import default_state

        return default_state(sweep.variant, groups)
    rng = np.random.default_rng(np.random.SeedSequence([int(e) for e in entropy]))
    return random_state(sweep.variant, groups, rng)


def carry_state(
    variant: str,
    y: np.ndarray,
    t: float,
    omega0_old: float,
    omega0_new: float,
    ws_ratio: float = 1.0,
) -> tuple[np.ndarray, float]:
    """The start (y0, tau_0) of the next continuation point from the previous final state.

    Parameters
    ----------
    variant : str
        Kernel (its state layout).
    y, t : ndarray, float
        Final state and time of the previous point.
    omega0_old, omega0_new : float
        Drive speed Omega_0 of the previous and the next point (0 for ``riser_viv``).
    ws_ratio : float
        w_s_old / w_s_new (1 unless Ur changes): dimensionless velocities are rescaled so the
        physical velocities are continuous.

    Returns
    -------
    y0 : ndarray
    tau0 : float
        In [0, 2 pi / Omega_new): see the module docstring for why this keeps the torsional
        deformation theta = psi - Omega_0 tau, its physical rate and the orientation psi mod 2 pi
        continuous.
    """
    names = STATE_NAMES[base_variant(variant)]
    n = len(names)
    y = np.asarray(y, dtype=float)
    y0 = y.copy()
    y0[n // 2:] *= ws_ratio
    if "psi" not in names:
        return y0, 0.0
    ip, idp = names.index("psi"), names.index("dpsi")
    phi = omega0_old * t
    theta = y[ip] - phi
    dtheta = (y[idp] - omega0_old) * ws_ratio
    if omega0_new > 0.0:
        frac = phi - _TWO_PI * math.floor(phi / _TWO_PI)
        t0 = frac / omega0_new
        y0[ip] = theta + frac
    else:
        t0 = 0.0
        y0[ip] = theta
    y0[idp] = dtheta + omega0_new
    return y0, t0


# ----------------------------------------------------------------------------------------------
# one point (runs in a worker: plain data in, plain data out)
# ----------------------------------------------------------------------------------------------


def _bin_spectrum(omega: np.ndarray, amp: np.ndarray, omega_max: float, n: int) -> np.ndarray:
    grid = np.linspace(0.0, omega_max, n)
    step = grid[1] - grid[0]
    idx = np.floor(omega / step + 0.5).astype(np.int64)
    keep = idx < n
    out = np.full(n, -1.0)
    np.maximum.at(out, idx[keep], amp[keep])
    empty = out < 0
    if np.any(empty):
        out[empty] = np.interp(grid[empty], omega, amp, right=0.0)
    return out


def run_point(task: Mapping[str, Any]) -> dict[str, Any]:
    """Integrate one sweep point and reduce it to the stored quantities.

    ``task`` is plain data (built by :class:`SweepPlan`): ``variant``, ``p``, ``y0``, ``t0``,
    ``t_end``, ``t_obs``, ``method``, ``dt``, ``poincare``, ``max_poincare``, ``dt_out``,
    ``max_samples``, ``spectra``, ``omega_unit``, ``omega_max``, ``n_omega``, ``n_peaks``,
    ``Omega_0``, ``options``. Safe to pickle and to run on any worker.
    """
    t_start = time.perf_counter()
    c_start = time.thread_time()
    kernel = load(task["variant"])
    names = kernel.state_names
    n = len(names)
    raw = integrate(
        kernel, task["y0"], task["p"], (task["t0"], task["t_end"]), method=task["method"],
        dt=task["dt"], t_transient=task["t_obs"], dt_out=task["dt_out"],
        max_samples=task["max_samples"], poincare=task["poincare"],
        max_poincare=max(task["max_poincare"], 1), **task["options"],
    )
    n_out = len(kernel.output_names)
    y_stats = np.vstack([raw.y_min, raw.y_max, raw.y_mean])
    out_stats = (np.vstack([raw.out_min, raw.out_max, raw.out_mean]) if n_out
                 else np.empty((3, 0)))
    mean_whirl = math.nan
    outs = kernel.output_names
    if "chi" in outs and outs.index("chi") in raw.angle_index:
        mean_whirl = float(raw.angle_rate[raw.angle_index.index(outs.index("chi"))])
    P = task["max_poincare"]
    pc = np.full((P, n), np.nan)
    k = min(P, raw.poincare_y.shape[0])
    if k:
        pc[:k] = raw.poincare_y[:k]
    specs = task["spectra"]
    spec = np.zeros((len(specs), task["n_omega"]), dtype=np.float32)
    peaks = np.full((len(specs), task["n_peaks"], 2), np.nan)
    rr_max = math.nan
    ts = raw.t
    if ts.size >= 16 and raw.status >= 0:
        if "x_r" in names:
            rr_max = float(np.max(np.hypot(raw.y[:, names.index("x_r")],
                                           raw.y[:, names.index("y_r")])))
        unit = task["omega_unit"]
        for i, var in enumerate(specs):
            x = raw.y[:, names.index(var)]
            if var == "psi":
                x = x - task["Omega_0"] * ts
            s = analysis.spectrum(ts, x)
            w = s.omega / unit
            spec[i] = _bin_spectrum(w, s.amplitude, task["omega_max"], task["n_omega"])
            f = analysis.dominant_frequencies(s, n=task["n_peaks"])
            for j, om in enumerate(f):
                peaks[i, j, 0] = om / unit
                peaks[i, j, 1] = s.amplitude[int(np.argmin(np.abs(s.omega - om)))]
    return {
        "status": int(raw.status),
        "message": raw.message,
        "y_stats": y_stats,
        "out_stats": out_stats,
        "y_final": np.asarray(raw.y_final, dtype=float).copy(),
        "clock": np.array([task["t0"], raw.t_final, raw.n_steps], dtype=float),
        "mean_whirl": mean_whirl,
        "rr_max": rr_max,
        "poincare": pc,
        "spectrum": spec,
        "peaks": peaks,
        "elapsed": time.perf_counter() - t_start,
        "cpu": time.thread_time() - c_start,  # not stored: CPU seconds of this point
    }


def warmup(variants: Iterable[str]) -> None:
    """Compile (or load from numba's cache) the integrator and the kernels of ``variants``."""
    for v in variants:
        k = load(v)
        y = np.zeros(k.n_states)
        base = base_variant(v)
        g = (single_riser_groups(6.0) if base == "riser_viv"
             else paper_groups(base, Ur=0.0 if base == "pip_dry" else 6.0))
        integrate(k, y, g.to_array(), (0.0, 0.01), method="rk4", dt=0.001, dt_out=0.005,
                  max_samples=4, poincare=("section", 0, 1), max_poincare=2)


def _worker_init(variants: Sequence[str]) -> None:  # pragma: no cover - runs in workers
    warnings.simplefilter("ignore")
    warmup(variants)


# ----------------------------------------------------------------------------------------------
# the plan: lines, points, tasks
# ----------------------------------------------------------------------------------------------


@dataclass
class _Line:
    lid: tuple[int, ...]  # indices of (direction, seed, *others) or (seed, *axes)
    points: list[tuple[int, ...]]  # full indices, in execution order
    entropy: tuple[int, ...]
    pos: int = 0  # next point to run
    prev: dict[str, Any] | None = None  # the previous point's result (y_final, clock, status)


class SweepPlan:
    """The points of a sweep, their groups, and the tasks that run them.

    Attributes
    ----------
    dims : tuple of str
        ``("direction", "seed", *other axes, along)`` for continuation, ``("seed", *axes)``
        otherwise.
    shape : tuple of int
    lines : list
        The lines, each with its points in execution order.
    """

    def __init__(self, sweep: Sweep) -> None:
        self.sweep = sweep
        s = sweep
        self.kernel = load(s.variant)
        self.base = base_variant(s.variant)
        names = s.axis_names
        if s.along is not None:
            others = [a for a in names if a != s.along]
            self.param_dims = (*others, s.along)
            self.dims = ("direction", "seed", *self.param_dims)
        else:
            self.param_dims = names
            self.dims = ("seed", *names)
        self.param_shape = tuple(s.axis(a).size for a in self.param_dims)
        lead = (len(s.directions), len(s.seeds)) if s.along is not None else (len(s.seeds),)
        self.shape = (*lead, *self.param_shape)
        self.n_lead = len(lead)
        # groups of every parameter point (validates the whole sweep up front)
        n_par = len(PARAM_NAMES[self.base])
        self.groups = np.empty((*self.param_shape, n_par))
        self._groups_obj: dict[tuple[int, ...], Any] = {}
        self.inputs: dict[tuple[int, ...], dict[str, float]] = {}
        for idx in np.ndindex(*self.param_shape):
            vals = {a: s.axis(a)[i] for a, i in zip(self.param_dims, idx, strict=True)}
            g = s.groups(vals)
            self._groups_obj[idx] = g
            self.inputs[idx] = s.inputs(vals)
            self.groups[idx] = g.to_array()
            if s.run.method == "rk4" and s.run.dt is not None:
                try:
                    check_rk4_step(g, s.run.dt)
                except ParameterError as err:
                    where = ", ".join(f"{k} = {v:g}" for k, v in vals.items())
                    raise ParameterError(f"sweep point {where}: {err}") from None
        self.lines: list[_Line] = []
        if s.along is not None:
            n_along = self.param_shape[-1]
            other_shape = self.param_shape[:-1]
            for di, d in enumerate(s.directions):
                order = range(n_along) if d == "up" else range(n_along - 1, -1, -1)
                for si, seed in enumerate(s.seeds):
                    for oidx in np.ndindex(*other_shape):
                        pts = [(di, si, *oidx, k) for k in order]
                        self.lines.append(_Line((di, si, *oidx), pts, (seed, di, *oidx)))
        else:
            for si, seed in enumerate(s.seeds):
                for pidx in np.ndindex(*self.param_shape):
                    self.lines.append(_Line((si, *pidx), [(si, *pidx)], (seed, *pidx)))
        self.n_points = int(np.prod(self.shape))

    def group(self, index: tuple[int, ...]):
        return self._groups_obj[index[self.n_lead:]]

    def point_inputs(self, index: tuple[int, ...]) -> dict[str, float]:
        return self.inputs[index[self.n_lead:]]

    def coords(self) -> dict[str, Any]:
        s = self.sweep
        c: dict[str, Any] = {}
        if s.along is not None:
            c["direction"] = np.array(s.directions)
        c["seed"] = np.array(s.seeds, dtype=np.int64)
        for a in self.param_dims:
            c[a] = s.axis(a)
        return c

    def spec(self, line: _Line, k: int) -> tuple[tuple[int, ...], dict[str, Any]]:
        """The static description of point ``k`` of a line (everything but where it starts,
        which :func:`start_task` derives from the previous point's result)."""
        s, r = self.sweep, self.sweep.run
        index = line.points[k]
        g = self.group(index)
        inp = self.point_inputs(index)
        T = riser_period(inp)
        om0 = float(g.as_dict().get("Omega_0", 0.0))
        if k > 0:
            prev = line.points[k - 1]
            prev_om0 = float(self.group(prev).as_dict().get("Omega_0", 0.0))
            ratio = _w_s(self.point_inputs(prev)) / _w_s(inp)
        else:
            prev_om0, ratio = om0, 1.0
        if r.poincare == "period" and om0 > 0:
            pc: tuple | None = ("period", _TWO_PI / om0)
        elif r.poincare == "none":
            pc = None
        else:
            pc = ("section", r.section_state, r.section_direction)
        dt = r.dt
        if r.method == "rk4" and dt is None:
            dt = default_dt(g)
        spec = {
            "variant": s.variant, "p": g.to_array(), "method": r.method, "dt": dt,
            "poincare": pc, "max_poincare": r.max_poincare, "dt_out": T / r.samples_per_period,
            "max_samples": r.max_samples, "spectra": s.spectra, "omega_unit": omega_unit(inp),
            "omega_max": r.omega_max, "n_omega": r.n_omega, "n_peaks": r.n_peaks,
            "Omega_0": om0, "options": dict(r.options),
            "y_init": np.asarray(_initial_state(s, g, line.entropy), dtype=float),
            "first": r.first * T, "transient": r.transient * T, "window": r.window * T,
            "prev_Omega_0": prev_om0, "ws_ratio": ratio, "restart": r.restart_on_failure,
        }
        return index, spec


_SPEC_ONLY = ("y_init", "first", "transient", "window", "prev_Omega_0", "ws_ratio", "restart")


def start_task(prev: Mapping[str, Any] | None, spec: Mapping[str, Any]) -> dict[str, Any]:
    """The task of a point from its static ``spec`` and the previous point's result ``prev``
    (None for the first point of a line): a fresh start from the line's initial condition, or
    :func:`carry_state` of the previous final state. The same function runs in the parent
    (local executors) and in the Dask workers (chained tasks), so both give the same numbers."""
    fresh = prev is None
    if not fresh:
        y_prev = np.asarray(prev["y_final"], dtype=float)
        failed = int(prev["status"]) < 0
        fresh = not np.all(np.isfinite(y_prev)) or (failed and bool(spec["restart"]))
    if fresh:
        y0, t0, transient = np.array(spec["y_init"], dtype=float), 0.0, spec["first"]
    else:
        y0, t0 = carry_state(spec["variant"], y_prev, float(prev["clock"][1]),
                             spec["prev_Omega_0"], spec["Omega_0"], spec["ws_ratio"])
        transient = spec["transient"]
    task = {k: v for k, v in spec.items() if k not in _SPEC_ONLY}
    t_obs = t0 + transient
    task.update(y0=np.asarray(y0, dtype=float), t0=float(t0), t_obs=float(t_obs),
                t_end=float(t_obs + spec["window"]))
    return task


def run_chained(prev: Mapping[str, Any] | None, spec: Mapping[str, Any]) -> dict[str, Any]:
    """:func:`run_point` of ``start_task(prev, spec)`` (a Dask task that depends on the task of
    the previous point of its line)."""
    return run_point(start_task(prev, spec))


# ----------------------------------------------------------------------------------------------
# stores
# ----------------------------------------------------------------------------------------------


def _layout(plan: SweepPlan) -> dict[str, tuple[tuple[str, ...], tuple[int, ...], str, Any]]:
    """Variable -> (inner dims, inner shape, dtype, fill value) of the per-point variables."""
    k = plan.kernel
    n, n_out = k.n_states, len(k.output_names)
    r = plan.sweep.run
    ns = len(plan.sweep.spectra)
    lay = {
        "done": ((), (), "u1", 0),
        "status": ((), (), "i1", 0),
        "mean_whirl": ((), (), "f8", np.nan),
        "rr_max": ((), (), "f8", np.nan),
        "elapsed": ((), (), "f8", np.nan),
        "clock": (("clock_field",), (3,), "f8", np.nan),
        "y_stats": (("stat", "state"), (3, n), "f8", np.nan),
        "out_stats": (("stat", "output"), (3, n_out), "f8", np.nan),
        "y_final": (("state",), (n,), "f8", np.nan),
    }
    if r.max_poincare > 0:
        lay["poincare"] = (("sample", "state"), (r.max_poincare, n), "f8", np.nan)
    if ns:
        lay["spectrum"] = (("var", "omega"), (ns, r.n_omega), "f4", np.nan)
        lay["peaks"] = (("var", "rank", "peak"), (ns, r.n_peaks, 2), "f8", np.nan)
    return lay


def _inner_coords(plan: SweepPlan) -> dict[str, Any]:
    k = plan.kernel
    r = plan.sweep.run
    c: dict[str, Any] = {
        "clock_field": np.array(["t_start", "t_final", "n_steps"]),
        "stat": np.array(["min", "max", "mean"]),
        "state": np.array(k.state_names),
        "output": np.array(k.output_names) if k.output_names else np.array([], dtype="<U1"),
        "param": np.array(PARAM_NAMES[plan.base]),
    }
    if r.max_poincare > 0:
        c["sample"] = np.arange(r.max_poincare)
    if plan.sweep.spectra:
        c["var"] = np.array(plan.sweep.spectra)
        c["omega"] = np.linspace(0.0, r.omega_max, r.n_omega)
        c["rank"] = np.arange(1, r.n_peaks + 1)
        c["peak"] = np.array(["omega", "amplitude"])
    return c


def _attrs(plan: SweepPlan) -> dict[str, Any]:
    s = plan.sweep
    k = plan.kernel
    return {
        "title": f"pipsym sweep {s.name!r}",
        "sweep": json.dumps(s.to_dict(), sort_keys=True),
        "sweep_key": s.key(),
        "store_format": _STORE_FORMAT,
        "variant": s.variant,
        "model_hash": str(k.module.MODEL_HASH),
        "generator_hash": str(k.module.GENERATOR_HASH),
        "units": ("tau = w_s t (dimensionless time); lengths in d_or; omega (spectrum, peaks) in "
                  "units of Omega_ld = w_ld / w_s; run lengths in riser periods 2 pi / w_lr"),
        "notes": ("done = 1 marks a finished point (others are fill values); mean_whirl = mean "
                  "chi' (tau units); y_stats/out_stats = min, max, time mean over the observation"
                  " window; rr_max = max |O_r| over the decimated samples; poincare = first "
                  "Poincare samples of the window; spectrum = single-sided amplitude spectrum "
                  "(Hann) of the first max_samples decimated samples, psi as psi - Omega_0 tau, "
                  "max over each omega cell; clock = (t_start, t_final, n_steps); elapsed = wall "
                  "seconds (not reproducible)"),
    }


class _MemoryStore:
    """Results held in memory (``store=None``)."""

    def __init__(self, plan: SweepPlan) -> None:
        self.plan = plan
        self.layout = _layout(plan)
        self.data = {name: np.full((*plan.shape, *shape), fill, dtype=dt)
                     for name, (_, shape, dt, fill) in self.layout.items()}

    def done(self) -> np.ndarray:
        return self.data["done"].astype(bool)

    def carry(self, index: tuple[int, ...]) -> dict[str, Any]:
        return {"y_final": self.data["y_final"][index].copy(),
                "clock": self.data["clock"][index].copy(),
                "status": int(self.data["status"][index])}

    def write(self, index: tuple[int, ...], res: Mapping[str, Any]) -> None:
        for name in self.layout:
            if name != "done":
                self.data[name][index] = res[name]
        self.data["done"][index] = 1

    def flush(self) -> None:
        pass

    def dataset(self):
        import xarray as xr

        plan = self.plan
        coords = {**plan.coords(), **_inner_coords(plan)}
        dims = plan.dims
        data = {name: ((*dims, *self.layout[name][0]), arr) for name, arr in self.data.items()}
        groups = np.broadcast_to(plan.groups, (*plan.shape, plan.groups.shape[-1]))
        data["groups"] = ((*dims, "param"), groups.copy())
        return add_derived(xr.Dataset(data, coords=coords, attrs=_attrs(plan)))


class _ZarrStore:
    """A Zarr (format 2) directory store, one chunk per point and variable."""

    def __init__(self, plan: SweepPlan, path: Path, overwrite: bool) -> None:
        import zarr

        self.plan = plan
        self.path = Path(path)
        self.layout = _layout(plan)
        if overwrite and self.path.exists():
            shutil.rmtree(self.path)
        if self.path.exists():
            self._check_existing()
        else:
            self._create()
        self.group = zarr.open_group(str(self.path), mode="r+", zarr_format=2)
        self.arrays = {name: self.group[name] for name in self.layout}

    def _check_existing(self) -> None:
        import zarr

        try:
            g = zarr.open_group(str(self.path), mode="r", zarr_format=2)
            attrs = dict(g.attrs)
        except Exception as err:  # noqa: BLE001 - any failure to read means "not our store"
            raise ParameterError(f"store {self.path} exists but is not a readable sweep store "
                                 f"({err}); pass overwrite=True to replace it") from None
        want = _attrs(self.plan)
        for key in ("store_format", "sweep_key", "model_hash"):
            if attrs.get(key) != want[key]:
                what = {"store_format": "store layout", "sweep_key": "sweep definition",
                        "model_hash": "model (kernel MODEL_HASH)"}[key]
                raise ParameterError(
                    f"store {self.path} was made with a different {what} ({key} "
                    f"{attrs.get(key)!r} != {want[key]!r}); use another path or overwrite=True")

    def _create(self) -> None:
        import dask.array as da
        import xarray as xr

        plan = self.plan
        dims = plan.dims
        lead_chunks = (1,) * len(plan.shape)
        data = {}
        encoding = {}
        for name, (idims, ishape, dt, fill) in self.layout.items():
            arr = da.full((*plan.shape, *ishape), fill, dtype=dt, chunks=(*lead_chunks, *ishape))
            data[name] = ((*dims, *idims), arr)
            encoding[name] = {"chunks": (*lead_chunks, *ishape)}
            if dt.startswith("f"):
                encoding[name]["_FillValue"] = np.nan
            else:
                encoding[name]["_FillValue"] = None  # missing chunks read as 0 (not done)
        groups = np.broadcast_to(plan.groups, (*plan.shape, plan.groups.shape[-1])).copy()
        data["groups"] = ((*dims, "param"), groups)
        coords = {**plan.coords(), **_inner_coords(plan)}
        ds = xr.Dataset(data, coords=coords, attrs=_attrs(plan))
        self.path.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.path.with_name(self.path.name + ".creating")
        if tmp.exists():
            shutil.rmtree(tmp)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ds.to_zarr(str(tmp), mode="w", compute=False, zarr_format=2, consolidated=True,
                       encoding=encoding)
        os.replace(tmp, self.path)  # the store appears complete or not at all

    def done(self) -> np.ndarray:
        return np.asarray(self.arrays["done"][...]).astype(bool)

    def carry(self, index: tuple[int, ...]) -> dict[str, Any]:
        return {"y_final": np.asarray(self.arrays["y_final"][index], dtype=float),
                "clock": np.asarray(self.arrays["clock"][index], dtype=float),
                "status": int(self.arrays["status"][index])}

    def write(self, index: tuple[int, ...], res: Mapping[str, Any]) -> None:
        for name, arr in self.arrays.items():
            if name != "done":
                arr[index] = res[name]
        self.arrays["done"][index] = 1  # last: the point counts only when all of it is on disk

    def flush(self) -> None:
        pass

    def dataset(self):
        return open_sweep(self.path)


def open_sweep(path: str | Path, *, derived: bool = True, chunks: Any = None):
    """Open a sweep store as an ``xarray.Dataset`` (lazily).

    Parameters
    ----------
    path : str or Path
        The ``.zarr`` directory written by :func:`run_sweep`.
    derived : bool
        Add the named derived variables of :func:`add_derived`.
    chunks : optional
        Passed to ``xarray.open_zarr``: None (default) reads through Zarr without dask (fast
        for the many small per-point chunks), ``{}`` or ``"auto"`` gives dask arrays.
    """
    import xarray as xr

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = xr.open_zarr(str(path), consolidated=True, chunks=chunks)
    return add_derived(ds) if derived else ds


def add_derived(ds):
    """Add named variables computed from the stored observers:

    ``cf_amplitude``, ``il_amplitude`` (half peak-to-peak of y_r, x_r over the window),
    ``contact_fraction`` (time mean of H(Delta)), ``gamma_max`` (max Gamma / R_0),
    ``whirl_ratio`` (mean chi' / Omega_0) and ``Omega_0`` (from ``groups``), where they apply.
    Points not done are NaN.
    """
    out = {}
    done = ds["done"] == 1
    st = ds["y_stats"]
    states = list(ds["state"].values)
    if "y_r" in states:
        out["cf_amplitude"] = 0.5 * (st.sel(stat="max", state="y_r")
                                     - st.sel(stat="min", state="y_r"))
        out["il_amplitude"] = 0.5 * (st.sel(stat="max", state="x_r")
                                     - st.sel(stat="min", state="x_r"))
    outs = list(ds["output"].values) if "output" in ds.coords else []
    params = list(ds["param"].values)
    if "contact" in outs:
        out["contact_fraction"] = ds["out_stats"].sel(stat="mean", output="contact")
    if "Gamma" in outs:
        out["gamma_max"] = (ds["out_stats"].sel(stat="max", output="Gamma")
                            / ds["groups"].sel(param="R_0"))
    if "Omega_0" in params:
        om = ds["groups"].sel(param="Omega_0")
        out["Omega_0"] = om
        out["whirl_ratio"] = ds["mean_whirl"] / om.where(om > 0)
    new = {}
    for k, v in out.items():
        v = v.drop_vars([c for c in ("stat", "state", "output", "param") if c in v.coords])
        new[k] = v.where(done) if k != "Omega_0" else v
    return ds.assign(new)


# ----------------------------------------------------------------------------------------------
# executors
# ----------------------------------------------------------------------------------------------


class _Done:
    """A completed handle of the serial executor."""

    def __init__(self, fn: Callable, arg: Any) -> None:
        try:
            self.value, self.error = fn(arg), None
        except Exception as err:  # noqa: BLE001 - re-raised by result()
            self.value, self.error = None, err

    def result(self) -> Any:
        if self.error is not None:
            raise self.error
        return self.value


class _Serial:
    def submit(self, fn: Callable, arg: Any) -> _Done:
        return _Done(fn, arg)

    def wait_any(self, handles: list) -> list:
        return handles[:1]

    def cancel(self, handles: list) -> None:
        pass

    def close(self) -> None:
        pass


class _Futures:
    """A concurrent.futures executor (ours, or one passed in)."""

    def __init__(self, executor: cf.Executor, own: bool) -> None:
        self.ex = executor
        self.own = own

    def submit(self, fn: Callable, arg: Any) -> cf.Future:
        return self.ex.submit(fn, arg)

    def wait_any(self, handles: list) -> list:
        return list(cf.wait(handles, return_when=cf.FIRST_COMPLETED).done)

    def cancel(self, handles: list) -> None:
        for h in handles:
            h.cancel()

    def close(self) -> None:
        if self.own:
            self.ex.shutdown(wait=True, cancel_futures=True)


class _Dask:
    def __init__(self, client: Any, own: bool) -> None:
        self.client = client
        self.own = own
        self.n = 0

    def submit(self, fn: Callable, arg: Any) -> Any:
        return self.submit2(fn, arg)

    def submit2(self, fn: Callable, *args: Any) -> Any:
        self.n += 1
        return self.client.submit(fn, *args, pure=False, key=f"pipsym-point-{os.getpid()}-"
                                  f"{time.monotonic_ns()}-{self.n}")

    def wait_any(self, handles: list) -> list:
        from distributed import wait

        return list(wait(handles, return_when="FIRST_COMPLETED").done)

    def cancel(self, handles: list) -> None:
        if handles:
            self.client.cancel(handles)

    def close(self) -> None:
        if self.own:
            self.client.close()


def _make_executor(n_lines: int, *, n_workers: int | None,
                   executor: cf.Executor | None, scheduler: str | None, client: Any,
                   variants: Sequence[str]):
    if client is not None or scheduler is not None:
        if client is None:
            from distributed import Client

            client = Client(scheduler)
            own = True
        else:
            own = False
        client.run(warmup, list(variants))  # compile / load the kernels on every worker
        return _Dask(client, own)
    if executor is not None:
        return _Futures(executor, own=False)
    n = (os.cpu_count() or 1) if n_workers is None else _int("n_workers", n_workers, 1)
    n = min(n, max(n_lines, 1))
    if n <= 1:
        return _Serial()
    pool = cf.ProcessPoolExecutor(max_workers=n, mp_context=multiprocessing.get_context("spawn"),
                                  initializer=_worker_init, initargs=(list(variants),))
    return _Futures(pool, own=True)


def local_pool(n_workers: int | None = None, variants: Sequence[str] = ("pip_viv",)
               ) -> cf.ProcessPoolExecutor:
    """A process pool with warm workers, reusable over several :func:`run_sweep` calls."""
    n = (os.cpu_count() or 1) if n_workers is None else _int("n_workers", n_workers, 1)
    return cf.ProcessPoolExecutor(max_workers=n, mp_context=multiprocessing.get_context("spawn"),
                                  initializer=_worker_init, initargs=(list(variants),))


# ----------------------------------------------------------------------------------------------
# the driver
# ----------------------------------------------------------------------------------------------


def _run_local(ex: _Serial | _Futures, plan: SweepPlan, active: list[_Line],
               finish: Callable) -> None:
    """One point per line in flight; the parent builds the next task when a point returns."""
    in_flight: dict[Any, tuple[_Line, tuple[int, ...]]] = {}

    def submit(line: _Line) -> None:
        index, spec = plan.spec(line, line.pos)
        in_flight[ex.submit(run_point, start_task(line.prev, spec))] = (line, index)

    try:
        for line in active:
            submit(line)
        while in_flight:
            for h in ex.wait_any(list(in_flight)):
                line, index = in_flight.pop(h)
                finish(line, index, h.result())
                if line.pos < len(line.points):
                    submit(line)
    except BaseException:
        ex.cancel(list(in_flight))
        raise


def _run_dask(ex: _Dask, plan: SweepPlan, active: list[_Line], finish: Callable) -> None:
    """Every point submitted at once, each depending on the previous point of its line
    (``run_chained``): the scheduler starts the next point as soon as the previous one ends,
    on the worker that holds its result, without a round trip to this process, which writes
    the results as they arrive."""
    from distributed import as_completed

    futures: dict[Any, tuple[_Line, tuple[int, ...]]] = {}
    for line in active:
        prev: Any = line.prev
        for k in range(line.pos, len(line.points)):
            index, spec = plan.spec(line, k)
            f = ex.submit2(run_chained, prev, spec)
            futures[f] = (line, index)
            prev = f
    try:
        for f in as_completed(list(futures)):
            line, index = futures.pop(f)
            finish(line, index, f.result())
            f.release()
    except BaseException:
        ex.cancel(list(futures))
        raise


def run_sweep(
    sweep: Sweep,
    store: str | Path | None = None,
    *,
    n_workers: int | None = None,
    executor: cf.Executor | None = None,
    scheduler: str | None = None,
    client: Any = None,
    progress: bool = True,
    overwrite: bool = False,
):
    """Run (or resume) a sweep and return its results as an ``xarray.Dataset``.

    Parameters
    ----------
    sweep : Sweep
        What to run (:func:`continuation`, :func:`grid`, :func:`multistart` build one).
    store : str or Path, optional
        A ``.zarr`` directory: finished points are written there as they arrive, and points
        already done there are skipped (resume). None: keep the results in memory.
    n_workers : int, optional
        Local worker processes (default: all cores, at most one per line); 1 runs in-process.
    executor : concurrent.futures.Executor, optional
        Run the points there instead (e.g. :func:`local_pool`, reused across sweeps).
    scheduler : str, optional
        Address of a Dask scheduler (``"tcp://host:8786"``): run the points on that cluster.
    client : distributed.Client, optional
        A Dask client to run the points with.
    progress : bool
        A tqdm progress bar with ETA on stderr.
    overwrite : bool
        Replace an existing store instead of resuming it.

    Returns
    -------
    xarray.Dataset
        Dimensions ``(direction, seed, *other axes, along)`` (continuation) or ``(seed, *axes)``;
        see the module docstring and :func:`add_derived`.

    Raises
    ------
    ParameterError
        For an invalid sweep (naming the parameter and its allowed range), or a store made by
        another sweep or model.
    """
    from tqdm.auto import tqdm

    if not isinstance(sweep, Sweep):
        raise ParameterError(f"sweep = {sweep!r} is not a pipsym.sweep.Sweep")
    plan = SweepPlan(sweep)
    st: _MemoryStore | _ZarrStore
    st = _MemoryStore(plan) if store is None else _ZarrStore(plan, Path(store), overwrite)
    done = st.done()
    active: list[_Line] = []
    n_skip = 0
    for line in plan.lines:
        flags = [bool(done[p]) for p in line.points]
        k = flags.index(False) if False in flags else len(flags)
        n_skip += k
        if k == len(flags):
            continue
        line.pos = k
        if k > 0:
            line.prev = st.carry(line.points[k - 1])
        active.append(line)
    n_todo = sum(len(li.points) - li.pos for li in active)
    if n_todo == 0:
        return st.dataset()
    variants = [sweep.variant]
    if executor is None and client is None and scheduler is None:
        warmup(variants)  # compile once here; workers then load numba's cache
    ex = _make_executor(len(active), n_workers=n_workers, executor=executor,
                        scheduler=scheduler, client=client, variants=variants)
    bar = tqdm(total=plan.n_points, initial=n_skip, desc=sweep.name, unit="pt",
               file=sys.stderr, disable=not progress, dynamic_ncols=True, smoothing=0.05)
    failures: list[str] = []

    def finish(line: _Line, index: tuple[int, ...], res: dict[str, Any]) -> None:
        st.write(index, res)
        if res["status"] < 0:
            coords = plan.coords()
            where = ", ".join(f"{d}={coords[d][i]}" for d, i in zip(plan.dims, index,
                                                                     strict=True))
            failures.append(f"{where}: {res['message']}")
        bar.update(1)
        line.prev = res
        line.pos += 1

    try:
        if isinstance(ex, _Dask):
            _run_dask(ex, plan, active, finish)
        else:
            _run_local(ex, plan, active, finish)
    finally:
        bar.close()
        ex.close()
        st.flush()
    if failures:
        warnings.warn(f"{len(failures)} sweep point(s) failed (status -1, stored with their "
                      f"status): {failures[0]}" + (" ..." if len(failures) > 1 else ""),
                      RuntimeWarning, stacklevel=2)
    return st.dataset()


# ----------------------------------------------------------------------------------------------
# command line: ``pipsym sweep``
# ----------------------------------------------------------------------------------------------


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


def _parse_assign(items: Sequence[str] | None, what: str) -> dict[str, str]:
    out = {}
    for item in items or ():
        if "=" not in item:
            raise ParameterError(f"{what} {item!r}: use NAME=VALUE")
        k, v = item.split("=", 1)
        out[k.strip()] = v.strip()
    return out


def sweep_from_args(args: Any) -> Sweep:
    """The :class:`Sweep` of ``pipsym sweep`` arguments (a ``--spec`` JSON file, or the
    options)."""
    if getattr(args, "spec", None):
        return Sweep.from_dict(json.loads(Path(args.spec).read_text()))
    if not args.along or not args.values:
        raise ParameterError("pipsym sweep needs --spec FILE, or --along NAME and --values")
    fixed = {k: _finite(k, v) for k, v in _parse_assign(args.fixed, "--fixed").items()}
    others = {k: parse_values(v) for k, v in _parse_assign(args.grid, "--grid").items()}
    run_kw: dict[str, Any] = {"transient": args.transient, "window": args.window,
                              "poincare": args.poincare}
    if args.dt is not None:
        run_kw["dt"] = args.dt
    seeds = tuple(int(s) for s in str(args.seeds).split(","))
    return continuation(
        args.variant, args.along, parse_values(args.values), fixed=fixed, others=others,
        directions=tuple(d.strip() for d in args.directions.split(",")), seeds=seeds,
        start=args.start, builder=args.builder, run=RunConfig(**run_kw),
        name=args.name or f"{args.variant}-{args.along}")


def _cmd_sweep(args: Any) -> int:
    s = sweep_from_args(args)
    if args.print_spec:
        print(json.dumps(s.to_dict(), indent=2))
        return 0
    store = Path(args.store) if args.store else Path(f"{s.name}.zarr")
    ds = run_sweep(s, store, n_workers=args.workers, scheduler=args.scheduler,
                   progress=not args.no_progress, overwrite=args.overwrite)
    n = int(np.asarray(ds["done"].values).sum())
    print(f"{store}: {n}/{ds['done'].size} points done (open with "
          f"pipsym.sweep.open_sweep({str(store)!r}) or xarray.open_zarr)")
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
    p.add_argument("--variant", default="pip_viv", help="kernel (default pip_viv)")
    p.add_argument("--builder", default="paper", choices=sorted(BUILDERS))
    p.add_argument("--along", help="the continuation axis (drive, Ur, mu0, A, ...)")
    p.add_argument("--values", help="its values: a:b:n, a:b:step=s or a comma list")
    p.add_argument("--grid", action="append", metavar="NAME=VALUES",
                   help="another axis (a 2-D grid), repeatable")
    p.add_argument("--fixed", action="append", metavar="NAME=VALUE",
                   help="a fixed input (Ur, mu0, drive, gap_ratio, eccentricity, or a group), "
                        "repeatable")
    p.add_argument("--directions", default="up,down")
    p.add_argument("--seeds", default="0", help="comma list of initial-condition seeds")
    p.add_argument("--start", default="random", choices=("random", "default"))
    p.add_argument("--transient", type=float, default=30.0, help="riser periods")
    p.add_argument("--window", type=float, default=30.0, help="riser periods")
    p.add_argument("--poincare", default="section", choices=("section", "period", "none"))
    p.add_argument("--dt", type=float, default=None, help="RK4 step in tau")
    p.add_argument("--name", default=None)
    p.add_argument("--store", default=None, help="the .zarr directory (default NAME.zarr)")
    p.add_argument("--workers", type=int, default=None, help="local processes (default: all)")
    p.add_argument("--scheduler", default=None, help="Dask scheduler address (tcp://...)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing store")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--print-spec", action="store_true", help="print the Sweep as JSON and exit")
    p.set_defaults(func=_cmd_sweep)
