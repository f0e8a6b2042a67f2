"""The sweeps of the paper's sweep figures (Figs. 5, 6, 8, 12, 14, 16, the wake-model
investigation) and the measures read from them (whirl class, lock-in range).

The figure registry (:mod:`pipsym.pip.paper.figures`) runs them;
:mod:`pipsym.pip.paper.sweep_plots` draws them.

Choices (the paper does not state them; see also :mod:`pipsym.pip.states`)
----------------------------------------------------------------------
- Run lengths in riser periods 2 pi / w_lr: full runs 30 transient + 30 observed per point
  (60 for the first point of a line) for the drive sweeps, 40 + 40 for the Ur sweeps; quick runs
  10 + 10 and 15 + 15.
- Poincare samples: stroboscopic at the drive period without flow (Fig. 5d: the unbalance
  forcing is periodic in the drive); the section dy_r = 0 upward with flow (Figs. 6b, 8b: the
  vortex shedding has its own clock, so the drive period is not a period of the motion);
  both show x_r as the paper's do.
- Fig. 5: random initial conditions (:func:`pipsym.pip.random_state`), several seeds, sweeps
  up and down. Figs. 6, 8: one random start per direction. Figs. 14, 16: continuation in Ur from
  :func:`pipsym.pip.default_state`, up ("upper branch", solid) and down (dashed), at the drive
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

from collections.abc import Mapping

import numpy as np

from ...sweep import RunConfig, Sweep, continuation
from ..tables import coupling_frequency, paper_groups

__all__ = ["A_FIT", "GAP_DRIVE", "OMEGA_C", "drive_grid", "fig5_sweeps", "fig6_sweeps",
           "fig8_sweeps", "fig14_sweeps", "fig16_sweeps", "lockin_range", "wake_figure_sweeps",
           "wake_labels", "wake_sweeps", "whirl_class"]

GAP_DRIVE = 3.64
"""Drive speed / Omega_ld of the Ur sweeps of Figs. 14 and 16 (our choice, module docstring)."""

OMEGA_C = coupling_frequency(paper_groups("pip_dry", Ur=0.0, mu0=0.02, drive=1.0)) / paper_groups(
    "pip_dry", Ur=0.0, mu0=0.02, drive=1.0)["Omega_ld"]
"""Omega_c / Omega_ld = 1.8425 (eq. 33, E8)."""

A_FIT = 10.0
"""The wake coupling A that reproduces C7's single-riser lock-in range (half of Table 2's)."""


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


def fig5_sweeps(quick: bool = False) -> dict[str, Sweep]:
    """Fig. 5: Ur = 0, mu0 = 0.02, drive sweeps up and down from random starts, 4 seeds."""
    drives = np.round(np.linspace(0.2, 10.0, 25) if quick else np.linspace(0.1, 10.0, 100), 6)
    s = continuation("pip_dry", "drive", drives, fixed={"Ur": 0.0, "mu0": 0.02},
                     seeds=(0, 1) if quick else (0, 1, 2, 3),
                     run=_drive_run(quick, "period", ()), name=f"fig5{_sfx(quick)}")
    return {s.name: s}


def drive_grid(quick: bool = False) -> np.ndarray:
    """The drive speeds Omega_0 / Omega_ld of the pip_viv drive sweeps (Figs. 6, 8, 12 and the
    lambda_1 figure ``lyap8``): 200 in [0.05, 10] (quick: 30 in [0.2, 10])."""
    return np.round(np.linspace(0.2, 10.0, 30) if quick else np.linspace(0.05, 10.0, 200), 6)


def _drive_sweep(key: str, Ur: float, mu0: float, quick: bool) -> dict[str, Sweep]:
    s = continuation("pip_viv", "drive", drive_grid(quick), fixed={"Ur": Ur, "mu0": mu0},
                     run=_drive_run(quick, "section", None), name=f"{key}{_sfx(quick)}")
    return {s.name: s}


def fig6_sweeps(quick: bool = False) -> dict[str, Sweep]:
    """Fig. 6: Ur = 2.5, mu0 = 0.01, drive sweeps up and down."""
    return _drive_sweep("fig6", 2.5, 0.01, quick)


def fig8_sweeps(quick: bool = False) -> dict[str, Sweep]:
    """Figs. 8 and 12: Ur = 6, mu0 = 0.2, drive sweeps up and down."""
    return _drive_sweep("fig8", 6.0, 0.2, quick)


def _wake_pairs(quick: bool, kinds: tuple[tuple[str, str], ...]) -> dict[str, Sweep]:
    out = {}
    for A, tag in ((None, "A20"), (A_FIT, "A10")):
        for kind, key in kinds:
            s = _ur_sweep(kind, quick, A, name=f"{key}_{kind}_{tag}{_sfx(quick)}")
            out[s.name] = s
    return out


def fig14_sweeps(quick: bool = False) -> dict[str, Sweep]:
    """Fig. 14: the single riser tuned to Omega_c and the PIP at gap ratio 5, Ur up and down,
    with A = 20 (Table 2) and A = 10."""
    return _wake_pairs(quick, (("single", "fig14"), ("pip5", "fig14")))


def fig16_sweeps(quick: bool = False) -> dict[str, Sweep]:
    """Fig. 16: the PIP at gap ratios 5 and 2.5, Ur up and down, A = 20 and A = 10."""
    return _wake_pairs(quick, (("pip5", "fig14"), ("pip25", "fig16")))


def wake_figure_sweeps(quick: bool = False) -> dict[str, Sweep]:
    """The wake investigation: :func:`wake_sweeps` and the PIP gap-5 sweeps of Fig. 14."""
    out = wake_sweeps(quick)
    out.update(_wake_pairs(quick, (("pip5", "fig14"),)))
    return out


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
    for name, s in wake_figure_sweeps(quick).items():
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
