"""Cost per corner of a numpy metric against the C++ kernel of the same metric (mean ratio).

    PYTHONPATH=build/python /usr/bin/python3 python/benchmarks/bench_metric.py [CELLS]

Three figures per metric, threads = 1: the whole objective inside an optimizer run (seconds per
evaluation / corners; evaluations with gradient included), and the numpy function alone on the
batch the library hands it (8 corners: one hex) and on one large batch (what a batched objective
would pay).
"""
import os
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "tests", "python"))
import hexshape  # noqa: E402
from test_hexshape import mean_ratio  # noqa: E402


def per_corner_in_optimizer(mesh, metric, iterations):
    _, s = hexshape.optimize(mesh, metric=metric, optimizer="lbfgs", converge=True, max_iterations=iterations,
                             threads=1)
    corners = 8 * mesh.num_cells
    return s["seconds"] / (s["evaluations"] * corners), s["evaluations"]


def main():
    cells = int(sys.argv[1]) if len(sys.argv) > 1 else 8
    hexshape.register_metric("numpy-mean-ratio", mean_ratio)
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "box.vtk")
        import subprocess
        binary = os.environ.get("HEXSHAPE_BINARY", os.path.join(os.path.dirname(hexshape.__file__), "..", "..",
                                                                "bin", "hexshape"))
        subprocess.run([binary, "generate", path, "--cells", str(cells), "--perturb", "0.3", "--seed", "7",
                        "--quiet"], check=True)
        mesh = hexshape.read(path)
    print("mesh: %d^3 perturbed box, %d hexes, %d corners" % (cells, mesh.num_cells, 8 * mesh.num_cells))
    c, ec = per_corner_in_optimizer(mesh, "mean-ratio", 30)
    p, ep = per_corner_in_optimizer(mesh, "numpy-mean-ratio", 30)
    print("in the optimizer (lbfgs, 30 iterations, 1 thread): C++ kernel %.3g ns/corner (%d evaluations), "
          "numpy %.3g ns/corner (%d evaluations): %.0fx" % (c * 1e9, ec, p * 1e9, ep, p / c))
    rng = np.random.default_rng(0)
    for k in (8, 100000):
        T = np.eye(3) + 0.2 * rng.standard_normal((k, 3, 3))
        reps = max(1, 200000 // k)
        start = time.perf_counter()
        for _ in range(reps):
            mean_ratio(T)
        t = (time.perf_counter() - start) / (reps * k)
        print("numpy function alone, batches of %d corners: %.3g ns/corner" % (k, t * 1e9))


if __name__ == "__main__":
    main()
