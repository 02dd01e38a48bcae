#pragma once
// Errors a user can cause: a bad file, a bad option, a mesh the requested operation cannot take.
// The message is one line and names the file (and line, or JSON field) it is about; the CLI
// prints it and exits non-zero.
#include <stdexcept>
#include <string>

namespace hexshape {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace hexshape
