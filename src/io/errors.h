// Errors that reach the user as one line and an exit code (docs/conventions.md):
// InputError → 2 (bad usage or input), IoError → 3 (I/O failure). what() names the file.
#pragma once

#include <stdexcept>

namespace radmatch {

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct IoError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace radmatch
