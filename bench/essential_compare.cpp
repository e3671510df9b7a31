// Issue 16's side-by-side table: relative pose and λ of calibrated cameras three ways, on
// data-synth general scenes (1000×1000, λ −0.3 in both images, σ 0.5 px, 50 % outliers, 300
// correspondences; each image's own focal length from the scene's truth):
//   F9λ        estimate_two_view --model F --solver f9l (no focal lengths), then E = K2ᵀ F K1
//              and the cheirality-correct pose of its inliers;
//   E6λ        --focal1/--focal2 --model E --solver e6l (6-point minimal E + λ);
//   sampled E5 --focal1/--focal2 --model E (the default: e5 at λ ∈ {0, −0.15, −0.30}, LO frees λ).
// Per configuration the medians over the seeds of |Δλ|, the rotation error (degrees, angle of
// R_est R_trueᵀ), the translation-direction error (degrees) and the CPU time of an estimate,
// and the number of seeds more than 0.02 off in λ or 5° off in either angle.
//   usage: essential_compare [SEEDS=20]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "data-synth/synth.h"
#include "geometry/matrix3.h"
#include "pipeline/estimate_pipeline.h"
#include "synth_input.h"
#include "solvers/relative_pose.h"

using namespace radmatch;

namespace {

struct Config {
  const char* name;
  bool focal;
  const char* solver;
};

struct Errors {
  bool found = false;
  double lambda = NAN, rotation_deg = NAN, translation_deg = NAN, ms = NAN;
};

double angle_deg(double c) { return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI; }

double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

double cpu_ms() { return 1e3 * static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

Errors run(const Config& c, const synth::Scene& scene, uint64_t seed) {
  const synth::SceneTruth& t = scene.truth;
  const EstimateInput in = estimate_input_of(scene);
  EstimateOptions o;
  o.distortion = DistortionMode::Shared;
  o.ransac.seed = seed;
  o.solver = c.solver;
  if (c.focal) {
    o.model = ModelRequest::E;
    o.focal1_px = t.focal1_px;
    o.focal2_px = t.focal2_px;
  } else {
    o.model = ModelRequest::F;
  }
  Errors e;
  const double t0 = cpu_ms();
  const TwoViewEstimate rep = estimate_two_view(in, o);
  e.ms = cpu_ms() - t0;
  const ModelEstimate* m = rep.found ? rep.model(ModelKind::F) : nullptr;
  if (!m) return e;
  Eigen::Matrix3d R;
  Eigen::Vector3d tr;
  if (m->essential) {
    R = m->essential->R;
    tr = m->essential->t;
  } else {
    // F acts on normalised points; in normalised units K = diag(f/s, f/s, 1).
    const double f1 = t.focal1_px / t.cam1.scale, f2 = t.focal2_px / t.cam2.scale;
    const Eigen::Matrix3d E = essential_from_fundamental(m->matrix, f1, f2);
    std::vector<Eigen::Vector3d> r1, r2;
    for (int i : m->inlier_indices) {
      const Eigen::Vector2d a = t.cam1.normalize(in.x1[i]), b = t.cam2.normalize(in.x2[i]);
      r1.emplace_back(a.x() / f1, a.y() / f1, 1.0 + m->lambda1 * a.squaredNorm());
      r2.emplace_back(b.x() / f2, b.y() / f2, 1.0 + m->lambda2 * b.squaredNorm());
    }
    RelativePose pose;
    if (pose_from_essential(E, r1, r2, &pose) == 0) return e;
    R = pose.R;
    tr = pose.t;
  }
  e.found = true;
  e.lambda = std::abs(m->lambda1 - t.params.lambda1);
  e.rotation_deg = angle_deg(0.5 * ((R * t.R.transpose()).trace() - 1.0));
  e.translation_deg = angle_deg(tr.normalized().dot(t.t.normalized()));
  return e;
}

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 20;
  const Config configs[] = {{"F9lambda", false, "f9l"}, {"E6lambda", true, kE6lSolver}, {"E5 sampled", true, ""}};
  std::vector<Errors> rows[3];
  for (int seed = 1; seed <= seeds; ++seed) {
    synth::SceneParams p;
    p.scene = synth::SceneType::General;
    p.width1 = p.width2 = p.height1 = p.height2 = 1000;
    p.lambda1 = p.lambda2 = -0.3;
    p.noise_px = 0.5;
    p.outlier_fraction = 0.5;
    p.n = 300;
    p.seed = static_cast<uint64_t>(seed);
    const synth::Scene scene = synth::generate(p);
    for (int c = 0; c < 3; ++c) rows[c].push_back(run(configs[c], scene, static_cast<uint64_t>(seed)));
  }
  std::printf("data-synth general scenes, 1000x1000, lambda -0.3, noise 0.5 px, 50%% outliers, n 300, %d seeds\n",
              seeds);
  std::printf("%-11s %6s | %10s %10s %10s | %8s | %s\n", "config", "found", "|dlambda|", "rot deg", "trans deg", "CPU ms",
              "seeds off (lambda > 0.02, or an angle > 5 deg)");
  for (int c = 0; c < 3; ++c) {
    std::vector<double> l, r, t, ms;
    int found = 0, off = 0;
    for (const Errors& e : rows[c]) {
      ms.push_back(e.ms);
      if (!e.found) {
        ++off;
        continue;
      }
      ++found;
      l.push_back(e.lambda);
      r.push_back(e.rotation_deg);
      t.push_back(e.translation_deg);
      off += e.lambda > 0.02 || e.rotation_deg > 5 || e.translation_deg > 5;
    }
    std::printf("%-11s %3d/%-2d | %10.4f %10.3f %10.3f | %8.1f | %d\n", configs[c].name, found, seeds, median(l),
                median(r), median(t), median(ms), off);
  }
  return 0;
}
