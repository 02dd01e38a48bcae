#!/usr/bin/python3
"""Time to quality: worst-corner kappa/3 and min scaled Jacobian against wall seconds for
hexshape's optimizers on one mesh each of a list, from the per-iteration trace of
`hexshape optimize --trace` (seconds, max_condition, min_scaled_jacobian).

Every run is `hexshape optimize IN OUT --optimizer NAME --threads T --json --quiet
--allow-worse --converge --time-limit S --trace T.csv` (the optimizer's own trace, run to its own convergence
or the time limit), so the curves show what each method reaches by when. Writes
OUT/time_to_quality.csv (mesh, optimizer, seconds, worst, min_sj, cpu_seconds of the run) and
OUT/time_to_quality.png (one column per mesh, worst kappa/3 on a log axis above, min SJ below).

The optimizer name `default` is the command as a user runs it (no --optimizer, --converge or
--allow-worse: the fast preset with its stopping rule and scaled-Jacobian polish); its last point
is the written mesh at the whole command's wall seconds (reading and writing included). --peers CSV (bench/peers/run_peers.sh's
peers.csv) marks every peer's end point (its wall seconds, I/O included, and result) on the
column of the mesh of the same name.

usage: /usr/bin/python3 bench/time_to_quality.py HEXSHAPE OUT MESH [MESH ...]
       [--optimizers worst-cg,paper-cg,lbfgs,newton-colour,smart-laplace] [--threads 2]
       [--time-limit 60] [--peers peers.csv] [--png NAME.png]
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLORS = {
    "default": "#000000",
    "worst-cg": "#59a14f",
    "paper-cg": "#1b6ca8",
    "lbfgs": "#ff9d9a",
    "newton-colour": "#f28e2b",
    "smart-laplace": "#b07aa1",
    "laplace": "#e15759",
}


def fail(message):
    print(f"time_to_quality.py: error: {message}", file=sys.stderr)
    sys.exit(1)


def run(hexshape, mesh, optimizer, threads, time_limit):
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "out.vtu")
        trace = os.path.join(tmp, "trace.csv")
        cmd = [hexshape, "optimize", mesh, out, "--threads", str(threads), "--json", "--quiet", "--time-limit",
               str(time_limit), "--trace", trace]
        if optimizer != "default":
            cmd += ["--optimizer", optimizer, "--allow-worse", "--converge"]
        started = time.monotonic()
        p = subprocess.run(cmd, capture_output=True, text=True)
        command_seconds = time.monotonic() - started
        if p.returncode not in (0, 130):
            fail(f"{' '.join(cmd)} exited {p.returncode}: {p.stderr.strip()[:300]}")
        result = json.loads(p.stdout)
        with open(trace, newline="") as f:
            rows = [(float(r["seconds"]), float(r["max_condition"]), float(r["min_scaled_jacobian"]))
                    for r in csv.DictReader(f)]
    summary = result["summary"]
    # The final mesh after the optimizer's last row (worst-cg returns its best stage's iterate;
    # the default run's is after the polish, at the whole command's wall seconds, I/O included).
    end = command_seconds if optimizer == "default" else summary["wall_seconds"]
    rows.append((end, result["after"]["condition"]["max"], result["after"]["scaled_jacobian"]["min"]))
    return rows, summary["cpu_seconds"]


def read_peers(path):
    """{mesh name: [(method, wall s, worst, min SJ)]} of the runs that wrote a mesh, hexshape's left out."""
    peers = {}
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            if r["status"] != "ok" or r["method"].startswith("hexshape"):
                continue
            peers.setdefault(r["mesh"], []).append(
                (r["method"], float(r["wall_s"]), float(r["worst_kappa"]), float(r["min_sj"])))
    return peers


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("hexshape")
    ap.add_argument("out")
    ap.add_argument("meshes", nargs="+")
    ap.add_argument("--optimizers", default="worst-cg,paper-cg,lbfgs,newton-colour,smart-laplace")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("--peers", help="run_peers.sh's peers.csv: the peers' end points are marked")
    ap.add_argument("--png", default="time_to_quality.png", help="name of the figure in OUT")
    a = ap.parse_args()
    peers = read_peers(a.peers) if a.peers else {}
    os.makedirs(a.out, exist_ok=True)
    optimizers = a.optimizers.split(",")
    data = {}
    for mesh in a.meshes:
        if not os.path.exists(mesh):
            fail(f"{mesh}: no such file")
        for opt in optimizers:
            data[(mesh, opt)] = run(a.hexshape, mesh, opt, a.threads, a.time_limit)
            rows, cpu = data[(mesh, opt)]
            print(f"{os.path.basename(mesh)} {opt}: {rows[-1][0]:.2f} s wall, {cpu:.2f} s CPU, worst {rows[-1][1]:.5g}, "
                  f"min SJ {rows[-1][2]:.4f}", file=sys.stderr)

    with open(os.path.join(a.out, os.path.splitext(a.png)[0] + ".csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["mesh", "optimizer", "seconds", "worst", "min_sj", "cpu_seconds"])
        for (mesh, opt), (rows, cpu) in data.items():
            for s, worst, sj in rows:
                w.writerow([os.path.basename(mesh), opt, s, worst, sj, cpu])

    fig, axes = plt.subplots(2, len(a.meshes), figsize=(6 * len(a.meshes), 7), squeeze=False)
    for col, mesh in enumerate(a.meshes):
        top, bottom = axes[0][col], axes[1][col]
        for opt in optimizers:
            rows, _ = data[(mesh, opt)]
            t = [max(r[0], 1e-3) for r in rows]
            top.plot(t, [r[1] for r in rows], color=COLORS.get(opt), label=opt, drawstyle="steps-post")
            bottom.plot(t, [r[2] for r in rows], color=COLORS.get(opt), label=opt, drawstyle="steps-post")
        name = os.path.splitext(os.path.basename(mesh))[0]
        for method, wall, worst, sj in peers.get(name, []):
            top.plot([wall], [worst], marker="*", markersize=12, linestyle="none", color="#d62728",
                     label=f"{method} (end)")
            bottom.plot([wall], [sj], marker="*", markersize=12, linestyle="none", color="#d62728",
                        label=f"{method} (end)")
        top.set_title(os.path.basename(mesh))
        top.set_xscale("log")
        top.set_yscale("log")
        top.set_ylabel("worst-corner κ/3")
        bottom.set_xscale("log")
        bottom.set_ylabel("min scaled Jacobian")
        bottom.set_xlabel(f"wall seconds ({a.threads} threads, shared machine)")
        top.grid(True, which="both", alpha=0.3)
        bottom.grid(True, alpha=0.3)
        top.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, a.png), dpi=110)


if __name__ == "__main__":
    main()
