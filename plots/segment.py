#!/usr/bin/python3
"""F along the segments of convexity counterexamples, against the level they should stay below.

Reads the JSON written by `hexshape levelset` for "segment" specs (the counterexample files the
convexity study writes are such specs) and writes OUT/segments.png and OUT/segments.svg, one panel
per input: F(a + t (b - a)) for t in [0, 1], the level max(F(a), F(b)) dashed, the part above it
shaded, infeasible samples (F = infinity) marked at the top.

usage: /usr/bin/python3 plots/segment.py RESULT.json [RESULT.json ...] --out DIR [--name STEM]
"""
import argparse
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def same_curve(f, g):
    a = np.array([np.nan if v is None else v for v in f], dtype=float)
    b = np.array([np.nan if v is None else v for v in g], dtype=float)
    return a.shape == b.shape and bool(np.allclose(a, b, rtol=1e-9, atol=0, equal_nan=True))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("results", nargs="+", help="segment JSON files from `hexshape levelset`")
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument("--name", default="segments", help="output file stem (default segments)")
    args = parser.parse_args()
    results = []
    for path in args.results:
        with open(path) as f:
            r = json.load(f)
        if r.get("type") != "segment":
            raise SystemExit(f"{path}: not a segment result")
        results.append(r)
    # In 2D several metrics are the same function: draw each distinct curve once, naming them all.
    merged = []
    for r in results:
        for m in merged:
            if m["case"] == r["case"] and same_curve(m["F"], r["F"]) and m["name"].split("-recheck-")[-1].split("-")[0] == \
                    r["name"].split("-recheck-")[-1].split("-")[0]:
                m["metric"] += " = " + r["metric"]
                break
        else:
            merged.append(dict(r))
    order = {"worst": 0, "lowest": 1}
    results = sorted(merged, key=lambda r: (r["case"], order.get(r["name"].split("-recheck-")[-1].split("-")[0], 2),
                                            r["metric"]))
    cols = min(3, len(results))
    rows = int(np.ceil(len(results) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(5.4 * cols, 4.3 * rows), squeeze=False)
    for ax, r in zip(axes.flat, results):
        t = np.array(r["t"])
        F = np.array([np.nan if v is None else v for v in r["F"]], dtype=float)
        level = r["level"]
        ax.plot(t, F, color="#1b6ca8", lw=1.8, label="F along the segment")
        ax.axhline(level, color="crimson", ls="--", lw=1.2, label=f"level max(F(a), F(b)) = {level:.4g}")
        ax.fill_between(t, level, F, where=np.isfinite(F) & (F > level), color="crimson", alpha=0.25,
                        label="above the level")
        bad = ~np.isfinite(F)
        if bad.any():
            top = np.nanmax(F) if np.isfinite(F).any() else level
            ax.plot(t[bad], np.full(bad.sum(), top), "x", color="k", label="infeasible")
        if r["minimum"]:
            ax.axhline(r["minimum"]["F"], color="0.4", ls=":", lw=1, label=f"F* = {r['minimum']['F']:.4g}")
        if np.nanmax(F) / max(level, 1e-12) > 20:
            ax.set_yscale("log")
        rel = r["relative"]
        kind = ("largest violation: " if "-worst-" in r["name"] else
                "lowest violated level: " if "-lowest-" in r["name"] else "")
        ax.set_title(f"{kind}{r['case']}\n{r['metric']}\n"
                     + (f"max F = {r['max']['F']:.4g} at t = {r['max']['t']:.2f}; relative violation {rel:.3g}"
                        if rel is not None else "the segment leaves the feasible set"), fontsize=10)
        ax.set_xlabel("t  (a + t (b - a))")
        ax.set_ylabel("F")
        ax.legend(fontsize=7.5, loc="best")
    for ax in list(axes.flat)[len(results):]:
        ax.axis("off")
    fig.suptitle("Convexity counterexamples: two points of a sublevel set whose segment leaves it", fontsize=12)
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    os.makedirs(args.out, exist_ok=True)
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(args.out, f"{args.name}.{ext}"), dpi=120)
    print(f"wrote {os.path.join(args.out, args.name)}.png/.svg")


if __name__ == "__main__":
    main()
