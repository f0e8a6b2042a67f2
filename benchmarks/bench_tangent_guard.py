"""The cost of the stability guard of fixed-step tangent runs (issue 10; pipsym.integrate.
tangent_stability), measured side by side: the same RK4 tangent run with the guard off
(``stability_every=0``), at the default interval (every 4 steps and after each located switch)
and at every step.

Cases: the PIP at Fig. 8's Ur = 6, mu0 = 0.2, settled by DOPRI5 over 150 time units, then RK4
with dt = 2.5e-4 over 10 units, with one tangent vector and with all 12: region I (1.04
Omega_ld, the guard's eigenvalue check never needed) and region II (2.5 Omega_ld, where impacts
during stick phases leave RK4's stability region and the check computes eigenvalues). Every
check costs one ``jac`` and the Gershgorin bound (balanced where needed), against a step's s
fused ``jvp`` products (J is never formed in the loop itself): relatively more with k = 1.

    python benchmarks/bench_tangent_guard.py        # -> results/tangent_guard.{json,md}
"""

from __future__ import annotations

import json
import sys
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent
sys.path.insert(0, str(ROOT.parent))

from benchmarks.common import machine_info, median_times, paper_groups  # noqa: E402

T_SETTLE, SPAN, DT = 150.0, 10.0, 2.5e-4
SETTINGS = {"off": 0, "default (every 4)": 4, "every step": 1}


def _settled(drive: float):
    from pipsym.integrate import integrate
    from pipsym.kernels import load
    from pipsym.plugins import family_of

    k = load("pip_viv")
    p = np.asarray(paper_groups("pip_viv", Ur=6.0, mu0=0.2, drive=drive).to_array())
    y = integrate(k, family_of(k).default_state(k, p), p, (0.0, T_SETTLE), method="dopri5",
                  rtol=1e-8, atol=1e-10, max_samples=0, outputs=False).y_final
    return k.module, p, y


def main() -> None:
    from pipsym.integrate.tangent import tangent

    warnings.simplefilter("ignore")
    rows = []
    for region, drive in (("I", 1.04), ("II", 2.5)):
        mod, p, y = _settled(drive)
        for k in (1, 12):
            def run(every, k=k, mod=mod, p=p, y=y):
                return tangent(mod, y, p, (T_SETTLE, T_SETTLE + SPAN), method="rk4", dt=DT,
                               n_vectors=k, renorm_dt=0.5, stability="ignore",
                               stability_every=every)

            for every in SETTINGS.values():
                run(every)  # compile / warm
            res = {name: run(every) for name, every in SETTINGS.items()}
            times = median_times({name: (lambda e=every: run(e))
                                  for name, every in SETTINGS.items()}, repeats=7)
            off = times["off"]["cpu"][0]
            for name in SETTINGS:
                r = res[name]
                rows.append({
                    "region": region, "k": k, "guard": name,
                    "cpu_median_s": times[name]["cpu"][0], "cpu_min_s": times[name]["cpu"][1],
                    "ratio_to_off": times[name]["cpu"][0] / off,
                    "checks": r.n_stability_checks, "eigen_checks": r.info["n_eigen_checks"],
                    "unstable": r.n_unstable, "stability_ratio": r.stability_ratio,
                    "lambda_1": float(r.exponents[0]), "steps": r.n_steps})
                print({key: (f"{v:.4g}" if isinstance(v, float) else v)
                       for key, v in rows[-1].items()})
    out = ROOT / "results"
    (out / "tangent_guard.json").write_text(json.dumps(
        {"machine": machine_info(), "span": SPAN, "dt": DT, "rows": rows}, indent=1))
    lines = ["# The stability guard's cost (fixed-step RK4 tangent runs, PIP)", "",
             f"RK4, dt = {DT:g}, {SPAN:g} time units after a {T_SETTLE:g}-unit DOPRI5 "
             "transient; CPU time, median of 7 rounds run in turn "
             "(`python benchmarks/bench_tangent_guard.py`).", "",
             "| region | k | guard | CPU s | vs off | checks | eigen checks | unstable | "
             "ratio |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['region']} | {r['k']} | {r['guard']} | {r['cpu_median_s']:.3f} | "
                     f"{r['ratio_to_off']:.3f} | {r['checks']} | {r['eigen_checks']} | "
                     f"{r['unstable']} | {r['stability_ratio']:.3g} |")
    (out / "tangent_guard.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
