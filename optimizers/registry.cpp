#include "optimizers/registry.hpp"

#include "mesh/error.hpp"

#include <map>
#include <mutex>
#include <stdexcept>

namespace hexshape::optimizers {
namespace {

struct Registry {
  std::mutex mutex;
  std::map<std::string, OptimizerFactory> factories{
      {"lbfgs", make_lbfgs},
      {"paper-cg", make_paper_cg},
      {"worst-cg", make_worst_cg},
      {"laplace", make_laplace},
      {"smart-laplace", make_smart_laplace},
      {"nlopt:", make_nlopt},
      {"untangle", make_untangle},
      {"untangle-knupp", make_untangle},
      {"untangle-regularized", make_untangle},
  };

  const OptimizerFactory* find(const std::string& name) {
    if (const auto it = factories.find(name); it != factories.end()) return &it->second;
    const auto colon = name.find(':');
    if (colon != std::string::npos)
      if (const auto it = factories.find(name.substr(0, colon + 1)); it != factories.end()) return &it->second;
    return nullptr;
  }
};

Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

void register_optimizer(const std::string& name, OptimizerFactory factory) {
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  if (!r.factories.emplace(name, std::move(factory)).second)
    throw std::invalid_argument("optimizer '" + name + "' is already registered");
}

std::unique_ptr<Optimizer> make_optimizer(const std::string& name) {
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  const OptimizerFactory* f = r.find(name);
  if (!f) {
    std::string known;
    for (const auto& [n, _] : r.factories) known += (known.empty() ? "" : ", ") + n + (n.back() == ':' ? "<ALGORITHM>" : "");
    throw InputError("unknown optimizer '" + name + "' (known: " + known + ")");
  }
  return (*f)(name);
}

bool has_optimizer(const std::string& name) {
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  return r.find(name) != nullptr;
}

std::vector<std::string> optimizer_names() {
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  std::vector<std::string> names;
  for (const auto& [n, _] : r.factories) names.push_back(n);
  return names;
}

}  // namespace hexshape::optimizers
