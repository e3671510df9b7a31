// Errors that reach the user as one line and an exit code (docs/conventions.md):
// InputError → 2 (bad usage or input), IoError → 3 (I/O failure). what() names the file.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>

namespace radmatch {

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// An option out of its range or inconsistent with another. `option` is the library's name of
// it (e.g. "threshold", "lambda_range", "solver"); the command-line tool shows it as its flag.
// what() is the problem alone, without the option's name.
struct OptionError : InputError {
  OptionError(std::string option_name, const std::string& problem)
      : InputError(problem), option(std::move(option_name)) {}
  std::string option;
};

struct IoError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace radmatch
