#!/usr/bin/python3
"""Bar chart of the convexity study: the fraction of random boundary configurations whose
sublevel sets of F were found convex, per metric and case (quad-1, hex-1, quad-2, hex-2).

Reads the JSON written by `hexshape levelset` for a "convexity" spec and writes OUT/<name>.png and
OUT/<name>.svg: left, the fraction convex (both tests passed) with the counts on the bars; right,
for the configurations that failed, the lowest level above the minimum at which a violation was
found (how close to the minimum the non-convexity reaches).

usage: /usr/bin/python3 plots/convexity.py convexity.json --out DIR
"""
import argparse
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter  # noqa: E402

COLORS = ["#1b6ca8", "#f28e2b", "#59a14f", "#b07aa1", "#e15759", "#76b7b2"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("result", help="convexity JSON from `hexshape levelset`")
    parser.add_argument("--out", required=True, help="output folder")
    args = parser.parse_args()
    with open(args.result) as f:
        r = json.load(f)
    if r.get("type") != "convexity":
        raise SystemExit(f"{args.result}: not a convexity result")
    cases, metrics = r["cases"], r["metrics"]
    rows = {(row["case"], row["metric"]): row for row in r["summary"]}

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(14, 6.6), gridspec_kw={"width_ratios": [1.35, 1]})
    width = 0.8 / len(metrics)
    x = np.arange(len(cases))
    for m, metric in enumerate(metrics):
        frac = [rows[(c, metric)]["fraction_convex"] for c in cases]
        pos = x - 0.4 + width * (m + 0.5)
        bars = ax.bar(pos, frac, width * 0.92, color=COLORS[m % len(COLORS)], label=metric)
        for b, c in zip(bars, cases):
            row = rows[(c, metric)]
            ax.text(b.get_x() + b.get_width() / 2, b.get_height() + 0.004, f"{row['convex']}/{row['trials']}",
                    ha="center", va="bottom", fontsize=7.5, rotation=90)
        lows = [rows[(c, metric)].get("lowest", {}).get("level_above_minimum", np.nan) for c in cases]
        bx.plot(pos, lows, "o", color=COLORS[m % len(COLORS)], ms=8, label=metric)
    lo = min(rows[k]["fraction_convex"] for k in rows)
    ax.set_ylim(max(0.0, lo - 0.12), 1.06)
    ax.set_xticks(x)
    ax.set_xticklabels([{"quad-1": "quad-1\n1 node, 4 quads", "hex-1": "hex-1\n1 node, 8 hexes",
                         "quad-2": "quad-2\n2 nodes, 6 quads", "hex-2": "hex-2\n2 nodes, 12 hexes"}.get(c, c)
                        for c in cases])
    ax.set_ylabel("fraction of configurations found convex")
    ax.axhline(1.0, color="0.5", lw=0.8, ls="--")
    ax.set_title(f"Sublevel sets of F convex? {r['trials']} random boundary configurations per case\n"
                 f"(fixed nodes offset by up to {r['amplitude']} x spacing; seed {r['seed']})", fontsize=11)

    bx.set_yscale("log")
    bx.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
    bx.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    bx.yaxis.set_minor_formatter(NullFormatter())
    bx.set_xticks(x)
    bx.set_xticklabels(cases)
    bx.set_xlim(-0.6, len(cases) - 0.4)
    bx.set_ylabel("lowest violated level, F - F*  (log)")
    bx.set_title("Where the non-convexity starts: the lowest sublevel set\n"
                 "found non-convex (no marker: none found)", fontsize=11)
    bx.grid(True, which="both", axis="y", alpha=0.3)
    has_any = any(np.isfinite(rows[k].get("lowest", {}).get("level_above_minimum", np.nan)) for k in rows)
    if not has_any:
        bx.text(0.5, 0.5, "no violation found", transform=bx.transAxes, ha="center")
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(metrics), fontsize=10, title="metric",
               bbox_to_anchor=(0.5, 0.055), frameon=False)
    fig.text(0.5, 0.008, "convex = no sampled segment between two points of a sublevel set rises above the level, and no "
             "sampled line has an interior local maximum (numerical evidence, not proof).\nIn 2D, mean-ratio, "
             "inverse-condition and modified-winslow are the same function (kappa/2), so their quad bars coincide.",
             fontsize=8.5, color="0.3", ha="center")
    fig.tight_layout(rect=(0, 0.16, 1, 1))
    os.makedirs(args.out, exist_ok=True)
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(args.out, f"{r['name']}.{ext}"), dpi=120)
    print(f"wrote {os.path.join(args.out, r['name'])}.png/.svg")


if __name__ == "__main__":
    main()
