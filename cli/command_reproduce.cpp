#include "cli/arguments.hpp"
#include "cli/commands.hpp"
#include "cli/interrupt.hpp"
#include "reproductions/report.hpp"

#include <iostream>
#include <sstream>

namespace hexshape::cli {

int command_reproduce(const Args& argv) {
  std::string out = "results", only_text;
  int threads = 0;
  bool quick = false, quiet = false;
  Arguments args("reproduce", "[options]",
                 "Reproduces the paper's results (Section 5, Table IV, Table III and the Laplacian comparison)\n"
                 "from the experiment files in experiments/, checks them against the paper's numbers\n"
                 "(reproductions/paper/*.json) and writes report.md and report.json, with every experiment's\n"
                 "results.json, summary.csv and traces in a folder of its own. Exits 1 if a check fails,\n"
                 "130 if interrupted (Ctrl-C; what finished is reported).");
  args.option("--out", "DIR", "output folder (default results)", &out);
  args.flag("--quick", "every reproduction at reduced size (what CI runs; a minute or two)", &quick);
  std::string names;
  for (const auto& name : reproductions::reproductions().names()) names += (names.empty() ? "" : ", ") + name;
  args.option("--only", "IDS", "comma-separated reproductions to run: " + names + " (default: all)", &only_text);
  args.option("--threads", "N", "threads for the configurations that use all threads (default: all)", &threads);
  args.flag("--quiet", "no progress on stderr", &quiet);
  if (!args.parse(argv)) return kExitOk;
  if (threads < 0) throw UsageError("reproduce: --threads must be >= 0");
  std::vector<std::string> only;
  std::stringstream list(only_text);
  for (std::string id; std::getline(list, id, ',');)
    if (!id.empty()) only.push_back(id);

  reproductions::ReproduceOptions options;
  options.out_dir = out;
  options.quick = quick;
  options.threads = threads;
  options.quiet = quiet;
  options.interrupt = &interrupt_flag();
  const reproductions::Report report = reproductions::run_reproductions(options, only);
  reproductions::write_report(report, options);
  std::cerr << "reproduce: " << report.passed << " checks pass, " << report.failed << " fail, " << report.skipped
            << " skipped (" << report.seconds << " s); report in " << out << "/report.md\n";
  if (report.interrupted) return kExitInterrupted;
  return report.failed > 0 ? 1 : kExitOk;
}

}  // namespace hexshape::cli
