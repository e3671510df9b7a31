// DEGENSAC (issue 15 item 3, robust/degeneracy.h) with and without, on data-synth scenes:
// plane_parallax at plane fractions 0.80, 0.90, 0.95 (λ = −0.2 shared, 40 % outliers,
// σ = 0.5 px, 500 correspondences, 1000×1000), and general scenes for its cost when nothing is
// degenerate. F alone (estimate_family, shared λ, the default generator f7l_sampled).
// Per row: the seeds with off-plane inlier recall ≥ 0.9, the median and mean recall of the
// off-plane inliers, the median ground-truth epipolar error (the mean F distance of the
// estimate, distorted pixels, over the true off-plane inliers and over all true inliers; noisy
// points, so about σ for a right F), the median and total wall time, and the completions
// (H-degenerate best samples completed / completed models kept as the new best), summed.
//   usage: degensac [seeds=30 [-v]]   (-v: a line per seed)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "data-synth/synth.h"
#include "geometry/pixel_error.h"
#include "pipeline/estimate_pipeline.h"

using namespace radmatch;

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / v.size();
}

bool verbose = false;

void run(synth::SceneType scene, double plane_fraction, int seeds) {
  for (bool degensac : {false, true}) {
    std::vector<double> recall, epi_off, epi_all, ms;
    int good = 0, failures = 0, completions = 0, kept = 0;
    for (int seed = 1; seed <= seeds; ++seed) {
      synth::SceneParams p;
      p.scene = scene;
      p.plane_fraction = plane_fraction;
      p.lambda1 = p.lambda2 = -0.2;
      p.noise_px = 0.5;
      p.outlier_fraction = 0.4;
      p.n = 500;
      p.seed = static_cast<uint64_t>(seed);
      const synth::Scene s = synth::generate(p);
      TwoViewData d;
      d.s1 = s.truth.cam1.scale;
      d.s2 = s.truth.cam2.scale;
      for (const auto& m : s.matches) {
        d.x1.push_back(s.truth.cam1.normalize(m.x1));
        d.x2.push_back(s.truth.cam2.normalize(m.x2));
      }
      EstimateOptions o;
      o.degeneracy_check = degensac;
      o.ransac.seed = static_cast<uint64_t>(seed);
      const auto t0 = std::chrono::steady_clock::now();
      const FamilyResult r = estimate_family(d, {}, ModelKind::F, DistortionMode::Shared, o);
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      completions += r.completions;
      kept += r.completions_kept;
      if (!r.found) {
        ++failures;
        recall.push_back(0.0);
        continue;
      }
      std::vector<char> in(d.size(), 0);
      for (int i : r.inliers) in[i] = 1;
      auto dist = [&](int i) {
        const double e2 = f_distance2(r.model.M, r.model.lambda1, r.model.lambda2, d.x1[i], d.x2[i], d.s1, d.s2);
        return std::sqrt(std::min(e2, 1e6));  // capped: a point outside the model's domain
      };
      double sum_all = 0.0, sum_off = 0.0;
      int n_all = 0;
      for (int i = 0; i < d.size(); ++i)
        if (s.matches[i].inlier) {
          sum_all += dist(i);
          ++n_all;
        }
      int found_off = 0;
      for (int i : s.truth.off_plane) {
        found_off += in[i];
        sum_off += dist(i);
      }
      const int n_off = static_cast<int>(s.truth.off_plane.size());
      if (verbose)
        std::printf("  seed %d %s: recall %d/%d, inliers %zu, completions %d kept %d, %.1f ms\n", seed,
                    degensac ? "degensac" : "off", found_off, n_off, r.inliers.size(), r.completions,
                    r.completions_kept, ms.back());
      if (n_off > 0) {
        recall.push_back(static_cast<double>(found_off) / n_off);
        if (recall.back() >= 0.9) ++good;
        epi_off.push_back(sum_off / n_off);
      }
      epi_all.push_back(sum_all / std::max(1, n_all));
    }
    double total = 0.0;
    for (double t : ms) total += t;
    std::printf("%-14s %5.2f %-8s | %3d/%-3d %6.3f %6.3f | %9.2f %9.2f | %7.1f %8.0f | %5d %5d %3d\n",
                synth::scene_name(scene), scene == synth::SceneType::PlaneParallax ? plane_fraction : 0.0,
                degensac ? "degensac" : "off", good, seeds, median(recall), mean(recall), median(epi_off),
                median(epi_all), median(ms), total, completions, kept, failures);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 30;
  verbose = argc > 2 && std::string(argv[2]) == "-v";
  std::printf("%-14s %5s %-8s | %7s %6s %6s | %9s %9s | %7s %8s | %5s %5s %3s\n", "scene", "plane", "", "rec>=.9",
              "rec_md", "rec_mn", "epi_off", "epi_all", "ms_med", "ms_total", "compl", "kept", "nof");
  for (double f : {0.80, 0.90, 0.95}) run(synth::SceneType::PlaneParallax, f, seeds);
  run(synth::SceneType::General, 0.0, seeds);
  return 0;
}
