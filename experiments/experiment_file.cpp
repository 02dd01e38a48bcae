#include "experiments/experiment_file.hpp"

#include "experiments/experiment_types.hpp"
#include "experiments/provenance.hpp"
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
  if (out_dir_.empty()) return j;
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

// Every checkpoint rewrites results.json, then tells the caller's own checkpoint, if any.
void record_checkpoints(RunContext& context, ResultsWriter& writer) {
  context.checkpoint = [&writer, next = std::move(context.checkpoint)](const Json& partial) {
    writer.write(partial, checkpoint_status(partial));
    if (next) next(partial);
  };
}

}  // namespace

RunOutcome record_experiment(const ExperimentSpec& spec, RunContext context) {
  const ExperimentType type = experiment_types().get(spec.type).value;
  ResultsWriter writer(context.out_dir, spec, context.threads);
  record_checkpoints(context, writer);
  if (!context.out_dir.empty()) std::filesystem::create_directories(context.out_dir);
  Json result;
  try {
    result = type.run(spec, context);
  } catch (const std::exception& e) {
    // The optimize runner's checkpoint has already recorded the failure; other types may not
    // checkpoint, so make sure results.json exists and says what went wrong.
    if (!writer.written()) writer.write(Json{{"error", e.what()}}, "failed");
    throw;
  }
  const bool interrupted = (result.is_object() && (result.value("status", std::string()) == "interrupted" ||
                                                   result.value("interrupted", false))) ||
                           (context.interrupt && context.interrupt->load());
  RunOutcome outcome;
  outcome.status = interrupted ? "interrupted" : "complete";
  outcome.results = writer.write(result, outcome.status);
  return outcome;
}

RunOutcome run_experiment_file(const std::filesystem::path& spec_file, const RunContext& context) {
  return record_experiment(load_experiment(spec_file), context);
}

ExperimentResult run_and_record(const ExperimentSpec& spec, RunContext context) {
  ResultsWriter writer(context.out_dir, spec, context.threads);
  record_checkpoints(context, writer);
  ExperimentResult result = run_experiment(spec, context);
  writer.write(result_to_json(spec, result), result.status);
  return result;
}

}  // namespace hexshape::experiments
