// Issue 7's measurement: the seed score of `radmatch rank` (F with distortion on all matches,
// then H with λ1, λ2 among the F inliers; score = H inliers / F inliers) on rendered data-synth
// pairs with λ1 = −0.2, λ2 = −0.4, per scene type and threshold pair, with the distortion-aware
// models (F9λ1λ2 / H5λ1λ2) and with pinhole ones (F7 / H4), as in Kukelova et al. 2015 §5.2.2.
// The same code path as the command (ImageFeatures + match_pair); each image's features are
// computed once and reused by every threshold pair and model.
//   usage: bench_rank_seed [SEEDS_PER_SCENE=3 [WIDTH=640 [HEIGHT=480]]]
//   Expected: plane and rotation >= 0.85 aware, <= 0.5 pinhole; general <= 0.5 with both.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <vector>

#include "data-synth/render.h"
#include "data-synth/synth.h"
#include "pipeline/pair_pipeline.h"

using namespace radmatch;

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double score_of(const PairOutcome& out) {
  const TwoViewEstimate& r = out.estimate();
  const auto f = r.models.find(ModelKind::F);
  if (f == r.models.end() || f->second.inliers == 0) return NAN;
  const auto h = r.models.find(ModelKind::H);
  return (h == r.models.end() ? 0.0 : h->second.inliers) / static_cast<double>(f->second.inliers);
}

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 3;
  const int width = argc > 2 ? std::atoi(argv[2]) : 640, height = argc > 3 ? std::atoi(argv[3]) : 480;
  const synth::SceneType scenes[] = {synth::SceneType::General, synth::SceneType::Plane, synth::SceneType::Rotation};
  const double thresholds[][2] = {{10, 3}, {20, 3}, {10, 5}, {20, 5}};

  std::printf("%dx%d, lambda1 -0.2, lambda2 -0.4, %d scenes per type; seed score H/F (median [min, max])\n", width,
              height, seeds);
  std::printf("%-9s %-8s | %-26s %7s | %-26s %7s\n", "scene", "F/H px", "aware (F9l1l2 -> H5l1l2)", "F inl",
              "pinhole (F7 -> H4)", "F inl");
  bool medians_ok = true;
  int outside = 0, total = 0;
  for (const auto scene : scenes) {
    // Render the scenes once; features are computed on first use and kept.
    std::vector<std::unique_ptr<ImageFeatures>> f1, f2;
    PairOptions po;
    for (int s = 1; s <= seeds; ++s) {
      synth::SceneParams p;
      p.scene = scene;
      p.width1 = p.width2 = width;
      p.height1 = p.height2 = height;
      p.lambda1 = -0.2;
      p.lambda2 = -0.4;
      p.n = 0;
      p.seed = static_cast<uint64_t>(s);
      synth::RenderOptions ro;
      ro.supersample = 2;
      const synth::RenderedScene r = synth::render_scene(synth::generate(p).truth, ro);
      f1.push_back(std::make_unique<ImageFeatures>(image_from_mat(r.image1, "image1"), po));
      f2.push_back(std::make_unique<ImageFeatures>(image_from_mat(r.image2, "image2"), po));
    }
    for (const auto& t : thresholds) {
      std::vector<double> sc[2], inl[2];
      for (int pinhole = 0; pinhole < 2; ++pinhole)
        for (int s = 0; s < seeds; ++s) {
          PairOptions o = po;
          o.estimate.model = ModelRequest::FH;
          o.estimate.distortion = pinhole ? DistortionMode::None : DistortionMode::Separate;
          o.estimate.threshold.f_px = t[0];
          o.estimate.threshold.h_px = t[1];
          o.estimate.ransac.seed = 1;
          const PairOutcome out = match_pair(*f1[s], *f2[s], o);
          sc[pinhole].push_back(score_of(out));
          const ModelEstimate* f = out.estimate().model(ModelKind::F);
          inl[pinhole].push_back(f ? f->inliers : 0);
        }
      char cell[2][64];
      for (int k = 0; k < 2; ++k) {
        const auto [lo, hi] = std::minmax_element(sc[k].begin(), sc[k].end());
        std::snprintf(cell[k], sizeof cell[k], "%.3f [%.3f, %.3f]", median(sc[k]), *lo, *hi);
      }
      char th[32];
      std::snprintf(th, sizeof th, "%g/%g", t[0], t[1]);
      std::printf("%-9s %-8s | %-26s %7.0f | %-26s %7.0f\n", synth::scene_name(scene), th, cell[0], median(inl[0]),
                  cell[1], median(inl[1]));
      for (int s = 0; s < seeds; ++s) {
        const bool ok = scene == synth::SceneType::General ? sc[0][s] <= 0.5 && sc[1][s] <= 0.5
                                                           : sc[0][s] >= 0.85 && sc[1][s] <= 0.5;
        if (!ok) {
          ++outside;
          std::printf("  outside: scene seed %d: aware %.3f (F %.0f), pinhole %.3f (F %.0f)\n", s + 1, sc[0][s],
                      inl[0][s], sc[1][s], inl[1][s]);
        }
        ++total;
        const bool median_ok = scene == synth::SceneType::General
                                   ? median(sc[0]) <= 0.5 && median(sc[1]) <= 0.5
                                   : median(sc[0]) >= 0.85 && median(sc[1]) <= 0.5;
        medians_ok = medians_ok && median_ok;
      }
    }
  }
  std::printf("%d of %d pairs (scene x threshold pair) outside the expected ranges; medians %s\n", outside, total,
              medians_ok ? "all within" : "NOT all within");
  return medians_ok ? 0 : 1;
}
