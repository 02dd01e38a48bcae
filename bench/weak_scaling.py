#!/usr/bin/python3
"""Weak scaling of the distributed evaluation's communication, simulated on one machine.

For each size per rank (n^3 hexes per rank) and each rank count np in 1, 2, 4, 8, the unit-cube
grid of np * n^3 hexes (n x n x n per rank, the box doubled along x, then y, then z) is written,
split by `hexshape partition --parts np --json` (METIS, one ghost layer), and the partition's
figures are tabulated per rank: own and ghost cells, the ghost/own ratio, the nodes a rank sends
per halo exchange (3 doubles each: the bytes per rank per evaluation) and its neighbours. With
--mpi, `mpirun --oversubscribe -np np build/bin/bench_halo_mpi` then runs on the same pieces, each
rank reading only its own piece: it checks the exchange, cross-checks the bytes it sends against
the partition's figures, and times exchanges and one-value all-reduces (on an oversubscribed
2-core machine those times measure scheduling, not a network: see bench/README.md).

Writes OUT/weak_scaling.csv and OUT/weak_scaling.png.

usage: /usr/bin/python3 bench/weak_scaling.py [--out results/weak_scaling] [--per-rank 20,30,40]
                                              [--ranks 1,2,4,8] [--mpi] [--build build]
"""
import argparse
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLUMNS = [
    "hexes_per_rank", "ranks", "hexes", "own_cells_max", "ghost_cells_mean", "ghost_cells_max",
    "ghost_to_own_mean", "ghost_to_own_max", "halo_bytes_per_rank_mean", "halo_bytes_per_rank_max",
    "halo_bytes_per_hex_max", "neighbours_max", "edge_cut", "shared_nodes",
    "mpi_checked", "mpi_seconds_per_exchange", "mpi_seconds_per_allreduce",
]


def box_dims(n, ranks):
    dims = [n, n, n]
    r, axis = ranks, 0
    while r > 1:
        dims[axis % 3] *= 2
        r //= 2
        axis += 1
    return dims


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"weak_scaling.py: {' '.join(cmd)} failed ({r.returncode}): {r.stderr.strip()}")
    return r.stdout


def measure(build, n, ranks, work, use_mpi):
    dims = box_dims(n, ranks)
    mesh = os.path.join(work, "box.vtu")
    hexshape = os.path.join(build, "bin", "hexshape")
    run([hexshape, "generate", mesh, "--cells", ",".join(map(str, dims)), "--quiet"])
    out = os.path.join(work, f"np{ranks}")
    j = json.loads(run([hexshape, "partition", mesh, out, "--parts", str(ranks), "--json"]))
    parts = j["per_part"]
    ratio = [p["ghost_to_own"] for p in parts]
    halo = [p["halo_bytes_per_exchange"] for p in parts]
    ghosts = [p["ghost_cells"] for p in parts]
    row = {
        "hexes_per_rank": n ** 3, "ranks": ranks, "hexes": j["cells"],
        "own_cells_max": max(p["own_cells"] for p in parts),
        "ghost_cells_mean": sum(ghosts) / ranks, "ghost_cells_max": max(ghosts),
        "ghost_to_own_mean": sum(ratio) / ranks, "ghost_to_own_max": max(ratio),
        "halo_bytes_per_rank_mean": sum(halo) / ranks, "halo_bytes_per_rank_max": max(halo),
        "halo_bytes_per_hex_max": max(h / p["own_cells"] for h, p in zip(halo, parts)),
        "neighbours_max": max(p["neighbours"] for p in parts),
        "edge_cut": j["edge_cut"], "shared_nodes": j["shared_nodes"],
        "mpi_checked": "", "mpi_seconds_per_exchange": "", "mpi_seconds_per_allreduce": "",
    }
    if use_mpi:
        bench = os.path.join(build, "bin", "bench_halo_mpi")
        env = dict(os.environ, OMPI_MCA_btl_vader_single_copy_mechanism="none")
        cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(ranks), bench, j["index"], "100"]
        r = subprocess.run(cmd, capture_output=True, text=True, env=env)
        if r.returncode != 0:
            sys.exit(f"weak_scaling.py: {' '.join(cmd)} failed ({r.returncode}): {r.stderr.strip()}")
        m = json.loads(r.stdout.strip().splitlines()[-1])
        if m["bytes_sent_per_exchange"] != halo or m["own_cells"] != [p["own_cells"] for p in parts]:
            sys.exit(f"weak_scaling.py: np {ranks}: the MPI exchange's bytes {m['bytes_sent_per_exchange']} "
                     f"differ from the partition's {halo}")
        row["mpi_checked"] = "yes" if m["exchange_checked"] else "NO"
        row["mpi_seconds_per_exchange"] = f"{m['seconds_per_exchange']:.3e}"
        row["mpi_seconds_per_allreduce"] = f"{m['seconds_per_allreduce']:.3e}"
    shutil.rmtree(out)
    os.remove(mesh)
    return row


def plot(rows, path):
    sizes = sorted({r["hexes_per_rank"] for r in rows})
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2))
    for s in sizes:
        rs = sorted((r for r in rows if r["hexes_per_rank"] == s), key=lambda r: r["ranks"])
        label = f"{round(s ** (1 / 3))}³ hexes per rank"
        np_ = [r["ranks"] for r in rs]
        axes[0].plot(np_, [r["halo_bytes_per_rank_max"] / 1024 for r in rs], "o-", label=label)
        axes[1].plot(np_, [r["ghost_to_own_max"] for r in rs], "o-", label=label)
        axes[2].plot(np_, [r["halo_bytes_per_hex_max"] for r in rs], "o-", label=label)
    titles = ["halo KiB sent per rank per evaluation (max)", "ghost / own cells (max over ranks)",
              "halo bytes per own hex (max)"]
    for ax, title in zip(axes, titles):
        ax.set_xscale("log", base=2)
        ax.set_xticks([1, 2, 4, 8])
        ax.set_xticklabels(["1", "2", "4", "8"])
        ax.set_xlabel("ranks (fixed hexes per rank)")
        ax.set_title(title, fontsize=10)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle("Weak scaling of the halo: METIS parts of the unit-cube grid, one ghost layer", fontsize=11)
    fig.tight_layout()
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="results/weak_scaling")
    ap.add_argument("--per-rank", default="20,30,40", help="n: n^3 hexes per rank")
    ap.add_argument("--ranks", default="1,2,4,8")
    ap.add_argument("--mpi", action="store_true", help="also run bench_halo_mpi under mpirun --oversubscribe")
    ap.add_argument("--build", default="build")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rows = []
    with tempfile.TemporaryDirectory(dir=os.environ.get("TMPDIR", "/tmp")) as work:
        for n in [int(v) for v in a.per_rank.split(",")]:
            for ranks in [int(v) for v in a.ranks.split(",")]:
                rows.append(measure(a.build, n, ranks, work, a.mpi))
                print(f"{n}^3 per rank, np {ranks}: ghost/own {rows[-1]['ghost_to_own_max']:.3f}, "
                      f"halo {rows[-1]['halo_bytes_per_rank_max']} B per rank", file=sys.stderr)
    csv_path = os.path.join(a.out, "weak_scaling.csv")
    with open(csv_path + ".tmp", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.4f}" if isinstance(v, float) else v) for k, v in r.items()})
    os.replace(csv_path + ".tmp", csv_path)
    plot(rows, os.path.join(a.out, "weak_scaling.png"))
    print(f"wrote {csv_path} and {os.path.join(a.out, 'weak_scaling.png')}", file=sys.stderr)


if __name__ == "__main__":
    main()
