#include "cli/arguments.hpp"
#include "cli/commands.hpp"
#include "experiments/convexity.hpp"
#include "experiments/level_sets.hpp"
#include "mesh/error.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

namespace hexshape::cli {

int command_levelset(const Args& argv) {
  std::string spec_path, out_dir;
  bool quiet = false;
  Arguments args("levelset", "SPEC --out DIR [options]",
                 "Runs a level-set, convexity or segment spec (JSON) and writes its results into DIR.\n"
                 "  level-set   F on a grid of positions of the free node of a 3x3 quad patch (paper Figs. 2-3);\n"
                 "              writes <name>.json and <name>.csv (infeasible points: null / nan)\n"
                 "  convexity   are the sublevel sets of F convex? random patches for quad-1, hex-1, quad-2,\n"
                 "              hex-2; writes <name>.json, <name>.csv and a re-runnable segment spec per\n"
                 "              counterexample\n"
                 "  segment     F along one segment of one patch (the counterexample files are such specs)\n"
                 "Examples: experiments/levelset-fig2.json, experiments/levelset-fig3.json, experiments/convexity.json.");
  args.positional("SPEC", "the spec file (JSON)", &spec_path);
  args.option("--out", "DIR", "output folder (created if missing)", &out_dir);
  args.flag("--quiet", "print nothing", &quiet);
  if (!args.parse(argv)) return kExitOk;
  if (out_dir.empty()) throw UsageError("levelset: --out DIR is required");

  std::ifstream in(spec_path);
  if (!in) throw InputError(spec_path + ": cannot read");
  nlohmann::json spec;
  try {
    spec = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    std::string what = e.what();
    if (const auto colon = what.find(": "); colon != std::string::npos) what = what.substr(colon + 2);
    throw InputError(spec_path + ": invalid JSON (" + what + ")");
  }
  if (!spec.is_object()) throw InputError(spec_path + ": spec: expected a JSON object");
  const auto type_it = spec.find("type");
  if (type_it == spec.end() || !type_it->is_string())
    throw InputError(spec_path + ": type: expected \"level-set\", \"convexity\" or \"segment\"");
  const std::string type = type_it->get<std::string>();

  // Validate completely before running or creating anything.
  std::vector<std::filesystem::path> written;
  try {
    if (type == "level-set") {
      const auto parsed = experiments::parse_level_set_spec(spec);
      std::filesystem::create_directories(out_dir);
      written = experiments::write_level_set(experiments::run_level_set(parsed), out_dir);
    } else if (type == "convexity") {
      const auto parsed = experiments::parse_convexity_spec(spec);
      std::filesystem::create_directories(out_dir);
      const nlohmann::json result = experiments::run_convexity(parsed);
      written = experiments::write_convexity(result, out_dir);
      if (!quiet) {
        std::printf("%-7s %-18s %9s %9s %9s %8s %10s %12s\n", "case", "metric", "sublevel", "lines", "convex", "left", "worst rel",
                    "lowest lvl");
        for (const auto& row : result["summary"]) {
          char worst[32] = "-", lowest[32] = "-";
          if (row.contains("worst") && row["worst"]["is_violation"].get<bool>())
            std::snprintf(worst, sizeof worst, "%.3g", row["worst"]["relative"].get<double>());
          if (row.contains("lowest"))
            std::snprintf(lowest, sizeof lowest, "%.3g", row["lowest"]["level_above_minimum"].get<double>());
          const int n = row["trials"].get<int>();
          std::printf("%-7s %-18s %4d/%-4d %4d/%-4d %4d/%-4d %8d %10s %12s\n", row["case"].get<std::string>().c_str(),
                      row["metric"].get<std::string>().c_str(), row["sublevel_convex"].get<int>(), n,
                      row["line_quasiconvex"].get<int>(), n, row["convex"].get<int>(), n,
                      row["left_feasible_set"].get<int>(), worst, lowest);
        }
        std::printf("(sublevel/lines/convex: configurations passing; left: violating segments that leave the feasible\n"
                    " set; worst rel: largest finite (F - level) / (level - F*); lowest lvl: smallest level - F* violated)\n");
        std::cout << std::flush;
      }
    } else if (type == "segment") {
      const auto parsed = experiments::parse_segment_spec(spec);
      std::filesystem::create_directories(out_dir);
      const nlohmann::json result = experiments::run_segment(parsed);
      written = experiments::write_segment(result, out_dir);
      if (!quiet)
        std::cout << "level max(F(a), F(b)) = " << result["level"] << ", largest interior F = " << result["max"]["F"]
                  << " at t = " << result["max"]["t"] << ", violation = " << result["violation"]
                  << " (relative " << result["relative"] << ")\n";
    } else {
      throw InputError("type: expected \"level-set\", \"convexity\" or \"segment\" (got \"" + type + "\")");
    }
  } catch (const InputError& e) {
    throw InputError(spec_path + ": " + e.what());
  } catch (const std::filesystem::filesystem_error& e) {
    throw InputError(out_dir + ": " + e.code().message());
  }
  if (!quiet)
    for (const auto& p : written) std::cout << "wrote " << p.string() << "\n";
  return kExitOk;
}

}  // namespace hexshape::cli
