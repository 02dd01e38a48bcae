// A command-line front end to Mesquite for bench/peers/run_peers.sh (Mesquite's own standalone
// build has no command-line tools): reads an ASCII legacy VTK hex mesh, fixes its boundary (the
// skin) and any nodes its `fixed` point scalar marks, runs one method, writes the result.
//   mesquite_peer laplace|shape|condition-cg IN.vtk OUT.vtk [TIME_LIMIT_SECONDS]
//   laplace       LaplaceWrapper (Laplacian smoothing, Mesquite's fastest)
//   shape         ShapeImprover (mean-ratio target metric; untangles first when needed)
//   condition-cg  the mean of the element condition numbers (ConditionNumberQualityMetric,
//                 Knupp's corner condition numbers averaged per element), global conjugate
//                 gradient, until the objective improves by less than 1e-6 relative per step
// Prints "seconds <optimizing time>" on stdout; exit 1 with Mesquite's message on an error.
#include "Mesquite_all_headers.hpp"

#include <chrono>
#include <cstdlib>
#include <iostream>
#include <string>

namespace msq = MESQUITE_NS;

namespace {

bool failed(const msq::MsqError& err, const char* what) {
  if (!err) return false;
  std::cerr << "mesquite_peer: " << what << ": " << err << std::endl;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::cerr << "usage: mesquite_peer laplace|shape|condition-cg IN.vtk OUT.vtk [TIME_LIMIT_SECONDS]\n";
    return 2;
  }
  const std::string method = argv[1];
  const double time_limit = argc > 4 ? std::atof(argv[4]) : 0.0;
  msq::MsqError err;
  msq::MeshImpl mesh;
  mesh.read_vtk(argv[2], err);
  if (failed(err, "reading the mesh")) return 1;
  mesh.mark_skin_fixed(err, false);  // keep the file's own fixed flags, add the boundary
  if (failed(err, "marking the boundary fixed")) return 1;

  const auto start = std::chrono::steady_clock::now();
  if (method == "laplace") {
    msq::LaplaceWrapper laplace;
    if (time_limit > 0) laplace.set_cpu_time_limit(time_limit);
    laplace.run_instructions(&mesh, err);
  } else if (method == "shape") {
    msq::ShapeImprover shape;
    if (time_limit > 0) shape.set_cpu_time_limit(time_limit);
    shape.run_instructions(&mesh, err);
  } else if (method == "condition-cg") {
    msq::ConditionNumberQualityMetric metric;
    msq::LPtoPTemplate objective(&metric, 1, err);
    if (failed(err, "objective")) return 1;
    msq::ConjugateGradient cg(&objective);
    cg.use_global_patch();
    msq::TerminationCriterion inner;
    inner.add_relative_successive_improvement(1e-6);
    if (time_limit > 0) inner.add_cpu_time(time_limit);
    cg.set_inner_termination_criterion(&inner);
    msq::InstructionQueue queue;
    queue.set_master_quality_improver(&cg, err);
    if (failed(err, "instruction queue")) return 1;
    queue.run_instructions(&mesh, err);
  } else {
    std::cerr << "mesquite_peer: unknown method '" << method << "' (laplace, shape, condition-cg)\n";
    return 2;
  }
  if (failed(err, method.c_str())) return 1;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  mesh.write_vtk(argv[3], err);
  if (failed(err, "writing the mesh")) return 1;
  std::cout << "seconds " << seconds << std::endl;
  return 0;
}
