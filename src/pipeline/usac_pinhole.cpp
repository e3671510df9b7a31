// OpenCV's USAC_MAGSAC as the search of a pinhole model (usac_pinhole.h).
#include "pipeline/usac_pinhole.h"

#include <opencv2/calib3d.hpp>

#include <vector>

namespace radmatch {
namespace {

// The options cv::USAC_MAGSAC sets in OpenCV 4.6 (usac.cpp, setParameters), with radmatch's
// confidence, cap and seed: uniform sampling, MAGSAC++ scoring, σ-consensus local optimisation
// on 75 (H) or 50 (F) points, 15 (H) or 10 (F) times.
cv::UsacParams magsac_params(ModelKind kind, double threshold_px, double confidence, int max_iterations,
                             uint64_t seed) {
  cv::UsacParams p;
  p.confidence = confidence;
  p.isParallel = false;
  p.maxIterations = max_iterations;
  p.sampler = cv::SAMPLING_UNIFORM;
  p.score = cv::SCORE_METHOD_MAGSAC;
  p.loMethod = cv::LOCAL_OPTIM_SIGMA;
  p.loSampleSize = kind == ModelKind::H ? 75 : 50;
  p.loIterations = kind == ModelKind::H ? 15 : 10;
  p.threshold = threshold_px;
  p.randomGeneratorState = static_cast<int>(seed % 2147483647u);
  return p;
}

}  // namespace

std::optional<TwoViewModel> usac_pinhole_model(const TwoViewData& d, ModelKind kind, double threshold_px,
                                               double confidence, int max_iterations, uint64_t seed) {
  const int m = kind == ModelKind::H ? 4 : 7;
  if (d.size() < m) return std::nullopt;
  std::vector<cv::Point2d> a, b;
  a.reserve(d.x1.size());
  b.reserve(d.x2.size());
  for (int i = 0; i < d.size(); ++i) {
    a.emplace_back(d.s1 * d.x1[i].x(), d.s1 * d.x1[i].y());
    b.emplace_back(d.s2 * d.x2[i].x(), d.s2 * d.x2[i].y());
  }
  const cv::UsacParams p = magsac_params(kind, threshold_px, confidence, max_iterations, seed);
  cv::Mat mask, found;
  try {
    found = kind == ModelKind::H ? cv::findHomography(a, b, mask, p) : cv::findFundamentalMat(a, b, mask, p);
  } catch (const cv::Exception&) {
    return std::nullopt;  // USAC throws where it finds no model on degenerate input
  }
  if (found.rows != 3 || found.cols != 3) return std::nullopt;
  Eigen::Matrix3d px;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) px(r, c) = found.at<double>(r, c);
  const Eigen::Vector3d s1(d.s1, d.s1, 1.0), s2(d.s2, d.s2, 1.0);
  TwoViewModel model;
  model.M = kind == ModelKind::H ? Eigen::Matrix3d(s2.cwiseInverse().asDiagonal() * px * s1.asDiagonal())
                                 : Eigen::Matrix3d(s2.asDiagonal() * px * s1.asDiagonal());
  const double norm = model.M.norm();
  if (!(norm > 0.0) || !model.M.allFinite()) return std::nullopt;
  model.M /= norm;
  return model;
}

RansacResult<Hypothesis> usac_search(const TwoViewEstimator& est, const TwoViewData& d, ModelKind kind,
                                     const RansacOptions& ro) {
  RansacResult<Hypothesis> r;
  const auto model = usac_pinhole_model(d, kind, ro.threshold, ro.confidence, ro.max_iterations, ro.seed);
  if (!model) {
    r.iterations = ro.max_iterations;
    return r;
  }
  r.model = make_hypothesis(*model, kind);
  r.inliers = inliers_of(est, r.model, ro.threshold);
  r.cost = msac_cost(est, r.model, ro.threshold);
  r.found = !r.inliers.empty();
  const int m = kind == ModelKind::H ? 4 : 7;
  r.iterations = ransac_iterations_needed(static_cast<int>(r.inliers.size()), d.size(), m, ro.confidence,
                                          ro.max_iterations);
  return r;
}

}  // namespace radmatch
