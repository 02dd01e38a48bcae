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

import matplotlib.ticker
import numpy as np

import plot_common as pc
from plot_common import InputProblem, plt

METRIC_FREE = {"laplace", "smart-laplace"}
# key, column title ({k} is kappa/3 or kappa/2), hint, log scale
QUANTITIES = [
    ("worst", "worst {k} (max over cells)", "lower is better, 1 ideal", False),
    ("mean", "mean worst-corner {k}", "lower is better, 1 ideal", False),
    ("min_sj", "min scaled Jacobian", "higher is better, 1 ideal", False),
    ("min_shape", "min shape f", "higher is better, 1 ideal", False),
    ("seconds", "wall time (s)", "optimization only, log scale", True),
    ("evaluations", "evaluations (count)", "objective evaluations or sweeps, log", True),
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


def tick_label(optimizer):
    if optimizer.startswith("nlopt:"):
        return "nlopt:\n" + optimizer[len("nlopt:"):]
    if optimizer == "smart-laplace":
        return "smart-\nlaplace"
    return optimizer


def log_ticks(ax, mantissas):
    """Plain-number ticks (0.01, 0.02, 0.05, ... or 1, 1.5, 2, 3, ...) on a log y axis: the default
    puts one power of ten on an axis that spans less than two."""
    lo, hi = ax.get_ylim()
    decades = math.log10(hi / lo)
    if decades > 3.2:
        mantissas = (1,)
    elif decades > 1.6:
        mantissas = tuple(m for m in mantissas if m in (1, 3)) or (1,)
    ticks = [m * 10.0 ** e for e in range(-6, 9) for m in mantissas]
    ax.yaxis.set_major_locator(matplotlib.ticker.FixedLocator([t for t in ticks if lo <= t <= hi]))
    ax.yaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
    ax.yaxis.set_minor_locator(matplotlib.ticker.NullLocator())


def chart(records, meshes, optimizers, metrics, kind, title, out, stem, time_cap=None):
    used = {}
    metric_colors = {m: pc.color_for(m, pc.METRIC_COLORS, used) for m in metrics}
    kappa = "κ/2" if kind == "quad" else "κ/3"
    rows, cols = len(meshes), len(QUANTITIES)
    height = 2.6 * rows + 1.9
    fig, axes = plt.subplots(rows, cols, figsize=(3.5 * cols, height), squeeze=False)
    width = 0.8 / max(1, len(metrics))
    drawn_cap = False
    for i, mesh in enumerate(meshes):
        mine = [r for r in records if r["mesh"] == mesh]
        for j, (key, name, hint, log) in enumerate(QUANTITIES):
            ax = axes[i][j]
            slots = []
            for g, opt in enumerate(optimizers):
                runs = [r for r in mine if r["optimizer"] == opt]
                if opt in METRIC_FREE:
                    slots += [(g, runs[0], "#999999", 0.5)] if runs else []
                else:
                    for k, m in enumerate(metrics):
                        match = [r for r in runs if r["metric"] == m]
                        if match:
                            slots.append((g - 0.4 + width * (k + 0.5), match[0], metric_colors[m], width))
            values = [float(r[key]) for _, r, _, _ in slots if r[key] is not None and math.isfinite(float(r[key]))]
            before = mine[0]["before"].get(key) if mine else None
            # Limits: kappa panels from just below 1 to just above the largest result, so a result
            # of exactly 1 still shows as a stub and one huge starting value does not flatten the
            # rest (it is then written in the panel instead of drawn); SJ and f from min(0, ...) to 1.
            lo = None
            if key in ("worst", "mean"):
                top = max(values + [1.0])
                if before is not None and math.isfinite(before) and before <= 1.6 * top:
                    top = max(top, before)
                if top > 3.0:
                    # One result (or the mesh before) far above the rest: a log axis keeps the
                    # others readable.
                    lo, hi = 0.97, top * (3.0 if key == "worst" else 1.6)
                    ax.set_yscale("log")
                    ax.set_ylim(lo, hi)
                    log_ticks(ax, (1, 1.5, 2, 3, 5, 7))
                else:
                    span = max(top - 1.0, 0.1)
                    lo, hi = 1.0 - 0.08 * span, top + (0.3 if key == "worst" else 0.1) * span
                ax.set_ylim(lo, hi)
            elif key in ("min_sj", "min_shape"):
                ax.set_ylim(min([0.0] + [v * 1.1 for v in values] + ([before * 1.1] if before is not None else [])), 1.05)
            for x, r, color, w in slots:
                v = r[key]
                if v is None or not math.isfinite(float(v)):
                    continue
                v = float(v)
                base = lo if lo is not None else 0.0
                ax.bar(x, v - base, w, bottom=base, color=color,
                       edgecolor="#e15759" if r["tangled"] else "none", lw=1.5 if r["tangled"] else 0,
                       hatch="xx" if r["tangled"] else None)
                if key == "worst":
                    ax.annotate((f"{v:.2f}" if v < 10 else f"{v:.3g}") + (f", {r['tangled']} tangled" if r["tangled"] else ""), (x, v),
                                textcoords="offset points", xytext=(0, 2), ha="center", va="bottom", rotation=90,
                                fontsize=6.5, color="#e15759" if r["tangled"] else "#333333")
            if key not in ("seconds", "evaluations") and before is not None and math.isfinite(before):
                ymin, ymax = ax.get_ylim()
                if ymin <= before <= ymax:
                    ax.axhline(before, color="k", ls="--", lw=1.0)
                else:
                    ax.text(0.98, 0.96, f"before: {before:.4g}\n(off scale)", transform=ax.transAxes, ha="right",
                            va="top", fontsize=7.5, bbox={"facecolor": "white", "alpha": 0.85, "edgecolor": "k",
                                                          "ls": "--", "lw": 0.8})
            if log and values:
                ax.set_yscale("log")
                # The time cap is drawn where some run came near it (it would squash fast runs).
                near_cap = key == "seconds" and time_cap and max(values) >= 0.3 * time_cap
                top = max(values + ([time_cap] if near_cap else []))
                ax.set_ylim(min(values) / 1.6, top * 1.6)
                if near_cap:
                    ax.axhline(time_cap, color="#e15759", ls=":", lw=1.2)
                    drawn_cap = True
                log_ticks(ax, (1, 2, 5))
            ax.set_xticks(range(len(optimizers)))
            ax.set_xticklabels([tick_label(o) for o in optimizers], fontsize=7.5)
            ax.set_xlim(-0.6, len(optimizers) - 0.4)
            ax.grid(True, axis="y", alpha=0.3)
            ax.tick_params(axis="y", labelsize=8)
            if i == 0:
                ax.set_title(f"{name.format(k=kappa)}\n({hint};\nlog axis when a value is above 3)"
                             if key in ("worst", "mean") else f"{name.format(k=kappa)}\n({hint})", fontsize=9.5)
            if j == 0:
                cells = mine[0]["cells"] if mine else "?"
                ax.set_ylabel(f"{mesh}\n({cells} {kind}es)" if kind == "hex" else f"{mesh}\n({cells} {kind}s)",
                              fontsize=9.5)
    handles = [plt.Rectangle((0, 0), 1, 1, color=metric_colors[m]) for m in metrics]
    labels = [f"metric {m}" for m in metrics]
    handles += [plt.Rectangle((0, 0), 1, 1, color="#999999"), plt.Line2D([], [], color="k", ls="--"),
                plt.Rectangle((0, 0), 1, 1, facecolor="white", edgecolor="#e15759", hatch="xx")]
    labels += ["laplace / smart-laplace (ignore the metric)", "mesh before optimization",
               "result has tangled cells"]
    if drawn_cap:
        handles.append(plt.Line2D([], [], color="#e15759", ls=":"))
        labels.append(f"time cap per run ({time_cap:g} s)")
    fig.legend(handles, labels, loc="upper center", ncol=len(labels), fontsize=9,
               bbox_to_anchor=(0.5, 1 - 0.62 / height))
    fig.suptitle(title, fontsize=11.5, y=1 - 0.05 / height)
    fig.tight_layout(rect=(0, 0, 1, 1 - 1.0 / height))
    pc.save(fig, out, stem)


def markdown(records, meshes, name, spec_note):
    lines = [f"# {name}: shape metric × optimizer", "", spec_note, "",
             "κ/n is κ/3 for hexes and κ/2 for quads. Worst κ/n = max over cells of the worst-corner κ/n; mean κ/n = mean over cells of it; min SJ = minimum "
             "scaled Jacobian; min f = minimum shape f (the paper's f_n). laplace and smart-laplace ignore the metric "
             "(they are run once per mesh). Time = wall seconds of the optimization; evaluations = objective "
             "evaluations (sweeps for the smoothers). Bold: the lowest worst κ/n on the mesh among untangled results. "
             "Status time-limit: the run was stopped by the per-run time cap, not converged.", ""]
    header = ["metric", "optimizer", "worst κ/n", "mean κ/n", "min SJ", "min f", "tangled", "status", "iterations",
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
    def text(v):
        return str(v).lower() if isinstance(v, bool) else str(v)

    stop_text = ", ".join(f"{k} {text(v)}{' s' if k == 'time_limit' else ''}" for k, v in stop.items())
    config = (f"p = {p.get('p', 2)}, floor {p.get('floor', 'default')}, cull {text(p.get('cull', True))}, "
              f"measure {p.get('measure', 'worst')}; stop: {stop_text}")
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
        kind_optimizers = [o for o in optimizers if any(r["optimizer"] == o for r in mine)]
        title = (f"{name}: every shape metric × optimizer after optimization, on the {len(kind_meshes)} {kind} meshes "
                 f"(experiment {status}, {len(mine)} runs)\n{config}")
        chart(mine, kind_meshes, kind_optimizers, metrics, kind, title, args.out, args.stem + suffix,
              stop.get("time_limit"))


if __name__ == "__main__":
    pc.run_main(main)
