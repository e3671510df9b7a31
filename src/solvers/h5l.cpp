// H5λ (Fitzgibbon 2001, §5 and Appendix A), derived afresh because the printed D2 is garbled.
//
// Equations. With p1 = x̄ + λz, x̄ = (x, y, 1), z = (0, 0, r²), r² = |x|², and p2 = (x', y', w'),
// w' = 1 + λr'², the first two rows of p2 × (H p1) = 0 are (h_k = row k of H)
//   (a)  y'(h3·p1) − w'(h2·p1) = 0,        (b)  w'(h1·p1) − x'(h3·p1) = 0.
// Expanding in λ gives (D1 + λD2 + λ²D3) h = 0 with, for the unknowns h11 … h33,
//   (a) D1: h2 ← −x̄,           h3 ← y'x̄;   D2: h2 ← −(r'²x, r'²y, r'² + r²), h33 ← y'r²;  D3: h23 ← −r²r'²
//   (b) D1: h1 ← x̄,            h3 ← −x'x̄;  D2: h1 ← (r'²x, r'²y, r'² + r²),  h33 ← −x'r²;  D3: h13 ← r²r'²
// (Fitzgibbon's D3 is right with r for r²; his D2 row has a spurious entry.) Five points give
// 10 equations in the 9 entries of h: 8 + 1 degrees of freedom, one equation too many.
//
// Least squares. As Fitzgibbon does for F (§6 and Appendix A), we premultiply by D1ᵀ. Writing
// D1 = Q1 R (thin QR, R 9×9 upper triangular), D1ᵀ X = 0 ⟺ Q1ᵀ X = 0 because Rᵀ is regular, so
// the 9×9 QEP  (R + λ Q1ᵀD2 + λ² Q1ᵀD3) h = 0  has exactly the solutions of Fitzgibbon's
// D1ᵀ-premultiplied problem without squaring the condition number. (When the true λ is 0, D1
// loses rank; the noise-free solution still satisfies every projected equation.)
//
// Reduction (as in Appendix A). h31 and h32 appear only in D1 (D2, D3 have zero columns there):
// ordering them first, rows 0–1 of the projected system involve them and rows 2–8 do not. Rows
// 2–8 form a 7×7 QEP in h' = (h11, h12, h13, h21, h22, h23, h33) whose λ² term has only the two
// columns h13, h23. With u = λ(h13, h23) it linearises to a 9×9 pencil A v = λ B v, v = (h', u):
//   A = [−P1 0; 0 I2],  B = [P2 c13 c23; e_h13ᵀ 0 0; e_h23ᵀ 0 0],
// instead of the blind 18×18 one (its 7 + 2 infinite eigenvalues removed). B is regular unless
// λ = ∞ is an eigenvalue, so we take the eigenvalues of B⁻¹A (Hessenberg + hqr, eigenvalues.h;
// λ = 0 is then harmless); if B is nearly singular we fall back to the QZ algorithm on the
// pencil. Complex, infinite and |λ| > 10
// eigenvalues are discarded; for each remaining λ, h' is the null vector of the 7×7 P(λ) and
// (h31, h32) follow from rows 0–1 by back substitution. All real solutions are returned (the
// least-squares projection keeps the spurious ones too; there is no sound way to drop them
// without a threshold on noisy data).
#include "solvers/h5l.h"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <cmath>

#include "solvers/algebra/eigenvalues.h"
#include "solvers/algebra/null_space.h"

namespace radmatch {
namespace {

using Mat10x9 = Eigen::Matrix<double, 10, 9>;
using Mat9 = Eigen::Matrix<double, 9, 9>;
using Mat7 = Eigen::Matrix<double, 7, 7>;

// Unknown order: h31 h32 | h11 h12 h13 h21 h22 h23 h33; in h' = columns 2–8, h13 is 2 and h23 is 5.
enum : int { kH31 = 0, kH32, kH11, kH12, kH13, kH21, kH22, kH23, kH33 };
constexpr int kP13 = kH13 - 2, kP23 = kH23 - 2;

constexpr double kMaxLambda = 10.0;
constexpr double kRankTol = 1e-10;    // relative, on R's diagonal and elimination pivots
constexpr double kImagTol = 1e-8;     // |Im λ| ≤ kImagTol (1 + |Re λ|) counts as real
constexpr double kMinPivot = 1e-13;   // relative LU pivot of B below which B⁻¹A is not trusted: QZ
constexpr double kSamePoint = 1e-20;  // squared distance of repeated correspondences

void build_design(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2, Mat10x9* D1,
                  Mat10x9* D2, Mat10x9* D3) {
  D1->setZero();
  D2->setZero();
  D3->setZero();
  for (int i = 0; i < 5; ++i) {
    const double x = x1[i].x(), y = x1[i].y(), xp = x2[i].x(), yp = x2[i].y();
    const double r2 = x * x + y * y, rp2 = xp * xp + yp * yp;
    const int a = 2 * i, b = 2 * i + 1;
    // (a) y'(h3·p1) − w'(h2·p1) = 0
    (*D1)(a, kH21) = -x, (*D1)(a, kH22) = -y, (*D1)(a, kH23) = -1.0;
    (*D1)(a, kH31) = yp * x, (*D1)(a, kH32) = yp * y, (*D1)(a, kH33) = yp;
    (*D2)(a, kH21) = -rp2 * x, (*D2)(a, kH22) = -rp2 * y, (*D2)(a, kH23) = -(rp2 + r2);
    (*D2)(a, kH33) = yp * r2;
    (*D3)(a, kH23) = -r2 * rp2;
    // (b) w'(h1·p1) − x'(h3·p1) = 0
    (*D1)(b, kH11) = x, (*D1)(b, kH12) = y, (*D1)(b, kH13) = 1.0;
    (*D1)(b, kH31) = -xp * x, (*D1)(b, kH32) = -xp * y, (*D1)(b, kH33) = -xp;
    (*D2)(b, kH11) = rp2 * x, (*D2)(b, kH12) = rp2 * y, (*D2)(b, kH13) = rp2 + r2;
    (*D2)(b, kH33) = -xp * r2;
    (*D3)(b, kH13) = r2 * rp2;
  }
}

}  // namespace

int h5l(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
        std::vector<TwoViewModel>* models) {
  models->clear();
  if (x1.size() < 5 || x2.size() < 5) return 0;
  for (int i = 0; i < 5; ++i) {
    if (!x1[i].allFinite() || !x2[i].allFinite()) return 0;
    for (int j = 0; j < i; ++j)
      if ((x1[i] - x1[j]).squaredNorm() + (x2[i] - x2[j]).squaredNorm() < kSamePoint) return 0;
  }

  Mat10x9 D1, D2, D3;
  build_design(x1, x2, &D1, &D2, &D3);

  // Project onto range(D1): G_k = Q1ᵀ D_k, all in one Householder QR of [D1 | D2' | D3'] where
  // D2' = the 7 non-zero columns of D2 (h', columns 2–8) and D3' = its 2 non-zero columns. Rows
  // 0–8 of the result's upper triangle are R and the projected D2', D3' (the 10th reflection
  // touches row 9 only, the dropped direction).
  Eigen::Matrix<double, 10, 18> W;
  W << D1, D2.rightCols<7>(), D3.col(kH13), D3.col(kH23);
  const Eigen::HouseholderQR<Eigen::Matrix<double, 10, 18>> qr(W);
  const Eigen::Matrix<double, 10, 18>& G = qr.matrixQR();
  double rmax = 0.0;
  for (int i = 0; i < 9; ++i) rmax = std::max(rmax, std::abs(G(i, i)));
  int small = 0;
  for (int i = 0; i < 9; ++i) small += std::abs(G(i, i)) <= kRankTol * rmax;
  if (small > 1 || !(rmax > 0.0)) return 0;  // rank(D1) < 8: several pinhole H fit, degenerate

  // The reduced 7×7 QEP  (P1 + λ P2 + λ² [c13 c23] S) h' = 0  and its 9×9 linearisation.
  const Mat7 P1 = G.block<7, 7>(2, 2).triangularView<Eigen::Upper>(), P2 = G.block<7, 7>(2, 9);
  const Eigen::Matrix<double, 7, 1> c13 = G.block<7, 1>(2, 16), c23 = G.block<7, 1>(2, 17);
  Mat9 A = Mat9::Zero(), B = Mat9::Zero();
  A.topLeftCorner<7, 7>() = -P1;
  A(7, 7) = A(8, 8) = 1.0;
  B.topLeftCorner<7, 7>() = P2;
  B.block<7, 1>(0, 7) = c13;
  B.block<7, 1>(0, 8) = c23;
  B(7, kP13) = B(8, kP23) = 1.0;

  double lambdas[9];
  int n_lambda = 0;
  auto keep = [&](double re, double im) {
    if (!std::isfinite(re) || std::abs(im) > kImagTol * (1.0 + std::abs(re)) || std::abs(re) > kMaxLambda) return;
    lambdas[n_lambda++] = re;
  };
  // Cheap conditioning proxy for B: the spread of |U_ii| in its LU factors.
  const Eigen::PartialPivLU<Mat9> lu(B);
  const auto udiag = lu.matrixLU().diagonal().cwiseAbs();
  if (udiag.minCoeff() > kMinPivot * udiag.maxCoeff()) {
    const Mat9 M = lu.solve(A);
    double wr[9], wi[9];
    if (!linalg::eigenvalues<9>(M, wr, wi)) return 0;
    for (int i = 0; i < 9; ++i) keep(wr[i], wi[i]);
  } else {
    Eigen::GeneralizedEigenSolver<Mat9> ges(A, B, /*computeEigenvectors=*/false);
    if (ges.info() != Eigen::Success) return 0;
    for (int i = 0; i < 9; ++i) {
      const double beta = ges.betas()(i);
      if (std::abs(beta) <= 1e-14 * std::abs(ges.alphas()(i))) continue;  // infinite
      keep(ges.alphas()(i).real() / beta, ges.alphas()(i).imag() / beta);
    }
  }

  for (int k = 0; k < n_lambda; ++k) {
    const double l = lambdas[k], l2 = l * l;
    Mat7 P = P1 + l * P2;
    P.col(kP13) += l2 * c13;
    P.col(kP23) += l2 * c23;
    Eigen::Matrix<double, 7, 1> hp;
    if (!linalg::null_vector_singular<7>(P, &hp, 1e-14)) continue;
    // Rows 0–1: R(0:2, 0:2) (h31, h32) = −(rows 0–1 of the projected QEP, columns 2–8) h'.
    Eigen::Matrix<double, 2, 7> T = G.block<2, 7>(0, 2) + l * G.block<2, 7>(0, 9);
    T.col(kP13) += l2 * G.block<2, 1>(0, 16);
    T.col(kP23) += l2 * G.block<2, 1>(0, 17);
    const Eigen::Vector2d rhs = -T * hp;
    const double h32 = rhs(1) / G(1, 1);
    const double h31 = (rhs(0) - G(0, 1) * h32) / G(0, 0);
    Eigen::Matrix3d H;
    H << hp(kH11 - 2), hp(kH12 - 2), hp(kH13 - 2), hp(kH21 - 2), hp(kH22 - 2), hp(kH23 - 2), h31, h32, hp(kH33 - 2);
    const double norm = H.norm();
    if (!(norm > 0.0) || !std::isfinite(norm)) continue;
    H /= norm;
    if (!H.allFinite()) continue;
    models->push_back({H, l, l});
  }
  return static_cast<int>(models->size());
}

}  // namespace radmatch
