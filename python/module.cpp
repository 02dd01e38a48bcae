// The `hexshape` Python module's C++ half (_hexshape): a thin layer over the library API (mesh
// files, quality, optimize, experiment files, the metric and optimizer registries), never a
// second implementation. hexshape/__init__.py builds the Python API on it (keyword arguments,
// JSON <-> dict, meshio, the numpy metric's gradient check).
//
// Arrays: a Mesh owns a CellMesh; `points`, `cells` and `fixed` are numpy views of its storage
// (Eigen's 3 x n column-major points are a C-contiguous (n, 3) array; cells are std::array<int, K>
// rows), so reading them copies nothing. Building a Mesh from arrays copies them once.
#include "boundary/surface_deviation.hpp"
#include "experiments/experiment_file.hpp"
#include "mesh/error.hpp"
#include "mesh/mesh_file.hpp"
#include "metrics/kernel_metric.hpp"
#include "metrics/quality.hpp"
#include "metrics/registry.hpp"
#include "optimizers/optimize.hpp"
#include "optimizers/presets.hpp"
#include "optimizers/registry.hpp"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <csignal>
#include <deque>
#include <mutex>
#include <optional>
#include <utility>

namespace py = pybind11;

namespace hexshape::python {
namespace {

// ---------------------------------------------------------------------------------------------
// Mesh

struct Mesh {
  std::optional<mesh::HexMesh> hex;
  std::optional<mesh::QuadMesh> quad;
  std::string source;        // the file it was read from, or ""
  std::size_t skipped = 0;   // cells of the file that are not of this kind

  int corners() const { return hex ? 8 : 4; }
  template <class F>
  decltype(auto) visit(F&& f) {
    return hex ? f(*hex) : f(*quad);
  }
  template <class F>
  decltype(auto) visit(F&& f) const {
    return hex ? f(*hex) : f(*quad);
  }
};

template <int K>
void fill(mesh::CellMesh<K>& m, py::array_t<double, py::array::c_style | py::array::forcecast> points,
          py::array_t<long long, py::array::c_style | py::array::forcecast> cells, py::object fixed) {
  if (points.ndim() != 2 || points.shape(1) != 3) throw py::value_error("points: expected shape (n, 3)");
  const auto n = points.shape(0);
  m.points.resize(3, n);
  std::memcpy(m.points.data(), points.data(), sizeof(double) * 3 * static_cast<std::size_t>(n));
  if (!m.points.allFinite()) throw py::value_error("points: a coordinate is not a finite number");
  const auto c = cells.unchecked<2>();
  m.cells.resize(static_cast<std::size_t>(cells.shape(0)));
  for (py::ssize_t e = 0; e < cells.shape(0); ++e)
    for (int k = 0; k < K; ++k) {
      const long long v = c(e, k);
      if (v < 0 || v >= n)
        throw py::value_error("cells: cell " + std::to_string(e) + " uses node " + std::to_string(v) +
                              ", out of range [0, " + std::to_string(n) + ")");
      m.cells[static_cast<std::size_t>(e)][static_cast<std::size_t>(k)] = static_cast<int>(v);
    }
  m.fixed.clear();
  if (!fixed.is_none()) {
    auto f = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(fixed);
    if (!f || f.ndim() != 1 || f.shape(0) != n) throw py::value_error("fixed: expected shape (n,) of booleans");
    m.fixed.assign(f.data(), f.data() + n);
  }
}

Mesh make_mesh(py::array points, py::array cells, py::object fixed) {
  Mesh m;
  if (cells.ndim() != 2 || (cells.shape(1) != 8 && cells.shape(1) != 4))
    throw py::value_error("cells: expected shape (m, 8) for hexahedra or (m, 4) for quadrilaterals");
  if (cells.shape(1) == 8) fill(m.hex.emplace(), points, cells, fixed);
  else fill(m.quad.emplace(), points, cells, fixed);
  return m;
}

py::array points_view(Mesh& m, py::handle owner) {
  return m.visit([&](auto& cm) {
    return py::array(py::dtype::of<double>(), {static_cast<py::ssize_t>(cm.num_points()), py::ssize_t{3}},
                     {sizeof(double) * 3, sizeof(double)}, cm.points.data(), owner);
  });
}

py::array cells_view(Mesh& m, py::handle owner) {
  return m.visit([&](auto& cm) {
    constexpr int K = std::decay_t<decltype(cm)>::corners;
    return py::array(py::dtype::of<int>(), {static_cast<py::ssize_t>(cm.num_cells()), py::ssize_t{K}},
                     {sizeof(int) * K, sizeof(int)}, reinterpret_cast<int*>(cm.cells.data()), owner);
  });
}

py::object fixed_view(Mesh& m, py::handle owner) {
  return m.visit([&](auto& cm) -> py::object {
    if (cm.fixed.empty()) return py::none();
    static_assert(sizeof(bool) == sizeof(std::uint8_t));
    return py::array(py::dtype::of<bool>(), {static_cast<py::ssize_t>(cm.fixed.size())}, {sizeof(bool)},
                     reinterpret_cast<bool*>(cm.fixed.data()), owner);
  });
}

Mesh read_file(const std::string& path, const std::string& kind, const std::string& fixed_nodeset) {
  if (kind != "auto" && kind != "hex" && kind != "quad")
    throw py::value_error("kind: expected auto, hex or quad, got '" + kind + "'");
  mesh::MeshFile file = mesh::read_mesh_file(path);
  if (!fixed_nodeset.empty()) mesh::mark_fixed_nodes(file, fixed_nodeset);
  Mesh m;
  m.source = path;
  const bool hex = kind == "hex" || (kind == "auto" && !file.hexes.empty());
  m.skipped = file.other_cells + (hex ? file.quads.size() : file.hexes.size());
  if (hex) m.hex = mesh::take_hex_mesh(std::move(file));
  else m.quad = mesh::take_quad_mesh(std::move(file));
  return m;
}

void write_file(const Mesh& m, const std::string& path, bool binary, bool with_quality) {
  m.visit([&](const auto& cm) {
    mesh::WriteOptions options;
    options.binary = binary;
    if (with_quality) options.cell_fields = metrics::quality_fields(metrics::cell_qualities(cm));
    mesh::write_mesh(path, cm, options);
  });
}

// `hexshape quality --json`, as a JSON text.
std::string quality(const Mesh& m) {
  nlohmann::json j = m.visit([](const auto& cm) {
    return metrics::to_json(metrics::summarize(metrics::cell_qualities(cm), mesh::count_used_nodes(cm)));
  });
  j["mesh"] = m.source.empty() ? nlohmann::json(nullptr) : nlohmann::json(m.source);
  j["kind"] = m.hex ? "hex" : "quad";
  j["skipped_cells"] = m.skipped;
  return j.dump();
}

// `hexshape quality MESH --reference REFERENCE --json`'s "deviation", as a JSON text.
std::string deviation(const Mesh& reference, const Mesh& m) {
  if (!m.hex || !reference.hex) throw InputError("deviation: compares hex meshes' boundary surfaces; a quad mesh was given");
  const boundary::SurfaceDeviation d = boundary::surface_deviation(*reference.hex, *m.hex);
  return optimizers::to_json(d).dump();
}

// ---------------------------------------------------------------------------------------------
// Ctrl-C: while the library runs (without the GIL), SIGINT sets the flag the optimizers check at
// their next iteration, as the CLI's handler does; Python's handler is put back afterwards.

std::atomic<bool> g_interrupted{false};
extern "C" void on_sigint(int) { g_interrupted.store(true); }

class InterruptScope {
 public:
  InterruptScope() {
    g_interrupted.store(false);
    struct sigaction action {};
    action.sa_handler = on_sigint;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &previous_);
  }
  ~InterruptScope() { sigaction(SIGINT, &previous_, nullptr); }

 private:
  struct sigaction previous_ {};
};

// ---------------------------------------------------------------------------------------------
// optimize: the request is built exactly as `hexshape optimize` builds it from its options.

struct OptimizeArgs {
  double p = 2.0;
  std::string metric = "condition";
  // The preset (optimizers/presets.hpp) sets optimizer, floor, culling, gradient, do-no-harm and
  // the polish; each of those given here overrides it, as the CLI's options do.
  std::string preset = "fast";
  bool paper = false;     // synonym for preset "paper"
  std::string optimizer;  // "" = the preset's
  std::optional<double> floor;
  std::string measure = "worst";
  std::optional<bool> cull;
  bool converge = false;
  std::optional<std::string> gradient;
  std::optional<bool> sj_polish;
  std::optional<double> time_limit;
  std::optional<int> max_iterations;
  std::optional<int> threads;
  std::string settings;  // JSON text or ""
  std::string untangle = "auto";
  std::string untangle_method = "auto";
  std::string untangle_settings;
  bool progress = false;
  std::string boundary = "fixed";
  std::string target = "ideal";
  double feature_angle = 35.0;
  double surface_tolerance = optimizers::OptimizeRequest{}.surface_tolerance;
  double max_boundary_displacement = optimizers::OptimizeRequest{}.max_boundary_displacement;
  std::optional<double> max_surface_deviation;  // unset: the surface tolerance, as the CLI
  bool allow_worse = false;
};

optimizers::OptimizeRequest make_request(const OptimizeArgs& a) {
  optimizers::OptimizeRequest request;
  if (a.paper && a.preset != "fast" && a.preset != "paper")
    throw py::value_error("paper=True and preset='" + a.preset + "' contradict each other");
  optimizers::apply(optimizers::preset(a.paper ? "paper" : a.preset), request);
  request.metric = a.metric;
  if (!a.optimizer.empty()) request.optimizer = a.optimizer;
  request.problem.p = a.p;
  if (a.floor) {
    if (*a.floor < 0) throw py::value_error("floor: must be >= 0");
    request.problem.floor = *a.floor;
  }
  if (a.cull) request.problem.cull = *a.cull;
  request.problem.measure = optimizers::parse_element_measure(a.measure);
  if (a.gradient) request.problem.gradient = optimizers::parse_gradient_mode(*a.gradient);
  if (a.time_limit) request.options.time_limit = *a.time_limit;
  if (a.max_iterations) request.options.max_iterations = *a.max_iterations;
  if (a.threads) request.problem.threads = *a.threads;
  request.options.stop_at_target = !a.converge;
  request.options.progress = a.progress;
  request.options.interrupt = &g_interrupted;
  auto parse_json = [](const char* option, const std::string& text) {
    try {
      return nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
      throw py::value_error(std::string(option) + ": not valid JSON: " + e.what());
    }
  };
  if (!a.settings.empty()) request.options.settings = parse_json("settings", a.settings);
  if (!a.untangle_settings.empty()) request.untangling.settings = parse_json("untangle_settings", a.untangle_settings);
  request.untangle = optimizers::parse_untangle_mode(a.untangle);
  request.boundary = optimizers::parse_boundary_mode(a.boundary);
  request.problem.target_matrix = metrics::parse_target_kind(a.target);
  if (!(a.feature_angle >= 1.0 && a.feature_angle <= 179.0))
    throw InputError("feature_angle: expected degrees in [1, 179]");
  request.feature_angle = a.feature_angle;
  if (!(a.surface_tolerance >= 0.0 && a.surface_tolerance <= 0.1))
    throw InputError("surface_tolerance: expected a fraction of the diagonal in [0, 0.1]");
  if (!(a.max_boundary_displacement >= 0.0 && a.max_boundary_displacement <= 1.0))
    throw InputError("max_boundary_displacement: expected a fraction of the diagonal in [0, 1]");
  request.surface_tolerance = a.surface_tolerance;
  request.max_boundary_displacement = a.max_boundary_displacement;
  if (a.max_surface_deviation) {
    if (!(*a.max_surface_deviation >= 0.0 && *a.max_surface_deviation <= 1.0))
      throw InputError("max_surface_deviation: expected a fraction of the diagonal in [0, 1]");
    request.max_surface_deviation = *a.max_surface_deviation;
  }
  if (a.allow_worse) request.do_no_harm = false;
  if (a.sj_polish) request.polish_scaled_jacobian = *a.sj_polish;
  request.untangling.method = optimizers::parse_untangle_method(a.untangle_method);
  optimizers::make_optimizer(request.optimizer);  // unknown names fail before any work
  return request;
}

void rethrow_python_metric_error();

std::pair<Mesh, std::string> optimize(const Mesh& in, const OptimizeArgs& args) {
  const optimizers::OptimizeRequest request = make_request(args);
  Mesh out = in;
  optimizers::OptimizeResult result;
  {
    py::gil_scoped_release release;
    InterruptScope interrupt;
    result = out.visit([&](auto& cm) { return optimizers::optimize(cm, request); });
  }
  rethrow_python_metric_error();
  return {std::move(out), optimizers::to_json(result).dump()};
}

// ---------------------------------------------------------------------------------------------
// Metrics written in numpy: fn(T) -> (mu, dmu_dT) on a batch of corner matrices T (k, 3, 3), and
// optionally (k, 2, 2) for quads. A metric is a KernelMetric over a kernel that hands the eight
// corners of a hex (its SIMD lanes) to fn in one call, so it enters the same registry, objective
// and optimizers as the C++ kernels. Each registered function gets one kernel slot.

constexpr int kSlots = 16;

struct PythonSlot {
  std::string name, formula;
  PyObject* fn = nullptr;  // a strong reference kept for the life of the process, like the registry entry
  bool quads = false;
};
std::deque<PythonSlot> g_slots;  // stable addresses
std::mutex g_error_mutex;
std::string g_error;  // the first error a Python metric raised inside the library, or ""

double fail_corner(const std::string& message) {
  std::lock_guard lock(g_error_mutex);
  if (g_error.empty()) g_error = message;
  return metrics::kInfinity;
}

void rethrow_python_metric_error() {
  std::string error;
  {
    std::lock_guard lock(g_error_mutex);
    std::swap(error, g_error);
  }
  if (!error.empty()) throw py::value_error(error);
}

// Calls slot.fn on k corner matrices (row-major 3x3 or 2x2 each); mu (k) and, when grad is
// given, dmu_dT (k x n x n, row-major). Errors (an exception, a wrong shape) give +infinity and
// are raised in Python when the library call returns (exceptions cannot cross OpenMP regions).
template <int N>
bool call_python(const PythonSlot& slot, int k, const double* T, double* mu, double* grad) {
  py::gil_scoped_acquire gil;
  try {
    py::array_t<double> batch({k, N, N});
    std::memcpy(batch.mutable_data(), T, sizeof(double) * k * N * N);
    py::object r = py::handle(slot.fn)(batch);
    auto tuple = r.cast<py::tuple>();
    if (tuple.size() != 2) throw std::runtime_error("expected (mu, dmu_dT)");
    auto m = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(tuple[0]);
    auto g = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(tuple[1]);
    if (!m || m.size() != k) throw std::runtime_error("mu: expected shape (" + std::to_string(k) + ",)");
    if (!g || g.size() != k * N * N)
      throw std::runtime_error("dmu_dT: expected shape (" + std::to_string(k) + ", " + std::to_string(N) + ", " +
                               std::to_string(N) + ")");
    std::memcpy(mu, m.data(), sizeof(double) * k);
    if (grad) std::memcpy(grad, g.data(), sizeof(double) * k * N * N);
    return true;
  } catch (const std::exception& e) {
    fail_corner("metric '" + slot.name + "': " + e.what());
    for (int i = 0; i < k; ++i) mu[i] = metrics::kInfinity;
    if (grad) std::fill(grad, grad + k * N * N, 0.0);
    return false;
  }
}

template <int Slot>
struct PythonKernel {
  static inline std::string_view kName = "python";
  static inline std::string_view kFormula = "numpy";
  static const PythonSlot& slot() { return g_slots[Slot]; }

  template <class S>
  static S mu3(const metrics::CornerTerms<S>& t, metrics::M3<S>* g) {
    constexpr int k = std::is_same_v<S, double> ? 1 : 8;
    alignas(64) double T[k * 9], mu[k], grad[k * 9];
    auto lane = [](const S& s, int i) -> double {
      if constexpr (std::is_same_v<S, double>) return s;
      else return s[i];
    };
    for (int i = 0; i < k; ++i)
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) T[9 * i + 3 * r + c] = lane(t.T.c[c][r], i);
    call_python<3>(slot(), k, T, mu, g ? grad : nullptr);
    S out;
    if constexpr (std::is_same_v<S, double>) {
      out = mu[0];
      if (g)
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) g->c[c][r] = grad[3 * r + c];
    } else {
      for (int i = 0; i < k; ++i) out[i] = mu[i];
      if (g)
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c)
            for (int i = 0; i < k; ++i) g->c[c][r][i] = grad[9 * i + 3 * r + c];
    }
    return out;
  }

  static double mu2(const Eigen::Matrix2d& T, Eigen::Matrix2d* g) {
    double mu = 0;
    quad_batch(&T, 1, &mu, g);
    return mu;
  }
  // A quad's four corners in one call of the function, as a (4, 2, 2) batch.
  static void mu2_corners(const Eigen::Matrix2d* T, double* mu, Eigen::Matrix2d* g) { quad_batch(T, 4, mu, g); }

  // Corners with det T <= 0 are +infinity and are not handed to the function (it may assume
  // det T > 0).
  static void quad_batch(const Eigen::Matrix2d* T, int count, double* mu, Eigen::Matrix2d* g) {
    if (!slot().quads) {
      const double fail = fail_corner("metric '" + slot().name + "' has no quad form (its function rejected (k, 2, 2) batches)");
      for (int k = 0; k < count; ++k) mu[k] = fail;
      return;
    }
    double t[16], out[4], grad[16];
    int index[4], n = 0;
    for (int k = 0; k < count; ++k) {
      mu[k] = metrics::kInfinity;
      if (!(T[k].determinant() > 0.0)) continue;
      const double* in = T[k].data();  // column-major: T(0,0), T(1,0), T(0,1), T(1,1)
      t[4 * n] = in[0];
      t[4 * n + 1] = in[2];
      t[4 * n + 2] = in[1];
      t[4 * n + 3] = in[3];
      index[n++] = k;
    }
    if (n == 0) return;
    call_python<2>(slot(), n, t, out, g ? grad : nullptr);
    for (int i = 0; i < n; ++i) {
      mu[index[i]] = out[i];
      if (g) g[index[i]] << grad[4 * i], grad[4 * i + 1], grad[4 * i + 2], grad[4 * i + 3];
    }
  }
};

template <int Slot>
metrics::MetricFactory factory_for() {
  return [] { return std::make_unique<metrics::KernelMetric<PythonKernel<Slot>>>(); };
}

template <std::size_t... I>
metrics::MetricFactory factory_for_slot(int slot, std::index_sequence<I...>) {
  metrics::MetricFactory f;
  ((slot == static_cast<int>(I) ? (f = factory_for<static_cast<int>(I)>(), 0) : 0), ...);
  return f;
}

template <std::size_t... I>
void set_kernel_names(int slot, std::index_sequence<I...>) {
  ((slot == static_cast<int>(I) ? (PythonKernel<static_cast<int>(I)>::kName = g_slots[I].name,
                                   PythonKernel<static_cast<int>(I)>::kFormula = g_slots[I].formula, 0)
                                : 0),
   ...);
}

void register_python_metric(const std::string& name, py::object fn, const std::string& description, bool quads) {
  if (metrics::has_metric(name)) throw py::value_error("metric '" + name + "' is already registered");
  if (static_cast<int>(g_slots.size()) >= kSlots)
    throw py::value_error("at most " + std::to_string(kSlots) + " Python metrics can be registered in one process");
  const int slot = static_cast<int>(g_slots.size());
  g_slots.push_back({name, description, fn.inc_ref().ptr(), quads});
  set_kernel_names(slot, std::make_index_sequence<kSlots>{});
  metrics::register_metric(name, description, factory_for_slot(slot, std::make_index_sequence<kSlots>{}));
}

// One evaluation of metric `name` on corner matrices (k, 3, 3) through the registry, as the
// optimizers see it; for tests and for timing a metric against the C++ kernels.
py::tuple evaluate_corners(const std::string& name, py::array_t<double, py::array::c_style | py::array::forcecast> T) {
  if (T.ndim() != 3 || T.shape(1) != 3 || T.shape(2) != 3) throw py::value_error("T: expected shape (k, 3, 3)");
  const auto metric = metrics::make_metric(name);
  const py::ssize_t k = T.shape(0);
  py::array_t<double> mu(k), grad({k, py::ssize_t{3}, py::ssize_t{3}});
  const double* t = T.data();
  double* m = mu.mutable_data();
  double* g = grad.mutable_data();
  {
    py::gil_scoped_release release;
    for (py::ssize_t i = 0; i < k; ++i) {
      const Eigen::Matrix3d Ti = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(t + 9 * i);
      Eigen::Matrix3d gi;
      m[i] = metric->corner(Ti, &gi);
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(g + 9 * i) = gi;
    }
  }
  rethrow_python_metric_error();
  return py::make_tuple(mu, grad);
}

// ---------------------------------------------------------------------------------------------
// run: an experiment file, as `hexshape run` runs it; results.json's content as JSON text.

py::tuple run_file(const std::string& spec_file, const std::string& out_dir, int threads, bool quiet) {
  experiments::RunContext options;
  options.out_dir = out_dir;
  options.threads = threads;
  options.quiet = quiet;
  options.interrupt = &g_interrupted;
  experiments::RunOutcome outcome;
  {
    py::gil_scoped_release release;
    InterruptScope interrupt;
    outcome = experiments::run_experiment_file(spec_file, options);
  }
  rethrow_python_metric_error();
  return py::make_tuple(outcome.status, outcome.results.dump());
}

}  // namespace
}  // namespace hexshape::python

PYBIND11_MODULE(_hexshape, m) {
  using namespace hexshape::python;
  namespace hs = hexshape;
  m.doc() = "hexshape's C++ core; use the `hexshape` package";
  // Never destroyed: a Python object must not be released after the interpreter has finalized.
  static auto* error = new py::exception<hs::InputError>(m, "Error", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const hs::InputError& e) {
      PyErr_SetString(error->ptr(), e.what());
    }
  });

  py::class_<Mesh>(m, "Mesh", py::buffer_protocol())
      .def(py::init(&make_mesh), py::arg("points"), py::arg("cells"), py::arg("fixed") = py::none())
      .def_property(
          "points", [](py::object self) { return points_view(self.cast<Mesh&>(), self); },
          [](Mesh& mesh, py::array points) {
            mesh.visit([&](auto& cm) {
              auto p = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(points);
              if (!p || p.ndim() != 2 || p.shape(0) != cm.num_points() || p.shape(1) != 3)
                throw py::value_error("points: expected shape (" + std::to_string(cm.num_points()) + ", 3)");
              std::memcpy(cm.points.data(), p.data(), sizeof(double) * 3 * static_cast<std::size_t>(cm.num_points()));
            });
          },
          "(n, 3) float64 view of the node coordinates (writable; no copy)")
      .def_property_readonly(
          "cells", [](py::object self) { return cells_view(self.cast<Mesh&>(), self); },
          "(m, 8) or (m, 4) int32 view of the cells' node indices (no copy)")
      .def_property(
          "fixed", [](py::object self) { return fixed_view(self.cast<Mesh&>(), self); },
          [](Mesh& mesh, py::object fixed) {
            mesh.visit([&](auto& cm) {
              if (fixed.is_none()) return cm.fixed.clear();
              auto f = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(fixed);
              if (!f || f.ndim() != 1 || f.shape(0) != cm.num_points())
                throw py::value_error("fixed: expected shape (" + std::to_string(cm.num_points()) + ",) of booleans");
              cm.fixed.assign(f.data(), f.data() + cm.num_points());
            });
          },
          "(n,) bool view of the fixed flags, or None")
      .def_property_readonly("kind", [](const Mesh& mesh) { return mesh.hex ? "hex" : "quad"; })
      .def_property_readonly("source", [](const Mesh& mesh) { return mesh.source; })
      .def_property_readonly("num_points", [](const Mesh& mesh) { return mesh.visit([](const auto& c) { return c.num_points(); }); })
      .def_property_readonly("num_cells", [](const Mesh& mesh) { return mesh.visit([](const auto& c) { return c.num_cells(); }); })
      .def("copy", [](const Mesh& mesh) { return Mesh(mesh); })
      .def("__repr__", [](const Mesh& mesh) {
        return mesh.visit([&](const auto& c) {
          return "<hexshape.Mesh " + std::to_string(c.num_points()) + " points, " + std::to_string(c.num_cells()) +
                 (mesh.hex ? " hexahedra" : " quadrilaterals") + ">";
        });
      });

  py::class_<OptimizeArgs>(m, "OptimizeArgs")
      .def(py::init<>())
      .def_readwrite("p", &OptimizeArgs::p)
      .def_readwrite("metric", &OptimizeArgs::metric)
      .def_readwrite("preset", &OptimizeArgs::preset)
      .def_readwrite("optimizer", &OptimizeArgs::optimizer)
      .def_readwrite("paper", &OptimizeArgs::paper)
      .def_readwrite("floor", &OptimizeArgs::floor)
      .def_readwrite("measure", &OptimizeArgs::measure)
      .def_readwrite("cull", &OptimizeArgs::cull)
      .def_readwrite("converge", &OptimizeArgs::converge)
      .def_readwrite("gradient", &OptimizeArgs::gradient)
      .def_readwrite("sj_polish", &OptimizeArgs::sj_polish)
      .def_readwrite("time_limit", &OptimizeArgs::time_limit)
      .def_readwrite("max_iterations", &OptimizeArgs::max_iterations)
      .def_readwrite("threads", &OptimizeArgs::threads)
      .def_readwrite("settings", &OptimizeArgs::settings)
      .def_readwrite("untangle", &OptimizeArgs::untangle)
      .def_readwrite("untangle_method", &OptimizeArgs::untangle_method)
      .def_readwrite("untangle_settings", &OptimizeArgs::untangle_settings)
      .def_readwrite("progress", &OptimizeArgs::progress)
      .def_readwrite("boundary", &OptimizeArgs::boundary)
      .def_readwrite("target", &OptimizeArgs::target)
      .def_readwrite("feature_angle", &OptimizeArgs::feature_angle)
      .def_readwrite("surface_tolerance", &OptimizeArgs::surface_tolerance)
      .def_readwrite("max_boundary_displacement", &OptimizeArgs::max_boundary_displacement)
      .def_readwrite("max_surface_deviation", &OptimizeArgs::max_surface_deviation)
      .def_readwrite("allow_worse", &OptimizeArgs::allow_worse);

  m.def("read", &read_file, py::arg("path"), py::arg("kind") = "auto", py::arg("fixed_nodeset") = "");
  m.def("write", &write_file, py::arg("mesh"), py::arg("path"), py::arg("binary") = true, py::arg("with_quality") = false);
  m.def("quality_json", &quality);
  m.def("deviation_json", &deviation);
  m.def("optimize", &optimize);
  m.def("run_file", &run_file);
  m.def("register_metric", &register_python_metric);
  m.def("evaluate_corners", &evaluate_corners);
  m.def("metric_entries", [] {
    std::vector<std::pair<std::string, std::string>> out;
    for (const auto& e : hs::metrics::metric_entries()) out.emplace_back(e.name, e.description);
    return out;
  });
  m.def("optimizer_entries", [] {
    std::vector<std::pair<std::string, std::string>> out;
    for (const auto& e : hs::optimizers::optimizer_entries()) out.emplace_back(e.name, e.description);
    return out;
  });
  m.def("format_entries", [] {
    std::vector<std::tuple<std::string, std::string, std::vector<std::string>>> out;
    for (const auto& e : hs::mesh::mesh_formats().entries()) out.emplace_back(e.name, e.description, e.value.extensions);
    return out;
  });
}
