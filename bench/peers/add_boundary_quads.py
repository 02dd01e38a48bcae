#!/usr/bin/python3
"""MEDIT files for hexsmoothing, and back.

hexsmoothing keeps fixed exactly the vertices of the surface elements (edges, triangles,
quadrilaterals) listed in its input; a file of hexes alone lets every boundary vertex move.
To compare it with hexshape's boundary-fixed runs, its input gets its boundary (the faces used
by one hex) as quadrilaterals:
    add_boundary_quads.py IN.mesh OUT.mesh
Its output writes an End after each section; --hexes-only keeps the vertices and hexahedra
under one End, which any MEDIT reader takes:
    add_boundary_quads.py --hexes-only IN.mesh OUT.mesh
"""
import collections
import sys

# The six faces of a hex in VTK (= MEDIT) corner order.
FACES = ((0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7))


def main(source, target):
    tokens = open(source).read().split()
    at = tokens.index("Hexahedra")
    count = int(tokens[at + 1])
    hexes = [tokens[at + 2 + 9 * k: at + 10 + 9 * k] for k in range(count)]
    used = collections.Counter()
    for h in hexes:
        for f in FACES:
            used[tuple(sorted(h[i] for i in f))] += 1
    boundary = [[h[i] for i in f] for h in hexes for f in FACES if used[tuple(sorted(h[i] for i in f))] == 1]
    text = open(source).read()
    end = text.rstrip().rfind("End")
    if end < 0:
        sys.exit(f"{source}: no End keyword")
    quads = "".join(" ".join(q) + " 0\n" for q in boundary)
    open(target, "w").write(text[:end] + f"Quadrilaterals\n{len(boundary)}\n{quads}End\n")


def hexes_only(source, target):
    tokens = open(source).read().split()
    v = tokens.index("Vertices")
    n = int(tokens[v + 1])
    h = tokens.index("Hexahedra")
    m = int(tokens[h + 1])
    lines = ["MeshVersionFormatted 2", "Dimension 3", "Vertices", str(n)]
    lines += [" ".join(tokens[v + 2 + 4 * k: v + 6 + 4 * k]) for k in range(n)]
    lines += ["Hexahedra", str(m)]
    lines += [" ".join(tokens[h + 2 + 9 * k: h + 11 + 9 * k]) for k in range(m)]
    open(target, "w").write("\n".join(lines) + "\nEnd\n")


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "--hexes-only":
        hexes_only(sys.argv[2], sys.argv[3])
    elif len(sys.argv) == 3:
        main(sys.argv[1], sys.argv[2])
    else:
        sys.exit(__doc__)
