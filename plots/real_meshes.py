#!/usr/bin/python3
"""The real-mesh study (experiments/real-meshes.json, type mesh-study): min scaled Jacobian and
worst κ/3 per mesh and method beside the input and the published result, per-cell scaled-Jacobian
histograms before and after, and an independent check of the headline figures.

Reads the study's results.json (`hexshape run experiments/real-meshes.json --out DIR`, or the
real-meshes folder of `hexshape reproduce --out OUT`) and the files beside it (cells-<mesh>.csv,
mesh-<run>.vtu). Writes into --out:
  real-meshes-quality.png/.svg        one row per mesh: each run's min SJ (left) and worst κ/3
                                      (right, log), colour = optimizer, circle = fixed boundary,
                                      triangle = slide, filled = condition objective, hollow =
                                      scaled-Jacobian objective, x = could not untangle; grey bar =
                                      the input, black star = the published mesh
  real-meshes-sj-<mesh>.png/.svg      per-cell scaled Jacobian: the input (grey), the published mesh,
                                      the best fixed and the best slide run (best = untangled with
                                      the highest min SJ; when none untangled, the run that left the
                                      fewest tangled cells, labelled so), log counts
  real-meshes-independent.md/.json    the headline figures (tangled, min SJ, worst and mean κ/3 of the
                                      input, the published mesh and the best runs) recomputed by
                                      scripts/independent_quality.py (numpy, no shared code) from
                                      the mesh files, beside hexshape's, with agreement; and the
                                      Hausdorff distance of the published and best slide meshes by
                                      scripts/independent_deviation.py (bounds over either diagonal)
Exits 1 when an independent figure disagrees (after writing everything).

usage: /usr/bin/python3 plots/real_meshes.py RESULTS.json --out DIR [--shared DIR] [--no-independent]
"""
import argparse
import json
import math
import os
import re
import sys

import numpy as np

import plot_common as pc
from plot_common import InputProblem, plt

HERE = os.path.dirname(os.path.abspath(__file__))
BOUNDARY_MARKERS = {"fixed": "o", "slide": "^"}


def slug(text):
    return re.sub(r"[^A-Za-z0-9]+", "_", text).strip("_") or "mesh"


def value(x):
    return math.nan if x is None else float(x)


def untangled(run):
    after = run.get("after")
    return run.get("outcome") == "optimized" and isinstance(after, dict) and after.get("tangled") == 0


def best(runs, boundary=None):
    """The untangled run with the highest min SJ (ties: lower worst κ/3), as the reproduction picks it."""
    pool = [r for r in runs if untangled(r) and (boundary is None or r["boundary"] == boundary)]
    if not pool:
        return None
    return max(pool, key=lambda r: (value(r["after"]["min_scaled_jacobian"]), -value(r["after"]["worst_condition"])))


def load(path):
    results = pc.load_json(path, "results.json")
    study = pc.require(results, "result", path)
    meshes = pc.require(study, "meshes", path)
    runs = pc.require(study, "runs", path)
    if not meshes:
        raise InputProblem(f"{path}: no meshes in the study")
    for m in meshes:
        for key in ("label", "input"):
            pc.require(m, key, f"{path}: a mesh")
    for r in runs:
        for key in ("mesh", "optimizer", "boundary", "metric", "outcome"):
            pc.require(r, key, f"{path}: run {r.get('id', '?')}")
    return results, meshes, runs


def quality_figure(meshes, runs, out):
    methods = sorted({(r["optimizer"], r["boundary"], r["metric"]) for r in runs})
    n = len(meshes)
    fig, axes = plt.subplots(1, 2, figsize=(15, 0.62 * n + 2.2), sharey=True)
    used = {}
    spread = 0.7 / max(1, len(methods))
    for i, m in enumerate(meshes):
        y0 = n - 1 - i
        inp = m["input"]
        axes[0].plot([value(inp["min_scaled_jacobian"])] * 2, [y0 - 0.4, y0 + 0.4], color="#999999", lw=3)
        if inp.get("worst_condition") is not None:
            axes[1].plot([value(inp["worst_condition"])] * 2, [y0 - 0.4, y0 + 0.4], color="#999999", lw=3)
        pub = m.get("published")
        if isinstance(pub, dict):
            f = pub["figures"]
            axes[0].plot(value(f["min_scaled_jacobian"]), y0, marker="*", ms=15, color="black", ls="none")
            axes[1].plot(value(f["worst_condition"]), y0, marker="*", ms=15, color="black", ls="none")
        for j, (opt, boundary, metric) in enumerate(methods):
            y = y0 - 0.35 + spread * (j + 0.5)
            color = pc.color_for(opt, pc.OPTIMIZER_COLORS, used)
            for r in runs:
                if (r["mesh"], r["optimizer"], r["boundary"], r["metric"]) != (m["label"], opt, boundary, metric):
                    continue
                after = r.get("after")
                if not isinstance(after, dict):
                    continue
                ok = untangled(r)
                marker = BOUNDARY_MARKERS.get(boundary, "s") if ok else "x"
                face = color if metric == "condition" or not ok else "none"
                kw = dict(marker=marker, ms=7, mec=color, mfc=face, ls="none", mew=1.4)
                axes[0].plot(value(after["min_scaled_jacobian"]), y, **kw)
                if after.get("worst_condition") is not None:
                    axes[1].plot(value(after["worst_condition"]), y, **kw)
    axes[0].set_yticks(range(n))
    axes[0].set_yticklabels([f"{m['label']} ({m.get('cells', '?')})" for m in reversed(meshes)])
    axes[0].set_xlabel("min scaled Jacobian over the cells (1 ideal, ≤ 0 tangled; higher is better)")
    axes[1].set_xlabel("worst κ/3 over the untangled cells (1 ideal; log; lower is better)")
    axes[1].set_xscale("log")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        for y in range(n):
            ax.axhline(y - 0.5, color="#dddddd", lw=0.8)
        ax.set_ylim(-0.5, n - 0.5)
    axes[0].axvline(0, color="#e15759", lw=1, ls=":")
    handles = [plt.Line2D([], [], color=c, marker="o", ls="none", label=o) for o, c in
               [(o, pc.color_for(o, pc.OPTIMIZER_COLORS, used)) for o in sorted({r["optimizer"] for r in runs})]]
    handles += [plt.Line2D([], [], color="#444444", marker="o", ls="none", label="boundary fixed"),
                plt.Line2D([], [], color="#444444", marker="^", ls="none", label="boundary slide"),
                plt.Line2D([], [], color="#444444", marker="o", mfc="none", ls="none", label="scaled-Jacobian objective (hollow)"),
                plt.Line2D([], [], color="#444444", marker="x", ls="none", label="cannot untangle"),
                plt.Line2D([], [], color="#999999", lw=3, label="input"),
                plt.Line2D([], [], color="black", marker="*", ms=12, ls="none", label="published")]
    fig.legend(handles=handles, loc="lower center", ncol=6, fontsize=8.5, frameon=False)
    fig.suptitle("Real-mesh study: every optimizer × boundary × objective, beside the input and the published result",
                 fontsize=11)
    fig.tight_layout(rect=(0, 0.07 if n > 4 else 0.12, 1, 0.97))
    pc.save(fig, out, "real-meshes-quality")


def cells_columns(folder, mesh):
    name = mesh.get("cells_file")
    if not name:
        raise InputProblem(f"mesh {mesh['label']}: no cells file in results.json (the study needs \"outputs\": {{\"cells\": true}})")
    path = os.path.join(folder, name)
    if not os.path.isfile(path):
        raise InputProblem(f"{path}: no such per-cell CSV (results.json lists it)")
    data = np.genfromtxt(path, delimiter=",", names=True, dtype=float, deletechars="", autostrip=True)
    with open(path) as f:
        header = f.readline().strip().split(",")
    if header[:2] != ["cell", "input"]:
        raise InputProblem(f"{path}: not a per-cell CSV of a mesh study (header {header[:2]})")
    columns = {h: np.atleast_1d(data[h]) for h in header[1:]}
    return columns


def histogram_figures(folder, meshes, runs, out):
    for m in meshes:
        cols = cells_columns(folder, m)
        mine = [r for r in runs if r["mesh"] == m["label"]]
        series = [("input", cols["input"], "#bbbbbb", True)]
        if "published" in cols:
            series.append((f"published ({m['published']['by']})", cols["published"], "black", False))
        for boundary, color in (("fixed", "#1b6ca8"), ("slide", "#f28e2b")):
            b = best(mine, boundary)
            what = "best"
            if b is None:  # nothing untangled: the run that left the fewest tangled cells, said so
                left = [r for r in mine if r["boundary"] == boundary and isinstance(r.get("after"), dict)]
                if not left:
                    continue
                b = min(left, key=lambda r: (r["after"]["tangled"], -value(r["after"]["min_scaled_jacobian"])))
                what = f"cannot untangle, {b['after']['tangled']} tangled left"
            key = f"{b['optimizer']}/{b['boundary']}/{b['metric']}"
            if key in cols:
                series.append((f"{boundary} ({what}): {b['optimizer']}, {b['metric']}", cols[key], color, False))
        lo = min(float(np.nanmin(s[1])) for s in series)
        bins = np.linspace(min(0.0, math.floor(lo * 20) / 20), 1.0 + 1e-9, 61)
        fig, ax = plt.subplots(figsize=(10, 4.8))
        for label, sj, color, filled in series:
            text = f"{label}: min {np.nanmin(sj):.3f}, mean {np.nanmean(sj):.3f}, {int((sj <= 0).sum())} ≤ 0"
            if filled:
                ax.hist(sj, bins=bins, color=color, log=True, label=text)
            else:
                ax.hist(sj, bins=bins, histtype="step", lw=1.8, color=color, log=True, label=text)
        ax.axvline(0, color="#e15759", lw=1, ls=":")
        ax.set_xlabel("scaled Jacobian per cell (min over the 8 corners; 1 ideal, ≤ 0 tangled)")
        ax.set_ylabel("cells (count, log)")
        ax.grid(True, alpha=0.25)
        ax.legend(fontsize=8, loc="upper left", framealpha=0.9)
        ax.set_title(f"{m['label']} ({m.get('cells', '?')} hexes): per-cell scaled Jacobian before and after "
                     "(best = untangled run with the highest min SJ)", fontsize=10)
        fig.tight_layout()
        pc.save(fig, out, f"real-meshes-sj-{slug(m['label'])}")


def resolve(path_text, shared, base):
    if path_text.startswith("$shared"):
        return os.path.normpath(os.path.join(shared, path_text[len("$shared"):].lstrip("/")))
    return path_text if os.path.isabs(path_text) else os.path.normpath(os.path.join(base, path_text))


def independent(results, folder, meshes, runs, shared, out):
    sys.path.insert(0, os.path.join(HERE, "..", "scripts"))
    import independent_quality as iq  # numpy and meshio; no code shared with hexshape
    import independent_deviation as idev

    base = os.path.dirname(results.get("spec_file") or "") or os.path.join(HERE, "..", "experiments")
    rows, disagreements = [], 0
    for m in meshes:
        input_file = resolve(m["file"], shared, base)
        items = [("input", input_file, m["input"], None)]
        if isinstance(m.get("published"), dict):
            items.append(("published", resolve(m["published"]["file"], shared, base), m["published"]["figures"],
                          m["published"].get("deviation")))
        mine = [r for r in runs if r["mesh"] == m["label"]]
        for boundary in ("fixed", "slide"):
            b = best(mine, boundary)
            files = [f for f in (b or {}).get("files", []) if f.startswith("mesh-")]
            if b is not None and files:
                items.append((f"best {boundary}: {b['optimizer']} / {b['metric']}", os.path.join(folder, files[0]), b["after"],
                              b.get("deviation") if boundary == "slide" else None))
        for what, path, ours, deviation in items:
            if not os.path.isfile(path):
                rows.append({"mesh": m["label"], "what": what, "file": path, "missing": True})
                continue
            theirs = iq.quality(path)
            rel = 1e-4 if theirs.get("float32_points") else 1e-9
            pairs = [("tangled", ours["tangled"], theirs["tangled"]),
                     ("min_scaled_jacobian", ours["min_scaled_jacobian"], theirs["min_corner_scaled_jacobian"]),
                     ("worst_condition", ours["worst_condition"], theirs["worst_condition"]),
                     ("mean_condition", ours["mean_condition"], theirs["mean_condition"])]
            agree = True
            for _, a, t in pairs:
                if a is None or t is None:
                    agree = agree and a is None and t is None
                else:
                    agree = agree and abs(a - t) <= rel * max(1.0, abs(t))
            # The Hausdorff distance: hexshape's must lie within the independent bounds (either diagonal of
            # every boundary quad; scripts/independent_deviation.py).
            hausdorff = None
            if deviation is not None and os.path.isfile(input_file):
                bounds = idev.deviation(input_file, path)
                lo, hi = bounds["max"]
                slack = 1e-6 if theirs.get("float32_points") else 1e-9
                inside = lo - slack <= deviation["max"] <= hi + slack
                hausdorff = {"ours": deviation["max"], "independent": [lo, hi], "agree": inside}
                agree = agree and inside
            disagreements += not agree
            rows.append({"mesh": m["label"], "what": what, "file": os.path.basename(path), "agree": agree,
                         "ours": {k: a for k, a, _ in pairs}, "independent": {k: t for k, _, t in pairs},
                         "verdict_min_scaled_jacobian": theirs["min_scaled_jacobian"], "hausdorff": hausdorff})
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "real-meshes-independent.json"), "w") as f:
        json.dump({"rows": rows, "disagreements": disagreements}, f, indent=1)

    def g(x, d=4):
        return "–" if x is None else (str(x) if isinstance(x, int) else f"{x:.{d}g}")

    lines = ["| mesh | what | file | tangled ours / indep. | min SJ ours / indep. | worst κ/3 ours / indep. | "
             "mean κ/3 ours / indep. | Verdict SJ (with centre) | Hausdorff % ours / indep. [lo, hi] | agree |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r.get("missing"):
            lines.append(f"| {r['mesh']} | {r['what']} | {r['file']} | missing | | | | | | |")
            continue
        o, t, h = r["ours"], r["independent"], r["hausdorff"]
        haus = "–" if h is None else (f"{100 * h['ours']:.4f} / [{100 * h['independent'][0]:.4f}, "
                                      f"{100 * h['independent'][1]:.4f}]")
        lines.append(f"| {r['mesh']} | {r['what']} | {r['file']} | {g(o['tangled'])} / {g(t['tangled'])} | "
                     f"{g(o['min_scaled_jacobian'], 6)} / {g(t['min_scaled_jacobian'], 6)} | "
                     f"{g(o['worst_condition'], 6)} / {g(t['worst_condition'], 6)} | {g(o['mean_condition'], 6)} / "
                     f"{g(t['mean_condition'], 6)} | {g(r['verdict_min_scaled_jacobian'])} | {haus} | {'yes' if r['agree'] else '**no**'} |")
    text = ("Headline figures of the real-mesh study recomputed by scripts/independent_quality.py (numpy, from the "
            "mesh files; min SJ over the 8 corners as hexshape's; Verdict's, which adds the centre, beside it) and, for "
            "the published and best slide meshes, the Hausdorff distance to the input's surface by "
            "scripts/independent_deviation.py, which bounds it over either diagonal of every boundary quad. "
            f"{len([r for r in rows if not r.get('missing')])} meshes checked, {disagreements} disagree.\n\n"
            + "\n".join(lines) + "\n")
    with open(os.path.join(out, "real-meshes-independent.md"), "w") as f:
        f.write(text)
    print(f"wrote {os.path.join(out, 'real-meshes-independent')}.md/.json ({disagreements} disagreements)")
    return disagreements


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("results", help="results.json of the mesh-study experiment")
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument("--shared", default=os.environ.get("HEXSHAPE_SHARED_DIR", os.path.join(HERE, "..", "..", "shared")),
                        help="the shared folder ($shared in the spec; default HEXSHAPE_SHARED_DIR or ../shared)")
    parser.add_argument("--no-independent", action="store_true", help="skip the independent check")
    args = parser.parse_args()
    results, meshes, runs = load(args.results)
    folder = os.path.dirname(os.path.abspath(args.results))
    quality_figure(meshes, runs, args.out)
    histogram_figures(folder, meshes, runs, args.out)
    if not args.no_independent and independent(results, folder, meshes, runs, args.shared, args.out):
        raise InputProblem("some headline figure disagrees with the independent check: see real-meshes-independent.md")


if __name__ == "__main__":
    pc.run_main(main)
