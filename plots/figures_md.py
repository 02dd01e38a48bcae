#!/usr/bin/python3
"""Writes the Markdown "Figures" section for a folder made by plots/make_all.sh: every PNG under
OUT/<figures>, linked relative to OUT, with a caption saying what it shows and the commands that
made it. Prints to stdout.

usage: /usr/bin/python3 plots/figures_md.py OUT [--figures figures] > OUT/figures.md
"""
import argparse
import fnmatch
import json
import os

import plot_common as pc
from plot_common import InputProblem

PY = "/usr/bin/python3"


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def captions(out, fig):
    """(pattern, title, caption(name), commands) in the order the section lists them."""
    report = load(os.path.join(out, "report.json")) or {}
    mode = report.get("mode", "?")
    repro = f"hexshape reproduce --out OUT{' --quick' if mode == 'quick' else ''}"
    fit = (((report.get("reproductions") or {}).get("table4") or {}).get("data") or {}).get("fit") or {}
    fit_text = ""
    if fit.get("faithful", {}).get("a") is not None:
        fit_text = (f" Our paper-faithful fit: {fit['faithful']['c']:.3g}·N^{fit['faithful']['a']:.2f} "
                    f"(the paper's 0.01·N^1.2).")
    cm = load(os.path.join(out, "compare-metrics", "results.json")) or {}
    cm_text = f" {len(cm.get('runs', []))} runs, {cm.get('seconds', 0):.0f} s." if cm else ""
    large = ((((report.get("reproductions") or {}).get("table4") or {}).get("data") or {}).get("large") or [])
    sides = [round(r["hexes"] ** (1 / 3)) for r in large if isinstance(r, dict) and r.get("hexes")]
    large_text = (f", and the larger {' and '.join(f'{k}³' for k in sides)} brick{'s' if len(sides) > 1 else ''} "
                  "of the fast configuration" if sides else "")
    quick_text = " A quick run has three short sizes: its fitted exponents are rough." if mode == "quick" else ""
    return [
        ("table4-scaling.png", "Table IV: time against mesh size",
         lambda n: "Optimization time against free nodes after culling, log–log: the paper's Table IV points and its "
                   "stated fit 0.01·N^1.2, ours in the paper-faithful configuration (process CPU s, one thread, "
                   "numerical gradient) and the fast one (wall s, all threads, analytic gradient), each with its "
                   "least-squares fit c·N^a" + large_text + "." + fit_text + f" Reproduce mode: {mode}." + quick_text,
         [repro, f"{PY} plots/table4_scaling.py OUT/report.json --out OUT/{fig}"]),
        ("table3-trace-*.png", "Table III: the optimization trace",
         lambda n: f"The Table III columns (F, max gradient, mean and max worst-corner κ/3, min scaled Jacobian) "
                   f"against the iteration on {n[len('table3-trace-'):-4].replace('_', ' ')} (ours, line; iteration 0 "
                   "is the mesh before any step; linear to iteration 10, logarithmic after) beside the paper's ten rows "
                   "(squares, on its unpublished mesh); the cutoff p = 2.4 is dotted. Primary reading of the paper (experiments/table3-meshes.json).",
         [repro, f"{PY} plots/table3_trace.py OUT/table3-meshes/results.json --runs all --out OUT/{fig}"]),
        ("quality-histograms-*.png", "Cell quality before and after, per optimizer",
         lambda n: f"Histograms (log counts) of the worst-corner κ/3 and the scaled Jacobian of every cell of "
                   f"{n[len('quality-histograms-'):-4].replace('_', ' ')}, before (grey) and after each optimizer "
                   "(colour): paper-cg, nlopt:LD_LBFGS and worst-cg under Table III's reading (p = 2.4, culling, "
                   "stop at the target); laplace and smart-laplace converged on the whole mesh.",
         ["hexshape run experiments/plots-histograms.json --out OUT/plots-histograms",
          f"{PY} plots/quality_histograms.py OUT/plots-histograms/results.json --out OUT/{fig}"]),
        ("compare-metrics.png", "Shape metric × optimizer, hex meshes",
         lambda n: "Worst and mean κ/3, min scaled Jacobian, min shape f after optimization, wall time and "
                   "evaluations, per hex mesh (rows), optimizer (groups) and metric (colours); laplace and "
                   "smart-laplace ignore the metric (grey); the dashed line is the mesh before, hatched red bars "
                   "have tangled cells. Whole mesh, floor 0, no culling, to convergence or an iteration cap (300; 100 on "
                   "sphere_subdiv), see experiments/compare-metrics.json; the status column of the table says which." +
                   cm_text +
                   f" Numbers: [compare-metrics.md]({fig}/compare-metrics.md).",
         ["hexshape run experiments/compare-metrics.json --out OUT/compare-metrics",
          f"{PY} plots/compare_metrics.py OUT/compare-metrics/results.json --out OUT/{fig}"]),
        ("compare-metrics-quad.png", "Shape metric × optimizer, quad meshes",
         lambda n: "The same comparison on the shared quad meshes (κ/2 for quads)."
                   f" Numbers: [compare-metrics.md]({fig}/compare-metrics.md).",
         ["hexshape run experiments/compare-metrics.json --out OUT/compare-metrics",
          f"{PY} plots/compare_metrics.py OUT/compare-metrics/results.json --out OUT/{fig}"]),
        ("real-meshes-quality.png", "Real-mesh study: min SJ and worst κ/3 per mesh and method",
         lambda n: "Every optimizer × boundary (circle fixed, triangle slide) × objective (filled condition, hollow "
                   "scaled Jacobian) of experiments/real-meshes.json per mesh (rows): min scaled Jacobian (left) and "
                   "worst κ/3 over untangled cells (right, log); x = could not untangle, grey bar = the input, black "
                   "star = the published result. Independent check of the headline figures: "
                   f"[real-meshes-independent.md]({fig}/real-meshes-independent.md).",
         [repro.replace("--out OUT", "--only real-meshes --out OUT"),
          f"{PY} plots/real_meshes.py OUT/real-meshes/results.json --out OUT/{fig}"]),
        ("real-meshes-sj-*.png", "Real-mesh study: per-cell scaled Jacobian before and after",
         lambda n: f"Histogram (log counts) of the scaled Jacobian of every cell of {n[len('real-meshes-sj-'):-4]}: "
                   "the input (grey), the published result where there is one (black), the best fixed-boundary and "
                   "the best sliding-boundary run (the untangled run with the highest min SJ).",
         [repro.replace("--out OUT", "--only real-meshes --out OUT"),
          f"{PY} plots/real_meshes.py OUT/real-meshes/results.json --out OUT/{fig}"]),
        ("level_sets.png", "Level sets of the quad objective (paper Figs. 2–3), all panels",
         lambda n: "Contours of F as one free node moves, for the three boundary configurations side by side; "
                   "infeasible region hatched, the minimum marked.",
         ["plots/make_figures.sh OUT/" + fig]),
        ("levelset-*.png", "Level sets of the quad objective (paper Figs. 2–3)",
         lambda n: f"Contours of F as the free node of the `{n[:-4]}` configuration moves (condition metric); "
                   "infeasible region hatched, boundary nodes, quads and the minimum marked. The fig2/fig3 "
                   "configurations are in the paper's spirit, not digitized from it.",
         ["hexshape levelset experiments/" + "{stem}.json --out OUT/" + fig + "/data",
          f"{PY} plots/level_sets.py OUT/{fig}/data/" + "{stem}.json --out OUT/" + fig]),
        ("convexity*.png", "Convexity of sublevel sets",
         lambda n: "The fraction of random boundary configurations whose sublevel sets of F were found convex, per "
                   "metric and case, and the lowest level at which a non-convex one was found.",
         ["hexshape levelset experiments/convexity.json --out OUT/" + fig + "/data",
          f"{PY} plots/convexity.py OUT/{fig}/data/convexity.json --out OUT/{fig}"]),
        ("segments*.png", "Convexity counterexamples",
         lambda n: "F along each counterexample segment against its level, re-run from the convexity study.",
         ["plots/make_figures.sh OUT/" + fig]),
        ("hex-gallery*.png", "Hexes of prescribed shape (paper Fig. 1 / Table II)",
         lambda n: f"A gallery of hexes ({n[:-4]}) of prescribed shape f, labelled with f, worst κ/3 and scaled "
                   "Jacobian.",
         lambda stem: ["hexshape gallery --out OUT/" + fig + "/data" +
                       (" --family shear-pinch --name " + stem if stem != "hex-gallery" else ""),
                       f"{PY} plots/hex_gallery.py OUT/{fig}/data/{stem}.json --out OUT/{fig}"]),
    ]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("out", help="the folder given to plots/make_all.sh")
    parser.add_argument("--figures", default="figures", help="the figures' subfolder of OUT")
    args = parser.parse_args()
    folder = os.path.join(args.out, args.figures)
    if not os.path.isdir(folder):
        raise InputProblem(f"{folder}: no such folder")
    pngs = sorted(f for f in os.listdir(folder) if f.endswith(".png"))
    if not pngs:
        raise InputProblem(f"{folder}: no PNG figures")
    lines = ["## Figures", "",
             f"Made by `plots/make_all.sh OUT` (OUT = this folder) from the reproductions' results and the extra "
             f"experiments it runs into subfolders; every figure is also in SVG beside the PNG. `hexshape` is "
             f"`build/bin/hexshape`.", ""]
    done = set()
    for pattern, title, caption, commands in captions(args.out, args.figures):
        for name in pngs:
            if name in done or not fnmatch.fnmatch(name, pattern):
                continue
            done.add(name)
            stem = name[:-4]
            lines += [f"### {title}: `{stem}`", "", f"![{stem}]({args.figures}/{name})", "", caption(name), "",
                      "```sh"] + [c.replace("{stem}", stem) for c in
                                  (commands(stem) if callable(commands) else commands)] + ["```", ""]
    for name in pngs:
        if name not in done:
            lines += [f"### `{name[:-4]}`", "", f"![{name[:-4]}]({args.figures}/{name})", "",
                      "Made by `plots/make_all.sh`.", ""]
    print("\n".join(lines))


if __name__ == "__main__":
    pc.run_main(main)
