"""Continuation of the synchronous whirl of Fig. 5 (pip_dry, Ur = 0, mu0 = 0.02) vs the
brute-force sweep that draws Fig. 5: time, cost per continuation point and what each finds.

Measured side by side in one run (same machine, same moment):

- the branch: :func:`pipsym.dynamics.continue_branch` from the rolling (in-contact)
  synchronous whirl at drive 1.0 (Omega_0 / Omega_ld) down to 0.3 and up to 10, 2 shooting
  segments, variational monodromy: down through the grazing onto the free whirl, up through
  the fold and back along the unstable rolling whirl to its grazing; and the free whirl from
  drive 9.5 down to its grazing (started off contact, a continuation stops at the grazing:
  docs/stability.md, "Through grazing"); seconds per point;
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
BUILD = Path(__file__).parent / "build" / "continuation"
PARAMS = {"Ur": 0.0, "mu0": 0.02}
RUNS = (("rolling_down", 1.0, 0.3), ("rolling_up", 1.0, 10.0), ("free_down", 9.5, 0.3))
"""(tag, start drive, end drive): the rolling whirl from drive 1 both ways, the free whirl
from 9.5 down (it stops at its grazing: see the module notes)."""


def run_branches() -> tuple[list, dict]:
    from pipsym.dynamics import continue_branch
    from pipsym.pip.params import paper_groups

    om_ld = float(paper_groups("pip_dry", **PARAMS)["Omega_ld"])
    out, stats = [], {}
    for tag, d0, d1 in RUNS:
        t0 = time.perf_counter()
        br = continue_branch("pip_dry", "Omega_0", {**PARAMS, "drive": d0}, builder="paper",
                             to=d1 * om_ld, segments=2, ds=0.05, ds_max=0.5, max_points=200)
        el = time.perf_counter() - t0
        stats[tag] = {"seconds": el, "points": len(br.points),
                      "seconds_per_point": el / len(br.points), "message": br.message,
                      "special": [(sp.kind, sp.value / om_ld, sp.detail) for sp in br.special],
                      **branch_findings(br, om_ld)}
        out.append(br)
        BUILD.mkdir(parents=True, exist_ok=True)
        br.to_zarr(BUILD / f"fig5_branch_{tag}.zarr")  # for plot_continuation.py fig5
    return out, stats


def _runs(x: np.ndarray, flag: np.ndarray) -> list[list[float]]:
    """The [first, last] x of each run of consecutive True flags (in branch order)."""
    out, start = [], None
    for i, f in enumerate(flag):
        if f and start is None:
            start = i
        if start is not None and (not f or i == len(flag) - 1):
            stop = i if f else i - 1
            out.append([round(float(x[start]), 4), round(float(x[stop]), 4)])
            start = None
    return out


def branch_findings(br, om_ld: float) -> dict:
    """Where the branch is stable, unstable, in contact (min of Delta > 0) and off contact, as
    drive intervals Omega_0 / Omega_ld in branch order."""
    x = br.values / om_ld
    i_delta = br.kernel.event_names.index("Delta")
    contact = np.array([pt.orbit.event_min[i_delta] > 0 for pt in br.points])
    st = br.stable
    fn = np.array([pt.extrema["out_max"][br.kernel.output_names.index("f_n")]
                   for pt in br.points])
    return {"stable": _runs(x, st), "unstable": _runs(x, ~st), "in_contact": _runs(x, contact),
            "off_contact": _runs(x, ~contact), "max_f_n": float(np.max(fn)),
            "max_multiplier": float(np.max([pt.orbit.floquet.max_modulus for pt in br.points]))}


def where_time_goes(branches: list, om_ld: float) -> list[str]:
    """DOPRI5 steps (rtol 1e-10) and CPU seconds of one variational flow over a period, on a
    rolling orbit (drive ~1.5) and a free one (drive ~3): the cost per continuation point is
    about a dozen such flows (segments with and without transition matrices, dR/dlambda, the
    measuring runs)."""
    from pipsym.dynamics.flow import flow_map
    from pipsym.integrate import integrate

    lines = []
    for br, target in ((branches[1], 1.5), (branches[2], 3.0)):
        pt = min(br.points, key=lambda q: abs(q.value / om_ld - target))
        o = pt.orbit
        r = integrate(o.kernel.module, o.y0, o.p, (0.0, o.period), method="dopri5",
                      rtol=1e-10, atol=1e-12, max_samples=0, outputs=False)
        flow_map(o.kernel, o.y0, o.p, 0.0, o.period, tangent="variational")  # compiled
        t0 = time.process_time()
        flow_map(o.kernel, o.y0, o.p, 0.0, o.period, tangent="variational")
        lines.append(f"- drive {pt.value / om_ld:.3f} ({'in' if o.event_min[0] > 0 else 'off'}"
                     f" contact): {r.n_steps} DOPRI5 steps per period, variational flow "
                     f"{time.process_time() - t0:.3f} CPU s")
    return lines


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
        om_ld = float(ds.attrs["p_Omega_ld"])
        ds = ds.assign_coords(Omega_0=ds["Omega_0"] / om_ld)
        ds["Gamma_ratio"] = ds["out_max"].sel(output="Gamma") / R0
        plot_branch(ds, "Gamma_ratio", ax=ax, color=("tab:red", "tab:blue", "tab:green")[i],
                    label=f"synchronous whirl, {RUNS[i][0]}",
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
    n_br = sum(stats[t]["points"] for t, _, _ in RUNS)
    t_br = sum(stats[t]["seconds"] for t, _, _ in RUNS)
    lines += ["", f"Whole branch: {n_br} orbits in {t_br:.0f} s, {t_br / t_sweep:.0f} x the "
              f"quick sweep ({stats['sweep']['points']} points, {t_sweep:.1f} s)."]
    lines += ["", "Special points:"]
    for tag, _, _ in RUNS:
        for kind, val, det in stats[tag]["special"]:
            lines.append(f"- {tag}: {kind} at drive {val:.5f} ({det})")
        lines.append(f"- {tag}: stopped: {stats[tag]['message']}")
    lines += ["", "What the branch finds (drive intervals Omega_0 / Omega_ld, in branch order):"]
    for tag, _, _ in RUNS:
        s = stats[tag]
        lines.append(f"- {tag}: stable {s['stable']}, unstable {s['unstable']}; in contact "
                     f"{s['in_contact']}, off contact {s['off_contact']}; max f_n "
                     f"{s['max_f_n']:.3g}, largest |mu| {s['max_multiplier']:.4f}")
    lines += ["", "Where the time goes (one period):"] + where_time_goes(branches, om_ld)
    lines.append("")
    lines.append(f"Sweep: {stats['sweep']['contact_points']} points in contact, "
                 f"{stats['sweep']['off_contact_points']} off contact.")
    (RESULTS / "continuation.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
