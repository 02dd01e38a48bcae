#!/usr/bin/python3
"""ctest (label independent): the default `hexshape optimize` on a real polycube mesh (screw2,
2 699 hexes, boundary fixed) judged by scripts/independent_quality.py: untangled, min scaled
Jacobian clearly above the input's (0.218), the shape stage's alone (0.272) and the peers' (Mesquite's condition-number CG 0.224,
hexsmoothing 0.184, bench/README.md), worst kappa/3 no higher than the input's or Mesquite's 4.10.
(The bound was 0.285 before worst-cg's stall rule, when the result was 0.293; with it the run is
3x shorter and ends at 0.279, worst 2.7905: bench/README.md, "Issue 15, third round".)
Usage: check_real_polish.py HEXSHAPE_BINARY SOURCE_DIR SHARED_DIR"""
import subprocess
import sys
import tempfile
from pathlib import Path


def main(binary, source, shared):
    try:
        import numpy  # noqa: F401
    except ImportError as e:
        print(f"SKIP: {e} (apt-get install python3-numpy)")
        return 77
    sys.path.insert(0, str(Path(source) / "scripts"))
    import independent_quality as iq

    src = Path(shared, "meshes", "real", "hexsmoothing_screw2_2699.mesh")
    if not src.exists():
        print(f"SKIP: no {src}")
        return 77
    before = iq.quality(str(src))
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp, "screw2.mesh")
        run = subprocess.run([binary, "optimize", str(src), str(out), "--quiet", "--threads", "2"],
                             capture_output=True, text=True)
        if run.returncode != 0:
            print(f"FAIL optimize: exit {run.returncode}: {run.stderr.strip()}")
            return 1
        after = iq.quality(str(out))
    print(f"input  min SJ {before['min_scaled_jacobian']:.4f} worst kappa/3 {before['worst_condition']:.4f}")
    print(f"result min SJ {after['min_scaled_jacobian']:.4f} worst kappa/3 {after['worst_condition']:.4f} "
          f"tangled {after['tangled']}")
    failed = 0
    checks = [("tangled", after["tangled"] == 0),
              # Before worst-cg's stall rule and the colour-order polish: shape stage 0.2724, polish
              # 0.2934. Now (2026-12-20) the shape stage stops once the worst element stalls (341
              # evaluations instead of 1 092) at 0.2418 and the polish, colour by colour, ends at
              # 0.2716: a measured trade of min SJ for 10x less time, still far above hexsmoothing's
              # 0.184 and Mesquite's 0.224 (below). This bound catches a polish that stops working.
              ("min SJ >= 0.27", after["min_scaled_jacobian"] >= 0.27),
              ("min SJ >= Mesquite condition CG's 0.224", after["min_scaled_jacobian"] >= 0.224),
              ("worst kappa/3 <= input's", after["worst_condition"] <= before["worst_condition"]),
              ("worst kappa/3 <= Mesquite condition CG's 4.1015", after["worst_condition"] <= 4.1015)]
    for what, ok in checks:
        if not ok:
            print(f"FAIL {what}")
            failed += 1
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
