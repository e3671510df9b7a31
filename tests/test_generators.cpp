// The generated solver files are current: every generator in scripts/ regenerates its output in
// memory (--check, scripts/generator_common.py) and must find the file on disk byte-identical,
// including the sha256 of the generator's own source in the header. Skipped when no python3 with
// the generator's packages is installed; generators whose check takes minutes run only with
// RADMATCH_SLOW_TESTS=1.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "support/run.h"

namespace {

struct Generator {
  const char* script;   // under scripts/
  const char* imports;  // the Python packages it needs, as an import statement
  bool slow;            // --check takes more than ~60 s
};

// --check times measured on the 2-core CI machine: h5l1l2 ~6 s, f9l1l2 ~2 s, e6l ~1 s.
const Generator kGenerators[] = {
    {"h5l1l2_template.py", "import sympy", false},
    {"f9l1l2_template.py", "import numpy, sympy", false},
    {"e6l_template.py", "import numpy", false},
};

bool succeeds(const std::string& command) { return std::system((command + " >/dev/null 2>&1").c_str()) == 0; }

// The first of python3 on PATH and the system's /usr/bin/python3 that imports the packages
// (a pyenv or venv python3 may lack the Debian packages the generators use); empty if none.
std::string python_with(const char* imports) {
  for (const char* python : {"python3", "/usr/bin/python3"})
    if (succeeds(std::string(python) + " -c " + radmatch::testing::shell_quote(imports))) return python;
  return {};
}

// The command's exit status and its output (stdout and stderr).
int run_capturing(const std::string& command, std::string* output) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return -1;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) output->append(buf, n);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

class GeneratorCheck : public ::testing::TestWithParam<Generator> {};

TEST_P(GeneratorCheck, OutputIsCurrent) {
  const Generator& g = GetParam();
  if (g.slow) {
    const char* slow = std::getenv("RADMATCH_SLOW_TESTS");
    if (!slow || std::string(slow) != "1")
      GTEST_SKIP() << g.script << " --check takes minutes: set RADMATCH_SLOW_TESTS=1 to run it";
  }
  const std::string python = python_with(g.imports);
  if (python.empty()) GTEST_SKIP() << "no python3 with the packages of " << g.script << " (" << g.imports << ")";
  const std::string script = std::string(RADMATCH_SOURCE_DIR) + "/scripts/" + g.script;
  std::string output;
  const int status = run_capturing(python + " " + radmatch::testing::shell_quote(script) + " --check", &output);
  EXPECT_EQ(status, 0) << g.script << " --check failed:\n" << output;
}

std::string generator_name(const ::testing::TestParamInfo<Generator>& info) {
  const std::string script = info.param.script;
  return script.substr(0, script.find('_'));  // h5l1l2_template.py → h5l1l2
}

INSTANTIATE_TEST_SUITE_P(Scripts, GeneratorCheck, ::testing::ValuesIn(kGenerators), generator_name);

}  // namespace
