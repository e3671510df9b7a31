// Descriptor matching for wide baselines: OpenCV SIFT on both images (in parallel), nearest
// neighbours by a FLANN k-d forest, Lowe's ratio test, optionally mutual-best.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "features/keypoints.h"
#include "features/ncc_matcher.h"

namespace radmatch {

struct SiftOptions {
  int max_features = 8000;  // per image, strongest first (0: all)
  double ratio = 0.8;       // best distance / second best must be below this
  bool mutual = false;
  int max_working_side = 2000;  // larger images are described at a reduced size
};

// The per-image half: keypoints (in the image's pixels) and their descriptors.
struct SiftFeatures {
  std::vector<Keypoint> kps;
  cv::Mat desc;
};
SiftFeatures describe_sift(const cv::Mat& grey, const SiftOptions& options = {});
// Matching two described images (ratio test, optionally mutual).
std::vector<PutativeMatch> match_sift_features(const SiftFeatures& f1, const SiftFeatures& f2,
                                               const SiftOptions& options = {});

}  // namespace radmatch
