#!/usr/bin/python3
"""ctest (label independent): hexshape's boundary deviation (two-sided vertex-to-surface Hausdorff
distance and mean, as fractions of the reference's diagonal) against scripts/independent_deviation.py
(numpy, its own boundary extraction and point-triangle distance):
- the independent point-triangle distance against dense sampling of random triangles, degenerate
  ones included (sampling can only overestimate, by at most the sampling's spacing);
- `hexshape quality dragon_out --reference dragon_in --json` (the published Livesu et al. 2015
  output against its input: stated 2.8 % of the diagonal) within the independent bounds;
- `hexshape optimize screw2 --boundary slide --json`: the reported deviation within the bounds of
  the independent figures of the written mesh against the input.
The independent figures bound every choice of quad diagonal (lo: each quad as the nearer of its two
triangulations, hi: the farther); hexshape's one choice must fall between them.
Usage: check_deviation.py HEXSHAPE_BINARY SOURCE_DIR SHARED_DIR"""
import json
import subprocess
import sys
import tempfile
from pathlib import Path


def within(name, value, bounds, failures):
    lo, hi = bounds
    ok = lo - 1e-9 <= value <= hi + 1e-9
    print(f"{name}: hexshape {value:.6g}, independent [{lo:.6g}, {hi:.6g}] {'ok' if ok else 'OUTSIDE'}")
    if not ok:
        failures.append(name)


def check_triangle_distance(np, idev, failures):
    rng = np.random.default_rng(7)
    count = 400
    a, b, c = (rng.normal(size=(count, 3)) for _ in range(3))
    c[:40] = a[:40] + 0.5 * (b[:40] - a[:40])   # collinear: zero area
    c[40:60] = a[40:60]                           # two vertices the same
    b[60:70] = a[60:70]
    c[60:70] = a[60:70]                           # a point
    p = rng.normal(scale=2.0, size=(count, 3))
    exact = idev.point_triangle_distance(p, a, b, c)
    n = 120
    u, v = np.meshgrid(np.linspace(0, 1, n + 1), np.linspace(0, 1, n + 1))
    keep = u + v <= 1 + 1e-12
    u, v = u[keep], v[keep]
    worst_below, worst_above = 0.0, 0.0
    for i in range(count):
        samples = a[i] + np.outer(u, b[i] - a[i]) + np.outer(v, c[i] - a[i])
        sampled = np.linalg.norm(samples - p[i], axis=1).min()
        spacing = max(np.linalg.norm(b[i] - a[i]), np.linalg.norm(c[i] - a[i]), np.linalg.norm(c[i] - b[i])) / n
        worst_below = max(worst_below, exact[i] - sampled)
        worst_above = max(worst_above, sampled - exact[i] - spacing)
    ok = worst_below <= 1e-12 and worst_above <= 0
    print(f"point-triangle distance vs sampling of {count} triangles: exact - sampled <= {worst_below:.2e}, "
          f"sampled - exact - spacing <= {worst_above:.2e} {'ok' if ok else 'WRONG'}")
    if not ok:
        failures.append("point_triangle_distance")


def main(binary, source, shared):
    try:
        import numpy as np
    except ImportError as e:
        print(f"SKIP: {e} (apt-get install python3-numpy)")
        return 77
    sys.path.insert(0, str(Path(source) / "scripts"))
    import independent_deviation as idev

    real = Path(shared, "meshes", "real")
    dragon_in, dragon_out = real / "livesu2015_dragon_in.mesh", real / "livesu2015_dragon_out.mesh"
    screw2 = real / "hexsmoothing_screw2_2699.mesh"
    for f in (dragon_in, dragon_out, screw2):
        if not f.exists():
            print(f"FAIL: no {f} (the shared meshes folder, HEXSHAPE_SHARED_DIR, is missing or incomplete)")
            return 1
    failures = []
    check_triangle_distance(np, idev, failures)

    run = subprocess.run([binary, "quality", str(dragon_out), "--reference", str(dragon_in), "--json"],
                         capture_output=True, text=True)
    if run.returncode != 0:
        print(f"FAIL quality --reference: exit {run.returncode}: {run.stderr.strip()}")
        return 1
    ours = json.loads(run.stdout)["deviation"]
    theirs = idev.deviation(str(dragon_in), str(dragon_out))
    for key in ("max", "mean", "max_forward", "max_backward"):
        within(f"dragon published {key}", ours[key], theirs[key], failures)
    if not ours["max"] <= 0.0280:
        print(f"dragon published Hausdorff {ours['max']:.5f} is not the stated 2.8 %")
        failures.append("dragon stated")

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp, "screw2.mesh")
        run = subprocess.run([binary, "optimize", str(screw2), str(out), "--boundary", "slide", "--json", "--quiet",
                              "--threads", "2"], capture_output=True, text=True)
        if run.returncode != 0:
            print(f"FAIL optimize --boundary slide: exit {run.returncode}: {run.stderr.strip()}")
            return 1
        ours = json.loads(run.stdout)["boundary"]["deviation"]
        theirs = idev.deviation(str(screw2), str(out))
    for key in ("max", "mean", "max_forward", "max_backward"):
        within(f"screw2 slide {key}", ours[key], theirs[key], failures)
    if failures:
        print("FAIL: " + ", ".join(failures))
        return 1
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
