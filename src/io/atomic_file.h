// Writing outputs safely: to a temporary name beside the target, then renamed over it, so a
// reader never sees a half-written file and an interrupted run leaves nothing behind.
#pragma once

#include <string>

#include "io/errors.h"

namespace radmatch {

// Throws IoError on failure (the temporary file is removed).
void write_file_atomically(const std::string& path, const std::string& content);

}  // namespace radmatch
