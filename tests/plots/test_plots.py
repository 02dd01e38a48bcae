#!/usr/bin/python3
"""Each plot script of plots/ on a tiny synthetic input (the shapes of the JSON and CSV files the
hexshape commands write, a few rows each): it must exit 0 and write a PNG (and SVG). Then the same
script on a missing input: exit 1 and one line on stderr naming the file, no traceback.

usage: test_plots.py PLOTS_DIR NAME   (NAME: table4 | table3 | histograms | compare | real_meshes | figures_md)
Exits 77 (ctest's skip code) when this Python has no matplotlib or numpy.
"""
import json
import os
import subprocess
import sys
import tempfile

try:
    import matplotlib  # noqa: F401
    import numpy  # noqa: F401
except ImportError as e:
    print(f"SKIP: {sys.executable} has no matplotlib/numpy ({e}); apt-get install python3-matplotlib")
    sys.exit(77)

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def quality(cells, worst, mean, sj, shape, tangled=0):
    return {"cells": cells, "nodes": 2 * cells, "tangled": tangled,
            "condition": {"max": worst, "mean": mean, "min": 1.0},
            "scaled_jacobian": {"min": sj, "mean": 0.6, "max": 1.0},
            "shape": {"min": shape, "mean": 0.7, "max": 1.0}}


def write(path, content):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(content if isinstance(content, str) else json.dumps(content, indent=1))


def table4(d):
    rows = [{"hexes": h, "kept": h - 5, "free_nodes": n, "paper": {"cpu_seconds": 0.01 * n / 700, "status": "target-reached"},
             "fast": {"wall_seconds": 0.002 * n / 700, "status": "target-reached"}}
            for h, n in ((1000, 700), (1331, 950), (2197, 1660))]
    report = {"mode": "quick", "machine": {"cpu_model": "test CPU"},
              "reproductions": {"table4": {"data": {
                  "amplitude": 0.4, "rows": rows,
                  "large": [{"hexes": 64000, "free_nodes": 58000, "wall_seconds": 2.0}],
                  "fit": {"faithful": {"c": 1e-5, "a": 1.0}, "fast": {"c": 3e-6, "a": 1.0},
                          "fast_with_large": {"c": 4e-6, "a": 1.05}}}}}}
    write(os.path.join(d, "report.json"), report)
    return [os.path.join(d, "report.json")], ["table4-scaling"]


def table3(d):
    spec = {"label": "toy mesh", "metric": "condition", "optimizer": "paper-cg",
            "problem": {"p": 2.4, "measure": "worst", "free_nodes": "interior"}}
    results = {"status": "complete", "spec": spec,
               "runs": [{"id": "000", "spec": spec, "mesh": {"source": "toy.vtk", "kind": "hex"},
                         "before": quality(100, 5.0, 1.9, 0.1, 0.05), "active_cells": 40, "free_nodes": 20,
                         "status": "local-minimum", "iterations": 30, "evaluations": 90, "seconds": 0.5,
                         "reason": "no descent step"}]}
    write(os.path.join(d, "results.json"), results)
    lines = ["iteration,objective,max_gradient,mean_condition,max_condition,min_scaled_jacobian"]
    lines += [f"{i},{5 - 0.01 * i},{2.0 / (i + 1)},{1.9 - 0.001 * i},{5 - 2.0 * i / 30},{0.1 + 0.005 * i}"
              for i in range(31)]
    write(os.path.join(d, "trace-000.csv"), "\n".join(lines) + "\n")
    return [os.path.join(d, "results.json"), "--runs", "all"], ["table3-trace-toy_mesh"]


def histograms(d):
    runs = []
    for i, opt in enumerate(("paper-cg", "laplace")):
        runs.append({"id": f"00{i}", "optimizer": opt, "status": "converged", "iterations": 5,
                     "spec": {"label": "toy mesh", "metric": "condition", "optimizer": opt,
                              "problem": {"p": 2.4, "cull": opt != "laplace"}, "stop": {"at_target": opt != "laplace"}},
                     "mesh": {"source": "toy.vtk", "kind": "hex"},
                     "files": [f"mesh-00{i}-initial.vtu", f"mesh-00{i}.vtu"]})
        for name, scale in ((f"mesh-00{i}-initial.vtu", 1.0), (f"mesh-00{i}.vtu", 0.5 + 0.2 * i)):
            rows = ["cell,condition,rms_condition,shape,scaled_jacobian,tangled"]
            rows += [f"{c},{1 + scale * (c % 7) / 2},{1 + scale * (c % 7) / 3},{1 / (1 + scale * (c % 7))},"
                     f"{1 - scale * (c % 5) / 6},0" for c in range(60)]
            rows.append("60,,,,-0.2,1")  # a tangled cell: no condition or shape
            write(os.path.join(d, name + ".cells.csv"), "\n".join(rows) + "\n")
    write(os.path.join(d, "results.json"), {"status": "complete", "spec": {"name": "toy-histograms"}, "runs": runs})
    return [os.path.join(d, "results.json"), "--hexshape", "/nonexistent"], ["quality-histograms-toy_mesh"]


def compare(d):
    runs = []
    k = 0
    for mesh, kind, worst in (("toy hex", "hex", 6.0), ("toy quad", "quad", 2.0)):
        for opt in ("paper-cg", "nlopt:LD_LBFGS", "laplace"):
            for metric in (("condition", "mean-ratio", "my-new-metric") if opt != "laplace" else ("condition",)):
                after = quality(50, 1.0 + 0.1 * k, 1.0 + 0.01 * k, 0.5, 0.4, tangled=1 if opt == "laplace" else 0)
                runs.append({"id": f"{k:03d}", "status": "converged", "iterations": 10 + k, "evaluations": 20 + k,
                             "seconds": 0.01 * (k + 1),
                             "spec": {"label": mesh, "metric": metric, "optimizer": opt},
                             "mesh": {"source": mesh.replace(" ", "_") + ".vtk", "kind": kind},
                             "before": quality(50, worst, 1.5, 0.2, 0.1), "after": after})
                k += 1
    write(os.path.join(d, "results.json"),
          {"status": "complete", "seconds": 1.0, "runs": runs,
           "spec": {"name": "toy-compare", "problem": {"p": 2.4, "floor": 0, "cull": False},
                    "stop": {"max_iterations": 300, "time_limit": 4}}})
    return [os.path.join(d, "results.json")], ["compare-metrics", "compare-metrics-quad"]


def real_meshes(d):
    """A mesh study on two unit cubes side by side (exact figures: SJ 1, κ/3 1), written by meshio
    for the independent check; per-cell CSVs with a few values."""
    import meshio
    import numpy as np
    points = np.array([[x, y, z] for z in (0, 1) for y in (0, 1) for x in (0, 1, 2)], dtype=float)
    def node(x, y, z):
        return x + 3 * y + 6 * z
    hexes = np.array([[node(i, 0, 0), node(i + 1, 0, 0), node(i + 1, 1, 0), node(i, 1, 0),
                       node(i, 0, 1), node(i + 1, 0, 1), node(i + 1, 1, 1), node(i, 1, 1)] for i in (0, 1)])
    os.makedirs(d, exist_ok=True)
    perfect = {"cells": 2, "tangled": 0, "min_scaled_jacobian": 1.0, "worst_condition": 1.0, "mean_condition": 1.0}
    meshes, runs = [], []
    for label, published in (("toy", True), ("other", False)):
        meshio.write(os.path.join(d, f"{label}.vtu"), meshio.Mesh(points, [("hexahedron", hexes)]))
        m = {"label": label, "file": os.path.join(d, f"{label}.vtu"), "cells": 2, "input": perfect, "cells_file": f"cells-{label}.csv"}
        cols = ["input"]
        if published:
            m["published"] = {"file": os.path.join(d, f"{label}.vtu"), "by": "someone", "figures": perfect,
                              "deviation": {"max": 0.0, "mean": 0.0}}  # the same mesh as the input
            cols.append("published")
        for k, (opt, boundary, metric) in enumerate((("worst-cg", "fixed", "condition"), ("worst-cg", "slide", "condition"),
                                                     ("lbfgs", "slide", "scaled-jacobian"))):
            rid = f"{len(runs):03d}"
            meshio.write(os.path.join(d, f"mesh-{rid}.vtu"), meshio.Mesh(points, [("hexahedron", hexes)]))
            cannot = boundary == "fixed" and label == "toy"
            runs.append({"id": rid, "mesh": label, "optimizer": opt, "boundary": boundary, "metric": metric,
                         "outcome": "cannot untangle" if cannot else "optimized",
                         "after": dict(perfect, tangled=1, min_scaled_jacobian=-0.1) if cannot else perfect,
                         "deviation": {"max": 0.0, "mean": 0.0}, "files": [f"mesh-{rid}.vtu"]})
            cols.append(f"{opt}/{boundary}/{metric}")
        # The input and "cannot untangle" rows: a tangled cell; the rest perfect.
        lines = ["cell," + ",".join(cols)] + [f"{c}," + ",".join("-0.2" if (n == "input" or n.endswith("fixed/condition")) and c == 0
                                                                 else "1" for n in cols) for c in range(2)]
        write(os.path.join(d, f"cells-{label}.csv"), "\n".join(lines) + "\n")
        meshes.append(m)
    write(os.path.join(d, "results.json"), {"status": "complete", "type": "mesh-study",
                                            "result": {"meshes": meshes, "runs": runs, "skipped": []}})
    return [os.path.join(d, "results.json")], ["real-meshes-quality", "real-meshes-sj-toy", "real-meshes-sj-other"]


def run(script, args, cwd):
    return subprocess.run([sys.executable, script] + args, cwd=cwd, capture_output=True, text=True, timeout=120)


def check_missing_input(plots, script, args, d):
    """The script on a missing input file: exit 1 and one line naming it, no traceback."""
    missing = os.path.join(d, "no-such-dir", os.path.basename(args[0]))
    done = run(os.path.join(plots, script), [missing] + args[1:] + ["--out", os.path.join(d, "unused")], d)
    lines = done.stderr.strip().splitlines()
    ok = done.returncode == 1 and len(lines) == 1 and missing in lines[0] and "Traceback" not in done.stderr
    if not ok:
        print(f"FAIL: {script} on a missing input: exit {done.returncode}, stderr:\n{done.stderr}")
    return ok


def check_independent_disagreement(plots, script, args, d):
    """The independent check agrees on the exact toy figures; a wrong figure makes it exit 1 with one line."""
    with open(os.path.join(d, "out", "real-meshes-independent.json")) as f:
        checked = json.load(f)
    if checked["disagreements"] != 0 or not checked["rows"]:
        print(f"FAIL: {script}: the independent check disagrees on exact figures: {checked}")
        return False
    with open(args[0]) as f:
        original = json.load(f)
    wrong_mean = json.loads(json.dumps(original))
    wrong_mean["result"]["meshes"][0]["input"]["mean_condition"] = 1.5  # the file says 1
    wrong_hausdorff = json.loads(json.dumps(original))
    wrong_hausdorff["result"]["meshes"][0]["published"]["deviation"]["max"] = 0.01  # the same surface: 0
    for what, results in (("mean κ/3", wrong_mean), ("Hausdorff distance", wrong_hausdorff)):
        write(args[0], results)
        done = run(os.path.join(plots, script), args + ["--out", os.path.join(d, "out2")], d)
        lines = done.stderr.strip().splitlines()
        if done.returncode != 1 or len(lines) != 1 or "independent" not in lines[0]:
            print(f"FAIL: {script} with a wrong {what}: exit {done.returncode}, stderr:\n{done.stderr}")
            return False
    return True


def main():
    plots, name = os.path.abspath(sys.argv[1]), sys.argv[2]
    makers = {"table4": ("table4_scaling.py", table4), "table3": ("table3_trace.py", table3),
              "histograms": ("quality_histograms.py", histograms), "compare": ("compare_metrics.py", compare),
              "real_meshes": ("real_meshes.py", real_meshes)}
    with tempfile.TemporaryDirectory(prefix="hexshape-plots-test-") as d:
        os.environ["MPLCONFIGDIR"] = os.path.join(d, "mpl")  # no writes to $HOME
        if name == "figures_md":
            figures = os.path.join(d, "figures")
            os.makedirs(figures)
            for stem in ("table4-scaling", "compare-metrics", "mystery"):
                with open(os.path.join(figures, stem + ".png"), "wb") as f:
                    f.write(PNG_MAGIC)
            write(os.path.join(d, "report.json"), {"mode": "quick", "reproductions": {}})
            done = run(os.path.join(plots, "figures_md.py"), [d, "--figures", "figures"], d)
            ok = done.returncode == 0 and all(f"(figures/{s}.png)" in done.stdout
                                              for s in ("table4-scaling", "compare-metrics", "mystery"))
            if not ok:
                print(f"FAIL: figures_md.py: exit {done.returncode}\n{done.stdout}\n{done.stderr}")
                return 1
            done = run(os.path.join(plots, "figures_md.py"), [os.path.join(d, "nothing-here")], d)
            if done.returncode != 1 or "Traceback" in done.stderr or len(done.stderr.strip().splitlines()) != 1:
                print(f"FAIL: figures_md.py on a missing folder: exit {done.returncode}\n{done.stderr}")
                return 1
            print("figures_md.py: links every PNG; one-line error on a missing folder")
            return 0

        script, maker = makers[name]
        data = os.path.join(d, "data")
        args, stems = maker(data)
        out = os.path.join(d, "out")
        done = run(os.path.join(plots, script), args + ["--out", out], d)
        if done.returncode != 0:
            print(f"FAIL: {script} exited {done.returncode}\nstdout:\n{done.stdout}\nstderr:\n{done.stderr}")
            return 1
        for stem in stems:
            for ext in ("png", "svg"):
                path = os.path.join(out, f"{stem}.{ext}")
                if not os.path.isfile(path) or os.path.getsize(path) < 1000:
                    print(f"FAIL: {script} did not write {path}; it wrote {sorted(os.listdir(out))}")
                    return 1
            with open(os.path.join(out, f"{stem}.png"), "rb") as f:
                if f.read(8) != PNG_MAGIC:
                    print(f"FAIL: {stem}.png is not a PNG")
                    return 1
        if not check_missing_input(plots, script, args, d):
            return 1
        if name == "real_meshes" and not check_independent_disagreement(plots, script, args, d):
            return 1
        print(f"{script}: wrote {', '.join(s + '.png' for s in stems)}; one-line error on a missing input")
        return 0


if __name__ == "__main__":
    sys.exit(main())
