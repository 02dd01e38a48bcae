#pragma once
// Shortest text that reads back to the same double (std::to_chars), for exact ASCII round trips.
#include <charconv>
#include <string>

namespace hexshape::mesh {

inline void append_real(std::string& out, double value, char separator) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out.append(buffer, result.ptr);
  out.push_back(separator);
}

}  // namespace hexshape::mesh
