// hexshape: shape optimization of hexahedral and quadrilateral meshes (Knupp 2003 and beyond).
#include "cli/arguments.hpp"
#include "cli/commands.hpp"
#include "cli/distributed.hpp"
#include "cli/help_lists.hpp"
#include "cli/startup_environment.hpp"
#include "mesh/error.hpp"

#include <cstdlib>
#include <iostream>
#include <string>

#include <malloc.h>
#include <unistd.h>

namespace {

struct Command {
  const char* name;
  const char* summary;
  int (*run)(const hexshape::cli::Args&);
};

constexpr Command kCommands[] = {
    {"optimize", "improve the shape of a mesh by moving its interior nodes", hexshape::cli::command_optimize},
    {"run", "run an experiment file (sweeps, repetitions, results.json, summary.csv, traces)", hexshape::cli::command_run},
    {"reproduce", "reproduce the paper's results and write report.md (exit 1 if a check fails)", hexshape::cli::command_reproduce},
    {"quality", "report the shape quality of a mesh (table or --json)", hexshape::cli::command_quality},
    {"generate", "write a structured (optionally perturbed) hex box or quad rectangle", hexshape::cli::command_generate},
    {"convert", "convert a mesh between formats (the file formats below)", hexshape::cli::command_convert},
    {"partition", "split a mesh into METIS parts with one ghost layer: a .pvtu index and its pieces", hexshape::cli::command_partition},
    {"surface", "extract the boundary quad surface of a hex mesh (OpenMesh)", hexshape::cli::command_surface},
    {"levelset", "run a study spec: every experiment type but optimize (paper Figs. 2-3)", hexshape::cli::command_levelset},
    {"gallery", "write hexes of prescribed shape f (paper Fig. 1 / Table II)", hexshape::cli::command_gallery},
};

void print_help() {
  using namespace hexshape::cli;
  std::cout << "usage: hexshape COMMAND [options]\n\n"
               "Shape optimization of hexahedral and quadrilateral meshes by node movement.\n\ncommands:";
  for (const auto& c : kCommands) std::cout << "\n  " << c.name << std::string(12 - std::string(c.name).size(), ' ') << c.summary;
  std::cout << help_section("metrics (--metric, \"metric\")", metrics_help())
            << help_section("optimizers (--optimizer, \"optimizer\")", optimizers_help())
            << help_section("presets (--preset, \"preset\")", presets_help())
            << help_section("experiment types (\"type\" in `hexshape run` files)", experiment_types_help())
            << help_section("file formats (by extension)", file_formats_help()) << "\n"
            << "\n`hexshape COMMAND --help` describes each command's options.\n";
}

// Variables that libgomp and glibc read only when the process starts (startup_environment.hpp:
// OMP_WAIT_POLICY=passive, GLIBC_TUNABLES=glibc.malloc.hugetlb=1, each unless the user chose):
// hexshape starts itself again, same process and arguments, with them set; if that fails it
// goes on as it is.
void restart_with_defaults(char** argv) {
  const auto defaults = hexshape::cli::startup_environment([](const char* name) { return std::getenv(name); });
  bool changed = false;
  for (const auto& [name, value] : defaults) changed = setenv(name.c_str(), value.c_str(), 1) == 0 || changed;
  if (changed) execv("/proc/self/exe", argv);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace hexshape::cli;
  restart_with_defaults(argv);
  // Arrays of a megabyte or more come from mmap and go back to the system when freed. glibc's
  // default threshold rises after each such free (up to 32 MB), after which a large mesh's arrays
  // stay in the heap: 100^3 peaked at 612 MB RSS against 524 MB with the threshold held here
  // (bench/README.md). Nothing is allocated in the hot loop, so the mmap calls are setup's only.
  mallopt(M_MMAP_THRESHOLD, 1 << 20);
  if (argc < 2) {
    print_help();
    return kExitUsage;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    print_help();
    return kExitOk;
  }
  if (name == "--version") {
    std::cout << "hexshape " << HEXSHAPE_VERSION << "\n";
    return kExitOk;
  }
  const MpiSession mpi(&argc, &argv);
  const Args args(argv + 2, argv + argc);
  for (const auto& c : kCommands) {
    if (name != c.name) continue;
    try {
      if (mpi_size() > 1 && name != "optimize" && name != "run") {
        // Only optimize and run are distributed; N copies of another command would race on its outputs.
        // Rank 0 alone exits non-zero: another rank's exit code would make mpirun end it first.
        if (mpi_rank() != 0) return kExitOk;
        std::cerr << "hexshape: " << name << " is not distributed: under mpirun with " << mpi_size()
                  << " processes only `optimize` and `run` are (run it without mpirun)\n";
        return kExitUsage;
      }
      return c.run(args);
    } catch (const UsageError& e) {
      std::cerr << "hexshape: " << e.what() << "\n";
      return kExitUsage;
    } catch (const hexshape::InputError& e) {
      std::cerr << "hexshape: error: " << e.what() << "\n";
      return kExitInputError;
    } catch (const std::bad_alloc&) {
      std::cerr << "hexshape: error: out of memory\n";
      return kExitInputError;
    } catch (const std::exception& e) {
      std::cerr << "hexshape: internal error: " << e.what() << "\n";
      return kExitInputError;
    }
  }
  std::cerr << "hexshape: unknown command '" << name << "' (see hexshape --help)\n";
  return kExitUsage;
}
