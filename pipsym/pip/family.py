"""The PIP family's hooks into the runtime (:class:`pipsym.plugins.Family`).

Kernels with ``METADATA["family"] == "pip"`` (``pip_viv``, ``pip_dry``, ``riser_viv`` and
their option variants) run with :data:`PIP`. ``METADATA["param_set"]`` names which groups the
kernel takes (``"pip_viv"``: 27, ``"pip_dry"``: 18, ``"riser_viv"``: 11).

- Parameters: :class:`pipsym.pip.Groups`, a mapping of groups, a vector, or (sweeps) the
  builder inputs of :func:`pipsym.pip.paper_groups` (``builder="paper"``) or
  :func:`pipsym.pip.single_riser_groups` (``builder="single_riser"``).
- Step: RK4 at 30 % of the contact stability limit (:func:`pipsym.pip.steps.default_dt`),
  checked against it.
- Carry: :func:`pipsym.pip.states.carry`; the ratio of time scales w_s_old / w_s_new is read
  from a natural frequency of a fixed physical mode (Omega_ld = w_ld / w_s, or Omega_lr for the
  riser alone).
- Run lengths of sweeps in riser periods 2 pi / w_lr (physical time: 2 pi St Ur in tau for
  Ur > 0, 2 pi / w_lr for the Ur = 0 convention w_s = 1); spectra in units of Omega_ld.
- Reductions per point: the mean whirl speed chi' (``mean_whirl``) and the maximum riser radial
  displacement over the decimated samples (``rr_max``); on opening a store, the named
  variables of :meth:`PipFamily.derived` (CF/IL amplitudes, contact fraction, Gamma_max / R_0,
  whirl ratio).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..kernels import Kernel
from ..plugins import Family, kernel_metadata, register_family
from ..validation import ParameterError, check_choice
from . import states
from .groups import Groups
from .steps import check_rk4_step, default_dt
from .tables import paper_groups, single_riser_groups, table1

__all__ = ["PIP", "PipFamily", "groups_of", "param_set"]

_T1 = table1()
W_LD, W_LR = _T1.w_ld, _T1.w_lr
_TWO_PI = 2.0 * math.pi
_BUILDER_DEFAULTS = {"Ur": 6.0, "St": 0.2}
_SPECTRUM_VARS = ("x_d", "y_d", "psi", "x_r", "y_r")


def param_set(kernel: Kernel) -> str:
    """``METADATA["param_set"]`` of a PIP-family kernel."""
    ps = kernel_metadata(kernel)["param_set"]
    if ps not in ("pip_viv", "pip_dry", "riser_viv"):
        raise ParameterError(f"kernel {kernel.name!r}: METADATA param_set = {ps!r} is not a PIP "
                             "parameter set: allowed 'pip_viv', 'pip_dry', 'riser_viv'")
    return ps


def groups_of(kernel: Kernel, p: np.ndarray) -> Groups:
    """The :class:`Groups` of a parameter vector of a PIP kernel."""
    return Groups.from_array(param_set(kernel), p)


def _w_s(inputs: Mapping[str, float]) -> float:
    Ur = float(inputs.get("Ur", _BUILDER_DEFAULTS["Ur"]))
    St = float(inputs.get("St", _BUILDER_DEFAULTS["St"]))
    return St * W_LR * Ur if Ur > 0 else 1.0


class PipFamily(Family):
    """The PIP model family (module docstring)."""

    name = "pip"
    builders = {
        "paper": ("Ur", "mu0", "drive", "gap_ratio", "eccentricity", "St", "R_ir"),
        "single_riser": ("Ur", "St"),
    }

    # -- parameters ---------------------------------------------------------------------------
    def sweep_inputs(self, kernel: Kernel, builder: str) -> tuple[str, ...]:
        if builder == "single_riser" and param_set(kernel) != "riser_viv":
            raise ParameterError(f"builder 'single_riser' builds 'riser_viv' groups, not "
                                 f"{kernel.name!r}")
        return super().sweep_inputs(kernel, builder)

    def build_params(self, kernel: Kernel, params: Any = None, *, builder: str | None = None,
                     strict: bool = False) -> np.ndarray:
        """The groups as a vector: from :class:`Groups`, a mapping of groups, a vector, None
        (Table 2 at Ur = 6), or with ``builder`` the builder's inputs (a mapping)."""
        ps = param_set(kernel)
        if builder is not None:
            check_choice("builder", builder, tuple(self.builders))
            kw = dict(params or {})
            if builder == "single_riser":
                return single_riser_groups(**kw, strict=strict).to_array()
            return paper_groups(ps, **kw, strict=strict).to_array()
        if params is None:
            return paper_groups(ps, strict=strict).to_array()
        if isinstance(params, Groups):
            if params.variant != ps:
                raise ParameterError(
                    f"the parameters are for variant {params.variant!r} but the kernel is "
                    f"{kernel.name!r} (needs {ps!r} groups; use Groups.to_variant)")
            return params.to_array()
        if isinstance(params, Mapping):
            return Groups(ps, dict(params)).to_array()
        return Groups.from_array(ps, np.asarray(params, dtype=float)).to_array()

    def check_params(self, kernel: Kernel, p: np.ndarray) -> None:
        groups_of(kernel, p)

    # -- states and steps ---------------------------------------------------------------------
    def default_state(self, kernel: Kernel, p: np.ndarray) -> np.ndarray:
        return states.default_state(kernel.state_names, groups_of(kernel, p))

    def random_state(self, kernel: Kernel, p: np.ndarray, rng: np.random.Generator
                     ) -> np.ndarray:
        return states.random_state(kernel.state_names, groups_of(kernel, p), rng)

    def default_dt(self, kernel: Kernel, p: np.ndarray, y: np.ndarray | None = None) -> float:
        return default_dt(groups_of(kernel, p))

    def check_step(self, kernel: Kernel, p: np.ndarray, dt: float) -> None:
        check_rk4_step(groups_of(kernel, p), dt)

    def carry_state(self, kernel: Kernel, y: np.ndarray, t: float, p_old: np.ndarray,
                    p_new: np.ndarray) -> tuple[np.ndarray, float]:
        names = kernel.param_names
        om = names.index("Omega_0") if "Omega_0" in names else None
        clock = names.index("Omega_ld") if "Omega_ld" in names else names.index("Omega_lr")
        ratio = float(p_new[clock] / p_old[clock])
        om_old = float(p_old[om]) if om is not None else 0.0
        om_new = float(p_new[om]) if om is not None else 0.0
        return states.carry(kernel.state_names, y, t, om_old, om_new, ratio)

    # -- sweeps -------------------------------------------------------------------------------
    def time_unit(self, kernel: Kernel, inputs: Mapping[str, float], p: np.ndarray) -> float:
        """One riser period 2 pi / w_lr (Table 1) in tau: 2 pi St Ur, or 2 pi / w_lr at
        Ur = 0."""
        return _TWO_PI * _w_s(inputs) / W_LR

    def frequency_unit(self, kernel: Kernel, inputs: Mapping[str, float], p: np.ndarray
                       ) -> float:
        """Omega_ld = w_ld / w_s at these inputs (a physical unit, the same at every Ur)."""
        return W_LD / _w_s(inputs)

    def default_section(self, kernel: Kernel) -> str:
        """The riser's cross-flow velocity dy_r (section dy_r = 0)."""
        return "dy_r"

    def default_spectra(self, kernel: Kernel) -> tuple[str, ...]:
        return tuple(s for s in _SPECTRUM_VARS if s in kernel.state_names)

    def reduction_layout(self, kernel: Kernel) -> dict[str, tuple]:
        return {"mean_whirl": ((), (), "f8", np.nan), "rr_max": ((), (), "f8", np.nan)}

    def reductions(self, kernel: Kernel, raw: Any, p: np.ndarray) -> dict[str, Any]:
        """``mean_whirl`` (mean chi' over the window, tau units) and ``rr_max`` (max |O_r|)."""
        out = {"mean_whirl": mean_angle_rate(kernel.output_names, raw, "chi"),
               "rr_max": math.nan}
        names = kernel.state_names
        if raw.t.size >= 16 and raw.status >= 0 and "x_r" in names:
            out["rr_max"] = float(np.max(np.hypot(raw.y[:, names.index("x_r")],
                                                  raw.y[:, names.index("y_r")])))
        return out

    def derived(self, ds: Any) -> Any:
        return add_derived(ds)

    def store_notes(self, kernel: Kernel) -> dict[str, str]:
        return {
            "units": ("tau = w_s t (dimensionless time); lengths in d_or; omega (spectrum, "
                      "peaks) in units of Omega_ld = w_ld / w_s; run lengths in riser periods "
                      "2 pi / w_lr"),
            "notes": ("done = 1 marks a finished point (others are fill values); mean_whirl = "
                      "mean chi' (tau units); y_stats/out_stats = min, max, time mean over the "
                      "observation window; rr_max = max |O_r| over the decimated samples; "
                      "poincare = first Poincare samples of the window; spectrum = single-sided"
                      " amplitude spectrum (Hann) of the first max_samples decimated samples, "
                      "psi as psi - Omega_0 tau, max over each omega cell; clock = (t_start, "
                      "t_final, n_steps); elapsed = wall seconds (not reproducible)"),
        }


def mean_angle_rate(output_names: tuple[str, ...], raw: Any, name: str) -> float:
    """Mean rate of an unwrapped angle output over the observed window (nan if absent)."""
    if name not in output_names:
        return math.nan
    idx = output_names.index(name)
    if idx not in raw.angle_index:
        return math.nan
    return float(raw.angle_rate[raw.angle_index.index(idx)])


def add_derived(ds: Any) -> Any:
    """Add named variables computed from the stored observers:

    ``cf_amplitude``, ``il_amplitude`` (half peak-to-peak of y_r, x_r over the window),
    ``contact_fraction`` (time mean of H(Delta)), ``gamma_max`` (max Gamma / R_0),
    ``whirl_ratio`` (mean chi' / Omega_0) and ``Omega_0`` (from ``groups``), where they apply.
    Points not done are NaN.
    """
    out = {}
    done = ds["done"] == 1
    st = ds["y_stats"]
    states_ = list(ds["state"].values)
    if "y_r" in states_:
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
    if "Omega_0" in params and "mean_whirl" in ds:
        om = ds["groups"].sel(param="Omega_0")
        out["Omega_0"] = om
        out["whirl_ratio"] = ds["mean_whirl"] / om.where(om > 0)
    new = {}
    for k, v in out.items():
        v = v.drop_vars([c for c in ("stat", "state", "output", "param") if c in v.coords])
        new[k] = v.where(done) if k != "Omega_0" else v
    return ds.assign(new)


PIP = register_family(PipFamily())
"""The registered PIP family."""
