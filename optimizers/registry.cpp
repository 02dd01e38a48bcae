#include "optimizers/registry.hpp"

#include "mesh/error.hpp"
#include "optimizers/settings_types.hpp"

namespace hexshape::optimizers {
namespace {

template <class S>
SettingsCheck check_with() {
  return [](const std::string&, const nlohmann::json& settings) { S::parse(settings); };
}

SettingsCheck check_none() {
  return [](const std::string& name, const nlohmann::json& settings) { parse_settings<NoSettings>(settings, name); };
}

Registry<OptimizerInfo>& registry() {
  static const OptimizerInfo kUntangleOnly{.make = make_untangle, .check_settings = check_none(), .untangles_only = true};
  static Registry<OptimizerInfo> r(
      "optimizer",
      {
          {"lbfgs", "limited-memory BFGS with a line search that rejects tangled points",
           {.make = make_lbfgs, .check_settings = check_with<LbfgsSettings>()}},
          {"paper-cg", "the paper's Polak-Ribiere conjugate gradient with a feasible line search (Section 4)",
           {.make = make_paper_cg, .check_settings = check_with<PaperCgSettings>()}},
          {"worst-cg", "paper-cg on L^q objectives of growing q, after presmoothing: minimizes the worst element",
           {.make = make_worst_cg,
            .check_settings = check_with<WorstCgSettings>(),
            .minimizes_objective = false,
            .iteration_limit_per_stage = true}},
          {"laplace", "plain Laplacian smoothing; may tangle the mesh (then says so)",
           {.make = make_laplace,
            .check_settings = check_with<LaplaceSettings>(),
            .may_tangle = true,
            .minimizes_objective = false}},
          {"smart-laplace", "Laplacian smoothing that keeps only moves that do not worsen the worst element",
           {.make = make_smart_laplace, .check_settings = check_with<SmartLaplaceSettings>(), .minimizes_objective = false}},
          {"newton-colour", "block Gauss-Seidel: a 3x3 Newton step per free node, node colours in parallel",
           {.make = make_newton_colour, .check_settings = check_with<NewtonColourSettings>()}},
          {"nlopt:", "any NLopt algorithm (nlopt:LD_LBFGS, nlopt:LD_MMA, nlopt:LN_SBPLX, ...) on the same objective",
           {.make = make_nlopt,
            .check_settings = [](const std::string& name, const nlohmann::json& settings) {
              NloptSettings::parse(name, settings);
            }}},
          {"untangle", "only the untangling stage (regularized, then Knupp's if it stalls)", kUntangleOnly},
          {"untangle-knupp", "only the untangling stage, Knupp's method", kUntangleOnly},
          {"untangle-regularized", "only the untangling stage, the regularized method", kUntangleOnly},
      });
  return r;
}

}  // namespace

void register_optimizer(const std::string& name, std::string description, OptimizerInfo info) {
  registry().add(name, std::move(description), std::move(info));
}

void register_optimizer(const std::string& name, OptimizerFactory factory) {
  register_optimizer(name, "", OptimizerInfo{std::move(factory), {}});
}

OptimizerEntry optimizer_entry(const std::string& name) {
  if (auto e = registry().find(name)) return *e;
  std::string known;
  for (const auto& n : registry().names()) known += (known.empty() ? "" : ", ") + n + (n.back() == ':' ? "<ALGORITHM>" : "");
  throw InputError("unknown optimizer '" + name + "' (known: " + known + ")");
}

std::unique_ptr<Optimizer> make_optimizer(const std::string& name) { return optimizer_entry(name).value.make(name); }

bool has_optimizer(const std::string& name) { return registry().contains(name); }

std::vector<std::string> optimizer_names() { return registry().names(); }

std::vector<OptimizerEntry> optimizer_entries() { return registry().entries(); }

void validate_settings(const std::string& optimizer, const nlohmann::json& settings) {
  const OptimizerEntry e = optimizer_entry(optimizer);
  if (e.value.check_settings) e.value.check_settings(optimizer, settings);
  else parse_settings<NoSettings>(settings, optimizer);
}

}  // namespace hexshape::optimizers
