"""The paper's sweep figures (Figs. 5, 6, 8, 12, 14, 16) and the wake-model investigation.

Each figure target runs (or resumes) the sweeps it needs into ``out_dir/data/<name>.zarr``,
plots them with the ``plot_*`` functions (which return :class:`matplotlib.figure.Figure`
objects and know nothing about running) and saves PNGs in ``out_dir``::

    from pipsym.figures_sweep import figure
    paths = figure("fig8", "out", quick=True)

Choices (the paper does not state them; see also :mod:`pipsym.sweep`)
----------------------------------------------------------------------
- Run lengths in riser periods 2 pi / w_lr: full runs 30 transient + 30 observed per point
  (60 for the first point of a line) for the drive sweeps, 40 + 40 for the Ur sweeps; quick runs
  10 + 10 and 15 + 15.
- Poincare samples: stroboscopic at the drive period without flow (Fig. 5d: the unbalance
  forcing is periodic in the drive); the section dy_r = 0 upward with flow (Figs. 6b, 8b: the
  vortex shedding has its own clock, so the drive period is not a period of the motion);
  both show x_r as the paper's do.
- Fig. 5: random initial conditions (:func:`pipsym.sweep.random_state`), several seeds, sweeps
  up and down. Figs. 6, 8: one random start per direction. Figs. 14, 16: continuation in Ur from
  :func:`pipsym.result.default_state`, up ("upper branch", solid) and down (dashed), at the drive
  speed Omega_0 = 3.64 Omega_ld of the backward whirl of Fig. 10 (the paper does not state the
  drive of Figs. 14 and 16; with 3.64 the drive frequency crosses the Strouhal frequency,
  Omega_0 = Omega_s, at Ur = 2.5 * 3.64 = 9.1, where the paper sees Omega_0 - Omega_s in the
  riser spectrum "around Ur = 9.5").
- Lock-in range: the contiguous Ur interval around the peak of the CF amplitude where the
  amplitude stays >= 25 % of the peak (:func:`lockin_range`).
- Figs. 14 and 16 are drawn twice: with Table 2's wake coupling A = 20, and with A = 10, the
  value that reproduces the single riser's lock-in range of C7 (the wake investigation).
"""

from __future__ import annotations

import concurrent.futures as cf
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .params import ParameterError, coupling_frequency, paper_groups
from .plots import save_figure
from .sweep import RunConfig, Sweep, continuation, run_sweep

__all__ = [
    "FIGURES",
    "GAP_DRIVE",
    "OMEGA_C",
    "figure",
    "figure_and_data",
    "figure_sweeps",
    "lockin_range",
    "plot_drive_sweep",
    "plot_fig5",
    "plot_ur_sweep",
    "plot_waterfall",
    "plot_wake",
    "run_figure_sweeps",
    "wake_sweeps",
    "whirl_class",
]

FIGURES: tuple[str, ...] = ("fig5", "fig6", "fig8", "fig12", "fig14", "fig16", "wake")
"""Figure targets of this module (``fig12`` reuses the sweep of ``fig8``)."""

GAP_DRIVE = 3.64
"""Drive speed / Omega_ld of the Ur sweeps of Figs. 14 and 16 (our choice, module docstring)."""

OMEGA_C = coupling_frequency(paper_groups("pip_dry", Ur=0.0, mu0=0.02, drive=1.0)) / paper_groups(
    "pip_dry", Ur=0.0, mu0=0.02, drive=1.0)["Omega_ld"]
"""Omega_c / Omega_ld = 1.8425 (eq. 33, E8)."""

A_FIT = 10.0
"""The wake coupling A that reproduces C7's single-riser lock-in range (half of Table 2's)."""


# ----------------------------------------------------------------------------------------------
# sweep definitions
# ----------------------------------------------------------------------------------------------


def _drive_run(quick: bool, poincare: str, spectra: tuple[str, ...] | None) -> RunConfig:
    t = 10.0 if quick else 30.0
    return RunConfig(transient=t, window=t, poincare=poincare, spectra=spectra)


def _ur_run(quick: bool, riser: bool) -> RunConfig:
    t = 15.0 if quick else 40.0
    return RunConfig(transient=t, window=t, dt=0.02 if riser else None,
                     max_poincare=0 if riser else 64, spectra=None)


def _urs(quick: bool) -> np.ndarray:
    return np.round(np.arange(2.0, 14.001, 0.5 if quick else 0.1), 6)


def _sfx(quick: bool) -> str:
    return "_quick" if quick else ""


def _ur_sweep(kind: str, quick: bool, A: float | None = None, variant: str | None = None,
              extra: Mapping[str, float] | None = None, name: str | None = None,
              directions: tuple[str, ...] = ("up", "down")) -> Sweep:
    fixed: dict[str, float] = {} if A is None else {"A": A}
    fixed.update(extra or {})
    if kind == "single":
        return continuation(variant or "riser_viv", "Ur", _urs(quick), fixed=fixed,
                            builder="single_riser", start="default", directions=directions,
                            run=_ur_run(quick, True), name=name or f"single{_sfx(quick)}")
    gap = 5.0 if kind == "pip5" else 2.5
    fixed.update({"mu0": 0.2, "drive": GAP_DRIVE, "gap_ratio": gap})
    return continuation(variant or "pip_viv", "Ur", _urs(quick), fixed=fixed, start="default",
                        directions=directions, run=_ur_run(quick, False),
                        name=name or f"{kind}{_sfx(quick)}")


def figure_sweeps(name: str, quick: bool = False) -> dict[str, Sweep]:
    """The sweeps a figure target needs, by store name.

    Raises
    ------
    ParameterError
        For an unknown figure name.
    """
    q = _sfx(quick)
    if name == "fig5":
        drives = np.round(np.linspace(0.2, 10.0, 25) if quick else np.linspace(0.1, 10.0, 100), 6)
        s = continuation("pip_dry", "drive", drives, fixed={"Ur": 0.0, "mu0": 0.02},
                         seeds=(0, 1) if quick else (0, 1, 2, 3),
                         run=_drive_run(quick, "period", ()), name=f"fig5{q}")
        return {s.name: s}
    if name in ("fig6", "fig8", "fig12"):
        drives = np.round(np.linspace(0.2, 10.0, 30) if quick else np.linspace(0.05, 10.0, 200),
                          6)
        Ur, mu0, key = (2.5, 0.01, "fig6") if name == "fig6" else (6.0, 0.2, "fig8")
        s = continuation("pip_viv", "drive", drives, fixed={"Ur": Ur, "mu0": mu0},
                         run=_drive_run(quick, "section", None), name=f"{key}{q}")
        return {s.name: s}
    if name == "fig14":
        out = {}
        for A, tag in ((None, "A20"), (A_FIT, "A10")):
            for kind in ("single", "pip5"):
                s = _ur_sweep(kind, quick, A, name=f"fig14_{kind}_{tag}{q}")
                out[s.name] = s
        return out
    if name == "fig16":
        out = {}
        for A, tag in ((None, "A20"), (A_FIT, "A10")):
            for kind, key in (("pip5", "fig14"), ("pip25", "fig16")):
                s = _ur_sweep(kind, quick, A, name=f"{key}_{kind}_{tag}{q}")
                out[s.name] = s
        return out
    if name == "wake":
        out = wake_sweeps(quick)
        for A, tag in ((None, "A20"), (A_FIT, "A10")):
            s = _ur_sweep("pip5", quick, A, name=f"fig14_pip5_{tag}{q}")
            out[s.name] = s
        return out
    raise ParameterError(f"figure = {name!r} is not a sweep figure: allowed {', '.join(FIGURES)}")


def wake_sweeps(quick: bool = False) -> dict[str, Sweep]:
    """The wake-model investigation: single-riser (and, in full runs, PIP) Ur sweeps for the
    model options E9 (``riser_viv_e9``: 1 + x_r'^2 in the kappa term), E10 (the literal added
    mass, which for the riser kernels is exactly C_a -> C_a / pi: the generated E10 kernel
    differs from the default only by that factor on the fluid force) and a few values of the
    wake coupling A and the van der Pol parameter eps, all swept up in Ur."""
    q = _sfx(quick)
    cases: list[tuple[str, str, dict[str, float]]] = [
        ("default", "riser_viv", {}),
        ("E9", "riser_viv_e9", {}),
        ("E10", "riser_viv", {"C_a": 1.0 / np.pi}),
    ]
    As = (5.0, 10.0, 12.0, 15.0, 30.0) if not quick else (10.0,)
    cases += [(f"A={a:g}", "riser_viv", {"A": a}) for a in As]
    epss = (0.04, 0.15, 0.3) if not quick else (0.3,)
    cases += [(f"eps={e:g}", "riser_viv", {"eps": e}) for e in epss]
    if not quick:
        cases += [("A=12,eps=0.3", "riser_viv", {"A": 12.0, "eps": 0.3})]
    out: dict[str, Sweep] = {}
    for label, variant, fixed in cases:
        key = "wake_single_" + label.replace("=", "").replace(",", "_").replace(".", "p")
        s = _ur_sweep("single", quick, variant=variant, extra=fixed, name=key + q,
                      directions=("up",))
        out[s.name] = s
    if not quick:
        for label, variant in (("E9", "pip_viv_e9"), ("E10", "pip_viv_e10")):
            s = _ur_sweep("pip5", quick, variant=variant, name=f"wake_pip5_{label}{q}",
                          directions=("up",))
            out[s.name] = s
    return out


def wake_labels(quick: bool = False) -> dict[str, str]:
    """Store name -> human label of :func:`wake_sweeps`."""
    out = {}
    for name, s in figure_sweeps("wake", quick).items():
        kind = "single riser" if s.builder == "single_riser" else "PIP gap 5"
        opts = [f"{k}={v:.4g}" for k, v in s.fixed.items()
                if k not in ("mu0", "drive", "gap_ratio")]
        if s.variant.endswith("_e9"):
            opts.insert(0, "E9")
        if s.variant.endswith("_e10") or any(k == "C_a" for k in s.fixed):
            opts = ["E10" if o.startswith("C_a") else o for o in opts]
            if s.variant.endswith("_e10"):
                opts.insert(0, "E10")
        out[name] = f"{kind}: " + (", ".join(opts) if opts else "default (A=20, eps=0.08)")
    return out


def run_figure_sweeps(
    name: str,
    out_dir: str | Path,
    quick: bool = False,
    scheduler: str | None = None,
    client: Any = None,
    *,
    executor: cf.Executor | None = None,
    progress: bool = True,
) -> dict[str, Any]:
    """Run (or resume) the sweeps of a figure into ``out_dir/data`` and return their datasets
    (store name -> ``xarray.Dataset``)."""
    data = Path(out_dir) / "data"
    out = {}
    for key, s in figure_sweeps(name, quick).items():
        out[key] = run_sweep(s, data / f"{key}.zarr", scheduler=scheduler, client=client,
                             executor=executor, progress=progress).load()
    return out


# ----------------------------------------------------------------------------------------------
# measures
# ----------------------------------------------------------------------------------------------


def whirl_class(ratio: np.ndarray, gap_ratio: float = 5.0, tol: float = 0.1) -> np.ndarray:
    """``"forward"`` (chi'/Omega_0 within tol of 1), ``"backward"`` (within tol * gap of
    -R_od/R_0, E7) or ``"mixed"``, elementwise."""
    r = np.asarray(ratio, dtype=float)
    out = np.full(r.shape, "mixed", dtype=object)
    out[np.abs(r - 1.0) < tol] = "forward"
    out[np.abs(r + gap_ratio) < tol * gap_ratio] = "backward"
    return out


def lockin_range(Ur: np.ndarray, amplitude: np.ndarray, frac: float = 0.25
                 ) -> tuple[float, float, float, float]:
    """(low, high, Ur at the peak, peak amplitude) of the lock-in range: the contiguous interval
    around the CF amplitude peak where the amplitude is >= ``frac`` times the peak."""
    Ur = np.asarray(Ur, dtype=float)
    a = np.asarray(amplitude, dtype=float)
    if not np.any(np.isfinite(a)):
        return (np.nan,) * 4
    k = int(np.nanargmax(a))
    thr = frac * a[k]
    lo = hi = k
    while lo > 0 and a[lo - 1] >= thr:
        lo -= 1
    while hi < a.size - 1 and a[hi + 1] >= thr:
        hi += 1
    return float(Ur[lo]), float(Ur[hi]), float(Ur[k]), float(a[k])


# ----------------------------------------------------------------------------------------------
# plots
# ----------------------------------------------------------------------------------------------


def _fig(rows: int, cols: int, size: tuple[float, float]):
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False)
    return fig, axes


_COLORS = {"forward": "tab:red", "backward": "tab:blue", "mixed": "0.55"}


def _flat(ds, var: str) -> np.ndarray:
    return np.asarray(ds[var].values, dtype=float)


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


# ----------------------------------------------------------------------------------------------
# targets
# ----------------------------------------------------------------------------------------------


def figure(
    name: str,
    out_dir: str | Path,
    quick: bool = False,
    scheduler: str | None = None,
    client: Any = None,
    *,
    executor: cf.Executor | None = None,
    progress: bool = True,
) -> list[Path]:
    """Run (or resume) the sweeps of a figure and write its PNG(s) into ``out_dir``.

    Parameters
    ----------
    name : str
        One of :data:`FIGURES` (``"fig5"``, ``"fig6"``, ``"fig8"``, ``"fig12"``, ``"fig14"``,
        ``"fig16"``, ``"wake"``).
    out_dir : str or Path
        Output folder; the sweep stores go to ``out_dir/data``.
    quick : bool
        Coarse grids and short runs (CI); the full runs are the README's figures.
    scheduler, client
        Run on a Dask cluster (address or ``distributed.Client``); default local processes.
    executor : concurrent.futures.Executor, optional
        Reuse a worker pool (e.g. :func:`pipsym.sweep.local_pool`).
    progress : bool
        Progress bars on stderr.

    Returns
    -------
    list of Path
        The PNGs written.
    """
    return figure_and_data(name, out_dir, quick, scheduler, client, executor=executor,
                           progress=progress)[0]


def figure_and_data(
    name: str,
    out_dir: str | Path,
    quick: bool = False,
    scheduler: str | None = None,
    client: Any = None,
    *,
    executor: cf.Executor | None = None,
    progress: bool = True,
) -> tuple[list[Path], dict[str, Any]]:
    """:func:`figure`, also returning the sweep datasets it plotted (store name -> Dataset,
    loaded in memory)."""
    if name not in FIGURES:
        raise ParameterError(f"figure = {name!r} is not a sweep figure: allowed "
                             f"{', '.join(FIGURES)}")
    out = Path(out_dir)
    data = run_figure_sweeps(name, out, quick, scheduler, client, executor=executor,
                             progress=progress)
    return _plot_figure(name, out, quick, data), data


def _plot_figure(name: str, out: Path, quick: bool, data: Mapping[str, Any]) -> list[Path]:
    q = _sfx(quick)
    if name == "fig5":
        return [save_figure(plot_fig5(data[f"fig5{q}"]), out / "fig5.png")]
    if name == "fig6":
        title = r"Fig. 6: $U_r = 2.5$, $\mu_0 = 0.01$"
        return [save_figure(plot_drive_sweep(data[f"fig6{q}"], title), out / "fig6.png")]
    if name == "fig8":
        title = r"Fig. 8: $U_r = 6$, $\mu_0 = 0.2$"
        return [save_figure(plot_drive_sweep(data[f"fig8{q}"], title), out / "fig8.png")]
    if name == "fig12":
        return [save_figure(plot_waterfall(data[f"fig8{q}"]), out / "fig12.png")]
    if name == "fig14":
        paths = []
        for tag, file, note in (("A20", "fig14.png", "Table 2 wake coupling A = 20"),
                                ("A10", "fig14_A10.png", "wake coupling A = 10")):
            fig = plot_ur_sweep(
                data[f"fig14_single_{tag}{q}"], data[f"fig14_pip5_{tag}{q}"],
                ref_label="single riser (tuned to Omega_c)", sys_label="PIP, gap 5",
                title=rf"Fig. 14: PIP (gap ratio 5, $\mu_0 = 0.2$, $\Omega_0 = {GAP_DRIVE}"
                      rf"\Omega_{{ld}}$) vs single riser; {note}")
            paths.append(save_figure(fig, out / file))
        return paths
    if name == "fig16":
        paths = []
        for tag, file, note in (("A20", "fig16.png", "Table 2 wake coupling A = 20"),
                                ("A10", "fig16_A10.png", "wake coupling A = 10")):
            fig = plot_ur_sweep(
                data[f"fig14_pip5_{tag}{q}"], data[f"fig16_pip25_{tag}{q}"],
                ref_label="PIP gap 5", sys_label="PIP gap 2.5",
                title=rf"Fig. 16: PIP gap ratio 2.5 vs 5 ($\mu_0 = 0.2$, $\Omega_0 = "
                      rf"{GAP_DRIVE}\Omega_{{ld}}$); {note}")
            paths.append(save_figure(fig, out / file))
        return paths
    # wake
    return [save_figure(plot_wake(data, wake_labels(quick)), out / "wake_investigation.png")]
