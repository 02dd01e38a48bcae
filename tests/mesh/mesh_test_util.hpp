#pragma once
// Helpers shared by the mesh tests: the cells of a file as a mesh, exact mesh comparison, and
// the check that a reader rejects input with one InputError line naming the file and the place.
#include "mesh/error.hpp"
#include "mesh/mesh_file.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <stdexcept>
#include <string>

namespace hexshape::testing {

// The hexes of a file when it has any, otherwise its quads; all points kept.
struct SomeMesh {
  bool hex = false;
  mesh::HexMesh hexes;
  mesh::QuadMesh quads;
};

inline SomeMesh some_mesh(mesh::MeshFile file) {
  SomeMesh m;
  m.hex = !file.hexes.empty();
  if (m.hex) m.hexes = mesh::take_hex_mesh(std::move(file));
  else m.quads = mesh::take_quad_mesh(std::move(file));
  return m;
}

// `text` with the first occurrence of `from` replaced (throws if it is absent, so a test whose
// template changed fails loudly instead of testing nothing).
inline std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  if (at == std::string::npos) throw std::logic_error("replaced: '" + from + "' not in the text");
  return text.replace(at, from.size(), to);
}

// Bit-for-bit equality of coordinates (so -0.0 and 0.0 differ, as they would in a file).
inline bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Points bit for bit, cells exactly, and the fixed flags when `with_fixed`.
template <int K>
void expect_same_mesh(const mesh::CellMesh<K>& expected, const mesh::MeshFile& actual, bool with_fixed,
                      const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_EQ(actual.points.cols(), expected.points.cols());
  int differing = 0;
  for (Eigen::Index i = 0; i < expected.points.cols(); ++i)
    for (int d = 0; d < 3; ++d)
      if (!same_bits(actual.points(d, i), expected.points(d, i)) && differing++ < 3)
        ADD_FAILURE() << "point " << i << " coordinate " << d << ": " << actual.points(d, i) << " != "
                      << expected.points(d, i);
  EXPECT_EQ(differing, 0) << "coordinates that differ";
  EXPECT_EQ(mesh::cells_of<K>(actual), expected.cells);
  EXPECT_EQ(K == 8 ? actual.quads.size() : actual.hexes.size(), 0u);
  EXPECT_EQ(actual.other_cells, 0u);
  if (with_fixed) {
    EXPECT_EQ(actual.fixed, expected.fixed);
  }
}

// Runs `parse`, which must throw an InputError whose message is a single line starting with
// `label` followed by ":<line>: " (or ": byte <offset>: " when `place` is kByte, or ": " alone
// for errors about the whole file). Returns the message for further checks.
enum class Place { kLine, kByte, kLineOrByte, kFile };

// `rest` is `prefix`, digits, ": " and some text.
inline bool place_is(const std::string& rest, const std::string& prefix) {
  if (rest.rfind(prefix, 0) != 0) return false;
  std::size_t i = prefix.size();
  const std::size_t digits = i;
  while (i < rest.size() && rest[i] >= '0' && rest[i] <= '9') ++i;
  return i > digits && rest.compare(i, 2, ": ") == 0 && rest.size() > i + 2;
}

template <class Parse>
std::string expect_input_error(Parse&& parse, const std::string& label, Place place = Place::kLineOrByte) {
  try {
    parse();
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.find('\n'), std::string::npos) << "more than one line: " << message;
    EXPECT_EQ(message.rfind(label, 0), 0u) << "does not start with the file name: " << message;
    const std::string rest = message.substr(std::min(label.size(), message.size()));
    const bool line = place_is(rest, ":"), byte = place_is(rest, ": byte ");
    const bool ok = place == Place::kLine         ? line
                    : place == Place::kByte       ? byte
                    : place == Place::kLineOrByte ? line || byte
                                                  : rest.size() > 2 && rest.rfind(": ", 0) == 0;
    EXPECT_TRUE(ok) << "does not name the place: " << message;
    return message;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected an InputError, got another exception: " << e.what();
    return {};
  }
  ADD_FAILURE() << "expected an InputError, but the input was accepted";
  return {};
}

// The error names `label`, line `line` (1-based) and says `what`.
template <class Parse>
void expect_line_error(Parse&& parse, const std::string& label, int line, const std::string& what) {
  SCOPED_TRACE("expected line " + std::to_string(line) + ": " + what);
  const std::string message = expect_input_error(parse, label, Place::kLine);
  EXPECT_EQ(message.rfind(label + ":" + std::to_string(line) + ": ", 0), 0u) << message;
  EXPECT_NE(message.find(what), std::string::npos) << message;
}

}  // namespace hexshape::testing
