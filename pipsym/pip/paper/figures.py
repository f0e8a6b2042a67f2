"""The registry of the paper's figures: one :class:`PaperFigure` entry per figure, holding its
sweeps (or single-run case), its plot and its claims.

``pipsym figure NAME``, ``pipsym simulate --case NAME``, ``pipsym reproduce`` and
:func:`pipsym.pip.paper.reproduce.reproduce` all go through :data:`FIGURES` and :func:`make`;
adding a figure is adding one entry::

    from pipsym.pip.paper.figures import make
    out = make("fig8", "out", quick=True)     # runs (or resumes) the sweeps, writes PNGs
    out.paths, out.claims
"""

from __future__ import annotations

import concurrent.futures as cf
import json
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ...plots import save_figure
from ...sweep import Sweep, run_sweep
from ...validation import ParameterError
from . import cases as C
from . import chaos_figures as X
from . import claims as K
from . import sweep_plots as SP
from . import sweeps as W

__all__ = ["FIGURES", "FigureOutput", "PaperFigure", "figure", "make", "run_figure_sweeps"]

Data = Any  # a sweep figure's {store name: Dataset}, or a case's list of SimulationResult


@dataclass(frozen=True)
class PaperFigure:
    """One figure of the paper.

    Attributes
    ----------
    name, description : str
    plot : callable
        ``plot(data, out_dir, quick) -> [Path, ...]``: draws and saves the PNGs.
    claims : callable
        ``claims(data, quick) -> {claim id: {"measured", "verdict", ...}}``.
    sweeps : callable, optional
        ``sweeps(quick) -> {store name: Sweep}`` (sweep figures).
    case : Case, optional
        The single run(s) of a single-run figure.
    """

    name: str
    description: str
    plot: Callable[[Data, Path, bool], list[Path]]
    claims: Callable[[Data, bool], dict[str, dict[str, Any]]] = field(
        default=lambda data, quick: {})
    sweeps: Callable[[bool], dict[str, Sweep]] | None = None
    case: C.Case | None = None


@dataclass
class FigureOutput:
    """What :func:`make` produced: the files, the data and the measured claims."""

    paths: list[Path]
    data: Data
    claims: dict[str, dict[str, Any]]


def _q(quick: bool) -> str:
    return "_quick" if quick else ""


def _png(fig: Any, out: Path, file: str) -> Path:
    return save_figure(fig, out / file)


def _plot_fig5(data: Data, out: Path, quick: bool) -> list[Path]:
    return [_png(SP.plot_fig5(data[f"fig5{_q(quick)}"]), out, "fig5.png")]


def _plot_drive(key: str, title: str) -> Callable[[Data, Path, bool], list[Path]]:
    def plot(data: Data, out: Path, quick: bool) -> list[Path]:
        return [_png(SP.plot_drive_sweep(data[f"{key}{_q(quick)}"], title), out, f"{key}.png")]
    return plot


def _plot_fig12(data: Data, out: Path, quick: bool) -> list[Path]:
    return [_png(SP.plot_waterfall(data[f"fig8{_q(quick)}"]), out, "fig12.png")]


def _plot_ur(key: str, ref: str, sys_: str, ref_label: str, sys_label: str, what: str
             ) -> Callable[[Data, Path, bool], list[Path]]:
    def plot(data: Data, out: Path, quick: bool) -> list[Path]:
        paths = []
        for tag, file, note in (("A20", f"{key}.png", "Table 2 wake coupling A = 20"),
                                ("A10", f"{key}_A10.png", "wake coupling A = 10")):
            fig = SP.plot_ur_sweep(
                data[f"{ref}_{tag}{_q(quick)}"], data[f"{sys_}_{tag}{_q(quick)}"],
                ref_label=ref_label, sys_label=sys_label,
                title=rf"{what} ($\mu_0 = 0.2$, $\Omega_0 = {W.GAP_DRIVE}\Omega_{{ld}}$); {note}")
            paths.append(_png(fig, out, file))
        return paths
    return plot


def _plot_wake(data: Data, out: Path, quick: bool) -> list[Path]:
    return [_png(SP.plot_wake(data, W.wake_labels(quick)), out, "wake_investigation.png")]


def _case_entry(name: str, fn: Callable[[str, list, C.Saver], None],
                claims: Callable[[list], dict[str, dict[str, Any]]] | None = None
                ) -> PaperFigure:
    case = C.CASES[name]

    def plot(runs: Data, out: Path, quick: bool) -> list[Path]:
        out.mkdir(parents=True, exist_ok=True)
        paths: list[Path] = []
        fn(name, runs, lambda fig, tag: paths.append(_png(fig, out, f"{name}_{tag}.png")))
        return paths

    return PaperFigure(name, case.description, plot,
                       claims=(lambda runs, quick: claims(runs)) if claims else
                       (lambda runs, quick: {}), case=case)


_ENTRIES = (
    PaperFigure("fig5", "Ur = 0, mu0 = 0.02: whirl, R_r,max and bifurcation over the drive",
                _plot_fig5, K.claims_fig5, W.fig5_sweeps),
    PaperFigure("fig6", "Ur = 2.5, mu0 = 0.01: whirl, bifurcation and amplitudes over the drive",
                _plot_drive("fig6", r"Fig. 6: $U_r = 2.5$, $\mu_0 = 0.01$"), K.claims_fig6,
                W.fig6_sweeps),
    PaperFigure("fig8", "Ur = 6, mu0 = 0.2: whirl, bifurcation and amplitudes over the drive",
                _plot_drive("fig8", r"Fig. 8: $U_r = 6$, $\mu_0 = 0.2$"), K.claims_fig8,
                W.fig8_sweeps),
    PaperFigure("fig12", "response spectra over the drive (the sweep of Fig. 8)", _plot_fig12,
                sweeps=W.fig8_sweeps),
    PaperFigure("fig14", "PIP (gap 5) vs the single riser tuned to Omega_c over Ur",
                _plot_ur("fig14", "fig14_single", "fig14_pip5",
                         "single riser (tuned to Omega_c)", "PIP, gap 5",
                         "Fig. 14: PIP (gap ratio 5) vs single riser"),
                K.claims_fig14, W.fig14_sweeps),
    PaperFigure("fig16", "PIP gap ratio 2.5 vs 5 over Ur",
                _plot_ur("fig16", "fig14_pip5", "fig16_pip25", "PIP gap 5", "PIP gap 2.5",
                         "Fig. 16: PIP gap ratio 2.5 vs 5"),
                K.claims_fig16, W.fig16_sweeps),
    PaperFigure("wake", "wake-model investigation: lock-in over Ur for model options",
                _plot_wake, sweeps=W.wake_figure_sweeps),
    PaperFigure("lyap8", "lambda_1 and the 0-1 test along the Fig. 8 sweep (not in the paper)",
                X.plot_lyap8_files, sweeps=X.lyap8_sweeps),
    PaperFigure("lyap_map", "lambda_1 over (Omega_0, mu0) at Ur = 6 (not in the paper)",
                X.plot_lyap_map_files, sweeps=X.lyap_map_sweeps),
    _case_entry("fig7", C.plot_orbits_case),
    _case_entry("fig9", C.plot_whirl_case, lambda runs: {"C5": C.claims_c5(runs[0])}),
    _case_entry("fig10", C.plot_whirl_case, lambda runs: {"C6": C.claims_c6(runs[0])}),
    _case_entry("fig11", C.plot_whirl_case,
                lambda runs: {"C5 (mu0 = 0.05)": C.claims_c5(runs[0])}),
    _case_entry("fig13", C.plot_torsion_case,
                lambda runs: {"C6 (torsion spectrum)": C.claims_torsion(runs)}),
    _case_entry("fig15", C.plot_ur_orbits_case),
    _case_entry("fig17", C.plot_ur_orbits_case),
)

FIGURES: Mapping[str, PaperFigure] = {e.name: e for e in _ENTRIES}
"""Figure name -> entry: the sweep figures first (reproduction order), then the single runs."""


def get(name: str) -> PaperFigure:
    """The registry entry of a figure, or a ParameterError listing the names."""
    if name not in FIGURES:
        raise ParameterError(f"figure = {name!r} is not known: allowed {', '.join(FIGURES)}")
    return FIGURES[name]


def run_figure_sweeps(name: str, out_dir: str | Path, quick: bool = False,
                      scheduler: str | None = None, client: Any = None, *,
                      executor: cf.Executor | None = None, progress: bool = True
                      ) -> dict[str, Any]:
    """Run (or resume) the sweeps of a sweep figure into ``out_dir/data`` and return their
    datasets (store name -> ``xarray.Dataset``, loaded)."""
    entry = get(name)
    if entry.sweeps is None:
        raise ParameterError(f"figure {name!r} is a single-run figure: it has no sweeps")
    data = Path(out_dir) / "data"
    return {key: run_sweep(s, data / f"{key}.zarr", scheduler=scheduler, client=client,
                           executor=executor, progress=progress).load()
            for key, s in entry.sweeps(quick).items()}


def make(name: str, out_dir: str | Path, quick: bool = False, scheduler: str | None = None,
         client: Any = None, *, executor: cf.Executor | None = None, progress: bool = True
         ) -> FigureOutput:
    """Produce a figure: run (or resume) its sweeps or runs, write its PNGs into ``out_dir``
    (a case also writes ``<name>.nc`` and ``<name>_claims.json``) and measure its claims.

    Parameters
    ----------
    name : str
        A key of :data:`FIGURES` (``"fig5"`` ... ``"fig17"``, ``"wake"``).
    out_dir : str or Path
        Output folder; sweep stores go to ``out_dir/data``.
    quick : bool
        Coarse grids and short runs (CI); the full runs are the README's figures.
    scheduler, client
        Run the sweeps on a Dask cluster (address or ``distributed.Client``).
    executor : concurrent.futures.Executor, optional
        Reuse a worker pool (e.g. :func:`pipsym.sweep.local_pool`).
    progress : bool
        Progress bars on stderr.
    """
    entry = get(name)
    out = Path(out_dir)
    if entry.case is not None:
        data: Data = C.run_case(name, quick)
        paths = entry.plot(data, out, quick)
        paths.append(data[0].save(out / f"{name}.nc"))
        claims = entry.claims(data, quick)
        (out / f"{name}_claims.json").write_text(json.dumps(claims, indent=2, default=float))
        return FigureOutput(paths, data, claims)
    data = run_figure_sweeps(name, out, quick, scheduler, client, executor=executor,
                             progress=progress)
    return FigureOutput(entry.plot(data, out, quick), data, entry.claims(data, quick))


def figure(name: str, out_dir: str | Path, quick: bool = False, scheduler: str | None = None,
           client: Any = None, *, executor: cf.Executor | None = None, progress: bool = True
           ) -> list[Path]:
    """:func:`make`, returning only the files written."""
    return make(name, out_dir, quick, scheduler, client, executor=executor,
                progress=progress).paths
