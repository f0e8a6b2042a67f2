"""Model families: the small hooks through which a model layer plugs into the runtime.

The runtime (``simulate``, sweeps, plots, results) knows a model only through its kernel: the
kernel contract and the kernel's ``METADATA`` (docs/ARCHITECTURE.md). What is specific to a
family of models -- how its parameters are built from the quantities a study varies, a good
default step, how a continuation carries the state from one sweep point to the next, which
per-point numbers are worth storing -- lives in a :class:`Family` object that the family's
layer registers under the name its kernels carry in ``METADATA["family"]``::

    from pipsym.plugins import Family, register_family

    class Jeffcott(Family):
        name = "jeffcott"
        def reductions(self, kernel, raw, p):
            return {**super().reductions(kernel, raw, p), "orbit_max": ...}

    register_family(Jeffcott())

A kernel with ``family = None`` (a user's Lorenz or Jeffcott kernel) runs with the generic
:class:`Family` below:

- parameters by name: ``METADATA["default_params"]`` overridden by a mapping; a missing name is
  an error naming it, a value outside ``METADATA["param_ranges"]`` an error naming the range;
- the initial state ``METADATA["default_state"]`` (or zeros); random starts uniform in
  ``[-1, 1]`` about it;
- a default RK4 step from the Jacobian at the initial state (30 % of RK4's stability radius
  2.6 over the spectral radius; for a driven system also at most 1/64 of the drive period);
- continuation keeps the state, and for a driven system (``METADATA["drive"]``) restarts at
  the same drive phase (:func:`carry_drive_phase`);
- reductions: extrema and means of every state and output, mean rates of the angle outputs,
  Poincare samples and spectra (computed by the sweep runtime for every family).

The hooks receive the kernel and plain float64 parameter vectors ``p`` (``PARAM_NAMES``
order), so they are safe to call in sweep workers.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from .kernels import Kernel
from .validation import ParameterError, as_float, fmt, reject_unknown

__all__ = [
    "Family",
    "carry_drive_phase",
    "drive_frequency",
    "family_of",
    "get_family",
    "kernel_metadata",
    "register_family",
]

_TWO_PI = 2.0 * math.pi
RK4_STABILITY_RADIUS = 2.6  # see pipsym.pip.steps: a half-disk inside RK4's stability region

_METADATA_DEFAULTS: dict[str, Any] = {
    "family": None,
    "param_set": None,
    "description": "",
    "default_params": {},
    "param_ranges": {},
    "default_state": None,
    "angle_states": [],
    "drive": None,
}


def kernel_metadata(kernel: Kernel) -> dict[str, Any]:
    """The kernel's ``METADATA`` with every key of the contract present (defaults filled in)."""
    meta = getattr(kernel, "metadata", None)
    if meta is None:
        meta = getattr(kernel.module, "METADATA", None)
    out = dict(_METADATA_DEFAULTS)
    out.update(dict(meta or {}))
    return out


def drive_frequency(kernel: Kernel, p: np.ndarray) -> float:
    """The drive frequency ``p[METADATA["drive"]["frequency"]]``, or 0 for an autonomous kernel."""
    drive = kernel_metadata(kernel)["drive"]
    if not drive:
        return 0.0
    return float(p[kernel.param_names.index(drive["frequency"])])


def carry_drive_phase(y: np.ndarray, t: float, omega_old: float, omega_new: float,
                      angles: tuple[int, ...] = (), rates: tuple[int, ...] = ()
                      ) -> tuple[np.ndarray, float]:
    """Restart a driven system at a new drive frequency without a jump of the drive phase.

    With the drive phase phi = omega_old t at the end of the previous point, the next point
    starts at tau_0 = (phi mod 2 pi) / omega_new, and every angle state that advances with the
    drive (``angles``) becomes psi - 2 pi floor(phi / 2 pi): the deviation psi - omega tau from
    the drive and sin/cos psi are unchanged, and the clock stays in [0, 2 pi / omega_new).
    Rate states of those angles (``rates``) keep their deviation from the drive:
    psi'_new = psi'_old - omega_old + omega_new. At omega_new = 0 the clock restarts at 0 and
    the angles become psi - phi (the deviation).
    """
    y0 = np.array(y, dtype=float)
    phi = omega_old * t
    if omega_new > 0.0:
        frac = phi - _TWO_PI * math.floor(phi / _TWO_PI)
        t0 = frac / omega_new
    else:
        frac, t0 = 0.0, 0.0
    for i in angles:
        y0[i] = (y[i] - phi) + frac
    for i in rates:
        y0[i] = (y[i] - omega_old) + omega_new
    return y0, t0


class Family:
    """The generic family: what the runtime does for a kernel whose family it does not know.

    Model layers subclass it and override what their models need (:mod:`pipsym.pip`).
    Every hook takes the kernel; parameter vectors ``p`` are float64 in ``PARAM_NAMES`` order.
    """

    name: str = "generic"
    builders: Mapping[str, tuple[str, ...]] = {"params": ()}
    """Builder name -> its keyword inputs (besides the kernel's parameter names)."""

    # -- parameters ---------------------------------------------------------------------------
    def default_builder(self, kernel: Kernel) -> str:
        """The builder used when a sweep names none."""
        return next(iter(self.builders))

    def sweep_inputs(self, kernel: Kernel, builder: str) -> tuple[str, ...]:
        """The names a sweep may vary or fix with this builder."""
        return (*self.builders[builder], *kernel.param_names)

    def build_params(self, kernel: Kernel, params: Any = None, *, builder: str | None = None,
                     strict: bool = False) -> np.ndarray:
        """The validated parameter vector from ``params`` (None: the defaults; a mapping by
        name over the defaults; or a full vector).

        Raises
        ------
        ParameterError
            Naming unknown or missing parameters, or values outside ``param_ranges``.
        """
        names = kernel.param_names
        meta = kernel_metadata(kernel)
        if params is None or isinstance(params, Mapping):
            values = {k: float(v) for k, v in dict(meta["default_params"]).items()}
            given = dict(params or {})
            reject_unknown(given, names, f"kernel {kernel.name!r}")
            values.update({k: as_float(k, v) for k, v in given.items()})
            missing = [n for n in names if n not in values]
            if missing:
                raise ParameterError(
                    f"missing parameter(s) {', '.join(missing)} for kernel {kernel.name!r}: "
                    "the kernel declares no default for them; pass them by name")
            p = np.array([values[n] for n in names], dtype=np.float64)
        else:
            try:
                p = np.array(params, dtype=np.float64)
            except (TypeError, ValueError) as err:
                raise ParameterError(f"parameters of kernel {kernel.name!r}: {err}") from None
            if p.shape != (len(names),):
                raise ParameterError(
                    f"parameter vector has shape {p.shape}, kernel {kernel.name!r} needs "
                    f"({len(names)},): ({', '.join(names)})")
        self.check_params(kernel, p)
        return p

    def check_params(self, kernel: Kernel, p: np.ndarray) -> None:
        """Finite values inside the declared ``param_ranges`` (inclusive; None = unbounded)."""
        ranges = kernel_metadata(kernel)["param_ranges"]
        for name, v in zip(kernel.param_names, p.tolist(), strict=True):
            lo, hi = (list(ranges.get(name) or (None, None)) + [None, None])[:2]
            lo = -math.inf if lo is None else float(lo)
            hi = math.inf if hi is None else float(hi)
            if not (math.isfinite(v) and lo <= v <= hi):
                raise ParameterError(
                    f"{name} = {fmt(v)} is out of range: allowed {fmt(lo)} <= {name} <= "
                    f"{fmt(hi)}" + (" (must be finite)" if not math.isfinite(v) else "")
                    + f" (kernel {kernel.name!r})")

    def params_dict(self, kernel: Kernel, p: np.ndarray) -> dict[str, float]:
        """Parameter name -> value."""
        return dict(zip(kernel.param_names, (float(v) for v in p), strict=True))

    # -- states and steps ---------------------------------------------------------------------
    def default_state(self, kernel: Kernel, p: np.ndarray) -> np.ndarray:
        """``METADATA["default_state"]``, or zeros."""
        y = kernel_metadata(kernel)["default_state"]
        return np.zeros(kernel.n_states) if y is None else np.array(y, dtype=float)

    def random_state(self, kernel: Kernel, p: np.ndarray, rng: np.random.Generator
                     ) -> np.ndarray:
        """The default state plus independent uniform offsets in [-1, 1]."""
        return self.default_state(kernel, p) + rng.uniform(-1.0, 1.0, kernel.n_states)

    def default_dt(self, kernel: Kernel, p: np.ndarray, y: np.ndarray | None = None) -> float:
        """30 % of RK4's stability limit 2.6 / rho(J) at ``y`` (default state), and at most
        1/64 of the drive period; 1e-2 for a kernel whose Jacobian vanishes there."""
        y = self.default_state(kernel, p) if y is None else np.asarray(y, dtype=float)
        jac = np.zeros((kernel.n_states, kernel.n_states))
        kernel.jac(0.0, np.ascontiguousarray(y, dtype=float), p, jac)
        rho = float(np.max(np.abs(np.linalg.eigvals(jac)))) if np.all(np.isfinite(jac)) else 0.0
        dt = 0.3 * RK4_STABILITY_RADIUS / rho if rho > 0 else 1e-2
        om = drive_frequency(kernel, p)
        if om > 0:
            dt = min(dt, _TWO_PI / om / 64.0)
        return dt

    def check_step(self, kernel: Kernel, p: np.ndarray, dt: float) -> None:
        """A positive finite step (model layers also check their stability limits)."""
        dt = as_float("dt", dt)
        if not (math.isfinite(dt) and dt > 0):
            raise ParameterError(f"dt = {fmt(dt)} is out of range: allowed 0 < dt < inf")

    def carry_state(self, kernel: Kernel, y: np.ndarray, t: float, p_old: np.ndarray,
                    p_new: np.ndarray) -> tuple[np.ndarray, float]:
        """The start of the next continuation point: the state, at the same drive phase."""
        meta = kernel_metadata(kernel)
        if not meta["drive"]:
            return np.array(y, dtype=float), 0.0
        names = kernel.state_names
        angles = tuple(names.index(a) for a in meta["drive"].get("angle_states", ()))
        return carry_drive_phase(y, t, drive_frequency(kernel, p_old),
                                 drive_frequency(kernel, p_new), angles)

    # -- sweeps -------------------------------------------------------------------------------
    def time_unit(self, kernel: Kernel, inputs: Mapping[str, float], p: np.ndarray) -> float:
        """The unit of a sweep's run lengths, in kernel time (1: the kernel's own time)."""
        return 1.0

    def frequency_unit(self, kernel: Kernel, inputs: Mapping[str, float], p: np.ndarray
                       ) -> float:
        """The unit of stored spectra frequencies (1: rad per unit kernel time)."""
        return 1.0

    def default_section(self, kernel: Kernel) -> str:
        """The state of the default Poincare section (the first of the second half of the
        states: the first velocity of a mechanical system)."""
        return kernel.state_names[kernel.n_states // 2]

    def default_spectra(self, kernel: Kernel) -> tuple[str, ...]:
        """States whose spectra a sweep stores by default: all."""
        return kernel.state_names

    def reduction_layout(self, kernel: Kernel) -> dict[str, tuple[tuple[str, ...],
                                                                  tuple[int, ...], str, Any]]:
        """Family-specific per-point variables: name -> (inner dims, shape, dtype, fill)."""
        return {}

    def reductions(self, kernel: Kernel, raw: Any, p: np.ndarray) -> dict[str, Any]:
        """Family-specific per-point numbers from a run (``pipsym.integrate.RawResult``)."""
        return {}

    def derived(self, ds: Any) -> Any:
        """Named variables added to a sweep dataset when it is opened (none here)."""
        return ds

    def store_notes(self, kernel: Kernel) -> dict[str, str]:
        """``units`` and ``notes`` attributes of a sweep store."""
        return {"units": "kernel time; spectra frequencies in rad per unit kernel time",
                "notes": ("done = 1 marks a finished point (others are fill values); "
                          "y_stats/out_stats = min, max, time mean over the observation window; "
                          "poincare = first Poincare samples of the window; clock = (t_start, "
                          "t_final, n_steps); elapsed = wall seconds (not reproducible)")}


_FAMILIES: dict[str, Family] = {}
GENERIC = Family()


def register_family(family: Family) -> Family:
    """Register a family under ``family.name`` (kernels name it in ``METADATA["family"]``)."""
    if not isinstance(family, Family):
        raise TypeError(f"{family!r} is not a pipsym.plugins.Family")
    _FAMILIES[family.name] = family
    return family


def get_family(name: str | None) -> Family:
    """The family registered as ``name`` (importing ``pipsym.<name>`` to register it if
    needed); the generic family for None or "generic"."""
    if name in (None, "generic"):
        return GENERIC
    if name not in _FAMILIES:
        try:
            importlib.import_module(f"pipsym.{name}")
        except ImportError:
            pass
    if name not in _FAMILIES:
        known = ", ".join(sorted(_FAMILIES)) or "none"
        raise ParameterError(f"family = {name!r} is not registered (registered: {known}); "
                             "import the layer that defines it first")
    return _FAMILIES[name]


def family_of(kernel: Kernel) -> Family:
    """The family of a kernel, from ``METADATA["family"]``."""
    return get_family(kernel_metadata(kernel)["family"])
