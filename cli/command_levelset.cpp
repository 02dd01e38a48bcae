#include "cli/arguments.hpp"
#include "cli/commands.hpp"
#include "cli/help_lists.hpp"
#include "experiments/experiment_types.hpp"
#include "experiments/spec.hpp"
#include "mesh/error.hpp"

#include <cstdio>
#include <filesystem>
#include <iostream>

namespace hexshape::cli {
namespace {

void print_convexity(const nlohmann::json& result) {
  std::printf("%-7s %-18s %9s %9s %9s %8s %10s %12s\n", "case", "metric", "sublevel", "lines", "convex", "left",
              "worst rel", "lowest lvl");
  for (const auto& row : result["summary"]) {
    char worst[32] = "-", lowest[32] = "-";
    if (row.contains("worst") && row["worst"]["is_violation"].get<bool>())
      std::snprintf(worst, sizeof worst, "%.3g", row["worst"]["relative"].get<double>());
    if (row.contains("lowest"))
      std::snprintf(lowest, sizeof lowest, "%.3g", row["lowest"]["level_above_minimum"].get<double>());
    const int n = row["trials"].get<int>();
    std::printf("%-7s %-18s %4d/%-4d %4d/%-4d %4d/%-4d %8d %10s %12s\n", row["case"].get<std::string>().c_str(),
                row["metric"].get<std::string>().c_str(), row["sublevel_convex"].get<int>(), n,
                row["line_quasiconvex"].get<int>(), n, row["convex"].get<int>(), n, row["left_feasible_set"].get<int>(),
                worst, lowest);
  }
  std::printf("(sublevel/lines/convex: configurations passing; left: violating segments that leave the feasible\n"
              " set; worst rel: largest finite (F - level) / (level - F*); lowest lvl: smallest level - F* violated)\n");
  std::cout << std::flush;
}

}  // namespace

int command_levelset(const Args& argv) {
  std::string spec_path, out_dir;
  bool quiet = false;
  Arguments args("levelset", "SPEC --out DIR [options]",
                 "Runs a study spec (JSON; every type but optimize, which `hexshape run` runs) and writes its\n"
                 "results into DIR: the level-set study writes <name>.json and <name>.csv (infeasible points:\n"
                 "null / nan); convexity also writes a re-runnable segment spec per counterexample.\n"
                 "Examples: experiments/levelset-fig2.json, experiments/levelset-fig3.json, experiments/convexity.json." +
                     help_section("Types (\"type\")", experiment_types_help(/*studies_only=*/true)));
  args.positional("SPEC", "the spec file (JSON)", &spec_path);
  args.option("--out", "DIR", "output folder (created if missing)", &out_dir);
  args.flag("--quiet", "print nothing", &quiet);
  if (!args.parse(argv)) return kExitOk;
  if (out_dir.empty()) throw UsageError("levelset: --out DIR is required");

  // Validated completely (once) before anything is run or created.
  const nlohmann::json raw = experiments::read_experiment_json(spec_path);
  experiments::ExperimentSpec spec;
  try {
    if (!raw.is_object() || !raw.contains("type") || !raw["type"].is_string() || raw["type"] == "optimize")
      throw InputError("type: expected one of " + experiment_type_names_help(/*studies_only=*/true) +
                       " (`hexshape run` runs optimize experiments)");
    spec = experiments::parse_experiment(raw, std::filesystem::path(spec_path).parent_path(),
                                         std::filesystem::path(spec_path).stem().string());
  } catch (const InputError& e) {
    throw InputError(spec_path + ": " + e.what());
  }
  experiments::RunContext context;
  context.out_dir = out_dir;
  context.quiet = quiet;
  nlohmann::json result;
  try {
    std::filesystem::create_directories(out_dir);
    result = experiments::experiment_types().get(spec.type).value.run(spec, context);
  } catch (const std::filesystem::filesystem_error& e) {
    throw InputError(out_dir + ": " + e.code().message());
  }
  if (quiet) return kExitOk;
  if (spec.type == "convexity") print_convexity(result);
  if (spec.type == "segment")
    std::cout << "level max(F(a), F(b)) = " << result["level"] << ", largest interior F = " << result["max"]["F"]
              << " at t = " << result["max"]["t"] << ", violation = " << result["violation"] << " (relative "
              << result["relative"] << ")\n";
  for (const auto& file : result.value("files", nlohmann::json::array()))
    std::cout << "wrote " << (std::filesystem::path(out_dir) / file.get<std::string>()).string() << "\n";
  return kExitOk;
}

}  // namespace hexshape::cli
