"""Single-run figures: one function per figure type, each returning a matplotlib Figure.

The functions take a :class:`pipsym.result.SimulationResult` (and optional axes) and draw in
the paper's conventions: whirl speed normalized by Omega_0 with forward/backward shading
(Fig. 9a), absolute and relative axis trajectories (Figs. 7, 9e-g, 10d-f, 11a, 15, 17), the
phase trajectory of Fig. 11b, slip velocity (Figs. 9d, 10c) and spectra (Fig. 13).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from .result import SimulationResult

__all__ = [
    "axis_trajectories",
    "save_figure",
    "phase_trajectory",
    "slip_velocity",
    "spectra",
    "time_histories",
    "whirl_speed",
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


def whirl_speed(res: SimulationResult, t_min: float | None = None,
                t_max: float | None = None) -> Figure:
    """chi'/Omega_0 with forward (chi' > 0, green) and backward (blue) shading and the mean
    whirl speed in red (Fig. 9a)."""
    sel = _window(res, t_min, t_max)
    t = res.t[sel]
    w0 = res.params["Omega_0"]
    r = res.whirl_speed[sel] / w0
    fig, ax = plt.subplots(figsize=(7, 3.2), constrained_layout=True)
    ax.fill_between(t, -1e9, 1e9, where=r > 0, color="#c8f0c8", lw=0, label="FW")
    ax.fill_between(t, -1e9, 1e9, where=r < 0, color="#c8dcf5", lw=0, label="BW")
    ax.plot(t, r, color="k", lw=0.8)
    ax.axhline(res.mean_whirl_speed / w0, color="r", lw=1.2, label="mean")
    lim = np.nanpercentile(np.abs(r), 99.5) * 1.1 if r.size else 1
    ax.set_ylim(-lim, lim)
    ax.set_xlabel(r"$\tau$")
    ax.set_ylabel(r"$\chi'/\Omega_0$")
    ax.legend(loc="upper right", ncol=3)
    return fig


def slip_velocity(res: SimulationResult, t_min: float | None = None,
                  t_max: float | None = None) -> Figure:
    """Tangential slip velocity v_r at the contact, with the stick band |v_r| <= v_st (Figs.
    9d, 10c)."""
    sel = _window(res, t_min, t_max)
    fig, ax = plt.subplots(figsize=(7, 3.2), constrained_layout=True)
    v = res.slip_velocity[sel]
    in_contact = res.contact[sel] > 0.5
    ax.plot(res.t[sel], np.where(in_contact, v, np.nan), lw=0.8, color="k")
    vst = res.params["v_st"]
    ax.axhspan(-vst, vst, color="orange", alpha=0.4, label=r"stick $|v_r|\leq v_{st}$")
    ax.set_xlabel(r"$\tau$")
    ax.set_ylabel(r"$v_r$ (in contact)")
    ax.legend(loc="upper right")
    return fig


def axis_trajectories(res: SimulationResult, t_min: float | None = None,
                      t_max: float | None = None, title: str | None = None) -> Figure:
    """Absolute axis trajectories of riser and drill string and the relative trajectory of the
    drill string inside the clearance circle (Figs. 7, 9e-g, 10d-f, 15, 17)."""
    sel = _window(res, t_min, t_max)
    fig, axs = plt.subplots(1, 3, figsize=(11, 3.8), constrained_layout=True)
    axs[0].plot(res["x_r"][sel], res["y_r"][sel], color="k", lw=0.6)
    axs[0].set_title("riser")
    axs[1].plot(res["x_d"][sel], res["y_d"][sel], color="g", lw=0.6)
    axs[1].set_title("drill string")
    dx = res["x_d"][sel] - res["x_r"][sel]
    dy = res["y_d"][sel] - res["y_r"][sel]
    R0 = res.params["R_0"]
    th = np.linspace(0, 2 * np.pi, 200)
    axs[2].plot(R0 * np.cos(th), R0 * np.sin(th), color="0.6", ls="--", lw=1, label="$R_0$")
    axs[2].plot(dx, dy, color="g", lw=0.6)
    axs[2].set_title("drill string relative to riser")
    axs[2].legend(loc="upper right")
    for ax, (xl, yl) in zip(axs, [("$x_r$", "$y_r$"), ("$x_d$", "$y_d$"),
                                  ("$x_d-x_r$", "$y_d-y_r$")], strict=True):
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.set_aspect("equal", adjustable="datalim")
    if title:
        fig.suptitle(title)
    return fig


def phase_trajectory(res: SimulationResult, t_min: float | None = None,
                     t_max: float | None = None) -> Figure:
    """The drill string's relative position against its torsional rate Theta' = psi' -
    Omega_0 (Fig. 11b)."""
    sel = _window(res, t_min, t_max)
    fig = plt.figure(figsize=(6, 5), constrained_layout=True)
    ax = fig.add_subplot(projection="3d")
    ax.plot(res["x_d"][sel] - res["x_r"][sel], res["y_d"][sel] - res["y_r"][sel],
            res["dpsi"][sel] - res.params["Omega_0"], lw=0.5, color="g")
    ax.set_xlabel("$x_d-x_r$")
    ax.set_ylabel("$y_d-y_r$")
    ax.set_zlabel(r"$\Theta'_d$")
    return fig


def spectra(res: SimulationResult, names: Sequence[str] = ("psi",), t_min: float | None = None,
            marks: dict[str, float] | None = None, omega_max: float | None = None) -> Figure:
    """Amplitude spectra (frequency axis in units of Omega_ld, as the paper's figures), with
    vertical marks at named frequencies (e.g. Omega_c, Omega_bw +- Omega_c; Fig. 13)."""
    wl = res.params.get("Omega_ld", 1.0)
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
    axs[-1, 0].set_xlabel(r"$\Omega/\Omega_{ld}$")
    return fig
