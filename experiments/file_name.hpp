#pragma once
// Names read from JSON (an experiment's "name", a study's output stem, ...) become file and
// folder names under an output folder, so they must be plain names: one path component that
// stays inside that folder. Anything else is refused with one line naming the JSON field, never
// sanitized into something the user did not write.
#include <filesystem>
#include <string>

namespace hexshape::experiments {

// Longest accepted name in bytes. The studies append suffixes such as
// "-counterexample-quad-2-inverse-condition.json" and a file name must stay within NAME_MAX.
inline constexpr std::size_t kMaxNameLength = 128;
inline constexpr std::size_t kMaxFileNameLength = 255;

// "" when `name` is a plain name, else why not: empty, '/' or '\' (a path, absolute or not),
// starting with '.' ("." , ".." and hidden files), a control character (NUL included), longer
// than `max_length` bytes.
std::string why_not_plain_name(const std::string& name, std::size_t max_length = kMaxNameLength);

// Returns `name`; throws InputError "<where>: <why> (got "<name>")" when it is not plain. The
// name is shown JSON-escaped, so a control character cannot break the one-line error.
const std::string& check_plain_name(const std::string& name, const std::string& where,
                                    std::size_t max_length = kMaxNameLength);

// dir / file_name, refusing (InputError naming `where`) a file name that is not plain: the last
// check where a file is written, for names built from several parts.
std::filesystem::path file_in(const std::filesystem::path& dir, const std::string& file_name, const std::string& where);

}  // namespace hexshape::experiments
