// The registry of the hypothesis generators: every solver RANSAC can use, with its model kind,
// its distortion family and its minimal sample.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "geometry/model_kind.h"
#include "geometry/two_view_model.h"

namespace radmatch {

using SolverFn = int (*)(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
                         std::vector<TwoViewModel>* models);

struct SolverInfo {
  const char* name;
  ModelKind kind;
  DistortionMode distortion;
  int sample_size;
  SolverFn solve;
  // A pinhole solver run at a grid of λ's (solvers/sampled_lambda.h): its λ's are the grid's,
  // never the exact ones, so RANSAC's local optimisation must free λ; not for kernel voting.
  bool sampled_lambda = false;
};

std::span<const SolverInfo> all_solvers();
const SolverInfo* find_solver(std::string_view name);
// The solver radmatch uses for a family unless told otherwise.
const SolverInfo& default_solver(ModelKind kind, DistortionMode mode);
// The family's minimal solver: the one whose λ's are exact (for kernel voting).
const SolverInfo& minimal_solver(ModelKind kind, DistortionMode mode);

}  // namespace radmatch
