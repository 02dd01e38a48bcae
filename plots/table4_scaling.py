#!/usr/bin/python3
"""Table IV: optimization time against the number of free nodes, log-log.

Reads the report.json written by `hexshape reproduce` (its table4 data: the rows of both
configurations, the 40^3 / 100^3 runs and the fits CPU = c N^a) and the paper's Table IV
(reproductions/paper/table4.json). When report.json has no table4 data, the points are read from
the experiments' summary.csv files beside it (table4-paper/, table4-fast/, table4-large/) and the
fits are computed here, the same way (least squares on log T = log c + a log N).

Draws the paper's points and its stated fit 0.01 N^1.2, ours paper-faithful (process CPU seconds,
one thread, numerical gradient) and fast (wall seconds, all threads, analytic gradient) with
their fitted lines, and the larger bricks. Writes OUT/table4-scaling.png and .svg.

usage: /usr/bin/python3 plots/table4_scaling.py REPORT_DIR/report.json --out DIR [--paper table4.json]
"""
import argparse
import math
import os

import numpy as np

import plot_common as pc
from plot_common import InputProblem, plt

HERE = os.path.dirname(os.path.abspath(__file__))


def fit_power_law(points):
    pts = [(n, t) for n, t in points if n > 0 and t > 0]
    if len(pts) < 2:
        return None
    x = np.log([p[0] for p in pts])
    y = np.log([p[1] for p in pts])
    if np.ptp(x) == 0:
        return None
    a, logc = np.polyfit(x, y, 1)
    return {"c": float(math.exp(logc)), "a": float(a), "points": len(pts)}


def from_report(report, where):
    data = report["reproductions"]["table4"]["data"]
    rows = pc.require(data, "rows", where + ": reproductions.table4.data")
    faithful, fast = [], []
    for i, r in enumerate(rows):
        n = pc.require(r, "free_nodes", f"{where}: table4 rows[{i}]")
        faithful.append((n, pc.require(r, "paper.cpu_seconds", f"{where}: table4 rows[{i}]")))
        if r.get("fast"):
            fast.append((n, pc.require(r, "fast.wall_seconds", f"{where}: table4 rows[{i}]")))
    large = [(r["free_nodes"], r["wall_seconds"]) for r in data.get("large", [])]
    large_hexes = [r.get("hexes") for r in data.get("large", []) if r.get("hexes")]
    hexes = [r["hexes"] for r in rows if r.get("hexes")]
    fits = data.get("fit", {})

    def fit(key, points):
        f = fits.get(key)
        if f and f.get("c") is not None and f.get("a") is not None:
            return {"c": f["c"], "a": f["a"], "points": f.get("points", len(points))}
        return fit_power_law(points)

    return {
        "faithful": faithful,
        "fast": fast,
        "large": large,
        "fit_faithful": fit("faithful", faithful),
        "fit_fast": fit("fast", fast),
        "fit_fast_large": fit("fast_with_large", fast + large),
        "amplitude": data.get("amplitude"),
        "large_hexes": large_hexes if len(large_hexes) == len(large) else None,
        "hexes": hexes,
        "source": "report.json",
    }


def from_summaries(folder):
    def points(name, column, required):
        path = os.path.join(folder, name, "summary.csv")
        if not os.path.isfile(path):
            if required:
                raise InputProblem(f"{folder}: report.json has no table4 data and {path} does not exist "
                                   "(run `hexshape reproduce --only table4` into this folder)")
            return [], None
        rows = pc.read_csv(path, ["free_nodes", column, "status"], "summary.csv")
        nodes = pc.csv_numbers(path, rows, "free_nodes")
        times = pc.csv_numbers(path, rows, column)
        return list(zip(nodes, times)), rows

    faithful, _ = points("table4-paper", "cpu_seconds", True)
    fast, _ = points("table4-fast", "wall_seconds", True)
    large, _ = points("table4-large", "wall_seconds", False)
    return {
        "faithful": faithful,
        "fast": fast,
        "large": large,
        "fit_faithful": fit_power_law(faithful),
        "fit_fast": fit_power_law(fast),
        "fit_fast_large": fit_power_law(fast + large),
        "amplitude": None,
        "source": "summary.csv files (fits computed by this script)",
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("report", help="report.json from `hexshape reproduce`")
    parser.add_argument("--paper", default=os.path.join(HERE, "..", "reproductions", "paper", "table4.json"),
                        help="the paper's Table IV (default: reproductions/paper/table4.json)")
    parser.add_argument("--out", required=True, help="output folder")
    args = parser.parse_args()

    report = pc.load_json(args.report, "report.json")
    if not isinstance(report, dict) or "reproductions" not in report:
        raise InputProblem(f"{args.report}: not a `hexshape reproduce` report (no 'reproductions')")
    paper = pc.load_json(args.paper, "paper Table IV file")
    columns = pc.require(paper, "columns", args.paper)
    if "nodes" not in columns or "cpu_seconds" not in columns:
        raise InputProblem(f"{args.paper}: columns must include nodes and cpu_seconds")
    ni, ti = columns.index("nodes"), columns.index("cpu_seconds")
    paper_points = [(r[ni], r[ti]) for r in pc.require(paper, "rows", args.paper)]
    stated = pc.require(paper, "fit", args.paper)

    if "table4" in report["reproductions"] and "rows" in report["reproductions"]["table4"].get("data", {}):
        d = from_report(report, args.report)
    else:
        d = from_summaries(os.path.dirname(os.path.abspath(args.report)))
    if not d["faithful"] and not d["fast"]:
        raise InputProblem(f"{args.report}: table4 has no runs")

    fig, ax = plt.subplots(figsize=(10, 8.6))
    all_n = [n for n, _ in paper_points + d["faithful"] + d["fast"] + d["large"] if n > 0]
    lo, hi = min(all_n) / 1.3, max(all_n) * 1.3
    grid = np.geomspace(lo, hi, 200)

    def power(fit):
        return f"{fit['c']:.3g}·N$^{{{fit['a']:.2f}}}$"

    def line(fit, color, style, label, n_range=None):
        if not fit:
            return
        g = grid if n_range is None else np.geomspace(*n_range, 100)
        ax.plot(g, fit["c"] * g ** fit["a"], style, color=color, lw=1.6, label=f"{label}: {power(fit)}")

    pn, pt = zip(*paper_points)
    ax.plot(pn, pt, "s", color="k", ms=7, mfc="none", mew=1.6, label="paper, Table IV (CPU s, Sun Ultra 2)")
    line({"c": stated["c"], "a": stated["a"]}, "k", "--", "paper's stated fit")
    blue, orange = pc.OPTIMIZER_COLORS["paper-cg"], pc.OPTIMIZER_COLORS["nlopt:LD_LBFGS"]
    if d["faithful"]:
        n, t = zip(*d["faithful"])
        ax.plot(n, t, "o", color=blue, ms=7, label="ours, paper-faithful (CPU s: 1 thread, numerical gradient)")
        line(d["fit_faithful"], blue, "-", "our fit, paper-faithful")
    if d["fast"]:
        n, t = zip(*d["fast"])
        ax.plot(n, t, "^", color=orange, ms=7, label="ours, fast (wall s: all threads, analytic gradient)")
        line(d["fit_fast"], orange, "-", "our fit, fast, the paper's sizes", (min(n) / 1.3, max(n) * 1.3))
    if d["large"]:
        n, t = zip(*d["large"])
        sides = ", ".join(f"{round(h ** (1 / 3))}³" for h in d["large_hexes"]) if d.get("large_hexes") else "larger"
        ax.plot(n, t, "^", color=orange, ms=9, mfc="white", mew=1.8, label=f"ours, fast, {sides} brick{'s' if len(n) > 1 else ''} (wall s)")
        line(d["fit_fast_large"], orange, ":", "our fit, fast, with the larger bricks")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(lo, hi)
    ax.set_xlabel("N = free nodes after culling (count, log scale)")
    ax.set_ylabel("time to reach worst κ/3 < 2 (s, log scale; CPU or wall: see legend)")
    if report.get("mode") == "quick":
        ax.text(0.98, 0.03, f"quick run: {len(d['faithful'])} sizes, the longest "
                f"{max(t for _, t in d['faithful'] + d['fast']):.2g} s;\nthe fitted exponents are rough",
                transform=ax.transAxes, ha="right", va="bottom", fontsize=9, color="#555555")
    ax.grid(True, which="major", alpha=0.35)
    ax.grid(True, which="minor", alpha=0.12)
    # Below the axes: a legend inside would cover points wherever it went.
    ax.legend(fontsize=9, loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=2, framealpha=0.92)
    amplitude = f", perturbation amplitude {d['amplitude']:g}" if d["amplitude"] is not None else ""
    mode = report.get("mode", "?")
    cpu = (report.get("machine") or {}).get("cpu_model") or "unknown CPU"
    hexes = d.get("hexes") or []
    size = f"{min(hexes)}–{max(hexes)} hexes" if hexes else "1000–8000 hexes"
    ax.set_title("Table IV: time to reach worst κ/3 < 2 against mesh size, ours beside the paper's\n"
                 f"perturbed brick [0,10]³ ({size}{amplitude}), condition metric, p = 2, floor p², "
                 f"paper-cg, culling\nreproduce mode: {mode}; ours on {cpu}", fontsize=10)
    fig.tight_layout()
    pc.save(fig, args.out, "table4-scaling")


if __name__ == "__main__":
    pc.run_main(main)
