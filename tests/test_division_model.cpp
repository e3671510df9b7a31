// The division model (issue 2): round trips, identities, the invalid regions, Jacobians.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "camera/division_model.h"

using radmatch::distort;
using radmatch::undistort;
using Eigen::Vector2d;

namespace {

// Radii across the valid domain of distort for this λ (undistorted radius r_p), staying a
// hair inside the fold for λ > 0.
std::vector<double> undistorted_radii(double lambda) {
  const double r_max = lambda > 0.0 ? 0.999 / (2.0 * std::sqrt(lambda)) : 3.0;
  std::vector<double> r;
  for (int i = 0; i <= 50; ++i) r.push_back(r_max * i / 50.0);
  r.push_back(1e-9);
  return r;
}

}  // namespace

TEST(DivisionModel, RoundTripIsExactToTwelveDigits) {
  for (double lambda = -2.0; lambda <= 1.0 + 1e-12; lambda += 0.05) {
    for (double r : undistorted_radii(lambda)) {
      for (double angle : {0.3, 2.0, 4.1}) {
        const Vector2d p(r * std::cos(angle), r * std::sin(angle));
        const auto x = distort(p, lambda);
        ASSERT_TRUE(x.has_value()) << "lambda " << lambda << " r " << r;
        const auto back = undistort(*x, lambda);
        ASSERT_TRUE(back.has_value()) << "lambda " << lambda << " r " << r;
        EXPECT_LE((*back - p).norm(), 1e-12 * std::max(r, 1e-300)) << "lambda " << lambda << " r " << r;
      }
    }
  }
}

TEST(DivisionModel, UndistortThenDistortIsExact) {
  for (double lambda : {-2.0, -0.7, -0.2, -1e-9, 1e-9, 0.3, 1.0}) {
    const double r_max = lambda < 0.0 ? 0.999 / std::sqrt(-lambda) : lambda > 0 ? 0.999 / std::sqrt(lambda) : 2.0;
    for (int i = 1; i <= 40; ++i) {
      const double r = r_max * i / 40.0;
      const Vector2d x(0.6 * r, 0.8 * r);
      const auto p = undistort(x, lambda);
      ASSERT_TRUE(p.has_value());
      const auto back = distort(*p, lambda);
      ASSERT_TRUE(back.has_value());
      EXPECT_LE((*back - x).norm(), 1e-12 * r) << lambda << " " << r;
    }
  }
}

TEST(DivisionModel, TinyLambdaHasNoCancellation) {
  // λ·r_p ~ 1e-14: the naive (1 − √(1 − 4λr²))/(2λr) loses every digit; ours must not.
  const Vector2d p(0.7, -0.4);
  for (double lambda : {1e-14, -1e-14, 1e-300, -1e-300}) {
    const auto x = distort(p, lambda);
    ASSERT_TRUE(x.has_value());
    // x = p(1 + λ|p|² + O(λ²)) to first order.
    const Vector2d expected = p * (1.0 + lambda * p.squaredNorm());
    EXPECT_LE((*x - expected).norm(), 1e-15);
  }
}

TEST(DivisionModel, ZeroLambdaIsTheIdentityAndZeroRadiusIsFixed) {
  for (const Vector2d& v : {Vector2d(0.3, -1.2), Vector2d(5.0, 7.0), Vector2d(0, 0)}) {
    EXPECT_EQ(*distort(v, 0.0), v);
    EXPECT_EQ(*undistort(v, 0.0), v);
  }
  for (double lambda : {-2.0, -0.3, 0.5, 1.0}) {
    EXPECT_EQ(*distort(Vector2d::Zero(), lambda), Vector2d::Zero());
    EXPECT_EQ(*undistort(Vector2d::Zero(), lambda), Vector2d::Zero());
  }
}

TEST(DivisionModel, InvalidRegionsAreReported) {
  // λ < 0: undistort is singular at r = 1/√(−λ) and undefined beyond.
  const double lambda = -0.25;  // singular radius 2
  EXPECT_TRUE(undistort(Vector2d(1.99, 0.0), lambda).has_value());
  EXPECT_FALSE(undistort(Vector2d(2.0, 0.0), lambda).has_value());
  EXPECT_FALSE(undistort(Vector2d(0.0, 3.0), lambda).has_value());
  // λ > 0: distort has no real root beyond r_p = 1/(2√λ); undistort folds beyond 1/√λ.
  const double pos = 0.25;  // r_p limit 1, fold radius 2
  EXPECT_TRUE(distort(Vector2d(0.999, 0.0), pos).has_value());
  EXPECT_FALSE(distort(Vector2d(1.001, 0.0), pos).has_value());
  EXPECT_FALSE(undistort(Vector2d(2.01, 0.0), pos).has_value());
  EXPECT_FALSE(distort(Vector2d(NAN, 0.0), pos).has_value());
  EXPECT_FALSE(undistort(Vector2d(NAN, 0.0), lambda).has_value());
  // The array forms say which points were valid.
  const std::vector<Vector2d> in = {Vector2d(0.5, 0), Vector2d(2.5, 0), Vector2d(0, 1)};
  std::vector<Vector2d> out(3, Vector2d(9, 9));
  bool valid[3];
  EXPECT_EQ(radmatch::undistort(in, lambda, out, valid), 2);
  EXPECT_TRUE(valid[0]);
  EXPECT_FALSE(valid[1]);
  EXPECT_TRUE(valid[2]);
  EXPECT_EQ(out[1], Vector2d(9, 9));
  EXPECT_NEAR(out[2].y(), 1.0 / 0.75, 1e-15);
}

TEST(DivisionModel, JacobiansMatchFiniteDifferences) {
  const double h = 1e-6;
  for (double lambda : {-1.5, -0.4, 0.0, 0.3, 0.9}) {
    for (const Vector2d& v : {Vector2d(0.1, 0.2), Vector2d(-0.3, 0.25), Vector2d(0.35, -0.2)}) {
      const auto Ju = radmatch::undistort_jacobian(v, lambda);
      const auto Jd = radmatch::distort_jacobian(v, lambda);
      ASSERT_TRUE(Ju && Jd);
      for (int k = 0; k < 2; ++k) {
        const Vector2d e = Vector2d::Unit(k) * h;
        const Vector2d du = (*undistort(v + e, lambda) - *undistort(v - e, lambda)) / (2 * h);
        const Vector2d dd = (*distort(v + e, lambda) - *distort(v - e, lambda)) / (2 * h);
        EXPECT_LE((Ju->col(k) - du).norm(), 1e-8) << lambda;
        EXPECT_LE((Jd->col(k) - dd).norm(), 1e-8) << lambda;
      }
      // The two maps are inverse, so are their Jacobians.
      const Vector2d x = *distort(v, lambda);
      EXPECT_LE((*radmatch::undistort_jacobian(x, lambda) * *Jd - Eigen::Matrix2d::Identity()).norm(), 1e-12);
    }
  }
}

TEST(DivisionModel, CameraUsesTheConventions) {
  const auto cam = radmatch::DivisionCamera::for_image(640, 480, -0.2);
  EXPECT_EQ(cam.center, Vector2d(319.5, 239.5));
  EXPECT_EQ(cam.scale, 320.0);
  EXPECT_DOUBLE_EQ(cam.lambda_px(), -0.2 / (320.0 * 320.0));
  const Vector2d corner(0, 0);
  const Vector2d xn = cam.normalize(corner);
  EXPECT_NEAR(xn.x(), -319.5 / 320.0, 1e-15);
  const auto u = cam.undistort_px(corner);
  ASSERT_TRUE(u.has_value());
  EXPECT_LE((*u - cam.denormalize(xn / (1.0 - 0.2 * xn.squaredNorm()))).norm(), 1e-12);
  EXPECT_LE((*cam.distort_px(*u) - corner).norm(), 1e-9);
  const auto given = radmatch::DivisionCamera::for_image(640, 480, 0.0, Vector2d(300, 200));
  EXPECT_EQ(given.center, Vector2d(300, 200));
}
