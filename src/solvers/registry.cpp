#include "solvers/registry.h"

#include <array>
#include <stdexcept>

#include "solvers/f7.h"
#include "solvers/f8.h"
#include "solvers/f9l.h"
#include "solvers/f9l1l2.h"
#include "solvers/f10l1l2.h"
#include "solvers/h4.h"
#include "solvers/h5l.h"
#include "solvers/h5l1l2.h"
#include "solvers/h6l1l2.h"
#include "solvers/sampled_lambda.h"

namespace radmatch {

namespace {
// Every hypothesis generator RANSAC can use, with its family and minimal sample. The first of a
// family is its default, chosen by bench_estimate_synthetic and bench_estimate_real (README,
// "Hypothesis generators"): the sampled-λ generators where they are as accurate and faster.
constexpr std::array kSolvers = {
    SolverInfo{"f7l_sampled", ModelKind::F, DistortionMode::Shared, 7, &f7_sampled_shared, true},
    SolverInfo{"f7l1l2_sampled", ModelKind::F, DistortionMode::Separate, 7, &f7_sampled_separate, true},
    SolverInfo{"h4l_sampled", ModelKind::H, DistortionMode::Shared, 4, &h4_sampled_shared, true},
    SolverInfo{"h4l1l2_sampled", ModelKind::H, DistortionMode::Separate, 4, &h4_sampled_separate, true},
    SolverInfo{"f7", ModelKind::F, DistortionMode::None, 7, &f7},
    SolverInfo{"f8", ModelKind::F, DistortionMode::None, 8, &f8},
    SolverInfo{"f9l", ModelKind::F, DistortionMode::Shared, 9, &f9l},
    SolverInfo{"f9l1l2", ModelKind::F, DistortionMode::Separate, 9, &f9l1l2},
    SolverInfo{"f10l1l2", ModelKind::F, DistortionMode::Separate, 10, &f10l1l2},
    SolverInfo{"h4", ModelKind::H, DistortionMode::None, 4, &h4},
    SolverInfo{"h5l", ModelKind::H, DistortionMode::Shared, 5, &h5l},
    SolverInfo{"h5l1l2", ModelKind::H, DistortionMode::Separate, 5, &h5l1l2},
    SolverInfo{"h6l1l2", ModelKind::H, DistortionMode::Separate, 6, &h6l1l2},
};
}  // namespace

std::span<const SolverInfo> all_solvers() { return kSolvers; }

const SolverInfo* find_solver(std::string_view name) {
  for (const auto& s : kSolvers)
    if (name == s.name) return &s;
  return nullptr;
}

namespace {
const SolverInfo& first_of_family(ModelKind kind, DistortionMode mode, bool minimal_only) {
  for (const auto& s : kSolvers)
    if (s.kind == kind && s.distortion == mode && !(minimal_only && s.sampled_lambda)) return s;
  throw std::logic_error(std::string("no solver for ") + model_kind_name(kind) + " with " +
                         distortion_mode_name(mode) + " distortion");
}
}  // namespace

// The first registered solver of the family is its default.
const SolverInfo& default_solver(ModelKind kind, DistortionMode mode) { return first_of_family(kind, mode, false); }

const SolverInfo& minimal_solver(ModelKind kind, DistortionMode mode) { return first_of_family(kind, mode, true); }

}  // namespace radmatch
