// A test suite over two rendered scene pairs in a temporary folder, as the rank tests use them:
// a general 3D scene (g1.png, g2.png; seed 3) and a plane (p1.png, p2.png; seed 2), 400x300,
// λ1 −0.2, λ2 −0.4 (render_scene_pair).
#pragma once

#include <gtest/gtest.h>

#include <string>

namespace radmatch::testing {

class RenderedScenes : public ::testing::Test {
 protected:
  static void SetUpTestSuite();
  static void TearDownTestSuite();
  static std::string path(const std::string& name) { return *dir_ + "/" + name; }

 private:
  static std::string* dir_;
};

}  // namespace radmatch::testing
