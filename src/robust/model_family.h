// What RANSAC estimates: the model kind (F or H), how distortion is modelled, and the
// registry of minimal solvers that generate hypotheses for each.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "solvers/two_view_model.h"

namespace radmatch {

enum class ModelKind { F, H };
enum class DistortionMode { None, Shared, Separate };

const char* model_kind_name(ModelKind kind);
const char* distortion_mode_name(DistortionMode mode);
std::optional<DistortionMode> parse_distortion_mode(std::string_view name);

using SolverFn = int (*)(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
                         std::vector<TwoViewModel>* models);

struct SolverInfo {
  const char* name;
  ModelKind kind;
  DistortionMode distortion;
  int sample_size;
  SolverFn solve;
};

std::span<const SolverInfo> all_solvers();
const SolverInfo* find_solver(std::string_view name);
// The solver radmatch uses for a family unless told otherwise.
const SolverInfo& default_solver(ModelKind kind, DistortionMode mode);

}  // namespace radmatch
