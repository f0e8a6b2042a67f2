"""``simulate()`` and its result object, in the style of ``scipy.integrate.solve_ivp``.

A :class:`SimulationResult` carries ``t``, ``y`` (states by row, like ``solve_ivp``),
``status``/``message``/``success``, the kernel's derived outputs by name, the in-loop observers
(extrema, means, mean rates of angle outputs, Poincare samples, switches), and turns into an
``xarray.Dataset`` that saves and loads as NetCDF. It knows no model: ``simulate`` asks the
kernel's family (:mod:`pipsym.plugins`) for the parameters, the initial state and the step, and
model layers add their own quantities (e.g. :mod:`pipsym.pip.measures`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import analysis
from .integrate import RawResult, integrate
from .kernels import Kernel, load
from .plugins import family_of, kernel_metadata
from .validation import ParameterError, check_real

__all__ = ["SimulationResult", "load_result", "simulate"]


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
        The parameters of the run, by name.
    raw : RawResult
        Everything the compiled loop returned (observers, counters).
    metadata : dict
        The kernel's ``METADATA`` (family, drive, angle states, ...).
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
    metadata: dict[str, Any] = field(default_factory=dict)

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

    # -- observers ------------------------------------------------------------------------------
    def _observed(self, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
        if name in self.state_names:
            i = self.state_names.index(name)
            return self.raw.y_min, self.raw.y_max, self.raw.y_mean, i
        if name in self.output_names:
            i = self.output_names.index(name)
            return self.raw.out_min, self.raw.out_max, self.raw.out_mean, i
        raise KeyError(f"{name!r} is neither a state ({', '.join(self.state_names)}) nor an "
                       f"output ({', '.join(self.output_names)})")

    def mean(self, name: str) -> float:
        """Time mean of a state or output over the observed window (in-loop, exact even when
        samples are decimated)."""
        _, _, mean, i = self._observed(name)
        return float(mean[i])

    def angle_rate(self, name: str) -> float:
        """Mean rate (end - start) / window of an unwrapped angle output (``ANGLE_OUTPUTS``)."""
        if name not in self.output_names:
            raise KeyError(f"{name!r} is not an output ({', '.join(self.output_names)})")
        idx = self.output_names.index(name)
        if idx not in self.raw.angle_index:
            raise KeyError(f"{name!r} is not an angle output of the kernel")
        return float(self.raw.angle_rate[self.raw.angle_index.index(idx)])

    def amplitude(self, name: str) -> float:
        """Half the peak-to-peak excursion of a state or output over the observed window (from
        the in-loop extrema, so exact even when samples are decimated)."""
        lo, hi, _, i = self._observed(name)
        return 0.5 * float(hi[i] - lo[i])

    def spectrum(self, name: str, t_min: float | None = None) -> analysis.Spectrum:
        """Amplitude spectrum of a state or output; an angle state that advances with the drive
        (``METADATA["drive"]``) is taken as its deviation from it (``psi - Omega_0 tau``)."""
        x = self[name]
        drive = self.metadata.get("drive") or {}
        if name in drive.get("angle_states", ()) and drive.get("frequency") in self.params:
            x = x - self.params[drive["frequency"]] * self.t
        sel = slice(None) if t_min is None else self.t >= t_min
        return analysis.spectrum(self.t[sel], x[sel])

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
            "metadata": json.dumps(self.metadata, default=str),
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
        metadata=json.loads(a.get("metadata", "{}")),
    )


def simulate(
    variant: str | Kernel = "pip_viv",
    params: Any = None,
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
    variant : str, Path or Kernel
        A shipped kernel (``"pip_viv"``, ``"pip_dry"``, ``"riser_viv"``, an option variant), the
        path of a kernel module, or a kernel loaded with :func:`pipsym.kernels.load`.
    params : optional
        Whatever the kernel's family builds parameters from (:mod:`pipsym.plugins`): for any
        kernel a mapping by name over ``METADATA["default_params"]`` or a full vector; for the
        PIP kernels also :class:`pipsym.pip.Groups` (default: ``paper_groups``).
    t_end, t_start : float
        Time span (kernel time; tau for the PIP kernels).
    y0 : array, optional
        Initial state (default: the family's ``default_state``).
    method : {"rk4", "dopri5"}
        Fixed-step RK4 or adaptive Dormand-Prince 5(4) with event location.
    dt : float, optional
        RK4 step (default: the family's ``default_dt``, e.g. 30 % of the PIP contact stability
        limit); checked by the family's ``check_step``.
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
        For invalid parameters (named, with the allowed range), a step too large for the
        kernel's stiffness, a bad state or time span.
    """
    kernel = load(variant)
    family = family_of(kernel)
    p = family.build_params(kernel, params)
    kernel.check_params(p)
    t_start = check_real("t_start", t_start)
    t_end = check_real("t_end", t_end)
    if not t_end > t_start:
        raise ParameterError(f"t_end = {t_end} must be greater than t_start = {t_start}")
    y_init = family.default_state(kernel, p) if y0 is None else np.asarray(y0, dtype=float)
    try:
        y_init = kernel.check_state(y_init)
    except ValueError as err:
        raise ParameterError(str(err)) from None
    if method == "rk4":
        if dt is None:
            dt = family.default_dt(kernel, p)
        family.check_step(kernel, p, dt)
    raw = integrate(kernel, y_init, p, (t_start, t_end), method=method, dt=dt,
                    t_transient=t_transient, dt_out=dt_out, **options)
    return SimulationResult(
        t=raw.t, y=raw.y.T, outputs=raw.out.T, status=raw.status, message=raw.message,
        variant=kernel.name, state_names=kernel.state_names, output_names=kernel.output_names,
        event_names=kernel.event_names, params=family.params_dict(kernel, p), raw=raw,
        attrs={"method": method, "dt": dt, "t_transient": t_transient, "dt_out": dt_out},
        metadata=kernel_metadata(kernel),
    )
