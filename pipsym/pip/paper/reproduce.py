"""``reproduce``: every figure of the paper and a markdown report on its claims C1-C8.

Every entry of the figure registry (:data:`pipsym.pip.paper.figures.FIGURES`) is produced in
turn; the sweep figures' claims are measured on their sweeps, the single-run figures add their
own measurements (a failure there is reported, and does not lose the sweep report). The report
``out_dir/report.md`` lists each claim of MODEL.md section 7 with the numbers measured, a
verdict ("reproduced", "in part", "not") and, where a claim does not reproduce, the model
options tried::

    from pipsym.pip.paper.reproduce import reproduce
    report = reproduce("out", quick=True)
"""

from __future__ import annotations

import datetime as _dt
import time
import traceback
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ... import __version__
from ...sweep import local_pool, warmup
from .claims import CLAIMS, fmt_any, wake_table, worst
from .figures import FIGURES, make
from .sweeps import GAP_DRIVE

__all__ = ["reproduce"]


def _single_runs(out: Path, quick: bool) -> tuple[dict[str, dict], str]:
    """Produce the single-run figures: ``{name: {"paths", "claims"}}`` and a note on failures
    (a failure must not lose the sweep report)."""
    done: dict[str, dict] = {}
    notes = []
    for name, entry in FIGURES.items():
        if entry.case is None:
            continue
        try:
            res = make(name, out, quick)
        except Exception:  # noqa: BLE001 - reported, the other figures go on
            notes.append(f"{name} failed:\n\n```\n{traceback.format_exc(limit=6)}```")
            continue
        done[name] = {"paths": res.paths, "claims": res.claims}
    return done, "\n\n".join(notes)


def _merge_single(claims: dict[str, dict], single: Mapping[str, dict],
                  paths: dict[str, list[Path]]) -> None:
    for fig, entry in single.items():
        for label, c in dict(entry.get("claims", {})).items():
            c = dict(c)
            cid = str(label).split()[0]
            if "measured" not in c:
                c["measured"] = ", ".join(f"{k} = {fmt_any(v)}" for k, v in c.items()
                                          if k != "verdict")
            c["label"] = str(label)
            if cid in claims:
                claims[cid].setdefault("single_run", []).append((fig, c))
                claims[cid]["verdict"] = worst(claims[cid]["verdict"], c.get("verdict", ""))
            else:
                claims[cid] = {"measured": "", "verdict": c.get("verdict", "not"),
                               "figures": [], "single_run": [(fig, c)]}
        paths.setdefault(fig, [Path(p) for p in entry.get("paths", [])])


def reproduce(
    out_dir: str | Path,
    quick: bool = False,
    *,
    scheduler: str | None = None,
    client: Any = None,
    n_workers: int | None = None,
    progress: bool = True,
) -> Path:
    """Write every figure and ``report.md`` into ``out_dir``; return the report's path.

    Parameters
    ----------
    out_dir : str or Path
        Output folder (figures, ``data/*.zarr`` sweep stores, ``report.md``). Re-running resumes
        the stores, so an interrupted reproduction continues where it stopped.
    quick : bool
        Coarse grids and short runs (CI, a few minutes on 2 cores including numba compilation);
        the full run gives the README's figures.
    scheduler, client
        Run the sweeps on a Dask cluster; default: local processes.
    n_workers : int, optional
        Local worker processes (default: all cores).
    progress : bool
        Progress bars on stderr.
    """
    t0 = time.perf_counter()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    variants = ["pip_viv", "pip_dry", "riser_viv", "riser_viv_e9"]
    if not quick:
        variants += ["pip_viv_e9", "pip_viv_e10"]
    warmup(variants)  # compile here once; the workers load numba's cache
    timings: dict[str, float] = {}
    paths: dict[str, list[Path]] = {}
    data: dict[str, Any] = {}
    claims: dict[str, dict] = {}
    pool = None
    if client is None and scheduler is None:
        pool = local_pool(n_workers, variants)
    try:
        for name, entry in FIGURES.items():
            if entry.sweeps is None:
                continue
            t = time.perf_counter()
            res = make(name, out, quick, scheduler, client, executor=pool, progress=progress)
            paths[name] = res.paths
            data.update(res.data)
            claims.update(res.claims)
            timings[name] = time.perf_counter() - t
    finally:
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)
    t = time.perf_counter()
    single, single_note = _single_runs(out, quick)
    timings["single-run figures"] = time.perf_counter() - t
    _merge_single(claims, single, paths)
    text = _report(out, quick, claims, paths, data, timings, single_note,
                   time.perf_counter() - t0)
    report = out / "report.md"
    report.write_text(text)
    return report


def _figure_files(out: Path, claim: Mapping[str, Any]) -> list[Path]:
    """The PNGs of a claim's figure stems (``fig9`` -> fig9.png, fig9_*.png)."""
    files: list[Path] = []
    for stem in claim.get("figures", []):
        for p in [out / f"{stem}.png", *sorted(out.glob(f"{stem}_*.png"))]:
            if p.exists() and p not in files:
                if stem in ("fig14", "fig16") and p.name.endswith("_A10.png"):
                    continue  # listed under their own stem
                files.append(p)
    return files


def _report(out: Path, quick: bool, claims: Mapping[str, dict], paths: Mapping[str, list[Path]],
            data: Mapping[str, Any], timings: Mapping[str, float], single_note: str,
            total: float) -> str:
    L: list[str] = []
    mode = "quick (coarse grids, short runs)" if quick else "full"
    L += [f"# Reproduction report: Hou et al. (2024), pipe-in-pipe VIV -- {mode}", "",
          f"pipsym {__version__}, {_dt.datetime.now().isoformat(timespec='seconds')}, "
          f"total {total:.0f} s.", ""]
    L += ["## Summary", "", "| claim | paper | verdict | figures |", "|---|---|---|---|"]
    for cid in sorted(claims):
        c = claims[cid]
        figs = ", ".join(f"[{p.name}]({p.name})" for p in _figure_files(out, c))
        L.append(f"| {cid} | {CLAIMS.get(cid, '')} | **{c['verdict']}** | {figs} |")
    L += ["", "## Claims, with the numbers measured", ""]
    for cid in sorted(claims):
        c = claims[cid]
        L += [f"### {cid}: {c['verdict']}", "", f"*Paper:* {CLAIMS.get(cid, '')}.", ""]
        if c.get("measured"):
            L += [f"*Sweeps:* {c['measured']}.", ""]
        for fig, s in c.get("single_run", []):
            L += [f"*Single run ({fig}, {s.get('label', cid)}):* {s.get('measured', '')} -- "
                  f"**{s.get('verdict', '')}**.", ""]
        if c.get("notes"):
            L += [c["notes"], ""]
    L += ["## Wake-model investigation (C7, C8)", "",
          "Single riser tuned to Omega_c (``single_riser_groups``) and the PIP (gap ratio 5, "
          f"mu0 = 0.2, Omega_0 = {GAP_DRIVE} Omega_ld), continuation up in Ur from the default "
          "state; lock-in = the contiguous Ur range around the CF peak where the CF amplitude "
          "is at least 25 % of the peak. E9: ``riser_viv_e9`` / ``pip_viv_e9`` (x_r'^2 in the "
          "kappa term, as (32) prints); E10: the literal added mass (for the riser run as "
          "C_a -> C_a/pi, identical to the generated E10 kernel, see tests/test_claims.py).", ""]
    L += wake_table(data, quick)
    L += ["", "## Figures", ""]
    for name, ps in paths.items():
        for p in ps:
            p = Path(p)
            rel = p.relative_to(out) if p.is_absolute() and out.resolve() in p.resolve().parents \
                else p
            L.append(f"- {name}: [{rel}]({rel})")
    if single_note:
        L += ["", single_note]
    L += ["", "## Choices and assumptions", "",
          "- Eccentricity e = 0.1 R_0 (the paper never states e; MODEL.md section 5).",
          f"- Figs. 14 and 16 at Omega_0 = {GAP_DRIVE} Omega_ld (not stated in the paper; the "
          "backward whirl of Fig. 10; its drive frequency crosses the Strouhal frequency at "
          "Ur = 9.1, where the paper sees Omega_0 - Omega_s).",
          "- Run lengths in riser periods 2 pi / w_lr: "
          + ("drive sweeps 10 + 10 (first point 20), Ur sweeps 15 + 15 (first 30)" if quick else
             "drive sweeps 30 transient + 30 observed (first point 60 + 30), Ur sweeps 40 + 40 "
             "(first 80 + 40)")
          + "; fixed-step RK4 at 30 % of the contact stability limit.",
          "- Continuation: each point starts from the previous point's final state with the "
          "physical state kept continuous (torsional deformation psi - Omega_0 tau, psi mod "
          "2 pi, physical velocities; pipsym.pip.carry).",
          "- Poincare samples: stroboscopic at the drive period without flow (Fig. 5d), the "
          "section dy_r = 0 upward with flow (Figs. 6b, 8b).",
          "- Amplitudes are half the peak-to-peak excursion over the observation window; "
          "frequencies are in units of Omega_ld (spectra) or Omega_c (Figs. 14, 16).", ""]
    L += ["## Timings", "", "| step | seconds |", "|---|---|"]
    L += [f"| {k} | {v:.1f} |" for k, v in timings.items()]
    L.append("")
    return "\n".join(L)
