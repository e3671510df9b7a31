// PROSAC against uniform sampling (issue 15 item 2).
//
// Synthetic: data-synth scenes (F on a general scene, H on a plane, shared λ = −0.2, 0.5 px
// noise, 500 matches) at 50 % and 80 % outliers, with scores = inlier-correlated noise
// (N(0.6, 0.2) for inliers, N(0.4, 0.2) for outliers); per case and sampling over 10 seeds:
// RANSAC's iterations, the iteration that drew the best model's sample (found_at), the
// estimate's time (estimate_two_view, model F or H) and the share of the true inliers found.
//
// Real: `radmatch pair`'s matcher (match_pair_files, matcher auto) on the 11 clean pairs of
// ../shared/data/real, then the estimate on the same putative matches with their scores
// (PROSAC, as `pair` does) and without (uniform), 5 seeds each: median time, iterations, and
// the ground-truth error (bench/real_eval.h), median over the seeds.
//
// Usage: bench_prosac [ROOT of the real data] [seeds]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "data-synth/synth.h"
#include "pipeline/estimate_pipeline.h"
#include "pipeline/pair_pipeline.h"
#include "real_eval.h"

using namespace radmatch;
using namespace radmatch::bench;
namespace fs = std::filesystem;

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / v.size();
}

void synthetic(int seeds) {
  std::printf("synthetic: 500 matches, shared lambda -0.2, scores N(0.6|0.4, 0.2); mean (median) over %d seeds\n", seeds);
  std::printf("%-5s %-8s %-8s | %10s %10s %10s %10s | %6s\n", "model", "outliers", "sampling", "iterations", "found_at",
              "ms", "median_ms", "recall");
  for (const ModelKind kind : {ModelKind::F, ModelKind::H})
    for (const double outliers : {0.5, 0.8})
      for (const bool prosac : {false, true}) {
        std::vector<double> its, found, ms, recall;
        for (int seed = 1; seed <= seeds; ++seed) {
          synth::SceneParams p;
          p.scene = kind == ModelKind::F ? synth::SceneType::General : synth::SceneType::Plane;
          p.lambda1 = p.lambda2 = -0.2;
          p.noise_px = 0.5;
          p.outlier_fraction = outliers;
          p.n = 500;
          p.seed = seed;
          const synth::Scene scene = synth::generate(p);
          EstimateInput in;
          static_cast<ImageFrame&>(in.image1) = ImageFrame::for_image(p.width1, p.height1);
          static_cast<ImageFrame&>(in.image2) = ImageFrame::for_image(p.width2, p.height2);
          std::mt19937_64 rng(seed + 100);
          std::normal_distribution<double> g(0.0, 0.2);
          int true_inliers = 0;
          for (const auto& c : scene.matches) {
            in.x1.push_back(c.x1);
            in.x2.push_back(c.x2);
            in.scores.push_back((c.inlier ? 0.6 : 0.4) + g(rng));
            true_inliers += c.inlier;
          }
          if (!prosac) in.scores.clear();
          EstimateOptions o;
          o.model = kind == ModelKind::F ? ModelRequest::F : ModelRequest::H;
          o.ransac.seed = seed;
          const auto t0 = std::chrono::steady_clock::now();
          const TwoViewEstimate e = estimate_two_view(in, o);
          ms.push_back(ms_since(t0));
          // found_at: estimate_family on the same normalised data, the same options.
          const TwoViewData d = normalised_data(in);
          EstimateOptions fo = o;
          fo.refinement.enabled = false;
          const FamilyResult fr = estimate_family(d, {}, kind, DistortionMode::Shared, fo,
                                                  quality_order(in.scores, o.ransac.seed));
          found.push_back(fr.found_at);
          const ModelEstimate* m = e.model(kind);
          its.push_back(m ? m->iterations : fr.iterations);
          int hit = 0;
          if (m)
            for (int i : m->inlier_indices) hit += scene.matches[i].inlier;
          recall.push_back(static_cast<double>(hit) / true_inliers);
        }
        std::printf("%-5s %-8.0f %-8s | %10.0f %10.0f %10.1f %10.1f | %6.3f\n", model_kind_name(kind), 100 * outliers,
                    prosac ? "prosac" : "uniform", mean(its), mean(found), mean(ms), median(ms), mean(recall));
      }
}

fs::path image_in(const fs::path& dir, const char* stem) {
  for (const char* ext : {".png", ".jpg"})
    if (fs::exists(dir / (std::string(stem) + ext))) return dir / (std::string(stem) + ext);
  return {};
}

void real(const fs::path& root, int seeds) {
  std::printf("\nreal clean pairs: pair's putative matches, estimate with scores (prosac) and without (uniform), "
              "median over %d seeds\n", seeds);
  std::printf("%-16s %-4s %-4s %5s | %8s %8s %8s | %8s %8s %8s\n", "pair", "kind", "mtch", "puta", "uni_ms", "uni_it",
              "uni_err", "pro_ms", "pro_it", "pro_err");
  double sum_u = 0, sum_p = 0;
  std::vector<double> err_ratio;
  for (const auto& e : fs::directory_iterator(root / "clean")) {
    const fs::path dir = e.path();
    if (!fs::exists(dir / "pts.txt")) continue;
    const Pair p = load(dir);
    const fs::path a = image_in(dir, "A"), b = image_in(dir, "B");
    if (a.empty() || b.empty()) continue;
    const bool is_f = p.kind == "F";
    PairOptions po;
    po.estimate.model = is_f ? ModelRequest::F : ModelRequest::H;
    po.estimate.distortion = p.separate ? DistortionMode::Separate : DistortionMode::Shared;
    PairOutcome out;
    try {
      out = match_pair_files(a.string(), b.string(), po);
    } catch (const std::exception& ex) {
      std::printf("%-16s skipped: %s\n", p.name.c_str(), ex.what());
      continue;
    }
    EstimateInput in;
    in.image1 = out.estimate().images.at(0);
    in.image2 = out.estimate().images.at(1);
    for (const auto& m : out.result.putative) {
      in.x1.push_back(out.result.k1[m.i1].px);
      in.x2.push_back(out.result.k2[m.i2].px + Eigen::Vector2d(m.dx2, m.dy2));
      in.scores.push_back(m.score);
    }
    double row[2][3];
    for (const bool prosac : {false, true}) {
      EstimateInput input = in;
      if (!prosac) input.scores.clear();
      std::vector<double> ms, its, errs;
      for (int seed = 1; seed <= seeds; ++seed) {
        EstimateOptions o = po.estimate;
        o.ransac.seed = seed;
        const auto t0 = std::chrono::steady_clock::now();
        const TwoViewEstimate est = estimate_two_view(input, o);
        ms.push_back(ms_since(t0));
        const ModelEstimate* m = est.model(is_f ? ModelKind::F : ModelKind::H);
        its.push_back(m ? m->iterations : NAN);
        errs.push_back(m ? gt_error(p, m->matrix, m->lambda1, m->lambda2) : INFINITY);
      }
      row[prosac][0] = median(ms);
      row[prosac][1] = median(its);
      row[prosac][2] = median(errs);
    }
    sum_u += row[0][0];
    sum_p += row[1][0];
    err_ratio.push_back(row[1][2] / row[0][2]);
    std::printf("%-16s %-4s %-4s %5zu | %8.1f %8.0f %8.2f | %8.1f %8.0f %8.2f\n", p.name.c_str(), p.kind.c_str(),
                matcher_name(out.result.matcher), out.result.putative.size(), row[0][0], row[0][1], row[0][2],
                row[1][0], row[1][1], row[1][2]);
  }
  std::printf("sum of median times: uniform %.1f ms, prosac %.1f ms; median error ratio prosac/uniform %.3f\n", sum_u,
              sum_p, median(err_ratio));
}

}  // namespace

int main(int argc, char** argv) {
  const fs::path root = argc > 1 ? fs::path(argv[1]) : fs::path(RADMATCH_SOURCE_DIR) / ".." / "shared" / "data" / "real";
  const int seeds = std::max(1, argc > 2 ? std::atoi(argv[2]) : 10);
  synthetic(seeds);
  if (fs::exists(root / "clean")) real(root, std::max(1, seeds / 2));
  return 0;
}
