// Issue 4's real-data measurement: the annotated pairs of ../shared/data/real (README there).
// Input: the tentative matches (label 0); ground truth: the annotated points (label ≥ 1).
// For each pair: radmatch's estimate and OpenCV's USAC_MAGSAC (findFundamentalMat /
// findHomography) on the same input, the mean ground-truth error of each in pixels
// (F: symmetric epipolar distance on undistorted points, the mean of the two point–line
// distances; H: symmetric transfer error through the distortion, the mean of both
// directions), and the median time of each over 5 runs (radmatch: 5 seeds, the median error).
// Summary (issue 15's acceptance): the median time ratio radmatch / USAC; clean pairs where
// radmatch is no worse than USAC (within 5 % + 0.05 px); distorted copies under 2 px or within
// 1.5× of radmatch's error on the clean pair. Also the time of the two final refinements alone
// (fl_ms: the pinhole model and the distortion model, refined from the estimate's own result on
// its inliers, as the distortion test compares them), a floor for any search that ends in them,
// and on how many of the 5 seeds the estimate said λ was determined (det), with the count of
// distorted copies that miss the goal while λ is not determined on most seeds.
//   usage: estimate_real [DATA_DIR=<repo>/../shared/data/real [F_THRESHOLD_PX [H_THRESHOLD_PX
//                         [DISTORTION [GENERATORS]]]]]
//   (DISTORTION none|shared|separate overrides the per-pair choice, GENERATORS default|minimal|
//   sampled the hypothesis generator of each family (solvers/registry.h), for comparisons; an
//   argument "-" keeps its default; RADMATCH_BENCH_DEGENSAC=0 in the environment turns DEGENSAC
//   off, EstimateOptions::degeneracy_check, for the comparison; RADMATCH_BENCH_PINHOLE_F / _H
//   choose the pinhole model's search, pinhole_search_env.h; RADMATCH_BENCH_SIGMA=before λ's σ
//   as before issue 37: EstimateOptions::same_camera, no misfit part)
#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/estimate_pipeline.h"
#include "refine/refine.h"
#include "solvers/registry.h"
#include "pinhole_search_env.h"
#include "real_eval.h"

using namespace radmatch;
using namespace radmatch::bench;
namespace fs = std::filesystem;

int main(int argc, char** argv) {
  const fs::path root = argc > 1 && std::string(argv[1]) != "-" ? fs::path(argv[1]) : fs::path(RADMATCH_SOURCE_DIR) / ".." / "shared" / "data" / "real";
  const std::vector<fs::path> dirs = pair_dirs(root);
  std::printf("%-26s %-4s %5s %4s | %-9s %9s %8s %8s %3s %8s %6s | %9s %8s %8s\n", "pair", "kind", "input", "gt", "model",
              "rm_err_px", "lambda1", "lambda2", "det", "rm_ms", "fl_ms", "cv_err_px", "cv_ms", "winner");
  int better = 0, worse = 0, better_dist = 0, n_dist = 0;
  auto given = [&](int i) { return argc > i && std::string(argv[i]) != "-"; };
  const std::string generators = given(5) ? argv[5] : "default";
  std::vector<double> time_ratios, floor_ratios;
  std::map<std::string, double> clean_error;  // radmatch's, by pair name
  int clean_n = 0, clean_ok = 0, dist_ok = 0, dist_missed_undetermined = 0;
  for (const auto& dir : dirs) {
    const Pair p = load(dir);
    const bool distorted = dir.parent_path().filename() == "distorted";
    const ModelKind kind = p.kind == "F" ? ModelKind::F : ModelKind::H;
    EstimateInput in;
    auto info = [](const DivisionCamera& c) {
      ImageInfo i;
      i.width = c.width;
      i.height = c.height;
      i.center = c.center;
      i.scale = c.scale;
      return i;
    };
    in.image1 = info(p.cam1);
    in.image2 = info(p.cam2);
    in.x1 = p.in1;
    in.x2 = p.in2;
    EstimateOptions o;
    if (const char* dg = std::getenv("RADMATCH_BENCH_DEGENSAC")) o.degeneracy_check = std::string(dg) != "0";
    apply_pinhole_search_env(o);
    if (given(2)) o.threshold.f_px = std::atof(argv[2]);
    if (given(3)) o.threshold.h_px = std::atof(argv[3]);
    o.model = kind == ModelKind::F ? ModelRequest::F : ModelRequest::H;
    o.distortion = p.separate ? DistortionMode::Separate : DistortionMode::Shared;
    if (given(4)) o.distortion = parse_distortion_mode(argv[4]);
    // RADMATCH_BENCH_SIGMA=before: λ's σ as before issue 37 (one centre for both images, no
    // misfit part), for the comparison.
    if (const char* e = std::getenv("RADMATCH_BENCH_SIGMA"); e && std::string(e) == "before") {
      o.same_camera = true;
      o.misfit_sigma = false;
    }
    if (generators != "default" && *o.distortion != DistortionMode::None) {
      for (const SolverInfo& s : all_solvers())
        if (s.kind == kind && s.distortion == *o.distortion && s.sampled_lambda == (generators == "sampled")) {
          o.solver = s.name;
          break;
        }
    }
    // Five RANSAC seeds (RADMATCH_BENCH_SEEDS=N for more): the error, λ and time reported are the
    // medians over the seeds (one seed alone decides too much on the low-inlier pairs).
    const char* seeds_env = std::getenv("RADMATCH_BENCH_SEEDS");
    const uint64_t seeds = seeds_env ? std::max(1, std::atoi(seeds_env)) : 5;
    std::vector<double> errs, times, lam1, lam2;
    int determined = 0;  // seeds whose estimate says λ is determined
    std::optional<TwoViewEstimate> first;  // seed 0's, for the refinement floor
    try {
      for (uint64_t seed = 0; seed < seeds; ++seed) {
        o.ransac.seed = seed;
        TwoViewEstimate r;
        times.push_back(median_ms([&] { r = estimate_two_view(in, o); }, 1));
        if (seed == 0) first = r;
        if (!r.found) {
          errs.push_back(INFINITY);
          continue;
        }
        const auto& m = r.models.at(kind);
        lam1.push_back(m.lambda1);
        lam2.push_back(m.lambda2);
        determined += m.lambda_certainty.determined;
        errs.push_back(gt_error(p, m.matrix, m.lambda1, m.lambda2));
      }
    } catch (const std::exception& e) {
      std::printf("%-26s skipped: %s\n", p.name.c_str(), e.what());
      continue;
    }
    auto median_of = [](std::vector<double> v) {
      if (v.empty()) return static_cast<double>(NAN);
      std::sort(v.begin(), v.end());
      return v[v.size() / 2];
    };
    const double rm_err = median_of(errs), rm_ms = median_of(times), l1 = median_of(lam1), l2 = median_of(lam2);
    double floor_ms = NAN;
    if (first && first->found) {
      const ModelEstimate& m = first->models.at(kind);
      const TwoViewData data = normalised_data(in);
      TwoViewModel model;
      model.M = m.matrix;
      model.lambda1 = m.lambda1;
      model.lambda2 = m.lambda2;
      TwoViewModel pinhole = model;
      pinhole.lambda1 = pinhole.lambda2 = 0.0;
      RefineOptions with = RefineOptions::for_family(kind, *o.distortion, m.threshold_px, o.lambda_range,
                                                     o.refinement.max_iterations);
      with.lambda_sigma = true;
      const RefineOptions without = RefineOptions::for_family(kind, DistortionMode::None, m.threshold_px,
                                                              o.lambda_range, o.refinement.max_iterations);
      floor_ms = median_ms([&] {
        refine_model(pinhole, data, m.inlier_indices, without);
        if (*o.distortion != DistortionMode::None) refine_model(model, data, m.inlier_indices, with);
      });
    }
    std::vector<cv::Point2f> a, b;
    for (size_t i = 0; i < p.in1.size(); ++i) {
      a.emplace_back(static_cast<float>(p.in1[i].x()), static_cast<float>(p.in1[i].y()));
      b.emplace_back(static_cast<float>(p.in2[i].x()), static_cast<float>(p.in2[i].y()));
    }
    cv::Mat cvm;
    const double cv_ms = median_ms([&] {
      cvm = kind == ModelKind::F ? cv::findFundamentalMat(a, b, cv::USAC_MAGSAC, o.threshold.f_px, 0.999, 10000)
                                 : cv::findHomography(a, b, cv::USAC_MAGSAC, o.threshold.h_px, cv::noArray(), 10000, 0.999);
    });
    const double cv_err = cvm.rows == 3 && cvm.cols == 3 ? gt_error(p, to_normalised(cvm, p, kind == ModelKind::F), 0, 0) : INFINITY;
    const char* winner = rm_err < cv_err ? "radmatch" : rm_err > cv_err ? "opencv" : "tie";
    better += rm_err < cv_err;
    worse += rm_err > cv_err;
    time_ratios.push_back(rm_ms / std::max(cv_ms, 1e-3));
    if (std::isfinite(floor_ms)) floor_ratios.push_back(floor_ms / std::max(cv_ms, 1e-3));
    const std::string base = p.name.substr(0, p.name.find('_'));
    if (distorted) {
      ++n_dist;
      better_dist += rm_err < cv_err;
      const auto c = clean_error.find(base);
      const bool ok = rm_err < 2.0 || (c != clean_error.end() && rm_err <= 1.5 * c->second);
      dist_ok += ok;
      dist_missed_undetermined += !ok && 2 * determined < static_cast<int>(errs.size());
    } else {
      clean_error[base] = rm_err;
      ++clean_n;
      clean_ok += rm_err <= 1.05 * cv_err + 0.05;
    }
    std::printf("%-26s %-4s %5zu %4zu | %-9s %9.3f %8.4f %8.4f %1d/%1zu %8.1f %6.2f | %9.3f %8.1f %8s\n",
                p.name.c_str(), p.kind.c_str(), p.in1.size(), p.gt1.size(), distortion_mode_name(*o.distortion), rm_err, l1,
                l2, determined, errs.size(), rm_ms, floor_ms, cv_err, cv_ms, winner);
  }
  std::printf("radmatch lower error on %d pairs, higher on %d; on the distorted copies lower on %d of %d\n", better, worse,
              better_dist, n_dist);
  std::sort(time_ratios.begin(), time_ratios.end());
  std::sort(floor_ratios.begin(), floor_ratios.end());
  std::printf("the two final refinements alone / USAC: median %.2f\n",
              floor_ratios.empty() ? NAN : floor_ratios[floor_ratios.size() / 2]);
  std::printf("generators %s: median time radmatch / USAC %.2f; clean pairs no worse than USAC (5 %% + 0.05 px) %d of %d; "
              "distorted < 2 px or within 1.5x of clean %d of %d\n",
              generators.c_str(), time_ratios.empty() ? NAN : time_ratios[time_ratios.size() / 2], clean_ok, clean_n,
              dist_ok, n_dist);
  std::printf("distorted copies missing that goal with lambda not determined on most seeds: %d of %d\n",
              dist_missed_undetermined, n_dist - dist_ok);
  return 0;
}
