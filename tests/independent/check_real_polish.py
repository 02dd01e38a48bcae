#!/usr/bin/python3
"""ctest (label independent): the default `hexshape optimize` on a real polycube mesh (screw2,
2 699 hexes, boundary fixed) judged by scripts/independent_quality.py: untangled, min scaled
Jacobian clearly above the input's (0.218), the shape stage's alone (0.272) and the peers' (Mesquite's condition-number CG 0.224,
hexsmoothing 0.184, bench/README.md), worst kappa/3 no higher than the input's or Mesquite's 4.10.
(The bound was 0.285 when the result was 0.293, then 0.27 with worst-cg's stall rule and the
colour-order polish (0.2716); since the nodes at the min SJ may trade kappa up to the mesh's
worst, the result is 0.3376, worst 2.7905: bench/README.md, "The polish's kappa rule near the
min SJ".)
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
              # The shape stage (stopped once the worst element stalls, 341 evaluations) ends at
              # 0.2418; the polish raises it to 0.3376. Held to each node's own kappa (the rule
              # before trade_band) it stopped at 0.2716, at a boundary corner whose three other
              # nodes are fixed. This bound (0.3376 less a margin for rounding across compilers)
              # catches a polish that loses the trade.
              ("min SJ >= 0.33", after["min_scaled_jacobian"] >= 0.33),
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
