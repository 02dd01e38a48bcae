// Every mesh in ../shared/meshes reads and reports the figures its README gives. The expected
// values come from the README's markdown tables, parsed here at test time, so the README stays
// the one place they are written; each is compared within half a unit of its last printed digit.
#include "mesh/mesh_file.hpp"
#include "mesh/topology.hpp"
#include "metrics/quality.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <optional>
#include <sstream>

namespace hexshape::testing {
namespace {

// One number as printed, with the tolerance its printed precision implies.
struct Printed {
  double value = 0;
  double tolerance = 0;
};

struct Row {
  std::filesystem::path file;  // relative to shared/meshes
  std::map<std::string, std::string> columns;
  int line = 0;
};

std::string trim(std::string s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string::npos) return {};
  const auto last = s.find_last_not_of(" \t\r");
  return s.substr(first, last - first + 1);
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
  return s;
}

std::vector<std::string> split(const std::string& s, char separator) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(s);
  while (std::getline(in, part, separator)) parts.push_back(trim(part));
  return parts;
}

// "−0.303" -> {-0.303, 0.0005}; "1000" -> {1000, 0.5}; "–" (missing) -> nullopt.
std::optional<Printed> printed_number(std::string text) {
  text = trim(replace_all(text, "\u2212", "-"));
  if (text.empty() || text == "\u2013" || text == "-") return std::nullopt;
  std::size_t used = 0;
  Printed p;
  p.value = std::stod(text, &used);
  const std::string digits = text.substr(0, used);
  const auto dot = digits.find('.');
  const int decimals = dot == std::string::npos ? 0 : static_cast<int>(digits.size() - dot - 1);
  p.tolerance = 0.5 * std::pow(10.0, -decimals);
  return p;
}

// The README's tables: each `## <folder>/ ...` heading names the folder its table's files are in.
std::vector<Row> readme_rows(const std::filesystem::path& readme) {
  std::istringstream in(read_text(readme));
  std::vector<Row> rows;
  std::string line, folder;
  std::vector<std::string> header;
  int number = 0, table_line = 0;
  while (std::getline(in, line)) {
    ++number;
    line = trim(line);
    if (line.rfind("## ", 0) == 0) {
      folder = split(line.substr(3), ' ').front();
      header.clear();
      continue;
    }
    if (line.empty() || line[0] != '|') {
      header.clear();
      table_line = 0;
      continue;
    }
    std::vector<std::string> cells = split(line.substr(1, line.size() - 2), '|');
    ++table_line;
    if (table_line == 1) {
      header = cells;
      continue;
    }
    if (table_line == 2) continue;  // |---|---|
    EXPECT_EQ(cells.size(), header.size()) << readme << ":" << number;
    Row row;
    row.line = number;
    for (std::size_t c = 0; c < std::min(cells.size(), header.size()); ++c) row.columns[header[c]] = cells[c];
    row.file = std::filesystem::path(folder) / row.columns["file"];
    rows.push_back(row);
  }
  return rows;
}

void expect_printed(double actual, const std::string& text, const std::string& what) {
  const std::optional<Printed> p = printed_number(text);
  if (!p) return;
  EXPECT_NEAR(actual, p->value, p->tolerance) << what << " (README: " << text << ")";
}

// "4.50 / 1.87" -> both halves checked.
void expect_pair(double first, double second, const std::string& text, const std::string& what) {
  const std::vector<std::string> parts = split(text, '/');
  ASSERT_EQ(parts.size(), 2u) << what << ": '" << text << "'";
  expect_printed(first, parts[0], what + " (first)");
  expect_printed(second, parts[1], what + " (second)");
}

template <int K>
void check_row(const Row& row, const mesh::CellMesh<K>& m, const std::string& kind) {
  const metrics::QualitySummary s = metrics::summarize(metrics::cell_qualities(m), mesh::count_used_nodes(m));
  int checked = 0;
  for (const auto& [column, text] : row.columns) {
    const std::string what = row.file.string() + " " + column;
    ++checked;
    if (column == "file" || column == "note") {
      --checked;
    } else if (column == "cells" || column == "hexes") {
      expect_printed(m.num_cells(), split(text, ' ').front(), what);
      const auto words = split(text, ' ');
      if (words.size() > 1) {
        EXPECT_EQ(words[1], kind) << what;
      } else {
        EXPECT_EQ(kind, "hex") << what;
      }
    } else if (column == "points" || column == "nodes") {
      expect_printed(m.num_points(), text, what);
    } else if (column == "boundary nodes") {
      const mesh::Topology<K> t = mesh::build_topology(m);
      expect_printed(std::count(t.boundary_node.begin(), t.boundary_node.end(), 1), text, what);
    } else if (column == "condition max (valid)") {
      expect_printed(s.condition.max, text, what);
    } else if (column == "condition max / mean") {
      expect_pair(s.condition.max, s.condition.mean, text, what);
    } else if (column == "shape f min / mean") {
      expect_pair(s.shape.min, s.shape.mean, text, what);
    } else if (column == "SJ min") {
      expect_printed(s.scaled_jacobian.min, text, what);
    } else if (column == "tangled") {
      if (text == "yes") {
        EXPECT_GT(s.tangled, 0) << what;
      } else {
        expect_printed(s.tangled, text, what);
      }
    } else {
      --checked;
      ADD_FAILURE() << "README column '" << column << "' is not known to this test (" << row.file << ")";
    }
  }
  EXPECT_GE(checked, 5) << row.file;
  if (row.columns.count("note") && row.columns.at("note").find("CRLF") != std::string::npos) {
    EXPECT_NE(read_text(shared_mesh(row.file.string())).find("\r\n"), std::string::npos) << row.file;
  }
}

TEST(SharedMeshes, ReadmeListsEveryMesh) {
  const std::vector<Row> rows = readme_rows(shared_mesh("README.md"));
  std::vector<std::filesystem::path> listed;
  for (const Row& row : rows) listed.push_back(row.file);
  std::sort(listed.begin(), listed.end());
  std::vector<std::filesystem::path> present;
  for (const auto& p : shared_meshes()) present.push_back(std::filesystem::relative(p, shared_mesh("")));
  EXPECT_EQ(listed, present);
  EXPECT_GE(rows.size(), 14u);
}

TEST(SharedMeshes, FiguresMatchTheReadme) {
  for (const Row& row : readme_rows(shared_mesh("README.md"))) {
    SCOPED_TRACE("README.md:" + std::to_string(row.line) + " " + row.file.string());
    mesh::MeshFile file = mesh::read_mesh_file(shared_mesh(row.file.string()));
    EXPECT_EQ(file.other_cells, 0u);
    if (!file.hexes.empty()) {
      EXPECT_TRUE(file.quads.empty());
      check_row(row, mesh::take_hex_mesh(std::move(file)), "hex");
    } else {
      check_row(row, mesh::take_quad_mesh(std::move(file)), "quad");
    }
  }
}

// The README says most mesquite files carry `fixed`; a file with the scalar has one flag per
// point and at least one fixed node, a file without it (gmsh) has none.
TEST(SharedMeshes, FixedFlagsAreReadWhenPresent) {
  for (const auto& path : shared_meshes()) {
    SCOPED_TRACE(path.string());
    const mesh::MeshFile file = mesh::read_mesh_file(path);
    const bool has_scalar = read_text(path).find("fixed") != std::string::npos;
    EXPECT_EQ(!file.fixed.empty(), has_scalar);
    if (!file.fixed.empty()) {
      EXPECT_EQ(file.fixed.size(), static_cast<std::size_t>(file.points.cols()));
      EXPECT_GT(std::count(file.fixed.begin(), file.fixed.end(), 1), 0);
    }
  }
}

}  // namespace
}  // namespace hexshape::testing
