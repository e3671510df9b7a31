// Issue 5's synthetic measurement: `radmatch pair`'s pipeline (match_pair, the default auto
// matcher) on rendered data-synth pairs with known λ, F and H. Per scene: which matcher ran,
// the λ error, and the share of the matches it calls inliers that are true by the ground
// truth (F: the distorted-pixel epipolar distance through the true λs, H: the RMS transfer
// error, each under TOL px).
//   usage: pair_synthetic [SCENES_PER_KIND=5 [TOL_PX=2.5 [MATCHER=auto|ncc|sift]]]
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <Eigen/LU>

#include "data-synth/render.h"
#include "data-synth/synth.h"
#include "pipeline/pair_pipeline.h"
#include "geometry/pixel_error.h"

using namespace radmatch;

namespace {

struct Case {
  const char* name;
  synth::SceneType scene;
  double l1, l2;
  ModelRequest model;
  DistortionMode distortion;
};

}  // namespace

int main(int argc, char** argv) {
  const int per_kind = argc > 1 ? std::atoi(argv[1]) : 5;
  const double tol = argc > 2 ? std::atof(argv[2]) : 2.5;
  const std::string matcher = argc > 3 ? argv[3] : "auto";
  const MatcherKind mk = matcher == "ncc" ? MatcherKind::Ncc : matcher == "sift" ? MatcherKind::Sift : MatcherKind::Auto;
  // The plane has λ1 ≠ λ2: H with separate distortion (F with separate λs needs f9l1l2).
  const Case cases[] = {{"general", synth::SceneType::General, -0.3, -0.3, ModelRequest::Auto, DistortionMode::Shared},
                        {"plane", synth::SceneType::Plane, -0.2, -0.4, ModelRequest::H, DistortionMode::Separate}};
  std::printf("%-8s %4s | %-7s %6s %6s %5s | %-5s %8s %8s %8s %8s | %7s %7s\n", "scene", "seed", "matcher", "kp1",
              "puta", "inl", "model", "lambda1", "lambda2", "err_l1", "err_l2", "true%", "ms");
  int ok = 0, total = 0;
  for (const Case& c : cases)
    for (int seed = 1; seed <= per_kind; ++seed) {
      synth::SceneParams p;
      p.scene = c.scene;
      p.width1 = p.width2 = 800;
      p.height1 = p.height2 = 600;
      p.lambda1 = c.l1;
      p.lambda2 = c.l2;
      p.n = 0;
      p.seed = seed;
      const synth::Scene scene = synth::generate(p);
      const synth::RenderedScene r = synth::render_scene(scene.truth);
      PairOptions o;
      o.matcher = mk;
      o.estimate.model = c.model;
      o.estimate.distortion = c.distortion;
      ++total;
      PairOutcome out;
      try {
        out = match_pair(image_from_mat(r.image1, "image1"), image_from_mat(r.image2, "image2"), o);
      } catch (const std::exception& e) {
        std::printf("%-8s %4d | failed: %s\n", c.name, seed, e.what());
        continue;
      }
      const TwoViewEstimate& rep = out.estimate();
      if (!out.found()) {
        std::printf("%-8s %4d | %-7s no model: %s\n", c.name, seed, matcher_name(out.result.matcher),
                    out.result.estimate.failure.c_str());
        continue;
      }
      const ModelKind kind = rep.selection ? rep.selection->kind : c.model == ModelRequest::H ? ModelKind::H : ModelKind::F;
      const ModelEstimate& m = rep.models.at(kind);
      // Truth for each inlier: through the true λs and the true F (every pixel of a rigid
      // scene) or H (the plane).
      const auto& t = scene.truth;
      int good = 0;
      const Eigen::Matrix3d Ht = t.H ? *t.H : Eigen::Matrix3d::Identity();
      const Eigen::Matrix3d Hti = Ht.inverse();
      for (int i : m.inlier_indices) {
        const Eigen::Vector2d a = t.cam1.normalize(rep.matches[i].x1), b = t.cam2.normalize(rep.matches[i].x2);
        const double d2 = t.F ? f_distance2(*t.F, c.l1, c.l2, a, b, t.cam1.scale, t.cam2.scale)
                              : h_distance2(Ht, Hti, c.l1, c.l2, a, b, t.cam1.scale, t.cam2.scale);
        good += d2 < tol * tol;
      }
      const double share = m.inliers ? 100.0 * good / m.inliers : 0.0;
      const double e1 = m.lambda1 - c.l1, e2 = m.lambda2 - c.l2;
      const bool pass = std::abs(e1) <= 0.02 && std::abs(e2) <= 0.02 && share >= 90.0;
      ok += pass;
      double ms = 0;
      for (const auto& [stage, v] : rep.timing_ms)
        if (stage == "total") ms = v;
      std::printf("%-8s %4d | %-7s %6zu %6zu %5d | %-5s %8.4f %8.4f %8.4f %8.4f | %6.1f%% %7.0f %s\n", c.name, seed,
                  matcher_name(out.result.matcher), out.result.k1.size(), out.result.putative.size(), m.inliers,
                  model_kind_name(kind), m.lambda1, m.lambda2, e1, e2, share, ms, pass ? "" : "FAIL");
    }
  std::printf("%d of %d scenes: lambda within 0.02 and >= 90%% of the inliers true\n", ok, total);
  return 0;
}
