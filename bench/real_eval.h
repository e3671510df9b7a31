// The annotated real pairs of ../shared/data/real (README there) and how a model is judged
// on them, shared by bench_estimate_real and bench_pair_real.
// Input: the tentative matches (label 0); ground truth: the annotated points (label ≥ 1).
// F: symmetric epipolar distance on undistorted points, the mean of the two point–line
// distances; H: symmetric transfer error through the distortion, the mean of both directions.
#pragma once

#include <opencv2/core.hpp>

#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "camera/division_model.h"
#include "geometry/pixel_error.h"

namespace radmatch::bench {

struct Pair {
  std::string name, kind;
  std::filesystem::path dir;
  DivisionCamera cam1, cam2;  // λ = 0; centre and scale per the conventions
  std::vector<Eigen::Vector2d> in1, in2, gt1, gt2;
  bool separate = false;
};

inline Pair load(const std::filesystem::path& dir) {
  Pair p;
  p.name = dir.filename().string();
  p.dir = dir;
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
inline double gt_error(const Pair& p, const Eigen::Matrix3d& M, double l1, double l2) {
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
inline Eigen::Matrix3d to_normalised(const cv::Mat& m, const Pair& p, bool is_f) {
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


// The pair folders under ROOT/clean and ROOT/distorted, sorted.
inline std::vector<std::filesystem::path> pair_dirs(const std::filesystem::path& root) {
  std::vector<std::filesystem::path> dirs;
  for (const char* sub : {"clean", "distorted"})
    for (const auto& e : std::filesystem::directory_iterator(root / sub))
      if (std::filesystem::exists(e.path() / "pts.txt")) dirs.push_back(e.path());
  std::sort(dirs.begin(), dirs.end());
  return dirs;
}

}  // namespace radmatch::bench
