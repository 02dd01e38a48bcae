#include "experiments/experiment_file.hpp"

#include "experiments/experiment_types.hpp"
#include "experiments/provenance.hpp"
#include "experiments/spec.hpp"
#include "mesh/atomic_file.hpp"

namespace hexshape::experiments {

ResultsWriter::ResultsWriter(std::filesystem::path out_dir, const ExperimentSpec& spec, int threads_option)
    : out_dir_(std::move(out_dir)), optimize_(spec.type == "optimize"), start_(std::chrono::steady_clock::now()) {
  head_ = {{"hexshape", build_info()},
           {"machine", machine_info()},
           {"spec_file", spec.source.empty() ? Json(nullptr) : Json(spec.source.string())},
           {"name", spec.name},
           {"type", spec.type},
           {"spec", spec.raw},
           {"threads_option", threads_option},
           {"started", utc_timestamp()}};
}

Json ResultsWriter::write(const Json& partial, const std::string& status) {
  Json j = head_;
  j["status"] = status;
  j["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  j["finished"] = utc_timestamp();
  if (optimize_) {
    for (const auto& [key, value] : partial.items())
      if (key != "status" && key != "seconds") j[key] = value;
  } else {
    j["result"] = partial;
  }
  std::filesystem::create_directories(out_dir_);
  mesh::write_file_atomically(out_dir_ / "results.json", j.dump(2) + "\n");
  written_ = true;
  return j;
}

namespace {

// The runner reports "complete" for the runs so far while it is still going.
std::string checkpoint_status(const Json& partial) {
  const std::string status = partial.value("status", std::string("running"));
  return status == "complete" ? "running" : status;
}

}  // namespace

RunFileOutcome run_experiment_file(const std::filesystem::path& spec_file, const RunFileOptions& options) {
  const ExperimentSpec spec = load_experiment(spec_file);  // validates everything
  const ExperimentType* type = find_experiment_type(spec.type);
  ResultsWriter writer(options.out_dir, spec, options.threads);

  ExperimentContext context;
  context.out_dir = options.out_dir;
  context.spec_dir = spec.base_dir;
  context.threads = options.threads;
  context.quiet = options.quiet;
  context.interrupt = options.interrupt;
  context.checkpoint = [&](const Json& partial) { writer.write(partial, checkpoint_status(partial)); };
  std::filesystem::create_directories(options.out_dir);
  Json result;
  try {
    result = type->run(spec.raw, context);
  } catch (const std::exception& e) {
    // The optimize runner's checkpoint has already recorded the failure; other types may not
    // checkpoint, so make sure results.json exists and says what went wrong.
    if (!writer.written()) writer.write(Json{{"error", e.what()}}, "failed");
    throw;
  }
  const bool interrupted = (result.is_object() && (result.value("status", std::string()) == "interrupted" ||
                                                   result.value("interrupted", false))) ||
                           (options.interrupt && options.interrupt->load());
  RunFileOutcome outcome;
  outcome.status = interrupted ? "interrupted" : "complete";
  outcome.results = writer.write(result, outcome.status);
  return outcome;
}

ExperimentResult run_and_record(const ExperimentSpec& spec, RunnerOptions options) {
  if (options.out_dir.empty()) return run_experiment(spec, options);
  ResultsWriter writer(options.out_dir, spec, options.threads);
  options.checkpoint = [&](const Json& partial) { writer.write(partial, checkpoint_status(partial)); };
  ExperimentResult result = run_experiment(spec, options);
  writer.write(result_to_json(spec, result), result.status);
  return result;
}

}  // namespace hexshape::experiments
