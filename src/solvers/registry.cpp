#include "solvers/registry.h"

#include <array>
#include <stdexcept>

#include "solvers/f7.h"
#include "solvers/f8.h"
#include "solvers/f9l.h"
#include "solvers/f9l1l2.h"
#include "solvers/h4.h"
#include "solvers/h5l.h"
#include "solvers/h5l1l2.h"
#include "solvers/h6l1l2.h"

namespace radmatch {

namespace {
// Every hypothesis generator RANSAC can use, with its family and minimal sample.
constexpr std::array kSolvers = {
    SolverInfo{"f7", ModelKind::F, DistortionMode::None, 7, &f7},
    SolverInfo{"f8", ModelKind::F, DistortionMode::None, 8, &f8},
    SolverInfo{"f9l", ModelKind::F, DistortionMode::Shared, 9, &f9l},
    SolverInfo{"f9l1l2", ModelKind::F, DistortionMode::Separate, 9, &f9l1l2},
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

const SolverInfo& default_solver(ModelKind kind, DistortionMode mode) {
  // The first registered solver of the family is its default.
  for (const auto& s : kSolvers)
    if (s.kind == kind && s.distortion == mode) return s;
  throw std::logic_error(std::string("no solver for ") + model_kind_name(kind) + " with " +
                         distortion_mode_name(mode) + " distortion");
}

}  // namespace radmatch
