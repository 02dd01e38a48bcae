#!/usr/bin/python3
"""A 3x3 gallery of hexahedra of prescribed shape quality (paper Fig. 1 / Table II).

Reads the JSON written by `hexshape gallery` and writes OUT/<stem>.png and OUT/<stem>.svg (stem:
the input file's stem): one shaded 3D view per hex, labelled with its shape f, worst corner
kappa/3 and minimum scaled Jacobian, all drawn at the same scale and from the same viewpoint.

usage: /usr/bin/python3 plots/hex_gallery.py hex-gallery.json --out DIR
"""
import argparse
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

# Faces of a VTK-ordered hex with outward normals (mesh/element_geometry.hpp, kHexFaces).
FACES = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]
LIGHT = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])


def shade(nodes, face):
    p = nodes[list(face)]
    n = np.cross(p[2] - p[0], p[3] - p[1])
    n /= np.linalg.norm(n) or 1.0
    brightness = 0.25 + 0.75 * max(0.0, float(n @ LIGHT))
    return (0.25 * brightness + 0.05, 0.55 * brightness + 0.08, 0.9 * brightness + 0.1, 1.0)


def draw(ax, hex_, lo, hi):
    nodes = np.array(hex_["nodes"])
    polys = [nodes[list(f)] for f in FACES]
    ax.add_collection3d(Poly3DCollection(polys, facecolors=[shade(nodes, f) for f in FACES], edgecolors="k",
                                         linewidths=0.8))
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(hi - lo)
    ax.view_init(elev=22, azim=-58)
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_zticks([])
    ax.set_xlabel("x", labelpad=-12)
    ax.set_ylabel("y", labelpad=-12)
    ax.set_zlabel("z", labelpad=-12)
    ax.set_title(f"f = {hex_['shape']:.2f}\nmax $\\kappa$/3 = {hex_['worst_condition']:.3f},  "
                 f"SJ = {hex_['scaled_jacobian']:.3f}", fontsize=10.5, pad=-4)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("gallery", help="JSON from `hexshape gallery`")
    parser.add_argument("--out", required=True, help="output folder")
    args = parser.parse_args()
    with open(args.gallery) as f:
        g = json.load(f)
    if g.get("type") != "hex-gallery":
        raise SystemExit(f"{args.gallery}: not a hex-gallery result")
    hexes = g["hexes"]
    allnodes = np.array([n for h in hexes for n in h["nodes"]])
    pad = 0.05 * (allnodes.max(0) - allnodes.min(0)).max()
    lo, hi = allnodes.min(0) - pad, allnodes.max(0) + pad
    rows = int(np.ceil(len(hexes) / 3))
    fig = plt.figure(figsize=(11, 3.7 * rows + 0.8))
    for i, h in enumerate(hexes):
        draw(fig.add_subplot(rows, 3, i + 1, projection="3d"), h, lo, hi)
    fig.suptitle(f"Hexes of prescribed shape f = 8 / $\\sum_k (\\kappa_k/3)^2$ (paper Fig. 1 / Table II shapes)\n"
                 f"family '{g['family']}': a unit cube distorted by one parameter, solved for each f; "
                 f"SJ = min scaled Jacobian", fontsize=12)
    fig.subplots_adjust(left=0.01, right=0.99, bottom=0.01, top=0.87, wspace=0.02, hspace=0.15)
    os.makedirs(args.out, exist_ok=True)
    stem = os.path.splitext(os.path.basename(args.gallery))[0]
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(args.out, f"{stem}.{ext}"), dpi=120)
    print(f"wrote {os.path.join(args.out, stem)}.png/.svg")


if __name__ == "__main__":
    main()
