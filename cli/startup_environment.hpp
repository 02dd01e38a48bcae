#pragma once
// The environment hexshape starts itself again with (cli/main.cpp): variables that libgomp and
// glibc read once, when the process starts, so they cannot be set from inside it.
//
// - OMP_WAIT_POLICY=passive: by default a thread that has done its share of a parallel loop
//   spins before it sleeps; between the loops of an evaluation the main thread works alone, so
//   on a small mesh the other thread spins most of the run and, on a shared machine, takes a
//   core from threads with work (screw2, 2 threads, load ~10: 15.3 s wall and 6.0 s CPU
//   spinning against 1.45 s and 0.43 s asleep; bench/README.md). Not when the user chose a wait
//   policy (OMP_WAIT_POLICY or GOMP_SPINCOUNT set).
// - GLIBC_TUNABLES=glibc.malloc.hugetlb=1: malloc asks for transparent huge pages (madvise) for
//   its large blocks. A 100^3 run allocates and frees its large arrays (mesh, problem, polish)
//   in stages, each touching fresh memory page by page: 480 000 page faults, 3.3 s of system
//   time and TLB misses in the scattered gathers; with 2 MB pages the same run (same bytes
//   written, same peak RSS) took 9.8 s of CPU instead of 14.2 s (bench/README.md, "Issue 15,
//   fifth round"). It takes effect only where the kernel's transparent_hugepage setting is
//   `madvise` or `always`. Not when the user set GLIBC_TUNABLES (theirs is kept as it is).
#include <string>
#include <utility>
#include <vector>

namespace hexshape::cli {

// The variables to set, as (name, value), given the environment as it is (`get(name)`: the
// variable's value, or null when unset). Empty: start as it is. Once they are set the answer
// is empty, so the restarted process does not restart again.
template <class GetEnv>
std::vector<std::pair<std::string, std::string>> startup_environment(GetEnv&& get) {
  std::vector<std::pair<std::string, std::string>> set;
  if (!get("OMP_WAIT_POLICY") && !get("GOMP_SPINCOUNT")) set.emplace_back("OMP_WAIT_POLICY", "passive");
  if (!get("GLIBC_TUNABLES")) set.emplace_back("GLIBC_TUNABLES", "glibc.malloc.hugetlb=1");
  return set;
}

}  // namespace hexshape::cli
