// Image warps by the division model: fit modes, remap tables, and the end-to-end property that
// matters — a checkerboard seen through a lens comes back with straight lines, and distort
// then undistort returns the image.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <atomic>
#include <cmath>
#include <thread>

#include "data-synth/chart.h"
#include "imaging/remap_table.h"
#include "imaging/warp_geometry.h"
#include "imaging/warp_image.h"
#include "io/errors.h"

using namespace radmatch;
using namespace radmatch::imaging;

namespace {

WarpSpec spec_for(int w, int h, double lambda, WarpDirection dir, FitMode fit,
                  std::optional<Eigen::Vector2d> center = std::nullopt) {
  WarpSpec s;
  s.camera = DivisionCamera::for_image(w, h, lambda, center);
  s.direction = dir;
  s.fit = fit;
  return s;
}

// Whether output pixel (x, y) of the frame sees the source.
bool sees_source(const WarpSpec& spec, const OutputFrame& f, int x, int y) {
  const auto s = source_position(spec, Eigen::Vector2d(x + f.offset.x(), y + f.offset.y()));
  return s && inside_source(spec.camera, s->x(), s->y());
}

std::vector<cv::Point2f> detect_corners(const cv::Mat& gray, cv::Size pattern) {
  std::vector<cv::Point2f> corners;
  if (!cv::findChessboardCornersSB(gray, pattern, corners, cv::CALIB_CB_ACCURACY)) corners.clear();
  return corners;
}

}  // namespace

TEST(WarpGeometry, SameKeepsTheSourceFrame) {
  const auto spec = spec_for(640, 480, -0.3, WarpDirection::Undistort, FitMode::Same);
  const OutputFrame f = fit_output_frame(spec);
  EXPECT_EQ(f.width, 640);
  EXPECT_EQ(f.height, 480);
  EXPECT_EQ(f.offset, Eigen::Vector2i::Zero());
}

TEST(WarpGeometry, WithoutDistortionEveryFitIsTheSourceFrame) {
  for (FitMode fit : {FitMode::Crop, FitMode::Full, FitMode::Same})
    for (WarpDirection dir : {WarpDirection::Undistort, WarpDirection::Distort}) {
      const OutputFrame f = fit_output_frame(spec_for(64, 48, 0.0, dir, fit));
      EXPECT_EQ(f.width, 64) << fit_mode_name(fit);
      EXPECT_EQ(f.height, 48) << fit_mode_name(fit);
      EXPECT_EQ(f.offset, Eigen::Vector2i::Zero()) << fit_mode_name(fit);
    }
}

// crop: no output pixel is empty, and growing the rectangle by one pixel on any side would
// add one (it is maximal) — for barrel and pincushion, both directions, an off-centre centre.
TEST(WarpGeometry, CropIsAMaximalRectangleWithoutEmptyPixels) {
  for (double lambda : {-0.35, 0.25})
    for (WarpDirection dir : {WarpDirection::Undistort, WarpDirection::Distort})
      for (auto center : {std::optional<Eigen::Vector2d>(), std::optional<Eigen::Vector2d>(Eigen::Vector2d(70, 50))}) {
        const auto spec = spec_for(160, 120, lambda, dir, FitMode::Crop, center);
        const OutputFrame f = fit_output_frame(spec);
        ASSERT_GT(f.width, 10);
        ASSERT_GT(f.height, 10);
        for (int y = 0; y < f.height; ++y)
          for (int x = 0; x < f.width; ++x) ASSERT_TRUE(sees_source(spec, f, x, y)) << x << "," << y;
        auto column_has_empty = [&](int x) {
          for (int y = 0; y < f.height; ++y) if (!sees_source(spec, f, x, y)) return true;
          return false;
        };
        auto row_has_empty = [&](int y) {
          for (int x = 0; x < f.width; ++x) if (!sees_source(spec, f, x, y)) return true;
          return false;
        };
        EXPECT_TRUE(column_has_empty(-1) && column_has_empty(f.width) && row_has_empty(-1) && row_has_empty(f.height))
            << "lambda " << lambda << " dir " << static_cast<int>(dir);
        const auto empty = RemapTable::build(spec).empty_pixels();
        EXPECT_EQ(empty, 0);
      }
}

// full: every source pixel (its whole area) lands inside the canvas, and the canvas is no
// larger than needed.
TEST(WarpGeometry, FullKeepsEverySourcePixelInATightCanvas) {
  for (double lambda : {-0.3, 0.1})
    for (WarpDirection dir : {WarpDirection::Undistort, WarpDirection::Distort}) {
      const auto spec = spec_for(160, 120, lambda, dir, FitMode::Full);
      const OutputFrame f = fit_output_frame(spec);
      double min_x = 1e9, min_y = 1e9, max_x = -1e9, max_y = -1e9;
      for (double y = -0.5; y <= 119.5; y += 0.5)
        for (double x = -0.5; x <= 159.5; x += 0.5) {
          const auto q = plane_position(spec, Eigen::Vector2d(x, y));
          ASSERT_TRUE(q.has_value());
          const Eigen::Vector2d o = *q - f.offset.cast<double>();
          min_x = std::min(min_x, o.x());
          min_y = std::min(min_y, o.y());
          max_x = std::max(max_x, o.x());
          max_y = std::max(max_y, o.y());
        }
      EXPECT_GE(min_x, -0.5);
      EXPECT_GE(min_y, -0.5);
      EXPECT_LE(max_x, f.width - 0.5);
      EXPECT_LE(max_y, f.height - 0.5);
      // Tight: the source's extremes reach into the canvas's outermost pixels.
      EXPECT_LT(min_x, 0.5);
      EXPECT_LT(min_y, 0.5);
      EXPECT_GT(max_x, f.width - 1.5);
      EXPECT_GT(max_y, f.height - 1.5);
      // Barrel undistortion and pincushion distortion grow the canvas; the others shrink it.
      const bool grows = (lambda < 0) == (dir == WarpDirection::Undistort);
      EXPECT_EQ(f.width > 160, grows);
      EXPECT_EQ(f.height > 120, grows);
    }
}

TEST(WarpGeometry, FullIsRefusedWhereTheModelIsSingularInsideTheImage) {
  // 4:3 corners are at r = 1.25: 1 + λr² < 0 for λ = −0.9, no ideal point there.
  EXPECT_THROW(fit_output_frame(spec_for(160, 120, -0.9, WarpDirection::Undistort, FitMode::Full)), InputError);
  // crop and same still work.
  EXPECT_GT(fit_output_frame(spec_for(160, 120, -0.9, WarpDirection::Undistort, FitMode::Crop)).width, 0);
  EXPECT_NO_THROW(RemapTable::build(spec_for(160, 120, -0.9, WarpDirection::Undistort, FitMode::Same)));
}

TEST(RemapTable, ZeroDistortionIsTheIdentity) {
  const cv::Mat src = synth::render_texture(97, 61, CV_8UC3, 5);
  for (Interpolation interp : {Interpolation::Linear, Interpolation::Cubic, Interpolation::Lanczos}) {
    const RemapTable t = RemapTable::build(spec_for(97, 61, 0.0, WarpDirection::Undistort, FitMode::Same));
    cv::Mat dst;
    t.apply(src, dst, interp);
    EXPECT_EQ(cv::norm(src, dst, cv::NORM_INF), 0.0) << interpolation_name(interp);
  }
}

TEST(RemapTable, EmptyPixelsAreZeroAndKeepTheType) {
  // Pincushion undistortion in the same frame leaves the corners empty.
  const cv::Mat src(120, 160, CV_16UC3, cv::Scalar(40000, 30000, 20000));
  const auto spec = spec_for(160, 120, 0.4, WarpDirection::Undistort, FitMode::Same);
  const RemapTable t = RemapTable::build(spec, 2);
  ASSERT_GT(t.empty_pixels(), 0);
  cv::Mat dst;
  t.apply(src, dst, Interpolation::Cubic);
  ASSERT_EQ(dst.type(), CV_16UC3);
  int64_t zeros = 0;
  for (int y = 0; y < dst.rows; ++y)
    for (int x = 0; x < dst.cols; ++x) {
      const bool empty = !sees_source(spec, t.frame(), x, y);
      const auto v = dst.at<cv::Vec3w>(y, x);
      if (empty) {
        EXPECT_EQ(v, cv::Vec3w(0, 0, 0));
        ++zeros;
      } else {
        EXPECT_EQ(v, cv::Vec3w(40000, 30000, 20000));  // a flat image stays flat, edges replicated
      }
    }
  EXPECT_EQ(zeros, t.empty_pixels());
}

TEST(RemapTable, ThreadedBuildEqualsSingleThreaded) {
  const auto spec = spec_for(300, 200, -0.25, WarpDirection::Undistort, FitMode::Full);
  const cv::Mat src = synth::render_texture(300, 200, CV_8UC1, 9);
  cv::Mat a, b;
  RemapTable::build(spec, 1).apply(src, a, Interpolation::Linear);
  RemapTable::build(spec, 3).apply(src, b, Interpolation::Linear);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_EQ(RemapTable::build(spec, 1).empty_pixels(), RemapTable::build(spec, 3).empty_pixels());
}

TEST(RemapTableCache, BuildsEachSizeOnceForConcurrentUsers) {
  std::atomic<int> builds{0};
  RemapTableCache cache(
      [&](int w, int h) {
        ++builds;
        return spec_for(w, h, -0.2, WarpDirection::Undistort, FitMode::Same);
      },
      1);
  std::vector<std::thread> threads;
  std::vector<const RemapTable*> seen(8);
  for (int k = 0; k < 8; ++k) threads.emplace_back([&, k] { seen[k] = cache.get(400, 300).get(); });
  for (auto& t : threads) t.join();
  EXPECT_EQ(builds.load(), 1);
  for (auto* p : seen) EXPECT_EQ(p, seen[0]);
  cache.get(300, 400);
  EXPECT_EQ(builds.load(), 2);
  EXPECT_EQ(cache.built().size(), 2u);
}

TEST(RemapTableCache, RemembersASizesError) {
  std::atomic<int> calls{0};
  RemapTableCache cache(
      [&](int, int) -> WarpSpec {
        ++calls;
        throw InputError("size not handled");
      },
      1);
  EXPECT_THROW(cache.get(10, 10), InputError);
  EXPECT_THROW(cache.get(10, 10), InputError);
  EXPECT_EQ(calls.load(), 1);
}

// The correctness criterion: a checkerboard rendered through a known λ (directly, not by
// the remap code) comes back with straight lines, RMS ≤ 0.3 px from the fitted lines, and its
// corners where the ideal board has them.
TEST(Undistort, CheckerboardLinesComeBackStraight) {
  for (double lambda : {-0.3, 0.15}) {
    synth::ChartParams p;
    p.width = 640;
    p.height = 480;
    p.square_px = 40;
    p.lambda = lambda;
    const synth::Chart chart = synth::render_checkerboard(p);
    const auto bent = detect_corners(chart.image, chart.pattern);
    ASSERT_EQ(bent.size(), static_cast<size_t>(chart.pattern.area())) << "lambda " << lambda;
    const double bent_rms = synth::line_straightness_rms(bent, chart.pattern);
    EXPECT_GT(bent_rms, 1.0) << "the rendered board should be visibly bent";

    const RemapTable t = RemapTable::build(spec_for(p.width, p.height, lambda, WarpDirection::Undistort, FitMode::Same));
    cv::Mat straight;
    t.apply(chart.image, straight, Interpolation::Cubic);
    const auto corners = detect_corners(straight, chart.pattern);
    ASSERT_EQ(corners.size(), static_cast<size_t>(chart.pattern.area()));
    const double rms = synth::line_straightness_rms(corners, chart.pattern);
    EXPECT_LE(rms, 0.3) << "lambda " << lambda << " (bent " << bent_rms << ")";
    // Same frame: the corners are at the ideal board's positions (either corner ordering).
    double err_fwd = 0, err_rev = 0;
    const size_t n = corners.size();
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector2d c(corners[i].x, corners[i].y);
      err_fwd = std::max(err_fwd, (c - chart.ideal_corners[i]).norm());
      err_rev = std::max(err_rev, (c - chart.ideal_corners[n - 1 - i]).norm());
    }
    EXPECT_LT(std::min(err_fwd, err_rev), 0.3) << "lambda " << lambda;
  }
}

// distort (same frame) then undistort (same frame) returns the image within interpolation error.
TEST(Undistort, IsTheInverseOfDistort) {
  const int w = 320, h = 240;
  const cv::Mat ideal = synth::render_texture(w, h, CV_8UC1, 11, 0.0);  // band-limited: no grain
  for (double lambda : {-0.3, 0.2}) {
    const auto dspec = spec_for(w, h, lambda, WarpDirection::Distort, FitMode::Same);
    const auto uspec = spec_for(w, h, lambda, WarpDirection::Undistort, FitMode::Same);
    const RemapTable dt = RemapTable::build(dspec), ut = RemapTable::build(uspec);
    cv::Mat distorted, back;
    dt.apply(ideal, distorted, Interpolation::Cubic);
    ut.apply(distorted, back, Interpolation::Cubic);
    // Compare where the round trip saw real pixels, away from the edges of what survived.
    cv::Mat valid(h, w, CV_8U, cv::Scalar(0));
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const auto d = source_position(uspec, Eigen::Vector2d(x, y));  // where back(x,y) sampled distorted
        if (!d || !inside_source(uspec.camera, d->x(), d->y())) continue;
        const auto i = source_position(dspec, *d);  // where distorted sampled ideal
        if (i && i->x() > 3 && i->y() > 3 && i->x() < w - 4 && i->y() < h - 4 && d->x() > 3 && d->y() > 3 &&
            d->x() < w - 4 && d->y() < h - 4)
          valid.at<unsigned char>(y, x) = 255;
      }
    ASSERT_GT(cv::countNonZero(valid), w * h / 2);
    cv::Mat diff;
    cv::absdiff(ideal, back, diff);
    const double mean_err = cv::mean(diff, valid)[0];
    double max_err = 0;
    cv::minMaxLoc(diff, nullptr, &max_err, nullptr, nullptr, valid);
    cv::Mat untouched;
    cv::absdiff(ideal, distorted, untouched);
    EXPECT_LT(mean_err, 1.0) << "lambda " << lambda;
    EXPECT_LT(max_err, 12.0) << "lambda " << lambda;
    EXPECT_GT(cv::mean(untouched, valid)[0], 5 * mean_err) << "the distortion itself must change the image";
  }
}

// What `radmatch pair --draw-undistorted/--undistort` shows: the full canvas, and the map of
// source points onto it (which the drawn matches use) agrees with the pixels.
TEST(UndistortWholeImage, KeepsEveryPixelAndMapsPointsOntoThem) {
  cv::Mat img(300, 400, CV_8UC3, cv::Scalar(0, 128, 255));
  cv::circle(img, cv::Point(60, 50), 6, cv::Scalar(255, 255, 255), cv::FILLED);
  const DivisionCamera cam = DivisionCamera::for_image(400, 300, -0.3);
  const WarpedImage u = undistort_whole_image(img, cam);
  EXPECT_EQ(u.spec.fit, FitMode::Full);
  EXPECT_GT(u.image.cols, 400);
  EXPECT_GT(u.image.rows, 300);
  EXPECT_EQ(u.image.at<cv::Vec3b>(u.image.rows / 2, 0), cv::Vec3b(0, 0, 0));  // edge middles come in
  const auto centre = u.map_point(cam.center);
  ASSERT_TRUE(centre);
  EXPECT_EQ(u.image.at<cv::Vec3b>(static_cast<int>(std::lround(centre->y())), static_cast<int>(std::lround(centre->x()))),
            cv::Vec3b(0, 128, 255));
  const auto dot = u.map_point(Eigen::Vector2d(60, 50));
  ASSERT_TRUE(dot);
  EXPECT_EQ(u.image.at<cv::Vec3b>(static_cast<int>(std::lround(dot->y())), static_cast<int>(std::lround(dot->x()))),
            cv::Vec3b(255, 255, 255));
  // Every source corner lands inside the canvas.
  for (double x : {0.0, 399.0})
    for (double y : {0.0, 299.0}) {
      const auto c = u.map_point(Eigen::Vector2d(x, y));
      ASSERT_TRUE(c);
      EXPECT_GE(c->x(), -0.5);
      EXPECT_GE(c->y(), -0.5);
      EXPECT_LE(c->x(), u.image.cols - 0.5);
      EXPECT_LE(c->y(), u.image.rows - 0.5);
    }
  // A distortion singular inside the image has no full canvas: the source frame instead.
  const WarpedImage same = undistort_whole_image(img, DivisionCamera::for_image(400, 300, -0.9));
  EXPECT_EQ(same.spec.fit, FitMode::Same);
  EXPECT_EQ(same.image.size(), img.size());
}
