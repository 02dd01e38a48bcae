#pragma once
// Where a result came from, for results.json and the reproduction report: the hexshape version
// and git commit, the machine (cores, CPU model from /proc/cpuinfo, OS), the compiler, and the
// time. Nothing here identifies a user.
#include "experiments/json_reader.hpp"

#include <string>

namespace hexshape::experiments {

// {"version", "git_commit" (null when unknown), "git_dirty", "compiler", "build_type"}
Json build_info();
// {"cores", "cpu_model", "os", "openmp_max_threads"}
Json machine_info();
// "2024-05-01T12:34:56Z"
std::string utc_timestamp();

}  // namespace hexshape::experiments
