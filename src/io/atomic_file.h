// Writing outputs safely: to a temporary name beside the target, then renamed over it, so a
// reader never sees a half-written file and an interrupted run leaves nothing behind.
#pragma once

#include <stdexcept>
#include <string>

namespace radmatch {

// An I/O failure; what() names the file and the problem. The CLI maps it to exit code 3.
struct IoError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Throws IoError on failure (the temporary file is removed).
void write_file_atomically(const std::string& path, const std::string& content);

}  // namespace radmatch
