#pragma once
// Checks every reader applies while parsing, so errors point at the line (or byte) at fault.
#include "mesh/byte_reader.hpp"

#include <cmath>
#include <string>

namespace hexshape::mesh {

inline double checked_coordinate(const ByteReader& in, double value) {
  if (!std::isfinite(value)) in.fail("coordinate is not a finite number");
  return value;
}

inline int checked_index(const ByteReader& in, long long id, long long num_points) {
  if (id < 0 || id >= num_points)
    in.fail("node index " + std::to_string(id) + " out of range [0, " + std::to_string(num_points) +
            ")");
  return static_cast<int>(id);
}

// A value held as floating point (a float-typed array, or text read as a number) that must be
// an integer: converting a non-finite or out-of-range double to an integer is undefined.
inline long long checked_integral(const ByteReader& in, double value, std::string_view what) {
  if (!(value >= -0x1p63 && value < 0x1p63) || value != std::trunc(value))
    in.fail(std::string(what) + ": expected an integer value");
  return static_cast<long long>(value);
}

// A node that a cell lists twice, or -1.
template <class Cell>
int repeated_node(const Cell& cell) {
  for (std::size_t i = 0; i < cell.size(); ++i)
    for (std::size_t j = i + 1; j < cell.size(); ++j)
      if (cell[i] == cell[j]) return cell[i];
  return -1;
}

inline std::string repeated_node_message(long long cell_number, int node) {
  return "cell " + std::to_string(cell_number) + " uses node " + std::to_string(node) + " twice";
}

template <class Cell>
void check_distinct_nodes(const ByteReader& in, const Cell& cell, long long cell_number) {
  if (const int node = repeated_node(cell); node >= 0) in.fail(repeated_node_message(cell_number, node));
}

}  // namespace hexshape::mesh
