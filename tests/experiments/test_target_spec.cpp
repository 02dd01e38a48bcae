// problem.target in experiment JSON: read, defaulted to ideal, a bad value refused with one line
// naming the field.
#include "experiments/spec.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

namespace hexshape::testing {
namespace {

using experiments::Json;

std::string error_of(const Json& spec) {
  try {
    experiments::parse_experiment(spec, {});
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(TargetSpec, ReadsTheTargetAndDefaultsToIdeal) {
  const auto with = experiments::parse_experiment(
      Json::parse(R"({"mesh": {"generator": "box"}, "problem": {"target": "initial"}})"), {});
  EXPECT_EQ(with.runs.at(0).request.problem.target_matrix, metrics::TargetKind::kInitial);
  const auto without = experiments::parse_experiment(Json::parse(R"({"mesh": {"generator": "box"}})"), {});
  EXPECT_EQ(without.runs.at(0).request.problem.target_matrix, metrics::TargetKind::kIdeal);
}

TEST(TargetSpec, ABadTargetIsOneLineNamingTheField) {
  for (const char* bad : {R"("reference")", "3", "null"}) {
    const std::string message = error_of(Json::parse(std::string(R"({"mesh": {"generator": "box"}, "problem": {"target": )") + bad + "}}"));
    if (std::string(bad) == "null") {
      EXPECT_EQ(message, "");  // null leaves the default, like every other key
      continue;
    }
    EXPECT_EQ(message.rfind("problem.target: expected one of ideal, initial", 0), 0u) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

}  // namespace
}  // namespace hexshape::testing
