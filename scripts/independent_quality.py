#!/usr/bin/python3
"""An independent quality check of a hex or quad mesh, written from the definitions in numpy and
read through meshio, sharing no code with hexshape: the figures the field judges a mesh by.

    /usr/bin/python3 scripts/independent_quality.py MESH [--json]

Hex corner k of VTK's node order has the edge matrix T_k = [x_a - x_k, x_b - x_k, x_c - x_k] with
(a, b, c) its three neighbours in right-handed order (the paper's Table I, Verdict's order).
  tangled            a cell with some corner det T_k <= 0
  worst kappa/3      max over corners of |T|_F |T^-1|_F / 3, over untangled cells
  mean kappa/3       mean over untangled cells of their worst corner
  min SJ (Verdict)   min over cells of the smallest determinant of unit column vectors over the 8
                     corners and the centre (principal axes X1, X2, X3), as Verdict's
                     hex_scaled_jacobian
  min SJ (corners)   the same over the 8 corners only
Quads: the corner's edges e1, e2 with the area signed along the quad's normal (the cross product of
its diagonals); kappa/2 = |T|_F^2 / (2 |det T|) in the plane.
"""
import json
import sys

import numpy as np

HEX_NEIGHBOURS = np.array([[1, 3, 4], [2, 0, 5], [3, 1, 6], [0, 2, 7], [7, 5, 0], [4, 6, 1], [5, 7, 2], [6, 4, 3]])
QUAD_NEIGHBOURS = np.array([[1, 3], [2, 0], [3, 1], [0, 2]])


def unit(v):
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(n > 0, v / np.where(n > 0, n, 1), 0.0)


def hex_quality(points, hexes):
    x = points[hexes]  # (m, 8, 3)
    # T[:, k, :, j] = edge j of corner k (columns of T_k).
    edges = x[:, HEX_NEIGHBOURS, :] - x[:, :, None, :]  # (m, 8, 3 edges, 3 coords)
    T = np.swapaxes(edges, -1, -2)  # (m, 8, 3 coords, 3 edges)
    det = np.linalg.det(T)
    tangled = (det <= 0).any(axis=1)
    frob = np.sqrt((T ** 2).sum(axis=(-1, -2)))
    cof = np.stack([np.cross(edges[..., 1, :], edges[..., 2, :]), np.cross(edges[..., 2, :], edges[..., 0, :]),
                    np.cross(edges[..., 0, :], edges[..., 1, :])], axis=-2)
    cof_frob = np.sqrt((cof ** 2).sum(axis=(-1, -2)))
    with np.errstate(invalid="ignore", divide="ignore"):
        kappa3 = frob * cof_frob / (3.0 * det)
    worst = kappa3.max(axis=1)
    corner_sj = np.linalg.det(np.swapaxes(unit(edges), -1, -2))
    p = x
    x1 = (p[:, 1] - p[:, 0]) + (p[:, 2] - p[:, 3]) + (p[:, 5] - p[:, 4]) + (p[:, 6] - p[:, 7])
    x2 = (p[:, 3] - p[:, 0]) + (p[:, 2] - p[:, 1]) + (p[:, 7] - p[:, 4]) + (p[:, 6] - p[:, 5])
    x3 = (p[:, 4] - p[:, 0]) + (p[:, 5] - p[:, 1]) + (p[:, 6] - p[:, 2]) + (p[:, 7] - p[:, 3])
    centre_sj = np.linalg.det(np.stack([unit(x1), unit(x2), unit(x3)], axis=-1))
    sj_corners = corner_sj.min(axis=1)
    sj_verdict = np.minimum(sj_corners, centre_sj)
    good = ~tangled
    return {
        "kind": "hex",
        "cells": int(len(hexes)),
        "tangled": int(tangled.sum()),
        "worst_condition": float(worst[good].max()) if good.any() else None,
        "mean_condition": float(worst[good].mean()) if good.any() else None,
        "min_scaled_jacobian": float(sj_verdict.min()),
        "min_corner_scaled_jacobian": float(sj_corners.min()),
    }


def quad_quality(points, quads):
    x = points[quads]  # (m, 4, 3)
    n = np.cross(x[:, 2] - x[:, 0], x[:, 3] - x[:, 1])
    n = unit(n)
    e = x[:, QUAD_NEIGHBOURS, :] - x[:, :, None, :]  # (m, 4, 2, 3)
    area = np.einsum("mkd,md->mk", np.cross(e[:, :, 0], e[:, :, 1]), n)
    lengths = np.linalg.norm(e[:, :, 0], axis=-1) * np.linalg.norm(e[:, :, 1], axis=-1)
    sq = (e ** 2).sum(axis=(-1, -2))
    tangled = (area <= 0).any(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        kappa2 = sq / (2.0 * area)
        sj = np.where(lengths > 0, area / lengths, 0.0)
    worst = kappa2.max(axis=1)
    good = ~tangled
    return {
        "kind": "quad",
        "cells": int(len(quads)),
        "tangled": int(tangled.sum()),
        "worst_condition": float(worst[good].max()) if good.any() else None,
        "mean_condition": float(worst[good].mean()) if good.any() else None,
        "min_scaled_jacobian": float(np.clip(sj, -1, 1).min()),
        "min_corner_scaled_jacobian": float(np.clip(sj, -1, 1).min()),
    }


def read_medit(path):
    """MEDIT ASCII: meshio keeps MeshVersionFormatted 1 coordinates as float32, as the format says;
    the files' text is read here in double precision, as hexshape reads it."""
    tokens = open(path).read().split()
    sections, i = {}, 0
    sizes = {"Vertices": 4, "Hexahedra": 9, "Quadrilaterals": 5}
    while i < len(tokens):
        name = tokens[i]
        if name in sizes:
            count = int(tokens[i + 1])
            width = sizes[name]
            block = np.array(tokens[i + 2:i + 2 + count * width], dtype=float).reshape(count, width)
            sections[name] = block
            i += 2 + count * width
        else:
            i += 1
    points = sections["Vertices"][:, :3]
    cells = {}
    if "Hexahedra" in sections:
        cells["hexahedron"] = sections["Hexahedra"][:, :8].astype(np.int64) - 1
    if "Quadrilaterals" in sections:
        cells["quad"] = sections["Quadrilaterals"][:, :4].astype(np.int64) - 1
    return points, cells


def quality(path):
    if str(path).endswith(".mesh"):
        points, cells = read_medit(path)
        if "hexahedron" in cells:
            return hex_quality(points, cells["hexahedron"])
        if "quad" in cells:
            return quad_quality(points, cells["quad"])
        raise ValueError(f"{path}: no hexahedra or quadrilaterals")
    import meshio

    mesh = meshio.read(path)
    float32 = mesh.points.dtype == np.float32
    points = np.asarray(mesh.points, dtype=float)
    if points.shape[1] == 2:
        points = np.hstack([points, np.zeros((len(points), 1))])
    hexes = [np.asarray(c.data) for c in mesh.cells if c.type == "hexahedron"]
    quads = [np.asarray(c.data) for c in mesh.cells if c.type == "quad"]
    if hexes:
        q = hex_quality(points, np.vstack(hexes))
    elif quads:
        q = quad_quality(points, np.vstack(quads))
    else:
        raise ValueError(f"{path}: no hexahedra or quadrilaterals")
    q["float32_points"] = bool(float32)
    return q


def main(argv):
    if len(argv) < 2 or argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        return 0 if len(argv) >= 2 else 2
    try:
        q = quality(argv[1])
    except Exception as e:  # one line, never a traceback
        print(f"independent_quality: {argv[1]}: {e}", file=sys.stderr)
        return 1
    if "--json" in argv:
        print(json.dumps(q))
    else:
        for k, v in q.items():
            print(f"{k:28s} {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
