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

#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "camera/division_model.h"
#include "pipeline/estimate_pipeline.h"
#include "robust/pixel_error.h"

using namespace radmatch;
namespace fs = std::filesystem;

namespace {

struct Pair {
  std::string name, kind;
  DivisionCamera cam1, cam2;  // λ = 0; centre and scale per the conventions
  std::vector<Eigen::Vector2d> in1, in2, gt1, gt2;
  bool separate = false;
};

Pair load(const fs::path& dir) {
  Pair p;
  p.name = dir.filename().string();
  std::ifstream tj(dir / "truth.json");
  const auto t = nlohmann::json::parse(tj);
  p.kind = t.at("kind");
  p.separate = t.value("setting", std::string()) == "separate";
  const auto& im = t.at("images");
  p.cam1 = DivisionCamera::for_image(im.at(0).at("width"), im.at(0).at("height"));
  p.cam2 = DivisionCamera::for_image(im.at(1).at("width"), im.at(1).at("height"));
  std::ifstream pts(dir / "pts.txt");
  std::string line;
  while (std::getline(pts, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    double a, b, c, d;
    int label;
    if (!(s >> a >> b >> c >> d >> label)) continue;
    (label == 0 ? p.in1 : p.gt1).emplace_back(a, b);
    (label == 0 ? p.in2 : p.gt2).emplace_back(c, d);
  }
  return p;
}

// A model in radmatch's convention with its λs, evaluated on the ground-truth points.
double gt_error(const Pair& p, const Eigen::Matrix3d& M, double l1, double l2) {
  DivisionCamera c1 = p.cam1, c2 = p.cam2;
  c1.lambda = l1;
  c2.lambda = l2;
  double sum = 0.0;
  int n = 0;
  for (size_t i = 0; i < p.gt1.size(); ++i) {
    const Eigen::Vector2d a = c1.normalize(p.gt1[i]), b = c2.normalize(p.gt2[i]);
    if (p.kind == "F") {
      const auto u1 = undistort(a, l1), u2 = undistort(b, l2);
      if (!u1 || !u2) return INFINITY;
      const Eigen::Vector3d q1(u1->x(), u1->y(), 1), q2(u2->x(), u2->y(), 1);
      const Eigen::Vector3d line2 = M * q1, line1 = M.transpose() * q2;
      const double e = std::abs(q2.dot(line2));
      // Point–line distances in undistorted pixels (normalised distance × scale).
      sum += 0.5 * (e / line2.head<2>().norm() * c2.scale + e / line1.head<2>().norm() * c1.scale);
    } else {
      const Eigen::Matrix3d Hinv = M.inverse();
      double r[4];
      if (!h_residuals(M, Hinv, l1, l2, a, b, c1.scale, c2.scale, r)) return INFINITY;
      sum += 0.5 * (std::hypot(r[0], r[1]) + std::hypot(r[2], r[3]));
    }
    ++n;
  }
  return n ? sum / n : NAN;
}

// OpenCV's matrix in pixels → radmatch's convention on normalised points (λ = 0).
Eigen::Matrix3d to_normalised(const cv::Mat& m, const Pair& p, bool is_f) {
  Eigen::Matrix3d M;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) M(r, c) = m.at<double>(r, c);
  auto denorm = [](const DivisionCamera& cam) {  // normalised → pixels
    Eigen::Matrix3d T = Eigen::Matrix3d::Identity();
    T(0, 0) = T(1, 1) = cam.scale;
    T(0, 2) = cam.center.x();
    T(1, 2) = cam.center.y();
    return T;
  };
  const Eigen::Matrix3d T1 = denorm(p.cam1), T2 = denorm(p.cam2);
  const Eigen::Matrix3d N = is_f ? Eigen::Matrix3d(T2.transpose() * M * T1) : Eigen::Matrix3d(T2.inverse() * M * T1);
  return N / N.norm();
}

template <typename F>
double median_ms(F&& f, int runs = 5) {
  std::vector<double> t;
  for (int i = 0; i < runs; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  const fs::path root = argc > 1 ? fs::path(argv[1]) : fs::path(RADMATCH_SOURCE_DIR) / ".." / "shared" / "data" / "real";
  std::vector<fs::path> dirs;
  for (const char* sub : {"clean", "distorted"})
    for (const auto& e : fs::directory_iterator(root / sub))
      if (fs::exists(e.path() / "pts.txt")) dirs.push_back(e.path());
  std::sort(dirs.begin(), dirs.end());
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
    if (argc > 2) o.f_threshold_px = std::atof(argv[2]);
    if (argc > 3) o.h_threshold_px = std::atof(argv[3]);
    o.model = kind == ModelKind::F ? ModelRequest::F : ModelRequest::H;
    o.distortion = p.separate ? DistortionMode::Separate : DistortionMode::Shared;
    if (argc > 4) o.distortion = parse_distortion_mode(argv[4]);
    EstimateOutcome r;
    double rm_ms = 0.0;
    try {
      rm_ms = median_ms([&] { r = estimate_two_view(in, o); });
    } catch (const std::exception& e) {
      std::printf("%-26s skipped: %s\n", p.name.c_str(), e.what());
      continue;
    }
    double rm_err = INFINITY, l1 = NAN, l2 = NAN;
    if (r.found) {
      const auto& m = r.report.models.at(p.kind);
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
      cvm = kind == ModelKind::F ? cv::findFundamentalMat(a, b, cv::USAC_MAGSAC, o.f_threshold_px, 0.999, 10000)
                                 : cv::findHomography(a, b, cv::USAC_MAGSAC, o.h_threshold_px, cv::noArray(), 10000, 0.999);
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
