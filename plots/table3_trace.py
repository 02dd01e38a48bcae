#!/usr/bin/python3
"""Table III: the optimization trace in the paper's columns, ours beside the paper's.

Reads an experiment's results.json (`hexshape run`, or a folder of `hexshape reproduce`, e.g.
OUT/table3-meshes/results.json), the trace-<run>.csv files beside it, and the paper's rows
(reproductions/paper/table3.json). For each run asked for (default: the first) writes
OUT/table3-trace-<label>.png and .svg: five panels against the iteration (F, max |dF/dx|, mean
worst-corner kappa/3, max worst-corner kappa/3, min scaled Jacobian), ours as a line, the paper's
ten rows as squares, the cutoff p on the max kappa/3 panel, and a sixth panel stating the run.

Our iteration 0 is the mesh before any step; the paper's rows are plotted at the iteration it
prints (1 to 10), as the reproduction report's table pairs them.

usage: /usr/bin/python3 plots/table3_trace.py RESULTS.json --out DIR [--runs 000,001|all] [--paper table3.json]
"""
import argparse
import os
import re
import textwrap

import matplotlib.ticker

import plot_common as pc
from plot_common import InputProblem, plt

HERE = os.path.dirname(os.path.abspath(__file__))
TRACE_COLUMNS = ["iteration", "objective", "max_gradient", "mean_condition", "max_condition", "min_scaled_jacobian"]
PANELS = [
    ("objective", "F", "F (objective, dimensionless)", False),
    ("max_gradient", "max_gradient", "max |∂F/∂x| (1 / length unit)", True),
    ("mean_condition", "mean_condition", "mean worst-corner κ/3 (≥ 1)", False),
    ("max_condition", "max_condition", "max worst-corner κ/3 (≥ 1)", False),
    ("min_scaled_jacobian", "min_scaled_jacobian", "min scaled Jacobian (−1 … 1)", False),
]


def slug(text):
    return re.sub(r"[^A-Za-z0-9]+", "_", text).strip("_") or "run"


def describe(spec):
    p = spec.get("problem", {})
    opt = spec.get("optimizer", "paper-cg")
    opt = opt.get("name") if isinstance(opt, dict) else opt
    floor = p.get("floor", "p²")
    floor = "p²" if floor is None else floor
    return (f"metric {spec.get('metric', 'condition')}, {opt}\n"
            f"p = {p.get('p', 2)}, floor {floor}, measure {p.get('measure', 'worst')}\n"
            f"cull {str(p.get('cull', True)).lower()}\n"
            f"gradient {p.get('gradient', 'analytic')}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("results", help="results.json of an optimize experiment with traces")
    parser.add_argument("--runs", help="comma-separated run ids, or all (default: the first run)")
    parser.add_argument("--paper", default=os.path.join(HERE, "..", "reproductions", "paper", "table3.json"),
                        help="the paper's Table III (default: reproductions/paper/table3.json)")
    parser.add_argument("--out", required=True, help="output folder")
    args = parser.parse_args()

    results = pc.load_json(args.results, "results.json")
    runs = pc.require(results, "runs", args.results)
    if not runs:
        raise InputProblem(f"{args.results}: no runs")
    paper = pc.load_json(args.paper, "paper Table III file")
    pcols = pc.require(paper, "columns", args.paper)
    missing = [c for c in ["iteration"] + [p[1] for p in PANELS] if c not in pcols]
    if missing:
        raise InputProblem(f"{args.paper}: columns lack {', '.join(missing)}")
    prow = pc.require(paper, "rows", args.paper)
    pdata = {c: [r[pcols.index(c)] for r in prow] for c in pcols}
    cutoff = paper.get("cutoff")

    if args.runs == "all":
        wanted = [r.get("id") for r in runs]
    else:
        wanted = args.runs.split(",") if args.runs else [runs[0].get("id")]
    by_id = {r.get("id"): r for r in runs}
    folder = os.path.dirname(os.path.abspath(args.results))
    for run_id in wanted:
        if run_id not in by_id:
            raise InputProblem(f"{args.results}: no run '{run_id}' (runs: {', '.join(by_id)})")
        run = by_id[run_id]
        trace_file = os.path.join(folder, f"trace-{run_id}.csv")
        rows = pc.read_csv(trace_file, TRACE_COLUMNS, "trace CSV")
        if not rows:
            raise InputProblem(f"{trace_file}: no rows")
        ours = {c: pc.csv_numbers(trace_file, rows, c) for c in TRACE_COLUMNS}
        spec = run.get("spec", {})
        label = spec.get("label") or run.get("label") or run_id
        mesh = (run.get("mesh") or {}).get("source", "?")
        p = spec.get("problem", {}).get("p", cutoff)

        last = int(max(ours["iteration"]))
        paper_last = int(max(pdata["iteration"]))
        # Linear up to the paper's last row, logarithmic after it: the paper's ten rows and our
        # first iterations are side by side, and a run of thousands of iterations still fits.
        linthresh = max(10, paper_last)
        fig, axes = plt.subplots(2, 3, figsize=(15, 8.6))
        axes = axes.ravel()
        color = pc.OPTIMIZER_COLORS["paper-cg"]
        for ax, (ours_col, paper_col, ylabel, log) in zip(axes, PANELS):
            it, val = ours["iteration"], ours[ours_col]
            ax.plot(it, val, "-", lw=1.4, color=color, label=f"ours ({label})")
            early = [i for i, x in enumerate(it) if x <= linthresh]
            ax.plot([it[i] for i in early], [val[i] for i in early], "o", ms=3.5, color=color)
            ax.plot(pdata["iteration"], pdata[paper_col], "s--", ms=6, mfc="none", mew=1.5, lw=0.9, color="k",
                    label="paper, Table III")
            if ours_col == "max_condition" and p is not None:
                ax.axhline(p, color="#e15759", lw=1.2, ls=":", label=f"cutoff p = {p}")
            ax.annotate(f"{val[-1]:.3g}", (it[-1], val[-1]), textcoords="offset points", xytext=(-2, 6),
                        ha="right", fontsize=8, color=color)
            if log:
                ax.set_yscale("log")
            if last > linthresh:
                ax.set_xscale("symlog", linthresh=linthresh, linscale=2.5)
                ax.axvline(linthresh, color="#999999", lw=0.8, ls="-", alpha=0.5)
                ax.set_xlim(-0.5, last * 1.3)
                ticks = list(range(0, linthresh + 1, 2 if linthresh <= 12 else 5))
                decade = 10 ** (len(str(linthresh)))
                while decade <= last * 1.3:
                    ticks.append(decade)
                    decade *= 10
                ax.set_xticks(ticks)
                ax.set_xticklabels([f"{t:,}".replace(",", " ") for t in ticks], fontsize=8)
                ax.xaxis.set_minor_locator(matplotlib.ticker.NullLocator())
            else:
                ax.set_xlim(-0.5, max(last, paper_last) + 0.5)
            ax.set_xlabel("iteration" + (f" (linear to {linthresh}, log after)" if last > linthresh else ""))
            ax.set_ylabel(ylabel)
            ax.set_title(ylabel.split(" (")[0], fontsize=10)
            ax.grid(True, alpha=0.3)
        info = axes[5]
        info.axis("off")
        before = run.get("before", {})
        reason = run.get("reason") or run.get("summary", {}).get("reason")
        lines = [f"ours: {os.path.basename(str(mesh))}",
                 f"  {before.get('cells', '?')} hexes, {run.get('active_cells', '?')} kept by culling,",
                 f"  {run.get('free_nodes', '?')} free nodes",
                 *("  " + line for line in describe(spec).split("\n")),
                 f"  {run.get('status', '?')} after {run.get('iterations', '?')} iterations,",
                 f"  {run.get('evaluations', '?')} evaluations, {run.get('seconds', float('nan')):.3g} s wall"]
        if reason:
            lines += textwrap.wrap(f"stopped: {reason}", 46, initial_indent="  ", subsequent_indent="    ")
        lines += ["", f"paper: {paper.get('mesh', {}).get('hexes', '?')} hexes (not public),",
                  f"  {paper.get('culling', {}).get('hexes', '?')} kept, "
                  f"{paper.get('culling', {}).get('free_nodes', '?')} free nodes, p = {cutoff},",
                  f"  stopped at iteration {paper_last} (max κ/3 < p)", "",
                  "iteration 0 (ours): the mesh before the first step;",
                  "the paper's rows are at the iteration it prints;",
                  "the number at a line's end: our last value."]
        handles, labels = [], []
        for ax in axes[:5]:
            for h, l in zip(*ax.get_legend_handles_labels()):
                if l not in labels:
                    handles.append(h)
                    labels.append(l)
        info.legend(handles, labels, loc="upper left", fontsize=10, frameon=False, bbox_to_anchor=(-0.02, 1.04))
        info.text(0.0, 0.76, "\n".join(lines), va="top", ha="left", fontsize=9.5, family="monospace",
                  transform=info.transAxes)
        opt = spec.get("optimizer", "paper-cg")
        opt = opt.get("name") if isinstance(opt, dict) else opt
        prob = spec.get("problem", {})
        fig.suptitle(f"Table III, ours beside the paper's: {label} ({os.path.basename(str(mesh))}), "
                     f"metric {spec.get('metric', 'condition')}, {opt}, p = {prob.get('p', cutoff)}, "
                     f"measure {prob.get('measure', 'worst')}, cull {str(prob.get('cull', True)).lower()}",
                     fontsize=12.5)
        fig.tight_layout(rect=(0, 0, 1, 0.96))
        pc.save(fig, args.out, f"table3-trace-{slug(label)}")


if __name__ == "__main__":
    pc.run_main(main)
