#pragma once
// Ctrl-C (SIGINT) and SIGTERM during a long command: the first signal sets a flag that the
// optimizers check at their next iteration, so the command can stop cleanly, write the best
// feasible mesh it reached and exit with kExitInterrupted. A second signal exits at once.
#include <atomic>

namespace hexshape::cli {

// Installs the handlers (idempotent) and returns the flag to pass as OptimizerOptions::interrupt.
const std::atomic<bool>& interrupt_flag();

inline constexpr int kExitInterrupted = 130;

}  // namespace hexshape::cli
