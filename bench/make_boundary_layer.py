#!/usr/bin/python3
"""Writes a stretched boundary-layer hex mesh as legacy VTK (ASCII), for --target measurements.

A quarter annulus r in [1, 2], theta in [0, pi/2], extruded z in [0, 0.5]: NR radial layers growing
geometrically from a first layer of thickness FIRST at the wall r = 1 (cells up to ~60:1), NT cells
around, NZ through. With --perturb A every interior node moves by a seeded uniform offset in
[-A h, A h] per coordinate, h the shortest edge at the node (the radial spacing there, so thin
layers get small offsets): a graded mesh whose distortion is to be removed. Usage: make_boundary_layer.py OUT.vtk [--perturb A] [--seed S]
"""
import argparse
import math
import random

NR, NT, NZ, FIRST, GROWTH = 14, 24, 4, 0.002, 1.45


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--perturb", type=float, default=0.0)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    rng = random.Random(a.seed)
    # radial stations: geometric growth, then scaled to end at r = 2
    t = [0.0]
    for i in range(NR):
        t.append(t[-1] + FIRST * GROWTH ** i)
    r = [1.0 + ti / t[-1] for ti in t]
    dtheta, dz = (math.pi / 2) / NT, 0.5 / NZ
    points = []
    for k in range(NZ + 1):
        for j in range(NT + 1):
            for i in range(NR + 1):
                rr, th, z = r[i], j * dtheta, k * dz
                interior = 0 < i < NR and 0 < j < NT and 0 < k < NZ
                x, y = rr * math.cos(th), rr * math.sin(th)
                if interior and a.perturb > 0:
                    h = min(r[i] - r[i - 1], r[i + 1] - r[i], rr * dtheta, dz)
                    x += a.perturb * h * rng.uniform(-1, 1)
                    y += a.perturb * h * rng.uniform(-1, 1)
                    z += a.perturb * h * rng.uniform(-1, 1)
                points.append((x, y, z))

    def node(i, j, k):
        return i + (NR + 1) * (j + (NT + 1) * k)

    cells = []
    for k in range(NZ):
        for j in range(NT):
            for i in range(NR):
                b = [node(i, j, k), node(i + 1, j, k), node(i + 1, j + 1, k), node(i, j + 1, k)]
                cells.append(b + [n + (NR + 1) * (NT + 1) for n in b])
    with open(a.out, "w") as f:
        f.write("# vtk DataFile Version 3.0\nboundary layer\nASCII\nDATASET UNSTRUCTURED_GRID\n")
        f.write("POINTS %d double\n" % len(points))
        for p in points:
            f.write("%.17g %.17g %.17g\n" % p)
        f.write("CELLS %d %d\n" % (len(cells), 9 * len(cells)))
        for c in cells:
            f.write("8 " + " ".join(map(str, c)) + "\n")
        f.write("CELL_TYPES %d\n" % len(cells))
        f.write("12\n" * len(cells))


if __name__ == "__main__":
    main()
