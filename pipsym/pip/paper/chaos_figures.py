"""Figures the paper does not have (issue 10): lambda_1 along the Fig. 8 sweep and a 2-D map.

``lyap8``
    The drive sweep of Fig. 8 (Ur = 6, mu0 = 0.2, up and down) with the chaos reductions of
    :mod:`pipsym.dynamics.chaos` per point: (a) the bifurcation diagram (x_r at dy_r = 0
    upward), (b) lambda_1 with its blocked error bar, (c) the 0-1 test K of x_r sampled every
    quarter riser period. The whole sweep runs with DOPRI5 (rtol 1e-8, located switches), not
    with the paper's RK4: at the default RK4 step the stick band is not resolved and the
    tangent dynamics are wrong in regions II and III (lambda_1 ~ 11 at Omega_0 = 5 Omega_ld,
    see :mod:`pipsym.dynamics.chaos`).
``lyap_map``
    lambda_1 over (Omega_0 / Omega_ld, mu0) at Ur = 6, continuation up the drive for each mu0
    (a grid sweep: distributed over local processes or Dask like any sweep).

Run lengths (riser periods): quick 10 transient + 10 window, full 30 + 30 (Fig. 8's) on Fig.
8's grid of drive speeds (:func:`pipsym.pip.paper.sweeps.drive_grid`: 200 speeds up and
down, about 5 CPU seconds per point); the map uses 10 + 10 and 30 x 6 points (quick 12 x 4).
lambda_1 is in units of the dimensionless time tau = w_s t.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ...plots import save_figure
from ...sweep import RunConfig, Sweep, continuation, grid
from .sweeps import OMEGA_C, drive_grid

__all__ = ["lyap8_sweeps", "lyap_map_sweeps", "plot_lyap8", "plot_lyap_map"]

_CHAOS = {"lyapunov": 1, "zero_one": "x_r", "method": "dopri5", "rtol": 1e-8, "atol": 1e-10}
"""The tangent vector in DOPRI5's step-size control (``pipsym.lyapunov``'s default): with the
state's control only, lambda_1 in region II differs by more than its error bar (0.34 against
0.22 at Omega_0 = 3 Omega_ld, benchmarks/results/chaos_sweep.md); the control costs 1.2-1.4
times the steps, and lambda_1 over half the window 2.0 times the plain sweep."""
_OPTIONS = {"rtol": 1e-8, "atol": 1e-10}
_REGION_II = (1.925, 3.675)
"""Fig. 8's region II over Omega_0 / Omega_ld as the sweep finds it (claim C4: [1.95, 3.65])."""


def _q(quick: bool) -> str:
    return "_quick" if quick else ""


def _run(periods: float) -> RunConfig:
    return RunConfig(transient=periods, window=periods, method="dopri5", options=_OPTIONS,
                     poincare="section", spectra=(), chaos=_CHAOS)


def lyap8_sweeps(quick: bool = False) -> dict[str, Sweep]:
    """The Fig. 8 drive sweep with lambda_1 and K per point."""
    s = continuation("pip_viv", "drive", drive_grid(quick), fixed={"Ur": 6.0, "mu0": 0.2},
                     run=_run(10.0 if quick else 30.0), name=f"lyap8{_q(quick)}")
    return {s.name: s}


def lyap_map_sweeps(quick: bool = False) -> dict[str, Sweep]:
    """lambda_1 over (drive, mu0) at Ur = 6."""
    drives = np.round(np.linspace(0.5, 6.0, 12) if quick else np.linspace(0.2, 6.0, 30), 6)
    mus = np.round(np.linspace(0.05, 0.3, 4 if quick else 6), 6)
    s = grid("pip_viv", {"mu0": mus, "drive": drives}, along="drive", fixed={"Ur": 6.0},
             directions=("up",), run=_run(10.0), name=f"lyap_map{_q(quick)}")
    return {s.name: s}


def _line(ds: Any, direction: str) -> Any:
    x = ds.sel(direction=direction)
    return x.isel(seed=0) if "seed" in x.dims else x


def plot_lyap8(ds: Any) -> Any:
    """(a) bifurcation diagram, (b) lambda_1 +- stderr, (c) 0-1 K over the drive."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    drive = ds["drive"].values
    for d in ds["direction"].values:
        x = _line(ds, d)
        up = d == "up"
        pc = x["poincare"].sel(state="x_r").values
        dd = np.repeat(drive[:, None], pc.shape[1], axis=1)
        ax[0].scatter(dd.ravel(), pc.ravel(), s=1.0, color="k" if up else "tab:gray",
                      alpha=0.6 if up else 0.35, linewidths=0)
        lam = x["lyapunov"].sel(exponent=1).values
        err = x["lyapunov_stderr"].sel(exponent=1).values
        shift = 0.0 if up else 0.015 * (drive.max() - drive.min())
        ax[1].errorbar(drive + shift, lam, yerr=err, fmt="o" if up else "s", ms=3, lw=0.8,
                       color="tab:red" if up else "salmon", label=f"$\\lambda_1$ ({d})")
        ax[2].plot(drive, x["zero_one_K"].values, "o-" if up else "s--", ms=3, lw=0.8,
                   color="tab:blue" if up else "lightsteelblue", label=f"K ({d})")
    ax[0].set_ylabel(r"$x_r$ at $\dot y_r = 0$")
    ax[0].set_title("(a) bifurcation diagram (black up, grey down)", fontsize=9)
    ax[1].axhline(0.0, color="0.5", lw=0.6)
    ax[1].set_ylabel(r"$\lambda_1$ (per unit $\tau$)")
    ax[1].set_title(r"(b) largest Lyapunov exponent over the first half of each window "
                    r"(variational, DOPRI5, $\pm$ blocked standard error)", fontsize=9)
    ax[1].legend(fontsize=7)
    if not np.any(np.isfinite(ds["zero_one_K"].values)):
        ax[2].text(0.5, 0.5, "K needs >= 100 samples at a quarter riser period: windows of "
                   ">= 25 riser periods (the full sweep)", transform=ax[2].transAxes,
                   ha="center", fontsize=8, color="0.4")
    ax[2].set_ylim(-0.3, 1.1)
    ax[2].set_ylabel("0-1 test K")
    ax[2].set_title(r"(c) 0-1 test of $x_r$ sampled every quarter riser period", fontsize=9)
    ax[2].legend(fontsize=7)
    for a in ax:
        a.axvline(OMEGA_C, color="k", ls=":", lw=0.8)
        a.axvspan(*_REGION_II, color="tab:orange", alpha=0.08, lw=0)
    for name, x0 in (("I", 0.5 * _REGION_II[0]), ("II", sum(_REGION_II) / 2),
                     ("III", _REGION_II[1] + 0.5)):
        ax[0].text(x0, 0.97, name, transform=ax[0].get_xaxis_transform(), ha="center",
                   va="top", fontsize=9, color="0.3")
    ax[2].set_xlabel(r"$\Omega_0/\Omega_{ld}$  (dotted: $\Omega_c$)")
    fig.suptitle(r"Fig. 8 sweep ($U_r = 6$, $\mu_0 = 0.2$) with $\lambda_1$ and K", fontsize=10)
    fig.tight_layout()
    return fig


def plot_lyap_map(ds: Any) -> Any:
    """lambda_1 over (drive, mu0) as a colour map (grey: failed points)."""
    import matplotlib.pyplot as plt

    x = _line(ds, "up")
    lam = x["lyapunov"].sel(exponent=1).transpose("mu0", "drive").values
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.set_facecolor("0.8")
    vmax = float(np.nanmax(np.abs(lam))) if np.any(np.isfinite(lam)) else 1.0
    m = ax.pcolormesh(x["drive"].values, x["mu0"].values, lam, cmap="RdBu_r", vmin=-vmax,
                      vmax=vmax, shading="nearest")
    fig.colorbar(m, ax=ax, label=r"$\lambda_1$ (per unit $\tau$)")
    err = x["lyapunov_stderr"].sel(exponent=1).transpose("mu0", "drive").values
    dd, mm = np.meshgrid(x["drive"].values, x["mu0"].values)
    chaotic = np.isfinite(lam) & (lam - 2.0 * err > 0.0)
    ax.plot(dd[chaotic], mm[chaotic], "k.", ms=3, label=r"$\lambda_1 > 2$ stderr")
    if np.any(chaotic):
        ax.legend(fontsize=7, loc="upper right")
    ax.axvline(OMEGA_C, color="k", ls=":", lw=0.8)
    ax.set_xlabel(r"$\Omega_0/\Omega_{ld}$  (dotted: $\Omega_c$)")
    ax.set_ylabel(r"$\mu_0$")
    ax.set_title(r"$\lambda_1$ at $U_r = 6$ (continuation up the drive for each $\mu_0$)",
                 fontsize=10)
    fig.tight_layout()
    return fig


def plot_lyap8_files(data: Any, out: Path, quick: bool) -> list[Path]:
    """The registry's plot hook of ``lyap8``."""
    return [save_figure(plot_lyap8(data[f"lyap8{_q(quick)}"]), out / "lyap8.png")]


def plot_lyap_map_files(data: Any, out: Path, quick: bool) -> list[Path]:
    """The registry's plot hook of ``lyap_map``."""
    return [save_figure(plot_lyap_map(data[f"lyap_map{_q(quick)}"]), out / "lyap_map.png")]
