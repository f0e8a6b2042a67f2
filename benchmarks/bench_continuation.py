"""Continuation of the synchronous whirl of Fig. 5 (pip_dry, Ur = 0, mu0 = 0.02) vs the
brute-force sweep that draws Fig. 5: time, cost per continuation point and what each finds.

Measured side by side in one run (same machine, same moment):

- the branch: :func:`pipsym.dynamics.continue_branch` from drive 0.3 up and from drive 9.5
  down (Omega_0 / Omega_ld), 2 shooting segments, variational monodromy; seconds per point;
- the sweep: the quick Fig. 5 sweep (:func:`pipsym.pip.paper.sweeps.fig5_sweeps`, 25 drives,
  2 seeds, up and down, serial) and what it sees: max Gamma / R_0 and the contact fraction.

Writes ``benchmarks/results/continuation.md`` and ``continuation.png`` (the branches over the
sweep points). ``python benchmarks/bench_continuation.py [--full-sweep]``.
"""

from __future__ import annotations

import argparse
import json
import time
import warnings
from pathlib import Path

import numpy as np

RESULTS = Path(__file__).parent / "results"
PARAMS = {"Ur": 0.0, "mu0": 0.02}


def run_branches() -> tuple[list, dict]:
    from pipsym.dynamics import continue_branch
    from pipsym.kernels import load

    k = load("pip_dry")
    om_ld = float(k.module.METADATA["default_params"].get("Omega_ld", 1.2566)) \
        if "Omega_ld" in k.module.METADATA.get("default_params", {}) else 1.2566
    out, stats = [], {}
    for tag, d0, d1 in (("up", 0.3, 10.0), ("down", 9.5, 0.1)):
        t0 = time.perf_counter()
        br = continue_branch("pip_dry", "Omega_0", {**PARAMS, "drive": d0}, builder="paper",
                             to=d1 * om_ld, segments=2, ds=0.05, ds_max=0.5, max_points=300)
        el = time.perf_counter() - t0
        stats[tag] = {"seconds": el, "points": len(br.points),
                      "seconds_per_point": el / len(br.points), "message": br.message,
                      "special": [(sp.kind, sp.value / om_ld, sp.detail) for sp in br.special]}
        out.append(br)
    return out, stats


def run_sweep_quick(full: bool) -> tuple[object, float]:
    from pipsym.pip.paper.sweeps import fig5_sweeps
    from pipsym.sweep import run_sweep

    (sw,) = fig5_sweeps(quick=not full).values()
    t0 = time.perf_counter()
    ds = run_sweep(sw, None, n_workers=1, progress=False)
    return ds, time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--full-sweep", action="store_true", help="the full Fig. 5 sweep (slow)")
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    branches, stats = run_branches()
    sweep, t_sweep = run_sweep_quick(args.full_sweep)
    R0 = 0.075
    g = sweep["out_stats"].sel(stat="max", output="Gamma").values / R0
    cf = sweep["out_stats"].sel(stat="mean", output="contact").values
    drive = sweep["drive"].values
    n_pts = g.size
    stats["sweep"] = {"seconds": t_sweep, "points": int(n_pts),
                      "seconds_per_point": t_sweep / n_pts,
                      "contact_points": int(np.sum(cf > 0)),
                      "off_contact_points": int(np.sum(cf == 0))}
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "continuation.json").write_text(json.dumps(stats, indent=1, default=str))
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from pipsym.dynamics import plot_branch

    fig, ax = plt.subplots(figsize=(8, 4.5))
    sx = np.broadcast_to(drive, g.shape).ravel()
    for i, br in enumerate(branches):
        ds = br.to_xarray()
        om_ld = float(ds.attrs.get("p_Omega_ld", 1.2566))
        ds = ds.assign_coords(Omega_0=ds["Omega_0"] / om_ld)
        ds["Gamma_ratio"] = ds["out_max"].sel(output="Gamma") / R0
        plot_branch(ds, "Gamma_ratio", ax=ax, color=("tab:red", "tab:blue")[i],
                    label=f"synchronous whirl ({'up' if i == 0 else 'down'})",
                    sweep=(sx, g.ravel()) if i == 0 else None,
                    sweep_label="Fig. 5 sweep (quick)")
    ax.set_xlabel(r"$\Omega_0/\Omega_{ld}$")
    ax.set_ylabel(r"$\Gamma_{max}/R_0$")
    ax.set_yscale("log")
    fig.savefig(RESULTS / "continuation.png", dpi=150, bbox_inches="tight")
    lines = ["# Continuation of Fig. 5's synchronous whirl vs the brute-force sweep", "",
             "| run | points | seconds | s / point |", "|---|---|---|---|"]
    for tag, s in stats.items():
        lines.append(f"| {tag} | {s['points']} | {s['seconds']:.1f} | "
                     f"{s['seconds_per_point']:.3f} |")
    lines += ["", "Special points:"]
    for tag in ("up", "down"):
        for kind, val, det in stats[tag]["special"]:
            lines.append(f"- {tag}: {kind} at drive {val:.5f} ({det})")
        lines.append(f"- {tag}: stopped: {stats[tag]['message']}")
    lines.append("")
    lines.append(f"Sweep: {stats['sweep']['contact_points']} points in contact, "
                 f"{stats['sweep']['off_contact_points']} off contact.")
    (RESULTS / "continuation.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
