// The normalised 8-point algorithm (Hartley 1997; Hartley & Zisserman Alg. 11.1).
//
// Points of each image are translated to their centroid and scaled to mean distance √2
// (x̂ = T x). Each correspondence gives a row (p̂2 ⊗ p̂1)ᵀ of A, and f̂ minimises |A f̂| with
// |f̂| = 1. Exactly 8 points: f̂ spans the null space of A (Gauss–Jordan with complete
// pivoting, solvers/null_space.h). More points: the rows are folded one by one by Givens rotations into a
// 9×9 triangular R with RᵀR = AᵀA (no heap, no squaring of the condition number), and f̂ is
// the right singular vector of R for its smallest singular value. F̂ is made rank 2 by zeroing
// its smallest singular value (SVD truncation), and F = T2ᵀ F̂ T1.
#include "solvers/f8.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "solvers/algebra/givens.h"
#include "solvers/algebra/null_space.h"

namespace radmatch {
namespace {

// Rank tolerance relative to the largest singular value (or first pivot) of the
// normalised constraint matrix.
constexpr double kRankTol = 1e-10;

// Similarity T with T x = s (x − c), mean |T x| = √2. Returns false for coincident points.
bool hartley_normaliser(std::span<const Eigen::Vector2d> x, size_t n, Eigen::Vector2d* c, double* s) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < n; ++i) sum += x[i];
  *c = sum / double(n);
  double d = 0.0;
  for (size_t i = 0; i < n; ++i) d += (x[i] - *c).norm();
  if (!(d > 0.0) || !std::isfinite(d)) return false;
  *s = std::sqrt(2.0) * double(n) / d;
  return std::isfinite(*s);
}

Eigen::Matrix<double, 9, 1> constraint_row(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  Eigen::Matrix<double, 9, 1> row;
  row << b.x() * a.x(), b.x() * a.y(), b.x(), b.y() * a.x(), b.y() * a.y(), b.y(), a.x(), a.y(), 1.0;
  return row;
}

}  // namespace

int f8(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
       std::vector<TwoViewModel>* models) {
  models->clear();
  const size_t n = std::min(x1.size(), x2.size());
  if (n < 8) return 0;

  Eigen::Vector2d c1, c2;
  double s1, s2;
  if (!hartley_normaliser(x1, n, &c1, &s1) || !hartley_normaliser(x2, n, &c2, &s2)) return 0;

  Eigen::Matrix<double, 9, 1> f;
  if (n == 8) {
    Eigen::Matrix<double, 8, 9> A;
    for (int i = 0; i < 8; ++i) A.row(i) = constraint_row(s1 * (x1[i] - c1), s2 * (x2[i] - c2)).transpose();
    if (!linalg::null_space<8, 9>(A, &f, kRankTol)) return 0;
    f.normalize();
  } else {
    Eigen::Matrix<double, 9, 9> R = Eigen::Matrix<double, 9, 9>::Zero();
    for (size_t i = 0; i < n; ++i) linalg::givens_fold<9, 9>(R, constraint_row(s1 * (x1[i] - c1), s2 * (x2[i] - c2)).transpose());
    const Eigen::JacobiSVD<Eigen::Matrix<double, 9, 9>> svd(R, Eigen::ComputeFullV);
    const auto& sv = svd.singularValues();
    if (!(sv(7) > kRankTol * sv(0))) return 0;
    f = svd.matrixV().col(8);
  }

  // Rank 2, the closest matrix in Frobenius norm (the SVD truncation): F̂ − σ3 u3 v3ᵀ = F̂ (I − v3 v3ᵀ),
  // with v3 the right singular vector of the smallest singular value, i.e. the eigenvector of
  // F̂ᵀF̂ of the smallest eigenvalue (a 3×3 symmetric eigensolve is cheaper than a 3×3 SVD).
  const Eigen::Matrix3d Fn = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(f.data());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(Fn.transpose() * Fn);
  if (eig.info() != Eigen::Success) return 0;
  const Eigen::Vector3d v3 = eig.eigenvectors().col(0);  // eigenvalues ascending
  const Eigen::Matrix3d F2 = Fn - (Fn * v3) * v3.transpose();

  // F = T2ᵀ F̂ T1 with T = [s I, −s c; 0 1].
  Eigen::Matrix3d T1, T2;
  T1 << s1, 0, -s1 * c1.x(), 0, s1, -s1 * c1.y(), 0, 0, 1;
  T2 << s2, 0, -s2 * c2.x(), 0, s2, -s2 * c2.y(), 0, 0, 1;
  Eigen::Matrix3d F = T2.transpose() * F2 * T1;
  const double norm = F.norm();
  if (!(norm > 0.0) || !std::isfinite(norm)) return 0;
  F /= norm;
  if (!F.allFinite()) return 0;
  models->push_back({F, 0.0, 0.0});
  return 1;
}

}  // namespace radmatch
