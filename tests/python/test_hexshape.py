"""The Python module against the CLI (same numbers to the last bit), numpy views, meshio, numpy
metrics, experiments, errors and Ctrl-C. Run by ctest (label `python`) with PYTHONPATH=build/python,
HEXSHAPE_BINARY=the CLI, HEXSHAPE_SHARED_DIR=the shared folder."""
import json
import os
import signal
import subprocess
import sys
import tempfile
import textwrap
import time
import unittest

import numpy as np

import hexshape

BINARY = os.environ.get("HEXSHAPE_BINARY", os.path.join(os.path.dirname(__file__), "..", "..", "build", "bin", "hexshape"))
SHARED = os.environ.get("HEXSHAPE_SHARED_DIR", "")
# Timings and file names differ between two runs; everything else must be identical.
VOLATILE = {"seconds", "cpu_seconds", "total_seconds", "wall_seconds", "input", "output", "elapsed"}


def cli(*args, check=True):
    r = subprocess.run([BINARY, *args], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError("hexshape %s failed (%d): %s" % (" ".join(args), r.returncode, r.stderr))
    return r


def strip(obj):
    if isinstance(obj, dict):
        return {k: strip(v) for k, v in obj.items() if k not in VOLATILE}
    if isinstance(obj, list):
        return [strip(v) for v in obj]
    return obj


def mean_ratio(T):
    """mu = |T|^2 / (n det(T)^(2/n)) on a batch of corners, and its gradient."""
    n = T.shape[-1]
    det = np.linalg.det(T)
    a = np.einsum("kij,kij->k", T, T)
    scale = 1.0 / (n * det ** (2.0 / n))
    mu = a * scale
    cof = det[:, None, None] * np.transpose(np.linalg.inv(T), (0, 2, 1))
    g = 2.0 * scale[:, None, None] * T - (2.0 / n) * (mu / det)[:, None, None] * cof
    return mu, g


class Base(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def path(self, name):
        return os.path.join(self.dir, name)

    def perturbed_box(self, cells=6, name="box.vtk"):
        cli("generate", self.path(name), "--cells", str(cells), "--perturb", "0.3", "--seed", "7", "--quiet")
        return self.path(name)


class MeshArrays(Base):
    def test_views_share_the_meshes_memory(self):
        m = hexshape.read(self.perturbed_box(2))
        self.assertEqual(m.kind, "hex")
        p, c = m.points, m.cells
        self.assertEqual(p.shape, (27, 3))
        self.assertEqual(p.dtype, np.float64)
        self.assertEqual(c.shape, (8, 8))
        self.assertTrue(p.flags["C_CONTIGUOUS"])
        self.assertTrue(np.shares_memory(p, m.points))  # no copy: the same storage each time
        p[3, 1] = 42.0
        self.assertEqual(m.points[3, 1], 42.0)

    def test_construct_from_arrays(self):
        pts = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
        m = hexshape.Mesh(pts, np.array([[0, 1, 2, 3]]), fixed=np.array([True, False, False, False]))
        self.assertEqual(m.kind, "quad")
        self.assertEqual(list(m.fixed), [True, False, False, False])
        self.assertIsNone(hexshape.Mesh(pts, np.array([[0, 1, 2, 3]])).fixed)
        with self.assertRaises(ValueError):
            hexshape.Mesh(pts, np.array([[0, 1, 2, 9]]))
        with self.assertRaises(ValueError):
            hexshape.Mesh(pts[:, :2], np.array([[0, 1, 2, 3]]))
        with self.assertRaises(ValueError):
            hexshape.Mesh(pts, np.array([[0, 1, 2]]))

    def test_write_read_and_meshio(self):
        m = hexshape.read(self.perturbed_box(3))
        fixed = np.zeros(m.num_points, bool)
        fixed[5] = True
        m.fixed = fixed
        for name in ("a.vtu", "a.exo", "a.msh"):
            hexshape.write(m, self.path(name))
            back = hexshape.read(self.path(name))
            self.assertTrue(np.array_equal(back.cells, m.cells), name)
            self.assertTrue(np.array_equal(back.points, m.points), name)
        self.assertTrue(np.array_equal(hexshape.read(self.path("a.exo")).fixed, fixed))
        try:
            import meshio  # noqa: F401
        except ImportError:
            self.skipTest("no meshio (apt-get install python3-meshio)")
        mm = hexshape.to_meshio(m)
        self.assertEqual(mm.cells[0].type, "hexahedron")
        back = hexshape.from_meshio(mm)
        self.assertTrue(np.array_equal(back.points, m.points))
        self.assertTrue(np.array_equal(back.cells, m.cells))
        self.assertTrue(np.array_equal(back.fixed, fixed))


class AgreesWithTheCli(Base):
    def test_quality_is_the_clis_to_the_last_bit(self):
        meshes = [self.perturbed_box(4)]
        if SHARED and os.path.isdir(os.path.join(SHARED, "meshes", "gmsh")):
            meshes.append(os.path.join(SHARED, "meshes", "gmsh", "cube_subdiv.vtk"))
        for path in meshes:
            expected = json.loads(cli("quality", path, "--json").stdout)
            self.assertEqual(hexshape.quality(hexshape.read(path)), expected, path)

    def test_deviation_is_the_clis_to_the_last_bit(self):
        box = self.perturbed_box(4)
        moved = hexshape.read(box)
        moved.points[:] *= 1.01
        hexshape.write(moved, self.path("moved.vtk"))
        expected = json.loads(cli("quality", self.path("moved.vtk"), "--reference", box, "--json").stdout)["deviation"]
        del expected["reference"]
        got = hexshape.deviation(hexshape.read(box), hexshape.read(self.path("moved.vtk")))
        self.assertEqual(got, expected)
        self.assertGreater(got["max"], 0)
        with self.assertRaises(ValueError):
            hexshape.deviation(hexshape.read(box), hexshape.Mesh(np.zeros((4, 3)), np.array([[0, 1, 2, 3]])))

    def test_optimize_is_the_clis_to_the_last_bit(self):
        path = self.perturbed_box(6)
        cases = [({}, []), ({"paper": True, "max_iterations": 20}, ["--paper", "--max-iterations", "20"]),
                 ({"optimizer": "lbfgs", "metric": "mean-ratio", "converge": True, "max_iterations": 15},
                  ["--optimizer", "lbfgs", "--metric", "mean-ratio", "--converge", "--max-iterations", "15"]),
                 ({"boundary": "slide", "feature_angle": 40.0, "max_iterations": 20},
                  ["--boundary", "slide", "--feature-angle", "40", "--max-iterations", "20"]),
                 ({"boundary": "slide", "surface_tolerance": 0.02, "max_boundary_displacement": 0.05,
                   "max_iterations": 20},
                  ["--boundary", "slide", "--surface-tolerance", "0.02", "--max-boundary-displacement", "0.05",
                   "--max-iterations", "20"]),
                 ({"boundary": "slide", "max_surface_deviation": 0.005, "max_iterations": 20},
                  ["--boundary", "slide", "--max-surface-deviation", "0.005", "--max-iterations", "20"]),
                 ({"preset": "paper", "cull": False, "max_iterations": 20},
                  ["--preset", "paper", "--no-cull", "--max-iterations", "20"]),
                 ({"sj_polish": False, "allow_worse": True, "floor": 1.5, "max_iterations": 20},
                  ["--no-sj-polish", "--allow-worse", "--floor", "1.5", "--max-iterations", "20"])]
        for kwargs, flags in cases:
            for threads in (1, 2):
                out = self.path("cli.vtu")
                r = cli("optimize", path, out, "--json", "--threads", str(threads), *flags)
                expected = json.loads(r.stdout)
                mesh, summary = hexshape.optimize(hexshape.read(path), threads=threads, **kwargs)
                self.assertEqual(strip(summary), strip(expected), (kwargs, threads))
                self.assertTrue(np.array_equal(mesh.points, hexshape.read(out).points), (kwargs, threads))

    def test_target_is_the_clis_to_the_last_bit(self):
        path = self.perturbed_box(6)
        for target in ("ideal", "initial"):
            out = self.path("cli.vtu")
            r = cli("optimize", path, out, "--json", "--threads", "1", "--max-iterations", "20", "--target", target)
            expected = json.loads(r.stdout)
            self.assertEqual(expected["target"], target)
            mesh, summary = hexshape.optimize(hexshape.read(path), threads=1, max_iterations=20, target=target)
            self.assertEqual(strip(summary), strip(expected), target)
            self.assertTrue(np.array_equal(mesh.points, hexshape.read(out).points), target)
        with self.assertRaises(hexshape.Error) as e:
            hexshape.optimize(hexshape.read(path), target="reference")
        self.assertIn("unknown target 'reference'", str(e.exception))

    def test_errors_are_the_clis_lines(self):
        missing = self.path("missing.vtk")
        r = cli("quality", missing, check=False)
        with self.assertRaises(hexshape.Error) as e:
            hexshape.read(missing)
        self.assertEqual(r.stderr.strip(), "hexshape: error: " + str(e.exception))
        m = hexshape.read(self.perturbed_box(2))
        r = cli("optimize", self.perturbed_box(2), self.path("o.vtk"), "--optimizer", "nope", check=False)
        with self.assertRaises(hexshape.Error) as e:
            hexshape.optimize(m, optimizer="nope")
        self.assertEqual(r.stderr.strip(), "hexshape: error: " + str(e.exception))
        with self.assertRaises(TypeError):
            hexshape.optimize(m, not_an_option=1)

    def test_registries(self):
        metrics, optimizers = hexshape.metrics(), hexshape.optimizers()
        for name in ("condition", "mean-ratio", "modified-winslow", "inverse-condition"):
            self.assertTrue(metrics[name])
        for name in ("worst-cg", "paper-cg", "lbfgs", "laplace", "smart-laplace", "nlopt:"):
            self.assertTrue(optimizers[name])
        self.assertIn(".exo", hexshape.formats()["exodus"][1])


class NumpyMetric(Base):
    @classmethod
    def setUpClass(cls):
        cls.error = hexshape.register_metric("numpy-mean-ratio", mean_ratio, "mean ratio in numpy")

    def test_gradient_checked_and_same_values_as_the_cpp_kernel(self):
        self.assertLess(self.error, 1e-6)
        self.assertEqual(hexshape.metrics()["numpy-mean-ratio"], "mean ratio in numpy")
        rng = np.random.default_rng(3)
        T = np.eye(3) + 0.3 * rng.standard_normal((50, 3, 3))
        T = T[np.linalg.det(T) > 0]
        mu_py, g_py = hexshape._hexshape.evaluate_corners("numpy-mean-ratio", T)
        mu_c, g_c = hexshape._hexshape.evaluate_corners("mean-ratio", T)
        np.testing.assert_allclose(mu_py, mu_c, rtol=1e-12)
        np.testing.assert_allclose(g_py, g_c, rtol=1e-10, atol=1e-12)

    def test_bad_gradients_and_shapes_are_refused(self):
        def wrong(T):
            mu, g = mean_ratio(T)
            return mu, 1.01 * g
        with self.assertRaises(hexshape.Error) as e:
            hexshape.register_metric("wrong-gradient", wrong)
        self.assertIn("central differences", str(e.exception))
        with self.assertRaises(hexshape.Error):
            hexshape.register_metric("wrong-shape", lambda T: (np.ones(3), T))
        self.assertNotIn("wrong-gradient", hexshape.metrics())

    def test_every_optimizer_takes_it_and_it_matches_the_builtin(self):
        m = hexshape.read(self.perturbed_box(3))
        for optimizer in ("worst-cg", "paper-cg", "lbfgs", "nlopt:LD_LBFGS"):
            kw = dict(optimizer=optimizer, converge=True, max_iterations=10, threads=1)
            a, sa = hexshape.optimize(m, metric="numpy-mean-ratio", **kw)
            b, sb = hexshape.optimize(m, metric="mean-ratio", **kw)
            self.assertEqual(sa["after"]["tangled"], 0, optimizer)
            self.assertLess(sa["after"]["condition"]["max"], sa["before"]["condition"]["max"], optimizer)
            # The same metric in other arithmetic: the same path to rounding.
            self.assertAlmostEqual(sa["after"]["condition"]["max"], sb["after"]["condition"]["max"], 6, optimizer)

    def test_quad_corners_come_four_at_a_time_and_match_the_builtin(self):
        sizes = []

        def recording(T):
            if T.shape[1:] == (2, 2):
                sizes.append(len(T))
            return mean_ratio(T)
        hexshape.register_metric("recording-mean-ratio", recording)
        sizes.clear()  # the registration's gradient check used its own batches
        shared = os.path.join(SHARED or "", "meshes", "mesquite", "quads", "horse20x10_2_4.vtk")
        if not os.path.exists(shared):
            self.skipTest("no shared quad mesh")
        m = hexshape.read(shared)
        kw = dict(optimizer="lbfgs", converge=True, max_iterations=10, threads=1)
        a, sa = hexshape.optimize(m, metric="recording-mean-ratio", **kw)
        b, sb = hexshape.optimize(m, metric="mean-ratio", **kw)
        self.assertTrue(sizes)
        self.assertEqual(max(sizes), 4)
        self.assertEqual(sa["after"]["tangled"], 0)
        self.assertAlmostEqual(sa["after"]["condition"]["max"], sb["after"]["condition"]["max"], 6)

    def test_errors_inside_the_metric_become_exceptions(self):
        calls = []

        def fails_later(T):
            calls.append(1)
            if len(calls) > 60:
                raise RuntimeError("boom")
            return mean_ratio(T)
        hexshape.register_metric("fails-later", fails_later)
        with self.assertRaises(ValueError) as e:
            hexshape.optimize(hexshape.read(self.perturbed_box(3)), metric="fails-later", converge=True, threads=2)
        self.assertIn("boom", str(e.exception))

    def test_run_an_experiment_with_it(self):
        spec = {"name": "py", "mesh": {"generator": "box", "cells": 3, "perturb": {"amplitude": 0.2, "seed": 1}},
                "metric": "numpy-mean-ratio", "optimizer": "worst-cg",
                "problem": {"threads": 1, "cull": False, "floor": 0}, "stop": {"max_iterations": 5, "at_target": False},
                "outputs": {"meshes": "none"}}
        results = hexshape.run(spec)
        self.assertEqual(results["status"], "complete")
        self.assertEqual(len(results["runs"]), 1)
        run = results["runs"][0]
        self.assertEqual(run["spec"]["metric"], "numpy-mean-ratio")
        self.assertLess(run["after"]["condition"]["max"], run["before"]["condition"]["max"])


class Interrupt(Base):
    def test_ctrl_c_stops_at_the_next_iteration(self):
        # Large enough that converging takes seconds on an idle machine, so the signal always
        # arrives during the run.
        path = self.perturbed_box(40)
        code = textwrap.dedent("""
            import sys, hexshape
            m = hexshape.read(sys.argv[1])
            print("ready", flush=True)
            _, s = hexshape.optimize(m, converge=True, optimizer="paper-cg", time_limit=60, threads=1)
            print(s["status"], flush=True)
        """)
        p = subprocess.Popen([sys.executable, "-c", code, path], stdout=subprocess.PIPE, text=True,
                             env=dict(os.environ))
        self.assertEqual(p.stdout.readline().strip(), "ready")
        time.sleep(1.0)
        start = time.time()
        p.send_signal(signal.SIGINT)
        out, _ = p.communicate(timeout=30)
        self.assertEqual(out.strip(), "interrupted")
        self.assertLess(time.time() - start, 10)
        self.assertEqual(p.returncode, 0)


if __name__ == "__main__":
    unittest.main()
