// The pooled estimate (pipeline/pooled_lambda.h, refine/pooled_refinement.h): many pairs, each
// its own model, one λ. On random instances the pooled λ lies within its σ of the truth where
// each pair alone leaves λ loose; the rendered chessboard views and the two real chessboard
// cameras of the shared lens set give λ within 0.01 of their calibration; pairs that cannot fix λ
// are not determined.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include <nlohmann/json.hpp>

#include "camera/division_model.h"
#include "features/board_corners.h"
#include "features/image_io.h"
#include "pipeline/board_focal.h"
#include "pipeline/calibrate.h"
#include "pipeline/pooled_lambda.h"
#include "refine/pooled_refinement.h"
#include "support/board_views.h"

namespace fs = std::filesystem;
using namespace radmatch;

namespace {

constexpr int kWidth = 640, kHeight = 480;

// A plane seen by two views of one lens: points in a disc of `radius` (normalised units) at a
// random place of image 1, moved by a random homography near the identity, both distorted by λ,
// with Gaussian noise of `noise_px`. Returns the pixels.
PooledPairInput random_plane_pair(std::mt19937_64& rng, double lambda, int n, double radius, double noise_px) {
  const DivisionCamera cam = DivisionCamera::for_image(kWidth, kHeight, lambda);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, noise_px);
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  const double angle = 0.15 * u(rng);
  H.topLeftCorner<2, 2>() = Eigen::Rotation2Dd(angle).toRotationMatrix() * (1.0 + 0.1 * u(rng));
  H(0, 2) = 0.15 * u(rng);
  H(1, 2) = 0.15 * u(rng);
  H(2, 0) = 0.2 * u(rng);
  H(2, 1) = 0.2 * u(rng);
  const Eigen::Vector2d centre(0.5 * u(rng), 0.4 * u(rng));
  PooledPairInput p;
  p.kind = ModelKind::H;
  while (static_cast<int>(p.x1.size()) < n) {
    const Eigen::Vector2d q = centre + radius * Eigen::Vector2d(u(rng), u(rng));
    const Eigen::Vector2d q2 = (H * q.homogeneous()).hnormalized();
    // Undistorted normalised points → pixels of the ideal image → the lens.
    const auto a = cam.distort_px(cam.center + cam.scale * q), b = cam.distort_px(cam.center + cam.scale * q2);
    if (!a || !b || a->x() < 0 || a->y() < 0 || a->x() > kWidth - 1 || a->y() > kHeight - 1 || b->x() < 0 ||
        b->y() < 0 || b->x() > kWidth - 1 || b->y() > kHeight - 1)
      continue;
    p.x1.push_back(*a + Eigen::Vector2d(noise(rng), noise(rng)));
    p.x2.push_back(*b + Eigen::Vector2d(noise(rng), noise(rng)));
  }
  return p;
}

}  // namespace

TEST(PooledLambda, PairsThatAloneCannotTellFixLambdaTogether) {
  // 300 random instances of 12 plane pairs, each in a small disc: the pooled λ is within 3σ of
  // the truth on ≥ 95 % of them, and its σ is below every pair's own.
  std::mt19937_64 rng(7);
  const ImageFrame frame = ImageFrame::for_image(kWidth, kHeight);
  int covered = 0, trials = 0, loose_pairs = 0, pairs_seen = 0;
  for (int t = 0; t < 300; ++t) {
    const double lambda = std::uniform_real_distribution<double>(-0.5, 0.1)(rng);
    std::vector<PooledPairInput> pairs;
    for (int k = 0; k < 12; ++k) {
      pairs.push_back(random_plane_pair(rng, lambda, 25, 0.2, 0.5));
      pairs.back().view1 = k;
      pairs.back().view2 = k + 1;
    }
    PooledLambdaOptions o;
    o.centre_sigma = 0.0;  // the rendered centre is exact
    o.seed = t;
    const PooledLambda r = estimate_pooled_lambda(pairs, frame, o);
    ASSERT_TRUE(r.found) << r.failure;
    ASSERT_TRUE(std::isfinite(r.lambda));
    ASSERT_TRUE(r.lambda_sigma && std::isfinite(*r.lambda_sigma) && *r.lambda_sigma > 0);
    ++trials;
    if (std::abs(r.lambda - lambda) <= 3.0 * *r.lambda_sigma) ++covered;
    for (const PooledPairEstimate& pe : r.pairs) {
      if (!pe.lambda_sigma_alone) continue;
      ++pairs_seen;
      if (*pe.lambda_sigma_alone > 0.02) ++loose_pairs;
      EXPECT_LT(*r.lambda_sigma_fit, *pe.lambda_sigma_alone * std::max(1.0, r.scatter_ratio.value_or(1.0)) + 1e-12);
    }
  }
  EXPECT_GE(covered, 0.95 * trials) << covered << " of " << trials;
  // The instances are the ones this is for: most pairs alone do not fix λ.
  EXPECT_GE(loose_pairs, pairs_seen / 2) << loose_pairs << " of " << pairs_seen;
}

TEST(PooledLambda, PairsWithoutMotionAreNotDetermined) {
  // Every pair an image of the same plane from (nearly) the same place: λ moves nothing.
  std::mt19937_64 rng(3);
  const DivisionCamera cam = DivisionCamera::for_image(kWidth, kHeight, -0.3);
  std::uniform_real_distribution<double> ux(0.0, kWidth - 1.0), uy(0.0, kHeight - 1.0);
  std::normal_distribution<double> noise(0.0, 0.3);
  std::vector<PooledPairInput> pairs;
  for (int k = 0; k < 6; ++k) {
    PooledPairInput p;
    for (int q = 0; q < 80; ++q) {
      const Eigen::Vector2d x(ux(rng), uy(rng));
      p.x1.push_back(x + Eigen::Vector2d(noise(rng), noise(rng)));
      p.x2.push_back(x + Eigen::Vector2d(noise(rng), noise(rng)));
    }
    pairs.push_back(p);
  }
  (void)cam;
  const PooledLambda r = estimate_pooled_lambda(pairs, ImageFrame::for_image(kWidth, kHeight), PooledLambdaOptions{});
  EXPECT_FALSE(r.lambda_determined) << r.lambda << " +- " << r.lambda_sigma.value_or(-1);
  EXPECT_FALSE(r.reason.empty() && r.failure.empty());
}

TEST(PooledLambda, RenderedBoardViewsGiveTheLens) {
  for (const double lambda : {-0.35, -0.1, 0.0}) {
    std::vector<PooledPairInput> views;
    std::vector<Eigen::Vector2d> grid;
    for (int k = 0; k < 54; ++k) grid.emplace_back(k % 9, k / 9);
    int v = 0;
    for (const Eigen::Matrix3d& pose : radmatch::testing::board_poses()) {
      const auto corners = find_board_corners(radmatch::testing::render_board_view(lambda, pose), BoardSize{9, 6});
      if (corners) views.push_back({-1, v, grid, *corners, ModelKind::H, true});
      ++v;
    }
    ASSERT_GE(views.size(), 6u) << "lambda " << lambda << ": the board was found in " << views.size() << " of 8 views";
    const PooledLambda r = estimate_pooled_lambda(views, ImageFrame::for_image(kWidth, kHeight), PooledLambdaOptions{});
    ASSERT_TRUE(r.found) << r.failure;
    EXPECT_TRUE(r.lambda_determined) << r.reason;
    EXPECT_NEAR(r.lambda, lambda, 0.01) << "sigma " << r.lambda_sigma.value_or(-1);
    EXPECT_LE(std::abs(r.lambda - lambda), 3.0 * r.lambda_sigma.value_or(0.0) + 1e-3);
    EXPECT_LT(r.rms_px, 0.5);
  }
}

TEST(PooledLambda, RealChessboardCamerasWithinTheirCalibration) {
  // Both chessboard cameras of the shared lens set (truth.json: λ fitted to the board corners
  // with the board's grid, radmatch's units): `calibrate --board` lands within 0.01, its 3σ
  // covering the calibration. Skipped where the shared data is not present.
  for (const auto& [name, board] : {std::pair{"xinningshen-fisheye", BoardSize{6, 9}}, {"udacity-carnd", BoardSize{9, 6}}}) {
    const fs::path dir = fs::path(RADMATCH_SHARED_DIR) / "data" / "lens" / name;
    if (!fs::exists(dir / "truth.json")) GTEST_SKIP() << dir << " is not present";
    std::ifstream in(dir / "truth.json");
    const double truth = nlohmann::json::parse(in).at("lambda").get<double>();
    CalibrateOptions o;
    o.board = board;
    const CalibrateResult r = calibrate(dir.string(), o);
    ASSERT_TRUE(r.found) << name << ": " << r.failure;
    EXPECT_EQ(r.method, "board");
    EXPECT_TRUE(r.lambda_determined) << name << ": " << r.reason;
    EXPECT_NEAR(r.lambda, truth, 0.01) << name;
    ASSERT_TRUE(r.lambda_sigma);
    EXPECT_LE(std::abs(r.lambda - truth), 3.0 * *r.lambda_sigma) << name;
    // The focal length from the boards against OpenCV's calibration of the same corners (its
    // own lens model, so within 2 %).
    std::ifstream again(dir / "truth.json");
    const double fx = nlohmann::json::parse(again).at("opencv_calibration").at("K").at(0).at(0).get<double>();
    EXPECT_EQ(r.focal_source, "board") << name;
    EXPECT_TRUE(r.focal_determined) << name;
    EXPECT_NEAR(r.focal_px, fx, 0.02 * fx) << name;
    std::printf("%s: lambda %.4f +- %.4f (calibration %.4f), focal %.1f +- %.1f px (OpenCV %.1f), %d views\n", name,
                r.lambda, *r.lambda_sigma, truth, r.focal_px, r.focal_sigma_px.value_or(-1.0), fx,
                r.pooled ? r.pooled->pairs_used : 0);
  }
}

TEST(BoardFocal, ZhangsClosedFormRecoversTheFocalLength) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 1e-4);
  const double f = 1.2;  // normalised units
  const Eigen::Matrix3d K = Eigen::Vector3d(f, f, 1.0).asDiagonal();
  std::vector<Eigen::Matrix3d> exact, noisy, square;
  for (int v = 0; v < 8; ++v) {
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.5 * u(rng), Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(0.5 * u(rng), Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(u(rng), Eigen::Vector3d::UnitZ()))
                                  .toRotationMatrix();
    Eigen::Matrix3d Rt;
    Rt << R.col(0), R.col(1), Eigen::Vector3d(0.3 * u(rng), 0.3 * u(rng), 3.0 + u(rng));
    exact.push_back(K * Rt * (0.7 + 0.5 * std::abs(u(rng))));  // any scale
    Eigen::Matrix3d H = exact.back() / exact.back().norm();
    for (int i = 0; i < 9; ++i) H(i) += noise(rng);
    noisy.push_back(H);
    Eigen::Matrix3d Sq;  // square to the camera: only a turn about the optical axis
    const Eigen::Matrix3d Rz = Eigen::AngleAxisd(u(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    Sq << Rz.col(0), Rz.col(1), Eigen::Vector3d(0.2, -0.1, 3.0);
    square.push_back(K * Sq);
  }
  const auto e = board_focal(exact);
  ASSERT_TRUE(e);
  EXPECT_NEAR(e->focal, f, 1e-9);
  ASSERT_TRUE(e->sigma);
  EXPECT_LT(*e->sigma, 1e-9);
  const auto n = board_focal(noisy);
  ASSERT_TRUE(n && n->sigma);
  EXPECT_NEAR(n->focal, f, 0.01 * f);
  EXPECT_LE(std::abs(n->focal - f), 4.0 * *n->sigma + 1e-6);
  EXPECT_FALSE(board_focal(square));  // boards square to the camera leave f free
  EXPECT_FALSE(board_focal({exact.front()}));  // one view is too few
}

TEST(BoardCorners, SizeParsing) {
  const auto b = parse_board_size("9x6");
  ASSERT_TRUE(b);
  EXPECT_EQ(b->columns, 9);
  EXPECT_EQ(b->rows, 6);
  EXPECT_EQ(board_size_name(*b), "9x6");
  for (const char* bad : {"9", "9x", "x6", "1x6", "9x6x2", "a x b", "9 x6", "-3x4", ""}) EXPECT_FALSE(parse_board_size(bad)) << bad;
}
