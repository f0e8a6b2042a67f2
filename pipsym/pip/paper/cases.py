"""The paper's single-run cases (Figs. 7, 9, 10, 11, 13, 15, 17): parameters, runs, their
figures and the numbers behind claims C5 and C6.

Each case is a :class:`Case` (its parameters and run length); the figure registry
(:mod:`pipsym.pip.paper.figures`) pairs it with its plot function (``plot_*_case(name, runs,
save)``, ``save(figure, tag)`` writes ``<name>_<tag>.png``) and claims function below.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ... import plots
from ...analysis import dominant_frequencies
from ...result import SimulationResult, simulate
from ...validation import ParameterError
from .. import plots as pip_plots
from ..measures import contact, contact_fraction, mean_whirl_speed, slip_velocity, whirl_speed
from ..tables import coupling_frequency, paper_groups

__all__ = ["CASES", "Case", "Saver", "claims_c5", "claims_c6", "claims_torsion", "plot_orbits_case",
           "plot_torsion_case", "plot_ur_orbits_case", "plot_whirl_case", "run_case",
           "whirl_switches"]


@dataclass(frozen=True)
class Case:
    """A named single run: variant, the paper's parameters and the run length.

    ``t_end``/``t_transient`` are the full lengths; ``quick`` runs use ``quick_t_end`` and
    ``quick_t_transient``.
    """

    name: str
    description: str
    params: dict[str, Any]
    variant: str = "pip_viv"
    t_end: float = 1500.0
    t_transient: float = 1000.0
    quick_t_end: float = 500.0
    quick_t_transient: float = 300.0
    extra_runs: tuple[dict[str, Any], ...] = field(default_factory=tuple)


CASES: dict[str, Case] = {
    "fig7": Case("fig7", "Forward whirling at Ur = 2.5, mu0 = 0.01, Omega_0 = 9 Omega_ld",
                 dict(Ur=2.5, mu0=0.01, drive=9.0)),
    "fig9": Case("fig9", "Following whirling at Ur = 6, mu0 = 0.2, Omega_0 = 1.04 Omega_ld",
                 dict(Ur=6.0, mu0=0.2, drive=1.04)),
    "fig10": Case("fig10", "Backward whirling at Ur = 6, mu0 = 0.2, Omega_0 = 3.64 Omega_ld",
                  dict(Ur=6.0, mu0=0.2, drive=3.64)),
    "fig11": Case("fig11", "Following whirling at mu0 = 0.05 (Ur = 6, 1.04 Omega_ld)",
                  dict(Ur=6.0, mu0=0.05, drive=1.04)),
    "fig13": Case("fig13", "Torsion spectra at 1.04 and 3.64 Omega_ld (Ur = 6, mu0 = 0.2)",
                  dict(Ur=6.0, mu0=0.2, drive=1.04), extra_runs=(dict(drive=3.64),)),
    "fig15": Case("fig15", "Axis trajectories at gap ratio 5 for Ur = 4, 5, 6, 7 (drive 3.64 "
                  "Omega_ld, mu0 = 0.2: our assumption, the paper does not state them)",
                  dict(Ur=4.0, mu0=0.2, drive=3.64, gap_ratio=5.0),
                  extra_runs=(dict(Ur=5.0), dict(Ur=6.0), dict(Ur=7.0))),
    "fig17": Case("fig17", "Axis trajectories at gap ratio 2.5 for Ur = 4, 5, 6, 7 (drive 3.64 "
                  "Omega_ld, mu0 = 0.2: our assumption)",
                  dict(Ur=4.0, mu0=0.2, drive=3.64, gap_ratio=2.5),
                  extra_runs=(dict(Ur=5.0), dict(Ur=6.0), dict(Ur=7.0))),
}


def _run(case: Case, quick: bool, overrides: dict[str, Any] | None = None) -> SimulationResult:
    kw = {**case.params, **(overrides or {})}
    groups = paper_groups(case.variant, **kw)
    t_end = case.quick_t_end if quick else case.t_end
    t_tr = case.quick_t_transient if quick else case.t_transient
    return simulate(case.variant, groups, t_end=t_end, t_transient=t_tr, dt_out=0.02)


def run_case(name: str, quick: bool = False) -> list[SimulationResult]:
    """Run a case (and its extra runs); the first result is the case's main run."""
    if name not in CASES:
        raise ParameterError(f"case = {name!r} is not known: allowed {', '.join(CASES)}")
    case = CASES[name]
    runs = [_run(case, quick)]
    runs += [_run(case, quick, extra) for extra in case.extra_runs]
    for r in runs:
        if not r.success:
            raise RuntimeError(f"case {name}: the run failed: {r.message}")
    return runs


def whirl_switches(res: SimulationResult) -> int:
    """Number of sign changes of the whirl speed chi' while in contact (FW/BW switches)."""
    w = whirl_speed(res)[contact(res) > 0.5]
    s = np.sign(w[np.abs(w) > 1e-9])
    return int(np.count_nonzero(s[1:] != s[:-1]))


def _riser_period(res: SimulationResult) -> float:
    f = dominant_frequencies(res.spectrum("y_r"), n=1)
    return float(2 * np.pi / f[0]) if f.size else float("nan")


def claims_c5(res: SimulationResult) -> dict[str, Any]:
    w0 = res.params["Omega_0"]
    window = res.t[-1] - res.t[0]
    periods = window / _riser_period(res)
    corr = float(np.corrcoef(res["y_d"], res["y_r"])[0, 1])
    peak = float(np.percentile(np.abs(whirl_speed(res)), 99.5) / w0)
    m = dict(contact_fraction=contact_fraction(res),
             mean_whirl_over_drive=mean_whirl_speed(res) / w0,
             peak_whirl_over_drive=peak,
             switches_per_cf_cycle=whirl_switches(res) / periods,
             corr_y_d_y_r=corr)
    ok = (m["contact_fraction"] > 0.95 and abs(m["mean_whirl_over_drive"]) < 0.2
          and m["switches_per_cf_cycle"] >= 2 and corr > 0.9)
    m["verdict"] = "reproduced" if ok and 3 <= peak <= 8 else ("in part" if ok else "not")
    return m


def claims_c6(res: SimulationResult) -> dict[str, Any]:
    p = res.params
    w0 = p["Omega_0"]
    in_contact = contact(res) > 0.5
    stick = np.abs(slip_velocity(res)) <= p["v_st"]
    stick_fraction = float(np.count_nonzero(stick & in_contact) / max(1, in_contact.sum()))
    s = res.spectrum("x_r")
    wc = coupling_frequency(p)
    hf = float(s.amplitude[s.omega > 4 * wc].sum() / max(s.amplitude.sum(), 1e-300))
    m = dict(mean_whirl_over_drive=mean_whirl_speed(res) / w0,
             gap_ratio=p["R_od"] / p["R_0"], contact_fraction=contact_fraction(res),
             stick_fraction_in_contact=stick_fraction, il_spectrum_share_above_4_Omega_c=hf)
    bw = abs(m["mean_whirl_over_drive"] + m["gap_ratio"]) < 0.15 * m["gap_ratio"]
    m["verdict"] = "reproduced" if bw and stick_fraction > 0 and hf > 0.01 else (
        "in part" if bw else "not")
    return m



def _window_last(res: SimulationResult, n_periods: float = 3.0) -> tuple[float, float]:
    T = _riser_period(res)
    return float(res.t[-1] - n_periods * T), float(res.t[-1])


def _ur_of(res: SimulationResult) -> float:
    return 1.0 / (res.params["St"] * res.params["Omega_lr"])  # Omega_lr = 1/(St Ur)


Saver = Callable[[Any, str], None]


def plot_whirl_case(name: str, runs: list[SimulationResult], save: Saver) -> None:
    """Figs. 9, 10, 11: whirl speed, time histories, slip velocity, orbits."""
    res = runs[0]
    a, b = _window_last(res)
    save(pip_plots.whirl_speed(res, a, b), "a_whirl_speed")
    save(plots.time_histories(res, ("y_d", "y_r"), a, b), "b_y")
    save(plots.time_histories(res, ("x_d", "x_r"), a, b), "b_x")
    save(pip_plots.slip_velocity(res, a, b), "d_slip_velocity")
    save(pip_plots.axis_trajectories(res, res.t[0], b, title=CASES[name].description),
         "efg_orbits")
    if name == "fig11":
        save(pip_plots.phase_trajectory(res, a, b), "b_phase")


def plot_orbits_case(name: str, runs: list[SimulationResult], save: Saver) -> None:
    """Fig. 7: the orbits of the last 100 time units."""
    res = runs[0]
    _, b = _window_last(res)
    save(pip_plots.axis_trajectories(res, b - 100.0, b, title=CASES[name].description),
         "orbits")


def plot_torsion_case(name: str, runs: list[SimulationResult], save: Saver) -> None:
    """Fig. 13: torsion and drill-string spectra at 1.04 and 3.64 Omega_ld."""
    res, r2 = runs[0], runs[1]
    p = res.params
    wc = coupling_frequency(p)
    save(plots.spectra(res, ("psi", "x_d", "y_d"), marks={"Ωc": wc, "2Ωc": 2 * wc},
                       omega_max=12 * p["Omega_ld"], unit="Omega_ld"), "a_spectra_1.04")
    wbw = mean_whirl_speed(r2)
    save(plots.spectra(r2, ("psi", "x_d", "y_d"), marks={
        "Ωc": wc, "|Ωbw|": wbw, "|Ωbw|-Ωc": abs(wbw) - wc, "|Ωbw|+Ωc": abs(wbw) + wc},
        omega_max=30 * p["Omega_ld"], unit="Omega_ld"), "b_spectra_3.64")


def plot_ur_orbits_case(name: str, runs: list[SimulationResult], save: Saver) -> None:
    """Figs. 15, 17: orbits at Ur = 4, 5, 6, 7."""
    for r in runs:
        aa, bb = _window_last(r, 6)
        save(pip_plots.axis_trajectories(r, aa, bb, title=f"{CASES[name].description}: "
                                         f"Ur = {_ur_of(r):.1f}"), f"Ur{_ur_of(r):.1f}")


def claims_torsion(runs: list[SimulationResult]) -> dict[str, Any]:
    p = runs[1].params
    wc = coupling_frequency(p)
    peaks = dominant_frequencies(runs[1].spectrum("psi"), n=8)
    wbw = abs(mean_whirl_speed(runs[1]))
    combos = {"|Obw|-Oc": wbw - wc, "|Obw|+Oc": wbw + wc, "|Obw|": wbw}
    near = {k: float(np.min(np.abs(peaks - v)) / p["Omega_ld"]) for k, v in combos.items()}
    found = sum(v < 0.25 for v in near.values())
    return {"psi_peaks_over_Omega_ld": (peaks / p["Omega_ld"]).round(3).tolist(),
            "distance_to_combination_over_Omega_ld": near,
            "verdict": "reproduced" if found >= 2 else ("in part" if found else "not")}
