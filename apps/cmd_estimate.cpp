// `radmatch estimate MATCHES`: robust two-view estimation from a correspondence file.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>

#include "cli_common.h"
#include "io/errors.h"
#include "imaging/image_file.h"
#include "io/matches_file.h"
#include "io/paths.h"
#include "pipeline/estimate_pipeline.h"
#include "report/report.h"
#include "solvers/registry.h"

namespace radmatch::cli {

namespace {

// `center`: the --center1/--center2 text, checked at parsing (point_validator).
ImageInfo image_info(const std::string& path, int width, int height, const std::string& center) {
  ImageInfo im;
  static_cast<ImageFrame&>(im) = ImageFrame::for_image(width, height);
  im.path = path;
  if (!center.empty()) parse_point(center, &im.center);
  return im;
}

void read_image_size(const std::string& path, int* w, int* h) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": no such file");
  const cv::Size size = imaging::stored_image_size(imaging::read_file_bytes(path), path);
  *w = size.width;
  *h = size.height;
}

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
  o.refinement.enabled = !c.no_refine;
  o.second_motion = !c.no_second_motion;
  double lo = 0, hi = 0;
  char rest = 0;
  if (std::sscanf(c.lambda_range.c_str(), "%lf,%lf%c", &lo, &hi, &rest) != 2 || !(lo < hi))
    throw InputError("--lambda-range: expected MIN,MAX with MIN < MAX, got '" + c.lambda_range + "'");
  o.lambda_range = {lo, hi};
  o.check();
  return o;
}

void print_summary(std::ostream& out, const TwoViewEstimate& rep, int n_matches, double total_ms) {
  char line[512];
  std::snprintf(line, sizeof line, "%d correspondences, distortion %s%s\n", n_matches,
                distortion_mode_name(rep.distortion), rep.sampling == Sampling::Prosac ? ", PROSAC sampling" : "");
  out << line;
  for (const auto& [kind, m] : rep.models) {
    const char* name = rep.kind_name(kind);
    std::snprintf(line, sizeof line, "%s: %d inliers (%.1f%%), lambda1 %.5f lambda2 %.5f, rms %.3f px", name,
                  m.inliers, n_matches ? 100.0 * m.inliers / n_matches : 0.0, m.lambda1, m.lambda2, m.rms_px);
    out << line;
    if (m.rms_px_initial) {
      std::snprintf(line, sizeof line, " (%.3f px before refinement)", *m.rms_px_initial);
      out << line;
    }
    out << ", solver " << m.solver << ", " << m.iterations << " iterations\n";
    if (const auto& s = m.lambda_certainty.sigma; s && m.lambda_certainty.determined) {
      std::snprintf(line, sizeof line, "%s: lambda sigma %.2g %.2g", name, s->x(), s->y());
      out << line;
      if (const auto& c = m.lambda_certainty.sigma_center) {
        std::snprintf(line, sizeof line, " (of which the distortion centre %.2g)", c->x());
        out << line;
      }
      out << "\n";
    }
    if (!m.lambda_certainty.determined)
      out << name << ": lambda not determined (" << m.lambda_certainty.reason << ")\n";
    if (const size_t n = m.influential_indices.size(); n > 0)
      out << name << ": " << n << (n == 1 ? " match" : " matches")
          << " within the threshold left out of the fit (" << (n == 1 ? "it" : "each")
          << " alone moved lambda by more than its sigma)\n";
    if (const auto& e = m.essential) {
      std::snprintf(line, sizeof line,
                    "%s: rotation %.3f deg, t (%.4f, %.4f, %.4f), baseline azimuth %.2f deg elevation %.2f deg\n", name,
                    e->rotation_deg, e->t.x(), e->t.y(), e->t.z(), e->azimuth_deg, e->elevation_deg);
      out << line;
    }
  }
  if (rep.seed_score) {
    std::snprintf(line, sizeof line, "seed score %.3f (H inliers / %s inliers)\n", *rep.seed_score,
                  rep.kind_name(ModelKind::F));
    out << line;
  }
  if (rep.selection) out << "selected " << rep.kind_name(rep.selection->kind) << ": " << rep.selection->reason << "\n";
  if (const auto& sm = rep.second_motion) {
    if (const auto& h = sm->model) {
      std::snprintf(line, sizeof line, "second motion: H with %d inliers of the %d unexplained matches, lambda %.5f", h->inliers,
                    sm->remaining, h->lambda1);
      out << line;
      if (const auto& s = h->lambda_certainty.sigma; s && h->lambda_certainty.determined) {
        std::snprintf(line, sizeof line, ", sigma %.2g: the lens's lambda\n", s->x());
        out << line;
      } else
        out << ", not determined (" << h->lambda_certainty.reason << ")\n";
    } else
      out << "second motion: none among the " << sm->remaining << " unexplained matches (" << sm->failure << ")\n";
  }
  if (!rep.found) out << "no model: " << rep.failure << "\n";
  std::snprintf(line, sizeof line, "time %.1f ms\n", total_ms);
  out << line;
}

void add_estimate_command(CLI::App& app, Action& run) {
  auto* cmd = app.add_subcommand("estimate", "Robust F (E with --focal) and/or H with radial distortion from a correspondence file");
  struct Options {
    std::string matches, size1, size2, image1, image2, center1, center2;
    bool strict = false;
    int score_column = 0;
    EstimateCliOptions est;
  };
  auto opt = std::make_shared<Options>();
  cmd->add_option("MATCHES", opt->matches, "Correspondences: x1 y1 x2 y2 [ignored or --score-column...] per line, '#' comments")->required();
  auto* s1 = cmd->add_option("--size1", opt->size1, "Image 1 size WxH")->check(size_validator());
  auto* s2 = cmd->add_option("--size2", opt->size2, "Image 2 size WxH")->check(size_validator());
  auto* i1 = cmd->add_option("--image1", opt->image1, "Image 1 (its size is read)");
  auto* i2 = cmd->add_option("--image2", opt->image2, "Image 2 (its size is read)");
  s1->excludes(i1);
  s2->excludes(i2);
  cmd->add_option("--center1", opt->center1,
                  "Distortion centre of image 1 X,Y in pixels (default: image centre; given for both images, taken "
                  "as exact in lambda's sigma)")
      ->check(point_validator());
  cmd->add_option("--center2", opt->center2, "Distortion centre of image 2 X,Y in pixels (default: image centre)")
      ->check(point_validator());
  cmd->add_flag("--strict", opt->strict,
                "Refuse a correspondence with a point outside its image (default: keep those within 2 px of the "
                "border, drop farther ones with a warning)");
  cmd->add_option("--score-column", opt->score_column,
                  "1-based column of MATCHES holding a match quality, higher is better (e.g. NCC, 1 - SIFT ratio): "
                  "RANSAC samples by PROSAC in its order (default: none, uniform sampling)")
      ->check(integer_range(5, 1000000));
  add_estimate_options(cmd, &opt->est);
  run = [opt]() -> int {
    if ((opt->size1.empty() && opt->image1.empty()) || (opt->size2.empty() && opt->image2.empty()))
      throw InputError("estimate: give the image sizes with --size1/--size2 or --image1/--image2");
    int w1 = 0, h1 = 0, w2 = 0, h2 = 0;
    if (!opt->image1.empty()) read_image_size(opt->image1, &w1, &h1); else parse_size(opt->size1, w1, h1);
    if (!opt->image2.empty()) read_image_size(opt->image2, &w2, &h2); else parse_size(opt->size2, w2, h2);
    EstimateOptions eo = to_estimate_options(opt->est);
    // Both distortion centres given: taken as known exactly (no centre part in λ's σ).
    if (!opt->center1.empty() && !opt->center2.empty()) eo.center_sigma = 0.0;
    if (opt->est.json != "-")
      refuse_overwriting_input(opt->est.json, {opt->matches, opt->image1, opt->image2}, "--json " + opt->est.json);
    MatchesFile m = read_matches_file(opt->matches, opt->score_column);
    const BorderScreen border = screen_matches_to_images(m, opt->matches, w1, h1, w2, h2, opt->strict);
    if (border.dropped > 0) {
      std::ostringstream warn;
      warn << "radmatch: warning: " << opt->matches << ": " << border.dropped << " correspondence"
           << (border.dropped == 1 ? "" : "s") << " with a point more than " << kBorderTolerancePx
           << " px outside its image dropped (first: line " << border.first_line << ", point (" << border.first_point.x()
           << ", " << border.first_point.y() << ") of image " << border.first_image << ")\n";
      std::cerr << warn.str();
    }
    EstimateInput in;
    in.image1 = image_info(opt->image1, w1, h1, opt->center1);
    in.image2 = image_info(opt->image2, w2, h2, opt->center2);
    in.x1 = m.x1;
    in.x2 = m.x2;
    in.scores = m.scores;
    require_minimal_sample(in, eo, opt->matches);
    const TwoViewEstimate r = estimate_two_view(in, eo);
    ReportContext context("estimate");
    context.matches_file = opt->matches;
    context.dropped_lines = border.dropped_lines;
    write_report(opt->est.json, estimate_report_json(r, context));
    print_summary(opt->est.json == "-" ? std::cerr : std::cout, r, m.size(), total_ms(r.timing_ms));
    return r.found ? kOk : kNoModel;
  };
}

}  // namespace radmatch::cli
