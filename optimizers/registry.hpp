#pragma once
// Optimizers by name: "paper-cg", "laplace", "smart-laplace", ..., and "nlopt:<ALGORITHM>" for
// any NLopt algorithm. Built-ins are listed in registry.cpp; programs and tests may add their own.
#include "optimizers/optimizer.hpp"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace hexshape::optimizers {

using OptimizerFactory = std::function<std::unique_ptr<Optimizer>(const std::string& name)>;

// `name` is matched exactly, or as a prefix when it ends with ':' (e.g. "nlopt:").
void register_optimizer(const std::string& name, OptimizerFactory factory);
// Throws InputError naming the known optimizers when `name` is unknown.
std::unique_ptr<Optimizer> make_optimizer(const std::string& name);
bool has_optimizer(const std::string& name);
std::vector<std::string> optimizer_names();

// Built-in optimizers (one source file each).
std::unique_ptr<Optimizer> make_paper_cg(const std::string& name);
std::unique_ptr<Optimizer> make_lbfgs(const std::string& name);
std::unique_ptr<Optimizer> make_worst_cg(const std::string& name);
std::unique_ptr<Optimizer> make_laplace(const std::string& name);
std::unique_ptr<Optimizer> make_smart_laplace(const std::string& name);
// "nlopt:<ALGORITHM>"; throws InputError for an unknown or missing algorithm.
std::unique_ptr<Optimizer> make_nlopt(const std::string& name);
std::unique_ptr<Optimizer> make_untangle(const std::string& name);  // untangle_optimizer.cpp

}  // namespace hexshape::optimizers
