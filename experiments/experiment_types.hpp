#pragma once
// What an experiment spec's "type" runs: a Registry (mesh/registry.hpp) of types, each with a
// one-line description (help texts and experiments/README.md list them). A type reads and
// validates the whole spec once, before anything runs, into the typed ExperimentSpec; `run` gets
// that typed spec and never reads the JSON again. "optimize" (the default) is the runner of
// runner.hpp; the studies ("level-set", "convexity", "segment") keep their typed spec in
// ExperimentSpec::study. Add a type to the table in experiment_types.cpp, or at run time with
// experiment_types().add(...).
#include "experiments/run_context.hpp"
#include "experiments/spec.hpp"
#include "mesh/registry.hpp"

#include <functional>

namespace hexshape::experiments {

struct ExperimentType {
  // Fills the type's part of `spec` from the JSON (spec.raw), throwing InputError naming the JSON
  // path. Called by parse_experiment, after name, description and type are read.
  std::function<void(ExperimentSpec& spec)> parse;
  // Runs the parsed spec and returns its result JSON (optimize: merged at the top level of
  // results.json; the others: under "result"). A result with "interrupted": true makes
  // `hexshape run` exit 130.
  std::function<Json(const ExperimentSpec& spec, const RunContext& context)> run;
};

Registry<ExperimentType>& experiment_types();

}  // namespace hexshape::experiments
