// The inlier errors (geometry/pixel_error.h): zero on exact data, the textbook Sampson distance
// without distortion, σ-sized under σ noise through strong distortion, undefined off-domain.
#include <gtest/gtest.h>

#include <ceres/jet.h>

#include <Eigen/LU>
#include <cmath>
#include <random>

#include "data-synth/synth.h"
#include "geometry/pixel_error.h"

using radmatch::f_distance2;
using radmatch::h_distance2;
using radmatch::synth::SceneType;

namespace {
radmatch::synth::Scene scene(SceneType type, double l1, double l2, double noise, int n, uint64_t seed,
                             double outliers = 0.0) {
  radmatch::synth::SceneParams p;
  p.scene = type;
  p.lambda1 = l1;
  p.lambda2 = l2;
  p.noise_px = noise;
  p.outlier_fraction = outliers;
  p.n = n;
  p.seed = seed;
  return radmatch::synth::generate(p);
}
}  // namespace

TEST(PixelError, ZeroOnExactCorrespondences) {
  for (SceneType type : {SceneType::General, SceneType::Plane, SceneType::Rotation}) {
    const auto s = scene(type, -0.2, -0.4, 0.0, 200, 4);
    const auto& c1 = s.truth.cam1;
    const auto& c2 = s.truth.cam2;
    for (const auto& m : s.matches) {
      const Eigen::Vector2d a = c1.normalize(m.x1), b = c2.normalize(m.x2);
      if (s.truth.F) {
        EXPECT_LT(std::sqrt(f_distance2(*s.truth.F, -0.2, -0.4, a, b, c1.scale, c2.scale)), 1e-8);
      }
      if (s.truth.H) {
        const Eigen::Matrix3d Hinv = s.truth.H->inverse();
        EXPECT_LT(std::sqrt(h_distance2(*s.truth.H, Hinv, -0.2, -0.4, a, b, c1.scale, c2.scale)), 1e-8);
      }
    }
  }
}

TEST(PixelError, IsTheSampsonDistanceWithoutDistortion) {
  const auto s = scene(SceneType::General, 0.0, 0.0, 2.0, 100, 5);
  const Eigen::Matrix3d& F = *s.truth.F;
  const double sc = s.truth.cam1.scale;
  for (const auto& m : s.matches) {
    const Eigen::Vector2d a = s.truth.cam1.normalize(m.x1), b = s.truth.cam2.normalize(m.x2);
    const Eigen::Vector3d p1(a.x(), a.y(), 1), p2(b.x(), b.y(), 1);
    const Eigen::Vector3d l2 = F * p1, l1 = F.transpose() * p2;
    const double e = p2.dot(l2);
    const double sampson2 = e * e / (l1.head<2>().squaredNorm() + l2.head<2>().squaredNorm());
    EXPECT_NEAR(f_distance2(F, 0.0, 0.0, a, b, sc, sc), sampson2 * sc * sc, 1e-9 * (1 + sampson2 * sc * sc));
  }
}

TEST(PixelError, MeasuresNoiseInDistortedPixels) {
  // Under σ = 0.5 px of noise on every coordinate, the first-order distance to the epipolar
  // constraint is N(0, σ²): its RMS is σ, also through strong, unequal distortion.
  const auto s = scene(SceneType::General, -0.2, -0.6, 0.5, 3000, 6);
  double sum = 0.0;
  for (const auto& m : s.matches)
    sum += f_distance2(*s.truth.F, -0.2, -0.6, s.truth.cam1.normalize(m.x1), s.truth.cam2.normalize(m.x2),
                       s.truth.cam1.scale, s.truth.cam2.scale);
  EXPECT_NEAR(std::sqrt(sum / s.matches.size()), 0.5, 0.04);
}

TEST(PixelError, HomographyTransferIsInPixels) {
  // With H = I and the same λ both ways, each transfer error is the pixel offset itself.
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const double s = 400.0;
  const Eigen::Vector2d a(0.3, -0.2), b = a + Eigen::Vector2d(3.0, -4.0) / s;
  EXPECT_NEAR(std::sqrt(h_distance2(I, I, -0.3, -0.3, a, b, s, s)), 5.0, 1e-9);
}

// The H distance is the first-order geometric error (doubled): under σ = 1 px of noise per
// coordinate in each image its mean is 4σ² whatever the zoom, where the symmetric transfer
// distance grows with it (≈ ½(1 + z²)(1 + 1/z²) · 2σ², 38σ² at z = 6).
TEST(PixelError, HomographyDistanceDoesNotGrowWithTheZoom) {
  const double s = 500.0;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  std::normal_distribution<double> noise(0.0, 1.0 / s);  // 1 px
  for (const double z : {1.0, 2.0, 6.0}) {
    const Eigen::Matrix3d H = Eigen::Vector3d(z, z, 1.0).asDiagonal();
    const Eigen::Matrix3d Hinv = H.inverse();
    double geometric = 0.0, transfer = 0.0;
    const int n = 4000;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d p(u(rng), u(rng));
      const Eigen::Vector2d a = p + Eigen::Vector2d(noise(rng), noise(rng));
      const Eigen::Vector2d b = z * p + Eigen::Vector2d(noise(rng), noise(rng));
      geometric += h_distance2(H, Hinv, 0.0, 0.0, a, b, s, s);
      transfer += radmatch::h_transfer_distance2(H, Hinv, 0.0, 0.0, a, b, s, s);
    }
    EXPECT_NEAR(geometric / n, 4.0, 0.25) << z;
    EXPECT_NEAR(transfer / n, 0.5 * (1 + z * z) * (1 + 1 / (z * z)) * 2.0, 0.1 * transfer / n) << z;
  }
}

// Through strong distortion and perspective, h_distance2 is twice the smallest total move of
// the two points (in pixels) that makes them consistent with H, to first order: compared with
// that move found by Gauss–Newton on the exact transfer (finite differences).
TEST(PixelError, HomographyDistanceIsTheReprojectionError) {
  const auto sc = scene(SceneType::Plane, -0.2, -0.4, 0.0, 50, 11);
  const auto& c1 = sc.truth.cam1;
  const auto& c2 = sc.truth.cam2;
  const Eigen::Matrix3d H = *sc.truth.H, Hinv = H.inverse();
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.7);
  auto T = [&](const Eigen::Vector2d& x1px, Eigen::Vector2d* x2px) {  // pixels to pixels
    Eigen::Vector2d y;
    if (!radmatch::pixel_error_detail::transfer<double>(H, c1.normalize(x1px), -0.2, -0.4, &y)) return false;
    *x2px = c2.denormalize(y);
    return true;
  };
  int compared = 0;
  for (const auto& m : sc.matches) {
    const Eigen::Vector2d x1 = m.x1 + Eigen::Vector2d(noise(rng), noise(rng));
    const Eigen::Vector2d x2 = m.x2 + Eigen::Vector2d(noise(rng), noise(rng));
    // min over x̂1 of |x1 − x̂1|² + |x2 − T(x̂1)|², from x̂1 = x1.
    Eigen::Vector2d xh = x1;
    double best = HUGE_VAL;
    for (int it = 0; it < 20; ++it) {
      Eigen::Vector2d t, tx, ty;
      if (!T(xh, &t) || !T(xh + Eigen::Vector2d(1e-4, 0), &tx) || !T(xh + Eigen::Vector2d(0, 1e-4), &ty)) break;
      const Eigen::Vector2d gx = (tx - t) / 1e-4, gy = (ty - t) / 1e-4;  // ∂T/∂x̂1's columns
      Eigen::Matrix<double, 4, 2> J;
      J << -1, 0, 0, -1, gx.x(), gy.x(), gx.y(), gy.y();
      Eigen::Matrix<double, 4, 1> r;
      r << x1 - xh, t - x2;
      best = r.squaredNorm();
      xh -= (J.transpose() * J).ldlt().solve(J.transpose() * r);
    }
    if (!std::isfinite(best)) continue;
    const double d2 = h_distance2(H, Hinv, -0.2, -0.4, c1.normalize(x1), c2.normalize(x2), c1.scale, c2.scale);
    EXPECT_NEAR(d2, 2.0 * best, 0.02 * 2.0 * best + 1e-9);
    ++compared;
  }
  EXPECT_GT(compared, 40);
}

// Where H magnifies without bound (next to the line it sends to infinity) the linearisation
// would accept any point: there the symmetric transfer distance judges.
TEST(PixelError, HomographyDistanceNearTheHorizonIsTheTransferDistance) {
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  H(2, 0) = -10.0;  // w = 1 − 10x, 0 at x = 0.1
  const Eigen::Matrix3d Hinv = H.inverse();
  const Eigen::Vector2d a(0.0999, 0.0), b(0.3, 0.2);
  const double d2 = h_distance2(H, Hinv, 0.0, 0.0, a, b, 500, 500);
  EXPECT_EQ(d2, radmatch::h_transfer_distance2(H, Hinv, 0.0, 0.0, a, b, 500, 500));
  EXPECT_GT(d2, 1e6);
  // Away from it, the geometric error.
  const Eigen::Vector2d a2(0.01, 0.0), b2(0.0111, 0.0);
  EXPECT_NE(h_distance2(H, Hinv, 0.0, 0.0, a2, b2, 500, 500),
            radmatch::h_transfer_distance2(H, Hinv, 0.0, 0.0, a2, b2, 500, 500));
}

TEST(PixelError, UndefinedOutsideTheDomain) {
  const Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  // λ = −1: the singular radius is 1; a point at radius 1.2 cannot be undistorted.
  EXPECT_TRUE(std::isinf(f_distance2(F, -1.0, -1.0, Eigen::Vector2d(1.2, 0), Eigen::Vector2d(0.1, 0), 500, 500)));
  EXPECT_TRUE(std::isinf(h_distance2(F, F, -1.0, -1.0, Eigen::Vector2d(0.1, 0), Eigen::Vector2d(0, 1.3), 500, 500)));
  // A homography sending the point to infinity.
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  H(2, 0) = -10.0;  // w = 1 − 10x = 0 at x = 0.1
  EXPECT_TRUE(std::isinf(h_distance2(H, H.inverse(), 0.0, 0.0, Eigen::Vector2d(0.1, 0), Eigen::Vector2d(0, 0), 500, 500)));
}

TEST(PixelError, ClosedFormDistanceAgreesWithTheResiduals) {
  const auto s = scene(SceneType::General, -0.35, -0.1, 3.0, 500, 8);
  for (double l1 : {-0.35, -0.1, 0.2}) {
    for (const auto& m : s.matches) {
      const Eigen::Vector2d a = s.truth.cam1.normalize(m.x1), b = s.truth.cam2.normalize(m.x2);
      double r[4];
      ASSERT_TRUE(radmatch::f_residuals(*s.truth.F, l1, -0.1, a, b, 500.0, 500.0, r));
      const double d2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3];
      EXPECT_NEAR(f_distance2(*s.truth.F, l1, -0.1, a, b, 500.0, 500.0), d2, 1e-9 * (1.0 + d2));
    }
  }
}

// The closed-form Jacobian of the F residuals against automatic differentiation of the very
// residuals (Ceres's dual numbers), on random points, F's and λ's of both signs.
TEST(PixelError, ClosedFormFJacobianAgreesWithAutomaticDifferentiation) {
  using Jet = ceres::Jet<double, 11>;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int compared = 0;
  for (int trial = 0; trial < 500; ++trial) {
    Eigen::Matrix3d F;
    for (int i = 0; i < 9; ++i) F(i / 3, i % 3) = u(rng);
    const double l1 = 0.4 * u(rng), l2 = 0.4 * u(rng);
    const Eigen::Vector2d x1(u(rng), 0.75 * u(rng)), x2(u(rng), 0.75 * u(rng));
    const double s1 = 500.0, s2 = 640.0;
    double r[4], JF[36], Jl1[4], Jl2[4];
    const bool ok = radmatch::f_residuals_jacobian(F, l1, l2, x1, x2, s1, s2, r, JF, Jl1, Jl2);
    Eigen::Matrix<Jet, 3, 3> Fj;
    for (int i = 0; i < 9; ++i) Fj(i / 3, i % 3) = Jet(F(i / 3, i % 3), i);
    Jet rj[4];
    const bool ok_j = radmatch::f_residuals(Fj, Jet(l1, 9), Jet(l2, 10), x1, x2, s1, s2, rj);
    ASSERT_EQ(ok, ok_j) << trial;
    if (!ok) continue;
    ++compared;
    for (int k = 0; k < 4; ++k) {
      const double scale = 1.0 + rj[k].v.cwiseAbs().maxCoeff();
      EXPECT_NEAR(r[k], rj[k].a, 1e-12 * (1.0 + std::abs(rj[k].a))) << trial;
      for (int p = 0; p < 9; ++p) EXPECT_NEAR(JF[9 * k + p], rj[k].v[p], 1e-9 * scale) << trial << " F" << p;
      EXPECT_NEAR(Jl1[k], rj[k].v[9], 1e-9 * scale) << trial << " lambda1";
      EXPECT_NEAR(Jl2[k], rj[k].v[10], 1e-9 * scale) << trial << " lambda2";
    }
  }
  EXPECT_GT(compared, 400);
}

// The same for the H residuals (H⁻¹ as the adjugate, as the refinement uses).
TEST(PixelError, ClosedFormHJacobianAgreesWithAutomaticDifferentiation) {
  using Jet = ceres::Jet<double, 11>;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int compared = 0;
  for (int trial = 0; trial < 500; ++trial) {
    Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
    for (int i = 0; i < 9; ++i) H(i / 3, i % 3) += 0.3 * u(rng);
    const double l1 = 0.3 * u(rng), l2 = 0.3 * u(rng);
    const Eigen::Vector2d x1(0.9 * u(rng), 0.7 * u(rng)), x2(0.9 * u(rng), 0.7 * u(rng));
    const double s1 = 500.0, s2 = 640.0;
    double r[4], JH[36], Jl1[4], Jl2[4];
    const bool ok = radmatch::h_residuals_jacobian(H, l1, l2, x1, x2, s1, s2, r, JH, Jl1, Jl2);
    Eigen::Matrix<Jet, 3, 3> Hj;
    for (int i = 0; i < 9; ++i) Hj(i / 3, i % 3) = Jet(H(i / 3, i % 3), i);
    Eigen::Matrix<Jet, 3, 3> Aj;  // the adjugate, as the refinement's cost takes H⁻¹
    Aj.col(0) = Eigen::Matrix<Jet, 3, 1>(Hj.row(1).transpose()).cross(Eigen::Matrix<Jet, 3, 1>(Hj.row(2).transpose()));
    Aj.col(1) = Eigen::Matrix<Jet, 3, 1>(Hj.row(2).transpose()).cross(Eigen::Matrix<Jet, 3, 1>(Hj.row(0).transpose()));
    Aj.col(2) = Eigen::Matrix<Jet, 3, 1>(Hj.row(0).transpose()).cross(Eigen::Matrix<Jet, 3, 1>(Hj.row(1).transpose()));
    Jet rj[4];
    const bool ok_j = radmatch::h_residuals(Hj, Aj, Jet(l1, 9), Jet(l2, 10), x1, x2, s1, s2, rj);
    ASSERT_EQ(ok, ok_j) << trial;
    if (!ok) continue;
    ++compared;
    for (int k = 0; k < 4; ++k) {
      const double scale = 1.0 + rj[k].v.cwiseAbs().maxCoeff();
      EXPECT_NEAR(r[k], rj[k].a, 1e-9 * (1.0 + std::abs(rj[k].a))) << trial;
      for (int p = 0; p < 9; ++p) EXPECT_NEAR(JH[9 * k + p], rj[k].v[p], 1e-9 * scale) << trial << " H" << p;
      EXPECT_NEAR(Jl1[k], rj[k].v[9], 1e-9 * scale) << trial << " lambda1";
      EXPECT_NEAR(Jl2[k], rj[k].v[10], 1e-9 * scale) << trial << " lambda2";
    }
  }
  EXPECT_GT(compared, 400);
}

// adj(M) (geometry/matrix3.h), H⁻¹ up to scale in the H residuals: M adj(M) = adj(M) M = det(M) I,
// also where M is singular (rank 2: adj(M) is rank 1, not zero).
TEST(Matrix3, AdjugateTimesTheMatrixIsItsDeterminant) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::Matrix3d M;
    for (int i = 0; i < 9; ++i) M(i / 3, i % 3) = u(rng);
    if (trial % 2) M.row(2) = 0.4 * M.row(0) - 1.3 * M.row(1);  // rank 2
    const Eigen::Matrix3d A = radmatch::adjugate(M);
    const double d = M.determinant();
    EXPECT_LT((M * A - d * Eigen::Matrix3d::Identity()).norm(), 1e-12) << trial;
    EXPECT_LT((A * M - d * Eigen::Matrix3d::Identity()).norm(), 1e-12) << trial;
    if (trial % 2) EXPECT_GT(A.norm(), 1e-6) << trial;
    else EXPECT_LT((A / d - M.inverse()).norm(), 1e-9 * (1.0 + M.inverse().norm())) << trial;
  }
}

// The bounded H distance that RANSAC scores with: the exact h_distance2 below the bound, at or
// above it wherever h_distance2 is (so a truncated score and an inlier test cannot tell them
// apart), on a plane scene with outliers, wrong models (H perturbed) and bounds around the
// errors that occur.
TEST(PixelError, BoundedHDistanceIsExactBelowTheBound) {
  const auto s = scene(SceneType::Plane, -0.2, -0.4, 1.0, 300, 9, 0.5);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  int below = 0, above = 0;
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::Matrix3d H = *s.truth.H;
    for (int k = 0; k < 9; ++k) H(k / 3, k % 3) += 0.0003 * trial * g(rng) * H.norm();
    const Eigen::Matrix3d Hinv = H.inverse();
    const double l1 = -0.2 + 0.002 * trial, l2 = -0.4 + 0.001 * trial;
    for (const auto& m : s.matches) {
      const Eigen::Vector2d a = s.truth.cam1.normalize(m.x1), b = s.truth.cam2.normalize(m.x2);
      const double full = h_distance2(H, Hinv, l1, l2, a, b, s.truth.cam1.scale, s.truth.cam2.scale);
      for (double bound : {0.25, 1.0, 4.0, 25.0}) {
        const double capped =
            radmatch::h_distance2_below(H, Hinv, l1, l2, a, b, s.truth.cam1.scale, s.truth.cam2.scale, bound);
        if (full < bound) {
          EXPECT_EQ(capped, full);
          ++below;
        } else {
          EXPECT_GE(capped, bound);
          EXPECT_LE(capped, full);
          ++above;
        }
      }
    }
  }
  EXPECT_GT(below, 1000);
  EXPECT_GT(above, 1000);
}
