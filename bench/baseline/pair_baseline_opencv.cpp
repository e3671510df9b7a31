// The OpenCV baseline of bench_pair_real, as its own program linked to OpenCV alone (so its
// start-up is OpenCV's, not radmatch's): SIFT, brute-force 2-NN with Lowe's ratio 0.8, then
// findFundamentalMat / findHomography with USAC_MAGSAC (thresholds 2 and 3 px, confidence
// 0.999, at most 10000 iterations).
//   usage: bench_pair_baseline_opencv A B F|H [OUT.txt]   (OUT: the 3×3 matrix in pixels)
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <string>
#include <vector>

namespace {

struct Baseline {
  cv::Mat model;
  int matches = 0, inliers = 0;
};

Baseline opencv_baseline(const std::string& a, const std::string& b, bool is_f) {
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

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: bench_pair_baseline_opencv A B F|H [OUT.txt]\n");
    return 2;
  }
  const Baseline b = opencv_baseline(argv[1], argv[2], std::string(argv[3]) == "F");
  std::printf("%d matches, %d inliers\n", b.matches, b.inliers);
  if (b.model.empty()) return 1;
  if (argc > 4) {
    FILE* f = std::fopen(argv[4], "w");
    if (!f) return 3;
    for (int r = 0; r < 3; ++r) std::fprintf(f, "%.17g %.17g %.17g\n", b.model.at<double>(r, 0), b.model.at<double>(r, 1), b.model.at<double>(r, 2));
    std::fclose(f);
  }
  return 0;
}
