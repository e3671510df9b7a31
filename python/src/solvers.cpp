#include "solvers.h"

#include <span>
#include <string>
#include <vector>

#include "convert.h"
#include "solvers/e5.h"
#include "solvers/e6l.h"
#include "solvers/registry.h"

namespace radmatch::python {

namespace {

// The solutions in the shape of the family: M alone (pinhole), (M, λ) (shared), (M, λ1, λ2)
// (separate).
py::list solutions(const std::vector<TwoViewModel>& models, DistortionMode mode) {
  py::list out;
  for (const TwoViewModel& s : models) {
    if (mode == DistortionMode::None) out.append(matrix_to(s.M));
    else if (mode == DistortionMode::Shared) out.append(py::make_tuple(matrix_to(s.M), s.lambda1));
    else out.append(py::make_tuple(matrix_to(s.M), s.lambda1, s.lambda2));
  }
  return out;
}

struct Sample {
  std::vector<Eigen::Vector2d> x1, x2;
};

Sample sample_of(const py::handle& x1, const py::handle& x2, const std::string& solver, int sample_size) {
  Sample s{points_from(x1, "x1"), points_from(x2, "x2")};
  if (s.x1.size() != s.x2.size() || static_cast<int>(s.x1.size()) < sample_size)
    throw py::value_error(solver + ": needs at least " + std::to_string(sample_size) +
                          " correspondences, as many in x1 as in x2; got " + std::to_string(s.x1.size()) + " and " +
                          std::to_string(s.x2.size()));
  return s;
}

std::string solver_doc(const SolverInfo& s) {
  const char* mk = model_kind_name(s.kind);
  const std::string shape = s.distortion == DistortionMode::None     ? std::string(mk)
                            : s.distortion == DistortionMode::Shared ? std::string("(") + mk + ", lambda)"
                                                                     : std::string("(") + mk + ", lambda1, lambda2)";
  return std::string(s.name) + "(x1, x2) -> list of " + shape + "\n\n" + mk + " with " +
         distortion_mode_name(s.distortion) + " distortion from " + std::to_string(s.sample_size) +
         " correspondences (its minimal sample): x1, x2 are N×2 arrays of distorted normalised points (x − c)/s, "
         "the matrices act on (x, y, 1 + λ|x|²) "
         "with unit Frobenius norm" +
         (s.sampled_lambda ? "; a pinhole solver at the sampled λ grid {0, -0.15, -0.30}" : "") + ".";
}

py::list solver_listing() {
  py::list listing;
  for (const SolverInfo& s : all_solvers()) {
    py::dict d;
    d["name"] = s.name;
    d["model"] = model_kind_name(s.kind);
    d["distortion"] = distortion_mode_name(s.distortion);
    d["sample_size"] = s.sample_size;
    d["default"] = &default_solver(s.kind, s.distortion) == &s;
    d["sampled_lambda"] = s.sampled_lambda;
    listing.append(d);
  }
  return listing;
}

using CalibratedSolver = int (*)(std::span<const Eigen::Vector2d>, std::span<const Eigen::Vector2d>, double, double,
                                 std::vector<TwoViewModel>*);

// A solver of calibrated cameras: the focal lengths (normalised units) after the points.
void def_calibrated(py::module_& m, const char* name, int sample_size, CalibratedSolver solve, DistortionMode mode,
                    const char* doc) {
  m.def(
      name,
      [name, sample_size, solve, mode](const py::handle& x1, const py::handle& x2, double focal1, double focal2) {
        const Sample sample = sample_of(x1, x2, name, sample_size);
        std::vector<TwoViewModel> models;
        {
          py::gil_scoped_release release;
          solve(sample.x1, sample.x2, focal1, focal2, &models);
        }
        return solutions(models, mode);
      },
      py::arg("x1"), py::arg("x2"), py::arg("focal1"), py::arg("focal2"), doc);
}

}  // namespace

void bind_solvers(py::module_& m) {
  for (const SolverInfo& s : all_solvers()) {
    const SolverInfo* info = &s;
    m.def(
        s.name,
        [info](const py::handle& x1, const py::handle& x2) {
          const Sample sample = sample_of(x1, x2, info->name, info->sample_size);
          std::vector<TwoViewModel> models;
          {
            py::gil_scoped_release release;
            info->solve(sample.x1, sample.x2, &models);
          }
          return solutions(models, info->distortion);
        },
        py::arg("x1"), py::arg("x2"), solver_doc(s).c_str());
  }
  m.def("solvers", &solver_listing,
        "solvers() -> list of dict: every hypothesis generator (name, model, distortion, sample_size, default, "
        "sampled_lambda), each also a function of this module");

  def_calibrated(m, "e5", 5, static_cast<CalibratedSolver>(&e5), DistortionMode::None,
                 "e5(x1, x2, focal1, focal2) -> list of E\n\nThe essential matrix of two calibrated pinhole cameras "
                 "from 5 correspondences (normalised points, focal lengths in normalised units f_px / s): r2ᵀ E r1 = 0 "
                 "on the rays (x/f, 1), E ~ [t]×R, unit Frobenius norm.");
  def_calibrated(m, "e6l", 6, static_cast<CalibratedSolver>(&e6l), DistortionMode::Shared,
                 "e6l(x1, x2, focal1, focal2) -> list of (E, lambda)\n\nE and one shared λ from 6 correspondences of "
                 "two calibrated cameras (distorted normalised points, focal lengths in normalised units): r2ᵀ E r1 = 0 "
                 "on (x/f, 1 + λ|x|²). Not yet reliable: about a quarter of noise-free samples lose the true solution.");
}

}  // namespace radmatch::python
