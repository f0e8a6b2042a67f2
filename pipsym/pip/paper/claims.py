"""The paper's claims C1-C8 (MODEL.md section 7), measured on the sweep datasets of the paper's
figures: the numbers, a verdict ("reproduced", "in part", "not") and notes.

Each sweep figure of the registry (:mod:`pipsym.pip.paper.figures`) measures its claims with the
functions here: Fig. 5 C1 and C2, Fig. 6 C3, Fig. 8 C4-C6, Fig. 14 C7, Fig. 16 C8.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..tables import coupling_frequency, paper_groups
from .sweeps import A_FIT, OMEGA_C, lockin_range, wake_labels, whirl_class

__all__ = ["CLAIMS", "VERDICTS", "claims_fig5", "claims_fig6", "claims_fig8", "claims_fig14",
           "claims_fig16", "fmt_any", "wake_table", "worst"]

VERDICTS = ("reproduced", "in part", "not")

CLAIMS: dict[str, str] = {
    "C1": "Omega_c = 1.8425 Omega_ld; riser resonance near Omega_c at Ur = 0 (Fig. 5c), a second "
          "peak near 2 Omega_c",
    "C2": "Ur = 0, mu0 = 0.02: forward whirl chi' = Omega_0, backward whirl chi' = -Omega_0 "
          "R_od/R_0 (Fig. 5a, b, d)",
    "C3": "Ur = 2.5, mu0 = 0.01: regions I-III; forward whirl settles to Omega_0 beyond about "
          "7.5 Omega_ld; CF amplitude drops sharply (Fig. 6)",
    "C4": "Ur = 6, mu0 = 0.2: I following whirl, II chaos near Omega_c, III continuous backward "
          "whirl suppressing the CF amplitude (Fig. 8)",
    "C5": "following whirl at Omega_0 = 1.04 Omega_ld: continuous contact, mean chi' ~ 0, "
          "instantaneous chi' up to ~5 Omega_0 (Fig. 9); closed ring at mu0 = 0.05 (Fig. 11)",
    "C6": "backward whirl at 3.64 Omega_ld: high-frequency IL content, stick-slip, torsion spectra "
          "with Omega_bw +- Omega_c (Figs. 10, 12, 13)",
    "C7": "single riser tuned to Omega_c locks in over about [4, 9], peak at Ur ~ 8; the PIP "
          "(gap 5) narrows it to about [3.8, 7], peak at Ur ~ 6, lower CF amplitude (Fig. 14)",
    "C8": "gap ratio 2.5: peak moves to Ur ~ 6.5, larger CF and IL amplitudes, IL grows again "
          "past Ur ~ 11 (Fig. 16); trajectories of Figs. 15, 17",
}


def worst(*verdicts: str) -> str:
    vs = [v for v in verdicts if v in VERDICTS]
    return max(vs, key=VERDICTS.index) if vs else "not"


def _f(x: float, nd: int = 3) -> str:
    return "nan" if x is None or not np.isfinite(x) else f"{x:.{nd}g}"


def fmt_any(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, Mapping):
        return "{" + ", ".join(f"{k}: {fmt_any(x)}" for k, x in v.items()) + "}"
    if isinstance(v, list | tuple):
        return "[" + ", ".join(fmt_any(x) for x in v) + "]"
    return str(v)


def _np(ds, var: str) -> np.ndarray:
    return np.asarray(ds[var].values, dtype=float)


# ----------------------------------------------------------------------------------------------
# measurements
# ----------------------------------------------------------------------------------------------


def _c1(ds5) -> dict[str, Any]:
    g = paper_groups("pip_dry", Ur=0.0, mu0=0.02, drive=1.0)
    oc = coupling_frequency(g) / g.Omega_ld
    drive = ds5["drive"].values
    rr = np.nanmax(_np(ds5, "rr_max"), axis=(0, 1))
    step = float(np.min(np.diff(drive)))
    w1 = (drive >= 1.2) & (drive <= 2.8)
    w2 = (drive > 2.8) & (drive <= 4.8)
    p1 = float(drive[w1][np.nanargmax(rr[w1])])
    p2 = float(drive[w2][np.nanargmax(rr[w2])])
    base = float(np.nanmedian(rr[(drive > 4.8) & (drive < 7.0)]))
    ok1 = abs(p1 - oc) <= max(0.25, step)
    ok2 = abs(p2 - 2 * oc) <= max(0.5, step)
    verdict = "reproduced" if ok1 and ok2 else ("in part" if ok1 or ok2 else "not")
    return {
        "measured": (f"Omega_c/Omega_ld = {oc:.4f} (eq. 33 with eta_m = m_d/m_rs, E8). Fig. 5 "
                     f"sweeps: R_r,max (max over all lines) peaks at Omega_0 = {p1:.2f} Omega_ld "
                     f"({rr[drive == p1][0]:.3g} d_or) near Omega_c = {oc:.3f} and at {p2:.2f} "
                     f"({rr[drive == p2][0]:.3g}) near 2 Omega_c = {2 * oc:.3f}; median "
                     f"{base:.3g} for 4.8 < Omega_0 < 7 (grid step {step:.2f})"),
        "verdict": verdict, "figures": ["fig5"],
        "numbers": {"Omega_c": oc, "peak1": p1, "peak2": p2},
    }


def _c2(ds5) -> dict[str, Any]:
    gap = float(ds5["groups"].sel(param="R_od").values.flat[0]
                / ds5["groups"].sel(param="R_0").values.flat[0])
    r = _np(ds5, "whirl_ratio").ravel()
    cf = _np(ds5, "contact_fraction").ravel()
    cls = whirl_class(r, gap)
    fw, bw = cls == "forward", cls == "backward"
    fw_free, fw_contact = fw & (cf < 0.01), fw & (cf > 0.99)
    bw_c = bw & (cf > 0.99)
    msg = (f"{r.size} sweep points (2 directions x {ds5['seed'].size} seeds x "
           f"{ds5['drive'].size} drive speeds): forward whirl at {int(fw.sum())} points "
           f"(chi'/Omega_0 = {_f(np.mean(r[fw]), 4)}, max |dev| {_f(np.max(np.abs(r[fw] - 1)), 2)}"
           f"; {int(fw_free.sum())} without contact, {int(fw_contact.sum())} in continuous "
           f"contact); backward whirl at {int(bw.sum())} points, {int(bw_c.sum())} in continuous "
           f"contact, chi'/Omega_0 = {_f(np.mean(r[bw]), 4)} +- {_f(np.std(r[bw]), 2)} "
           f"(rolling without slip, E7: -R_od/R_0 = {-gap:g}; the printed -R_or/R_0 = "
           f"{-0.5 / float(ds5['groups'].sel(param='R_0').values.flat[0]):.3g} is not seen)")
    drives = np.broadcast_to(ds5["drive"].values, ds5["whirl_ratio"].shape).ravel()
    gapzone = (drives > OMEGA_C) & (drives < 4.0)
    upper = drives[fw_contact]
    if upper.size:
        lo_b, hi_b = upper[upper < OMEGA_C], upper[upper > OMEGA_C]
        lo_txt = f"[{_f(lo_b.min())}, {_f(lo_b.max())}]" if lo_b.size else "none"
        hi_txt = f"[{_f(hi_b.min())}, {_f(hi_b.max())}]" if hi_b.size else "none"
        msg += (f"; the upper (contact) forward-whirl branch occurs below Omega_c at "
                f"{lo_txt} and above it at {hi_txt} Omega_ld, at "
                f"{int((fw_contact & gapzone).sum())} points between Omega_c and 2 Omega_lr = "
                "4 Omega_ld (the paper: only the lower branch in the green and pink regions)")
    ok = fw.sum() > 0 and bw.sum() > 0 and abs(np.mean(r[bw]) + gap) < 0.1 * gap
    return {"measured": msg, "verdict": "reproduced" if ok else "in part",
            "figures": ["fig5"]}


def _settle(drive: np.ndarray, ok: np.ndarray) -> float:
    """Smallest drive from which ``ok`` holds to the end."""
    if not ok[-1]:
        return math.nan
    k = len(ok) - 1
    while k > 0 and ok[k - 1]:
        k -= 1
    return float(drive[k])


def _c3(ds6) -> dict[str, Any]:
    drive = ds6["drive"].values
    parts, x2s, x3s, drops = [], [], [], []
    for d in ds6["direction"].values:
        x = ds6.sel(direction=d, seed=ds6["seed"].values[0])
        r, cf, a = _np(x, "whirl_ratio"), _np(x, "contact_fraction"), _np(x, "cf_amplitude")
        om = _np(x, "Omega_0")
        fluct = (_np(x.sel(stat="max", output="dchi"), "out_stats")
                 - _np(x.sel(stat="min", output="dchi"), "out_stats")) / om
        locked = (np.abs(r - 1.0) < 0.01) & (cf > 0.99)
        X2 = _settle(drive, locked)  # continuous-contact forward whirl from here (region II)
        X3 = {th: _settle(drive, locked & (fluct < th)) for th in (0.1, 0.05, 0.025)}
        if np.isfinite(X2):
            below, above = a[drive < X2], a[drive >= X2]
            drop = float(np.mean(above) / np.mean(below)) if below.size else math.nan
        else:
            drop = math.nan
        x2s.append(X2)
        x3s.append(X3[0.05])
        drops.append(drop)
        parts.append(
            f"{d}: region I (collisions, contact fraction {_f(np.median(cf[drive < X2]), 2)}, "
            f"mean chi'/Omega_0 scattered) up to {_f(X2)}; from Omega_0 = {_f(X2)} Omega_ld "
            f"continuous-contact forward whirl with mean chi' = Omega_0 (region II), the "
            f"instantaneous chi' fluctuating by {_f(fluct[drive >= X2][0], 2)} Omega_0 at its "
            f"start; the fluctuation (max - min of chi') falls below 10 % / 5 % / 2.5 % of "
            f"Omega_0 from {_f(X3[0.1])} / {_f(X3[0.05])} / {_f(X3[0.025])} Omega_ld on "
            f"(region III); mean CF amplitude from region II on / in region I = {_f(drop, 2)} "
            f"({_f(np.mean(a[drive < X2]), 2)} -> {_f(np.mean(a[drive >= X2]), 2)} d_or)")
    X3 = float(np.nanmax(x3s)) if np.any(np.isfinite(x3s)) else math.nan
    X2 = float(np.nanmin(x2s)) if np.any(np.isfinite(x2s)) else math.nan
    drop = float(np.nanmax(drops)) if np.any(np.isfinite(drops)) else math.nan
    # the paper's Fig. 6a plots the *mean* whirl speed: it settles at 7.5 Omega_ld there
    if np.isfinite(X2) and abs(X2 - 7.5) <= 0.75 and drop < 0.6:
        verdict = "reproduced"
    elif np.isfinite(X2) and drop < 0.6:
        verdict = "in part"
    else:
        verdict = "not"
    note = ("The CF amplitude drops sharply (to about a third) once the forward whirl is in "
            "continuous contact, and the whirl then converges to the drive, as the paper says. "
            f"But the mean whirl speed (what Fig. 6a plots) locks to Omega_0 already at {_f(X2)}"
            " Omega_ld, not 7.5, and a region II where the mean whirl speed fluctuates around "
            "Omega_0 does not appear: from there on only the instantaneous fluctuation of chi' "
            "decays, smoothly; it falls below 5 % of Omega_0 at "
            f"{_f(X3)} Omega_ld (a threshold we chose, so not evidence for the paper's 7.5).")
    return {"measured": "; ".join(parts), "verdict": verdict, "figures": ["fig6"],
            "notes": note}


def _c4(ds8) -> dict[str, Any]:
    drive = ds8["drive"].values
    parts, oks = [], []
    for d in ds8["direction"].values:
        x = ds8.sel(direction=d, seed=ds8["seed"].values[0])
        r, cf, a = _np(x, "whirl_ratio"), _np(x, "contact_fraction"), _np(x, "cf_amplitude")
        pc = np.asarray(x["poincare"].sel(state="x_r").values, dtype=float)
        spread = np.nanstd(pc, axis=1)
        follow = (cf > 0.95) & (np.abs(r) < 0.25)
        low = drive < OMEGA_C + 0.65
        # region I: following whirl at (nearly) every drive below ~Omega_c (the ratio is noisy
        # at the smallest drives, where Omega_0 -> 0)
        i_end = (float(drive[follow & low].max())
                 if (follow & low).sum() >= 0.7 * max(int((drive < OMEGA_C).sum()), 1)
                 else math.nan)
        bw = (np.abs(r + 5.0) < 0.25) & (cf > 0.99)
        iii = _settle(drive, bw)
        two = (drive > i_end) & (drive < iii) if np.isfinite(iii) else drive > i_end
        ii = (f"[{_f(drive[two].min())}, {_f(drive[two].max())}]" if two.any() else "none")
        cf_min = float(np.min(cf[two])) if two.any() else math.nan
        sup = float(a[-1] / np.mean(a[follow])) if follow.any() else math.nan
        sp1 = float(np.nanmedian(spread[follow])) if follow.any() else math.nan
        sp2 = float(np.nanmedian(spread[two])) if two.any() else math.nan
        parts.append(
            f"{d}: region I (contact fraction > 0.95, |mean chi'| < 0.25 Omega_0) up to "
            f"{_f(i_end)} Omega_ld; region II {ii} (contact fraction down to {_f(cf_min, 2)}, "
            f"Poincare spread of x_r {_f(sp2, 2)} against {_f(sp1, 2)} in I); region III "
            f"(chi' = -5 Omega_0 within 5 %, continuous contact) from {_f(iii)} on; CF "
            f"amplitude at the highest drive / region I = {_f(sup, 3)}")
        oks.append(np.isfinite(i_end) and np.isfinite(iii) and two.any() and sup < 0.9
                   and abs(i_end - OMEGA_C) < 0.8)
    verdict = "reproduced" if all(oks) else ("in part" if any(oks) else "not")
    return {"measured": "; ".join(parts), "verdict": verdict, "figures": ["fig8"],
            "notes": (f"Omega_c = {OMEGA_C:.3f} Omega_ld: region II begins right above it, as "
                      "the paper says; the Poincare samples scatter there (chaos) and collapse "
                      "to a few values in region I. The backward whirl lowers the CF amplitude, "
                      "but it stays above 1 d_or: the riser's VIV with Table 2's wake coupling "
                      "is large (see C7), so the suppression is moderate")}


def _near(ds, drive: float):
    i = int(np.argmin(np.abs(ds["drive"].values - drive)))
    return ds.isel(drive=i), float(ds["drive"].values[i])


def _c5(ds8) -> dict[str, Any]:
    x, d = _near(ds8.sel(direction="up", seed=ds8["seed"].values[0]), 1.04)
    om = float(x["Omega_0"])
    dmax = float(x["out_stats"].sel(stat="max", output="dchi")) / om
    dmin = float(x["out_stats"].sel(stat="min", output="dchi")) / om
    msg = (f"sweep point Omega_0 = {d:.3g} Omega_ld (up): mean chi'/Omega_0 = "
           f"{float(x['whirl_ratio']):.3f}, contact fraction {float(x['contact_fraction']):.3f}, "
           f"instantaneous chi'/Omega_0 in [{dmin:.1f}, {dmax:.1f}]")
    ok = (abs(float(x["whirl_ratio"])) < 0.2 and float(x["contact_fraction"]) > 0.95
          and dmax > 2.0)
    return {"measured": msg, "verdict": "reproduced" if ok else "in part",
            "figures": ["fig8", "fig9", "fig11"]}


def _c6(ds8) -> dict[str, Any]:
    x, d = _near(ds8.sel(direction="up", seed=ds8["seed"].values[0]), 3.64)
    om = ds8["omega"].values
    r = float(x["whirl_ratio"])
    bw = -r * d  # |Omega_bw| / Omega_ld
    spec = np.asarray(x["spectrum"].sel(var="psi").values, dtype=float)
    bg = float(np.nanmedian(spec[(om > 0.5) & (om < 40)]))

    def peak_near(f: float) -> tuple[float, float]:
        w = np.abs(om - f) <= 0.6
        j = int(np.argmax(np.where(w, spec, -1)))
        return float(om[j]), float(spec[j] / bg)

    combos = {"Omega_bw - Omega_c": bw - OMEGA_C, "Omega_bw": bw, "Omega_bw + Omega_c":
              bw + OMEGA_C}
    found = {k: peak_near(f) for k, f in combos.items()}
    il = x["peaks"].sel(var="x_r", peak="omega").values
    msg = (f"sweep point Omega_0 = {d:.3g} Omega_ld (up): mean chi'/Omega_0 = {r:.3f} "
           f"(|Omega_bw| = {bw:.2f} Omega_ld), contact fraction "
           f"{float(x['contact_fraction']):.3f}; torsion spectrum peaks, height over the median "
           "background: " + ", ".join(f"{k} ({combos[k]:.2f}): at {v[0]:.2f}, x{v[1]:.0f}"
                                      for k, v in found.items())
           + f"; strongest IL (x_r) frequencies {', '.join(f'{v:.2f}' for v in il)} Omega_ld")
    ok = abs(r + 5.0) < 0.25 and all(v[1] > 10 for v in found.values())
    return {"measured": msg, "verdict": "reproduced" if ok else "in part",
            "figures": ["fig8", "fig10", "fig12", "fig13"],
            "notes": ("Fig. 12: the drill string's cross-flow motion y_d is dominated by Omega_c "
                      "and its in-line motion x_d by 2 Omega_c, as the paper's text says of "
                      "'cross-flow' and 'in-line'; its text calls panel (a) cross-flow although "
                      "the caption labels (a) x_d, which is in-line (X is the flow direction). "
                      "The backward whirl |Omega_bw| = 5 Omega_0 shows in both, weakly, and the "
                      "torsion carries |Omega_bw| +- k Omega_c.")}


def _lock(ds, d: str = "up") -> tuple[float, float, float, float, float]:
    x = ds.sel(direction=d, seed=ds["seed"].values[0])
    lo, hi, pk, amax = lockin_range(ds["Ur"].values, _np(x, "cf_amplitude"))
    return lo, hi, pk, amax, float(np.nanmax(_np(x, "il_amplitude")))


def _lock_txt(t: tuple[float, ...]) -> str:
    lo, hi, pk, amax, il = t
    return (f"[{lo:.3g}, {hi:.3g}], peak at Ur = {pk:.3g} (CF {amax:.2f}, IL max {il:.2f} "
            f"d_or)")


def _c7(data: Mapping[str, Any], q: str) -> dict[str, Any]:
    rows = {}
    for tag in ("A20", "A10"):
        for kind in ("single", "pip5"):
            ds = data[f"fig14_{kind}_{tag}{q}"]
            for d in ds["direction"].values:
                rows[(tag, kind, str(d))] = _lock(ds, str(d))
    parts = []
    for tag, A in (("A20", "A = 20 (Table 2)"), ("A10", f"A = {A_FIT:g}")):
        parts.append(f"{A}: single riser up {_lock_txt(rows[(tag, 'single', 'up')])}; PIP up "
                     f"{_lock_txt(rows[(tag, 'pip5', 'up')])}"
                     + (f", down {_lock_txt(rows[(tag, 'pip5', 'down')])}"
                        if (tag, "pip5", "down") in rows else ""))

    def matches(tag: str) -> bool:
        s, p = rows[(tag, "single", "up")], rows[(tag, "pip5", "up")]
        return (abs(s[0] - 4) <= 0.6 and abs(s[1] - 9) <= 0.75 and abs(s[2] - 8) <= 0.9
                and abs(p[1] - 7) <= 0.75 and abs(p[2] - 6) <= 0.9 and p[3] < s[3])

    a20, a10 = matches("A20"), matches("A10")
    verdict = "reproduced" if a20 else ("in part" if a10 else "not")
    notes = ("With Table 2's A = 20 the lock-in of both the single riser and the PIP is far wider "
             "than the paper's and the CF amplitudes exceed 2 d_or, as MODEL.md's first "
             "transcription found. The wake investigation below shows that the wake coupling "
             f"is the cause: halving it (A = {A_FIT:g}, eps = 0.08 kept) gives the single "
             "riser's [4, 9] with its peak at 8 and then the PIP's narrowing to about [3.5, 7] "
             "with its peak near 6-6.5 and a lower CF amplitude, without any other change. E9 "
             "(1 + x_r'^2) changes little; E10 (literal added mass, fluid force x pi) widens the "
             "range further. So C7 reproduces with A = 10, not with the printed A = 20 -- a "
             "factor 2 in the paper's wake coupling (for example A/2 in its code, or a "
             "different scaling of q) is the most likely explanation; we cannot decide which "
             "without the authors' code or Qu & Metrikine's paper.")
    return {"measured": "; ".join(parts), "verdict": verdict,
            "figures": ["fig14", "fig14_A10", "wake_investigation"], "notes": notes,
            "numbers": {f"{k[0]}_{k[1]}_{k[2]}": v for k, v in rows.items()}}


def _c8(data: Mapping[str, Any], q: str) -> dict[str, Any]:
    parts, rows = [], []
    for tag, A in (("A20", "A = 20"), ("A10", f"A = {A_FIT:g}")):
        g5, g25 = data[f"fig14_pip5_{tag}{q}"], data[f"fig16_pip25_{tag}{q}"]
        Ur = g25["Ur"].values
        sub = []
        for d in g25["direction"].values:
            d = str(d)
            l5, l25 = _lock(g5, d), _lock(g25, d)
            x25 = g25.sel(direction=d, seed=g25["seed"].values[0])
            il = _np(x25, "il_amplitude")
            mid = il[(Ur >= 9.5) & (Ur <= 11.0)]
            late = il[Ur > 11.0]
            grow = (float(np.nanmax(late) / np.nanmin(mid))
                    if late.size and mid.size else math.nan)
            rel = float(np.nanmax(late) / l25[4]) if late.size else math.nan
            sub.append(f"{d}: gap 2.5 {_lock_txt(l25)} vs gap 5 {_lock_txt(l5)}; IL for "
                       f"Ur > 11 up to {np.nanmax(late) if late.size else math.nan:.3f} "
                       f"(x{grow:.2g} of its minimum in [9.5, 11], {rel:.2g} of the lock-in IL "
                       "maximum)")
            rows.append({"tag": tag, "dir": d, "peak": l25[2], "larger_cf": l25[3] > l5[3],
                         "larger_il": l25[4] > l5[4], "grow": grow, "rel": rel})
        parts.append(f"{A}: " + "; ".join(sub))

    def full(r: dict) -> bool:
        return (abs(r["peak"] - 6.5) <= 0.75 and r["larger_cf"] and r["larger_il"]
                and r["grow"] > 2.0)

    a20 = [r for r in rows if r["tag"] == "A20"]
    if all(full(r) for r in a20):
        verdict = "reproduced"
    elif any(full(r) or (r["larger_cf"] and r["larger_il"]) for r in rows):
        verdict = "in part"
    else:
        verdict = "not"
    larger = [f"{r['tag']} {r['dir']}" for r in rows if r["larger_cf"] and r["larger_il"]]
    at65 = [f"{r['tag']} {r['dir']} ({r['peak']:.3g})" for r in rows
            if abs(r["peak"] - 6.5) <= 0.75]
    grows = [f"{r['tag']} {r['dir']} (x{r['grow']:.2g})" for r in rows if r["grow"] > 2.0]
    notes = (f"Larger CF and IL peak amplitudes at gap ratio 2.5: {', '.join(larger) or 'none'}. "
             f"CF peak within 0.75 of Ur = 6.5: {', '.join(at65) or 'none'} (the lock-in is "
             "hysteretic: sweeping up, the smaller gap holds the lock-in to higher Ur, sweeping "
             "down it drops out near 7). IL growing again past Ur = 11 (more than twice its "
             f"minimum in [9.5, 11]): {', '.join(grows) or 'none'}. With Table 2's A = 20 the "
             "lock-in is as wide as in C7 and the peak lies near Ur = 9.5-11.5, so the peak "
             "position is not reproduced there. Trajectories (Figs. 15, 17) are single runs "
             "(pipsym.pip.paper.cases).")
    return {"measured": "; ".join(parts), "verdict": verdict,
            "figures": ["fig16", "fig16_A10", "fig15", "fig17"], "notes": notes}


def _q(quick: bool) -> str:
    return "_quick" if quick else ""


def claims_fig5(data: Mapping[str, Any], quick: bool) -> dict[str, dict[str, Any]]:
    """C1 and C2 from the Fig. 5 sweeps."""
    ds5 = data[f"fig5{_q(quick)}"]
    return {"C1": _c1(ds5), "C2": _c2(ds5)}


def claims_fig6(data: Mapping[str, Any], quick: bool) -> dict[str, dict[str, Any]]:
    """C3 from the Fig. 6 sweeps."""
    return {"C3": _c3(data[f"fig6{_q(quick)}"])}


def claims_fig8(data: Mapping[str, Any], quick: bool) -> dict[str, dict[str, Any]]:
    """C4, C5 and C6 from the Fig. 8 sweeps."""
    ds8 = data[f"fig8{_q(quick)}"]
    return {"C4": _c4(ds8), "C5": _c5(ds8), "C6": _c6(ds8)}


def claims_fig14(data: Mapping[str, Any], quick: bool) -> dict[str, dict[str, Any]]:
    """C7 from the Fig. 14 sweeps."""
    return {"C7": _c7(data, _q(quick))}


def claims_fig16(data: Mapping[str, Any], quick: bool) -> dict[str, dict[str, Any]]:
    """C8 from the Fig. 16 sweeps."""
    return {"C8": _c8(data, _q(quick))}


def wake_table(data: Mapping[str, Any], quick: bool) -> list[str]:
    labels = wake_labels(quick)
    lines = ["| model | lock-in (up) | peak Ur | peak CF (d_or) | IL max (d_or) |",
             "|---|---|---|---|---|"]
    for key, lab in labels.items():
        if key not in data:
            continue
        lo, hi, pk, amax, il = _lock(data[key], "up")
        lines.append(f"| {lab} | [{lo:.3g}, {hi:.3g}] | {pk:.3g} | {amax:.2f} | {il:.2f} |")
    lines.append("| paper (C7): single riser | [4, 9] | 8 | | |")
    lines.append("| paper (C7): PIP gap 5 | [3.8, 7] | 6 | | |")
    return lines
