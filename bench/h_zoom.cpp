// Issue 38 item 3: homographies of a zoom. data-synth rotation scenes with camera 2's focal
// length 1, 2, 4 and 6 times camera 1's (1000×1000, 300 correspondences, 30 % outliers,
// σ 0.5 px), pinhole (λ 0) and barrel (shared λ −0.2), H estimated by estimate_two_view at the
// default 3 px threshold. Per configuration, medians over the seeds: the recall of the true
// inliers, the precision, and the model's error against the truth (RMS over the true inliers
// of |T(x1) − T_true(x1)|, pixels of image 2: the transfer of the same observed points through
// the estimated and the true model). On the pinhole scenes OpenCV's USAC_MAGSAC
// (cv::findHomography, 3 px) on the same correspondences is the baseline.
// A measurement: exits 0 whatever the numbers.
//   usage: h_zoom [SEEDS=30]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <opencv2/calib3d.hpp>

#include "data-synth/synth.h"
#include "geometry/pixel_error.h"
#include "pipeline/estimate_pipeline.h"
#include "synth_input.h"

using namespace radmatch;

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct Scores {
  std::vector<double> recall, precision, error;
  int failed = 0;
};

// Recall and precision of `found` (a flag per correspondence) against the scene's inliers.
void score_inliers(const synth::Scene& s, const std::vector<bool>& found, Scores* out) {
  int tp = 0, truth = 0, claimed = 0;
  for (size_t i = 0; i < s.matches.size(); ++i) {
    truth += s.matches[i].inlier;
    claimed += found[i];
    tp += found[i] && s.matches[i].inlier;
  }
  out->recall.push_back(truth ? static_cast<double>(tp) / truth : NAN);
  out->precision.push_back(claimed ? static_cast<double>(tp) / claimed : NAN);
}

// The true model's transfer of pixel x1 into image 2, in pixels; false outside its domain.
bool true_transfer(const synth::SceneTruth& t, const Eigen::Vector2d& x1, Eigen::Vector2d* x2) {
  Eigen::Vector2d y;
  if (!pixel_error_detail::transfer<double>(*t.H, t.cam1.normalize(x1), t.params.lambda1, t.params.lambda2, &y))
    return false;
  *x2 = t.cam2.denormalize(y);
  return true;
}

template <typename Predict>
double model_error(const synth::Scene& s, Predict predict) {
  double sum = 0.0;
  int n = 0;
  for (const auto& m : s.matches) {
    Eigen::Vector2d a, b;
    if (!m.inlier || !true_transfer(s.truth, m.x1, &a)) continue;
    if (!predict(m.x1, &b)) return INFINITY;
    sum += (a - b).squaredNorm();
    ++n;
  }
  return n ? std::sqrt(sum / n) : NAN;
}

void radmatch_run(const synth::Scene& s, Scores* out) {
  EstimateOptions o;
  o.model = ModelRequest::H;
  o.distortion = s.truth.params.lambda1 == 0.0 ? DistortionMode::None : DistortionMode::Shared;
  o.ransac.seed = s.truth.params.seed;
  const TwoViewEstimate r = estimate_two_view(estimate_input_of(s), o);
  if (!r.found || !r.models.count(ModelKind::H)) {
    ++out->failed;
    return;
  }
  const ModelEstimate& m = r.models.at(ModelKind::H);
  std::vector<bool> found(s.matches.size(), false);
  for (int i : m.inlier_indices) found[i] = true;
  score_inliers(s, found, out);
  out->error.push_back(model_error(s, [&](const Eigen::Vector2d& x1, Eigen::Vector2d* x2) {
    Eigen::Vector2d y;
    if (!pixel_error_detail::transfer<double>(m.matrix, s.truth.cam1.normalize(x1), m.lambda1, m.lambda2, &y))
      return false;
    *x2 = s.truth.cam2.denormalize(y);
    return true;
  }));
}

void usac_run(const synth::Scene& s, Scores* out) {
  std::vector<cv::Point2f> a, b;
  for (const auto& m : s.matches) {
    a.emplace_back(static_cast<float>(m.x1.x()), static_cast<float>(m.x1.y()));
    b.emplace_back(static_cast<float>(m.x2.x()), static_cast<float>(m.x2.y()));
  }
  cv::setRNGSeed(static_cast<int>(s.truth.params.seed));
  std::vector<unsigned char> mask;
  const cv::Mat H = cv::findHomography(a, b, cv::USAC_MAGSAC, 3.0, mask);
  if (H.empty()) {
    ++out->failed;
    return;
  }
  std::vector<bool> found(s.matches.size());
  for (size_t i = 0; i < found.size(); ++i) found[i] = mask[i] != 0;
  score_inliers(s, found, out);
  Eigen::Matrix3d He;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) He(r, c) = H.at<double>(r, c);
  out->error.push_back(model_error(s, [&](const Eigen::Vector2d& x1, Eigen::Vector2d* x2) {
    const Eigen::Vector3d q = He * x1.homogeneous();
    if (!(std::abs(q.z()) > 1e-12)) return false;
    *x2 = q.hnormalized();
    return true;
  }));
}

void print(const char* who, double zoom, double lambda, const Scores& s) {
  std::printf("%-9s %5.1f %6.2f | %7.3f %9.3f %9.3f %6d\n", who, zoom, lambda, median(s.recall), median(s.precision),
              median(s.error), s.failed);
}

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::max(1, std::atoi(argv[1])) : 30;
  std::printf("rotation scenes 1000x1000, 300 correspondences, 30%% outliers, sigma 0.5 px, H at 3 px, %d seeds\n",
              seeds);
  std::printf("%-9s %5s %6s | %7s %9s %9s %6s\n", "estimator", "zoom", "lambda", "recall", "precision", "error_px",
              "failed");
  for (double lambda : {0.0, -0.2}) {
    for (double zoom : {1.0, 2.0, 4.0, 6.0}) {
      Scores rm, cv;
      for (int seed = 1; seed <= seeds; ++seed) {
        synth::SceneParams p;
        p.scene = synth::SceneType::Rotation;
        p.lambda1 = p.lambda2 = lambda;
        p.noise_px = 0.5;
        p.outlier_fraction = 0.3;
        p.n = 300;
        p.zoom = zoom;
        p.seed = static_cast<uint64_t>(seed);
        const synth::Scene s = synth::generate(p);
        radmatch_run(s, &rm);
        if (lambda == 0.0) usac_run(s, &cv);
      }
      print("radmatch", zoom, lambda, rm);
      if (lambda == 0.0) print("usac", zoom, lambda, cv);
    }
  }
  return 0;
}
