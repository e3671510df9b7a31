// Issue 13's measurement: can the λ a user is given be trusted? On data-synth scenes of four
// kinds at 800×600, shared λ = −0.3, `--model auto`: which model is selected and whether the
// reported model's λ is determined (LambdaCertainty) and right.
//   general:  F selected (goal >= 90 %); λ determined and within 0.01 of the truth (>= 95 %)
//   plane:    H selected (>= 90 %); the selected model's λ error
//   rotation: H selected (>= 90 %)
//   static:   λ not determined (>= 95 %); no model found counts as not determined, shown apart
// Default: rendered pairs through match_pair (the auto matcher), as bench_pair_synthetic.
// --estimate: estimate_two_view on generated correspondences (300, σ 0.5 px, 30 % outliers).
// A measurement: exits 0 whatever the numbers.
//   usage: lambda_trust [SEEDS=20]
//          lambda_trust --estimate [N=200]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "data-synth/render.h"
#include "data-synth/synth.h"
#include "pipeline/estimate_pipeline.h"
#include "synth_input.h"
#include "pipeline/pair_pipeline.h"

using namespace radmatch;

namespace {

constexpr double kLambda = -0.3;
constexpr double kTolerance = 0.01;  // |λ − λ_true| for "within"

struct Kind {
  const char* name;
  synth::SceneType scene;
};
const Kind kKinds[] = {{"general", synth::SceneType::General},
                       {"plane", synth::SceneType::Plane},
                       {"rotation", synth::SceneType::Rotation},
                       {"static", synth::SceneType::Static}};

// One scene's outcome.
struct Row {
  bool found = false;  // a model was reported (for auto: selected)
  ModelKind selected = ModelKind::F;
  bool determined = false;
  double lambda = NAN, sigma = NAN, error = NAN;
};

struct Tally {
  int total = 0, found = 0, selected_f = 0, selected_h = 0, determined = 0, determined_within = 0, within = 0;
  std::vector<double> abs_errors;  // of the reported models
  void add(const Row& r) {
    ++total;
    if (!r.found) return;
    ++found;
    (r.selected == ModelKind::F ? selected_f : selected_h)++;
    determined += r.determined;
    determined_within += r.determined && std::abs(r.error) <= kTolerance;
    within += std::abs(r.error) <= kTolerance;
    abs_errors.push_back(std::abs(r.error));
  }
};

double percent(int k, int n) { return n ? 100.0 * k / n : 0.0; }

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(std::lround(q * (v.size() - 1)))];
}

Row row_of(const TwoViewEstimate& rep) {
  Row r;
  r.found = rep.found;
  const ModelEstimate* m = rep.reported_model();
  if (!rep.found || !m) {
    r.found = false;
    return r;
  }
  r.selected = *rep.reported_kind();
  r.lambda = m->lambda1;
  r.error = m->lambda1 - kLambda;
  r.determined = m->lambda_certainty.determined;
  if (m->lambda_certainty.sigma) r.sigma = m->lambda_certainty.sigma->x();
  return r;
}

void print_row(const char* kind, int seed, const char* matcher, const TwoViewEstimate& rep, const Row& r, double ms) {
  if (!r.found) {
    std::printf("%-8s %4d | %-7s no model: %s | %7.0f\n", kind, seed, matcher, rep.failure.c_str(), ms);
    return;
  }
  const ModelEstimate* m = rep.reported_model();
  char sigma[32];
  if (std::isnan(r.sigma))
    std::snprintf(sigma, sizeof sigma, "%s", "-");
  else
    std::snprintf(sigma, sizeof sigma, "%.4f", r.sigma);
  std::printf("%-8s %4d | %-7s %6d | %-5s %8.4f %8s %-3s %8.4f | %7.0f\n", kind, seed, matcher, m->inliers,
              model_kind_name(r.selected), r.lambda, sigma, r.determined ? "yes" : "no", r.error, ms);
}

void print_header() {
  std::printf("%-8s %4s | %-7s %6s | %-5s %8s %8s %-3s %8s | %7s\n", "kind", "seed", "matcher", "inl", "model",
              "lambda", "sigma", "det", "error", "ms");
}

void goal_line(const char* kind, const char* what, int k, int n, double goal) {
  const double pct = percent(k, n);
  std::printf("%-8s | %-40s %4d/%-4d %6.1f %% | goal >= %3.0f %% | %s\n", kind, what, k, n, pct, goal,
              pct >= goal ? "PASS" : "FAIL");
}

void summary(const Tally (&t)[4], const char* title) {
  std::printf("\nsummary (%s; lambda %.1f shared, model auto):\n", title, kLambda);
  for (int k = 0; k < 4; ++k) {
    const Tally& s = t[k];
    const char* kind = kKinds[k].name;
    switch (kKinds[k].scene) {
      case synth::SceneType::General:
        goal_line(kind, "F selected", s.selected_f, s.total, 90);
        goal_line(kind, "lambda determined and within 0.01", s.determined_within, s.total, 95);
        break;
      case synth::SceneType::Plane:
        goal_line(kind, "H selected", s.selected_h, s.total, 90);
        break;
      case synth::SceneType::Rotation:
        goal_line(kind, "H selected", s.selected_h, s.total, 90);
        break;
      case synth::SceneType::Static:
        // Not found counts as not determined.
        goal_line(kind, "lambda not determined (incl. no model)", s.total - s.determined, s.total, 95);
        break;
      case synth::SceneType::PlaneParallax:  // not among this bench's kinds
        break;
    }
    std::printf("%-8s |   found %d/%d (no model %d), F %d, H %d, determined %d, within 0.01 %d; |error| median %.4f,"
                " 90%% %.4f, max %.4f\n",
                kind, s.found, s.total, s.total - s.found, s.selected_f, s.selected_h, s.determined, s.within,
                quantile(s.abs_errors, 0.5), quantile(s.abs_errors, 0.9), quantile(s.abs_errors, 1.0));
  }
}

synth::SceneParams params(synth::SceneType scene, int seed, int n) {
  synth::SceneParams p;
  p.scene = scene;
  p.width1 = p.width2 = 800;
  p.height1 = p.height2 = 600;
  p.lambda1 = p.lambda2 = kLambda;
  p.n = n;
  p.seed = static_cast<uint64_t>(seed);
  return p;
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Rendered pairs through match_pair, as bench_pair_synthetic.
void run_rendered(int seeds) {
  std::printf("rendered 800x600 pairs, match_pair (auto matcher), seeds 1..%d per kind\n", seeds);
  print_header();
  Tally t[4];
  for (int k = 0; k < 4; ++k)
    for (int seed = 1; seed <= seeds; ++seed) {
      const synth::Scene scene = synth::generate(params(kKinds[k].scene, seed, 0));
      const synth::RenderedScene r = synth::render_scene(scene.truth);
      PairOptions o;
      o.estimate.model = ModelRequest::Auto;
      o.estimate.distortion = DistortionMode::Shared;
      const auto t0 = std::chrono::steady_clock::now();
      PairOutcome out;
      try {
        out = match_pair(image_from_mat(r.image1, "image1"), image_from_mat(r.image2, "image2"), o);
      } catch (const std::exception& e) {
        std::printf("%-8s %4d | failed: %s\n", kKinds[k].name, seed, e.what());
        t[k].add(Row{});
        continue;
      }
      const Row row = row_of(out.estimate());
      print_row(kKinds[k].name, seed, matcher_name(out.result.matcher), out.estimate(), row, ms_since(t0));
      t[k].add(row);
      std::fflush(stdout);
    }
  char title[64];
  std::snprintf(title, sizeof title, "rendered, %d seeds per kind", seeds);
  summary(t, title);
}

// Correspondences straight from synth::generate into estimate_two_view.
void run_estimate(int seeds) {
  std::printf("generated correspondences: 800x600, n 300, noise 0.5 px, 30%% outliers, estimate_two_view, seeds "
              "1..%d per kind\n",
              seeds);
  print_header();
  Tally t[4];
  for (int k = 0; k < 4; ++k)
    for (int seed = 1; seed <= seeds; ++seed) {
      synth::SceneParams p = params(kKinds[k].scene, seed, 300);
      p.noise_px = 0.5;
      p.outlier_fraction = 0.3;
      const synth::Scene scene = synth::generate(p);
      const EstimateInput in = estimate_input_of(scene);
      EstimateOptions o;
      o.model = ModelRequest::Auto;
      o.distortion = DistortionMode::Shared;
      o.ransac.seed = static_cast<uint64_t>(seed);
      const auto t0 = std::chrono::steady_clock::now();
      TwoViewEstimate rep;
      try {
        rep = estimate_two_view(in, o);
      } catch (const std::exception& e) {
        std::printf("%-8s %4d | failed: %s\n", kKinds[k].name, seed, e.what());
        t[k].add(Row{});
        continue;
      }
      const Row row = row_of(rep);
      print_row(kKinds[k].name, seed, "-", rep, row, ms_since(t0));
      t[k].add(row);
    }
  char title[64];
  std::snprintf(title, sizeof title, "estimate, %d seeds per kind", seeds);
  summary(t, title);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::strcmp(argv[1], "--estimate") == 0) {
    run_estimate(argc > 2 ? std::max(1, std::atoi(argv[2])) : 200);
  } else {
    run_rendered(argc > 1 ? std::max(1, std::atoi(argv[1])) : 20);
  }
  return 0;
}
