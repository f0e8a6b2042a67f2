"""Plots of any kernel's runs and sweeps: one function per plot type, each returning a
matplotlib Figure.

Single runs (a :class:`pipsym.result.SimulationResult`): :func:`time_histories`,
:func:`phase_portrait`, :func:`spectra`. Sweeps (a dataset of :func:`pipsym.sweep.run_sweep`):
:func:`sweep_lines` (a per-point number over the swept axis, one line per direction and seed)
and :func:`bifurcation` (Poincare samples over the swept axis). Model layers add their own
(:mod:`pipsym.pip.plots`: whirl speed, axis trajectories, ...).
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from .result import SimulationResult

__all__ = [
    "bifurcation",
    "phase_portrait",
    "save_figure",
    "spectra",
    "sweep_lines",
    "time_histories",
]


def save_figure(fig: Figure, path: str | Path, dpi: int = 110) -> Path:
    """Save a figure as PNG (creating the folder) and close it; returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def _window(res: SimulationResult, t_min: float | None, t_max: float | None) -> np.ndarray:
    sel = np.ones(res.t.size, dtype=bool)
    if t_min is not None:
        sel &= res.t >= t_min
    if t_max is not None:
        sel &= res.t <= t_max
    return sel


def time_histories(res: SimulationResult, names: Sequence[str] = ("y_d", "y_r"),
                   t_min: float | None = None, t_max: float | None = None,
                   title: str | None = None) -> Figure:
    """Time histories of states or outputs on one axis (Figs. 9b, 10a-b, 11c)."""
    sel = _window(res, t_min, t_max)
    fig, ax = plt.subplots(figsize=(7, 3.2), constrained_layout=True)
    for n in names:
        ax.plot(res.t[sel], res[n][sel], lw=1, label=n)
    ax.set_xlabel(r"$\tau$")
    ax.legend(loc="upper right", ncol=len(names))
    ax.set_title(title or ", ".join(names))
    return fig


def spectra(res: SimulationResult, names: Sequence[str] = ("psi",), t_min: float | None = None,
            marks: dict[str, float] | None = None, omega_max: float | None = None,
            unit: str | float = 1.0) -> Figure:
    """Amplitude spectra with vertical marks at named frequencies (e.g. Omega_c,
    Omega_bw +- Omega_c; Fig. 13). The frequency axis is in units of ``unit`` (a parameter
    name, e.g. ``"Omega_ld"`` as in the paper's figures, or a number; default 1)."""
    wl = res.params[unit] if isinstance(unit, str) else float(unit)
    fig, axs = plt.subplots(len(names), 1, figsize=(7, 2.6 * len(names)), squeeze=False,
                            constrained_layout=True)
    for ax, n in zip(axs[:, 0], names, strict=True):
        s = res.spectrum(n, t_min=t_min)
        keep = s.omega <= (omega_max if omega_max is not None else s.omega[-1])
        ax.semilogy(s.omega[keep] / wl, s.amplitude[keep] + 1e-16, lw=0.8)
        for label, w in (marks or {}).items():
            ax.axvline(abs(w) / wl, color="r", lw=0.7, ls=":")
            ax.text(abs(w) / wl, ax.get_ylim()[1], label, rotation=90, va="top", fontsize=7)
        ax.set_ylabel(f"|{n}|")
    axs[-1, 0].set_xlabel(r"$\omega$" + (f" / {unit}" if isinstance(unit, str) else ""))
    return fig


def phase_portrait(res: SimulationResult, x: str, y: str, t_min: float | None = None,
                   t_max: float | None = None, title: str | None = None) -> Figure:
    """One state or output against another (a phase portrait or an orbit)."""
    sel = _window(res, t_min, t_max)
    fig, ax = plt.subplots(figsize=(4.5, 4.2), constrained_layout=True)
    ax.plot(res[x][sel], res[y][sel], lw=0.6, color="k")
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    ax.set_title(title or f"{y} over {x}")
    return fig


def _lines(ds, axis: str):
    """(label, selection) of every line of a sweep dataset: each combination of the point
    dimensions (direction, seed, other axes) other than ``axis``."""
    lead = [d for d in ds["done"].dims if d != axis]
    for combo in itertools.product(*(ds[d].values for d in lead)):
        sel = dict(zip(lead, combo, strict=True))
        yield ", ".join(f"{k}={v}" for k, v in sel.items()), sel


def sweep_lines(ds, var: str, *, axis: str | None = None, state: str | None = None,
                stat: str = "max", title: str | None = None) -> Figure:
    """A per-point number over the swept axis, one line per direction, seed and other axis.

    ``var`` is a variable of the dataset: a scalar per point (``rr_max``, ``cf_amplitude``),
    or ``y_stats`` / ``out_stats`` with ``state`` (a state or output name) and ``stat``
    (``"min"``, ``"max"``, ``"mean"``). ``axis`` defaults to the last dimension (the
    continuation axis).
    """
    axis = axis or ds["done"].dims[-1]
    da = ds[var]
    if var in ("y_stats", "out_stats"):
        key = "state" if var == "y_stats" else "output"
        da = da.sel(stat=stat, **{key: state})
    fig, ax = plt.subplots(figsize=(7, 3.6), constrained_layout=True)
    for label, sel in _lines(ds, axis):
        ax.plot(ds[axis].values, np.asarray(da.sel(sel).values, dtype=float), marker=".",
                lw=1.0, label=label)
    ax.set_xlabel(axis)
    ax.set_ylabel(var if state is None else f"{stat} {state}")
    ax.legend(fontsize=7)
    ax.set_title(title or ds.attrs.get("title", ""))
    return fig


def bifurcation(ds, state: str, *, axis: str | None = None, title: str | None = None
                ) -> Figure:
    """Poincare samples of ``state`` over the swept axis (a bifurcation diagram)."""
    axis = axis or ds["done"].dims[-1]
    fig, ax = plt.subplots(figsize=(7, 3.6), constrained_layout=True)
    for label, sel in _lines(ds, axis):
        pc = np.asarray(ds["poincare"].sel(state=state).sel(sel).values, dtype=float)
        xs = np.repeat(ds[axis].values[:, None], pc.shape[-1], axis=1)
        ax.scatter(xs.ravel(), pc.ravel(), s=2, linewidths=0, label=label)
    ax.set_xlabel(axis)
    ax.set_ylabel(f"{state} (Poincare)")
    ax.legend(fontsize=7, markerscale=4)
    ax.set_title(title or ds.attrs.get("title", ""))
    return fig
