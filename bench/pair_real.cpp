// Issue 5's real-data measurement: `radmatch pair` on the photos of ../shared/data/real
// (clean and distorted copies, README there) against an OpenCV baseline: SIFT, brute-force
// 2-NN with Lowe's ratio 0.8, findFundamentalMat / findHomography with USAC_MAGSAC.
// Accuracy: the mean ground-truth error of each model on the label-1 points (real_eval.h),
// radmatch through the library (match_pair_files, matcher auto, the pair's model kind and
// distortion setting). Speed: each end to end as a process, image decoding included —
// `radmatch pair A B` (auto, --matcher ncc forced, --matcher sift) and the baseline program —
// median of RUNS runs, in one run of this program, and the ratio radmatch / baseline; and the
// same in-process (no process start-up: the pipelines alone, decoding included).
// The baseline is bench/baseline/pair_baseline_opencv.cpp, a program linked to OpenCV only.
// RUNS = 0: accuracy only, issue 19's comparison of guided re-matching: the ground-truth error
// of auto with guided re-matching (the default), of auto without it, and of the SIFT-only path
// (--matcher sift --no-guided), no timing.
// RADMATCH_BENCH_PINHOLE_F / _H in the environment choose the pinhole model's search
// (pinhole_search_env.h), in-process and as --pinhole-search of the timed runs.
//   usage: pair_real [DATA_DIR=<repo>/../shared/data/real [RUNS=5 [ONLY]]]  (ONLY: pairs whose path contains it)
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "pipeline/pair_pipeline.h"
#include "baseline/opencv_baseline.h"
#include "pinhole_search_env.h"
#include "real_eval.h"

using namespace radmatch;
using namespace radmatch::bench;
namespace fs = std::filesystem;

namespace {

fs::path image_in(const fs::path& dir, const char* stem) {
  for (const char* ext : {".png", ".jpg"})
    if (fs::exists(dir / (std::string(stem) + ext))) return dir / (std::string(stem) + ext);
  return {};
}

double median_ms_of(const std::string& command, int runs) {
  std::vector<double> t;
  for (int i = 0; i < runs; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const int rc = std::system((command + " >/dev/null 2>&1").c_str());
    (void)rc;
    t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

}  // namespace

int main(int argc, char** argv) {
  const fs::path root = argc > 1 ? fs::path(argv[1]) : fs::path(RADMATCH_SOURCE_DIR) / ".." / "shared" / "data" / "real";
  const int runs = std::max(0, argc > 2 ? std::atoi(argv[2]) : 5);
  const std::string only = argc > 3 ? argv[3] : "";
  const fs::path self = fs::absolute(argv[0]);
  const fs::path radmatch = self.parent_path() / "radmatch";
  const fs::path baseline = self.parent_path() / "bench_pair_baseline_opencv";
  const fs::path matrix_file = fs::temp_directory_path() / ("pair_real_baseline_" + std::to_string(::getpid()) + ".txt");
  std::printf("%-24s %-4s | %-4s %5s %5s %8s %8s %8s | %8s %8s | %7s %7s %7s %7s %6s %6s %6s | %6s %6s %6s\n", "pair",
              "kind", "mtch", "puta", "inl", "rm_err", "lambda1", "lambda2", "cv_err", "winner", "auto_ms", "ncc_ms",
              "sift_ms", "cv_ms", "r_auto", "r_ncc", "r_sift", "in_rm", "in_cv", "r_in");
  int dist_better = 0, dist_n = 0, clean_ok = 0, clean_n = 0;
  int guided_n = 0, guided_ok = 0, guided_lower = 0, ncc_accepted = 0;  // RUNS = 0
  std::vector<double> r_ncc, r_ncc_forced, r_auto_fallback, r_sift, r_auto_all, ri_ncc, ri_fallback;
  for (const fs::path& dir : pair_dirs(root)) {
    if (!only.empty() && dir.string().find(only) == std::string::npos) continue;
    const Pair p = load(dir);
    const bool distorted = dir.parent_path().filename() == "distorted";
    const bool is_f = p.kind == "F";
    const fs::path a = image_in(dir, "A"), b = image_in(dir, "B");
    if (a.empty() || b.empty()) continue;
    PairOptions o;
    o.guided = true;  // as `radmatch pair`
    o.estimate.model = is_f ? ModelRequest::F : ModelRequest::H;
    o.estimate.distortion = p.separate ? DistortionMode::Separate : DistortionMode::Shared;
    apply_pinhole_search_env(o.estimate);
    double rm_err = INFINITY, l1 = NAN, l2 = NAN;
    std::string used = "-";
    size_t putative = 0;
    int inliers = 0;
    try {
      PairOutcome out = match_pair_files(a.string(), b.string(), o);
      used = matcher_name(out.result.matcher);
      putative = out.result.putative.size();
      if (out.found()) {
        const ModelEstimate& m = out.estimate().models.at(is_f ? ModelKind::F : ModelKind::H);
        l1 = m.lambda1;
        l2 = m.lambda2;
        inliers = m.inliers;
        rm_err = gt_error(p, m.matrix, l1, l2);
      }
    } catch (const std::exception& e) {
      std::printf("%-24s skipped: %s\n", p.name.c_str(), e.what());
      continue;
    }
    if (runs == 0) {
      auto error_with = [&](MatcherKind matcher, bool guided, std::string* used_matcher, int* added) -> double {
        PairOptions q = o;
        q.matcher = matcher;
        q.guided = guided;
        try {
          const PairOutcome out = match_pair_files(a.string(), b.string(), q);
          if (used_matcher) *used_matcher = matcher_name(out.result.matcher);
          if (added) *added = out.result.guided_matches;
          if (!out.found()) return INFINITY;
          const ModelEstimate& m = out.estimate().models.at(is_f ? ModelKind::F : ModelKind::H);
          return gt_error(p, m.matrix, m.lambda1, m.lambda2);
        } catch (const std::exception&) {
          return INFINITY;
        }
      };
      int added = 0;
      std::string plain_used;
      const double e_plain = error_with(MatcherKind::Auto, false, &plain_used, nullptr);
      const double e_sift = error_with(MatcherKind::Sift, false, nullptr, nullptr);
      error_with(MatcherKind::Auto, true, nullptr, &added);
      ++guided_n;
      guided_ok += rm_err <= e_sift * 1.05 + 0.05;
      guided_lower += rm_err < e_sift;
      ncc_accepted += used == "ncc";
      std::printf("%-24s %-4s | %-4s guided %8.3f (+%4d) | auto unguided %-4s %8.3f | sift unguided %8.3f\n",
                  p.name.c_str(), p.kind.c_str(), used.c_str(), rm_err, added, plain_used.c_str(), e_plain, e_sift);
      std::fflush(stdout);
      continue;
    }
    // The baseline's model, from one run of its program.
    fs::remove(matrix_file);
    const int cv_rc = std::system((quoted(baseline) + " " + quoted(a) + " " + quoted(b) + " " + p.kind + " " +
                                   quoted(matrix_file) + " >/dev/null 2>&1").c_str());
    cv::Mat cvm;
    if (cv_rc == 0) {
      std::ifstream in(matrix_file);
      cvm = cv::Mat(3, 3, CV_64F);
      for (int k = 0; k < 9; ++k) in >> cvm.at<double>(k / 3, k % 3);
      if (!in) cvm.release();
    }
    const double cv_err = !cvm.empty() ? gt_error(p, to_normalised(cvm, p, is_f), 0, 0) : INFINITY;
    const char* winner = rm_err < cv_err ? "radmatch" : rm_err > cv_err ? "opencv" : "tie";
    if (distorted) {
      ++dist_n;
      dist_better += rm_err < cv_err;
    } else {
      ++clean_n;
      clean_ok += rm_err <= cv_err;
    }

    const std::string common = " pair " + quoted(a) + " " + quoted(b) + " --model " + p.kind + " --distortion " +
                               (p.separate ? "separate" : "shared") +
                               (std::getenv("RADMATCH_BENCH_PINHOLE_F") || std::getenv("RADMATCH_BENCH_PINHOLE_H")
                                    ? std::string(" --pinhole-search ") + pinhole_search_name(o.estimate.pinhole_search.of(
                                                                               is_f ? ModelKind::F : ModelKind::H,
                                                                               *o.estimate.distortion))
                                    : std::string());
    const double t_auto = median_ms_of(quoted(radmatch) + common, runs);
    const double t_ncc = median_ms_of(quoted(radmatch) + common + " --matcher ncc", runs);
    const double t_sift = median_ms_of(quoted(radmatch) + common + " --matcher sift", runs);
    const double t_cv = median_ms_of(quoted(baseline) + " " + quoted(a) + " " + quoted(b) + " " + p.kind, runs);
    const double ra = t_auto / t_cv, rn = t_ncc / t_cv, rs = t_sift / t_cv;
    // In-process: the pipelines alone.
    const double i_rm = median_ms([&] { match_pair_files(a.string(), b.string(), o); }, runs);
    const double i_cv = median_ms([&] { opencv_baseline(a.string(), b.string(), is_f); }, runs);
    (used == "ncc" ? ri_ncc : ri_fallback).push_back(i_rm / i_cv);
    (used == "ncc" ? r_ncc : r_auto_fallback).push_back(ra);
    r_auto_all.push_back(ra);
    r_sift.push_back(rs);
    r_ncc_forced.push_back(rn);
    std::printf(
        "%-24s %-4s | %-4s %5zu %5d %8.3f %8.4f %8.4f | %8.3f %8s | %7.0f %7.0f %7.0f %7.0f %6.2f %6.2f %6.2f | %6.0f %6.0f "
        "%6.2f\n",
        p.name.c_str(), p.kind.c_str(), used.c_str(), putative, inliers, rm_err, l1, l2, cv_err, winner, t_auto, t_ncc,
        t_sift, t_cv, ra, rn, rs, i_rm, i_cv, i_rm / i_cv);
    std::fflush(stdout);
  }
  fs::remove(matrix_file);
  if (runs == 0) {
    std::printf("guided re-matching: auto's error no worse than the SIFT-only path (5 %% + 0.05 px) on %d of %d pairs, "
                "lower on %d; ncc's model accepted by auto on %d\n",
                guided_ok, guided_n, guided_lower, ncc_accepted);
    return 0;
  }
  std::printf("distorted: radmatch lower error on %d of %d pairs; clean: no worse on %d of %d\n", dist_better, dist_n,
              clean_ok, clean_n);
  std::printf("time ratio radmatch/baseline (median of %d runs each): ncc path (auto, ncc ran) median %.2f over %zu "
              "pairs; auto with sift fallback median %.2f over %zu; auto overall %.2f; --matcher ncc median %.2f over %zu; sift "
              "path median %.2f over %zu\n",
              runs, median(r_ncc), r_ncc.size(), median(r_auto_fallback), r_auto_fallback.size(), median(r_auto_all),
              median(r_ncc_forced), r_ncc_forced.size(), median(r_sift), r_sift.size());
  std::printf("in-process (auto): ncc path median ratio %.2f over %zu pairs; with sift fallback %.2f over %zu\n",
              median(ri_ncc), ri_ncc.size(), median(ri_fallback), ri_fallback.size());
  return 0;
}
