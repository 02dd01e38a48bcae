#!/usr/bin/python3
"""Metric x optimizer comparison: the chart and the table.

Reads the results.json of `hexshape run experiments/compare-metrics.json` (any optimize
experiment whose runs vary metric, optimizer and mesh will do) and writes into OUT:

- compare-metrics.png / .svg (and compare-metrics-quad.png / .svg when there are quad meshes):
  one row per mesh; columns worst kappa/3, mean kappa/3, min scaled Jacobian and min shape f after
  optimization, and wall time; bars grouped by optimizer, one colour per metric; optimizers that
  do not minimize a metric (laplace, smart-laplace: they ignore it) show one grey bar; the dashed
  line is the mesh before; a red mark counts tangled cells.
- compare-metrics.md: one Markdown table per mesh with the same figures, iterations, evaluations
  and status; the best worst kappa/3 of each mesh in bold.
- compare-metrics-table.csv: the same, one row per run.

usage: /usr/bin/python3 plots/compare_metrics.py RESULTS.json --out DIR [--stem compare-metrics]
"""
import argparse
import csv
import math
import os

import numpy as np

import plot_common as pc
from plot_common import InputProblem, plt

METRIC_FREE = {"laplace", "smart-laplace"}
QUANTITIES = [
    ("worst", "worst κ/3 (max over cells)", "lower is better, 1 ideal", False),
    ("mean", "mean worst-corner κ/3", "lower is better, 1 ideal", False),
    ("min_sj", "min scaled Jacobian", "higher is better, 1 ideal", False),
    ("min_shape", "min shape f", "higher is better, 1 ideal", False),
    ("seconds", "wall time (s)", "optimization only, log scale", True),
]


def optimizer_name(run):
    opt = run.get("spec", {}).get("optimizer", run.get("optimizer", "?"))
    return opt.get("name", "?") if isinstance(opt, dict) else opt


def num(value):
    return math.nan if value is None else float(value)


def record(run, where):
    spec = run.get("spec", {})
    before = pc.require(run, "before", where)
    after = pc.require(run, "after", where)
    source = (run.get("mesh") or {}).get("source", "?")
    return {
        "mesh": spec.get("label") or os.path.splitext(os.path.basename(source))[0],
        "source": source,
        "kind": (run.get("mesh") or {}).get("kind", "hex"),
        "cells": before.get("cells"),
        "metric": spec.get("metric", "condition"),
        "optimizer": optimizer_name(run),
        "status": run.get("status", "?"),
        "iterations": run.get("iterations"),
        "evaluations": run.get("evaluations"),
        "seconds": num(run.get("seconds")),
        "before": {"worst": num(before["condition"]["max"]), "mean": num(before["condition"]["mean"]),
                   "min_sj": num(before["scaled_jacobian"]["min"]), "min_shape": num(before["shape"]["min"]),
                   "tangled": before.get("tangled", 0)},
        "worst": num(after["condition"]["max"]),
        "mean": num(after["condition"]["mean"]),
        "min_sj": num(after["scaled_jacobian"]["min"]),
        "min_shape": num(after["shape"]["min"]),
        "tangled": after.get("tangled", 0),
    }


def series(records):
    """(optimizer, metric or None) bar slots in a stable order: optimizers as first seen."""
    optimizers, metrics = [], []
    for r in records:
        if r["optimizer"] not in optimizers:
            optimizers.append(r["optimizer"])
        if r["optimizer"] not in METRIC_FREE and r["metric"] not in metrics:
            metrics.append(r["metric"])
    return optimizers, metrics


def fmt(v, digits=3):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "–"
    if isinstance(v, float) and math.isinf(v):
        return "inf"
    return f"{v:.{digits}f}" if isinstance(v, float) else str(v)


def chart(records, meshes, optimizers, metrics, title, out, stem):
    used = {}
    metric_colors = {m: pc.color_for(m, pc.METRIC_COLORS, used) for m in metrics}
    rows, cols = len(meshes), len(QUANTITIES)
    fig, axes = plt.subplots(rows, cols, figsize=(3.6 * cols, 2.35 * rows + 1.6), squeeze=False)
    width = 0.8 / max(1, len(metrics))
    for i, mesh in enumerate(meshes):
        mine = [r for r in records if r["mesh"] == mesh]
        for j, (key, name, hint, log) in enumerate(QUANTITIES):
            ax = axes[i][j]
            for g, opt in enumerate(optimizers):
                runs = [r for r in mine if r["optimizer"] == opt]
                if opt in METRIC_FREE:
                    slots = [(g, runs[0], "#999999")] if runs else []
                else:
                    slots = []
                    for k, m in enumerate(metrics):
                        match = [r for r in runs if r["metric"] == m]
                        if match:
                            slots.append((g - 0.4 + width * (k + 0.5), match[0], metric_colors[m]))
                for x, r, color in slots:
                    v = r[key]
                    if math.isnan(v):
                        continue
                    ax.bar(x, v, width if opt not in METRIC_FREE else 0.5, color=color,
                           edgecolor="#e15759" if r["tangled"] else "none", lw=1.5 if r["tangled"] else 0,
                           hatch="xx" if r["tangled"] else None)
                    if r["tangled"] and j == 0:
                        ax.annotate(f"{r['tangled']} tangled", (x, v), textcoords="offset points", xytext=(0, 2),
                                    ha="center", fontsize=7, color="#e15759", rotation=90, va="bottom")
            if key != "seconds" and mine:
                ax.axhline(mine[0]["before"][key], color="k", ls="--", lw=1.0)
            if log:
                ax.set_yscale("log")
            elif key in ("worst", "mean"):
                vals = [r[key] for r in mine if not math.isnan(r[key])] + [mine[0]["before"][key]]
                ax.set_ylim(1.0, max(vals) * 1.06 + 0.02)
            else:
                vals = [r[key] for r in mine if not math.isnan(r[key])] + [mine[0]["before"][key]]
                ax.set_ylim(min(0.0, min(vals) * 1.1), 1.0)
            ax.set_xticks(range(len(optimizers)))
            ax.set_xticklabels([o.replace("nlopt:", "nlopt:\n") for o in optimizers], fontsize=7.5)
            ax.grid(True, axis="y", alpha=0.3)
            ax.tick_params(axis="y", labelsize=8)
            if i == 0:
                ax.set_title(f"{name}\n({hint})", fontsize=9.5)
            if j == 0:
                cells = mine[0]["cells"] if mine else "?"
                ax.set_ylabel(f"{mesh}\n({cells} cells)", fontsize=9.5)
    handles = [plt.Rectangle((0, 0), 1, 1, color=metric_colors[m]) for m in metrics]
    labels = [f"metric {m}" for m in metrics]
    handles += [plt.Rectangle((0, 0), 1, 1, color="#999999"), plt.Line2D([], [], color="k", ls="--"),
                plt.Rectangle((0, 0), 1, 1, facecolor="white", edgecolor="#e15759", hatch="xx")]
    labels += ["metric-free smoother", "before optimization", "result has tangled cells"]
    fig.legend(handles, labels, loc="upper center", ncol=len(labels), fontsize=9, bbox_to_anchor=(0.5, 1 - 0.55 / (2.35 * rows + 1.6)))
    fig.suptitle(title, fontsize=11.5, y=0.999)
    fig.tight_layout(rect=(0, 0, 1, 1 - 1.05 / (2.35 * rows + 1.6)))
    pc.save(fig, out, stem)


def markdown(records, meshes, name, spec_note):
    lines = [f"# {name}: shape metric × optimizer", "", spec_note, "",
             "Worst κ/3 = max over cells of the worst-corner κ/3; mean κ/3 = mean over cells of it; min SJ = minimum "
             "scaled Jacobian; min f = minimum shape f (the paper's f_n). laplace and smart-laplace ignore the metric "
             "(they are run once per mesh). Time = wall seconds of the optimization; evaluations = objective "
             "evaluations (sweeps for the smoothers). Bold: the lowest worst κ/3 on the mesh.", ""]
    header = ["metric", "optimizer", "worst κ/3", "mean κ/3", "min SJ", "min f", "tangled", "status", "iterations",
              "evaluations", "time (s)"]
    for mesh in meshes:
        mine = [r for r in records if r["mesh"] == mesh]
        if not mine:
            continue
        b = mine[0]["before"]
        best = min((r["worst"] for r in mine if r["tangled"] == 0 and not math.isnan(r["worst"])), default=None)
        lines += [f"## {mesh} ({mine[0]['cells']} {mine[0]['kind']} cells, `{mine[0]['source']}`)", "",
                  "| " + " | ".join(header) + " |", "|" + "---|" * len(header),
                  f"| (before) | – | {fmt(b['worst'])} | {fmt(b['mean'])} | {fmt(b['min_sj'])} | {fmt(b['min_shape'])} "
                  f"| {b['tangled']} | – | – | – | – |"]
        for r in mine:
            worst = fmt(r["worst"])
            if best is not None and r["worst"] == best:
                worst = f"**{worst}**"
            metric = "(ignored)" if r["optimizer"] in METRIC_FREE else r["metric"]
            lines.append(f"| {metric} | {r['optimizer']} | {worst} | {fmt(r['mean'])} | {fmt(r['min_sj'])} | "
                         f"{fmt(r['min_shape'])} | {r['tangled']} | {r['status']} | {r['iterations']} | "
                         f"{r['evaluations']} | {fmt(r['seconds'], 2)} |")
        lines.append("")
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("results", help="results.json of `hexshape run experiments/compare-metrics.json`")
    parser.add_argument("--stem", default="compare-metrics", help="file name stem of the outputs")
    parser.add_argument("--out", required=True, help="output folder")
    args = parser.parse_args()

    results = pc.load_json(args.results, "results.json")
    runs = pc.require(results, "runs", args.results)
    if not runs:
        raise InputProblem(f"{args.results}: no runs")
    records = [record(r, f"{args.results}: run {r.get('id', i)}") for i, r in enumerate(runs)]
    # Metric-free smoothers run once per mesh; if a spec ran them under several metrics, keep one.
    seen, unique = set(), []
    for r in records:
        key = (r["mesh"], r["optimizer"], None if r["optimizer"] in METRIC_FREE else r["metric"])
        if key not in seen:
            seen.add(key)
            unique.append(r)
    records = unique
    meshes = list(dict.fromkeys(r["mesh"] for r in records))
    optimizers, metrics = series(records)
    spec = results.get("spec", {})
    name = spec.get("name", "compare-metrics")
    p = spec.get("problem", {})
    stop = spec.get("stop", {})
    stop_text = ", ".join(f"{k} {v}" for k, v in stop.items())
    config = (f"p = {p.get('p', 2)}, floor {p.get('floor', 'default')}, cull {p.get('cull', True)}, "
              f"free nodes {p.get('free_nodes', 'culled')}; stop: {stop_text}")
    status = results.get("status", "?")
    note = (f"From `{os.path.basename(args.results)}` of experiment `{name}` (status {status}, "
            f"{len(runs)} runs, {results.get('seconds', float('nan')):.0f} s). Problem: {config}.")
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, f"{args.stem}.md"), "w") as f:
        f.write(markdown(records, meshes, name, note) + "\n")
    with open(os.path.join(args.out, f"{args.stem}-table.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["mesh", "source", "kind", "cells", "metric", "optimizer", "status", "iterations", "evaluations",
                    "wall_seconds", "worst_before", "worst_after", "mean_before", "mean_after", "min_sj_before",
                    "min_sj_after", "min_shape_before", "min_shape_after", "tangled_after"])
        for r in records:
            b = r["before"]
            w.writerow([r["mesh"], r["source"], r["kind"], r["cells"], r["metric"], r["optimizer"], r["status"],
                        r["iterations"], r["evaluations"], r["seconds"], b["worst"], r["worst"], b["mean"], r["mean"],
                        b["min_sj"], r["min_sj"], b["min_shape"], r["min_shape"], r["tangled"]])
    print(f"wrote {os.path.join(args.out, args.stem)}.md and -table.csv")
    for kind, suffix in (("hex", ""), ("quad", "-quad")):
        mine = [r for r in records if r["kind"] == kind]
        if not mine:
            continue
        kind_meshes = [m for m in meshes if any(r["mesh"] == m for r in mine)]
        title = (f"{name}: every metric × optimizer on the {kind} meshes ({status})\n{config}")
        chart(mine, kind_meshes, optimizers, metrics, title, args.out, args.stem + suffix)


if __name__ == "__main__":
    pc.run_main(main)
