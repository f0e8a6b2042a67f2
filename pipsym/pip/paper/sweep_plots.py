"""Plots of the paper's sweep figures (Figs. 5, 6, 8, 12, 14, 16 and the wake investigation).

Each function takes sweep datasets (:func:`pipsym.sweep.open_sweep`) and returns a
:class:`matplotlib.figure.Figure`; none of them runs anything.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from .sweeps import OMEGA_C, lockin_range, whirl_class

__all__ = ["plot_drive_sweep", "plot_fig5", "plot_ur_sweep", "plot_waterfall", "plot_wake"]


def _fig(rows: int, cols: int, size: tuple[float, float]):
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False)
    return fig, axes


_COLORS = {"forward": "tab:red", "backward": "tab:blue", "mixed": "0.55"}


def plot_fig5(ds) -> Any:
    """Fig. 5 (Ur = 0, mu0 = 0.02): (a) Gamma/R_0, (b) mean whirl speed chi', (c) the riser's
    maximum radial displacement R_r,max, (d) the bifurcation diagram of x_r (stroboscopic at the
    drive period), over the drive speed, for every seed and both sweep directions."""
    fig, ax = _fig(2, 2, (11, 8))
    drive = ds["drive"].values
    gap = float(ds["groups"].sel(param="R_od").values.flat[0]
                / ds["groups"].sel(param="R_0").values.flat[0])
    om_ld = float(ds["groups"].sel(param="Omega_ld").values.flat[0])
    for d in ds["direction"].values:
        for sd in ds["seed"].values:
            x = ds.sel(direction=d, seed=sd)
            ratio = x["whirl_ratio"].values
            cls = whirl_class(ratio, gap)
            col = [_COLORS[c] for c in cls]
            mk = "o" if d == "up" else "s"
            ax[0, 0].scatter(drive, x["gamma_max"].values, c=col, s=10, marker=mk, alpha=0.7)
            ax[0, 1].scatter(drive, x["mean_whirl"].values / om_ld, c=col, s=10, marker=mk,
                             alpha=0.7)
            ax[1, 0].plot(drive, x["rr_max"].values, marker=mk, ms=3, lw=0.8,
                          color="tab:red" if d == "up" else "tab:blue", alpha=0.6)
            pc = x["poincare"].sel(state="x_r").values
            dd = np.repeat(drive[:, None], pc.shape[1], axis=1)
            ax[1, 1].scatter(dd.ravel(), pc.ravel(), s=1.5,
                             color="tab:red" if d == "up" else "tab:blue", alpha=0.5,
                             linewidths=0)
    g = np.linspace(0, drive.max(), 50)
    ax[0, 1].plot(g, g, "r--", lw=0.8, label=r"$\chi' = \Omega_0$ (forward)")
    ax[0, 1].plot(g, -gap * g, "b--", lw=0.8,
                  label=rf"$\chi' = -\Omega_0 R_{{od}}/R_0$ (backward, E7: $-{gap:g}\Omega_0$)")
    R0 = float(ds["groups"].sel(param="R_0").values.flat[0])
    ax[0, 1].plot(g, -(0.5 / R0) * g, ":", color="0.4", lw=0.8,
                  label=rf"$-\Omega_0 R_{{or}}/R_0$ as printed ($-{0.5 / R0:.3g}\Omega_0$)")
    for a in ax.flat:
        a.axvspan(OMEGA_C, 2.0, color="tab:green", alpha=0.08)
        a.axvspan(2.0, 4.0, color="tab:pink", alpha=0.08)
        a.set_xlabel(r"$\Omega_0/\Omega_{ld}$")
        a.set_xlim(0, drive.max() * 1.02)
    for a in (ax[1, 0],):
        a.axvline(OMEGA_C, color="k", ls=":", lw=0.8)
        a.axvline(2 * OMEGA_C, color="k", ls=":", lw=0.8)
        a.text(OMEGA_C, 1.0, r" $\Omega_c$", transform=a.get_xaxis_transform(), va="top")
        a.text(2 * OMEGA_C, 1.0, r" $2\Omega_c$", transform=a.get_xaxis_transform(), va="top")
    ax[0, 0].set_ylabel(r"$\Gamma_{max}/R_0$")
    ax[0, 0].set_title("(a) drill-string displacement (red FW, blue BW, grey other)", fontsize=9)
    ax[0, 1].set_ylabel(r"mean $\chi'/\Omega_{ld}$")
    ax[0, 1].set_title("(b) mean whirl speed", fontsize=9)
    ax[0, 1].legend(fontsize=7, loc="lower left")
    ax[1, 0].set_ylabel(r"$R_{r,max}$ ($d_{or}$)")
    ax[1, 0].set_title("(c) riser max radial displacement (red up, blue down)", fontsize=9)
    ax[1, 1].set_ylabel(r"$x_r$ (stroboscopic, drive period)")
    ax[1, 1].set_title("(d) bifurcation diagram (red up, blue down)", fontsize=9)
    fig.suptitle(r"Fig. 5: $U_r = 0$, $\mu_0 = 0.02$, sweeps up and down from random initial "
                 f"conditions ({ds['seed'].size} seeds)", fontsize=10)
    return fig


def plot_drive_sweep(ds, title: str) -> Any:
    """Figs. 6 and 8: (a) mean whirl speed chi'/Omega_0 and the contact fraction H(Delta),
    (b) the bifurcation diagram of x_r (section dy_r = 0 upward), (c) the riser's CF and IL
    amplitudes, over the drive speed (up: dark, down: light)."""
    fig, ax = _fig(3, 1, (9, 10))
    drive = ds["drive"].values
    ax2 = ax[0, 0].twinx()
    for d in ds["direction"].values:
        x = ds.sel(direction=d, seed=ds["seed"].values[0])
        up = d == "up"
        ax[0, 0].plot(drive, x["whirl_ratio"].values, "o" if up else "s", ms=3.5 if up else 2.5,
                      color="tab:red" if up else "salmon", label=f"mean $\\chi'/\\Omega_0$ ({d})")
        ax2.plot(drive, x["contact_fraction"].values, "-" if up else "--", color="tab:pink",
                 lw=1.0, label=f"contact fraction H($\\Delta$) ({d})")
        pc = x["poincare"].sel(state="x_r").values
        dd = np.repeat(drive[:, None], pc.shape[1], axis=1)
        ax[1, 0].scatter(dd.ravel(), pc.ravel(), s=1.0, color="k" if up else "tab:gray",
                         alpha=0.6 if up else 0.35, linewidths=0)
        ls = "-" if up else "--"
        ax[2, 0].plot(drive, x["cf_amplitude"].values, ls, color="tab:blue", lw=1.2,
                      label=f"CF $y_r$ ({d})")
        ax[2, 0].plot(drive, x["il_amplitude"].values, ls, color="tab:orange", lw=1.2,
                      label=f"IL $x_r$ ({d})")
    ax[0, 0].axhline(1.0, color="0.6", lw=0.6)
    gap = float(ds["groups"].sel(param="R_od").values.flat[0]
                / ds["groups"].sel(param="R_0").values.flat[0])
    ax[0, 0].axhline(-gap, color="0.6", lw=0.6)
    ax[0, 0].set_ylabel(r"mean $\chi'/\Omega_0$")
    ax2.set_ylabel(r"H($\Delta$) time fraction", color="tab:pink")
    ax2.set_ylim(-0.05, 1.05)
    h1, l1 = ax[0, 0].get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax[0, 0].legend(h1 + h2, l1 + l2, fontsize=7, loc="center right")
    ax[0, 0].set_title("(a) mean whirl speed and contact", fontsize=9)
    ax[1, 0].set_ylabel(r"$x_r$ at $\dot y_r = 0$ (upward)")
    ax[1, 0].set_title("(b) bifurcation diagram (black up, grey down)", fontsize=9)
    ax[2, 0].set_ylabel("amplitude ($d_{or}$, half peak-to-peak)")
    ax[2, 0].set_title("(c) riser amplitudes", fontsize=9)
    ax[2, 0].legend(fontsize=7)
    for a in ax.flat:
        a.axvline(OMEGA_C, color="k", ls=":", lw=0.8)
        a.set_xlim(0, drive.max() * 1.01)
        a.set_xlabel(r"$\Omega_0/\Omega_{ld}$  (dotted: $\Omega_c$)")
    fig.suptitle(title, fontsize=10)
    return fig


def plot_waterfall(ds, direction: str = "up", omega_max: float = 60.0) -> Any:
    """Fig. 12: spectra of x_d, y_d and psi - Omega_0 tau over the drive speed (colour: log10
    of the amplitude), with Omega_c, 2 Omega_c, the backward whirl |Omega_bw| = 5 Omega_0 and
    |Omega_bw| +- Omega_c marked."""
    fig, ax = _fig(1, 3, (15, 5))
    x = ds.sel(direction=direction, seed=ds["seed"].values[0])
    drive = ds["drive"].values
    om = ds["omega"].values
    keep = om <= omega_max
    gap = float(ds["groups"].sel(param="R_od").values.flat[0]
                / ds["groups"].sel(param="R_0").values.flat[0])
    for a, var, lab in zip(ax[0], ("x_d", "y_d", "psi"),
                           ("(a) $x_d$", "(b) $y_d$", r"(c) $\psi_d$ ($\psi - \Omega_0\tau$)"),
                           strict=True):
        S = np.asarray(x["spectrum"].sel(var=var).values, dtype=float)[:, keep]
        L = np.log10(np.maximum(S, 1e-12))
        top = np.nanmax(L) if np.any(np.isfinite(L)) else 0.0
        mesh = a.pcolormesh(drive, om[keep], L.T, shading="nearest", vmin=top - 4.0, vmax=top,
                            cmap="viridis")
        fig.colorbar(mesh, ax=a, label="log10 amplitude")
        for f in (OMEGA_C, 2 * OMEGA_C):
            a.axhline(f, color="w", ls="--", lw=0.7)
        a.plot(drive, gap * drive, color="w", ls=":", lw=0.8)
        a.plot(drive, gap * drive + OMEGA_C, color="orange", ls=":", lw=0.6)
        a.plot(drive, gap * drive - OMEGA_C, color="orange", ls=":", lw=0.6)
        a.set_ylim(0, omega_max)
        a.set_xlabel(r"$\Omega_0/\Omega_{ld}$")
        a.set_ylabel(r"$\omega/\Omega_{ld}$")
        a.set_title(lab + r"; dashed $\Omega_c, 2\Omega_c$; dotted $|\Omega_{bw}|$, "
                    r"$|\Omega_{bw}|\pm\Omega_c$", fontsize=8)
    fig.suptitle(rf"Fig. 12: response spectra over the drive speed, $U_r = 6$, $\mu_0 = 0.2$ "
                 f"(sweep {direction})", fontsize=10)
    return fig


def _peak(ds, var: str, rank: int) -> np.ndarray:
    return np.asarray(ds["peaks"].sel(var=var, rank=rank, peak="omega").values) / OMEGA_C


def plot_ur_sweep(ref, sys_, *, ref_label: str, sys_label: str, title: str) -> Any:
    """Figs. 14 and 16: (a) CF amplitude, (b) dominant CF frequencies / Omega_c, (c) IL
    amplitude, (d) dominant IL frequencies / Omega_c over Ur, of a reference (grey: the single
    riser in Fig. 14, the PIP at gap 5 in Fig. 16) and the system (black; frequencies: red the
    strongest, blue the second), up (solid) and down (dashed); shaded: lock-in ranges."""
    fig, ax = _fig(2, 2, (12, 8))
    for ds, is_ref in ((ref, True), (sys_, False)):
        Ur = ds["Ur"].values
        for d in ds["direction"].values:
            x = ds.sel(direction=d, seed=ds["seed"].values[0])
            ls = "-" if d == "up" else "--"
            col = "0.6" if is_ref else "k"
            lab = f"{ref_label if is_ref else sys_label} ({d})"
            ax[0, 0].plot(Ur, x["cf_amplitude"].values, ls, color=col, marker=".", lw=1.2,
                          label=lab)
            ax[1, 0].plot(Ur, x["il_amplitude"].values, ls, color=col, marker=".", lw=1.2,
                          label=lab)
            for a, var in ((ax[0, 1], "y_r"), (ax[1, 1], "x_r")):
                if is_ref:
                    a.plot(Ur, _peak(x, var, 1), "o", mfc="none", color="0.6", ms=5,
                           label=f"{ref_label} max ({d})" if d == "up" else None)
                elif d == "up":
                    a.plot(Ur, _peak(x, var, 1), "o", color="tab:red", ms=3.5,
                           label=f"{sys_label} max")
                    a.plot(Ur, _peak(x, var, 2), "o", color="tab:blue", ms=2.5,
                           label=f"{sys_label} 2nd")
            if d == "up":
                lo, hi, _, _ = lockin_range(Ur, x["cf_amplitude"].values)
                for a in ax.flat:
                    a.axvspan(lo, hi, color="0.85" if is_ref else "khaki", alpha=0.35, lw=0)
    Ur = sys_["Ur"].values
    for a in (ax[0, 1], ax[1, 1]):
        St_line = 0.4 * Ur / OMEGA_C  # Omega_s / Omega_c = (w_s / w_ld) / 1.8425
        a.plot(Ur, St_line, color="tab:green", lw=0.7, label=r"Strouhal $\Omega_s/\Omega_c$")
        a.plot(Ur, 2 * St_line, color="tab:green", lw=0.5, ls=":", label=r"$2\Omega_s/\Omega_c$")
        a.set_ylim(0, 12)
        a.set_ylabel(r"$\omega/\Omega_c$")
        a.legend(fontsize=7, loc="upper left")
    ax[0, 0].set_ylabel("CF amplitude ($d_{or}$)")
    ax[1, 0].set_ylabel("IL amplitude ($d_{or}$)")
    ax[0, 0].legend(fontsize=7)
    ax[1, 0].legend(fontsize=7)
    ax[0, 0].set_title("(a) cross-flow amplitude", fontsize=9)
    ax[0, 1].set_title("(b) normalized cross-flow frequency", fontsize=9)
    ax[1, 0].set_title("(c) in-line amplitude", fontsize=9)
    ax[1, 1].set_title("(d) normalized in-line frequency", fontsize=9)
    for a in ax.flat:
        a.set_xlabel(r"$U_r$")
    fig.suptitle(title, fontsize=10)
    return fig


def plot_wake(datasets: Mapping[str, Any], labels: Mapping[str, str]) -> Any:
    """The wake investigation: CF amplitude over Ur for each model option, with its lock-in
    range (bar) next to C7's single-riser [4, 9] and PIP [3.8, 7]."""
    fig, ax = _fig(1, 2, (14, 5.5))
    rows = []
    for i, (key, ds) in enumerate(datasets.items()):
        x = ds.sel(direction="up", seed=ds["seed"].values[0])
        Ur = ds["Ur"].values
        a = x["cf_amplitude"].values
        lab = labels.get(key, key)
        ax[0, 0].plot(Ur, a, lw=1.0, label=lab, ls="-" if "single" in lab else "--")
        lo, hi, pk, amax = lockin_range(Ur, a)
        rows.append((lab, lo, hi, pk, amax))
        ax[0, 1].plot([lo, hi], [i, i], lw=5, solid_capstyle="butt",
                      color="tab:blue" if "single" in lab else "tab:purple")
        ax[0, 1].plot([pk], [i], "k|", ms=12)
    n = len(rows)
    ax[0, 1].plot([4, 9], [n, n], lw=5, color="0.5", solid_capstyle="butt")
    ax[0, 1].plot([3.8, 7], [n + 1, n + 1], lw=5, color="0.3", solid_capstyle="butt")
    ax[0, 1].plot([8], [n], "k|", ms=12)
    ax[0, 1].plot([6], [n + 1], "k|", ms=12)
    ax[0, 1].set_yticks(range(n + 2), [r[0] for r in rows] + ["paper C7: single riser",
                                                             "paper C7: PIP gap 5"], fontsize=7)
    ax[0, 1].set_xlabel(r"lock-in range in $U_r$ (CF amplitude >= 25 % of its peak; | = peak)")
    ax[0, 0].set_xlabel(r"$U_r$")
    ax[0, 0].set_ylabel("CF amplitude ($d_{or}$)")
    ax[0, 0].legend(fontsize=6, ncol=2)
    fig.suptitle("Wake-model investigation: lock-in of the single riser tuned to Omega_c (solid)"
                 " and of the PIP (dashed), sweeps up in Ur", fontsize=10)
    return fig
