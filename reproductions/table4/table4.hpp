#pragma once
// Table IV's measures (table4.cpp, past.cpp) and checks (checks.cpp); values as in report.md.
#include "reproductions/reproduction.hpp"

namespace hexshape::reproductions {

nlohmann::json measure_table4(Experiments& experiments);
// The fast configuration past the paper's sizes, the cost per node and iteration, Mesquite's
// timings beside ours; `expected_large`: the hex counts the larger bricks must have.
void measure_past_the_paper(const experiments::ExperimentResult& fast_all, const std::vector<const experiments::RunRecord*>& large,
                            const nlohmann::json& expected_large, nlohmann::json& values);
// The finding "a million nodes", from the fits and the largest run (may be null).
void measure_million_nodes(const experiments::RunRecord* biggest, nlohmann::json& values);
const std::vector<CheckRule>& table4_checks();

}  // namespace hexshape::reproductions
