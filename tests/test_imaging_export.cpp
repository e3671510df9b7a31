// Exports of the division model to OpenCV (Brown–Conrady k1..k3) and COLMAP, checked against
// OpenCV's own projection; and the folder-λ consensus that `undistort --estimate` builds on.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <cmath>
#include <random>
#include <sstream>

#include "pipeline/folder_lambda.h"
#include "imaging/lens_export.h"

using namespace radmatch;
using namespace radmatch::imaging;

namespace {

cv::Mat opencv_coefficients(const BrownConradyFit& fit) {
  return fit.rational() ? cv::Mat((cv::Mat_<double>(1, 8) << fit.k1, fit.k2, 0, 0, fit.k3, fit.k4, fit.k5, fit.k6))
                        : cv::Mat((cv::Mat_<double>(1, 5) << fit.k1, fit.k2, 0, 0, fit.k3));
}

// The worst error of OpenCV's undistortPoints, with the fitted K and D and enough iterations
// for strong distortion, over a grid of distorted pixels: its ideal point taken back through
// the division model, against the pixel (in distorted pixels, as every error of radmatch;
// the ideal image magnifies the periphery by up to 2.6× at λ = −0.4).
double opencv_undistort_max(const DivisionCamera& cam, const BrownConradyFit& fit) {
  std::vector<cv::Point2d> distorted, ideal;
  for (int y = 3; y < cam.height; y += 37)
    for (int x = 5; x < cam.width; x += 41) {
      const auto u = cam.undistort_px(Eigen::Vector2d(x, y));
      if (!u) continue;
      distorted.emplace_back(x, y);
      ideal.emplace_back(u->x(), u->y());
    }
  const cv::Mat K = (cv::Mat_<double>(3, 3) << fit.focal_px, 0, cam.center.x(), 0, fit.focal_px, cam.center.y(), 0, 0, 1);
  std::vector<cv::Point2d> out;
  cv::undistortPoints(distorted, out, K, opencv_coefficients(fit), cv::noArray(), K,
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 500, 1e-12));
  double worst = 0;
  for (size_t i = 0; i < out.size(); ++i) {
    const auto back = cam.distort_px(Eigen::Vector2d(out[i].x, out[i].y));
    worst = std::max(worst, back ? (*back - Eigen::Vector2d(distorted[i].x, distorted[i].y)).norm() : 1e9);
  }
  return worst;
}

// RMS over a grid (different from the fit's) of |OpenCV's distortion of the ideal point − the
// distorted pixel| with the fitted K and D: the fit in OpenCV's own convention.
double opencv_rms(const DivisionCamera& cam, const BrownConradyFit& fit) {
  std::vector<cv::Point3d> rays;
  std::vector<cv::Point2d> truth;
  for (int y = 3; y < cam.height; y += 37)
    for (int x = 5; x < cam.width; x += 41) {
      const auto ideal = cam.undistort_px(Eigen::Vector2d(x, y));
      if (!ideal) continue;
      rays.emplace_back((ideal->x() - cam.center.x()) / fit.focal_px, (ideal->y() - cam.center.y()) / fit.focal_px, 1.0);
      truth.emplace_back(x, y);
    }
  const cv::Mat K = (cv::Mat_<double>(3, 3) << fit.focal_px, 0, cam.center.x(), 0, fit.focal_px, cam.center.y(), 0, 0, 1);
  const cv::Mat D = opencv_coefficients(fit);
  std::vector<cv::Point2d> projected;
  cv::projectPoints(rays, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, projected);
  double sum = 0;
  for (size_t i = 0; i < truth.size(); ++i) sum += std::pow(cv::norm(projected[i] - truth[i]), 2);
  return std::sqrt(sum / truth.size());
}

}  // namespace

TEST(LensExport, BrownConradyFitMatchesTheDivisionModelInOpenCVsConvention) {
  // A polynomial in the ideal radius follows the division model well for moderate λ; strong
  // barrel (ideal radii growing fast towards the corners) is harder: 1200×900, bound in px.
  const std::pair<double, double> cases[] = {{-0.2, 1.0}, {-0.1, 0.1}, {0.1, 0.1}};
  for (const auto& [lambda, bound] : cases) {
    const DivisionCamera cam = DivisionCamera::for_image(1200, 900, lambda);
    const BrownConradyFit fit = fit_brown_conrady(cam, cam.scale, 3);
    EXPECT_LT(fit.rms_px, bound) << lambda;
    EXPECT_GE(fit.max_px, fit.rms_px);
    EXPECT_GT(fit.samples, 10000);
    // The sign follows the distortion: barrel has k1 < 0.
    EXPECT_EQ(fit.k1 < 0, lambda < 0);
    // OpenCV's projection with the exported K and D reproduces the division model as well as
    // the fit says (an independent grid, so within a margin).
    const double cv_rms = opencv_rms(cam, fit);
    EXPECT_LT(cv_rms, 1.5 * fit.rms_px + 1e-3) << lambda;
    EXPECT_GT(cv_rms, 0.5 * fit.rms_px - 1e-3) << lambda;
  }
}

// OpenCV's rational model carries the division model over the whole image where the
// polynomial cannot: fit RMS ≤ 0.01 px for λ in [−0.4, 0.1] at 1200×900 and 4000×3000, as
// OpenCV's own projectPoints and undistortPoints confirm.
TEST(LensExport, RationalFitReproducesTheDivisionModelInOpenCV) {
  for (const auto& [w, h] : {std::pair{1200, 900}, std::pair{4000, 3000}})
    for (double lambda : {-0.4, -0.3, -0.2, -0.1, -0.05, 0.05, 0.1}) {
      const DivisionCamera cam = DivisionCamera::for_image(w, h, lambda);
      const BrownConradyFit fit = fit_brown_conrady(cam, cam.scale, 6);
      ASSERT_TRUE(fit.rational());
      EXPECT_LE(fit.rms_px, 0.01) << w << "x" << h << " lambda " << lambda;
      EXPECT_LT(fit.max_px, 0.25) << w << "x" << h << " lambda " << lambda;  // the corners at λ = −0.4
      EXPECT_LT(opencv_rms(cam, fit), 0.02) << w << "x" << h << " lambda " << lambda;
      // OpenCV's reader reproduces the fit the file reports (its own iteration adds a little).
      EXPECT_LT(opencv_undistort_max(cam, fit), 1.5 * fit.max_px + 0.01) << w << "x" << h << " lambda " << lambda;
      if (lambda == -0.3) {
        const BrownConradyFit poly = fit_brown_conrady(cam, cam.scale, 3);
        EXPECT_GT(poly.rms_px, 100 * fit.rms_px);  // what the rational model buys
      }
    }
}

TEST(LensExport, StrongerDistortionFitsWorseMoreCoefficientsBetterAndZeroIsExact) {
  double previous = 0;
  for (double lambda : {-0.05, -0.15, -0.25, -0.35}) {
    const DivisionCamera c = DivisionCamera::for_image(1000, 750, lambda);
    const double rms = fit_brown_conrady(c, c.scale, 3).rms_px;
    EXPECT_GT(rms, previous) << lambda;
    previous = rms;
  }
  const DivisionCamera cam = DivisionCamera::for_image(1000, 750, -0.3);
  const BrownConradyFit two = fit_brown_conrady(cam, cam.scale, 2), three = fit_brown_conrady(cam, cam.scale, 3);
  EXPECT_EQ(two.k3, 0.0);
  EXPECT_LT(three.rms_px, two.rms_px);
  const BrownConradyFit none = fit_brown_conrady(DivisionCamera::for_image(1000, 750, 0.0), 500, 3);
  EXPECT_NEAR(none.k1, 0.0, 1e-12);
  EXPECT_LT(none.rms_px, 1e-9);
}

// k_j belongs to its focal length: f → a·f scales k_j by a^(2j) and leaves the fit's error alone.
TEST(LensExport, CoefficientsScaleWithTheFocalLength) {
  const DivisionCamera cam = DivisionCamera::for_image(800, 600, -0.2);
  const BrownConradyFit a = fit_brown_conrady(cam, 400, 3), b = fit_brown_conrady(cam, 800, 3);
  EXPECT_NEAR(b.k1, a.k1 * 4, 1e-9 * std::abs(b.k1) + 1e-12);
  EXPECT_NEAR(b.k2, a.k2 * 16, 1e-7 * std::abs(b.k2) + 1e-12);
  EXPECT_NEAR(b.k3, a.k3 * 64, 1e-6 * std::abs(b.k3) + 1e-12);
  EXPECT_NEAR(a.rms_px, b.rms_px, 1e-9);
  EXPECT_LT(opencv_rms(cam, b), 1.5 * b.rms_px + 1e-3);
}

TEST(LensExport, OpenCVYamlReadsBackWithFileStorage) {
  const DivisionCamera cam = DivisionCamera::for_image(640, 480, -0.2, Eigen::Vector2d(300, 250));
  const BrownConradyFit fit = fit_brown_conrady(cam, cam.scale, 3);
  const std::string text = opencv_yaml(cam, fit, true);
  EXPECT_NE(text.find("NOMINAL"), std::string::npos);
  cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  ASSERT_TRUE(fs.isOpened());
  cv::Mat K, D;
  fs["camera_matrix"] >> K;
  fs["distortion_coefficients"] >> D;
  EXPECT_EQ(static_cast<int>(fs["image_width"]), 640);
  EXPECT_EQ(static_cast<int>(fs["focal_is_nominal"]), 1);
  EXPECT_DOUBLE_EQ(K.at<double>(0, 0), 320.0);
  EXPECT_DOUBLE_EQ(K.at<double>(0, 2), 300.0);
  EXPECT_DOUBLE_EQ(K.at<double>(1, 2), 250.0);
  EXPECT_DOUBLE_EQ(D.at<double>(0, 0), fit.k1);
  EXPECT_DOUBLE_EQ(D.at<double>(0, 4), fit.k3);
  EXPECT_DOUBLE_EQ(static_cast<double>(fs["fit_rms_px"]), fit.rms_px);
}

TEST(LensExport, ColmapLineUsesColmapsPixelOrigin) {
  const DivisionCamera cam = DivisionCamera::for_image(640, 480, -0.2);
  const BrownConradyFit fit = fit_brown_conrady(cam, 700, 2);
  for (const std::string model : {"RADIAL", "OPENCV"}) {
    const std::string text = colmap_cameras_txt(cam, fit, false, model);
    std::istringstream in(text);
    std::string line, data;
    while (std::getline(in, line))
      if (!line.empty() && line[0] != '#') data = line;
    std::istringstream fields(data);
    int id = 0, w = 0, h = 0;
    std::string m;
    fields >> id >> m >> w >> h;
    EXPECT_EQ(m, model);
    EXPECT_EQ(w, 640);
    EXPECT_EQ(h, 480);
    std::vector<double> p;
    for (double v; fields >> v;) p.push_back(v);
    if (model == "RADIAL") {
      ASSERT_EQ(p.size(), 5u);
      EXPECT_DOUBLE_EQ(p[0], 700);
      EXPECT_DOUBLE_EQ(p[1], 320.0);  // (W − 1)/2 + 0.5
      EXPECT_DOUBLE_EQ(p[2], 240.0);
      EXPECT_NEAR(p[3], fit.k1, 1e-9 * std::abs(fit.k1));
    } else {
      ASSERT_EQ(p.size(), 8u);
      EXPECT_DOUBLE_EQ(p[2], 320.0);
      EXPECT_EQ(p[6], 0.0);
      EXPECT_EQ(p[7], 0.0);
    }
  }
}

TEST(FolderLambda, NeighbourPairsAreSpreadAndDistinct) {
  EXPECT_TRUE(neighbour_pairs(1, 10).empty());
  EXPECT_EQ(neighbour_pairs(4, 10), (std::vector<std::pair<int, int>>{{0, 1}, {1, 2}, {2, 3}}));
  EXPECT_EQ(spaced_pairs(4, 2, 10), (std::vector<std::pair<int, int>>{{0, 2}, {1, 3}}));
  const auto p = neighbour_pairs(1001, 10);
  ASSERT_EQ(p.size(), 10u);
  EXPECT_EQ(p.front().first, 0);
  EXPECT_GE(p.back().first, 800);
  for (size_t i = 1; i < p.size(); ++i) EXPECT_GT(p[i].first, p[i - 1].first);
}

// Pairs that failed or fooled the estimator are outvoted; the spread reflects the agreeing pairs.
TEST(FolderLambda, KernelVotingFindsTheConsensus) {
  std::vector<std::string> images;
  for (int i = 0; i < 41; ++i) images.push_back("img" + std::to_string(i) + ".jpg");
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.003);
  std::uniform_real_distribution<double> wild(-1.5, 0.8);
  int calls = 0;
  auto estimator = [&](const std::string& a, const std::string& b) -> std::optional<PairLambda> {
    ++calls;
    EXPECT_NE(a, b);
    if (calls % 5 == 0) return std::nullopt;                       // the pair failed
    if (calls % 5 == 1) return PairLambda{wild(rng), 0.003};       // the pair fooled the estimator
    return PairLambda{-0.18 + noise(rng), 0.003};
  };
  FolderLambdaOptions o;
  o.max_pairs = 40;
  const auto r = estimate_folder_lambda(images, estimator, o);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->pairs_tried, 40);  // the neighbours agreed: no pairs further apart
  EXPECT_EQ(r->max_gap, 1);
  EXPECT_EQ(r->pairs_estimated, 32);
  EXPECT_NEAR(r->lambda, -0.18, 0.003);
  EXPECT_LT(r->spread, 0.01);
  EXPECT_GE(r->pairs_agreeing, 24);
  // 24 votes of σ 0.003 that scatter as much as they say: σ ≈ 0.003/√24.
  EXPECT_NEAR(r->sigma, 0.003 / std::sqrt(r->pairs_agreeing), 0.0006);
  EXPECT_TRUE(r->agreed);
  // Pairs that each say something else: a peak, but no consensus, after every pair was tried.
  const std::vector<double> scattered = {0.52, -0.41, 0.06, 0.0};
  int k = 0;
  const auto s = estimate_folder_lambda(
      std::vector<std::string>(images.begin(), images.begin() + 5),
      [&](const std::string&, const std::string&) { return std::optional<PairLambda>({scattered[k++ % 4], 0.01}); }, o);
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->pairs_tried, 10);  // all pairs of 5 images
  EXPECT_EQ(s->max_gap, 4);
  EXPECT_FALSE(s->agreed);
  EXPECT_FALSE(estimate_folder_lambda(
      images, [](const std::string&, const std::string&) { return std::optional<PairLambda>(); }, o));
}

// Neighbouring images that abstain (a camera that hardly moved between them) do not end the
// search: pairs two apart are tried, and their consensus is weighted by the pairs' σ's.
TEST(FolderLambda, TriesPairsFurtherApartWhenNeighboursAbstain) {
  std::vector<std::string> images;
  for (int i = 0; i < 8; ++i) images.push_back(std::to_string(i));
  auto estimator = [](const std::string& a, const std::string& b) -> std::optional<PairLambda> {
    const int gap = std::stoi(b) - std::stoi(a);
    if (gap < 2) return std::nullopt;
    // Good pairs (σ 0.002) at −0.30, a poorer one (σ 0.02) at −0.32.
    return std::stoi(a) == 0 ? PairLambda{-0.32, 0.02} : PairLambda{-0.30, 0.002};
  };
  FolderLambdaOptions o;
  o.bandwidth = 0.01;
  const auto r = estimate_folder_lambda(images, estimator, o);
  ASSERT_TRUE(r.has_value());
  EXPECT_TRUE(r->agreed);
  EXPECT_EQ(r->max_gap, 2);
  EXPECT_EQ(r->pairs_tried, 7 + 6);
  EXPECT_EQ(r->pairs_estimated, 6);
  EXPECT_EQ(r->pairs_agreeing, 6);
  // Weighted 100:1, the poor pair moves the mean by 0.02/101 × ... ≈ 0.00004.
  EXPECT_NEAR(r->lambda, -0.30, 0.0002);
  EXPECT_GT(r->sigma, 0.0);
  EXPECT_LT(r->sigma, 0.002);
}
