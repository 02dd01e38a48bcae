#include "mesh/registry.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace hexshape {
namespace {

TEST(Registry, FindsExactNamesAndFamiliesInNameOrder) {
  Registry<int> r("widget", {{"b", "the b", 2}, {"a", "the a", 1}, {"fam:", "a family", 3}});
  EXPECT_EQ(r.get("a").value, 1);
  EXPECT_EQ(r.get("b").description, "the b");
  EXPECT_EQ(r.get("fam:anything").value, 3);
  EXPECT_FALSE(r.contains("fam"));
  EXPECT_FALSE(r.contains("c"));
  EXPECT_EQ(r.names(), (std::vector<std::string>{"a", "b", "fam:"}));
  ASSERT_EQ(r.entries().size(), 3u);
  EXPECT_EQ(r.entries()[0].name, "a");
}

TEST(Registry, UnknownNameIsOneLineNamingTheKnownOnes) {
  Registry<int> r("widget", {{"a", "", 1}, {"fam:", "", 3}});
  try {
    r.get("zz");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "unknown widget 'zz' (known: a, fam:<NAME>)");
  }
}

TEST(Registry, RefusesADuplicateOrEmptyName) {
  Registry<int> r("widget");
  r.add("a", "", 1);
  EXPECT_THROW(r.add("a", "", 2), std::invalid_argument);
  EXPECT_THROW(r.add("", "", 2), std::invalid_argument);
  EXPECT_EQ(r.get("a").value, 1);
}

}  // namespace
}  // namespace hexshape
