#!/usr/bin/python3
"""Distributed `hexshape optimize` under mpirun (ctest label mpi).

usage: distributed_optimize.py HEXSHAPE MPIEXEC CHECK [NP]
  match NP   the run over NP ranks ends where the single process does: worst kappa/n and F within
             1e-9 relative, nothing tangled, "ranks" = NP, "elements_per_rank" sums to the cells
             with every rank holding some, and the halo/reduction counters are present; for
             paper-cg (the paper's preset: culling, floor), lbfgs and worst-cg without presmoothing
  nlopt      nlopt:LD_LBFGS under np 2: exit 2, one line on stderr, no output file; `run` the same
  kill       rank 1 dies (SIGKILL) in the middle of the run under np 2: mpirun ends within the
             time bound with a non-zero exit, rank 0 says so in one line, and OUT does not exist
"""
import json
import os
import subprocess
import sys
import tempfile
import time

HEXSHAPE, MPIEXEC, CHECK = sys.argv[1], sys.argv[2], sys.argv[3]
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


def relative(a, b):
    return abs(a - b) / max(abs(a), abs(b), 1e-300)


CONFIGURATIONS = {
    "paper-cg": ["--preset", "paper"],
    "lbfgs": ["--optimizer", "lbfgs", "--no-cull", "--floor", "0", "--p", "1.3"],
    "worst-cg": ["--optimizer", "worst-cg", "--settings", '{"presmooth_sweeps": 0}', "--p", "1.3"],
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
            mpi = d["mpi"]
            check(mpi["reductions_per_iteration"] > 0 and len(mpi["halo_bytes_per_exchange"]) == NP,
                  f"{name}: mpi counters {mpi}")
            check((min(mpi["halo_bytes_per_exchange"]) > 0) == (NP > 1), f"{name}: halo bytes {mpi['halo_bytes_per_exchange']}")
            print(f"{name}: np {NP}: worst {worst_d:.12g} (single {worst_s:.12g}), F {f_d:.12g} (single {f_s:.12g}), "
                  f"{d['iterations']} iterations, {mpi['reductions_per_iteration']:.1f} reductions per iteration, "
                  f"elements per rank {per_rank}")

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
        # `run` (experiments) is not distributed: refused the same way.
        r = run(["run", os.path.join(tmp, "missing.json")], ranks=2, quiet_mpirun=True)
        lines = [l for l in r.stderr.splitlines() if l.strip()]
        check(r.returncode == 2 and len(lines) == 1 and "not distributed" in lines[0], f"run under np 2: {r.stderr!r}")

    elif CHECK == "kill":
        out = os.path.join(tmp, "killed.vtu")
        env = dict(ENV, HEXSHAPE_TEST_KILL="1:40")
        start = time.monotonic()
        try:
            r = run(["optimize", grid, out, "--optimizer", "lbfgs", "--no-cull", "--converge", "--quiet"], ranks=2,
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
    else:
        sys.exit(f"unknown check {CHECK}")

sys.exit(1 if failures else 0)
