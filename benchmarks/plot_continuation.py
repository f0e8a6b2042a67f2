"""Draw continued branches over a sweep's brute-force points (the figures of issue 11).

``python benchmarks/plot_continuation.py fig5 SWEEP.zarr BRANCH.zarr [BRANCH.zarr ...]``
draws Gamma_max / R_0 of pip_dry branches (continued in Omega_0) over the Fig. 5 sweep;
``python benchmarks/plot_continuation.py fig14 SWEEP.zarr BRANCH.zarr ...`` draws the single
riser's cross-flow amplitude max y_r of riser_viv branches (continued in Omega_lr, shown on
the single riser's Ur axis, Ur = (Omega_c / Omega_lr,PIP) / (St Omega_lr)) over the Fig. 14
sweep.
Writes ``benchmarks/results/continuation_<fig>.png``.
Branch stores come from ``pipsym continue ... --out`` or ``Branch.to_zarr``.
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import numpy as np

RESULTS = Path(__file__).parent / "results"
COLORS = ("tab:red", "tab:blue", "tab:green", "tab:purple", "tab:orange")


def _single_riser_ur(omega_lr, St: float):
    """Fig. 14's Ur axis of the single riser tuned to Omega_c (``single_riser_groups``):
    Omega_lr = (Omega_c / Omega_lr,PIP) / (St Ur), so Ur = 0.9212 / (St Omega_lr), not
    1 / (St Omega_lr) (that is the untuned riser's axis of ``paper_groups("riser_viv")``)."""
    from pipsym.pip.params import single_riser_groups

    ratio = float(single_riser_groups(Ur=1.0, St=St)["Omega_lr"]) * St
    return ratio / (St * omega_lr)


def main(argv: list[str]) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import xarray as xr

    from pipsym.dynamics import open_branch, plot_branch

    warnings.simplefilter("ignore")
    fig_name, sweep_path, *branch_paths = argv
    sw = xr.open_zarr(sweep_path)
    if fig_name == "fig5":
        fig, (ax, ax_f) = plt.subplots(1, 2, figsize=(13, 4.5))
    else:
        fig, ax = plt.subplots(figsize=(8, 4.5))
        ax_f = None
    for i, path in enumerate(branch_paths):
        ds = open_branch(path).load()
        if fig_name == "fig5":
            R0 = float(ds.attrs["p_R_0"])
            x = ds["Omega_0"] / float(ds.attrs["p_Omega_ld"])
            ds = ds.assign_coords(Omega_0=x)
            ds["y"] = ds["out_max"].sel(output="Gamma") / R0
            sweep = None
            if i == 0:
                g = sw["out_stats"].sel(stat="max", output="Gamma").values / R0
                sweep = (np.broadcast_to(sw["drive"].values, g.shape).ravel(), g.ravel())
            xlabel, ylabel = r"$\Omega_0/\Omega_{ld}$", r"$\Gamma_{max}/R_0$"
        else:
            St = float(ds.attrs["p_St"])
            ds = ds.assign_coords(Omega_lr=_single_riser_ur(ds["Omega_lr"], St))
            ds["y"] = ds["y_max"].sel(state="y_r")
            sweep = None
            if i == 0:
                a = sw["y_stats"].sel(stat="max", state="y_r").values
                sweep = (np.broadcast_to(sw["Ur"].values, a.shape).ravel(), a.ravel())
            xlabel, ylabel = "Ur", r"max $y_r$ ($d_{or}$)"
        plot_branch(ds, "y", ax=ax, color=COLORS[i % len(COLORS)], label=Path(path).stem,
                    sweep=sweep, sweep_label="sweep points")
        if ax_f is not None and float(ds["out_max"].sel(output="f_n").max()) > 0:
            ds["f_n_max"] = ds["out_max"].sel(output="f_n")
            plot_branch(ds, "f_n_max", ax=ax_f, color=COLORS[i % len(COLORS)],
                        label=Path(path).stem)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if ax_f is not None:
        ax.set_yscale("log")
        ax_f.set_xlabel(xlabel)
        ax_f.set_ylabel(r"max $f_n$ (synchronous whirl in contact)")
        ax_f.set_xlim(0.8, 2.2)  # the synchronous whirl is in contact only near resonance
        ax_f.axvline(1.8425, color="k", ls=":", lw=0.8)
        ax_f.text(1.8425, 0.02, r" $\Omega_c$", transform=ax_f.get_xaxis_transform())
    RESULTS.mkdir(exist_ok=True)
    out = RESULTS / f"continuation_{fig_name}.png"
    fig.savefig(out, dpi=150, bbox_inches="tight")
    print(f"wrote {out}")
    return out


if __name__ == "__main__":
    main(sys.argv[1:])
