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

usage: /usr/bin/python3 plots/table3_trace.py RESULTS.json --out DIR [--runs 000,001] [--paper table3.json]
"""
import argparse
import os
import re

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
            f"cull {p.get('cull', True)}, free nodes {p.get('free_nodes', 'culled')}\n"
            f"gradient {p.get('gradient', 'analytic')}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("results", help="results.json of an optimize experiment with traces")
    parser.add_argument("--runs", help="comma-separated run ids (default: the first run)")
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

    wanted = args.runs.split(",") if args.runs else [runs[0]["id"]]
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

        fig, axes = plt.subplots(2, 3, figsize=(14, 8.2))
        axes = axes.ravel()
        for ax, (ours_col, paper_col, ylabel, log) in zip(axes, PANELS):
            ax.plot(ours["iteration"], ours[ours_col],
                    "-o", ms=3, lw=1.5, color=pc.OPTIMIZER_COLORS["paper-cg"], label=f"ours: {label}")
            ax.plot(pdata["iteration"], pdata[paper_col], "s--", ms=6, mfc="none", mew=1.5, lw=0.9, color="k",
                    label="paper, Table III")
            if ours_col == "max_condition" and p is not None:
                ax.axhline(p, color="#e15759", lw=1, ls=":", label=f"cutoff p = {p}")
            if log:
                ax.set_yscale("log")
            ax.set_xlabel("iteration (count; ours: 0 = before the first step)")
            ax.set_ylabel(ylabel)
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=8)
        info = axes[5]
        info.axis("off")
        s = run.get("summary", {})
        before = run.get("before", {})
        text = (f"mesh: {os.path.basename(str(mesh))}\n{before.get('cells', '?')} cells, "
                f"{run.get('active_cells', '?')} kept by culling, {run.get('free_nodes', '?')} free nodes\n\n"
                f"{describe(spec)}\n\n"
                f"status: {run.get('status', '?')}, {run.get('iterations', '?')} iterations,\n"
                f"{run.get('evaluations', '?')} evaluations, {run.get('seconds', float('nan')):.3g} s wall\n\n"
                f"paper: {paper.get('mesh', {}).get('hexes', '?')} hexes (not public), "
                f"{paper.get('culling', {}).get('hexes', '?')} kept,\n"
                f"{paper.get('culling', {}).get('free_nodes', '?')} free nodes, p = {cutoff}")
        if s.get("reason"):
            text += f"\n\nstopped: {s['reason']}"
        info.text(0.0, 1.0, text, va="top", ha="left", fontsize=10, family="monospace", transform=info.transAxes)
        fig.suptitle(f"Table III trace on {label} ({os.path.basename(str(mesh))}) beside the paper's", fontsize=13)
        fig.tight_layout(rect=(0, 0, 1, 0.96))
        pc.save(fig, args.out, f"table3-trace-{slug(label)}")


if __name__ == "__main__":
    pc.run_main(main)
