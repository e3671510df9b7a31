// radmatch as installed (cmake/install.cmake): `cmake --install` into a prefix that is then
// moved runs the example with the codec module from its own lib/radmatch/; the man pages carry
// every option of --help; bash completion completes commands and options; the Debian package
// (cpack, unpacked with dpkg-deb) runs the same and declares its runtime dependencies.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <regex>
#include <set>
#include <string>

#include "support/run.h"

namespace fs = std::filesystem;
using namespace radmatch::testing;

namespace {

struct Shell {
  int code;
  std::string out;
};
Shell sh(const std::string& command) {
  std::string out;
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (!p) return {-1, ""};
  char buf[4096];
  for (size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

const std::string kBuild = fs::path(RADMATCH_BINARY).parent_path().string();
const std::string kExample = std::string(RADMATCH_SOURCE_DIR) + "/examples/rendered-general/";

// The installed radmatch at `bin` runs the example, loading the codec module (to write the
// drawing) from `expected_module_dir`.
void runs_the_example(const std::string& bin, const std::string& expected_module_dir, const std::string& tmp) {
  const Shell v = sh(shell_quote(bin) + " --version");
  EXPECT_EQ(v.code, 0) << v.out;
  EXPECT_NE(v.out.find("0."), std::string::npos) << v.out;
  const Shell r = sh("LD_DEBUG=files " + shell_quote(bin) + " pair " + shell_quote(kExample + "image1.jpg") + " " +
                     shell_quote(kExample + "image2.jpg") + " --draw " + shell_quote(tmp + "/draw.png"));
  EXPECT_EQ(r.code, 0) << r.out.substr(0, 2000);
  EXPECT_NE(r.out.find("calling init: " + expected_module_dir + "/libradmatch_opencv_codecs.so"), std::string::npos)
      << "the codec module was not loaded from " << expected_module_dir;
  EXPECT_TRUE(fs::exists(tmp + "/draw.png"));
}

}  // namespace

TEST(Install, MovedPrefixRunsTheExampleManPagesAndCompletion) {
  const std::string tmp = make_temp_dir();
  const Shell inst = sh("cmake --install " + shell_quote(kBuild) + " --prefix " + shell_quote(tmp + "/prefix"));
  ASSERT_EQ(inst.code, 0) << inst.out;
  fs::rename(tmp + "/prefix", tmp + "/moved");
  runs_the_example(tmp + "/moved/bin/radmatch", tmp + "/moved/bin/../lib/radmatch", tmp);

  // Man pages (when help2man was there at build time): every option of --help is in the page.
  const std::string man = tmp + "/moved/share/man/man1/radmatch-pair.1";
  if (fs::exists(kBuild + "/man/radmatch-pair.1")) {
    ASSERT_TRUE(fs::exists(man));
    std::string page = read_text(man);
    page = std::regex_replace(page, std::regex(R"(\\-)"), "-");
    const Shell help = sh(shell_quote(RADMATCH_BINARY) + " pair --help");
    std::set<std::string> options;
    const std::regex option("--[a-z][a-z0-9-]*");
    for (auto it = std::sregex_iterator(help.out.begin(), help.out.end(), option); it != std::sregex_iterator(); ++it)
      options.insert(it->str());
    EXPECT_GT(options.size(), 20u);
    for (const std::string& o : options) EXPECT_NE(page.find(o), std::string::npos) << o << " missing from " << man;
    for (const char* cmd : {"synth", "estimate", "undistort", "distort", "rank", "calibrate"})
      EXPECT_TRUE(fs::exists(tmp + "/moved/share/man/man1/radmatch-" + std::string(cmd) + ".1")) << cmd;
  } else {
    std::printf("help2man was not found at build time: no man pages to check\n");
  }

  // Bash completion: commands, then the command's options.
  const std::string completion = tmp + "/moved/share/bash-completion/completions/radmatch";
  ASSERT_TRUE(fs::exists(completion));
  auto complete = [&](const std::string& words) {
    return sh("bash -c " + shell_quote("source " + shell_quote(completion) + "; COMP_WORDS=(" + words +
                                       "); COMP_CWORD=$((${#COMP_WORDS[@]}-1)); _radmatch; echo \"${COMPREPLY[*]}\""))
        .out;
  };
  const std::string bin = shell_quote(tmp + "/moved/bin/radmatch");
  EXPECT_EQ(complete(bin + " pa"), "pair\n");
  EXPECT_NE(complete(bin + " pair --draw-u").find("--draw-undistorted"), std::string::npos);
  EXPECT_NE(complete(bin + " estimate --st").find("--strict"), std::string::npos);
  fs::remove_all(tmp);
}

TEST(Install, DebianPackageRunsUnpackedAndDeclaresItsDependencies) {
  if (sh("command -v cpack && command -v dpkg-deb").code != 0) GTEST_SKIP() << "cpack or dpkg-deb missing";
  const std::string tmp = make_temp_dir();
  const Shell pack = sh("cd " + shell_quote(kBuild) + " && cpack -G DEB -B " + shell_quote(tmp + "/deb"));
  ASSERT_EQ(pack.code, 0) << pack.out;
  std::string deb;
  for (const auto& e : fs::directory_iterator(tmp + "/deb"))
    if (e.path().extension() == ".deb") deb = e.path().string();
  ASSERT_FALSE(deb.empty()) << pack.out;
  const Shell depends = sh("dpkg-deb -f " + shell_quote(deb) + " Depends");
  EXPECT_NE(depends.out.find("libopencv-core406"), std::string::npos) << depends.out;
  EXPECT_NE(depends.out.find("libjpeg62-turbo"), std::string::npos) << depends.out;
  ASSERT_EQ(sh("dpkg-deb -x " + shell_quote(deb) + " " + shell_quote(tmp + "/root")).code, 0);
  runs_the_example(tmp + "/root/usr/bin/radmatch", tmp + "/root/usr/bin/../lib/radmatch", tmp);
  EXPECT_TRUE(fs::exists(tmp + "/root/usr/share/man/man1/radmatch.1") || !fs::exists(kBuild + "/man/radmatch.1"));
  fs::remove_all(tmp);
}
