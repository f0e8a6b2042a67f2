"""Sweep definitions: :class:`RunConfig` (how each point runs) and :class:`Sweep` (what runs).

Both validate on construction (every error a :class:`pipsym.validation.ParameterError` naming the
field and its allowed values), are hashable and round-trip through JSON (``to_dict`` /
``from_dict``); the store records the definition and refuses another one. Nothing here knows a
model: the allowed inputs, the default builder, section and spectra come from the kernel's family
(:mod:`pipsym.plugins`).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..dynamics.chaos import check_chaos
from ..integrate import METHODS
from ..kernels import Kernel
from ..plugins import Family, family_of, kernel_metadata
from ..validation import ParameterError, check_choice, check_int, check_real, reject_unknown
from .kernel_ref import cached_kernel, kernel_ref

__all__ = ["RunConfig", "Sweep", "continuation", "grid", "multistart"]


@dataclass(frozen=True)
class RunConfig:
    """How each sweep point is integrated and observed.

    Parameters
    ----------
    transient : float
        Unobserved transient of every point after the first of a line, in the family's time
        unit (riser periods 2 pi / w_lr for the PIP kernels, kernel time otherwise); >= 0.
    window : float
        Observation window, same unit; > 0.
    first_transient : float, optional
        Transient of the first point of a line (default 2 * transient; at least 10 periods).
    method : {"rk4", "dopri5"}
        Integrator (fixed-step RK4 is the paper's; bitwise reproducible).
    dt : float, optional
        RK4 step in kernel time (default: the family's ``default_dt`` per point, e.g. 30 % of
        the PIP contact stability limit). Checked by the family's ``check_step``.
    poincare : {"section", "period", "none"}
        Poincare samples at a section (``section_state`` crossing 0 in ``section_direction``),
        stroboscopic at the drive period 2 pi / Omega (``METADATA["drive"]``, drive phase 0;
        falls back to the section when Omega = 0), or none.
    section_state : str, optional
        State of the section (default: the family's ``default_section``, ``"dy_r"`` -- the
        riser's cross-flow velocity -- for the PIP kernels).
    section_direction : {1, -1, 0}
        Upward, downward or both crossings.
    max_poincare : int
        Poincare samples kept per point (the first ones of the window); >= 0.
    spectra : tuple of str, optional
        States whose spectra are stored (drive angles as their deviation from the drive, e.g.
        psi - Omega_0 tau). Default: the family's ``default_spectra``. ``()`` stores none.
    samples_per_period : int
        Decimated samples per time unit (for spectra and sample-based reductions); for the PIP
        64 per riser period resolves up to 32 w_lr = 64 w_ld, above the backward whirl
        5 Omega_0 at Omega_0 = 10 Omega_ld.
    max_samples : int
        Sample buffer per point (the first ``max_samples`` of the window): keeps the memory
        per point O(1) in the run length.
    omega_max, n_omega : float, int
        The fixed spectrum grid: n_omega points on [0, omega_max] in the family's frequency
        unit (Omega_ld for the PIP kernels).
    n_peaks : int
        Strongest spectral peaks kept per spectrum.
    restart_on_failure : bool
        After a failed point (blow-up), start the line's next point from a fresh initial
        condition instead of the failed state.
    options : dict
        Further keywords for :func:`pipsym.integrate.integrate` (``rtol``, ``atol``, ...).
    chaos : dict, optional
        Chaos measures per point over the window: ``{"lyapunov": k, "zero_one": state, ...}``
        (the first k Lyapunov exponents and the 0-1 test K; keys and numerics in
        :mod:`pipsym.dynamics.chaos`). None: none.
    """

    transient: float = 30.0
    window: float = 30.0
    first_transient: float | None = None
    method: str = "rk4"
    dt: float | None = None
    poincare: str = "section"
    section_state: str | None = None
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
    chaos: Mapping[str, Any] | None = None

    def __post_init__(self) -> None:
        check_real("transient", self.transient, low=0.0)
        check_real("window", self.window, low=0.0, low_inclusive=False)
        if self.first_transient is not None:
            check_real("first_transient", self.first_transient, low=0.0)
        check_choice("method", self.method, tuple(METHODS))
        if self.dt is not None:
            check_real("dt", self.dt, low=0.0, low_inclusive=False)
        check_choice("poincare", self.poincare, ("section", "period", "none"))
        check_choice("section_direction", self.section_direction, (1, -1, 0))
        check_int("max_poincare", self.max_poincare, 0)
        check_int("samples_per_period", self.samples_per_period, 4)
        check_int("max_samples", self.max_samples, 16)
        check_real("omega_max", self.omega_max, low=0.0, low_inclusive=False)
        check_int("n_omega", self.n_omega, 2)
        check_int("n_peaks", self.n_peaks, 1)
        if self.spectra is not None:
            object.__setattr__(self, "spectra", tuple(str(s) for s in self.spectra))
        object.__setattr__(self, "options", dict(self.options))
        object.__setattr__(self, "chaos", check_chaos(self.chaos))
        bad = [k for k in self.options if k in _RESERVED_OPTIONS]
        if bad:
            raise ParameterError(f"options {', '.join(bad)} are set by the sweep (use the "
                                 "RunConfig fields)")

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
        if d["chaos"] is None:  # absent: definitions (and store keys) without it unchanged
            d.pop("chaos")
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
            raise ParameterError(f"axis {name!r} needs a non-empty 1-D list of values")
        if not np.all(np.isfinite(vals)):
            raise ParameterError(f"axis {name!r} has non-finite values")
        if np.unique(vals).size != vals.size:
            raise ParameterError(f"axis {name!r} has repeated values")
        out.append((str(name), tuple(float(v) for v in vals)))
    return tuple(out)


@dataclass(frozen=True)
class Sweep:
    """The definition of a sweep (hashable, JSON-able; the store records it).

    Parameters
    ----------
    variant : str, Path or Kernel
        The kernel: a shipped variant (``"pip_viv"``, ``"riser_viv_e9"``, ...) or the path of
        a kernel module (stored as its absolute path, :func:`kernel_ref`).
    axes : mapping or sequence of (name, values)
        The swept inputs and their values, in dimension order. Names: the builder's inputs
        (the family's ``builders``, e.g. ``Ur``, ``mu0``, ``drive`` for the PIP) or parameters
        of the kernel (``A``, ``eps``, ``Omega_0``, ... or a user kernel's ``PARAM_NAMES``).
    along : str, optional
        The continuation axis (its values strictly increasing; "up" runs them in order,
        "down" in reverse). None: every point independent (multi-start).
    fixed : mapping
        Builder inputs / parameters held fixed (e.g. ``{"Ur": 6, "mu0": 0.2}``).
    builder : str, optional
        How parameters are built from the inputs: one of the family's ``builders``
        (``"paper"``, ``"single_riser"`` for the PIP; ``"params"``, by name over the kernel's
        defaults, for any kernel). Default: the family's first.
    directions : tuple of {"up", "down"}
        Continuation directions (ignored when ``along`` is None).
    seeds : tuple of int
        Initial-condition seeds (a dimension of the result).
    start : {"random", "default", "state"}
        Initial condition of each line: the family's seeded ``random_state``, its
        ``default_state`` (then use a single seed), or ``y0``.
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
    builder: str | None = None
    directions: tuple[str, ...] = ("up", "down")
    seeds: tuple[int, ...] = (0,)
    start: str = "random"
    y0: tuple[float, ...] | None = None
    run: RunConfig = field(default_factory=RunConfig)
    name: str = "sweep"

    def __post_init__(self) -> None:
        object.__setattr__(self, "variant", kernel_ref(self.variant))
        kernel = self.kernel
        family = family_of(kernel)
        if self.builder is None:
            object.__setattr__(self, "builder", family.default_builder(kernel))
        check_choice("builder", self.builder, tuple(family.builders))
        allowed = set(family.sweep_inputs(kernel, self.builder))
        object.__setattr__(self, "axes", _as_axes(self.axes))
        if not isinstance(self.fixed, Mapping):
            raise ParameterError(f"fixed = {self.fixed!r} is not a mapping of name -> value")
        object.__setattr__(self, "fixed", {str(k): check_real(str(k), v)
                                           for k, v in dict(self.fixed).items()})
        names = [a for a, _ in self.axes]
        for n in [*names, *self.fixed]:
            if n not in allowed:
                raise ParameterError(f"{n!r} is not a sweep input of builder {self.builder!r} "
                                     f"for {self.variant!r}: allowed {', '.join(sorted(allowed))}")
        if len(set(names)) != len(names):
            raise ParameterError(f"repeated axis names: {names}")
        both = set(names) & set(self.fixed)
        if both:
            raise ParameterError(f"{', '.join(sorted(both))} both swept and fixed")
        if not self.axes:
            raise ParameterError("a sweep needs at least one axis")
        self._check_lines(names)
        self._check_start(kernel)
        self._check_run(kernel)

    def _check_lines(self, names: list[str]) -> None:
        if self.along is not None:
            if self.along not in names:
                raise ParameterError(f"along = {self.along!r} is not an axis: allowed "
                                     f"{', '.join(names)}")
            vals = np.asarray(dict(self.axes)[self.along])
            if vals.size > 1 and not np.all(np.diff(vals) > 0):
                raise ParameterError(f"the continuation axis {self.along!r} must be strictly "
                                     "increasing")
            try:
                dirs = tuple(str(d) for d in self.directions)
            except TypeError:
                dirs = ()
            bad = not dirs or any(d not in ("up", "down") for d in dirs)
            if bad or len(set(dirs)) != len(dirs):
                raise ParameterError(f"directions = {self.directions!r}: allowed a non-empty "
                                     "subset of ('up', 'down')")
            object.__setattr__(self, "directions", dirs)
        else:
            object.__setattr__(self, "directions", ())
        try:
            seeds = tuple(self.seeds)
        except TypeError:
            seeds = ()
        if not seeds or len(set(map(repr, seeds))) != len(seeds):
            raise ParameterError(f"seeds = {self.seeds!r}: need distinct integers >= 0")
        object.__setattr__(self, "seeds", tuple(check_int("seed", s, 0) for s in seeds))

    def _check_start(self, kernel: Kernel) -> None:
        check_choice("start", self.start, ("random", "default", "state"))
        states = kernel.state_names
        if self.start == "state":
            if self.y0 is None:
                raise ParameterError("start = 'state' needs y0 (the initial state)")
            y0 = tuple(check_real(f"y0[{i}]", v) for i, v in enumerate(self.y0))
            if len(y0) != len(states):
                raise ParameterError(f"y0 has {len(y0)} entries; {self.variant!r} needs "
                                     f"{len(states)} ({', '.join(states)})")
            object.__setattr__(self, "y0", y0)
        elif self.y0 is not None:
            raise ParameterError("y0 is used only with start = 'state'")

    def _check_run(self, kernel: Kernel) -> None:
        if not isinstance(self.run, RunConfig):
            raise ParameterError(f"run = {self.run!r} is not a RunConfig")
        states = kernel.state_names
        if self.run.poincare != "none" and self.section_state not in states:
            raise ParameterError(f"section_state = {self.run.section_state!r}: allowed "
                                 f"{', '.join(states)}")
        if self.run.poincare == "period" and not kernel_metadata(kernel)["drive"]:
            raise ParameterError(f"poincare = 'period' needs a drive: {self.variant!r} has none")
        if self.run.spectra is not None:
            bad = [s for s in self.run.spectra if s not in states]
            if bad:
                raise ParameterError(f"spectra {', '.join(bad)} are not states of "
                                     f"{self.variant!r}: allowed {', '.join(states)}")

    # -- derived -------------------------------------------------------------------------------
    @property
    def kernel(self) -> Kernel:
        """The kernel (loaded once per process)."""
        return cached_kernel(self.variant)

    @property
    def family(self) -> Family:
        """The kernel's family (:mod:`pipsym.plugins`)."""
        return family_of(self.kernel)

    @property
    def axis_names(self) -> tuple[str, ...]:
        return tuple(a for a, _ in self.axes)

    def axis(self, name: str) -> np.ndarray:
        """The values of an axis."""
        return np.asarray(dict(self.axes)[name])

    @property
    def section_state(self) -> str:
        """The Poincare section's state (the run's, or the family's default)."""
        if self.run.section_state is not None:
            return self.run.section_state
        return self.family.default_section(self.kernel)

    @property
    def spectra(self) -> tuple[str, ...]:
        if self.run.spectra is not None:
            return self.run.spectra
        return tuple(self.family.default_spectra(self.kernel))

    def inputs(self, values: Mapping[str, float]) -> dict[str, float]:
        """Builder inputs of one point: the fixed ones and the axis values."""
        d = dict(self.fixed)
        d.update({k: float(v) for k, v in values.items()})
        return d

    def params(self, values: Mapping[str, float]) -> np.ndarray:
        """The parameter vector of one point (raises ParameterError naming the point)."""
        try:
            return self.family.build_params(self.kernel, self.inputs(values),
                                            builder=self.builder)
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
        """Inverse of :meth:`to_dict` (e.g. from a JSON file).

        Raises
        ------
        ParameterError
            For anything that is not a valid definition (naming the field).
        """
        if not isinstance(d, Mapping):
            raise ParameterError(f"a sweep definition must be a JSON object, not {d!r:.60}")
        d = dict(d)
        fields = {f.name for f in dataclasses.fields(cls)}
        reject_unknown(d, sorted(fields), "a sweep definition")
        run_d = d.pop("run", {})
        if not isinstance(run_d, Mapping):
            raise ParameterError(f"run = {run_d!r:.60} is not a mapping of RunConfig fields")
        run_fields = sorted(f.name for f in dataclasses.fields(RunConfig))
        reject_unknown(run_d, run_fields, "RunConfig")
        try:
            run = RunConfig(**{k: (tuple(v) if k == "spectra" and v is not None else v)
                               for k, v in dict(run_d).items()})
            if "axes" not in d or "variant" not in d:
                raise ParameterError("a sweep definition needs 'variant' and 'axes'")
            axes = [(a, v) for a, v in d.pop("axes")]
            conv = ("directions", "seeds", "y0")
            return cls(axes=axes, run=run,
                       **{k: (tuple(v) if k in conv and v is not None else v)
                          for k, v in d.items()})
        except ParameterError:
            raise
        except (TypeError, ValueError, KeyError) as err:
            raise ParameterError(f"invalid sweep definition: {err}") from None

    def key(self) -> str:
        """A hash of the definition (name excluded)."""
        d = self.to_dict()
        d.pop("name")
        return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()[:16]


def continuation(
    variant: str | Kernel,
    along: str,
    values: Iterable[float],
    *,
    fixed: Mapping[str, float] | None = None,
    others: Mapping[str, Iterable[float]] | None = None,
    directions: Sequence[str] = ("up", "down"),
    seeds: Sequence[int] = (0,),
    start: str = "random",
    y0: Sequence[float] | None = None,
    builder: str | None = None,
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
