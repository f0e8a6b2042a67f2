"""Single-run plots in the PIP paper's conventions: whirl speed normalized by Omega_0 with
forward/backward shading (Fig. 9a), absolute and relative axis trajectories (Figs. 7, 9e-g,
10d-f, 11a, 15, 17), the phase trajectory of Fig. 11b and the slip velocity (Figs. 9d, 10c).
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from ..plots import _window
from ..result import SimulationResult
from .measures import contact, mean_whirl_speed
from .measures import slip_velocity as _slip
from .measures import whirl_speed as _whirl

__all__ = ["axis_trajectories", "phase_trajectory", "slip_velocity", "whirl_speed"]


def whirl_speed(res: SimulationResult, t_min: float | None = None,
                t_max: float | None = None) -> Figure:
    """chi'/Omega_0 with forward (chi' > 0, green) and backward (blue) shading and the mean
    whirl speed in red (Fig. 9a)."""
    sel = _window(res, t_min, t_max)
    t = res.t[sel]
    w0 = res.params["Omega_0"]
    r = _whirl(res)[sel] / w0
    fig, ax = plt.subplots(figsize=(7, 3.2), constrained_layout=True)
    ax.fill_between(t, -1e9, 1e9, where=r > 0, color="#c8f0c8", lw=0, label="FW")
    ax.fill_between(t, -1e9, 1e9, where=r < 0, color="#c8dcf5", lw=0, label="BW")
    ax.plot(t, r, color="k", lw=0.8)
    ax.axhline(mean_whirl_speed(res) / w0, color="r", lw=1.2, label="mean")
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
    v = _slip(res)[sel]
    in_contact = contact(res)[sel] > 0.5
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
