// Issue 4's real-data measurement: the annotated pairs of ../shared/data/real (README there).
// Input: the tentative matches (label 0); ground truth: the annotated points (label ≥ 1).
// For each pair: radmatch's estimate and OpenCV's USAC_MAGSAC (findFundamentalMat /
// findHomography) on the same input, the mean ground-truth error of each in pixels
// (F: symmetric epipolar distance on undistorted points, the mean of the two point–line
// distances; H: symmetric transfer error through the distortion, the mean of both
// directions), and the median time of each over 5 runs.
//   usage: estimate_real [DATA_DIR=<repo>/../shared/data/real [F_THRESHOLD_PX [H_THRESHOLD_PX [DISTORTION]]]]
//   (DISTORTION none|shared|separate overrides the per-pair choice, for comparisons)
#include <opencv2/calib3d.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <vector>

#include "pipeline/estimate_pipeline.h"
#include "real_eval.h"

using namespace radmatch;
using namespace radmatch::bench;
namespace fs = std::filesystem;

int main(int argc, char** argv) {
  const fs::path root = argc > 1 ? fs::path(argv[1]) : fs::path(RADMATCH_SOURCE_DIR) / ".." / "shared" / "data" / "real";
  const std::vector<fs::path> dirs = pair_dirs(root);
  std::printf("%-26s %-4s %5s %4s | %-9s %9s %8s %8s %8s | %9s %8s %8s\n", "pair", "kind", "input", "gt", "model",
              "rm_err_px", "lambda1", "lambda2", "rm_ms", "cv_err_px", "cv_ms", "winner");
  int better = 0, worse = 0, better_dist = 0, n_dist = 0;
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
    if (argc > 2) o.threshold.f_px = std::atof(argv[2]);
    if (argc > 3) o.threshold.h_px = std::atof(argv[3]);
    o.model = kind == ModelKind::F ? ModelRequest::F : ModelRequest::H;
    o.distortion = p.separate ? DistortionMode::Separate : DistortionMode::Shared;
    if (argc > 4) o.distortion = parse_distortion_mode(argv[4]);
    TwoViewEstimate r;
    double rm_ms = 0.0;
    try {
      rm_ms = median_ms([&] { r = estimate_two_view(in, o); });
    } catch (const std::exception& e) {
      std::printf("%-26s skipped: %s\n", p.name.c_str(), e.what());
      continue;
    }
    double rm_err = INFINITY, l1 = NAN, l2 = NAN;
    if (r.found) {
      const auto& m = r.models.at(kind);
      l1 = m.lambda1;
      l2 = m.lambda2;
      rm_err = gt_error(p, m.matrix, l1, l2);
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
    if (distorted) {
      ++n_dist;
      better_dist += rm_err < cv_err;
    }
    std::printf("%-26s %-4s %5zu %4zu | %-9s %9.3f %8.4f %8.4f %8.1f | %9.3f %8.1f %8s\n", p.name.c_str(), p.kind.c_str(),
                p.in1.size(), p.gt1.size(), distortion_mode_name(*o.distortion), rm_err, l1, l2, rm_ms, cv_err, cv_ms, winner);
  }
  std::printf("radmatch lower error on %d pairs, higher on %d; on the distorted copies lower on %d of %d\n", better, worse,
              better_dist, n_dist);
  return 0;
}
