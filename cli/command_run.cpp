#include "cli/arguments.hpp"
#include "cli/commands.hpp"
#include "cli/distributed.hpp"
#include "cli/help_lists.hpp"
#include "cli/interrupt.hpp"
#include "experiments/experiment_file.hpp"
#include "experiments/spec.hpp"

#include <filesystem>
#include <iostream>

namespace hexshape::cli {

int command_run(const Args& argv) {
  std::string spec_file, out;
  int threads = 0;
  bool quiet = false;
  Arguments args("run", "EXP.json [options]",
                 "Runs an experiment file (schema: experiments/README.md). The whole spec, every sweep point\n"
                 "and repetition, is validated before the first run. Writes to the output folder:\n"
                 "results.json (spec, version, git commit, machine, timings, every run's summary with quality\n"
                 "before and after), summary.csv (one row per run), trace-<run>.csv and the meshes the spec asks\n"
                 "for, each atomically. Ctrl-C stops the current run at its next iteration, keeps what has\n"
                 "finished (marked interrupted) and exits 130. A spec's \"type\" selects what runs; an optimize\n"
                 "spec starts from its \"preset\" (default paper). Under mpirun with N > 1 processes every\n"
                 "run of an optimize experiment is distributed over them (rank 0 writes and prints); runs\n"
                 "that cannot be distributed are refused before the first one." +
                     help_section("Experiment types (\"type\")", experiment_types_help()) +
                     help_section("Presets (\"preset\")", presets_help()) +
                     help_section("Metrics (\"metric\")", metrics_help()) +
                     help_section("Optimizers (\"optimizer\")", optimizers_help()));
  args.positional("EXP.json", "the experiment file", &spec_file);
  args.option("--out", "DIR", "output folder (default results/<experiment name>)", &out);
  args.option("--threads", "N", "threads for runs whose spec leaves problem.threads at 0 (default: all)", &threads);
  args.flag("--quiet", "no progress on stderr", &quiet);
  if (!args.parse(argv)) return kExitOk;
  if (threads < 0) throw UsageError("run: --threads must be >= 0");

  // Distributed, every process runs the same experiment and meets the same errors: rank 0 says
  // them (main) and exits with the code; the others exit 0 silently, since mpirun ends the job
  // (rank 0 too, maybe before it has said it) as soon as one rank exits non-zero.
  const bool distributed = mpi_size() > 1;
  experiments::RunOutcome outcome;
  experiments::RunContext context;
  try {
    // Parsed (and validated) once; the typed spec is what runs.
    const experiments::ExperimentSpec spec = experiments::load_experiment(spec_file);
    context.out_dir = out.empty() ? std::filesystem::path("results") / spec.name : std::filesystem::path(out);
    context.threads = threads;
    context.quiet = quiet;
    context.interrupt = &interrupt_flag();
    distribute_experiment(spec, context);
    outcome = experiments::record_experiment(spec, context);
  } catch (const UsageError&) {
    if (distributed && mpi_rank() != 0) return kExitOk;
    throw;
  } catch (const std::exception&) {
    if (distributed && mpi_rank() != 0) return kExitOk;
    throw;
  }
  if (!context.quiet) std::cerr << "run: " << outcome.status << "; results in " << (context.out_dir / "results.json").string() << "\n";
  return outcome.status == "interrupted" ? kExitInterrupted : kExitOk;
}

}  // namespace hexshape::cli
