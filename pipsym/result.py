"""``simulate()`` and its result object, in the style of ``scipy.integrate.solve_ivp``.

A :class:`SimulationResult` carries ``t``, ``y`` (states by row, like ``solve_ivp``),
``status``/``message``/``success``, the kernel's derived outputs by name (Gamma, chi', V_r,
f_n, H(Delta), ...), the in-loop observers (extrema, means, Poincare samples, switches), and
turns into an ``xarray.Dataset`` that saves and loads as NetCDF.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import analysis
from .integrate import RawResult, integrate
from .kernels import Kernel, load
from .params import Groups, ParameterError, base_variant, check_rk4_step, max_stable_rk4_step
from .params import paper_groups as _paper_groups

__all__ = ["SimulationResult", "default_state", "load_result", "simulate"]


def _as_groups(kernel: Kernel, groups: Groups | Mapping | np.ndarray | None) -> Groups:
    try:
        base = base_variant(kernel.name)
    except ParameterError:
        raise ParameterError(
            f"kernel {kernel.name!r} is not one of the paper's variants: pass Groups of the "
            f"variant it is built from, or run it with pipsym.integrate.integrate") from None
    if groups is None:
        return _paper_groups(base)
    if isinstance(groups, Groups):
        if groups.variant != base:
            raise ParameterError(
                f"the parameters are for variant {groups.variant!r} but the kernel is "
                f"{kernel.name!r} (needs {base!r} groups; use Groups.to_variant)")
        return groups
    if isinstance(groups, Mapping):
        return Groups(base, dict(groups))
    return Groups.from_array(base, np.asarray(groups, dtype=float))


def default_state(kernel: Kernel | str, groups: Groups) -> np.ndarray:
    """A reproducible start: drill string off-centre by half the gap, spinning at the drive
    speed, the wake variable at its limit-cycle amplitude 2, everything else at rest."""
    k = load(kernel)
    y = np.zeros(k.n_states)
    names = k.state_names
    d = groups.as_dict()
    if "x_d" in names:
        y[names.index("x_d")] = 0.5 * d["R_0"]
        y[names.index("dpsi")] = d["Omega_0"]
    if "q" in names:
        y[names.index("q")] = 2.0
    return y


@dataclass
class SimulationResult:
    """The result of :func:`simulate`.

    Attributes
    ----------
    t : ndarray, shape (n_points,)
        Sample times (dimensionless tau).
    y : ndarray, shape (n_states, n_points)
        States, one row per entry of ``state_names`` (as ``solve_ivp``).
    outputs : ndarray, shape (n_outputs, n_points)
        Derived quantities, one row per entry of ``output_names``.
    status : int
        0 reached the end, 1 stopped at a terminal event, -1 failed.
    message : str
        What happened (on failure: when and in which state).
    variant : str
        The kernel.
    params : dict
        The dimensionless groups of the run.
    raw : RawResult
        Everything the compiled loop returned (observers, counters).
    """

    t: np.ndarray
    y: np.ndarray
    outputs: np.ndarray
    status: int
    message: str
    variant: str
    state_names: tuple[str, ...]
    output_names: tuple[str, ...]
    event_names: tuple[str, ...]
    params: dict[str, float]
    raw: RawResult
    attrs: dict[str, Any] = field(default_factory=dict)

    # -- solve_ivp-like -------------------------------------------------------------------------
    @property
    def success(self) -> bool:
        """True unless the run failed."""
        return self.status >= 0

    @property
    def nfev(self) -> int:
        """Number of right-hand-side evaluations."""
        return int(self.raw.n_rhs)

    @property
    def t_events(self) -> dict[str, np.ndarray]:
        """Switch times by event name (contact onset/exit ``Delta``, stick/slip ``slip``)."""
        return {n: self.raw.event_t[self.raw.event_index == i]
                for i, n in enumerate(self.event_names)}

    def __getitem__(self, name: str) -> np.ndarray:
        """A state or output time series by name (``res["y_r"]``, ``res["v_r"]``)."""
        if name in self.state_names:
            return self.y[self.state_names.index(name)]
        if name in self.output_names:
            return self.outputs[self.output_names.index(name)]
        raise KeyError(f"{name!r} is neither a state ({', '.join(self.state_names)}) nor an "
                       f"output ({', '.join(self.output_names)})")

    def __repr__(self) -> str:
        return (f"SimulationResult(variant={self.variant!r}, status={self.status}, "
                f"n_points={self.t.size}, t=[{self.t[0] if self.t.size else np.nan:g}, "
                f"{self.t[-1] if self.t.size else np.nan:g}], message={self.message!r})")

    # -- derived quantities ---------------------------------------------------------------------
    @property
    def gamma_ratio(self) -> np.ndarray:
        """Gamma / R_0: 1 at contact (Fig. 5a)."""
        return self["Gamma"] / self.params["R_0"]

    @property
    def whirl_speed(self) -> np.ndarray:
        """Instantaneous whirl speed chi' (Fig. 9a)."""
        return self["dchi"]

    @property
    def slip_velocity(self) -> np.ndarray:
        """Tangential slip velocity v_r at the contact point (Figs. 9d, 10c)."""
        return self["v_r"]

    @property
    def contact(self) -> np.ndarray:
        """H(Delta): 1 in contact, 0 in free flight."""
        return self["contact"]

    @property
    def mean_whirl_speed(self) -> float:
        """(chi_end - chi_start) / window of the unwrapped whirl angle (Figs. 5b, 6a, 8a)."""
        idx = self.output_names.index("chi") if "chi" in self.output_names else None
        if idx is None or idx not in self.raw.angle_index:
            return float("nan")
        return float(self.raw.angle_rate[self.raw.angle_index.index(idx)])

    @property
    def contact_fraction(self) -> float:
        """Time fraction in contact over the observed window."""
        if "contact" not in self.output_names:
            return float("nan")
        return float(self.raw.out_mean[self.output_names.index("contact")])

    def amplitude(self, name: str) -> float:
        """Half the peak-to-peak excursion of a state over the observed window (from the
        in-loop extrema, so exact even when samples are decimated)."""
        if name in self.state_names:
            i = self.state_names.index(name)
            return 0.5 * float(self.raw.y_max[i] - self.raw.y_min[i])
        i = self.output_names.index(name)
        return 0.5 * float(self.raw.out_max[i] - self.raw.out_min[i])

    @property
    def cf_amplitude(self) -> float:
        """Cross-flow riser amplitude (y_r)."""
        return self.amplitude("y_r")

    @property
    def il_amplitude(self) -> float:
        """In-line riser amplitude (x_r, about its mean drag offset)."""
        return self.amplitude("x_r")

    def spectrum(self, name: str, t_min: float | None = None) -> analysis.Spectrum:
        """Amplitude spectrum of a state or output (angles: of its deviation from the drive,
        i.e. ``psi - Omega_0 tau`` for ``psi``)."""
        x = self[name]
        if name == "psi" and "Omega_0" in self.params:
            x = x - self.params["Omega_0"] * self.t
        sel = slice(None) if t_min is None else self.t >= t_min
        return analysis.spectrum(self.t[sel], x[sel])

    def regime(self) -> str:
        """Whirl regime from the mean whirl speed (see :func:`analysis.classify_whirl`)."""
        p = self.params
        return analysis.classify_whirl(self.mean_whirl_speed, p.get("Omega_0", 0.0),
                                       p["R_od"] / p["R_0"], self.contact_fraction)

    # -- data -----------------------------------------------------------------------------------
    def to_xarray(self):
        """An ``xarray.Dataset``: states and outputs over ``t``, observers as variables,
        parameters and status as attributes."""
        import xarray as xr

        data = {n: ("t", self.y[i]) for i, n in enumerate(self.state_names)}
        data.update({f"out_{n}": ("t", self.outputs[i]) for i, n in enumerate(self.output_names)})
        data["y_min"] = ("state", self.raw.y_min)
        data["y_max"] = ("state", self.raw.y_max)
        data["y_mean"] = ("state", self.raw.y_mean)
        if self.output_names:
            data["out_min"] = ("output", self.raw.out_min)
            data["out_max"] = ("output", self.raw.out_max)
            data["out_mean"] = ("output", self.raw.out_mean)
        data["poincare_t"] = ("poincare", self.raw.poincare_t)
        data["poincare_y"] = (("poincare", "state"), self.raw.poincare_y.reshape(-1, len(
            self.state_names)))
        data["event_t"] = ("event", self.raw.event_t)
        data["event_index"] = ("event", self.raw.event_index)
        coords = {"t": self.t, "state": list(self.state_names),
                  "output": list(self.output_names)}
        attrs = {
            "variant": self.variant, "status": int(self.status), "message": self.message,
            "params": json.dumps(self.params), "event_names": json.dumps(self.event_names),
            "angle_index": json.dumps(list(self.raw.angle_index)),
            "angle_rate": json.dumps(self.raw.angle_rate.tolist()),
            "t_window": json.dumps(list(self.raw.t_window)),
            "counters": json.dumps({k: int(getattr(self.raw, k)) for k in (
                "n_steps", "n_rejected", "n_rhs", "n_events", "n_located")}),
            "method": self.raw.method, "attrs": json.dumps(self.attrs, default=str),
        }
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def save(self, path: str | Path) -> Path:
        """Write the result as NetCDF (``.nc``); :func:`load_result` reads it back."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        self.to_xarray().to_netcdf(path, engine="netcdf4")
        return path


def load_result(path: str | Path) -> SimulationResult:
    """Read a result written by :meth:`SimulationResult.save`."""
    import xarray as xr

    with xr.open_dataset(path, engine="netcdf4") as ds:
        ds = ds.load()
    states = tuple(str(s) for s in ds["state"].values)
    outputs = tuple(str(s) for s in ds["output"].values)
    a = ds.attrs
    counters = json.loads(a["counters"])
    n_out = len(outputs)
    raw = RawResult(
        t=ds["t"].values, y=np.stack([ds[n].values for n in states], axis=1),
        out=np.stack([ds[f"out_{n}"].values for n in outputs], axis=1) if n_out else
        np.empty((ds["t"].size, 0)),
        angle=np.empty((ds["t"].size, 0)),
        y_min=ds["y_min"].values, y_max=ds["y_max"].values, y_mean=ds["y_mean"].values,
        out_min=ds["out_min"].values if n_out else np.empty(0),
        out_max=ds["out_max"].values if n_out else np.empty(0),
        out_mean=ds["out_mean"].values if n_out else np.empty(0),
        angle_index=tuple(json.loads(a["angle_index"])),
        angle_start=np.empty(0), angle_end=np.empty(0),
        angle_rate=np.asarray(json.loads(a["angle_rate"])),
        poincare_t=ds["poincare_t"].values, poincare_y=ds["poincare_y"].values,
        poincare_out=np.empty((0, n_out)),
        event_t=ds["event_t"].values, event_index=ds["event_index"].values,
        event_direction=np.empty(0), event_y=np.empty((0, len(states))),
        t_final=float(ds["t"].values[-1]) if ds["t"].size else float("nan"),
        y_final=np.array([ds[n].values[-1] for n in states]) if ds["t"].size else np.empty(0),
        t_window=tuple(json.loads(a["t_window"])),
        n_steps=counters["n_steps"], n_rejected=counters["n_rejected"],
        n_rhs=counters["n_rhs"], n_events=counters["n_events"], n_located=counters["n_located"],
        n_zeno=0, n_nudge_failed=0, n_samples_dropped=0, n_poincare_dropped=0,
        n_events_dropped=0, status=int(a["status"]), message=str(a["message"]),
        method=str(a["method"]),
    )
    return SimulationResult(
        t=raw.t, y=raw.y.T.copy(), outputs=raw.out.T.copy(), status=raw.status,
        message=raw.message, variant=str(a["variant"]), state_names=states,
        output_names=outputs, event_names=tuple(json.loads(a["event_names"])),
        params=json.loads(a["params"]), raw=raw, attrs=json.loads(a["attrs"]),
    )


def default_dt(groups: Groups) -> float:
    """RK4 step: 30 % of the stability limit of the stiffest (contact) mode."""
    return 0.3 * max_stable_rk4_step(groups)


def simulate(
    variant: str | Kernel = "pip_viv",
    groups: Groups | Mapping | np.ndarray | None = None,
    *,
    t_end: float = 500.0,
    t_start: float = 0.0,
    y0: np.ndarray | None = None,
    method: str = "rk4",
    dt: float | None = None,
    t_transient: float | None = None,
    dt_out: float | None = 0.05,
    **options: Any,
) -> SimulationResult:
    """Run one simulation of a kernel and return a :class:`SimulationResult`.

    Parameters
    ----------
    variant : str or Kernel
        ``"pip_viv"`` (default), ``"pip_dry"``, ``"riser_viv"``, an option variant, or a kernel
        loaded with :func:`pipsym.kernels.load` (e.g. a user-emitted module).
    groups : Groups, mapping or array, optional
        Dimensionless groups (default: :func:`pipsym.params.paper_groups` of the variant).
    t_end, t_start : float
        Time span (dimensionless tau).
    y0 : array, optional
        Initial state (default :func:`default_state`).
    method : {"rk4", "dopri5"}
        Fixed-step RK4 (the paper's) or adaptive Dormand-Prince 5(4) with event location.
    dt : float, optional
        RK4 step (default :func:`default_dt`); checked against the contact stability limit.
    t_transient : float, optional
        Observers (extrema, means, samples) start here.
    dt_out : float or None
        Sampling interval of the stored trajectory (None: every step).
    **options
        Passed to :func:`pipsym.integrate.integrate` (``rtol``, ``atol``, ``events``,
        ``poincare``, ``max_samples``, ``raise_on_failure`` ...).

    Returns
    -------
    SimulationResult

    Raises
    ------
    ParameterError
        For invalid groups, a step too large for the contact stiffness, or a bad state.
    """
    kernel = load(variant)
    g = _as_groups(kernel, groups)
    p = g.to_array()
    kernel.check_params(p)
    if method == "rk4":
        if dt is None:
            dt = default_dt(g)
        check_rk4_step(g, dt)
    y_init = default_state(kernel, g) if y0 is None else np.asarray(y0, dtype=float)
    try:
        y_init = kernel.check_state(y_init)
    except ValueError as err:
        raise ParameterError(str(err)) from None
    if not t_end > t_start:
        raise ParameterError(f"t_end = {t_end} must be greater than t_start = {t_start}")
    raw = integrate(kernel, y_init, p, (t_start, t_end), method=method, dt=dt,
                    t_transient=t_transient, dt_out=dt_out, **options)
    return SimulationResult(
        t=raw.t, y=raw.y.T, outputs=raw.out.T, status=raw.status, message=raw.message,
        variant=kernel.name, state_names=kernel.state_names, output_names=kernel.output_names,
        event_names=kernel.event_names, params=g.as_dict(), raw=raw,
        attrs={"method": method, "dt": dt, "t_transient": t_transient, "dt_out": dt_out},
    )
