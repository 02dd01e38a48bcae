#pragma once
// Optimizers by name: "paper-cg", "laplace", "smart-laplace", ..., and "nlopt:<ALGORITHM>" for
// any NLopt algorithm. Built-ins are listed in registry.cpp with a one-line description, how to
// check their settings without a mesh, and whether they may return a tangled mesh; programs and
// tests may add their own.
#include "mesh/registry.hpp"
#include "optimizers/optimizer.hpp"

#include <nlohmann/json.hpp>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace hexshape::optimizers {

using OptimizerFactory = std::function<std::unique_ptr<Optimizer>(const std::string& name)>;
// Throws InputError ("settings.<key>: ...", as minimize would) when `settings` is not valid for
// the optimizer `name` (the full name, e.g. "nlopt:LD_MMA").
using SettingsCheck = std::function<void(const std::string& name, const nlohmann::json& settings)>;

struct OptimizerInfo {
  OptimizerFactory make;
  // Empty: the optimizer takes no settings (only an empty object is accepted).
  SettingsCheck check_settings;
  // The result may be tangled (laplace, which then reports Status::kTangled); every other
  // optimizer never accepts a tangled iterate, which the property tests check.
  bool may_tangle = false;
  // It minimizes the Problem's F and keeps the best point, so it never ends above its starting
  // F. Not so for the smoothers (their moves follow another rule) and worst-cg (its stages
  // minimize L^q norms and it keeps the iterate with the lowest worst element).
  bool minimizes_objective = true;
  // A sequence of stages, each run with the options' limits: max_iterations caps each stage
  // (worst-cg: 6 stages of at most min(max_iterations, stage_iterations) iterations).
  bool iteration_limit_per_stage = false;
  // Only the untangling stage (optimize() runs it on the mesh; given a shape Problem, whose mesh
  // is untangled, it has nothing to do): not a shape optimizer.
  bool untangles_only = false;
};
using OptimizerEntry = Registry<OptimizerInfo>::Entry;

// `name` is matched exactly, or as a prefix when it ends with ':' (e.g. "nlopt:").
// Throws std::invalid_argument when the name is taken.
void register_optimizer(const std::string& name, std::string description, OptimizerInfo info);
void register_optimizer(const std::string& name, OptimizerFactory factory);
// Throws InputError naming the known optimizers when `name` is unknown.
std::unique_ptr<Optimizer> make_optimizer(const std::string& name);
bool has_optimizer(const std::string& name);
std::vector<std::string> optimizer_names();
// Name ("nlopt:" for the family), description and info of every optimizer, in name order.
std::vector<OptimizerEntry> optimizer_entries();
// The entry for `name` (a family's for "nlopt:LD_MMA"); throws InputError when unknown.
OptimizerEntry optimizer_entry(const std::string& name);

// Checks an optimizer's settings without a mesh: throws InputError for an unknown optimizer
// (as make_optimizer) or a bad setting (as its minimize would: "settings.<key>: ...").
void validate_settings(const std::string& optimizer, const nlohmann::json& settings);

// Built-in optimizers (one source file each).
std::unique_ptr<Optimizer> make_paper_cg(const std::string& name);
std::unique_ptr<Optimizer> make_lbfgs(const std::string& name);
std::unique_ptr<Optimizer> make_worst_cg(const std::string& name);
std::unique_ptr<Optimizer> make_laplace(const std::string& name);
std::unique_ptr<Optimizer> make_smart_laplace(const std::string& name);
std::unique_ptr<Optimizer> make_newton_colour(const std::string& name);
// "nlopt:<ALGORITHM>"; throws InputError for an unknown or missing algorithm.
std::unique_ptr<Optimizer> make_nlopt(const std::string& name);
std::unique_ptr<Optimizer> make_untangle(const std::string& name);  // untangle_optimizer.cpp

}  // namespace hexshape::optimizers
