#include "imaging/lens_export.h"

#include <opencv2/core.hpp>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "io/errors.h"

namespace radmatch::imaging {

namespace {

// The radial samples of the fit: ideal radius over f (ρ) and distorted radius over f (δ) of a
// regular grid of points over the image.
void radial_samples(const DivisionCamera& cam, double f, std::vector<double>* rho, std::vector<double>* delta) {
  const int nx = std::min(cam.width, 200), ny = std::min(cam.height, 200);
  rho->reserve(static_cast<size_t>(nx) * ny);
  delta->reserve(static_cast<size_t>(nx) * ny);
  for (int iy = 0; iy < ny; ++iy)
    for (int ix = 0; ix < nx; ++ix) {
      const double x = (ix + 0.5) * cam.width / nx - 0.5, y = (iy + 0.5) * cam.height / ny - 0.5;
      const Eigen::Vector2d xn = cam.normalize(Eigen::Vector2d(x, y));
      const auto pn = undistort(xn, cam.lambda);
      if (!pn) continue;
      rho->push_back(cam.scale * pn->norm() / f);
      delta->push_back(cam.scale * xn.norm() / f);
    }
}

// The model's distorted radius over f for an ideal one: ρ·N(ρ²)/D(ρ²).
double model_radius(const BrownConradyFit& k, double rho) {
  const double r2 = rho * rho;
  const double num = 1.0 + r2 * (k.k1 + r2 * (k.k2 + r2 * k.k3));
  const double den = 1.0 + r2 * (k.k4 + r2 * (k.k5 + r2 * k.k6));
  return rho * num / den;
}

// Least squares of A k = b with columns scaled first (they differ by orders of magnitude).
Eigen::VectorXd scaled_solve(Eigen::MatrixXd A, const Eigen::VectorXd& b) {
  Eigen::VectorXd norms = A.colwise().norm().transpose();
  for (int j = 0; j < A.cols(); ++j)
    if (norms(j) > 0) A.col(j) /= norms(j); else norms(j) = 1.0;
  return A.colPivHouseholderQr().solve(b).cwiseQuotient(norms);
}

}  // namespace

BrownConradyFit fit_brown_conrady(const DivisionCamera& cam, double f, int coefficients) {
  if (coefficients != 2 && coefficients != 3 && coefficients != 6)
    throw InputError("lens fit: 2 or 3 polynomial coefficients, or 6 for the rational model");
  if (!(f > 0.0)) throw InputError("the focal length must be positive");
  std::vector<double> rho, delta;
  radial_samples(cam, f, &rho, &delta);
  const int n = static_cast<int>(rho.size());
  if (n < 10 * coefficients)
    throw InputError("lens fit: the division model (lambda " + std::to_string(cam.lambda) +
                     ") has no inverse over most of the image");
  BrownConradyFit fit;
  fit.focal_px = f;
  fit.coefficients = coefficients;
  const int numerator = std::min(coefficients, 3);
  // Each grid point gives one equation in its radius, linear in the k's and in pixels:
  //   polynomial: f·ρ·(k1 ρ² + k2 ρ⁴ + k3 ρ⁶) = f·(δ − ρ);
  //   rational:   f·ρ·(k1 ρ² + k2 ρ⁴ + k3 ρ⁶) − f·δ·(k4 ρ² + k5 ρ⁴ + k6 ρ⁶) = f·(δ − ρ),
  // an error of D(ρ²) times the radial one, so it is solved again weighted by 1/D of the
  // previous solution until the weights settle.
  const int rounds = fit.rational() ? 4 : 1;
  for (int round = 0; round < rounds; ++round) {
    Eigen::MatrixXd A(n, coefficients);
    Eigen::VectorXd b(n);
    for (int i = 0; i < n; ++i) {
      const double r2 = rho[i] * rho[i];
      const double w = round == 0 ? 1.0 : 1.0 / (1.0 + r2 * (fit.k4 + r2 * (fit.k5 + r2 * fit.k6)));
      double p = 1.0;
      for (int j = 0; j < numerator; ++j) {
        p *= r2;
        A(i, j) = w * f * rho[i] * p;
        if (fit.rational()) A(i, 3 + j) = -w * f * delta[i] * p;
      }
      b(i) = w * f * (delta[i] - rho[i]);
    }
    const Eigen::VectorXd k = scaled_solve(A, b);
    fit.k1 = k(0);
    fit.k2 = k(1);
    fit.k3 = numerator == 3 ? k(2) : 0.0;
    if (fit.rational()) {
      fit.k4 = k(3);
      fit.k5 = k(4);
      fit.k6 = k(5);
    }
  }
  double sum2 = 0.0, worst = 0.0;
  for (int i = 0; i < n; ++i) {
    const double e = std::abs(f * (model_radius(fit, rho[i]) - delta[i]));
    sum2 += e * e;
    worst = std::max(worst, std::isfinite(e) ? e : std::numeric_limits<double>::infinity());
  }
  fit.rms_px = std::sqrt(sum2 / n);
  fit.max_px = worst;
  fit.samples = n;
  return fit;
}

Eigen::Vector2d brown_conrady_distort(const DivisionCamera& cam, const BrownConradyFit& fit, const Eigen::Vector2d& u) {
  const Eigen::Vector2d x = (u - cam.center) / fit.focal_px;
  const double rho = x.norm();
  if (rho == 0.0) return u;
  return cam.center + fit.focal_px * x * (model_radius(fit, rho) / rho);
}

namespace {

std::string fmt(const char* format, double a, double b = 0, double c = 0) {
  char text[256];
  std::snprintf(text, sizeof text, format, a, b, c);
  return text;
}

}  // namespace

std::string opencv_yaml(const DivisionCamera& cam, const BrownConradyFit& fit, bool focal_nominal) {
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  fs.writeComment(" radmatch " RADMATCH_VERSION ": the division model (lambda " + fmt("%.9g", cam.lambda) +
                  ", lambda_px " + fmt("%.9g", cam.lambda_px()) + ") as OpenCV's " +
                  (fit.rational() ? "rational radial distortion (k1 k2 p1 p2 k3 k4 k5 k6)," : "radial distortion,"));
  fs.writeComment(" fitted over the " + std::to_string(cam.width) + "x" + std::to_string(cam.height) +
                  " image: RMS " + fmt("%.4f", fit.rms_px) + " px, max " + fmt("%.4f", fit.max_px) + " px.");
  if (focal_nominal)
    fs.writeComment(" The focal length is NOMINAL (the scale s = max(W,H)/2, no focal length given): the k's belong to"
                    " this camera matrix only.");
  fs << "image_width" << cam.width << "image_height" << cam.height;
  const cv::Mat K = (cv::Mat_<double>(3, 3) << fit.focal_px, 0, cam.center.x(), 0, fit.focal_px, cam.center.y(), 0, 0, 1);
  const cv::Mat D = fit.rational()
                        ? cv::Mat((cv::Mat_<double>(1, 8) << fit.k1, fit.k2, 0.0, 0.0, fit.k3, fit.k4, fit.k5, fit.k6))
                        : cv::Mat((cv::Mat_<double>(1, 5) << fit.k1, fit.k2, 0.0, 0.0, fit.k3));
  fs << "camera_matrix" << K << "distortion_coefficients" << D;
  fs << "focal_is_nominal" << (focal_nominal ? 1 : 0);
  fs << "fit_rms_px" << fit.rms_px << "fit_max_px" << fit.max_px;
  fs << "division_lambda" << cam.lambda << "division_lambda_px" << cam.lambda_px();
  return fs.releaseAndGetString();
}

std::string colmap_cameras_txt(const DivisionCamera& cam, const BrownConradyFit& fit, bool focal_nominal,
                               const std::string& model) {
  // COLMAP puts the centre of the top-left pixel at (0.5, 0.5); radmatch (OpenCV) at (0, 0).
  const double cx = cam.center.x() + 0.5, cy = cam.center.y() + 0.5;
  std::string text = "# Camera list with one line of data per camera:\n";
  text += "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n";
  text += "# Number of cameras: 1\n";
  text += "# radmatch " RADMATCH_VERSION ": division model lambda " + fmt("%.9g", cam.lambda) + " (lambda_px " +
          fmt("%.9g", cam.lambda_px()) + ") fitted as " + model + " over the image: RMS " + fmt("%.4f", fit.rms_px) +
          " px, max " + fmt("%.4f", fit.max_px) + " px\n";
  if (focal_nominal)
    text += "# The focal length is NOMINAL (the scale s = max(W,H)/2, no focal length given): the k's belong to it only.\n";
  char line[512];
  if (model == "FULL_OPENCV")
    std::snprintf(line, sizeof line,
                  "1 FULL_OPENCV %d %d %.10g %.10g %.10g %.10g %.10g %.10g 0 0 %.10g %.10g %.10g %.10g\n", cam.width,
                  cam.height, fit.focal_px, fit.focal_px, cx, cy, fit.k1, fit.k2, fit.k3, fit.k4, fit.k5, fit.k6);
  else if (model == "RADIAL")
    std::snprintf(line, sizeof line, "1 RADIAL %d %d %.10g %.10g %.10g %.10g %.10g\n", cam.width, cam.height,
                  fit.focal_px, cx, cy, fit.k1, fit.k2);
  else
    std::snprintf(line, sizeof line, "1 OPENCV %d %d %.10g %.10g %.10g %.10g %.10g %.10g 0 0\n", cam.width, cam.height,
                  fit.focal_px, fit.focal_px, cx, cy, fit.k1, fit.k2);
  return text + line;
}

}  // namespace radmatch::imaging
