// `radmatch pair` on real lenses: every pair of consecutive views of the two cameras of the
// shared lens set (chessboard-calibrated λ in each camera's truth.json) either reports λ within
// 0.05 of the calibration or says that λ is not determined — never a confident wrong λ.
// Skipped where the shared data is not present.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "pipeline/pair_pipeline.h"

namespace fs = std::filesystem;
using namespace radmatch;

namespace {

void check_camera(const std::string& name, ModelRequest model) {
  const fs::path dir = fs::path(RADMATCH_SHARED_DIR) / "data" / "lens" / name;
  if (!fs::exists(dir / "truth.json")) GTEST_SKIP() << dir << " is not present";
  std::ifstream in(dir / "truth.json");
  const double truth = nlohmann::json::parse(in).at("lambda").get<double>();
  std::vector<std::string> views;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".jpg") views.push_back(e.path().string());
  std::sort(views.begin(), views.end());
  ASSERT_GE(views.size(), 10u);
  int determined = 0;
  for (size_t i = 0; i + 1 < views.size(); ++i) {
    PairOptions o;
    o.guided = true;  // as `radmatch pair`
    o.estimate.model = model;
    o.estimate.distortion = DistortionMode::Shared;
    const PairOutcome out = match_pair_files(views[i], views[i + 1], o);
    const ModelEstimate* m = out.estimate().reported_model();
    if (!m || !m->lambda_certainty.determined) continue;
    ++determined;
    EXPECT_NEAR(m->lambda1, truth, 0.05) << views[i] << " " << views[i + 1] << ": sigma "
                                        << (m->lambda_certainty.sigma ? m->lambda_certainty.sigma->x() : -1.0);
  }
  std::printf("%s: lambda determined on %d of %zu consecutive pairs\n", name.c_str(), determined, views.size() - 1);
}

}  // namespace

TEST(LensPairs, UdacityNeverConfidentlyWrong) { check_camera("udacity-carnd", ModelRequest::H); }
TEST(LensPairs, FisheyeNeverConfidentlyWrong) { check_camera("xinningshen-fisheye", ModelRequest::Auto); }
