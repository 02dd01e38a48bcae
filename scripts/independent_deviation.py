#!/usr/bin/python3
"""The boundary deviation of one hex mesh from another (vertex-based two-sided Hausdorff distance),
computed without hexshape's code: numpy only, its own boundary extraction and its own
point-triangle distance, brute force with an exact pruning bound.

Definition (hexshape's, DESIGN.md): forward = every boundary node of OTHER to the boundary surface
of REFERENCE, backward = every boundary node of REFERENCE to the surface of OTHER; max = the larger
of the two maxima, mean = the mean of all those distances; as fractions of the bounding-box
diagonal of REFERENCE's nodes. A boundary quad is a bilinear patch that hexshape splits into two
triangles along one diagonal; which diagonal depends on where the quad's node cycle starts, so this
script computes each figure with the quad as the nearer and as the farther of its two
triangulations, which bounds the figure of any choice of diagonals: lo <= hexshape's <= hi.

Usage: independent_deviation.py REFERENCE OTHER  (MEDIT .mesh, or any hex mesh meshio reads; prints JSON)"""
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from independent_quality import read_medit  # noqa: E402

# Faces of a hex in VTK/MEDIT node order, each a cycle.
HEX_FACES = ((0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7))


def boundary_quads(hexes):
    """Faces that belong to exactly one hex, as node cycles."""
    faces = np.concatenate([hexes[:, list(f)] for f in HEX_FACES])
    keys = np.sort(faces, axis=1)
    _, inverse, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    return faces[counts[inverse.ravel()] == 1]


def point_triangle_distance(p, a, b, c):
    """Distance from points p to triangles (a, b, c), row by row (Voronoi regions of the
    triangle's vertices, edges and face, in that order of precedence)."""
    ab, ac, ap = b - a, c - a, p - a
    d1, d2 = np.einsum("ij,ij->i", ab, ap), np.einsum("ij,ij->i", ac, ap)
    bp = p - b
    d3, d4 = np.einsum("ij,ij->i", ab, bp), np.einsum("ij,ij->i", ac, bp)
    cp = p - c
    d5, d6 = np.einsum("ij,ij->i", ab, cp), np.einsum("ij,ij->i", ac, cp)
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2
    with np.errstate(divide="ignore", invalid="ignore"):
        t_ab = d1 / (d1 - d3)
        t_ac = d2 / (d2 - d6)
        t_bc = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        s = va + vb + vc
        v, w = vb / s, vc / s
    face = a + ab * v[:, None] + ac * w[:, None]
    q = np.where(((va <= 0) & (d4 - d3 >= 0) & (d5 - d6 >= 0))[:, None], b + (c - b) * t_bc[:, None], face)
    q = np.where(((vb <= 0) & (d2 >= 0) & (d6 <= 0))[:, None], a + ac * t_ac[:, None], q)
    q = np.where(((d6 >= 0) & (d5 <= d6))[:, None], c, q)
    q = np.where(((vc <= 0) & (d1 >= 0) & (d3 <= 0))[:, None], a + ab * t_ab[:, None], q)
    q = np.where(((d3 >= 0) & (d4 <= d3))[:, None], b, q)
    q = np.where(((d1 <= 0) & (d2 <= 0))[:, None], a, q)
    d = np.linalg.norm(p - q, axis=1)
    # A triangle of zero area leaves NaN in the face or edge formulas; it is the union of its
    # edges, so its distance is theirs.
    bad = ~np.isfinite(d)
    if bad.any():
        pb, ab_, bb, cb = p[bad], a[bad], b[bad], c[bad]
        d[bad] = np.minimum(np.minimum(segment_distance(pb, ab_, bb), segment_distance(pb, bb, cb)),
                            segment_distance(pb, cb, ab_))
    return d


def segment_distance(p, a, b):
    ab = b - a
    length2 = np.einsum("ij,ij->i", ab, ab)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(length2 > 0, np.einsum("ij,ij->i", p - a, ab) / length2, 0.0)
    t = np.clip(t, 0.0, 1.0)
    return np.linalg.norm(p - (a + ab * t[:, None]), axis=1)


def distances_to_quads(points, xyz, quads, chunk=256):
    """Per point: (nearest, farthest) distance to the surface of the quads, each quad taken as the
    nearer or the farther of its two triangulations."""
    corners = xyz[quads]                                       # Q x 4 x 3
    splits = (((0, 1, 2), (0, 2, 3)), ((0, 1, 3), (1, 2, 3)))  # diagonal 0-2, diagonal 1-3
    centre = corners.mean(axis=1)
    radius = np.linalg.norm(corners - centre[:, None, :], axis=2).max(axis=1)
    near = np.empty(len(points))
    far = np.empty(len(points))
    for start in range(0, len(points), chunk):
        p = points[start:start + chunk]
        to_centre = np.linalg.norm(p[:, None, :] - centre[None, :, :], axis=2)   # P x Q
        # An upper bound per point: the farther triangulation of its 4 nearest quads by centre.
        k = min(4, len(quads))
        nearest = np.argpartition(to_centre, k - 1, axis=1)[:, :k]
        rows = np.repeat(np.arange(len(p)), k)
        d_near, d_far = quad_distances(p[rows], corners[nearest.ravel()], splits)
        bound = d_far.reshape(len(p), k).min(axis=1)
        # Every quad that could be nearer than the bound (a point of a quad lies within `radius`
        # of its centre), then the exact figures over those.
        rows, cols = np.nonzero(to_centre - radius[None, :] <= bound[:, None])
        d_near, d_far = quad_distances(p[rows], corners[cols], splits)
        n = np.full(len(p), np.inf)
        f = np.full(len(p), np.inf)
        np.minimum.at(n, rows, d_near)
        np.minimum.at(f, rows, d_far)
        near[start:start + chunk], far[start:start + chunk] = n, f
    return near, far


def quad_distances(p, corners, splits):
    per_split = []
    for split in splits:
        per_split.append(np.minimum(*(point_triangle_distance(p, corners[:, t[0]], corners[:, t[1]], corners[:, t[2]])
                                      for t in split)))
    return np.minimum(*per_split), np.maximum(*per_split)


def read_hexes(path):
    """Points (double) and hexahedra of a MEDIT file (read here) or of any file meshio reads."""
    if str(path).endswith(".mesh"):
        points, cells = read_medit(path)
        if "hexahedron" not in cells:
            raise ValueError(f"{path}: no hexahedra")
        return points, cells["hexahedron"]
    import meshio

    mesh = meshio.read(path)
    hexes = [np.asarray(c.data, dtype=np.int64) for c in mesh.cells if c.type == "hexahedron"]
    if not hexes:
        raise ValueError(f"{path}: no hexahedra")
    return np.asarray(mesh.points, dtype=float), np.vstack(hexes)


def boundary(path):
    points, hexes = read_hexes(path)
    quads = boundary_quads(hexes)
    if len(quads) == 0:
        raise ValueError(f"{path}: no boundary faces")
    return points, quads, np.unique(quads)


def deviation(reference_path, other_path):
    ref_xyz, ref_quads, ref_nodes = boundary(reference_path)
    oth_xyz, oth_quads, oth_nodes = boundary(other_path)
    diagonal = np.linalg.norm(ref_xyz.max(axis=0) - ref_xyz.min(axis=0))
    fwd_lo, fwd_hi = distances_to_quads(oth_xyz[oth_nodes], ref_xyz, ref_quads)
    bwd_lo, bwd_hi = distances_to_quads(ref_xyz[ref_nodes], oth_xyz, oth_quads)
    n = len(fwd_lo) + len(bwd_lo)
    return {
        "diagonal": float(diagonal),
        "max_forward": [float(fwd_lo.max() / diagonal), float(fwd_hi.max() / diagonal)],
        "max_backward": [float(bwd_lo.max() / diagonal), float(bwd_hi.max() / diagonal)],
        "max": [float(max(fwd_lo.max(), bwd_lo.max()) / diagonal), float(max(fwd_hi.max(), bwd_hi.max()) / diagonal)],
        "mean": [float((fwd_lo.sum() + bwd_lo.sum()) / n / diagonal), float((fwd_hi.sum() + bwd_hi.sum()) / n / diagonal)],
        "boundary_quads": [int(len(ref_quads)), int(len(oth_quads))],
    }


def main(argv):
    if len(argv) != 3:
        print(__doc__.strip().splitlines()[-1], file=sys.stderr)
        return 2
    print(json.dumps(deviation(argv[1], argv[2]), indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
