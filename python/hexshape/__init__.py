"""hexshape: shape optimization of hexahedral and quadrilateral meshes (Knupp 2003) from Python.

A thin layer over the C++ library (the same code as the `hexshape` command):

    import hexshape
    mesh = hexshape.read("in.exo")                 # any format the CLI reads
    print(hexshape.quality(mesh)["condition"])     # the keys of `hexshape quality --json`
    better, summary = hexshape.optimize(mesh, p=2.0, threads=2)
    hexshape.write(better, "out.vtu")

Errors are `hexshape.Error` (a ValueError) with the CLI's one-line message.
"""
import json as _json
import os as _os
import shutil as _shutil
import tempfile as _tempfile

import numpy as _np

from . import _hexshape
from ._hexshape import Error, Mesh

__all__ = ["Error", "Mesh", "read", "write", "from_meshio", "to_meshio", "quality", "optimize", "metrics",
           "optimizers", "formats", "register_metric", "run"]


def read(path, kind="auto", fixed_nodeset=None):
    """Reads a mesh file (by extension: .vtk .vtu .mesh .e .exo .g .msh .obj .off .ply .stl).

    kind: "auto" (hexahedra when the file has any, else quadrilaterals), "hex" or "quad".
    fixed_nodeset: also fix the nodes of this Exodus node set or gmsh physical group.
    Exodus and gmsh blocks and sets travel with the mesh and are written back by `write`.
    """
    return _hexshape.read(_os.fspath(path), kind, fixed_nodeset or "")


def write(mesh, path, binary=True, quality_fields=False):
    """Writes a mesh by extension, atomically; quality_fields adds the per-cell quality arrays."""
    _hexshape.write(mesh, _os.fspath(path), binary, quality_fields)


def from_meshio(m):
    """A hexshape Mesh from a meshio.Mesh: its hexahedra (else quads); point data or point set
    `fixed` marks fixed nodes."""
    hexes = [c.data for c in m.cells if c.type == "hexahedron"]
    quads = [c.data for c in m.cells if c.type == "quad"]
    if not hexes and not quads:
        raise Error("meshio mesh: no hexahedra or quads (cell types: %s)" % ", ".join(c.type for c in m.cells))
    cells = _np.concatenate(hexes if hexes else quads)
    points = _np.asarray(m.points, dtype=_np.float64)
    if points.shape[1] == 2:
        points = _np.hstack([points, _np.zeros((len(points), 1))])
    fixed = None
    if "fixed" in m.point_data:
        fixed = _np.asarray(m.point_data["fixed"]).reshape(len(points)) != 0
    elif "fixed" in getattr(m, "point_sets", {}):
        fixed = _np.zeros(len(points), dtype=bool)
        fixed[_np.asarray(m.point_sets["fixed"], dtype=_np.int64)] = True
    return Mesh(points, cells, fixed)


def to_meshio(mesh):
    """A meshio.Mesh with the mesh's points and cells (copies), and `fixed` as point data."""
    import meshio
    point_data = {} if mesh.fixed is None else {"fixed": mesh.fixed.astype(_np.uint8)}
    cell_type = "hexahedron" if mesh.kind == "hex" else "quad"
    return meshio.Mesh(mesh.points.copy(), [(cell_type, mesh.cells.astype(_np.int64))], point_data=point_data)


def quality(mesh):
    """The shape quality of the mesh: the same keys and numbers as `hexshape quality --json`."""
    return _json.loads(_hexshape.quality_json(mesh))


def deviation(reference, mesh):
    """How far the boundary of `mesh` lies from the boundary surface of `reference` (hex meshes):
    the keys and numbers of `hexshape quality MESH --reference REFERENCE --json`'s "deviation"
    (two-sided max = Hausdorff, mean, each direction; fractions of reference's diagonal)."""
    return _json.loads(_hexshape.deviation_json(reference, mesh))


_OPTIONS = {"preset", "paper", "floor", "measure", "cull", "converge", "gradient", "max_iterations", "untangle",
            "untangle_method", "untangle_settings", "progress", "feature_angle", "allow_worse", "sj_polish",
            "surface_tolerance", "max_boundary_displacement", "max_surface_deviation"}


def optimize(mesh, p=2.0, metric="condition", optimizer=None, boundary="fixed", time_limit=None, threads=None,
             settings=None, target="ideal", **options):
    """Improves the mesh's shape; returns (new mesh, summary) with the summary of
    `hexshape optimize --json` (without its input/output file names).

    The options and defaults are the CLI's: preset="fast" (or "paper"; paper=True is a synonym)
    sets optimizer, floor, cull, gradient, do-no-harm and the scaled-Jacobian polish from the one
    preset table (`hexshape optimize --help` lists it); optimizer, floor, cull, gradient,
    allow_worse=True and sj_polish=False override it. measure "worst", converge=False (stop once
    the worst element is below p), untangle "auto", threads all.
    boundary="fixed": boundary nodes and `fixed` nodes stay; "slide": boundary nodes move on the
    input's boundary surface (feature_angle=35 degrees decides the feature curves), as --boundary slide;
    surface_tolerance=0.01, max_boundary_displacement=0.025 and max_surface_deviation (default: the
    surface tolerance; fractions of the bounding-box diagonal) are --surface-tolerance,
    --max-boundary-displacement and --max-surface-deviation.
    target="ideal": every corner is measured against a cube corner; "initial": against its cell's own
    shape at the start (stretched boundary layers are kept, their distortion removed), as --target.
    Ctrl-C stops at the next iteration and returns the best mesh reached, status "interrupted".
    """
    unknown = sorted(set(options) - _OPTIONS)
    if unknown:
        raise TypeError("optimize: unknown option %s (known: %s)" % (", ".join(unknown), ", ".join(sorted(_OPTIONS))))
    a = _hexshape.OptimizeArgs()
    a.p = float(p)
    a.metric = metric
    a.optimizer = optimizer or ""
    a.time_limit = time_limit
    a.threads = threads
    a.settings = "" if settings is None else _json.dumps(settings)
    a.boundary = boundary
    a.target = target
    for key, value in options.items():
        if key == "untangle_settings":
            value = "" if value is None else _json.dumps(value)
        setattr(a, key, value)
    out, summary = _hexshape.optimize(mesh, a)
    return out, _json.loads(summary)


def metrics():
    """{name: one-line description} of every shape metric, registered Python ones included."""
    return dict(_hexshape.metric_entries())


def optimizers():
    """{name: one-line description} of every optimizer ("nlopt:" names a family)."""
    return dict(_hexshape.optimizer_entries())


def formats():
    """{name: (description, extensions)} of every mesh file format."""
    return {n: (d, tuple(x)) for n, d, x in _hexshape.format_entries()}


def _random_corners(k, n, rng):
    # Well-shaped and distorted corners alike, all with det T > 0.
    T = _np.eye(n) + 0.4 * rng.standard_normal((k, n, n))
    flip = _np.linalg.det(T) < 0
    T[flip, :, 0] *= -1
    return T


def _check_gradient(name, fn, n, rng):
    T = _random_corners(12, n, rng)
    mu, g = fn(T)
    mu = _np.asarray(mu, dtype=float)
    g = _np.asarray(g, dtype=float)
    if mu.shape != (len(T),) or g.shape != T.shape:
        raise Error("register_metric %r: fn(T) for T of shape %s must return mu %s and dmu_dT %s, got %s and %s"
                    % (name, T.shape, (len(T),), T.shape, mu.shape, g.shape))
    if not _np.all(_np.isfinite(mu)) or not _np.all(_np.isfinite(g)):
        raise Error("register_metric %r: mu or dmu_dT is not finite on corners with det T > 0" % name)
    h = 1e-6
    worst = 0.0
    for i in range(n):
        for j in range(n):
            E = _np.zeros((n, n))
            E[i, j] = h
            fd = (_np.asarray(fn(T + E)[0]) - _np.asarray(fn(T - E)[0])) / (2 * h)
            err = _np.abs(fd - g[:, i, j]) / _np.maximum(1.0, _np.abs(fd))
            worst = max(worst, float(err.max()))
    if worst > 1e-5:
        raise Error("register_metric %r: dmu_dT disagrees with central differences of mu on %dx%d corners "
                    "(largest relative error %.3g > 1e-5)" % (name, n, n, worst))
    return worst


def register_metric(name, fn, description=None):
    """Adds a shape metric written in numpy: fn(T) -> (mu, dmu_dT), T of shape (k, 3, 3) (a batch of
    hex corner matrices, columns = edge vectors) and optionally (k, 2, 2) for quads; mu (k,),
    dmu_dT like T. Its gradient is checked against central differences here; then every optimizer,
    optimize() and run() find it by name. The library calls fn with the eight corners of one hex, or the
    four of one quad, at a time (holding the GIL: threads take turns). Returns the largest relative gradient error seen.
    """
    rng = _np.random.default_rng(12345)
    worst = _check_gradient(name, fn, 3, rng)
    try:
        quads = True
        worst = max(worst, _check_gradient(name, fn, 2, rng))
    except Error:
        raise
    except Exception:
        quads = False  # fn does not take 2x2 corners: quad meshes are refused with this metric
    _hexshape.register_metric(name, fn, description or ("numpy metric " + name), quads)
    return worst


def run(spec, out=None, threads=0, quiet=True):
    """Runs an experiment (a dict, or the path of a JSON file; schema: experiments/README.md) as
    `hexshape run` does; returns results.json's content as Python objects. Without `out` the
    outputs go to a temporary folder that is removed afterwards. A dict's relative mesh paths are
    relative to the current folder."""
    spec_file, made = spec, None
    if isinstance(spec, dict):
        fd, made = _tempfile.mkstemp(prefix=".hexshape-spec-", suffix=".json", dir=_os.getcwd())
        with _os.fdopen(fd, "w") as f:
            _json.dump(spec, f)
        spec_file = made
    out_dir = out if out is not None else _tempfile.mkdtemp(prefix="hexshape-run-")
    try:
        status, results = _hexshape.run_file(_os.fspath(spec_file), _os.fspath(out_dir), int(threads), bool(quiet))
    finally:
        if made:
            _os.unlink(made)
        if out is None:
            _shutil.rmtree(out_dir, ignore_errors=True)
    return _json.loads(results)
