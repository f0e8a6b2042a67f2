"""Every speed number of issue 12, before and after, from one run, and the figure.

Run from the repository root (about 15-25 minutes on the shared 2-core machine)::

    python benchmarks/run_all.py              # all benchmarks below, then the figure
    python benchmarks/run_all.py --plot-only  # redraw the figure from benchmarks/results/
    python benchmarks/run_all.py --plot-only --inputs DIR  # from the JSON files in DIR

In order, each as a fresh process: ``bench_speed.py`` (per RK4 step, ratios to the C anchor),
``bench_compare.py`` (base revision 7332ae6 against the working tree),
``bench_work_precision.py`` (DOPRI5+events, RK4, solve_ivp, JiTCODE, numbalsoda),
``bench_stiff.py`` (Rodas4 against DOPRI5+events at three v_st) and ``bench_limit.py`` (where
the bare loop loses against C). Then ``benchmarks/results/speed_of_light.png``:

(a) CPU ns per RK4 step of each layer, as a multiple of the C anchor, Fig. 9 and Ur = 0;
(b) base revision against the working tree (per-step, sweep throughput, first result);
(c) CPU/wall seconds to error 1e-6 on the Fig. 9, Fig. 10 and Ur = 0 windows, for our DOPRI5
    with and without event location and the fastest run of every peer;
(d) Rodas5P and Rodas4 against DOPRI5+events: seconds to error 1e-6 (the first run that
    reaches it) at v_st, v_st / 10, v_st / 100 and v_st / 1000;
(e) the bare loop against C, the rhs inlined or called, in C and in numba (bench_limit.py).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"
SCRIPTS = ("bench_speed.py", "bench_compare.py", "bench_work_precision.py", "bench_stiff.py",
           "bench_limit.py")
TARGET = 1e-6


def run_all() -> dict:
    """Run every script; return {script: (exit code, wall seconds)}."""
    status = {}
    for script in SCRIPTS:
        print(f"\n===== {script}", flush=True)
        t0 = time.perf_counter()
        code = subprocess.call([sys.executable, str(HERE / script)])
        status[script] = (code, time.perf_counter() - t0)
        print(f"===== {script}: exit {code}, {status[script][1]:.0f} s", flush=True)
    return status


#: Where the figure and the tables read their JSON inputs (``--inputs``).
INPUTS = [RESULTS]


def _load(name: str):
    path = INPUTS[0] / name
    return json.loads(path.read_text()) if path.is_file() else None


def _panel_speed(ax, speed, title: str = "(a) per RK4 step, ratio to C (gcc -O3)",
                 legend: str = "lower right") -> None:
    cases = list(speed["cases"])
    keys = list(speed["cases"][cases[0]])
    width = 0.8 / len(cases)
    for j, case in enumerate(cases):
        rows = speed["cases"][case]
        vals = [rows[k]["ratio_to_c"] if k in rows else np.nan for k in keys]
        ax.barh(np.arange(len(keys)) + j * width, vals, height=width, label=case)
        for i, v in enumerate(vals):
            if np.isfinite(v):
                ns = rows[keys[i]]["ns_median"]
                ax.text(v, i + j * width, f" {v:.2f} ({ns:.0f} ns)", va="center", fontsize=6)
    ax.set_yticks(np.arange(len(keys)) + 0.4 - width / 2)
    ax.set_yticklabels([speed["cases"][cases[0]][k]["label"] for k in keys], fontsize=6)
    ax.invert_yaxis()
    ax.axvline(1.1, color="0.4", lw=0.7, ls="--", label="target 1.1 (bare loop)")
    ax.axvline(1.3, color="0.6", lw=0.7, ls=":", label="target 1.3 (simulate, sweep point)")
    ax.set_xlabel("CPU time per RK4 step / C anchor")
    ax.set_xlim(0.0, 1.35 * ax.get_xlim()[1])  # room for the labels and the legend
    ax.set_title(title, fontsize=8)
    ax.legend(fontsize=6, loc=legend)


def _panel_limit(ax, limit) -> None:
    _panel_speed(ax, limit, "(e) where the bare loop loses: the rhs called vs inlined, in C and "
                 "numba (bench_limit.py)")


def _panel_compare(ax, comp) -> None:
    from bench_compare import METRICS

    med = comp["medians"]
    labels, ratios, texts = [], [], []
    for group, key, label, _lower in METRICS:
        b = med["base"].get(group, {}).get(key, np.nan)
        w = med["work"].get(group, {}).get(key, np.nan)
        if not (b == b and w == w):  # not measured in that run, or not in the base
            continue
        labels.append(label)
        ratios.append(w / b)
        texts.append(f" {w / b:.2f} ({b:.3g} -> {w:.3g})")
    y = np.arange(len(labels))
    ax.barh(y, ratios, color="tab:green")
    for i, (r, t) in enumerate(zip(ratios, texts, strict=True)):
        ax.text(r, i, t, va="center", fontsize=6)
    ax.axvline(1.0, color="k", lw=0.7)
    ax.set_yticks(y)
    ax.set_yticklabels(labels, fontsize=6)
    ax.invert_yaxis()
    ax.set_xlabel(f"working tree / base {comp['base']} (median of {comp['rounds']} rounds)")
    ax.set_title("(b) before / after in one run", fontsize=8)


def _best_at(rows, method, target, key):
    ok = [r[key] for r in rows if r["method"] == method and r["error"] <= target]
    return min(ok) if ok else np.nan


def _panel_peers(ax, wp) -> None:
    names = list(wp)
    methods = []
    for r in wp[names[0]]["rows"]:
        if r["method"] not in methods and not r["method"].startswith("solve_ivp"):
            methods.append(r["method"])
    width = 0.8 / len(methods)
    for j, m in enumerate(methods):
        vals = [_best_at(wp[n]["rows"], m, TARGET, "cpu_s") for n in names]
        ax.bar(np.arange(len(names)) + j * width, vals, width=width, label=m)
    ax.set_xticks(np.arange(len(names)) + 0.4 - width / 2)
    ax.set_xticklabels(names, fontsize=7)
    ax.set_yscale("log")
    ax.set_ylabel(f"CPU s to error <= {TARGET:g} (missing: not reached)")
    ax.set_title("(c) work-precision with compiled peers", fontsize=8)
    ax.legend(fontsize=5, ncol=2)


def _panel_stiff(ax, stiff) -> None:
    res = stiff["results"]
    labels = [f"v_st/{r['factor']}" for r in res]
    methods = [m for m in ("rodas5p", "rodas4", "dopri5")
               if any(row["method"] == m for r in res for row in r["rows"])]
    w = 0.8 / len(methods)
    for j, m in enumerate(methods):
        vals = [_best_at(r["rows"], m, TARGET, "cpu_s") for r in res]
        bars = ax.bar(np.arange(len(res)) + w * j, vals, width=w,
                      label=f"{m}{'+events' if m == 'dopri5' else ' (events)'}")
        for b, v in zip(bars, vals, strict=True):
            if np.isfinite(v):
                ax.text(b.get_x() + w / 2, v, f"{v:.3f}", ha="center", va="bottom", fontsize=6)
    ax.set_xticks(np.arange(len(res)) + 0.4 - w / 2)
    ax.set_xticklabels(labels, fontsize=7)
    ax.set_yscale("log")
    ax.set_ylabel(f"CPU s to error <= {TARGET:g} (first run that meets it)")
    ax.set_title("(d) Rosenbrock on stick-slip (Fig. 10 window)", fontsize=8)
    ax.legend(fontsize=6)


def plot(path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sys.path.insert(0, str(HERE))
    fig = plt.figure(figsize=(13, 12), constrained_layout=True)
    grid = fig.add_gridspec(3, 2, height_ratios=(1.0, 1.0, 0.75))
    axs = [fig.add_subplot(grid[i, j]) for i in range(2) for j in range(2)]
    axs.append(fig.add_subplot(grid[2, :]))
    panels = ((_panel_speed, "speed.json"), (_panel_compare, "compare.json"),
              (_panel_peers, "work_precision.json"), (_panel_stiff, "stiff.json"),
              (_panel_limit, "limit.json"))
    for ax, (draw, name) in zip(axs, panels, strict=True):
        data = _load(name)
        if data is None:
            ax.text(0.5, 0.5, f"no results/{name}", ha="center")
            continue
        draw(ax, data)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    print(f"written {path.relative_to(HERE.parent)}")


def _seconds(x: float) -> str:
    """A table cell of seconds ('-' where the target was not reached)."""
    return f"{x:.4f}" if np.isfinite(x) else "-"


def _limit_table(limit) -> list[str]:
    """bench_limit.py's rows: ns per step (x C anchor) per case, static counts of fig9."""
    if not limit:
        return []
    cases = list(limit["cases"])
    out = [f"Where the bare loop loses (bench_limit.py; CPU ns per RK4 step, median of "
           f"{limit['repeats']} rounds of {limit['steps']:.0e} steps, {limit['date']}, load "
           f"average at start {limit['machine']['loadavg_at_start'][0]}; static counts of the "
           f"{cases[0]} build: divisions and libm calls in the loop and the rhs it calls, and a "
           f"called rhs' instructions and stack operands):", "",
           "| build | " + " | ".join(cases) + " | divsd | sincos | sin + cos | rhs instructions "
           "| stack operands | bits |", "|---|" + "---|" * (len(cases) + 6)]
    for key, r in limit["cases"][cases[0]].items():
        cells = [f"{c[key]['ns_median']:.0f} ns ({c[key]['ratio_to_c']:.2f})"
                 for c in limit["cases"].values()]
        same = all(c[key]["bit_identical"] for c in limit["cases"].values())
        out.append(f"| {r['label']} | " + " | ".join(cells) + f" | {r['divsd']} | {r['sincos']} "
                   f"| {r['sin'] + r['cos']} | {r.get('instructions', '-')} "
                   f"| {r.get('stack_operands', '-')} | {'same' if same else 'DIFF'} |")
    return out + [""]


def tables() -> str:
    """The numbers of the figure as Markdown tables (benchmarks/results/speed_of_light.md)."""
    sys.path.insert(0, str(HERE))
    out = ["# Speed of light: the numbers of one run (benchmarks/run_all.py)", ""]
    speed = _load("speed.json")
    if speed:
        out += [f"Per RK4 step, CPU ns (median of {speed['repeats']} rounds of "
                f"{speed['steps']:.0e} steps; {speed['date']}, load average at start "
                f"{speed['machine']['loadavg_at_start'][0]}):", "",
                "| per RK4 step | " + " | ".join(speed["cases"]) + " |",
                "|---|" + "---|" * len(speed["cases"])]
        first = next(iter(speed["cases"].values()))
        for key, row in first.items():
            cells = []
            for case in speed["cases"].values():
                r = case.get(key)
                cells.append(f"{r['ns_median']:.0f} ns ({r['ratio_to_c']:.2f})" if r else "-")
            out.append(f"| {row['label']} | " + " | ".join(cells) + " |")
        out.append("")
    out += _limit_table(_load("limit.json"))
    comp = _load("compare.json")
    if comp:
        from bench_compare import METRICS

        out += [f"Base {comp['base']} against the working tree (HEAD {comp['head']}), medians "
                f"of {comp['rounds']} alternating rounds:", "",
                "| metric | base | work | work / base |", "|---|---|---|---|"]
        for group, key, label, _ in METRICS:
            b = comp["medians"]["base"].get(group, {}).get(key, np.nan)
            w = comp["medians"]["work"].get(group, {}).get(key, np.nan)
            if w == w:
                out.append(f"| {label} | {b:.3g} | {w:.3g} | "
                           + (f"{w / b:.3f} |" if b == b else "- (not in the base) |"))
        out.append("")
    wp = _load("work_precision.json")
    if wp:
        out += [f"CPU seconds to error <= {TARGET:g} (best of 3; '-' = not reached):", "",
                "| method | " + " | ".join(wp) + " |", "|---|" + "---|" * len(wp)]
        methods = []
        for case in wp.values():
            for r in case["rows"]:
                if r["method"] not in methods:
                    methods.append(r["method"])
        for m in methods:
            cells = [_best_at(case["rows"], m, TARGET, "cpu_s") for case in wp.values()]
            out.append(f"| {m} | " + " | ".join(_seconds(c) for c in cells) + " |")
        out.append("")
    stiff = _load("stiff.json")
    if stiff:
        out += [f"Rodas4 against DOPRI5+events, CPU seconds to error <= {TARGET:g}:", "",
                "| v_st | stuck fraction | rodas4 | DOPRI5+events | ratio |",
                "|---|---|---|---|---|"]
        for r in stiff["results"]:
            a, b = (_best_at(r["rows"], m, TARGET, "cpu_s") for m in ("rodas4", "dopri5"))
            ratio = f"{b / a:.1f}" if np.isfinite(a) and np.isfinite(b) else "-"
            out.append(f"| v_st/{r['factor']} | {r['stuck_reference']:.4f} | {_seconds(a)} "
                       f"| {_seconds(b)} | {ratio} |")
        out.append("")
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--plot-only", action="store_true")
    ap.add_argument("--inputs", type=Path, default=RESULTS,
                    help="folder of the JSON inputs (default benchmarks/results; the figure and "
                         "the tables are written to benchmarks/results)")
    args = ap.parse_args(argv)
    INPUTS[0] = args.inputs
    status = {} if args.plot_only else run_all()
    plot(RESULTS / "speed_of_light.png")
    (RESULTS / "speed_of_light.md").write_text(tables())
    print(f"written {(RESULTS / 'speed_of_light.md').relative_to(HERE.parent)}")
    for script, (code, wall) in status.items():
        print(f"{script:28s} exit {code}  {wall:6.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
