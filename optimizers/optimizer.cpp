#include "optimizers/optimizer.hpp"

#include "mesh/atomic_file.hpp"

#include <cmath>
#include <sstream>

namespace hexshape::optimizers {
namespace {
nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
}  // namespace

std::string to_string(Status s) {
  switch (s) {
    case Status::kTargetReached: return "target-reached";
    case Status::kLocalMinimum: return "local-minimum";
    case Status::kConverged: return "converged";
    case Status::kTimeLimit: return "time-limit";
    case Status::kIterationLimit: return "iteration-limit";
    case Status::kEvaluationLimit: return "evaluation-limit";
    case Status::kInterrupted: return "interrupted";
    case Status::kTangled: return "tangled";
    case Status::kFailed: return "failed";
  }
  return "unknown";
}

nlohmann::json to_json(const IterateQuality& q) {
  return {{"mean_condition", number(q.mean_condition)},
          {"max_condition", number(q.max_condition)},
          {"max_worst_corner", number(q.max_worst_corner)},
          {"max_rms_corner", number(q.max_rms_corner)},
          {"mean_worst_corner", number(q.mean_worst_corner)},
          {"mean_rms_corner", number(q.mean_rms_corner)},
          {"min_scaled_jacobian", number(q.min_scaled_jacobian)},
          {"tangled", q.tangled},
          {"above_target", q.above_target}};
}

nlohmann::json to_json(const TraceRow& r) {
  return {{"iteration", r.iteration},
          {"objective", number(r.objective)},
          {"max_gradient", number(r.max_gradient)},
          {"mean_condition", number(r.mean_condition)},
          {"max_condition", number(r.max_condition)},
          {"min_scaled_jacobian", number(r.min_scaled_jacobian)},
          {"evaluations", r.evaluations},
          {"gradient_evaluations", r.gradient_evaluations},
          {"seconds", r.seconds}};
}

nlohmann::json to_json(const Summary& s, bool with_trace) {
  nlohmann::json j = {{"optimizer", s.optimizer},
                      {"status", to_string(s.status)},
                      {"reason", s.reason},
                      {"iterations", s.iterations},
                      {"evaluations", s.evaluations},
                      {"gradient_evaluations", s.gradient_evaluations},
                      {"wall_seconds", s.wall_seconds},
                      {"cpu_seconds", s.cpu_seconds},
                      {"initial_objective", number(s.initial_objective)},
                      {"final_objective", number(s.final_objective)},
                      {"initial", to_json(s.initial)},
                      {"final", to_json(s.final)}};
  if (with_trace) {
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& r : s.trace) rows.push_back(to_json(r));
    j["trace"] = std::move(rows);
  }
  return j;
}

std::string trace_csv(const std::vector<TraceRow>& trace) {
  std::ostringstream out;
  out.precision(10);
  out << "iteration,objective,max_gradient,mean_condition,max_condition,min_scaled_jacobian,evaluations,"
         "gradient_evaluations,seconds\n";
  for (const auto& r : trace)
    out << r.iteration << ',' << r.objective << ',' << r.max_gradient << ',' << r.mean_condition << ','
        << r.max_condition << ',' << r.min_scaled_jacobian << ',' << r.evaluations << ',' << r.gradient_evaluations
        << ',' << r.seconds << '\n';
  return out.str();
}

void write_trace_csv(const std::string& path, const std::vector<TraceRow>& trace) {
  mesh::write_file_atomically(path, trace_csv(trace));
}

}  // namespace hexshape::optimizers
