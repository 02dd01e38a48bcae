#pragma once
// Small legacy VTK files for the reader tests, written out by hand so that the tests do not
// depend on the writer: two unit hexes side by side (the nodes and cells of
// mesh::structured_box(2, 1, 1, {0,0,0}, {2,1,1})), as ASCII text or as big-endian binary.
#include "tests/mesh/mesh_test_util.hpp"

#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace hexshape::testing {

// Line numbers in kTwoHexes: POINTS on 5, the points on 6-17, CELLS on 18, the cells on 19-20,
// CELL_TYPES on 21, the types on 22-23.
inline const std::string kTwoHexes =
    "# vtk DataFile Version 3.0\n"
    "two hexes\n"
    "ASCII\n"
    "DATASET UNSTRUCTURED_GRID\n"
    "POINTS 12 double\n"
    "0 0 0\n"
    "1 0 0\n"
    "2 0 0\n"
    "0 1 0\n"
    "1 1 0\n"
    "2 1 0\n"
    "0 0 1\n"
    "1 0 1\n"
    "2 0 1\n"
    "0 1 1\n"
    "1 1 1\n"
    "2 1 1\n"
    "CELLS 2 18\n"
    "8 0 1 4 3 6 7 10 9\n"
    "8 1 2 5 4 7 8 11 10\n"
    "CELL_TYPES 2\n"
    "12\n"
    "12\n";

inline constexpr int kTwoHexesCellLine = 19;

// Big-endian bytes, as legacy VTK binary data is stored.
class BigEndian {
 public:
  template <class T>
  BigEndian& put(T value) {
    char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    if constexpr (std::endian::native == std::endian::little)
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
    data_.append(bytes, sizeof(T));
    return *this;
  }
  BigEndian& text(const std::string& s) {
    data_ += s;
    return *this;
  }
  const std::string& str() const { return data_; }

 private:
  std::string data_;
};

struct BinaryTwoHexes {
  std::vector<double> points;
  std::vector<std::int32_t> cells;
  std::vector<std::int32_t> types{12, 12};
  std::string extra;  // appended after CELL_TYPES (POINT_DATA ...)

  BinaryTwoHexes() {
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 3; ++i) points.insert(points.end(), {double(i), double(j), double(k)});
    cells = {8, 0, 1, 4, 3, 6, 7, 10, 9, 8, 1, 2, 5, 4, 7, 8, 11, 10};
  }

  std::string str() const {
    BigEndian b;
    b.text("# vtk DataFile Version 3.0\ntwo hexes\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS " +
           std::to_string(points.size() / 3) + " double\n");
    for (double p : points) b.put(p);
    b.text("\nCELLS " + std::to_string(types.size()) + " " + std::to_string(cells.size()) + "\n");
    for (auto c : cells) b.put(c);
    b.text("\nCELL_TYPES " + std::to_string(types.size()) + "\n");
    for (auto t : types) b.put(t);
    b.text("\n" + extra);
    return b.str();
  }
};

}  // namespace hexshape::testing
