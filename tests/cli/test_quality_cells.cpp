// hexshape quality --cells: one CSV row per cell whose columns agree with the summary the same
// command prints (--json), tangled cells marked and left without condition and shape, and a
// write into a missing folder refused without leaving a file.
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <sstream>

namespace hexshape::testing {
namespace {

struct CellRow {
  int cell = 0;
  std::string condition, rms_condition, shape;
  double scaled_jacobian = 0;
  int tangled = 0;
};

std::vector<CellRow> read_cells(const std::filesystem::path& file, std::string* header) {
  std::istringstream in(read_text(file));
  std::string line;
  std::getline(in, *header);
  std::vector<CellRow> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::string cell;
    std::istringstream l(line);
    while (std::getline(l, cell, ',')) f.push_back(cell);
    EXPECT_EQ(f.size(), 6u) << line;
    if (f.size() != 6) continue;
    rows.push_back({std::stoi(f[0]), f[1], f[2], f[3], std::stod(f[4]), std::stoi(f[5])});
  }
  return rows;
}

TEST(QualityCells, RowsAgreeWithTheSummary) {
  ScratchDir scratch;
  const auto csv = scratch / "cells.csv";
  const RunResult r = run_hexshape({"quality", shared_mesh("gmsh/cube_subdiv.vtk").string(), "--json", "--cells", csv.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json summary = nlohmann::json::parse(r.out);
  std::string header;
  const auto rows = read_cells(csv, &header);
  EXPECT_EQ(header, "cell,condition,rms_condition,shape,scaled_jacobian,tangled");
  ASSERT_EQ(static_cast<int>(rows.size()), summary["cells"].get<int>());
  double max_condition = 0, min_shape = 1, min_sj = 1, sum_condition = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].cell, static_cast<int>(i));
    EXPECT_EQ(rows[i].tangled, 0);
    const double c = std::stod(rows[i].condition), rms = std::stod(rows[i].rms_condition);
    EXPECT_LE(rms, c * (1 + 1e-12));
    max_condition = std::max(max_condition, c);
    sum_condition += c;
    min_shape = std::min(min_shape, std::stod(rows[i].shape));
    min_sj = std::min(min_sj, rows[i].scaled_jacobian);
  }
  EXPECT_NEAR(max_condition, summary["condition"]["max"].get<double>(), 1e-12);
  EXPECT_NEAR(sum_condition / rows.size(), summary["condition"]["mean"].get<double>(), 1e-9);
  EXPECT_NEAR(min_shape, summary["shape"]["min"].get<double>(), 1e-12);
  EXPECT_NEAR(min_sj, summary["scaled_jacobian"]["min"].get<double>(), 1e-12);
}

TEST(QualityCells, TangledCellsHaveNoConditionOrShape) {
  ScratchDir scratch;
  const auto csv = scratch / "cells.csv";
  const RunResult r =
      run_hexshape({"quality", shared_mesh("mesquite/hex_5_tangled.vtk").string(), "--json", "--cells", csv.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json summary = nlohmann::json::parse(r.out);
  std::string header;
  const auto rows = read_cells(csv, &header);
  ASSERT_EQ(static_cast<int>(rows.size()), summary["cells"].get<int>());
  int tangled = 0;
  for (const auto& row : rows) {
    if (row.tangled) {
      ++tangled;
      EXPECT_TRUE(row.condition.empty() && row.rms_condition.empty() && row.shape.empty());
    } else {
      EXPECT_FALSE(row.condition.empty());
    }
  }
  EXPECT_GT(tangled, 0);
  EXPECT_EQ(tangled, summary["tangled"].get<int>());
}

TEST(QualityCells, MissingFolderIsAnErrorAndLeavesNothing) {
  ScratchDir scratch;
  const auto csv = scratch / "missing" / "cells.csv";
  const RunResult r = run_hexshape({"quality", shared_mesh("gmsh/cube_subdiv.vtk").string(), "--cells", csv.string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("cells.csv"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(scratch / "missing"));
}

}  // namespace
}  // namespace hexshape::testing
