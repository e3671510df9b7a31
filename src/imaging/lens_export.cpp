#include "imaging/lens_export.h"

#include <opencv2/core.hpp>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "io/errors.h"

namespace radmatch::imaging {

BrownConradyFit fit_brown_conrady(const DivisionCamera& cam, double f, int coefficients) {
  if (coefficients != 2 && coefficients != 3) throw InputError("Brown-Conrady fit: 2 or 3 coefficients");
  if (!(f > 0.0)) throw InputError("the focal length must be positive");
  // The model is radial about c, so each grid point gives one equation in its radius:
  //   f·ρ·(1 + k1 ρ² + k2 ρ⁴ + k3 ρ⁶) = s·r,   ρ = s·r_p / f (ideal radius over f),
  // with r the point's distorted normalised radius and r_p = r / (1 + λr²) its ideal one.
  // Linear in the k's: rows f·ρ^(2j+1), right-hand side s·r − f·ρ, residuals in pixels.
  const int nx = std::min(cam.width, 200), ny = std::min(cam.height, 200);
  std::vector<double> rho, rhs;
  rho.reserve(static_cast<size_t>(nx) * ny);
  for (int iy = 0; iy < ny; ++iy)
    for (int ix = 0; ix < nx; ++ix) {
      const double x = (ix + 0.5) * cam.width / nx - 0.5, y = (iy + 0.5) * cam.height / ny - 0.5;
      const Eigen::Vector2d xn = cam.normalize(Eigen::Vector2d(x, y));
      const auto pn = undistort(xn, cam.lambda);
      if (!pn) continue;
      const double rp = cam.scale * pn->norm() / f;
      rho.push_back(rp);
      rhs.push_back(cam.scale * xn.norm() - f * rp);
    }
  const int n = static_cast<int>(rho.size());
  if (n < 10 * coefficients)
    throw InputError("Brown-Conrady fit: the division model (lambda " + std::to_string(cam.lambda) +
                     ") has no inverse over most of the image");
  Eigen::MatrixXd A(n, coefficients);
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) {
    double p = rho[i];
    const double r2 = rho[i] * rho[i];
    for (int j = 0; j < coefficients; ++j) {
      p *= r2;
      A(i, j) = f * p;
    }
    b(i) = rhs[i];
  }
  // Columns differ by orders of magnitude: scale them before the QR.
  Eigen::VectorXd norms = A.colwise().norm().transpose();
  for (int j = 0; j < coefficients; ++j)
    if (norms(j) > 0) A.col(j) /= norms(j); else norms(j) = 1.0;
  Eigen::VectorXd k = A.colPivHouseholderQr().solve(b);
  const Eigen::VectorXd residual = A * k - b;
  k = k.cwiseQuotient(norms);

  BrownConradyFit fit;
  fit.focal_px = f;
  fit.coefficients = coefficients;
  fit.k1 = k(0);
  fit.k2 = k(1);
  fit.k3 = coefficients == 3 ? k(2) : 0.0;
  fit.rms_px = std::sqrt(residual.squaredNorm() / n);
  fit.max_px = residual.cwiseAbs().maxCoeff();
  fit.samples = n;
  return fit;
}

Eigen::Vector2d brown_conrady_distort(const DivisionCamera& cam, const BrownConradyFit& fit, const Eigen::Vector2d& u) {
  const Eigen::Vector2d x = (u - cam.center) / fit.focal_px;
  const double r2 = x.squaredNorm();
  return cam.center + fit.focal_px * x * (1.0 + r2 * (fit.k1 + r2 * (fit.k2 + r2 * fit.k3)));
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
                  ", lambda_px " + fmt("%.9g", cam.lambda_px()) + ") as OpenCV's radial distortion,");
  fs.writeComment(" fitted over the " + std::to_string(cam.width) + "x" + std::to_string(cam.height) +
                  " image: RMS " + fmt("%.4f", fit.rms_px) + " px, max " + fmt("%.4f", fit.max_px) + " px.");
  if (focal_nominal)
    fs.writeComment(" The focal length is NOMINAL (the scale s = max(W,H)/2, no focal length given): k1..k3 belong to"
                    " this camera matrix only.");
  fs << "image_width" << cam.width << "image_height" << cam.height;
  const cv::Mat K = (cv::Mat_<double>(3, 3) << fit.focal_px, 0, cam.center.x(), 0, fit.focal_px, cam.center.y(), 0, 0, 1);
  const cv::Mat D = (cv::Mat_<double>(1, 5) << fit.k1, fit.k2, 0.0, 0.0, fit.k3);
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
          fmt("%.9g", cam.lambda_px()) + ") fitted with k1, k2 over the image: RMS " + fmt("%.4f", fit.rms_px) +
          " px, max " + fmt("%.4f", fit.max_px) + " px\n";
  if (focal_nominal)
    text += "# The focal length is NOMINAL (the scale s = max(W,H)/2, no focal length given): k1, k2 belong to it only.\n";
  char line[512];
  if (model == "RADIAL")
    std::snprintf(line, sizeof line, "1 RADIAL %d %d %.10g %.10g %.10g %.10g %.10g\n", cam.width, cam.height,
                  fit.focal_px, cx, cy, fit.k1, fit.k2);
  else
    std::snprintf(line, sizeof line, "1 OPENCV %d %d %.10g %.10g %.10g %.10g %.10g %.10g 0 0\n", cam.width, cam.height,
                  fit.focal_px, fit.focal_px, cx, cy, fit.k1, fit.k2);
  return text + line;
}

}  // namespace radmatch::imaging
