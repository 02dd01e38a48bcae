#pragma once
// One function per `hexshape` command, each in its own file; they return the process exit code.
#include <string>
#include <vector>

namespace hexshape::cli {

using Args = std::vector<std::string>;

int command_quality(const Args& args);
int command_generate(const Args& args);
int command_convert(const Args& args);
int command_surface(const Args& args);
int command_optimize(const Args& args);
int command_levelset(const Args& args);
int command_gallery(const Args& args);
int command_run(const Args& args);
int command_reproduce(const Args& args);
int command_partition(const Args& args);

// Exit codes shared by all commands.
inline constexpr int kExitOk = 0;
inline constexpr int kExitInputError = 1;
inline constexpr int kExitUsage = 2;
// The input could not be untangled with its boundary and fixed nodes where they are.
inline constexpr int kExitUntangleFailed = 4;

}  // namespace hexshape::cli
