#pragma once
// RFC 4648 base64, as VTK's XML "binary" format uses it.
#include <optional>
#include <string>
#include <string_view>

namespace hexshape::mesh {

void base64_encode(std::string_view bytes, std::string& out);
// Decodes, ignoring whitespace; std::nullopt on an invalid character or length.
std::optional<std::string> base64_decode(std::string_view text);

}  // namespace hexshape::mesh
