#!/usr/bin/python3
"""ctest (label independent): hexshape's quality figures against scripts/independent_quality.py
(numpy, no shared code) on every shared mesh and on an optimized mesh hexshape wrote.
Usage: check_quality.py HEXSHAPE_BINARY SOURCE_DIR SHARED_DIR"""
import json
import subprocess
import sys
import tempfile
from pathlib import Path


def main(binary, source, shared):
    try:
        import numpy  # noqa: F401
        import meshio  # noqa: F401
    except ImportError as e:
        print(f"SKIP: {e} (apt-get install python3-numpy python3-meshio)")
        return 77
    sys.path.insert(0, str(Path(source) / "scripts"))
    import independent_quality as iq

    meshes = sorted(Path(shared, "meshes").rglob("*.vtk")) + sorted(Path(shared, "meshes", "real").glob("*.mesh"))
    if not meshes:
        print(f"no meshes under {shared}/meshes")
        return 1
    failed = 0

    def compare(path, ours):
        nonlocal failed
        theirs = iq.quality(str(path))
        # Files that declare float points are read by meshio as float32 (as declared) and by
        # hexshape from their digits in double precision: the figures then agree to ~1e-5 (a
        # near-degenerate corner amplifies the rounding), otherwise to rounding error.
        rel = 1e-4 if theirs.get("float32_points") else 1e-9
        checks = [("tangled", ours["tangled"], theirs["tangled"], 0.0),
                  ("min scaled Jacobian", ours["scaled_jacobian"]["min"], theirs["min_corner_scaled_jacobian"], rel)]
        if theirs["worst_condition"] is not None:
            checks += [("worst kappa/n", ours["condition"]["max"], theirs["worst_condition"], rel),
                       ("mean kappa/n", ours["condition"]["mean"], theirs["mean_condition"], rel)]
        for what, a, b, rel in checks:
            if abs(a - b) > rel * max(1.0, abs(b)):
                print(f"FAIL {path.name}: {what} hexshape {a!r} independent {b!r}")
                failed += 1
        return theirs

    for path in meshes:
        out = subprocess.run([binary, "quality", str(path), "--json"], capture_output=True, text=True)
        if out.returncode != 0:
            print(f"FAIL {path.name}: hexshape quality exit {out.returncode}: {out.stderr.strip()}")
            failed += 1
            continue
        compare(path, json.loads(out.stdout))

    with tempfile.TemporaryDirectory() as tmp:
        result = Path(tmp, "optimized.vtk")
        src = Path(shared, "meshes", "gmsh", "cube_subdiv.vtk")
        out = subprocess.run([binary, "optimize", str(src), str(result), "--p", "2.4", "--json", "--quiet"],
                             capture_output=True, text=True)
        if out.returncode != 0:
            print(f"FAIL optimize: exit {out.returncode}: {out.stderr.strip()}")
            failed += 1
        else:
            after = json.loads(out.stdout)["after"]
            compare(result, after)
    print(f"{len(meshes) + 1 - failed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
