// data-synth: the ground truth reproduces the noise-free correspondences (issue 2), checked
// with the conventions of docs/conventions.md written out here, independently of the camera module.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "data-synth/render.h"
#include "data-synth/synth.h"

using radmatch::synth::SceneParams;
using radmatch::synth::SceneType;

namespace {

// p = (x_n, y_n, 1 + λ|x_n|²) with x_n = (x − c)/s, c = ((W−1)/2, (H−1)/2), s = max(W,H)/2.
Eigen::Vector3d lifted(const Eigen::Vector2d& px, int w, int h, double lambda) {
  const Eigen::Vector2d c((w - 1) / 2.0, (h - 1) / 2.0);
  const double s = std::max(w, h) / 2.0;
  const Eigen::Vector2d xn = (px - c) / s;
  return {xn.x(), xn.y(), 1.0 + lambda * xn.squaredNorm()};
}

SceneParams params(SceneType scene, uint64_t seed) {
  SceneParams p;
  p.scene = scene;
  p.width1 = 1200;
  p.height1 = 800;
  p.width2 = 640;
  p.height2 = 480;
  p.lambda1 = -0.2;
  p.lambda2 = -0.4;
  p.n = 200;
  p.seed = seed;
  return p;
}

}  // namespace

TEST(Synth, EpipolarResidualsVanishForGeneralScenes) {
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    const auto p = params(SceneType::General, seed);
    const auto scene = radmatch::synth::generate(p);
    ASSERT_EQ(scene.matches.size(), 200u);
    ASSERT_TRUE(scene.truth.F.has_value());
    EXPECT_FALSE(scene.truth.H.has_value());
    const Eigen::Matrix3d& F = *scene.truth.F;
    EXPECT_NEAR(F.norm(), 1.0, 1e-12);
    EXPECT_NEAR(F.determinant(), 0.0, 1e-12);
    for (const auto& c : scene.matches) {
      const Eigen::Vector3d p1 = lifted(c.x1, p.width1, p.height1, p.lambda1).normalized();
      const Eigen::Vector3d p2 = lifted(c.x2, p.width2, p.height2, p.lambda2).normalized();
      EXPECT_LT(std::abs(p2.dot(F * p1)), 1e-9);
      EXPECT_GE(c.x1.x(), 0.0);
      EXPECT_LE(c.x2.x(), p.width2 - 1.0);
    }
  }
}

TEST(Synth, TransferResidualsVanishForPlaneAndRotation) {
  for (SceneType type : {SceneType::Plane, SceneType::Rotation}) {
    for (uint64_t seed = 1; seed <= 20; ++seed) {
      const auto p = params(type, seed);
      const auto scene = radmatch::synth::generate(p);
      ASSERT_TRUE(scene.truth.H.has_value());
      const Eigen::Matrix3d& H = *scene.truth.H;
      EXPECT_NEAR(H.norm(), 1.0, 1e-12);
      for (const auto& c : scene.matches) {
        const Eigen::Vector3d p1 = lifted(c.x1, p.width1, p.height1, p.lambda1);
        const Eigen::Vector3d p2 = lifted(c.x2, p.width2, p.height2, p.lambda2);
        const Eigen::Vector3d q = H * p1;
        EXPECT_LT((q.head<2>() / q.z() - p2.head<2>() / p2.z()).norm(), 1e-9);
        if (scene.truth.F) {
          EXPECT_LT(std::abs(p2.normalized().dot(*scene.truth.F * p1.normalized())), 1e-9);
        }
      }
      EXPECT_EQ(scene.truth.F.has_value(), type == SceneType::Plane);
    }
  }
}

// A static scene: one camera barely moved. Every true correspondence moves by less than a
// pixel, and by no more than the truth's max_motion_px (which reaches at least 0.1 px), yet
// the motion has a translation: F exists and holds on the points.
TEST(Synth, StaticScenesMoveLessThanAPixelAndHaveF) {
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    SceneParams p;
    p.scene = SceneType::Static;
    p.width1 = p.width2 = 800;
    p.height1 = p.height2 = 600;
    p.lambda1 = p.lambda2 = -0.3;
    p.n = 300;
    p.seed = seed;
    const auto scene = radmatch::synth::generate(p);
    ASSERT_EQ(scene.matches.size(), 300u);
    ASSERT_TRUE(scene.truth.max_motion_px.has_value());
    const double bound = *scene.truth.max_motion_px;
    EXPECT_GE(bound, 0.1 - 1e-6);
    EXPECT_LE(bound, 0.9 + 1e-6);
    EXPECT_GT(scene.truth.t.norm(), 0.0);
    EXPECT_FALSE(scene.truth.H.has_value());
    ASSERT_TRUE(scene.truth.F.has_value());
    const Eigen::Matrix3d& F = *scene.truth.F;
    EXPECT_NEAR(F.norm(), 1.0, 1e-12);
    EXPECT_NEAR(F.determinant(), 0.0, 1e-12);
    double largest = 0.0;
    for (const auto& c : scene.matches) {
      ASSERT_TRUE(c.inlier);
      const double motion = (c.x2 - c.x1).norm();
      EXPECT_LT(motion, 1.0) << "seed " << seed;
      EXPECT_LE(motion, bound * (1.0 + 1e-3)) << "seed " << seed;
      largest = std::max(largest, motion);
      const Eigen::Vector3d p1 = lifted(c.x1, p.width1, p.height1, p.lambda1).normalized();
      const Eigen::Vector3d p2 = lifted(c.x2, p.width2, p.height2, p.lambda2).normalized();
      EXPECT_LT(std::abs(p2.dot(F * p1)), 1e-9);
    }
    EXPECT_GT(largest, 0.05) << "seed " << seed;
  }
}

// The rendered static scene's true correspondences lie within the same bound (its surfaces
// stay within the depths the bound is measured at).
TEST(Synth, RenderedStaticScenesMoveLessThanTheBound) {
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    SceneParams p;
    p.scene = SceneType::Static;
    p.width1 = p.width2 = 160;
    p.height1 = p.height2 = 120;
    p.lambda1 = p.lambda2 = -0.3;
    p.n = 300;
    p.seed = seed;
    const auto scene = radmatch::synth::generate(p);
    radmatch::synth::RenderOptions o;
    o.supersample = 1;
    const auto rendered = radmatch::synth::render_scene(scene.truth, o);
    ASSERT_EQ(rendered.matches.size(), 300u);
    const double bound = *scene.truth.max_motion_px;
    for (const auto& c : rendered.matches) EXPECT_LE((c.x2 - c.x1).norm(), bound * (1.0 + 1e-3)) << "seed " << seed;
  }
}

TEST(Synth, SameSeedSameOutputOtherSeedOtherOutput) {
  auto p = params(SceneType::General, 7);
  p.noise_px = 0.5;
  p.outlier_fraction = 0.3;
  std::ostringstream a, b, c;
  radmatch::synth::write_matches(a, radmatch::synth::generate(p));
  radmatch::synth::write_matches(b, radmatch::synth::generate(p));
  p.seed = 8;
  radmatch::synth::write_matches(c, radmatch::synth::generate(p));
  EXPECT_EQ(a.str(), b.str());
  EXPECT_NE(a.str(), c.str());
}

TEST(Synth, OutlierFractionAndNoise) {
  auto p = params(SceneType::Plane, 3);
  p.outlier_fraction = 0.25;
  p.noise_px = 1.0;
  const auto noisy = radmatch::synth::generate(p);
  int outliers = 0;
  double sum_sq = 0.0;
  int count = 0;
  const Eigen::Matrix3d& H = *noisy.truth.H;
  for (const auto& c : noisy.matches) {
    if (!c.inlier) {
      ++outliers;
      continue;
    }
    // Transfer error in normalised units of image 2, converted to pixels: with σ = 1 px in
    // both images it is of the order of a pixel, not zero and not huge.
    const Eigen::Vector3d q = H * lifted(c.x1, p.width1, p.height1, p.lambda1);
    const Eigen::Vector3d p2 = lifted(c.x2, p.width2, p.height2, p.lambda2);
    sum_sq += (q.head<2>() / q.z() - p2.head<2>() / p2.z()).squaredNorm() * 320.0 * 320.0;
    ++count;
  }
  EXPECT_EQ(outliers, 50);
  const double rms = std::sqrt(sum_sq / count);
  EXPECT_GT(rms, 0.3);
  EXPECT_LT(rms, 10.0);
}

TEST(Synth, RejectsImpossibleParameters) {
  auto p = params(SceneType::General, 1);
  p.outlier_fraction = 1.5;
  EXPECT_THROW(radmatch::synth::generate(p), std::invalid_argument);
  p = params(SceneType::General, 1);
  p.width1 = 0;
  EXPECT_THROW(radmatch::synth::generate(p), std::invalid_argument);
}
