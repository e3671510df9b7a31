// Running the radmatch executable from tests, as a user would.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace radmatch::testing {

struct RunResult {
  int exit_code = -1;
  std::string out, err;
};

// 'text' for the shell, for paths in ARGS below (no quotes inside: test paths have none).
std::string shell_quote(const std::string& text);

// Runs `radmatch ARGS` through the shell (ARGS is shell text) with stdin from /dev/null.
RunResult run_radmatch(const std::string& args);

// The same under limits: at most `address_space_mb` of virtual memory (ulimit -v) and
// `timeout_s` seconds (then killed: exit code 124). A signal shows as 128 + its number.
RunResult run_radmatch_bounded(const std::string& args, int timeout_s, long address_space_mb);

// Starts `radmatch ARGS...` without waiting (no shell), stdout and stderr to the given files:
// for tests that signal the process. Returns its pid; wait_radmatch returns its exit code
// (128 + signal number when a signal killed it).
pid_t start_radmatch(const std::vector<std::string>& args, const std::string& out_path, const std::string& err_path);
int wait_radmatch(pid_t pid);

// A fresh empty folder under the system temp folder.
std::string make_temp_dir();

std::string read_text(const std::string& path);

}  // namespace radmatch::testing
