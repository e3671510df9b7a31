// Running the radmatch executable from tests, as a user would.
#pragma once

#include <string>

namespace radmatch::testing {

struct RunResult {
  int exit_code = -1;
  std::string out, err;
};

// Runs `radmatch ARGS` through the shell (ARGS is shell text) with stdin from /dev/null.
RunResult run_radmatch(const std::string& args);

// A fresh empty folder under the system temp folder.
std::string make_temp_dir();

std::string read_text(const std::string& path);

}  // namespace radmatch::testing
