// The action matrix of an elimination template: multiplication by the action variable x on the
// basis monomials b (Cox, Little, O'Shea, "Using Algebraic Geometry", ch. 2 §4). Row i holds
// x·b_i as a combination of the basis, so A b(s) = x(s) b(s) at every solution s: the
// eigenvalues are the values of x, the eigenvectors the basis monomials at the solutions.
#pragma once

#include <Eigen/Core>

namespace radmatch::algebra {

// row(i): x·b_i in terms of the basis (a 1 × B row).
template <int B, class RowFn>
Eigen::Matrix<double, B, B> action_matrix(RowFn row) {
  Eigen::Matrix<double, B, B> A;
  for (int i = 0; i < B; ++i) A.row(i) = row(i);
  return A;
}

// A fixed basis: action[i] = j ≥ 0 when x·b_i = b_j, and ~j when x·b_i is the reducible monomial
// R_j, with R_j + XR(j, :)·b = 0 (elimination_template.h).
template <int B, class ReducibleRows>
Eigen::Matrix<double, B, B> fixed_basis_action_matrix(const int (&action)[B], const ReducibleRows& XR) {
  return action_matrix<B>([&](int i) -> Eigen::Matrix<double, 1, B> {
    const int j = action[i];
    if (j >= 0) return Eigen::Matrix<double, 1, B>::Unit(j);
    return -XR.row(~j);
  });
}

}  // namespace radmatch::algebra
