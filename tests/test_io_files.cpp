// io/paths.h (the one "would overwrite an input" rule) and io/pairs_file.h.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "io/pairs_file.h"
#include "io/paths.h"
#include "support/run.h"

namespace fs = std::filesystem;

namespace {

class IoFiles : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = radmatch::testing::make_temp_dir(); }
  void TearDown() override { fs::remove_all(dir_); }
  std::string p(const std::string& name) const { return dir_ + "/" + name; }
  void write(const std::string& name, const std::string& text) const { std::ofstream(p(name)) << text; }
  std::string dir_;
};

TEST_F(IoFiles, SameFileInAnySpellingOrHardLink) {
  write("a.png", "a");
  write("b.png", "b");
  fs::create_directory(p("sub"));
  fs::create_symlink(p("a.png"), p("sym.png"));
  fs::create_hard_link(p("a.png"), p("hard.png"));
  EXPECT_TRUE(radmatch::same_file(p("a.png"), p("sub/../a.png")));
  EXPECT_TRUE(radmatch::same_file(p("a.png"), p("sym.png")));
  EXPECT_TRUE(radmatch::same_file(p("hard.png"), p("a.png")));
  EXPECT_FALSE(radmatch::same_file(p("a.png"), p("b.png")));
  EXPECT_FALSE(radmatch::same_file(p("new.png"), p("new.png")));  // not there: not an input
  const radmatch::InputFiles inputs({p("b.png"), p("a.png")});
  ASSERT_NE(inputs.overwritten_by(p("hard.png")), nullptr);
  EXPECT_EQ(*inputs.overwritten_by(p("hard.png")), p("a.png"));
  EXPECT_EQ(inputs.overwritten_by(p("new.png")), nullptr);
}

TEST_F(IoFiles, RefusesOutputsThatAreInputs) {
  write("a.png", "a");
  fs::create_directory(p("sub"));
  EXPECT_NO_THROW(radmatch::refuse_overwriting_input(p("out.json"), {p("a.png")}));
  EXPECT_NO_THROW(radmatch::refuse_overwriting_input("", {p("a.png")}));
  try {
    radmatch::refuse_overwriting_input(p("sub/../a.png"), {p("a.png")}, "--json x");
    FAIL() << "no error";
  } catch (const radmatch::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "--json x: would overwrite an input");
  }
}

TEST_F(IoFiles, PairsFile) {
  write("pairs.txt", "# comment\n  \na.png b.png\r\n\tc d.png\te.png\n  # indented comment\nf g\n");
  const auto pairs = radmatch::read_pairs_file(p("pairs.txt"));
  ASSERT_EQ(pairs.size(), 3u);
  EXPECT_EQ(pairs[0], (radmatch::ImagePathPair{"a.png", "b.png"}));
  EXPECT_EQ(pairs[1], (radmatch::ImagePathPair{"c d.png", "e.png"}));  // tabs: spaces are in the paths
  EXPECT_EQ(pairs[2], (radmatch::ImagePathPair{"f", "g"}));
  write("bad.txt", "a b\na b c\n");
  try {
    radmatch::read_pairs_file(p("bad.txt"));
    FAIL() << "no error";
  } catch (const radmatch::InputError& e) {
    EXPECT_EQ(std::string(e.what()), p("bad.txt") + ":2: expected two image paths, got 3 fields");
  }
  EXPECT_THROW(radmatch::read_pairs_file(p("none.txt")), radmatch::InputError);
}

}  // namespace
