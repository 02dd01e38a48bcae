#!/usr/bin/python3
"""Distributed `hexshape optimize` under mpirun (ctest label mpi).

usage: distributed_optimize.py HEXSHAPE MPIEXEC CHECK [NP]
  match NP   the run over NP ranks ends where the single process does: worst kappa/n and F within
             1e-9 relative, nothing tangled, "ranks" = NP, "elements_per_rank" sums to the cells
             with every rank holding some, and the halo/reduction counters are present; for
             paper-cg (the paper's preset: culling, floor), lbfgs, worst-cg without presmoothing
             and the default (the fast preset: worst-cg with its presmoothing, then the
             scaled-Jacobian polish, both colour passes; their result within 1e-9); and the
             colour passes alone (--max-iterations 0) write the single process's file, bit for bit
  nlopt      nlopt:LD_LBFGS under np 2: exit 2, one line on stderr, no output file; `run` and
             smart-laplace (one node at a time) the same
  pieces NP  IN a .pvtu of `hexshape partition --parts NP`, OUT a .pvtu: each rank reads and writes
             its own piece ("mpi": {"io": "per-rank pieces"}); the result is the one of the run that
             reads the .vtu on rank 0 (within 1e-12) and of the single process (1e-9), OUT's pieces
             join into that mesh and are pieces a next run reads per rank again; a .pvtu of another
             number of parts goes through rank 0
  untangle NP the tangled Mesquite meshes (hex_5_tangled, pave2) untangled over NP ranks, reading the
             whole file on rank 0 and per-rank pieces: untangled, nothing tangled, the two paths
             alike to 1e-12, and the single process's figures: hex_5_tangled (14 untangling
             iterations) within 1e-9 with the same iterations; pave2 (65 L-BFGS iterations with
             the strong Wolfe search, smoothing included) drifts by rounding to ~1e-5, compared
             to 1e-3; out of time while untangling: exit 4, one line on stderr, no output;
             the tangled quad meshes (Mesquite's tangled_quad and inverted-hole-1, planar, and a
             curved one made here) the same way: the single process's iterations and figures
             (1e-9) and file; the untangling optimizers (untangle, untangle-knupp,
             untangle-regularized) alone on pave2 and tangled_quad: the single process's file and
             figures (1e-9), reading on rank 0 and per-rank pieces
  run NP     `hexshape run` of an optimize experiment (paper-cg on a perturbed box, the biased Mesquite
             block and a quad grid) under np NP: every run distributed ("ranks" = NP and
             elements_per_rank in results.json), results within 1e-9 of the single process's
             `run` (the biased block, 300 iterations short of p: 1e-7), rank 0 alone writes (the same files); a spec with a run that cannot be
             distributed (smart-laplace) and an experiment of another type: exit 2,
             one line, nothing written
  slide NP   --boundary slide over NP ranks (rank 0 reads) on the perturbed grid and on the real
             polycube mesh screw2 (features, corners): the surface's figures (patches, curves,
             corners, sliding and released nodes) are the single process's exactly, nothing
             tangled; the grid's shape stage, three L-BFGS iterations on screw2 and the default
             runs (worst-cg, then the polish) on both: the same iterations, worst kappa/n, min
             SJ, F and boundary deviation (max and mean, on the gathered mesh) within 1e-9 of the
             single process's, and the same file (the sums are exact, so the iterates are the
             single process's bits); the colour passes alone the single process's file bit for
             bit; a .pvtu of per-rank pieces goes through rank 0; slide on a quad mesh: one line
  run-slide NP  `hexshape run` of an optimize experiment with --boundary slide (the fast preset: worst-cg,
             then the polish lifting and pulling boundary nodes) on the perturbed grid and screw2
             (curved patches, features, corners) under np NP: every run distributed, the single
             process's `run`: the same status, iterations, polish and boundary counts, every figure
             of results.json within 1e-9 (F, F without the floor, worst kappa/n, min SJ, the
             deviation, the largest displacement), the same files, the same traces but for their
             seconds, and the same written meshes, byte for byte
  slide-untangle NP  dragon_in (84 tangled hexes, two with every node on the boundary) untangled
             with --boundary slide over NP ranks, then the default run: untangled by the same
             tries as the single process (stages), the same 377 nodes released, nothing tangled,
             and the single process's run: the same untangling and shape iterations, polish
             moves and lifted nodes, worst kappa/n, F and min SJ within 1e-9, the same file
  kill       rank 1 dies (SIGKILL) in the middle of the run under np 2: mpirun ends within the
             time bound with a non-zero exit, rank 0 says so in one line, and OUT does not exist
             (nor, reading and writing per-rank pieces, any of OUT's pieces)
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

HEXSHAPE, MPIEXEC, CHECK = sys.argv[1], sys.argv[2], sys.argv[3]
REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
NP = int(sys.argv[4]) if len(sys.argv) > 4 else 2
MPI = [MPIEXEC, "--allow-run-as-root", "--oversubscribe"]
ENV = dict(os.environ, OMPI_MCA_btl_vader_single_copy_mechanism="none")
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAILED:", what, file=sys.stderr)


def run(args, ranks=None, timeout=300, env=ENV, quiet_mpirun=False):
    launcher = [*MPI, *(["--quiet"] if quiet_mpirun else []), "-np", str(ranks)] if ranks else []
    command = [*launcher, HEXSHAPE, *args]
    return subprocess.run(command, capture_output=True, text=True, timeout=timeout, env=env)


def partition(path, parts):
    """`hexshape partition PATH PARTS` into NP pieces; the .pvtu index ("" when it failed)."""
    r = run(["partition", path, parts, "--parts", str(NP), "--quiet"])
    check(r.returncode == 0, f"partition {os.path.basename(path)}: {r.stderr}")
    return next((os.path.join(parts, f) for f in os.listdir(parts) if f.endswith(".pvtu")), "") if r.returncode == 0 else ""


def relative(a, b):
    return abs(a - b) / max(abs(a), abs(b), 1e-300)


CONFIGURATIONS = {
    "paper-cg": ["--preset", "paper"],
    "lbfgs": ["--optimizer", "lbfgs", "--no-cull", "--floor", "0", "--p", "1.3", "--no-sj-polish"],
    "worst-cg": ["--optimizer", "worst-cg", "--settings", '{"presmooth_sweeps": 0}', "--p", "1.3", "--no-sj-polish"],
    # The fast preset stopped at p (within its budget past p this 504-cell grid converges to the
    # ideal one, where the polish has nothing to do); "converged" is the preset as it is.
    "default": ["--target-budget", "0"],
    "converged": [],
}

with tempfile.TemporaryDirectory() as tmp:
    grid = os.path.join(tmp, "grid.vtu")
    cells = 9 * 8 * 7
    generated = run(["generate", grid, "--cells", "9,8,7", "--perturb", "0.35", "--seed", "3", "--quiet"])
    check(generated.returncode == 0, "generate: " + generated.stderr)

    if CHECK == "match":
        for name, options in CONFIGURATIONS.items():
            common = ["--json", "--threads", "1", *options]
            serial = run(["optimize", grid, os.path.join(tmp, "serial.vtu"), *common])
            check(serial.returncode == 0, f"{name}: single process: {serial.stderr}")
            distributed = run(["optimize", grid, os.path.join(tmp, f"np{NP}.vtu"), *common], ranks=NP)
            check(distributed.returncode == 0, f"{name}: np {NP}: exit {distributed.returncode}: {distributed.stderr}")
            if failures:
                break
            s, d = json.loads(serial.stdout), json.loads(distributed.stdout)
            check("ranks" not in s, f"{name}: the single process reports ranks")
            check(d["ranks"] == NP, f"{name}: ranks {d['ranks']}, expected {NP}")
            per_rank = d["elements_per_rank"]
            check(len(per_rank) == NP and sum(per_rank) == cells and min(per_rank) > 0,
                  f"{name}: elements_per_rank {per_rank} for {cells} cells")
            check(d["after"]["tangled"] == 0, f"{name}: np {NP} result tangled")
            worst_s, worst_d = s["after"]["condition"]["max"], d["after"]["condition"]["max"]
            f_s, f_d = s["summary"]["final_objective"], d["summary"]["final_objective"]
            check(relative(worst_s, worst_d) <= 1e-9, f"{name}: worst kappa/n {worst_d} against {worst_s}")
            check(relative(f_s, f_d) <= 1e-9, f"{name}: F {f_d} against {f_s}")
            check(s["iterations"] == d["iterations"], f"{name}: iterations {d['iterations']} against {s['iterations']}")
            check(worst_s < s["before"]["condition"]["max"], f"{name}: the optimizer did not improve the worst element")
            if name == "default":
                # The polish starts from the shape stage's result, which agrees to rounding only:
                # its accepted steps may differ in number, its result not beyond 1e-9.
                sp, dp = s["sj_polish"], d["sj_polish"]
                check(sp is not None and dp is not None and sp["moves"] > 0, f"{name}: the polish did not run: {sp} {dp}")
                if sp and dp:
                    for key in ("min_scaled_jacobian", "worst_condition"):
                        check(relative(sp[key]["after"], dp[key]["after"]) <= 1e-9, f"{name}: polish {key} {dp[key]} against {sp[key]}")
                check(relative(s["after"]["scaled_jacobian"]["min"], d["after"]["scaled_jacobian"]["min"]) <= 1e-9,
                      f"{name}: min SJ {d['after']['scaled_jacobian']['min']} against {s['after']['scaled_jacobian']['min']}")
            mpi = d["mpi"]
            check(mpi["reductions_per_iteration"] > 0 and len(mpi["halo_bytes_per_exchange"]) == NP,
                  f"{name}: mpi counters {mpi}")
            check((min(mpi["halo_bytes_per_exchange"]) > 0) == (NP > 1), f"{name}: halo bytes {mpi['halo_bytes_per_exchange']}")
            print(f"{name}: np {NP}: worst {worst_d:.12g} (single {worst_s:.12g}), F {f_d:.12g} (single {f_s:.12g}), "
                  f"{d['iterations']} iterations, {mpi['reductions_per_iteration']:.1f} reductions per iteration, "
                  f"elements per rank {per_rank}")

        # The colour passes alone (no shape iteration: the presmoothing, then the polish) see the
        # single process's positions at every colour step: the same moves and the same file.
        common = ["--json", "--threads", "1", "--max-iterations", "0"]
        serial = run(["optimize", grid, os.path.join(tmp, "passes_serial.vtu"), *common])
        distributed = run(["optimize", grid, os.path.join(tmp, "passes_np.vtu"), *common], ranks=NP)
        check(serial.returncode == 0 and distributed.returncode == 0, f"colour passes: {serial.stderr} {distributed.stderr}")
        if not failures:
            s, d = json.loads(serial.stdout), json.loads(distributed.stdout)
            sp, dp = s["sj_polish"], d["sj_polish"]
            check(sp["moves"] > 0 and (sp["moves"], sp["visits"], sp["sweeps"]) == (dp["moves"], dp["visits"], dp["sweeps"]),
                  f"colour passes: polish {dp} against {sp}")
            check(d["after"]["condition"]["max"] == s["after"]["condition"]["max"] and
                  d["after"]["scaled_jacobian"]["min"] == s["after"]["scaled_jacobian"]["min"],
                  f"colour passes: after {d['after']['condition']['max']!r}, {d['after']['scaled_jacobian']['min']!r} against "
                  f"{s['after']['condition']['max']!r}, {s['after']['scaled_jacobian']['min']!r}")
            check(s["after"]["condition"]["max"] < 0.1 * s["before"]["condition"]["max"], "colour passes: the presmoothing did nothing")
            with open(os.path.join(tmp, "passes_serial.vtu"), "rb") as a, open(os.path.join(tmp, "passes_np.vtu"), "rb") as b:
                check(a.read() == b.read(), f"colour passes: np {NP} wrote another file than the single process")
            print(f"colour passes: np {NP}: worst {d['after']['condition']['max']!r}, min SJ {d['after']['scaled_jacobian']['min']!r}, "
                  f"polish {dp['moves']} moves in {dp['visits']} visits: the single process's bits")

    elif CHECK == "pieces":
        parts = os.path.join(tmp, "parts")
        r = run(["partition", grid, parts, "--parts", str(NP), "--quiet"])
        check(r.returncode == 0, "partition: " + r.stderr)
        index = os.path.join(parts, "grid.pvtu")

        def quality(path):
            q = run(["quality", path, "--json"])
            check(q.returncode == 0, f"quality {path}: {q.stderr}")
            return json.loads(q.stdout) if q.returncode == 0 else None

        for name in ("paper-cg", "worst-cg", "default"):
            common = ["--json", "--threads", "1", *CONFIGURATIONS[name]]
            serial = run(["optimize", grid, os.path.join(tmp, "serial.vtu"), *common])
            scattered_out = os.path.join(tmp, f"{name}_scattered.vtu")
            scattered = run(["optimize", grid, scattered_out, *common], ranks=NP)
            out = os.path.join(tmp, f"{name}_out.pvtu")
            pieces = run(["optimize", index, out, *common], ranks=NP)
            for label, r in (("single", serial), ("scattered", scattered), ("pieces", pieces)):
                check(r.returncode == 0, f"{name}: {label}: exit {r.returncode}: {r.stderr}")
            if failures:
                break
            s, c, p = (json.loads(r.stdout) for r in (serial, scattered, pieces))
            check(c["mpi"]["io"] != "per-rank pieces", f"{name}: a .vtu input read per rank: {c['mpi']['io']}")
            check(p["mpi"]["io"] == "per-rank pieces", f"{name}: the .pvtu of {NP} parts under np {NP}: {p['mpi']['io']}")
            check(p["ranks"] == NP and sum(p["elements_per_rank"]) == cells, f"{name}: elements per rank {p['elements_per_rank']}")
            check(p["elements_per_rank"] == c["elements_per_rank"], f"{name}: parts {p['elements_per_rank']} against {c['elements_per_rank']}")
            check(p["mpi"]["cut_faces"] == c["mpi"]["cut_faces"], f"{name}: cut faces {p['mpi']['cut_faces']} against {c['mpi']['cut_faces']}")
            for key in ("before", "after"):
                for stat in ("condition", "scaled_jacobian", "shape"):
                    for which in ("min", "max", "mean"):
                        a, b = p[key][stat][which], c[key][stat][which]
                        check(relative(a, b) <= 1e-12, f"{name}: {key} {stat} {which} {a} against {b}")
                check(p[key]["tangled"] == 0 and p[key]["cells"] == cells and p[key]["nodes"] == c[key]["nodes"],
                      f"{name}: {key} counts {p[key]['cells']} cells {p[key]['nodes']} nodes")
                check(p[key]["histogram"] == c[key]["histogram"], f"{name}: {key} histogram")
                check(relative(p[key]["objective"], c[key]["objective"]) <= 1e-12, f"{name}: {key} objective")
            f_p, f_c, f_s = (j["summary"]["final_objective"] for j in (p, c, s))
            check(relative(f_p, f_c) <= 1e-12 and relative(f_p, f_s) <= 1e-9, f"{name}: F {f_p} against {f_c} (rank 0) and {f_s} (single)")
            check(relative(p["after"]["condition"]["max"], s["after"]["condition"]["max"]) <= 1e-9, f"{name}: worst against single")
            check(p["iterations"] == c["iterations"] == s["iterations"], f"{name}: iterations {p['iterations']}, {c['iterations']}, {s['iterations']}")
            # OUT: the index and one piece per rank; joined, the mesh the rank-0 run wrote.
            check(all(os.path.exists(os.path.join(tmp, f"{name}_out_{k}.vtu")) for k in range(NP)), f"{name}: OUT's pieces")
            joined, written = quality(out), quality(scattered_out)
            if joined and written:
                for stat in ("condition", "scaled_jacobian", "shape"):
                    for which in ("min", "max", "mean"):
                        a, b = joined[stat][which], written[stat][which]
                        check(relative(a, b) <= 1e-12, f"{name}: OUT joined {stat} {which} {a} against {b}")
                check(joined["cells"] == cells and relative(joined["condition"]["max"], p["after"]["condition"]["max"]) <= 1e-12,
                      f"{name}: OUT joined {joined['cells']} cells, worst {joined['condition']['max']}")
            print(f"{name}: np {NP} per-rank pieces: worst {p['after']['condition']['max']:.12g} (rank 0 reads "
                  f"{c['after']['condition']['max']:.12g}, single {s['after']['condition']['max']:.12g}), F {f_p:.12g}, "
                  f"cut faces {p['mpi']['cut_faces']}, do no harm {p.get('do_no_harm')}")
        # Do no harm cuts the move back (lbfgs on inverse-condition over cube_subdiv keeps about 2/3
        # of it): the per-rank search takes the decisions of the run that reads on rank 0. (Run to
        # convergence, L-BFGS's iterates drift from the single process's by rounding: not compared.)
        cube = os.path.join(os.environ["HEXSHAPE_SHARED_DIR"], "meshes", "gmsh", "cube_subdiv.vtk")
        r = run(["partition", cube, os.path.join(tmp, "cube"), "--parts", str(NP), "--quiet"])
        check(r.returncode == 0, "partition cube_subdiv: " + r.stderr)
        harm = ["--json", "--threads", "1", "--optimizer", "lbfgs", "--metric", "inverse-condition", "--no-cull", "--floor", "0",
                "--no-sj-polish", "--max-iterations", "60"]
        c = run(["optimize", cube, os.path.join(tmp, "cube_scattered.vtu"), *harm], ranks=NP)
        p = run(["optimize", os.path.join(tmp, "cube", "cube_subdiv.pvtu"), os.path.join(tmp, "cube_out.pvtu"), *harm], ranks=NP)
        check(c.returncode == 0 and p.returncode == 0, f"do no harm: {c.stderr} {p.stderr}")
        if not failures:
            c, p = json.loads(c.stdout), json.loads(p.stdout)
            check(p["mpi"]["io"] == "per-rank pieces", f"do no harm: {p['mpi']['io']}")
            check(c["do_no_harm"]["applied"] and p["do_no_harm"]["applied"], f"do no harm not applied: {c['do_no_harm']} {p['do_no_harm']}")
            check(c["do_no_harm"]["kept"] == p["do_no_harm"]["kept"] and 0 < p["do_no_harm"]["kept"] < 1,
                  f"do no harm kept {p['do_no_harm']['kept']} against {c['do_no_harm']['kept']}")
            for stat, which in (("condition", "max"), ("scaled_jacobian", "min"), ("condition", "mean")):
                check(relative(c["after"][stat][which], p["after"][stat][which]) <= 1e-12,
                      f"do no harm: {stat} {which} {p['after'][stat][which]} against {c['after'][stat][which]}")
            check(p["after"]["scaled_jacobian"]["min"] >= p["before"]["scaled_jacobian"]["min"] and
                  p["after"]["condition"]["max"] <= p["before"]["condition"]["max"], "do no harm: the result is worse than the start")
            joined = quality(os.path.join(tmp, "cube_out.pvtu"))
            check(joined is not None and joined["scaled_jacobian"]["min"] == p["after"]["scaled_jacobian"]["min"],
                  "do no harm: OUT is not the mesh reported")
            print(f"do no harm: np {NP} kept {p['do_no_harm']['kept']} (rank 0 reads: {c['do_no_harm']['kept']}), min SJ "
                  f"{p['after']['scaled_jacobian']['min']:.12g} ({c['after']['scaled_jacobian']['min']:.12g})")
        # OUT's pieces are pieces again: the next run reads them per rank.
        again = run(["optimize", os.path.join(tmp, "worst-cg_out.pvtu"), os.path.join(tmp, "again.pvtu"), "--json", "--threads", "1",
                     *CONFIGURATIONS["worst-cg"]], ranks=NP)
        check(again.returncode == 0 and json.loads(again.stdout)["mpi"]["io"] == "per-rank pieces", f"a second run on OUT: {again.stderr}")
        # A bad piece read by another rank than 0: rank 0 says it in one line (the reading rank's
        # error sent to it) and is the one to exit non-zero, so mpirun ends nobody mid-report.
        if NP > 1:
            broken = os.path.join(tmp, "broken")
            shutil.copytree(parts, broken)
            with open(os.path.join(broken, "grid_1.vtu"), "w") as f:
                f.write("not a piece\n")
            out = os.path.join(tmp, "broken_out.pvtu")
            r = run(["optimize", os.path.join(broken, "grid.pvtu"), out, "--quiet"], ranks=NP, quiet_mpirun=True)
            lines = [l for l in r.stderr.splitlines() if l.strip()]
            check(r.returncode == 1 and len(lines) == 1 and "piece 1" in lines[0] and "grid_1.vtu" in lines[0] and not os.path.exists(out),
                  f"a bad piece 1 under np {NP}: exit {r.returncode}, {r.stderr!r}")
        # Another number of parts than ranks: rank 0 reads the joined pieces.
        other = os.path.join(tmp, "other")
        r = run(["partition", grid, other, "--parts", str(NP + 1), "--quiet"])
        r = run(["optimize", os.path.join(other, "grid.pvtu"), os.path.join(tmp, "other_out.pvtu"), "--json", "--threads", "1",
                 *CONFIGURATIONS["worst-cg"]], ranks=NP)
        check(r.returncode == 0 and json.loads(r.stdout)["mpi"]["io"] != "per-rank pieces",
              f"{NP + 1} parts under np {NP}: {r.stderr or json.loads(r.stdout)['mpi']['io']}")

    elif CHECK == "untangle":
        shared = os.path.join(os.environ["HEXSHAPE_SHARED_DIR"], "meshes", "mesquite")
        common = ["--json", "--threads", "1", "--optimizer", "worst-cg", "--settings", '{"presmooth_sweeps": 0}', "--no-sj-polish"]
        for mesh, tolerance in (("hex_5_tangled.vtk", 1e-9), ("pave2.e.vtk", 1e-3)):
            path = os.path.join(shared, mesh)
            parts = os.path.join(tmp, mesh + "_parts")
            r = run(["partition", path, parts, "--parts", str(NP), "--quiet"])
            check(r.returncode == 0, f"partition {mesh}: {r.stderr}")
            index = os.path.join(parts, os.path.splitext(mesh)[0] + ".pvtu")
            index = index if os.path.exists(index) else next(os.path.join(parts, f) for f in os.listdir(parts) if f.endswith(".pvtu"))
            serial = run(["optimize", path, os.path.join(tmp, "serial.vtu"), *common])
            scattered = run(["optimize", path, os.path.join(tmp, "scattered.vtu"), *common], ranks=NP)
            pieces = run(["optimize", index, os.path.join(tmp, "pieces.pvtu"), *common], ranks=NP)
            for label, r in (("single", serial), ("scattered", scattered), ("pieces", pieces)):
                check(r.returncode == 0, f"{mesh}: {label}: exit {r.returncode}: {r.stderr}")
            if failures:
                break
            s, c, p = (json.loads(r.stdout) for r in (serial, scattered, pieces))
            check(s["before"]["tangled"] > 0 and s["untangle"]["status"] == "untangled", f"{mesh}: single process {s['untangle']}")
            check(p["mpi"]["io"] == "per-rank pieces", f"{mesh}: pieces read {p['mpi']['io']}")
            for label, d in (("scattered", c), ("pieces", p)):
                u, su = d["untangle"], s["untangle"]
                check(d["ranks"] == NP and u is not None and u["status"] == "untangled", f"{mesh}: {label}: untangle {u}")
                if u is None:
                    continue
                check(d["before"]["tangled"] == s["before"]["tangled"] and d["after"]["tangled"] == 0,
                      f"{mesh}: {label}: tangled {d['before']['tangled']} -> {d['after']['tangled']}")
                check(u["free_nodes"] == su["free_nodes"] and u["tangled"] == su["tangled"], f"{mesh}: {label}: untangle counts {u} against {su}")
                check([st["method"] for st in u["stages"]] == [st["method"] for st in su["stages"]], f"{mesh}: {label}: stages {u['stages']}")
                check(tolerance > 1e-9 or u["iterations"] == su["iterations"],
                      f"{mesh}: {label}: untangle iterations {u['iterations']} against {su['iterations']}")
                check(relative(u["min_determinant"]["after"], su["min_determinant"]["after"]) <= tolerance,
                      f"{mesh}: {label}: untangled min determinant {u['min_determinant']['after']} against {su['min_determinant']['after']}")
                # F = mean metric - 1 is ~1e-7 on a mesh that untangles to a near-perfect grid: its
                # rounding is compared against the mean metric, F + 1.
                for what, a, b in (("F + 1", 1 + d["summary"]["final_objective"], 1 + s["summary"]["final_objective"]),
                                   ("worst", d["after"]["condition"]["max"], s["after"]["condition"]["max"]),
                                   ("min SJ", d["after"]["scaled_jacobian"]["min"], s["after"]["scaled_jacobian"]["min"])):
                    check(relative(a, b) <= tolerance, f"{mesh}: {label}: {what} {a} against {b} (single)")
                check(tolerance > 1e-9 or d["iterations"] == s["iterations"],
                      f"{mesh}: {label}: iterations {d['iterations']} against {s['iterations']}")
            for what, a, b in (("worst", p["after"]["condition"]["max"], c["after"]["condition"]["max"]),
                               ("min SJ", p["after"]["scaled_jacobian"]["min"], c["after"]["scaled_jacobian"]["min"]),
                               ("untangled min determinant", p["untangle"]["min_determinant"]["after"], c["untangle"]["min_determinant"]["after"])):
                check(relative(a, b) <= 1e-12, f"{mesh}: per-rank pieces {what} {a} against {b} (rank 0 reads)")
            print(f"{mesh}: np {NP}: tangled {p['before']['tangled']} -> 0 in {p['untangle']['iterations']} untangling iterations "
                  f"(single {s['untangle']['iterations']}), worst {p['after']['condition']['max']:.12g} (rank 0 reads "
                  f"{c['after']['condition']['max']:.12g}, single {s['after']['condition']['max']:.12g})")
        # Quad meshes: corner determinants along reference normals that are the whole mesh's (the
        # total vector area of a planar mesh, the vertex areas of a curved one), so the pieces
        # untangle as one process does: the same iterations and the single process's file.
        curved = os.path.join(tmp, "curved_tangled_quads.vtk")
        n = 8
        with open(curved, "w") as f:
            f.write("# vtk DataFile Version 3.0\ncurved tangled quads\nASCII\nDATASET UNSTRUCTURED_GRID\n")
            f.write(f"POINTS {(n + 1) ** 2} double\n")
            for j in range(n + 1):
                for i in range(n + 1):
                    x, y = i / n, j / n
                    if (i, j) in ((3, 3), (5, 4)):
                        x += 1.6 / n  # past its neighbour: the quads around it fold
                    f.write(f"{x!r} {y!r} {0.4 * (x * x + y * y)!r}\n")
            f.write(f"CELLS {n * n} {5 * n * n}\n")
            for j in range(n):
                for i in range(n):
                    a = j * (n + 1) + i
                    f.write(f"4 {a} {a + 1} {a + n + 2} {a + n + 1}\n")
            f.write(f"CELL_TYPES {n * n}\n" + "9\n" * (n * n))
        quads = os.path.join(shared, "quads")
        for path in (os.path.join(quads, "tangled_quad.vtk"), os.path.join(quads, "inverted-hole-1.vtk"), curved):
            mesh = os.path.basename(path)
            parts = os.path.join(tmp, mesh + "_parts")
            index = partition(path, parts)
            serial = run(["optimize", path, os.path.join(tmp, "quads_serial.vtu"), *common])
            scattered = run(["optimize", path, os.path.join(tmp, "quads_scattered.vtu"), *common], ranks=NP)
            pieces = run(["optimize", index, os.path.join(tmp, "quads_pieces.pvtu"), *common], ranks=NP)
            for label, r in (("single", serial), ("scattered", scattered), ("pieces", pieces)):
                check(r.returncode == 0, f"{mesh}: {label}: exit {r.returncode}: {r.stderr}")
            if failures:
                break
            s, c, p = (json.loads(r.stdout) for r in (serial, scattered, pieces))
            check(s["before"]["tangled"] > 0 and s["untangle"]["status"] == "untangled", f"{mesh}: single process {s['untangle']}")
            check(p["mpi"]["io"] == "per-rank pieces" and c["mpi"]["io"] != "per-rank pieces", f"{mesh}: io {c['mpi']['io']}, {p['mpi']['io']}")
            for label, d in (("scattered", c), ("pieces", p)):
                u, su = d["untangle"], s["untangle"]
                check(d["ranks"] == NP and u is not None and u["status"] == "untangled" and d["after"]["tangled"] == 0,
                      f"{mesh}: {label}: untangle {u}, tangled {d['after']['tangled']}")
                if u is None:
                    continue
                check((u["iterations"], u["evaluations"], u["free_nodes"], u["tangled"]) ==
                      (su["iterations"], su["evaluations"], su["free_nodes"], su["tangled"]) and d["iterations"] == s["iterations"],
                      f"{mesh}: {label}: untangling {u} and {d['iterations']} iterations against {su} and {s['iterations']}")
                for what, a, b in (("untangled min determinant", u["min_determinant"]["after"], su["min_determinant"]["after"]),
                                   ("F + 1", 1 + d["summary"]["final_objective"], 1 + s["summary"]["final_objective"]),
                                   ("worst", d["after"]["condition"]["max"], s["after"]["condition"]["max"]),
                                   ("min SJ", d["after"]["scaled_jacobian"]["min"], s["after"]["scaled_jacobian"]["min"])):
                    check(relative(a, b) <= 1e-9, f"{mesh}: {label}: {what} {a!r} against {b!r} (single)")
            with open(os.path.join(tmp, "quads_serial.vtu"), "rb") as a, open(os.path.join(tmp, "quads_scattered.vtu"), "rb") as b:
                check(a.read() == b.read(), f"{mesh}: np {NP} wrote another file than the single process")
            print(f"{mesh}: np {NP}: tangled {s['before']['tangled']} -> 0 in {c['untangle']['iterations']} untangling iterations "
                  f"(single {s['untangle']['iterations']}, pieces {p['untangle']['iterations']}), worst {c['after']['condition']['max']!r} "
                  f"(single {s['after']['condition']['max']!r}, pieces {p['after']['condition']['max']!r})")
        # The untangling optimizers (the stage alone, no shape stage, do no harm or polish), hexes
        # and quads, rank 0 reading and per-rank pieces: the single process's file and figures.
        for path in (os.path.join(shared, "pave2.e.vtk"), os.path.join(quads, "tangled_quad.vtk")):
            mesh = os.path.basename(path)
            parts = os.path.join(tmp, mesh + "_untangler_parts")
            index = partition(path, parts)
            for untangler in ("untangle", "untangle-knupp", "untangle-regularized"):
                options = ["--json", "--threads", "1", "--optimizer", untangler]
                serial = run(["optimize", path, os.path.join(tmp, "u_serial.vtu"), *options])
                scattered = run(["optimize", path, os.path.join(tmp, "u_scattered.vtu"), *options], ranks=NP)
                pieces = run(["optimize", index, os.path.join(tmp, "u_pieces.pvtu"), *options], ranks=NP)
                for label, r in (("single", serial), ("scattered", scattered), ("pieces", pieces)):
                    check(r.returncode == 0, f"{mesh} {untangler}: {label}: exit {r.returncode}: {r.stderr}")
                if failures:
                    break
                s, c, p = (json.loads(r.stdout) for r in (serial, scattered, pieces))
                check(s["before"]["tangled"] > 0 and s["after"]["tangled"] == 0 and s["reason"].startswith("untangled"),
                      f"{mesh} {untangler}: single process {s['reason']!r}, tangled {s['after']['tangled']}")
                for label, d in (("scattered", c), ("pieces", p)):
                    check(d["ranks"] == NP and d["after"]["tangled"] == 0 and d["reason"] == s["reason"] and
                          d["iterations"] == s["iterations"] and d["untangle"]["iterations"] == s["untangle"]["iterations"],
                          f"{mesh} {untangler}: {label}: {d['reason']!r}, {d['iterations']} iterations against "
                          f"{s['reason']!r}, {s['iterations']}")
                    for what, a, b in (("worst", d["after"]["condition"]["max"], s["after"]["condition"]["max"]),
                                       ("min SJ", d["after"]["scaled_jacobian"]["min"], s["after"]["scaled_jacobian"]["min"]),
                                       ("untangled min determinant", d["untangle"]["min_determinant"]["after"],
                                        s["untangle"]["min_determinant"]["after"])):
                        check(relative(a, b) <= 1e-9, f"{mesh} {untangler}: {label}: {what} {a!r} against {b!r} (single)")
                with open(os.path.join(tmp, "u_serial.vtu"), "rb") as a, open(os.path.join(tmp, "u_scattered.vtu"), "rb") as b:
                    check(a.read() == b.read(), f"{mesh} {untangler}: np {NP} wrote another file than the single process")
                print(f"{mesh}: {untangler} under np {NP}: tangled {s['before']['tangled']} -> 0 in {c['iterations']} iterations "
                      f"(single {s['iterations']}), worst {c['after']['condition']['max']!r}")
        # Out of time during the untangling stage (one rank's clock stops them all): exit 4, one
        # line on stderr, nothing written, as one process.
        out = os.path.join(tmp, "failed.vtu")
        r = run(["optimize", os.path.join(shared, "hex_5_tangled.vtk"), out, "--quiet", "--time-limit", "0.000001", *common[3:]],
                ranks=NP, quiet_mpirun=True)
        lines = [l for l in r.stderr.splitlines() if l.strip()]
        check(r.returncode == 4 and len(lines) == 1 and "could not untangle" in lines[0] and "nothing written" in lines[0],
              f"untangling out of time under np {NP}: exit {r.returncode}, stderr {r.stderr!r}")
        check(not os.path.exists(out), f"untangling out of time under np {NP} wrote OUT")

    elif CHECK == "slide":
        screw = os.path.join(os.environ["HEXSHAPE_SHARED_DIR"], "meshes", "real", "hexsmoothing_screw2_2699.mesh")
        # grid: shape, the shape stage alone; default, then the polish (lifting corners and sliding
        # nodes off the surface within --surface-tolerance, pulling far ones back). screw2's
        # patches are curved: a sliding node's tangent plane is its closest triangle's, which
        # jumps across a triangle edge, so with sums rounded in each process's order the default
        # run ended elsewhere (np 2: 192 iterations against 207). The sums are exact now
        # (optimizers/exact_sum.hpp): every run gives the single process's bits.
        LBFGS = ["--optimizer", "lbfgs", "--no-cull", "--floor", "0", "--p", "1.3", "--no-sj-polish"]
        for label, path, config, options, tolerance in (
                ("grid", grid, "shape", ["--no-sj-polish"], {"": 1e-9}),
                ("grid", grid, "default", ["--target-budget", "0"], {"": 1e-9}),
                ("screw2", screw, "short", [*LBFGS, "--max-iterations", "3"], {"": 1e-9}),
                ("screw2", screw, "default", [], {"": 1e-9})):
            common = ["--json", "--threads", "1", "--boundary", "slide", *options]
            serial = run(["optimize", path, os.path.join(tmp, "slide_serial.vtu"), *common])
            distributed = run(["optimize", path, os.path.join(tmp, "slide_np.vtu"), *common], ranks=NP)
            what_run = f"slide {label} {config}"
            check(serial.returncode == 0, f"{what_run}: single process: {serial.stderr}")
            check(distributed.returncode == 0, f"{what_run}: np {NP}: exit {distributed.returncode}: {distributed.stderr}")
            if failures:
                break
            s, d = json.loads(serial.stdout), json.loads(distributed.stdout)
            sb, db = s["boundary"], d["boundary"]
            check(d["ranks"] == NP and db["mode"] == "slide", f"{what_run}: ranks {d['ranks']}, boundary {db}")
            for key in ("patches", "curves", "corners", "sliding_nodes", "released_nodes"):
                check(sb[key] == db[key], f"{what_run}: {key} {db[key]} against {sb[key]}")
            check(sb["sliding_nodes"] > 0 and sb["curves"] > 0 and sb["corners"] > 0, f"{what_run}: nothing slides: {sb}")
            check(d["after"]["tangled"] == 0, f"{what_run}: np {NP} result tangled")
            check(d["free_nodes"] == s["free_nodes"] and d["active_cells"] == s["active_cells"],
                  f"{what_run}: free nodes {d['free_nodes']}, active {d['active_cells']} against {s['free_nodes']}, {s['active_cells']}")
            check(s["iterations"] == d["iterations"] or tolerance[""] > 1e-9,
                  f"{what_run}: iterations {d['iterations']} against {s['iterations']}")
            for what, a, b in (("F", d["summary"]["final_objective"], s["summary"]["final_objective"]),
                               ("worst", d["after"]["condition"]["max"], s["after"]["condition"]["max"]),
                               ("min SJ", d["after"]["scaled_jacobian"]["min"], s["after"]["scaled_jacobian"]["min"]),
                               ("deviation max", db["deviation"]["max"], sb["deviation"]["max"]),
                               ("deviation mean", db["deviation"]["mean"], sb["deviation"]["mean"])):
                # The shape stage leaves the grid's boundary on its flat faces: a deviation of rounding (1e-17).
                check(relative(a, b) <= tolerance.get(what, tolerance[""]) or abs(a - b) <= 1e-14,
                      f"{what_run}: {what} {a!r} against {b!r} (single), relative {relative(a, b):.2g}")
            with open(os.path.join(tmp, "slide_serial.vtu"), "rb") as a, open(os.path.join(tmp, "slide_np.vtu"), "rb") as b:
                check(a.read() == b.read(), f"{what_run}: np {NP} wrote another file than the single process")
            check(s["after"]["condition"]["max"] < s["before"]["condition"]["max"], f"{what_run}: nothing improved")
            check(sb["deviation"]["max"] > 1e-6 or (label, config) == ("grid", "shape"), f"{what_run}: the boundary did not move: {sb}")
            print(f"{what_run}: np {NP}: {d['iterations']} iterations (single {s['iterations']}), worst {d['after']['condition']['max']:.12g} (single {s['after']['condition']['max']:.12g}), "
                  f"min SJ {d['after']['scaled_jacobian']['min']:.12g} (single {s['after']['scaled_jacobian']['min']:.12g}), "
                  f"deviation {db['deviation']['max']:.9g} (single {sb['deviation']['max']:.9g}), {db['sliding_nodes']} sliding, "
                  f"{db['corners']} corners, {db['curves']} curves, elements per rank {d['elements_per_rank']}")
        # The colour passes alone with slide (presmoothing, the polish with lifted and pulled nodes):
        # the single process's moves at every colour step, so the same file. Since the polish keeps
        # the two-sided surface distance within the surface tolerance no node ends past the default
        # 2.5 % displacement here: a 0.5 % one makes the pull-back run (235 nodes pulled, with the
        # bound refusing steps: its gathered boundary is checked too).
        common = ["--json", "--threads", "1", "--boundary", "slide", "--max-iterations", "0", "--max-boundary-displacement", "0.005"]
        serial = run(["optimize", grid, os.path.join(tmp, "passes_serial.vtu"), *common])
        distributed = run(["optimize", grid, os.path.join(tmp, "passes_np.vtu"), *common], ranks=NP)
        check(serial.returncode == 0 and distributed.returncode == 0, f"slide passes: {serial.stderr} {distributed.stderr}")
        if not failures:
            sp, dp = json.loads(serial.stdout)["sj_polish"], json.loads(distributed.stdout)["sj_polish"]
            check(sp["lifted_nodes"] > 0 and sp["pulled_nodes"] > 0, f"slide passes: nothing lifted or pulled: {sp}")
            for key in ("moves", "visits", "sweeps", "lifted_nodes", "pulled_nodes"):
                check(sp[key] == dp[key], f"slide passes: polish {key} {dp[key]} against {sp[key]}")
            with open(os.path.join(tmp, "passes_serial.vtu"), "rb") as a, open(os.path.join(tmp, "passes_np.vtu"), "rb") as b:
                check(a.read() == b.read(), f"slide passes: np {NP} wrote another file than the single process")
            print(f"slide passes: np {NP}: polish {dp['moves']} moves, {dp['lifted_nodes']} lifted, {dp['pulled_nodes']} pulled: "
                  "the single process's bits")
        # Per-rank pieces with slide go through rank 0 (the deviation is measured on the gathered mesh).
        parts = os.path.join(tmp, "slide_parts")
        r = run(["partition", grid, parts, "--parts", str(NP), "--quiet"])
        check(r.returncode == 0, "partition: " + r.stderr)
        os.makedirs(os.path.join(tmp, "slide_out"), exist_ok=True)
        r = run(["optimize", os.path.join(parts, "grid.pvtu"), os.path.join(tmp, "slide_out", "grid.pvtu"), "--json", "--threads", "1",
                 "--boundary", "slide"], ranks=NP)
        check(r.returncode == 0, f"slide from per-rank pieces: {r.stderr}")
        if r.returncode == 0:
            d = json.loads(r.stdout)
            check(d["mpi"]["io"] != "per-rank pieces" and d["after"]["tangled"] == 0 and d["boundary"]["mode"] == "slide",
                  f"slide from per-rank pieces: io {d['mpi']['io']}, tangled {d['after']['tangled']}")
        # Boundary slide on a quad mesh: the single process's one line, under np.
        quads = os.path.join(tmp, "quads.vtu")
        run(["generate", quads, "--quad", "--cells", "6,5", "--perturb", "0.3", "--seed", "1", "--quiet"])
        r = run(["optimize", quads, os.path.join(tmp, "q.vtu"), "--boundary", "slide", "--quiet"], ranks=NP, quiet_mpirun=True)
        lines = [l for l in r.stderr.splitlines() if l.strip()]
        check(r.returncode != 0 and len(lines) == 1 and "quad mesh is a surface" in lines[0], f"slide on quads under np {NP}: {r.stderr!r}")

    elif CHECK == "run-slide":
        shared = os.environ["HEXSHAPE_SHARED_DIR"]
        screw = f"{shared}/meshes/real/hexsmoothing_screw2_2699.mesh"
        spec = {"name": "mpi-run-slide", "preset": "fast", "metric": "condition", "mesh": {"file": grid},
                "problem": {"boundary": "slide"},
                "sweep": {"paths": ["label", "mesh"], "values": [
                    ["grid", {"file": grid}],
                    ["screw2", {"file": screw}]]},
                "outputs": {"meshes": "final", "format": "vtu"}}
        path = os.path.join(tmp, "exp.json")
        with open(path, "w") as f:
            json.dump(spec, f)
        single, multi = os.path.join(tmp, "single"), os.path.join(tmp, "multi")
        r1 = run(["run", path, "--out", single, "--threads", "1", "--quiet"])
        r2 = run(["run", path, "--out", multi, "--threads", "1", "--quiet"], ranks=NP)
        check(r1.returncode == 0, f"run-slide, single process: {r1.stderr}")
        check(r2.returncode == 0, f"run-slide under np {NP}: exit {r2.returncode}: {r2.stderr}")
        if not failures:
            a, b = (json.load(open(os.path.join(d, "results.json"))) for d in (single, multi))
            check(sorted(os.listdir(single)) == sorted(os.listdir(multi)), f"files {os.listdir(multi)} against {os.listdir(single)}")
            check(len(a["runs"]) == len(b["runs"]) == 2, f"runs {len(b['runs'])} against {len(a['runs'])}")
            for x, y in zip(a["runs"], b["runs"]):
                label = x["label"]
                check("ranks" not in x and y.get("ranks") == NP and sum(y.get("elements_per_rank", [])) == x["mesh"]["cells"],
                      f"run-slide {label}: ranks {y.get('ranks')}, elements per rank {y.get('elements_per_rank')}")
                xb, yb = x["boundary"], y["boundary"]
                check(xb["mode"] == yb["mode"] == "slide" and xb["sliding_nodes"] > 0, f"run-slide {label}: boundary {yb} against {xb}")
                for key in ("patches", "curves", "corners", "sliding_nodes", "released_nodes"):
                    check(xb[key] == yb[key], f"run-slide {label}: {key} {yb[key]} against {xb[key]}")
                check(y["after"]["tangled"] == 0 and y["status"] == x["status"] and x["iterations"] == y["iterations"],
                      f"run-slide {label}: {y['status']} after {y['iterations']} iterations, tangled {y['after']['tangled']} "
                      f"against {x['status']} after {x['iterations']}")
                check((x["untangle"] is None) == (y["untangle"] is None) and
                      (x["untangle"] is None or (x["untangle"]["iterations"] == y["untangle"]["iterations"] and
                                                 [st["method"] for st in x["untangle"]["stages"]] ==
                                                 [st["method"] for st in y["untangle"]["stages"]])),
                      f"run-slide {label}: untangle {y['untangle']} against {x['untangle']}")
                for key in ("moves", "visits", "sweeps", "lifted_nodes", "pulled_nodes"):
                    check(x["sj_polish"][key] == y["sj_polish"][key], f"run-slide {label}: polish {key} {y['sj_polish'][key]} against {x['sj_polish'][key]}")
                for what, u, v in (("F", x["objective"]["final"], y["objective"]["final"]),
                                   ("F unfloored", x["objective_unfloored"]["final"], y["objective_unfloored"]["final"]),
                                   ("worst", x["after"]["condition"]["max"], y["after"]["condition"]["max"]),
                                   ("mean", x["after"]["condition"]["mean"], y["after"]["condition"]["mean"]),
                                   ("min SJ", x["after"]["scaled_jacobian"]["min"], y["after"]["scaled_jacobian"]["min"]),
                                   ("deviation max", xb["deviation"]["max"], yb["deviation"]["max"]),
                                   ("deviation mean", xb["deviation"]["mean"], yb["deviation"]["mean"]),
                                   ("max displacement", x["max_displacement"], y["max_displacement"])):
                    check(u is not None and v is not None and relative(u, v) <= 1e-9,
                          f"run-slide {label}: {what} {v!r} against {u!r} (single)")
                check(x["after"]["condition"]["max"] < x["before"]["condition"]["max"] and xb["deviation"]["max"] > 0,
                      f"run-slide {label}: nothing improved or the boundary did not move: {x['after']['condition']['max']}, {xb['deviation']}")
                check(x["files"] == y["files"] and any(f.startswith("mesh-") for f in x["files"]),
                      f"run-slide {label}: files {y['files']} against {x['files']}")
                for name in x["files"]:
                    with open(os.path.join(single, name), "rb") as f1, open(os.path.join(multi, name), "rb") as f2:
                        one, other = f1.read(), f2.read()
                    if name.startswith("trace-"):  # the same rows but for the seconds (last column)
                        one, other = ([line.rsplit(b",", 1)[0] for line in t.splitlines()] for t in (one, other))
                    check(one == other, f"run-slide {label}: np {NP} wrote another {name} than the single process")
            print(f"run-slide: np {NP}: " + ", ".join(
                f"{y['label']} {y['iterations']} iterations, worst {y['after']['condition']['max']:.12g} "
                f"(single {x['after']['condition']['max']:.12g}), deviation {y['boundary']['deviation']['max']:.6g}, "
                f"{y['sj_polish']['lifted_nodes']} lifted, on {y.get('elements_per_rank')}" for x, y in zip(a["runs"], b["runs"])))

    elif CHECK == "slide-untangle":
        dragon = os.path.join(os.environ["HEXSHAPE_SHARED_DIR"], "meshes", "real", "livesu2015_dragon_in.mesh")
        common = ["--json", "--threads", "1", "--boundary", "slide"]
        serial = run(["optimize", dragon, os.path.join(tmp, "dragon_serial.vtu"), *common], timeout=900)
        distributed = run(["optimize", dragon, os.path.join(tmp, "dragon_np.vtu"), *common], ranks=NP, timeout=900)
        check(serial.returncode == 0 and distributed.returncode == 0, f"dragon_in: {serial.stderr} {distributed.stderr}")
        if not failures:
            s, d = json.loads(serial.stdout), json.loads(distributed.stdout)
            check(s["before"]["tangled"] > 0 and d["untangle"]["status"] == "untangled" and d["after"]["tangled"] == 0,
                  f"dragon_in: np {NP}: untangle {d['untangle']['status']}, tangled {d['after']['tangled']}")
            check([st["method"] for st in d["untangle"]["stages"]] == [st["method"] for st in s["untangle"]["stages"]],
                  f"dragon_in: stages {d['untangle']['stages']} against {s['untangle']['stages']}")
            check(d["boundary"]["released_nodes"] == s["boundary"]["released_nodes"] > 0,
                  f"dragon_in: released {d['boundary']['released_nodes']} against {s['boundary']['released_nodes']}")
            # The single process's run: the same iterates (exact sums, and the polish's off-surface
            # limit a fraction of the same diagonal: the whole file's, 13 unused points included).
            check(d["untangle"]["iterations"] == s["untangle"]["iterations"] and d["iterations"] == s["iterations"],
                  f"dragon_in: np {NP}: iterations {d['untangle']['iterations']} + {d['iterations']} against "
                  f"{s['untangle']['iterations']} + {s['iterations']}")
            for key in ("moves", "visits", "lifted_nodes", "pulled_nodes"):
                check(d["sj_polish"][key] == s["sj_polish"][key], f"dragon_in: np {NP}: polish {key} {d['sj_polish'][key]} against {s['sj_polish'][key]}")
            for what, a, b in (("F", d["summary"]["final_objective"], s["summary"]["final_objective"]),
                               ("worst", d["after"]["condition"]["max"], s["after"]["condition"]["max"]),
                               ("min SJ", d["after"]["scaled_jacobian"]["min"], s["after"]["scaled_jacobian"]["min"]),
                               ("deviation max", d["boundary"]["deviation"]["max"], s["boundary"]["deviation"]["max"])):
                check(relative(a, b) <= 1e-9, f"dragon_in: np {NP}: {what} {a!r} against {b!r} (single), relative {relative(a, b):.2g}")
            with open(os.path.join(tmp, "dragon_serial.vtu"), "rb") as a, open(os.path.join(tmp, "dragon_np.vtu"), "rb") as b:
                check(a.read() == b.read(), f"dragon_in: np {NP} wrote another file than the single process")
            check(d["after"]["condition"]["max"] < d["before"]["condition"]["max"],
                  f"dragon_in: worst {d['after']['condition']['max']} not below the input's {d['before']['condition']['max']}")
            # And the target: the published result (min SJ 0.102, Hausdorff 0.0279) beaten.
            check(d["after"]["scaled_jacobian"]["min"] >= 0.102 and d["boundary"]["deviation"]["max"] <= 0.0279,
                  f"dragon_in: min SJ {d['after']['scaled_jacobian']['min']}, Hausdorff {d['boundary']['deviation']['max']} "
                  "(published 0.102, 0.0279)")
            print(f"dragon_in: np {NP}: min SJ {d['after']['scaled_jacobian']['min']:.4g} (single {s['after']['scaled_jacobian']['min']:.4g}), "
                  f"worst {d['after']['condition']['max']:.4g} (single {s['after']['condition']['max']:.4g}), deviation "
                  f"{d['boundary']['deviation']['max']:.4g} (single {s['boundary']['deviation']['max']:.4g})")

    elif CHECK == "run":
        shared = os.environ["HEXSHAPE_SHARED_DIR"]
        spec = {"name": "mpi-run", "metric": "condition", "optimizer": "paper-cg",
                "mesh": {"generator": "box", "cells": [7, 6, 5], "perturb": {"amplitude": 0.35, "seed": 2}},
                "problem": {"p": 1.3, "floor": 0, "cull": False, "measure": "worst"},
                "stop": {"at_target": True, "max_iterations": 300},
                "sweep": {"paths": ["label", "optimizer", "mesh"], "values": [
                    ["box", "paper-cg", {"generator": "box", "cells": [7, 6, 5], "perturb": {"amplitude": 0.35, "seed": 2}}],
                    ["biased block", "paper-cg", {"file": f"{shared}/meshes/mesquite/1000hex-block-internal-bias.vtk"}],
                    ["quads", "paper-cg", {"generator": "rectangle", "cells": [9, 7], "perturb": {"amplitude": 0.35, "seed": 3}}]]},
                "outputs": {"trace": True, "meshes": "final", "format": "vtu"}}
        path = os.path.join(tmp, "exp.json")
        with open(path, "w") as f:
            json.dump(spec, f)
        single, multi = os.path.join(tmp, "single"), os.path.join(tmp, "multi")
        r1 = run(["run", path, "--out", single, "--threads", "1", "--quiet"])
        r2 = run(["run", path, "--out", multi, "--threads", "1"], ranks=NP)
        check(r1.returncode == 0, f"run, single process: {r1.stderr}")
        check(r2.returncode == 0, f"run under np {NP}: exit {r2.returncode}: {r2.stderr}")
        if not failures:
            a, b = (json.load(open(os.path.join(d, "results.json"))) for d in (single, multi))
            check(sorted(os.listdir(single)) == sorted(os.listdir(multi)), f"files {os.listdir(multi)} against {os.listdir(single)}")
            runs_a, runs_b = a["runs"], b["runs"]
            check(len(runs_a) == len(runs_b) == 3, f"runs {len(runs_b)} against {len(runs_a)}")
            for x, y in zip(runs_a, runs_b):
                label = x["label"]
                check("ranks" not in x and y.get("ranks") == NP and sum(y.get("elements_per_rank", [])) == x["mesh"]["cells"],
                      f"run {label}: ranks {y.get('ranks')}, elements per rank {y.get('elements_per_rank')}")
                check(y["after"]["tangled"] == 0 and y["status"] == x["status"], f"run {label}: {y['status']} against {x['status']}")
                check((x["untangle"] is None) == (y["untangle"] is None), f"run {label}: untangle {y['untangle']}")
                for what, u, v in (("worst", x["after"]["condition"]["max"], y["after"]["condition"]["max"]),
                                   ("F + 1", 1 + x["objective"]["final"], 1 + y["objective"]["final"]),
                                   ("min SJ", x["after"]["scaled_jacobian"]["min"], y["after"]["scaled_jacobian"]["min"])):
                    # The biased block (cells graded 1:100) runs all 300 iterations without reaching p:
                    # the sums' rounding in another order grows to a few 1e-9 there.
                    check(relative(u, v) <= (1e-7 if label == "biased block" else 1e-9), f"run {label}: {what} {v} against {u}")
                check(x["iterations"] == y["iterations"], f"run {label}: iterations {y['iterations']} against {x['iterations']}")
            print(f"run: np {NP}: " + ", ".join(f"{y['label']} worst {y['after']['condition']['max']:.12g} "
                                               f"(single {x['after']['condition']['max']:.12g}) on {y.get('elements_per_rank')}"
                                               for x, y in zip(runs_a, runs_b)))
        # Refused before the first run, one line, nothing written: a run with the polish, another type.
        if NP > 1:
            polished = dict(spec, optimizer="smart-laplace")  # one node at a time (Gauss-Seidel)
            polished.pop("sweep")
            with open(path, "w") as f:
                json.dump(polished, f)
            out = os.path.join(tmp, "refused")
            r = run(["run", path, "--out", out], ranks=NP, quiet_mpirun=True)
            lines = [l for l in r.stderr.splitlines() if l.strip()]
            check(r.returncode == 2 and len(lines) == 1 and "run 0" in lines[0] and "distributed" in lines[0],
                  f"run with smart-laplace under np {NP}: exit {r.returncode}, {r.stderr!r}")
            check(not os.path.exists(os.path.join(out, "results.json")), "a refused distributed run wrote results.json")
            level = os.path.join(REPO, "experiments", "levelset-fig2.json")
            r = run(["run", level, "--out", out], ranks=NP, quiet_mpirun=True)
            lines = [l for l in r.stderr.splitlines() if l.strip()]
            check(r.returncode == 2 and len(lines) == 1 and "level-set" in lines[0], f"a level-set experiment under np {NP}: {r.stderr!r}")

    elif CHECK == "nlopt":
        out = os.path.join(tmp, "nlopt.vtu")
        # mpirun --quiet: without it mpirun adds its own paragraph about the non-zero exit.
        r = run(["optimize", grid, out, "--optimizer", "nlopt:LD_LBFGS", "--quiet"], ranks=2, quiet_mpirun=True)
        lines = [l for l in r.stderr.splitlines() if l.strip()]
        check(r.returncode == 2, f"nlopt under np 2: exit {r.returncode}")
        check(len(lines) == 1 and "nlopt:LD_LBFGS" in lines[0] and "distributed" in lines[0],
              f"nlopt under np 2: stderr {r.stderr!r}")
        check(r.stdout == "", f"nlopt under np 2: stdout {r.stdout!r}")
        check(not os.path.exists(out), "nlopt under np 2 wrote OUT")
        # Another command than optimize and run is not distributed: refused the same way.
        r = run(["quality", grid], ranks=2, quiet_mpirun=True)
        lines = [l for l in r.stderr.splitlines() if l.strip()]
        check(r.returncode == 2 and len(lines) == 1 and "not distributed" in lines[0], f"quality under np 2: {r.stderr!r}")
        # smart-laplace moves one node at a time (Gauss-Seidel): refused, naming what runs instead.
        out = os.path.join(tmp, "laplace.vtu")
        r = run(["optimize", grid, out, "--optimizer", "smart-laplace", "--quiet"], ranks=2, quiet_mpirun=True)
        lines = [l for l in r.stderr.splitlines() if l.strip()]
        check(r.returncode == 2 and len(lines) == 1 and "one node at a time" in lines[0], f"smart-laplace under np 2: {r.stderr!r}")
        check(not os.path.exists(out), "smart-laplace under np 2 wrote OUT")

    elif CHECK == "kill":
        out = os.path.join(tmp, "killed.vtu")
        env = dict(ENV, HEXSHAPE_TEST_KILL="1:40")
        start = time.monotonic()
        try:
            r = run(["optimize", grid, out, "--optimizer", "lbfgs", "--no-cull", "--converge", "--no-sj-polish", "--quiet"], ranks=2,
                    timeout=60, env=env, quiet_mpirun=True)
            code = r.returncode
            lines = [l for l in r.stderr.splitlines() if l.strip()]
            check(len(lines) == 1 and "ended by mpirun" in lines[0], f"a killed rank: stderr {r.stderr!r}")
        except subprocess.TimeoutExpired:
            code = None
        elapsed = time.monotonic() - start
        check(code is not None, "a killed rank left the run hanging (60 s)")
        check(code not in (None, 0), f"a killed rank: exit {code}")
        check(not os.path.exists(out), "a killed rank: OUT exists")
        leftovers = [f for f in os.listdir(tmp) if f not in ("grid.vtu",)]
        print(f"kill: exit {code} after {elapsed:.1f} s; files left: {leftovers}")
        # The same with per-rank pieces: neither OUT's index nor any of its pieces is there.
        r = run(["partition", grid, os.path.join(tmp, "parts"), "--parts", "2", "--quiet"])
        check(r.returncode == 0, "partition: " + r.stderr)
        out = os.path.join(tmp, "killed.pvtu")
        try:
            r = run(["optimize", os.path.join(tmp, "parts", "grid.pvtu"), out, "--optimizer", "lbfgs", "--no-cull", "--converge",
                     "--no-sj-polish", "--quiet"], ranks=2, timeout=60, env=env, quiet_mpirun=True)
            code = r.returncode
        except subprocess.TimeoutExpired:
            code = None
        check(code not in (None, 0), f"a killed rank reading per rank: exit {code}")
        check(not any(f.startswith("killed") for f in os.listdir(tmp)), f"a killed rank reading per rank left {os.listdir(tmp)}")
    else:
        sys.exit(f"unknown check {CHECK}")

sys.exit(1 if failures else 0)
