// The estimate's options: their check, the solver a family uses, the default distortion,
// what a family's search needs (estimate_pipeline.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "imaging/camera_calibration.h"
#include "io/errors.h"
#include "pipeline/estimate_pipeline.h"

namespace radmatch {

const char* pinhole_search_name(PinholeSearch s) { return s == PinholeSearch::Usac ? "usac_magsac" : "radmatch"; }

PinholeSearch parse_pinhole_search(const std::string& name) {
  if (name == "usac_magsac" || name == "usac") return PinholeSearch::Usac;
  if (name == "radmatch") return PinholeSearch::Radmatch;
  throw OptionError("pinhole-search", "unknown pinhole search '" + name + "' (usac_magsac or radmatch)");
}

DistortionMode default_distortion(const ImageInfo& a, const ImageInfo& b) {
  return a.width == b.width && a.height == b.height ? DistortionMode::Shared : DistortionMode::Separate;
}

const SolverInfo& choose_solver(ModelKind kind, DistortionMode mode, const EstimateOptions& o) {
  if (o.solver.empty()) return default_solver(kind, mode);
  if (o.solver == kE6lSolver) {
    if (!o.essential())
      throw OptionError("solver", "e6l estimates E and λ of calibrated cameras: it needs the focal lengths");
    if (mode != DistortionMode::Shared)
      throw OptionError("solver", std::string("e6l estimates one shared λ, but the distortion asked for is ") +
                                      distortion_mode_name(mode));
    return default_solver(kind, mode);  // E's hypotheses come from e6l itself (EstimatorSettings::six_point)
  }
  const SolverInfo* s = find_solver(o.solver);
  if (!s) throw OptionError("solver", "unknown solver '" + o.solver + "'");
  if (s->kind != kind) return default_solver(kind, mode);  // the forced solver is for the other model
  if (s->distortion != mode)
    throw OptionError("solver", o.solver + " estimates " + distortion_mode_name(s->distortion) +
                                    " distortion, but the distortion asked for is " + distortion_mode_name(mode));
  return *s;
}

FamilySampleSizes family_sample_sizes(ModelKind kind, DistortionMode mode, const EstimateOptions& o) {
  const bool focal = kind == ModelKind::F && o.essential();
  const SolverInfo& solver = choose_solver(kind, mode, o);
  FamilySampleSizes z;
  z.solver = o.essential_six_point() && focal ? kE6lSolver
             : focal                          ? (mode == DistortionMode::None ? "e5" : "e5_sampled_shared")
                                              : solver.name;
  const bool voting = o.lambda_selection == LambdaSelection::Voting && mode != DistortionMode::None;
  const SolverInfo& sampler = voting ? default_solver(kind, DistortionMode::None) : solver;
  z.sample = focal ? (o.essential_six_point() ? 6 : 5) : sampler.sample_size;
  z.determining = voting  ? z.sample
                  : focal ? 6
                          : std::max(z.sample, minimal_solver(kind, mode).sample_size);
  z.needed = z.determining + 1;
  if (voting) {
    const SolverInfo& voter = solver.sampled_lambda ? minimal_solver(kind, mode) : solver;
    z.needed = std::max(z.needed, voter.sample_size);
    if (!focal) z.solver = voter.name;
  }
  return z;
}

void check_given_center(const std::string& image, int width, int height, const EstimateOptions& o, int which) {
  const auto& c = o.centers[which - 1];
  const auto& size = o.center_sizes[which - 1];
  if (!c) return;
  const std::string option = "--center" + std::to_string(which);
  if (const auto why = imaging::calibration_size_mismatch(size, width, height))
    throw InputError(image + ": " + *why + " (" + option + ")");
  if (c->x() >= 0 && c->y() >= 0 && c->x() <= width - 1 && c->y() <= height - 1) return;
  char why[200];
  std::snprintf(why, sizeof why, ": %s %g,%g lies outside the %dx%d image", option.c_str(), c->x(), c->y(), width,
                height);
  throw InputError(image + why);
}

void require_minimal_sample(const EstimateInput& in, const EstimateOptions& o, const std::string& source) {
  const DistortionMode mode = o.distortion.value_or(default_distortion(in.image1, in.image2));
  std::optional<FamilySampleSizes> need;
  std::string family;
  auto consider = [&](ModelKind kind) {
    const FamilySampleSizes z = family_sample_sizes(kind, mode, o);
    if (!need || z.needed > need->needed) {
      need = z;
      family = kind == ModelKind::F && o.essential() ? "E" : model_kind_name(kind);
    }
  };
  if (o.model != ModelRequest::H) consider(ModelKind::F);
  if (o.model != ModelRequest::F && o.model != ModelRequest::E) consider(ModelKind::H);
  const int n = static_cast<int>(in.x1.size());
  if (need && n < need->needed)
    throw InputError(source + ": " + std::to_string(n) + " correspondences, fewer than the " +
                     std::to_string(need->needed) + " that " + family + " with solver " + need->solver +
                     " needs (a model needs more inliers than the " + std::to_string(need->determining) +
                     " points that determine it)");
}

void EstimateOptions::check() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(threshold.f_px)) throw OptionError("f_threshold", "must be a positive number of pixels");
  if (!positive(threshold.h_px)) throw OptionError("h_threshold", "must be a positive number of pixels");
  if (!(ransac.confidence > 0.0 && ransac.confidence < 1.0))
    throw OptionError("confidence", "must be in (0, 1)");
  if (ransac.max_iterations < 1) throw OptionError("max_iterations", "must be at least 1");
  if (!lambda_range.valid()) throw OptionError("lambda_range", "must be MIN,MAX, finite, with MIN < MAX");
  if (voting_samples < 1) throw OptionError("voting_samples", "must be at least 1");
  if (!(seed_score_cutoff >= 0.0 && seed_score_cutoff <= 1.0))
    throw OptionError("seed_score_cutoff", "must be in [0, 1]");
  if (refinement.max_iterations < 1) throw OptionError("refinement_iterations", "must be at least 1");
  if (!(max_lambda_sigma > 0.0)) throw OptionError("max_lambda_sigma", "must be positive");
  if (!(center_sigma >= 0.0 && std::isfinite(center_sigma)))
    throw OptionError("center_sigma", "must be finite and not negative");
  if (!(center_sigma_own >= 0.0 && std::isfinite(center_sigma_own)))
    throw OptionError("center_sigma_own", "must be finite and not negative");
  if (focal1_px && !positive(*focal1_px)) throw OptionError("focal1", "must be a positive number of pixels");
  if (focal2_px && !positive(*focal2_px)) throw OptionError("focal2", "must be a positive number of pixels");
  if (focal1_px.has_value() != focal2_px.has_value())
    throw OptionError(focal1_px ? "focal2" : "focal1", "the focal lengths of both images are needed");
  if (model == ModelRequest::E && !focal1_px)
    throw OptionError("model", "E needs the focal lengths of the cameras (--focal, or --focal1 and --focal2)");
  if (solver == kE6lSolver) {
    choose_solver(ModelKind::F, distortion.value_or(DistortionMode::Shared), *this);  // focal lengths, shared λ
  } else if (!solver.empty()) {
    const SolverInfo* s = find_solver(solver);
    if (!s) throw OptionError("solver", "unknown solver '" + solver + "'");
    if (distortion) choose_solver(s->kind, *distortion, *this);
  }
}

std::optional<Eigen::Vector2d> essential_focal(const EstimateOptions& o, const TwoViewData& d, ModelKind kind) {
  if (kind != ModelKind::F || !o.essential()) return std::nullopt;
  return Eigen::Vector2d(*o.focal1_px / d.s1, *o.focal2_px / d.s2);
}

}  // namespace radmatch
