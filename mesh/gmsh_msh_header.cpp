#include "mesh/gmsh_msh.hpp"

#include "mesh/error.hpp"

#include <cctype>
#include <cstdlib>

namespace hexshape::mesh {

double parse_msh_version(const std::string& source, std::string_view head) {
  std::size_t i = 0;
  while (i < head.size() && std::isspace(static_cast<unsigned char>(head[i]))) ++i;
  constexpr std::string_view tag = "$MeshFormat";
  if (head.substr(i, tag.size()) != tag) throw InputError(source + ": not a gmsh .msh file (no $MeshFormat at the start)");
  i += tag.size();
  while (i < head.size() && std::isspace(static_cast<unsigned char>(head[i]))) ++i;
  std::size_t j = i;
  while (j < head.size() && (std::isdigit(static_cast<unsigned char>(head[j])) || head[j] == '.')) ++j;
  const std::string text(head.substr(i, j - i));
  char* end = nullptr;
  const double version = text.empty() ? 0.0 : std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size())
    throw InputError(source + ": $MeshFormat: expected a version number");
  if (!((version >= 2.0 && version < 3.0) || (version >= 4.0 && version < 5.0)))
    throw InputError(source + ": $MeshFormat: version " + text + " is not supported (expected 2.2 or 4.1)");
  return version;
}

}  // namespace hexshape::mesh
