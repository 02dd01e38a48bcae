#!/usr/bin/python3
"""Contour plots of the quad objective F for one free node shared by four quads (paper Figs. 2-3).

Reads the JSON written by `hexshape levelset` for "level-set" specs and writes, per input,
OUT/<name>.png and OUT/<name>.svg; with several inputs also OUT/level_sets.png/.svg (all panels).
Infeasible positions (null in the JSON: some corner determinant <= 0) are shaded grey; the fixed
boundary nodes, the quads drawn to the minimizer, and the minimum are marked.

usage: /usr/bin/python3 plots/level_sets.py RESULT.json [RESULT.json ...] --out DIR
"""
import argparse
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402


def load(path):
    with open(path) as f:
        r = json.load(f)
    if r.get("type") != "level-set":
        raise SystemExit(f"{path}: not a level-set result (type {r.get('type')!r})")
    F = np.array([[np.nan if v is None else v for v in row] for row in r["F"]], dtype=float)
    return r, np.array(r["x"]), np.array(r["y"]), F


def title_of(r):
    config = r["configuration"]
    if config in ("fig2", "fig3"):
        label = f"{config} (approx. reading of paper Fig. {config[-1]})"
    elif config == "regular":
        label = "regular patch"
    else:
        label = config
    return f"Level sets of F: {label}\nmetric: {r['metric']}"


def draw(ax, r, x, y, F):
    X, Y = np.meshgrid(x, y)
    finite = F[np.isfinite(F)]
    f_min = r["minimum"]["F"] if r["minimum"] else float(np.nanmin(F))
    # F - F* spans many decades (F -> infinity at the feasible boundary): log-spaced levels from
    # just above the minimum to the 97th percentile of the sampled values.
    excess = np.where(np.isfinite(F), F - f_min, np.nan)
    lo = max(1e-3 * (1.0 + f_min), float(np.nanmin(excess[excess > 0])) if np.any(excess > 0) else 1e-3)
    hi = max(lo * 10, float(np.nanpercentile(excess, 97)))
    levels = np.geomspace(lo, hi, 13)
    cs = ax.contourf(X, Y, np.clip(excess, lo * 0.5, None), levels=levels, cmap="viridis_r", norm=LogNorm(lo, hi),
                     extend="both")
    ax.contour(X, Y, excess, levels=levels, colors="k", linewidths=0.5)
    infeasible = (~np.isfinite(F)).astype(float)
    ax.contourf(X, Y, infeasible, levels=[0.5, 1.5], colors=["0.82"], hatches=["///"])
    # The patch: the four quads drawn to the minimizer (the centre node).
    nodes = np.array(r["nodes"])
    for cell in r["cells"]:
        ring = nodes[list(cell) + [cell[0]]]
        ax.plot(ring[:, 0], ring[:, 1], color="white", lw=2.0, alpha=0.8, zorder=3)
        ax.plot(ring[:, 0], ring[:, 1], color="crimson", lw=0.9, zorder=4,
                label="quads (centre at the minimum)" if cell is r["cells"][0] else None)
    b = np.array(r["boundary_nodes"])
    ax.plot(b[:, 0], b[:, 1], "o", color="k", ms=7, mec="white", zorder=5, label="fixed boundary nodes")
    if r["minimum"]:
        m = r["minimum"]
        ax.plot(m["x"], m["y"], "*", color="gold", ms=17, mec="k", zorder=6,
                label=f"minimum F = {m['F']:.4g} at ({m['x']:.3f}, {m['y']:.3f})")
    ax.set_xlabel("x of the free node")
    ax.set_ylabel("y of the free node")
    ax.set_aspect("equal")
    ax.set_xlim(x[0], x[-1])
    ax.set_ylim(y[0], y[-1])
    ax.set_title(title_of(r), fontsize=11)
    handles, labels = ax.get_legend_handles_labels()
    handles.append(Patch(facecolor="0.82", hatch="///", edgecolor="0.4", label="infeasible (a corner det <= 0)"))
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, fontsize=8.5, frameon=False)
    return cs, f_min, levels


def colorbar(fig, ax, cs, f_min, levels, short=False):
    cb = fig.colorbar(cs, ax=ax, shrink=0.8, ticks=levels[::2])
    cb.ax.set_yticklabels([f"{v:.3g}" for v in levels[::2]])
    cb.ax.minorticks_off()
    cb.set_label(f"F - F*  (F* = {f_min:.4g})" if short else f"F - F*   (F* = {f_min:.4g}; black lines: these levels)")


def save(fig, out, name):
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(out, f"{name}.{ext}"), dpi=130, bbox_inches="tight")
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("results", nargs="+", help="level-set JSON files from `hexshape levelset`")
    parser.add_argument("--out", required=True, help="output folder")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    loaded = [load(p) for p in args.results]
    for r, x, y, F in loaded:
        fig, ax = plt.subplots(figsize=(7.5, 7.2))
        cs, f_min, levels = draw(ax, r, x, y, F)
        colorbar(fig, ax, cs, f_min, levels)
        save(fig, args.out, r["name"])
        print(f"wrote {os.path.join(args.out, r['name'])}.png/.svg")
    if len(loaded) > 1:
        fig, axes = plt.subplots(1, len(loaded), figsize=(7.4 * len(loaded), 7.0))
        for ax, (r, x, y, F) in zip(axes, loaded):
            cs, f_min, levels = draw(ax, r, x, y, F)
            colorbar(fig, ax, cs, f_min, levels, short=True)
        fig.subplots_adjust(wspace=0.35)
        save(fig, args.out, "level_sets")
        print(f"wrote {os.path.join(args.out, 'level_sets')}.png/.svg")


if __name__ == "__main__":
    main()
