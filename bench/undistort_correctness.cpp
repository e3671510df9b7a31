// Correctness of undistortion, measured: a checkerboard rendered through a known λ (directly,
// by supersampling the ideal board — not with the remap code) is undistorted, and its corners
// (cv::findChessboardCornersSB) are checked for straightness (RMS distance from the lines fitted
// to each row and column) and position (distance from the ideal board's corners). Then
// distort → undistort of a band-limited texture, against the original.
//
//   bench_undistort_correctness [--size WxH]      (default 1600x1200)
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "data-synth/chart.h"
#include "imaging/remap_table.h"

using namespace radmatch;
using namespace radmatch::imaging;

namespace {

WarpSpec make_spec(int w, int h, double lambda, WarpDirection dir, FitMode fit) {
  WarpSpec s;
  s.camera = DivisionCamera::for_image(w, h, lambda);
  s.direction = dir;
  s.fit = fit;
  return s;
}

bool detect(const cv::Mat& gray, cv::Size pattern, std::vector<cv::Point2f>* corners) {
  return cv::findChessboardCornersSB(gray, pattern, *corners, cv::CALIB_CB_ACCURACY);
}

// Largest distance of detected corners from the ideal ones (in output pixels), either ordering.
double position_error(const std::vector<cv::Point2f>& c, const std::vector<Eigen::Vector2d>& ideal, const OutputFrame& f) {
  double fwd = 0, rev = 0;
  const size_t n = c.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d p(c[i].x + f.offset.x(), c[i].y + f.offset.y());
    fwd = std::max(fwd, (p - ideal[i]).norm());
    rev = std::max(rev, (p - ideal[n - 1 - i]).norm());
  }
  return std::min(fwd, rev);
}

}  // namespace

int main(int argc, char** argv) {
  int w = 1600, h = 1200;
  for (int i = 1; i + 1 < argc; ++i)
    if (!std::strcmp(argv[i], "--size")) std::sscanf(argv[i + 1], "%dx%d", &w, &h);
  std::printf("Checkerboard %dx%d (squares of %d px) through the division model, undistorted by radmatch\n", w, h, w / 20);
  std::printf("%8s %8s %5s %12s %12s %14s\n", "lambda", "interp", "fit", "bent_rms_px", "rms_px", "max_pos_err_px");
  bool all_ok = true;
  for (double lambda : {-0.4, -0.25, -0.1, 0.1, 0.2}) {
    synth::ChartParams p;
    p.width = w;
    p.height = h;
    p.square_px = w / 20.0;
    p.squares_x = 15;
    p.squares_y = 11;
    p.lambda = lambda;
    const synth::Chart chart = synth::render_checkerboard(p);
    std::vector<cv::Point2f> bent;
    const bool bent_found = detect(chart.image, chart.pattern, &bent);
    const double bent_rms = bent_found ? synth::line_straightness_rms(bent, chart.pattern) : NAN;
    for (Interpolation interp : {Interpolation::Linear, Interpolation::Cubic, Interpolation::Lanczos})
      for (FitMode fit : {FitMode::Same, FitMode::Crop, FitMode::Full}) {
        if (interp != Interpolation::Cubic && fit != FitMode::Same) continue;
        WarpSpec spec = make_spec(w, h, lambda, WarpDirection::Undistort, fit);
        RemapTable table = RemapTable::build(spec, 2);
        cv::Mat out;
        table.apply(chart.image, out, interp);
        std::vector<cv::Point2f> corners;
        if (!detect(out, chart.pattern, &corners)) {
          std::printf("%8.2f %8s %5s   corners not found\n", lambda, interpolation_name(interp), fit_mode_name(fit));
          all_ok = false;
          continue;
        }
        const double rms = synth::line_straightness_rms(corners, chart.pattern);
        const double pos = position_error(corners, chart.ideal_corners, table.frame());
        all_ok = all_ok && rms <= 0.3;
        std::printf("%8.2f %8s %5s %12.3f %12.4f %14.4f\n", lambda, interpolation_name(interp), fit_mode_name(fit), bent_rms,
                    rms, pos);
      }
  }

  std::printf("\nRound trip: distort then undistort (same frame) of a band-limited %dx%d texture\n", w, h);
  std::printf("%8s %8s %14s %12s %16s\n", "lambda", "interp", "mean_abs_err", "max_abs_err", "distortion_mean");
  const cv::Mat ideal = synth::render_texture(w, h, CV_8UC1, 21, 0.0);
  for (double lambda : {-0.3, 0.2})
    for (Interpolation interp : {Interpolation::Linear, Interpolation::Cubic, Interpolation::Lanczos}) {
      const RemapTable dt = RemapTable::build(make_spec(w, h, lambda, WarpDirection::Distort, FitMode::Same), 2);
      const RemapTable ut = RemapTable::build(make_spec(w, h, lambda, WarpDirection::Undistort, FitMode::Same), 2);
      cv::Mat distorted, back;
      dt.apply(ideal, distorted, interp);
      ut.apply(distorted, back, interp);
      // Compare where both passes saw the source, four pixels in from the edges.
      cv::Mat valid(h, w, CV_8U, cv::Scalar(0));
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const auto d = source_position(ut.spec(), Eigen::Vector2d(x, y));
          if (!d || d->x() < 4 || d->y() < 4 || d->x() > w - 5 || d->y() > h - 5) continue;
          const auto i = source_position(dt.spec(), *d);
          if (i && i->x() >= 4 && i->y() >= 4 && i->x() <= w - 5 && i->y() <= h - 5) valid.at<unsigned char>(y, x) = 255;
        }
      cv::Mat diff, change;
      cv::absdiff(ideal, back, diff);
      cv::absdiff(ideal, distorted, change);
      double mx = 0;
      cv::minMaxLoc(diff, nullptr, &mx, nullptr, nullptr, valid);
      std::printf("%8.2f %8s %14.3f %12.0f %16.2f\n", lambda, interpolation_name(interp), cv::mean(diff, valid)[0], mx,
                  cv::mean(change, valid)[0]);
    }
  std::printf("\n%s: every undistorted board has straight lines within 0.3 px RMS\n", all_ok ? "PASS" : "FAIL");
  return all_ok ? 0 : 1;
}
