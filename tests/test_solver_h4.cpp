// H4 (pinhole homography from 4 points): stability on plane and rotation scenes with λ = 0,
// agreement with a normalised DLT, degenerate samples, and a printed noise measurement.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <random>

#include "solvers/h4.h"
#include "support/stability.h"

using radmatch::TwoViewModel;
using radmatch::synth::SceneType;
using namespace radmatch::testing;

namespace {

// Reference: the normalised DLT (Hartley & Zisserman Alg. 4.2) — translate each point set to
// its centroid, scale to mean distance √2, stack the two rows of p2 × (H p1) = 0 per point,
// take the smallest right singular vector, and undo the normalisation.
Eigen::Matrix3d similarity_normaliser(const std::vector<Eigen::Vector2d>& x) {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto& p : x) c += p;
  c /= double(x.size());
  double d = 0.0;
  for (const auto& p : x) d += (p - c).norm();
  const double s = std::sqrt(2.0) * double(x.size()) / d;
  Eigen::Matrix3d T;
  T << s, 0, -s * c.x(), 0, s, -s * c.y(), 0, 0, 1;
  return T;
}

Eigen::Matrix3d normalised_dlt(const std::vector<Eigen::Vector2d>& x1, const std::vector<Eigen::Vector2d>& x2) {
  const Eigen::Matrix3d T1 = similarity_normaliser(x1), T2 = similarity_normaliser(x2);
  Eigen::MatrixXd A(2 * x1.size(), 9);
  for (size_t i = 0; i < x1.size(); ++i) {
    const Eigen::Vector3d p = T1 * x1[i].homogeneous(), q = T2 * x2[i].homogeneous();
    A.row(2 * i) << 0, 0, 0, -q.z() * p.transpose(), q.y() * p.transpose();
    A.row(2 * i + 1) << q.z() * p.transpose(), 0, 0, 0, -q.x() * p.transpose();
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const Eigen::VectorXd h = svd.matrixV().col(8);
  Eigen::Matrix3d Hn;
  Hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  const Eigen::Matrix3d H = T2.inverse() * Hn * T1;
  return H / H.norm();
}

void run_stability(SceneType scene, const char* name, int n_instances, uint64_t seed0) {
  StabilityStats stats(name, /*check_lambda=*/false);
  std::vector<TwoViewModel> models;
  for (int i = 0; i < n_instances; ++i) {
    const Instance inst = make_instance(scene, Truth::H, 4, 0.0, 0.0, seed0 + i);
    radmatch::h4(inst.x1, inst.x2, &models);
    stats.add(models, inst);
  }
  std::printf("%s\n%s\n", StabilityStats::table_header().c_str(), stats.table_row().c_str());
  EXPECT_EQ(stats.nan_solutions(), 0);
  EXPECT_LE(stats.median_log10_matrix_error(), -10.0);
  EXPECT_LE(stats.failure_rate(), 0.01);
}

}  // namespace

TEST(SolverH4, StablePlane) { run_stability(SceneType::Plane, "h4-plane", 10000, 1000000); }
TEST(SolverH4, StableRotation) { run_stability(SceneType::Rotation, "h4-rot", 10000, 2000000); }

TEST(SolverH4, AgreesWithNormalisedDlt) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> errors;
  std::vector<TwoViewModel> models;
  for (int trial = 0; trial < 2000; ++trial) {
    Eigen::Matrix3d H;
    for (int k = 0; k < 9; ++k) H(k / 3, k % 3) = u(rng);
    H += 2.0 * Eigen::Matrix3d::Identity();  // keep it regular and images finite
    std::vector<Eigen::Vector2d> x1, x2;
    while (x1.size() < 4) {
      const Eigen::Vector2d a(u(rng), u(rng));
      const Eigen::Vector3d b = H * a.homogeneous();
      if (std::abs(b.z()) < 0.2) continue;
      x1.push_back(a);
      x2.push_back(b.hnormalized());
    }
    ASSERT_EQ(radmatch::h4(x1, x2, &models), 1);
    errors.push_back(matrix_relative_error(models[0].M, normalised_dlt(x1, x2)));
    EXPECT_LT(errors.back(), 1e-6) << "trial " << trial;
    EXPECT_NEAR(models[0].M.norm(), 1.0, 1e-12);
    EXPECT_EQ(models[0].lambda1, 0.0);
    EXPECT_EQ(models[0].lambda2, 0.0);
  }
  const double med = median(errors);
  std::printf("h4 vs normalised DLT, random H: median relative difference %.2e\n", med);
  EXPECT_LT(med, 1e-12);
}

TEST(SolverH4, DegenerateSamples) {
  const Instance inst = make_instance(SceneType::Plane, Truth::H, 4, 0.0, 0.0, 42);
  std::vector<TwoViewModel> models;
  ASSERT_EQ(radmatch::h4(inst.x1, inst.x2, &models), 1);

  // Three collinear points in image 1, then in image 2, then in both.
  for (int which = 0; which < 3; ++which) {
    auto a = inst.x1, b = inst.x2;
    if (which != 1) a[2] = 0.3 * a[0] + 0.7 * a[1];
    if (which != 0) b[2] = 0.3 * b[0] + 0.7 * b[1];
    EXPECT_EQ(radmatch::h4(a, b, &models), 0);
    EXPECT_TRUE(models.empty());
  }
  // The fourth point collinear with two others.
  {
    auto a = inst.x1;
    a[3] = 2.0 * a[1] - a[0];
    EXPECT_EQ(radmatch::h4(a, inst.x2, &models), 0);
  }
  // A repeated point.
  {
    auto a = inst.x1, b = inst.x2;
    a[3] = a[1];
    b[3] = b[1];
    EXPECT_EQ(radmatch::h4(a, b, &models), 0);
  }
  // All points equal, fewer than 4 points.
  {
    std::vector<Eigen::Vector2d> a(4, inst.x1[0]), b(4, inst.x2[0]);
    EXPECT_EQ(radmatch::h4(a, b, &models), 0);
    std::vector<Eigen::Vector2d> c(inst.x1.begin(), inst.x1.begin() + 3), d(inst.x2.begin(), inst.x2.begin() + 3);
    EXPECT_EQ(radmatch::h4(c, d, &models), 0);
    EXPECT_TRUE(models.empty());
  }
}

TEST(SolverH4, NoisyMeasurement) {
  // Pinhole solver: λ = 0 and is not estimated, so the measure printed is the matrix error.
  std::vector<double> errors;
  std::vector<TwoViewModel> models;
  for (int i = 0; i < 1000; ++i) {
    const Instance inst = make_instance(i % 2 ? SceneType::Plane : SceneType::Rotation, Truth::H, 4, 0.0, 0.0,
                                        3000000 + i, /*noise_px=*/0.5);
    radmatch::h4(inst.x1, inst.x2, &models);
    double best = INFINITY;
    for (const auto& m : models) best = std::min(best, matrix_relative_error(m.M, inst.M));
    errors.push_back(best);
  }
  std::printf("h4 noisy (sigma = 0.5 px, lambda = 0): median relative matrix error %.3e over 1000\n",
              median(errors));
}
