// The OpenCV baseline that bench_pair_real compares `radmatch pair` with: SIFT, brute-force
// 2-NN with Lowe's ratio 0.8, then findFundamentalMat / findHomography with USAC_MAGSAC
// (thresholds 2 and 3 px, confidence 0.999, at most 10000 iterations). Image decoding
// included. Header-only: used by its own program (pair_baseline_opencv.cpp) and in-process.
#pragma once

#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>

#include <string>
#include <vector>

namespace radmatch::bench {

struct Baseline {
  cv::Mat model;
  int matches = 0, inliers = 0;
};

inline Baseline opencv_baseline(const std::string& a, const std::string& b, bool is_f) {
  Baseline r;
  const cv::Mat i1 = cv::imread(a, cv::IMREAD_GRAYSCALE), i2 = cv::imread(b, cv::IMREAD_GRAYSCALE);
  auto sift = cv::SIFT::create();
  std::vector<cv::KeyPoint> k1, k2;
  cv::Mat d1, d2;
  sift->detectAndCompute(i1, cv::noArray(), k1, d1);
  sift->detectAndCompute(i2, cv::noArray(), k2, d2);
  std::vector<std::vector<cv::DMatch>> knn;
  cv::BFMatcher(cv::NORM_L2).knnMatch(d1, d2, knn, 2);
  std::vector<cv::Point2f> p1, p2;
  for (const auto& m : knn)
    if (m.size() == 2 && m[0].distance < 0.8f * m[1].distance) {
      p1.push_back(k1[m[0].queryIdx].pt);
      p2.push_back(k2[m[0].trainIdx].pt);
    }
  r.matches = static_cast<int>(p1.size());
  if (p1.size() < 8) return r;
  cv::Mat mask;
  r.model = is_f ? cv::findFundamentalMat(p1, p2, cv::USAC_MAGSAC, 2.0, 0.999, 10000, mask)
                 : cv::findHomography(p1, p2, cv::USAC_MAGSAC, 3.0, mask, 10000, 0.999);
  if (!mask.empty()) r.inliers = cv::countNonZero(mask);
  return r;
}

}  // namespace radmatch::bench
