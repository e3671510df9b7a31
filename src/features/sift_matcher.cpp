#include "features/sift_matcher.h"

#include <opencv2/features2d.hpp>
#include <opencv2/flann.hpp>
#include <opencv2/imgproc.hpp>

namespace radmatch {

namespace {

// For each row of `query`, its two nearest rows of `train` (approximate, k-d forest).
void knn2(const cv::Mat& query, const cv::Mat& train, std::vector<std::vector<cv::DMatch>>* out) {
  // OpenCV's FLANN draws the k-d trees' random split dimensions from this thread's cv::theRNG()
  // (opencv2/flann/random.h): seed it and put it back after, so that the same images give the
  // same matches however much else the process, or another thread, did before.
  // The guard puts it back on every exit, exceptions included.
  struct RngGuard {
    cv::RNG saved = cv::theRNG();
    ~RngGuard() { cv::theRNG() = saved; }
  } guard;
  cv::theRNG() = cv::RNG(0x5EED);
  cv::FlannBasedMatcher matcher(cv::makePtr<cv::flann::KDTreeIndexParams>(4), cv::makePtr<cv::flann::SearchParams>(64));
  matcher.knnMatch(query, train, *out, 2);
}

}  // namespace

SiftFeatures describe_sift(const cv::Mat& grey, const SiftOptions& o) {
  double f = 1.0;
  cv::Mat work = grey;
  const int side = std::max(grey.cols, grey.rows);
  if (o.max_working_side > 0 && side > o.max_working_side) {
    f = static_cast<double>(o.max_working_side) / side;
    cv::resize(grey, work, cv::Size(), f, f, cv::INTER_AREA);
  }
  auto sift = cv::SIFT::create(o.max_features);
  std::vector<cv::KeyPoint> kp;
  SiftFeatures d;
  sift->detectAndCompute(work, cv::noArray(), kp, d.desc);
  d.kps.reserve(kp.size());
  for (const auto& k : kp) {
    Keypoint q;
    q.px = Eigen::Vector2d((k.pt.x + 0.5) / f - 0.5, (k.pt.y + 0.5) / f - 0.5);
    q.response = k.response;
    d.kps.push_back(q);
  }
  return d;
}

std::vector<PutativeMatch> match_sift_features(const SiftFeatures& d1, const SiftFeatures& d2, const SiftOptions& o) {
  std::vector<PutativeMatch> matches;
  if (d1.desc.rows >= 2 && d2.desc.rows >= 2) {
    std::vector<std::vector<cv::DMatch>> fwd, bwd;
    knn2(d1.desc, d2.desc, &fwd);
    if (o.mutual) knn2(d2.desc, d1.desc, &bwd);
    for (const auto& m : fwd) {
      if (m.size() < 2 || !(m[0].distance < o.ratio * m[1].distance)) continue;
      if (o.mutual && (bwd[m[0].trainIdx].empty() || bwd[m[0].trainIdx][0].trainIdx != m[0].queryIdx)) continue;
      const float score = m[1].distance > 0 ? 1.0f - m[0].distance / m[1].distance : 1.0f;
      matches.push_back(PutativeMatch{m[0].queryIdx, m[0].trainIdx, score});
    }
  }
  return matches;
}

}  // namespace radmatch
