// The robust-estimation flags that estimate, pair and rank share (cli_common.h's
// EstimateCliOptions), and their conversion to the library's EstimateOptions.
#include <cmath>
#include <cstdio>
#include <string>

#include "cli_common.h"
#include "io/errors.h"
#include "pipeline/estimate_pipeline.h"
#include "solvers/registry.h"

namespace radmatch::cli {

namespace {

// "Force a hypothesis generator: F none f7 (default) f8; F shared ...", from the registry.
std::string solver_help() {
  std::string help = "Force a hypothesis generator (README: Hypothesis generators):";
  for (const ModelKind kind : {ModelKind::F, ModelKind::H})
    for (const DistortionMode mode : {DistortionMode::None, DistortionMode::Shared, DistortionMode::Separate}) {
      help += std::string(kind == ModelKind::F && mode == DistortionMode::None ? " " : "; ") + model_kind_name(kind) +
              " " + distortion_mode_name(mode);
      const SolverInfo& by_default = default_solver(kind, mode);
      for (const SolverInfo& s : all_solvers())
        if (s.kind == kind && s.distortion == mode)
          help += std::string(" ") + s.name + (&s == &by_default ? " (default)" : "");
    }
  return help + "; E shared (--focal) e5_sampled_shared (default) " + kE6lSolver;
}

}  // namespace

void add_estimate_options(CLI::App* cmd, EstimateCliOptions* o) {
  cmd->add_option("--model", o->model,
                  "F | E | H | FH | auto (both; H when the seed score says no 3D structure). With focal lengths, E "
                  "replaces F in auto and FH; E needs them")
      ->check(CLI::IsMember({"F", "E", "H", "FH", "auto"}))
      ->capture_default_str();
  cmd->add_option("--distortion", o->distortion, "shared | separate | none (default: shared for equal image sizes)")
      ->check(CLI::IsMember({"shared", "separate", "none"}));
  cmd->add_option("--solver", o->solver, solver_help());
  auto* focal = cmd->add_option("--focal", o->focal,
                                "Focal length of both cameras in pixels: estimates E (with R, t) in place of F");
  auto* focal1 = cmd->add_option("--focal1", o->focal1, "Focal length of camera 1 in pixels (with --focal2)");
  auto* focal2 = cmd->add_option("--focal2", o->focal2, "Focal length of camera 2 in pixels (with --focal1)");
  focal->excludes(focal1);
  focal->excludes(focal2);
  cmd->add_option("--threshold", o->threshold, "Inlier threshold in pixels (default: 2 for F, 3 for H)")
      ->check(finite_range(1e-3, 1e4));
  cmd->add_option("--confidence", o->est.ransac.confidence, "RANSAC confidence")->check(finite_range(0.5, 0.999999))->capture_default_str();
  cmd->add_option("--max-iterations", o->est.ransac.max_iterations, "RANSAC iteration cap")->check(integer_range(1, 10000000))->capture_default_str();
  cmd->add_option("--seed", o->est.ransac.seed, "Random seed")->check(unsigned_64())->capture_default_str();
  cmd->add_option("--lambda-selection", o->lambda_selection, "ransac | voting (kernel voting, Kukelova & Pajdla §4)")
      ->check(CLI::IsMember({"ransac", "voting"}))
      ->capture_default_str();
  cmd->add_option("--lambda-range", o->lambda_range, "Plausible λ range MIN,MAX (normalised units)")->capture_default_str();
  cmd->add_option("--pinhole-search", o->pinhole_search,
                  "auto | usac_magsac | radmatch: the robust search of the pinhole model (--distortion none, the "
                  "distortion test's pinhole alternative); auto: per family as measured (README: Pinhole search)")
      ->check(CLI::IsMember({"auto", "usac_magsac", "radmatch"}))
      ->capture_default_str();
  auto* same = cmd->add_flag("--same-camera", o->est.same_camera,
                             "The two images come from one camera, so one distortion centre for both: lambda's sigma "
                             "moves both centres together (default: also each image's centre on its own by 1 % of the "
                             "larger side, in case they come from two cameras)");
  cmd->add_flag("--rig", o->rig,
                "The two images come from two cameras (a stereo rig): each distortion centre on its own in lambda's "
                "sigma (2 % of the larger side each), and the summary says when one lambda is assumed for both")
      ->excludes(same);
  cmd->add_flag("--no-misfit-sigma", o->no_misfit_sigma,
                "Leave the model-misfit part (lambda of the inner against the outer half of the inliers) out of "
                "lambda's sigma");
  cmd->add_flag("--no-refine", o->no_refine, "Skip the final LM refinement");
  cmd->add_flag("--no-second-motion", o->no_second_motion,
                "Do not search an H among the other correspondences when the model does not determine lambda");
  cmd->add_option("--json", o->json, "Write the JSON report to FILE (- for stdout)");
}

EstimateOptions to_estimate_options(const EstimateCliOptions& c) {
  EstimateOptions o = c.est;
  o.model = c.model == "F"    ? ModelRequest::F
            : c.model == "E"  ? ModelRequest::E
            : c.model == "H"  ? ModelRequest::H
            : c.model == "FH" ? ModelRequest::FH
                              : ModelRequest::Auto;
  // A focal length: finite and positive, named by the option that gave it.
  auto focal = [](const std::optional<double>& f, const char* option) {
    if (f && !(std::isfinite(*f) && *f > 0.0)) throw OptionError(option, "must be a positive number of pixels");
    return f;
  };
  if (c.focal) {
    o.focal1_px = o.focal2_px = focal(c.focal, "focal");
  } else {
    o.focal1_px = focal(c.focal1, "focal1");
    o.focal2_px = focal(c.focal2, "focal2");
  }
  if (!c.distortion.empty()) o.distortion = parse_distortion_mode(c.distortion);
  o.solver = c.solver;
  if (c.threshold) o.threshold.f_px = o.threshold.h_px = *c.threshold;
  o.lambda_selection = c.lambda_selection == "voting" ? LambdaSelection::Voting : LambdaSelection::Ransac;
  if (c.pinhole_search != "auto")
    for (const ModelKind kind : {ModelKind::F, ModelKind::H}) o.pinhole_search.set(kind, parse_pinhole_search(c.pinhole_search));
  o.refinement.enabled = !c.no_refine;
  o.second_motion = !c.no_second_motion;
  o.misfit_sigma = !c.no_misfit_sigma;
  if (c.rig) {  // two cameras: no common part, each centre its own (EstimateOptions::center_sigma_own)
    o.rig = true;
    o.center_sigma_own = o.center_sigma;
    o.center_sigma = 0.0;
  }
  double lo = 0, hi = 0;
  char rest = 0;
  if (std::sscanf(c.lambda_range.c_str(), "%lf,%lf%c", &lo, &hi, &rest) != 2 || !(lo < hi))
    throw InputError("--lambda-range: expected MIN,MAX with MIN < MAX, got '" + c.lambda_range + "'");
  o.lambda_range = {lo, hi};
  o.check();
  return o;
}

}  // namespace radmatch::cli
