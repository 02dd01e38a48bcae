#!/usr/bin/python3
"""Per-cell quality before and after, per optimizer: histograms of the worst-corner kappa/3 and
of the scaled Jacobian.

Reads an experiment's results.json (`hexshape run` with "meshes": "initial-and-final") and, for
every mesh file it lists, the per-cell qualities `hexshape quality MESH --cells MESH.cells.csv`
writes; a missing .cells.csv is made with the hexshape binary (--hexshape, default
build/bin/hexshape). Runs are grouped by mesh; for each mesh writes
OUT/quality-histograms-<mesh>.png and .svg: one row per optimizer, the initial mesh in grey, the
optimized one in the optimizer's colour, counts on a log scale so the few bad cells show.

usage: /usr/bin/python3 plots/quality_histograms.py RESULTS.json --out DIR [--hexshape PATH]
"""
import argparse
import math
import os
import re
import subprocess

import numpy as np

import plot_common as pc
from plot_common import InputProblem, plt

HERE = os.path.dirname(os.path.abspath(__file__))
CELL_COLUMNS = ["cell", "condition", "scaled_jacobian", "tangled"]


def slug(text):
    return re.sub(r"[^A-Za-z0-9]+", "_", text).strip("_") or "mesh"


def cells_of(mesh_file, hexshape):
    csv_file = mesh_file + ".cells.csv"
    if not os.path.isfile(csv_file):
        if not os.path.isfile(mesh_file):
            raise InputProblem(f"{mesh_file}: no such mesh file (results.json lists it)")
        if not (hexshape and os.access(hexshape, os.X_OK)):
            raise InputProblem(f"{csv_file} does not exist and no hexshape binary to make it (--hexshape {hexshape})")
        done = subprocess.run([hexshape, "quality", mesh_file, "--json", "--cells", csv_file],
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if done.returncode != 0:
            raise InputProblem(f"hexshape quality {mesh_file}: {done.stderr.strip()}")
    rows = pc.read_csv(csv_file, CELL_COLUMNS, "per-cell quality CSV (hexshape quality --cells)")
    if not rows:
        raise InputProblem(f"{csv_file}: no cells")
    condition = np.array(pc.csv_numbers(csv_file, rows, "condition"))
    sj = np.array(pc.csv_numbers(csv_file, rows, "scaled_jacobian"))
    tangled = np.array(pc.csv_numbers(csv_file, rows, "tangled")) > 0
    return {"condition": condition[~tangled], "sj": sj, "tangled": int(tangled.sum())}


def optimizer_of(run):
    opt = run.get("optimizer") or run.get("spec", {}).get("optimizer", "?")
    return opt.get("name", "?") if isinstance(opt, dict) else opt


def spec_metric(items):
    metrics = sorted({run.get("spec", {}).get("metric", "condition") for run, _, _ in items})
    return ", ".join(metrics)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("results", help="results.json of an optimize experiment that wrote initial and final meshes")
    parser.add_argument("--hexshape", default=os.path.join(HERE, "..", "build", "bin", "hexshape"),
                        help="hexshape binary, to write missing .cells.csv files")
    parser.add_argument("--out", required=True, help="output folder")
    args = parser.parse_args()

    results = pc.load_json(args.results, "results.json")
    runs = pc.require(results, "runs", args.results)
    folder = os.path.dirname(os.path.abspath(args.results))
    groups = {}
    for run in runs:
        files = run.get("files", [])
        final = [f for f in files if f.startswith("mesh-") and "-initial." not in f]
        initial = [f for f in files if f.startswith("mesh-") and "-initial." in f]
        if not final or not initial:
            raise InputProblem(f"{args.results}: run {run.get('id')} wrote no initial and final meshes "
                               "(the experiment needs \"outputs\": {\"meshes\": \"initial-and-final\"})")
        source = (run.get("mesh") or {}).get("source", "?")
        groups.setdefault(source, []).append((run, os.path.join(folder, initial[0]), os.path.join(folder, final[0])))
    if not groups:
        raise InputProblem(f"{args.results}: no runs")

    spec_raw = results.get("spec", {})
    for source, items in groups.items():
        before = cells_of(items[0][1], args.hexshape)
        afters = [(optimizer_of(run), run, cells_of(final, args.hexshape)) for run, _, final in items]
        kmax = max([before["condition"].max()] + [a["condition"].max() for _, _, a in afters if a["condition"].size])
        kbins = np.linspace(1.0, math.ceil(kmax * 10) / 10 + 1e-9, 46)
        smin = min([before["sj"].min()] + [a["sj"].min() for _, _, a in afters])
        sbins = np.linspace(min(0.0, math.floor(smin * 10) / 10), 1.0 + 1e-9, 46)
        n = len(afters)
        fig, axes = plt.subplots(n, 2, figsize=(13, 2.45 * n + 1.2), squeeze=False, sharex="col")
        label = items[0][0].get("spec", {}).get("label") or os.path.splitext(os.path.basename(source))[0]
        for row, (opt, run, after) in enumerate(afters):
            color = pc.OPTIMIZER_COLORS.get(opt, "#76b7b2")
            rspec = run.get("spec", {})
            prob, stop = rspec.get("problem", {}), rspec.get("stop", {})
            p = prob.get("p")
            how = ("culled list" if prob.get("cull", True) else "whole mesh") + \
                  (f", stop at worst κ/3 < {p}" if stop.get("at_target", True) and p is not None else ", to convergence")
            run_text = f"{opt}: {how}; {run.get('status', '?')}, {run.get('iterations', '?')} iterations"
            top = 1
            for col, (key, bins, name) in enumerate([("condition", kbins, "worst-corner κ/3"),
                                                     ("sj", sbins, "scaled Jacobian")]):
                ax = axes[row][col]
                counts, _, _ = ax.hist(before[key], bins=bins, color="#bbbbbb", label="before", log=True)
                top = max(top, counts.max())
                counts, _, _ = ax.hist(after[key], bins=bins, histtype="step", lw=1.8, color=color,
                                       label=f"after {opt}", log=True)
                top = max(top, counts.max() if len(counts) else 1)
                if col == 0 and p is not None:
                    ax.axvline(p, color="#e15759", ls=":", lw=1.2, label=f"p = {p}")
                b, a = before[key], after[key]
                worst = (lambda v: v.max()) if key == "condition" else (lambda v: v.min())
                w = "max" if key == "condition" else "min"
                stats = (f"before: {w} {worst(b):.3f}, mean {b.mean():.3f}\n"
                         f"after:  {w} {worst(a):.3f}, mean {a.mean():.3f}" if a.size else "after: every cell tangled")
                if after["tangled"]:
                    stats += f"\n{after['tangled']} tangled after (κ omitted)"
                # Stats top left, legend top right, both in a band above the tallest bar (counts are
                # on a log scale: the band is the top ~40% of the axis), so neither covers a bar.
                ax.text(0.01, 0.97, stats, transform=ax.transAxes, fontsize=8, va="top", ha="left",
                        family="monospace", bbox={"facecolor": "white", "alpha": 0.85, "edgecolor": "none"})
                ax.legend(fontsize=8, loc="upper right", framealpha=0.85, ncol=3 if col == 0 else 2)
                ax.set_ylabel("cells (count, log)")
                ax.grid(True, alpha=0.25)
                if row == n - 1:
                    ax.set_xlabel(f"{name} per cell (dimensionless; 1 is ideal" +
                                  (")" if key == "condition" else ", ≤ 0 inverted)"))
            for col in (0, 1):
                axes[row][col].set_ylim(0.7, top * 30)
            axes[row][0].set_title(run_text, fontsize=9.5, loc="left", color=color)
        fig.suptitle(f"Cell quality before and after each optimizer: {label} ({os.path.basename(source)}, "
                     f"{len(before['sj'])} cells), metric {spec_metric(items)}, "
                     f"measure {items[0][0].get('spec', {}).get('problem', {}).get('measure', 'worst')}\n"
                     "left: worst-corner κ/3 per cell; right: scaled Jacobian per cell; grey: before, line: after"
                     f"  [experiment {spec_raw.get('name', '?')}]", fontsize=11)
        fig.tight_layout(rect=(0, 0, 1, 1 - 0.5 / (2.45 * n + 1.2)))
        pc.save(fig, args.out, f"quality-histograms-{slug(label)}")


if __name__ == "__main__":
    pc.run_main(main)
