// The report templates (reproductions/template.hpp): values and their formats, sections, loops,
// lines that hold only a tag, errors that name the template; the quick patches (merge_patch).
#include "reproductions/reproduction.hpp"
#include "reproductions/template.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace hexshape::testing {
namespace {

using nlohmann::json;
using reproductions::render;

const json kValues = {{"x", 2.39961}, {"n", 64000}, {"p", 2.4}, {"s", "text"}, {"none", nullptr}, {"yes", true}, {"no", false},
                      {"big", 1e6}, {"runs", {{{"label", "a"}, {"v", 1.5}}, {{"label", "b"}, {"v", 2.5}}}}, {"empty", json::array()},
                      {"obj", {{"inner", {{"deep", 7}}}, {"label", "o"}}}, {"cells", {10, 10, 10}}, {"pipe", "a|b"}, {"blank", ""}};

TEST(Template, ValuesAndTheirFormats) {
  EXPECT_EQ(render("{{x}} {{n}} {{s}} {{none}} {{big}}", kValues, "t"), "2.4 64000 text – 1e+06");
  EXPECT_EQ(render("{{x:3}} {{x:%2}} {{x:f2}} {{x:vs=p}} {{n:h}} {{cells:json}}", kValues, "t"), "2.4 2.4e+02 2.40 2.3996 17.8 h [10,10,10]");
  EXPECT_EQ(render("{{obj.inner.deep}} {{runs.1.label}} {{none.anything}}", kValues, "t"), "7 b –");
}

TEST(Template, SectionsAndLoops) {
  EXPECT_EQ(render("{{#yes}}Y{{/yes}}{{#no}}N{{/no}}{{^no}}n{{/no}}{{#missing}}M{{/missing}}{{^empty}}E{{/empty}}{{#blank}}B{{/blank}}{{^blank}}b{{/blank}}{{#s}}S{{/s}}", kValues, "t"), "YnEbS");
  EXPECT_EQ(render("{{#runs}}{{^@first}}, {{/@first}}{{label}}={{v}}{{#@last}}.{{/@last}}{{/runs}}", kValues, "t"), "a=1.5, b=2.5.");
  // An object's section looks names up in it first, then outside.
  EXPECT_EQ(render("{{#obj}}{{label}} {{s}}{{/obj}}", kValues, "t"), "o text");
  EXPECT_EQ(render("{{#cells}}{{.}};{{/cells}}", kValues, "t"), "10;10;10;");
}

TEST(Template, ALineHoldingOnlyATagIsDropped) {
  EXPECT_EQ(render("| h |\n|---|\n{{#runs}}\n| {{label}} |\n{{/runs}}\n\nafter\n{{! a comment }}\nend", kValues, "t"),
            "| h |\n|---|\n| a |\n| b |\n\nafter\nend");
}

TEST(Template, PipesAreEscapedInTableRowsOnly) {
  EXPECT_EQ(render("| {{pipe}} |\n{{pipe}}", kValues, "t"), "| a\\|b |\na|b");
}

TEST(Template, MistakesNameTheTemplate) {
  auto message = [](const std::string& text) {
    try {
      render(text, kValues, "where.md");
    } catch (const std::logic_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("{{typo}}").find("where.md: {{typo}}: no value 'typo'"), std::string::npos) << message("{{typo}}");
  EXPECT_NE(message("a\n{{#runs}}x").find("where.md:2: {{#runs}} is never closed"), std::string::npos) << message("a\n{{#runs}}x");
  EXPECT_NE(message("{{#a}}{{/b}}").find("{{/b}} closes {{#a}}"), std::string::npos);
  EXPECT_NE(message("{{x").find("'{{' without '}}'"), std::string::npos);
  EXPECT_NE(message("{{obj}}").find("not a number or text"), std::string::npos);
}

TEST(Template, BlocksSplitAtTheirMarkers) {
  const auto blocks = reproductions::split_blocks("a comment\n<!-- block report -->\nline 1\n\n<!-- block finding:x.y -->\ntitle\ntext\n");
  ASSERT_EQ(blocks.size(), 2u);
  EXPECT_EQ(blocks[0].first, "report");
  EXPECT_EQ(blocks[0].second, "line 1\n\n");
  EXPECT_EQ(blocks[1].first, "finding:x.y");
  EXPECT_EQ(blocks[1].second, "title\ntext\n");
}

TEST(QuickPatch, MergesObjectsReplacesArraysAndPatchesArrayElementsByIndex) {
  json spec = {{"name", "e"}, {"stop", {{"max_iterations", 5}, {"time_limit", 9}}},
               {"sweep", {{"product", {{{"path", "a"}, {"values", {1, 2, 3}}}, {{"path", "b"}, {"values", {4, 5}}}}}}}};
  reproductions::merge_patch(spec, {{"stop", {{"max_iterations", 1}, {"time_limit", nullptr}}},
                                    {"sweep", {{"product", {{"1", {{"values", {4}}}}}}}}}, "test");
  EXPECT_EQ(spec["stop"], json({{"max_iterations", 1}}));
  EXPECT_EQ(spec["sweep"]["product"][0]["values"], json({1, 2, 3}));
  EXPECT_EQ(spec["sweep"]["product"][1]["values"], json({4}));
  EXPECT_THROW(reproductions::merge_patch(spec, {{"sweep", {{"product", {{"2", 0}}}}}}, "test"), std::logic_error);
  EXPECT_THROW(reproductions::merge_patch(spec, {{"sweep", {{"product", {{"x", 0}}}}}}, "test"), std::logic_error);
}

}  // namespace
}  // namespace hexshape::testing
