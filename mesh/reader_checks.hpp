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

template <class Cell>
void check_distinct_nodes(const ByteReader& in, const Cell& cell, long long cell_number) {
  for (std::size_t i = 0; i < cell.size(); ++i)
    for (std::size_t j = i + 1; j < cell.size(); ++j)
      if (cell[i] == cell[j])
        in.fail("cell " + std::to_string(cell_number) + " uses node " + std::to_string(cell[i]) +
                " twice");
}

}  // namespace hexshape::mesh
